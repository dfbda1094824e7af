"""The guideway's spline tables outside p: the C in track_table.c, compiled into every vehicle library.

A table is one float64 array (track_table.c's layout) built by ``TrackExport.split``; its first
entry is ``fingerprint`` of the rest, which the run's p also carries: the library reads the table
registered under p's id, and fails to evaluate if there is none. ``load(library, table)`` registers
it with a loaded library (and with the stand-alone build used by CasADi's virtual machine) for the
rest of the process (the 64 most recent tables stay registered).
"""
from __future__ import annotations

import ctypes
import hashlib
import os
import subprocess
from functools import lru_cache
from pathlib import Path

import casadi as ca
import numpy as np

from ..store.files import write_atomic

SOURCE = Path(__file__).with_name("track_table.c")
GATHER = "maglev_track_gather"
N_HEADER = 8


def fingerprint(data: np.ndarray) -> float:
    """A positive integer below 2**52 (exact as a double) from the sha256 of ``data``'s bytes."""
    h = hashlib.sha256(np.ascontiguousarray(data, dtype=np.float64).tobytes()).digest()
    return float(int.from_bytes(h[:7], "little") % (1 << 52) + 1)


@lru_cache(maxsize=None)
def standalone_library() -> Path:
    """track_table.c alone as a shared library (keyed by its source), for ca.external at derive time
    and for DAEs evaluated uncompiled (CasADi's virtual machine)."""
    from .model import GENERATED

    key = hashlib.sha256(SOURCE.read_bytes()).hexdigest()[:16]
    so = GENERATED / "_track_table" / f"track_table-{key}.so"
    if not so.exists():
        def build(tmp):
            cmd = [os.environ.get("CC", "gcc"), "-O2", "-fPIC", "-shared", str(SOURCE), "-o", str(tmp), "-lm"]
            proc = subprocess.run(cmd, capture_output=True, text=True)
            if proc.returncode != 0:
                raise RuntimeError(f"compiling {SOURCE} failed:\n{proc.stderr[-4000:]}")
        write_atomic(so, build)
    return so


@lru_cache(maxsize=None)
def gather() -> ca.Function:
    """ca.Function maglev_track_gather(s, id) -> (loc, coef, seg) from the stand-alone build; generated
    code that calls it calls the symbol of the same name, which compile_c links in (track_table.c)."""
    return ca.external(GATHER, str(standalone_library()))


@lru_cache(maxsize=None)
def _cdll(path: str):
    lib = ctypes.CDLL(path)
    lib.maglev_track_load.argtypes = [ctypes.POINTER(ctypes.c_double), ctypes.c_longlong]
    lib.maglev_track_load.restype = ctypes.c_int
    lib.maglev_track_has.argtypes = [ctypes.c_double]
    lib.maglev_track_has.restype = ctypes.c_int
    return lib


def load(library_path, table: np.ndarray) -> None:
    """Register ``table`` with the library at ``library_path`` (as loaded by ca.external: dlopen
    gives the same instance) and with the stand-alone build; a table registered already is kept."""
    table = np.ascontiguousarray(table, dtype=np.float64)
    if table.size < N_HEADER or table[0] != fingerprint(table[1:]):
        raise ValueError("track table: header or fingerprint does not match its data (build it with TrackExport.split)")
    for path in {str(Path(library_path).resolve()), str(standalone_library().resolve())}:
        lib = _cdll(path)
        if lib.maglev_track_load(table.ctypes.data_as(ctypes.POINTER(ctypes.c_double)), table.size) != 0:
            raise ValueError(f"track table rejected by {path} (malformed header)")


def registered(library_path, table_id: float) -> bool:
    """Whether a library holds the table with this id."""
    return bool(_cdll(str(Path(library_path).resolve())).maglev_track_has(float(table_id)))
