"""Girder spans as Euler-Bernoulli beams in modal coordinates (maglev_sym/girder; issue 14 "Beam
alone" and "Bad input").

Independent references: the textbook closed forms of the simply supported beam, omega_n =
(n pi/L)^2 sqrt(EI/mu) and modal mass mu L/2 (written here, not taken from the derivation), the
torsion analogue (n pi/L) sqrt(GJ/I_p), and a numerical quadrature of the shapes (scipy) for the
modal mass and stiffness; the kernels against finite differences of their own shapes.
"""
import math

import numpy as np
import pytest
from scipy.integrate import quad

from maglev_sym.girder import GirderSpec, family, modal_kernel, station_kernel
from maglev_sym.validation import ConfigError

SPECS = [GirderSpec(), GirderSpec(span=32.0, EI_vertical=7.3e10, EI_lateral=2.1e11, mass_per_length=1.3e4,
                                  n_modes=6)]


@pytest.mark.parametrize("spec", SPECS)
@pytest.mark.parametrize("which", ["vertical", "lateral"])
def test_bending_frequencies_and_modal_masses_are_the_closed_forms(spec, which):
    modes = family(spec, which)
    EI = spec.EI_vertical if which == "vertical" else spec.EI_lateral
    n = np.arange(1, spec.n_modes + 1)
    expected = (n * math.pi / spec.span) ** 2 * math.sqrt(EI / spec.mass_per_length)
    assert modes.omega.shape == (spec.n_modes,)
    np.testing.assert_allclose(modes.omega, expected, rtol=1e-9, atol=0)
    np.testing.assert_allclose(modes.mass, spec.mass_per_length * spec.span / 2, rtol=1e-12)
    print(which, "f_n [Hz] =", np.round(modes.frequency, 4))


def test_torsion_mode_is_the_closed_form():
    spec = GirderSpec(torsion=True)
    t = family(spec, "torsion")
    expected = math.pi / spec.span * math.sqrt(spec.GJ / spec.polar_inertia_per_length)
    assert t.omega == pytest.approx([expected], rel=1e-9)
    assert family(GirderSpec(), "torsion").omega.size == 0


def test_modal_mass_and_stiffness_equal_quadrature_of_the_shapes():
    """M_n = mu int phi^2, K_n = EI int phi''^2 by adaptive quadrature of sin(n pi s/L)."""
    spec = GirderSpec(n_modes=4)
    m = family(spec, "vertical")
    L = spec.span
    for n in range(1, 5):
        k = n * math.pi / L
        M = spec.mass_per_length * quad(lambda s: math.sin(k * s) ** 2, 0, L, limit=200)[0]
        K = spec.EI_vertical * quad(lambda s: (k * k * math.sin(k * s)) ** 2, 0, L, limit=200)[0]
        assert m.mass[n - 1] == pytest.approx(M, rel=1e-10)
        assert m.stiffness[n - 1] == pytest.approx(K, rel=1e-10)


def test_modal_kernel_is_the_damped_modal_ode():
    spec = GirderSpec(n_modes=3)
    modes = family(spec, "vertical")
    q, qd, Q = np.array([1e-3, -2e-4, 5e-5]), np.array([0.01, 0.02, -0.03]), np.array([1e4, -3e3, 2e3])
    par = [spec.EI_vertical, spec.mass_per_length, spec.span, 0.03]
    got = np.asarray(modal_kernel(3)(q=q, q_dot=qd, Q=Q, par=par)["q_ddot"]).ravel()
    want = Q / modes.mass - 2 * 0.03 * modes.omega * qd - modes.omega**2 * q
    np.testing.assert_allclose(got, want, rtol=1e-12)


def test_station_kernel_rate_is_the_total_derivative_and_vanishes_off_the_span():
    """w_rate = dw/dt along s(t) = s + s_dot t: central difference of w in time (q moving with q_dot)."""
    k = station_kernel(3)
    L, s, sd = 25.0, 7.3, 30.0
    q, qd = np.array([2e-3, -1e-3, 4e-4]), np.array([0.05, -0.02, 0.01])
    w = lambda tt: float(k(s=s + sd * tt, s_dot=sd, q=q + qd * tt, q_dot=qd, F=0, span=L)["w"])  # noqa: E731
    out = k(s=s, s_dot=sd, q=q, q_dot=qd, F=2.0, span=L)
    h = 1e-6
    assert float(out["w_rate"]) == pytest.approx((w(h) - w(-h)) / (2 * h), rel=1e-7)
    np.testing.assert_allclose(np.asarray(out["Q"]).ravel(), 2.0 * np.sin(np.arange(1, 4) * math.pi * s / L), rtol=1e-12)
    for off in (-0.5, L + 0.5):
        o = k(s=off, s_dot=sd, q=q, q_dot=qd, F=2.0, span=L)
        assert float(o["w"]) == 0 and float(o["w_rate"]) == 0 and not np.any(np.asarray(o["Q"]))


@pytest.mark.parametrize("field, value", [
    ("EI_vertical", 0.0), ("EI_vertical", -1e10), ("EI_lateral", -5.0), ("GJ", 0.0),
    ("mass_per_length", 0.0), ("mass_per_length", -6e3), ("polar_inertia_per_length", 0.0),
    ("span", 0.0), ("span", -25.0), ("span", float("nan")), ("n_modes", 0), ("n_modes", 2.5),
    ("damping_ratio", -0.01), ("supports", "continuous"), ("supports", "elastic"), ("torsion", 1),
])
def test_bad_girder_input_is_a_one_line_error_naming_the_field(field, value):
    with pytest.raises(ConfigError) as err:
        GirderSpec.from_table({field: value})
    msg = str(err.value)
    assert msg.startswith(f"guideway.girders.{field}:") and "\n" not in msg
    with pytest.raises(ConfigError, match=f"^guideway.girders.{field}:"):
        GirderSpec(**{field: value})


def test_unknown_girder_key_is_named():
    with pytest.raises(ConfigError, match=r"^guideway.girders.EI_vert: unknown key; did you mean 'EI_vertical'"):
        GirderSpec.from_table({"EI_vert": 1e10})


def test_every_configured_field_reaches_the_modes():
    base = family(GirderSpec(), "vertical")
    for field, value in (("span", 30.0), ("EI_vertical", 3e10), ("mass_per_length", 7e3)):
        other = family(GirderSpec.from_table({field: value}), "vertical")
        assert not np.allclose(other.omega, base.omega), field
    assert family(GirderSpec.from_table({"n_modes": 5}), "vertical").omega.size == 5
    assert family(GirderSpec.from_table({"damping_ratio": 0.02}), "vertical").damping_ratio == 0.02
    assert family(GirderSpec.from_table({"EI_lateral": 5e10}), "lateral").omega[0] != family(GirderSpec(), "lateral").omega[0]


def test_rig_constructors_reject_bad_input():
    from maglev_sym.models.girder_rigs import MagnetGirderRig, MovingLoadRig
    with pytest.raises(ConfigError, match=r"^n_modes: must be an integer in \[1, 20\], got 0"):
        MovingLoadRig(0)
    with pytest.raises(ConfigError, match=r"^magnet_model: 'cubic' is not allowed"):
        MagnetGirderRig("cubic")


# -- static deflection and the two-span continuous unit -----------------------------------------

def _phi(supports, n, s, L):
    k = station_kernel(n, supports)
    return np.asarray(k(s=s, s_dot=0, q=np.zeros(n), q_dot=np.zeros(n), F=1.0, span=L)["phi"]).ravel()


def _static(spec, a, x, P):
    """Modal static deflection at x under P at a: sum phi_n(a) phi_n(x) P / K_n."""
    K = family(spec, "vertical").stiffness
    return float(np.sum(_phi(spec.supports, spec.n_modes, a, spec.span) * _phi(spec.supports, spec.n_modes, x, spec.span) * P / K))


def _simply_supported_deflection(P, a, x, L, EI):
    """Beam tables: point load P at a on a simply supported span, deflection at x."""
    b = L - a
    if x <= a:
        return P * b * x * (L * L - b * b - x * x) / (6 * EI * L)
    return P * a * (L - x) * (L * L - a * a - (L - x) ** 2) / (6 * EI * L)


def test_static_deflection_of_a_span_is_beam_theory():
    """Issue 14 "Static" for the span alone: P b x (L^2 - b^2 - x^2)/(6 EI L), within 1e-3 with 12 modes."""
    spec = GirderSpec(n_modes=12)
    P, L = 1.4e4, spec.span
    for a, x in ((12.5, 12.5), (8.0, 12.5), (8.0, 20.0), (3.0, 4.0)):
        ref = _simply_supported_deflection(P, a, x, L, spec.EI_vertical)
        assert _static(spec, a, x, P) == pytest.approx(ref, rel=1e-3)


def test_two_span_frequencies_are_the_simply_supported_and_pinned_clamped_ones():
    """Antisymmetric modes: (n pi/L)^2 sqrt(EI/mu); symmetric: (b/L)^2 sqrt(EI/mu), tan b = tanh b
    solved here by scipy (brentq), and Blevins' tabulated pinned-clamped values 3.92660231, 7.06858275."""
    from scipy.optimize import brentq
    spec = GirderSpec(supports="continuous_two_span", n_modes=6)
    b = [brentq(lambda x: math.tan(x) - math.tanh(x), (k + 0.2) * math.pi, (k + 0.45) * math.pi, xtol=1e-14)
         for k in (1, 2, 3)]
    assert b[:2] == pytest.approx([3.92660231, 7.06858275], abs=1e-8)
    lam = [math.pi, b[0], 2 * math.pi, b[1], 3 * math.pi, b[2]]
    expected = (np.array(lam) / spec.span) ** 2 * math.sqrt(spec.EI_vertical / spec.mass_per_length)
    np.testing.assert_allclose(family(spec, "vertical").omega, expected, rtol=1e-9)


def test_two_span_modes_are_orthogonal_with_their_modal_masses():
    """mu int_0^2L phi_i phi_j ds by quadrature of the station kernel's shapes = M_i delta_ij."""
    spec = GirderSpec(supports="continuous_two_span", n_modes=4)
    L, mu = spec.span, spec.mass_per_length
    M = family(spec, "vertical").mass
    grid = np.linspace(0, 2 * L, 4001)
    shapes = np.array([_phi(spec.supports, 4, s, L) for s in grid])
    from scipy.integrate import simpson
    gram = mu * simpson(shapes[:, :, None] * shapes[:, None, :], x=grid, axis=0)
    np.testing.assert_allclose(np.diag(gram), M, rtol=1e-8)
    off = gram - np.diag(np.diag(gram))
    assert np.abs(off).max() < 1e-8 * M.max()


def test_two_span_static_deflection_is_the_three_moment_solution():
    """Point load P at a in span 1: middle-support moment M_B = -P a (L^2 - a^2)/(4 L^2) (Clapeyron's
    three-moment equation); each span is then a simply supported span with M_B at its inner end."""
    spec = GirderSpec(supports="continuous_two_span", n_modes=16)
    P, L, EI = 1.4e4, spec.span, spec.EI_vertical
    for a in (12.5, 7.0):
        MB = P * a * (L * L - a * a) / (4 * L * L)            # hogging, magnitude
        for x in (5.0, a, 18.0, 30.0, 40.0):
            if x <= L:
                ref = _simply_supported_deflection(P, a, x, L, EI) - MB * x * (L * L - x * x) / (6 * EI * L)
            else:
                xi = 2 * L - x
                ref = -MB * xi * (L * L - xi * xi) / (6 * EI * L)
            assert _static(spec, a, x, P) == pytest.approx(ref, rel=2e-3, abs=1e-3 * P * L**3 / (48 * EI))


def test_torsion_is_refused_on_the_two_span_unit():
    with pytest.raises(ConfigError, match=r"^guideway.girders.torsion: .*simply_supported spans only"):
        GirderSpec.from_table({"supports": "continuous_two_span", "torsion": True})
