"""Flexible elevated guideway (issue 14): the cost of paper cases 1 and 2 on the flexible girders
against the same runs on the rigid guideway.

    .venv/bin/python -m bench.girders [--repeats 5]      (rows to stdout)

Four runs of the bogie model with irregularities, the whole case each (studies/paper_case{1,2}.toml
and their ``_flexible`` twins: the same configuration plus ``[guideway.girders]``, every span of the
route in modal coordinates), interleaved repeat by repeat in one process so that their ratios see the
same machine load. Per run: the CPU time of runner.simulate (time.process_time: the machine is
shared, and a run is single-threaded), the wall time, IDAS steps, and the number of states. Prepared
(compiled, equilibrium solved) before timing. ``measure`` returns a dict; ``rows`` formats it.
"""
from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
TARGET_CASE1 = 2.0   # issue 14: case 1 flexible at most 2x the rigid run
CASES = {"case1": "paper_case1", "case2": "paper_case2"}


def _prepare(stem: str):
    from maglev_sym.vehicle.config import load_config
    from maglev_sym.vehicle.setup import prepare

    cfg = load_config(str(REPO / "studies" / f"{stem}.toml"), {"run.model": "bogie", "run.irregularities": True})
    return cfg, prepare(cfg, log=lambda *_: None)


def _run(cfg, sim):
    from .common import run

    t0, w0 = time.process_time(), time.perf_counter()
    res, _ = run(sim.compiled, cfg, sim)
    return res, time.process_time() - t0, time.perf_counter() - w0


def measure(repeats: int = 5, log=lambda *_: None) -> dict:
    runs = {f"{case}_{kind}": stem + ("_flexible" if kind == "flexible" else "")
            for case, stem in CASES.items() for kind in ("rigid", "flexible")}
    prepared = {name: _prepare(stem) for name, stem in runs.items()}
    samples = {name: [] for name in runs}
    last = {}
    for r in range(repeats):
        for name, (cfg, sim) in prepared.items():
            res, cpu, wall = _run(cfg, sim)
            samples[name].append((cpu, wall))
            last[name] = res
        log(f"[girders] repeat {r + 1}/{repeats}")
    out = {"repeats": repeats}
    for name, (cfg, sim) in prepared.items():
        res = last[name]
        out[name] = {"cpu_s": statistics.median(c for c, _ in samples[name]),
                     "wall_s": statistics.median(w for _, w in samples[name]),
                     "cpu_samples": [c for c, _ in samples[name]], "steps": res.stats["n_steps"],
                     "states": int(sim.compiled.nx), "duration": float(cfg.run.duration),
                     "spans": 0 if sim.model.girders is None else sim.model.girders.n_spans,
                     "reltol": cfg.run.reltol, "abstol": cfg.run.abstol}
    for case in CASES:
        rig, flex = out[f"{case}_rigid"], out[f"{case}_flexible"]
        out[f"{case}_ratio"] = flex["cpu_s"] / rig["cpu_s"]
        out[f"{case}_ratio_per_repeat"] = sorted(f / r for f, r in zip(flex["cpu_samples"], rig["cpu_samples"]))
    return out


def rows(R: dict) -> list[str]:
    """Bench table rows (measurement | value | target | details)."""
    out = []
    for case in CASES:
        rig, flex = R[f"{case}_rigid"], R[f"{case}_flexible"]
        target = f"<= {TARGET_CASE1:g}x" + (" **met**" if R[f"{case}_ratio"] <= TARGET_CASE1 else " **not met**") \
            if case == "case1" else ""
        per = ", ".join(f"{x:.2f}" for x in R[f"{case}_ratio_per_repeat"])
        out.append(f"| girders: paper {case.replace('case', 'case ')} flexible vs rigid (bogie, irregular), CPU | "
                   f"**{R[f'{case}_ratio']:.2f}x** ({flex['cpu_s']:.3g} s vs {rig['cpu_s']:.3g} s) | {target} | "
                   f"median of {R['repeats']} interleaved runs of {rig['duration']:g} s simulated (ratio per repeat "
                   f"{per}); {flex['spans']} spans, {flex['states']} states vs {rig['states']}; {flex['steps']} vs "
                   f"{rig['steps']} steps; reltol {rig['reltol']:g}, abstol {rig['abstol']:g} |")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m bench.girders", description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args(argv)
    import json
    import sys

    R = measure(a.repeats, log=lambda *m: print(*m, file=sys.stderr, flush=True))
    print(json.dumps(R), file=sys.stderr)
    print("\n".join(rows(R)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
