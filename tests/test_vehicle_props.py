"""Property tests of the vehicle run over the review's ranges (issue 5)."""

from __future__ import annotations

import math

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from airtank.vehicle import (
    AirMotor,
    HighPressureTank,
    Regulator,
    SpeedProfile,
    Transmission,
    VehicleBody,
    max_speed,
    simulate,
)

PA = 101325.0


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(V=st.floats(5e-3, 0.2), p0=st.floats(50e5, 500e5), frac=st.floats(0.2, 0.95),
       c=st.floats(0.004, 0.015), cda=st.floats(0.0, 1.0))
# found by this test: a small stop mass let a trial step overshoot the tank mass below zero
@example(V=0.1048, p0=47.77e6, frac=0.308, c=0.0144, cda=0.312)
def test_range_time_energy_relations_hold(V, p0, frac, c, cda):
    body = VehicleBody(150.0, 0.6, c, cda)
    motor = AirMotor.from_power(500.0, free_speed=900.0, consumption=0.014)
    trans = Transmission(3.0, 0.96)
    reg = Regulator(PA + 6.3e5, 1e5)
    v = frac * max_speed(body, motor, trans, reg.set_pressure)
    r = simulate(body, motor, trans, HighPressureTank(V, p0, gas="ideal"), reg, SpeedProfile.constant(v), points=3)
    s = r.summary
    F = body.force(v, 0.0, 0.0)
    assert s["range_m"] == pytest.approx(v * s["travel_time_s"], rel=1e-9)
    assert s["energy_wheel_J"] == pytest.approx(F * s["range_m"], rel=1e-6)
    assert s["energy_wheel_J"] == pytest.approx(0.96 * s["energy_shaft_J"], rel=1e-9)
    assert 0 < s["energy_shaft_J"] < s["energy_air_at_motor_J"] < s["energy_used_J"] <= s["energy_stored_J"]
    assert 0 < s["efficiency"] < s["efficiency_motor"] < 1
    # isothermal ideal gas at constant speed: time is linear in the usable pressure drop
    q = s["air_used_kg"] / s["travel_time_s"]
    assert q * s["travel_time_s"] == pytest.approx((p0 - reg.p_stop) * V / (287.05 * 293.15), rel=1e-6)
    assert math.isfinite(s["max_speed_m_s"])
