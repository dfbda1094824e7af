"""The BDF order and Newton test of vehicle runs (vehicle/bdf_options.py, docs/theory.md §11.3):
IDAS's defaults (order 5, Newton coefficient 0.33) against the vehicle runs' options, by max gap
error against a tight reference and CPU time per simulated second.

  frontier  paper case 2 with irregularities, bogie, 8 s from s = 250, 300 and 400 m, reltol 1e-4 ..
            3e-3 (abstol reltol / 100): the CPU time at 10 um and 10 um / 3 gap error, log-log
            interpolated between the bracketing tolerances (as bench/workprec.py does)
  car       the same from 250 m on the 4-bogie car, reltol 1e-4, 3e-4, 1e-3
  features  the isolated features of §11.2 (1 mm bump, 1 mm joint steps) at reltol 1e-4
Error: max over all magnets and the output grid of |gap - reference|, vertical and lateral; the
reference is reltol 1e-9, abstol 1e-11 (features: with a 4 times smaller max step). CPU time
(time.process_time, less disturbed by other processes than wall time) of all of runner.simulate,
median of ``--repeats``; the settings are interleaved.

    .venv/bin/python studies/bdf_options.py [--parts frontier car features] [--repeats 2]
"""
from __future__ import annotations

import argparse
import math
import statistics
import time

from pathlib import Path

import numpy as np

from maglev_sym.runner import simulate
from maglev_sym.vehicle.bdf_options import BDF_OPTIONS
from maglev_sym.vehicle.config import config_from_dict, load_config
from maglev_sym.vehicle.setup import prepare

VARIANTS = {"IDAS defaults (order 5, 0.33)": {"max_multistep_order": 5, "nonlin_conv_coeff": 0.33},
            "order 4": {"max_multistep_order": 4, "nonlin_conv_coeff": 0.33},
            "Newton 1.0": {"max_multistep_order": 5, "nonlin_conv_coeff": 1.0},
            "vehicle runs (order 4, 1.0)": BDF_OPTIONS}
TOLS = (1e-4, 2e-4, 3e-4, 5e-4, 1e-3, 2e-3, 3e-3)
REFERENCE = {"reltol": 1e-9, "abstol": 1e-11}
TARGETS = (10e-6, 10e-6 / 3)
CASE2 = Path(__file__).resolve().parent / "paper_case2.toml"


def quiet(*_a, **_k):
    pass


def gaps(res):
    """(n_out, 2 * n_magnets): vertical and lateral gaps of every magnet."""
    return np.hstack([res.outputs["magnet_vertical"], res.outputs["magnet_lateral"]])


def at_error(points, target):
    """CPU s/s at ``target`` from [(reltol, err, cpu)]: log-log between the first point above it and
    the one before (None if not bracketed)."""
    pts = sorted(points)
    for k, (_, e, w) in enumerate(pts):
        if e > target:
            if k == 0:
                return None
            _, e0, w0 = pts[k - 1]
            f = (math.log(target) - math.log(e0)) / (math.log(e) - math.log(e0))
            return math.exp(math.log(w0) + f * (math.log(w) - math.log(w0)))
    return None


def sweep(cfg, sim, settings, repeats, ref_options=None):
    """{key: (err, cpu s/s, steps/s, residuals/step)} for settings {key: options on cfg's}."""
    base, D = cfg.integrator_options, cfg.run.duration

    def run(o):
        c0 = time.process_time()
        res = simulate(sim.compiled, D, cfg.run.dt, sim.x0, sim.p, z0=sim.z0, track=sim.track, options=dict(base, **o))
        if not res.ok:
            raise RuntimeError(res.status)
        return res, time.process_time() - c0

    ref = gaps(run(dict(REFERENCE, **(ref_options or {})))[0])
    cpu, out = {k: [] for k in settings}, {}
    for _ in range(repeats):
        for k, o in settings.items():
            res, c = run(o)
            cpu[k].append(c / D)
            if k not in out:
                out[k] = (float(np.abs(gaps(res) - ref).max()), res.stats["n_steps"] / D,
                          res.stats["n_res_evals"] / res.stats["n_steps"])
    return {k: (out[k][0], statistics.median(cpu[k]), out[k][1], out[k][2]) for k in settings}


def case2(model, start):
    over = {"run.model": model, "run.duration": 8.0, "run.start": start}
    if model == "car":
        over["run.n_bogies"] = 4
    cfg = load_config(str(CASE2), over)
    return cfg, prepare(cfg, log=quiet)


def frontier(repeats):
    print("| start | setting | CPU s/s at 10 um | at 3.3 um | reltol: error, CPU s/s, residuals/step |\n|---|---|---|---|---|")
    for start in (250.0, 300.0, 400.0):
        cfg, sim = case2("bogie", start)
        S = {(v, r): dict(o, reltol=r, abstol=r / 100) for v, o in VARIANTS.items() for r in TOLS}
        got = sweep(cfg, sim, S, repeats)
        for v in VARIANTS:
            pts = [(r, got[(v, r)][0], got[(v, r)][1]) for r in TOLS]
            at = [at_error(pts, t) for t in TARGETS]
            pts_txt = "; ".join(f"{r:g}: {got[(v, r)][0] * 1e6:.2g} um, {got[(v, r)][1]:.4f}, {got[(v, r)][3]:.2f}" for r in TOLS)
            print(f"| {start:g} m | {v} | " + " | ".join("-" if a is None else f"{a:.4f}" for a in at) + f" | {pts_txt} |",
                  flush=True)


def car(repeats):
    cfg, sim = case2("car", 250.0)
    keys = (next(iter(VARIANTS)), "vehicle runs (order 4, 1.0)")
    S = {(v, r): dict(VARIANTS[v], reltol=r, abstol=r / 100) for v in keys for r in (1e-4, 3e-4, 1e-3)}
    got = sweep(cfg, sim, S, repeats)
    print("| car, 4 bogies | reltol | error | CPU s/s | steps/s | residuals/step |\n|---|---|---|---|---|---|")
    for (v, r), (e, c, sps, rps) in got.items():
        print(f"| {v} | {r:g} | {e * 1e6:.2f} um | {c:.4f} | {sps:.0f} | {rps:.2f} |", flush=True)


START = 20.0


def feature(kind, kmh, tmp):
    """A smooth tangent with a 1 mm, 0.5 m raised-cosine bump (on both rails) or 1 mm joint steps
    every 25 m (transition 0.5 m), the first 100 m (40 m at 10 km/h) ahead of the start."""
    lead = 40.0 if kmh <= 10 else 100.0
    V = kmh / 3.6
    if kind == "bump":
        b0 = START + lead
        s = np.arange(b0 - 2.0, b0 + 2.5 + 1e-9, 0.025)
        u = np.clip((s - b0) / 0.5, 0.0, 1.0)
        path = f"{tmp}/bump_{kmh:g}.csv"
        np.savetxt(path, np.column_stack([s, 0.5e-3 * (1 - np.cos(2 * np.pi * u))]), delimiter=",",
                   header="s,value", comments="")
        irr = {"measured": [{"file": path, "rail": r, "direction": "vertical", "taper": 0.0} for r in ("left", "right")]}
        duration = (lead + 8.0) / V + 0.5
    else:
        irr = {"girder": {"span": 25.0, "first_support": START + lead, "joint_step": 1e-3, "transition": 0.5,
                          "midspan_deflection": 0.0}}
        duration = (lead + 60.0) / V
    return config_from_dict({"run": {"speed_kmh": kmh, "duration": round(duration, 2), "dt": 0.01, "start": START,
                                     "fade_in": 0.0},
                             "guideway": {"gauge": 1.85, "sections": [{"type": "tangent", "length": START + lead + 100}],
                                          "irregularities": irr}})


def features(repeats):
    import tempfile
    keys = (next(iter(VARIANTS)), "vehicle runs (order 4, 1.0)")
    print("| feature, reltol 1e-4 | " + " | ".join(keys) + " |\n|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for kind, kmh in (("bump", 80.0), ("bump", 10.0), ("joint", 80.0), ("joint", 10.0), ("joint", 200.0)):
            cfg = feature(kind, kmh, tmp)
            sim = prepare(cfg, log=quiet)
            got = sweep(cfg, sim, {v: dict(VARIANTS[v], reltol=1e-4, abstol=1e-6) for v in keys}, repeats,
                        ref_options={"max_step_size": cfg.max_step_size / 4})
            print(f"| {kind} {kmh:g} km/h | " + " | ".join(f"{got[v][0] * 1e6:.2f} um, {got[v][1]:.4f} s/s" for v in keys)
                  + " |", flush=True)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--parts", nargs="+", choices=("frontier", "car", "features"), default=["frontier", "car", "features"])
    ap.add_argument("--repeats", type=int, default=2)
    a = ap.parse_args(argv)
    for part in a.parts:
        globals()[part](a.repeats)
        print()


if __name__ == "__main__":
    main()
