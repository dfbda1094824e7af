"""Integrate a compiled model with CasADi's IDAS (SUNDIALS' variable-order BDF DAE solver).

Contract: ``simulate(model, t_end, dt_out, x0, p)`` integrates the semi-explicit index-1 DAE
x' = ode(t, x, z, p), 0 = alg(t, x, z, p) from consistent initial conditions (runner.initial) over
the grid t0, t0 + dt_out, ..., using the model's compiled residual and Jacobian. Integration runs in
chunks of output points so that progress can be reported, stop conditions checked and partial
results kept: a failing solver or a triggered stop condition ends the run with
``status = "failed: <reason>"`` and the data up to that point. Returns a ``Result``.
"""
from __future__ import annotations

import time

import casadi as ca
import numpy as np

from .initial import consistent_state
from .result import Result

# linear_solver: a sparse direct solver is essential: with a compiled DAE the default linear-solver
#   path made IDAS take ~40x more steps (error-test failures) on the double pendulum. "csparse"
#   (sparse LU): on paper case 2 irregular, 4 s, 0.402 s against 0.487 s with CasADi's sparse QR
#   ("qr") on the bogie model, 1.75 s against 2.01 s on the 4-bogie car. (When the car had 995
#   unknowns, the track values among them, csparse's factors filled in and qr was 4x faster; with
#   227 unknowns that is gone: case 1's clothoid, 6 s of car, 1.61 s csparse, 1.59 s qr.)
# suppress_algebraic: z = (accelerations, multipliers) follow from x (index 1), so they are left out
#   of the local error test; included, they caused bursts of ~20 000 error-test failures a second.
DEFAULTS = {"reltol": 1e-8, "abstol": 1e-10, "max_num_steps": 100000, "linear_solver": "csparse",
            "suppress_algebraic": True}


def _evaluate_outputs(model, t, x, z, p):
    """Every named output at each point (t[k], x[k], z[k]): {name: (n, rows) or (n, rows, cols)}.

    Through ``Function.buffer()``: the inputs and outputs are bound once to numpy memory and each
    point is one call into the library (~3 us on the bogie model; a plain Python call costs ~0.15 ms,
    most of it converting the ~37 000 parameters and the results between numpy and DM).
    """
    f, n = model.outputs, len(t)
    buf, call = f.buffer()
    tk, xk, zk = np.zeros(1), np.zeros(x.shape[1]), np.zeros(z.shape[1])
    pk = np.ascontiguousarray(p, dtype=float).ravel()
    for i, a in enumerate((tk, xk, zk, pk)):
        buf.set_arg(i, memoryview(a))
    nnz = [np.zeros(f.nnz_out(i)) for i in range(f.n_out())]
    for i, a in enumerate(nnz):
        buf.set_res(i, memoryview(a))
    rows = [np.empty((n, a.size)) for a in nnz]
    for k in range(n):
        tk[0] = t[k]
        xk[:] = x[k]
        zk[:] = z[k]
        call()
        for a, r in zip(nnz, rows):
            r[k] = a
    out = {}
    for i in range(f.n_out()):
        sp = f.sparsity_out(i)
        r, c = sp.shape
        dense = np.zeros((n, r * c))
        # CasADi stores nonzeros column by column: their positions in the column-major dense layout
        dense[:, np.asarray(sp.get_col(), dtype=int) * r + np.asarray(sp.row(), dtype=int)] = rows[i]
        arr = dense.reshape((n, c, r)).transpose(0, 2, 1)
        out[f.name_out(i)] = arr[:, :, 0] if c == 1 else arr
    return out


def simulate(model, t_end: float, dt_out: float, x0=None, p=None, *, t0: float = 0.0, options: dict | None = None,
             chunk: int = 200, progress=None, stop=None, z0=None) -> Result:
    """Integrate ``model`` from t0 to t_end with outputs every dt_out.

    progress(t_done, t_end) is called after each chunk; stop(t, outputs) may return
    (index, reason) to end the run at output index ``index`` of that chunk. z0 is a starting guess
    for the algebraic variables (made consistent by Newton steps).
    """
    if not (np.isfinite(t_end) and np.isfinite(dt_out) and dt_out > 0 and t_end > t0):
        raise ValueError(f"need t_end > t0 and dt_out > 0 (got t0={t0}, t_end={t_end}, dt_out={dt_out})")
    opts = dict(DEFAULTS, **(options or {}))
    p = model.parameters() if p is None else np.asarray(p, dtype=float)
    x0 = np.zeros(model.nx) if x0 is None else np.asarray(x0, dtype=float)
    grid = t0 + dt_out * np.arange(int(round((t_end - t0) / dt_out)) + 1)
    wall0 = time.perf_counter()
    x, z = consistent_state(model, t0, x0, p, z0)
    P = ca.DM(p)
    ts, xs, zs = [grid[:1]], [x[None, :]], [z[None, :]]
    outs = [_evaluate_outputs(model, grid[:1], x[None, :], z[None, :], p)]  # once per point: stop hook and result
    stats = {"n_steps": 0, "n_res_evals": 0, "n_jac_evals": 0, "chunks": 0}
    status = "ok"
    i = 0
    while i < len(grid) - 1:
        seg = grid[i:i + chunk + 1]
        # (x, z) are consistent (initial.py at the start, IDAS's own solution after), so IDACalcIC is
        # skipped and IDAS gets x' = ode(t, x, z): on stiff vehicle and rig models IDACalcIC failed
        # at random from already consistent starts (0 of 8 tiny perturbations passed, 8 of 8 without it)
        xdot = np.asarray(model.dae(t=seg[0], x=x, z=z, p=P, u=np.zeros(0))["ode"]).ravel()
        F = ca.integrator("sim", "idas", model.dae, float(seg[0]), seg[1:].tolist(),
                          dict(opts, calc_ic=False, init_xdot=xdot.tolist()))
        try:
            sol = F(x0=x, z0=z, p=P)
        except RuntimeError as err:
            status = f"failed: solver gave up after t = {seg[0]:.6g} s ({str(err).strip().splitlines()[-1][:200]})"
            break
        st = F.stats()
        for key, name in (("n_steps", "nsteps"), ("n_res_evals", "nfevals"), ("n_jac_evals", "n_call_jacF")):
            stats[key] += int(st.get(name, 0))
        stats["chunks"] += 1
        xc, zc = np.asarray(sol["xf"]).T, np.asarray(sol["zf"]).T
        oc = _evaluate_outputs(model, seg[1:], xc, zc, p)
        hit = stop(seg[1:], oc) if stop is not None else None
        if hit is not None:
            k, reason = hit
            ts.append(seg[1:k + 2]); xs.append(xc[:k + 1]); zs.append(zc[:k + 1])
            outs.append({name: v[:k + 1] for name, v in oc.items()})
            status = f"failed: {reason}"
            break
        ts.append(seg[1:]); xs.append(xc); zs.append(zc); outs.append(oc)
        x, z = xc[-1], zc[-1]
        i += len(seg) - 1
        if progress is not None:
            progress(float(seg[-1]), float(grid[-1]))
    t = np.concatenate(ts)
    X, Z = np.vstack(xs), np.vstack(zs)
    outputs = {name: np.concatenate([o[name] for o in outs]) for name in model.output_names}
    stats["wall_time_s"] = time.perf_counter() - wall0
    drift = float(np.max(np.abs(outputs["phi"]), initial=0.0)) if "phi" in outputs else 0.0
    norm = float(np.max(np.abs(outputs["norm"]), initial=0.0)) if "norm" in outputs else 0.0
    return Result(t, X, Z, model.x_names, model.z_names, outputs, stats, status, p, model.p_names,
                  drift, norm, dict(model.manifest.get("meta", {})))
