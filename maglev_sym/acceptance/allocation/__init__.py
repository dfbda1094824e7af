"""Tolerance allocation: the minimum-cost as-built tolerances that pass every safety criterion at
every speed together, with their budget, trade-offs and speed bands (docs/allocation.md).

  tolerances.py        an as-built spec's construction tolerances as a named vector; bounds
  cost.py              the construction cost model (a placeholder for a contractor's figures)
  problem.py           the Reliability protocol and the constrained problem
  gaussian.py          a linear-Gaussian reliability (Rice's formula): reduced cases, the surrogate
  optimise.py          SLSQP in log-tolerance space; the uniformly scaled comparison
  budget.py            sensitivities and the tolerance budget (RSS stack-up)
  form_factors.py      FORM design points: beta and alpha^2 per tolerance (surrogate's, engine's)
  curves.py            allowables, trade-off curves, speed bands
  linear_surrogate.py  the linear-model surrogate of the reliability engine (spectral sigma, Rice)
  calibrated.py        the surrogate corrected to the nonlinear engine (spread scale, secant term)
  nonlinear.py         the nonlinear reliability engine's P_upper of one set of tolerances
  correct.py           surrogate then correct: the allocation the nonlinear engine decides
  engine_bands.py      the nonlinear engine at the speed bands' speeds, recalibrating the surrogate there
  settings.py          a spec's [allocation] table and [[cases]] -> Problem
  result.py            one allocation's results as a JSON-able dict
  spec_file.py         allocated_spec.toml (the as-built spec format, survey limits scaled)
  speed_survey.py      survey limits per speed band
  report.py            allocation.md and allocation.png
  (cli/allocate.py     ``maglev-sym allocate``)
"""
