"""The surrogate-then-correct loop (acceptance/allocation/correct.py, calibrated.py) on reduced cases
whose "nonlinear engine" is a second linear-Gaussian model (a cheap stand-in; the nonlinear engine
itself is exercised in test_allocate_nonlinear.py). References: the stand-in's own P at the points
the loop returns, and the spread scale the stand-in was built with."""
import math

import pytest

from maglev_sym.acceptance.allocation.calibrated import Calibrated
from maglev_sym.acceptance.allocation.correct import surrogate_then_correct
from maglev_sym.acceptance.allocation.cost import cost_from_dict
from maglev_sym.acceptance.allocation.gaussian import GaussianResponse, LinearGaussian
from maglev_sym.acceptance.allocation.problem import Problem

START = {"a": 1e-3, "b": 1e-3, "c": 1e-3}
V = 80.0


def model(sens_contact, sens_lateral, residual=0.0):
    def at(v):
        return {"contact": [GaussianResponse(0.006, sens_contact, residual,
                                             {n: 25 * c for n, c in sens_contact.items()}, 25 * residual)],
                "lateral_clearance": [GaussianResponse(0.01, sens_lateral, residual,
                                                       {n: 25 * c for n, c in sens_lateral.items()}, 25 * residual)]}
    return LinearGaussian(("contact", "lateral_clearance"), at, "stand-in")


class StandInEngine:
    """The nonlinear engine's interface (nonlinear.NonlinearEngine) answered by a LinearGaussian."""

    def __init__(self, truth):
        self.truth, self.evaluations = truth, []

    def evaluate(self, values):
        p = {V: dict(self.truth.p_upper(values, V))}
        self.evaluations.append({"values": dict(values), "runs_computed": 10, "runs": 10})
        return p


def problem_of(surrogate, target=1e-6, start=START):
    return Problem(dict(start), {n: (1e-4, 8e-3) for n in START}, cost_from_dict(None, START),
                   Calibrated(surrogate, "corrected stand-in"), {"contact": target, "lateral_clearance": target}, (V,))


SUR = model({"a": 0.5, "b": 0.3}, {"b": 0.4, "c": 1.2})


def test_one_update_recovers_the_spread_scale_of_a_scaled_engine():
    """An engine that is the surrogate at 1.3 x (contact) and 0.8 x (lateral) the tolerances: one
    update at any point gives those scales, and then the corrected surrogate equals the engine at
    other tolerances too (the reference: the engine itself)."""
    truth = model({"a": 0.65, "b": 0.39}, {"b": 0.32, "c": 0.96})
    cal = Calibrated(SUR, "x")
    at = {"a": 4e-3, "b": 2e-3, "c": 3e-3}
    cal.update(at, {V: truth.p_upper(at, V)}, {"contact": 1e-6, "lateral_clearance": 1e-6})
    assert cal.scale("contact", V) == pytest.approx(1.3, rel=1e-9)
    assert cal.scale("lateral_clearance", V) == pytest.approx(0.8, rel=1e-9)
    other = {"a": 2e-3, "b": 5e-3, "c": 1.5e-3}
    for c, p in truth.p_upper(other, V).items():
        assert math.log(cal.p_upper(other, V)[c]) == pytest.approx(math.log(p), rel=1e-9)
    assert cal.scale("contact", 40.0) == cal.scale("contact", V)       # the nearest speed run


def test_the_secant_term_matches_the_engine_at_both_points_evaluated():
    """An engine that charges contact to ``c`` (the surrogate does not): after two updates the
    corrected surrogate equals the engine (the reference) at both points, and its gradient in c,
    zero in the surrogate, is positive (relaxing c costs)."""
    truth = model({"a": 0.6, "b": 0.35, "c": 0.5}, {"b": 0.5, "c": 1.5})
    cal, targets = Calibrated(SUR, "x"), {"contact": 1e-6, "lateral_clearance": 1e-6}
    first, second = {"a": 2e-3, "b": 2e-3, "c": 2e-3}, {"a": 1.8e-3, "b": 1.9e-3, "c": 3e-3}
    for x in (first, second):
        cal.update(x, {V: truth.p_upper(x, V)}, targets)
    for x in (first, second):
        for c, p in truth.p_upper(x, V).items():
            assert math.log(cal.p_upper(x, V)[c]) == pytest.approx(math.log(p), rel=1e-6)
    assert SUR.log_gradient(second, V)["contact"]["c"] == 0 and cal.log_gradient(second, V)["contact"]["c"] > 0


def test_a_criterion_far_below_target_in_both_keeps_its_scale():
    cal = Calibrated(SUR, "x")
    tiny = {"a": 1e-4, "b": 1e-4, "c": 1e-4}
    cal.update(tiny, {V: {"contact": 1e-200, "lateral_clearance": 1e-200}}, {"contact": 1e-6, "lateral_clearance": 1e-6})
    assert cal.corrections == {}


def test_the_loop_passes_an_engine_that_blames_another_tolerance():
    """The engine spreads more than the surrogate and charges contact to ``c``, which the surrogate
    says does not matter for contact: the loop (trust region 2, margin 2) ends on a spec the
    engine passes at target / margin, cheaper than the start, each step inside its trust region
    and every evaluation counted."""
    truth = model({"a": 0.6, "b": 0.35, "c": 0.5}, {"b": 0.5, "c": 1.5})
    p = problem_of(SUR)
    eng = StandInEngine(truth)
    res, hist = surrogate_then_correct(p, eng, 8, 2.0, 2.0, log=lambda *_: None)
    assert res.status == 0, res.message
    assert max(truth.p_upper(res.values, V).values()) <= 0.5e-6 * (1 + 1e-9)
    assert res.cost < p.cost(START) and len(hist) == len(eng.evaluations) <= 8
    centre = dict(START)
    for h in hist:
        for n, x in h["values"].items():
            assert centre[n] / h["trust"] * (1 - 1e-9) <= x <= centre[n] * h["trust"] * (1 + 1e-9)
        if h["accepted"]:
            centre = h["values"]
    assert p.passes(res.values)       # the corrected surrogate agrees at the end point


def test_no_pass_within_the_iterations_is_status_1_and_says_why():
    """An engine whose response has a part no tolerance controls (residual 2.5 mm against 6-10 mm)
    fails at every spec: status 1 after max_iterations evaluations, naming the failing criterion."""
    truth = model({"a": 0.6, "b": 0.35}, {"b": 0.5, "c": 1.5}, residual=2.5e-3)
    res, hist = surrogate_then_correct(problem_of(SUR), StandInEngine(truth), 3, 1.0, 2.0, log=lambda *_: None)
    assert res.status == 1 and len(hist) == 3
    assert "after 3 nonlinear evaluations" in res.message and "contact @ 80 km/h" in res.message


def test_a_pass_held_by_the_trust_region_goes_on_to_a_cheaper_one():
    """From a start far inside the passing region (every tolerance 0.2 mm; the engine 1.1 x the
    surrogate's spread): the first step passes but is held by the trust region, so the loop goes on
    and ends at a passing spec cheaper than the first, at or below the target in the engine (the
    reference)."""
    truth = model({"a": 0.55, "b": 0.33}, {"b": 0.44, "c": 1.32})
    p = problem_of(SUR, target=1e-6, start={n: x / 5 for n, x in START.items()})
    res, hist = surrogate_then_correct(p, StandInEngine(truth), 8, 1.0, 2.0, log=lambda *_: None)
    assert hist[0]["passed"] and hist[0]["held"] and len(hist) >= 2
    assert res.status == 0 and res.cost < hist[0]["cost"]
    assert max(truth.p_upper(res.values, V).values()) <= 1e-6 * (1 + 1e-9)


def test_the_stack_up_around_the_allocation_drops_the_secant_and_keeps_p():
    """Calibrated.at: after two updates along a uniform step (every tolerance x 1.5, where the secant
    is one vector of equal entries, of the sign of the miss; the engine rising 1000 x faster than the
    surrogate along it), the re-solved surrogate keeps the
    corrected P_upper at the point (the engine's there: the reference) and has no secant; its
    budget (result.run's) gives a tolerance the surrogate does not see a share of 0, every share
    >= 0, and the shares sum to the part used; the secant-corrected one gives that tolerance the
    same share as the others."""
    from maglev_sym.acceptance.allocation.budget import budgets
    from maglev_sym.acceptance.allocation.result import around
    truth = model({"a": 0.7, "b": 0.2, "c": 0.3}, {"b": 0.3, "c": 1.0})
    prob, targets = problem_of(SUR), {"contact": 1e-6, "lateral_clearance": 1e-6}
    first = {"a": 2e-3, "b": 2e-3, "c": 2e-3}
    second = {n: 1.5 * x for n, x in first.items()}
    prob.reliability.update(first, {V: truth.p_upper(first, V)}, targets)
    # an engine that rises 1000 x faster along the step than any Gaussian does (a nonlinear vehicle)
    prob.reliability.update(second, {V: {c: 1e3 * p for c, p in truth.p_upper(second, V).items()}}, targets)
    cal = prob.reliability
    w = cal.correction("contact", V).w
    assert w and max(w.values()) == pytest.approx(min(w.values()))          # uniform: along the step
    local = around(prob, first)
    for c, p in cal.p_upper(first, V).items():
        assert math.log(local.p(first, V)[c]) == pytest.approx(math.log(p), rel=1e-6)
    assert not any(k.w for k in local.reliability.corrections.values())
    b = {x.criterion: x for x in budgets(local, first)}["contact"]
    assert b.shares["c"] == pytest.approx(0.0, abs=1e-9) and min(b.shares.values()) >= 0.0
    assert sum(b.shares.values()) == pytest.approx(b.used, rel=1e-6)
    raw = {x.criterion: x for x in budgets(prob, first)}["contact"]
    assert abs(raw.shares["c"]) > 0.05
