"""Piston drives (issue 18): the cylinder–crank of the air bike (review Fig. 14) and the
converted engine with valve timing (Fig. 17), checked against hand calculations of the
indicator diagram, the cylinder air laws (review eq. 36) and the slider-crank kinematics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from airtank.calc.cylinders import cylinder_air
from airtank.errors import InputError
from airtank.vehicle import (
    HighPressureTank,
    PistonMotor,
    Regulator,
    SpeedProfile,
    Transmission,
    VehicleBody,
    simulate,
)
from airtank.vehicle.piston import crank_kinematics

PA = 1e5
R, KAPPA = 287.05, 1.4


def cyl(**kw):
    base = dict(bore=0.032, stroke=0.05, free_speed_ref=600.0, rod=0.012, p_atm=PA)
    base.update(kw)
    return PistonMotor(**base)


def test_double_acting_full_admission_work_and_torque_by_hand():
    c = cyl(connecting_rod=0.12)
    ps = 7e5
    Ae, Ar = math.pi / 4 * 0.032**2, math.pi / 4 * (0.032**2 - 0.012**2)
    # indicator diagram without expansion: a rectangle (p_s - p_a) x swept volume, each side
    assert c.work_per_rev(ps) == pytest.approx((ps - PA) * (Ae + Ar) * 0.05, rel=1e-12)
    cy = c.cycle(ps, points=7201)
    th = np.radians(cy["angle_deg"])
    tq = np.asarray(cy["torque_Nm"])
    # mean torque over the revolution = work / 2 pi (trapezoid over 7201 points: 1e-6)
    assert cy["mean_torque_Nm"] == pytest.approx(c.work_per_rev(ps) / (2 * math.pi), rel=1e-6)
    # the review's hand formula: mean torque over one stroke (half a turn) = p A s / pi
    half = th <= math.pi + 1e-12
    mean_extend = np.trapezoid(tq[half], th[half]) / math.pi
    assert mean_extend == pytest.approx((ps - PA) * Ae * 0.05 / math.pi, rel=1e-6)
    mean_retract = np.trapezoid(tq[~half], th[~half]) / (th[-1] - th[~half][0])
    assert mean_retract == pytest.approx((ps - PA) * Ar * 0.05 / math.pi, rel=2e-3)  # grid starts 0.05° late
    # torque vanishes at the dead centres, peaks near 90° where dx/dθ ≈ r
    assert abs(tq[0]) < 1e-9 and tq[1800] == pytest.approx((ps - PA) * Ae * 0.025 * 1.0, rel=0.01)


def test_air_per_cycle_is_swept_volume_times_pressure_ratio():
    c = cyl()
    ps = 7e5
    Vs = math.pi / 4 * (2 * 0.032**2 - 0.012**2) * 0.05
    assert c.free_air_per_rev(ps) == pytest.approx(Vs * ps / PA, rel=1e-12)
    # the review's eq. (36) as calc.cylinders implements it: the same law
    assert c.free_air_per_rev(ps) == pytest.approx(cylinder_air(0.032, 0.012, 0.05, ps, ps, p_atm=PA)["free_air_m3"],
                                                   rel=1e-12)
    # dead volume: filled to p_s, but it already holds air at the back pressure
    V0 = 5e-6
    d = cyl(dead_volume=V0)
    assert d.free_air_per_rev(ps) == pytest.approx((Vs * ps + 2 * V0 * (ps - PA)) / PA, rel=1e-12)
    assert d.air_per_rev(ps, 293.15) == pytest.approx(d.free_air_per_rev(ps) * PA / (R * 293.15), rel=1e-3)


def test_expansion_indicator_diagram_closed_form_and_numeric_loop():
    """Converted engine: admission to the cut-off, p V^n expansion, exhaust; the work from the
    closed form of the indicator diagram and from a numerical loop integral ∮p dV."""
    bore, s, V0, phi, ps = 0.07, 0.065, 25e-6, 0.3, 11e5
    e = PistonMotor(bore, s, 6000.0, dead_volume=V0, double_acting=False, cutoff=phi, expansion="adiabatic",
                    connecting_rod=0.11, p_atm=PA, max_pressure=13e5)
    A = math.pi / 4 * bore**2
    Vs = A * s
    V1, V2 = V0 + phi * Vs, V0 + Vs
    p2 = ps * (V1 / V2) ** KAPPA
    W_hand = ps * phi * Vs + (ps * V1 - p2 * V2) / (KAPPA - 1) - PA * Vs
    assert e.work_per_rev(ps) == pytest.approx(W_hand, rel=1e-12)
    # numeric ∮ p dV over the expansion stroke (the exhaust stroke gives -p_b V_s)
    x = np.linspace(0, s, 200001)
    V = V0 + A * x
    p = np.where(V <= V1, ps, ps * (V1 / V) ** KAPPA)
    W_num = np.trapezoid(p, V) - PA * Vs
    assert e.work_per_rev(ps) == pytest.approx(W_num, rel=1e-6)
    # isothermal expansion from the registry: n = 1, W = p_s V1 (1 + ln V2/V1) - p_s V0 - p_b V_s
    i = PistonMotor(bore, s, 6000.0, dead_volume=V0, double_acting=False, cutoff=phi, expansion="isothermal",
                    p_atm=PA, max_pressure=13e5)
    assert i.work_per_rev(ps) == pytest.approx(ps * phi * Vs + ps * V1 * math.log(V2 / V1) - PA * Vs, rel=1e-12)
    # polytropic n = 1.2
    n = 1.2
    q = PistonMotor(bore, s, 6000.0, dead_volume=V0, double_acting=False, cutoff=phi, expansion="polytropic", n=n,
                    p_atm=PA, max_pressure=13e5)
    p2n = ps * (V1 / V2) ** n
    assert q.work_per_rev(ps) == pytest.approx(ps * phi * Vs + (ps * V1 - p2n * V2) / (n - 1) - PA * Vs, rel=1e-12)
    # the crank-angle torque averages to the same work
    cy = e.cycle(ps, points=14401)
    assert cy["mean_torque_Nm"] == pytest.approx(W_hand / (2 * math.pi), rel=1e-5)


def test_efficiency_against_cutoff_closed_forms():
    ps, T = 8e5, 293.15
    w_ad = KAPPA / (KAPPA - 1) * R * T * (1 - (PA / ps) ** ((KAPPA - 1) / KAPPA))
    # full admission: η = (p_s - p_a) V_s / (m w_ad), m = p_s V_s / (R T)
    full = PistonMotor(0.05, 0.1, 300.0, double_acting=False, p_atm=PA)
    assert full.indicated_efficiency(ps, T) == pytest.approx((ps - PA) * R * T / (ps * w_ad), rel=1e-12)
    # the cut-off that expands adiabatically exactly to the back pressure: the ideal expander, η = 1
    ideal = PistonMotor(0.05, 0.1, 300.0, double_acting=False, cutoff=(PA / ps) ** (1 / KAPPA), p_atm=PA)
    assert ideal.indicated_efficiency(ps, T) == pytest.approx(1.0, rel=1e-12)
    # earlier cut-off over-expands (below p_b), later throws away expansion: both less
    for phi in (0.1, 0.5):
        m = PistonMotor(0.05, 0.1, 300.0, double_acting=False, cutoff=phi, p_atm=PA)
        assert m.indicated_efficiency(ps, T) < 1.0


def test_crank_kinematics_against_geometry():
    r, rod = 0.025, 0.12
    th = 1.0
    x, dx = crank_kinematics(th, 2 * r, rod)
    # crank pin at (r sinθ, -r cosθ) from the crank centre; the rod's far end on the axis
    pin_y = r * math.cos(th)
    x_geo = (r + rod) - (pin_y + math.sqrt(rod**2 - (r * math.sin(th)) ** 2))
    assert x == pytest.approx(x_geo, rel=1e-12)
    h = 1e-6
    assert dx == pytest.approx((crank_kinematics(th + h, 2 * r, rod)[0] - crank_kinematics(th - h, 2 * r, rod)[0]) / (2 * h),
                               rel=1e-7)


def test_vehicle_run_with_cylinder_crank_by_hand():
    """Constant speed, isothermal ideal tank, no valve: the motor's throttled supply follows
    from the torque balance (work linear in p_s), the air from eq. 36; range = v Δm / ṁ."""
    c = cyl(mechanical_efficiency=0.9)
    body = VehicleBody(120.0, 0.508, 0.01, 0.6, rho_air=1.2)
    tr = Transmission(1.0, 0.97)
    v, T = 15 / 3.6, 293.15
    tank = HighPressureTank(9e-3, 101e5, count=2, gas="ideal", thermal="isothermal", T0=T)
    reg = Regulator(7.3e5, 1e5)
    r = simulate(body, c, tr, tank, reg, SpeedProfile.constant(v), points=20, p_atm=PA, T_amb=T)
    F = 120 * 9.80665 * 0.01 + 0.5 * 1.2 * 0.6 * v**2
    n = 60 * v / (math.pi * 0.508)
    Treq = F * 0.254 / 0.97
    W = Treq * 2 * math.pi / (0.9 * (1 - n / 600.0))           # work per revolution needed
    Ae, Ar = math.pi / 4 * 0.032**2, math.pi / 4 * (0.032**2 - 0.012**2)
    Vs = (Ae + Ar) * 0.05
    p_in = (W + PA * Vs) / Vs                                   # full admission: W = (p_s - p_a) V_s
    qm = Vs * p_in / (R * T) * n / 60
    dm = 18e-3 * (101e5 - 8.3e5) / (R * T)
    assert r.summary["stop_reason"] == "tank_below_set_pressure"
    assert r.summary["range_m"] == pytest.approx(v * dm / qm, rel=1e-6)
    assert r.p_motor[1] == pytest.approx(p_in, rel=1e-9)
    assert r.summary["motor_kind"] == "cylinder-crank"


@pytest.mark.parametrize("kw, param", [
    (dict(cutoff=1.5), "cutoff"), (dict(rod=0.04), "rod"), (dict(expansion="heat-transfer"), "expansion"),
    (dict(expansion="polytropic"), "n"), (dict(cylinders=0), "cylinders"), (dict(connecting_rod=0.01), "connecting_rod"),
    (dict(cutoff=0.01, double_acting=False), "cutoff"),
])
def test_bad_piston_inputs_name_the_parameter(kw, param):
    with pytest.raises(InputError) as e:
        cyl(**kw)
    assert e.value.param == param
