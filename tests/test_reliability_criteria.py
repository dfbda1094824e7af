"""Criteria by kind (acceptance/reliability/criteria.py) on a hand-made run record: each margin against
its formula evaluated by hand, the seat transfer against the rigid-body relation a_r = a + alpha x r
(+ w x (w x r)), a configured threshold reaching the margin, bad input refused with the field named."""
import math
import types

import numpy as np
import pytest

from maglev_sym.acceptance.reliability.criteria import criteria_from_table, default_criteria, run_margins
from maglev_sym.validation import ConfigError

G = 9.81


def cfg(model="car"):
    return types.SimpleNamespace(magnet=types.SimpleNamespace(c0=0.008),
                                 stop=types.SimpleNamespace(skid_clearance=0.002, lateral_limit=0.010,
                                                            max_gap_for=lambda c0: 2.5 * c0),
                                 run=types.SimpleNamespace(model=model),
                                 vehicle=types.SimpleNamespace(car_box=(13.5, 2.85, 3.5)))


def record(alpha=0.0):
    t = np.linspace(0.0, 1.0, 101)
    gap = np.full((t.size, 2), 0.008)
    gap[50, 1] = 0.005                      # worst vertical gap 5 mm at t = 0.5 on magnet 2
    gap[60, 0] = 0.011                      # widest 11 mm at t = 0.6 on magnet 1
    lat = np.zeros((t.size, 2))
    lat[20, 0] = -0.004                     # worst lateral offset 4 mm
    station = np.stack([10 * t, 10 * t + 1.0], axis=1)
    current = np.full((t.size, 2), 30.0)
    current[70, 0] = 40.0
    voltage = np.full((t.size, 2), 100.0)
    voltage[30, 1] = -250.0
    f = np.tile([0.0, 0.0, G], (t.size, 1))
    w = np.zeros((t.size, 3))
    w[:, 2] = alpha * t                     # yaw rate growing at alpha rad/s^2
    bodies = {"car": {"specific_force": f, "angular_velocity": w}}
    return types.SimpleNamespace(time=t, gaps={"vertical": gap, "lateral": lat},
                                 magnets={"station": station, "current": current, "voltage": voltage}, bodies=bodies)


def test_margins_by_hand():
    crit = criteria_from_table({"levitation_margin": {"threshold": 0.2, "current_limit": 60.0},
                                "coil_current": 50.0, "ride_vertical": 1.0}, cfg())
    m = run_margins(record(), crit, ok=True)
    assert {c.name: c.kind for c in crit} == {"contact": "safety", "let_go": "safety", "lateral_clearance": "safety",
                                             "coil_voltage": "headroom", "ride_lateral": "service",
                                             "levitation_margin": "service", "coil_current": "headroom",
                                             "ride_vertical": "service"}
    assert m["contact"] == pytest.approx(((0.005 - 0.002) / (0.008 - 0.002), 6.0))     # magnet 2 at t 0.5
    assert m["let_go"] == pytest.approx(((0.020 - 0.011) / (0.020 - 0.008), 6.0))    # magnet 1 at t 0.6
    assert m["lateral_clearance"] == pytest.approx((1 - 0.004 / 0.010, 2.0))
    assert m["levitation_margin"][0] == pytest.approx((60 / 40) ** 2 - 1 - 0.2)
    assert m["coil_voltage"][0] == pytest.approx(1 - 250 / 500)
    assert m["coil_current"][0] == pytest.approx(1 - 40 / 50)
    assert m["ride_lateral"][0] == pytest.approx(1.0)
    assert not [c for c in crit if c.kind == "headroom" and c.failure]


def test_seat_transfer_is_rigid_body():
    """f_y at a seat x = alpha x for a yaw acceleration alpha (the w x (w x r) term is along x)."""
    crit = criteria_from_table({"ride_lateral": 1.5}, cfg())
    m, _ = run_margins(record(alpha=0.2), crit, ok=True)["ride_lateral"]
    assert m == pytest.approx(1 - 0.2 * 0.4 * 13.5 / 1.5, rel=1e-9)


def test_configured_threshold_reaches_margin_and_failed_run():
    a = run_margins(record(), criteria_from_table({}, cfg()), ok=True)["contact"][0]
    b = run_margins(record(), criteria_from_table({"contact": 0.003}, cfg()), ok=True)["contact"][0]
    assert (a, b) == pytest.approx(((0.005 - 0.002) / 0.006, (0.005 - 0.003) / 0.005))
    assert run_margins(record(), criteria_from_table({}, cfg()), ok=False)["contact"][0] == -math.inf
    lg = run_margins(record(), criteria_from_table({"let_go": 0.015}, cfg()), ok=True)["let_go"][0]
    assert lg == pytest.approx((0.015 - 0.011) / (0.015 - 0.008))     # by hand, the widest gap 11 mm


@pytest.mark.parametrize("table,field", [({"contact": 0.009}, "reliability.criteria.contact.threshold"),
                                         ({"levitation_margin": {"threshold": 0.1}},
                                          "reliability.criteria.levitation_margin.current_limit"),
                                         ({"sperling": 2.5}, "reliability.criteria.sperling"),
                                         ({"lateral_clearance": -1.0}, "reliability.criteria.lateral_clearance.threshold"),
                                         ({"let_go": 0.008}, "reliability.criteria.let_go.threshold"),
                                         ({"let_go": 0.2}, "reliability.criteria.let_go.threshold")])
def test_bad_criteria_name_the_field(table, field):
    with pytest.raises(ConfigError) as e:
        criteria_from_table(table, cfg())
    assert str(e.value).startswith(field + ":") and "\n" not in str(e.value)


def test_ride_needs_the_car():
    assert "ride_lateral" not in [c.name for c in default_criteria(cfg("bogie"))]
    with pytest.raises(ConfigError, match="reliability.criteria.ride_lateral"):
        criteria_from_table({"ride_lateral": 1.5}, cfg("bogie"))


@pytest.mark.parametrize("name,table", [("contact", {}), ("let_go", {}), ("lateral_clearance", {}), ("coil_voltage", {}),
                                        ("levitation_margin", {"levitation_margin": {"threshold": 0.2,
                                                                                     "current_limit": 60.0}})])
def test_threshold_at_moves_the_limit_to_the_margin(name, table):
    """threshold_at(q): with that threshold the run's margin is 0 where it was q (the report's P against
    threshold reads margins as thresholds)."""
    crit = {c.name: c for c in criteria_from_table(table, cfg())}
    c = crit[name]
    q = run_margins(record(), [c], ok=True)[name][0]
    moved = type(c)(c.name, c.kind, c.threshold_at(q), c.unit, c.source, c.failure, c.params)
    assert run_margins(record(), [moved], ok=True)[name][0] == pytest.approx(0.0, abs=1e-12)


def test_window_minima_by_hand():
    from maglev_sym.acceptance.reliability.extremes import window_minima
    station = np.arange(0.0, 100.0, 1.0)
    margin = np.ones_like(station)
    margin[[10, 30, 74]] = [0.5, 0.2, -0.1]
    out = window_minima(margin, station, np.array([0.0, 25.0, 50.0, 75.0, 200.0]), 25.0)
    assert out[:4] == pytest.approx([0.5, 0.2, 1.0, -0.1]) and np.isnan(out[4])
