"""The nonlinear reliability engine's answer for one set of tolerances (docs/allocation.md §4.2).

The tolerances are written into the starting spec document (spec_file.allocated_document, as
allocated_spec.toml is), to DIR/evaluations/<digest>/spec.toml, and that spec goes through
``maglev-sym reliability``'s own functions (acceptance/reliability/assess.py load, make_plan,
assess) on the command's Engine, with the spec's [reliability] table (method, budget, seed): the
same seed at every tolerance set, so every evaluation draws the same u (common random numbers),
and every run goes through the one run cache DIR/runs, so a killed allocation resumes. P_upper of
a criterion at a speed is the largest upper 95 % bound per km (``ci95[1]``) of the groups (cases,
thermal and service scenarios) run at that speed: the spec passes at a speed only if it passes in
every one of them. Where the engine's estimate has a design point (method "importance": the
secant design point on the reduced as-built inputs), the evaluation keeps it summed per tolerance
(form_factors.of_report).
"""
from __future__ import annotations

import hashlib
import json
import time
from pathlib import Path

import tomli_w

from ...store.files import write_json, write_text
from .form_factors import of_report

EVALUATIONS = "evaluations"


class CountingEngine:
    """An Engine that counts the runs it computed (not those found in the run cache)."""

    def __init__(self, engine):
        self.engine, self.computed = engine, 0

    def run(self, runs, runs_dir, **kw):
        results = self.engine.run(runs, runs_dir, **kw)
        self.computed += sum(1 for r in results.values() if r.get("computed"))
        return results


def spec_document(doc: dict, spec, values: dict, src_dir: Path, out_dir: Path, target: float,
                  speed: float | None = None, budget: int | None = None) -> dict:
    """The reliability spec of the tolerances ``values``: the starting document with them written in,
    without [allocation] (the spec format has no such table), its [reliability] target the
    allocation's. With ``speed``, every case runs at that speed alone (a speed band's), with
    ``budget`` runs per group: the case's own run config at another speed, as ``maglev-sym
    reliability`` would run it there."""
    from .spec_file import allocated_document
    out = allocated_document(doc, spec, values, src_dir, out_dir, [])
    out.pop("allocation", None)
    rel = out.setdefault("reliability", {})
    rel["target_safety"] = float(target)
    if speed is not None:
        for case in out["cases"]:
            case["speeds_kmh"] = [float(speed)]
    if budget is not None:
        rel["budget"] = int(budget)
    return out


def p_upper_of(report: dict) -> dict:
    """{speed: {safety criterion: P_upper}} of a reliability report: the largest ci95[1] of its groups
    at that speed (module docstring)."""
    p = {}
    for g in report["groups"]:
        per = p.setdefault(float(g["speed_kmh"]), {})
        for name, e in g["criteria"].items():
            if e["kind"] == "safety":
                per[name] = max(per.get(name, 0.0), float(e["ci95"][1]))
    return p


def digest(values: dict) -> str:
    return hashlib.sha256(json.dumps({n: f"{x:.12e}" for n, x in sorted(values.items())}).encode()).hexdigest()[:16]


def folder_name(values: dict, speed: float | None, budget: int | None) -> str:
    """DIR/evaluations/<this>: the tolerances' digest, and a speed band's speed and budget after it."""
    return digest(values) if speed is None else f"{digest(values)}-{speed:g}kmh-{budget}runs"


class NonlinearEngine:
    """``evaluate(values) -> {speed: {criterion: P_upper}}`` of the safety criteria (module docstring)."""

    def __init__(self, doc: dict, spec, src_dir: Path, out_dir: Path, engine, target: float, log=print):
        self.doc, self.spec, self.src_dir, self.out = doc, spec, Path(src_dir), Path(out_dir)
        self.engine, self.target, self.log = CountingEngine(engine), target, log
        self.evaluations = []          # per evaluation: tolerances, P_upper, runs computed, seconds

    @property
    def runs_computed(self) -> int:
        return self.engine.computed

    def prepare(self, values: dict, speed: float | None = None, budget: int | None = None) -> tuple:
        """(folder, spec, settings, plan) of the reliability spec of ``values`` (at ``speed`` with
        ``budget``: spec_document), validated (a ConfigError names the field) before any run."""
        from ..draw import GUIDEWAYS
        from ..reliability.assess import load, make_plan
        d = self.out / EVALUATIONS / folder_name(values, speed, budget)
        write_text(d / "spec.toml", tomli_w.dumps(spec_document(self.doc, self.spec, values, self.src_dir, d,
                                                                self.target, speed, budget)))
        spec, settings = load(d / "spec.toml")
        return d, spec, settings, make_plan(spec, settings, self.out / GUIDEWAYS)

    def evaluate(self, values: dict, speed: float | None = None, budget: int | None = None) -> dict:
        """{speed: {criterion: P_upper}} at the case's speeds, or at ``speed`` alone with ``budget``."""
        from ..reliability.assess import assess
        t0, before = time.perf_counter(), self.engine.computed
        d, spec, settings, plan = self.prepare(values, speed, budget)
        report = assess(spec, settings, plan, self.out, self.engine, log=self.log)
        write_json(d / "reliability.json", report, default=float)
        p = p_upper_of(report)
        self.evaluations.append({"values": dict(values), "p_upper": {str(v): c for v, c in p.items()},
                                 "runs_computed": self.engine.computed - before,
                                 "runs": sum(g["runs"] for g in report["groups"]),
                                 "seconds": time.perf_counter() - t0, "spec": str(d / "spec.toml"),
                                 "method": settings.method, "budget": settings.budget, "seed": settings.seed,
                                 "design_points": of_report(report, values)})
        return p

    def design_points(self, values: dict) -> dict:
        """{speed: {criterion: DesignPoint}} of the engine's evaluation of ``values`` (none if not evaluated)."""
        return next((e["design_points"] for e in self.evaluations if digest(e["values"]) == digest(values)), {})


__all__ = ["CountingEngine", "NonlinearEngine", "p_upper_of", "spec_document"]
