"""The inlet-jet heat transfer of a charge (issue 14, item 1): the jet's momentum flux,
the jet-stirred forced convection and its blend with free convection, checked against
hand calculations and textbook values, and the Thorncroft fill against its measurement."""

from __future__ import annotations

import math

import numpy as np
import pytest

from airtank.thermo import heat

R_AIR, K_AIR = 287.05, 1.4


def test_jet_momentum_subsonic_is_mass_flow_times_isentropic_speed():
    # subsonic: p_e = p_dn, J = ṁ v with v² = 2 cp T0 (1 − r^((κ−1)/κ)) (hand calculation)
    T0, r, q = 295.0, 0.8, 1e-3
    cp = K_AIR * R_AIR / (K_AIR - 1.0)
    v = math.sqrt(2.0 * cp * T0 * (1.0 - r ** (0.4 / 1.4)))
    assert heat.jet_momentum(q, R_AIR * T0, K_AIR, 1e5, r * 1e5, 3e-3) == pytest.approx(q * v, rel=1e-12)


def test_jet_momentum_choked_adds_the_pressure_thrust():
    # choked into vacuum: J = ṁ a* + p* A, a* = √(κ R T*), T* = 2 T0/(κ+1), p* = 0.5283 p0
    T0, p0, d, q = 295.0, 1e5, 2.5e-3, 1.1e-3
    a_star = math.sqrt(K_AIR * R_AIR * 2.0 * T0 / (K_AIR + 1.0))
    p_star = p0 * (2.0 / 2.4) ** 3.5
    A = math.pi * d**2 / 4.0
    assert heat.jet_momentum(q, R_AIR * T0, K_AIR, p0, 0.0, d) == pytest.approx(q * a_star + p_star * A, rel=1e-12)
    # continuous at the critical ratio (no thrust term left there)
    assert heat.jet_momentum(q, R_AIR * T0, K_AIR, p0, p_star, d) == pytest.approx(q * a_star, rel=1e-12)
    # arrays: the same numbers
    arr = heat.jet_momentum(np.full(2, q), R_AIR * T0, K_AIR, p0, np.array([0.0, p_star]), d)
    assert arr[1] == pytest.approx(q * a_star, rel=1e-12)


def test_jet_reynolds_number_is_woodfields_inlet_reynolds_number_at_equal_density():
    # a jet of the tank's density ρ from a bore d: J = ṁ²/(ρ A), so √(Jρ)/μ = (√π/2)·4ṁ/(π d μ)
    q, d, rho, T = 0.02, 4e-3, 30.0, 300.0
    J = q * q / (rho * math.pi * d * d / 4.0)
    mu, k = heat.viscosity(T), heat.conductivity(T)
    cp = 1006.0
    Re_d = 4.0 * q / (math.pi * d * mu)
    Re_J = math.sqrt(math.pi) / 2.0 * Re_d
    Pr = mu * cp / k
    assert heat.jet_stirred_nusselt(J, rho, T, cp) == pytest.approx(0.023 * Re_J**0.8 * Pr ** (1 / 3), rel=1e-12)
    # Colburn at Re 1e5, Pr 0.7: 0.023·1e4·0.7^(1/3) = 204.2 (Incropera eq. 8.59)
    assert 0.023 * 1e5**0.8 * 0.7 ** (1 / 3) == pytest.approx(204.2, abs=0.1)


def test_forced_and_free_convection_blend_continuously():
    T, Tw, rho, cp, L, D = 310.0, 295.0, 0.6, 1006.0, 0.2, 0.2
    h_n = heat.h_inner_jets(T, Tw, rho, cp, L, "air", 0.0, D)
    for nu in (1e-6, 1.0, 10.0, 100.0, 1000.0):
        h = heat.h_inner_jets(T, Tw, rho, cp, L, "air", nu, D)
        h_f = nu * heat.conductivity(0.5 * (T + Tw)) / D
        # Churchill (1977): Nu³ = Nu_F³ + Nu_N³, between the larger and the sum of the two
        assert max(h_n, h_f) <= h <= h_n + h_f
        assert h == pytest.approx((h_n**3 + h_f**3) ** (1 / 3), rel=1e-12)
    assert heat.h_inner_jets(T, Tw, rho, cp, L, "air", 1e-9, D) == pytest.approx(h_n, rel=1e-12)


def test_thorncroft_fill_warms_the_gas_between_the_thermocouple_and_the_adiabatic_tank():
    # measured (thermocouple near the top, it lags): +19 K; adiabatic fill from vacuum:
    # T → κ T_in = 413 K.  The gas of the model must get at least as hot as the lagging
    # thermocouple and stay far below the adiabatic tank (the jet is what cools it)
    from airtank.sim import validation as v

    ds = v.load("thorncroft2007-air-fill-vacuum")
    r, note = v.simulate(ds, "heat-transfer")
    assert note == ""
    T = r.T[0]
    assert 314.0 <= T.max() <= 350.0
    # and the pressure follows the measured fill to 3 % of its span (issue 14, item 7)
    assert v.errors(ds, r)["p_span_rms"] <= 0.03
