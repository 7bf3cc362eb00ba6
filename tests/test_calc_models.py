"""Model tests of the calculators (issue 3) against closed forms and published figures.

Tolerances: ``rtol=1e-9`` for algebra and round trips; published figures at the
precision they are quoted with (stated at each test).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from airtank.calc import cylinders, indicators, leaks, sizing
from airtank.constants import CUBIC_FOOT, INCH, PSI, RHO_NORMAL, RHO_SCF
from airtank.errors import InputError

GAL = 3.785411784e-3  # US gallon [m³]
PA_US = 14.7 * PSI


# --- sizing ------------------------------------------------------------------------
def test_general_matches_doe_formula_in_us_units():
    # US DOE / MEASUR general method in US units: V[gal] = D[ft³]·p_a[psia]/Δp[psi]·7.48
    # 150 ft³ at 14.7 psia with 3 psi drop -> 5497.8 gal with the rounded 7.48 gal/ft³;
    # we use the exact 7.48052, so agree to the rounding (1e-4).
    V = sizing.general_volume(150 * CUBIC_FOOT, 3 * PSI, p_atm=PA_US)
    assert V / GAL == pytest.approx(150 * 14.7 / 3 * 7.48, rel=1e-4)


def test_loadunload_eq1_equals_cycle_time_balance():
    # eq. (1) against an independent derivation from fill and drain times (rtol 1e-9)
    qc, qr, dp, V = 0.2, 0.05, 1e5, 3.0
    tl, tu = sizing.cycle_times(V, qc, qr, dp, p_atm=101325.0)
    assert tl == pytest.approx(V * dp / 101325.0 / (qc - qr), rel=1e-12)
    f = 1 / (tl + tu)
    V2 = sizing.loadunload_volume(qc, qr, f, 8e5, 7e5, p_atm=101325.0)
    assert V2 == pytest.approx(V, rel=1e-9)


def test_loadunload_review_units_factor_60():
    # the review's eq. (1) with its units: q in m³/min, f in 1/h, p in kPa, factor 60
    qc, qr, fc, pmax, pmin, pa = 10.0, 4.0, 20.0, 800.0, 700.0, 101.325
    s = qr / qc
    V_review = 60 * pa * qc * (s - s * s) / (fc * (pmax - pmin))
    V = sizing.loadunload_volume(qc / 60, qr / 60, fc / 3600, pmax * 1e3, pmin * 1e3, p_atm=pa * 1e3)
    assert V == pytest.approx(V_review, rel=1e-12)


def test_loadunload_maximum_at_half_load():
    s = np.linspace(0.05, 0.95, 19)
    V = sizing.loadunload_volume(1.0, s, 1 / 120, 8e5, 7e5)
    assert s[np.argmax(V)] == pytest.approx(0.5)


def test_loadunload_inversions_roundtrip():
    V = sizing.loadunload_volume(0.3, 0.1, 30 / 3600, 8e5, 7.2e5)
    assert sizing.loadunload_cycles(V, 0.3, 0.1, 8e5, 7.2e5) == pytest.approx(30 / 3600, rel=1e-9)
    assert sizing.loadunload_dp(V, 0.3, 0.1, 30 / 3600) == pytest.approx(0.8e5, rel=1e-9)


def test_dedicated_roundtrip_and_metered():
    V = sizing.dedicated_volume(120.0, 0.05, 8e5, 6.5e5)
    assert sizing.dedicated_duration(V, 0.05, 8e5, 6.5e5) == pytest.approx(120.0, rel=1e-9)
    assert sizing.dedicated_pressure_end(V, 120.0, 0.05, 8e5) == pytest.approx(6.5e5, rel=1e-9)
    assert sizing.metered_volume(120.0, 0.08, 0.03, 8e5, 6.5e5) == pytest.approx(V, rel=1e-12)
    # eq. (3)/(4)/(5) are the same balance
    assert sizing.demand_volume(0.05, 120.0, 1.5e5) == pytest.approx(V, rel=1e-12)
    assert sizing.demand_drop_time(V, 1.5e5, 0.05) == pytest.approx(120.0, rel=1e-12)
    assert sizing.demand_drop_rate(V, 0.05) == pytest.approx(1.5e5 / 120.0, rel=1e-12)


def test_bridging_is_dedicated_for_travel_time():
    assert sizing.bridging_volume(300.0, 20.0, 0.1, 1e5) == pytest.approx(
        sizing.dedicated_volume(15.0, 0.1, 8e5, 7e5), rel=1e-12)


def test_cycle_receiver_inverts_cycle_times():
    V, qd = sizing.cycle_receiver(0.25, 40.0, 80.0, 0.7e5)
    tl, tu = sizing.cycle_times(V, 0.25, qd, 0.7e5)
    assert (tl, tu) == pytest.approx((40.0, 80.0), rel=1e-9)


def test_usable_capacity_measur_formula():
    # MEASUR: usable [ft³] = V[gal]/7.48·(p_in − p_out)/14.7; 1000 gal, 110 -> 90 psig
    free = sizing.usable_free_air(1000 * GAL, 124.7 * PSI, 104.7 * PSI, p_atm=PA_US)
    assert free / CUBIC_FOOT == pytest.approx(1000 / 7.48 * 20 / 14.7, rel=1e-4)


def test_sizing_array_equals_scalar():
    dp = np.array([0.5e5, 1e5, 2e5])
    arr = sizing.general_volume(2.0, dp)
    assert [sizing.general_volume(2.0, d) for d in dp] == pytest.approx(arr, rel=1e-15)


@pytest.mark.parametrize("call, match", [
    (lambda: sizing.dedicated_volume(60, 0.1, 6e5, 8e5), "end pressure .* must be below"),
    (lambda: sizing.dedicated_volume(-1, 0.1, 8e5, 6e5), "duration must not be negative"),
    (lambda: sizing.metered_volume(60, 0.1, 0.2, 8e5, 6e5), "metered refill flow"),
    (lambda: sizing.loadunload_volume(0.1, 0.2, 0.01, 8e5, 7e5), "never unloads"),
    (lambda: sizing.general_volume(1.0, 0.0), "pressure drop must be positive"),
    (lambda: sizing.dedicated_pressure_end(0.1, 600, 0.1, 8e5), "atmospheric pressure"),
    (lambda: sizing.general_volume(float("nan"), 1e5), "finite"),
])
def test_sizing_errors(call, match):
    with pytest.raises(InputError, match=match):
        call()


# --- indicators --------------------------------------------------------------------
def test_review_spc_matches_reciprocating_kw_per_scfm():
    # review: 0.10 kWh/Nm³; REFERENCE §4: reciprocating 0.16 kW/scfm (2 sig. figures -> 2 %)
    assert indicators.spc_kw_per_scfm(indicators.SPC_REVIEW) == pytest.approx(
        indicators.TYPICAL_KW_PER_SCFM["reciprocating"], rel=0.02)


def test_typical_specific_powers_exceed_isothermal_minimum():
    # every published package figure must lie above the isothermal power per scfm at
    # 100 psig and below 2.5x of it (physics sanity of the table)
    q = RHO_SCF * CUBIC_FOOT / 60 / (101325.0 / (287.05 * 293.15))  # 1 scfm as FAD m³/s
    p_iso = indicators.isothermal_air_power(q, 114.7 * PSI, 101325.0) / 1e3
    for kw in indicators.TYPICAL_KW_PER_SCFM.values():
        assert p_iso < kw < 2.5 * p_iso


def test_isothermal_below_adiabatic_power():
    p = np.linspace(2e5, 10e5, 9)
    assert np.all(indicators.isothermal_air_power(0.1, p) < indicators.adiabatic_air_power(0.1, p))


def test_err_review_8_percent_per_bar():
    # review: "reducing the charge pressure in a CART by 1 bar reduces energy consumption by 8 %"
    assert 100 * indicators.energy_reduction_rate(7e5, 8e5, p_atm=1e5) == pytest.approx(8, abs=0.5)


def test_pressure_reduction_rule_of_thumb():
    # compressed-air rule of thumb (US DOE sourcebook): ~1 % power per 2 psi at 100 psig
    r = indicators.compression_power_ratio(98 * PSI + PA_US, 100 * PSI + PA_US, p_atm=PA_US)
    assert 1 - r == pytest.approx(0.01, abs=0.003)


def test_isothermal_limit_of_power_ratio():
    n = 1 + 1e-7
    assert indicators.compression_power_ratio(5e5, 8e5, 1e5, n=n) == pytest.approx(
        indicators.compression_power_ratio(5e5, 8e5, 1e5, n=1.0), rel=1e-6)


def test_annual_chain_and_cer():
    P = 75e3
    E = indicators.annual_energy(P, 6000)
    assert E == pytest.approx(450000.0)
    assert indicators.annual_cost(E, 0.12) == pytest.approx(54000.0)
    assert indicators.annual_co2(E, indicators.EI_POLAND_2022) == pytest.approx(300150.0)
    # eq. (12) with the review's numbers: 0.2958 kg/kWh × 0.10 kWh/Nm³
    assert indicators.co2_emission_ratio(indicators.SPC_REVIEW) == pytest.approx(0.02958)


def test_fad_normal_roundtrip_mass():
    # eq. (9) conserves mass: FAD volume × density at inlet = normal volume × ρ_N
    q = indicators.fad_from_normal(1.0, 98e3, 303.15)
    assert q * 98e3 / (287.05 * 303.15) == pytest.approx(RHO_NORMAL, rel=1e-9)


def test_operating_cost_split():
    r = indicators.operating_cost(100e3, 8760, 0.1, 0.5, 0.25)
    assert r["energy_kWh_per_year"] == pytest.approx(100 * 8760 * (0.5 + 0.5 * 0.25))
    with pytest.raises(InputError, match="between 0 and 1"):
        indicators.operating_cost(100e3, 8760, 0.1, 60, 0.25)


def test_hours_limit():
    with pytest.raises(InputError, match="8784"):
        indicators.annual_energy(1e3, 9000)


# --- leaks -------------------------------------------------------------------------
@pytest.mark.parametrize("d_in, scfm", [(1 / 16, 6.5), (1 / 8, 26.0), (1 / 4, 104.0)])
def test_orifice_published_table(d_in, scfm):
    # REFERENCE §4: at 100 psig, C_d = 1: 6.5 / 26 / 104 scfm (quoted to 2-3 figures: 2 %)
    qm = leaks.orifice_leak(d_in * INCH, 100 * PSI + PA_US, cd=1.0, T=293.15, p_atm=PA_US)
    assert qm / RHO_SCF / CUBIC_FOOT * 60 == pytest.approx(scfm, rel=0.02)


def test_nozzle_choked_closed_form_and_subsonic():
    k, R, T, A = 1.4, 287.05, 293.15, 1e-6
    choked = A * 1e6 * math.sqrt(k / (R * T)) * (2 / (k + 1)) ** ((k + 1) / (2 * (k - 1)))
    assert leaks.nozzle_mass_flow(A, 1e6, T, 1e5) == pytest.approx(choked, rel=1e-12)
    b = (2 / (k + 1)) ** (k / (k - 1))
    # continuous at the critical ratio, zero at equal pressures, monotone in between
    assert leaks.nozzle_mass_flow(A, 1e6, T, b * 1e6 * (1 + 1e-9)) == pytest.approx(choked, rel=1e-6)
    assert leaks.nozzle_mass_flow(A, 1e6, T, 1e6) == 0.0
    pb = np.linspace(b * 1e6, 1e6, 50)
    assert np.all(np.diff(leaks.nozzle_mass_flow(A, 1e6, T, pb)) < 0)


def test_decay_and_practice_factor():
    q = leaks.decay_leak(2.0, 7e5 + 101325, 5e5 + 101325, 60.0)
    assert q == pytest.approx(2.0 * 2e5 / (101325 * 60), rel=1e-12)
    assert leaks.decay_leak(2.0, 8e5, 6e5, 60.0, factor=leaks.PRACTICE_FACTOR) == pytest.approx(
        1.25 * leaks.decay_leak(2.0, 8e5, 6e5, 60.0), rel=1e-12)
    assert leaks.decay_leak(2.0, 8e5, 6e5, 60.0, n=1.4) == pytest.approx(
        leaks.decay_leak(2.0, 8e5, 6e5, 60.0) / 1.4, rel=1e-12)


def test_decay_recovers_simulated_isothermal_leak():
    # a tank leaking a constant free-air flow: p falls linearly; eq. 18 must recover it
    V, q, pa = 1.5, 0.004, 101325.0
    p1 = 8e5
    p2 = p1 - q * pa * 100.0 / V
    assert leaks.decay_leak(V, p1, p2, 100.0, p_atm=pa) == pytest.approx(q, rel=1e-12)


def _simulate_choked(V, k_leak, k_ref, p0, t, n=1.0, T=293.15, R=287.05):
    """Exact decay of a tank with choked flows ṁ = k·p: p = p0·exp(-k R T t/(n V))."""
    return p0 * math.exp(-(k_leak + k_ref) * R * T * t / (n * V))


def test_two_interval_log_exact_for_choked_flows():
    V, kL, kR = 0.5, 2e-9, 3e-9  # ṁ = k·p [kg/(s·Pa)]
    p1 = 8e5
    pd1 = _simulate_choked(V, kL, 0.0, p1, 30.0)
    pd2 = _simulate_choked(V, kL, kR, p1, 20.0)
    q_ref = 7.0  # any unit: ratio method
    assert leaks.two_interval_log(q_ref, p1, pd1, 30.0, p1, pd2, 20.0) == pytest.approx(
        q_ref * kL / kR, rel=1e-9)


def test_two_interval_linear_converges_to_log():
    V, kL, kR, p1 = 0.5, 2e-9, 3e-9, 8e5
    errs = []
    for t in (5.0, 1.0):
        pd1 = _simulate_choked(V, kL, 0.0, p1, t)
        pd2 = _simulate_choked(V, kL, kR, p1, t)
        errs.append(abs(leaks.two_interval_linear(1.0, p1, pd1, t, p1, pd2, t) - kL / kR))
    assert errs[1] < errs[0] / 4  # first-order error in Δp/p
    assert errs[1] < 2e-3


def test_log_decay_flow_consistent_with_mass_balance():
    V, k = 0.5, 2e-9
    pd = _simulate_choked(V, k, 0.0, 8e5, 30.0)
    qv = leaks.log_decay_flow(V, 8e5, pd, 30.0)
    # q_v = ṁ/ρ = k p / (p/(R T)) = k R T, constant
    assert qv == pytest.approx(k * 287.05 * 293.15, rel=1e-9)


def test_timing_and_bag():
    share, q = leaks.timing_leak(30.0, 90.0, 0.2)
    assert (share, q) == pytest.approx((0.25, 0.05))
    # MEASUR bag method: cylinder bag d = 10 in, h = 20 in, filled in 12 s
    V = math.pi / 4 * (10 * INCH) ** 2 * 20 * INCH
    assert leaks.bag_leak(V, 12.0) / CUBIC_FOOT * 60 == pytest.approx(
        math.pi / 4 * 100 * 20 / 1728 / 12 * 60, rel=1e-12)


def test_leak_co2_tied_to_leak_flow():
    # REFERENCE §7 item 6: doubling the leak doubles the CO₂; eq. 22 ratio stays
    a = leaks.leak_cost(0.01, 0.4e6, 8760, 0.1, 0.5)
    b = leaks.leak_cost(0.02, 0.4e6, 8760, 0.1, 0.5)
    assert b["co2_kg_per_year"] == pytest.approx(2 * a["co2_kg_per_year"], rel=1e-12)
    assert a["co2_kg_per_m3"] == b["co2_kg_per_m3"]
    assert a["co2_kg_per_year"] == pytest.approx(a["co2_kg_per_m3"] * 0.01 * 8760 * 3600, rel=1e-12)


@pytest.mark.parametrize("call, match", [
    (lambda: leaks.decay_leak(1, 6e5, 8e5, 10), "end pressure .* must be below"),
    (lambda: leaks.decay_leak(1, 8e5, 6e5, -10), "duration must be positive"),
    (lambda: leaks.decay_leak(1, 8e5, 6e5, 10, n=2), "between 1"),
    (lambda: leaks.orifice_leak(0.001, 8e5, cd=1.5), "discharge coefficient"),
    (lambda: leaks.orifice_leak(0.001, 0.9e5), "nothing leaks"),
    (lambda: leaks.two_interval_log(1, 8e5, 7e5, 10, 8e5, 7.5e5, 10), "not faster"),
])
def test_leak_errors(call, match):
    with pytest.raises(InputError, match=match):
        call()


# --- cylinders ---------------------------------------------------------------------
def test_review_figure7_retract_7_to_3_bar():
    # review Fig. 7: 58 % less air, 72 % less energy (bar heights to ±1 percentage point)
    air, energy = cylinders.retract_reduction(3e5, 7e5, p_atm=1e5)
    assert 100 * air == pytest.approx(58, abs=1.0)
    assert 100 * energy == pytest.approx(72, abs=1.0)


def test_cylinder_eq36_cycles_multiply():
    r1 = cylinders.cylinder_air(0.063, 0.02, 0.2, 7e5, 4e5, rate=0.5)
    r2 = cylinders.cylinder_air(0.063, 0.02, 0.2, 7e5, 4e5, rate=1.0)
    assert r2["q_free_m3_s"] == pytest.approx(2 * r1["q_free_m3_s"], rel=1e-12)
    Ae, Ar = math.pi / 4 * 0.063**2, math.pi / 4 * (0.063**2 - 0.02**2)
    assert r2["free_air_m3"] == pytest.approx(0.2 / 101325 * (Ae * 7e5 + Ar * 4e5), rel=1e-12)


def test_single_acting_and_energy_consistency():
    r = cylinders.cylinder_air(0.04, 0.016, 0.1, 6e5, double_acting=False)
    assert r["free_air_retract_m3"] == 0.0
    e = cylinders.cylinder_energy(0.04, 0.016, 0.1, 7e5, 3e5, p_atm=1e5)
    ratio = e["E_retract_J"] / cylinders.cylinder_energy(0.04, 0.016, 0.1, 7e5, 7e5, p_atm=1e5)["E_retract_J"]
    assert ratio == pytest.approx(cylinders.energy_consumption_rate(3e5, 7e5, p_atm=1e5), rel=1e-12)


def test_cylinder_errors():
    with pytest.raises(InputError, match="rod diameter"):
        cylinders.cylinder_air(0.02, 0.03, 0.1, 7e5)
    with pytest.raises(InputError, match="below atmospheric"):
        cylinders.cylinder_air(0.05, 0.02, 0.1, 0.5e5)


def test_public_exports_resolve():
    import airtank

    mine = [n for n, m in airtank._EXPORTS.items() if m.startswith(("airtank.calc", "airtank.thermo.energy"))]
    assert len(mine) >= 40
    for n in mine:
        assert callable(getattr(airtank, n)) and n in airtank.__all__
