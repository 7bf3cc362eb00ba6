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


# ------------------------------------------------------------ large CAES (issue 18) ---
from pathlib import Path as _Path  # noqa: E402

from airtank.apps.caes import PLANTS, caes_case, cavern  # noqa: E402

_EX = _Path(__file__).resolve().parents[1] / "examples"
_KAP, _R = 1.4, 287.05
_CPA = _KAP * _R / (_KAP - 1)
_EA = (_KAP - 1) / _KAP


def _ideal(**kw):
    base = dict(volume="100000 m3", p_max="70 bar(a)", p_min="45 bar(a)", charge_flow="100 kg/s",
                discharge_flow="400 kg/s", stages=3, compressor_efficiency=1.0, motor_efficiency=1.0,
                turbine_efficiency=1.0, generator_efficiency=1.0, combustor_efficiency=1.0,
                T_store="20 degC", T_supply="20 degC", ambient="20 degC", gas="ideal", p_atm="100 kPa",
                p_turbine="45 bar(a)", T_hp="550 degC")
    base.update(kw)
    return cavern(**base)


def test_cavern_isothermal_charge_is_the_staged_closed_form():
    # isothermal ideal cavern charged at constant mass flow by z intercooled ideal stages:
    # w = z c_p T [(p/pa)^(e/z) - 1] per kg, dm = V dp/(R T): with e_z = e/z,
    # W = (V/e_z)[p^(1+e_z)/((1+e_z) pa^e_z) - p] from p_min to p_max (written out here)
    V, pa, z = 1e5, 1e5, 3
    e = _EA / z

    def g(p):
        return p ** (1 + e) / ((1 + e) * pa**e) - p

    r = _ideal()
    assert r.charge["E_in_J"] == pytest.approx(V / e * (g(70e5) - g(45e5)), rel=1e-6)
    m = V * 25e5 / (_R * 293.15)
    assert r.charge["m_in_kg"] == pytest.approx(m, rel=1e-7)
    assert r.charge["time_s"] == pytest.approx(m / 100.0, rel=1e-6)


def test_cavern_adiabatic_stores_one_kappath_of_the_air():
    # rigid adiabatic ideal tank, inflow at T_s: U = pV/(κ-1), dU = c_p T_s dm → Δm = V Δp/(κ R T_s)
    r = _ideal(thermal="adiabatic")
    assert r.charge["m_in_kg"] == pytest.approx(1e5 * 25e5 / (_KAP * _R * 293.15), rel=1e-6)
    assert r.charge["T_end_K"] > 293.15 + 10


def test_cavern_real_gas_mass_from_coolprop_densities():
    CP = pytest.importorskip("CoolProp.CoolProp")
    r = _ideal(gas="auto")
    assert r.inputs["gas"] == "real"
    rho = [CP.PropsSI("D", "P", p, "T", 293.15, "Air") for p in (70e5, 45e5)]
    # fitted real-gas backend: within 0.01 % of CoolProp's densities
    assert r.charge["m_in_kg"] == pytest.approx(1e5 * (rho[0] - rho[1]), rel=2e-4)
    ideal = 1e5 * 25e5 / (_R * 293.15)
    assert r.charge["m_in_kg"] / ideal > 1.01  # Z < 1 at 45-70 bar: more air than the ideal gas


def test_cavern_throttled_turbine_by_hand():
    # throttled to 45 bar(a), heated to 550 °C, one turbine to 1 bar(a): per kg
    # w = c_p T_hp (1 - (pa/pt)^e), fuel c_p (T_hp - T_cavern)
    r = _ideal()
    m = r.discharge["m_out_kg"]
    w = _CPA * 823.15 * (1 - (1e5 / 45e5) ** _EA)
    assert r.discharge["E_out_J"] == pytest.approx(m * w, rel=1e-7)
    assert r.discharge["Q_fuel_J"] == pytest.approx(m * _CPA * (823.15 - 293.15), rel=1e-7)
    assert r.efficiency["round_trip"] == pytest.approx(r.discharge["E_out_J"] / (r.charge["E_in_J"] + r.discharge["Q_fuel_J"]), rel=1e-12)


def test_adiabatic_cavern_returns_at_most_the_stored_heat_and_no_fuel():
    r = caes_case(_EX / "caes-adiabatic.toml")
    assert r.discharge["Q_fuel_J"] == 0.0
    assert 0 < r.discharge["Q_store_returned_J"] <= r.charge["Q_store_J"]
    assert r.discharge["E_out_J"] < r.charge["E_in_J"]  # no fuel: the second law bounds the round trip
    # design target of adiabatic CAES (ADELE, Budt et al. 2016): about 70 %; ±5 points for the
    # assumed machine efficiencies and the store's 90 %
    assert r.round_trip_efficiency == pytest.approx(0.70, abs=0.05)


@pytest.mark.parametrize("plant", ["Huntorf", "McIntosh"])
def test_published_plants_within_their_band(plant):
    """The published electricity-out / (electricity-in + fuel) efficiencies (Crotogino et al.
    2001, Budt et al. 2016): Huntorf 42 % (0.8 kWh electricity + 1.6 kWh fuel per kWh),
    McIntosh 54 % (0.69 + 1.17).  Band ±3 points in efficiency, ±10 % in the per-kWh figures:
    the machine efficiencies, the combustor temperatures of McIntosh and its recuperator
    effectiveness are assumptions, and the turbines use c_p of cold air (κ = 1.4)."""
    ref = PLANTS[plant]
    r = caes_case(_EX / f"caes-{plant.lower()}.toml")
    assert r.round_trip_efficiency == pytest.approx(ref["efficiency"], abs=0.03)
    assert r.efficiency["electricity_in_per_out"] == pytest.approx(ref["electricity_in_per_out"], rel=0.10)
    assert r.efficiency["fuel_per_out"] == pytest.approx(ref["fuel_per_out"], rel=0.10)
    assert r.discharge["P_out_mean_W"] == pytest.approx(ref["P_out_W"], rel=0.05)
    if plant == "Huntorf":
        assert r.charge["P_in_mean_W"] == pytest.approx(ref["P_in_W"], rel=0.05)
        assert r.efficiency["heat_rate_kJ_per_kWh"] == pytest.approx(ref["heat_rate_kJ_per_kWh"], rel=0.10)
    assert r.balances["max_mass_rel_error"] < 1e-9


def test_cavern_errors_name_the_parameter():
    with pytest.raises(InputError) as e:
        _ideal(thermal="heat-transfer")
    assert e.value.param == "thermal"
    with pytest.raises(InputError) as e:
        _ideal(p_turbine="50 bar(a)")
    assert e.value.param == "p_turbine"
    with pytest.raises(InputError) as e:
        _ideal(mode="adiabatic")  # T_hp is a diabatic input
    assert e.value.param == "T_hp"
    with pytest.raises(InputError) as e:
        _ideal(T_hp=None)
    assert e.value.param == "T_hp"


def test_cavern_from_the_cli_options_equals_the_case(capsys):
    import json

    from airtank.cli.main import main

    args = ["caes", "--plant", "cavern", "--volume", "310000 m3", "--p-max", "72 bar(a)", "--p-min", "46 bar(a)",
            "--charge-flow", "108 kg/s", "--discharge-flow", "417 kg/s", "--p-turbine", "46 bar(a)",
            "--p-lp", "11 bar(a)", "--t-hp", "550 degC", "--t-lp", "825 degC", "--json"]
    assert main(args) == 0
    d = json.loads(capsys.readouterr().out)
    r = cavern(volume="310000 m3", p_max="72 bar(a)", p_min="46 bar(a)", charge_flow="108 kg/s",
               discharge_flow="417 kg/s", p_turbine="46 bar(a)", p_lp="11 bar(a)", T_hp="550 degC", T_lp="825 degC")
    assert d["round_trip_efficiency"] == pytest.approx(r.round_trip_efficiency, rel=1e-12)
    assert d["plant"] == "cavern" and d["efficiency"]["basis"].startswith("electricity out")
    assert main(["caes", "--plant", "cavern", "--volume", "1 m3", "--p-max", "72 bar(a)", "--p-min", "46 bar(a)"]) == 2
    assert "--charge-flow" in capsys.readouterr().err
