"""The as-built guideway drawn from its supports (maglev_sym/guideway/asbuilt; docs/guideway_model.md)."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from maglev_sym.guideway.asbuilt.design import Joints, Supports
from maglev_sym.guideway.asbuilt.model import AsBuiltModel
from maglev_sym.guideway.asbuilt.scatter import NONE, Scatter
from maglev_sym.guideway.asbuilt.schema import asbuilt_from_dict, load_asbuilt
from maglev_sym.validation import ConfigError

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "studies" / "paper_guideway_asbuilt.toml"


@pytest.fixture(scope="module")
def paper():
    return load_asbuilt(PAPER)


def structure_only(spec, **kw):
    """The spec without roughness and periodic lines (the girders and supports alone)."""
    return dataclasses.replace(spec, roughness={}, periodic=(), **kw)


def test_cross_level_jump_at_joints_within_twice_the_step(paper):
    """Over 10 km of the paper spec: each girder's cross-level line, extrapolated to the joint from
    both sides (independent of how the model builds it), jumps by at most 2 x the per-rail step
    tolerance, and the largest jump uses most of that bound (the ends do vary)."""
    spec, _ = paper
    m = AsBuiltModel(structure_only(spec), 10000.0)
    a = m.draw(3)
    c = a.components("structure")["cross_level"]
    h, d = a.h, spec.transition
    jumps = []
    for sj in a.joints[1:-1]:
        i = int(round(sj / h))
        k1, k2 = int(round(d / h)) + 1, int(round(d / h)) + 9
        after = c[i + k1] + (c[i + k1] - c[i + k2]) * k1 / (k2 - k1)
        before = c[i - k1] + (c[i - k1] - c[i - k2]) * k1 / (k2 - k1)
        jumps.append(after - before)
    jumps = np.abs(jumps)
    tol = spec.joints.step.value
    assert jumps.max() <= 2 * tol * (1 + 1e-6)
    assert jumps.max() > 1.2 * tol


def test_twist_only_from_supports_and_steps(paper):
    """With no vertical support error and no step, the girders' camber scatter, the residual sag and
    the day bow (all common to both rails) leave the cross-level and twist exactly zero; with support
    errors only, the cross-level on each girder is the straight line between its two supports'
    cross-levels (second differences vanish away from the joints)."""
    spec, _ = paper
    flat = structure_only(spec, supports=dataclasses.replace(spec.supports, vertical=NONE),
                          joints=dataclasses.replace(spec.joints, step=NONE))
    c = AsBuiltModel(flat, 2000.0, "day").draw(1).components("structure")
    assert np.nanmax(np.abs(c["cross_level"])) < 1e-15 and np.nanmax(np.abs(c["twist"])) < 1e-15
    sup = structure_only(spec, joints=Joints())
    a = AsBuiltModel(sup, 2000.0, "day").draw(1)
    cl = a.components("structure")["cross_level"]
    d2 = np.abs(np.diff(cl, 2))
    near = np.min(np.abs(a.s[1:-1, None] - a.joints[None, :]), axis=1) <= spec.transition
    assert d2[~near].max() < 1e-12 and d2[near].max() > 1e-7
    assert np.nanstd(a.components("structure")["twist"]) > 1e-4


def test_day_bows_every_span_the_same(paper):
    """Under 'day' against 'none' with the same inputs, every span's profile rises by the same
    midspan bow alpha dT L^2 / (8 h) = 1e-5 x 10 x 25^2 / (8 x 1.5) = 5.208 mm (hand value), upward;
    under 'night' (dT = -5 K) by -2.604 mm; the spans' own camber scatter moves each span's midspan
    height by its scatter, not the difference. Tolerance 1 um: the step-smoothing kernel lowers a
    parabola's vertex by its curvature x the kernel's variance / 2, 0.3 um here."""
    spec, _ = paper
    st = structure_only(spec)
    u = np.random.default_rng(5).standard_normal(AsBuiltModel(st, 1000.0).n_inputs)
    mid = lambda m: m.realise(u).components("structure")["profile"][np.round((m.joints[:-1] + 12.5) / m.h).astype(int)[:-1]]  # noqa: E731
    none, day, night = (mid(AsBuiltModel(st, 1000.0, sc)) for sc in ("none", "day", "night"))
    assert np.allclose(day - none, 5.2083333e-3, rtol=0, atol=1e-6)
    assert np.allclose(night - none, -2.6041667e-3, rtol=0, atol=1e-6)
    assert np.std(none) > 3e-4           # the scatter is there: spans differ from each other


def test_component_psd_matches_spec_in_octave_bands(paper):
    """Each component's band r.m.s. from 4 drawn 10 km guideways, by scipy.signal.welch, within 10 %
    of the specified PSD's in every octave band 1-100 m. Reference: the roughness PSD within its band
    plus the structure's spectrum from the tolerances (spectra.py: pulse trains, Fourier analysis; an
    independent derivation from the model's time-domain construction). Design camber and periodic
    lines (deterministic lines, not densities) are taken out."""
    from scipy.signal import welch

    from maglev_sym.guideway.asbuilt.spectra import specified_psd
    spec, _ = paper
    sp = dataclasses.replace(spec, periodic=(), girder=dataclasses.replace(spec.girder, camber=0.0))
    m = AsBuiltModel(sp, 10000.0)
    P = {}
    for seed in range(4):
        for c, x in m.draw(seed).components().items():
            if c != "twist":
                f, p = welch(x - x.mean(), fs=1 / m.h, nperseg=16384)
                P[c] = P.get(c, 0) + p / 4
    df = f[1] - f[0]
    for c, p in P.items():
        for lam in (1, 2, 4, 8, 16, 32, 64):
            lo, hi = 1 / min(2 * lam, 100), 1 / lam
            ff = np.linspace(lo, hi, 4001)
            ref = np.trapezoid(specified_psd(sp, c, ff, m.h / m.refine), ff)
            est = p[(f >= lo) & (f < hi)].sum() * df
            assert abs(np.sqrt(est / ref) - 1) < 0.10, (c, lam, np.sqrt(est / ref))


def test_inputs_are_standard_normals_named_and_gaussian_parts_linear(paper):
    """u drives everything: names say what each input is; the roughness is linear in its inputs
    (Gaussian in u); a uniform tolerance stays inside +-tol even at u = +-40."""
    spec, _ = paper
    m = AsBuiltModel(spec, 500.0)
    names = [m.names(i) for i in range(m.n_inputs)]
    assert names[0].startswith("supports.vertical[support s=0") and "left" in names[0]
    assert any(n.startswith("roughness.cross_level[b, Omega=") for n in names)
    assert len(set(names)) == m.n_inputs
    r = dataclasses.replace(spec, supports=Supports(), joints=Joints(), periodic=(),
                            girder=dataclasses.replace(spec.girder, camber=0.0, camber_scatter=NONE))
    mr = AsBuiltModel(r, 500.0)
    u = np.random.default_rng(0).standard_normal(mr.n_inputs)
    z1, z2 = mr.realise(u).rail("left", "vertical"), mr.realise(2.5 * u).rail("left", "vertical")
    assert np.allclose(z2, 2.5 * z1, rtol=0, atol=1e-15)
    big = np.full(m.n_inputs, 40.0)
    s = structure_only(spec, girder=dataclasses.replace(spec.girder, camber=0.0, camber_scatter=NONE),
                       joints=Joints())
    zs = AsBuiltModel(s, 500.0).realise(big[:AsBuiltModel(s, 500.0).n_inputs]).rail("left", "vertical")
    assert np.abs(zs).max() <= spec.supports.vertical.value * (1 + 1e-12)


def test_profiles_interface_and_measured_files(paper, tmp_path):
    """The realised rails as Profiles (spline through the samples) and as the per-rail CSVs that a
    run override guideway.irregularities = files.measured_table(...) reads (guideway/config.py's
    [[measured]]): values equal at the stations, and the slope agrees with a central finite
    difference of the samples."""
    from maglev_sym.guideway.asbuilt.files import measured_table
    from maglev_sym.guideway.config import guideway_from_dict
    from maglev_sym.vehicle.config import apply_overrides
    spec, _ = paper
    a = AsBuiltModel(spec, 300.0).draw(2)
    prof = a.profiles()
    s = a.s[200:-200:7]
    assert np.allclose(prof["fz_left"].evaluate(s), a.rail("left", "vertical")[200:-200:7], atol=1e-12)
    fd = np.gradient(a.rail("right", "lateral"), a.h)[200:-200:7]
    away = np.min(np.abs(s[:, None] - a.joints[None, :]), axis=1) > spec.transition   # the FD is O(h^2 f''')
    assert np.allclose(prof["fy_right"].evaluate(s, der=1)[away], fd[away], rtol=0, atol=2e-4)
    table = measured_table(tmp_path / "g", a)
    doc = apply_overrides({"guideway": {"gauge": 1.85, "sections": [{"type": "tangent", "length": 300.0}]}},
                          {"guideway.irregularities": table})
    g = guideway_from_dict(doc["guideway"])
    f = g.irregularity(s)
    assert np.allclose(f[:, 1], a.rail("left", "vertical")[200:-200:7], atol=1e-8)
    assert np.allclose(f[:, 2], a.rail("right", "lateral")[200:-200:7], atol=1e-8)


def test_pulse_powers_are_the_transforms_of_the_pulses():
    """spectra._pulse_powers (Gauss-Legendre, one phase matrix for the shapes) against scipy's
    quad with its cosine and sine weights, |F(n)|^2 of the falling and rising ramps and the camber
    parabola on a 25 m span, from 0.01 to 2 cycles/m."""
    from scipy.integrate import quad

    from maglev_sym.guideway.asbuilt.spectra import _pulse_powers
    L, n = 25.0, np.geomspace(0.01, 2.0, 7)
    shapes = (lambda t: 1 - t, lambda t: t, lambda t: 4 * t * (1 - t))
    for shape, got in zip(shapes, _pulse_powers(L, n, *shapes)):
        for nk, g in zip(n, got):
            re, im = (quad(lambda x: shape(x / L), 0.0, L, weight=w, wvar=2 * np.pi * nk, epsabs=1e-15, epsrel=1e-11)[0]
                      for w in ("cos", "sin"))
            assert g == pytest.approx(re * re + im * im, rel=1e-9)

def test_drawn_csvs_are_savetxts_bytes(paper, tmp_path):
    """files.py formats a drawn guideway's CSVs in one piece; the reference is np.savetxt with the
    same header, delimiter and "%.9g", byte for byte (a drawn guideway, and extremes of the format)."""
    from maglev_sym.guideway.asbuilt.files import SURVEY_COLUMNS, _write_csv, measured_files, write_survey_csv
    a = AsBuiltModel(paper[0], 120.0).draw(3)
    odd = [np.array([0.0, -0.0, 1e-300, 1.5e12, 2.0**-1074]), np.array([np.pi, -np.e, 1 / 3, 1e-9, -7.0])]
    cases = [(p, "s,value", [a.s, a.rail(r, d)]) for p, r, d in measured_files(tmp_path / "g", a)]
    write_survey_csv(tmp_path / "survey.csv", a)
    cases.append((tmp_path / "survey.csv", ",".join(SURVEY_COLUMNS),
                  [a.s] + [a.rail(r, d) for d, r in (("vertical", "left"), ("vertical", "right"),
                                                     ("lateral", "left"), ("lateral", "right"))]))
    _write_csv(tmp_path / "odd.csv", "h,x", odd)
    cases.append((tmp_path / "odd.csv", "h,x", odd))
    for path, header, cols in cases:
        np.savetxt(tmp_path / "ref.csv", np.column_stack(cols), delimiter=",", header=header, comments="", fmt="%.9g")
        assert path.read_bytes() == (tmp_path / "ref.csv").read_bytes(), path.name


def test_schema_errors_and_double_count_warning():
    """Bad input names its field and range; a cross-level spectrum beyond the span with a support
    cross-level tolerance is flagged, naming both."""
    with pytest.raises(ConfigError, match=r"asbuilt.supports.vertical.uniform: 0.2 is out of range; allowed range \[0, 0.05\] m"):
        asbuilt_from_dict({"supports": {"vertical": {"uniform": 0.2}}})
    with pytest.raises(ConfigError, match=r"asbuilt.joints.step: give exactly one"):
        asbuilt_from_dict({"joints": {"step": {"uniform": 0.001, "normal": 0.001}}})
    with pytest.raises(ConfigError, match=r"asbuilt.roughness.gauge.coefficients"):
        asbuilt_from_dict({"roughness": {"gauge": {"psd": "seven_parameter"}}})
    with pytest.raises(ConfigError, match=r"asbuilt.periodic\[0\].direction"):
        asbuilt_from_dict({"periodic": [{"wavelength": 1.2, "amplitude": 1e-4, "direction": "up"}]})
    s = asbuilt_from_dict({"supports": {"vertical": {"uniform": 0.001}},
                           "roughness": {"cross_level": {"psd": "fra", "A": 2.4e-7, "wavelength_max": 100.0}}})
    assert len(s.warnings) == 1
    assert "asbuilt.roughness.cross_level" in s.warnings[0] and "asbuilt.supports.vertical" in s.warnings[0]
    ok = asbuilt_from_dict({"supports": {"vertical": {"uniform": 0.001}},
                            "roughness": {"cross_level": {"psd": "fra", "A": 2.4e-7}}})
    assert ok.warnings == () and ok.roughness["cross_level"].wavelength_max == 25.0


def test_configured_values_reach_the_geometry(paper):
    """Each tolerance changes the drawn rails when changed (same u)."""
    spec, _ = paper
    base = AsBuiltModel(spec, 300.0)
    u = np.random.default_rng(1).standard_normal(base.n_inputs)
    z0 = base.realise(u).rail("left", "vertical")
    y0 = base.realise(u).rail("left", "lateral")
    right = lambda sp: AsBuiltModel(sp, 300.0).realise(u).rail("right", "vertical")  # noqa: E731
    corr = dataclasses.replace(spec, supports=dataclasses.replace(spec.supports, correlation_vertical=0.9))
    assert np.abs(right(corr) - right(spec)).max() > 1e-5       # the left rail's errors are u_L alone
    for changed in (dataclasses.replace(spec, joints=Joints(Scatter("uniform", 0.002), spec.joints.offset)),
                    dataclasses.replace(spec, girder=dataclasses.replace(spec.girder, depth=2.0)),
                    dataclasses.replace(spec, transition=1.0)):
        assert np.abs(AsBuiltModel(changed, 300.0, "day").realise(u).rail("left", "vertical")
                      - AsBuiltModel(spec, 300.0, "day").realise(u).rail("left", "vertical")).max() > 1e-6
    lat = dataclasses.replace(spec, joints=Joints(spec.joints.step, Scatter("normal", 0.001)))
    assert np.abs(AsBuiltModel(lat, 300.0).realise(u).rail("left", "lateral") - y0).max() > 1e-6
    assert np.abs(z0 - AsBuiltModel(spec, 300.0, 3.0).realise(u).rail("left", "vertical")).max() > 1e-4


def _paper_table():
    import tomllib
    return tomllib.loads(PAPER.read_text())["asbuilt"]


@pytest.mark.parametrize("key, value, case, service", [
    ("span", 30.0, "none", None), ("first_support", 5.0, "none", None), ("base_length", 3.0, "none", None),
    ("supports.lateral", {"normal": 0.002}, "none", None), ("supports.correlation_lateral", -0.5, "none", None),
    ("supports.vertical", {"normal": 0.002}, "none", None),
    ("girder.camber", 0.001, "none", None), ("girder.camber_scatter", {"uniform": 0.002}, "none", None),
    ("girder.alpha", 1.2e-5, "day", None), ("thermal.day", 15.0, "day", None),
    ("roughness.profile.A", 5e-6, "none", None), ("roughness.gauge.wavelength_min", 1.0, "none", None),
    ("roughness.alignment.wavelength_max", 20.0, "none", None),
    ("periodic.0.amplitude", 0.001, "none", None), ("periodic.2.wavelength", 6.5, "none", None),
    ("periodic.1.rails", "common", "none", None), ("periodic.0.direction", "lateral", "none", None),
    ("service.settled.settlement_mean", 0.004, "none", "settled"),
    ("service.settled.settlement", {"normal": 0.003}, "none", "settled"),
    ("service.settled.creep_camber", 0.003, "none", "settled")])
def test_every_spec_key_reaches_the_drawn_rails(key, value, case, service):
    """Each [asbuilt] key, changed in the TOML table, changes the drawn rails or their twist."""
    import copy
    base = _paper_table()
    changed = copy.deepcopy(base)
    node, parts = changed, key.split(".")
    for p in parts[:-1]:
        node = node[int(p)] if p.isdigit() else node[p]
    node[parts[-1]] = value

    def drawn(d):
        a = AsBuiltModel(asbuilt_from_dict(d), 400.0, case, service).draw(4)
        return np.concatenate([a.rail(r, x) for r in ("left", "right") for x in ("vertical", "lateral")]
                              + [np.nan_to_num(a.components()["twist"])])
    assert np.abs(drawn(changed) - drawn(base)).max() > 1e-6


def test_named_load_states():
    """A state named in [asbuilt.thermal] is a load case of its own (bow alpha dT L^2/(8 h) by hand:
    1e-5 x 20 x 625 / 12 = 10.42 mm); an unknown one is refused naming the states."""
    spec = asbuilt_from_dict({"thermal": {"hot": 20.0}})
    assert AsBuiltModel(spec, 100.0, "hot").describe()["thermal_bow"] == pytest.approx(1.0416667e-2)
    with pytest.raises(ValueError, match="none, day, night, hot"):
        AsBuiltModel(spec, 100.0, "noon")


def test_seven_parameter_form():
    """S_n(f) = A (f^2 + B f + C) / (f^4 + D f^3 + E f^2 + F f + G) per cycle; its Omega form's band
    integral (PSD.integral, Gauss-Legendre per bin) equals scipy.integrate.quad of the formula written
    here over the same band in cycle/m; coefficients giving S <= 0 are refused."""
    from scipy.integrate import quad

    from maglev_sym.guideway.psd import SevenParameterPSD
    c = (2e-7, 0.3, 0.02, 1.5, 0.8, 0.05, 1e-4)
    psd = SevenParameterPSD(*c)
    A, B, C, D, E, F, G = c
    formula = lambda f: A * (f * f + B * f + C) / (f**4 + D * f**3 + E * f * f + F * f + G)  # noqa: E731
    ref, _ = quad(formula, 1 / 25, 1 / 0.5, limit=200)
    edges = np.linspace(2 * np.pi / 25, 2 * np.pi / 0.5, 301)
    assert psd.integral(edges[:-1], edges[1:]).sum() == pytest.approx(ref, rel=1e-9)
    assert psd.per_cycle(0.3) == pytest.approx(formula(0.3), rel=1e-14)
    with pytest.raises(ConfigError, match="asbuilt.roughness.profile.coefficients: the 7 coefficients give S <= 0"):
        asbuilt_from_dict({"roughness": {"profile": {"psd": "seven_parameter", "coefficients": [1, -5, 1, 1, 1, 1, 1]}}})
