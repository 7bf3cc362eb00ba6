"""Closed forms (sim.closed) against an independent numerical integration (scipy quad /
solve_ivp of the review's eqs. 44–47 written out here), and the review's f_C, f_D.

Tolerances: 1e-9 relative — both sides are converged to ~1e-12; the margin covers the
ODE solver's event location."""

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

from airtank.sim import closed

R = 287.05


def _phi(r, b, r_lam):
    if r <= b:
        return 1.0
    if r >= 1:
        return 0.0
    if r > r_lam:
        xl = (r_lam - b) / (1 - b)
        return math.sqrt(1 - xl * xl) * (1 - r) / (1 - r_lam)
    x = (r - b) / (1 - b)
    return math.sqrt(1 - x * x)


def _ode_discharge(p0, pe, pb, V, C, b, T0, n, r_lam):
    def f(t, y):
        p = y[0]
        T = T0 * (p / p0) ** ((n - 1) / n)
        q = C * 1.185 * p * math.sqrt(293.15 / T) * _phi(pb / p, b, r_lam)
        return [-n * R * T / V * q]

    ev = lambda t, y: y[0] - pe  # noqa: E731
    ev.terminal = True
    s = solve_ivp(f, (0, 1e6), [p0], rtol=1e-12, atol=1e-8, events=ev, method="DOP853")
    return s.t_events[0][0]


def _ode_charge(p0, pe, ps, V, C, b, T0, Ts, n, r_lam, adiabatic=False):
    def f(t, y):
        p = y[0]
        q = C * 1.185 * ps * math.sqrt(293.15 / Ts) * _phi(p / ps, b, r_lam)
        if adiabatic:
            return [1.4 * R * Ts / V * q]
        T = T0 * (p / p0) ** ((n - 1) / n)
        return [n * R * T / V * q]

    ev = lambda t, y: y[0] - pe  # noqa: E731
    ev.terminal = True
    s = solve_ivp(f, (0, 1e6), [p0], rtol=1e-12, atol=1e-8, events=ev, method="DOP853")
    return s.t_events[0][0]


@pytest.mark.parametrize("n", [1.0, 1.2, 1.4])
@pytest.mark.parametrize("r_lam", [0.999, 1.0])
@pytest.mark.parametrize(("p0", "pe", "pb", "b"), [(10e5, 1.05e5, 1e5, 0.5), (8e5, 3e5, 1e5, 0.3),
                                                   (300e5, 10e5, 1e5, 0.2), (2e5, 1.0005e5, 1e5, 0.45)])
def test_discharge_time_matches_ode(n, r_lam, p0, pe, pb, b):
    V, C, T0 = 0.05, 1.2e-8, 293.15
    ref = _ode_discharge(p0, pe, pb, V, C, b, T0, n, r_lam)
    got = closed.discharge_time(p0, pe, pb, V, C, b, T0, n, r_lam=r_lam)
    assert got == pytest.approx(ref, rel=1e-9)


@pytest.mark.parametrize("n", [1.0, 1.25, 1.4])
@pytest.mark.parametrize("r_lam", [0.999, 1.0])
@pytest.mark.parametrize(("p0", "pe", "ps", "b"), [(1e5, 7.99e5, 8e5, 0.5), (1e5, 7.9995e5, 8e5, 0.3),
                                                   (0.5e5, 2e5, 8e5, 0.4)])
def test_charge_time_matches_ode(n, r_lam, p0, pe, ps, b):
    V, C, T0, Ts = 0.02, 0.8e-8, 293.15, 303.15
    ref = _ode_charge(p0, pe, ps, V, C, b, T0, Ts, n, r_lam)
    got = closed.charge_time(p0, pe, ps, V, C, b, T0, Ts, n, r_lam=r_lam)
    assert got == pytest.approx(ref, rel=1e-9)


def test_adiabatic_charge_matches_ode():
    ref = _ode_charge(1e5, 7e5, 8e5, 0.05, 1e-8, 0.5, 293.15, 293.15, 1.4, 0.999, adiabatic=True)
    got = closed.charge_time(1e5, 7e5, 8e5, 0.05, 1e-8, 0.5, 293.15, 293.15, 1.4, model="adiabatic")
    assert got == pytest.approx(ref, rel=1e-9)


def test_choked_isothermal_discharge_is_exponential():
    # p = p0 exp(-t/tau), tau = V/(R T C rho0): review eqs. (75), (77), (78)
    V, C, T = 0.05, 1e-8, 293.15
    tau = V / (R * T * C * 1.185)
    t = closed.discharge_time(10e5, 4e5, 1e5, V, C, 0.25, T, 1.0)
    assert t == pytest.approx(tau * math.log(10 / 4), rel=1e-12)


def test_vectorised_equals_scalar():
    p0 = np.array([5e5, 10e5, 20e5])
    n = np.array([1.0, 1.2, 1.4])
    vec = closed.discharge_time(p0, 1.5e5, 1e5, 0.05, 1e-8, 0.4, 293.15, n)
    sc = [closed.discharge_time(float(a), 1.5e5, 1e5, 0.05, 1e-8, 0.4, 293.15, float(k)) for a, k in zip(p0, n, strict=True)]
    np.testing.assert_allclose(vec, sc, rtol=1e-13)


def test_pressure_inverse_round_trip():
    args = (10e5, 1e5, 0.05, 1e-8, 0.4, 293.15, 1.2)
    t = closed.discharge_time(10e5, 2.5e5, *args[1:])
    assert closed.discharge_pressure(t, *args) == pytest.approx(2.5e5, rel=1e-10)
    t2 = closed.charge_time(1e5, 6e5, 8e5, 0.05, 1e-8, 0.4, 293.15, 293.15, 1.0)
    assert closed.charge_pressure(t2, 1e5, 8e5, 0.05, 1e-8, 0.4, 293.15, 293.15, 1.0) == pytest.approx(6e5, rel=1e-10)


@pytest.mark.parametrize("b", [0.1, 0.3, 0.5, 0.528, 0.7, 0.9])
def test_f_C_is_half_pi_and_f_D_matches_quadrature(b):
    # REFERENCE.md §7 item 4: the review's integrals (69), (84) have closed forms
    assert closed.f_C(b) == pytest.approx(math.pi / 2, rel=1e-14)
    pout = 1.0
    ref = quad(lambda p: 1 / math.sqrt(p**2 * (1 - b) ** 2 - (pout - b * p) ** 2), pout, pout / b,
               limit=200)[0]
    assert closed.f_D(b) == pytest.approx(ref, rel=1e-7)


def test_review_method_isothermal_equals_exact():
    # with n = 1 the review's frozen-T time constants are exact (no laminar band in the review)
    r = closed.review_discharge(10e5, 1e5, 0.05, 1e-8, 0.4, 293.15, 1.0)
    exact = closed.discharge_time(10e5, 1e5 * (1 + 1e-12), 1e5, 0.05, 1e-8, 0.4, 293.15, 1.0, r_lam=1.0)
    assert r["t_d_s"] == pytest.approx(exact, rel=1e-6)
    c = closed.review_charge(1e5, 8e5, 0.05, 1e-8, 0.4, 293.15, 1.0)
    exact_c = closed.charge_time(1e5, 8e5 * (1 - 1e-13), 8e5, 0.05, 1e-8, 0.4, 293.15, 293.15, 1.0, r_lam=1.0)
    assert c["t_c_s"] == pytest.approx(exact_c, rel=1e-5)
    assert c["f_C"] == pytest.approx(math.pi / 2)
    # erratum 3: choked discharge ends at p_out / b, not (1 - b) p_d0
    assert r["p_d1_Pa"] == pytest.approx(1e5 / 0.4)


def test_review_method_polytropic_differs_from_full_model():
    # erratum 8: freezing T in tau is an approximation; for n = 1.4 it is off by a few %
    r = closed.review_discharge(10e5, 1e5, 0.05, 1e-8, 0.5, 293.15, 1.4)
    exact = closed.discharge_time(10e5, 1e5 * (1 + 1e-9), 1e5, 0.05, 1e-8, 0.5, 293.15, 1.4, r_lam=1.0)
    assert abs(r["t_d_s"] / exact - 1) > 0.01
