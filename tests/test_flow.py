"""Flow components against published figures and closed forms."""

import math

import numpy as np
import pytest

from airtank.constants import DM3_S_BAR, RHO_ANR
from airtank.errors import InputError
from airtank.flow import iso6358
from airtank.flow.components import (
    ISO6358,
    Nozzle,
    Orifice,
    critical_ratio,
    nozzle_mass_flow,
    orifice_C,
    psi_max,
)
from airtank.flow.network import Parallel, Series, series_S_approx
from airtank.flow.spec import component


def anr_l_min(q):
    return q / RHO_ANR * 60000.0


def test_smc_vx_worked_example():
    # SMC catalogue: C = 2, b = 0.3, P1 = 0.4 MPa(g), P2 = 0.3 MPa(g), 20 °C (P + 0.1 MPa)
    v = ISO6358(2 * DM3_S_BAR, 0.3)
    assert anr_l_min(v.qm(5e5, 293.15, 0.0, 293.15)) == pytest.approx(600.0, rel=1e-12)
    q = anr_l_min(v.qm(5e5, 293.15, 4e5, 293.15))
    assert q == pytest.approx(600 * 0.70, rel=2e-3)  # catalogue factor 0.70 (2 digits)


def test_smc_temperature_correction():
    v = ISO6358(2 * DM3_S_BAR, 0.3)
    q40 = v.qm(5e5, 313.15, 0.0, 313.15)
    q20 = v.qm(5e5, 293.15, 0.0, 293.15)
    assert q40 / q20 == pytest.approx(math.sqrt(293.15 / 313.15), rel=1e-12)


def test_orifice_constants_review_eqs_50_52():
    assert psi_max(1.4) == pytest.approx(0.4842, abs=1e-4)
    assert critical_ratio(1.4) == pytest.approx(0.5283, abs=1e-4)
    # C = A Cd K with K ≈ 0.002 (review eq. 50)
    assert orifice_C(1e-3, 1.0) / (math.pi * 0.25e-6) == pytest.approx(1.99e-3, rel=2e-3)


def test_orifice_choked_flow_equals_nozzle():
    # ISO form with C from eq. 48 reproduces the isentropic choked nozzle (R_N = 288 vs 287.05)
    o = Orifice(3e-3, 0.84)
    q_iso = o.qm(8e5, 293.15, 1e5, 293.15)
    q_noz = nozzle_mass_flow(math.pi * 9e-6 / 4 * 0.84, 8e5, 293.15, 1e5, 1.4, 287.05)
    assert q_iso == pytest.approx(q_noz, rel=2e-3)
    n = Nozzle(3e-3, 0.84)
    assert n.qm(8e5, 293.15, 1e5, 293.15) == pytest.approx(q_noz, rel=1e-12)


def test_nozzle_subsonic_formula():
    r = 0.8
    q = nozzle_mass_flow(1e-6, 5e5, 300.0, r * 5e5, 1.4, 287.05)
    ref = 1e-6 * 5e5 * math.sqrt(2 * 1.4 / (0.4 * 287.05 * 300) * (r ** (2 / 1.4) - r ** (2.4 / 1.4)))
    assert q == pytest.approx(ref, rel=1e-12)


def test_phi_vectorised_and_laminar_band_continuous():
    r = np.linspace(0, 1, 1001)
    ph = iso6358.phi(r, 0.4, 0.5)
    sc = [iso6358.phi_scalar(x, 0.4, 0.5) for x in r]
    np.testing.assert_allclose(ph, sc, rtol=1e-14)
    assert ph[0] == 1.0 and ph[-1] == 0.0
    rl = 0.999
    below = iso6358.phi_scalar(rl - 1e-12, 0.4, 0.5)
    above = iso6358.phi_scalar(rl + 1e-12, 0.4, 0.5)
    assert above == pytest.approx(below, rel=1e-6)
    # linear in the band: halfway to r = 1 gives half the flow
    assert iso6358.phi_scalar(0.9995, 0.4, 0.5) == pytest.approx(0.5 * below, rel=1e-6)
    assert np.all(np.diff(ph) <= 1e-15)


def test_m_index_2013():
    v1 = ISO6358(1e-8, 0.3, m=0.5)
    v2 = ISO6358(1e-8, 0.3, m=0.8)
    # larger m: less subsonic flow at the same ratio
    assert v2.qm(5e5, 293.15, 4e5, 293.15) < v1.qm(5e5, 293.15, 4e5, 293.15)
    x = (0.8 - 0.3) / 0.7
    assert v2.qm(5e5, 293.15, 4e5, 293.15) == pytest.approx(v2.qm_max(5e5, 293.15) * (1 - x * x) ** 0.8)


def test_cracking_pressure_and_check_valve():
    v = ISO6358(1e-8, 0.3, dp_crack=0.5e5, reverse=False)
    assert v.qm(5e5, 293.15, 4.6e5, 293.15) == 0.0  # below cracking
    assert v.qm(5e5, 293.15, 1e5, 293.15) == pytest.approx(1e-8 * RHO_ANR * 4.5e5)
    assert v.qm(1e5, 293.15, 5e5, 293.15) == 0.0  # check valve blocks reverse


def test_reverse_flow_is_antisymmetric():
    v = ISO6358(1e-8, 0.3)
    assert v.qm(2e5, 293.15, 5e5, 293.15) == pytest.approx(-v.qm(5e5, 293.15, 2e5, 293.15))


def test_series_two_equal_elements():
    # first element subsonic, second choked: q = C p_i = C p1 φ(p_i/p1) -> x = φ(x)
    b = 0.3
    f = lambda x: x - math.sqrt(1 - ((x - b) / (1 - b)) ** 2)  # noqa: E731
    from scipy.optimize import brentq

    x = brentq(f, b, 1)
    s = Series([ISO6358(2e-8, b), ISO6358(2e-8, b)])
    assert s.qm_max(7e5, 293.15) == pytest.approx(2e-8 * RHO_ANR * 7e5 * x, rel=1e-6)
    eq = s.equivalent()
    assert eq.C == pytest.approx(2e-8 * x, rel=1e-6)
    # the fitted characteristic stays within 2 % of the computed one
    for r in (0.3, 0.6, 0.9):
        assert eq.qm(7e5, 293.15, r * 7e5, 293.15) == pytest.approx(s.qm(7e5, 293.15, r * 7e5, 293.15), rel=0.02, abs=1e-5)
    # the JIS closed approximation 1/S² = Σ 1/S_i² is only approximate
    assert series_S_approx([10.0, 10.0]) / 5 != pytest.approx(eq.C / 1e-8, rel=1e-3)


def test_parallel_adds():
    a, b = ISO6358(1e-8, 0.3), ISO6358(2e-8, 0.5)
    p = Parallel([a, b])
    assert p.qm(5e5, 293.15, 3e5, 293.15) == pytest.approx(a.qm(5e5, 293.15, 3e5, 293.15) + b.qm(5e5, 293.15, 3e5, 293.15))
    assert p.equivalent().C == pytest.approx(3e-8, rel=1e-9)


def test_series_reverse():
    s = Series([ISO6358(1e-8, 0.3), ISO6358(2e-8, 0.4)])
    fwd = s.qm(5e5, 293.15, 2e5, 293.15)
    rev = Series([ISO6358(2e-8, 0.4), ISO6358(1e-8, 0.3)]).qm(5e5, 293.15, 2e5, 293.15)
    assert s.qm(2e5, 293.15, 5e5, 293.15) == pytest.approx(-rev)
    assert fwd > 0


@pytest.mark.parametrize(
    ("spec", "C_dm3", "b"),
    [
        ("C=1.2 dm3/(s*bar), b=0.45", 1.2, 0.45),
        ("S=10 mm2", 2.0, 0.5),
        ("cv=1", 4.0, 0.3),
        ("kv=1, b=0.25", 4.78, 0.25),
        ("d=2 mm, cd=1", orifice_C(2e-3, 1.0) / 1e-8, 0.528),
        ("C=1.2e-8 m3/(s*Pa), b=0.2", 1.2, 0.2),
    ],
)
def test_spec_parsing(spec, C_dm3, b):
    c = component(spec)
    assert c.C / 1e-8 == pytest.approx(C_dm3, rel=1e-9)
    assert c.b == pytest.approx(b)


def test_spec_marks_approximations():
    assert "approximate" in component("cv=0.6").note
    assert "approximate" in component("kv=0.5").note


@pytest.mark.parametrize(
    ("spec", "match"),
    [
        ("C=1 dm3/(s*bar), b=1", r"outside \(0, 1\)"),
        ("C=1 dm3/(s*bar), b=-0.1", r"outside \(0, 1\)"),
        ("C=1 dm3/(s*bar)", "no b"),
        ("C=1 dm3/(s*bar), b=0.3, m=3", "outside"),
        ("d=3 mm", "discharge coefficient"),
        ("d=3 mm, cd=1.5", r"outside \(0, 1\]"),
        ("C=1 dm3/(s*bar), d=3 mm, cd=0.8, b=0.3", "exactly one"),
        ("foo=1", "unknown key"),
        ("", "missing component"),
        ("C=abc, b=0.3", "cannot read"),
        ("C=1 kg, b=0.3", "wrong dimension"),
        ("cv=-1", "positive"),
    ],
)
def test_spec_errors(spec, match):
    with pytest.raises(InputError, match=match) as ei:
        component(spec, "outlet")
    assert ei.value.param == "outlet"
