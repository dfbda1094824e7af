"""The speed bands decided by the nonlinear engine (acceptance/allocation/engine_bands.py,
docs/allocation.md §6): ``maglev-sym allocate`` on a small case (paper case 1 on the as-built paper
spec, bogie model, the last 20 m of the guideway, one joint, per-joint extremes of 20 runs, one
loop evaluation, target 1e-4), its linear surrogate replaced by a linear-Gaussian stand-in (the
surrogate needs the vehicle's linear model; linear_surrogate is tested on its own). First with
``speed_bands = "surrogate"``, then with ``"engine"`` on the same DIR (the loop's runs found there),
then ``"engine"`` again (a resumed rerun). The references: the run files' own configs (the band
runs' speeds and durations), the engine's reliability.json of each band (what is reported), and
for the surrogate mode the design speed's scale carried down, computed here on the problem."""
import json
import tomllib
from pathlib import Path

import h5py
import pytest

from conftest import paper_asbuilt_tables, spec_beside_case1
from maglev_sym.acceptance.allocation import linear_surrogate
from maglev_sym.acceptance.allocation.calibrated import Calibrated
from maglev_sym.acceptance.allocation.curves import speed_bands
from maglev_sym.acceptance.allocation.engine_bands import markdown, warning
from maglev_sym.acceptance.allocation.gaussian import GaussianResponse, LinearGaussian
from maglev_sym.acceptance.allocation.nonlinear import NonlinearEngine
from maglev_sym.acceptance.allocation.settings import load_problem
from maglev_sym.acceptance.allocation.tolerances import tolerance_vector
from maglev_sym.cli import main
from maglev_sym.guideway.asbuilt.schema import asbuilt_from_dict

REPO = Path(__file__).resolve().parents[1]
DESIGN, BANDS, BUDGET = 30.0, [6.0, 12.0, 18.0, 24.0], 20
CASE = ('[[cases]]\nlabel = "c1"\nbase = "base.toml"\nspeeds_kmh = [30.0]\n'
        'set = {"run.start" = 320.0, "run.fade_in" = 3.0}\n')      # to the guideway's end: the joint at 325 m
SURVEY = (REPO / "studies" / "paper_guideway_asbuilt.toml").read_text().split("[survey]", 1)[1]


def spec(mode: str, extra: str = "") -> str:
    return ('name = "small"\n' + CASE + '[realisations]\ncount = 1\n'
            '[scenarios]\nthermal = ["none"]\n[criteria]\nlateral_offset = 0.010\n'
            f'[reliability]\nmethod = "extremes"\nbudget = {BUDGET}\nblock = 10\nseed = 1\nextremes = {{block = 1}}\n'
            f'[allocation]\ntarget_safety = 1e-4\nmax_iterations = 1\nspeed_bands = "{mode}"\n{extra}'
            + paper_asbuilt_tables() + "[survey]" + SURVEY)


def stand_in(spec_, cases, log=None):
    """Both criteria one Gaussian response of every tolerance alike, b / sigma about 5.7 at the
    start and the design speed: near the target, so the allocation stays near the start the engine
    passes. A slower vehicle responds 5 DESIGN / v - 4 times as much (steeply, so that the faster
    speed's scale carried down puts each band near its target, as case 2's cant overbalance does)."""
    def at(v):
        k = 5.0 * DESIGN / v - 4.0
        r = GaussianResponse(0.017, {n: k for n in NAMES}, 1e-4, {n: 25.0 * k for n in NAMES}, 2.5e-3)
        return {"contact": [r], "lateral_clearance": [r]}
    return LinearGaussian(("contact", "lateral_clearance"), at, "stand-in linear-Gaussian reliability")


NAMES = ("supports.vertical", "supports.lateral", "joints.step", "joints.offset", "girder.camber_scatter",
         "roughness.profile", "roughness.alignment", "roughness.cross_level", "roughness.gauge",
         "periodic.0", "periodic.1", "periodic.2")


def _runs(out: Path) -> dict:
    """{run file name: (speed km/h, duration s)} from each run file's own config."""
    out_ = {}
    for p in (out / "runs").glob("*.h5"):
        with h5py.File(p, "r") as f:
            run = tomllib.loads(f.attrs["config"])["run"]
        out_[p.name] = (run["speed_kmh"], run["duration"])
    return out_


def _allocate(d: Path, name: str) -> tuple:
    rc = main(["allocate", str(d / name), "-o", str(d / "out"), "--workers", "2", "--no-progress", "-q"])
    return rc, json.loads((d / "out" / "allocation.json").read_text())


@pytest.fixture(scope="module")
def allocations(tmp_path_factory):
    d = tmp_path_factory.mktemp("allocate_speed_bands")
    spec_beside_case1(d, spec("surrogate"), "surrogate.toml")
    (d / "engine.toml").write_text(spec("engine"))
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(linear_surrogate, "surrogate", stand_in)
        steps = {}
        for key, name in (("surrogate", "surrogate.toml"), ("engine", "engine.toml"), ("rerun", "engine.toml")):
            rc, r = _allocate(d, name)
            steps[key] = {"rc": rc, "r": r, "runs": _runs(d / "out"),
                          "md": (d / "out" / "allocation.md").read_text(),
                          "evaluations": sorted(p.name for p in (d / "out" / "evaluations").iterdir())}
        yield d, steps


def test_the_bands_are_run_by_the_engine_at_their_speeds(allocations):
    """The runs the engine mode added are the bands' (their speeds and durations read from the run
    files: the same route, design / v times as long), BUDGET per band; the loop's were found on disk;
    each band reports the P_upper of its own reliability.json."""
    _, s = allocations
    assert s["surrogate"]["rc"] == 0 and s["engine"]["rc"] == 0
    loop = s["surrogate"]["runs"]
    assert {v for v, _ in loop.values()} == {DESIGN} and len(loop) == BUDGET
    new = {k: x for k, x in s["engine"]["runs"].items() if k not in loop}
    assert sorted({v for v, _ in new.values()}) == BANDS
    (t_design,) = {t for _, t in loop.values()}
    for v in BANDS:
        durations = [t for u, t in new.values() if u == v]
        assert len(durations) == BUDGET and all(t == pytest.approx(t_design * DESIGN / v, abs=0.03) for t in durations)
    r = s["engine"]["r"]
    assert r["runs_computed"] == 0 and r["speed_bands_by"] == "engine" and r["speed_band_budget"] == BUDGET
    assert [b["speed_kmh"] for b in r["speed_band_engine"]] == BANDS[::-1]
    for b in r["speed_band_engine"]:
        assert b["runs"] == b["runs_computed"] == BUDGET
        rel = json.loads((Path(b["spec"]).parent / "reliability.json").read_text())
        assert [g["speed_kmh"] for g in rel["groups"]] == [b["speed_kmh"]]
        for c, p in b["p_upper"].items():
            assert p == rel["groups"][0]["criteria"][c]["ci95"][1]
            assert b["passed"] == all(q < 1e-4 for q in b["p_upper"].values())
    assert "## The nonlinear engine at the speed bands' speeds" in s["engine"]["md"]


def test_each_band_has_its_own_scale_and_it_reaches_the_allowables_and_factors(allocations):
    """Each band has a scale calibrated at its own speed, unlike the design speed's (a criterion both
    answers put far below its target keeps the nearest one: calibrated.RELEVANT); the allowables and
    survey factors at the band speeds move with it, the design speed's do not."""
    _, s = allocations
    r, r0 = s["engine"]["r"], s["surrogate"]["r"]
    design_scale = {c: r["iterations"][-1]["factors"][f"{c} @ {DESIGN:g}"] for c in ("contact", "lateral_clearance")}
    for b in r["speed_band_engine"]:
        own = {c: k["scale"] for c, k in b["scales"].items() if k["calibrated_at_kmh"] == b["speed_kmh"]}
        assert own and all(x != design_scale[c] for c, x in own.items())
        assert b["p_carried_down"] != b["p_upper"]
    assert json.dumps(r["speed_bands"][str(DESIGN)]) == json.dumps(r0["speed_bands"][str(DESIGN)])
    for v in BANDS:
        assert json.dumps(r["speed_bands"][str(v)]) != json.dumps(r0["speed_bands"][str(v)])
    assert [b["factor"] for b in r["survey_bands"]] != [b["factor"] for b in r0["survey_bands"]]


def test_surrogate_mode_carries_the_design_speeds_scale_down(allocations):
    """``speed_bands = "surrogate"``: no band run, and the bands are the design speed's calibration
    carried down (recomputed here on the problem from the loop's one evaluation); everything else is
    the engine mode's."""
    d, s = allocations
    r0, r = s["surrogate"]["r"], s["engine"]["r"]
    assert "speed_band_engine" not in r0 and r0["speed_bands_by"] == "surrogate"
    assert not [n for n in s["surrogate"]["evaluations"] if "kmh" in n]
    problem, *_ = load_problem(d / "surrogate.toml", lambda sp, cs: Calibrated(stand_in(sp, cs), "x"))
    h = r0["iterations"][-1]
    problem.reliability.update(h["values"], {float(v): p for v, p in h["p_upper"].items()}, problem.targets)
    carried = {str(v): a for v, a in speed_bands(problem, r0["allocated"]).items()}
    assert json.dumps(r0["speed_bands"]) == json.dumps(carried)       # nan where even the lower bound fails
    for key in ("allocated", "p_allocated", "budget", "sensitivities", "tradeoffs", "uniform", "cost"):
        assert r0[key] == r[key], key


def test_a_rerun_resumes_without_a_new_run(allocations):
    _, s = allocations
    r, r1 = s["engine"]["r"], s["rerun"]["r"]
    assert s["rerun"]["rc"] == 0 and s["rerun"]["runs"] == s["engine"]["runs"]
    assert r1["runs_computed"] == 0 and all(b["runs_computed"] == 0 for b in r1["speed_band_engine"])
    assert r1["speed_bands"] == r["speed_bands"] and r1["survey_bands"] == r["survey_bands"]


@pytest.mark.parametrize("mode, line, field", [("fast", "", "allocation.speed_bands"),
                                               ("engine", "speed_band_budget = 5\n", "allocation.speed_band_budget"),
                                               ("engine", "speed_band_budget = 2.5\n", "allocation.speed_band_budget")])
def test_bad_band_settings_give_one_line(tmp_path, monkeypatch, capsys, mode, line, field):
    """Refused before the Engine starts, in one line naming the field."""
    monkeypatch.setattr(linear_surrogate, "surrogate", stand_in)
    spec_beside_case1(tmp_path, spec(mode, line))
    assert main(["allocate", str(tmp_path / "spec.toml"), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and field in err[0] and not (tmp_path / "out" / "runs").exists()


def test_a_failing_band_is_said_loudly():
    """The warning names each failing band, its criteria, and the speed above which the spec holds."""
    bands = [{"speed_kmh": 16.0, "passed": False, "failing": ["contact: 3e-06"], "p_upper": {"contact": 3e-6},
              "p_carried_down": {"contact": 1e-9},
              "scales": {"contact": {"scale": 1.2, "calibrated_at_kmh": 16.0}}, "runs": 40, "runs_computed": 40,
              "budget": 40},
             {"speed_kmh": 32.0, "passed": True, "failing": [], "p_upper": {"contact": 1e-8},
              "p_carried_down": {"contact": 1e-8},
              "scales": {"contact": {"scale": 0.9, "calibrated_at_kmh": None}}, "runs": 40, "runs_computed": 0,
              "budget": 40}]
    w = warning(bands, 2.0)
    assert "FAILS" in w and "16 km/h (contact: 3e-06)" in w and "holds only above 16 km/h" in w
    md = "\n".join(markdown({"speed_band_engine": bands, "margin": 2.0,
                              "survey_bands": [{"speeds_kmh": [0.0, 16.0], "factor": 0.8}]}))
    assert "**FAILS**" in md and "holds only above 16 km/h" in md and "contact 0.9 (uncorrected)" in md
    assert "| 16 | 3e-06 (1e-09) | **FAILS** |" in md and "| 0.8 |" in md
    assert warning(bands[1:], 2.0) is None


def test_the_band_speed_and_budget_reach_the_reliability_spec(tmp_path):
    """A band's reliability spec, as ``maglev-sym reliability`` loads it: every case at the band
    speed alone, speed_band_budget runs per group; its folder is named by both (a changed budget is
    another evaluation, not the old one's reliability.json)."""
    path = spec_beside_case1(tmp_path, spec("engine", "speed_band_budget = 30\n"))
    doc = tomllib.loads(path.read_text())
    asb = asbuilt_from_dict(doc["asbuilt"], "asbuilt", tmp_path)
    ne = NonlinearEngine(doc, asb, tmp_path, tmp_path / "out", None, 1e-4)
    values = tolerance_vector(asb)
    folders = set()
    for v, budget in ((12.0, 30), (12.0, 40), (18.0, 30)):
        d, _, settings, plan = ne.prepare(values, v, budget)
        assert settings.budget == budget and [g.speed for g, _, _ in plan] == [v]
        folders.add(d.name)
    d, _, settings, plan = ne.prepare(values)
    assert settings.budget == BUDGET and [g.speed for g, _, _ in plan] == [DESIGN]
    assert len(folders | {d.name}) == 4
