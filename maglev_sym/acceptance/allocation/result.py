"""Everything an allocation reports, as one JSON-able dict (docs/allocation.md §5-7): the start, the
allocation and its cost against the cheapest uniformly scaled passing copy of the start, P_upper per
criterion and speed, the sensitivities, the budget, the trade-off curves of the most important
tolerances and the speed bands."""
from __future__ import annotations

import time
from dataclasses import replace

from .budget import budgets, sensitivities
from .curves import pairs, speed_bands, tradeoff
from .optimise import Allocation, allocate, uniform_scaling
from .problem import Problem


def _p_table(problem: Problem, values: dict) -> list:
    return [{"criterion": c, "speed_kmh": v, "p_upper": problem.p(values, v)[c], "target": problem.targets[c]}
            for v in problem.speeds for c in problem.reliability.criteria]


def around(problem: Problem, values: dict) -> Problem:
    """The problem whose reliability is a corrected surrogate re-solved at ``values`` as a scale alone
    (calibrated.Calibrated.at): the sensitivities, the budget, the curves and the bands are of a
    Gaussian stack-up around the allocation, with its P_upper there."""
    rel = problem.reliability
    return replace(problem, reliability=rel.at(values), _cache={}) if hasattr(rel, "at") else problem


def run(problem: Problem, log=lambda *_: None, res: Allocation | None = None, engine: dict | None = None,
        local: Problem | None = None) -> dict:
    """The report of ``res`` (an allocation already made, e.g. by correct.py), else of allocate(problem);
    ``engine``: the engine's design points at ``res`` (budget.design_points); ``local``: around(problem,
    res.values) where the caller has it already."""
    t0 = time.perf_counter()
    if res is None:
        log("allocate: optimising")
        res = allocate(problem)
        log(f"allocate: {res.message}; {problem.evaluations} reliability evaluations, "
            f"{time.perf_counter() - t0:.0f} s")
    out = {"reliability": problem.reliability.label, "status": res.status, "message": res.message,
           "start": dict(problem.start), "bounds": {n: list(b) for n, b in problem.bounds.items()},
           "allocated": {n: float(x) for n, x in res.values.items()},
           "cost": {"start": problem.cost(problem.clipped(problem.start)), "allocated": res.cost,
                    "items": {n: c.__dict__ for n, c in problem.cost.items.items()}},
           "p_start": _p_table(problem, problem.start), "p_allocated": _p_table(problem, res.values)}
    f, c_uni = uniform_scaling(problem)
    out["uniform"] = {"factor": f, "cost": c_uni}
    if res.status == 0:
        problem = local or around(problem, res.values)
        log("allocate: sensitivities and budget")
        out["sensitivities"] = {str(v): s for v, s in sensitivities(problem, res.values, engine).items()}
        bud = budgets(problem, res.values, engine)
        out["budget"] = [{**b.__dict__, "design": b.design and b.design.as_dict(), "used": b.used, "spare": b.spare}
                         for b in bud]
        log("allocate: trade-off curves")
        out["tradeoffs"] = [{"first": a, "second": b, "points": tradeoff(problem, res.values, a, b)}
                            for a, b in pairs(bud)]
        log("allocate: speed bands")
        out["speed_bands"] = {str(v): a for v, a in speed_bands(problem, res.values).items()}
    out["evaluations"] = problem.evaluations
    out["seconds"] = time.perf_counter() - t0
    return out


__all__ = ["around", "run"]
