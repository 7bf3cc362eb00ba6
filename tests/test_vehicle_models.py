"""Vehicle model functions (issue 5): traction (eqs. 94-96), transmission (97), air motor
(98-103) against closed forms, REFERENCE.md §6 and CoolProp."""

from __future__ import annotations

import math

import numpy as np
import pytest

from airtank.constants import G0, R_AIR
from airtank.errors import InputError, ModelRangeError
from airtank.vehicle import ATLAS_COPCO, AirMotor, CorrectionTable, Transmission
from airtank.vehicle import motor as mo
from airtank.vehicle import traction as tr

BAR = 1e5
PA = 101325.0


# --- traction --------------------------------------------------------------------------
def test_eq94_rolling_is_Mgc_and_grade_adds_weight_component():
    # eq. 94 on the level: F = M g c exactly (algebra, rtol 1e-12)
    assert tr.tractive_force(3.0, 120.0, 0.012) == pytest.approx(120 * G0 * 0.012, rel=1e-12)
    # on a 10 % grade: M g (c cos θ + sin θ), θ = atan 0.1
    th = math.atan(0.1)
    assert tr.tractive_force(3.0, 120.0, 0.012, grade=0.1) == pytest.approx(
        120 * G0 * (0.012 * math.cos(th) + math.sin(th)), rel=1e-12)
    # drag ½ρCdA v² and inertia k_m M a add
    F = tr.tractive_force(10.0, 100.0, 0.0, cda=0.5, rho_air=1.2, a=0.2, k_m=1.05)
    assert F == pytest.approx(0.5 * 1.2 * 0.5 * 100 + 1.05 * 100 * 0.2, rel=1e-12)


def test_eq95_eq96_corrected_power_forms_agree_and_efficiency_divides():
    v, D, F = 15 / 3.6, 0.508, 23.4
    T = tr.wheel_torque(F, D)
    n = tr.wheel_speed_rpm(v, D)
    assert T == pytest.approx(F * D / 2, rel=1e-12)
    assert n == pytest.approx(v / (math.pi * D) * 60, rel=1e-12)  # n_P = v/L (section 8.1)
    # corrected eq. 96: F v = π/30 T n (no "/60" with v in m/s)
    assert tr.wheel_power(F, v) == pytest.approx(math.pi / 30 * T * n, rel=1e-12)
    # the efficiency divides: required > wheel power (the review's multiply would give less)
    assert tr.required_power(F, v, 0.8) == pytest.approx(F * v / 0.8, rel=1e-12)
    assert tr.required_power(F, v, 0.8) > tr.wheel_power(F, v)


def test_traction_scalar_and_array_agree():
    v = np.array([1.0, 4.0, 9.0])
    arr = tr.tractive_force(v, 300.0, 0.01, cda=0.8, grade=0.03)
    for vi, Fi in zip(v, arr, strict=True):
        assert tr.tractive_force(float(vi), 300.0, 0.01, cda=0.8, grade=0.03) == pytest.approx(Fi, rel=1e-12)


def test_traction_errors():
    with pytest.raises(InputError, match="rolling resistance coefficient"):
        tr.rolling_force(100.0, 1.5)
    with pytest.raises(InputError, match="wheel diameter"):
        tr.wheel_torque(10.0, -0.5)
    with pytest.raises(InputError, match="efficiency"):
        tr.required_power(10.0, 2.0, 1.2)


# --- transmission ----------------------------------------------------------------------
def test_eq97_power_balance_wheel_equals_shaft_times_efficiency():
    t = Transmission(57 / 19, 0.97)
    T_P, n_P = 30.0, 150.0
    T_M, n_M = t.motor_torque(T_P), t.motor_speed(n_P)
    assert n_M / n_P == pytest.approx(3.0, rel=1e-12)                   # i = n_M/n_P
    P_wheel = math.pi / 30 * T_P * n_P
    P_shaft = math.pi / 30 * T_M * n_M
    assert P_wheel == pytest.approx(0.97 * P_shaft, rel=1e-12)
    assert Transmission(3.0, 1.0).motor_torque(T_P) == pytest.approx(T_P / 3.0, rel=1e-12)  # T_P/T_M = i
    assert t.motor_torque(-5.0) == 0.0                                  # braking is not the motor's


def test_transmission_errors():
    with pytest.raises(InputError, match="ratio"):
        Transmission(0.0)
    with pytest.raises(InputError, match=r"outside \(0, 1\]"):
        Transmission(3.0, 1.1)


# --- air motor -------------------------------------------------------------------------
def _motor(**kw):
    return AirMotor.from_power(250.0, stall_torque=17.2, consumption=7.7e-3, **kw)


def test_linear_law_max_power_at_half_free_speed_and_stall_twice_torque_at_max_power():
    m = _motor()
    p = m.p_ref
    n0 = m.free_speed(p)
    n = np.linspace(0, n0, 20001)
    P = np.array([m.power(x, p) for x in n])
    k = int(np.argmax(P))
    assert n[k] == pytest.approx(n0 / 2, abs=n0 / 20000)             # grid resolution
    assert P[k] == pytest.approx(250.0, rel=1e-7)                   # P_max = π/30 T_s n0/4
    assert m.stall(p) == pytest.approx(2 * m.torque(n0 / 2, p), rel=1e-12)  # REFERENCE §6
    # eq. 103 function agrees with the class
    assert mo.linear_power(n[k], m.stall(p), n0) == pytest.approx(P[k], rel=1e-12)


@pytest.mark.parametrize("row", range(6))
def test_pressure_correction_reproduces_reference_table(row):
    # REFERENCE.md §6 (Atlas Copco, relative to 6.3 bar(g)): torque, speed, air columns exactly
    bar_g = [3, 4, 5, 6, 6.3, 7][row]
    ref = {3: (0.33, 0.73, 0.48, 0.44), 4: (0.51, 0.85, 0.63, 0.61), 5: (0.71, 0.93, 0.79, 0.77),
           6: (0.94, 0.99, 0.95, 0.96), 6.3: (1.0, 1.0, 1.0, 1.0), 7: (1.13, 1.01, 1.09, 1.11)}[bar_g]
    m = _motor()
    p = PA + bar_g * BAR
    assert m.stall(p) / m.stall(m.p_ref) == pytest.approx(ref[2], rel=1e-12)
    assert m.free_speed(p) / m.free_speed(m.p_ref) == pytest.approx(ref[1], rel=1e-12)
    q = m.mass_flow(m.free_speed(p) / 2, p) / m.mass_flow(m.free_speed(m.p_ref) / 2, m.p_ref)
    assert q == pytest.approx(ref[3], rel=1e-12)
    # the power column follows from torque × speed only within 7 %: the table itself is not
    # exactly self-consistent (e.g. 3 bar: 0.48 × 0.73 = 0.350 vs 0.33)
    assert m.max_power(p) / m.max_power(m.p_ref) == pytest.approx(ref[0], rel=0.07)


def test_correction_below_and_above_table():
    # below the table: torque ∝ gauge pressure, speed held, air keeps the efficiency of the
    # 3 bar(g) row (efficiency ∝ torque/(air × adiabatic work factor w))
    f_lo = ATLAS_COPCO.factors(1.5 * BAR, PA)
    w = lambda pg: 1 - (PA / (PA + pg)) ** (0.4 / 1.4)  # noqa: E731
    assert f_lo == pytest.approx((0.73, 0.48 / 2, 0.44 / 2 * w(3 * BAR) / w(1.5 * BAR)), rel=1e-12)
    m = _motor()
    eta = lambda p: m.max_power(p) / mo.compressed_air_power(m.mass_flow(m.free_speed(p) / 2, p), p)  # noqa: E731
    for pg in (0.3, 1.0, 2.0):
        assert eta(PA + pg * BAR) == pytest.approx(eta(PA + 3 * BAR), rel=1e-9)
    f_hi = ATLAS_COPCO.factors(7.5 * BAR)          # last segment extrapolated
    assert f_hi[1] == pytest.approx(1.09 + 0.5 * (1.09 - 1.0) / 0.7, rel=1e-12)
    with pytest.raises(ModelRangeError, match="above the correction table"):
        ATLAS_COPCO.factors(9 * BAR)
    with pytest.raises(InputError, match="must not fall"):
        CorrectionTable((3e5, 6e5), (1.0, 1.0), (0.5, 0.4), (0.5, 1.0), 6e5)


def test_eq98_displacement_consumption_matches_mass_form():
    Vg, n, pM, pN = 200e-6, 900.0, 7.3e5, 1.0e5
    qv = mo.air_consumption(Vg, n, pM, pN, 0.6, 0.9)
    assert qv == pytest.approx(0.6 / 0.9 * Vg * n / 60 * pM / pN, rel=1e-12)
    m = AirMotor(10.0, 2000.0, displacement=Vg, filling=0.6, flow_efficiency=0.9, p_atm=pN)
    # mass flow = δ/η_q V_g n/60 ρ(p_M) = free air q_vM × ρ(p_N, T) for the ideal gas
    T = 293.15
    assert m.mass_flow(n, pM, T) == pytest.approx(qv * pN / (R_AIR * T), rel=1e-12)
    with pytest.raises(InputError, match="filling coefficient"):
        mo.air_consumption(Vg, n, pM, pN, 1.5, 0.9)


def test_eq99_corrected_equals_isentropic_enthalpy_drop_from_coolprop():
    """P_CR/ṁ is the isentropic enthalpy drop p_M → p_N; CoolProp's real-gas value is
    an outside reference (0.6 % apart at 7 bar: the ideal form keeps κ = 1.4 and Z = 1 while
    the real expansion ends near 170 K; tolerance 1 %)."""
    import CoolProp.CoolProp as CP

    pM, T, pN = 7.3e5, 293.15, 1.01325e5
    st = CP.AbstractState("HEOS", "Air")
    st.update(CP.PT_INPUTS, pM, T)
    h1, s1 = st.hmass(), st.smass()
    st.update(CP.PSmass_INPUTS, pN, s1)
    dh = h1 - st.hmass()
    assert mo.compressed_air_power(1.0, pM, T, pN) == pytest.approx(dh, rel=1e-2)
    # the review's form with the free-air flow of eq. 98 overstates it by p_M/p_N
    qvN = 1.0 / (pN / (R_AIR * T))
    review = 1.4 / 0.4 * pM * qvN * (1 - (pN / pM) ** (0.4 / 1.4))
    assert review / mo.compressed_air_power(1.0, pM, T, pN) == pytest.approx(pM / pN, rel=1e-12)


def test_eq100_101():
    assert mo.shaft_power(10.0, 300.0, 0.9, 0.95) == pytest.approx(math.pi / 30 * 0.9 * 0.95 * 3000, rel=1e-12)
    assert mo.motor_efficiency(200.0, 800.0) == 0.25


def test_efficiency_map_is_bounded_and_highest_at_low_speed():
    m = _motor()
    p = m.p_ref
    n0 = m.free_speed(p)
    e_half = m.efficiency(n0 / 2, p)
    # linear law with consumption ∝ speed: η ∝ (1 - n/n0), twice at n → 0 what it is at n0/2
    assert m.efficiency(1e-6 * n0, p) == pytest.approx(2 * e_half, rel=1e-5)
    assert 0.2 < e_half < 0.4      # catalogue vane motors: 0.2-0.4 against the adiabatic reference
    for pg in (0.2, 1.0, 3.0, 5.0, 7.0, 7.9):
        pp = PA + pg * BAR
        assert 0 < m.efficiency(0.01 * m.free_speed(pp), pp) < 1


def test_throttled_operating_point():
    m = _motor()
    n = 300.0
    p = m.pressure_for(5.0, n, m.p_ref)
    assert p is not None and PA < p < m.p_ref
    assert m.torque(n, p) == pytest.approx(5.0, rel=1e-9)
    assert m.pressure_for(50.0, n, m.p_ref) is None          # more than the motor gives


def test_motor_errors():
    with pytest.raises(InputError, match="efficiency of"):      # more shaft power than the air has
        AirMotor.from_power(250.0, stall_torque=17.2, consumption=1e-4)
    with pytest.raises(InputError, match="at low speed"):      # fine at maximum power, not near stall
        AirMotor.from_power(250.0, stall_torque=17.2, consumption=3e-3)
    with pytest.raises(InputError, match="not both or neither"):
        AirMotor(10.0, 500.0)
    with pytest.raises(InputError, match="exactly one of"):
        AirMotor.from_power(250.0, stall_torque=10.0, free_speed=300.0, consumption=1e-2)
    with pytest.raises(InputError, match="stall torque"):
        AirMotor(-1.0, 500.0, consumption=1e-2)
