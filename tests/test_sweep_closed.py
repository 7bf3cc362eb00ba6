"""Fast paths of the closed forms (issue 8): vector blocks, scalar ``math`` path and the
shape × time-scale factorisation, against direct quadrature of the defining ODE."""

from __future__ import annotations

import itertools
import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from airtank.constants import R_AIR, RHO_ANR, T_ANR
from airtank.errors import InputError
from airtank.flow.iso6358 import phi_scalar
from airtank.sim import closed


def _ref_discharge(p0, pe, pb, V, C, b, T0, n, R=R_AIR):
    """t = ∫ dP / (k P^(1+e) φ(rb/P)) by adaptive quadrature, split at the regime switches."""
    e = (n - 1) / (2 * n)
    k = n * R * C * math.sqrt(R_AIR / R) * RHO_ANR * math.sqrt(T_ANR * T0) / V
    Pe, rb = pe / p0, pb / p0
    rl = max(0.999, b + 1e-12)
    pts = sorted({x for x in (rb / b, rb / rl) if Pe < x < 1})
    edges = [Pe, *pts, 1.0]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        tot = sum(quad(lambda P: 1 / (P ** (1 + e) * phi_scalar(rb / P, b)), a, c,
                       epsabs=0, epsrel=1e-13, limit=400)[0] for a, c in itertools.pairwise(edges))
    return tot / k


def _ref_charge(p0, pe, ps, V, C, b, T0, Ts, n, model):
    """t = ∫ dx / (A x^e2 φ(x)) by adaptive quadrature."""
    e2 = 0.0 if model == "adiabatic" else (n - 1) / n
    Tx = Ts if model == "adiabatic" else T0
    kc = n * R_AIR * Tx * C * RHO_ANR * ps * math.sqrt(T_ANR / Ts) / V
    A = kc / ps * (ps / p0) ** e2
    x0, xe = p0 / ps, pe / ps
    rl = max(0.999, b + 1e-12)
    pts = sorted({x for x in (b, rl) if x0 < x < xe})
    edges = [x0, *pts, xe]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        tot = sum(quad(lambda x: 1 / (x**e2 * phi_scalar(x, b)), a, c, epsabs=0, epsrel=1e-13,
                       limit=400)[0] for a, c in itertools.pairwise(edges))
    return tot / A


# b spans the review's range and both sides of the b = ½ special point of f_D; the
# pressures cover choked-only, subsonic-only and laminar-band endings.
CASES_D = [
    (10e5, 2e5, 1e5, 0.05, 1e-8, 0.5, 293.15),
    (10e5, 1.001e5, 1e5, 0.05, 1e-8, 0.3, 293.15),   # ends in the laminar band
    (200e5, 50e5, 1e5, 2.0, 5e-8, 0.1, 320.0),      # choked only
    (3e5, 2.5e5, 2e5, 0.01, 2e-9, 0.7, 280.0),      # subsonic only
    (8e5, 1.2e5, 1e5, 0.5, 1e-7, 0.499999, 293.15),
    (8e5, 1.2e5, 1e5, 0.5, 1e-7, 0.02, 293.15),
]


@pytest.mark.parametrize("case", CASES_D)
@pytest.mark.parametrize("n", [1.0, 1.4, 1.2])
def test_discharge_time_matches_quadrature(case, n):
    ref = _ref_discharge(*case, n)
    # tolerance 1e-10: the quadrature reference reaches ~1e-13; the fast paths ~1e-13
    assert closed.discharge_time(*case, n) == pytest.approx(ref, rel=1e-10)
    arr = closed.discharge_time(*(np.array([x, x]) for x in case), np.array([n, n]))
    np.testing.assert_allclose(arr, ref, rtol=1e-10)


CASES_C = [
    (1e5, 6e5, 7e5, 0.05, 1e-8, 0.5, 293.15, 293.15),
    (1e5, 6.999e5, 7e5, 0.05, 1e-8, 0.3, 293.15, 300.0),  # ends in the laminar band
    (1e5, 2e5, 10e5, 1.0, 3e-8, 0.45, 293.15, 293.15),    # choked only
    (5e5, 6.5e5, 7e5, 0.02, 1e-9, 0.15, 293.15, 310.0),   # subsonic only
    (2e5, 9e5, 10e5, 0.3, 1e-8, 0.5, 293.15, 293.15),
]


@pytest.mark.parametrize("case", CASES_C)
@pytest.mark.parametrize(("n", "model"), [(1.0, "polytropic"), (1.4, "adiabatic"), (1.3, "polytropic")])
def test_charge_time_matches_quadrature(case, n, model):
    ref = _ref_charge(*case, n, model)
    assert closed.charge_time(*case, n, model=model) == pytest.approx(ref, rel=1e-10)
    arr = closed.charge_time(*(np.full(3, x) for x in case), n, model=model)
    np.testing.assert_allclose(arr, ref, rtol=1e-10)


@settings(max_examples=60, deadline=None)
@given(p0=st.floats(2e5, 500e5), frac_b=st.floats(0.002, 0.9), frac_e=st.floats(1e-4, 0.99),
       b=st.floats(0.05, 0.95), n=st.sampled_from([1.0, 1.4]) | st.floats(1.0, 1.4),
       V=st.floats(0.005, 5.0), C=st.floats(3e-10, 3e-7))
def test_scalar_path_equals_vector_path(p0, frac_b, frac_e, b, n, V, C):
    pb = p0 * frac_b
    pe = pb + (p0 - pb) * frac_e
    s = closed.discharge_time(p0, pe, pb, V, C, b, 293.15, n)
    v = closed.discharge_time(np.array([p0]), pe, pb, V, C, b, 293.15, n)[0]
    assert s == pytest.approx(v, rel=1e-10)  # same formulas, math vs numpy rounding (seen 2e-12)
    sc = closed.charge_time(pb, pe, p0, V, C, b, 293.15, 300.0, n)
    vc = closed.charge_time(pb, np.array([pe]), p0, V, C, b, 293.15, 300.0, n)[0]
    assert sc == pytest.approx(vc, rel=1e-10)


def test_shape_times_tau_is_the_time_and_broadcasts():
    p0 = np.linspace(5e5, 20e5, 7)[:, None]
    V = np.array([0.01, 0.1, 1.0])[None, :]
    t = closed.discharge_time(p0, 2e5, 1e5, V, 1e-8, 0.4, 293.15, 1.4)
    assert t.shape == (7, 3)
    shape = closed.discharge_shape(p0, 2e5, 1e5, 0.4, 1.4)
    np.testing.assert_allclose(t, shape * closed.discharge_tau(V, 1e-8, 293.15), rtol=1e-15)
    # time proportional to V: the factorisation the sweeps rely on
    np.testing.assert_allclose(t[:, 2] / t[:, 0], 100.0, rtol=1e-13)
    tc = closed.charge_time(1e5, 6e5, 7e5, V, 1e-8, 0.4, 293.15, 300.0, 1.4, model="adiabatic")
    np.testing.assert_allclose(tc, closed.charge_shape(1e5, 6e5, 7e5, 0.4, 1.4, model="adiabatic")
                               * closed.charge_tau(V, 1e-8, 293.15, 300.0, model="adiabatic"), rtol=1e-15)
    # adiabatic (energy balance) charge does not depend on the initial gas temperature
    assert closed.charge_time(1e5, 6e5, 7e5, 0.05, 1e-8, 0.4, 250.0, 300.0, 1.4, model="adiabatic") == \
        pytest.approx(closed.charge_time(1e5, 6e5, 7e5, 0.05, 1e-8, 0.4, 350.0, 300.0, 1.4, model="adiabatic"),
                      rel=1e-14)


def test_large_blocks_equal_small_batches():
    rng = np.random.default_rng(3)
    N = 3 * closed._BLOCK + 17  # crosses block boundaries, mixed n = 1 and n > 1
    b = rng.uniform(0.05, 0.9, N)
    n = np.where(rng.random(N) < 0.5, 1.0, rng.uniform(1.01, 1.4, N))
    p0 = rng.uniform(3e5, 50e5, N)
    big = closed.discharge_time(p0, 1.5e5, 1e5, 0.05, 1e-8, b, 293.15, n)
    idx = rng.choice(N, 40, replace=False)
    one = [closed.discharge_time(float(p0[i]), 1.5e5, 1e5, 0.05, 1e-8, float(b[i]), 293.15, float(n[i]))
           for i in idx]
    np.testing.assert_allclose(big[idx], one, rtol=1e-12)
    assert np.all(np.isfinite(big))


def test_f_D_uniform_across_b_half():
    # the closed form has no special case at b = 1/2: continuous through it
    bs = np.array([0.5 - 1e-3, 0.5 - 1e-9, 0.5, 0.5 + 1e-9, 0.5 + 1e-3])
    vals = closed.f_D(bs)
    assert vals[2] == pytest.approx(2.0, rel=1e-15)
    assert np.all(np.abs(np.diff(vals[1:4])) < 1e-8)
    for b in (0.1, 0.5, 0.8):
        ref = quad(lambda th, b=b: 1 / (b + (1 - b) * math.sin(th)), 0, math.pi / 2, epsabs=0, epsrel=1e-13)[0]
        assert closed.f_D(b) == pytest.approx(ref, rel=1e-12)


def test_scalar_inverse_pressure_round_trip():
    p = closed.discharge_pressure(30.0, 10e5, 1e5, 0.05, 1e-8, 0.5, 293.15, 1.4)
    assert closed.discharge_time(10e5, p, 1e5, 0.05, 1e-8, 0.5, 293.15, 1.4) == pytest.approx(30.0, rel=1e-9)
    pc = closed.charge_pressure(np.array([1.0, 5.0]), 1e5, 7e5, 0.05, 1e-8, 0.5, 293.15, 293.15, 1.0)
    np.testing.assert_allclose(closed.charge_time(1e5, pc, 7e5, 0.05, 1e-8, 0.5, 293.15, 293.15), [1.0, 5.0],
                               rtol=1e-9)


def test_unknown_charge_model_is_an_input_error():
    with pytest.raises(InputError, match="unknown closed-form charge model"):
        closed.charge_time(1e5, 6e5, 7e5, 0.05, 1e-8, 0.5, 293.15, 293.15, model="isentropic")


@pytest.mark.parametrize(("args", "param"), [
    ((10e5, 0.9e5, 1e5, 0.05, 1e-8, 0.5, 293.15), "p_end"),     # below the back pressure
    ((10e5, 11e5, 1e5, 0.05, 1e-8, 0.5, 293.15), "p_end"),      # above p0
    ((10e5, 2e5, 1e5, -0.05, 1e-8, 0.5, 293.15), "V"),
    ((10e5, 2e5, 1e5, 0.05, 1e-8, 1.5, 293.15), "b"),
])
def test_discharge_time_refuses_outside_its_domain(args, param):
    with pytest.raises(InputError) as e:
        closed.discharge_time(*args)
    assert e.value.param == param
    with pytest.raises(InputError):  # the array path refuses too, instead of a NaN
        closed.discharge_time(*(np.array([x, x]) for x in args))


def test_charge_time_refuses_outside_its_domain():
    with pytest.raises(InputError, match="supply pressure") as e:
        closed.charge_time(1e5, 8e5, 7e5, 0.05, 1e-8, 0.5, 293.15, 293.15)
    assert e.value.param == "p_end"
    with pytest.raises(InputError, match="n must be at least 1"):
        closed.charge_time(1e5, np.array([5e5, 6e5]), 7e5, 0.05, 1e-8, 0.5, 293.15, 293.15, 0.9)
