"""The ``maglev-sym batch`` and ``maglev-sym tolerance`` commands (cli.py parses the arguments)."""
from __future__ import annotations

import sys
import time
from pathlib import Path

__all__ = ["add_parsers", "batch", "tolerance"]


def _default_out(study) -> Path:
    return Path("out") / Path(study).stem


def add_parsers(sub) -> None:
    """Add the ``batch`` and ``tolerance`` sub-commands to an argparse sub-parser collection."""
    for name, help_ in (("batch", "run a study (sweep, Monte Carlo) on Dask: DIR/runs/*.h5 and DIR/index.h5"),
                        ("tolerance", "guideway tolerance search of a study's [tolerance] table: report in DIR")):
        p = sub.add_parser(name, help=help_)
        p.add_argument("study", type=Path)
        p.add_argument("--out", type=Path, default=None, help="output directory (default out/<study name>)")
        p.add_argument("--workers", type=int, default=None, help="local worker processes (default: the number of CPUs)")
        p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="an existing Dask scheduler, e.g. tcp://10.0.0.5:8786 (the output directory must "
                            "be shared with its workers)")
        p.add_argument("--no-progress", action="store_true", help="no progress bar")


def _log(msg):
    print(msg, file=sys.stderr, flush=True)


def batch(a) -> int:
    from .engine import Engine, run_study, summarise
    from .study import load_study
    t0 = time.perf_counter()
    study = load_study(a.study)                  # validates every run before anything starts
    out = a.out or _default_out(a.study)
    try:
        with Engine(a.workers, a.scheduler, progress=False if a.no_progress else None, log=_log) as engine:
            index, results = run_study(study, out, engine)
    except KeyboardInterrupt:
        print(f"{study.name}: interrupted; the finished runs are in {out / 'runs'}: run the same command "
              "again to resume", file=sys.stderr)
        return 130
    c = summarise(results)
    print(f"{study.name}: {len(study.runs)} points, {len(results)} runs ({c['computed']} computed now, "
          f"{len(results) - c['computed'] - c['error']} from earlier): {c['ok']} ok, {c['failed']} failed"
          + (f", {c['error']} errors (no file; run again to retry)" if c["error"] else "")
          + f"; {time.perf_counter() - t0:.1f} s; index {index}")
    return 1 if c["error"] else 0


def tolerance(a) -> int:
    from .engine import Engine
    from .study import load_study
    from .tolerance import parse_tolerance, run_tolerance, validate
    out = a.out or _default_out(a.study)
    study = load_study(a.study, build=False)
    spec = parse_tolerance(study)
    validate(study, spec)                        # before the cluster starts
    out.mkdir(parents=True, exist_ok=True)
    try:
        with Engine(a.workers, a.scheduler, progress=False if a.no_progress else None, log=_log) as engine:
            report = run_tolerance(study, out, engine, spec, log=_log)
    except KeyboardInterrupt:
        print(f"{study.name}: interrupted; the finished runs are in {out / 'runs'}: run the same command "
              "again to resume (they are not recomputed)", file=sys.stderr)
        return 130
    print((out / "tolerance.md").read_text())
    print(f"report: {out / 'tolerance.md'}, {out / 'tolerance.png'}, {out / 'tolerance.json'}")
    return 1 if any(g["errors"] for g in report["groups"]) else 0
