"""The nonlinear limit state: a block of u -> as-built guideways -> vehicle runs on the batch engine ->
criterion margins (docs/reliability.md §4).

``SpecDefects`` is the input model until the as-built guideway model replaces it: every defect of a
spec's [defects] table at every joint (or span) the vehicle passes is one standard normal u, its
value T (2 Phi(u) - 1) for a uniform tolerance +- T (so u reproduces the spec's uniform draw) and
sigma u for a normal one; the random roughness stays that of the spec's first realisation (its own
seeds), so it is one fixed profile under every u. Joints the vehicle does not reach keep the value 0.
A realisation is a run config with the defect values listed (guideway ``values``), so identical u
give one run id and the engine's run cache (DIR/runs) makes a killed estimate resume.

The per-joint extremes (extremes.py) need windows that are independent across runs as well as along
the route: they give each run its own roughness realisation too (``realisations``).

``NonlinearLimitState`` runs the vehicle over ``realise(u)`` for every row of a block, all rows of
the block at once on the Engine, and returns the margins of criteria.py; a run that raised (no file)
fails every criterion (margin -inf), a run that stopped is charged to the criterion that explains its
stop, in the run and in its stop window alike (stopped_runs.py).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from scipy.stats import norm

from ...batch.study import SEEDS, Point
from ...guideway.defects import DEFECTS, SpanGrid
from ..draw import girder_table, group_runs, new_study, spec_overrides
from ...store import read_run
from .criteria import judged, run_series
from .extremes import window_minima
from .stopped_runs import stop_outcomes

__all__ = ["NonlinearLimitState", "SpecDefects"]

IRR = "guideway.irregularities"


class SpecDefects:
    """InputModel of a spec's defects at one case and speed (module docstring)."""

    def __init__(self, spec, group, where: str):
        self.spec, self.group, self.where = spec, group, where
        self.study, self.cache = new_study(spec), {}
        self.realisation = spec.realisations[0]
        self.base_run = group_runs(spec, self.study, group, where, [self.realisation], None, self.cache)[0]
        self.roughness_realisation = self.realisation    # what an estimate on this model is conditional on
        cfg = self.base_run.cfg
        self.overrides, self.origin = spec_overrides(spec, self.study, group.case, where, self.realisation,
                                                     None, self.cache)
        self.overrides["run.speed_kmh"] = group.speed
        girder = girder_table(self.study, group.case) if spec.defects else {}
        span = float(girder.get("span", 25.0))
        self.span = span
        self.default_transition = float(girder.get("transition", 0.5))   # guideway/config.py's default
        self.grid = grid = SpanGrid(span, float(girder.get("first_support", 0.0)), cfg.guideway.length)
        self.start, self.end = cfg.run.start, None
        start = cfg.run.start
        end = start + cfg.run.speed * (cfg.run.duration if cfg.run.duration is not None else cfg.guideway.length)
        self.end = end
        self.length_km = (end - start) / 1000.0
        self.inputs, self.levels, self.counts = [], {}, {}
        joints = grid.joints
        self.joints_passed = joints[(joints >= start) & (joints <= end)]
        for name, d in spec.defects.items():
            key = f"{IRR}.girder.{name}"
            self.levels[name] = (d.distribution, float(self.overrides[key][d.distribution]), d.transition)
            where_ = DEFECTS[name][1]
            self.counts[name] = grid.count(where_)
            at = joints if where_ == "joint" else (joints[:-1] + joints[1:]) / 2
            for j, s in enumerate(at):
                if start - span <= s <= end + span:
                    self.inputs.append((name, j, float(s)))
        self.n_inputs = len(self.inputs)

    def names(self, i: int) -> str:
        name, j, s = self.inputs[i]
        return f"{name}[{j}] @ {s:g} m"

    def values(self, u) -> dict:
        """{defect: per-joint (or per-span) values} of one u (module docstring)."""
        out = {name: np.zeros(n) for name, n in self.counts.items()}
        for (name, j, _), x in zip(self.inputs, np.asarray(u, dtype=float)):
            dist, level, _ = self.levels[name]
            out[name][j] = level * (2 * norm.cdf(x) - 1) if dist == "uniform" else level * x
        return out

    def realise(self, u, realisation: int | None = None) -> dict:
        """The run-config overrides of the as-built guideway of u; ``realisation``: with the random
        roughness of that realisation of the spec (default its first)."""
        ov = dict(self.overrides)
        if realisation is not None:
            ov.update(spec_overrides(self.spec, self.study, self.group.case, self.where, realisation, None,
                                     self.cache)[0])
        for name, vals in self.values(u).items():
            t = {"values": [float(v) for v in vals]}
            if self.levels[name][2] is not None:
                t["transition"] = self.levels[name][2]
            ov[f"{IRR}.girder.{name}"] = t
        return ov

    def run(self, u, index: int, realisation: int | None = None):
        n = self.realisation if realisation is None else realisation
        pt = Point(index, self.group.case.label, self.group.case.base, self.realise(u, realisation), dict(self.origin),
                   {"case": self.group.case.label, "run.speed_kmh": self.group.speed, SEEDS: n})
        return self.study.make_run(pt)


class NonlinearLimitState:
    """LimitState of vehicle runs (module docstring); ``criteria`` are criteria.Criterion objects."""

    def __init__(self, inputs, criteria, engine, runs_dir, progress=None):
        self.model, self.crit, self.engine = inputs, list(criteria), engine
        self.runs_dir = Path(runs_dir)
        self.progress = progress
        self.n_inputs = inputs.n_inputs
        self.length_km = inputs.length_km
        self.criteria = [c.name for c in self.crit]
        self.evaluated = 0
        self.run_ids = set()           # distinct runs (identical u share one run file)
        self.worst = {}                # criterion -> (margin, station, u) of the worst run seen
        self.joint_minima = {c: [] for c in self.criteria}   # per run, the least margin near each joint passed

    def names(self, i: int) -> str:
        return self.model.names(i)

    def evaluate_block(self, U, realisations=None) -> np.ndarray:
        """Margins (m, k) of the runs of the rows of U; ``realisations``: per row the roughness
        realisation (SpecDefects.realise; default the spec's first for every row)."""
        U = np.atleast_2d(np.asarray(U, dtype=float))
        real = [None] * len(U) if realisations is None else list(realisations)
        runs = [self.model.run(u, self.evaluated + i, n) for i, (u, n) in enumerate(zip(U, real))]
        self.evaluated += len(runs)
        self.run_ids.update(r.run_id for r in runs)
        if self.progress is not None:
            g = self.model.group
            self.progress.start_round(f"{g.case.label} {g.speed:g} km/h: a block of {len(runs)} runs")
        results = self.engine.run(runs, self.runs_dir, desc=f"reliability block ({len(runs)} runs)",
                                  progress=self.progress)
        out = np.full((len(runs), len(self.crit)), -math.inf)
        for i, r in enumerate(runs):
            status = str(results[r.run_id].get("status", ""))
            if status.startswith("error"):
                continue
            series = run_series(read_run(self.runs_dir / f"{r.run_id}.h5"), self.crit)
            joints, span = self.model.joints_passed, self.model.span
            outcome = stop_outcomes(series, self.crit, status == "ok", joints, span)
            for j, c in enumerate(self.crit):
                m, s = judged(series[c.name], outcome[c.name])
                out[i, j] = m
                if c.name not in self.worst or m < self.worst[c.name][0]:
                    self.worst[c.name] = (m, s, U[i].copy())
                self.joint_minima[c.name].append(window_minima(series[c.name].margin, series[c.name].station,
                                                               joints, span, stop=outcome[c.name]))
        return out

