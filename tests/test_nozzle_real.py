"""The real-gas isentropic nozzle (issue 14, item 4): ``airtank.flow.isentropic`` and
``Nozzle`` with a real-gas backend.

The reference is outside the code under test: CoolProp's own isentropic states, h(p, s₁)
and ρ(p, s₁) from its (p, s) flash (``AbstractState.update(PSmass_INPUTS, p, s1)``), on a
grid of throat pressures whose largest G = ρ√(2(h₁ − h)) is refined by a bounded Brent
search between the grid's neighbours (the grid locates the maximum, Brent pins it to
1e-10 in p/p₁).  The code under test integrates the isentrope from ``props_cp`` only.

Tolerances (measured worst cases in brackets, 50–500 bar, 250–350 K, air and nitrogen):
choked flux 2e-5 relative [5e-6: the one-step Runge–Kutta leg at 500 bar, 250 K],
critical ratio 5e-6 absolute [1.1e-6], subsonic flux 2e-6 [1e-7]; fitted EOS against
CoolProp 3e-4 [the fit's own property error, ≤ 1e-4 in h and ρ].
"""

from __future__ import annotations

import math
from functools import cache
from itertools import pairwise

import pytest

from airtank.errors import InputError
from airtank.flow.components import Nozzle, critical_ratio, nozzle_mass_flow
from airtank.flow.isentropic import Throat, critical_state, expand, isentropic_flux
from airtank.gas.base import IdealGas

CP = pytest.importorskip("CoolProp.CoolProp")

NAMES = {"air": "Air", "nitrogen": "Nitrogen"}
PRESSURES = (50e5, 100e5, 200e5, 300e5, 500e5)
TEMPS = (250.0, 300.0, 350.0)

TOL_CHOKED = 2e-5
TOL_RATIO = 5e-6
TOL_SUB = 2e-5


@cache
def _ref_state(fluid: str) -> object:
    return CP.AbstractState("HEOS", NAMES[fluid])


def ref_G(fluid: str, p1: float, T1: float, p: float) -> float:
    """G = ρ√(2(h₁ − h)) at throat pressure p on CoolProp's isentrope of (p1, T1) [kg/(m² s)]."""
    st = _ref_state(fluid)
    st.update(CP.PT_INPUTS, p1, T1)
    s1, h1 = st.smass(), st.hmass()
    st.update(CP.PSmass_INPUTS, p, s1)
    return st.rhomass() * math.sqrt(max(2.0 * (h1 - st.hmass()), 0.0))


@cache
def ref_critical(fluid: str, p1: float, T1: float) -> tuple[float, float]:
    """(critical ratio p*/p1, G*) from a grid of 221 throat pressures 0.25–0.80 p1 and a
    bounded Brent search for the largest G between the grid neighbours of its maximum."""
    from scipy.optimize import minimize_scalar

    rs = [0.25 + 0.0025 * i for i in range(221)]
    Gs = [ref_G(fluid, p1, T1, r * p1) for r in rs]
    i = max(range(len(Gs)), key=Gs.__getitem__)
    assert 0 < i < len(rs) - 1, "the maximum must be inside the grid"
    res = minimize_scalar(lambda r: -ref_G(fluid, p1, T1, r * p1), bounds=(rs[i - 1], rs[i + 1]),
                          method="bounded", options={"xatol": 1e-10})
    return float(res.x), -float(res.fun)


@cache
def real(fluid: str):
    from airtank.gas.real import RealGas

    return RealGas(fluid)


def engine_kz(g, p1, T1):
    """(κ, Z) of a state as the engine passes them (cp/cv and p/(ρRT) at the state)."""
    rho = g.rho(p1, T1)
    _p, _u, _h, cv, _d, cp = g.props_cp(rho, T1)
    return cp / cv, p1 / (rho * g.R * T1)


# ------------------------------------------------------------ against CoolProp (p, s) --
@pytest.mark.parametrize("fluid", ["air", "nitrogen"])
@pytest.mark.parametrize("p1", PRESSURES)
@pytest.mark.parametrize("T1", TEMPS)
def test_choked_flux_and_critical_ratio_against_coolprop_isentrope(fluid, p1, T1):
    r_ref, G_ref = ref_critical(fluid, p1, T1)
    t = critical_state(real(fluid), p1, T1)
    assert t.choked
    assert t.G == pytest.approx(G_ref, rel=TOL_CHOKED)
    assert t.p / p1 == pytest.approx(r_ref, abs=TOL_RATIO)
    # at the critical state the flow speed is the local speed of sound
    assert t.v == pytest.approx(t.w, rel=1e-6)


@pytest.mark.parametrize("fluid", ["air", "nitrogen"])
@pytest.mark.parametrize("p1", PRESSURES)
@pytest.mark.parametrize("T1", TEMPS)
def test_subsonic_flux_against_coolprop_isentrope(fluid, p1, T1):
    g = real(fluid)
    r_crit = ref_critical(fluid, p1, T1)[0]
    for r in (r_crit + 0.02, 0.7, 0.95, 0.998):
        t = isentropic_flux(g, p1, T1, r * p1)
        assert not t.choked
        assert t.p == pytest.approx(r * p1, rel=1e-12)
        assert t.G == pytest.approx(ref_G(fluid, p1, T1, r * p1), rel=TOL_SUB), r
    # below the critical ratio: choked, the largest G
    t = isentropic_flux(g, p1, T1, (r_crit - 0.02) * p1)
    assert t.choked and t.G == pytest.approx(ref_critical(fluid, p1, T1)[1], rel=TOL_CHOKED)


def test_expand_state_matches_coolprop_ps_flash():
    g = real("air")
    t = expand(g, 300e5, 300.0, 150e5)
    st = CP.AbstractState("HEOS", "Air")
    st.update(CP.PT_INPUTS, 300e5, 300.0)
    s1 = st.smass()
    st.update(CP.PSmass_INPUTS, 150e5, s1)
    # one Runge–Kutta step over Δ ln ρ = −0.46: T to 2e-7
    assert t.T == pytest.approx(st.T(), rel=1e-6)
    assert t.rho == pytest.approx(st.rhomass(), rel=1e-6)
    assert t.h == pytest.approx(st.hmass(), abs=0.5)  # J/kg, of h₁ − h ≈ 4e4
    assert t.w == pytest.approx(st.speed_sound(), rel=1e-5)


@pytest.mark.parametrize("fluid", ["air", "nitrogen"])
@pytest.mark.parametrize("p1,T1", [(100e5, 300.0), (300e5, 250.0)])
def test_nozzle_qm_is_cd_area_times_the_isentropic_flux(fluid, p1, T1):
    """Nozzle.qm with the engine's kz (upstream density from Z, no flash) against CoolProp."""
    g = real(fluid)
    nz = Nozzle(2e-3, 0.84, r_lam=1.0)
    kz = (engine_kz(g, p1, T1), (1.4, 1.0))
    r_crit, G_crit = ref_critical(fluid, p1, T1)
    assert nz.qm(p1, T1, 1e5, 293.15, g, kz=kz) == pytest.approx(nz.A * G_crit, rel=TOL_CHOKED)
    assert nz.qm_max(p1, T1, g) == pytest.approx(nz.A * G_crit, rel=TOL_CHOKED)
    p2 = 0.8 * p1
    assert nz.qm(p1, T1, p2, 293.15, g, kz=kz) == pytest.approx(nz.A * ref_G(fluid, p1, T1, p2), rel=TOL_SUB)
    # reverse flow: side b upstream, its (κ, Z) in kz[1]
    kz_rev = ((1.4, 1.0), engine_kz(g, p1, T1))
    assert nz.qm(p2, 293.15, p1, T1, g, kz=kz_rev) == pytest.approx(-nz.A * ref_G(fluid, p1, T1, p2), rel=TOL_SUB)
    assert nz.critical(p1, T1, g) == pytest.approx(r_crit, abs=TOL_RATIO)


def test_perfect_gas_formula_misses_by_percent_at_high_pressure():
    """What the change is about: the formula with the upstream κ and Z against the exact
    expansion (the numbers quoted in docs/validation.md)."""
    g = real("air")
    nz = Nozzle(2e-3, 0.84, r_lam=1.0)

    def formula_error(p1, T1):
        """choked flux of the formula relative to the expansion, minus 1"""
        k, Z = engine_kz(g, p1, T1)
        return nozzle_mass_flow(nz.A, p1, T1, 1e5, k, g.R, Z) / nz.qm(p1, T1, 1e5, T1, g, kz=((k, Z), (k, Z))) - 1

    assert formula_error(50e5, 250.0) == pytest.approx(0.0176, abs=2e-4)
    assert formula_error(100e5, 250.0) == pytest.approx(0.0232, abs=2e-4)
    assert formula_error(150e5, 350.0) == pytest.approx(-0.0080, abs=2e-4)
    assert formula_error(300e5, 300.0) == pytest.approx(-0.0514, abs=2e-4)
    assert formula_error(500e5, 300.0) == pytest.approx(-0.1222, abs=2e-4)
    assert formula_error(500e5, 250.0) == pytest.approx(-0.1687, abs=2e-4)
    # and the critical ratio: 0.410 for 0.481 with κ = cp/cv at 500 bar(a), 300 K
    assert nz.critical(500e5, 300.0, g) == pytest.approx(0.4103, abs=1e-4)
    assert critical_ratio(engine_kz(g, 500e5, 300.0)[0]) == pytest.approx(0.4812, abs=1e-4)


# ------------------------------------------------------------ limits and continuity --
def test_ideal_gas_through_the_expansion_is_the_perfect_gas_formula():
    """With the ideal-gas backend the numerics reproduce the closed form (Γ = κ − 1 is
    constant: Runge–Kutta is exact, only the Newton tolerance is left)."""
    for fluid in ("air", "nitrogen"):
        g = IdealGas(fluid)
        for p1, T1 in ((2e5, 250.0), (8e5, 293.15), (300e5, 350.0)):
            t = critical_state(g, p1, T1)
            assert t.p / p1 == pytest.approx(critical_ratio(1.4), rel=1e-11)
            assert t.G == pytest.approx(nozzle_mass_flow(1.0, p1, T1, 0.0, 1.4, g.R), rel=1e-12)
            for r in (0.6, 0.9, 0.9999):
                G = isentropic_flux(g, p1, T1, r * p1).G
                assert G == pytest.approx(nozzle_mass_flow(1.0, p1, T1, r * p1, 1.4, g.R), rel=1e-10)


@pytest.mark.parametrize("backend", ["coolprop", "fast"])
def test_low_pressure_limit_is_the_perfect_gas_formula(backend):
    """At 1.2–5 bar(a) air the real-gas nozzle and the formula with the upstream κ and Z
    (what the engine used before) agree to the ideal-gas error: |Δq/q| ≤ |1 − Z| + 2e-4
    (measured 0.1–1.0 |1 − Z|; 2e-4 for the variation of c_p over the expansion), i.e.
    ≤ 1e-3 up to 2 bar(a) and ≤ 1.8e-3 at 5 bar(a), 260 K (Z = 0.9962); the critical
    ratio to within 1.5e-3 (its κ is c_p/c_v of the upstream state)."""
    from airtank.gas.fast import FastGas

    g = real("air") if backend == "coolprop" else FastGas("air")
    nz = Nozzle(2e-3, 0.84, r_lam=1.0)
    for p1 in (1.2e5, 2e5, 5e5):
        for T1 in (260.0, 293.15, 330.0):
            k, Z = engine_kz(g, p1, T1)
            for p2 in (1.01325e5, 0.3 * p1, 0.9 * p1, 0.99 * p1):
                if p2 >= p1:
                    continue
                q = nz.qm(p1, T1, p2, T1, g, kz=((k, Z), (k, Z)))
                q_pg = nozzle_mass_flow(nz.A, p1, T1, p2, k, g.R, Z)
                assert q == pytest.approx(q_pg, rel=abs(1 - Z) + 2e-4), (p1, T1, p2)
                if p1 <= 2e5:
                    assert q == pytest.approx(q_pg, rel=1e-3)
            assert nz.critical(p1, T1, g) == pytest.approx(critical_ratio(k), abs=1.5e-3)
    # and the expansion itself against CoolProp's isentrope at the low pressures
    for p1, T1 in ((1.2e5, 260.0), (5e5, 330.0)):
        G_ref = ref_critical("air", p1, T1)[1]
        assert critical_state(g, p1, T1).G == pytest.approx(G_ref, rel=TOL_CHOKED)
        assert isentropic_flux(g, p1, T1, 0.9 * p1).G == pytest.approx(ref_G("air", p1, T1, 0.9 * p1), rel=TOL_SUB)


@pytest.mark.parametrize("p1,T1", [(5e5, 293.15), (100e5, 300.0), (500e5, 250.0)])
def test_continuous_with_zero_slope_at_the_critical_ratio(p1, T1):
    g = real("nitrogen")
    t = critical_state(g, p1, T1)
    rc = t.p / p1
    # the subsonic branch reaches p₂ by its own first Runge–Kutta leg: G and the sonic
    # condition carry that leg's truncation error, so G is continuous at p* to the
    # integration error (measured: 1.3e-9 at 5 bar, 1.8e-7 at 100 bar, 5.6e-6 at 500 bar
    # and 250 K) and the regime is decided right from 1e-4 off p*
    below = isentropic_flux(g, p1, T1, rc * p1 * (1 - 1e-4))
    above = isentropic_flux(g, p1, T1, rc * p1 * (1 + 1e-4))
    assert below.choked and not above.choked
    assert below.G == t.G
    near = isentropic_flux(g, p1, T1, rc * p1 * (1 + 1e-9))
    tol = 1e-8 if p1 < 10e5 else 1e-5
    assert near.G == pytest.approx(t.G, rel=tol)
    assert above.G == pytest.approx(t.G, rel=tol)
    # zero slope: G falls off quadratically above p* (differences within the subsonic
    # branch, free of its offset), and monotonically towards p1
    d = [above.G - isentropic_flux(g, p1, T1, rc * p1 * (1 + e)).G for e in (5e-3, 1e-2)]
    assert 0 < d[0] < d[1]
    assert d[1] / d[0] == pytest.approx(4.0, rel=0.05)
    Gs = [isentropic_flux(g, p1, T1, r * p1).G for r in (rc, 0.7, 0.9, 0.99, 0.9999)]
    assert all(a > b for a, b in pairwise(Gs))


def test_laminar_band_as_for_the_ideal_gas():
    """r > r_lam (0.999): the flow at r_lam times (1 − r)/(1 − r_lam), continuous at r_lam
    and zero at r = 1, as before (and as ISO 6358)."""
    g = real("air")
    nz = Nozzle(2e-3, 0.84)
    p1, T1 = 50e5, 290.0
    q_lam = nz.A * isentropic_flux(g, p1, T1, nz.r_lam * p1).G
    assert nz.qm(p1, T1, nz.r_lam * p1, T1, g) == pytest.approx(q_lam, rel=1e-12)
    for r in (0.9993, 0.9999):
        assert nz.qm(p1, T1, r * p1, T1, g) == pytest.approx(q_lam * (1 - r) / (1 - nz.r_lam), rel=1e-12)
    assert nz.qm(p1, T1, p1, T1, g) == 0.0
    # just below the band: the isentropic flux itself, continuous with the band
    r = nz.r_lam * (1 - 1e-9)
    assert nz.qm(p1, T1, r * p1, T1, g) == pytest.approx(q_lam, rel=1e-6)


def test_ideal_gas_nozzle_unchanged():
    """The ideal gas keeps the perfect-gas formula (not the expansion)."""
    nz = Nozzle(3e-3, 0.84, r_lam=1.0)
    g = IdealGas("air")
    for p2 in (1e5, 5e5):
        assert nz.qm(6e5, 300.0, p2, 300.0, g) == nozzle_mass_flow(nz.A, 6e5, 300.0, p2, 1.4, g.R)
    assert nz.critical(6e5, 300.0, g) == critical_ratio(1.4)


# ------------------------------------------------------------ the fitted EOS backend --
@pytest.mark.parametrize("fluid", ["air", "nitrogen"])
@pytest.mark.parametrize("rng,p1,T1", [("std", 40e5, 250.0), ("std", 20e5, 300.0), ("wide", 100e5, 250.0),
                                       ("wide", 200e5, 300.0), ("wide", 300e5, 290.0)])
def test_fitted_eos_inside_its_range_against_coolprop(fluid, rng, p1, T1):
    from airtank.gas.fast import FastGas

    g = FastGas(fluid, rng)
    assert g.in_range(p1, T1)
    r_ref, G_ref = ref_critical(fluid, p1, T1)
    t = critical_state(g, p1, T1)
    assert g.in_range(t.p, t.T)  # the throat stays inside the fit too
    assert t.G == pytest.approx(G_ref, rel=3e-4)
    assert t.p / p1 == pytest.approx(r_ref, abs=3e-4)
    assert isentropic_flux(g, p1, T1, 0.8 * p1).G == pytest.approx(ref_G(fluid, p1, T1, 0.8 * p1), rel=3e-4)


def test_backends_are_not_written():
    from airtank.gas.fast import FastGas

    g = real("air")
    before = dict(vars(g))
    critical_state(g, 200e5, 300.0)
    isentropic_flux(g, 200e5, 300.0, 150e5)
    assert vars(g) == before
    f = FastGas("air")  # immutable: any write would raise
    isentropic_flux(f, 20e5, 300.0, 15e5)


def test_bad_input():
    g = IdealGas("air")
    with pytest.raises(InputError, match="upstream pressure must be positive"):
        isentropic_flux(g, -1.0, 300.0, 0.0)
    with pytest.raises(InputError, match="upstream temperature must be positive"):
        critical_state(g, 1e5, 0.0)
    with pytest.raises(InputError, match=r"downstream pressure 200000 Pa is outside \[0, p1"):
        isentropic_flux(g, 1e5, 300.0, 2e5)
    with pytest.raises(InputError, match=r"throat pressure"):
        expand(g, 1e5, 300.0, 0.0)
    assert isinstance(isentropic_flux(g, 1e5, 300.0, 1e5), Throat)
    assert isentropic_flux(g, 1e5, 300.0, 1e5).G == 0.0


# ------------------------------------------------------------ engine --
class PerfectGasNozzle(Nozzle):
    """The nozzle as it was before issue 14: the perfect-gas formula with the upstream κ, Z
    (from the engine's kz) for a real gas too, and the critical ratio of κ."""

    def _G(self, p1, T1, p2, gas, kz, side):
        k, Z, R = self._kz(p1, T1, gas, kz, side)
        return nozzle_mass_flow(self.A, p1, T1, p2, k, R, Z)

    def critical(self, p1, T1, gas=None, rho1=None):
        return critical_ratio(self._kz(p1, T1, gas)[0])


@pytest.fixture(scope="module")
def blowdowns():
    import airtank

    kw = {"volume": "50 L", "gas": "real", "until": "20 bar(a)"}
    new = airtank.discharge("300 bar(a)", outlet="nozzle, d=2 mm, cd=0.84", **kw)
    old = airtank.discharge("300 bar(a)", outlet=PerfectGasNozzle(2e-3, 0.84), **kw)
    return new, old


def test_engine_real_gas_nozzle_blowdown_conserves_mass_and_energy(blowdowns):
    new, _old = blowdowns
    assert new.reached
    e = new.energy[0]
    assert abs(e["mass_balance_error_kg"]) < 1e-12 * e["m_out_kg"]
    assert abs(e["energy_balance_error_J"]) < 1e-9 * e["U_start_J"]
    assert new.final["p_Pa"] == pytest.approx(20e5, rel=1e-9)


def test_engine_time_moves_by_what_the_flux_comparison_predicts(blowdowns):
    """300 → 20 bar(a) through d = 2 mm, C_d 0.84, 50 L, heat transfer: 240.9 s with the
    real-gas expansion, 235.3 s with the formula (+2.3 %).  Prediction from the flux ratio
    alone: along the formula's own trajectory t_pred = ∫ dt / (q_real/q_pg)(p(t), T(t)),
    which the real-gas run's time matches to 0.1 % (the rest: the trajectories differ)."""
    import numpy as np

    new, old = blowdowns
    g = real("air")
    nz = Nozzle(2e-3, 0.84)
    t, p, T = np.asarray(old.t), np.asarray(old.p)[0], np.asarray(old.T)[0]
    inv = []
    for pi, Ti in zip(p, T, strict=True):
        k, Z = engine_kz(g, pi, Ti)
        kz = ((k, Z), (1.4, 1.0))
        inv.append(nozzle_mass_flow(nz.A, pi, Ti, 101325.0, k, g.R, Z) / nz.qm(pi, Ti, 101325.0, 293.15, g, kz=kz))
    t_pred = float(np.sum(0.5 * (np.asarray(inv[1:]) + np.asarray(inv[:-1])) * np.diff(t)))  # trapezoid
    assert new.time_s / old.time_s - 1 == pytest.approx(0.0235, abs=1e-3)
    assert new.time_s == pytest.approx(t_pred, rel=1e-3)
