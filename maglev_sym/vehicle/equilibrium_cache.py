"""The static equilibria of vehicle/setup.py kept on disk, so that a new process (a CLI run, a batch
worker) loads the state instead of solving for it.

Key: the sha256 of everything the solve reads (``equilibrium_key``): the compiled model (its name,
the manifest's input hash and the sha256 of its C), the whole parameter vector the solve uses (every
vehicle, magnet, control and drive value, speed and start among them, and the track data), the
starting state and guess, the controller values it sets the integrators from, the solver settings,
the source of the code that solves (setup.py, runner/initial.py) and the numpy/SciPy versions.
A value changed anywhere is a different key, hence a fresh solve; the cached state is the one a
fresh solve wrote, stored as raw float64, so a hit returns it bit for bit.

Where: ``$MAGLEV_SYM_CACHE`` if set, else ``$XDG_CACHE_HOME/maglev_sym`` (default
``~/.cache/maglev_sym``), in ``equilibria/<key>.npy``. Not under generated/: that directory holds
the reproducible output of ``make derive`` (committed for the small rigs, possibly shared read-only
by a cluster's workers); an equilibrium is a run-time result of one machine's solve.

Concurrency: a writer writes a temporary file in the same directory and renames it over the target
(``os.replace``, atomic on POSIX), so a reader sees a complete file or none; two processes writing
the same key write the same bytes. A file that cannot be read back as the expected state (truncated
by a full disk, another format) is a miss. A cache that cannot be written (read-only home) costs
only the solve.
"""
from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numpy as np
import scipy

from ..store.files import write_atomic

PACKAGE = Path(__file__).resolve().parents[1]
#: the code whose behaviour the cached state depends on (besides the compiled model)
SOLVER_SOURCES = ("vehicle/setup.py", "runner/initial.py")
FORMAT = "maglev_sym equilibrium v1"


def cache_dir() -> Path:
    root = os.environ.get("MAGLEV_SYM_CACHE")
    if not root:
        root = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "maglev_sym"
    return Path(root) / "equilibria"


def equilibrium_key(manifest: dict, arrays: dict, values: dict) -> str:
    """sha256 of the compiled model's identity, the named float64 ``arrays`` (bytes and shape), the
    scalar ``values`` (solver settings, controller values; by repr, exact for floats), the solving
    code's source and the numerical libraries' versions."""
    h = hashlib.sha256(FORMAT.encode())
    for k in ("name", "hash", "c_sha256", "cold_sha256"):
        h.update(f"{k}={manifest.get(k)}".encode())
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name], dtype=np.float64)
        h.update(f"{name}{a.shape}".encode())
        h.update(a.tobytes())
    h.update(repr(sorted(values.items())).encode())
    for rel in SOLVER_SOURCES:
        h.update(rel.encode())
        h.update((PACKAGE / rel).read_bytes())
    h.update(f"numpy {np.__version__} scipy {scipy.__version__}".encode())
    return h.hexdigest()


def load(key: str, size: int) -> np.ndarray | None:
    """The cached state of ``key``, or None (absent, unreadable, or not a float64 vector of ``size``)."""
    try:
        x = np.load(cache_dir() / f"{key}.npy", allow_pickle=False)
    except (OSError, ValueError, EOFError):
        return None
    if x.dtype != np.float64 or x.shape != (size,):
        return None
    return x


def store(key: str, x: np.ndarray) -> None:
    """Write the state of ``key`` atomically; an unwritable cache is silently skipped (a miss next time)."""
    def write(tmp):
        with open(tmp, "wb") as f:
            np.save(f, np.ascontiguousarray(x, dtype=np.float64), allow_pickle=False)
    try:
        write_atomic(cache_dir() / f"{key}.npy", write)
    except OSError:
        pass
