"""Sensitivities and the tolerance budget at the allocated spec (docs/allocation.md §5).

Sensitivity: dP_upper / dlog(tol) per criterion and speed (the engine's LogGradient, else central
differences of log P_upper of step optimise.FD_STEP), and the FORM design point (beta, alpha^2 per
tolerance, form_factors.py): the nonlinear engine's where its estimate has one, else the
reliability's own (problem.Importance: the linear-Gaussian surrogate's, exact on it).

Budget, an RSS stack-up (docs/allocation.md §5): the criterion's variance budget is what its
tolerances may take before it reaches its target. With f* the largest factor all tolerances can be
scaled by together before the criterion fails (at any speed), the spec uses 1 / f*^2 of it, and
tolerance i the share (1 / f*^2) e_i / sum_j e_j of it, e_i = d log P_upper / d log tol_i at the
criterion's deciding speed (the one with the least margin). For a Gaussian response at distance b
from failure, sigma^2 = sum_i (c_i tol_i)^2 and P a function of b / sigma alone, this is the
mechanical stack-up's percent contribution (c_i tol_i)^2 / sigma_allowed^2 exactly; the shares sum
to the part used, 1 / f*^2 (<= 1 where the criterion passes), and 1 - 1 / f*^2 is spare. The budget
is of the allowed variance, alpha^2 of the present one: there share_i = used alpha_i^2 / (1 -
alpha_residual^2).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .form_factors import DesignPoint
from .optimise import FD_STEP, largest_passing
from .problem import Importance, LogGradient, Problem


def log_p_gradient(problem: Problem, values: dict, speed: float) -> dict:
    """{criterion: {tolerance: d log P_upper / d log tol}} at ``values``."""
    rel = problem.reliability
    if isinstance(rel, LogGradient):
        return {c: dict(g) for c, g in rel.log_gradient(values, speed).items()}
    out = {c: {} for c in rel.criteria}
    for n in problem.names:
        up, dn = dict(values), dict(values)
        up[n], dn[n] = values[n] * math.exp(FD_STEP), values[n] * math.exp(-FD_STEP)
        pu, pd = problem.p(up, speed), problem.p(dn, speed)
        for c in rel.criteria:
            out[c][n] = (math.log(max(pu[c], 1e-300)) - math.log(max(pd[c], 1e-300))) / (2 * FD_STEP)
    return out


def design_points(problem: Problem, values: dict, speed: float, engine: dict | None = None) -> dict:
    """{criterion: DesignPoint} at ``values``: ``engine``'s ({speed: {criterion: DesignPoint}},
    form_factors.of_report) where it has one, else the reliability's (problem.Importance)."""
    rel = problem.reliability
    own = dict(rel.importance(values, speed)) if isinstance(rel, Importance) else {}
    return {**own, **(engine or {}).get(float(speed), {})}


@dataclass
class Budget:
    criterion: str
    speed: float             # the deciding speed
    p_upper: float
    target: float
    factor: float            # f*
    shares: dict             # tolerance -> share of the variance budget
    design: DesignPoint | None = None    # at the deciding speed

    @property
    def used(self) -> float:
        return self.factor**-2

    @property
    def spare(self) -> float:
        return 1.0 - self.used


def budgets(problem: Problem, values: dict, engine: dict | None = None) -> list:
    """One Budget per criterion (module docstring); ``engine`` as design_points takes it."""
    m = problem.log_margins(values)
    out = []
    for c in problem.reliability.criteria:
        def passes(f):
            scaled = {n: x * f for n, x in values.items()}
            return min(problem.log_margins(scaled)[c, v] for v in problem.speeds) >= 0.0
        f = largest_passing(passes, 1e-4, 1e4)
        v = min(problem.speeds, key=lambda s: m[c, s])
        g = log_p_gradient(problem, values, v)[c]
        total = sum(g.values())
        used = f**-2
        shares = {n: used * g[n] / total if total > 0 else 0.0 for n in problem.names}
        out.append(Budget(c, v, problem.p(values, v)[c], problem.targets[c], f, shares,
                          design_points(problem, values, v, engine).get(c)))
    return out


def sensitivities(problem: Problem, values: dict, engine: dict | None = None) -> dict:
    """{speed: {criterion: {"dP_dlog": {tol: value}, "form": DesignPoint.as_dict() or None}}}."""
    out = {}
    for v in problem.speeds:
        p, g = problem.p(values, v), log_p_gradient(problem, values, v)
        d = design_points(problem, values, v, engine)
        out[v] = {c: {"dP_dlog": {n: p[c] * g[c][n] for n in problem.names},
                      "form": d[c].as_dict() if c in d else None} for c in problem.reliability.criteria}
    return out


__all__ = ["Budget", "budgets", "design_points", "log_p_gradient", "sensitivities"]
