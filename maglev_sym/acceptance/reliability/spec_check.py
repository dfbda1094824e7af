"""``maglev-sym check-spec``'s work on an Engine (docs/reliability.md §7).

The verdict is the reliability engine's: per case, speed (and as-built scenario) each criterion's
P per km-passage with its 95 % interval (assess.py, with the spec's [reliability] settings), judged
by verdict.py: the spec passes when the upper end of every safety interval is below its target; the
deciding criterion (upper bound nearest to or furthest over its target) and its joint are named.
The spec's own realisations are run too and judged by its [criteria] (acceptance/check.py), as
evidence beside the verdict, not as its rule, each worst margin with the joint nearest to it. Then
DIR/index.h5 of every run, the realisations' and the engine's (batch/index.py), and the report
(acceptance/check_report.py)."""
from __future__ import annotations

import tomllib
from pathlib import Path

from ..check import describe_tolerances, realisations
from ..check_report import write_report
from ..criteria import spec_gap_limits
from ..draw import GUIDEWAYS, build_study
from ..recording import RecordingEngine
from ..spec import Spec, load_spec
from .assess import assess, make_plan
from .settings import parse_settings
from .verdict import decide, nearest_joint

__all__ = ["ENGINE_FIELDS", "engine_verdict", "run_check", "settings_of"]

#: what a report keeps of each estimate (assess.py's entries)
ENGINE_FIELDS = ("kind", "threshold", "unit", "source", "target", "p_per_km", "ci95", "below_target", "runs",
                 "method", "interval", "worst_margin_seen", "worst_station_seen", "worst_joint_seen")


def settings_of(spec: Spec, method=None, target=None, budget=None):
    """The reliability settings of the spec's [reliability] table (settings.py; its
    defaults without one); ``method``, ``target``, ``budget`` as the command line gives them."""
    return parse_settings(tomllib.loads(spec.text).get("reliability"), method, target, budget)


def engine_verdict(spec: Spec, settings, plan, out_dir, engine, log=print) -> tuple:
    """(the assessment's groups, each trimmed to ENGINE_FIELDS, with its verdict; the spec's verdict;
    the RecordingEngine that holds the runs spent): assess.py judged by verdict.py."""
    recorder = RecordingEngine(engine)
    rel = assess(spec, settings, plan, out_dir, recorder, log=log)
    verdict = decide(rel["groups"])
    groups = [{"case": g["case"], "scenario": g["scenario"], "speed_kmh": g["speed_kmh"], "inputs": g["inputs"],
               "length_km": g["length_km"], "runs": g["runs"], "passed": v["passed"], "deciding": v["deciding"],
               "criteria": {k: {f: e.get(f) for f in ENGINE_FIELDS} for k, e in g["criteria"].items()},
               "headroom": g["headroom"]} for g, v in zip(rel["groups"], verdict["groups"])]
    return groups, verdict, recorder


def run_check(spec, out_dir, engine, log=print, study=None, settings=None, plan=None) -> dict:
    """The check (module docstring); returns the report's JSON content. ``spec`` is a path or a Spec;
    ``settings`` its reliability settings (default: settings_of); ``study`` the (study, groups) of
    draw.build_study and ``plan`` assess.make_plan's, when the caller built them already."""
    from ...batch.index import write_index, write_timing
    if not isinstance(spec, Spec):
        spec = load_spec(spec)
    settings = settings_of(spec) if settings is None else settings
    out_dir = Path(out_dir)
    study, groups = study if study is not None else build_study(spec, out_dir / GUIDEWAYS)
    plan = plan if plan is not None else make_plan(spec, settings, out_dir / GUIDEWAYS)
    for w in (spec.asbuilt.warnings if spec.asbuilt is not None else ()):
        log(f"maglev-sym: warning: {w}")
    summaries, results = realisations(spec, study, groups, engine, out_dir / "runs")
    rel, verdict, recorder = engine_verdict(spec, settings, plan, out_dir, engine, log)
    for s, (_, inputs, _), r in zip(summaries, plan, rel):
        s["binds_at_joint"] = nearest_joint(inputs.joints_passed, s["binds_at_station"])
        for row in s["criteria"].values():
            row["worst_joint"] = nearest_joint(inputs.joints_passed, row["worst_station"])
        s["reliability"] = r
    spent = [r for rid, r in recorder.runs.items() if rid not in results]
    for i, r in enumerate(spent):
        r.index = len(study.runs) + i
    write_index(out_dir, study.name, study.columns, study.runs + spent, results | recorder.results, spec.text)
    write_timing(out_dir, results | recorder.results)
    errors = sum(1 for m in results.values() if str(m.get("status", "")).startswith("error"))
    report = {"spec": spec.name, "passed": verdict["passed"] and not errors, "deciding": verdict["deciding"],
              "reliability": {"method": settings.method, "targets": settings.targets, "budget": settings.budget,
                              "seed": settings.seed, "roughness_realisations": settings.roughness_realisations,
                              "runs": len(recorder.runs)},
              "confidence": spec.confidence, "realisations": spec.realisations,
              "criteria": {k: (list(v) if isinstance(v, tuple) else v) for k, v in spec.criteria.items()},
              "gap_limits": list(spec_gap_limits(spec.criteria, study.runs[0].cfg)),
              "asbuilt": spec.asbuilt is not None, "tolerances": describe_tolerances(spec),
              "groups": summaries, "errors": errors}
    return write_report(report, out_dir)
