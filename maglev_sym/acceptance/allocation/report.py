"""allocation.md and allocation.png of a result (result.py; docs/allocation.md §7)."""
from __future__ import annotations

import math

from . import engine_bands
from .form_factors import OTHER, RESIDUAL


def _mm(x) -> str:
    return "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{1e3 * x:.3g}"


def _engine(r: dict) -> list:
    """What decided, and the nonlinear iterations (correct.py)."""
    if r.get("engine") != "nonlinear":
        return ["Engine: the linear-model surrogate alone (--engine surrogate).", ""]
    st = r["settings"] or {}
    L = [f"Engine: nonlinear (decided by: {r['decided_by'] or 'nothing: no passing spec'}); "
         f"{len(r['iterations'])} of at most {r['max_iterations']} nonlinear evaluations, margin {r['margin']:g}; "
         f"{r['runs']} vehicle runs, {r['runs_computed']} computed now (the rest from DIR/runs); "
         f"method {st.get('method')}, budget {st.get('budget')}, seed {st.get('seed')}.", "",
         "| iteration | cost | nonlinear P_upper per km | runs (computed) | seconds | factors after it |",
         "|---|---|---|---|---|---|"]
    for h in r["iterations"]:
        p = ", ".join(f"{c} @ {float(v):g} {x:.3g}" for v, per in h["p_upper"].items() for c, x in per.items())
        k = ", ".join(f"{n} {x:.3g}" for n, x in h["factors"].items()) or "none"
        L.append(f"| {h['iteration']} | {h['cost']:.4g} | {p} | {h['runs']} ({h['runs_computed']}) "
                 f"| {h['seconds']:.0f} | {k} |")
    return L + [""]


def _survey_bands(r: dict) -> list:
    """The survey limits per speed band (speed_survey.py), as the factor and the intervention limits."""
    bands = [b for b in r.get("survey_bands", []) if b["survey"] is not None]
    if not bands:
        return []
    keys = [(q, band) for q, per in bands[0]["survey"].get("limits", {}).items() for band in per]
    L = ["", "## Survey limits per speed band (intervention level [mm]; all levels in survey_limits_by_speed.toml)",
         "", "| speeds [km/h] | factor on the allocation | " + " | ".join(f"{q} {b}" for q, b in keys) + " |",
         "|---" * (len(keys) + 2) + "|"]
    for b in bands:
        lim = b["survey"]["limits"]
        L.append(f"| {b['speeds_kmh'][0]:g}-{b['speeds_kmh'][1]:g} | {b['factor']:.3g} | "
                 + " | ".join(_mm(lim[q][band].get("intervention")) for q, band in keys) + " |")
    missing = [b for b in r.get("survey_bands", []) if b["survey"] is None]
    L += [f"- {b['speeds_kmh'][0]:g}-{b['speeds_kmh'][1]:g} km/h: no scaled copy of the allocation passes"
          for b in missing]
    return L


def _budget_table(budget: list, names: list) -> list:
    """Per criterion its budget shares and, where it has a design point, its FORM alpha^2 (docs/allocation.md §5)."""
    extra = [k for k in (RESIDUAL, OTHER) if any(b["design"] and k in b["design"]["alpha2"] for b in budget)]

    def a2(b, n):
        return "-" if b["design"] is None or n not in b["design"]["alpha2"] else f"{b['design']['alpha2'][n]:.3f}"
    L = ["", "## Budget: share of each criterion's variance budget (RSS stack-up), and FORM alpha^2 "
             "(share of the present variance at the design point; docs/allocation.md §5)", "",
         "| tolerance | " + " | ".join(f"{b['criterion']} @ {b['speed']:g} km/h: share | alpha^2" for b in budget)
         + " |", "|---" * (2 * len(budget) + 1) + "|"]
    for n in names + extra:
        L.append(f"| {n} | " + " | ".join(f"{b['shares'][n]:.3f} | {a2(b, n)}" if n in b["shares"] else
                                          f"- | {a2(b, n)}" for b in budget) + " |")
    L.append("| **used** (1/f*^2); beta | " + " | ".join(
        f"{b['used']:.3f} | " + ("-" if b["design"] is None else f"{b['design']['beta']:.3g}") for b in budget) + " |")
    L.append("| spare | " + " | ".join(f"{b['spare']:.3f} | " for b in budget) + " |")
    L += [""] + [f"- alpha^2 of {b['criterion']}: " + ("no design point" if b["design"] is None else
                                                     b["design"]["source"]) for b in budget]
    return L


def markdown(r: dict, spec_name: str) -> str:
    status = "a passing spec was found" if r["status"] == 0 else "NO passing spec within the bounds"
    L = [f"# Tolerance allocation: {spec_name}", "",
         f"**Reliability: {r['reliability']}.**", "",
         f"Result: {status} ({r['message']}); {r['evaluations']} reliability evaluations, "
         f"{r['seconds']:.0f} s.", "",
         f"Cost (placeholder model, docs/allocation.md §2): start {r['cost']['start']:.4g}, allocated "
         f"{r['cost']['allocated']:.4g}; the cheapest uniformly scaled copy of the start that passes "
         f"(factor {r['uniform']['factor']:.3g}) costs {r['uniform']['cost']:.4g}.", "",
         *_engine(r), *engine_bands.markdown(r),
         "## Tolerances [mm]", "",
         "| tolerance | start | allocated | bounds | cost exponent | weight |",
         "|---|---|---|---|---|---|"]
    for n, x in r["allocated"].items():
        lo, hi = r["bounds"][n]
        c = r["cost"]["items"][n]
        L.append(f"| {n} | {_mm(r['start'][n])} | {_mm(x)} | {_mm(lo)}-{_mm(hi)} | {c['exponent']:g} "
                 f"| {c['weight']:g} |")
    where = " (the corrected surrogate at the start; at the allocation it equals the engine's evaluation)" \
        if r.get("engine") == "nonlinear" else ""
    L += ["", f"## P_upper per km-passage{where}", "", "| criterion | speed [km/h] | start | allocated | target |",
          "|---|---|---|---|---|"]
    for a, b in zip(r["p_start"], r["p_allocated"]):
        L.append(f"| {a['criterion']} | {a['speed_kmh']:g} | {a['p_upper']:.3g} | {b['p_upper']:.3g} "
                 f"| {a['target']:.3g} |")
    if r["status"] != 0:
        return "\n".join(L) + "\n"
    names = list(r["allocated"])
    L += _budget_table(r["budget"], names)
    L += ["", "## Sensitivities dP_upper/dlog(tol) at the allocated spec", ""]
    for v, per in r["sensitivities"].items():
        for c, s in per.items():
            row = ", ".join(f"{n} {g:.3g}" for n, g in s["dP_dlog"].items())
            a2 = "" if s["form"] is None else f"; FORM beta {s['form']['beta']:.3g}, alpha^2: " + \
                ", ".join(f"{n} {a:.3g}" for n, a in s["form"]["alpha2"].items())
            L.append(f"- {c} at {float(v):g} km/h: {row}{a2}")
    L += ["", "## Trade-off curves (passing combinations below each curve) [mm]", ""]
    for t in r["tradeoffs"]:
        pts = "; ".join(f"{_mm(a)} / {_mm(b)}" for a, b in t["points"])
        L.append(f"- {t['first']} / {t['second']}: {pts}")
    L += _survey_bands(r)
    L += ["", "## Speed bands: each tolerance's allowable [mm], the others allocated", "",
          "| tolerance | " + " | ".join(f"{float(v):g} km/h" for v in r["speed_bands"]) + " |",
          "|---" * (len(r["speed_bands"]) + 1) + "|"]
    for n in names:
        L.append(f"| {n} | " + " | ".join(_mm(a[n]) for a in r["speed_bands"].values()) + " |")
    return "\n".join(L) + "\n"


def figure(r: dict, path) -> None:
    """Budget bars, allocated against start, trade-off curves, speed bands."""
    import numpy as np
    from matplotlib.ticker import NullFormatter

    from ...store.files import pyplot, save_figure
    plt = pyplot()
    names = list(r["allocated"])
    colour = {n: plt.cm.tab20(i % 20) for i, n in enumerate(names + ["spare"])} | {RESIDUAL: "0.65", OTHER: "0.4"}
    fig, ax = plt.subplots(2, 2, figsize=(14, 9))
    y = np.arange(len(names))
    ax[0, 0].barh(y - 0.2, [1e3 * r["start"][n] for n in names], 0.4, label="start")
    ax[0, 0].barh(y + 0.2, [1e3 * r["allocated"][n] for n in names], 0.4, label="allocated")
    ax[0, 0].set(yticks=y, yticklabels=names, xscale="log", xlabel="tolerance [mm]", title="Tolerances")
    ax[0, 0].xaxis.set_minor_formatter(NullFormatter())
    ax[0, 0].legend()
    if r["status"] == 0:
        rows, bars = [], []
        for b in r["budget"]:
            rows.append(f"{b['criterion']} @ {b['speed']:g}: budget")
            bars.append({**b["shares"], "spare": b["spare"]})
            if b["design"] is not None:
                rows.append(f"{b['criterion']} @ {b['speed']:g}: FORM alpha^2")
                bars.append(b["design"]["alpha2"])
        left = np.zeros(len(rows))
        for n in names + ["spare", RESIDUAL, OTHER]:
            w = np.array([bar.get(n, 0.0) for bar in bars])
            if w.any():
                ax[0, 1].barh(rows, w, left=left, label=n, color=colour[n])
                left += w
        ax[0, 1].set(xlabel="share of the variance budget (alpha^2: of the present variance)", title="Budget",
                     xlim=(0, 1))
        ax[0, 1].legend(fontsize=7, loc="center left", bbox_to_anchor=(1.0, 0.5))
        for t in r["tradeoffs"]:
            p = np.array([q for q in t["points"] if not math.isnan(q[1])])
            if p.size:
                ax[1, 0].loglog(1e3 * p[:, 0], 1e3 * p[:, 1], "o-", label=f"{t['first']} vs {t['second']}")
        ax[1, 0].set(xlabel="first [mm]", ylabel="second's allowable [mm]", title="Trade-off curves")
        ax[1, 0].legend(fontsize=7)
        v = [float(s) for s in r["speed_bands"]]
        for n in names:
            ax[1, 1].semilogy(v, [1e3 * a[n] for a in r["speed_bands"].values()], "o-", label=n, color=colour[n])
        ax[1, 1].set(xlabel="speed [km/h]", ylabel="allowable [mm]", title="Speed bands")
        ax[1, 1].legend(fontsize=7)
    fig.suptitle(r["reliability"], fontsize=9)
    fig.tight_layout()
    save_figure(fig, path)


__all__ = ["figure", "markdown"]
