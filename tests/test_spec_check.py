"""`maglev-sym check-spec`: the reliability engine decides (a spec passes when the upper end of each
safety criterion's 95 % interval per km-passage is below its target; reference for the bound:
scipy.stats.binomtest's exact interval of 0 failures in the Monte Carlo runs, mapped per km by hand),
and the spec's realisations stay as evidence: a zero-tolerance spec passes every realisation with
P = 1 yet fails the engine's rule at 1e-6, the same spec passes at a target its runs can show, an
absurd one fails, the P(pass) interval is Clopper-Pearson, a SIGKILLed and resumed check writes the
same report, and bad specs are refused before anything runs. The spec tolerance search judges each
factor by the same rule (its boundary checked against the runs' gaps in the index). Runs: paper
case 1 on the bogie model, 2.6 s from its tangent (Sperling needs >= 2 s), or 6 s at 60 km/h (100 m,
so that 10 runs can show a per-km bound below 1); Monte Carlo with 10 runs per estimate."""
import json
import math
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
from scipy.stats import binomtest

from conftest import paper_case1_inline, sigkill
from maglev_sym.acceptance.reliability.spec_check import run_check
from maglev_sym.acceptance.draw import build_study
from maglev_sym.acceptance.spec import load_spec
from maglev_sym.acceptance.stats import cp_interval
from maglev_sym.cli import main
from maglev_sym.guideway.defects import SpanDefects
from maglev_sym.guideway.irregularity import leaves

REPO = Path(__file__).resolve().parents[1]
STUDIES = REPO / "studies"
CRITERIA = ('[criteria]\nlateral_offset = 0.010\nvertical_gap = true\ncoil_voltage = true\n'
            'sperling_vertical = 2.5\n')


RELIABILITY = '[reliability]\nmethod = "monte-carlo"\nbudget = 10\nblock = 5\n'


def spec_text(components="", defects="", count=3, criteria=CRITERIA, duration=2.6, speed=30.0,
              reliability=RELIABILITY):
    return (f'[[cases]]\nlabel = "c1"\nbase = "base.toml"\nspeeds_kmh = [{speed}]\n'
            f'set = {{"run.duration" = {duration}, "run.fade_in" = 4.0}}\n'
            f'[realisations]\ncount = {count}\n{components}{defects}{criteria}{reliability}')


def mc_upper_per_km(runs, length_km):
    """The per-km upper bound of 0 failures in ``runs`` Monte Carlo runs over ``length_km``:
    binomtest's exact upper end per passage, P_km = 1 - (1 - P_L)^(1/L) (estimate.py's map, by hand)."""
    hi = binomtest(0, runs).proportion_ci(confidence_level=0.95, method="exact").high
    return 1.0 - (1.0 - hi) ** (1.0 / length_km)


ZERO = spec_text("[components.alignment]\nrms = 0.0\n[components.gauge]\nrms = 0.0\n[components.profile]\nrms = 0.0\n"
                 "[components.cross_level]\nrms = 0.0\n",
                 "[defects.joint_step]\nuniform = 0.0\n[defects.kink_lateral]\nuniform = 0.0\n"
                 "[defects.twist]\nuniform = 0.0\nbase_length = 5.0\n")
ABSURD = spec_text("[components.alignment]\nrms = 0.05\n", "[defects.joint_step]\nuniform = 0.04\ntransition = 0.25\n",
                   count=2)
# 100 m (6 s at 60 km/h, from 20 m: joints at 25, 50, 75, 100 m), a 0.5 mm joint step
SHOWN = spec_text("", "[defects.joint_step]\nuniform = 0.0005\ntransition = 0.25\n", count=2,
                  criteria="[criteria]\nlateral_offset = 0.010\nvertical_gap = true\n", duration=6.0, speed=60.0)


@pytest.fixture(scope="module")
def base_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("spec")
    paper_case1_inline(d)
    for name, text in (("zero.toml", ZERO), ("absurd.toml", ABSURD), ("shown.toml", SHOWN)):
        (d / name).write_text(text)
    return d


@pytest.fixture(scope="module")
def zero(base_dir, engine, tmp_path_factory):
    out = tmp_path_factory.mktemp("zero")
    return out, run_check(base_dir / "zero.toml", out, engine, log=lambda *_: None)


@pytest.mark.parametrize("k,n", [(0, 3), (3, 3), (7, 20), (19, 20), (1, 59)])
def test_pass_interval_is_clopper_pearson(k, n):
    ref = binomtest(k, n).proportion_ci(confidence_level=0.95, method="exact")
    assert cp_interval(k, n, 0.95) == pytest.approx((ref.low, ref.high), abs=1e-12)


def test_zero_tolerances_pass_every_realisation_but_not_the_engines_rule(zero):
    """Every realisation passes every criterion (the old rule passed this spec), but 10 runs bound P per
    km-passage only to 1 - 4e-8, not below 1e-6: check-spec now fails it."""
    out, report = zero
    g = report["groups"][0]
    assert report["passed"] is False and g["reliability"]["passed"] is False
    length = 30.0 / 3.6 * 2.6 / 1000.0
    for name in ("contact", "let_go", "lateral_clearance"):
        e = g["reliability"]["criteria"][name]
        assert (e["runs"], e["method"], e["p_per_km"], e["below_target"]) == (10, "monte-carlo", 0.0, False)
        assert e["ci95"][1] == pytest.approx(mc_upper_per_km(10, length), rel=1e-9) and e["target"] == 1e-6
    assert report["deciding"]["criterion"] in ("contact", "let_go", "lateral_clearance")
    assert "**failed**" in (out / "check.md").read_text()
    assert set(g["criteria"]) == {"lateral_offset", "vertical_gap", "coil_voltage", "sperling_vertical", "all"}
    for k, r in g["criteria"].items():
        assert (r["passes"], r["n"], r["p_pass"]) == (3, 3, 1.0), k
        assert r["ci"] == pytest.approx(list(cp_interval(3, 3, 0.95)))
        assert 0.0 < r["worst_margin"] <= 1.0
    assert g["governing"] in g["criteria"] and math.isfinite(g["criteria"]["lateral_offset"]["worst_station"])
    for name in ("check.md", "check.json", "check.csv", "index.h5"):
        assert (out / name).stat().st_size > 0
    assert (out / "check.png").stat().st_size > 5000
    assert "| c1 | 30 | lateral_offset | <= 10 mm | 3/3 | 1.000 |" in (out / "check.md").read_text()



def test_spec_gap_margin_is_the_tolerance_search_margin(base_dir, zero):
    """One margin for both searches: the spec's lateral_offset and vertical_gap margins of each run,
    from its time series (evaluate_run), against the study tolerance search's margin of the same run
    from its index metrics (batch/metrics.py peaks), with the spec's limits: equal bit for bit."""
    from maglev_sym.acceptance.criteria import Limits, evaluate_run, margin, spec_gap_limits
    from maglev_sym.batch.metrics import run_metrics
    out, report = zero
    spec = load_spec(base_dir / "zero.toml")
    study, _ = build_study(spec)
    criteria = {"lateral_offset": 0.010, "vertical_gap": None}
    for r in study.runs:
        path = out / "runs" / f"{r.run_id}.h5"
        metrics = run_metrics(path)
        e = evaluate_run(path, metrics, criteria, r.cfg)
        lim = Limits(0.010, *spec_gap_limits(criteria, r.cfg), r.cfg.magnet.c0)
        assert margin(metrics, lim) == min(e["lateral_offset"]["margin"], e["vertical_gap"]["margin"])

def test_absurd_tolerances_fail(base_dir, engine, tmp_path):
    report = run_check(base_dir / "absurd.toml", tmp_path, engine, log=lambda *_: None)
    g = report["groups"][0]
    assert report["passed"] is False and report["deciding"]["upper"] > report["deciding"]["target"]
    assert g["criteria"]["all"]["passes"] == 0
    assert g["criteria"]["all"]["ci"][1] == pytest.approx(binomtest(0, 2).proportion_ci(method="exact").high)
    gov = g["criteria"][g["governing"]]
    assert gov["passes"] == 0 and (gov["worst_margin"] is None or gov["worst_margin"] < 0)   # None: -inf


def test_the_engine_decides_and_names_the_criterion_and_joint(base_dir, tmp_path, capsys, on_cluster):
    """The same spec and runs (the second call resumes from the run cache): at the default target
    1e-6 check-spec exits 1, at --target 0.99 (above 10 failure-free runs' per-km bound over 100 m,
    0.975) it exits 0. The deciding criterion is the one with the largest upper / target, its joint
    the joint passed (25, 50, 75, 100 m: the 25 m grid from 0 m on the route 20-120 m) nearest to its
    least margin; check.md and check.json name both."""
    out = tmp_path / "shown"
    argv = ["check-spec", str(base_dir / "shown.toml"), "-o", str(out), *on_cluster, "--no-progress"]
    assert main(argv) == 1
    failed = json.loads((out / "check.json").read_text())
    assert main(argv + ["--target", "0.99"]) == 0
    report = json.loads((out / "check.json").read_text())
    capsys.readouterr()
    bound = mc_upper_per_km(10, 0.1)
    assert 0.97 < bound < 0.99
    for rep, target in ((failed, 1e-6), (report, 0.99)):
        g = rep["groups"][0]
        assert g["criteria"]["all"]["passes"] == 2                 # every realisation passes either way
        crit = g["reliability"]["criteria"]
        assert set(crit) == {"contact", "let_go", "lateral_clearance"} and set(g["reliability"]["headroom"]) == {"coil_voltage"}
        for e in crit.values():
            assert e["ci95"][1] == pytest.approx(bound, rel=1e-9) and e["target"] == target
            assert e["below_target"] is (target == 0.99)
        d = rep["deciding"]
        assert d["criterion"] == max(crit, key=lambda k: crit[k]["ci95"][1] / crit[k]["target"])
        assert d["upper"] == crit[d["criterion"]]["ci95"][1] and d["ratio"] == pytest.approx(bound / target)
        s = crit[d["criterion"]]["worst_station_seen"]
        assert d["station"] == s and d["joint"] == min((25.0, 50.0, 75.0, 100.0), key=lambda j: abs(j - s))
    assert failed["passed"] is False and report["passed"] is True
    md = (out / "check.md").read_text()
    assert md.count("**passed**") == 1 and f"Deciding: `{d['criterion']}` at c1 60 km/h" in md
    assert f"(nearest joint {d['joint']:g} m)" in md and f"| **{d['criterion']}** (deciding) | safety |" in md
    rows = (out / "check.csv").read_text().splitlines()
    assert rows[0].startswith("case,scenario,speed_kmh,criterion,source")
    assert any(r.startswith(f"c1,,60.0,{d['criterion']},reliability,safety,") and ",True,True," in r for r in rows)


def test_the_spec_reaches_the_runs(base_dir):
    """Component r.m.s. (reference: the sampled profile's standard deviation over one period) and
    defect draws (inside +- tolerance, different per realisation)."""
    (base_dir / "levels.toml").write_text(spec_text("[components.alignment]\nrms = 0.002\n",
                                                    "[defects.joint_step]\nuniform = 0.0007\n", count=2))
    study, _ = build_study(load_spec(base_dir / "levels.toml"))
    s = np.arange(0.0, 256.0, 0.05)
    draws = []
    for r in study.runs:
        comps = r.cfg.guideway.irregularities.components
        assert np.std(comps["alignment"].evaluate(s)) == pytest.approx(0.002, rel=1e-3)
        steps = [d.values for w, p in leaves(comps["profile"]) if isinstance(p, SpanDefects)
                 for d in p.defects if d.name == "joint_step"]
        assert len(steps) == 1 and np.all(np.abs(steps[0]) <= 0.0007) and np.max(np.abs(steps[0])) > 0.0002
        draws.append(steps[0])
    assert not np.allclose(draws[0], draws[1])


@pytest.mark.parametrize("text,field", [
    (spec_text("[components.alignment]\nrms = -0.001\n"), "components.alignment.rms"),
    (spec_text("", "[defects.joint_step]\nuniform = -0.001\n"), "defects.joint_step.uniform"),
    (spec_text("[components.alignmnet]\nrms = 0.001\n"), "components.alignmnet"),
    (spec_text("", "[defects.joint_stepp]\nuniform = 0.001\n"), "defects.joint_stepp"),
    (spec_text("", "[defects.joint_step]\nuniform = 0.001\ntransition = 20.0\n"), "defects.joint_step.transition"),
    (spec_text(criteria="[criteria]\n"), "criteria"),
    (spec_text(criteria=""), "spec.criteria"),
])
def test_bad_spec_is_one_line_naming_the_field_and_touches_nothing(base_dir, tmp_path, capsys, text, field):
    (base_dir / "bad.toml").write_text(text)
    out = tmp_path / "out"
    out.mkdir()
    (out / "check.md").write_text("earlier result\n")
    assert main(["check-spec", str(base_dir / "bad.toml"), "-o", str(out), "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"maglev-sym: error: {field}:"), err
    assert [p.name for p in out.iterdir()] == ["check.md"] and (out / "check.md").read_text() == "earlier result\n"


def test_sigkill_and_resume_give_the_same_report(base_dir, engine, zero, tmp_path):
    out = tmp_path / "killed"
    proc = subprocess.Popen([sys.executable, "-m", "maglev_sym.cli", "check-spec", str(base_dir / "zero.toml"),
                             "-o", str(out), "--workers", "1", "--no-progress"], cwd=REPO,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, start_new_session=True)
    log = sigkill(proc, lambda: any((out / "runs").glob("*.h5")), timeout=90, group=True)
    done = len(list((out / "runs").glob("*.h5")))
    assert 1 <= done < 3 and not (out / "check.md").exists(), log
    report = run_check(base_dir / "zero.toml", out, engine, log=lambda *_: None)
    ref_out, ref = zero
    assert json.loads(json.dumps(report)) == json.loads((ref_out / "check.json").read_text())
    for name in ("check.md", "check.json", "check.csv"):
        assert (out / name).read_bytes() == (ref_out / name).read_bytes(), name


def test_tolerance_factor_passes_by_the_engines_rule(base_dir, engine, tmp_path):
    """The spec search's predicate is the engine's verdict: a factor on the 1 mm joint step passes when
    the upper bound of each safety criterion is below its target. Contact at 7.5 mm and a target of
    0.99 per km over 100 m: with 10 Monte Carlo runs a factor passes exactly when none of its runs
    goes below 7.5 mm. Reference: the index's min_vertical_gap (batch/metrics.py) of the runs at the
    allowable factor (all >= 7.5 mm) and at the smallest failing one (one or more below)."""
    from maglev_sym.batch.index import read_index
    from maglev_sym.acceptance.reliability.spec_search import run_spec_tolerance
    (base_dir / "tol.toml").write_text(
        spec_text("", "[defects.joint_step]\nuniform = 0.001\ntransition = 0.25\n", count=1, duration=6.0,
                  speed=60.0, criteria="[criteria]\nvertical_gap = true\n",
                  reliability=RELIABILITY + "target_safety = 0.99\n[reliability.criteria]\ncontact = 0.0075\n")
        + '[tolerance]\nparameters = ["defects.joint_step"]\nstart = 1.0\nmin = 0.25\nmax = 4.0\nrtol = 0.5\n')
    report = run_spec_tolerance(base_dir / "tol.toml", tmp_path, engine, log=lambda *_: None)
    (row,) = report["rows"]
    assert row["parameter"] == "defects.joint_step" and row["binding"] == "contact"
    assert row["outcome"] == "bracketed" and row["allowable"] < row["smallest_failing"] <= 1.5 * row["allowable"]
    assert row["binding_joint"] in (25.0, 50.0, 75.0, 100.0)
    ev = {e["factor"]: e for e in row["evaluations"]}
    assert ev[row["factor_allowable"]]["passed"] and not ev[row["factor_failing"]]["passed"]
    assert row["upper_at_allowable"] == pytest.approx(mc_upper_per_km(10, 0.1), rel=1e-9)
    assert ev[row["factor_failing"]]["criteria"]["contact"]["ci95"][1] > 0.99
    idx = read_index(tmp_path / "index.h5")
    f, cmin = idx["params/factor"], idx["metrics/min_vertical_gap"]
    assert (f == row["factor_allowable"]).sum() == 10 == (f == row["factor_failing"]).sum()
    assert (cmin[f == row["factor_allowable"]] >= 0.0075).all() and (cmin[f == row["factor_failing"]] < 0.0075).any()
    assert row["allowable"] == pytest.approx(0.001 * row["factor_allowable"])
    assert "| c1 | 60 | defects.joint_step | 1 mm |" in (tmp_path / "tolerance.md").read_text()
    assert (tmp_path / "tolerance.csv").read_text().startswith("case,scenario,speed_kmh,tolerance")
    assert (tmp_path / "tolerance.png").stat().st_size > 5000


@pytest.mark.parametrize("table,field", [
    ('parameters = ["defects.joint_stp"]', "tolerance.parameters[0]"),
    ('parameters = ["components.gauge"]', "tolerance.parameters[0]"),
    ("lateral_limit = 0.01", "tolerance.lateral_limit"),
    ("seeds = [1, 2]", "tolerance.seeds"),
    ("quantile = 0.9", "tolerance.quantile"),
    ("max = 100.0", "tolerance.max"),
])
def test_bad_tolerance_table_is_refused_before_running(base_dir, tmp_path, capsys, table, field):
    (base_dir / "badtol.toml").write_text(spec_text("[components.alignment]\nrms = 0.001\n",
                                                    "[defects.joint_step]\nuniform = 0.001\n") + f"[tolerance]\n{table}\n")
    out = tmp_path / "out"
    assert main(["tolerance", str(base_dir / "badtol.toml"), "-o", str(out), "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"maglev-sym: error: {field}:"), err
    assert not out.exists()


@pytest.mark.parametrize("label,n", [("case1", 20), ("case2", 20)])
def test_per_case_tolerance_files_are_the_paper_spec(label, n):
    """studies/paper_guideway_tolerance_<case>.toml (the per-case searches of docs/guideway_spec.md) hold
    paper_guideway_spec.toml's case, components, defects, criteria and search settings; only the
    realisations differ, and neither names realisations for the search (the reliability engine
    judges each factor). Reference: the paper spec file itself, read with tomllib."""
    paper = tomllib.loads((STUDIES / "paper_guideway_spec.toml").read_text())
    one = tomllib.loads((STUDIES / f"paper_guideway_tolerance_{label}.toml").read_text())
    assert one["cases"] == [c for c in paper["cases"] if c["label"] == label]
    for key in ("components", "defects", "criteria"):
        assert one[key] == paper[key], key
    assert one["tolerance"] == paper["tolerance"] and "seeds" not in one["tolerance"]
    assert one["realisations"]["count"] == n
    spec = load_spec(STUDIES / f"paper_guideway_tolerance_{label}.toml")
    assert set(spec.tolerances()) == set(one["tolerance"]["parameters"])     # every tolerance is searched
