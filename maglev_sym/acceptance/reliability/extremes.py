"""Per-joint extremes (docs/reliability.md §2.5).

Each joint window of a long route (one span, centred on the joint) gives one sample: the peak of the
criterion's normalised response r = 1 - (least margin there), which fails at r >= 1. The windows are
taken as independent and identically distributed (stationary roughness, the same tolerance at every
joint; the vehicle forgets a joint within one span at the speeds where its modes are damped). The
maxima of blocks of ``block`` consecutive joints are fitted by maximum likelihood (OpenTURNS'
factories) and the tail extrapolated: P_block = P(T >= 1), and per km
P_km = 1 - (1 - P_block)^(joints per km / block). Families of T:

  gumbel-square  Gumbel of T = sign(r) r^2 (the default): a Gaussian response's peaks have the tail
                 exp(-r^2 / 2 sigma^2) (Rice), exponential in r^2, which is the Gumbel domain;
  gev, gumbel    GEV or Gumbel of T = r.

A block of one joint holds about one response cycle, far from any asymptotic regime. On a Gaussian
response (tests/test_reliability_rice.py, docs/reliability.md §3.2) gumbel-square on blocks of 10
joints is within a factor 0.5-0.95 of Rice's formula at 4-5 sigma; the GEV of r extrapolates a
bounded tail (negative shape) and is low by 2-100 there; a Gumbel of r is high. Interval:
nonparametric bootstrap, the blocks resampled with replacement and refitted (``boots`` times), the
2.5 % and 97.5 % quantiles.

Joint classes (classed_extremes, what the command uses): the joints of a curved route are not one
population. In an arc the quasi-static lateral offset and the cant deficiency load every joint alike,
in a clothoid the curvature and cant ramps add their own transient; a fit to blocks that mix them
reads the tail of a joint picked at random, and where one class is rare and worse (a route's few arc
joints) it is drowned by the many mild ones. So each joint is classed by the alignment section its
station lies in (joint_classes: tangent, clothoid, arc), each class's windows are blocked and fitted
on their own, and per km P_km = 1 - prod_c (1 - P_joint,c)^n_c, about sum_c n_c P_joint,c, with n_c the
joints of class c per km of the route. A class with fewer than MIN_BLOCKS blocks cannot be fitted: it
is pooled with its neighbour toward the arc (pooled_classes; the result names each population, e.g.
"clothoid+arc"). The interval: each population's blocks are bootstrapped on their own and the
replicates combined one by one.
"""
from __future__ import annotations

import numpy as np

from .estimate import Estimate
from .stopped_runs import CENSORED, stop_joint

__all__ = ["FAMILIES", "JOINT_CLASSES", "classed_extremes", "joint_classes", "joint_extremes", "pooled_classes",
           "window_minima"]

FAMILIES = ("gumbel-square", "gev", "gumbel")
JOINT_CLASSES = ("tangent", "clothoid", "arc")
MIN_BLOCKS = 20


def window_minima(margin: np.ndarray, station: np.ndarray, joints: np.ndarray, span: float,
                  stop=None) -> np.ndarray:
    """Per joint, the least margin of the samples within half a span of it (NaN where none). ``stop``:
    what the run's stop does to this criterion (stopped_runs.stop_outcomes): where it FAILS it, the
    window it stopped in gets -inf unless its margin there is <= 0 already; where it is CENSORED, that
    window is no sample (NaN); None: the data stand."""
    out = np.full(joints.size, np.nan)
    for j, s0 in enumerate(joints):
        m = margin[np.abs(station - s0) < span / 2]
        if m.size:
            out[j] = m.min()
    j = None if stop is None else stop_joint(station, joints, span)
    if j is not None:
        if stop == CENSORED:
            out[j] = np.nan
        elif not out[j] <= 0.0:
            out[j] = -np.inf
    return out


def _fit(t: np.ndarray, family: str):
    import openturns as ot
    s = ot.Sample(t.reshape(-1, 1))
    return ot.GeneralizedExtremeValueFactory().build(s) if family == "gev" else ot.GumbelFactory().build(s)


def _p_exceed(t, family) -> float:
    return float(_fit(t, family).computeComplementaryCDF(1.0))


def _level(r, family):
    """The fitted variable T of the normalised response r (module docstring)."""
    r = np.asarray(r, dtype=float)
    return np.sign(r) * r * r if family == "gumbel-square" else r


def _block_peaks(minima, block: int) -> np.ndarray:
    """The largest r = 1 - margin of each block of ``block`` consecutive windows that have samples (a
    last partial block is dropped); r = +inf where a stop failed the window (stopped_runs.py)."""
    r = 1.0 - np.asarray(minima, dtype=float)
    r = r[~np.isnan(r)]
    return r[:(r.size // block) * block].reshape(-1, block).max(axis=1)


def _split(r, family) -> tuple:
    """(P_block, failures counted, x, the fit stands) of block peaks ``r`` (docs/reliability.md §2.5):
    P_block = s + (1 - s) x, s the share of blocks holding a stop nothing explains (r = +inf: counted,
    not fitted); x = P_fit(T >= 1), the tail fitted to the other blocks, unless the failures observed
    in them (r >= 1) are more than that tail allows: where P_fit lies below the exact 95 % lower bound
    of their share f, the failures come from something the bulk's tail does not describe (a saturated
    control's swing), and x = f, the count. On a Gaussian response's own failures the fit stands."""
    stop = np.isinf(r)
    s = float(stop.mean())
    if s == 1:
        return 1.0, int(r.size), 0.0, False
    finite = r[~stop]
    p_fit = _p_exceed(_level(finite, family), family)
    seen = int((finite >= 1.0).sum())
    if seen and _clopper_pearson(seen, finite.size)[0] > p_fit:
        return s + (1.0 - s) * seen / finite.size, int(stop.sum()) + seen, seen / finite.size, False
    return s + (1.0 - s) * p_fit, int(stop.sum()), p_fit, True


def _p_block(r, family) -> float:
    return float(_split(r, family)[0])


def _clopper_pearson(k: int, n: int) -> tuple:
    """The exact (Clopper-Pearson) 95 % interval of a binomial share k / n."""
    from scipy.stats import beta
    lo = 0.0 if k == 0 else float(beta.ppf(0.025, k, n - k + 1))
    hi = 1.0 if k == n else float(beta.ppf(0.975, k + 1, n - k))
    return lo, hi


class _Tail:
    """The fitted tail of one population's block peaks ``r`` with its bootstrap replicates of P_block
    (_split). Where failures are counted (stops, or observed failures the fit cannot hold), the
    percentile bootstrap of a count of a few under-covers, so the interval holds at least P_block with
    the count's share at the ends of its exact Clopper-Pearson interval (``count_bounds``)."""

    def __init__(self, r, family: str, boots: int, rng):
        self.r, self.family = r, family
        self.finite = r[np.isfinite(r)]
        self.dist = _fit(_level(self.finite, family), family)
        self.p, k, x, self.fit_stands = _split(r, family)
        self.boot = np.array([_p_block(r[rng.integers(0, r.size, r.size)], family) for _ in range(boots)])
        self.stopped = float(np.isinf(r).mean())
        self.count_bounds = None
        if k:
            lo, hi = _clopper_pearson(k, r.size)
            x = x if self.fit_stands else 0.0          # counted: k / n is the whole of P_block
            self.count_bounds = (lo + (1.0 - lo) * x, hi + (1.0 - hi) * x)

    def p_at(self, q) -> np.ndarray:
        """P_block of the margin falling to q (r reaching 1 - q): the fitted tail there, or where the
        count decides (_split) the share of blocks reaching it."""
        q = np.atleast_1d(np.asarray(q, dtype=float))
        if self.fit_stands:
            x = np.array([float(self.dist.computeComplementaryCDF(v)) for v in _level(1.0 - q, self.family)])
        else:
            x = np.array([np.mean(self.finite >= 1.0 - v) for v in q])
        return self.stopped + (1 - self.stopped) * x

    def interval(self, lo: float, hi: float) -> tuple:
        """The bootstrap's (lo, hi) of P_block, widened to count_bounds where blocks failed."""
        if self.count_bounds is None:
            return lo, hi
        return min(lo, self.count_bounds[0]), max(hi, self.count_bounds[1])

    def summary(self) -> dict:
        return {"blocks": int(self.r.size), "fit": str(self.dist), "observed_failures": int((self.r >= 1).sum()),
                "stopped_blocks": int(np.isinf(self.r).sum()), "max_observed": float(self.finite.max())}


def _check(family, n_blocks, block, what=""):
    if family not in FAMILIES:
        raise ValueError(f"family must be one of {', '.join(FAMILIES)}, got {family!r}")
    if n_blocks < MIN_BLOCKS:
        raise ValueError(f"per-joint extremes need at least {MIN_BLOCKS} blocks of {block} joint window(s){what}, "
                         f"got {n_blocks}")


def _margin_levels(r) -> np.ndarray:
    r = r[np.isfinite(r)]
    return np.linspace(min(0.0, 1.0 - float(np.max(r))), 1.0 - float(np.median(r)), 25)


def joint_extremes(minima, joints_per_km: float, *, block: int = 10, family: str = "gumbel-square",
                   boots: int = 200, seed: int = 1, runs: int = 0) -> Estimate:
    """The estimate from per-joint least margins ``minima`` (one sample per joint window, in route
    order; one population); ``runs``: the vehicle runs that produced them. The Estimate's p is per
    block of joints (length_km = block / joints_per_km)."""
    r = _block_peaks(minima, block)
    _check(family, r.size, block)
    tail = _Tail(r, family, boots, np.random.default_rng(seed))
    lo, hi = tail.interval(*np.quantile(tail.boot, [0.025, 0.975]))
    q = _margin_levels(r)
    return Estimate(tail.p, (float(lo), float(hi)), block / joints_per_km, runs, f"extremes ({family})",
                    f"bootstrap ({boots} resamples, percentile)", None, {},
                    tail.summary() | {"block": block, "joints_per_km": joints_per_km, "boot_seed": seed,
                                      "curve": {"margin": q.tolist(), "p": tail.p_at(q).tolist()}})


def joint_classes(alignment, joints) -> np.ndarray:
    """The kind of the alignment section each joint station lies in (tangent, clothoid, arc)."""
    idx = alignment.section_at(np.asarray(joints, dtype=float))
    return np.array([alignment.sections[i].kind for i in np.atleast_1d(idx)], dtype=object)


def pooled_classes(classes, minima, block: int) -> list:
    """The populations fitted: the classes present, in the order tangent, clothoid, arc; while one has
    fewer than MIN_BLOCKS blocks of windows with samples it joins its neighbour toward the arc (the
    last one joins the one before it). Each population a tuple of class names."""
    classes, sampled = np.asarray(classes, dtype=object), ~np.isnan(np.asarray(minima, dtype=float))
    groups = [(c,) for c in JOINT_CLASSES if np.any(classes == c)]
    while len(groups) > 1:
        size = [int(np.sum(sampled & np.isin(classes, g))) // block for g in groups]
        short = [i for i, n in enumerate(size) if n < MIN_BLOCKS]
        if not short:
            break
        i = min(short, key=lambda k: size[k])
        j = i + 1 if i + 1 < len(groups) else i - 1
        a, b = sorted((i, j))
        groups[a:b + 1] = [groups[a] + groups[b]]
    return groups


def classed_extremes(minima, classes, joints_per_km: float, *, block: int = 10, family: str = "gumbel-square",
                     boots: int = 200, seed: int = 1, runs: int = 0) -> Estimate:
    """The estimate per km from per-joint least margins ``minima`` whose joints lie in alignment
    sections of the kinds ``classes`` (joint_classes; one per window, in route order). Each population
    (pooled_classes) has its own tail, P_joint = 1 - (1 - P_block)^(1 / block); with n_c the joints
    per km of population c (joints_per_km times its share of the windows)
    P_km = 1 - prod_c (1 - P_joint,c)^n_c (about sum_c n_c P_joint,c), the interval from the
    populations' bootstrap replicates combined replicate by replicate (each resampled on its own).
    The Estimate is per km (length_km = 1)."""
    minima, classes = np.asarray(minima, dtype=float), np.asarray(classes, dtype=object)
    if minima.shape != classes.shape:
        raise ValueError(f"one joint class per window: {classes.size} classes for {minima.size} windows")
    rng = np.random.default_rng(seed)
    groups, per_class, tails, share = pooled_classes(classes, minima, block), {}, [], []
    for g in groups:
        mask = np.isin(classes, g)
        r = _block_peaks(minima[mask], block)
        _check(family, r.size, block, f" of the {'+'.join(g)} joints")
        tails.append(_Tail(r, family, boots, rng))
        share.append(joints_per_km * mask.sum() / classes.size)
    n = np.array(share)

    # 0.0 - expm1: a P of exactly 0 reads 0, not -0
    def per_joint(p_block):
        return 0.0 - np.expm1(np.log1p(-np.minimum(p_block, 1.0)) / block)

    def combine(p_block):          # rows: populations; P_km of each column
        return 0.0 - np.expm1(np.sum(n[:, None] * np.log1p(-np.minimum(per_joint(p_block), 1.0)), axis=0))

    p_km = float(combine(np.array([[t.p] for t in tails]))[0])
    lo, hi = np.quantile(combine(np.array([t.boot for t in tails])), [0.025, 0.975])
    if any(t.count_bounds is not None for t in tails):   # the populations that failed at their count's ends
        lo = min(lo, float(combine(np.array([[t.interval(t.p, t.p)[0]] for t in tails]))[0]))
        hi = max(hi, float(combine(np.array([[t.interval(t.p, t.p)[1]] for t in tails]))[0]))
    for g, t, nc in zip(groups, tails, n):
        pj = float(per_joint(t.p))
        blo, bhi = np.quantile(per_joint(t.boot), [0.025, 0.975])
        if t.count_bounds is not None:
            blo, bhi = min(blo, float(per_joint(t.count_bounds[0]))), max(bhi, float(per_joint(t.count_bounds[1])))
        per_class["+".join(g)] = t.summary() | {
            "joints_per_km": float(nc), "p_joint": pj, "ci95_joint": [float(blo), float(bhi)],
            "p_per_km": float(0.0 - np.expm1(nc * np.log1p(-min(pj, 1.0))))}
    deciding = max(per_class, key=lambda k: per_class[k]["p_per_km"])
    r_all = np.concatenate([t.r for t in tails])
    q = _margin_levels(r_all)
    curve = combine(np.array([t.p_at(q) for t in tails]))
    return Estimate(p_km, (float(lo), float(hi)), 1.0, runs, f"extremes by joint class ({family})",
                    f"bootstrap per class ({boots} resamples each, combined, percentile)", None, {},
                    {"classes": per_class, "deciding_class": deciding, "block": block, "joints_per_km": joints_per_km,
                     "blocks": int(r_all.size), "observed_failures": int((r_all >= 1).sum()),
                     "stopped_blocks": int(np.isinf(r_all).sum()), "max_observed": float(r_all[np.isfinite(r_all)].max()),
                     "boot_seed": seed,
                     "curve": {"margin": q.tolist(), "p": curve.tolist()}})
