"""The nonlinear engine at each speed band's speed (docs/allocation.md §6).

The loop (correct.py) calibrates the surrogate at the case's speeds only. Below them the speed
bands (curves.band_speeds) would carry the nearest calibrated speed's scale: the linear surrogate's
own word on how a slower vehicle responds (the cant overbalancing it, the lower excitation
frequencies). Here the loop's answer (the allocated spec, or its last when none passed) is
evaluated by the engine at each band speed the case does not run, with the loop's method, seed and
criteria and ``budget`` runs per group (the runs go through the one run cache, so a rerun resumes).
The engine's P_upper there recalibrates the surrogate at that speed (Calibrated.update, the loop's
own calibration), so the bands' allowables and survey factors (curves.py, speed_survey.py) use the
scale the engine sets at their speeds.

A run at a fraction f of the design speed covers the same route in 1/f of the simulated time, so a
band costs up to 1/f of a design-speed evaluation of the same budget; the four bands below the
design speed together up to about 10.4 (1/0.2 + 1/0.4 + 1/0.6 + 1/0.8).
"""
from __future__ import annotations

import math
import time

from ...batch.progress import StudyProgress, duration
from .correct import failing
from .curves import band_speeds
from .problem import Problem


def engine_speeds(problem: Problem) -> list:
    """The band speeds the case's own speeds do not cover (the loop evaluated those), fastest first:
    each band's surrogate answer before its run is then the scale carried down from the next faster
    speed, the one it would have had without the run."""
    return sorted((v for v in band_speeds(problem) if v not in problem.speeds), reverse=True)


def _eta(rate: float, groups: int, budget: int, design: float, speeds) -> str:
    return duration(rate * groups * budget * sum(design / v for v in speeds))


def evaluate_bands(problem: Problem, engine, values: dict, budget: int, margin: float, log=print) -> list:
    """[per band speed, fastest first: the engine's P_upper per safety criterion at ``values``, pass
    or fail at target / margin (the loop's rule), the corrected surrogate's P_upper there before the
    run (the faster speed's scale carried down), the scale each criterion has there after all bands
    and the speed it was calibrated at, runs]; ``problem.reliability`` (a calibrated.Calibrated)
    recalibrated at each.
    ``engine``: the loop's nonlinear.NonlinearEngine (its evaluations so far give the ETA's rate)."""
    cal, speeds, design = problem.reliability, engine_speeds(problem), max(problem.speeds)
    target = max(problem.targets.values())
    loop = [e for e in engine.evaluations if e["runs_computed"]]
    groups = max(1, engine.evaluations[-1]["runs"] // engine.evaluations[-1]["budget"]) if engine.evaluations else 1
    rate = loop[-1]["seconds"] / loop[-1]["runs_computed"] if loop else math.nan   # s per design-speed run
    progress = StudyProgress("allocate: speed bands", len(speeds) * groups * budget, len(speeds), log=log, bar=False)
    out = []
    for i, v in enumerate(speeds):
        progress.start_round(f"the allocation at {v:g} km/h with the nonlinear engine ({budget} runs per group, "
                             f"each {design / v:.3g} x a design-speed run's simulated time); ETA of the bands "
                             f"{_eta(rate, groups, budget, design, speeds[i:])}")
        t0 = time.perf_counter()
        carried = dict(cal.p_upper(values, v))
        p_nl = engine.evaluate(values, v, budget)
        record = engine.evaluations[-1]
        if record["runs_computed"]:
            rate = record["seconds"] / (record["runs_computed"] * design / v)
        fails = failing(p_nl, problem.targets, target, margin)
        cal.update(values, p_nl, problem.targets)
        out.append({"speed_kmh": v, "p_upper": p_nl[v], "p_carried_down": carried, "passed": not fails,
                    "failing": [f"{c}: {p:.3g}" for c, _, p in fails],
                    "runs": record["runs"], "runs_computed": record["runs_computed"], "budget": budget,
                    "seconds": time.perf_counter() - t0, "spec": record["spec"]})
        log(f"allocate: speed band {v:g} km/h: nonlinear P_upper " + ", ".join(
            f"{c} {p:.3g}" for c, p in p_nl[v].items()) + f"; {'passes' if not fails else 'FAILS'}; "
            f"{record['runs_computed']} new runs, {out[-1]['seconds']:.0f} s")
    problem.forget()
    for band in out:
        band["scales"] = {c: {"scale": cal.scale(c, band["speed_kmh"]), "calibrated_at_kmh": cal.source(
            c, band["speed_kmh"])} for c in cal.criteria}
    return out


def warning(bands: list, margin: float) -> str | None:
    """The line that says where the allocation fails the engine below the design speed, or None."""
    bad = [b for b in bands if not b["passed"]]
    if not bad:
        return None
    top = max(b["speed_kmh"] for b in bad)
    return (f"allocate: WARNING: the allocated spec FAILS the nonlinear engine (target / margin {margin:g}) at "
            + "; ".join(f"{b['speed_kmh']:g} km/h ({', '.join(b['failing'])})" for b in bad)
            + f": it holds only above {top:g} km/h unless built to the survey factor of the band (exit status "
              f"unchanged: the case's speeds decide it)")


def _carried(band: dict, criterion: str) -> str:
    """The surrogate's P_upper carried down, or "not modelled" for a criterion only the engine judges
    (let_go: the surrogate has no gap-opening response)."""
    p = band["p_carried_down"].get(criterion)
    return "not modelled" if p is None else f"{p:.3g}"


def _at(speed) -> str:
    return "uncorrected" if speed is None else f"{speed:g}"


def markdown(r: dict) -> list:
    """allocation.md's lines on the engine at the bands' speeds (none without them)."""
    bands = r.get("speed_band_engine")
    if not bands:
        return []
    L = ["## The nonlinear engine at the speed bands' speeds (docs/allocation.md §6)", "",
         f"The allocated spec at each band speed below the case's, {bands[0]['budget']} runs per group; "
         "pass at target / margin. In brackets the corrected surrogate's P_upper there before the run (the "
         "faster speed's scale carried down). The scale is the corrected surrogate's there after the runs "
         "(and the speed it was calibrated at), used for the bands' allowables and survey factors.", ""]
    warn = warning(bands, r.get("margin", 1.0))
    if warn:
        L += [f"**{warn.removeprefix('allocate: ')}**", ""]
    names = list(bands[0]["p_upper"])
    factor = {b["speeds_kmh"][1]: b["factor"] for b in r.get("survey_bands", [])}
    L += ["| speed [km/h] | " + " | ".join(f"{c} P_upper (carried down)" for c in names) + " | result | survey "
          "factor of the band up to it | scales (calibrated at km/h) | runs (computed) |",
          "|---" * (len(names) + 5) + "|"]
    for b in bands:
        s = ", ".join(f"{c} {k['scale']:.3g} ({_at(k['calibrated_at_kmh'])})" for c, k in b["scales"].items())
        f = factor.get(b["speed_kmh"])
        L.append(f"| {b['speed_kmh']:g} | " + " | ".join(f"{b['p_upper'][c]:.3g} ({_carried(b, c)})" for c in names)
                 + f" | {'passes' if b['passed'] else '**FAILS**'} | {'n/a' if f is None else f'{f:.3g}'} | {s} "
                   f"| {b['runs']} ({b['runs_computed']}) |")
    return L + [""]


__all__ = ["engine_speeds", "evaluate_bands", "markdown", "warning"]
