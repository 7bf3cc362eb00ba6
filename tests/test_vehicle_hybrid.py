"""Issue 18 vehicle items: regenerative braking of the pneumatic hybrid (review Fig. 18), the
shipped ECE-15 cycle (against the regulation's stated distance), the HTB's human + air
mode, the air heater before the motor (review §7.4) and the motor efficiency the review's
HTB figures imply — each against a hand calculation or a published figure."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from airtank.errors import InputError
from airtank.vehicle import (
    AirMotor,
    Heater,
    HighPressureTank,
    Regen,
    Regulator,
    SpeedProfile,
    Transmission,
    VehicleBody,
    simulate,
)
from airtank.vehicle.case import load_case, parse_case, run_case
from airtank.vehicle.cycles import standard_cycle
from airtank.vehicle.implied import implied_motor_efficiency

ROOT = Path(__file__).resolve().parents[1]
PA, T, R = 1e5, 293.15, 287.05


def motor():
    return AirMotor.from_power(500.0, stall_torque=20.0, consumption=10e-3, p_atm=PA)


def test_regen_recovers_the_kinetic_energy_by_hand():
    """No rolling or drag: braking from 5 m/s to 0 gives ½ M v² at the wheel, η_t of it at the
    engine; the compressor (adiabatic, η_c) pumps m = η_t ½ M v² η_c / w_ad(p) into a tank big
    enough to keep p constant; recovered exergy m R T ln(p/p_a) (isothermal ideal tank)."""
    body = VehicleBody(100.0, 0.5, 0.0, 0.0)
    tr = Transmission(3.0, 0.97)
    tank = HighPressureTank(1.0, 10e5, gas="ideal", thermal="isothermal", T0=T)
    rg = Regen(0.7, 11e5, process="adiabatic")
    prof = SpeedProfile.cycle([0, 10, 20], [0, 5, 0], repeat=False)
    r = simulate(body, motor(), tr, tank, Regulator(7.3e5, 1e5), prof, regen=rg, points=41, p_atm=PA, T_amb=T)
    s = r.summary
    assert s["stop_reason"] == "profile_end"
    p = s["p_tank_end_Pa"]
    e = 0.4 / 1.4
    w = R * T / e * ((p / PA) ** e - 1) / 0.7
    E_shaft = 0.97 * 0.5 * 100.0 * 25.0
    g = s["regen"]
    assert g["energy_braking_J"] == pytest.approx(1250.0, rel=1e-6)       # ½ M v² at the wheel
    assert g["energy_to_compressor_J"] == pytest.approx(E_shaft, rel=1e-6)
    assert g["air_recovered_kg"] == pytest.approx(E_shaft / w, rel=1e-4)    # p varies by 1e-5 in the run
    assert g["energy_recovered_J"] == pytest.approx(E_shaft / w * R * T * math.log(p / PA), rel=1e-4)
    # the tank gains mass while braking; conservation of the tank's mass holds with the inflow
    i = int(np.searchsorted(r.t, 10.5))
    assert np.all(np.diff(r.p_tank[i:]) > 0)
    assert abs(s["conservation"]["tank_mass_residual_kg"]) < 1e-9 * s["air_start_kg"]
    # stored-energy and recovered-energy time series are there (JSON keys with units)
    ser = r.series()
    assert ser["E_recovered_J"][-1] == pytest.approx(g["energy_recovered_J"], rel=1e-9)
    assert len(ser["E_stored_J"]) == len(ser["t_s"]) and "P_brake_W" in ser


def test_regen_refuses_a_relief_below_the_fill():
    with pytest.raises(InputError) as e:
        simulate(VehicleBody(100.0, 0.5), motor(), Transmission(3.0), HighPressureTank(1.0, 10e5, gas="ideal"),
                 Regulator(7.3e5, 1e5), SpeedProfile.constant(2.0), regen=Regen(0.7, 9e5), p_atm=PA)
    assert e.value.param == "max_pressure"
    with pytest.raises(InputError):
        Regen(1.2, 9e5)


def test_ece15_is_the_regulation_table():
    p = standard_cycle("ECE-15")
    # hand: the trapezoids of the operation table, in km/h·s
    kmh_s = (4 * 7.5 + 8 * 15 + 2 * 12.5 + 3 * 5 + 5 * 7.5 + 2 * 15 + 5 * 23.5 + 24 * 32 + 8 * 21 + 3 * 5
             + 5 * 7.5 + 2 * 15 + 9 * 25 + 2 * 35 + 8 * 42.5 + 12 * 50 + 8 * 42.5 + 13 * 35 + 2 * 35 + 7 * 22.5 + 3 * 5)
    d = float(np.trapezoid(p.v, p.t))
    assert d == pytest.approx(kmh_s / 3.6, rel=1e-12)
    # UN ECE R83: "theoretical distance covered per cycle: 1.013 km", "average speed 19 km/h",
    # 195 s; the operation table gives 0.5 % more (see airtank.vehicle.cycles): 1 %
    assert p.period == 195.0 and d == pytest.approx(1013.0, rel=0.01)
    assert d / 195 * 3.6 == pytest.approx(19.0, abs=0.5)
    assert max(p.v) * 3.6 == pytest.approx(50.0)
    with pytest.raises(InputError):
        standard_cycle("WLTP-9")


def test_pedal_shares_the_load_by_hand():
    body = VehicleBody(120.0, 0.508, 0.01, 0.6)
    tr = Transmission(3.0, 0.97)
    v = 15 / 3.6
    F = 120 * 9.80665 * 0.01 + 0.5 * 1.2 * 0.6 * v**2
    tank = HighPressureTank(9e-3, 101e5, count=2, gas="ideal", T0=T)
    kw = dict(points=5, p_atm=PA, T_amb=T)
    P_h = 0.5 * F * v
    r = simulate(body, motor(), tr, tank, Regulator(7.3e5, 1e5), SpeedProfile.constant(v), pedal=P_h, **kw)
    assert r.motor_torque[0] == pytest.approx((F - P_h / v) * 0.254 / (3 * 0.97), rel=1e-9)
    s = r.summary
    assert s["pedal"]["energy_pedal_J"] == pytest.approx(P_h * s["travel_time_s"], rel=1e-6)
    # the rider gives all the load: no air is used, the run reaches t_max
    r2 = simulate(body, motor(), tr, tank, Regulator(7.3e5, 1e5), SpeedProfile.constant(v), pedal=1.01 * F * v,
                  t_max=600.0, **kw)
    assert r2.summary["stop_reason"] == "t_max" and r2.summary["air_used_kg"] == pytest.approx(0.0, abs=1e-12)
    assert r2.summary["pedal"]["pedal_share"] == pytest.approx(1.0, rel=1e-9)


@pytest.mark.parametrize("use_piston", [False, True])
def test_heater_range_gain_is_the_temperature_ratio(use_piston):
    """A displacement machine fills the same volumes: at the same torque it takes T_a/T_M of
    the air mass (ideal gas), so with an isothermal ideal tank the range grows by T_M/T_a
    exactly; the heat is m c_p (T_M - T_a)."""
    from airtank.vehicle import PistonMotor

    mo = PistonMotor(0.032, 0.05, 600.0, rod=0.012, p_atm=PA) if use_piston else motor()
    body = VehicleBody(120.0, 0.508, 0.01, 0.6)
    tr = Transmission(1.0 if use_piston else 3.0, 0.97)
    tank = HighPressureTank(9e-3, 51e5, count=2, gas="ideal", T0=T)
    h = Heater("exhaust", 0.75, T + 100.0)
    T_m = T + 0.75 * 100.0
    kw = dict(points=5, p_atm=PA, T_amb=T)
    a = simulate(body, mo, tr, tank, Regulator(7.3e5, 1e5), SpeedProfile.constant(4.0), **kw)
    b = simulate(body, mo, tr, tank, Regulator(7.3e5, 1e5), SpeedProfile.constant(4.0), heater=h, **kw)
    assert b.summary["range_m"] / a.summary["range_m"] == pytest.approx(T_m / T, rel=1e-7)
    dm = b.summary["air_to_motor_kg"]
    assert b.summary["heater"]["heat_J"] == pytest.approx(dm * 3.5 * R * (T_m - T), rel=1e-6)
    assert b.summary["heater"]["fuel_J"] == 0.0


def test_heater_inputs():
    assert Heater("fuel", 0.5, 600.0, 0.8).fuel_factor() == pytest.approx(1.25)
    for args, param in ((("ambient", 0.5, 300.0), "source"), (("fuel", 1.5, 600.0), "effectiveness"),
                        (("gas", 0.5, 600.0), "source")):
        with pytest.raises(InputError) as e:
            Heater(*args)
        assert e.value.param == param
    with pytest.raises(InputError):
        Heater("exhaust", 0.5, 280.0).outlet(293.15)     # would cool the air


def test_implied_motor_efficiency_by_hand_and_the_issue_figure():
    data = {"vehicle": {"mass": "120 kg", "wheel_diameter": "20 in", "rolling_coefficient": 0.01,
                        "drag_area": "0.6 m2"},
            "transmission": {"ratio": 3, "efficiency": 0.97},
            "motor": {"max_power": "250 W", "stall_torque": "17.2 N*m", "consumption": "6 L/s ANR"},
            "tank": {"volume": "9 L", "count": 2, "pressure": "250 bar(g)", "gas": "ideal", "temperature": "20 degC"},
            "regulator": {"set_pressure": "6.3 bar(g)", "min_drop": "1 bar"},
            "site": {"ambient_temperature": "20 degC"},
            "profile": {"speed": "15 km/h"}}
    c = parse_case(data)
    d = implied_motor_efficiency(c, travel_time=1800.0, distance=7500.0, motor_power=250.0)
    pa = 101325.0
    dm = 18e-3 * ((250e5 + pa) - (7.3e5 + pa)) / (R * T)
    ps = 6.3e5 + pa
    w = 3.5 * R * T * (1 - (pa / ps) ** (1 / 3.5))
    assert d["air_deliverable_kg"] == pytest.approx(dm, rel=1e-9)
    assert d["efficiency_motor_power"] == pytest.approx(250 * 1800 / (dm * w), rel=1e-9)
    v = 7500 / 1800
    F = 120 * 9.80665 * 0.01 + 0.5 * (pa / (R * T)) * 0.6 * v**2
    assert d["efficiency_road_load"] == pytest.approx(F * 7500 / 0.97 / (dm * w), rel=1e-9)
    # the HTB example (real gas): issue 18 says the review's figures imply "near 0.7"
    htb = implied_motor_efficiency(load_case(ROOT / "examples" / "vehicle-htb.toml"), travel_time=1800.0,
                                   distance=7500.0, motor_power=250.0)
    assert 0.65 < htb["efficiency_motor_power"] < 0.8


def test_case_keys_for_the_new_drives():
    base = {"vehicle": {"mass": "120 kg", "wheel_diameter": "20 in"},
            "transmission": {"ratio": 1},
            "tank": {"volume": "9 L", "pressure": "200 bar(g)"},
            "regulator": {"set_pressure": "6 bar(g)"}, "profile": {"standard": "ECE-15"}}
    cylinder = {"bore": "32 mm", "stroke": "50 mm", "free_speed": "600 rpm"}
    c = parse_case({**base, "cylinder": cylinder, "pedal": {"power": "40 W"},
                    "heater": {"source": "exhaust", "effectiveness": 0.5, "temperature": "90 degC"},
                    "regen": {"efficiency": 0.6, "max_pressure": "250 bar(g)"}})
    assert c.motor.kind == "cylinder-crank" and c.motor.double_acting and c.pedal == 40.0
    assert c.heater.T_hot == pytest.approx(363.15) and c.regen.efficiency == 0.6 and c.profile.period == 195.0
    e = parse_case({**base, "engine": {**cylinder, "inlet_closes": "90 deg", "cylinders": 2}})
    assert not e.motor.double_acting and e.motor.cutoff == pytest.approx(0.5)   # 90° = half stroke, no rod
    bad = [({**base, "cylinder": cylinder, "engine": cylinder}, "motor"),
           ({**base}, "motor"),
           ({**base, "engine": {**cylinder, "cutoff": 1.4}}, "engine.cutoff"),
           ({**base, "engine": {**cylinder, "cutoff": 0.3, "inlet_closes": "60 deg"}}, "engine.cutoff"),
           ({**base, "cylinder": cylinder, "heater": {"source": "ambient", "effectiveness": 0.5,
                                                       "temperature": "20 degC"}}, "heater.source"),
           ({**base, "cylinder": {**cylinder, "expansion": "heat-transfer"}}, "cylinder.expansion"),
           ({**base, "cylinder": cylinder, "profile": {"standard": "ECE-15", "speed": "5 km/h"}}, "profile")]
    for data, key in bad:
        with pytest.raises(InputError) as exc:
            parse_case(data)
        assert exc.value.param == key, (key, exc.value.message)


def test_the_example_cases_parse():
    for name in ("vehicle-airbike.toml", "vehicle-engine.toml", "vehicle-hybrid.toml", "vehicle-htb-pedal.toml"):
        c = load_case(ROOT / "examples" / name)
        assert c.title


def test_airbike_example_runs_with_its_cycle():
    r = run_case(ROOT / "examples" / "vehicle-airbike.toml")
    s = r.summary
    pc = s["piston"]
    # 32/12 x 50 mm double-acting at 6.3 bar(g), full admission: W = (p_s - p_a)(A_e + A_r) s
    Ae, Ar = math.pi / 4 * 0.032**2, math.pi / 4 * (0.032**2 - 0.012**2)
    assert pc["work_per_rev_J"] == pytest.approx(6.3e5 * (Ae + Ar) * 0.05, rel=1e-9)
    assert len(pc["cycle"]["angle_deg"]) == 73 and pc["cycle"]["torque_Nm"][0] == pytest.approx(0.0, abs=1e-9)
    assert s["range_m"] == pytest.approx(s["travel_time_s"] * 15 / 3.6, rel=1e-9)


def test_regen_with_a_piston_engine_is_limited_by_its_swept_volume():
    """The engine as a compressor takes in at most V_sw ρ_a n/60: a tiny engine braking a heavy
    vehicle pumps exactly that (hand: ∫ n dt over the braking = the wheel's turns × i)."""
    from airtank.vehicle import PistonMotor

    eng = PistonMotor(0.04, 0.02, 3000.0, double_acting=False, p_atm=PA, max_pressure=12e5)
    body = VehicleBody(2000.0, 0.5, 0.0, 0.0)
    tr = Transmission(3.0, 0.97)
    tank = HighPressureTank(1.0, 10e5, gas="ideal", thermal="isothermal", T0=T)
    prof = SpeedProfile.cycle([0, 100, 110, 120], [0, 1.0, 1.0, 0], repeat=False)
    r = simulate(body, eng, tr, tank, Regulator(6e5, 1e5), prof, regen=Regen(0.7, 11e5), points=41, p_atm=PA, T_amb=T)
    turns = 3.0 * (0.5 * 1.0 * 10.0) / (math.pi * 0.5)       # engine revolutions while braking
    m_cap = eng.swept_volume * PA / (R * T) * turns
    assert r.summary["regen"]["air_recovered_kg"] == pytest.approx(m_cap, rel=1e-4)
    assert r.summary["regen"]["energy_to_compressor_J"] < 0.97 * 0.5 * 2000.0 * 1.0   # the rest: friction brakes
