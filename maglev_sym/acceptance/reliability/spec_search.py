"""``maglev-sym tolerance SPEC.toml``'s work on an Engine: acceptance/spec_tolerance.py's searches (its
docstring states the search), each factor judged by the reliability engine's verdict
(spec_check.engine_verdict: assess.py judged by verdict.py), driven by acceptance/driver.py."""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from ..draw import GUIDEWAYS, new_study
from ..driver import run_search
from ..recording import RecordingEngine
from ..report_set import json_safe
from ..search_settings import SearchSettings
from ..spec import Spec, load_spec
from ..spec_tolerance import Row, parse_spec_tolerance, row_json, validate, with_tolerance
from ..spec_tolerance_report import write_report
from .assess import make_plan
from .spec_check import engine_verdict, settings_of

__all__ = ["SpecSearch", "run_spec_tolerance"]


@dataclass
class SpecSearch:
    """A spec's tolerance searches as driver.py runs them (a SearchProblem); the searched value is a
    factor on each tolerance's specified value, judged by the reliability engine (module docstring):
    ``runs_at`` asks for no runs of its own, ``judge`` runs the engine's."""
    spec: Spec
    settings: SearchSettings
    reliability: object                  # reliability/settings.Settings
    engine: RecordingEngine
    out_dir: Path
    rows: list
    log: object = print
    plans: dict = field(default_factory=dict)     # (parameter, factor) -> make_plan of the scaled spec
    name: str = "factor"

    def runs_at(self, row: Row, f) -> list:
        return []

    def judge(self, row: Row, f, runs, results, runs_dir) -> list:
        """[(the engine's verdict at ``f``, its margin)]; the runs it spent go into ``results`` (the
        driver's, which DIR/index.h5 and timing.csv are written from)."""
        key = (row.parameter, f)
        spec = with_tolerance(self.spec, row.parameter, f * self.spec.specified(row.parameter))
        if key not in self.plans:
            self.plans[key] = make_plan(spec, self.reliability, self.out_dir / GUIDEWAYS)
        (item,) = [p for p in self.plans[key] if p[0].params == row.group.params]
        (v,), _, spent = engine_verdict(spec, self.reliability, [item], self.out_dir, self.engine, self.log)
        for r in spent.runs.values():
            r.params |= {"tolerance": row.parameter, "factor": f}
        results.update(spent.results)
        row.errors += sum(1 for m in spent.results.values() if str(m.get("status", "")).startswith("error"))
        row.verdicts[f] = v
        d = v["deciding"]
        margin = -math.inf if d is None else math.log10(d["target"] / d["upper"]) if d["upper"] else math.inf
        return [(v["passed"], margin)]

    def index(self, evaluated) -> tuple:
        """Every run the engine spent, in the order it spent them."""
        runs = list(self.engine.runs.values())
        for i, r in enumerate(runs):
            r.index = i
        study = new_study(self.spec)
        return self.spec.name, [c for c in study.columns if c != "seeds"] + ["tolerance", "factor", "seeds"], runs, self.spec.text


def run_spec_tolerance(spec, out_dir, engine, log=print, settings=None) -> dict:
    """The searches (module docstring); returns the report's JSON content (also DIR/tolerance.json).
    ``spec``: a path or a Spec; ``settings``: its reliability settings (default spec_check.settings_of)."""
    if not isinstance(spec, Spec):
        spec = load_spec(spec)
    params, s = parse_spec_tolerance(spec)
    out_dir = Path(out_dir)
    reliability = settings_of(spec) if settings is None else settings
    rows = validate(spec, params, s, guideways=out_dir / GUIDEWAYS)
    problem = SpecSearch(spec, s, reliability, RecordingEngine(engine), out_dir, rows, log)
    run_search(problem, out_dir, engine, log)
    report = json_safe({"spec": spec.name, "rule": "the reliability engine's verdict (acceptance/reliability/verdict.py)",
                        "reliability": {"method": reliability.method, "targets": reliability.targets,
                                        "budget": reliability.budget, "seed": reliability.seed,
                                        "roughness_realisations": reliability.roughness_realisations},
                        "rtol": s.rtol, "range": [s.vmin, s.vmax],
                        "rows": [row_json(r, spec) for r in problem.rows]})
    write_report(report, out_dir)
    return report
