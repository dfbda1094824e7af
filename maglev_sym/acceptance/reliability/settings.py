"""The spec's [reliability] table (docs/reliability.md §5), read beside the spec itself:

    [reliability]
    method = "auto"            # auto | importance | subset | extremes | monte-carlo
    target_safety = 1e-6       # per km-passage: contact, guidance (REFERENCE §10)
    target_service = 1e-4      # per km-passage: levitation margin, ride (REFERENCE §10)
    budget = 400               # vehicle runs per estimate (per criterion)
    block = 8                  # runs the engine gets at once (OpenTURNS' block size)
    seed = 1                   # OpenTURNS' generator: the same seed draws the same runs (resume)
    roughness_realisations = 1 # the estimate averaged over this many roughness realisations (roughness_average.py)
    extremes = {family = "gumbel-square", block = 10}   # per-joint extremes (extremes.py)
    [reliability.criteria]     # criteria.py's criteria_from_table; omitted: its defaults
"""
from __future__ import annotations

from dataclasses import dataclass, field

from ...validation import ConfigError, check_real, choice, integer, table
from .extremes import FAMILIES

__all__ = ["METHODS", "Settings", "parse_settings"]

METHODS = ("auto", "importance", "subset", "extremes", "monte-carlo")
TARGET_SAFETY = 1e-6
TARGET_SERVICE = 1e-4
MAX_REALISATIONS = 1000


@dataclass
class Settings:
    method: str = "auto"
    targets: dict = field(default_factory=lambda: {"safety": TARGET_SAFETY, "service": TARGET_SERVICE})
    budget: int = 400
    block: int = 8
    seed: int = 1
    roughness_realisations: int = 1
    family: str = "gumbel-square"
    joints_per_block: int = 10
    criteria: dict = field(default_factory=dict)


def parse_settings(d: dict | None, method: str | None = None, target: float | None = None,
                   budget: int | None = None) -> Settings:
    """Settings of the table ``d``; ``method``, ``target`` (the safety target) and ``budget`` from the
    command line take precedence."""
    d = {} if d is None else d
    table(d, "reliability", {"method": False, "target_safety": False, "target_service": False, "budget": False,
                             "block": False, "seed": False,
                             "roughness_realisations": False, "extremes": False, "criteria": False})
    s = Settings()
    s.method = choice(method or d.get("method", "auto"), "reliability.method" if method is None else "--method", METHODS)
    s.targets = {"safety": check_real(target if target is not None else d.get("target_safety", TARGET_SAFETY),
                                      "--target" if target is not None else "reliability.target_safety",
                                      0.0, 1.0, lo_open=True, hi_open=True),
                 "service": check_real(d.get("target_service", TARGET_SERVICE), "reliability.target_service",
                                       0.0, 1.0, lo_open=True, hi_open=True)}
    s.budget = integer(budget if budget is not None else d.get("budget", s.budget),
                       "--budget" if budget is not None else "reliability.budget", 10, 10_000_000)
    s.block = integer(d.get("block", s.block), "reliability.block", 1, 100_000)
    s.seed = integer(d.get("seed", s.seed), "reliability.seed", 0, 2**31 - 1)
    s.roughness_realisations = integer(d.get("roughness_realisations", s.roughness_realisations),
                                       "reliability.roughness_realisations", 1, MAX_REALISATIONS)
    if s.roughness_realisations > 1 and s.method == "extremes":
        raise ConfigError("reliability.roughness_realisations", "must be 1 with method extremes (each of its runs "
                                                                "draws its own roughness already)")
    ex = d.get("extremes", {})
    table(ex, "reliability.extremes", {"family": False, "block": False})
    s.family = choice(ex.get("family", s.family), "reliability.extremes.family", FAMILIES)
    s.joints_per_block = integer(ex.get("block", s.joints_per_block), "reliability.extremes.block", 1, 10_000)
    crit = d.get("criteria", {})
    if not isinstance(crit, dict):
        raise ConfigError("reliability.criteria", "must be a table of criterion = threshold")
    s.criteria = crit
    return s
