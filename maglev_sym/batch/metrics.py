"""Summary metrics of one run file, as the study index holds them (all SI).

  status                          "ok" or "failed: <reason>"
  t_end                           s      last stored time
  peak_lateral_gap                m      max |d| over time and magnets            (report/summary.py)
  min_vertical_gap                m      min c
  max_vertical_gap                m      max c
  peak_current                    A      max |i|
  peak_car_vertical_acceleration  m/s^2  max |specific force z - g| of the car body
  peak_car_lateral_acceleration   m/s^2  max |specific force y| of the car body
  sperling_wz_vertical            1      Sperling Wz (B_v) of the car body's vertical specific force
  sperling_wz_lateral             1      Sperling Wz (B_h) of its lateral specific force
  iso2631_wk_vertical             m/s^2  ISO 2631-1 weighted r.m.s. a_w, Wk, vertical
  iso2631_wd_lateral              m/s^2  ISO 2631-1 weighted r.m.s. a_w, Wd, lateral

Ride indices (maglev_sym.ride) use the car body's /bodies/<car>/specific_force (body frame: column 1
lateral, 2 vertical; the constant +g on z does not matter, the indices remove the record's linear
trend) over the whole stored record at fs = 1/dt. detrend = "linear": a curve's quasi-static lateral
acceleration (and its ramps through the clothoids) is then not counted as vibration, nor the jump
between the record's ends that the FFT's periodic extension would otherwise see. A record shorter
than the indices need (one period of the lowest band edge: 2 s for Sperling's 0.5 Hz, 2.5 s for
ISO's 0.4 Hz) gives NaN, as does a run without a car body; so does a failed run whose data end early.
"""
from __future__ import annotations

import math

import numpy as np

from ..report.summary import car_body_name, summary
from ..ride import iso2631_weighted_rms, sperling
from ..store import read_run

__all__ = ["METRICS", "UNITS", "ride_metrics", "run_metrics"]

DETREND = "linear"
METRICS = ("status", "t_end", "peak_lateral_gap", "min_vertical_gap", "max_vertical_gap", "peak_current",
           "peak_car_vertical_acceleration", "peak_car_lateral_acceleration", "sperling_wz_vertical",
           "sperling_wz_lateral", "iso2631_wk_vertical", "iso2631_wd_lateral")
UNITS = {"status": "", "t_end": "s", "peak_lateral_gap": "m", "min_vertical_gap": "m", "max_vertical_gap": "m",
         "peak_current": "A", "peak_car_vertical_acceleration": "m/s^2", "peak_car_lateral_acceleration": "m/s^2",
         "sperling_wz_vertical": "1", "sperling_wz_lateral": "1", "iso2631_wk_vertical": "m/s^2",
         "iso2631_wd_lateral": "m/s^2"}


def _index(fn, *args, **kw) -> float:
    try:
        return fn(*args, **kw)
    except ValueError:     # too short a record, or non-finite data
        return math.nan


def ride_metrics(time, specific_force) -> dict:
    """Sperling Wz (vertical, lateral) and ISO 2631-1 a_w (Wk vertical, Wd lateral) of a car body."""
    nan = dict.fromkeys(METRICS[8:], math.nan)
    t = np.asarray(time, dtype=float)
    if t.size < 3:
        return nan
    dt = np.diff(t)
    if not np.allclose(dt, dt[0], rtol=1e-6, atol=0.0):
        return nan
    fs = 1.0 / float(np.mean(dt))
    sf = np.asarray(specific_force, dtype=float)
    lat, vert = sf[:, 1], sf[:, 2]
    return {
        "sperling_wz_vertical": _index(sperling, vert, fs, "vertical", detrend=DETREND),
        "sperling_wz_lateral": _index(sperling, lat, fs, "lateral", detrend=DETREND),
        "iso2631_wk_vertical": _index(iso2631_weighted_rms, vert, fs, "Wk", detrend=DETREND),
        "iso2631_wd_lateral": _index(iso2631_weighted_rms, lat, fs, "Wd", detrend=DETREND),
    }


def run_metrics(path) -> dict:
    """The METRICS of the run file ``path`` (plus ``wall_time_s``, kept out of the index content)."""
    rec = read_run(path)
    s = summary(path, rec)
    car = car_body_name(rec.bodies)
    ride = ride_metrics(rec.time, rec.bodies[car]["specific_force"]) if car is not None else \
        dict.fromkeys(METRICS[8:], math.nan)
    out = {k: s[k] for k in METRICS[:8]} | ride
    out["wall_time_s"] = float(rec.wall_time_s)
    return out
