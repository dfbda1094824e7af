"""DIR/reliability.json, reliability.md and reliability.png of an assessment (assess.py).

The figure: per case and speed, P per km against each failure criterion's threshold (the estimate's
curve, criteria.Criterion.threshold_at, with the target and the threshold marked) and the most
likely failure geometry against station (per defect, in mm or mrad)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ...store.files import pyplot, save_figure, write_json, write_text
from ..report_set import json_safe
from .estimate import per_km
from .roughness_average import realisation_table

__all__ = ["markdown", "plot", "write_report"]


def _top(design_point, n=3) -> str:
    if not design_point:
        return "—"
    top = sorted(design_point.items(), key=lambda kv: -abs(kv[1]))[:n]
    return ", ".join(f"{k} u={v:.2f}" for k, v in top)


def _num(v) -> str:
    return "—" if v is None else f"{v:.3g}"


def _deciding(d) -> str:
    """The deciding criterion and joint (verdict.py)."""
    if d is None:
        return "Deciding: no safety criterion estimated."
    joint = "" if d["joint"] is None else f", least margin nearest the joint at {d['joint']:g} m"
    return (f"Deciding: `{d['criterion']}` at {d['case']} {d['speed_kmh']:g} km/h (upper bound {_num(d['upper'])} "
            f"against {d['target']:g}{joint}).")


def markdown(report: dict, png: str) -> str:
    t = report["targets"]
    lines = [f"# Reliability: {report['spec']}", "",
             f"Probability per km-passage of each failure criterion, with its 95 % interval and the vehicle runs "
             f"spent (method asked: {report['method']}; averaged over {report['roughness_realisations']} roughness "
             f"realisation(s) where the input model fixes the roughness; targets: safety {t['safety']:g}, service {t['service']:g} "
             f"per km). The spec passes when the upper end of every safety interval is below its target: "
             f"**{'passed' if report['passed'] else 'not shown'}**.", "", _deciding(report.get("deciding")), "",
             "| case | speed [km/h] | criterion | kind | threshold | P per km | 95 % interval | runs | method | "
             "below target | least margin seen | most likely failure (largest u) |", "|" + "---|" * 12]
    for g in report["groups"]:
        for name, e in g["criteria"].items():
            lo, hi = e["ci95"]
            lines.append(f"| {g['case']} | {g['speed_kmh']:g} | {name} | {e['kind']} | {e['threshold']:g} {e['unit']} | "
                         f"{e['p_per_km']:.3g} | [{lo:.3g}, {hi:.3g}] | {e['runs']} | {e['method']} | "
                         f"{'yes' if e['below_target'] else 'no'} | {_num(e['worst_margin_seen'])} | "
                         f"{_top(e['design_point'])} |")
    worst = [(g, n, e["worst_case_margin_linear"]) for g in report["groups"] for n, e in g["criteria"].items()
             if e.get("worst_case_margin_linear") is not None]
    if worst:
        lines += ["", "Worst case inside the tolerances (linear surrogate on the u = 0 run, every defect at the sign "
                  "that hurts most at each station): " + "; ".join(f"{g['case']} {g['speed_kmh']:g} km/h {n} margin "
                                                                   f"{m:.3g}" for g, n, m in worst) + "."]
    touch = [(g, g["touch"]) for g in report["groups"] if g.get("touch")]
    if touch:
        lines += ["", "Touching the guideway either way (a gap closing, or a magnet letting go first: exclusive in "
                  "a window), P per km at most P_contact + P_let_go, its upper end at most the sum of the two upper "
                  "ends (together at least 90 %): " + "; ".join(
                      f"{g['case']} {g['speed_kmh']:g} km/h <= {t['p_per_km_at_most']:.3g} (upper <= "
                      f"{t['upper_at_most']:.3g})" for g, t in touch) + "."]
    lines += _class_table(report)
    lines += realisation_table(report)
    lines += ["", "Least margin seen: over every run the group spent (1 nominal, 0 on the limit); how far an "
              "extrapolated estimate reaches beyond what the runs showed.", "",
              "Headroom (reported, not failures): worst margin over every run spent, and where.", "",
              "| case | speed [km/h] | criterion | limit | worst margin | station [m] | runs |", "|---|---|---|---|---|---|---|"]
    for g in report["groups"]:
        for name, h in g["headroom"].items():
            st = "—" if h["station"] is None else f"{h['station']:.1f}"
            lines.append(f"| {g['case']} | {g['speed_kmh']:g} | {name} | {h['threshold']:g} {h['unit']} | "
                         f"{h['worst_margin']:.3g} | {st} | {h['runs']} |")
    lines += ["", "Intervals: " + "; ".join(sorted({f"{e['method']}: {e['interval']}" for g in report["groups"]
                                                     for e in g["criteria"].values()})) + ".",
              "Per km: P_km = 1 - (1 - P_L)^(1/L) over the modelled length L (docs/reliability.md §2).", "",
              f"![P against threshold and the most likely failure geometry]({png})", ""]
    return "\n".join(lines)


def _class_table(report: dict) -> list:
    """The per-joint-class tails of the extremes estimates (extremes.classed_extremes), and which decides."""
    rows = [(g, name, e) for g in report["groups"] for name, e in g["criteria"].items() if e["extra"].get("classes")]
    if not rows:
        return []
    lines = ["", "Per-joint extremes by joint class (the alignment section a joint lies in; a class short of "
             "blocks is pooled with its neighbour, named a+b): P per joint with its 95 % interval, joints of the "
             "class per km, and the class's share of P per km; **bold** decides.", "",
             "| case | speed [km/h] | criterion | class | joints per km | blocks | P per joint | 95 % interval | "
             "P per km | least margin seen |", "|" + "---|" * 10]
    for g, name, e in rows:
        for k, c in e["extra"]["classes"].items():
            lo, hi = c["ci95_joint"]
            label = f"**{k}**" if k == e["extra"]["deciding_class"] else k
            lines.append(f"| {g['case']} | {g['speed_kmh']:g} | {name} | {label} | {c['joints_per_km']:.3g} | "
                         f"{c['blocks']} | {c['p_joint']:.3g} | [{lo:.3g}, {hi:.3g}] | {c['p_per_km']:.3g} | "
                         f"{1.0 - c['max_observed']:.3g} |")
    return lines


def plot(report: dict, path) -> Path:
    plt = pyplot()
    from .criteria import Criterion
    groups = report["groups"]
    fig, axes = plt.subplots(len(groups), 2, figsize=(11, 3.6 * len(groups)), squeeze=False, constrained_layout=True)
    for (ax, ax2), g in zip(axes, groups):
        for k, (name, e) in enumerate(g["criteria"].items()):
            curve = e["extra"].get("curve") or {}
            c = Criterion(name, e["kind"], e["threshold"], e["unit"], e["source"], params=e["params"])
            if curve.get("margin"):
                x = [c.threshold_at(q) / c.threshold for q in curve["margin"]]
                p = [per_km(min(max(v, 0.0), 1.0), e["length_km"]) for v in curve["p"]]
                p = np.where(np.asarray(p) > 0, p, np.nan)      # a log axis shows no zero
                ax.plot(x, p, "-", color=f"C{k}", label=f"{name} ({e['threshold']:g} {e['unit']})")
            lo, hi = e["ci95"]
            if e["p_per_km"] > 0:
                ax.errorbar([1.0], [e["p_per_km"]], yerr=[[e["p_per_km"] - lo], [hi - e["p_per_km"]]], color=f"C{k}",
                            fmt="o", capsize=3)
            else:                        # no failure seen: only the upper bound is a statement
                ax.plot([1.0], [hi], "v", color=f"C{k}", ms=8)
            ax.axhline(e["target"], color=f"C{k}", ls=":", lw=0.8)
        ax.set_yscale("log")
        ax.set_xlabel("threshold / specified threshold (o: estimate and interval, v: upper bound)")
        ax.set_ylabel("P per km-passage")
        ax.set_title(f"{g['case']} {g['speed_kmh']:g} km/h: P against threshold (dotted: target)", fontsize=9)
        ax.legend(fontsize=7)
        geo = g.get("geometry") or {}
        for k, (name, d) in enumerate(geo.get("defects", {}).items()):
            scale, unit = (1e3, "mrad") if name.startswith("kink") else (1e3, "mm")
            ax2.stem(d["station"], np.asarray(d["value"]) * scale, linefmt=f"C{k}-", markerfmt=f"C{k}o",
                     basefmt=" ", label=f"{name} [{unit}]")
        ax2.set_xlabel("station [m]")
        ax2.set_title(f"most likely failure geometry: {geo.get('source', 'none')}", fontsize=9)
        if geo.get("defects"):
            ax2.legend(fontsize=7)
    return save_figure(fig, path)


def write_report(report: dict, out_dir) -> dict:
    out_dir = Path(out_dir)
    report = json_safe(report)
    write_json(out_dir / "reliability.json", report, allow_nan=False)
    png = plot(report, out_dir / "reliability.png")
    write_text(out_dir / "reliability.md", markdown(report, png.name))
    return report
