"""Limit states with a known failure probability: the estimators' validation cases
(tests/test_reliability_estimators.py, studies/reliability_validation.py).

  linear     g = beta - a.u, |a| = 1                     P = Phi(-beta) exactly
  parabolic  g = beta - u_1 + kappa u_2^2                P = E[Phi(-(beta + kappa u_2^2))], by quadrature
             (curved at the design point (beta, 0): FORM is off there, the sampling methods are not;
             the second input adds no failure mode)
  rough      g = beta - a.u - c z_n, z_n the "roughness" of realisation n (one standard normal,
             numpy default_rng(n)), fixed per realisation as the reduced as-built model fixes it:
             P(fail | n) = Phi(c z_n - beta), P = E_n[P(fail | n)] = Phi(-beta / sqrt(1 + c^2))
             (a.u + c z is normal with variance 1 + c^2)
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["LinearLimitState", "ParabolicLimitState", "RoughLinearLimitState"]


class _OneCriterion:
    """The LimitState protocol's names of a limit state of one criterion ``g`` on inputs u0, u1, ..."""

    @property
    def criteria(self):
        return ["g"]

    def names(self, i):
        return f"u{i}"


@dataclass
class LinearLimitState(_OneCriterion):
    beta: float
    n_inputs: int = 2
    length_km: float = 1.0
    direction: tuple | None = None      # a (normalised here); None: all inputs alike

    def evaluate_block(self, U):
        a = np.ones(self.n_inputs) if self.direction is None else np.asarray(self.direction, dtype=float)
        a = a / np.linalg.norm(a)
        return (self.beta - U @ a).reshape(-1, 1)

    def exact(self) -> float:
        from scipy.stats import norm
        return float(norm.sf(self.beta))


@dataclass
class ParabolicLimitState(_OneCriterion):
    beta: float
    kappa: float = 0.1
    n_inputs: int = 2
    length_km: float = 1.0

    def evaluate_block(self, U):
        return (self.beta - U[:, 0] + self.kappa * U[:, 1] ** 2).reshape(-1, 1)

    def exact(self) -> float:
        from scipy.integrate import quad
        from scipy.stats import norm
        return float(quad(lambda x: norm.sf(self.beta + self.kappa * x * x) * norm.pdf(x), -12, 12,
                          epsabs=0, epsrel=1e-10)[0])


@dataclass
class RoughLinearLimitState(_OneCriterion):
    """The linear limit state shifted by a per-realisation "roughness" c z_n (module docstring):
    ``evaluate_block(U, realisations)`` as nonlinear.NonlinearLimitState's, default realisation
    ``realisation`` for every row."""
    beta: float
    c: float
    n_inputs: int = 2
    length_km: float = 1.0
    realisation: int = 1

    @staticmethod
    def roughness(n: int) -> float:
        return float(np.random.default_rng(n).standard_normal())

    def evaluate_block(self, U, realisations=None):
        U = np.atleast_2d(np.asarray(U, dtype=float))
        n = [self.realisation] * len(U) if realisations is None else list(realisations)
        z = np.array([self.roughness(k) for k in n])
        return (self.beta - U.sum(axis=1) / np.sqrt(self.n_inputs) - self.c * z).reshape(-1, 1)

    def conditional(self, n: int) -> float:
        from scipy.stats import norm
        return float(norm.cdf(self.c * self.roughness(n) - self.beta))

    def exact(self) -> float:
        from scipy.stats import norm
        return float(norm.sf(self.beta / np.sqrt(1.0 + self.c ** 2)))
