"""Issue 18 calculators: review eq. (6) mass balance, eq. (7) in the paper's form, the
inlet-temperature rule, eq. (90) as printed, eq. (54)/(56) literal charge form, and
humidity/condensate/drying.  Every expected value is a hand calculation or a published
table, written out in the test."""

from __future__ import annotations

import math

import pytest

from airtank.calc import humidity as hu
from airtank.calc import indicators as ind
from airtank.calc import solve
from airtank.calc.sizing import mass_change
from airtank.errors import InputError
from airtank.sim import closed

R = 287.05


def test_eq6_mass_change_is_the_ideal_gas_difference():
    # 1 m³ from 1.01325 bar(a), 20 °C to 8.01325 bar(a), 60 °C: m = pV/(RT) at each state
    m1 = 101325.0 / (R * 293.15)
    m2 = 801325.0 / (R * 333.15)
    assert mass_change(1.0, 101325.0, 293.15, 801325.0, 333.15) == pytest.approx(m2 - m1, rel=1e-12)
    r = solve.mass_balance(volume="1 m3", p_start="0 bar(g)", p_end="7 bar(g)", t_end="60 degC")
    assert r["dm_kg"] == pytest.approx(m2 - m1, rel=1e-12)
    # cooling at constant mass: a tank charged hot and read again cold has lost no air
    r2 = solve.mass_balance(volume="1 m3", p_start="7 bar(g)", t_start="60 degC",
                            p_end=f"{801325.0 * 293.15 / 333.15} Pa(a)", t_end="20 degC")
    assert abs(r2["dm_kg"]) < 1e-9


def test_eq7_review_form_equals_the_free_air_form():
    # 1 m³/min at the line pressure 7.01325 bar(a) is 1 × 7.01325/1.01325 m³/min of free air
    p, pa = 701325.0, 101325.0
    hand = 1.0 / 60 * p * math.log(p / pa)
    rv = solve.air_power(flow="1 m3/min", pressure="6 bar(g)", form="review")
    assert rv["P_isothermal_W"] == pytest.approx(hand, rel=1e-12)
    ff = solve.air_power(flow=f"{p / pa} m3/min FAD", pressure="6 bar(g)")
    assert ff["P_isothermal_W"] == pytest.approx(hand, rel=1e-9)
    with pytest.raises(InputError, match="not one of"):
        solve.air_power(flow="1 m3/min", pressure="6 bar(g)", form="paper")


def test_inlet_temperature_saving_is_the_absolute_temperature_ratio():
    # isothermal work R T ln(p/pa) per kg: the ratio of two intake temperatures is the power ratio
    w = lambda T: R * T * math.log(8.0)  # noqa: E731
    assert ind.inlet_temperature_savings(308.15, 298.15) == pytest.approx(1 - w(298.15) / w(308.15), rel=1e-12)
    r = solve.inlet_savings(power="90 kW", t_old="35 degC", t_new="25 degC", hours="6000 h")
    assert r["P_saved_W"] == pytest.approx(90e3 * 10 / 308.15, rel=1e-12)
    assert r["energy_kWh_per_year"] == pytest.approx(90 * 10 / 308.15 * 6000, rel=1e-12)
    # "1 % per 3 K" practice rule at ~20 °C: 3 K saves 1.0 %; the review's 1 % -> 3 % is 3 × that
    assert 100 * ind.inlet_temperature_savings(296.15, 293.15) == pytest.approx(1.01, abs=0.01)
    with pytest.raises(InputError, match="t-new"):
        solve.inlet_savings(power="90 kW", t_old="25 degC", t_new="35 degC")


def test_eq90_review_form_is_the_printed_formula():
    pa, k = 101325.0, 1.4
    p = 30101325.0  # 300 bar(g)
    e90 = k / (k - 1) * p * (1 - (pa / p) ** ((k - 1) / k))
    r = solve.energy_density(pressure="300 bar(g)", form="review")
    assert r["E_J_per_m3"] == pytest.approx(e90, rel=1e-12)
    po = 701325.0
    e91 = k / (k - 1) * po * (1 - (pa / po) ** ((k - 1) / k))
    r = solve.energy_density(pressure="300 bar(g)", p_end="6 bar(g)", form="review")
    assert r["E_eq92_J_per_m3"] == pytest.approx(e90 - e91, rel=1e-12)
    with pytest.raises(InputError, match="form review"):
        solve.energy_density(pressure="300 bar(g)", form="review", process="adiabatic")


def test_eq56_literal_charge_form():
    # eq. (56) as printed: ln(p_in/p)/ln(T_in/T) = n/(n-1), the polytrope through the inlet state
    p_in, T_in, n, b = 7e5, 293.15, 1.2, 0.3
    lit = closed.review_charge(1e5, p_in, 0.05, 5e-9, b, T_in, n, form="literal")
    assert lit["T_c1_K"] == pytest.approx(T_in * b ** ((n - 1) / n), rel=1e-12)
    assert math.log(1 / b) / math.log(T_in / lit["T_c1_K"]) == pytest.approx(n / (n - 1), rel=1e-12)
    assert lit["T_c2_K"] == pytest.approx(T_in, rel=1e-12)
    cor = closed.review_charge(1e5, p_in, 0.05, 5e-9, b, T_in, n)
    assert cor["T_c1_K"] == pytest.approx(T_in * (b * p_in / 1e5) ** ((n - 1) / n), rel=1e-12)
    # τ ∝ 1/T: the time of each phase scales with the inverse temperature
    assert lit["dt_c1_s"] / cor["dt_c1_s"] == pytest.approx(cor["T_c1_K"] / lit["T_c1_K"], rel=1e-12)
    assert lit["dt_c2_s"] / cor["dt_c2_s"] == pytest.approx(cor["T_c2_K"] / lit["T_c2_K"], rel=1e-12)
    with pytest.raises(InputError, match="literal"):
        closed.review_charge(1e5, p_in, 0.05, 5e-9, b, T_in, n, form="paper")
    # eq. (56) read back on that polytrope gives n; on eq. (54)'s printed form it gives n/(2n - 1)
    p = 3e5
    assert closed.polytropic_index(p, T_in * (p / p_in) ** ((n - 1) / n), p_in, T_in) == pytest.approx(n, rel=1e-12)
    T54 = T_in * (p_in / p) ** ((n - 1) / n)
    assert closed.polytropic_index(p, T54, p_in, T_in) == pytest.approx(n / (2 * n - 1), rel=1e-12)
    with pytest.raises(InputError, match="undefined"):
        closed.polytropic_index(p_in, T_in, p_in, T_in)


def test_saturation_pressure_against_iapws95_and_tables():
    CP = pytest.importorskip("CoolProp.CoolProp")
    for t in (273.16, 276.15, 293.15, 308.15, 323.15, 353.15):
        assert hu.p_sat(t) == pytest.approx(CP.PropsSI("P", "T", t, "Q", 0, "Water"), rel=1e-4)
    # over ice: IAPWS 2011 sublimation, -40 °C = 12.84 Pa (Wagner, Riethmann, Feistel, Harvey 2011 table)
    assert hu.p_sat(233.15) == pytest.approx(12.84, rel=2e-3)


def test_condensate_of_10_m3_min_at_70_percent_rh_compressed_to_7_bar_g():
    # Saturation tables (water vapour content of saturated air, g per m³ of air): 20 °C 17.3 g/m³,
    # 25 °C 23.0 g/m³ (the standard psychrometric table values, as printed in compressor manuals'
    # condensate tables; ρ_v = p_sat/(R_v T) with R_v = 461.5 J/(kg K) gives 17.29 and 23.04).
    # Water in: 10 m³/min × 0.7 × 17.3 g/m³ = 121 g/min.  After compression to 8.013 bar(a) and
    # cooling to 25 °C the air occupies 10 × 1.013/8.013 × 298.15/293.15 = 1.286 m³/min and holds
    # at most 1.286 × 23.0 = 29.6 g/min; condensate 91.5 g/min = 5.49 kg/h.
    v_comp = 10 * 101325 / 801325 * 298.15 / 293.15
    hand_in = 10 * 0.7 * 17.3e-3
    hand_cond = (hand_in - v_comp * 23.0e-3) * 60
    r = solve.humidity(flow="10 m3/min FAD", pressure="7 bar(g)", rh=0.7, t_receiver="25 degC")
    # tolerance 1 %: the tables' three digits, and g/m³ of vapour vs the dry-air split
    assert r["water_in_kg_s"] * 60 == pytest.approx(hand_in, rel=1e-2)
    assert r["condensate_kg_per_h"] == pytest.approx(hand_cond, rel=1e-2)
    # the same with CoolProp's humid-air model (IAPWS + enhancement factor): water content at
    # 8 bar 2.5 % higher, so the condensate 1.5 % lower — within 2 %
    CP = pytest.importorskip("CoolProp.CoolProp")
    w_in = CP.HAPropsSI("W", "T", 293.15, "P", 101325, "R", 0.7)
    w_sat = CP.HAPropsSI("W", "T", 298.15, "P", 801325, "R", 1.0)
    assert r["condensate_kg_s"] / r["qm_dry_kg_s"] == pytest.approx(w_in - w_sat, rel=2e-2)
    # the same air given by its dew point
    rd = solve.humidity(flow="10 m3/min FAD", pressure="7 bar(g)", dew_point=f"{r['dew_point_intake_K']} K",
                        t_receiver="25 degC")
    assert rd["condensate_kg_s"] == pytest.approx(r["condensate_kg_s"], rel=1e-9)


def test_refrigerated_dryer_energy_by_hand():
    r = solve.humidity(flow="10 m3/min FAD", pressure="7 bar(g)", rh=0.7, t_receiver="35 degC",
                       dryer="refrigerated", cop=3.0, precooler=0.5)
    qda, x1, x2 = r["qm_dry_kg_s"], r["x_sat"], r["x_dry"]
    assert x2 == pytest.approx(hu.EPS_WATER * hu.p_sat(276.15) / (801325 - hu.p_sat(276.15)), rel=1e-12)
    sens = qda * (1005 + x1 * 1860) * 0.5 * 32.0
    lat = qda * (x1 - x2) * (2.501e6 - (4186 - 1860) * 3.0)
    assert r["dryer_P_W"] == pytest.approx((sens + lat) / 3.0, rel=1e-9)
    # catalogue check: refrigerated dryers for ~10 m³/min draw about 1.5–2.5 kW
    assert 1.0e3 < r["dryer_P_W"] < 3.0e3


def test_heatless_desiccant_purge_energy():
    r = solve.humidity(flow="10 m3/min FAD", pressure="7 bar(g)", rh=0.7, t_receiver="35 degC",
                       dryer="desiccant-heatless", spc="0.1 kWh/Nm3")
    # 15 % of the dried air, each kg at 0.1 kWh/Nm3 / 1.2922 kg/Nm3
    hand = 0.15 * r["qm_dry_kg_s"] * (1 + r["x_dry"]) * 0.1 * 3.6e6 / (101325 / (R * 273.15))
    assert r["dryer_P_W"] == pytest.approx(hand, rel=1e-9)


def test_humidity_errors_name_the_option():
    base = {"flow": "10 m3/min FAD", "pressure": "7 bar(g)"}
    with pytest.raises(InputError, match="--rh") as e:
        solve.humidity(**base)
    assert e.value.param == "rh"
    with pytest.raises(InputError, match="between 0 and 1"):
        solve.humidity(**base, rh=70.0)
    with pytest.raises(InputError) as e:
        solve.humidity(**base, rh=0.5, dryer="refrigerated", pdp="40 degC")
    assert e.value.param == "pdp"
    with pytest.raises(InputError) as e:
        solve.humidity(**base, rh=0.5, dryer="membrane")
    assert e.value.param == "dryer"
