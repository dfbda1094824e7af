"""Work-precision (issue 16 item 1): wall time against the max gap error, per path, and the paths
compared at a matched accuracy (10 um) instead of at equal nominal tolerances.

Paths: (a) ``compiled``: the generated library through IDAS (runner.simulate); (b) ``vm``: the same
CasADi Functions in CasADi's virtual machine, through the same runner (bench/vm.py); (c)
``lambdify``: sympy.lambdify + scipy solve_ivp(BDF) (bench/baseline_lambdify.py). Each is run over
a tolerance sweep, reltol r with abstol = ABSTOL_RATIO * r (the run default's ratio, RunSettings),
so that a swept point is a setting a user can choose as it is.

Error: the max over the output grid and over all magnets of |gap - reference gap|, vertical and
lateral gaps alike (``magnet_vertical``, ``magnet_lateral``); the larger of the two is the point's
error. Reference: the compiled path at reltol 1e-9, abstol 1e-11 over the same segment; it is itself
checked against reltol 1e-10, abstol 1e-12 over the segment's first ``check_duration`` seconds (or,
where IDAS cannot complete 1e-10, as on the car, against 3e-10, 3e-12).

Wall time: (a) and (b) all of runner.simulate (initial state, IDAS, outputs on the grid); (c)
solve_ivp's call (its outputs are evaluated afterwards, outside the timing). Median of repeats,
repeats of the paths interleaved, so that load from other processes weighs on all of them alike.

At 10 um: each path's points are taken in order of tolerance, tight to loose; the first point whose
error exceeds 10 um and the point before it (error <= 10 um) bracket the crossing, and log(wall) is
interpolated linearly in log(error) between them. A path whose sweep does not bracket 10 um gets no
value (said so in the table), never an extrapolated one.
"""
from __future__ import annotations

import math
import sys
import time

import numpy as np

from maglev_sym.settings import RunSettings
from maglev_sym.vehicle.bdf_options import BDF_OPTIONS

from . import common

TARGET = 10e-6                     # m: 0.1% of the 10 mm allowable (issue 16)
ABSTOL_RATIO = round(RunSettings.abstol / RunSettings.reltol, 12)
REFERENCE = (1e-9, 1e-11)
CHECKS = ((1e-10, 1e-12), (3e-10, 3e-12))   # the first that IDAS completes (the car fails at 1e-10 at t = 0)
PATHS = {"compiled": "(a) compiled library + IDAS", "vm": "(b) same Functions in CasADi's VM + IDAS",
         "lambdify": "(c) sympy.lambdify + solve_ivp BDF"}


def log(*a):
    print(*a, file=sys.stderr, flush=True)


def gap_error(g, ref) -> tuple[float, float]:
    """(max vertical, max lateral) |g - ref| over the rows of ``g`` (common.gaps layout)."""
    e = np.abs(g - ref[:len(g)])
    n = e.shape[1] // 2
    return float(e[:, :n].max()), float(e[:, n:].max())


def at_accuracy(points: list[dict], target: float = TARGET) -> dict | None:
    """Wall time at ``target`` error by log-log interpolation between the bracketing points (module
    docstring), or None if the sweep does not bracket it."""
    pts = sorted((p for p in points if p.get("status", "ok") == "ok"), key=lambda p: p["reltol"])
    for k, p in enumerate(pts):
        if p["err"] > target:
            if k == 0:
                return None
            lo, hi = pts[k - 1], p
            if lo["err"] <= 0:
                return None
            w = (math.log(target) - math.log(lo["err"])) / (math.log(hi["err"]) - math.log(lo["err"]))
            wall = math.exp(math.log(lo["wall"]) + w * (math.log(hi["wall"]) - math.log(lo["wall"])))
            return {"wall": wall, "between": [lo["reltol"], hi["reltol"]], "weight": w}
    return None


def loosest_within(points: list[dict], limit: float) -> dict | None:
    """The loosest swept tolerance whose error, and that of every tighter one, is <= ``limit``."""
    best = None
    for p in sorted(points, key=lambda p: p["reltol"]):
        if p.get("status", "ok") != "ok" or p["err"] > limit:
            break
        best = p
    return best


class Sweep:
    """One path's points: reltol -> walls and errors."""

    def __init__(self, name, tolerances):
        self.name = name
        self.points = {float(r): {"reltol": float(r), "abstol": float(r) * ABSTOL_RATIO, "walls": []}
                       for r in tolerances}
        self.stopped = False         # a run failed or timed out: no tighter tolerance is tried again

    def record(self, r, wall, gaps, ref, steps, status="ok"):
        p = self.points[r]
        p["walls"].append(wall)
        p["steps"] = int(steps)
        p["status"] = status
        if gaps is not None and "err" not in p:
            p["err_vertical"], p["err_lateral"] = gap_error(gaps, ref)
            p["err"] = max(p["err_vertical"], p["err_lateral"])
        log(f"  {self.name} reltol {r:g}: {wall:.3f} s wall, {steps} steps" +
            (f", gap error {p['err'] * 1e6:.3g} um" if "err" in p else f" ({status})"))

    def result(self) -> list[dict]:
        out = []
        for p in self.points.values():
            if p["walls"]:
                out.append(dict(p, wall=common.median(p["walls"])))
        return out


def measure(model: str, n_bogies: int, duration: float, tolerances: dict, repeats: dict, check_duration: float,
            time_limit: float = 600.0) -> dict:
    """The sweeps of ``tolerances`` ({path: [reltol, ...]}) on paper case 2 with irregularities."""
    cfg, sim = common.case2(model, n_bogies, duration)
    D = duration
    out = {"model": sim.compiled.name, "duration": D, "start": cfg.run.start, "speed": cfg.run.speed, "dt": cfg.run.dt,
           "target": TARGET, "abstol_ratio": ABSTOL_RATIO, "max_step": cfg.max_step_size,
           "bdf": {k: cfg.integrator_options[k] for k in BDF_OPTIONS}, "paths": {}}
    common.run(sim.compiled, cfg, sim, duration=min(0.2, D))            # warm-up (page faults, caches)

    def opts(rt, at):      # the run's max step (cfg.integrator_options) at every tolerance
        return dict(cfg.integrator_options, reltol=rt, abstol=at)

    t0 = time.perf_counter()
    ref, _ = common.run(sim.compiled, cfg, sim, duration=D, options=opts(*REFERENCE))
    g_ref = common.gaps(ref)
    out["reference"] = {"reltol": REFERENCE[0], "abstol": REFERENCE[1], "wall": time.perf_counter() - t0,
                        "steps": int(ref.stats["n_steps"]), "gap_scale": float(np.abs(g_ref).max())}
    log(f"  reference reltol {REFERENCE[0]:g}: {out['reference']['wall']:.1f} s, {ref.stats['n_steps']} steps")
    if check_duration:
        # the reference's first check_duration seconds against a tighter run of that stretch
        for rt, at in CHECKS:
            try:
                chk, _ = common.run(sim.compiled, cfg, sim, duration=check_duration, options=opts(rt, at))
            except RuntimeError as err:
                log(f"  reference check at reltol {rt:g} failed: {err}")
                out["reference"].setdefault("check_failed", []).append({"reltol": rt, "error": str(err)[:300]})
                continue
            ev, el = gap_error(common.gaps(chk), g_ref)
            out["reference"]["check"] = {"reltol": rt, "abstol": at, "duration": check_duration,
                                         "diff": max(ev, el), "wall": chk.stats["wall_time_s"]}
            log(f"  reference check: reltol {rt:g} over {check_duration:g} s differs by {max(ev, el):.2e} m")
            break

    runners = {}
    if "compiled" in tolerances:
        runners["compiled"] = _ivp_runner(sim.compiled, cfg, sim, D)
    if "vm" in tolerances:
        from . import vm
        fns = vm.functions(sim)
        runners["vm"] = _ivp_runner(vm.UncompiledModel(sim.compiled, fns, "vm"), cfg, sim, D)
    if "lambdify" in tolerances:
        from . import vm
        from .baseline_lambdify import LambdifyModel
        fns = fns if "vm" in tolerances else vm.functions(sim)
        L = LambdifyModel(sim, fns, log=log)
        out["lambdify_setup_s"] = L.setup["total_s"]
        runners["lambdify"] = _lambdify_runner(L, cfg, sim, D, time_limit)

    sweeps = {k: Sweep(k, tolerances[k]) for k in runners}
    for rep in range(max(repeats[k] for k in runners)):
        for k, fn in runners.items():
            if rep >= repeats[k]:
                continue
            sw = sweeps[k]
            # loose to tight: a path that cannot finish a tolerance in the time limit stops there
            for r in sorted(sw.points, reverse=True):
                if sw.stopped and not sw.points[r]["walls"]:
                    continue
                if sw.points[r].get("status", "ok") != "ok":
                    continue
                wall, gaps, steps, status = fn(r, r * ABSTOL_RATIO)
                sw.record(r, wall, gaps, g_ref, steps, status)
                if status.startswith("timeout"):   # tighter is slower; a failed loose point says nothing of them
                    sw.stopped = True
    for k, sw in sweeps.items():
        pts = sw.result()
        out["paths"][k] = {"points": pts, "at_target": at_accuracy(pts)}
    return out


def _ivp_runner(model, cfg, sim, D):
    def run(rt, at):
        try:
            res, _ = common.run(model, cfg, sim, duration=D,
                                options=dict(cfg.integrator_options, reltol=rt, abstol=at))
        except RuntimeError as err:
            return math.nan, None, 0, f"failed: {err}"
        return res.stats["wall_time_s"], common.gaps(res), res.stats["n_steps"], "ok"
    return run


def _lambdify_runner(L, cfg, sim, D, time_limit):
    from maglev_sym.runner.initial import consistent_state
    x, z = consistent_state(sim.compiled, 0.0, sim.x0, sim.p, sim.z0)

    def run(rt, at):
        info, sol = L.simulate(x, z, D, cfg.run.dt, rt, at, time_limit=time_limit, max_step=cfg.max_step_size)
        if info["status"] != "ok":
            return info["wall_s"], None, info["steps"], info["status"]
        return info["wall_s"], L.gaps(sol), info["steps"], "ok"
    return run


# ---- the plot ----------------------------------------------------------------------------------------
def plot(results: dict, path) -> None:
    """Log-log work-precision plot: wall per simulated second against max gap error, one line per
    path (the car's compiled path dashed), the 10 um accuracy marked."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 5.2), dpi=110)
    styles = {"compiled": ("C0", "o"), "vm": ("C1", "s"), "lambdify": ("C2", "^")}
    for key, label_model in (("wp_bogie", "bogie"), ("wp_car", "car, 4 bogies")):
        R = results.get(key)
        if not R or "error" in R:
            continue
        D = R["duration"]
        for name, P in R["paths"].items():
            pts = sorted((p for p in P["points"] if "err" in p), key=lambda p: p["reltol"])
            if not pts:
                continue
            c, m = styles[name]
            e = [p["err"] * 1e6 for p in pts]
            w = [p["wall"] / D for p in pts]
            ls = "-" if label_model == "bogie" else "--"
            ax.plot(e, w, ls, color=c, marker=m, mfc="white" if ls == "--" else c,
                    label=f"{PATHS[name]}, {label_model}")
            for p, ee, ww in zip(pts, e, w):
                ax.annotate(f"{p['reltol']:.0e}".replace("e-0", "e-"), (ee, ww), textcoords="offset points",
                            xytext=(4, 3), fontsize=6.5, color=c)
            at = P.get("at_target")
            if at:
                ax.plot([TARGET * 1e6], [at["wall"] / D], "*", color=c, ms=11, mec="k", mew=0.5)
    ax.axvline(TARGET * 1e6, color="k", lw=0.8, ls=":")
    ax.text(TARGET * 1e6, ax.get_ylim()[1], " 10 um", va="top", fontsize=8)
    ax.axhline(1.0, color="0.6", lw=0.6, ls="-")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("max gap error over all magnets, vertical and lateral [um] (vs compiled reltol 1e-9)")
    ax.set_ylabel("wall time per simulated second [s/s]  (1 = real time)")
    b = results.get("wp_bogie", {})
    ax.set_title(f"Work-precision, paper case 2 with irregularities, {b.get('duration', '?'):g} s from the start"
                 if "duration" in b else "Work-precision", fontsize=9)
    ax.legend(fontsize=7, loc="best")
    ax.grid(True, which="both", lw=0.3, alpha=0.5)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


# ---- the table rows ------------------------------------------------------------------------------------
MARGIN = 3.0          # the recommended tolerance keeps the error this many times below 10 um


def _um(v):
    return f"{v * 1e6:.2g}" if v < 1e-5 else f"{v * 1e6:.0f}"


def _sweep_text(P, D):
    parts = []
    for p in sorted(P["points"], key=lambda p: -p["reltol"]):
        if "err" in p:
            parts.append(f"{p['reltol']:.0e}: {_um(p['err'])} um in {p['wall'] / D:.3g} s/s")
        else:
            parts.append(f"{p['reltol']:.0e}: {p.get('status', '?')}")
    return "; ".join(parts).replace("e-0", "e-")


def _check_failed(ref) -> str:
    """The reference check's failures in words (IDAS may not complete the tighter runs)."""
    fails = ref.get("check_failed", [])
    if not fails:
        return "not checked"
    reason = fails[-1]["error"].rsplit("(", 1)[-1].rstrip(")")
    tols = ", ".join(f"{f['reltol']:g}" for f in fails)
    return f"not checked: the tighter runs failed (reltol {tols}: {reason})"


def rows(results: dict, add, fmt) -> None:
    """Section 7 of the bench table: ``add(measurement, value, target, details)``; ``fmt`` formats
    numbers (3 significant digits)."""
    B, C = results.get("wp_bogie"), results.get("wp_car")
    if not B or "error" in B:
        add("7 work-precision, bogie", f"failed: {(B or {}).get('error', 'not run')}", "", "")
    else:
        D, ref = B["duration"], B["reference"]
        seg = (f"paper case 2 irregular, t = 0-{D:g} s from the start station (s = {B['start']:g}-"
               f"{B['start'] + B['speed'] * D:.0f} m: tangent, clothoid from 370 m); abstol = "
               f"{B['abstol_ratio']:g} x reltol; error = max |gap - reference| over all magnets, vertical and lateral" +
               (f"; every run with the run's max step, {B['max_step'] * 1e3:.2g} ms (docs/theory.md §11.1)"
                if "max_step" in B else "") +
               (f", BDF order <= {B['bdf']['max_multistep_order']} and Newton coefficient "
                f"{B['bdf']['nonlin_conv_coeff']!r} (§11.3)" if "bdf" in B else ""))
        chk = ref.get("check")
        add("7 work-precision reference (bogie)",
            f"compiled, reltol {ref['reltol']:g}, abstol {ref['abstol']:g}: {fmt(ref['wall'])} s, {ref['steps']} steps",
            "", (f"itself against reltol {chk['reltol']:g}, abstol {chk['abstol']:g} over t = 0-{chk['duration']:g} s: "
                 f"max gap difference {chk['diff']:.1e} m (gaps ~{ref['gap_scale'] * 1e3:.1f} mm)" if chk else
                 _check_failed(ref)) +
            "; " + seg)
        a_at = B["paths"].get("compiled", {}).get("at_target")
        for name, target in (("compiled", 100), ("vm", None), ("lambdify", None)):
            P = B["paths"].get(name)
            if P is None:
                continue
            at = P["at_target"]
            if at is None:
                val = "10 um not bracketed by the sweep"
            else:
                val = (f"at 10 um: **{fmt(D / at['wall'])}x real time** ({fmt(at['wall'] / D)} s/s, between reltol "
                       f"{at['between'][0]:g} and {at['between'][1]:g})")
            tgt = ""
            if name == "compiled":
                tgt = f">= {target}x" + ("" if at is None else (" **met**" if D / at["wall"] >= target else " **not met**"))
            elif a_at is not None and at is not None:
                r = at["wall"] / a_at["wall"]
                val += f"; **compiled / {'VM' if name == 'vm' else 'lambdify'} speed-up at 10 um: {fmt(r)}x**"
                if name == "lambdify":
                    tgt = ">= 100x" + (" **met**" if r >= 100 else " **not met**")
            extra = f"; setup {B['lambdify_setup_s']:.0f} s (not timed)" if name == "lambdify" and "lambdify_setup_s" in B else ""
            add(f"7 work-precision {PATHS[name]}, bogie", val, tgt,
                f"median of {len(P['points'][0]['walls']) if P['points'] else 0}; reltol: error, wall per simulated s: "
                f"{_sweep_text(P, D)}{extra}")
    if not C or "error" in C:
        add("7 work-precision (a), car 4 bogies", f"failed: {(C or {}).get('error', 'not run')}"
            if C else "skipped", ">= 25x", "")
    else:
        D, P = C["duration"], C["paths"]["compiled"]
        at = P["at_target"]
        ref = C["reference"]
        chk = ref.get("check")
        val = "10 um not bracketed by the sweep" if at is None else (
            f"at 10 um: **{fmt(D / at['wall'])}x real time** ({fmt(at['wall'] / D)} s/s, between reltol "
            f"{at['between'][0]:g} and {at['between'][1]:g})")
        add("7 work-precision (a) compiled, car 4 bogies", val,
            ">= 25x" + ("" if at is None else (" **met**" if D / at["wall"] >= 25 else " **not met**")),
            f"same segment; median of {len(P['points'][0]['walls'])}; {_sweep_text(P, D)}; reference reltol "
            f"{ref['reltol']:g}: {fmt(ref['wall'])} s" + (f", against {chk['reltol']:g} over 0-{chk['duration']:g} s: "
                                                          f"{chk['diff']:.1e} m" if chk else f", {_check_failed(ref)}"))
    rec = []
    for label, R in (("bogie", B), ("car", C)):
        if R and "error" not in R and "compiled" in R["paths"]:
            p = loosest_within(R["paths"]["compiled"]["points"], TARGET / MARGIN)
            rec.append(f"{label}: " + ("none swept" if p is None else
                                       f"reltol {p['reltol']:g}, abstol {p['abstol']:g} ({_um(p['err'])} um, "
                                       f"{fmt(R['duration'] / p['wall'])}x real time)"))
    if rec:
        add(f"7 loosest swept tolerance with error <= 10 um / {MARGIN:g}", "; ".join(rec), "",
            f"abstol = {ABSTOL_RATIO:g} x reltol; the run default: reltol {RunSettings.reltol:g}, abstol "
            f"{RunSettings.abstol:g} (RunSettings)")
