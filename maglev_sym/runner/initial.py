"""Consistent initial conditions for the index-1 multibody DAE (formulation.py).

Positions are projected onto Phi(q, t0) = 0 by Gauss-Newton steps in the bodies' virtual
displacements (least-norm), velocities onto Phi_dot = D v + Phi_t = 0, Euler parameters are
normalised, and the algebraic variables solve alg(x, z) = 0 by Newton steps (one suffices where alg
is linear in z; a vehicle's stations make it nonlinear).
"""
from __future__ import annotations

import numpy as np
from scipy.sparse import csc_matrix
from scipy.sparse.linalg import spsolve

from ..multibody.state import body_rate_matrix


def _normalise(x, nb):
    for k in range(nb):
        x[7 * k + 3:7 * k + 7] /= np.linalg.norm(x[7 * k + 3:7 * k + 7])


def consistent_state(model, t0: float, x0, p, z0=None, tol: float = 1e-13, max_iter: int = 50):
    """Return (x, z) consistent with the constraints and the algebraic equations at t0."""
    x = np.array(x0, dtype=float)
    nb = len(model.manifest["meta"].get("bodies", []))
    _normalise(x, nb)
    z = np.zeros(model.nz) if z0 is None else np.array(z0, dtype=float)
    out = lambda: model.outputs(t=t0, x=x, z=z, p=p)  # noqa: E731
    if "phi" in model.output_names and model.manifest["outputs"]["phi"][0] > 0:
        for _ in range(max_iter):
            o = out()
            phi = np.asarray(o["phi"]).ravel()
            if np.max(np.abs(phi)) < tol:
                break
            dxi = -np.linalg.lstsq(np.asarray(o["D"]), phi, rcond=None)[0]
            for k in range(nb):
                x[7 * k:7 * k + 3] += dxi[6 * k:6 * k + 3]
                pk = x[7 * k + 3:7 * k + 7]
                x[7 * k + 3:7 * k + 7] = pk + np.asarray(body_rate_matrix(pk)).T @ dxi[6 * k + 3:6 * k + 6] / 2
            _normalise(x, nb)
        else:
            raise RuntimeError(f"initial positions: constraints not satisfied after {max_iter} iterations "
                               f"(max |Phi| = {np.max(np.abs(phi)):.3g}); are the joints assemblable?")
        o = out()
        D = np.asarray(o["D"])
        v = slice(7 * nb, 13 * nb)
        x[v] -= np.linalg.lstsq(D, np.asarray(o["phi_dot"]).ravel(), rcond=None)[0]
    # Newton on alg(x, z) = 0 (linear in z for the multibody part, nonlinear in the stations): stop
    # when the step no longer shrinks the residual; force rows in newtons bottom out near 1e-9 N,
    # so an absolute residual test alone would never stop
    prev = np.inf
    for _ in range(20):
        res = np.asarray(model.dae(t=t0, x=x, z=z, p=p, u=np.zeros(0))["alg"]).ravel()
        norm = np.max(np.abs(res), initial=0)
        if norm < 1e-12 * (1 + np.max(np.abs(z), initial=0)) or norm > 0.5 * prev:
            break
        prev = norm
        J = model.jac_dae(t=t0, x=x, z=z, p=p, u=np.zeros(0), out_ode=0, out_alg=0, out_quad=0, out_zero=0)
        z = z - spsolve(csc_matrix(J["jac_alg_z"].sparse()), res)
    return x, z
