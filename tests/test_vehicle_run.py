"""The vehicle simulation end to end (issue 5) against closed forms, CoolProp and the
conservation laws."""

from __future__ import annotations

import math

import numpy as np
import pytest

from airtank.constants import G0, R_AIR
from airtank.errors import InputError
from airtank.flow.components import ISO6358
from airtank.vehicle import (
    AirMotor,
    BufferTank,
    CorrectionTable,
    HighPressureTank,
    Regulator,
    SpeedProfile,
    Transmission,
    VehicleBody,
    ebike_comparison,
    max_speed,
    range_vs_speed,
    simulate,
)

BAR = 1e5
PA = 101325.0
T0 = 293.15

#: a table whose speed factor is 1 and whose torque and air factors are equal and linear in
#: gauge pressure: the throttled operating point then has a closed form
LINEAR = CorrectionTable((1 * BAR, 6.3 * BAR, 7.3 * BAR), (1.0, 1.0, 1.0), (0.2, 1.0, 1.0 + 0.8 / 5.3),
                         (0.2, 1.0, 1.0 + 0.8 / 5.3), 6.3 * BAR, name="linear test table")


def _parts(c=0.05, cda=0.0, q_ref=0.03, table=LINEAR):
    body = VehicleBody(100.0, 0.5, c, cda)
    motor = AirMotor(20.0, 600.0, consumption=q_ref, table=table)
    trans = Transmission(3.0, 0.95)
    return body, motor, trans


def _closed_form_qm(body, motor, trans, v):
    """Consumption at constant speed on the level, by hand: torque factor f from the linear
    law T = T_s f (1 - n/n0); air factor = f (LINEAR table); q = q_ref f n/(n0/2)."""
    F = body.mass * G0 * body.rolling + 0.5 * body.rho_air * body.cda * v * v
    n = 60 * v / (math.pi * body.wheel_diameter) * trans.ratio
    T_req = F * body.wheel_diameter / 2 / (trans.ratio * trans.efficiency)
    f = T_req / (20.0 * (1 - n / 600.0))
    return F, motor.consumption * f * n / 300.0


def test_constant_speed_isothermal_matches_closed_form():
    body, motor, trans = _parts()
    v = 2.0
    tank = HighPressureTank(10e-3, 200 * BAR, gas="ideal", thermal="isothermal")
    reg = Regulator(PA + 6.3 * BAR, 1 * BAR)
    r = simulate(body, motor, trans, tank, reg, SpeedProfile.constant(v), points=20)
    F, qm = _closed_form_qm(body, motor, trans, v)
    dm = (200 * BAR - reg.p_stop) * 10e-3 / (R_AIR * T0)
    t = dm / qm
    s = r.summary
    assert s["stop_reason"] == "tank_below_set_pressure"
    assert s["travel_time_s"] == pytest.approx(t, rel=1e-6)        # event location
    assert s["range_m"] == pytest.approx(v * t, rel=1e-6)
    assert s["energy_wheel_J"] == pytest.approx(F * v * t, rel=1e-6)
    assert s["energy_shaft_J"] == pytest.approx(F * v * t / 0.95, rel=1e-6)   # wheel = η × shaft
    assert s["air_used_kg"] == pytest.approx(dm, rel=1e-6)
    # energy: ideal isothermal exergy V[p ln(p/pa) - (p - pa)] (closed form)
    X = lambda p: 10e-3 * (p * math.log(p / PA) - (p - PA))  # noqa: E731
    assert s["energy_stored_J"] == pytest.approx(X(200 * BAR), rel=1e-9)
    assert s["energy_used_J"] == pytest.approx(X(200 * BAR) - X(reg.p_stop), rel=1e-6)
    assert s["efficiency"] == pytest.approx(F * v * t / s["energy_used_J"], rel=1e-6)
    # the constant-speed identity: range = wheel energy / road-load force
    assert s["range_m"] == pytest.approx(s["energy_wheel_J"] / F, rel=1e-6)
    # series: constant speed and power, pressure falls monotonically, soc 1 → 0
    assert np.allclose(r.speed, v) and np.all(np.diff(r.p_tank) < 0)
    assert r.soc[0] == pytest.approx(1.0) and r.soc[-1] == pytest.approx(0.0, abs=1e-12)
    assert np.allclose(r.P_wheel, F * v, rtol=1e-9)


def test_twice_the_air_twice_the_time_real_gas():
    import CoolProp.CoolProp as CP

    body, motor, trans = _parts()
    reg = Regulator(PA + 6.3 * BAR, 1 * BAR)
    prof = SpeedProfile.constant(2.0)
    t1 = simulate(body, motor, trans, HighPressureTank(9e-3, 300 * BAR), reg, prof, points=5).travel_time_s
    t2 = simulate(body, motor, trans, HighPressureTank(9e-3, 300 * BAR, count=2), reg, prof,
                  points=5).travel_time_s
    assert t2 / t1 == pytest.approx(2.0, rel=1e-6)                      # twice the volume
    # half the pressure is not half the air: the ratio follows CoolProp's densities
    t3 = simulate(body, motor, trans, HighPressureTank(9e-3, 150 * BAR), reg, prof, points=5).travel_time_s
    rho = lambda p: CP.PropsSI("D", "P", p, "T", T0, "Air")  # noqa: E731
    expect = (rho(300 * BAR) - rho(reg.p_stop)) / (rho(150 * BAR) - rho(reg.p_stop))
    assert t1 / t3 == pytest.approx(expect, rel=1e-6)
    ideal = (300 * BAR - reg.p_stop) / (150 * BAR - reg.p_stop)
    assert abs(t1 / t3 / ideal - 1) > 0.04      # the real-gas correction is not negligible


def test_adiabatic_tank_follows_isentrope_and_conserves_energy():
    """Outside reference: the gas left in an adiabatic tank expands isentropically
    (CoolProp entropy at start and end agree); the tank's energy balance closes."""
    import CoolProp.CoolProp as CP

    body, motor, trans = _parts()
    reg = Regulator(PA + 6.3 * BAR, 20 * BAR)
    prof = SpeedProfile.constant(2.0)
    r = simulate(body, motor, trans, HighPressureTank(9e-3, 300 * BAR, thermal="adiabatic"), reg, prof,
                 points=5)
    s = r.summary
    rho_e = s["air_end_kg"] / 9e-3
    s0 = CP.PropsSI("S", "P", 300 * BAR, "T", T0, "Air")
    s1 = CP.PropsSI("S", "D", rho_e, "T", s["T_tank_end_K"], "Air")
    assert s1 == pytest.approx(s0, abs=1e-3)              # J/(kg K), of about 3000
    assert s["T_tank_end_K"] < 200.0
    c = s["conservation"]
    assert abs(c["tank_energy_residual_J"]) < 1e-9 * s["air_start_kg"] * 3e5
    assert abs(c["tank_mass_residual_kg"]) < 1e-12 * s["air_start_kg"]
    # heat transfer lies between adiabatic and isothermal
    t_ht = simulate(body, motor, trans, HighPressureTank(9e-3, 300 * BAR, thermal="heat-transfer"), reg, prof,
                    points=5)
    t_iso = simulate(body, motor, trans, HighPressureTank(9e-3, 300 * BAR), reg, prof, points=5)
    assert s["travel_time_s"] < t_ht.travel_time_s < t_iso.travel_time_s
    ch = t_ht.summary["conservation"]
    assert abs(ch["tank_energy_residual_J"]) < 1e-8 * s["air_start_kg"] * 3e5


def test_max_speed_is_the_linear_law_operating_point():
    # level, no drag: constant load torque T_L, so n = n0 (1 - T_L/T_s) exactly (eq. 102)
    body, motor, trans = _parts()
    T_L = body.mass * G0 * body.rolling * body.wheel_diameter / 2 / (3.0 * 0.95)
    n = 600.0 * (1 - T_L / 20.0)
    v = n / 3.0 * math.pi * 0.5 / 60
    assert max_speed(body, motor, trans, PA + 6.3 * BAR) == pytest.approx(v, rel=1e-9)


def test_limits_give_clear_errors():
    body, motor, trans = _parts()
    tank = HighPressureTank(10e-3, 200 * BAR, gas="ideal")
    reg = Regulator(PA + 6.3 * BAR, 1 * BAR)
    with pytest.raises(InputError, match="grade") as e:
        simulate(body, motor, trans, tank, reg, SpeedProfile.constant(1.0, grade=0.5))
    assert e.value.param == "grade"
    with pytest.raises(InputError, match="beyond its free speed"):
        simulate(body, motor, trans, tank, reg, SpeedProfile.constant(6.0))
    with pytest.raises(InputError, match="not above the regulator set pressure"):
        simulate(body, motor, trans, HighPressureTank(10e-3, 7 * BAR, gas="ideal"), reg,
                 SpeedProfile.constant(1.0))
    with pytest.raises(InputError, match="above the motor's correction table"):
        simulate(body, motor, trans, tank, Regulator(PA + 9 * BAR), SpeedProfile.constant(1.0))
    with pytest.raises(InputError, match="acceleration"):
        simulate(body, motor, trans, tank, reg, SpeedProfile.cycle([0, 1, 10], [0, 2, 0], repeat=False))
    # an acceleration the motor manages at standstill but not at the end of the ramp, where
    # its torque has fallen along eq. 102: refused at the end of that segment
    vmax = max_speed(body, motor, trans, reg.set_pressure)
    ramp = SpeedProfile.cycle([0, 20, 40, 50], [0, 0.95 * vmax, 0.95 * vmax, 0], repeat=False)
    a = 0.95 * vmax / 20
    T_start = (body.force(0.0, a, 0.0) * 0.25) / (3 * 0.95)
    assert T_start < motor.stall(reg.set_pressure)               # fine at standstill
    with pytest.raises(InputError, match="at t = 20 s of the speed table with acceleration"):
        simulate(body, motor, trans, tank, reg, ramp)


def test_regulator_capacity_ends_the_run_where_capacity_meets_demand():
    body, motor, trans = _parts()
    cap = ISO6358(0.05e-8, 0.3)
    reg = Regulator(PA + 6.3 * BAR, 0.0, cap)
    r = simulate(body, motor, trans, HighPressureTank(10e-3, 200 * BAR, gas="ideal"), reg,
                 SpeedProfile.constant(2.0), points=5)
    s = r.summary
    assert s["stop_reason"] == "regulator_capacity"
    _, qm = _closed_form_qm(body, motor, trans, 2.0)
    q_cap = cap.qm(s["p_tank_end_Pa"], T0, reg.set_pressure, T0)
    assert q_cap == pytest.approx(qm, rel=1e-6)
    # before the capacity runs out the tank pressure is well above set + drop
    assert s["p_tank_end_Pa"] > 1.5 * reg.set_pressure


def test_drive_cycle_with_buffer():
    body, motor, trans = _parts(c=0.02)
    cap = ISO6358(0.15e-8, 0.3)
    reg = Regulator(PA + 6.3 * BAR, 0.5 * BAR, cap)
    prof = SpeedProfile.cycle([0, 5, 25, 30, 40], [0, 2.5, 2.5, 0, 0])
    r = simulate(body, motor, trans, HighPressureTank(5e-3, 100 * BAR, gas="ideal"), reg, prof,
                 buffer=BufferTank(2e-3), points=2000)
    s = r.summary
    # distance = the integral of the piecewise-linear profile up to the end time
    T = s["travel_time_s"]
    tt = np.concatenate([np.arange(0, T, 40.0)[:, None] + np.array([0, 5, 25, 30, 40])]).ravel()
    tt = np.unique(np.append(tt[tt < T], T))
    vv = np.array([prof.state(t)[0] for t in tt])
    vv[-1] = prof.state(T - 1e-12)[0]
    assert s["range_m"] == pytest.approx(np.trapezoid(vv, tt), rel=1e-6)
    # the buffer carried the acceleration peaks the regulator could not: it dipped below the
    # set pressure and never rose above it
    assert r.p_buffer.min() < reg.set_pressure * 0.999
    assert r.p_buffer.max() <= reg.set_pressure * (1 + 1e-9)
    c = s["conservation"]
    assert abs(c["buffer_mass_residual_kg"]) < 1e-9 and abs(c["tank_mass_residual_kg"]) < 1e-12
    # no air while standing
    standing = (r.speed == 0) & (np.array([prof.state(t)[1] for t in r.t]) == 0)
    assert standing.any() and np.all(r.qm[standing] == 0)
    # without the buffer the same case stops at the first peak the regulator cannot pass
    r2 = simulate(body, motor, trans, HighPressureTank(5e-3, 100 * BAR, gas="ideal"), reg, prof, points=5)
    assert r2.summary["stop_reason"] == "regulator_capacity"
    assert r2.summary["range_m"] < s["range_m"]


def test_ebike_closed_form_and_review_e_tricycle():
    body = VehicleBody(120.0, 0.508, 0.01, 0.6)
    d = ebike_comparison(body, 25 / 3.6, 500 * 3600.0, 0.8)
    v = 25 / 3.6
    F = 120 * G0 * 0.01 + 0.5 * 1.2 * 0.6 * v * v
    assert d["range_m"] == pytest.approx(500 * 3600 * 0.8 / F, rel=1e-12)
    # the review: 500 Wh at 25 km/h → 40 km; our assumed tricycle gives 49 km (the review's
    # rider, mass and assistance share are not given) — within 25 %
    assert d["range_m"] == pytest.approx(40e3, rel=0.25)


def test_range_vs_speed_reports_unreachable_speeds():
    body, motor, trans = _parts()
    out = range_vs_speed([1.0, 2.0, 6.0], body, motor, trans, HighPressureTank(10e-3, 200 * BAR, gas="ideal"),
                         Regulator(PA + 6.3 * BAR, 1 * BAR))
    assert [("error" in e) for e in out] == [False, False, True]
    assert "free speed" in out[2]["error"]
    assert out[0]["range_m"] > 0 and out[1]["range_m"] > 0


def test_valve_limits_the_motor_pressure_where_its_flow_meets_the_consumption():
    from airtank.gas import get_gas
    from airtank.vehicle.model import _Model

    body, motor, trans = _parts()
    valve = ISO6358(0.3e-8, 0.3)
    reg = Regulator(PA + 6.3 * BAR, 1 * BAR)
    v_open = max_speed(body, motor, trans, reg.set_pressure)
    v_valve = max_speed(body, motor, trans, reg.set_pressure, valve=valve)
    assert v_valve < 0.99 * v_open
    md = _Model(body, motor, trans, HighPressureTank(1e-2, 100 * BAR, gas="ideal"), reg,
                SpeedProfile.constant(v_valve), valve, None, T0, PA)
    n = trans.motor_speed(60 * v_valve / (math.pi * body.wheel_diameter))
    p_in = md.p_in_max(reg.set_pressure, n)
    g = get_gas("air", "ideal")
    # fully open valve passes exactly what the motor takes at that inlet pressure (ISO 6358)
    assert valve.qm(reg.set_pressure, T0, p_in, T0, g) == pytest.approx(motor.mass_flow(n, p_in, T0, g), rel=1e-6)
    # and at the highest speed the motor's torque there equals the load (eq. 102 meets eq. 94-97)
    T_L = body.force(v_valve, 0, 0) * body.wheel_diameter / 2 / (trans.ratio * trans.efficiency)
    assert motor.torque(n, p_in) == pytest.approx(T_L, rel=1e-6)
