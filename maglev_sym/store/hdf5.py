"""One simulation run in one HDF5 file, written atomically.

The datasets, their units, dimensions and meaning are declared once, in schema.py (``FIELDS``; its
module docstring has the generated table). Every dataset has ``units`` (CF; also ``unit``, as older
files have only that) and a ``description``
attribute; every axis of a time history is an HDF5 dimension scale (time, magnet, axis,
euler_parameter, s), so ``xarray.open_dataset(path, group="gaps", engine="h5netcdf")`` gives the
coordinates ``time`` and ``magnet``. Groups keep insertion order. The frames of the body vectors
are the vehicle code's convention, not this module's; it stores what it is given.

Root attributes: ``status`` ("ok" or "failed: <reason>"), ``config`` (the full resolved config, TOML
text), ``generated_hash``, ``package_version``, ``wall_time_s`` (float, s), ``solver_stats`` (JSON
text: IDAS's counters and times, and for a vehicle run the options it used), ``max_constraint_drift`` (float, max |Phi|), ``max_norm_drift`` (float, max |p^T p - 1|),
``n_magnets``, ``format`` ("maglev_sym run") and ``schema_version``.

Atomicity (files.py): the file is built as ``.<name>.<n>.<pid>.tmp`` in the target directory, fsynced,
then renamed onto the final name. A writer killed at any point leaves the final name either absent
or holding the previous complete file; a SIGKILLed writer's stale ``.*.tmp`` is never read, and
``remove_stale_temp_files`` deletes those of dead processes.
"""
from __future__ import annotations

import json
import math
import os
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import h5py
import numpy as np

from .. import __version__
from ..validation import FieldError
from . import schema
from .files import write_atomic
from .schema import SCHEMA_VERSION, UNITS

__all__ = [
    "FORMAT",
    "SCHEMA_VERSION",
    "UNITS",
    "RunRecord",
    "RunRecordError",
    "flatten_guideway",
    "read_run",
    "remove_stale_temp_files",
    "run_provenance",
    "run_status",
    "write_run",
]

FORMAT = "maglev_sym run"

GAP_FIELDS = schema.data_fields("gaps")
MAGNET_FIELDS = {k: f for k, f in schema.data_fields("magnets").items() if k != "names"}
BODY_FIELDS = schema.data_fields("bodies/{body}")

# ~64 KiB chunks of float64 rows: a whole time history of all magnets is read in a few chunks and
# gzip still sees enough data to compress well.
_CHUNK_ELEMENTS = 8192
# Below this many elements compression costs more (chunk index, filter) than it saves.
_COMPRESS_MIN = 1024


class RunRecordError(FieldError):
    """A RunRecord is inconsistent. The message starts with the field path, e.g. ``gaps/lateral: ...``."""


@dataclass
class RunRecord:
    """Everything one run file holds (schema.FIELDS declares the layout and units).

    time : (n_t,) s, strictly increasing.
    gaps : {"vertical", "lateral", "vertical_rate", "lateral_rate"} -> (n_t, n_m) arrays [m, m/s].
    magnets : {"current" [A], "voltage" [V], "lift" [N], "guidance" [N], "station" [m]} -> (n_t, n_m)
        arrays, and "names" -> list of n_m unique strings (column order), e.g. "bogie1/left/front".
    bodies : name -> {"position" (n_t,3) m, "euler" (n_t,4) 1, "velocity" (n_t,3) m/s,
        "angular_velocity" (n_t,3) rad/s, "acceleration" (n_t,3) m/s^2, "specific_force" (n_t,3) m/s^2}.
        Insertion order is kept.
    guideway : nested dict, leaves ``(array, unit)``; keys may also contain "/" ("alignment/x").
        ``read_run`` returns it flat: {"alignment/x": (array, "m"), ...} (see ``flatten_guideway``).
    status : "ok" or "failed: <reason>".
    config : the full resolved config as TOML text (a dict is accepted and converted with tomli_w).
    generated_hash, package_version : provenance of the compiled model and of this package.
    wall_time_s : wall-clock time of the run [s].
    solver_stats : JSON-serialisable dict (numpy scalars and arrays are converted).
    max_constraint_drift : max |Phi| over the run; max_norm_drift : max |p^T p - 1|.
    """

    time: np.ndarray
    gaps: dict
    magnets: dict
    bodies: dict
    guideway: dict = field(default_factory=dict)
    status: str = "ok"
    config: str = ""
    generated_hash: str = ""
    package_version: str = __version__
    wall_time_s: float = math.nan
    solver_stats: dict = field(default_factory=dict)
    max_constraint_drift: float = math.nan
    max_norm_drift: float = math.nan

    @property
    def n_t(self) -> int:
        return int(np.shape(self.time)[0])

    @property
    def n_magnets(self) -> int:
        return len(self.magnets["names"])

    @property
    def failed(self) -> bool:
        return self.status.startswith("failed")

    def validate(self) -> None:
        """Raise RunRecordError naming the first inconsistent field; nothing is written before this passes."""
        _normalise(self)


def flatten_guideway(tree: dict, prefix: str = "") -> dict:
    """Nested {"alignment": {"x": (arr, "m")}} or flat {"alignment/x": (arr, "m")} -> flat dict."""
    out = {}
    if not isinstance(tree, dict):
        raise RunRecordError(f"guideway{'/' + prefix if prefix else ''}", f"must be a dict, got {type(tree).__name__}")
    for key, value in tree.items():
        if not isinstance(key, str) or not key.strip("/") or any(not part for part in key.strip("/").split("/")):
            raise RunRecordError(f"guideway/{prefix}{key}", "names must be non-empty strings")
        name = prefix + key.strip("/")
        if isinstance(value, dict):
            out.update(flatten_guideway(value, name + "/"))
        else:
            if name in out:
                raise RunRecordError(f"guideway/{name}", "given twice")
            out[name] = value
    return out


# ---------------------------------------------------------------------------------------------- checks

def _array(value, path: str, shape: tuple) -> np.ndarray:
    """float64 copy of ``value`` with the expected shape (None = any length)."""
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as err:
        raise RunRecordError(path, f"not a numeric array ({err})") from None
    if a.ndim != len(shape) or any(e is not None and e != s for e, s in zip(shape, a.shape)):
        want = "(" + ", ".join("any" if e is None else str(e) for e in shape) + ("," if len(shape) == 1 else "") + ")"
        raise RunRecordError(path, f"shape {a.shape}, expected {want}")
    return a


def _keys(d, path: str, required) -> None:
    if not isinstance(d, dict):
        raise RunRecordError(path, f"must be a dict, got {type(d).__name__}")
    missing = [k for k in required if k not in d]
    if missing:
        raise RunRecordError(f"{path}/{missing[0]}", "missing")
    extra = [k for k in d if k not in required]
    if extra:
        raise RunRecordError(f"{path}/{extra[0]}", f"unknown field; allowed: {', '.join(required)}")


def _unit(unit, path: str) -> str:
    if not isinstance(unit, str) or unit not in UNITS:
        raise RunRecordError(path, f"unit {unit!r} is not one of the SI units {sorted(UNITS)}")
    return unit


def _jsonable(obj):
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"{type(obj).__name__} is not JSON serialisable")


def _normalise(run: RunRecord) -> dict:
    """Check every field and return the arrays and attributes exactly as they will be written."""
    if not isinstance(run, RunRecord):
        raise TypeError(f"expected a RunRecord, got {type(run).__name__}")
    t = _time(run.time)
    names = _magnet_names(run.magnets)
    time_field = next(f for f in schema.FIELDS if f.path == "time")
    datasets = {"time": (t, time_field)}
    datasets.update(_magnet_arrays(run, t.shape[0], len(names)))
    datasets.update(_bodies(run.bodies, t.shape[0]))
    datasets.update(_guideway(run.guideway))
    _check_girders(datasets, t.shape[0])
    _check_tree(datasets)
    return {"datasets": datasets, "names": names, "attrs": _attrs(run, len(names))}


def _time(time) -> np.ndarray:
    t = _array(time, "time", (None,))
    if t.shape[0] < 1:
        raise RunRecordError("time", "empty; a run has at least its initial point")
    if not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        raise RunRecordError("time", "must be finite and strictly increasing")
    return t


def _magnet_names(magnets) -> list:
    _keys(magnets, "magnets", list(MAGNET_FIELDS) + ["names"])
    names = magnets["names"]
    if isinstance(names, str) or not all(isinstance(n, str) and n for n in names):
        raise RunRecordError("magnets/names", "must be a list of non-empty strings")
    names = list(names)
    if not names:
        raise RunRecordError("magnets/names", "empty; a run needs at least one magnet")
    if len(set(names)) != len(names):
        dup = next(n for n in names if names.count(n) > 1)
        raise RunRecordError("magnets/names", f"{dup!r} appears more than once")
    return names


def _magnet_arrays(run: RunRecord, n_t: int, n_m: int) -> dict:
    """The (time, magnet) arrays of gaps/ and magnets/, each checked against n_t and the names."""
    datasets = {}
    _keys(run.gaps, "gaps", list(GAP_FIELDS))
    for group, spec, source in (("gaps", GAP_FIELDS, run.gaps), ("magnets", MAGNET_FIELDS, run.magnets)):
        for key, fld in spec.items():
            path = f"{group}/{key}"
            a = _array(source[key], path, (None, None))
            if a.shape[0] != n_t:
                raise RunRecordError(path, f"has {a.shape[0]} time rows but time has n_t = {n_t}")
            datasets[path] = (a, fld)
    columns = {path: a.shape[1] for path, (a, _) in datasets.items()}
    if len(set(columns.values())) == 1 and n_m not in columns.values():
        # all the (time, magnet) arrays agree, so the name list is the odd one out
        raise RunRecordError("magnets/names", f"has {n_m} names but the gap and magnet arrays have "
                                              f"{next(iter(columns.values()))} columns")
    for path, cols in columns.items():
        if cols != n_m:
            raise RunRecordError(path, f"has {cols} magnet columns but magnets/names has {n_m} names")
    return datasets


def _bodies(bodies, n_t: int) -> dict:
    if not isinstance(bodies, dict):
        raise RunRecordError("bodies", f"must be a dict, got {type(bodies).__name__}")
    datasets = {}
    for body, q in bodies.items():
        if not isinstance(body, str) or not body or "/" in body or body in (".", ".."):
            raise RunRecordError(f"bodies/{body}", "body names must be non-empty strings without '/'")
        _keys(q, f"bodies/{body}", list(BODY_FIELDS))
        for key, fld in BODY_FIELDS.items():
            path = f"bodies/{body}/{key}"
            a = _array(q[key], path, (None, int(schema.DIMENSIONS[fld.dims[1]].size)))
            if a.shape[0] != n_t:
                raise RunRecordError(path, f"has {a.shape[0]} time rows but time has n_t = {n_t}")
            datasets[path] = (a, fld)
    return datasets


def _guideway(tree) -> dict:
    """The guideway/ leaves, each an (array, unit) pair, with their schema field and unit."""
    leaf_field = next(f for f in schema.FIELDS if f.path == "guideway/{path}")
    declared = {f.path: f for f in schema.FIELDS if f.path.startswith("guideway/girders/")}
    s_field = next(f for f in schema.FIELDS if f.path == "guideway/s")
    datasets = {}
    for name, leaf in flatten_guideway(tree).items():
        path = f"guideway/{name}"
        if not (isinstance(leaf, tuple) and len(leaf) == 2):
            raise RunRecordError(path, "must be an (array, unit) pair")
        tail = name.rsplit("/", 1)[1] if "/" in name else None
        if tail in ("s", "time"):
            raise RunRecordError(path, f"the name {tail} below guideway/ is reserved for the coordinate link to "
                                       f"{'guideway/s' if tail == 's' else '/time'}")
        a = np.asarray(leaf[0])
        if a.dtype.kind not in "biuf":
            raise RunRecordError(path, f"not a numeric array (dtype {a.dtype})")
        fld = s_field if name == "s" else declared.get(path, leaf_field)
        datasets[path] = (a.astype(np.float64), fld, _unit(leaf[1], path))
    if "guideway/s" in datasets:
        s, _, unit = datasets["guideway/s"]
        if s.ndim != 1 or unit != s_field.unit:
            raise RunRecordError("guideway/s", f"must be the 1-D stations in {s_field.unit}, got shape {s.shape} "
                                               f"in {unit}")
    return datasets


def _check_tree(datasets: dict) -> None:
    """A leaf may not also be a group ("alignment" and "alignment/x"): HDF5 cannot hold both."""
    for path in datasets:
        parts = path.split("/")
        for i in range(1, len(parts)):
            if "/".join(parts[:i]) in datasets:
                raise RunRecordError("/".join(parts[:i]), f"is a dataset and also the group of {path}")


def _attrs(run: RunRecord, n_m: int) -> dict:
    """The file's attributes: status, config (TOML), provenance, solver statistics."""
    if not isinstance(run.status, str) or not (run.status == "ok" or run.status.startswith("failed: ")):
        raise RunRecordError("status", f"must be 'ok' or 'failed: <reason>', got {run.status!r}")
    config = run.config
    if isinstance(config, dict):
        import tomli_w
        try:
            config = tomli_w.dumps(config)
        except (TypeError, ValueError) as err:
            raise RunRecordError("config", f"cannot be written as TOML ({err})") from None
    if not isinstance(config, str):
        raise RunRecordError("config", f"must be TOML text or a dict, got {type(config).__name__}")
    try:
        tomllib.loads(config)
    except tomllib.TOMLDecodeError as err:
        raise RunRecordError("config", f"is not valid TOML ({err})") from None
    for key in ("generated_hash", "package_version"):
        if not isinstance(getattr(run, key), str):
            raise RunRecordError(key, f"must be a string, got {type(getattr(run, key)).__name__}")
    attrs = {"format": FORMAT, "schema_version": SCHEMA_VERSION, "status": run.status, "config": config,
             "generated_hash": run.generated_hash, "package_version": run.package_version, "n_magnets": n_m}
    for key in ("wall_time_s", "max_constraint_drift", "max_norm_drift"):
        v = getattr(run, key)
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise RunRecordError(key, f"must be a number, got {v!r}")
        attrs[key] = float(v)
    if not isinstance(run.solver_stats, dict):
        raise RunRecordError("solver_stats", f"must be a dict, got {type(run.solver_stats).__name__}")
    try:
        attrs["solver_stats"] = json.dumps(run.solver_stats, default=_jsonable, sort_keys=True)
    except (TypeError, ValueError) as err:
        raise RunRecordError("solver_stats", f"not JSON serialisable ({err})") from None
    return attrs


def _check_girders(datasets: dict, n_t: int) -> None:
    """The flexible guideway's arrays against their named dimensions (schema.GIRDER_DIMS): the
    coordinates 1-D, every axis as long as its coordinate (time: n_t)."""
    group = "guideway/girders"
    sizes = {"time": n_t}
    for dim in schema.GIRDER_DIMS:
        if f"{group}/{dim}" in datasets:
            c = datasets[f"{group}/{dim}"][0]
            if c.ndim != 1:
                raise RunRecordError(f"{group}/{dim}", f"a coordinate must be 1-D, got shape {c.shape}")
            sizes[dim] = c.shape[0]
    for path, (a, fld, *_) in datasets.items():
        if not path.startswith(group + "/") or fld.coordinate or fld.path == "guideway/{path}":
            continue
        want = tuple(sizes.get(d) for d in fld.dims)
        if None in want:
            missing = fld.dims[want.index(None)]
            raise RunRecordError(path, f"needs the coordinate {group}/{missing}")
        if a.shape != want:
            raise RunRecordError(path, f"has shape {a.shape}, but its dimensions {fld.dims} give {want}")


# ---------------------------------------------------------------------------------------------- write

def _dataset(parent: h5py.Group, path: str, data: np.ndarray, unit: str, description: str):
    kw = {}
    if data.size >= _COMPRESS_MIN:
        row = int(np.prod(data.shape[1:], dtype=np.int64)) or 1
        rows = max(1, min(data.shape[0], _CHUNK_ELEMENTS // row))
        kw = {"chunks": (rows,) + data.shape[1:], "compression": "gzip", "compression_opts": 4, "shuffle": True}
    ds = parent.create_dataset(path, data=data, **kw)
    _describe(ds, unit, description)
    return ds


def _describe(ds, unit: str, description: str) -> None:
    """``units``: the CF convention's attribute, which xarray and netCDF tools read; ``unit``: the
    attribute files before it carried, kept for their readers."""
    ds.attrs["units"] = ds.attrs["unit"] = unit
    if description:
        ds.attrs["description"] = description


def _group(f: h5py.File, path: str) -> h5py.Group:
    parent = f
    for part in path.split("/"):    # intermediate groups with track_order so order survives
        if part:
            parent = parent[part] if part in parent else parent.create_group(part, track_order=True)
    return parent


def _dims_of(path: str, data: np.ndarray, fld, n_s) -> tuple:
    """The dimension scales to attach to a dataset (a guideway leaf has (s,) only if it fits)."""
    if fld.coordinate:                                # a scale is not attached to itself
        return ()
    if fld.path == "guideway/{path}":
        return ("s",) if n_s is not None and data.shape == (n_s,) else ()
    return fld.dims


def _write(f: h5py.File, content: dict) -> None:
    for group in ("gaps", "magnets", "bodies", "guideway"):
        f.create_group(group, track_order=True)
    datasets = content["datasets"]
    n_s = datasets["guideway/s"][0].shape[0] if "guideway/s" in datasets else None
    written = []
    for path, (data, fld, *unit) in datasets.items():
        head, _, name = path.rpartition("/")
        ds = _dataset(_group(f, head), name, data, unit[0] if unit else fld.unit, fld.description)
        written.append((ds, head, _dims_of(path, data, fld, n_s)))
    names = f["magnets"].create_dataset("names", data=content["names"], dtype=h5py.string_dtype("utf-8"))
    _describe(names, "1", next(x for x in schema.FIELDS if x.path == "magnets/names").description)
    written.append((names, "magnets", ("magnet",)))

    # One dimension-scale object per dimension, hard-linked into every group that uses it under the
    # dimension's own name (schema.py says why).
    scales = {"time": f["time"]}
    if n_s is not None:
        scales["s"] = f["guideway/s"]
    for dim in schema.GIRDER_DIMS:
        if f"guideway/girders/{dim}" in datasets:
            scales[dim] = f[f"guideway/girders/{dim}"]
    for scale in scales.values():
        scale.make_scale(scale.name.rsplit("/", 1)[1])
    values = {"magnet": content["names"], **{d.name: list(d.labels) for d in schema.DIMENSIONS.values() if d.labels}}
    for ds, head, dims in written:
        for axis, dim in enumerate(dims):
            if dim not in scales:
                d = schema.DIMENSIONS[dim]
                scale = f[head].create_dataset(dim, data=values[dim], dtype=h5py.string_dtype("utf-8"))
                _describe(scale, d.unit, d.description)
                scale.make_scale(dim)
                scales[dim] = scale
            if head and dim not in f[head]:
                f[head][dim] = scales[dim]
            ds.dims[axis].attach_scale(scales[dim])
    for key, value in content["attrs"].items():
        f.attrs[key] = value


def write_run(path, run: RunRecord) -> Path:
    """Write ``run`` to ``path`` atomically (module docstring) and return the final path.

    The record is validated first: a RunRecordError (a ValueError naming the field) leaves any
    existing file untouched. Parent directories are created.
    """
    content = _normalise(run)

    def h5(tmp):
        with h5py.File(tmp, "w", track_order=True) as f:
            _write(f, content)

    return write_atomic(path, h5, durable=True)


# ---------------------------------------------------------------------------------------------- read

def _open(path) -> h5py.File:
    f = h5py.File(Path(path), "r")
    fmt = f.attrs.get("format")
    if fmt != FORMAT:
        f.close()
        raise ValueError(f"{path}: not a maglev_sym run file (format attribute {fmt!r})")
    return f


def run_status(path) -> str:
    """The ``status`` attribute of a run file ("ok" or "failed: <reason>")."""
    with _open(path) as f:
        return str(f.attrs["status"])


def run_provenance(path) -> dict:
    """What a run file was computed with: generated_hash, package_version, schema_version, status, and
    solver_stats (the solver's counters and the IDAS options it used)."""
    with _open(path) as f:
        a = f.attrs
        return {"generated_hash": str(a["generated_hash"]), "package_version": str(a["package_version"]),
                "schema_version": int(a.get("schema_version", 1)), "status": str(a["status"]),
                "solver_stats": json.loads(a["solver_stats"])}


def read_run(path) -> RunRecord:
    """Read a run file back into a RunRecord (guideway flat: {"alignment/x": (array, unit)}).

    Fields newer than the file's schema version (schema.Field.since) are left out."""
    with _open(path) as f:
        a = f.attrs
        version = int(a.get("schema_version", 1))

        def group(g, spec):
            return {k: g[k][()] for k, fld in spec.items() if fld.since <= version}

        gaps = group(f["gaps"], GAP_FIELDS)
        magnets = group(f["magnets"], MAGNET_FIELDS)
        magnets["names"] = list(f["magnets"]["names"].asstr()[()])
        bodies = {name: group(g, BODY_FIELDS) for name, g in f["bodies"].items()}
        guideway = {}
        gw = f["guideway"]

        def visit(name, _link):        # links, not objects: guideway/s (and /time) also linked as <group>/s
            obj = gw[name]
            if isinstance(obj, h5py.Dataset) and not ("/" in name and name.rsplit("/", 1)[1] in ("s", "time")):
                guideway[name] = (obj[()], str(obj.attrs.get("units", obj.attrs.get("unit"))))

        gw.visititems_links(visit)
        return RunRecord(time=f["time"][()], gaps=gaps, magnets=magnets, bodies=bodies, guideway=guideway,
                         status=str(a["status"]), config=str(a["config"]), generated_hash=str(a["generated_hash"]),
                         package_version=str(a["package_version"]), wall_time_s=float(a["wall_time_s"]),
                         solver_stats=json.loads(a["solver_stats"]),
                         max_constraint_drift=float(a["max_constraint_drift"]),
                         max_norm_drift=float(a["max_norm_drift"]))


def remove_stale_temp_files(directory, name_glob: str = "*") -> list[Path]:
    """Delete ``.NAME.N.PID.tmp`` files (this module's and index.py's temporary files) in ``directory``
    whose writer process PID no longer exists; return the removed paths.

    Our own PID is never touched (we may be writing one right now), nor a live process's: another
    writer may be mid-write. A PID reused by an unrelated live process keeps its file until that
    process ends (harmless: temporary files are never read)."""
    removed = []
    for tmp in Path(directory).glob(f".{name_glob}.*.tmp"):
        pid = tmp.name[:-len(".tmp")].rsplit(".", 1)[-1]
        if not pid.isdigit() or int(pid) == os.getpid() or _alive(int(pid)) or not tmp.is_file():
            continue
        try:
            tmp.unlink()
        except FileNotFoundError:       # removed by a concurrent clean-up
            continue
        removed.append(tmp)
    return removed


def _alive(pid: int) -> bool:
    if pid <= 0:
        return True                    # not a process we could have been: keep the file
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:            # exists, owned by someone else
        return True
    return True
