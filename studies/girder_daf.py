"""Dynamic amplification of the girder against speed: the bogie model crossing a smooth 125 m tangent
of five 25 m spans (5 + 5 modes, 1 % damping) from s = 5 m (issue 14; docs/girder.md §7).

DAF = peak midspan deflection of span 3 over its static deflection under the bogie at rest at its
midspan (the equilibrium start at speed 0, vehicle/girders.girder_equilibrium); peak gap deviation
from c0 once the vehicle is past 40 m (the smooth rigid guideway gives 0). The reference curve is
the undamped single moving force of docs/girder.md §4 (Frýba's series, 9 odd modes, with the free
vibration after the force has left the span), against alpha = pi V / (omega_1 L).

    .venv/bin/python studies/girder_daf.py [--png docs/img/girder_daf.png] [--speeds 10 30 60]
"""
from __future__ import annotations

import argparse
import math
import time

import numpy as np

from maglev_sym.girder import GirderSpec, family
from maglev_sym.girder.moving_force import single_force_daf
from maglev_sym.guideway.config import guideway_from_dict
from maglev_sym.vehicle.config import RunConfig
from maglev_sym.runner import simulate
from maglev_sym.vehicle.setup import prepare

SPAN = 25.0
GUIDEWAY = {"gauge": 1.85, "sections": [{"type": "tangent", "length": 5 * SPAN}],
            "girders": {"span": SPAN, "n_modes": 5}}
SPEEDS = (10.0, 20.0, 30.0, 45.0, 60.0, 75.0, 90.0, 110.0, 125.0, 150.0)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--png", default="docs/img/girder_daf.png")
    ap.add_argument("--speeds", type=float, nargs="*", default=SPEEDS)
    a = ap.parse_args(argv)
    g = guideway_from_dict(GUIDEWAY)
    rest = prepare(RunConfig.of(g, 0.0, start=2.5 * SPAN), log=lambda *_: None)
    o = rest.compiled.outputs(t=0.0, x=rest.x0, z=rest.z0, p=rest.p)
    # the model carries the spans from the one under the vehicle's start (GirderRoute.reached_from):
    # span 3 is output column 2 - first_span
    static = float(np.asarray(o["girder_vertical_deflection"]).ravel()[2 - rest.model.girders.first_span])
    if not static > 0:
        raise SystemExit(f"girder_daf: the static deflection of span 3 is {static!r} m, not positive")
    omega1 = float(family(GirderSpec(), "vertical").omega[0])
    print(f"static midspan deflection of span 3 under the bogie at rest: {static * 1e3:.5f} mm; f1 = "
          f"{omega1 / 2 / math.pi:.3f} Hz")
    rows = []
    for V in a.speeds:
        sim = prepare(RunConfig.of(g, V, start=5.0), log=lambda *_: None)
        t0 = time.process_time()
        res = simulate(sim.compiled, 100.0 / V, min(0.01, 0.1 / V), sim.x0, sim.p, z0=sim.z0)
        assert res.ok, res.status
        out = res.outputs
        alpha = math.pi * V / (omega1 * SPAN)
        past = out["magnet_station"].min(axis=1) > 40.0
        gap = np.abs(out["magnet_vertical"][past] - 0.008).max()
        daf = out["girder_vertical_deflection"][:, 2 - sim.model.girders.first_span].max() / static
        rows.append((V, alpha, daf, single_force_daf(alpha), gap))
        print(f"V = {V:6.1f} m/s  alpha = {alpha:.3f}  DAF = {daf:.3f}  (single force, undamped: "
              f"{rows[-1][3]:.3f})  peak gap deviation = {gap * 1e3:.3f} mm  [{time.process_time() - t0:.1f} s CPU]")
    plot(a.png, np.array(rows))
    print(f"wrote {a.png}")


def plot(path, rows):
    from maglev_sym.store.files import pyplot, save_figure
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    alphas = np.linspace(0.02, 1.1, 120)
    ax.plot(alphas, [single_force_daf(x) for x in alphas], "k--", lw=1, label="single force, undamped (Frýba)")
    ax.plot(rows[:, 1], rows[:, 2], "o-", label="bogie model, 1 % damping")
    ax.set_xlabel("speed parameter alpha = pi V / (omega_1 L)")
    ax.set_ylabel("DAF of midspan deflection (span 3)")
    ax2 = ax.twinx()
    ax2.plot(rows[:, 1], rows[:, 4] * 1e3, "s:", color="tab:red", label="peak gap deviation")
    ax2.set_ylabel("peak gap deviation [mm]", color="tab:red")
    top = ax.secondary_xaxis("top", functions=(lambda x: x * rows[0, 0] / rows[0, 1], lambda v: v * rows[0, 1] / rows[0, 0]))
    top.set_xlabel("V [m/s]")
    lines = ax.get_legend_handles_labels()
    lines2 = ax2.get_legend_handles_labels()
    ax.legend(lines[0] + lines2[0], lines[1] + lines2[1], fontsize=8, loc="upper left")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    save_figure(fig, path, dpi=80)       # atomic: a failed redraw keeps the committed figure


if __name__ == "__main__":
    main()
