"""The guideway lookup T(s) of guideway/export.py re-written in numpy, reading the same P vector.

The vehicle DAE's only MX part is ``track(s, P)``: 32 values at a station s (r, A_t, dr/ds, dA_t/ds,
irregularities and their slopes) from spline coefficients and alignment joints held in P. The
lambdify baseline needs them without CasADi, so this evaluates the same formulas (export.py:
truncated-power heading/cant/grade, uniform cubic B-splines gathered from P) together with their
derivative in s (the ``track_slopes`` the DAE Jacobian uses), for several stations at once.
Checked against the model's own CasADi track functions by ``check`` (the bench prints the error).
"""
from __future__ import annotations

import numpy as np

from maglev_sym.guideway.export import POSITION_FIELDS, TrackExport
from maglev_sym.guideway.irregularity import RAIL_CHANNELS


class _BasisPoly(dict):
    """Power-basis coefficients (4 x 12) of the four B-spline weights, their d/ds and d2/ds2 for a
    spacing h: weights = [1, u, u^2, u^3] @ M (spline.basis, differentiated)."""

    def __missing__(self, h):
        A = np.array([[1, 4, 1, 0], [-3, 0, 3, 0], [3, -6, 3, 0], [-1, 3, -3, 1]], dtype=float) / 6  # rows: powers
        j = np.arange(4)[:, None]
        A1 = np.zeros((4, 4))
        A1[:3] = (j[1:] * A[1:])
        A2 = np.zeros((4, 4))
        A2[:3] = (j[1:] * A1[1:])
        self[h] = M = np.hstack([A, A1 / h, A2 / h ** 2])
        return M


_BASIS_POLY = _BasisPoly()


def _ramp(u, blend):
    """alignment.ramp and its first two derivatives in u (the smoothstep-blended max(u, 0))."""
    bl = max(blend, 1e-12)
    t = np.clip(u / bl + 0.5, 0.0, 1.0)
    inside = (u > -blend / 2) & (u < blend / 2)
    r = np.where(inside, bl * (t ** 3 - 0.5 * t ** 4), np.maximum(u, 0.0))
    r1 = np.where(inside, 3 * t ** 2 - 2 * t ** 3, (u > 0).astype(float))
    r2 = np.where(inside, (6 * t - 6 * t ** 2) / bl, 0.0)
    ri = np.where(inside, bl ** 2 * (t ** 4 / 4 - t ** 5 / 10), 0.5 * np.maximum(u, 0.0) ** 2 + blend ** 2 / 40 * (u > 0))
    return ri, r, r1, r2


def _rot(axis, a):
    """Elementary rotation (export.py's Rz, Ry, Rx) and its first two derivatives in the angle,
    each (n, 3, 3) for n angles."""
    c, s = np.cos(a), np.sin(a)
    n = len(a)
    R, D, DD = np.zeros((n, 3, 3)), np.zeros((n, 3, 3)), np.zeros((n, 3, 3))
    i, j = {"z": (0, 1), "y": (2, 0), "x": (1, 2)}[axis]   # the plane turned: R[i,i]=c, R[i,j]=-s, R[j,i]=s
    k = 3 - i - j
    R[:, k, k] = 1.0
    R[:, i, i] = R[:, j, j] = c
    R[:, i, j], R[:, j, i] = -s, s
    D[:, i, i] = D[:, j, j] = -s
    D[:, i, j], D[:, j, i] = -c, c
    DD[:, i, i] = DD[:, j, j] = -c
    DD[:, i, j], DD[:, j, i] = s, -s
    return R, D, DD


class TrackNumpy:
    """T(s) and dT/ds for an array of stations, from a model's whole parameter vector p."""

    def __init__(self, export: TrackExport, p: np.ndarray, base: int):
        self.ex = export
        P = np.asarray(p, dtype=float)[base:]
        self.P = P
        f = export.fields
        g = lambda n: P[f[n].slice]  # noqa: E731
        self.heading0, self.grade0 = P[f["heading0"].offset], P[f["grade0"].offset]
        self.blend = float(P[f["ramp_blend"].offset])
        self.js, self.dk, self.dc, self.dg = g("joint_s"), g("joint_dkappa"), g("joint_dcant"), g("joint_dgrade")
        self.pos = np.stack([g(n) for n in POSITION_FIELDS], -1)    # (n_coef, 3)
        self.irr = np.stack([g(n) for n in RAIL_CHANNELS], -1)      # (n_coef, 4)

    @staticmethod
    def _spline(s, grid, coef):
        """Values and first two s-derivatives of the spline channels at s: each (n, channels)."""
        x = (s - grid.s0) / grid.h
        i = np.clip(np.floor(x), 0, grid.n_coef - 4).astype(int)
        U = np.vander(x - i, 4, increasing=True)                      # (n, 4): 1, u, u^2, u^3
        W = (U @ _BASIS_POLY[grid.h]).reshape(len(s), 3, 4)          # weights of values, d/ds, d2/ds2
        C = coef[i[:, None] + np.arange(4)[None, :]]                  # (n, 4, channels)
        v = np.einsum("nak,nkc->anc", W, C)
        return v[0], v[1], v[2]

    def __call__(self, s):
        """(T, dT/ds), each (len(s), 32) in the DAE's order: r, vec(R), dr, vec(dR), irr, dirr."""
        s = np.atleast_1d(np.asarray(s, dtype=float))
        u = s[:, None] - self.js[None, :]
        up = np.maximum(u, 0.0)
        ri, rmp, rmp1, rmp2 = _ramp(u, self.blend)
        phi, phi1, phi2 = self.heading0 + (up ** 2 / 2) @ self.dk, up @ self.dk, (u > 0) @ self.dk
        beta, beta1, beta2 = rmp @ self.dc, rmp1 @ self.dc, rmp2 @ self.dc
        th, th1, th2 = -(self.grade0 + rmp @ self.dg), -(rmp1 @ self.dg), -(rmp2 @ self.dg)
        Rz, Dz, DDz = _rot("z", phi)
        Ry, Dy, DDy = _rot("y", th)
        Rx, Dx, DDx = _rot("x", beta)
        a1, b1, c1 = Dz * phi1[:, None, None], Dy * th1[:, None, None], Dx * beta1[:, None, None]
        a2 = DDz * (phi1 ** 2)[:, None, None] + Dz * phi2[:, None, None]
        b2 = DDy * (th1 ** 2)[:, None, None] + Dy * th2[:, None, None]
        c2 = DDx * (beta1 ** 2)[:, None, None] + Dx * beta2[:, None, None]
        R = Rz @ Ry @ Rx
        dR = a1 @ Ry @ Rx + Rz @ b1 @ Rx + Rz @ Ry @ c1
        ddR = a2 @ Ry @ Rx + Rz @ b2 @ Rx + Rz @ Ry @ c2 + 2 * (a1 @ b1 @ Rx + a1 @ Ry @ c1 + Rz @ b1 @ c1)
        r, dr, ddr = self._spline(s, self.ex.grid_a, self.pos)
        r[:, 2] += self.grade0 * s + ri @ self.dg
        dr[:, 2] += self.grade0 + rmp @ self.dg
        ddr[:, 2] += rmp1 @ self.dg
        f, df, ddf = self._spline(s, self.ex.grid_i, self.irr)
        vec = lambda M: np.swapaxes(M, -1, -2).reshape(len(s), 9)  # noqa: E731  column-major, as ca.vec
        T = np.hstack([r, vec(R), dr, vec(dR), f, df])
        dT = np.hstack([dr, vec(dR), ddr, vec(ddR), df, ddf])
        return T, dT


def check(track: TrackNumpy, T_fn, dT_fn, p, stations) -> float:
    """Max |difference| of values and slopes against the model's CasADi track functions."""
    T, dT = track(np.asarray(stations, dtype=float))
    err = 0.0
    for k, s in enumerate(stations):
        err = max(err, float(np.abs(np.asarray(T_fn(s, p)).ravel() - T[k]).max()),
                  float(np.abs(np.asarray(dT_fn(s, p)).ravel() - dT[k]).max()))
    return err
