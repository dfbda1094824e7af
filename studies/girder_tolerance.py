"""Integration and modal-truncation errors of a paper case on the flexible girders (docs/girder.md §7,
Cost and accuracy).

The bogie model with irregularities over the whole case (studies/paper_case{1,2}{,_flexible}.toml).
Every run is compared with a tight reference: reltol 1e-9, abstol 1e-11, the run's max step.
- rigid: the default tolerance against its reference;
- flexible with n bending modes per family, for each n of --modes: the default tolerance against the
  reference of the same model (integration error), and that reference against the reference with
  the most modes (truncation error);
- the per-state abstol candidate, on the model with the most modes: every modal rate's abstol
  omega_n * abstol (IDAS's ``abstolv``; an error e of an oscillation at omega_n is a rate error
  omega_n e). Tried and not adopted (docs/girder.md §7).
Errors: the max over magnets and outputs of |gap - reference|, vertical and lateral; the max over spans
and outputs of |midspan deflection - reference|. Steps and CPU of one run (the cost ratio is
bench/girders.py's, from interleaved repeats).

    .venv/bin/python studies/girder_tolerance.py [--case 1] [--modes 1 2 3]     (case 1: ~2 min CPU)
"""
from __future__ import annotations

import argparse
import re
import time
from pathlib import Path

import numpy as np

from maglev_sym.girder import family
from maglev_sym.runner import simulate
from maglev_sym.vehicle.config import load_config
from maglev_sym.vehicle.setup import prepare

STUDIES = Path(__file__).resolve().parent
REFERENCE = {"reltol": 1e-9, "abstol": 1e-11}
MODAL_RATE = re.compile(r"^girder\[\d+\]\.(vertical|lateral)\.q_dot\[(\d+)\]$")


def _prepare(case: int, n_modes: int | None = None):
    over = {"run.model": "bogie", "run.irregularities": True}
    if n_modes is not None:
        over["guideway.girders.n_modes"] = n_modes
    cfg = load_config(f"{STUDIES}/paper_case{case}{'' if n_modes is None else '_flexible'}.toml", over)
    return cfg, prepare(cfg, log=lambda *_: None)


def _run(cfg, sim, **options):
    t0 = time.process_time()
    res = simulate(sim.compiled, cfg.run.duration, cfg.run.dt, sim.x0, sim.p, z0=sim.z0, track=sim.track,
                   options=dict(cfg.integrator_options, **options))
    if res.status != "ok":
        raise RuntimeError(res.status)
    return res, time.process_time() - t0


def errors(res, ref) -> dict:
    """m: max |difference| of the gaps (vertical, lateral) and of the midspan deflections, if any."""
    o, r = res.outputs, ref.outputs
    out = {f"gap {k}": float(np.abs(o[f"magnet_{k}"] - r[f"magnet_{k}"]).max()) for k in ("vertical", "lateral")}
    for fam in ("vertical", "lateral"):
        name = f"girder_{fam}_deflection"
        if name in o:
            out[f"midspan {fam}"] = float(np.abs(o[name] - r[name]).max())
    return out


def omega_weighted_abstol(sim, abstol: float) -> list[float]:
    """IDAS's abstolv (y = [x, z]): omega_n * abstol for each modal rate, abstol for every other entry."""
    cm, spec = sim.compiled, sim.model.girders.spec
    omega = {fam: family(spec, fam).omega for fam in ("vertical", "lateral")}
    v = np.full(cm.nx + cm.nz, abstol)
    for i, name in enumerate(cm.x_names):
        m = MODAL_RATE.match(name)
        if m:
            v[i] = abstol * omega[m.group(1)][int(m.group(2))]
    return v.tolist()


def _row(label, res, cpu, e):
    text = ", ".join(f"{k} {v * 1e6:.3g} um" for k, v in e.items())
    print(f"{label}: {res.stats['n_steps']} steps, {res.stats['n_jac_evals']} Jacobians, "
          f"{res.stats['n_error_test_fails']} error-test failures, {cpu:.2f} s CPU; {text}", flush=True)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", type=int, choices=(1, 2), default=1)
    ap.add_argument("--modes", type=int, nargs="+", default=[1, 2, 3])
    a = ap.parse_args(argv)
    cfg, sim = _prepare(a.case)
    ref, cpu = _run(cfg, sim, **REFERENCE)
    print(f"paper case {a.case}, reference reltol {REFERENCE['reltol']:g}, abstol {REFERENCE['abstol']:g}; "
          f"default reltol {cfg.run.reltol:g}, abstol {cfg.run.abstol:g}")
    res, cpu = _run(cfg, sim)
    _row("rigid, default against its reference", res, cpu, errors(res, ref))
    refs = {}
    for n in sorted(a.modes):
        cfg, sim = _prepare(a.case, n)
        refs[n], ref_cpu = _run(cfg, sim, **REFERENCE)
        res, cpu = _run(cfg, sim)
        _row(f"{n} modes, default against its reference", res, cpu, errors(res, refs[n]))
    top = max(refs)
    for n in sorted(refs)[:-1]:
        print(f"{n} modes, reference against the {top}-mode reference (truncation): "
              + ", ".join(f"{k} {v * 1e6:.3g} um" for k, v in errors(refs[n], refs[top]).items()))
    res, cpu = _run(cfg, sim, abstolv=omega_weighted_abstol(sim, cfg.run.abstol))
    _row(f"{top} modes, modal rates' abstol omega_n abstol, against its reference", res, cpu, errors(res, refs[top]))


if __name__ == "__main__":
    main()
