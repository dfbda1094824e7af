"""The files of a drawn guideway (docs/guideway_model.md §6-7):
  OUT.h5            /s, /rails/<left|right>/<vertical|lateral>, /components/<alignment|gauge|profile|
                    cross_level|twist>, /supports, /joints; attributes: the model's description
  OUT.csv           the survey layout: s, z_left, z_right, y_left, y_right [m] (header line), what
                    ``maglev-sym survey`` reads
  OUT_<rail>_<direction>.csv   s, value: one per rail channel, each usable as a
                    [[guideway.irregularities.measured]] file of ``maglev-sym run``
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ...validation import ConfigError, read_text
from .asbuilt import STRUCTURE, AsBuilt

SURVEY_COLUMNS = ("s", "z_left", "z_right", "y_left", "y_right")
_RAIL_OF = {"z_left": ("left", "vertical"), "z_right": ("right", "vertical"),
            "y_left": ("left", "lateral"), "y_right": ("right", "lateral")}


def write_h5(path, a: AsBuilt, attrs: dict) -> None:
    import h5py
    with h5py.File(path, "w") as f:
        f["s"] = a.s
        f["s"].attrs["units"] = "m"
        for r, d in STRUCTURE:
            f[f"rails/{r}/{d}"] = a.rail(r, d)
            f[f"rails/{r}/{d}"].attrs["units"] = "m"
        for name, v in a.components().items():
            f[f"components/{name}"] = v
            f[f"components/{name}"].attrs["units"] = "m"
        f["joints"] = a.joints
        f["supports"] = a.joints
        f["components/twist"].attrs["base_length"] = a.base_length
        for k, v in {**a.info, **attrs}.items():
            f.attrs[k] = v


def _write_csv(path, header: str, columns) -> None:
    """A header line and the columns' rows at 9 significant digits: np.savetxt's bytes (fmt "%.9g",
    comma-delimited) from one formatting of the whole table, several times faster than its row
    by row (a run over a drawn guideway writes four of these)."""
    rows = np.column_stack(columns)
    line = ",".join(["%.9g"] * rows.shape[1]) + "\n"
    Path(path).write_bytes((header + "\n" + line * rows.shape[0] % tuple(rows.ravel().tolist())).encode("latin1"))


def measured_files(stem: Path, a: AsBuilt) -> list:
    """Write the per-rail CSVs; [(path, rail, direction)]."""
    out = []
    for r, d in STRUCTURE:
        p = stem.with_name(f"{stem.name}_{r}_{d}.csv")
        _write_csv(p, "s,value", [a.s, a.rail(r, d)])
        out.append((p, r, d))
    return out


def measured_table(stem: Path, a: AsBuilt, taper: float = 1.0) -> dict:
    """Write the per-rail CSVs and return the [guideway.irregularities] table that reads them: the
    value of a run override ``guideway.irregularities`` that runs a vehicle over this guideway."""
    return {"enabled": True, "measured": [{"file": str(Path(p).resolve()), "rail": r, "direction": d, "taper": taper}
                                          for p, r, d in measured_files(Path(stem), a)]}


def write_survey_csv(path, a: AsBuilt) -> None:
    cols = [a.s] + [a.rail(*_RAIL_OF[c]) for c in SURVEY_COLUMNS[1:]]
    _write_csv(path, ",".join(SURVEY_COLUMNS), cols)


def read_survey_csv(path, field: str = "survey") -> tuple:
    """(s, {z_left, z_right, y_left, y_right}) of a survey CSV: a header line naming the columns
    s, z_left, z_right, y_left, y_right (any order) and rows of numbers on uniform stations."""
    text = read_text(Path(path), field)
    lines = [x for x in text.splitlines() if x.strip()]
    if len(lines) < 3:
        raise ConfigError(field, f"{path}: needs a header line and at least 2 rows")
    head = [c.strip() for c in lines[0].split(",")]
    missing = [c for c in SURVEY_COLUMNS if c not in head]
    if missing:
        raise ConfigError(field, f"{path}: header must name columns {', '.join(SURVEY_COLUMNS)}; missing {', '.join(missing)}")
    try:
        data = np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    except ValueError as e:
        raise ConfigError(field, f"{path}: not rows of numbers: {e}") from None
    if data.shape[1] != len(head) or not np.all(np.isfinite(data)):
        raise ConfigError(field, f"{path}: every row needs {len(head)} finite numbers")
    col = {c: data[:, head.index(c)] for c in SURVEY_COLUMNS}
    ds = np.diff(col["s"])
    if ds.min() <= 0 or ds.max() - ds.min() > 1e-6 * ds.mean() + 1e-9 or ds.mean() > 0.5:
        raise ConfigError(f"{field}.s", f"{path}: stations must be uniform, increasing, spacing <= 0.5 m")
    return col.pop("s"), col
