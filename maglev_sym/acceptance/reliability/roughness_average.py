"""The estimate averaged over roughness realisations (docs/reliability.md §8.2).

An input model that fixes the random roughness (the reduced as-built model, asbuilt_inputs
.ReducedAsBuiltInputs; the per-joint defects, nonlinear.SpecDefects) makes importance sampling,
subset simulation and Monte Carlo estimate P(fail | roughness realisation n). The spec-level
probability is P = E_n[P(fail | n)]. ``averaged`` runs the conditional estimate on R realisations
n_1 .. n_R (``Conditional``: the limit state with every run on realisation n), each with its own
surrogate, so its own design point or subset levels, and its own OpenTURNS seed (seed + r: the
estimators' errors independent across realisations), and combines the R estimates p_r:

    P^ = (1/R) sum_r p_r
    V  = max(s^2 / R, sum_r v_r / R^2),   s^2 = sum_r (p_r - P^)^2 / (R - 1)
    95 %:  P^ exp(+- t(0.975, R - 1) sqrt(ln(1 + V / P^2)));  [0, t(0.975, R - 1) sqrt(V)] when P^ = 0

with v_r the conditional estimate's own variance, ((upper end - p_r) / 1.96)^2 of its 95 % interval
(``variance``): importance sampling's variance exactly (its interval is normal), larger than subset
simulation's (P delta)^2 and Monte Carlo's binomial variance (their lognormal and exact binomial
intervals reach further up), so conservative there, and not zero for Monte Carlo without a failure
(Clopper-Pearson's upper end). s^2 / R is the unbiased variance
estimator of the mean of a two-stage sample whose first-stage sampling fraction is negligible
(Cochran, Sampling Techniques, 3rd ed. 1977, ch. 10: the realisations are the primary units, the
estimator's runs the second stage): the scatter of the p_r holds the between-realisation spread
Var_n(P(fail | n)) and each estimate's own variance, so it carries both. The floor sum_r v_r / R^2,
the variance of P^ given the realisations drawn (in expectation below s^2 / R), guards against a few
estimates that agree by chance (a conservative V). The interval is that of a lognormal estimator
with coefficient of variation sqrt(V) / P^ (as subset.py's), with Student's t of R - 1 degrees of
freedom because s^2 is estimated from R values: P(fail | n) is skewed over n (a normal roughness shifts a rare event's
reliability index, so the few realisations that lower it the most decide the mean), which a
symmetric interval misses on its high side. Its coverage, against a direct simulation of the two-level
model (tests/test_reliability_average.py), is about 95 % where the between-realisation spread is
small against the estimators' own, and falls below as that spread grows: the mean of R realisations
is then a Monte Carlo estimate of the roughness's effect, and the full-input methods (each run its
own roughness) answer better.

R = 1 returns the conditional estimate itself, unchanged. A conditional subset estimate that did not
reach the failure domain is an upper bound, so is their mean: the interval is then [0, upper end].
runs: the sum of the conditional estimates' runs (each one's surrogate included).
"""
from __future__ import annotations

import math

import numpy as np

from .estimate import Estimate

__all__ = ["Conditional", "averaged", "combine", "realisation_table", "variance"]

Z95 = 1.959963984540054


class Conditional:
    """The LimitState ``ls`` with every run on roughness realisation ``realisation``
    (``ls.evaluate_block(U, realisations)``, nonlinear.NonlinearLimitState)."""

    def __init__(self, ls, realisation: int):
        self.ls, self.realisation = ls, int(realisation)
        self.n_inputs, self.criteria, self.length_km, self.names = ls.n_inputs, ls.criteria, ls.length_km, ls.names

    def evaluate_block(self, U) -> np.ndarray:
        U = np.atleast_2d(np.asarray(U, dtype=float))
        return self.ls.evaluate_block(U, [self.realisation] * len(U))


def variance(est: Estimate) -> float:
    """The conditional estimate's own variance, from its 95 % interval: ((upper - P) / 1.96)^2, the
    variance of a normal interval with the same upper end (module docstring)."""
    return ((est.ci95_passage[1] - est.p) / Z95) ** 2


def combine(p, v) -> tuple:
    """(P^, V, 95 % interval) of R conditional estimates ``p`` and their variances ``v`` (module
    docstring; R >= 2)."""
    from scipy.stats import t
    p, v = np.asarray(p, dtype=float), np.asarray(v, dtype=float)
    r = len(p)
    mean = float(p.mean())
    var = max(float(p.var(ddof=1)) / r, float(v.sum()) / r ** 2)
    if mean <= 0.0:             # no realisation saw a failure: the upper end only
        return mean, var, (0.0, min(float(t.ppf(0.975, r - 1)) * math.sqrt(var), 1.0))
    spread = float(t.ppf(0.975, r - 1)) * math.sqrt(math.log1p(var / mean ** 2))
    return mean, var, (mean * math.exp(-spread), min(mean * math.exp(spread), 1.0))


def averaged(run_one, realisations, *, progress=None, log=lambda *_: None) -> Estimate:
    """The estimate averaged over ``realisations`` (module docstring); ``run_one(r, n)``: the
    conditional Estimate on realisation n, the r-th (0-based) of them."""
    realisations = [int(n) for n in realisations]
    if len(realisations) == 1:
        return run_one(0, realisations[0])
    ests = []
    for r, n in enumerate(realisations):
        if progress is not None:
            progress.start_round(f"roughness realisation {n} ({r + 1} of {len(realisations)})")
        ests.append(run_one(r, n))
        log(f"roughness realisation {n}: P per passage {ests[-1].p:.3g} {list(ests[-1].ci95_passage)}, "
            f"{ests[-1].runs} runs")
    mean, var, ci = combine([e.p for e in ests], [variance(e) for e in ests])
    reached = all(e.extra.get("reached", True) for e in ests)
    how = (f"mean of {len(ests)} roughness realisations' {ests[0].method} estimates, lognormal, "
           "P exp(+-t(0.975, R-1) sqrt(ln(1 + V / P^2))), V = max(scatter / R, sum of their variances / R^2)"
           + ("" if reached else "; a realisation's failure domain not reached: upper bound only"))
    dominant = max(ests, key=lambda e: e.p)
    per = [{"realisation": n, "p": e.p, "ci95_passage": list(e.ci95_passage), "p_per_km": e.p_per_km,
            "ci95": list(e.ci95), "runs": e.runs, "variance": variance(e), "interval": e.interval,
            "extra": {k: x for k, x in e.extra.items() if k != "curve"}}
           for n, e in zip(realisations, ests)]
    return Estimate(mean, ci if reached else (0.0, ci[1]), ests[0].length_km, sum(e.runs for e in ests),
                    ests[0].method, how, dominant.design_point, {},
                    {"roughness_realisations": realisations, "variance": var, "reached": reached,
                     "design_point_of": realisations[ests.index(dominant)], "realisations": per})


def realisation_table(report: dict) -> list:
    """reliability.md's lines of the averaged estimates: per roughness realisation its conditional P
    per km with its interval and runs (none when no estimate is averaged)."""
    rows = [(g, name, e) for g in report["groups"] for name, e in g["criteria"].items()
            if e["extra"].get("realisations")]
    if not rows:
        return []
    lines = ["", "Averaged over roughness realisations (docs/reliability.md §8.2): each realisation's conditional "
             "estimate, P per km with its 95 % interval; the table above gives their mean and its interval.", "",
             "| case | speed [km/h] | criterion | roughness realisation | P per km | 95 % interval | runs |",
             "|" + "---|" * 7]
    for g, name, e in rows:
        for x in e["extra"]["realisations"]:
            lo, hi = x["ci95"]
            lines.append(f"| {g['case']} | {g['speed_kmh']:g} | {name} | {x['realisation']} | {x['p_per_km']:.3g} | "
                         f"[{lo:.3g}, {hi:.3g}] | {x['runs']} |")
    return lines
