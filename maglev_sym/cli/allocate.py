"""``maglev-sym allocate SPEC.toml -o DIR [--cost COST.toml] [--engine nonlinear|surrogate] [--workers N]
[--scheduler ADDRESS]`` (docs/allocation.md §7): DIR/allocated_spec.toml, survey_limits_by_speed.toml,
allocation.md, .json, .png; exit 0 a passing spec found, 1 none (within the bounds, or within the
nonlinear iterations), 2 bad input (cli/__init__.py). ``nonlinear`` (the default) decides with the
reliability engine on the Engine, resumable through DIR/runs (allocation/correct.py), and runs the
speed bands' speeds too unless [allocation] speed_bands = "surrogate" (allocation/engine_bands.py);
``surrogate`` answers with the linear-model surrogate alone, in process."""
from __future__ import annotations

import sys
import time
from pathlib import Path

from .common import add_command, add_engine_options, add_output, add_quiet, logger, on_engine

FILES = ("allocation.json", "allocation.md", "allocation.png", "allocated_spec.toml", "survey_limits_by_speed.toml")
ENGINES = ("nonlinear", "surrogate")
LABEL = ("nonlinear reliability engine (P_upper = ci95[1] of every spec it evaluated); between its evaluations "
         "and for the budget, curves and bands the linear-model surrogate corrected to it (docs/allocation.md §4.2)")


def add_parsers(sub) -> None:
    a = add_command(sub, "allocate", "the minimum-cost as-built tolerances that pass every safety criterion "
                                     "together: DIR/allocated_spec.toml, allocation.md/.json/.png; exit 0 found, "
                                     "1 none within the bounds, 2 bad input", run)
    a.add_argument("spec", type=Path, help="a spec with [asbuilt], [[cases]] and optionally [allocation]")
    add_output(a, "output directory (DIR/runs is the nonlinear engine's resumable run cache)")
    a.add_argument("--cost", type=Path, default=None, help="COST.toml: a [cost] table (replaces [allocation.cost])")
    a.add_argument("--engine", choices=ENGINES, default="nonlinear",
                   help="what decides: the nonlinear reliability engine (default; the surrogate corrected to it) "
                        "or the linear-model surrogate alone")
    add_engine_options(a)
    add_quiet(a)


def run(args) -> int:
    from ..acceptance.allocation import linear_surrogate
    from ..acceptance.allocation.calibrated import Calibrated
    from ..acceptance.allocation.settings import band_settings, load_problem, loop_settings
    from ..batch.preflight import check_study_command
    log = logger(args, lambda m: print(m, file=sys.stderr, flush=True))
    t0 = time.perf_counter()
    nonlinear = args.engine == "nonlinear"

    def reliability_for(spec, cases):
        s = linear_surrogate.surrogate(spec, cases, log)
        return Calibrated(s, LABEL) if nonlinear else s
    problem, spec, doc, cases = load_problem(args.spec, reliability_for, args.cost)
    iterations, margin, trust = loop_settings(doc)
    bands_by, band_budget = band_settings(doc)
    inputs = [(Path(args.spec), "the spec file")] + [(c.base, "a base config") for c in cases]
    out = check_study_command(args.output, inputs, FILES, args.workers, args.scheduler, args.connect_timeout,
                              Path(args.spec).stem)
    if not nonlinear:
        return _finish(args, problem, spec, doc, out, None, {"engine": "surrogate"}, log, t0)
    from ..acceptance.allocation.correct import surrogate_then_correct
    from ..acceptance.allocation.engine_bands import engine_speeds, evaluate_bands, warning
    from ..acceptance.allocation.nonlinear import NonlinearEngine

    def work(engine):
        ne = NonlinearEngine(doc, spec, Path(args.spec).resolve().parent, out, engine, max(problem.targets.values()),
                             log)
        loop_budget = ne.prepare(problem.start)[2].budget       # the reliability spec checked before a run
        budget = band_budget or loop_budget
        bands = engine_speeds(problem) if bands_by == "engine" else []
        for v in bands:
            ne.prepare(problem.start, v, budget)
        res, history = surrogate_then_correct(problem, ne, iterations, margin, trust, log)
        info = {"engine": "nonlinear", "decided_by": "nonlinear reliability engine" if res.status == 0 else None,
                "iterations": history, "max_iterations": iterations, "margin": margin, "trust": trust,
                "runs_computed": ne.runs_computed, "runs": sum(h["runs"] for h in history),
                "settings": {k: ne.evaluations[-1][k] for k in ("method", "budget", "seed")} if history else None,
                "speed_bands_by": bands_by, "speed_band_budget": budget}
        if bands:
            info["speed_band_engine"] = evaluate_bands(problem, ne, res.values, budget, margin, log)
            warn = warning(info["speed_band_engine"], margin)
            if warn:
                print(warn, flush=True)
        return _finish(args, problem, spec, doc, out, res, info, log, t0, ne.design_points(res.values))
    return on_engine(args, "allocate", out, work)


def _finish(args, problem, spec, doc, out, res, info, log, t0, design_points=None) -> int:
    """Everything reported on ``problem`` at the allocation ``res`` (None: allocate on it here), written;
    its seconds counted from ``t0``, the command's start; ``design_points``: the engine's at ``res``."""
    from ..acceptance.allocation.report import figure, markdown
    from ..acceptance.allocation.result import around, run as run_allocation
    from ..acceptance.allocation.spec_file import write_allocated_spec
    from ..acceptance.allocation.speed_survey import bands_document, survey_bands
    from ..store.files import write_json, write_text
    local = around(problem, res.values) if res is not None else None   # the stack-up the bands are read on
    r = run_allocation(problem, log, res, design_points, local)
    r.update(info)
    name = Path(args.spec).stem
    header = (f"maglev-sym allocate {args.spec} (--engine {info['engine']}): P_upper by the {r['reliability']}\n"
              f"allocated cost {r['cost']['allocated']:.4g} (start {r['cost']['start']:.4g})")
    if r["status"] == 0 and "survey" in doc:
        log("allocate: survey limits per speed band")
        bands = survey_bands(local or problem, r["allocated"], doc["survey"], spec)
        r["survey_bands"] = [{k: b[k] for k in ("speeds_kmh", "factor", "tolerances", "survey", "clipped")}
                             for b in bands]
        write_text(out / "survey_limits_by_speed.toml", bands_document(bands, header + "\n[survey] tables per band "
                                                                               "of speeds (docs/allocation.md §7.1)"))
    r["seconds"] = time.perf_counter() - t0
    write_json(out / "allocation.json", r, default=float)
    write_text(out / "allocation.md", markdown(r, name))
    figure(r, out / "allocation.png")
    if r["status"] == 0:
        if "reliability" in doc:        # ``maglev-sym reliability`` on the allocated spec judges by the allocation's target
            doc = {**doc, "reliability": {**doc["reliability"], "target_safety": max(problem.targets.values())}}
        write_allocated_spec(out / "allocated_spec.toml", doc, spec, r["allocated"], Path(args.spec).resolve().parent,
                             header)
    log(f"allocate: {'passing spec' if r['status'] == 0 else 'no passing spec'} ({r['message']}); wrote {out}/"
        f"allocation.md, .json, .png" + (", allocated_spec.toml, survey_limits_by_speed.toml" if r["status"] == 0
                                         else ""))
    return r["status"]


__all__ = ["add_parsers", "run"]
