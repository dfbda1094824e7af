"""The allocation problem (docs/allocation.md §1): tolerances with bounds, their cost, and the
reliability constraint P_upper(tolerances, speed) <= target for every safety criterion at every
speed of the case.

``Reliability`` is what an engine must offer: the upper end of the 95 % interval of P per
km-passage of each safety criterion. A sampled engine must answer at a fixed set of seeds (common
random numbers), so that P_upper is a deterministic function of the tolerances and its finite
differences measure the tolerances, not the sampling. ``LogGradient`` (d log P_upper / d log tol)
and ``Importance`` (FORM alpha^2 per tolerance at the design point) are optional.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping, Protocol, runtime_checkable

from ...validation import ConfigError, check_real
from .cost import CostModel


@runtime_checkable
class Reliability(Protocol):
    criteria: tuple          # names of the safety criteria
    label: str               # what answers (shown in every output)

    def p_upper(self, tolerances: Mapping[str, float], speed_kmh: float) -> Mapping[str, float]:
        """{criterion: upper 95 % bound of P per km-passage}."""


@runtime_checkable
class LogGradient(Protocol):
    def log_gradient(self, tolerances: Mapping[str, float], speed_kmh: float) -> Mapping[str, Mapping[str, float]]:
        """{criterion: {tolerance: d log P_upper / d log tolerance}}."""


@runtime_checkable
class Importance(Protocol):
    def importance(self, tolerances: Mapping[str, float], speed_kmh: float) -> Mapping:
        """{criterion: form_factors.DesignPoint (beta, FORM alpha^2 per tolerance summed over the
        tolerance's inputs)} where there is a design point."""


@dataclass
class Problem:
    start: dict              # tolerance name -> starting value [m]
    bounds: dict             # name -> (low, high) [m]
    cost: CostModel
    reliability: Reliability
    targets: dict            # criterion -> target P per km-passage
    speeds: tuple            # km/h
    evaluations: int = 0
    _cache: dict = field(default_factory=dict, repr=False)

    def __post_init__(self):
        for c in self.reliability.criteria:
            check_real(self.targets.get(c, float("nan")), f"allocation.targets.{c}", 0.0, 1.0,
                       lo_open=True, hi_open=True)
        for n, (lo, hi) in self.bounds.items():
            check_real(lo, f"allocation.bounds.{n}[0]", 0.0, None, lo_open=True, unit="m")
            check_real(hi, f"allocation.bounds.{n}[1]", lo, None, lo_open=True, unit="m")
        if not self.speeds:
            raise ConfigError("cases.speeds_kmh", "needs at least one speed")

    @property
    def names(self) -> list:
        return list(self.start)

    def p(self, values: dict, speed: float) -> dict:
        """P_upper per criterion, memoised on the tolerances (an engine's runs are the expensive part)."""
        key = (tuple(round(math.log(values[n]), 12) for n in self.names), speed)
        if key not in self._cache:
            self.evaluations += 1
            self._cache[key] = dict(self.reliability.p_upper(values, speed))
        return self._cache[key]

    def forget(self) -> None:
        """Drop the memoised answers (the reliability changed: a corrected surrogate)."""
        self._cache.clear()

    def log_margins(self, values: dict, speeds=None) -> dict:
        """{(criterion, speed): log(target / P_upper)}: >= 0 where the criterion passes (at the case's
        speeds unless ``speeds`` are given)."""
        out = {}
        for v in self.speeds if speeds is None else speeds:
            p = self.p(values, v)
            for c in self.reliability.criteria:
                out[c, v] = math.log(self.targets[c]) - math.log(max(p[c], 1e-300))
        return out

    def passes(self, values: dict, speeds=None) -> bool:
        return min(self.log_margins(values, speeds).values()) >= 0.0

    def clipped(self, values: dict) -> dict:
        return {n: min(max(values[n], self.bounds[n][0]), self.bounds[n][1]) for n in self.names}


__all__ = ["Importance", "LogGradient", "Problem", "Reliability"]
