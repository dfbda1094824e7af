"""`maglev-sym reliability` (cli/reliability.py): bad input exits 2 with one line naming
the field before any run; a Monte Carlo estimate of paper case 1 (bogie, 1.5 s runs, 10 runs) writes
reliability.json/md/png with per criterion p_per_km, ci95 (the exact binomial interval, reference
scipy.stats.binomtest), runs and method, exits 1 when a safety bound is above the target, and a second
call resumes from the run cache without computing a run."""
import json

import pytest
from scipy.stats import binomtest

from conftest import CASE1_SHORT, paper_case1_inline
from maglev_sym.acceptance.reliability.estimate import per_km
from maglev_sym.cli import main

SPEC = (CASE1_SHORT + '[realisations]\ncount = 1\n'
        '[defects.joint_step]\nuniform = 0.006\ntransition = 0.25\n[criteria]\nlateral_offset = 0.010\n'
        '[reliability]\nbudget = 10\nblock = 5\n')


@pytest.fixture(scope="module")
def spec_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("relcmd")
    paper_case1_inline(d)
    return d


def write(d, name, extra=""):
    (d / name).write_text(SPEC + extra)
    return str(d / name)


@pytest.mark.parametrize("extra,args,field", [
    ("bogus = 1\n", [], "reliability.bogus"),
    ("seed = -1\n", [], "reliability.seed"),
    ("[reliability.criteria]\nlevitation_margin = {threshold = 0.1}\n", [],
     "reliability.criteria.levitation_margin.current_limit"),
    ("", ["--target", "2"], "--target"),
    ("roughness_realisations = 0\n", [], "reliability.roughness_realisations"),
    ("roughness_realisations = 2\n", ["--method", "extremes"], "reliability.roughness_realisations"),
    ("", ["--method", "extremes"], "reliability.budget"),      # 10 runs over one joint: 10 windows of 200
])
def test_bad_input_exits_2(spec_dir, tmp_path, capsys, extra, args, field):
    rc = main(["reliability", write(spec_dir, "bad.toml", extra), "-o", str(tmp_path / "o"), *args])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and err.startswith(f"maglev-sym: error: {field}:") and "\n" not in err
    assert not (tmp_path / "o").exists()


def test_monte_carlo_report_and_resume(spec_dir, tmp_path, capsys, on_cluster):
    spec = write(spec_dir, "mc.toml", "[reliability.criteria]\ncontact = 0.0045\n")
    out = tmp_path / "out"
    rc = main(["reliability", spec, "-o", str(out), "--method", "monte-carlo", "--target", "1e-2", *on_cluster])
    assert rc == 1                                  # 10 runs cannot bound P per km below 1e-2
    rep = json.loads((out / "reliability.json").read_text())
    g = rep["groups"][0]
    assert (g["case"], g["speed_kmh"], g["inputs"]) == ("c1", 30.0, 3)
    assert set(g["criteria"]) == {"contact", "let_go", "lateral_clearance"} and set(g["headroom"]) == {"coil_voltage"}
    c, lg = g["criteria"]["contact"], g["criteria"]["let_go"]      # the touch: at most their sum
    assert g["touch"]["upper_at_most"] == pytest.approx(min(1.0, c["ci95"][1] + lg["ci95"][1]))
    for name, e in g["criteria"].items():
        k = e["extra"]["failures"]
        ref = binomtest(k, 10).proportion_ci(confidence_level=0.95, method="exact")
        assert e["ci95_passage"] == pytest.approx([ref.low, ref.high], abs=1e-9)
        assert e["ci95"] == pytest.approx([per_km(ref.low, g["length_km"]), per_km(ref.high, g["length_km"])])
        assert (e["runs"], e["method"], e["kind"]) == (10, "monte-carlo", "safety")
        assert e["p_per_km"] == pytest.approx(per_km(k / 10, g["length_km"]))
    assert g["runs"] == 10 and len(list((out / "runs").glob("*.h5"))) == 10
    assert g["geometry"]["defects"]["joint_step"]["station"] == [0.0, 25.0, 50.0]
    assert (out / "reliability.png").stat().st_size > 5000
    assert "| c1 | 30 | contact | safety | 0.0045 m |" in (out / "reliability.md").read_text()
    d = rep["deciding"]                  # verdict.py: the largest upper bound over its target
    assert d["upper"] / d["target"] == max(e["ci95"][1] / e["target"] for e in g["criteria"].values())
    assert f"Deciding: `{d['criterion']}` at c1 30 km/h" in (out / "reliability.md").read_text()
    mtimes = {p.name: p.stat().st_mtime_ns for p in (out / "runs").glob("*.h5")}
    capsys.readouterr()
    assert main(["reliability", spec, "-o", str(out), "--method", "monte-carlo", "--target", "1e-2",
                 *on_cluster]) == 1
    assert {p.name: p.stat().st_mtime_ns for p in (out / "runs").glob("*.h5")} == mtimes
    assert json.loads((out / "reliability.json").read_text()) == rep


def test_the_parser_offers_exactly_the_estimators_methods():
    """cli/reliability.py lists the methods for its parser (so that the CLI does not import OpenTURNS
    at start-up); the reference is the estimators' own list, acceptance/reliability/settings.py."""
    from maglev_sym.acceptance.reliability.settings import METHODS
    from maglev_sym.cli import reliability
    assert reliability.METHODS == METHODS


def test_extremes_on_a_route_without_joints_is_refused_naming_the_run():
    """A route that passes no girder joint has no window to fit: refused before any run, naming
    run.duration (before, classed_extremes raised an IndexError after every run was spent)."""
    from types import SimpleNamespace
    from maglev_sym.acceptance.reliability.assess import _check_windows
    from maglev_sym.validation import ConfigError
    import numpy as np
    settings = SimpleNamespace(budget=100, joints_per_block=10)
    with pytest.raises(ConfigError) as e:
        _check_windows(SimpleNamespace(joints_passed=np.array([])), settings, "c1 at 6 km/h")
    assert e.value.field == "run.duration"
    _check_windows(SimpleNamespace(joints_passed=np.array([25.0, 50.0])), settings, "c1")     # 200 windows
    with pytest.raises(ConfigError) as e:
        _check_windows(SimpleNamespace(joints_passed=np.array([25.0])), settings, "c1")
    assert e.value.field == "reliability.budget" and ">= 200" in str(e.value)
