"""The nonlinear limit state (acceptance/reliability/nonlinear.py): u -> per-joint defects -> vehicle
runs on the batch engine -> margins, and the linear surrogate (linear_surrogate.py). Paper case 1 on
the bogie model, 1.5 s runs (2 runs). References: the uniform map T (2 Phi(u) - 1) against
scipy.stats.norm's quantile (the u of a given value); the effect of a defect on the margins against
the same run without it (u = 0); the surrogate's gap change against the nonlinear runs' difference
(the time-domain run of the full model, a second derivation of the same response)."""
import copy

import numpy as np
import pytest
from scipy.stats import norm

from conftest import CASE1_SHORT, spec_beside_case1
from maglev_sym.acceptance.reliability.criteria import default_criteria
from maglev_sym.acceptance.reliability.nonlinear import NonlinearLimitState, SpecDefects
from maglev_sym.acceptance.spec import load_spec
from maglev_sym.acceptance.draw import spec_groups

SPEC = (CASE1_SHORT + '[realisations]\ncount = 1\n'
        '[defects.joint_step]\nuniform = 0.003\ntransition = 0.25\n[defects.kink_lateral]\nnormal = 0.001\n'
        '[criteria]\nlateral_offset = 0.010\n')


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    d = tmp_path_factory.mktemp("rel")
    spec = load_spec(spec_beside_case1(d, SPEC, "s.toml"))
    g, where = spec_groups(spec)[0]
    return SpecDefects(spec, g, where), d


def test_inputs_are_the_joints_the_vehicle_passes(inputs):
    m, _ = inputs
    # start 20 m, 1.5 s at 30 km/h to 32.5 m: joints (25 m grid) within a span of that, 0 / 25 / 50 m
    assert [m.names(i) for i in range(m.n_inputs)] == [f"{d}[{j}] @ {s} m" for d in ("joint_step", "kink_lateral")
                                                      for j, s in enumerate((0, 25, 50))]
    assert m.length_km == pytest.approx(12.5e-3)
    u = np.array([norm.ppf((0.002 / 0.003 + 1) / 2), 0, 0, 1.5, 0, 0])
    v = m.values(u)
    assert v["joint_step"][:3] == pytest.approx([0.002, 0.0, 0.0]) and v["kink_lateral"][0] == pytest.approx(0.0015)
    assert m.run(u, 0).run_id == m.run(u.copy(), 1).run_id != m.run(np.zeros(6), 2).run_id


@pytest.fixture(scope="module")
def evaluated(inputs, engine, tmp_path_factory):
    m, _ = inputs
    runs = tmp_path_factory.mktemp("runs")
    ls = NonlinearLimitState(m, default_criteria(m.base_run.cfg), engine, runs)
    U = np.zeros((2, m.n_inputs))
    U[1, 1] = 3.0                                # a 2.99 mm joint step at 25 m, which the bogie crosses
    return ls, U, ls.evaluate_block(U), runs


def test_margins_of_runs_and_their_cache(inputs, evaluated):
    m, _ = inputs
    ls, U, M, runs = evaluated
    assert ls.criteria == ["contact", "let_go", "lateral_clearance", "coil_voltage"] and M.shape == (2, 4)
    assert np.all(M > 0) and M[1, 0] < M[0, 0] - 0.05 and M[1, 3] < M[0, 3]
    assert ls.worst["contact"][1] == pytest.approx(25.0, abs=3.0)      # the step's station
    files = sorted(p.name for p in runs.glob("*.h5"))
    assert len(files) == 2
    assert ls.evaluate_block(U) == pytest.approx(M) and sorted(p.name for p in runs.glob("*.h5")) == files


def test_linear_surrogate_against_the_nonlinear_runs(inputs, evaluated):
    """The step's gap change, surrogate (linear model, superposition) against the difference of the two
    nonlinear runs (with and without the step, the same roughness): peak within 15 % (measured 0.98
    against 0.92 mm); on y_0 of the u = 0 run the surrogate's contact margin is the run's at u = 0 and
    falls by as much as the runs' with the step within 20 %."""
    from maglev_sym.acceptance.reliability.linear_surrogate import LinearSurrogate
    from maglev_sym.store import read_run
    m, _ = inputs
    ls, U, M, runs = evaluated
    sur = LinearSurrogate(m, ls.crit)
    recs = [read_run(runs / f"{m.run(u, 0).run_id}.h5") for u in U]
    station = np.asarray(recs[0].magnets["station"]).mean(axis=1)
    dgap = np.asarray(recs[1].gaps["vertical"]) - np.asarray(recs[0].gaps["vertical"])
    y = sur.outputs_of(U)
    dlin = (y[1] - y[0])[sur.vertical]                          # (magnets, stations)
    inside = (sur.stations >= station[0]) & (sur.stations <= station[-1])
    peak_nl = np.abs(dgap).max()
    peak_lin = np.abs(dlin[:, inside]).max()
    assert peak_nl > 5e-4 and peak_lin == pytest.approx(peak_nl, rel=0.15)
    sur0 = LinearSurrogate(m, ls.crit, recs[0])
    S = sur0.evaluate_block(U)
    assert S[0, 0] == pytest.approx(M[0, 0], abs=2e-3) and S[0, 2] == pytest.approx(M[0, 2], abs=2e-3)
    assert S[0, 1] == pytest.approx(M[0, 1], abs=2e-3)                  # let_go, the gap's other side
    assert S[0, 0] - S[1, 0] == pytest.approx(M[0, 0] - M[1, 0], rel=0.2)
    # the worst case inside the tolerances bounds every u, e.g. the box's corners (|u| = 8); with the
    # spec's normal kink (unbounded) there is none
    assert sur0.worst_case("contact") is None and sur0.worst_case("coil_voltage") is None
    sur0.model = copy.copy(m)
    sur0.model.levels = dict(m.levels, kink_lateral=("uniform", 0.001, None))
    corners = np.sign(np.random.default_rng(1).standard_normal((16, m.n_inputs))) * 8.0
    for name in ["contact", "let_go", "lateral_clearance"]:
        j = ls.criteria.index(name)
        worst = sur0.worst_case(name)
        assert worst <= sur0.evaluate_block(corners)[:, j].min() + 1e-9 < 1.0


def test_a_realisation_moves_the_roughness_only(inputs):
    """The extremes' runs: realisation n is the spec's roughness seeds + n (batch/study.py), the defects
    those of u."""
    m, _ = inputs
    u = np.zeros(m.n_inputs)
    a, b = m.run(u, 0), m.run(u, 1, realisation=m.realisation + 1)
    assert a.run_id != b.run_id and b.params["seeds"] == m.realisation + 1
    ga = a.cfg.resolved["guideway"]["irregularities"]["girder"]
    gb = b.cfg.resolved["guideway"]["irregularities"]["girder"]
    assert ga["joint_step"] == gb["joint_step"]
