"""A spec's [allocation] table and [[cases]] -> the allocation Problem (docs/allocation.md §1):

    [[cases]]                  # as the spec format's (acceptance/spec.py): base run config, speeds
    base = "paper_case2.toml"
    speeds_kmh = [80.0]
    [allocation]
    target_safety = 1e-6       # per km-passage, every safety criterion (REFERENCE §10)
    [allocation.bounds]        # per tolerance (tolerances.py names), [low, high] in m
    joints.step = [0.0002, 0.003]
    [allocation.cost.joints.step]   # cost.py; a --cost COST.toml replaces the whole table
    exponent = 2.0

With the nonlinear engine (correct.py) the spec is also a reliability spec ([realisations],
[scenarios], [criteria], [reliability]: docs/reliability.md §5), and [allocation] adds

    max_iterations = 4         # nonlinear evaluations before giving up (exit status 1)
    margin = 1.0               # the engine's P_upper must be below target / margin
    trust = 2.0                # per evaluation, each tolerance moves by at most this factor
    speed_bands = "engine"     # the speed bands' scales: the engine at each band speed (engine_bands.py),
                               #   or "surrogate": the case's speed's scale carried down to them
    speed_band_budget = 40     # runs per group at each band speed; default the [reliability] budget
"""
from __future__ import annotations

from pathlib import Path

from ...validation import ConfigError, check_real, choice, integer, table
from .cost import cost_from_dict, known, leaves, load_cost
from .problem import Problem
from .tolerances import DEFAULT_BOUNDS, tolerance_vector

TARGET_SAFETY = 1e-6
MAX_ITERATIONS = 4
TRUST = 2.0
KEYS = {"target_safety": False, "bounds": False, "cost": False, "max_iterations": False, "margin": False,
        "trust": False, "speed_bands": False, "speed_band_budget": False}
BAND_MODES = ("engine", "surrogate")


def bounds_from_dict(d: dict | None, start: dict, path: str = "allocation.bounds") -> dict:
    d = {} if d is None else d
    table(d, path, {k: False for k in d})
    out = {n: DEFAULT_BOUNDS for n in start}
    for name, v in leaves(d, tables=False).items():
        known(name, path, list(start))
        if not (isinstance(v, list) and len(v) == 2):
            raise ConfigError(f"{path}.{name}", f"must be [low, high] in m, got {v!r}")
        out[name] = tuple(v)        # values checked by Problem
    return out


def load_problem(path, reliability_for, cost_path=None) -> tuple:
    """(Problem, spec, doc, cases) of a spec file; ``reliability_for(spec, cases)`` gives its
    Reliability (the engine, or the linear surrogate)."""
    from ...guideway.asbuilt.schema import asbuilt_from_dict
    from ..spec import parse_cases
    from ...toml_files import parse_toml
    path = Path(path).resolve()
    _, doc = parse_toml(path, "spec")
    if "asbuilt" not in doc:
        raise ConfigError("asbuilt", f"{path} has no [asbuilt] table (docs/guideway_model.md §6)")
    spec = asbuilt_from_dict(doc["asbuilt"], "asbuilt", path.parent)
    cases = parse_cases(doc.get("cases"), path.parent)
    al = doc.get("allocation", {})
    table(al, "allocation", KEYS)
    start = tolerance_vector(spec)
    if not start:
        raise ConfigError("asbuilt", "has no non-zero tolerance to allocate")
    target = check_real(al.get("target_safety", TARGET_SAFETY), "allocation.target_safety", 0.0, 1.0,
                        lo_open=True, hi_open=True)
    bounds = bounds_from_dict(al.get("bounds"), start)
    cost = load_cost(cost_path, start) if cost_path is not None else cost_from_dict(al.get("cost"), start,
                                                                                  "allocation.cost")
    rel = reliability_for(spec, cases)
    speeds = tuple(sorted({v for c in cases for v in c.speeds}))
    problem = Problem(start, bounds, cost, rel, {c: target for c in rel.criteria}, speeds)
    return problem, spec, doc, cases


def loop_settings(doc: dict) -> tuple:
    """(max_iterations, margin, trust) of the spec document's [allocation] table (module docstring)."""
    al = doc.get("allocation", {})
    return (integer(al.get("max_iterations", MAX_ITERATIONS), "allocation.max_iterations", 1, 100),
            check_real(al.get("margin", 1.0), "allocation.margin", 1.0, 1e6),
            check_real(al.get("trust", TRUST), "allocation.trust", 1.0, 1e3, lo_open=True))


def band_settings(doc: dict) -> tuple:
    """(speed_bands, speed_band_budget or None: the [reliability] budget) of the spec document's
    [allocation] table (module docstring; the budget's range is reliability.budget's)."""
    al = doc.get("allocation", {})
    budget = al.get("speed_band_budget")
    return (choice(al.get("speed_bands", BAND_MODES[0]), "allocation.speed_bands", BAND_MODES),
            None if budget is None else integer(budget, "allocation.speed_band_budget", 10, 10_000_000))


__all__ = ["TARGET_SAFETY", "band_settings", "bounds_from_dict", "load_problem", "loop_settings"]
