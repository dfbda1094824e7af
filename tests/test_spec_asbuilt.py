"""`maglev-sym check-spec` on an [asbuilt] spec: realisation n of a case is the as-built model's own
draw(n) over the case's guideway (reference: AsBuiltModel evaluated directly), every as-built input
moves the run id and the gaps, each thermal scenario is a report group of its own, and a spec that
gives a quantity in both forms is refused in one line naming both fields. Runs: paper case 1 on the
bogie model, 1.5 s from its tangent (across the joint at 25 m), 2 realisations, one worker."""
import json
from pathlib import Path

import numpy as np
import pytest

from conftest import paper_case1_inline
from maglev_sym.acceptance.reliability.spec_check import run_check
from maglev_sym.acceptance.draw import build_study
from maglev_sym.acceptance.spec import load_spec
from maglev_sym.cli import main
from maglev_sym.guideway.asbuilt import AsBuiltModel
from maglev_sym.store import read_run

REPO = Path(__file__).resolve().parents[1]
PAPER = (REPO / "studies" / "paper_guideway_asbuilt.toml").read_text()
ASBUILT = PAPER[PAPER.index("[asbuilt]"):PAPER.index("[survey]")]
CRITERIA = ("[criteria]\nlateral_offset = 0.010\nvertical_gap = true\n"
            '[reliability]\nmethod = "monte-carlo"\nbudget = 10\nblock = 5\n')


def spec_text(asbuilt=ASBUILT, scenarios='[scenarios]\nthermal = ["none", "day"]\n', extra="", count=2):
    return (f'[[cases]]\nlabel = "c1"\nbase = "base.toml"\nspeeds_kmh = [30.0]\n'
            f'set = {{"run.duration" = 1.5, "run.fade_in" = 4.0}}\n'
            f'[realisations]\ncount = {count}\n{scenarios}{extra}{CRITERIA}{asbuilt}')


@pytest.fixture(scope="module")
def base_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("asbuilt_spec")
    paper_case1_inline(d)
    (d / "spec.toml").write_text(spec_text())
    return d


@pytest.fixture(scope="module")
def engine():
    from maglev_sym.batch.engine import Engine
    with Engine(1, progress=False, log=lambda *_: None) as e:
        yield e


def rails_of(run, s):
    """(z_left, z_right) the run's guideway applies at stations s (guideway/components.py RAIL_CHANNELS)."""
    f = run.cfg.guideway.irregularities and run.cfg.guideway.irregularity(s)
    return f[:, 1], f[:, 3]


def test_realisation_n_is_the_models_draw_n_per_scenario(base_dir, tmp_path):
    """Reference: AsBuiltModel(spec, guideway length, state).draw(n) evaluated directly; the run's
    irregularities (read back from the CSVs the check wrote) equal it, and day minus none at
    midspan is the hand value of the bow, alpha dT L^2 / (8 h) = 1e-5 * 10 * 25^2 / 12 = 5.208 mm."""
    spec = load_spec(base_dir / "spec.toml")
    study, groups = build_study(spec, tmp_path / "guideways")
    assert [g.params for g in groups] == [{"case": "c1", "scenario": s, "run.speed_kmh": 30.0} for s in ("none", "day")]
    assert [r.params["seeds"] for r in study.runs] == [1, 2, 1, 2]
    s = np.arange(40.0, 300.0, 0.5)
    i = (s / 0.125).astype(int)
    for run, (state, n) in zip(study.runs, [("none", 1), ("none", 2), ("day", 1), ("day", 2)]):
        a = AsBuiltModel(spec.asbuilt, run.cfg.guideway.length, state).draw(n)
        zl, zr = rails_of(run, s)
        assert np.allclose(zl, a.rail("left", "vertical")[i], atol=1e-8)
        assert np.allclose(zr, a.rail("right", "vertical")[i], atol=1e-8)
    mid = np.array([62.5, 87.5, 112.5])
    bow = rails_of(study.runs[2], mid)[0] - rails_of(study.runs[0], mid)[0]
    assert bow == pytest.approx(np.full(3, 1e-5 * 10 * 25.0**2 / (8 * 1.5)), abs=2e-6)
    assert len({r.run_id for r in study.runs}) == 4


def test_a_tolerance_changes_the_run_id_and_the_gap(base_dir, engine, tmp_path):
    """One as-built tolerance changed (the per-rail joint step, 1 mm -> 4 mm), the same realisation:
    a new run id and a different gap history across the joint at 25 m; the same spec again gives the
    same run id (the run cache resumes it). Reference: the two run files' gaps."""
    spec_step = ASBUILT.replace("step = {uniform = 0.001}", "step = {uniform = 0.004}")
    assert spec_step != ASBUILT
    (base_dir / "one.toml").write_text(spec_text(scenarios='[scenarios]\nthermal = ["none"]\n', count=1))
    (base_dir / "step.toml").write_text(spec_text(spec_step, '[scenarios]\nthermal = ["none"]\n', count=1))
    runs = {}
    for name in ("one", "step"):
        runs[name] = build_study(load_spec(base_dir / f"{name}.toml"), tmp_path / "guideways")[0].runs[0]
    again = build_study(load_spec(base_dir / "one.toml"), tmp_path / "guideways")[0].runs[0]
    assert runs["one"].run_id != runs["step"].run_id and again.run_id == runs["one"].run_id
    results = engine.run(list(runs.values()), tmp_path / "runs")
    assert all(results[r.run_id]["status"] == "ok" for r in runs.values())
    gaps = {k: np.asarray(read_run(tmp_path / "runs" / f"{r.run_id}.h5").gaps["vertical"]) for k, r in runs.items()}
    assert gaps["one"].shape == gaps["step"].shape
    assert np.max(np.abs(gaps["one"] - gaps["step"])) > 1e-5


def test_each_scenario_is_a_group_of_the_report(base_dir, engine, tmp_path):
    report = run_check(base_dir / "spec.toml", tmp_path, engine, log=lambda *_: None)
    assert [g["group"]["scenario"] for g in report["groups"]] == ["none", "day"]
    assert report["asbuilt"] and report["errors"] == 0
    assert [g["reliability"]["scenario"] for g in report["groups"]] == ["none", "day"]     # one estimate each
    for g in report["groups"]:
        assert g["criteria"]["all"]["n"] == 2 and g["reliability"]["runs"] == 10
        for r in list(g["criteria"].values()) + [{"worst_joint": g["binds_at_joint"], "worst_station": g["binds_at_station"]}]:
            j = r["worst_joint"]
            assert (j is None) == (r["worst_station"] is None)
            assert j is None or (j % 25.0 == 0 and abs(j - r["worst_station"]) <= 12.5)
    md = (tmp_path / "check.md").read_text()
    assert "| c1, none | 30 |" in md and "| c1, day | 30 |" in md
    rows = (tmp_path / "check.csv").read_text().splitlines()
    assert rows[0].startswith("case,scenario,speed_kmh") and any(r.startswith("c1,day,30") for r in rows)
    assert json.loads((tmp_path / "check.json").read_text())["groups"][1]["group"]["scenario"] == "day"
    # the 2 x 2 realisations', and the engine's 10 Monte Carlo guideways per scenario
    assert len(list((tmp_path / "guideways").glob("*_left_vertical.csv"))) == 4 + 2 * 10


@pytest.mark.parametrize("text,field", [
    (spec_text(extra="[components.profile]\nrms = 0.001\n"), "components.profile"),
    (spec_text(extra="[defects.twist]\nuniform = 0.001\nbase_length = 5.0\n"), "defects.twist"),
    (spec_text(scenarios='[scenarios]\nthermal = ["noon"]\n'), "scenarios.thermal[0]"),
    (spec_text(scenarios='[scenarios]\nservice = ["settled", "settled"]\n'), "scenarios.service"),
    (spec_text(ASBUILT.replace("vertical = {uniform = 0.001}", "vertical = {uniform = 0.2}", 1)),
     "asbuilt.supports.vertical.uniform"),
    (spec_text(asbuilt="", scenarios='[scenarios]\nthermal = ["day"]\n'), "scenarios"),
    (spec_text().replace('"run.fade_in" = 4.0', '"run.fade_in" = 4.0, "run.irregularities" = false'), "cases[0].base"),
])
def test_bad_asbuilt_spec_is_one_line_naming_the_field(base_dir, tmp_path, capsys, text, field):
    (base_dir / "bad.toml").write_text(text)
    out = tmp_path / "out"
    assert main(["check-spec", str(base_dir / "bad.toml"), "-o", str(out), "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"maglev-sym: error: {field}"), err
    assert not any(out.rglob("*.h5")) and not (out / "check.md").exists()


def test_both_forms_error_names_both_fields(base_dir):
    from maglev_sym.validation import ConfigError
    (base_dir / "both.toml").write_text(spec_text(extra="[defects.joint_step]\nuniform = 0.001\n"))
    with pytest.raises(ConfigError) as e:
        load_spec(base_dir / "both.toml")
    assert e.value.path == "defects.joint_step" and "asbuilt.joints.step" in str(e.value)


def test_default_scenarios_are_none_and_every_thermal_state(base_dir):
    (base_dir / "default.toml").write_text(spec_text(scenarios=""))
    spec = load_spec(base_dir / "default.toml")
    assert spec.scenarios == [("none", None), ("day", None), ("night", None)]
    (base_dir / "service.toml").write_text(spec_text(scenarios='[scenarios]\nthermal = ["day"]\n'
                                                               'service = ["none", "settled"]\n'))
    assert load_spec(base_dir / "service.toml").scenarios == [("day", None), ("day", "settled")]


@pytest.mark.parametrize("name", ["paper_guideway_asbuilt_check", "paper_guideway_asbuilt_quick"])
def test_paper_asbuilt_checks_are_the_paper_spec(name):
    """The paper check files take the [asbuilt] of paper_guideway_asbuilt.toml by file name and the
    cases, speeds and criteria of paper_guideway_spec.toml (reference: the two files read directly)."""
    from maglev_sym.guideway.asbuilt import load_asbuilt
    spec = load_spec(REPO / "studies" / f"{name}.toml")
    old = load_spec(REPO / "studies" / "paper_guideway_spec.toml")
    assert spec.asbuilt == load_asbuilt(REPO / "studies" / "paper_guideway_asbuilt.toml")[0]
    assert spec.criteria == old.criteria and not spec.components and not spec.defects
    assert [(c.label, c.base, c.speeds) for c in spec.cases] == [(c.label, c.base, c.speeds) for c in old.cases]
    states = [("none", None), ("day", None), ("night", None)]
    assert spec.scenarios == (states if name.endswith("quick") else
                              [(t, s) for t, _ in states for s in (None, "settled")])


def test_asbuilt_file_reference_must_exist(base_dir):
    from maglev_sym.validation import ConfigError
    (base_dir / "ref.toml").write_text('asbuilt = "nowhere.toml"\n' + spec_text(asbuilt=""))
    with pytest.raises(ConfigError, match="^asbuilt: file .*nowhere.toml.* not found"):
        load_spec(base_dir / "ref.toml")


def test_check_realisation_is_the_asbuilt_commands(base_dir, tmp_path):
    """Reference: `maglev-sym asbuilt SPEC --case day --realisation 2 --length L` (the command a
    guideway engineer draws with): its rail files are byte for byte the check's realisation 2 by day."""
    spec = load_spec(base_dir / "spec.toml")
    study, _ = build_study(spec, tmp_path / "guideways")
    run = study.runs[3]
    assert run.params["scenario"] == "day" and run.params["seeds"] == 2
    length = run.cfg.guideway.length
    assert main(["asbuilt", str(base_dir / "spec.toml"), "-o", str(tmp_path / "cmd.h5"), "--case", "day",
                 "--realisation", "2", "--length", f"{length:g}"]) == 0
    for m in run.resolved["guideway"]["irregularities"]["measured"]:
        mine = Path(m["file"]).read_bytes()
        assert mine == (tmp_path / f"cmd_{m['rail']}_{m['direction']}.csv").read_bytes(), m


def test_tolerance_search_value_is_the_spec_with_that_value(base_dir, tmp_path):
    """A searched [asbuilt] tolerance (the joint step at 2 mm) gives the run of the spec file written
    with that value (reference: the edited text, parsed by schema.py): the same run id."""
    from maglev_sym.acceptance.draw import new_study, spec_groups, group_runs
    spec = load_spec(base_dir / "spec.toml")
    assert spec.tolerances()[:4] == ["asbuilt.supports.vertical", "asbuilt.supports.lateral", "asbuilt.joints.step",
                                     "asbuilt.joints.offset"]
    assert spec.specified("asbuilt.joints.step") == 0.001
    g, where = spec_groups(spec)[1]
    searched = group_runs(spec, new_study(spec), g, where, [1], {"asbuilt.joints.step": 0.002}, {},
                          guideways=tmp_path)[0]
    (base_dir / "step2.toml").write_text(spec_text(ASBUILT.replace("step = {uniform = 0.001}", "step = {uniform = 0.002}")))
    edited = load_spec(base_dir / "step2.toml")
    ref = group_runs(edited, new_study(edited), spec_groups(edited)[1][0], where, [1], None, {}, guideways=tmp_path)[0]
    plain = group_runs(spec, new_study(spec), g, where, [1], None, {}, guideways=tmp_path)[0]
    assert searched.run_id == ref.run_id != plain.run_id


def test_tolerance_command_on_an_asbuilt_spec(base_dir, tmp_path, capsys, on_cluster):
    (base_dir / "tol.toml").write_text(spec_text(scenarios='[scenarios]\nthermal = ["day"]\n', count=1) +
                                       '[tolerance]\nparameters = ["asbuilt.joints.step"]\nstart = 1.0\nmax = 4.0\n'
                                       'rtol = 0.5\nmax_evaluations = 2\n')
    out = tmp_path / "tol"
    assert main(["tolerance", str(base_dir / "tol.toml"), "-o", str(out), *on_cluster, "--no-progress"]) == 0
    report = json.loads((out / "tolerance.json").read_text())
    (row,) = report["rows"]
    assert row["group"] == {"case": "c1", "scenario": "day", "run.speed_kmh": 30.0}
    assert row["parameter"] == "asbuilt.joints.step" and row["specified"] == 0.001
    # 10 runs over 12.5 m cannot show 1e-6 per km (the engine's rule): factor 1 fails, the search shrinks
    assert [(e["factor"], e["passed"]) for e in row["evaluations"]] == [(0.5, False), (1.0, False)]
    assert row["binding"] in ("contact", "let_go", "lateral_clearance") and row["outcome"] == "fails (search stopped)"
    assert "| c1, day | 30 | asbuilt.joints.step | 1 mm |" in (out / "tolerance.md").read_text()
    assert (out / "tolerance.csv").read_text().splitlines()[1].startswith("c1,day,30.0,asbuilt.joints.step,m,0.001")
