"""``maglev-sym reliability``'s work on an Engine: per case and speed of a spec, the input model
(the as-built guideway of an [asbuilt] spec, acceptance/asbuilt_inputs.py: for the extremes and
Monte Carlo its whole u, every support, joint, girder and roughness input; for FORM, importance
sampling and subset simulation the structural inputs near the path, the roughness that of the spec's
first realisation, so their estimate is conditional on it, importance sampling around the design
point of the secants of one block of runs, secant.py; else the spec's per-joint defects,
nonlinear.SpecDefects), averaged over [reliability] roughness_realisations of the roughness where the
input model fixes it (roughness_average.py: each realisation its own surrogate and seed),
the nonlinear limit state, and per failure criterion one estimate
(methods.py, with the linear surrogate of linear_surrogate.py for contact and lateral clearance
under auto and importance; or the per-joint extremes of the same runs); headroom criteria are
reported from every run spent (worst margin and where), never failures unless the spec asks
(docs/reliability.md §5).

A spec passes when the upper end of every safety criterion's 95 % interval per km is below its
target (verdict.py: the rule check-spec and the spec tolerance search share). Runs go through the engine's run cache (DIR/runs): the same command again resumes (the
samplers are seeded, so they ask for the same runs in the same order).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..asbuilt_inputs import AsBuiltInputs, ReducedAsBuiltInputs
from ..draw import spec_groups
from ..spec import load_spec
from ...batch.progress import StudyProgress
from ...store import read_run
from ...validation import ConfigError
from ...toml_files import parse_toml
from .criteria import criteria_from_table
from .estimate import standard_normal_sample
from .extremes import MIN_BLOCKS, classed_extremes, joint_classes
from .linear_surrogate import SUPPORTED, LinearSurrogate
from .methods import estimate
from .nonlinear import NonlinearLimitState, SpecDefects
from .roughness_average import Conditional, averaged
from .secant import SecantLimitState
from .settings import parse_settings
from .verdict import below_target, decide, nearest_joint

__all__ = ["FULL_INPUTS", "assess", "load", "make_plan", "roughness_realisations"]

#: the methods that draw an as-built spec's whole u (roughness included) per run; the others work on
#: the structural inputs near the path, the roughness fixed (asbuilt_inputs.ReducedAsBuiltInputs)
FULL_INPUTS = ("extremes", "monte-carlo")


def load(path, method=None, target=None, budget=None, parsed=None):
    """(spec, settings) of a spec file with a [reliability] table (settings.py); ``parsed``: the
    file's (text, document) when the caller read it already."""
    text, doc = parse_toml(Path(path).resolve(), "spec") if parsed is None else (parsed[0], dict(parsed[1]))
    rel = doc.pop("reliability", None)
    if rel is not None and not isinstance(rel, dict):
        raise ConfigError("reliability", "must be a table")
    return load_spec(path, parsed=(text, doc)), parse_settings(rel, method, target, budget)


def _entry(c, est, target, ls) -> dict:
    e = est.as_dict()
    margin, station = ls.worst[c.name][:2] if c.name in ls.worst else (None, None)
    e.update({"worst_margin_seen": margin, "worst_station_seen": station,
              "worst_joint_seen": nearest_joint(ls.model.joints_passed, station)})
    e.update({"kind": c.kind, "threshold": c.threshold, "unit": c.unit, "source": c.source, "params": c.params,
              "target": target,
              "below_target": below_target(est.ci95, target)})
    return e


def _extremes(ls, inputs, settings) -> dict:
    """Per-joint extremes by joint class (tangent, clothoid, arc: the section of the case's alignment
    each joint passed lies in) of every failure criterion from ``budget`` runs drawn at random, each
    with its own roughness realisation (the spec's first, first + 1, ...)."""
    import openturns as ot
    ot.RandomGenerator.SetSeed(settings.seed)
    U = standard_normal_sample(settings.budget, ls.n_inputs)
    first = inputs.realisation
    for i in range(0, len(U), settings.block):
        ls.evaluate_block(U[i:i + settings.block], range(first + i, first + min(i + settings.block, len(U))))
    kinds = joint_classes(inputs.base_run.cfg.guideway.alignment, inputs.joints_passed)
    out = {}
    for c in ls.criteria:
        out[c] = classed_extremes(np.concatenate(ls.joint_minima[c]), np.tile(kinds, len(ls.joint_minima[c])),
                                  1000.0 / inputs.span, block=settings.joints_per_block, family=settings.family,
                                  seed=settings.seed, runs=ls.evaluated)
        # a run the solver gave up on has no margins to window: counted, so the reader sees what is left out
        out[c].extra["runs_without_windows"] = ls.evaluated - len(ls.joint_minima[c])
    return out


def roughness_realisations(inputs, settings) -> list | None:
    """The roughness realisations an estimate of ``inputs`` is averaged over (roughness_average.py):
    the input model's fixed one and the next ``roughness_realisations - 1``; None where every run
    draws its own roughness (the whole as-built u, the per-joint extremes)."""
    first = None if settings.method == "extremes" else getattr(inputs, "roughness_realisation", None)
    return None if first is None else list(range(first, first + settings.roughness_realisations))


def _surrogate(ls, inputs, crit, settings, out_dir, log, realisation=None) -> tuple:
    """(surrogate, the criteria it serves) of ``ls`` on roughness ``realisation`` (None: the input
    model's own): the linear model maps per-joint defects (SpecDefects); the as-built structural inputs
    (ReducedAsBuiltInputs) have the secants of one block of runs instead."""
    if settings.method not in ("auto", "importance"):
        return None, ()
    if isinstance(inputs, SpecDefects):
        if not any(c.failure and c.name in SUPPORTED for c in crit):
            return None, ()
        ls.evaluate_block(np.zeros((1, ls.n_inputs)))          # y_0 of the surrogate: u = 0
        base = read_run(out_dir / "runs" / f"{inputs.run(np.zeros(ls.n_inputs), 0, realisation).run_id}.h5")
        return LinearSurrogate(inputs, crit, base, log=log), SUPPORTED
    if isinstance(inputs, ReducedAsBuiltInputs):
        return SecantLimitState(ls), tuple(c.name for c in crit)
    return None, ()


def make_plan(spec, settings, guideways=None) -> list:
    """(group, input model, criteria) of every case and speed (and thermal/service scenario of an
    as-built spec, whose drawn rails go into ``guideways``): everything validated before a run."""
    plan = []
    for g, where in spec_groups(spec):
        if spec.asbuilt is not None:
            if guideways is None:
                raise ValueError("make_plan: an as-built spec needs the folder of its drawn guideways")
            model = AsBuiltInputs if settings.method in FULL_INPUTS else ReducedAsBuiltInputs
            inputs = model(spec, g, where, guideways)
        else:
            inputs = SpecDefects(spec, g, where)
        if settings.roughness_realisations > 1 and roughness_realisations(inputs, settings) is None:
            raise ConfigError("reliability.roughness_realisations", f"must be 1 with method {settings.method} on an "
                                                                    "as-built spec (each of its runs draws its own "
                                                                    "roughness already)")
        if inputs.n_inputs == 0:
            raise ConfigError("defects", f"{where}: no defect of the spec lies on the route the vehicle runs: "
                                         "nothing random to estimate")
        if settings.method == "extremes":
            _check_windows(inputs, settings, where)
        plan.append((g, inputs, criteria_from_table(settings.criteria, inputs.base_run.cfg)))
    return plan


def _check_windows(inputs, settings, where: str) -> None:
    """Per-joint extremes need MIN_BLOCKS blocks of joint windows (extremes.py): refused before any
    run where the route passes no joint, or the budget's runs pass too few."""
    per_run, need = len(inputs.joints_passed), MIN_BLOCKS * settings.joints_per_block
    if per_run == 0:
        raise ConfigError("run.duration", f"{where}: the run passes no girder joint, so per-joint extremes have "
                                          "nothing to fit; lengthen the run (run.start, run.duration) or choose "
                                          "another reliability.method")
    if per_run * settings.budget < need:
        raise ConfigError("reliability.budget", f"{where}: {settings.budget} runs of {per_run} joint(s) each give "
                                                f"{per_run * settings.budget} windows, fewer than the {need} of "
                                                f"{MIN_BLOCKS} blocks of {settings.joints_per_block}; allowed: "
                                                f">= {-(-need // per_run)}")


def assess(spec, settings, plan, out_dir, engine, log=print) -> dict:
    """The estimates of every case, speed and criterion of ``plan`` (make_plan; module docstring);
    the report's content."""
    out_dir = Path(out_dir)
    groups = []
    n_est = sum(1 if settings.method == "extremes" else sum(c.failure for c in crit) for _, _, crit in plan)
    n_rough = settings.roughness_realisations       # each realisation one more round (roughness_average.py)
    progress = StudyProgress("reliability", n_est * n_rough * settings.budget,
                             n_est * n_rough * (-(-settings.budget // settings.block) + (n_rough > 1)),
                             log=log, bar=getattr(engine, "progress", None))
    for g, inputs, crit in plan:
        ls = NonlinearLimitState(inputs, crit, engine, out_dir / "runs", progress=progress)
        rough = roughness_realisations(inputs, settings)
        entries = {}
        if settings.method == "extremes":
            ext = _extremes(ls, inputs, settings)
            entries = {c.name: _entry(c, ext[c.name], settings.targets.get(c.kind), ls) for c in crit if c.failure}
        else:
            realisations = rough or [None]          # None: each run draws its own roughness
            views = [ls] if len(realisations) == 1 else [Conditional(ls, n) for n in realisations]
            surrogates = [_surrogate(v, inputs, crit, settings, out_dir, log, None if v is ls else n)
                          for v, n in zip(views, realisations)]
            for j, c in enumerate(crit):
                if not c.failure:
                    continue
                target = settings.targets[c.kind]

                def say(m, c=c):
                    log(f"{g.case.label} {g.speed:g} km/h {c.name}: {m}")

                def conditional(r, n, c=c, j=j, target=target, log_as=say):
                    """The estimate on the r-th roughness realisation n, at its own seed."""
                    return estimate(views[r], settings.method, target=target * inputs.length_km,
                                    budget=settings.budget, seed=settings.seed + r, block=settings.block,
                                    surrogate=surrogates[r][0] if c.name in surrogates[r][1] else None,
                                    columns=[j], log=log_as)
                est = (conditional(0, realisations[0]) if len(realisations) == 1 else
                       averaged(conditional, realisations, progress=progress, log=say))
                entries[c.name] = _entry(c, est, target, ls)
                if isinstance(surrogates[0][0], LinearSurrogate):
                    entries[c.name]["worst_case_margin_linear"] = surrogates[0][0].worst_case(c.name)
        headroom = {c.name: {"kind": c.kind, "threshold": c.threshold, "unit": c.unit, "source": c.source,
                             "worst_margin": ls.worst[c.name][0], "station": ls.worst[c.name][1], "runs": len(ls.run_ids)}
                    for c in crit if not c.failure and c.name in ls.worst}
        geometry = _geometry(inputs, entries, ls, [c.name for c in crit if c.kind == "safety"])
        label = g.case.label if g.scenario is None else f"{g.case.label} [{g.scenario_label}]"
        groups.append({"case": label, "scenario": g.scenario_label, "speed_kmh": g.speed, "inputs": inputs.n_inputs,
                       "roughness_realisation": None if rough is None else rough[0], "roughness_realisations": rough,
                       "input_names": [inputs.names(i) for i in range(inputs.n_inputs)],
                       "length_km": inputs.length_km, "span": inputs.span, "runs": len(ls.run_ids),
                       "criteria": entries, "touch": _touch(entries), "headroom": headroom, "geometry": geometry})
    verdict = decide(groups)
    return {"spec": spec.name, "method": settings.method, "targets": settings.targets, "budget": settings.budget,
            "seed": settings.seed, "roughness_realisations": settings.roughness_realisations, "groups": groups,
            "passed": verdict["passed"], "deciding": verdict["deciding"]}


def _touch(entries) -> dict | None:
    """The chance of the skids touching the guideway either way, from the two gap criteria: a gap
    closing (contact) and a magnet letting go first (let_go) exclude each other in a window
    (stopped_runs.py), so P(touch) per km is at most P_c + P_l, its upper end at most the sum of the
    two 95 % upper ends (a joint level of at least 90 %, Bonferroni). None without both."""
    if not {"contact", "let_go"} <= set(entries):
        return None
    c, g = entries["contact"], entries["let_go"]
    return {"p_per_km_at_most": min(1.0, c["p_per_km"] + g["p_per_km"]),
            "upper_at_most": min(1.0, c["ci95"][1] + g["ci95"][1]), "of": ["contact", "let_go"]}


def _geometry(inputs, entries, ls, safety) -> dict:
    """The most likely failure geometry: the design point of the first estimate that has one, else the
    run seen with the least safety margin; per defect its values against station."""
    u, source = None, None
    for name, e in entries.items():
        if e["design_point"]:
            u = np.array([e["design_point"][inputs.names(i)] for i in range(inputs.n_inputs)])
            source = f"design point of {name} ({e['method']})"
            break
    worst = {k: v for k, v in ls.worst.items() if k in safety}
    if u is None and worst:
        name, (m, _, uw) = min(worst.items(), key=lambda kv: kv[1][0])
        u, source = uw, f"worst run seen ({name}, margin {m:.3g})"
    if u is None:
        return {}
    vals = inputs.values(u)
    out = {"source": source, "defects": {}}
    for name in vals:
        idx = [i for i, (n, _, _) in enumerate(inputs.inputs) if n == name]
        out["defects"][name] = {"station": [inputs.inputs[i][2] for i in idx],
                                "value": [float(vals[name][inputs.inputs[i][1]]) for i in idx]}
    return out
