"""Per-joint extremes by joint class (acceptance/reliability/extremes.py, docs/reliability.md §2.5).

Synthetic routes of two joint populations with known tails: per-joint peaks r drawn from Gumbel
laws (numpy, seeded), fitted with the Gumbel family on blocks of one joint, so the fitted family is
the true one. Independent reference: the analytic mixture, P_joint,c = 1 - exp(-exp(-(1 - mu_c) / b_c))
per class and P_km = 1 - prod_c (1 - P_joint,c)^n_c with n_c the class's joints per km."""
import math
from pathlib import Path

import numpy as np
import pytest

from maglev_sym.acceptance.reliability.extremes import (classed_extremes, joint_classes, joint_extremes,
                                                         pooled_classes)
from maglev_sym.guideway import load_guideway

STUDIES = Path(__file__).resolve().parents[1] / "studies"
PER_KM = 40.0                                  # 25 m spans
TANGENT, ARC = (0.0, 0.1), (0.35, 0.1)         # (mu, b) of r per joint: the arc's joints sit nearer the limit


def p_joint(mu, b):
    return -math.expm1(-math.exp(-(1.0 - mu) / b))


def exact_per_km(share_arc):
    """The analytic mixture per km (module docstring)."""
    n_t, n_a = PER_KM * (1 - share_arc), PER_KM * share_arc
    return -math.expm1(n_t * math.log1p(-p_joint(*TANGENT)) + n_a * math.log1p(-p_joint(*ARC)))


def route(seed, runs=400, n_tangent=16, n_arc=4):
    """Per-joint least margins 1 - r of ``runs`` passages of a route of n_tangent then n_arc joints, with
    their classes, in route order."""
    rng = np.random.default_rng(seed)
    kinds = np.array(["tangent"] * n_tangent + ["arc"] * n_arc, dtype=object)
    r = np.where(kinds == "arc", rng.gumbel(ARC[0], ARC[1], (runs, kinds.size)),
                 rng.gumbel(TANGENT[0], TANGENT[1], (runs, kinds.size)))
    return 1.0 - r.ravel(), np.tile(kinds, runs), n_arc / (n_tangent + n_arc)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_classed_estimate_against_the_analytic_mixture(seed):
    """The combined per-km estimate against the exact mixture: inside its interval, within 30 %; each
    class's P per joint inside its own interval; the arc (the rarer, worse class) decides."""
    minima, kinds, share = route(seed)
    e = classed_extremes(minima, kinds, PER_KM, block=1, family="gumbel", boots=200, seed=seed)
    exact = exact_per_km(share)
    assert e.ci95[0] <= exact <= e.ci95[1]
    assert e.p_per_km == pytest.approx(exact, rel=0.3)
    for name, law in (("tangent", TANGENT), ("arc", ARC)):
        c = e.extra["classes"][name]
        assert c["ci95_joint"][0] <= p_joint(*law) <= c["ci95_joint"][1], name
    assert e.extra["classes"]["arc"]["joints_per_km"] == pytest.approx(PER_KM * share)
    assert e.extra["deciding_class"] == "arc"


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_a_pooled_fit_is_biased_where_the_classed_one_is_not(seed):
    """One Gumbel fitted to the mixed joints (the estimate before the class split) misses the exact
    mixture by more than a factor 3, its interval excluding it; the classed fit of the same windows
    holds it (the previous test)."""
    minima, kinds, share = route(seed)
    pooled = joint_extremes(minima, PER_KM, block=1, family="gumbel", boots=200, seed=seed)
    exact = exact_per_km(share)
    assert not pooled.ci95[0] <= exact <= pooled.ci95[1]
    assert abs(math.log(pooled.p_per_km / exact)) > math.log(3.0)


def test_one_class_is_the_pooled_estimate():
    """A route of tangent joints only: the classed estimate per km is the single-population one (the
    same blocks, P_km = 1 - (1 - P_block)^(joints per km / block) either way)."""
    minima, _, _ = route(4, n_arc=0)
    kinds = np.full(minima.size, "tangent", dtype=object)
    a = classed_extremes(minima, kinds, PER_KM, boots=50)
    b = joint_extremes(minima, PER_KM, boots=50)
    assert a.p_per_km == pytest.approx(b.p_per_km, rel=1e-9)
    assert list(a.extra["classes"]) == ["tangent"]


def test_a_short_class_is_pooled_with_its_neighbour_toward_the_arc():
    """Clothoid joints too few for 20 blocks join the arc's; an arc too short joins what precedes it;
    the result names the population fitted."""
    kinds = np.array(["tangent"] * 300 + ["clothoid"] * 50 + ["arc"] * 300, dtype=object)
    m = np.zeros(kinds.size)
    assert pooled_classes(kinds, m, 10) == [("tangent",), ("clothoid", "arc")]
    kinds = np.array(["tangent"] * 300 + ["arc"] * 100, dtype=object)
    assert pooled_classes(kinds, np.zeros(kinds.size), 10) == [("tangent", "arc")]
    kinds = np.array(["tangent"] * 300 + ["clothoid"] * 100 + ["arc"] * 300, dtype=object)
    m = np.where(kinds == "clothoid", np.nan, 0.0)      # windows without samples do not count
    assert pooled_classes(kinds, m, 10) == [("tangent",), ("clothoid", "arc")]
    minima, _, _ = route(5, runs=100)
    kinds = np.tile(np.array(["tangent"] * 16 + ["clothoid"] + ["arc"] * 3, dtype=object), 100)
    e = classed_extremes(minima, kinds, PER_KM, boots=20)
    assert set(e.extra["classes"]) == {"tangent", "clothoid+arc"}


def test_paper_case2_joints_by_section():
    """Paper case 2's joints (every 25 m) against its sections by hand: tangent to 370 m, clothoid to
    430 m, arc to 630 m, clothoid to 690 m, tangent after (studies/paper_case2_guideway.toml)."""
    al = load_guideway(STUDIES / "paper_case2_guideway.toml").alignment
    joints = np.arange(250.0, 790.0, 25.0)
    expect = ["tangent" if s < 370 or s > 690 else "clothoid" if s < 430 or s > 630 else "arc" for s in joints]
    assert list(joint_classes(al, joints)) == expect


class _Route:
    """A stand-in for the command's input model and limit state: paper case 2's alignment, 22 joints
    from 250 m, each run's least contact margin per joint drawn from the Gumbel laws above by class
    (the arc's and clothoids' joints from ARC)."""

    def __init__(self):
        from types import SimpleNamespace
        al = load_guideway(STUDIES / "paper_case2_guideway.toml").alignment
        self.span, self.realisation, self.n_inputs = 25.0, 1, 3
        self.joints_passed = np.arange(250.0, 790.0, 25.0)
        self.base_run = SimpleNamespace(cfg=SimpleNamespace(guideway=SimpleNamespace(alignment=al)))
        self.criteria, self.evaluated, self.joint_minima = ["contact"], 0, {"contact": []}
        self.curved = joint_classes(al, self.joints_passed) != "tangent"
        self.rng = np.random.default_rng(6)

    def evaluate_block(self, U, realisations):
        for _ in U:
            law = np.where(self.curved[:, None], ARC, TANGENT)
            self.joint_minima["contact"].append(1.0 - self.rng.gumbel(law[:, 0], law[:, 1]))
        self.evaluated += len(U)


def test_the_command_fits_the_case_alignment_s_classes():
    """assess's extremes class the joints by the case's own alignment (tangent 9, clothoid 5, arc 8 of
    22) and the report names the deciding class."""
    from types import SimpleNamespace
    from maglev_sym.acceptance.reliability.assess import _extremes
    from maglev_sym.acceptance.reliability.report import _class_table
    fake = _Route()
    settings = SimpleNamespace(seed=1, budget=100, block=25, joints_per_block=1, family="gumbel")
    e = _extremes(fake, fake, settings)["contact"]
    c = e.extra["classes"]
    assert [c[k]["joints_per_km"] * 22 / 40 for k in ("tangent", "clothoid", "arc")] == pytest.approx([9, 5, 8])
    assert e.runs == 100 and e.extra["deciding_class"] == "arc" and e.extra["runs_without_windows"] == 0
    assert c["clothoid"]["ci95_joint"][0] <= p_joint(*ARC) <= c["clothoid"]["ci95_joint"][1]
    report = {"groups": [{"case": "case2", "speed_kmh": 80.0, "criteria": {"contact": e.as_dict()}}]}
    assert any(line.startswith("| case2 | 80 | contact | **arc** | 14.5 |") for line in _class_table(report))


def test_a_stopped_run_fails_the_window_it_stopped_in():
    """By hand: a run that stopped at 60 m (not ok) with positive margins fails the 50 m window
    (-inf), and the windows beyond have no samples; a window whose data already fail keeps its margin."""
    from maglev_sym.acceptance.reliability.extremes import window_minima
    station = np.arange(0.0, 61.0, 1.0)
    joints = np.array([0.0, 25.0, 50.0, 75.0])
    out = window_minima(np.full(station.size, 0.5), station, joints, 25.0, stop="fails")
    assert out[:2] == pytest.approx([0.5, 0.5]) and out[2] == -np.inf and np.isnan(out[3])
    margin = np.full(station.size, 0.5)
    margin[-1] = -0.2
    assert window_minima(margin, station, joints, 25.0, stop="fails")[2] == pytest.approx(-0.2)


def test_stopped_blocks_count_as_failures_beside_the_tail():
    """Blocks holding a stopped run are failures at their observed share f, the tail fitted to the
    others: P_block = f + (1 - f) P_fit. Reference: the exact Gumbel P per joint of the finite windows
    (block 1) plus the stopped share set by hand (5 of 2000 windows)."""
    rng = np.random.default_rng(7)
    r = rng.gumbel(*TANGENT, 2000)
    minima = 1.0 - r
    minima[rng.choice(2000, 5, replace=False)] = -np.inf
    e = joint_extremes(minima, PER_KM, block=1, family="gumbel", boots=100)
    f = 5 / 2000
    exact = f + (1 - f) * p_joint(*TANGENT)
    assert e.ci95_passage[0] <= exact <= e.ci95_passage[1]
    assert e.p == pytest.approx(exact, rel=0.3)
    assert e.extra["stopped_blocks"] == 5 and e.extra["observed_failures"] == 5


def test_a_tail_that_never_reaches_the_limit_reads_zero():
    """Peaks far inside the limit (r about 0.1 +- 0.001): the fitted tail's P at r = 1 underflows to
    0, reported as 0 with the interval [0, 0], never as -0."""
    minima, _, _ = route(8, runs=50, n_arc=0)
    minima = 0.9 + (minima - minima.mean()) * 1e-3
    e = classed_extremes(minima, np.full(minima.size, "tangent", dtype=object), PER_KM, boots=20)
    assert math.copysign(1.0, e.p_per_km) == 1.0 and e.ci95 == (0.0, 0.0)
    assert f"{e.p_per_km:.3g}" == "0" and f"{e.extra['classes']['tangent']['p_per_km']:.3g}" == "0"


def test_failures_observed_in_the_data_are_counted_not_fitted():
    """A bulk far from the limit (Gumbel, P per joint 4.5e-5) and a few windows where the margin went
    through the limit by another mechanism (r = 1.5: a loss of control, not the bulk's tail): those
    are counted at their observed share f, the tail fitted to the others, P = f + (1 - f) P_fit.
    Reference: the exact mixture, f set by hand plus the bulk's analytic Gumbel P; and the exact
    binomial interval of the count (scipy.stats.binomtest, Clopper-Pearson), whose upper end the
    estimate's 95 % upper end must reach (a percentile bootstrap of 6 counts falls short of it). A fit to every window, the observed failures included,
    reads them as one more sample of the bulk and is far below f."""
    from scipy.stats import binomtest
    rng = np.random.default_rng(11)
    r = rng.gumbel(*TANGENT, 3000)
    r[rng.choice(3000, 6, replace=False)] = 1.5
    e = joint_extremes(1.0 - r, PER_KM, block=1, family="gumbel", boots=100)
    f = 6 / 3000
    exact = f + (1 - f) * p_joint(*TANGENT)
    assert e.p == pytest.approx(exact, rel=0.1)
    cp = binomtest(6, 3000).proportion_ci(0.95, method="exact")
    assert e.ci95_passage[0] <= exact and e.ci95_passage[1] >= cp.high
    assert e.extra["observed_failures"] == 6 and e.extra["stopped_blocks"] == 0
    import openturns as ot
    every = ot.GumbelFactory().build(ot.Sample(r.reshape(-1, 1))).computeComplementaryCDF(1.0)
    assert every < f / 5
