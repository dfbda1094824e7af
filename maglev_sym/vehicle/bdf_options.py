"""IDAS's BDF order and Newton test in a vehicle run (docs/theory.md §11.3).

The model reads the track through cubic splines (guideway/export.py, 0.125 m knots), whose third
derivative jumps at every knot; at 80 km/h a knot passes every 5.6 ms, every 1-5 steps. A BDF of
order 5 predicts each step from its last six points, across several knots, and IDAS's default
Newton test (coefficient 0.33) then needs about 2.4 residuals per step; order at most 4 and
coefficient 1.0 need 1.2-1.8 on about the same steps (paper case 2, bogie and car). Both are
IDAS's own options; the gap error stays within the tolerance's budget (§11.2 criteria), and the
work-precision curve moves down (§11.3 table). Smooth models (the rigs) keep IDAS's defaults:
there order 5 is the cheaper one (the double pendulum took 1.7x the steps at order 4).
"""
from __future__ import annotations

MAX_ORDER = 4               # IDAS default 5
NONLIN_CONV_COEFF = 1.0     # IDAS default 0.33: the Newton iteration stops below this x the error-test norm

BDF_OPTIONS = {"max_multistep_order": MAX_ORDER, "nonlin_conv_coeff": NONLIN_CONV_COEFF}
