"""Probability of failure per km-passage: rare-event estimators (docs/reliability.md).

Modules, one idea each:
  criteria.py          criteria by kind (safety, service, headroom): a run's time series -> margins
  stopped_runs.py      a run that stopped early, charged to the criterion that explains its stop
  estimate.py          the Estimate result, the InputModel / LimitState protocols, blocks for OpenTURNS
  monte_carlo.py       brute force, exact binomial interval
  form.py              FORM: design point, beta, importance factors
  importance.py        importance sampling around a design point
  subset.py            subset simulation (Au and Beck 2001)
  extremes.py          per-joint extremes, fitted tail extrapolated to the km
  methods.py           one entry for the sampling methods, and ``auto``
  analytic.py          limit states with known P (the validation cases)
  nonlinear.py         the spec's defects as standard normals; vehicle runs on the batch engine
  secant.py            a limit state linearised by secants from one block of runs (design point)
  linear_surrogate.py  the linear model of the same inputs (design point without runs)
  settings.py          the spec's [reliability] table
  assess.py            the command's work per case, speed and criterion
  verdict.py           the one acceptance rule (reliability, check-spec, the spec tolerance search)
  spec_check.py        ``check-spec``: the engine's verdict, the spec's realisations as evidence
  spec_search.py       ``tolerance SPEC.toml``: each factor judged by the engine's verdict
  report.py            reliability.json, .md, .png
  command.py           ``maglev-sym reliability``
"""
