"""Stored and usable energy (airtank.thermo.energy): closed forms vs numerical integration
of the tank discharge, ideal vs real gas, and the review's eqs. (88)–(92)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from airtank.errors import InputError, ModelRangeError
from airtank.thermo import energy as en

K = 1.4
R = 287.05


def _march_discharge(V, ps, pe, pa, T0, adiabatic, steps=20000):
    """Independent check: march the tank mass down in small steps; each parcel dm leaves
    at the current tank state and expands ideally to pa (isothermal: R T ln(p/pa) per kg;
    adiabatic: cp T (1 − (pa/p)^e) per kg, tank gas on its isentrope)."""
    e = (K - 1) / K
    cp = K * R / (K - 1)
    p = np.linspace(ps, pe, steps + 1)
    pm = 0.5 * (p[1:] + p[:-1])
    if adiabatic:
        T = T0 * (p / ps) ** e
        m = p * V / (R * T)
        Tm = T0 * (pm / ps) ** e
        w = cp * Tm * (1 - (pa / pm) ** e)
    else:
        m = p * V / (R * T0)
        w = R * T0 * np.log(pm / pa)
    return float(np.sum(-np.diff(m) * w))


@pytest.mark.parametrize("adiabatic", [False, True])
@pytest.mark.parametrize("ps, pe", [(8e5, 1e5), (11e5, 6e5), (201e5, 11e5)])
def test_usable_energy_matches_marching(adiabatic, ps, pe):
    # midpoint rule with 20000 steps: error ~1e-8 relative; tolerance 1e-6
    W = en.usable_energy(0.3, ps, pe, 1e5, "adiabatic" if adiabatic else "isothermal")
    assert W == pytest.approx(_march_discharge(0.3, ps, pe, 1e5, 293.15, adiabatic), rel=1e-6)


def test_isothermal_usable_to_atm_is_exergy_and_charge_work():
    X = en.tank_exergy(2.0, 9e5, p_atm=1e5)
    assert en.usable_energy(2.0, 9e5, 1e5, 1e5) == pytest.approx(X, rel=1e-12)
    assert en.charge_work(2.0, 1e5, 9e5, 1e5) == pytest.approx(X, rel=1e-12)


def test_adiabatic_charge_work_matches_integral():
    # ∫ κ/(κ−1) [(p/pa)^e − 1] V dp by the trapezoid rule (1e-6)
    e = (K - 1) / K
    p = np.linspace(2e5, 9e5, 200001)
    f = K / (K - 1) * ((p / 1e5) ** e - 1)
    ref = float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(p)))
    assert en.charge_work(1.0, 2e5, 9e5, 1e5, "adiabatic") == pytest.approx(ref, rel=1e-6)


def test_order_of_energies_item7():
    # REFERENCE §7 item 7: gas-volume expansion work (eq. 90·V) > tank isothermal > tank adiabatic
    V, p, pa = 1.0, 8e5, 1e5
    eq90 = en.expansion_work(V, p, pa, "adiabatic")
    iso = en.usable_energy(V, p, pa, pa, "isothermal")
    ad = en.usable_energy(V, p, pa, pa, "adiabatic")
    assert eq90 > iso > ad > 0
    assert en.regulated_energy(V, p, 6e5, pa) < en.usable_energy(V, p, 6e5, pa)


def test_review_eq88_and_eq90_89_forms():
    # eq. (89) = eq. (88)/V ; eq. (90) with p = p_a is zero; eq. (92) literal subtraction
    assert en.compression_work(2.0, 1e5, 8e5) / 2.0 == pytest.approx(
        K / (K - 1) * 1e5 * ((8.0) ** ((K - 1) / K) - 1), rel=1e-12)
    r = en.review_effective_energy_density(8e5, 6e5, 1e5)
    assert r["E_de_J_m3"] == pytest.approx(
        en.expansion_work(1.0, 8e5, 1e5) - en.expansion_work(1.0, 6e5, 1e5), rel=1e-12)


def test_real_gas_agrees_with_ideal_at_low_pressure():
    # at 8 bar(a) Z ≈ 0.997: real and ideal exergy within 1 %
    ideal = en.tank_exergy(1.0, 8e5, 293.15, 1e5, "ideal")
    real = en.tank_exergy(1.0, 8e5, 293.15, 1e5, "real")
    assert real == pytest.approx(ideal, rel=0.01)
    # adiabatic real vs ideal at 10 bar (T_out ~ 152 K, still gaseous): within 3 %
    a_i = en.usable_energy(1.0, 10e5, 1e5, 1e5, "adiabatic")
    a_r = en.usable_energy(1.0, 10e5, 1e5, 1e5, "adiabatic", gas="real")
    assert a_r == pytest.approx(a_i, rel=0.03)


def test_real_gas_mass_at_300_bar_reference_z():
    # REFERENCE §3: Z = 1.104 at 300 bar, 293.15 K -> ideal overstates mass by ~10 %
    r = en.energy_density(300e5, p_atm=1e5, gas="real")
    i = en.energy_density(300e5, p_atm=1e5, gas="ideal")
    assert i["air_mass_kg_per_m3"] / r["air_mass_kg_per_m3"] == pytest.approx(1.104, rel=0.005)


def test_real_gas_isothermal_usable_is_exergy_difference():
    W = en.usable_energy(1.0, 200e5, 50e5, 1e5, gas="real")
    X = en.tank_exergy(1.0, 200e5, gas="real", p_atm=1e5) - en.tank_exergy(1.0, 50e5, gas="real", p_atm=1e5)
    assert W == pytest.approx(X, rel=1e-12)
    assert W < en.usable_energy(1.0, 200e5, 50e5, 1e5)  # Z > 1: less mass, less energy


def test_real_gas_adiabatic_condensation_refused():
    with pytest.raises(ModelRangeError, match=r"condense|gas region"):
        en.usable_energy(1.0, 200e5, 1e5, 1e5, "adiabatic", gas="real")


def test_tank_mass_limits():
    rho, sig, _ = en.MATERIALS["steel"]
    pg = 10e5
    sphere = en.tank_mass(1.0, pg + 1e5, 1e5, aspect=1.0)
    long = en.tank_mass(1.0, pg + 1e5, 1e5, aspect=1e4)
    assert sphere == pytest.approx(1.5 * pg * rho / sig, rel=1e-12)
    assert long == pytest.approx(2.0 * pg * rho / sig, rel=1e-3)
    # thin-wall check of the shell thickness in a 1 m³, L/D = 3 tank: t = p r/σ
    r = (1.0 / (math.pi * (2 * 2 + 4 / 3))) ** (1 / 3)
    assert pg * r / sig < 0.1 * r


def test_energy_density_below_batteries_per_mass():
    # review §6: a steel CART stores less per kg than lead-acid batteries
    d = en.energy_density(301e5, p_atm=1e5)
    assert d["E_J_per_kg"] < en.COMPARISON["lead-acid battery"][0]
    assert d["E_J_per_m3"] < en.COMPARISON["lead-acid battery"][1]


@pytest.mark.parametrize("call, match", [
    (lambda: en.usable_energy(1.0, 6e5, 8e5), "end pressure .* must be below"),
    (lambda: en.usable_energy(1.0, 8e5, 0.5e5, 1e5), "below atmospheric"),
    (lambda: en.usable_energy(1.0, 8e5, 2e5, process="polytropic"), "isothermal"),
    (lambda: en.tank_exergy(-1.0, 8e5), "must be positive"),
    (lambda: en.tank_mass(1.0, 8e5, material="wood"), "unknown material"),
    (lambda: en.tank_mass(1.0, 8e5, aspect=0.5), "at least 1"),
    (lambda: en.compression_work(1.0, 8e5, 2e5), "expansion"),
])
def test_energy_errors(call, match):
    with pytest.raises(InputError, match=match):
        call()
