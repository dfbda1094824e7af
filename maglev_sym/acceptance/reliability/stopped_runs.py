"""A run that stopped early, charged to the criterion that explains its stop (docs/reliability.md §1).

A run stops at the first output where a magnet's vertical gap is below stop.skid_clearance or above
stop.max_gap, or its lateral offset beyond stop.lateral_limit (vehicle/run.py gap_stop: that output is
the run's last), or where the solver gave up. The failure criteria whose margin is already <= 0 in
the stop window EXPLAIN the stop (let_go for a max_gap stop, contact for a skid stop,
lateral_clearance for a lateral one): they fail there on their own data. The other criteria did not
fail before the stop and cannot be judged after it: they are CENSORED. Their joint windows before the
stop are samples as any other; the stop window, cut short, is not one (NaN in
extremes.window_minima); their per-run margin (criteria.run_margins) is their least margin up to the
stop, since a run does not fail a criterion it never violated. So P(contact) is the chance that a gap
closes without a magnet letting go first (in that window, or in that run), P(let_go) the converse,
and the chance of touching the guideway (skids on the rail either way) is at most their sum.

When no failure criterion explains the stop (the solver gave up in a swing none of them reached),
every criterion FAILS the stop window and the run (margin -inf): a run that cannot be judged counts
as a failure, the conservative reading.

The stop window of a criterion: the samples of its series within half a span of the joint nearest
its last sample's station (the joint windows of extremes.window_minima), the last sample always
included; without joints, the whole run.
"""
from __future__ import annotations

import numpy as np

__all__ = ["CENSORED", "FAILS", "stop_joint", "stop_outcomes"]

FAILS, CENSORED = "fails", "censored"


def stop_joint(station: np.ndarray, joints: np.ndarray, span: float):
    """Index of the joint whose window holds the run's last sample (None: no sample, or in no window)."""
    if station.size == 0 or joints.size == 0:
        return None
    j = int(np.argmin(np.abs(joints - station[-1])))
    return j if abs(joints[j] - station[-1]) < span / 2 else None


def _violated(series, joints, span) -> bool:
    """True when the series' margin is <= 0 somewhere in its stop window (module docstring)."""
    m, st = np.asarray(series.margin, dtype=float), np.asarray(series.station, dtype=float)
    if m.size == 0:
        return False
    if joints is None:
        return bool(np.any(m <= 0.0))
    j = stop_joint(st, np.asarray(joints, dtype=float), span)
    window = np.zeros(m.size, dtype=bool) if j is None else np.abs(st - joints[j]) < span / 2
    window[-1] = True
    return bool(np.any(m[window] <= 0.0))


def stop_outcomes(series: dict, criteria, ok: bool, joints=None, span: float | None = None) -> dict:
    """Per criterion of one run what its stop does to it (module docstring): None (the run is ok, or
    the criterion explains the stop: its data stand), CENSORED or FAILS. ``series``: {name:
    criteria.MarginSeries}; ``criteria``: the Criterion objects (only failure criteria explain a stop);
    ``joints``, ``span``: the joint windows (None: the whole run is the stop window)."""
    if ok:
        return dict.fromkeys(series)
    failure = {c.name for c in criteria if c.failure}
    explains = {n for n, s in series.items() if n in failure and _violated(s, joints, span)}
    if not explains:
        return dict.fromkeys(series, FAILS)
    return {n: None if n in explains else CENSORED for n in series}
