"""FORM importance factors per tolerance (allocation/form_factors.py, docs/allocation.md §5): the
linear-Gaussian surrogate's design point against OpenTURNS' FORM of the same limit state, the budget's
shares against alpha^2, and the engine's design point summed per tolerance."""
import json
import math

import pytest

from maglev_sym.acceptance.allocation.budget import budgets, design_points, sensitivities
from maglev_sym.acceptance.allocation.calibrated import Calibrated, Correction
from maglev_sym.acceptance.allocation.cost import CostItem, CostModel
from maglev_sym.acceptance.allocation.form_factors import OTHER, RESIDUAL, of_report, tolerance_of
from maglev_sym.acceptance.allocation.gaussian import GaussianResponse, LinearGaussian
from maglev_sym.acceptance.allocation.problem import Problem
from test_allocate_command import spec_dir  # noqa: F401  (the fixture)

OMEGA = 20.0        # 1/s: rate per unit response, the same for every term, so nu_0 is fixed
SPEED = 100.0
TOL = {"a": 4e-4, "b": 1.2e-3, "c": 7e-4}
FIRST = GaussianResponse(0.004, {"a": 3.0, "b": 1.0, "c": 0.5}, 2e-4, {}, 0.0)
SECOND = GaussianResponse(0.004, {"a": 0.5, "b": 1.5, "c": 2.0}, 3e-4, {}, 0.0)


def _rice(r):
    """``r`` with every rate term OMEGA times its response term: P then falls with b / sigma alone."""
    return GaussianResponse(r.b, r.sens, r.residual, {n: OMEGA * c for n, c in r.sens.items()}, OMEGA * r.residual)


def _surrogate(*responses):
    return LinearGaussian(["gap"], lambda v: {"gap": [_rice(r) for r in responses]}, "reduced")


def _problem(rel, values=TOL, criterion="gap", speeds=(SPEED,)):
    cost = CostModel({n: CostItem(1e-3, 2.0, 1.0) for n in values})
    return Problem(dict(values), {n: (1e-5, 0.05) for n in values}, cost, rel, {criterion: 1e-6}, speeds)


def openturns_form(r, tol):
    """Independent reference: OpenTURNS' FORM (Abdo-Rackwitz) of g(u) = b - sum c_i tol_i u_i - sigma_r u_r
    in standard space; (beta, {tolerance or RESIDUAL: importance factor})."""
    import openturns as ot
    names = list(tol) + [RESIDUAL]
    coef = [r.sens[n] * tol[n] for n in tol] + [r.residual]
    formula = f"{r.b!r}" + "".join(f" - ({c!r}) * u{i}" for i, c in enumerate(coef))
    g = ot.SymbolicFunction([f"u{i}" for i in range(len(coef))], [formula])
    event = ot.ThresholdEvent(ot.CompositeRandomVector(g, ot.RandomVector(ot.Normal(len(coef)))), ot.Less(), 0.0)
    solver = ot.AbdoRackwitz()
    solver.setStartingPoint(ot.Point(len(coef), 0.0))
    solver.setMaximumAbsoluteError(1e-12)
    solver.setMaximumResidualError(1e-12)
    solver.setMaximumConstraintError(1e-12)
    algo = ot.FORM(solver, event)
    algo.run()
    res = algo.getResult()
    return res.getHasoferReliabilityIndex(), dict(zip(names, res.getImportanceFactors()))


def test_surrogate_design_point_is_openturns_form_of_its_deciding_response():
    """Independent reference: OpenTURNS FORM on each response's limit state; with nu_0 fixed the
    deciding response (largest P) is the one of the smaller beta. beta and alpha^2 agree to 1e-6, and
    alpha^2 (the residual's row included) sums to 1."""
    refs = [openturns_form(r, TOL) for r in (FIRST, SECOND)]
    beta, alpha2 = min(refs, key=lambda ba: ba[0])
    (d,) = _surrogate(FIRST, SECOND).importance(TOL, SPEED).values()
    assert d.beta == pytest.approx(beta, rel=1e-6)
    assert set(d.alpha2) == set(alpha2)
    for n, a in alpha2.items():
        assert d.alpha2[n] == pytest.approx(a, abs=1e-6)
    assert sum(d.alpha2.values()) == pytest.approx(1.0, abs=1e-12)


def test_a_criterion_that_does_not_vary_has_no_design_point():
    """sigma = 0 (no tolerance reaches the response, no residual): g never reaches 0, no design point."""
    flat = GaussianResponse(0.004, {"a": 0.0}, 0.0, {"a": 0.0}, 0.0)
    rel = LinearGaussian(["gap", "flat"], lambda v: {"gap": [_rice(FIRST)], "flat": [flat]}, "reduced")
    assert list(rel.importance(TOL, SPEED)) == ["gap"]


def test_the_corrected_surrogate_design_point_is_the_surrogate_at_the_scaled_tolerances():
    """Independent reference: OpenTURNS FORM of the limit state with every tolerance s times larger
    (the spread scale of calibrated.py); the residual is not scaled."""
    cal = Calibrated(_surrogate(FIRST), "corrected")
    cal.corrections["gap", SPEED] = Correction(scale=1.7)
    beta, alpha2 = openturns_form(FIRST, {n: 1.7 * x for n, x in TOL.items()})
    d = cal.importance(TOL, SPEED)["gap"]
    assert d.beta == pytest.approx(beta, rel=1e-6)
    for n, a in alpha2.items():
        assert d.alpha2[n] == pytest.approx(a, abs=1e-6)


def test_budget_shares_are_proportional_to_alpha2():
    """Independent reference: the derivation of docs/allocation.md §5: where P depends on b / sigma alone
    (Rice's form, nu_0 fixed), e_i = b^2 (c_i t_i)^2 / sigma^4, so share_i = used alpha_i^2 / (1 -
    alpha_residual^2); the budget
    (of the allowed variance) and alpha^2 (of the present one) differ by that one factor."""
    (bud,) = budgets(_problem(_surrogate(FIRST)), TOL)
    a2 = bud.design.alpha2
    assert a2[RESIDUAL] > 0.01
    for n in TOL:
        assert bud.shares[n] == pytest.approx(bud.used * a2[n] / (1 - a2[RESIDUAL]), rel=1e-9)


def _entry(ci_high, design_point, method="importance"):
    return {"kind": "safety", "ci95": [0.0, ci_high], "design_point": design_point, "method": method,
            "extra": {"form": {"on": "surrogate"}}}


U_STAR = {"supports.vertical[support s=25, left]": 1.0, "supports.vertical[support s=25, right]": -2.0,
          "ends.vertical[girder from s=0, end, left]": 2.0, "camber[girder from s=0]": 0.5,
          "service.settlement[support s=25]": 1.5, "ends.lateral[girder from s=0, end, right]": 0.3}


def _report():
    """Two groups at one speed: contact decided by the night state (the larger upper bound), which has a
    design point; lateral clearance decided by the other group, which has none."""
    return {"groups": [
        {"case": "case 2 [night]", "speed_kmh": 80, "roughness_realisation": 1, "runs": 10,
         "criteria": {"contact": _entry(3e-7, U_STAR),
                      "lateral_clearance": _entry(1e-9, {"supports.lateral[x]": 1.0})}},
        {"case": "case 2 [none]", "speed_kmh": 80, "roughness_realisation": 1, "runs": 10,
         "criteria": {"contact": _entry(1e-8, {"camber[girder from s=0]": 1.0}),
                      "lateral_clearance": _entry(2e-7, None)}}]}


def test_engine_design_point_summed_per_tolerance():
    """Independent reference: alpha^2 by hand from U_STAR, |u*|^2 = 11.84: the support inputs 5 / 11.84,
    the girder end 4, camber 0.25, the lateral end 0.09; service settlement (no tolerance) 2.25 as OTHER.
    Only the deciding group's design point counts: lateral clearance has none."""
    tol = ["supports.vertical", "joints.step", "joints.offset", "girder.camber_scatter", "roughness.profile"]
    got = of_report(_report(), tol)
    assert list(got) == [80.0] and list(got[80.0]) == ["contact"]
    d = got[80.0]["contact"]
    n2 = 1 + 4 + 4 + 0.25 + 2.25 + 0.09
    assert d.beta == pytest.approx(math.sqrt(n2), rel=1e-12)
    want = {"supports.vertical": 5 / n2, "joints.step": 4 / n2, "girder.camber_scatter": 0.25 / n2,
            OTHER: 2.25 / n2, "joints.offset": 0.09 / n2}
    assert d.alpha2 == pytest.approx(want, rel=1e-12)
    assert "night" in d.source


def test_a_sampled_nearest_failure_is_not_a_design_point():
    """Subset simulation's design_point entry is the failing sample nearest the origin: no alpha^2 from it."""
    rep = _report()
    rep["groups"][0]["criteria"]["contact"]["method"] = "subset"
    assert of_report(rep, ["supports.vertical"]) == {}


def test_engine_design_point_replaces_the_surrogate_one_where_it_has_one():
    """Where the engine's report has a design point (contact at 80 km/h) it is the one the sensitivities
    and the budget report; at a speed where it has none, the surrogate's."""
    tol = {"supports.vertical": 1e-3, "joints.step": 1e-3, "girder.camber_scatter": 5e-4}
    resp = _rice(GaussianResponse(0.004, {n: 1.0 for n in tol}, 1e-4, {}, 0.0))
    rel = LinearGaussian(["contact"], lambda v: {"contact": [resp]}, "reduced")
    prob = _problem(rel, tol, "contact", (80.0, 100.0))
    engine = of_report(_report(), list(tol))
    s = sensitivities(prob, tol, engine)
    assert s[80.0]["contact"]["form"] == engine[80.0]["contact"].as_dict()
    assert s[100.0]["contact"]["form"]["source"] == "reduced, response 1 of 1"
    (bud,) = budgets(prob, tol, engine)
    assert bud.speed == 80.0 and bud.design == engine[80.0]["contact"]
    assert design_points(prob, tol, 100.0, engine)["contact"] == rel.importance(tol, 100.0)["contact"]


@pytest.mark.parametrize("name, tolerance", [
    ("supports.lateral[support s=0, right]", "supports.lateral"),
    ("ends.lateral[girder from s=0, start, left]", "joints.offset"),
    ("roughness.profile[a, Omega=0.0625]", "roughness.profile"),
    ("periodic[1][b, left]", "periodic.1"),
    ("periodic[2][a, both]", OTHER),                 # a line the allocation does not have
    ("service.settlement[support s=0]", OTHER)])
def test_input_names_map_to_their_tolerance(name, tolerance):
    """The names guideway/asbuilt/inputs.py gives (block[labels]) map to the tolerance items of
    allocation/tolerances.py that scale them."""
    assert tolerance_of(name, ["supports.lateral", "joints.offset", "roughness.profile", "periodic.1"]) == tolerance


def test_every_input_of_the_paper_model_belongs_to_a_tolerance_of_its_spec():
    """On the paper as-built spec's own model every input but service settlement maps to one of the spec's
    non-zero tolerances (none falls into OTHER by a name the map does not know)."""
    from pathlib import Path

    from maglev_sym.acceptance.allocation.tolerances import tolerance_vector
    from maglev_sym.guideway.asbuilt.model import AsBuiltModel
    from maglev_sym.guideway.asbuilt.schema import load_asbuilt
    spec, _ = load_asbuilt(Path(__file__).resolve().parents[1] / "studies/paper_guideway_asbuilt.toml")
    model = AsBuiltModel(spec, 200.0)
    tol = tolerance_vector(spec)
    mapped = {tolerance_of(model.names(i), tol) for i in range(model.n_inputs)}
    assert OTHER not in mapped and mapped == set(tol)


def test_the_nonlinear_engine_keeps_the_design_points_of_each_evaluation(monkeypatch, tmp_path):
    """NonlinearEngine.evaluate keeps the design points of its reliability report, per tolerance, for
    the tolerances it evaluated and for no others (the report stands in for assess's)."""
    from types import SimpleNamespace

    from maglev_sym.acceptance.allocation.nonlinear import NonlinearEngine
    from maglev_sym.acceptance.reliability import assess
    ne = NonlinearEngine({}, None, tmp_path, tmp_path, None, 1e-6, log=lambda *_: None)
    settings = SimpleNamespace(method="importance", budget=20, seed=1)
    monkeypatch.setattr(ne, "prepare", lambda values, speed=None, budget=None: (tmp_path, None, settings, None))
    monkeypatch.setattr(assess, "assess", lambda *a, **k: _report())
    values = {"supports.vertical": 1e-3, "joints.step": 1e-3}
    assert ne.evaluate(values) == {80.0: {"contact": 3e-7, "lateral_clearance": 2e-7}}
    assert ne.design_points(values) == of_report(_report(), values)
    assert ne.design_points({"supports.vertical": 2e-3, "joints.step": 1e-3}) == {}


def test_allocation_files_report_the_design_points(monkeypatch, spec_dir):
    """allocation.json holds beta and alpha^2 per tolerance (and the residual's) of each criterion at its
    deciding speed and per speed; independent reference: the stand-in's one response per criterion,
    alpha_i^2 = (c_i t_i)^2 / sigma^2 from its coefficients and the allocated tolerances. allocation.md
    has the alpha^2 columns, the png the bars."""
    from test_allocate_command import LAT, VERT, _allocate
    rc, out = _allocate(monkeypatch, spec_dir, residual=1e-4)
    assert rc == 0
    r = json.loads((out / "allocation.json").read_text())
    t = r["allocated"]
    for b in r["budget"]:
        k = b["speed"] / 80.0
        coef = {n: k * c * t[n] for n, c in (VERT if b["criterion"] == "contact" else LAT).items()}
        s2 = sum(x * x for x in coef.values()) + 1e-4**2
        d = b["design"]
        assert set(d["alpha2"]) == set(t) | {RESIDUAL}
        for n in t:
            assert d["alpha2"][n] == pytest.approx(coef.get(n, 0.0) ** 2 / s2, rel=1e-9, abs=1e-15)
        assert d["alpha2"][RESIDUAL] == pytest.approx(1e-8 / s2, rel=1e-9)
        assert d["beta"] == pytest.approx((0.006 if b["criterion"] == "contact" else 0.01) / math.sqrt(s2), rel=1e-9)
        assert r["sensitivities"][str(b["speed"])][b["criterion"]]["form"] == d
    md = (out / "allocation.md").read_text()
    assert "share | alpha^2" in md and f"| {RESIDUAL} | - | " in md
    assert (out / "allocation.png").stat().st_size > 10_000
