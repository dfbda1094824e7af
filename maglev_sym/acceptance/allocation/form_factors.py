"""FORM importance factors per tolerance at a design point (docs/allocation.md §5).

A linear-Gaussian response (gaussian.py) is, in standard normal inputs u, the limit state

    g(u) = b - sum_i c_i tol_i u_i - sigma_r u_r,

linear in u, so FORM is exact on it: the design point is u* = beta alpha with beta = b / sigma and
alpha_i = c_i tol_i / sigma, sigma^2 = sum_i (c_i tol_i)^2 + sigma_r^2. alpha_i^2 is the share of
the present variance that tolerance i owns; the residual sigma_r (what no tolerance owns) is its own
row, RESIDUAL, and the factors sum to 1. Of a criterion judged on several responses, the design
point is that of the response with the largest P (the one the union bound is dominated by).

The engine's design point (reliability/estimate.py Estimate.design_point, {input name: u*}) is on
the as-built model's inputs (guideway/asbuilt/model.py): alpha_k^2 = (u*_k / |u*|)^2 per input,
summed over the inputs each tolerance scales (INPUT_BLOCKS: the input's block, the name before
'['); inputs that no tolerance of the allocation scales (service settlement, an item at zero) are
OTHER. Only the FORM-based methods' design points count (FORM_METHODS): subset simulation and Monte
Carlo report the failing sample nearest the origin, a sample, not a design point.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

RESIDUAL = "residual"
OTHER = "other inputs"
FORM_METHODS = ("form", "importance")

#: the as-built model's input block -> the tolerance (tolerances.py) that scales it
INPUT_BLOCKS = {"supports.vertical": "supports.vertical", "supports.lateral": "supports.lateral",
                "ends.vertical": "joints.step", "ends.lateral": "joints.offset", "camber": "girder.camber_scatter"}


@dataclass(frozen=True)
class DesignPoint:
    beta: float              # |u*|
    alpha2: dict             # tolerance (or RESIDUAL, OTHER) -> alpha^2; they sum to 1
    source: str              # whose design point

    def as_dict(self) -> dict:
        return {"beta": self.beta, "alpha2": dict(self.alpha2), "source": self.source}


def of_response(r, tol: dict, source: str) -> DesignPoint:
    """The exact FORM design point of one GaussianResponse at the tolerances ``tol`` (module docstring)."""
    s2, _ = r.sigmas(tol)
    alpha2 = {n: (r.sens.get(n, 0.0) * x) ** 2 / s2 for n, x in tol.items()}
    alpha2[RESIDUAL] = r.residual**2 / s2
    return DesignPoint(r.b / math.sqrt(s2), alpha2, source)


def deciding(responses, tol: dict, speed_kmh: float, source: str) -> DesignPoint | None:
    """The design point of the response with the largest P among ``responses``; None where none varies
    (sigma = 0: no failure point at any finite u)."""
    k = max(range(len(responses)), key=lambda i: responses[i].log_p(tol, speed_kmh))
    if responses[k].sigmas(tol)[0] <= 0:
        return None
    return of_response(responses[k], tol, f"{source}, response {k + 1} of {len(responses)}")


def tolerance_of(input_name: str, tolerances) -> str:
    """The tolerance of ``tolerances`` that scales the input ``input_name``, else OTHER."""
    block = input_name.split("[", 1)[0]
    if block.startswith("periodic"):
        name = f"periodic.{input_name[len('periodic['):].split(']', 1)[0]}"
    else:
        name = INPUT_BLOCKS.get(block, block)
    return name if name in tolerances else OTHER


def of_inputs(u_star: dict, tolerances, source: str) -> DesignPoint:
    """The design point {input name: u*} summed per tolerance (module docstring)."""
    norm2 = sum(x * x for x in u_star.values())
    alpha2 = {}
    for name, x in u_star.items():
        t = tolerance_of(name, tolerances)
        alpha2[t] = alpha2.get(t, 0.0) + x * x / norm2
    return DesignPoint(math.sqrt(norm2), alpha2, source)


def of_report(report: dict, tolerances) -> dict:
    """{speed: {criterion: DesignPoint}} of a reliability report (reliability/assess.py assess): per
    speed and safety criterion, the design point of the group whose upper bound decides there (the
    largest ci95[1], as nonlinear.py takes P_upper), where that group's estimate is FORM-based."""
    decides = {}
    for g in report["groups"]:
        for c, e in g["criteria"].items():
            key = (float(g["speed_kmh"]), c)
            if e["kind"] == "safety" and (key not in decides or e["ci95"][1] > decides[key][1]["ci95"][1]):
                decides[key] = (g, e)
    out = {}
    for (v, c), (g, e) in decides.items():
        if e.get("design_point") and e["method"] in FORM_METHODS:
            on = e.get("extra", {}).get("form", {}).get("on", "limit state")
            src = (f"the nonlinear engine's design point ({e['method']}, FORM on the {on}; {g['case']}, "
                   f"roughness realisation {g.get('roughness_realisation')})")
            out.setdefault(v, {})[c] = of_inputs(e["design_point"], tolerances, src)
    return out


__all__ = ["DesignPoint", "FORM_METHODS", "INPUT_BLOCKS", "OTHER", "RESIDUAL", "deciding", "of_inputs", "of_report",
           "of_response", "tolerance_of"]
