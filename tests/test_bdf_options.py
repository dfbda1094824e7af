"""IDAS's BDF order and Newton test in vehicle runs (vehicle/bdf_options.py, docs/theory.md §11.3).

Paper case 2 with irregularities, bogie, 2 s: the run's options carry max order 4 and Newton
coefficient 1.0; with them IDAS needs fewer residuals per step than with its own defaults (order 5,
0.33) on the same track (measured 1.71 against 2.41), so both values reach the integrator; and the
gaps of both runs are within 10 um / 3 (the default tolerance's budget, §11.2) of an independent
reference: a reltol 1e-8 run with IDAS's defaults.
"""
import numpy as np

from maglev_sym.runner import simulate
from maglev_sym.vehicle.bdf_options import BDF_OPTIONS
from maglev_sym.vehicle.config import load_config
from maglev_sym.vehicle.setup import prepare

from bench.common import CASE2, gaps

IDAS_DEFAULTS = {"max_multistep_order": 5, "nonlin_conv_coeff": 0.33}


def test_bdf_options_reach_idas_and_cut_the_newton_work_within_the_tolerance():
    cfg = load_config(str(CASE2), {"run.model": "bogie", "run.duration": 2.0})
    assert {k: cfg.integrator_options[k] for k in IDAS_DEFAULTS} == BDF_OPTIONS == {"max_multistep_order": 4,
                                                                                       "nonlin_conv_coeff": 1.0}
    sim = prepare(cfg, log=lambda *_: None)

    def run(options):
        res = simulate(sim.compiled, cfg.run.duration, cfg.run.dt, sim.x0, sim.p, z0=sim.z0, track=sim.track,
                       options=options)
        assert res.ok, res.status
        return res

    ours = run(cfg.integrator_options)
    idas = run(dict(cfg.integrator_options, **IDAS_DEFAULTS))
    ref = gaps(run(dict(cfg.integrator_options, **IDAS_DEFAULTS, reltol=1e-8, abstol=1e-10)))
    per_step = [r.stats["n_res_evals"] / r.stats["n_steps"] for r in (ours, idas)]
    assert per_step[0] < 0.8 * per_step[1], per_step
    for res in (ours, idas):
        assert np.abs(gaps(res) - ref).max() < 10e-6 / 3
