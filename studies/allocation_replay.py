"""An allocation's report regenerated from the engine's recorded answers (docs/allocation.md §8.1).

    .venv/bin/python studies/allocation_replay.py SPEC.toml RECORDED_DIR -o NEW_DIR

``maglev-sym allocate SPEC.toml -o RECORDED_DIR`` kept, per nonlinear evaluation, the engine's
reliability.json in RECORDED_DIR/evaluations/<digest of the tolerances>/. This runs the same command
with the engine's evaluate() answered from those files instead of from vehicle runs: the loop
(correct.py) replays exactly what it did, since the surrogate and the optimiser are deterministic,
and the report (budget, sensitivities, alpha^2, curves, bands, survey limits) is what the current
code makes of it. A tolerance set the record does not hold (the loop took another path: the code or
the spec changed) stops it with that digest named. The speed bands carry the design speed's scale
([allocation] speed_bands = "surrogate"): the record holds no band evaluations.
"""
from __future__ import annotations

import argparse
import json
import sys
import tomllib
from pathlib import Path

import tomli_w

from maglev_sym.acceptance.allocation import nonlinear
from maglev_sym.cli import main


def _recorded(recorded: Path):
    def evaluate(self, values, speed=None, budget=None):
        d = recorded / nonlinear.EVALUATIONS / nonlinear.folder_name(values, speed, budget)
        if not (d / "reliability.json").is_file():
            raise SystemExit(f"allocation_replay: no recorded evaluation {d.name}: the loop left the record's path")
        report = json.loads((d / "reliability.json").read_text())
        p = nonlinear.p_upper_of(report)
        settings = tomllib.loads((d / "spec.toml").read_text())["reliability"]
        self.evaluations.append({"values": dict(values), "p_upper": {str(v): c for v, c in p.items()},
                                 "runs_computed": 0, "runs": sum(g["runs"] for g in report["groups"]),
                                 "seconds": 0.0, "spec": str(d / "spec.toml"), "method": settings["method"],
                                 "budget": settings["budget"], "seed": settings["seed"],
                                 "design_points": nonlinear.of_report(report, values)})
        return p
    return evaluate


def run(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("spec", type=Path)
    ap.add_argument("recorded", type=Path, help="the recorded allocation's output directory")
    ap.add_argument("-o", "--output", type=Path, required=True)
    a = ap.parse_args(argv)
    doc = tomllib.loads(a.spec.read_text())
    doc.setdefault("allocation", {})["speed_bands"] = "surrogate"
    for c in doc.get("cases", []):
        c["base"] = str((a.spec.parent / c["base"]).resolve())
    a.output.mkdir(parents=True, exist_ok=True)
    spec = a.output / "replayed_spec.toml"
    spec.write_text(tomli_w.dumps(doc))
    nonlinear.NonlinearEngine.evaluate = _recorded(a.recorded.resolve())
    return main(["allocate", str(spec), "-o", str(a.output / "report"), "--workers", "1", "--no-progress"])


if __name__ == "__main__":
    sys.exit(run())
