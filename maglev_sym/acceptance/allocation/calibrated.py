"""The surrogate corrected to the nonlinear engine (docs/allocation.md §4.2): per criterion and speed a
scale s on the response's spread, constant in the tolerances,

    P(tol, v) = P_surrogate(s(c, v) tol, v),   s such that P_surrogate(s tol_j, v) = P_nonlinear_upper(tol_j, v)

at the last tolerances tol_j the nonlinear engine evaluated. The surrogate's sigma is a sum of
(c_i tol_i)^2 (gaussian.py), so scaling every tolerance by s scales its sigma and its rate's by s:
the correction says "the nonlinear vehicle spreads s times what the linear one does" (the force
law's nonlinearity, the design camber, thermal bow and curve entry the surrogate leaves out,
§3.2). At tol_j the corrected surrogate is the engine; around it, it keeps the engine's reliability
index. A factor on P instead (log P + log k) would keep the surrogate's: where the surrogate puts a
criterion at 1e-100 and the engine at 1e-2, a 1 % tightening moves the surrogate's P by decades
and the engine's hardly at all, and the loop would not converge (it did not: contact on case 2).

A single scale corrects how far a criterion is from failing, not which tolerance drives it (the
engine charges case 2's contact to the vertical support and joint items, the surrogate to profile
roughness). So from the second relevant evaluation on, a secant term makes the corrected surrogate
match the engine at the previous evaluated point too:

    log P(tol) = log P_surrogate(s tol) + w . (log tol - log tol_j),
    w = m d / |d|^2,   d = log tol_prev - log tol_j,   m = log P_nl(tol_prev) - log P_surrogate(s tol_prev)

(a Broyden rank-one update of the gradient along the step: where the engine rose more than the
surrogate along it, moving further that way costs more). At tol_j the term vanishes, so the
corrected surrogate is still the engine there.

s is bisected in log on [SCALES]; an engine answer beyond what the surrogate reaches there takes the
end. A criterion that both answer is far below its target (below RELEVANT x target) keeps its scale:
there neither number says anything about where the criterion would bind. A speed the engine did
not run takes the scale of the nearest speed it ran (the speed bands, unless engine_bands.py ran them).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

RELEVANT = 1e-3
SCALES = (1e-2, 1e2)
BISECTIONS = 40
TINY = 1e-300


@dataclass
class Correction:
    """One criterion's correction at one speed: the scale s, and the secant term w . (log tol - anchor)."""
    scale: float = 1.0
    anchor: dict = field(default_factory=dict)     # tolerance -> log tol_j
    w: dict = field(default_factory=dict)          # tolerance -> d log P / d log tol added
    last: tuple | None = None                      # (tolerances, P_nonlinear_upper) of the last relevant evaluation

    def linear(self, tolerances) -> float:
        return sum(w * (math.log(tolerances[n]) - self.anchor[n]) for n, w in self.w.items())


class Calibrated:
    """Reliability (problem.py) of a LinearGaussian surrogate with the corrections of the module docstring."""

    def __init__(self, surrogate, label: str):
        self.surrogate, self.criteria, self.label = surrogate, tuple(surrogate.criteria), label
        self.corrections = {}          # (criterion, speed) -> Correction

    def source(self, criterion: str, speed_kmh: float) -> float | None:
        """The speed whose correction ``criterion`` takes at ``speed_kmh`` (the nearest the engine
        ran; None: uncorrected)."""
        ran = [v for c, v in self.corrections if c == criterion]
        return min(ran, key=lambda s: (abs(s - speed_kmh), -s)) if ran else None

    def correction(self, criterion: str, speed_kmh: float) -> Correction:
        at = self.source(criterion, speed_kmh)
        return Correction() if at is None else self.corrections[criterion, at]

    def scale(self, criterion: str, speed_kmh: float) -> float:
        return self.correction(criterion, speed_kmh).scale

    def _log_p(self, criterion: str, tolerances, speed_kmh: float, s: float) -> float:
        p = self.surrogate.p_upper({n: s * x for n, x in tolerances.items()}, speed_kmh)[criterion]
        return math.log(max(p, TINY))

    def _solve(self, criterion: str, tolerances, speed_kmh: float, p_target: float) -> float:
        a, b = (math.log(x) for x in SCALES)
        want = math.log(max(p_target, TINY))
        for _ in range(BISECTIONS):
            m = 0.5 * (a + b)
            a, b = (m, b) if self._log_p(criterion, tolerances, speed_kmh, math.exp(m)) < want else (a, m)
        return math.exp(0.5 * (a + b))

    def update(self, values: dict, p_nonlinear: dict, targets: dict) -> dict:
        """New corrections from the engine's {speed: {criterion: P_upper}} at ``values``; returns the
        scales and the secant terms' norms."""
        for v, per in p_nonlinear.items():
            for c in self.criteria:
                if c not in per or max(per[c], self.p_upper(values, v)[c]) < RELEVANT * targets[c]:
                    continue
                old = self.corrections.get((c, v), Correction())
                new = Correction(self._solve(c, values, v, per[c]), {n: math.log(x) for n, x in values.items()},
                                 {}, (dict(values), per[c]))
                if old.last is not None and old.last[1] >= RELEVANT * targets[c]:
                    prev, p_prev = old.last
                    d = {n: math.log(prev[n]) - new.anchor[n] for n in values}
                    dd = sum(x * x for x in d.values())
                    if dd > 0:
                        miss = math.log(max(p_prev, TINY)) - self._log_p(c, prev, v, new.scale)
                        new.w = {n: miss * x / dd for n, x in d.items()}
                self.corrections[c, v] = new
        out = {}
        for (c, v), k in self.corrections.items():
            out[f"{c} @ {v:g}"] = k.scale
            if k.w:
                out[f"{c} @ {v:g} secant"] = math.sqrt(sum(x * x for x in k.w.values()))
        return out

    def p_upper(self, tolerances, speed_kmh):
        out = {}
        for c in self.criteria:
            k = self.correction(c, speed_kmh)
            out[c] = math.exp(min(self._log_p(c, tolerances, speed_kmh, k.scale) + k.linear(tolerances), 690.0))
        return out

    def log_gradient(self, tolerances, speed_kmh):
        """d log P / d log tol of the corrected surrogate: the surrogate's at s tol, plus the secant's w."""
        out = {}
        for c in self.criteria:
            k = self.correction(c, speed_kmh)
            g = self.surrogate.log_gradient({n: k.scale * x for n, x in tolerances.items()}, speed_kmh)[c]
            out[c] = {n: g[n] + k.w.get(n, 0.0) for n in g}
        return out

    def at(self, values: dict) -> "Calibrated":
        """The corrections re-solved at ``values`` as a scale alone: the same P_upper there (the engine's,
        where it evaluated them), the secant term dropped. The secant corrects log P along the loop's
        last step; as a gradient it is one vector along that step, of either sign, and in a stack-up it
        gives every tolerance about the same share, some negative. Around ``values`` the result is a
        Gaussian stack-up again (budget.py, curves.py)."""
        out = Calibrated(self.surrogate, self.label)
        p = {v: self.p_upper(values, v) for v in {v for _, v in self.corrections}}
        for (c, v), k in self.corrections.items():
            s = out._solve(c, values, v, p[v][c]) if k.w else k.scale
            out.corrections[c, v] = Correction(s, {n: math.log(x) for n, x in values.items()}, {}, k.last)
        return out

    def importance(self, tolerances, speed_kmh):
        """The surrogate's design points at s tol (docs/allocation.md §5: the secant term is a
        correction of log P, not of the limit state, and is not in them)."""
        out = {c: self.surrogate.importance({n: self.scale(c, speed_kmh) * x for n, x in tolerances.items()},
                                            speed_kmh).get(c) for c in self.criteria}
        return {c: d for c, d in out.items() if d is not None}


__all__ = ["Calibrated", "RELEVANT"]
