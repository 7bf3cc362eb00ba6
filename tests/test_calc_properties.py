"""Property-based round trips of the calculators over the review's ranges (hypothesis):
tanks 5 L–5 m³, pressures 2–500 bar; algebraic inversions to 1e-9."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from airtank.calc import leaks, sizing
from airtank.thermo import energy as en

vol = st.floats(0.005, 5.0)
pres = st.floats(2e5, 500e5)
frac = st.floats(0.05, 0.95)
flow = st.floats(1e-4, 1.0)


@settings(max_examples=60, deadline=None)
@given(V=vol, p1=pres, f=frac, q=flow)
def test_dedicated_inversions(V, p1, f, q):
    p2 = 1.01325e5 + f * (p1 - 1.01325e5)
    t = sizing.dedicated_duration(V, q, p1, p2)
    assert sizing.dedicated_volume(t, q, p1, p2) == pytest.approx(V, rel=1e-9)
    assert sizing.dedicated_pressure_end(V, t, q, p1) == pytest.approx(p2, rel=1e-9)


@settings(max_examples=60, deadline=None)
@given(V=vol, s=frac, qc=flow, dp=st.floats(0.1e5, 3e5))
def test_loadunload_cycle_consistency(V, s, qc, dp):
    qr = s * qc
    tl, tu = sizing.cycle_times(V, qc, qr, dp)
    V2, qr2 = sizing.cycle_receiver(qc, tl, tu, dp)
    assert (V2, qr2) == pytest.approx((V, qr), rel=1e-9)
    assert sizing.loadunload_volume(qc, qr, 1 / (tl + tu), 8e5, 8e5 - dp) == pytest.approx(V, rel=1e-9)


@settings(max_examples=40, deadline=None)
@given(V=vol, ps=pres, f=frac)
def test_usable_energy_order_and_additivity(V, ps, f):
    pe = 1.01325e5 + f * (ps - 1.01325e5)
    pm = 0.5 * (ps + pe)
    for proc in ("isothermal", "adiabatic"):
        whole = en.usable_energy(V, ps, pe, process=proc)
        assert whole > 0
        if proc == "isothermal":  # isothermal discharge is path-additive
            assert en.usable_energy(V, ps, pm) + en.usable_energy(V, pm, pe) == pytest.approx(whole, rel=1e-9)
    assert en.usable_energy(V, ps, pe, process="adiabatic") < en.usable_energy(V, ps, pe)
    assert en.usable_energy(V, ps, pe) <= en.tank_exergy(V, ps) * (1 + 1e-12)


@settings(max_examples=40, deadline=None)
@given(V=vol, p1=pres, f=frac, t=st.floats(1.0, 3600.0))
def test_decay_linear_in_drop(V, p1, f, t):
    p2 = 1.01325e5 + f * (p1 - 1.01325e5)
    q = leaks.decay_leak(V, p1, p2, t)
    assert sizing.dedicated_volume(t, q, p1, p2) == pytest.approx(V, rel=1e-9)
