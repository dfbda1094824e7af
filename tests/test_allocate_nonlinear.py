"""``maglev-sym allocate`` with the nonlinear reliability engine deciding (the default engine) on a
small case: paper case 1 on the as-built paper spec, bogie model, 1.5 s runs (one joint passed),
per-joint extremes of 20 runs per evaluation, 2 workers, target 1e-4. The allocation is judged by the engine's
own evaluation (allocation.json against DIR/evaluations/*/reliability.json, which assess.py wrote);
a second call resumes from DIR/runs without computing a run; and ``maglev-sym reliability`` on the
allocated_spec.toml with another seed (other runs) confirms every safety bound below its target.
Its speed bands carry the design speed's scale (``speed_bands = "surrogate"``: 1.5 s runs pass no
joint at the slower band speeds; test_allocation_speed_bands.py runs the bands).

The spec file's [allocation] loop settings reach the result: max_iterations = 1 and trust = 1.5 in
place of 2 and 2 give one iteration, each tolerance within 1.5 x its start, and another accepted
spec. Every command runs on the module's one cluster (conftest on_cluster)."""
import json
import math
from pathlib import Path

import pytest

from conftest import CASE1_SHORT, paper_asbuilt_tables, spec_beside_case1
from maglev_sym.cli import main

TARGET = 1e-4        # per km-passage: what 20 runs over one joint can show (the engine's bound is ~1e-5 there)
SPEC = ('name = "small"\n' + CASE1_SHORT + '[realisations]\ncount = 1\n'
        '[scenarios]\nthermal = ["none"]\n[criteria]\nlateral_offset = 0.010\n'
        '[reliability]\nmethod = "extremes"\nbudget = 20\nblock = 10\nseed = 1\nextremes = {block = 1}\n'
        '[allocation]\ntarget_safety = 1e-4\nmax_iterations = 2\nmargin = 2.0\nspeed_bands = "surrogate"\n'
        + paper_asbuilt_tables())


@pytest.fixture(scope="module")
def allocated(tmp_path_factory, on_cluster):
    d = tmp_path_factory.mktemp("allocate_nonlinear")
    spec_beside_case1(d, SPEC)
    out = d / "out"
    rc = main(["allocate", str(d / "spec.toml"), "-o", str(out), *on_cluster, "--no-progress", "-q"])
    return d, out, rc


def test_the_engine_decides_and_its_evaluation_is_what_is_reported(allocated):
    d, out, rc = allocated
    r = json.loads((out / "allocation.json").read_text())
    assert rc == 0 and r["engine"] == "nonlinear" and r["decided_by"] == "nonlinear reliability engine"
    chosen = [h for h in r["iterations"] if h["passed"] and h["values"] == pytest.approx(r["allocated"], rel=1e-12)]
    assert len(chosen) == 1 and chosen[0]["cost"] == min(h["cost"] for h in r["iterations"] if h["passed"])
    last = chosen[0]
    rel = json.loads((Path(last["spec"]).parent / "reliability.json").read_text())
    safety = {n: e for n, e in rel["groups"][0]["criteria"].items() if e["kind"] == "safety"}
    assert set(safety) == {"contact", "let_go", "lateral_clearance"}
    for name, e in safety.items():
        assert last["p_upper"]["30.0"][name] == pytest.approx(e["ci95"][1]) and e["ci95"][1] <= TARGET / 2
        assert e["target"] == TARGET            # the allocation's target reached the engine
    assert r["runs"] == 20 * len(r["iterations"]) and r["runs_computed"] == r["runs"]
    assert r["settings"] == {"method": "extremes", "budget": 20, "seed": 1}
    assert "Engine: nonlinear (decided by: nonlinear reliability engine)" in (out / "allocation.md").read_text()


def test_a_second_call_resumes_without_a_new_run(allocated, on_cluster):
    d, out, _ = allocated
    before = {p.name: p.stat().st_mtime_ns for p in (out / "runs").glob("*.h5")}
    r0 = json.loads((out / "allocation.json").read_text())
    assert main(["allocate", str(d / "spec.toml"), "-o", str(out), *on_cluster, "--no-progress", "-q"]) == 0
    r = json.loads((out / "allocation.json").read_text())
    assert r["runs_computed"] == 0 and r["runs"] == r0["runs"] and r["allocated"] == r0["allocated"]
    assert {p.name: p.stat().st_mtime_ns for p in (out / "runs").glob("*.h5")} == before


def test_reliability_on_the_allocated_spec_with_another_seed_confirms_it(allocated, on_cluster):
    d, out, _ = allocated
    conf = d / "confirm"
    rc = main(["reliability", str(out / "allocated_spec.toml"), "-o", str(conf), "--seed", "2", *on_cluster,
               "--no-progress", "-q"])
    rep = json.loads((conf / "reliability.json").read_text())
    assert rep["seed"] == 2 and rc == 0 and rep["passed"]
    runs = {p.name for p in (conf / "runs").glob("*.h5")}
    assert runs.isdisjoint({p.name for p in (out / "runs").glob("*.h5")})      # other seeds: other runs
    for e in rep["groups"][0]["criteria"].values():
        if e["kind"] == "safety":
            assert e["ci95"][1] <= TARGET and e["target"] == TARGET and e["runs"] == 20


def test_the_spec_files_loop_settings_reach_the_result(allocated, on_cluster):
    """max_iterations and trust of [allocation] (settings.loop_settings) in the spec file, against the
    module's allocation at 2 and 2 (the reference: its own iterations). Its first iteration held
    tolerances at the trust region's bound, so only the limit can stop the loop after one; its first
    step doubled a tolerance, which trust = 1.5 forbids."""
    d, out, _ = allocated
    ref = json.loads((out / "allocation.json").read_text())
    assert len(ref["iterations"]) == 2 and ref["iterations"][0]["held"]
    assert max(ref["allocated"][n] / x for n, x in ref["start"].items()) == pytest.approx(2.0)
    spec = SPEC.replace("max_iterations = 2\n", "max_iterations = 1\ntrust = 1.5\n")
    assert spec != SPEC
    (d / "loop.toml").write_text(spec)
    main(["allocate", str(d / "loop.toml"), "-o", str(d / "loop"), *on_cluster, "--no-progress", "-q"])
    r = json.loads((d / "loop" / "allocation.json").read_text())
    assert (len(r["iterations"]), r["max_iterations"], r["trust"]) == (1, 1, 1.5) and r["iterations"][0]["held"]
    first = r["iterations"][0]["values"]
    ratios = [math.log(first[n] / x) for n, x in r["start"].items()]
    assert max(map(abs, ratios)) == pytest.approx(math.log(1.5))
    assert r["runs"] == 20 and r["status"] == 0 and r["allocated"] == pytest.approx(first, rel=1e-12)
    assert r["allocated"] != pytest.approx(ref["allocated"], rel=1e-3)
    assert (d / "loop" / "allocated_spec.toml").read_text() != (out / "allocated_spec.toml").read_text()
