"""The PSD each component of the as-built guideway is specified to have (docs/guideway_model.md §5):
its roughness PSD within its band plus the spectra of the structure, from the tolerances alone.

Every structural part is a train of independent pulses, one per support or girder at spacing L,
so its one-sided PSD per cycle is 2 var |F(n)|^2 / L, F the Fourier transform of the pulse:
  supports     x_j times the hat (1 - |x| / L), |x| < L:  |F|^2 = L^2 sinc^4(n L)
  girder ends  e_0 (1 - xi) + e_1 xi on [0, L] (independent ends): |F_0|^2 + |F_1|^2
  camber       c 4 xi (1 - xi) on [0, L]
times |K(n)|^2 of the step smoothing kernel (girders.smoothed). The variance a component gets from
the two rails' values: (v_L + v_R)/2 has var (1 + r)/2, v_L - v_R has 2 var (1 - r), r the Pearson
correlation of the rails' errors (scatter.Scatter.pearson). Periodic lines are lines, not densities:
left out. Deterministic camber (design value, thermal bow) gives lines at k / L: left out too.
"""
from __future__ import annotations

import numpy as np

from ..defects import kernel
from .design import AsBuiltSpec, Joints

_COMMON = {"profile": True, "alignment": True, "cross_level": False, "gauge": False}
_DIRECTION = {"profile": "vertical", "cross_level": "vertical", "alignment": "lateral", "gauge": "lateral"}


#: 400-point Gauss-Legendre on [-1, 1]: computing them costs as much as the quadrature itself
_GL_X, _GL_W = np.polynomial.legendre.leggauss(400)


def _pulse_powers(L: float, n: np.ndarray, *shapes) -> list:
    """|integral_0^L shape(x / L) exp(-2 pi i n x) dx|^2 of each shape, by Gauss-Legendre (one phase
    matrix for all of them: it is most of the cost)."""
    xi, w = (_GL_X + 1) / 2, _GL_W / 2 * L
    ph = np.exp(-2j * np.pi * np.outer(n, xi * L))
    return [np.abs(ph @ (w * shape(xi))) ** 2 for shape in shapes]


def _combined(var: float, r: float, component: str) -> float:
    return var * (1 + r) / 2 if _COMMON[component] else 2 * var * (1 - r)


def structure_psd(spec: AsBuiltSpec, component: str, n: np.ndarray, h: float) -> np.ndarray:
    """One-sided PSD per cycle [m^2/(cycle/m)] of the structure's part of ``component`` at n [cycle/m];
    h is the spacing the smoothing kernel was applied on (AsBuiltModel: h / refine)."""
    n = np.asarray(n, dtype=float)
    L, d = spec.span, _DIRECTION[component]
    sup = getattr(spec.supports, d)
    r = sup.pearson(getattr(spec.supports, f"correlation_{d}"))
    end = Joints.end(spec.joints.step if d == "vertical" else spec.joints.offset)
    out = _combined(sup.variance, r, component) * L**2 * np.sinc(n * L) ** 4
    falling, rising, camber = _pulse_powers(L, n, lambda t: 1 - t, lambda t: t, lambda t: 4 * t * (1 - t))
    out = out + _combined(end.variance, 0.0, component) * (falling + rising)
    if component == "profile":
        out = out + spec.girder.camber_scatter.variance * camber
    k = kernel(spec.transition, h)
    m = np.arange(k.size) - k.size // 2
    K = np.abs(np.exp(-2j * np.pi * np.outer(n, m * h)) @ k) ** 2
    return 2 * out / L * K


def specified_psd(spec: AsBuiltSpec, component: str, n: np.ndarray, h: float) -> np.ndarray:
    """Roughness (within its band) plus structure: what the drawn component's PSD should be."""
    n = np.asarray(n, dtype=float)
    out = structure_psd(spec, component, n, h)
    r = spec.roughness.get(component)
    if r is not None:
        inside = (n >= 1 / r.wavelength_max) & (n <= 1 / r.wavelength_min)
        out = out + np.where(inside, r.psd.per_cycle(np.where(inside, n, 1.0)), 0.0)
    return out
