"""The estimate averaged over roughness realisations (acceptance/reliability/roughness_average.py,
docs/reliability.md §8.2) on analytic limit states; no vehicle run.

(a) analytic.RoughLinearLimitState, g = beta - a.u - c z_n with z_n the "roughness" of realisation n:
    the closed form P = Phi(-beta / sqrt(1 + c^2)) (a.u + c z normal of variance 1 + c^2) is the
    reference of the averaged estimate, Phi(c z_n - beta) (scipy.stats.norm) that of each conditional
    one; the conditional estimate on one realisation excludes the unconditional P.
(b) the interval formula (combine) against a direct Monte Carlo of the same two-level model in
    numpy: realisations z ~ N(0, 1), conditional P(z) = Phi(c z - beta), each estimate P(z) (1 + delta xi)
    with its variance (P delta)^2 (a normal interval's), the spread of the averaged estimate over 4000 repetitions against
    the mean of its variance estimate, and the share of intervals that hold the exact P.
(c) R = 1 is the conditional estimate itself, and the first realisation's conditional view runs what
    the limit state runs by default (equal margins, equal estimate).
"""
import math

import numpy as np
import pytest
from scipy.stats import norm

from maglev_sym.acceptance.reliability.analytic import RoughLinearLimitState
from maglev_sym.acceptance.reliability.methods import estimate
from maglev_sym.acceptance.reliability.roughness_average import Conditional, averaged, combine, variance
from maglev_sym.acceptance.reliability.secant import SecantLimitState
from maglev_sym.acceptance.reliability.settings import parse_settings
from maglev_sym.validation import ConfigError

LS = RoughLinearLimitState(beta=3.5, c=0.7)         # P = 2.07e-3; given realisation 1 (z = 0.35): 5.6e-4
R = 20


def conditional_estimate(ls, method, r, n, budget=2000):
    """The conditional estimate on realisation n at seed 1 + r, as assess.py asks for it (importance
    sampling around the secants' design point of that realisation)."""
    view = ls if n is None else Conditional(ls, n)
    surrogate = SecantLimitState(view) if method == "importance" else None
    return estimate(view, method, budget=budget, target=1e-3, seed=1 + r, surrogate=surrogate)


@pytest.mark.parametrize("method", ["importance", "subset"])
def test_averaged_estimate_holds_the_unconditional_probability(method):
    exact = LS.exact()
    assert exact == pytest.approx(2.07e-3, rel=0.01)
    realisations = list(range(1, R + 1))
    est = averaged(lambda r, n: conditional_estimate(LS, method, r, n), realisations)
    assert est.ci95_passage[0] <= exact <= est.ci95_passage[1], (est.p, est.ci95_passage)
    per = est.extra["realisations"]
    assert [x["realisation"] for x in per] == realisations and est.extra["roughness_realisations"] == realisations
    assert est.runs == sum(x["runs"] for x in per)
    assert est.p == pytest.approx(np.mean([x["p"] for x in per]), rel=1e-12)
    # the conditional estimates hold their own closed forms (at 95 % each, at least 17 of 20: a binomial
    # 20 x 0.05 has 4 misses or more 1.6 % of the time); their mean that of the realisations drawn
    held = [x["ci95_passage"][0] <= LS.conditional(x["realisation"]) <= x["ci95_passage"][1] for x in per]
    assert sum(held) >= 17, held
    drawn = np.mean([LS.conditional(n) for n in realisations])
    within = math.sqrt(sum(x["variance"] for x in per)) / R
    assert abs(est.p - drawn) <= 3 * within
    # the conditional estimate on the first realisation alone is far from the unconditional P
    one = conditional_estimate(LS, method, 0, None)
    assert one.ci95_passage[1] < exact, (one.p, one.ci95_passage)


def two_level(beta, c, delta, r, repetitions=4000, seed=5):
    """(exact P, averaged estimates, their variance estimates, intervals, within-only normal intervals)
    of the two-level model (module docstring) by direct simulation."""
    rng = np.random.default_rng(seed)
    p = norm.cdf(c * rng.standard_normal((repetitions, r)) - beta)
    ph = p * (1 + delta * rng.standard_normal((repetitions, r)))
    v = (ph * delta) ** 2
    out = [combine(ph[i], v[i]) for i in range(repetitions)]
    mean = np.array([o[0] for o in out])
    within = 1.959963984540054 * np.sqrt(v.sum(axis=1)) / r
    return (float(norm.sf(beta / math.sqrt(1 + c * c))), mean, np.array([o[1] for o in out]),
            np.array([o[2] for o in out]), np.stack([mean - within, mean + within], axis=1))


def coverage(exact, ci):
    return float(np.mean((ci[:, 0] <= exact) & (exact <= ci[:, 1])))


def test_variance_of_the_mean_against_a_two_level_simulation():
    """Between-realisation spread dominating (c = 0.3, the estimators' delta 0.1, R = 10): the
    averaged estimate is unbiased, its variance estimate holds the spread of the mean over the
    repetitions (the floor adds a few %), its interval holds the exact P about 9 times in 10 (the skew
    of P(z): docs §8.2), and an interval of the estimators' own variances alone would hold it 2 times
    in 10."""
    exact, mean, var, ci, within = two_level(3.0, 0.3, 0.1, 10)
    assert mean.mean() == pytest.approx(exact, rel=3 * mean.std() / math.sqrt(len(mean)) / exact)
    assert 1.0 <= var.mean() / mean.var() <= 1.1
    assert 0.89 <= coverage(exact, ci) <= 0.95
    assert coverage(exact, within) < 0.3


def test_interval_where_the_estimators_own_variance_dominates():
    """c = 0.05, delta = 0.3, R = 5: the floor sum v / R^2 holds, the interval covers at least 95 %."""
    exact, mean, var, ci, _ = two_level(3.0, 0.05, 0.3, 5)
    assert 1.0 <= var.mean() / mean.var() <= 1.25
    assert coverage(exact, ci) >= 0.95


def test_one_realisation_is_the_conditional_estimate_itself():
    direct = conditional_estimate(LS, "importance", 0, None)
    assert averaged(lambda r, n: conditional_estimate(LS, "importance", r, None), [1]).as_dict() == direct.as_dict()
    # realisation 1 named explicitly is what the limit state runs by default: the same margins and estimate
    U = np.random.default_rng(3).standard_normal((5, LS.n_inputs))
    assert np.array_equal(Conditional(LS, 1).evaluate_block(U), LS.evaluate_block(U))
    named = conditional_estimate(LS, "importance", 0, 1)
    assert (named.p, named.ci95_passage, named.runs) == (direct.p, direct.ci95_passage, direct.runs)


def test_variance_of_each_estimator():
    """From each estimator's own interval: importance sampling's is OpenTURNS' variance of its mean,
    (P cov)^2 with OpenTURNS' coefficient of variation; subset's at least its (P delta)^2 (the
    lognormal interval reaches further up); Monte Carlo without a failure not zero."""
    imp = conditional_estimate(LS, "importance", 0, None)
    assert variance(imp) == pytest.approx((imp.p * imp.extra["cov"]) ** 2, rel=1e-9)
    sub = conditional_estimate(LS, "subset", 0, None)
    assert variance(sub) >= (sub.p * sub.extra["cov"]) ** 2
    mc = estimate(RoughLinearLimitState(beta=5.0, c=0.7), "monte-carlo", budget=100)
    assert mc.p == 0 and variance(mc) > 0


def test_combine_at_two_realisations_by_hand():
    """P^ = 0.002, s^2 = 2e-6, V = max(2e-6 / 2, (1e-8 + 4e-8) / 4) = 1e-6, t(0.975, 1) = 12.706;
    without a failure in either, [0, 12.706 sqrt((1e-4 + 4e-4) / 4)]."""
    mean, var, (lo, hi) = combine([0.001, 0.003], [1e-8, 4e-8])
    s = 12.706204736 * math.sqrt(math.log(1 + 1e-6 / 0.002 ** 2))
    assert (mean, var) == pytest.approx((0.002, 1e-6))
    assert (lo, hi) == pytest.approx((0.002 * math.exp(-s), min(0.002 * math.exp(s), 1.0)))
    assert combine([0.0, 0.0], [1e-4, 4e-4])[2] == pytest.approx((0.0, 12.706204736 * math.sqrt(1.25e-4)))


@pytest.mark.parametrize("table,method,field", [
    ({"roughness_realisations": 0}, None, "reliability.roughness_realisations"),
    ({"roughness_realisations": 1001}, None, "reliability.roughness_realisations"),
    ({"roughness_realisations": 2.5}, None, "reliability.roughness_realisations"),
    ({"roughness_realisations": 3}, "extremes", "reliability.roughness_realisations"),
])
def test_bad_realisation_count_names_the_field(table, method, field):
    with pytest.raises(ConfigError) as err:
        parse_settings(table, method)
    assert str(err.value).startswith(f"{field}:") and "\n" not in str(err.value)


def test_the_default_is_one_realisation():
    assert parse_settings({}).roughness_realisations == 1
    assert parse_settings({"roughness_realisations": 4}).roughness_realisations == 4
