"""A linear-Gaussian reliability (docs/allocation.md §3): each criterion's response is Gaussian
with a variance that is a sum of the tolerances' contributions,

    sigma^2 = sum_i (c_i tol_i)^2 + sigma_r^2,   sigma_dot^2 = sum_i (d_i tol_i)^2 + sigma_dot_r^2,

(c_i the response per unit tolerance, d_i its rate's, sigma_r the part no tolerance controls), and
P per km-passage is the expected number of exceedances of the distance b from the mean per km by
Rice's formula (Rice 1944, eq. 3.3-11),

    P = sides (1000 / V) (sigma_dot / (2 pi sigma)) exp(-b^2 / 2 sigma^2),

an upper bound of the probability and equal to it when exceedances are rare. A criterion judged on
several responses (each magnet, each side of a clearance) sums theirs (the union bound, again an
upper bound). It is exact, so its "upper 95 % bound" is the value itself. The linear-model
surrogate (linear_surrogate.py) and the tests' reduced cases are this form.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from .form_factors import deciding


@dataclass(frozen=True)
class GaussianResponse:
    b: float                 # m: mean to failure level
    sens: dict               # tolerance -> c_i (response per unit tolerance)
    residual: float          # m
    rate_sens: dict          # tolerance -> d_i [1/s]
    rate_residual: float     # m/s
    sides: int = 1           # 2 where both directions fail (a lateral clearance)

    def sigmas(self, tol: dict) -> tuple:
        s2 = sum((c * tol[n]) ** 2 for n, c in self.sens.items()) + self.residual**2
        r2 = sum((d * tol[n]) ** 2 for n, d in self.rate_sens.items()) + self.rate_residual**2
        return s2, r2

    def log_p(self, tol: dict, speed_kmh: float) -> float:
        s2, r2 = self.sigmas(tol)
        if s2 <= 0 or r2 <= 0:
            return -math.inf
        return (math.log(self.sides * 3600.0 / speed_kmh / (2 * math.pi)) + 0.5 * math.log(r2 / s2)
                - self.b**2 / (2 * s2))

    def log_gradient(self, tol: dict) -> dict:
        s2, r2 = self.sigmas(tol)
        out = {}
        for n in tol:
            a = (self.sens.get(n, 0.0) * tol[n]) ** 2
            out[n] = (self.rate_sens.get(n, 0.0) * tol[n]) ** 2 / r2 - a / s2 + self.b**2 * a / s2**2
        return out


class LinearGaussian:
    """Reliability (problem.py) of GaussianResponses: ``at(speed_kmh) -> {criterion: [GaussianResponse]}``."""

    def __init__(self, criteria, at, label: str):
        self.criteria, self.label, self._at, self._memo = tuple(criteria), label, at, {}

    def responses(self, speed_kmh: float) -> dict:
        if speed_kmh not in self._memo:
            self._memo[speed_kmh] = self._at(speed_kmh)
        return self._memo[speed_kmh]

    def _terms(self, tolerances, speed_kmh):
        return {c: [math.exp(r.log_p(tolerances, speed_kmh)) for r in rs]
                for c, rs in self.responses(speed_kmh).items()}

    def p_upper(self, tolerances, speed_kmh):
        return {c: sum(ps) for c, ps in self._terms(tolerances, speed_kmh).items()}

    def log_gradient(self, tolerances, speed_kmh):
        out = {}
        for c, ps in self._terms(tolerances, speed_kmh).items():
            total = sum(ps)
            grads = [r.log_gradient(tolerances) for r in self.responses(speed_kmh)[c]]
            out[c] = {n: sum(p * g[n] for p, g in zip(ps, grads)) / total if total > 0 else 0.0 for n in tolerances}
        return out

    def importance(self, tolerances, speed_kmh):
        """{criterion: form_factors.DesignPoint} of its deciding response (FORM is exact on this form)."""
        out = {c: deciding(rs, tolerances, speed_kmh, self.label) for c, rs in self.responses(speed_kmh).items()}
        return {c: d for c, d in out.items() if d is not None}


__all__ = ["GaussianResponse", "LinearGaussian"]
