"""Surrogate then correct: the allocation whose constraint is the nonlinear engine (docs/allocation.md §4.2).

SLSQP on the engine itself would spend (tolerances + 1) nonlinear estimates per iteration on its
finite differences, each a few hundred vehicle runs. Instead:

1. optimise on the corrected surrogate (calibrated.py; at first the surrogate itself), each
   tolerance within a factor tau (at first ``trust``) of the centre, the best spec the engine has
   evaluated (at first the start): a trust region, since the correction holds near the point it
   was made at. The surrogate alone would relax the vertical items to their 8 mm bound in one
   step (§8.2), where runs touch down: a single scale per criterion corrects how far a criterion is
   from failing, not which tolerance drives it;
2. evaluate the allocated spec with the nonlinear engine (nonlinear.py: P_upper = ci95[1] per
   safety criterion and speed, the same seeds every time);
3. if every safety criterion is below target / margin at every speed (reliability/verdict.py's rule
   at that level) and no tolerance was held by the trust region, stop: that spec is the allocation,
   decided by the engine;
4. else correct the surrogate at that point; the spec becomes the centre if it is better than the
   centre (a passing spec beats a failing one; of two passing, the cheaper; of two failing, the
   smaller worst violation max log(P_upper margin / target)): the step is accepted; else the centre
   stays and tau becomes sqrt(tau) (the step went too far for the surrogate); go to 1, at most
   ``max_iterations`` evaluations. Then the allocation is the cheapest spec the engine passed, or,
   when it passed none, exit status 1, saying so.

Where even the tightest spec of the trust region fails the corrected surrogate, that spec is the one
evaluated (the furthest step towards passing the region allows).

The surrogate aims at target / (margin AIM): a point where the corrected surrogate is exactly at the
acceptance level would leave the engine's P_upper there, or a rounding above it, iteration after
iteration; 10 % lower in P is about 0.5 % tighter in tolerance.

A safety criterion the engine judges and the surrogate does not model cannot be corrected: it
decides pass or fail but moves no tolerance. ``margin`` (>= 1) asks the engine's bound to stay that
factor below the target, so that an estimate on other seeds (the confirmation) has room to scatter.
"""
from __future__ import annotations

import dataclasses
import math
import time

from ..reliability.verdict import below_target
from .optimise import Allocation, allocate
from .problem import Problem

AIM = 1.1


def failing(p_nl: dict, targets: dict, default: float, margin: float) -> list:
    return [(c, v, p) for v, per in p_nl.items() for c, p in per.items()
            if not below_target((None, p), targets.get(c, default) / margin)]


def violation(p_nl: dict, targets: dict, default: float, margin: float) -> float:
    """max log(P_upper margin / target) over the criteria and speeds: <= 0 where all pass."""
    return max(math.log(max(p, 1e-300) * margin / targets.get(c, default)) for per in p_nl.values()
               for c, p in per.items())


def trust_region(problem: Problem, centre: dict, trust: float, aim: float) -> Problem:
    """``problem`` started at ``centre``, each tolerance's bounds narrowed to a factor ``trust`` of it,
    its targets divided by ``aim``."""
    b = {n: (max(lo, centre[n] / trust), min(hi, centre[n] * trust)) for n, (lo, hi) in problem.bounds.items()}
    return dataclasses.replace(problem, start=dict(centre), bounds=b, evaluations=0, _cache={},
                               targets={c: t / aim for c, t in problem.targets.items()})


def limited(values: dict, region: Problem, problem: Problem) -> list:
    """The tolerances of ``values`` held at a trust-region bound that is inside their own bounds."""
    out = []
    for n, x in values.items():
        (lo, hi), (tlo, thi) = problem.bounds[n], region.bounds[n]
        if (x >= thi * (1 - 1e-6) and thi < hi * (1 - 1e-9)) or (x <= tlo * (1 + 1e-6) and tlo > lo * (1 + 1e-9)):
            out.append(n)
    return out


def surrogate_then_correct(problem: Problem, engine, max_iterations: int, margin: float, trust: float,
                           log=print) -> tuple:
    """(Allocation, [iteration records]): ``problem.reliability`` is a calibrated.Calibrated,
    ``engine`` a nonlinear.NonlinearEngine."""
    cal, history = problem.reliability, []
    target = max(problem.targets.values())
    centre, evaluations, tau, best = problem.clipped(problem.start), 0, trust, (2, 0.0)
    passing = None               # (cost, iteration record) of the cheapest spec the engine passed
    for k in range(1, max_iterations + 1):
        region = trust_region(problem, centre, tau, margin * AIM)
        res = allocate(region)
        evaluations += res.evaluations
        held = limited(res.values, region, problem)
        spent = [h["seconds"] for h in history]
        eta = f"; the last took {spent[-1]:.0f} s, ETA of this one about the same" if spent else ""
        log(f"allocate: iteration {k}/{max_iterations}: the corrected surrogate allocates cost {res.cost:.4g} "
            f"(trust factor {tau:.3g}; {len(held)} tolerance(s) held by it); evaluating it with the nonlinear engine{eta}")
        t0 = time.perf_counter()
        p_nl = engine.evaluate(res.values)
        fails = failing(p_nl, problem.targets, target, margin)
        factors = cal.update(res.values, p_nl, problem.targets)
        worst = violation(p_nl, problem.targets, target, margin)
        merit = (1, worst) if fails else (0, res.cost)
        history.append({"iteration": k, "trust": tau, "held": held, "accepted": merit < best, "violation": worst,
                        "values": dict(res.values), "cost": res.cost, "p_upper": p_nl, "passed": not fails,
                        "failing": [f"{c} @ {v:g} km/h: {p:.3g}" for c, v, p in fails], "factors": factors,
                        "runs_computed": engine.evaluations[-1]["runs_computed"],
                        "runs": engine.evaluations[-1]["runs"], "spec": engine.evaluations[-1].get("spec"),
                        "seconds": time.perf_counter() - t0})
        log(f"allocate: iteration {k}: nonlinear P_upper " + ", ".join(
            f"{c} @ {v:g} km/h {p:.3g}" for v, per in p_nl.items() for c, p in per.items())
            + f"; {'passes' if not fails else 'fails'}; {history[-1]['runs_computed']} new runs, "
              f"{history[-1]['seconds']:.0f} s")
        if merit < best:
            centre, best = dict(res.values), merit
        else:
            tau = math.sqrt(tau)
        if not fails and (passing is None or res.cost < passing[0]):
            passing = (res.cost, history[-1])
        if not fails and not held:
            break
    if passing is None:
        return (Allocation(1, res.values, res.cost, f"after {max_iterations} nonlinear evaluations the allocation "
                           f"still fails: {'; '.join(history[-1]['failing'])}", evaluations), history)
    h = passing[1]
    cal.update(h["values"], h["p_upper"], problem.targets)       # the corrected surrogate is the engine there
    problem.forget()
    why = "its optimum inside the trust region" if not h["held"] else \
        f"the cheapest passing spec of {max_iterations} evaluations (the iteration limit)"
    return Allocation(0, h["values"], h["cost"], f"the nonlinear engine passes the allocation of iteration "
                      f"{h['iteration']}: {why}", evaluations), history


__all__ = ["failing", "surrogate_then_correct"]
