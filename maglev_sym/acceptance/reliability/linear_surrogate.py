"""The linear model as a surrogate limit state of the per-joint defects (docs/reliability.md §4):
its FORM design point seeds importance sampling on the nonlinear runs (methods.py).

Linearised at the run's start (linear/state_space.py, the steady operating point of
vehicle/steady_running.py), the gap and lateral offset of every magnet respond to a rail-channel profile
f(s) as y(s_ref) = IFFT(H(Omega) F(Omega)) (linear/frf.py: H per rail channel, phase at the bogie
centre s_ref), on a grid of step ``h`` over the path padded by ``pad`` either side. Each input
(a defect at one joint or span, nonlinear.SpecDefects) at unit value is one profile: its smoothed
shape (guideway/defects.py) on its component, the component on the rail channels by
guideway/irregularity.py's COMPOSITION. By superposition the outputs of u are
y_0 + sum_i v_i(u_i) Y_i, v_i the defect value of u_i (SpecDefects.values), and the margins those of
criteria.py for contact, let_go and lateral_clearance (the others: 1, never failing).

y_0, the outputs at u = 0: the nonlinear run of u = 0 (``base``, a RunRecord: its gaps against the
bogie centre's station), which holds what the superposition leaves out (the random roughness, the
girders' sag, the fade-in, an arc's quasi-static offset and the nonlinearity of the response to
them); without it the operating point's values. Left out either way: the nonlinear coupling of the
defects' responses with each other and with y_0, which is what importance sampling on the nonlinear
runs corrects (the surrogate only places the design point).
"""
from __future__ import annotations

import numpy as np
from scipy.stats import norm

from ...guideway.defects import DEFECTS, Defect, SpanDefects
from ...guideway.irregularity import COMPOSITION, RAIL_CHANNELS
from .criteria import GAP_CRITERIA

__all__ = ["SUPPORTED", "LinearSurrogate"]

SUPPORTED = ("contact", "let_go", "lateral_clearance")
OUTPUTS = ("magnet_vertical:*", "magnet_lateral:*")


def _rail_weights(component: str) -> np.ndarray:
    return np.array([sum(w for c, w in COMPOSITION[ch] if c == component) for ch in RAIL_CHANNELS])


class LinearSurrogate:
    """LimitState of the linear model (module docstring) with the columns of ``criteria`` (Criterion)."""

    def __init__(self, inputs, criteria, base=None, h: float = 0.125, pad: float = 100.0, log=lambda *_: None):
        from ...linear.channels import vehicle_io
        from ...vehicle.steady_running import steady_operating_point
        from ...linear.frf import frequency_response
        from ...linear.spectral import _operating_values
        from ...linear.state_space import linearise
        from ...vehicle.setup import prepare
        self.model, self.crit = inputs, list(criteria)
        self.n_inputs, self.length_km = inputs.n_inputs, inputs.length_km
        self.criteria = [c.name for c in self.crit]
        cfg = inputs.base_run.cfg
        sim = prepare(cfg, log=log)
        op = steady_operating_point(sim, cfg)
        ss = linearise(op)
        io = vehicle_io(sim.model, op)
        n = 1 << int(np.ceil(np.log2((inputs.end - inputs.start + 2 * pad) / h)))
        s = inputs.start - pad + h * np.arange(n)
        k = np.arange(1, n // 2 + 1)
        fr = frequency_response(ss, io, list(RAIL_CHANNELS), list(OUTPUTS), n * h / k)
        H = np.concatenate([fr.H[:, :, :1], fr.H], axis=2)    # Omega = 0: the longest wavelength's gain
        self.outputs = fr.outputs
        self.mean = _operating_values(op, self.outputs)
        on_path = (s >= inputs.start) & (s <= inputs.end)
        Y = np.zeros((self.n_inputs, len(self.outputs), int(on_path.sum())))
        for i, (name, j, _) in enumerate(inputs.inputs):
            values = np.zeros(inputs.counts[name])
            values[j] = 1.0
            tr = inputs.levels[name][2] or inputs.default_transition
            shape = SpanDefects(inputs.grid, [Defect(name, values, tr)]).evaluate(s)
            F = np.fft.rfft(np.outer(_rail_weights(DEFECTS[name][0]), shape), axis=1)
            Y[i] = np.fft.irfft(np.einsum("ocw,cw->ow", H, F), n=n, axis=1)[:, on_path]
        self.stations = s[on_path]            # of the bogie centre
        self.Y = Y
        self.base = np.repeat(self.mean[:, None], self.stations.size, axis=1)
        if base is not None:
            self._from_run(base)
        self.vertical = np.array([o.startswith("magnet_vertical:") for o in self.outputs])
        log(f"linear surrogate: {self.n_inputs} inputs x {len(self.outputs)} outputs on {Y.shape[2]} stations")

    def _from_run(self, rec):
        """y_0 from the run of u = 0, on the stations the run covered (the others are dropped)."""
        st = np.asarray(rec.magnets["station"], dtype=float).mean(axis=1)
        keep = (self.stations >= st[0]) & (self.stations <= st[-1])
        self.stations, self.Y = self.stations[keep], self.Y[:, :, keep]
        names = list(rec.magnets["names"])
        rows = []
        for o in self.outputs:
            key, magnet = o.split(":", 1)
            series = np.asarray(rec.gaps["vertical" if key == "magnet_vertical" else "lateral"])[:, names.index(magnet)]
            rows.append(np.interp(self.stations, st, series))
        self.base = np.array(rows)

    def names(self, i: int) -> str:
        return self.model.names(i)

    def values(self, U) -> np.ndarray:
        """(m, n_inputs) defect values of the rows of U (SpecDefects.values' map, per input)."""
        U = np.atleast_2d(np.asarray(U, dtype=float))
        out = np.empty_like(U)
        for i, (name, _, _) in enumerate(self.model.inputs):
            dist, level, _ = self.model.levels[name]
            out[:, i] = level * (2 * norm.cdf(U[:, i]) - 1) if dist == "uniform" else level * U[:, i]
        return out

    def outputs_of(self, U) -> np.ndarray:
        """(m, n_outputs, n_stations) gaps and lateral offsets of the rows of U."""
        return self.base[None] + np.einsum("mi,ios->mos", self.values(U), self.Y)

    def worst_case(self, name: str) -> float | None:
        """The least margin of criterion ``name`` over every combination of defects inside their
        uniform tolerances (each v_i in [-T_i, T_i]: at every station the worst sign of each Y_i), by
        superposition on y_0; None when an input is normal (unbounded) or the criterion is not one of
        SUPPORTED."""
        if name not in SUPPORTED or any(self.model.levels[n][0] != "uniform" for n, _, _ in self.model.inputs):
            return None
        T = np.array([self.model.levels[n][1] for n, _, _ in self.model.inputs])
        spread = np.einsum("i,ios->os", T, np.abs(self.Y))
        c = next(c for c in self.crit if c.name == name)
        if name in GAP_CRITERIA:
            worst = (self.base - spread if name == "contact" else self.base + spread)[self.vertical]
            return float(((worst - c.threshold) / (c.params["c0"] - c.threshold)).min())
        return float(1.0 - (np.abs(self.base) + spread)[~self.vertical].max() / c.threshold)

    def evaluate_block(self, U) -> np.ndarray:
        y = self.outputs_of(U)
        out = np.ones((y.shape[0], len(self.crit)))
        for j, c in enumerate(self.crit):
            if c.name in GAP_CRITERIA:
                c0 = c.params["c0"]
                out[:, j] = ((y[:, self.vertical] - c.threshold) / (c0 - c.threshold)).min(axis=(1, 2))
            elif c.name == "lateral_clearance":
                out[:, j] = 1.0 - np.abs(y[:, ~self.vertical]).max(axis=(1, 2)) / c.threshold
        return out
