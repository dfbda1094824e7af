"""The tables of docs/reliability.md §8.2: the estimate averaged over roughness realisations on the
analytic limit state with a "roughness" variable (acceptance/reliability/analytic.py
RoughLinearLimitState: closed-form conditional and unconditional P), and the coverage of its
interval in a direct simulation of the two-level model (tests/test_reliability_average.py). No
vehicle run; about 20 s.

    .venv/bin/python studies/reliability_average_validation.py
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
from scipy.stats import norm

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from maglev_sym.acceptance.reliability.analytic import RoughLinearLimitState  # noqa: E402
from maglev_sym.acceptance.reliability.methods import estimate  # noqa: E402
from maglev_sym.acceptance.reliability.roughness_average import Conditional, averaged, combine  # noqa: E402
from maglev_sym.acceptance.reliability.secant import SecantLimitState  # noqa: E402


def analytic_rows(ls, counts=(1, 5, 20), budget=2000):
    rows = ["| method | R | P per passage | 95 % interval | runs | holds the unconditional P |", "|---|---|---|---|---|---|"]
    for method in ("importance", "subset"):
        for r_count in counts:
            def one(r, n):
                view = ls if r_count == 1 else Conditional(ls, n)
                return estimate(view, method, budget=budget, target=1e-3, seed=1 + r,
                                surrogate=SecantLimitState(view) if method == "importance" else None)
            e = averaged(one, range(1, r_count + 1))
            lo, hi = e.ci95_passage
            rows.append(f"| {method} | {r_count} | {e.p:.3g} | [{lo:.3g}, {hi:.3g}] | {e.runs} | "
                        f"{'yes' if lo <= ls.exact() <= hi else 'no'} |")
    return rows


def coverage_rows(cases, repetitions=4000, seed=5):
    rows = ["| c | delta | R | share of V between realisations | coverage | within-only coverage |", "|---|---|---|---|---|---|"]
    rng = np.random.default_rng(seed)
    for beta, c, delta, r in cases:
        exact = norm.sf(beta / math.sqrt(1 + c * c))
        p = norm.cdf(c * rng.standard_normal((repetitions, r)) - beta)
        ph = p * (1 + delta * rng.standard_normal((repetitions, r)))
        v = (ph * delta) ** 2
        out = [combine(ph[i], v[i]) for i in range(repetitions)]
        ci = np.array([o[2] for o in out])
        mean = np.array([o[0] for o in out])
        cover = np.mean((ci[:, 0] <= exact) & (exact <= ci[:, 1]))
        within = 1.959963984540054 * np.sqrt(v.sum(axis=1)) / r
        naive = np.mean(np.abs(mean - exact) <= within)
        share = float(p.var(ddof=1) / (p.var(ddof=1) + np.mean(v)))
        rows.append(f"| {c:g} | {delta:g} | {r} | {share:.2f} | {cover:.3f} | {naive:.3f} |")
    return rows


def main():
    ls = RoughLinearLimitState(beta=3.5, c=0.7)
    print(f"beta 3.5, c 0.7: unconditional P {ls.exact():.3g}, given realisation 1 {ls.conditional(1):.3g}")
    print("\n".join(analytic_rows(ls)))
    print()
    print("beta 3.0, 4000 repetitions:")
    print("\n".join(coverage_rows([(3.0, 0.0, 0.2, 5), (3.0, 0.05, 0.3, 5), (3.0, 0.3, 0.1, 3), (3.0, 0.3, 0.1, 10),
                                   (3.0, 0.7, 0.1, 10), (3.0, 0.7, 0.1, 40)])))


if __name__ == "__main__":
    main()
