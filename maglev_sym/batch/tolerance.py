"""Guideway tolerance: per group (each [[cases]] x [sweep] point, e.g. per speed), the largest value
of one scalar config path (default the irregularity amplitude scale) at which a chosen quantile of
seeded realisations keeps the gaps within limits; by bracketing, then a safeguarded interpolation
(or plain bisection) inside the bracket, not a grid.

    [tolerance]                                  # in a study file (batch/study.py); all optional
    parameter = "guideway.irregularities.scale"  # the scalar searched (PSD level, girder deflection, ...)
    start = 1.0                                  # first value tried
    min = 0.05                                   # search range; the result is "below min" or
    max = 16.0                                   #   "at least max" when the limits are not crossed inside
    growth = 2.0                                 # bracketing factor (start, start*2, ... or start/2, ...)
    rtol = 0.05                                  # stop when (hi - lo) <= rtol * lo
    method = "interpolate"                       # or "bisect" (below)
    digits = 3                                   # values are rounded to this many significant digits
    seeds = {range = [0, 20]}                    # realisation indices (study.py's "seeds")
    quantile = 0.95                              # fraction of realisations that must keep the limits
    rule = "empirical"                           # or "confident" (below)
    confidence = 0.95                            # level of the Clopper-Pearson bounds
    lateral_limit = 0.010                        # m, |d| limit; c_min (m) default: the run's
    # c_min, c_max                               #   stop.skid_clearance; c_max default 2 c0 - c_min

Criterion at one value v, with n realisations of which k fail: a run passes when its status is "ok"
and peak |d| <= lateral_limit, min c >= c_min, max c <= c_max. rule "empirical": v passes when
k <= floor((1 - quantile) n) (the quantile of the realisations keeps the limits); rule "confident":
when the one-sided Clopper-Pearson upper bound of the failure probability at ``confidence`` is
<= 1 - quantile (needs n >= log(1 - confidence)/log(quantile), 59 for 95 %/95 %).

Margin of one run (the plot's y axis): min(1 - |d|max/lateral_limit, (c_min_run - c_min)/(c0 - c_min),
(c_max - c_max_run)/(c_max - c0)): 1 at the nominal gaps, 0 on a limit, < 0 beyond. The "kept
margin" at v is the (k_max + 1)-th smallest margin, k_max the most failures the rule allows in n
(floor((1 - quantile) n) for "empirical"): v passes iff it is >= 0 (a run whose solver gave up counts
as -inf).

Inside a bracket [lo (passes), hi (fails)]: "bisect" evaluates the midpoint. "interpolate" (the
default) interpolates the kept margin linearly between lo and hi to its zero r and evaluates just
beside it, r - rtol*lo/2 when r is nearer hi (to move lo up) else r + rtol*lo/2 (to move hi down),
kept at least 2 % of the bracket away from either end (and bisecting when two steps did not halve
the bracket); with a margin close to linear in the
amplitude scale (it is, see the report's plot) two such steps close the bracket, where bisection
takes log2(width / (rtol lo)). Where a kept margin is not finite (a solver failure) it bisects.

Monotonicity: the search assumes that failures do not decrease with v, which holds closely for the
amplitude scale because every value reuses the same realisations (common random numbers; each
profile is the same shape times v). An evaluation contradicting it is flagged in the report.
Every run goes through the study's run cache (DIR/runs/<run_id>.h5), so a repeated or resumed search
recomputes nothing.
"""
from __future__ import annotations

import functools
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.stats import beta

from ..validation import ConfigError, check_real, choice, integer, table
from .study import SEEDS, Study, load_study, value_list

__all__ = [
    "BracketSearch",
    "Limits",
    "ToleranceSpec",
    "cp_lower",
    "cp_upper",
    "margin",
    "parse_tolerance",
    "passes",
    "round_sig",
    "run_tolerance",
]

KEYS = ("parameter", "start", "min", "max", "growth", "rtol", "method", "digits", "seeds", "quantile", "rule",
        "confidence", "lateral_limit", "c_min", "c_max", "max_evaluations")


# ------------------------------------------------------------------------------------------- statistics

def cp_upper(k: int, n: int, confidence: float) -> float:
    """One-sided Clopper-Pearson upper bound on a probability with k events in n trials."""
    return 1.0 if k >= n else float(beta.ppf(confidence, k + 1, n - k))


def cp_lower(k: int, n: int, confidence: float) -> float:
    """One-sided Clopper-Pearson lower bound (0 for k = 0)."""
    return 0.0 if k <= 0 else float(beta.ppf(1.0 - confidence, k, n - k + 1))


@functools.lru_cache(maxsize=1024)
def allowed_failures(n: int, quantile: float, rule: str = "empirical", confidence: float = 0.95) -> int:
    """The most failures in n realisations that still pass (-1: none passes)."""
    if rule == "empirical":
        return int(math.floor((1.0 - quantile) * n + 1e-9))
    k = -1
    while k + 1 < n and cp_upper(k + 1, n, confidence) <= 1.0 - quantile + 1e-12:
        k += 1
    return k


def passes(n: int, k: int, quantile: float, rule: str = "empirical", confidence: float = 0.95) -> bool:
    return k <= allowed_failures(n, quantile, rule, confidence)


def min_seeds_confident(quantile: float, confidence: float) -> int:
    """Fewest failure-free realisations that show P(fail) <= 1 - quantile at ``confidence``."""
    return int(math.ceil(math.log(1.0 - confidence) / math.log(quantile) - 1e-9))


def round_sig(x: float, digits: int) -> float:
    if x == 0 or not math.isfinite(x):
        return x
    return float(f"{x:.{digits}g}")


# ------------------------------------------------------------------------------------------- search

@dataclass
class BracketSearch:
    """Bracketing, then interpolation or bisection, for the largest passing value of a monotone
    pass/fail criterion (module docstring).

    ``next_value()`` is the next value to evaluate (None when done); ``tell(v, n, k, kept)`` records
    that k of n realisations failed at v, with kept margin ``kept`` (optional: without it the
    search bisects). lo = the largest passing value below hi, hi = the smallest failing value.
    """
    start: float
    vmin: float
    vmax: float
    growth: float = 2.0
    rtol: float = 0.05
    digits: int = 3
    quantile: float = 0.95
    rule: str = "empirical"
    confidence: float = 0.95
    max_evaluations: int = 40
    method: str = "interpolate"
    evaluations: dict = field(default_factory=dict)   # value -> (n, k)
    kept: dict = field(default_factory=dict)          # value -> kept margin
    widths: list = field(default_factory=list)        # bracket width after each bracketed evaluation

    def passed(self, v) -> bool:
        n, k = self.evaluations[v]
        return passes(n, k, self.quantile, self.rule, self.confidence)

    @property
    def hi(self):
        fails = [v for v in self.evaluations if not self.passed(v)]
        return min(fails) if fails else None

    @property
    def lo(self):
        hi = self.hi
        ok = [v for v in self.evaluations if self.passed(v) and (hi is None or v < hi)]
        return max(ok) if ok else None

    @property
    def monotone(self) -> bool:
        hi = self.hi
        return hi is None or not any(self.passed(v) for v in self.evaluations if v > hi)

    def _fresh(self, v):
        return None if v in self.evaluations else v

    def next_value(self):
        if len(self.evaluations) >= self.max_evaluations:
            return None
        if not self.evaluations:
            return self.start
        lo, hi = self.lo, self.hi
        if hi is None:                      # all passed so far: grow
            if lo >= self.vmax:
                return None
            return self._fresh(min(self.vmax, max(round_sig(lo * self.growth, self.digits), lo)))
        if lo is None:                      # all failed so far: shrink
            if hi <= self.vmin:
                return None
            return self._fresh(max(self.vmin, min(round_sig(hi / self.growth, self.digits), hi)))
        if hi - lo <= self.rtol * lo:
            return None
        mid = round_sig(self._inside(lo, hi), self.digits)
        if not lo < mid < hi:
            mid = 0.5 * (lo + hi)           # the rounding grid is too coarse here: plain midpoint
            if not lo < mid < hi:
                return None
        return self._fresh(mid)

    def _inside(self, lo, hi) -> float:
        m_lo, m_hi = self.kept.get(lo, math.nan), self.kept.get(hi, math.nan)
        if self.method != "interpolate" or not (math.isfinite(m_lo) and math.isfinite(m_hi) and m_lo > m_hi):
            return 0.5 * (lo + hi)
        w = hi - lo
        if len(self.widths) >= 3 and self.widths[-1] > 0.5 * self.widths[-3]:
            return 0.5 * (lo + hi)          # two interpolation steps did not halve the bracket
        r = lo + w * m_lo / (m_lo - m_hi)
        half = 0.5 * self.rtol * lo
        v = r - half if (r - lo) > (hi - r) else r + half
        return min(max(v, lo + 0.02 * w), hi - 0.02 * w)

    def tell(self, v, n: int, k: int, kept: float | None = None) -> None:
        self.evaluations[v] = (int(n), int(k))
        if kept is not None:
            self.kept[v] = float(kept)
        if self.lo is not None and self.hi is not None:
            self.widths.append(self.hi - self.lo)

    @property
    def outcome(self) -> str:
        lo, hi = self.lo, self.hi
        if hi is None:
            return "passes at max" if lo is not None and lo >= self.vmax else "passes (search stopped)"
        if lo is None:
            return "fails at min" if hi <= self.vmin else "fails (search stopped)"
        return "bracketed"


# ------------------------------------------------------------------------------------------- limits

@dataclass(frozen=True)
class Limits:
    lateral: float
    c_min: float
    c_max: float
    c0: float


def margin(metrics: dict, limits: Limits) -> float:
    """Normalised margin of one run (module docstring); NaN if a metric is missing."""
    d, cmin, cmax = (metrics.get(k, math.nan) for k in ("peak_lateral_gap", "min_vertical_gap", "max_vertical_gap"))
    return float(min(1.0 - d / limits.lateral, (cmin - limits.c_min) / (limits.c0 - limits.c_min),
                     (limits.c_max - cmax) / (limits.c_max - limits.c0)))


def run_passes(metrics: dict, limits: Limits) -> tuple[bool, float]:
    """(pass, margin): a failed status fails; a failure the limits do not explain has margin -inf."""
    m = margin(metrics, limits)
    ok = metrics.get("status") == "ok" and math.isfinite(m) and m >= 0.0
    if not ok and (not math.isfinite(m) or m >= 0.0):
        m = -math.inf
    return ok, m


def kept_margin(margins, quantile: float, rule: str = "empirical", confidence: float = 0.95) -> float:
    """The (allowed failures + 1)-th smallest margin: >= 0 exactly when the value passes."""
    ms = sorted(margins)
    k = allowed_failures(len(ms), quantile, rule, confidence)
    return float(ms[k]) if k >= 0 else -math.inf


# ------------------------------------------------------------------------------------------- spec

@dataclass
class ToleranceSpec:
    parameter: str = "guideway.irregularities.scale"
    start: float = 1.0
    vmin: float = 0.05
    vmax: float = 16.0
    growth: float = 2.0
    rtol: float = 0.05
    digits: int = 3
    seeds: list = field(default_factory=lambda: list(range(20)))
    quantile: float = 0.95
    rule: str = "empirical"
    confidence: float = 0.95
    lateral_limit: float = 0.010
    c_min: float | None = None
    c_max: float | None = None
    max_evaluations: int = 40
    method: str = "interpolate"

    def search(self) -> BracketSearch:
        return BracketSearch(self.start, self.vmin, self.vmax, self.growth, self.rtol, self.digits, self.quantile,
                             self.rule, self.confidence, self.max_evaluations, self.method)

    def limits(self, cfg) -> Limits:
        c_min = cfg.skid_clearance if self.c_min is None else self.c_min
        c_max = 2 * cfg.magnet.c0 - c_min if self.c_max is None else self.c_max
        return Limits(self.lateral_limit, c_min, c_max, cfg.magnet.c0)


def parse_tolerance(study: Study) -> ToleranceSpec:
    """Validate the study's [tolerance] table (paths ``tolerance.<key>``)."""
    t = study.tolerance
    if t is None:
        raise ConfigError("tolerance", "the study has no [tolerance] table (batch/tolerance.py documents it)")
    table(t, "tolerance", dict.fromkeys(KEYS, False))
    spec = ToleranceSpec()
    param = t.get("parameter", spec.parameter)
    if not isinstance(param, str) or param == SEEDS or len(param.split(".")) < 2:
        raise ConfigError("tolerance.parameter", f"must be a dotted config path to a number, got {param!r}")
    for p in study.points[:1]:
        if param in p.overrides:
            raise ConfigError("tolerance.parameter", f"{param} is also set by {p.origin[param]}; the search sets it")
        if SEEDS in p.overrides:
            raise ConfigError(p.origin[SEEDS], "the tolerance search sets the realisations itself (tolerance.seeds)")
    spec.parameter = param
    spec.vmin = check_real(t.get("min", spec.vmin), "tolerance.min", 0.0, None, lo_open=True)
    spec.vmax = check_real(t.get("max", spec.vmax), "tolerance.max", spec.vmin, None, lo_open=True)
    spec.start = check_real(t.get("start", min(max(spec.start, spec.vmin), spec.vmax)), "tolerance.start",
                            spec.vmin, spec.vmax)
    spec.growth = check_real(t.get("growth", spec.growth), "tolerance.growth", 1.0, 100.0, lo_open=True)
    spec.rtol = check_real(t.get("rtol", spec.rtol), "tolerance.rtol", 1e-4, 10.0)
    spec.digits = integer(t.get("digits", spec.digits), "tolerance.digits", 1, 15)
    spec.quantile = check_real(t.get("quantile", spec.quantile), "tolerance.quantile", 0.0, 1.0,
                               lo_open=True, hi_open=True)
    spec.rule = choice(t.get("rule", spec.rule), "tolerance.rule", ("empirical", "confident"))
    spec.method = choice(t.get("method", spec.method), "tolerance.method", ("interpolate", "bisect"))
    spec.confidence = check_real(t.get("confidence", spec.confidence), "tolerance.confidence", 0.5, 1.0, hi_open=True)
    spec.lateral_limit = check_real(t.get("lateral_limit", spec.lateral_limit), "tolerance.lateral_limit", 0.0, 0.1,
                                    lo_open=True)
    for k in ("c_min", "c_max"):
        if k in t:
            setattr(spec, k, check_real(t[k], f"tolerance.{k}", 0.0, 0.1))
    spec.max_evaluations = integer(t.get("max_evaluations", spec.max_evaluations), "tolerance.max_evaluations", 1, 1000)
    seeds = value_list(t.get("seeds", {"range": [0, 20]}), "tolerance.seeds")
    for i, s in enumerate(seeds):
        integer(s, f"tolerance.seeds[{i}]", 0, 2**31 - 1)
    if len(set(seeds)) != len(seeds):
        raise ConfigError("tolerance.seeds", "lists a realisation more than once")
    spec.seeds = [int(s) for s in seeds]
    if spec.rule == "confident":
        need = min_seeds_confident(spec.quantile, spec.confidence)
        if len(spec.seeds) < need:
            raise ConfigError("tolerance.seeds", f"{len(spec.seeds)} realisations cannot show a failure probability "
                              f"<= {1 - spec.quantile:g} at {spec.confidence:g} confidence (rule = 'confident' needs "
                              f">= {need}); add seeds or use rule = 'empirical'")
    return spec


# ------------------------------------------------------------------------------------------- driver

def _runs_at(study, point, spec, value, index0=0):
    return [study.make_run(point, {spec.parameter: value, SEEDS: s}, index=index0 + j)
            for j, s in enumerate(spec.seeds)]


def validate(study: Study, spec: ToleranceSpec) -> None:
    """Build the runs at start, min and max (first seed) and at start (every seed) for every group."""
    if not study.points:
        raise ConfigError("sweep", "the study has no points")
    for p in study.points:
        for key, v in (("start", spec.start), ("min", spec.vmin), ("max", spec.vmax)):
            try:
                study.make_run(p, {spec.parameter: v, SEEDS: spec.seeds[0]})
            except ConfigError as err:
                raise ConfigError(f"tolerance.{key}", f"{spec.parameter} = {v:g} gives an invalid run: {err}") from None
        for s in spec.seeds:
            try:
                run = study.make_run(p, {spec.parameter: spec.start, SEEDS: s})
            except ConfigError as err:
                raise ConfigError("tolerance.seeds", f"realisation {s}: {err}") from None
        lim = spec.limits(run.cfg)
        if not lim.c_min < lim.c0 < lim.c_max:
            raise ConfigError("tolerance.c_max", f"need c_min < c0 < c_max, got {lim.c_min:g}, {lim.c0:g}, {lim.c_max:g} m")


@dataclass
class GroupResult:
    point: object
    search: BracketSearch
    limits: Limits
    margins: dict = field(default_factory=dict)      # value -> list of margins (seed order)
    errors: int = 0

    def row(self, spec: ToleranceSpec) -> dict:
        s = self.search
        lo, hi = s.lo, s.hi
        n_lo, k_lo = s.evaluations.get(lo, (0, 0)) if lo is not None else (0, 0)
        n_hi, k_hi = s.evaluations.get(hi, (0, 0)) if hi is not None else (0, 0)
        return {"group": dict(self.point.params), "outcome": s.outcome, "largest_passing": lo,
                "smallest_failing": hi, "n": len(spec.seeds), "failures_at_largest_passing": k_lo if lo is not None else None,
                "failures_at_smallest_failing": k_hi if hi is not None else None,
                "failure_probability_upper_bound": cp_upper(k_lo, n_lo, spec.confidence) if lo is not None else None,
                "failure_probability_lower_bound_at_failing": cp_lower(k_hi, n_hi, spec.confidence) if hi is not None else None,
                "monotone": s.monotone, "errors": self.errors,
                "evaluations": [{"value": v, "n": n, "failures": k, "passed": s.passed(v),
                                 "kept_margin": kept_margin(self.margins[v], spec.quantile, spec.rule, spec.confidence),
                                 "margins": self.margins[v]} for v, (n, k) in sorted(s.evaluations.items())]}


def search_groups(groups: list, evaluate, spec: ToleranceSpec, log=print) -> None:
    """Advance every group's search in lock step: each round evaluates one value per unfinished group.

    ``evaluate([(group, value), ...])`` returns, per pair, the list of (passed, margin) of its
    realisations. Kept apart from the cluster so the search logic is testable on a synthetic model.
    """
    round_ = 0
    while True:
        todo = [(g, g.search.next_value()) for g in groups]
        todo = [(g, v) for g, v in todo if v is not None]
        if not todo:
            return
        round_ += 1
        outcomes = evaluate(todo)
        for (g, v), res in zip(todo, outcomes):
            k = sum(1 for ok, _ in res if not ok)
            g.margins[v] = [m for _, m in res]
            g.search.tell(v, len(res), k, kept_margin(g.margins[v], spec.quantile, spec.rule, spec.confidence))
        log(f"round {round_}: " + "; ".join(f"{_label(g.point.params)} {spec.parameter.split('.')[-1]} = {v:g}: "
                                             f"{g.search.evaluations[v][1]}/{g.search.evaluations[v][0]} failed"
                                             for g, v in todo))


def _label(params: dict) -> str:
    return ", ".join(f"{k.split('.')[-1]}={v}" for k, v in params.items()) or "all"


def run_tolerance(study, out_dir, engine, spec: ToleranceSpec | None = None, log=print) -> dict:
    """The tolerance study: search, then DIR/index.h5 (every evaluated run), DIR/tolerance.md,
    DIR/tolerance.png and DIR/tolerance.json. Returns the JSON content.

    ``study`` is a path or a Study; without ``spec`` the [tolerance] table is parsed and every
    group validated first (nothing runs if that fails)."""
    from .engine import summarise
    from .index import write_index, write_timing
    t0 = time.perf_counter()
    if not isinstance(study, Study):
        study = load_study(study, build=False)
    if spec is None:
        spec = parse_tolerance(study)
        validate(study, spec)
    out_dir = Path(out_dir)
    runs_dir = out_dir / "runs"
    groups = []
    for p in study.points:
        cfg = study.make_run(p, {spec.parameter: spec.start, SEEDS: spec.seeds[0]}).cfg
        groups.append(GroupResult(p, spec.search(), spec.limits(cfg)))
    all_results = {}

    def evaluate(todo):
        batch = {(id(g), v): _runs_at(study, g.point, spec, v) for g, v in todo}
        flat = [r for rs in batch.values() for r in rs]
        res = engine.run(flat, runs_dir, desc=f"tolerance ({len(flat)} runs)")
        all_results.update(res)
        out = []
        for g, v in todo:
            per = []
            for r in batch[(id(g), v)]:
                m = res[r.run_id]
                if m.get("status", "").startswith("error"):
                    g.errors += 1
                per.append(run_passes(m, g.limits))
            out.append(per)
        return out

    search_groups(groups, evaluate, spec, log=log)

    # the index: every evaluated run, by group, value (ascending), realisation
    index_runs = []
    for g in groups:
        for v in sorted(g.search.evaluations):
            index_runs += _runs_at(study, g.point, spec, v, index0=len(index_runs))
    columns = study.columns + [spec.parameter, SEEDS]
    write_index(out_dir, study.name, columns, index_runs, all_results, study.text)
    write_timing(out_dir, all_results)
    counts = summarise(all_results)
    report = {"study": study.name, "parameter": spec.parameter, "quantile": spec.quantile, "rule": spec.rule,
              "confidence": spec.confidence, "seeds": spec.seeds, "rtol": spec.rtol,
              "growth": spec.growth, "method": spec.method,
              "limits": [{"lateral_limit": g.limits.lateral, "c_min": g.limits.c_min, "c_max": g.limits.c_max,
                          "c0": g.limits.c0} for g in groups],
              "groups": [g.row(spec) for g in groups],
              "runs": len(all_results), "runs_computed_now": counts["computed"],
              "worker_wall_time_s_now": counts["wall_time_s"], "elapsed_s": time.perf_counter() - t0}
    (out_dir / "tolerance.json").write_text(json.dumps(report, indent=1, default=_json) + "\n")
    plot_path = plot_margins(report, out_dir / "tolerance.png")
    md = markdown_report(report, plot_path.name)
    (out_dir / "tolerance.md").write_text(md)
    return report


def _json(o):
    if isinstance(o, (np.generic,)):
        return o.item()
    raise TypeError(type(o).__name__)


def _fmt(v, digits=4):
    return "—" if v is None else f"{v:.{digits}g}"


def markdown_report(report: dict, png: str) -> str:
    q, conf = report["quantile"], report["confidence"]
    n = len(report["seeds"])
    m = allowed_failures(n, q)
    lim = report["limits"][0]
    lines = [f"# Guideway tolerance: {report['study']}", "",
             f"Largest `{report['parameter']}` at which at least {q:.0%} of {n} seeded guideway realisations keep "
             f"|d| <= {lim['lateral_limit'] * 1e3:g} mm and {lim['c_min'] * 1e3:g} mm <= c <= {lim['c_max'] * 1e3:g} mm "
             f"(c0 = {lim['c0'] * 1e3:g} mm)"
             + (f": at most {m} failure(s) of {n}." if report["rule"] == "empirical" else
                f", shown at {conf:.0%} confidence (one-sided Clopper-Pearson)."),
             f"Bracketing (x{report['growth']:g}), then {'interpolation of the kept margin' if report['method'] == 'interpolate' else 'bisection'}"
             f" to a relative bracket width of {report['rtol']:g}.", ""]
    cols = list(report["groups"][0]["group"]) if report["groups"] else []
    head = cols + ["largest passing", "smallest failing", "failures (pass / fail)",
                   f"P(fail) <= ({conf:.0%}) at largest passing", "evaluations", "note"]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for g in report["groups"]:
        note = [] if g["outcome"] == "bracketed" else [g["outcome"]]
        if not g["monotone"]:
            note.append("non-monotone evaluations")
        if g["errors"]:
            note.append(f"{g['errors']} run error(s) counted as failures")
        k_lo, k_hi = g["failures_at_largest_passing"], g["failures_at_smallest_failing"]
        lines.append("| " + " | ".join([str(g["group"][c]) for c in cols] + [
            _fmt(g["largest_passing"]), _fmt(g["smallest_failing"]),
            f"{'—' if k_lo is None else k_lo}/{n} / {'—' if k_hi is None else k_hi}/{n}",
            "—" if g["failure_probability_upper_bound"] is None else f"{g['failure_probability_upper_bound']:.1%}",
            str(len(g["evaluations"])), ", ".join(note) or ""]) + " |")
    lines += ["", "Confidence: with k failures in n realisations the one-sided Clopper-Pearson bound says the "
              f"failure probability at that value is below the column's bound with {conf:.0%} confidence; "
              f"{min_seeds_confident(q, conf)} failure-free realisations would be needed to show "
              f"P(fail) <= {1 - q:.0%} itself. The statement is about the modelled guideway class and "
              "vehicle, and about the realisations' band of wavelengths.", "",
              f"Cost: {report['runs']} runs, {report['runs_computed_now']} of them computed in this session "
              f"({report['worker_wall_time_s_now']:.0f} s of integration wall time"
              + ("" if report["runs_computed_now"] == report["runs"] else "; the others were in the run cache")
              + f"), {report['elapsed_s']:.0f} s elapsed.",
              "", f"![margin against {report['parameter']}]({png})", ""]
    return "\n".join(lines)


def plot_margins(report: dict, path) -> Path:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7.5, 4.5), constrained_layout=True)
    floor = -1.0
    for i, g in enumerate(report["groups"]):
        ev = g["evaluations"]
        if not ev:
            continue
        v = np.array([e["value"] for e in ev])
        km = np.array([max(e["kept_margin"], floor) for e in ev])
        lo = np.array([max(min(e["margins"]), floor) for e in ev])
        hi = np.array([max(max(e["margins"]), floor) for e in ev])
        color = f"C{i % 10}"
        ax.fill_between(v, lo, hi, color=color, alpha=0.15, lw=0)
        ax.plot(v, km, "-o", color=color, label=_label(g["group"]) + (f": {_fmt(g['largest_passing'], 3)}"
                                                                      if g["largest_passing"] is not None else ""))
        if g["largest_passing"] is not None:
            ax.axvline(g["largest_passing"], color=color, ls=":", lw=1)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_ylim(floor - 0.05, 1.05)
    ax.set_xlabel(report["parameter"])
    ax.set_ylabel(f"margin kept by {report['quantile']:.0%} of realisations")
    ax.set_title(f"{report['study']}: margin (1 nominal, 0 on a limit); band: min-max over "
                 f"{len(report['seeds'])} realisations", fontsize=9)
    ax.legend(fontsize=8)
    path = Path(path)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
