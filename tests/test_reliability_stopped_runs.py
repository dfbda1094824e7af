"""A stopped run charged to the criterion that explains its stop (acceptance/reliability/stopped_runs.py),
on hand-made runs whose every margin and window is worked out by hand from the gaps set here: a
max_gap stop fails let_go and censors contact's stop window (its earlier windows kept), a stop the
solver caused fails every criterion, a run that did not stop is judged on its data alone."""
import math
import types

import numpy as np
import pytest

from maglev_sym.acceptance.reliability.criteria import criteria_from_table, run_margins, run_series
from maglev_sym.acceptance.reliability.extremes import window_minima
from maglev_sym.acceptance.reliability.stopped_runs import CENSORED, FAILS, stop_outcomes

C0, SKID, MAX_GAP = 0.008, 0.002, 0.020
JOINTS, SPAN = np.array([0.0, 25.0, 50.0, 75.0]), 25.0


def cfg():
    return types.SimpleNamespace(magnet=types.SimpleNamespace(c0=C0),
                                 stop=types.SimpleNamespace(skid_clearance=SKID, lateral_limit=0.010,
                                                            max_gap_for=lambda c0: 2.5 * c0),
                                 run=types.SimpleNamespace(model="bogie"))


def record(last_gap):
    """A bogie run over stations 0-60 m (both magnets at the same station), every gap at c0 but 5 mm
    at 20 m (magnet 2), 4 mm at 55 m (magnet 2) and ``last_gap`` (magnet 1) at the last sample, 60 m."""
    station = np.arange(0.0, 61.0, 1.0)
    gap = np.full((station.size, 2), C0)
    gap[20, 1], gap[55, 1], gap[-1, 0] = 0.005, 0.004, last_gap
    return types.SimpleNamespace(time=station / 20.0, gaps={"vertical": gap, "lateral": np.zeros_like(gap)},
                                 magnets={"station": np.stack([station, station], axis=1),
                                          "current": np.full_like(gap, 30.0), "voltage": np.full_like(gap, 100.0)},
                                 bodies={})


def windows(rec, crit, ok):
    series = run_series(rec, crit)
    outcome = stop_outcomes(series, crit, ok, JOINTS, SPAN)
    return outcome, {n: window_minima(s.margin, s.station, JOINTS, SPAN, stop=outcome[n]) for n, s in series.items()}


def contact(gap):
    return (gap - SKID) / (C0 - SKID)


def test_a_max_gap_stop_fails_let_go_and_censors_contact():
    crit = criteria_from_table({}, cfg())
    rec = record(0.0205)                        # above stop.max_gap = 2.5 c0 = 20 mm: the magnet let go
    outcome, w = windows(rec, crit, ok=False)
    assert outcome["let_go"] is None and outcome["contact"] == CENSORED == outcome["lateral_clearance"]
    let_go = (MAX_GAP - 0.0205) / (MAX_GAP - C0)
    assert w["let_go"][2] == pytest.approx(let_go) and let_go < 0
    assert w["contact"][:2] == pytest.approx([1.0, contact(0.005)])      # the windows before the stop
    assert np.isnan(w["contact"][2]) and np.isnan(w["contact"][3])        # the stop window; none beyond
    m = run_margins(rec, crit, ok=False, joints=JOINTS, span=SPAN)
    assert m["let_go"] == pytest.approx((let_go, 60.0))
    assert m["contact"] == pytest.approx((contact(0.004), 55.0))           # its least margin up to the stop


def test_a_skid_stop_fails_contact_and_censors_let_go():
    crit = criteria_from_table({}, cfg())
    outcome, w = windows(record(0.0019), crit, ok=False)
    assert outcome["contact"] is None and outcome["let_go"] == CENSORED
    assert w["contact"][2] == pytest.approx(contact(0.0019)) and np.isnan(w["let_go"][2])
    assert w["let_go"][:2] == pytest.approx([1.0, 1.0])


def test_a_stop_no_criterion_explains_fails_them_all():
    """The solver gave up at 60 m with every margin still positive: the stop window and the run fail
    every criterion (-inf), the windows before the stop kept."""
    crit = criteria_from_table({}, cfg())
    rec = record(C0)
    outcome, w = windows(rec, crit, ok=False)
    assert set(outcome.values()) == {FAILS}
    for name in ("contact", "let_go", "lateral_clearance"):
        assert w[name][2] == -math.inf and np.isnan(w[name][3])
    assert w["contact"][:2] == pytest.approx([1.0, contact(0.005)])
    m = run_margins(rec, crit, ok=False, joints=JOINTS, span=SPAN)
    assert {n: v[0] for n, v in m.items()} == dict.fromkeys(m, -math.inf)


def test_a_run_that_did_not_stop_is_judged_on_its_data():
    crit = criteria_from_table({}, cfg())
    rec = record(0.0205)                       # the same data, status ok: nothing charged
    outcome, w = windows(rec, crit, ok=True)
    assert set(outcome.values()) == {None}
    assert w["contact"][2] == pytest.approx(contact(0.004))
    assert run_margins(rec, crit, ok=True)["contact"] == pytest.approx((contact(0.004), 55.0))


def test_only_a_failure_criterion_explains_a_stop():
    """let_go dropped from the criteria: the same max_gap stop is explained by none of them, so every
    criterion fails its stop window (as before the let-go criterion existed)."""
    crit = criteria_from_table({"let_go": False}, cfg())
    outcome, w = windows(record(0.0205), crit, ok=False)
    assert set(outcome.values()) == {FAILS} and w["contact"][2] == -math.inf


def test_without_joints_the_whole_run_is_the_stop_window():
    """run_margins without joint windows (as Monte Carlo on a short path): a violation anywhere in the
    run explains its stop."""
    crit = criteria_from_table({}, cfg())
    m = run_margins(record(0.0205), crit, ok=False)
    assert m["let_go"][0] < 0 and m["contact"][0] == pytest.approx(contact(0.004))
