"""`maglev-sym reliability` with [reliability] roughness_realisations (roughness_average.py,
docs/reliability.md §8.2) on the spec of tests/test_reliability_command.py (paper case 1, bogie,
1.5 s runs, the per-joint defects: an input model that fixes the roughness), Monte Carlo of 10 runs
per realisation.

The key reaches the model: R = 2 runs 10 new vehicle runs on realisation 2's roughness beside
realisation 1's (from the run cache of the R = 1 call: the same runs), and realisation 1's conditional
estimate is the R = 1 call's bit for bit (its reference: the R = 1 call, whose interval
test_reliability_command.py checks against scipy.stats.binomtest). The mean and its interval are
formed as roughness_average.combine states (by hand here with scipy.stats.t and each realisation's
variance from scipy.stats.binomtest's exact interval). R > 1 with Monte Carlo on an as-built spec
(its runs draw their own roughness) exits 2 with one line, before any run (bad counts:
test_reliability_command.py)."""
import json
import math

import pytest
from scipy.stats import binomtest, t

from conftest import paper_case1_inline
from maglev_sym.cli import main
from test_reliability_command import SPEC

CONTACT = "[reliability.criteria]\ncontact = 0.0067\n"      # about half the runs touch (least gaps 6.1-7.9 mm)


@pytest.fixture(scope="module")
def spec_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("relavg")
    paper_case1_inline(d)
    return d


def write(d, name, extra="", criteria=CONTACT):
    (d / name).write_text(SPEC.replace("block = 5\n", "block = 5\n" + extra) + criteria)
    return str(d / name)


def run(spec, out):
    return main(["reliability", spec, "-o", str(out), "--method", "monte-carlo", "--target", "1e-2",
                 "--workers", "2"])


def test_two_realisations_average_the_conditional_estimates(spec_dir, tmp_path):
    out = tmp_path / "out"
    assert run(write(spec_dir, "r1.toml"), out) == 1
    one = json.loads((out / "reliability.json").read_text())
    assert one["roughness_realisations"] == 1 and one["groups"][0]["roughness_realisations"] == [1]
    files = set((out / "runs").glob("*.h5"))
    assert len(files) == 10
    assert run(write(spec_dir, "r2.toml", "roughness_realisations = 2\n"), out) == 1
    two = json.loads((out / "reliability.json").read_text())
    g = two["groups"][0]
    assert two["roughness_realisations"] == 2 and g["roughness_realisations"] == [1, 2]
    assert len(set((out / "runs").glob("*.h5")) - files) == 10 and g["runs"] == 20
    for name, e in g["criteria"].items():
        first, second = e["extra"]["realisations"]
        ref = one["groups"][0]["criteria"][name]
        assert (first["realisation"], second["realisation"]) == (1, 2)
        assert (first["p"], first["ci95_passage"], first["runs"]) == (ref["p"], ref["ci95_passage"], ref["runs"])
        assert e["runs"] == 20 and e["method"] == "monte-carlo"
        p = [first["p"], second["p"]]
        mean = sum(p) / 2
        assert e["p"] == pytest.approx(mean)
        # each realisation's variance from its exact binomial upper end (scipy.stats.binomtest)
        own = [((binomtest(x["extra"]["failures"], 10).proportion_ci(method="exact").high - x["p"]) / 1.96) ** 2
               for x in (first, second)]
        var = max((p[0] - p[1]) ** 2 / 4, sum(own) / 4)
        assert e["extra"]["variance"] == pytest.approx(var, rel=1e-4)
        q = t.ppf(0.975, 1)
        assert (mean > 0) == (name == "contact")        # both branches of the interval
        if mean > 0:
            s = q * math.sqrt(math.log1p(var / mean ** 2))
            assert e["ci95_passage"] == pytest.approx([mean * math.exp(-s), min(mean * math.exp(s), 1.0)], rel=1e-4)
        else:
            assert e["ci95_passage"] == pytest.approx([0.0, min(q * math.sqrt(var), 1.0)], rel=1e-4)
    md = (out / "reliability.md").read_text()
    assert "averaged over 2 roughness realisation(s)" in md
    assert "| c1 | 30 | contact | 2 |" in md


def test_monte_carlo_on_an_as_built_spec_takes_one_realisation(tmp_path, capsys):
    from vehicle_reliability_case import SPEC as ASBUILT
    paper_case1_inline(tmp_path)
    (tmp_path / "spec.toml").write_text(ASBUILT + "[reliability]\nroughness_realisations = 2\n")
    rc = main(["reliability", str(tmp_path / "spec.toml"), "-o", str(tmp_path / "o"), "--method", "monte-carlo"])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and err.startswith("maglev-sym: error: reliability.roughness_realisations:") and "\n" not in err
    assert not list((tmp_path / "o").glob("runs/*.h5"))
