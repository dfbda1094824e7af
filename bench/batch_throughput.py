"""Batch throughput: a 16-run Monte Carlo (studies/bench_mc16_study.toml: paper case 1, bogie model,
16 roughness realisations of 2.5 s simulated each) on a local Dask cluster of 1 and of 2 workers.

    .venv/bin/python bench/batch_throughput.py [--repeats N] [--study FILE] [--header]

Each timing starts with an empty run directory and with the cluster already up and every worker
warmed (package imported, compiled model loaded): it measures run throughput, not start-up; the 1-
and 2-worker timings alternate. Prints the median over ``--repeats`` (default 1) as one markdown
table row (``--header`` adds the header):

    | batch throughput, 16 runs x 2.5 s (bench_mc16) | a runs/s | b runs/s | b/a x (target >= 1.8; 2 busy loops ...: c x) |

The issue's target is >= 1.8x on 2 workers; on a machine whose 2 cores are shared with other work
the ratio measures the share of the second core this benchmark got, so the row also gives two
ceilings measured in the same run: the same runs in 2 plain processes (half each) against 1, no
Dask (what the machine gives this workload: the engine cannot beat it), and two busy loops against
one, before and after (their minimum; these miss the cache and memory contention of real runs).
This virtual machine's hypervisor takes CPU away when both vCPUs are busy (top showed 30% steal
time with 2 workers running), so all three ratios move from run to run.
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


def _plain_runs(args) -> float:
    """Seconds to run ``runs`` one after the other in this process (no Dask), to throwaway files."""
    runs, warm = args
    from maglev_sym.batch.engine import execute_run
    with tempfile.TemporaryDirectory(prefix="maglev-bench-") as tmp:
        if warm:
            execute_run(runs[0][0], runs[0][1], str(Path(tmp) / "warm.h5"))
        t0 = time.perf_counter()
        for k, (resolved, base_dir) in enumerate(runs):
            execute_run(resolved, base_dir, str(Path(tmp) / f"{k}.h5"))
        return time.perf_counter() - t0


def plain_ceiling(study) -> float:
    """The same runs in 2 plain processes (half each) against 1 (all), no Dask: what this machine
    gives this workload now (caches and memory shared, other tenants' load), the engine's own ceiling."""
    import multiprocessing as mp
    runs = [(r.cfg.resolved, r.base_dir) for r in study.runs]
    half = len(runs) // 2
    with mp.get_context("spawn").Pool(2) as pool:
        pool.map(_plain_runs, [(runs[:1], True), (runs[:1], True)])     # import, load the model, warm
        one = pool.apply(_plain_runs, ((runs, False),))
        t0 = time.perf_counter()
        pool.map(_plain_runs, [(runs[:half], False), (runs[half:], False)])
        two = time.perf_counter() - t0
    return one / two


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
    plain = []
    # both clusters up and warm, then 1- and 2-worker timings alternate, so that other processes'
    # load (which comes and goes) weighs on both alike
    times = {1: [], 2: []}
    with Engine(1, progress=False, log=_quiet) as e1, Engine(2, progress=False, log=_quiet) as e2:
        e1.warm(study.runs)
        e2.warm(study.runs)
        for _ in range(a.repeats):
            times[1].append(timed(e1, study))
            times[2].append(timed(e2, study))
    # Dask's clusters are down again: the plain-process ceiling has the two cores to itself
    for _ in range(a.repeats):
        plain.append(plain_ceiling(study))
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
    print(f"same runs in 2 plain processes vs 1 (no Dask): {', '.join(f'{c:.2f}x' for c in plain)}", file=sys.stderr)
    note = (f"the same runs in 2 plain processes, no Dask: {statistics.median(plain):.2f}x; "
            f"2 busy loops: {ceiling:.2f}x" + ("" if a.repeats == 1 else f"; medians of {a.repeats}"))
    print(f"| batch throughput, {n} runs x {dur:g} s ({study.name}) | {rate[1]:.3f} runs/s | {rate[2]:.3f} runs/s | "
          f"{ratio:.2f}x (target >= 1.8; {note}) |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
