"""Acceptance criteria by kind, as engineers state them (docs/reliability.md §1).

A criterion maps one run's time series (store/schema.py: gaps/, magnets/, bodies/) to a margin
series m(t) with the station where it occurs; the run's margin is min_t m(t) and a run fails the
criterion when it is <= 0. Every margin is 1 at a perfect state (or the fraction of the limit left),
so the estimators see one sign convention:

  contact              safety    (min c - c_skid) / (c0 - c_skid)       c vertical gap of each magnet
  let_go               safety    (g_max - max c) / (g_max - c0)         g_max the force model's range
  lateral_clearance    safety    1 - max |d| / d_lim                    d lateral offset of each magnet
  levitation_margin    service   min (i_lim / i)^2 - 1 - r              force the magnet can still add
                                                                        at its current limit, per unit of
                                                                        its present lift (F ~ i^2 at a
                                                                        given gap, docs/theory.md §5.1)
  ride_lateral         service   1 - max |f_y| / a_lim                  car-body specific force at the
  ride_vertical        service   1 - max |f_z - g| / a_lim              seats (rigid-body transfer)
  coil_voltage         headroom  1 - max |v| / v_lim
  coil_current         headroom  1 - max |i| / i_lim

Seats: a point r (body frame) of the car body reads f_r = f_ref + alpha x r + w x (w x r), w the
body-frame angular velocity, alpha its time derivative (the body-frame derivative of a body-frame
vector differs from the inertial one by w x w = 0). A run that stopped early is charged to the
criterion that explains its stop, the others censored; a stop nothing explains (the solver gave up)
fails every criterion (stopped_runs.py).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ...constants import G
from ...validation import ConfigError, check_real, table
from .stopped_runs import FAILS, stop_outcomes

__all__ = ["KINDS", "Criterion", "MarginSeries", "criteria_from_table", "default_criteria", "judged", "run_margins",
           "run_series", "series_of"]

KINDS = ("safety", "service", "headroom")
# name -> (kind, unit, what the threshold is)
QUANTITIES = {
    "contact": ("safety", "m", "skid clearance: vertical gap below it touches the guideway"),
    "let_go": ("safety", "m", "the force model's range: a vertical gap above it lets go, the vehicle lands on its skids"),
    "lateral_clearance": ("safety", "m", "guidance clearance: lateral offset beyond it touches"),
    "levitation_margin": ("service", "1", "force reserve the magnet must keep at its current limit"),
    "ride_lateral": ("service", "m/s^2", "peak lateral acceleration at the seats"),
    "ride_vertical": ("service", "m/s^2", "peak vertical acceleration at the seats"),
    "coil_voltage": ("headroom", "V", "coil voltage against the supply"),
    "coil_current": ("headroom", "A", "coil current against its thermal rating"),
}
GAP_CRITERIA = ("contact", "let_go")     # margins (c - thr) / (c0 - thr) of the vertical gap, either side
RIDE_LATERAL = 1.5          # m/s^2: unbalanced lateral acceleration limit (REFERENCE §10, German maglev rules)
SEAT_FRACTION = 0.4         # seats at x = -0.4, 0, +0.4 car lengths: front, centre, rear rows


@dataclass(frozen=True)
class Criterion:
    """One acceptance criterion: ``threshold`` in ``unit``; ``source`` says where the value comes from;
    ``failure``: counted as a failure (headroom criteria only when the user asks)."""
    name: str
    kind: str
    threshold: float
    unit: str
    source: str
    failure: bool = True
    params: dict = field(default_factory=dict)    # current_limit (A), seats_x (m), c0 (m)

    def threshold_at(self, q: float) -> float:
        """The threshold at which this criterion's margin would be 0 where it is q now (each margin is
        affine in its threshold's effect: the P-against-threshold curve of the report)."""
        if self.name in GAP_CRITERIA:
            return self.threshold + q * (self.params["c0"] - self.threshold)
        if self.name == "levitation_margin":
            return self.threshold + q
        return (1.0 - q) * self.threshold


@dataclass
class MarginSeries:
    """m(t) of one criterion (min over magnets or seats) and the station where the minimum sits."""
    margin: np.ndarray
    station: np.ndarray

    @property
    def worst(self) -> tuple:
        if self.margin.size == 0:
            return -math.inf, None
        i = int(np.argmin(self.margin))
        return float(self.margin[i]), float(self.station[i])


def _columnwise(m: np.ndarray, st: np.ndarray) -> MarginSeries:
    """Per time the worst column (magnet) of m and that magnet's station."""
    if m.ndim == 1:
        return MarginSeries(m, st if st.ndim == 1 else st.mean(axis=1))
    j = np.argmin(m, axis=1)
    rows = np.arange(m.shape[0])
    return MarginSeries(m[rows, j], st[rows, j])


def _seat_forces(body: dict, time: np.ndarray, seats_x) -> np.ndarray:
    """(n_t, n_seats, 3) specific force at the seats (module docstring), body frame."""
    f = np.asarray(body["specific_force"], dtype=float)
    w = np.asarray(body["angular_velocity"], dtype=float)
    alpha = np.gradient(w, time, axis=0) if time.size > 1 else np.zeros_like(w)
    out = []
    for x in seats_x:
        r = np.array([x, 0.0, 0.0])
        out.append(f + np.cross(alpha, r) + np.cross(w, np.cross(w, np.broadcast_to(r, w.shape))))
    return np.stack(out, axis=1)


def series_of(c: Criterion, rec, ref_station: np.ndarray) -> MarginSeries:
    """The margin series of criterion ``c`` on a RunRecord (module docstring table)."""
    st = np.asarray(rec.magnets["station"], dtype=float)
    if c.name in GAP_CRITERIA:
        # one formula for both sides: (c - thr) / (c0 - thr) is (g_max - c) / (g_max - c0) for let_go
        gap = np.asarray(rec.gaps["vertical"], dtype=float)
        c0 = c.params["c0"]
        return _columnwise((gap - c.threshold) / (c0 - c.threshold), st)
    if c.name == "lateral_clearance":
        return _columnwise(1.0 - np.abs(np.asarray(rec.gaps["lateral"], dtype=float)) / c.threshold, st)
    if c.name == "levitation_margin":
        i = np.abs(np.asarray(rec.magnets["current"], dtype=float))
        reserve = (c.params["current_limit"] / np.maximum(i, 1e-9)) ** 2 - 1.0
        return _columnwise(reserve - c.threshold, st)
    if c.name in ("coil_voltage", "coil_current"):
        a = np.abs(np.asarray(rec.magnets["voltage" if c.name == "coil_voltage" else "current"], dtype=float))
        return _columnwise(1.0 - a / c.threshold, st)
    from ...report.summary import car_body_name
    car = car_body_name(rec.bodies)
    if car is None:
        raise ConfigError(f"reliability.criteria.{c.name}", "needs a car body in the run (run.model = \"car\")")
    f = _seat_forces(rec.bodies[car], np.asarray(rec.time, dtype=float), c.params["seats_x"])
    a = np.abs(f[..., 1]) if c.name == "ride_lateral" else np.abs(f[..., 2] - G)
    return _columnwise(1.0 - a / c.threshold, np.repeat(ref_station[:, None], a.shape[1], axis=1))


def run_series(rec, criteria) -> dict:
    """{name: MarginSeries} of one run."""
    st = np.asarray(rec.magnets["station"], dtype=float)
    ref = st.mean(axis=1) if st.ndim == 2 else st
    return {c.name: series_of(c, rec, ref) for c in criteria}


def judged(series: MarginSeries, outcome) -> tuple:
    """(margin, station) of a run's series: its worst; -inf where the run's stop FAILS the criterion
    (``outcome``: stopped_runs.stop_outcomes'), a censored criterion keeping its worst up to the stop."""
    m, s = series.worst
    return (-math.inf, s) if outcome == FAILS and m > 0.0 else (m, s)


def run_margins(rec, criteria, ok: bool, joints=None, span: float | None = None) -> dict:
    """{name: (margin, station)} of one run (judged; ``joints``, ``span``: the joint windows that
    place its stop, stopped_runs.stop_outcomes)."""
    series = run_series(rec, criteria)
    outcome = stop_outcomes(series, criteria, ok, joints, span)
    return {k: judged(v, outcome[k]) for k, v in series.items()}


def default_criteria(cfg) -> list:
    """The criteria every run can be judged by without user input: the safety criteria at the run's
    own stop limits (let_go at its stop.max_gap: the force model's range), the lateral ride limit
    when the run has a car body, the coil voltage headroom at the supply voltage."""
    from ...settings import StopLimits
    from ..spec import DEFAULT_VOLTAGE
    from ...magnet.control import SAT_KNEE
    c0 = cfg.magnet.c0
    out = [Criterion("contact", "safety", cfg.stop.skid_clearance, "m", "stop.skid_clearance (docs/theory.md §6)",
                     params={"c0": c0}),
           Criterion("let_go", "safety", cfg.stop.max_gap_for(c0), "m",
                     "stop.max_gap (default 2.5 magnet.c0: the gap range of the force model, settings.StopLimits; "
                     "past it the magnet lets go and the vehicle lands on its skids)", params={"c0": c0}),
           Criterion("lateral_clearance", "safety", StopLimits.lateral_limit, "m",
                     "the paper's 10 mm guidance clearance (settings.StopLimits; a run's own stop.lateral_limit "
                     "may be the force model's validity instead, 20 mm in paper case 2)"),
           Criterion("coil_voltage", "headroom", DEFAULT_VOLTAGE / float(SAT_KNEE), "V",
                     "the supply v_max (magnet/control.py Gains)", failure=False)]
    if cfg.run.model == "car":
        out.append(_ride("ride_lateral", RIDE_LATERAL, cfg, "REFERENCE §10: German maglev regulations, 1.5 m/s^2"))
    return out


def _ride(name, limit, cfg, source) -> Criterion:
    length = cfg.vehicle.car_box[0]
    seats = (-SEAT_FRACTION * length, 0.0, SEAT_FRACTION * length)
    return Criterion(name, "service", limit, "m/s^2", source, params={"seats_x": seats})


def criteria_from_table(d: dict | None, cfg, path: str = "reliability.criteria") -> list:
    """The criteria of a spec's [reliability.criteria] table over the defaults (default_criteria):
    ``name = threshold`` or ``name = {threshold, failure, current_limit}``; ``false`` drops one."""
    d = {} if d is None else d
    table(d, path, dict.fromkeys(QUANTITIES, False))
    out = {c.name: c for c in default_criteria(cfg)}
    for name, v in d.items():
        p = f"{path}.{name}"
        if v is False:
            out.pop(name, None)
            continue
        t = v if isinstance(v, dict) else {"threshold": v}
        table(t, p, {"threshold": name != "levitation_margin", "failure": False, "current_limit": False})
        kind, unit, _ = QUANTITIES[name]
        hi = {"m": 0.1, "1": 10.0, "m/s^2": 50.0, "V": 1e5, "A": 1e4}[unit]
        thr = check_real(t.get("threshold", 0.0), f"{p}.threshold", 0.0, hi, lo_open=name != "levitation_margin",
                         unit=unit)
        failure = t.get("failure", kind != "headroom")
        if not isinstance(failure, bool):
            raise ConfigError(f"{p}.failure", f"must be true or false, got {failure!r}")
        params = {}
        if name == "contact":
            if thr >= cfg.magnet.c0:
                raise ConfigError(f"{p}.threshold", f"{thr:g} m must be below the nominal gap magnet.c0 = "
                                                    f"{cfg.magnet.c0:g} m")
            params["c0"] = cfg.magnet.c0
        if name == "let_go":
            if thr <= cfg.magnet.c0:
                raise ConfigError(f"{p}.threshold", f"{thr:g} m must be above the nominal gap magnet.c0 = "
                                                    f"{cfg.magnet.c0:g} m (allowed range (c0, 0.1] m)")
            params["c0"] = cfg.magnet.c0
        if name == "levitation_margin":
            if "current_limit" not in t:
                raise ConfigError(f"{p}.current_limit", "is required: the coil's current limit [A] (the model "
                                                        "has none of its own); allowed range (0, 10000] A")
            params["current_limit"] = check_real(t["current_limit"], f"{p}.current_limit", 0.0, 1e4,
                                                 lo_open=True, unit="A")
        if name.startswith("ride_"):
            if cfg.run.model != "car":
                raise ConfigError(p, "ride at the seats needs the full car (run.model = \"car\")")
            params = _ride(name, thr, cfg, "").params
        out[name] = Criterion(name, kind, thr, unit, "the spec's [reliability.criteria]", failure, params)
    return list(out.values())
