"""Small-scale CAES (issue 7) against the ideal isothermal/adiabatic closed forms.

The energies are integrals over the engine's dense output (4-point Gauss–Legendre per
solver step, rtol 1e-9): they agree with the closed forms of :mod:`airtank.thermo.energy`
to ~1e-8; we assert 1e-6.
"""

from __future__ import annotations

import pytest

from airtank.apps.caes import caes, staged_charge_work
from airtank.errors import InputError
from airtank.thermo.energy import charge_work, tank_mass, usable_energy

PA = 101325.0
V, PMAX, PMIN = 0.05, 10e5 + PA, 2e5 + PA
BASE = {"volume": "50 L", "p_max": "10 bar(g)", "p_min": "2 bar(g)"}


def test_isothermal_round_trip_is_one():
    r = caes(**BASE, compressor="isothermal", expander_process="isothermal", thermal="isothermal")
    assert r.charge["E_in_J"] == pytest.approx(float(charge_work(V, PMIN, PMAX, PA, "isothermal")), rel=1e-7)
    assert r.discharge["E_out_J"] == pytest.approx(float(usable_energy(V, PMAX, PMIN, PA, "isothermal")),
                                                   rel=1e-6)
    assert r.round_trip_efficiency == pytest.approx(1.0, abs=1e-6)
    assert r.balances["max_mass_rel_error"] < 1e-12


def test_adiabatic_limit():
    # single-stage adiabatic compressor (heat lost), tank at ambient, adiabatic discharge,
    # isentropic expander: E_in = charge_work(adiabatic), E_out = usable_energy(adiabatic)
    r = caes(**BASE, compressor="adiabatic", expander_process="adiabatic", thermal="isothermal",
             thermal_discharge="adiabatic")
    W = float(charge_work(V, PMIN, PMAX, PA, "adiabatic"))
    U = float(usable_energy(V, PMAX, PMIN, PA, "adiabatic"))
    assert r.charge["E_in_J"] == pytest.approx(W, rel=1e-7)
    assert r.discharge["E_out_J"] == pytest.approx(U, rel=1e-6)
    assert r.round_trip_efficiency == pytest.approx(U / W, rel=1e-6)
    assert r.round_trip_efficiency == pytest.approx(r.limits["adiabatic"], rel=1e-6)
    assert r.limits["isothermal"] == pytest.approx(1.0, rel=1e-12)
    assert r.discharge["T_end_K"] < 293.15 - 50


def test_staging_lies_between_the_limits():
    etas = []
    for z in (1, 2, 3):
        r = caes(**BASE, compressor="staged", stages=z, expander_process="isothermal", thermal="isothermal")
        W = staged_charge_work(V, PMIN, PMAX, PA, z)
        assert r.charge["E_in_J"] == pytest.approx(W, rel=1e-7)
        etas.append(r.round_trip_efficiency)
    W_iso = float(charge_work(V, PMIN, PMAX, PA, "isothermal"))
    W_ad = float(charge_work(V, PMIN, PMAX, PA, "adiabatic"))
    assert etas[0] == pytest.approx(W_iso / W_ad, rel=1e-6)
    assert W_iso / W_ad < etas[1] < etas[2] < 1.0


def test_many_stages_tend_to_isothermal():
    W_iso = float(charge_work(V, PMIN, PMAX, PA, "isothermal"))
    assert staged_charge_work(V, PMIN, PMAX, PA, 500) == pytest.approx(W_iso, rel=1e-3)
    assert staged_charge_work(V, PMIN, PMAX, PA, 2) > staged_charge_work(V, PMIN, PMAX, PA, 4) > W_iso


def test_efficiencies_multiply():
    ideal = caes(**BASE, compressor="isothermal", expander_process="isothermal", thermal="isothermal")
    real = caes(**BASE, compressor="isothermal", expander_process="isothermal", thermal="isothermal",
                compressor_efficiency=0.8, motor_efficiency="90 %", expander_efficiency=0.7,
                generator_efficiency=0.85)
    assert real.round_trip_efficiency == pytest.approx(
        ideal.round_trip_efficiency * 0.8 * 0.9 * 0.7 * 0.85, rel=1e-9)


def test_heat_transfer_hold_loses_pressure_and_energy():
    # a quick adiabatic-like charge heats the tank; the hold cools it back towards ambient
    kw = dict(BASE, compressor="adiabatic", flow="2000 L/min ANR", thermal="heat-transfer")
    now = caes(**kw)
    later = caes(**kw, hold="6 h")
    assert now.charge["T_end_K"] > 300
    assert later.hold["p_end_Pa"] < later.hold["p_start_Pa"]
    assert later.hold["T_end_K"] == pytest.approx(293.15, abs=1.0)
    assert later.discharge["E_out_J"] < now.discharge["E_out_J"]
    for r in (now, later):
        assert 0 < r.round_trip_efficiency < 1.0
        assert r.balances["max_mass_rel_error"] < 1e-12
        assert r.balances["max_energy_rel_error"] < 1e-8   # U_end - U_start = H_in - H_out + Q


def test_leak_during_hold():
    r = caes(**BASE, thermal="isothermal", hold="1 h", leak="d=0.05 mm, cd=0.6")
    assert 0 < r.hold["m_leaked_kg"]
    assert r.hold["p_end_Pa"] < r.hold["p_start_Pa"]
    with pytest.raises(InputError, match="below p_min during the hold") as ei:
        caes(**BASE, thermal="isothermal", hold="10 h", leak="d=0.5 mm, cd=0.6")
    assert ei.value.param == "hold"


def test_density_and_power():
    r = caes(**BASE, thermal="isothermal")
    E = r.discharge["E_out_J"]
    M = float(tank_mass(V, PMAX, PA, "steel"))
    assert r.density["E_J_per_m3"] == pytest.approx(E / V, rel=1e-12)
    assert r.density["E_J_per_kg"] == pytest.approx(E / (M + PMAX * V / (287.05 * 293.15)), rel=1e-9)
    assert r.discharge["P_mean_W"] == pytest.approx(E / r.discharge["time_s"], rel=1e-12)
    assert r.discharge["P_max_W"] >= r.discharge["P_mean_W"]
    assert max(r.series["P_W"]) == pytest.approx(r.discharge["P_max_W"], rel=1e-12)


def test_economics_review_comparison():
    r = caes(**BASE, thermal="isothermal",
             economics={"cost": "23780 USD", "energy": "840 kWh", "power": "35 kW",
                        "compare": [{"name": "lead-acid", "energy": "1400 kWh", "cost": "130307 USD"}]})
    e = r.economics
    assert e["cost_per_kWh"] == pytest.approx(23780 / 840, rel=1e-12)
    assert e["compare"][0]["cost_per_kWh"] == pytest.approx(130307 / 1400, rel=1e-12)
    assert e["V_needed_m3"] == pytest.approx(840 * 3.6e6 / r.density["E_J_per_m3"], rel=1e-12)


@pytest.mark.parametrize(("kw", "param", "match"), [
    ({"p_min": "12 bar(g)"}, "p_min", "below p_max"),
    ({"compressor": "scroll"}, "compressor", "use isothermal"),
    ({"compressor": "adiabatic", "stages": 3}, "stages", "only with compressor='staged'"),
    ({"compressor": "staged", "stages": 0}, "stages", "1–10"),
    ({"expander_process": "polytropic"}, "expander_process", "use adiabatic"),
    ({"motor_efficiency": 1.2}, "motor_efficiency", "outside"),
    ({"generator_efficiency": 0}, "generator_efficiency", "outside"),
    ({"flow": "200 L/min"}, "flow", "reference state"),
    ({"volume": "0 L"}, "volume", "positive"),
    ({"thermal": "cold"}, "thermal", "unknown thermal model"),
    ({"economics": {"cost": "lots"}}, "economics.cost", "cannot read the cost"),
])
def test_bad_input(kw, param, match):
    args = dict(BASE, thermal="isothermal")
    args.update(kw)
    with pytest.raises(InputError, match=match) as ei:
        caes(**args)
    assert ei.value.param == param
