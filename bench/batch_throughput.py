"""Batch throughput: a 16-run Monte Carlo (studies/bench_mc16_study.toml: paper case 1, bogie model,
16 roughness realisations of 2.5 s simulated each) on a local Dask cluster of 1 and of 2 workers.

    .venv/bin/python bench/batch_throughput.py [--repeats N] [--study FILE] [--header]

Each timing starts with an empty run directory and with the cluster already up and every worker
warmed (package imported, compiled model loaded): it measures run throughput, not start-up; the 1-
and 2-worker timings alternate. Prints the median over ``--repeats`` (default 1) as one markdown
table row (``--header`` adds the header):

    | batch throughput, 16 runs x 2.5 s (bench_mc16) | a runs/s | b runs/s | b/a x (target >= 1.8; 2 busy loops ...: c x) |

The issue's target is >= 1.8x on 2 workers; on a machine whose 2 cores are shared with other work
the ratio measures the share of the second core this benchmark got, so the row also gives the
speed-up of two plain busy loops over one, measured just before and after (its minimum): the
ceiling of the ratio on the machine as it is.
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from maglev_sym.batch.engine import Engine
from maglev_sym.batch.study import load_study


def _quiet(*_a, **_k):
    pass


def timed(engine, study) -> float:
    """Wall-clock seconds of one complete run of the study (empty run directory) on ``engine``."""
    with tempfile.TemporaryDirectory(prefix="maglev-bench-") as tmp:
        t0 = time.perf_counter()
        res = engine.run(study.runs, Path(tmp) / "runs")
        t = time.perf_counter() - t0
    bad = [r["status"] for r in res.values() if r.get("status") != "ok"]
    if bad:
        print(f"warning: {len(bad)} runs not ok: {bad[:3]}", file=sys.stderr)
    return t


def _spin(n: int) -> float:
    t0 = time.perf_counter()
    x = 0
    for i in range(n):
        x += i
    return time.perf_counter() - t0


def parallel_ceiling(n: int = 10_000_000) -> float:
    """Throughput of 2 CPU-bound processes relative to 1, on this machine now (other users' load
    included): the ceiling of the 2-worker ratio. 2.0 on 2 idle cores."""
    import multiprocessing as mp
    with mp.get_context("spawn").Pool(2) as pool:
        pool.map(_spin, [1000, 1000])                      # start-up out of the timing
        one = pool.apply(_spin, (n,))
        t0 = time.perf_counter()
        pool.map(_spin, [n, n])
        two = time.perf_counter() - t0
    return 2 * one / two


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=1)
    ap.add_argument("--study", type=Path, default=REPO / "studies" / "bench_mc16_study.toml")
    ap.add_argument("--header", action="store_true")
    a = ap.parse_args(argv)
    study = load_study(a.study)
    n = len(study.runs)
    load0 = os.getloadavg()[0]
    ceiling0 = parallel_ceiling()
    # both clusters up and warm, then 1- and 2-worker timings alternate, so that other processes'
    # load (which comes and goes) weighs on both alike
    times = {1: [], 2: []}
    with Engine(1, progress=False, log=_quiet) as e1, Engine(2, progress=False, log=_quiet) as e2:
        e1.warm(study.runs)
        e2.warm(study.runs)
        for _ in range(a.repeats):
            times[1].append(timed(e1, study))
            times[2].append(timed(e2, study))
    rate = {}
    for w, ts in times.items():
        rate[w] = n / statistics.median(ts)
        print(f"{w} worker(s): {', '.join(f'{t:.1f} s' for t in ts)} for {n} runs -> {rate[w]:.3f} runs/s",
              file=sys.stderr)
    dur = study.runs[0].cfg.duration
    if a.header:
        print("| benchmark | 1 worker | 2 workers | ratio |")
        print("|---|---|---|---|")
    ratio = rate[2] / rate[1]
    # what other processes leave of the second core is what the ratio depends on: measured before
    # and after as the speed-up of 2 busy loops over 1 (2.0 on an idle 2-core machine)
    after = parallel_ceiling()
    ceiling = min(ceiling0, after)
    print(f"2 busy loops vs 1: {ceiling0:.2f}x before, {after:.2f}x after; load avg {load0:.1f} before",
          file=sys.stderr)
    note = f"2 busy loops on this machine now: {ceiling:.2f}x" + ("" if a.repeats == 1 else f"; median of {a.repeats}")
    print(f"| batch throughput, {n} runs x {dur:g} s ({study.name}) | {rate[1]:.3f} runs/s | {rate[2]:.3f} runs/s | "
          f"{ratio:.2f}x (target >= 1.8; {note}) |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
