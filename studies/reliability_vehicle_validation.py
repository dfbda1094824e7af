"""The table of docs/reliability.md §8: importance sampling and subset simulation against brute-force
Monte Carlo on a vehicle limit state (tests/vehicle_reliability_case.py: paper case 1, bogie model,
1.5 s over one joint, the reduced as-built input model, contact at a skid clearance where P per
passage is about 1e-2 and about 1e-3). Rewrites the table between the markers in docs/reliability.md.

    .venv/bin/python studies/reliability_vehicle_validation.py [WORKERS] [--averaged]   # 2 workers by default

The runs go to out/reliability_vehicle_validation/runs, so a second call resumes from them; the
Monte Carlo sample is the same at both thresholds (a run does not depend on the threshold), so the
second level's Monte Carlo comes from the first's runs. Every row of that table is conditional on
the roughness of realisation 1 (the reduced input model fixes it), its Monte Carlo reference too.

``--averaged`` writes the table of docs/reliability.md §8.2 instead: at about 1e-2, importance
sampling averaged over ``REALISATIONS`` roughness realisations (roughness_average.py) against a
Monte Carlo reference whose runs each draw their own roughness realisation (run i realisation
1 + i, with the structural inputs of the same seed): both unconditional.
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from maglev_sym.acceptance.reliability.estimate import clopper_pearson, standard_normal_sample  # noqa: E402
from maglev_sym.acceptance.reliability.methods import estimate  # noqa: E402
from maglev_sym.acceptance.reliability.roughness_average import Conditional, averaged  # noqa: E402
from maglev_sym.acceptance.reliability.secant import SecantLimitState  # noqa: E402
from maglev_sym.batch.engine import Engine  # noqa: E402
from vehicle_reliability_case import THRESHOLDS, vehicle_inputs, vehicle_limit_state  # noqa: E402

BEGIN, END = "<!-- vehicle validation table: studies/reliability_vehicle_validation.py -->", "<!-- end of vehicle validation table -->"
AVG_BEGIN, AVG_END = ("<!-- averaged vehicle validation table: studies/reliability_vehicle_validation.py --averaged -->",
                      "<!-- end of averaged vehicle validation table -->")
MC_RUNS, IS_RUNS, SUBSET_RUNS, SEED = 1200, 192, 1000, 1
HEADER = ["| P about | contact threshold | method | P per passage | 95 % interval | runs | wall s | overlaps MC |",
          "|---|---|---|---|---|---|---|---|"]
REALISATIONS, AVERAGED_IS_RUNS, MC_OWN_ROUGHNESS_RUNS = 3, 128, 400
OUT = ROOT / "out" / "reliability_vehicle_validation"


def overlap(a, b):
    return a[0] <= b[1] and b[0] <= a[1]


def level_rows(inputs, level, engine, log):
    ls = vehicle_limit_state(inputs, THRESHOLDS[level], engine, OUT / "runs")
    out = []
    t0 = time.perf_counter()
    mc = estimate(ls, "monte-carlo", budget=MC_RUNS, block=50, seed=SEED, log=log)
    out.append((mc, time.perf_counter() - t0))
    t0 = time.perf_counter()
    imp = estimate(ls, "importance", surrogate=SecantLimitState(ls), budget=IS_RUNS, block=32, seed=SEED)
    out.append((imp, time.perf_counter() - t0))
    log(f"{level:g}: importance {imp.p:.3g} {imp.ci95_passage}")
    t0 = time.perf_counter()
    sub = estimate(ls, "subset", budget=SUBSET_RUNS, block=50, target=level, seed=SEED)
    out.append((sub, time.perf_counter() - t0))
    log(f"{level:g}: subset {sub.p:.3g} {sub.ci95_passage}")
    rows = []
    for e, wall in out:
        agree = "reference" if e is mc else ("yes" if overlap(e.ci95_passage, mc.ci95_passage) else "**no**")
        rows.append(f"| {level:g} | {THRESHOLDS[level] * 1e3:.3f} mm | {e.method} | {e.p:.3g} | "
                    f"[{e.ci95_passage[0]:.3g}, {e.ci95_passage[1]:.3g}] | {e.runs} | {wall:.0f} | {agree} |")
    return rows


def averaged_rows(inputs, engine, log, level=1e-2):
    """The unconditional pair at ``level`` (module docstring), and each realisation's conditional
    importance-sampling estimate."""
    import openturns as ot
    ls = vehicle_limit_state(inputs, THRESHOLDS[level], engine, OUT / "runs")
    t0 = time.perf_counter()
    ot.RandomGenerator.SetSeed(SEED)
    U = standard_normal_sample(MC_OWN_ROUGHNESS_RUNS, ls.n_inputs)
    first, k = inputs.realisation, 0
    for i in range(0, len(U), 50):
        M = ls.evaluate_block(U[i:i + 50], range(first + i, first + min(i + 50, len(U))))
        k += int((M.min(axis=1) <= 0).sum())
        log(f"monte-carlo, own roughness: {min(i + 50, len(U))}/{len(U)} runs, {k} failures")
    mc = (k / len(U), clopper_pearson(k, len(U)), len(U), time.perf_counter() - t0)
    t0 = time.perf_counter()
    views = {n: Conditional(ls, n) for n in range(first, first + REALISATIONS)}
    avg = averaged(lambda r, n: estimate(views[n], "importance", surrogate=SecantLimitState(views[n]),
                                         budget=AVERAGED_IS_RUNS,
                                         block=32, seed=SEED + r), list(views), log=log)
    wall = time.perf_counter() - t0
    thr = f"{THRESHOLDS[level] * 1e3:.3f} mm"
    rows = [f"| {level:g} | {thr} | monte-carlo, each run its own roughness | {mc[0]:.3g} | "
            f"[{mc[1][0]:.3g}, {mc[1][1]:.3g}] | {mc[2]} | {mc[3]:.0f} | reference |",
            f"| {level:g} | {thr} | importance, mean of {REALISATIONS} roughness realisations | {avg.p:.3g} | "
            f"[{avg.ci95_passage[0]:.3g}, {avg.ci95_passage[1]:.3g}] | {avg.runs} | {wall:.0f} | "
            f"{'yes' if overlap(avg.ci95_passage, mc[1]) else '**no**'} |"]
    rows += [f"| {level:g} | {thr} | importance given realisation {x['realisation']} | {x['p']:.3g} | "
             f"[{x['ci95_passage'][0]:.3g}, {x['ci95_passage'][1]:.3g}] | {x['runs']} | | conditional |"
             for x in avg.extra["realisations"]]
    return rows


def write_table(begin, end, rows, note):
    text = "\n".join([begin, "", *rows, "", note, end])
    doc = ROOT / "docs" / "reliability.md"
    old = doc.read_text()
    if begin in old:
        i, j = old.index(begin), old.index(end) + len(end)
        doc.write_text(old[:i] + text + old[j:])
    else:
        doc.write_text(old.rstrip("\n") + "\n\n" + text + "\n")
    print(text)


def main():
    args = [a for a in sys.argv[1:] if a != "--averaged"]
    workers = int(args[0]) if args else 2
    t0 = time.perf_counter()
    inputs = vehicle_inputs(OUT)
    if "--averaged" in sys.argv[1:]:
        with Engine(workers, progress=False, log=lambda *_: None) as engine:
            rows = averaged_rows(inputs, engine, print)
        write_table(AVG_BEGIN, AVG_END, HEADER + rows,
                    f"({inputs.n_inputs} inputs; {workers} workers; {time.perf_counter() - t0:.0f} s in all; "
                    f"OpenTURNS seeds {SEED} (Monte Carlo), {SEED} + r (the r-th realisation's importance sampling))")
        return
    rows = list(HEADER)
    with Engine(workers, progress=False, log=lambda *_: None) as engine:
        for level in (1e-2, 1e-3):
            rows += level_rows(inputs, level, engine, print)
    write_table(BEGIN, END, rows,
                f"({inputs.n_inputs} inputs; {workers} workers; {time.perf_counter() - t0:.0f} s in all; "
                f"OpenTURNS seed {SEED}; the second level's Monte Carlo runs are the first's, from the run cache; "
                "wall s is this call's: runs a previous call left in the run cache cost only their reading)")


if __name__ == "__main__":
    main()
