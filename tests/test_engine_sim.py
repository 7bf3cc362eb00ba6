"""The numerical engine against closed forms (1e-6), conservation, monotonicity, events,
scenarios (both-at-once, tank-to-tank), real gas, networks and bad input."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import airtank
from airtank.errors import InputError, ModelRangeError
from airtank.sim import closed

C1 = "C=1 dm3/(s*bar), b=0.4"


@pytest.mark.parametrize(("thermal", "n"), [("isothermal", None), ("polytropic", 1.2), ("adiabatic", None)])
def test_discharge_matches_closed_form(thermal, n):
    r = airtank.discharge(p0=10e5, until=1.2e5, back=1e5, outlet=C1, volume=0.05, thermal=thermal, n=n,
                          T0=293.15, gas="ideal")
    nn = {"isothermal": 1.0, "adiabatic": 1.4}.get(thermal, n)
    ref = closed.discharge_time(10e5, 1.2e5, 1e5, 0.05, 1e-8, 0.4, 293.15, nn)
    assert r.time_s == pytest.approx(ref, rel=1e-6)
    # the pressure trace too (dense series interpolates to well below 0.1 %)
    ts = np.linspace(0, r.time_s, 7)[1:-1]
    p_ref = closed.discharge_pressure(ts, 10e5, 1e5, 0.05, 1e-8, 0.4, 293.15, nn)
    np.testing.assert_allclose(r.pressure_at(ts), p_ref, rtol=2e-4)


@pytest.mark.parametrize(("thermal", "n", "model"), [("isothermal", None, "polytropic"),
                                                     ("polytropic-review", 1.3, "polytropic"),
                                                     ("polytropic", 1.3, "control-volume"),
                                                     ("adiabatic", None, "adiabatic")])
def test_charge_matches_closed_form(thermal, n, model):
    r = airtank.charge(p0=1e5, until=7.9e5, supply=8e5, T_supply=300.0, inlet=C1, volume=0.02,
                       thermal=thermal, n=n, T0=293.15, ambient=293.15, gas="ideal")
    nn = {"isothermal": 1.0, "adiabatic": 1.4}.get(thermal, n)
    ref = closed.charge_time(1e5, 7.9e5, 8e5, 0.02, 1e-8, 0.4, 293.15, 300.0, nn, model=model)
    assert r.time_s == pytest.approx(ref, rel=1e-6)


def test_adiabatic_charge_temperature_rises_above_supply():
    # REFERENCE §7 item 2: charging heats the gas; the energy balance gives T -> κ T_s limit
    r = airtank.charge(p0=0.05e5, until=7.9e5, supply=8e5, inlet=C1, volume=0.05, thermal="adiabatic",
                       T0=293.15, ambient=293.15, T_supply=293.15, gas="ideal")
    assert r.final["T_K"] > 380
    assert r.final["T_K"] < 1.4 * 293.15


@pytest.mark.parametrize("thermal", ["isothermal", "adiabatic", "heat-transfer", "polytropic"])
@pytest.mark.parametrize("gas", ["ideal", "real"])
def test_mass_and_energy_conservation(thermal, gas):
    r = airtank.discharge(p0="30 bar(a)", until="3 bar(a)", outlet="d=4 mm, cd=0.8", volume="20 L",
                          thermal=thermal, n=1.25 if thermal == "polytropic" else None, gas=gas)
    e = r.energy[0]
    assert abs(e["mass_balance_error_kg"]) < 1e-9 * r.m[0, 0]
    scale = abs(e["U_start_J"]) + abs(e["H_out_J"]) + abs(e["Q_J"])
    assert abs(e["energy_balance_error_J"]) < 1e-7 * scale
    assert np.all(np.diff(r.p[0]) <= 1e-9 * r.p[0, 0])  # monotone discharge


def test_charge_conservation_heat_transfer():
    r = airtank.charge(p0="0 bar(g)", until="7 bar(g)", supply="8 bar(g)", inlet="C=2 dm3/(s*bar), b=0.3",
                       vessel="D=0.3 m, L=0.7 m, wall=5 mm", gas="ideal")
    e = r.energy
    assert abs(e[0]["energy_balance_error_J"]) < 1e-6 * e[0]["H_in_J"]
    assert np.all(np.diff(r.p[0]) >= -1e-9 * r.p[0, -1])
    assert e[0]["Q_J"] < 0  # the hot gas gives heat to the wall
    # heat-transfer lies between isothermal and adiabatic
    kw = dict(p0="0 bar(g)", until="7 bar(g)", supply="8 bar(g)", inlet="C=2 dm3/(s*bar), b=0.3",
              vessel="D=0.3 m, L=0.7 m, wall=5 mm", gas="ideal")
    t_iso = airtank.charge(thermal="isothermal", **kw).time_s
    t_ad = airtank.charge(thermal="adiabatic", **kw).time_s
    assert t_ad < r.time_s < t_iso


def test_phases_and_events():
    r = airtank.discharge(p0="10 bar(a)", until="1.1 bar(a)", back="1 bar(a)", outlet=C1, volume="50 L",
                          thermal="isothermal", gas="ideal")
    regs = [p["regime"] for p in r.phases]
    assert regs == ["choked", "subsonic"]
    # choked ends where p_out/p = b (erratum 3): p = 1 bar / 0.4
    t_sw = r.phases[0]["t_end_s"]
    assert r.pressure_at(t_sw) == pytest.approx(2.5e5, rel=1e-6)
    assert r.events[0]["from"] == "choked" and r.events[0]["to"] == "subsonic"
    d = r.to_dict()
    for k in ("time_s", "final", "T_min_K", "T_max_K", "phases", "series", "gas", "assumptions"):
        assert k in d
    assert set(d["final"]) >= {"p_Pa", "T_K", "m_kg"}
    assert set(d["series"]) >= {"t_s", "p_Pa", "T_K", "m_kg"}
    assert d["phases"][0]["t_start_s"] == 0.0


def test_series_interpolates_to_0p1_percent():
    r = airtank.discharge(p0="10 bar(a)", until="1.05 bar(a)", back="1 bar(a)", outlet=C1, volume="50 L",
                          thermal="adiabatic", gas="ideal")
    t = np.array(r.to_dict()["series"]["t_s"])
    mid = 0.5 * (t[1:] + t[:-1])
    p_lin = np.interp(mid, t, r.p[0])
    p_ref = closed.discharge_pressure(mid, 10e5, 1e5, 0.05, 1e-8, 0.4, 293.15, 1.4)
    assert np.max(np.abs(p_lin / p_ref - 1)) < 1e-3


def test_both_at_once_steady_state():
    r = airtank.charge_discharge(p0="1 bar(a)", supply="8 bar(a)", back="1 bar(a)",
                                 inlet="C=1 dm3/(s*bar), b=0.3", outlet="C=1 dm3/(s*bar), b=0.3",
                                 volume="10 L", thermal="isothermal", gas="ideal")
    ss = r.to_dict()["steady_state"]
    # equal components: q_in(8 -> p) = q_out(p -> 1)
    assert r.final["p_Pa"] == pytest.approx(ss["p_Pa"], rel=1e-4)
    qin = airtank.flow_rate("C=1 dm3/(s*bar), b=0.3", 8e5, ss["p_Pa"])["qm_kg_s"]
    qout = airtank.flow_rate("C=1 dm3/(s*bar), b=0.3", ss["p_Pa"], 1e5)["qm_kg_s"]
    assert qin == pytest.approx(qout, rel=1e-9)
    ports = {p["port"] for p in r.phases}
    assert ports == {"inlet", "outlet"}


def test_tank_to_tank_equalises_and_conserves_mass():
    r = airtank.tank_to_tank(p0="10 bar(a)", p0_2="1 bar(a)", component="d=3 mm, cd=0.8", volume="20 L",
                             volume_2="30 L", thermal="isothermal", gas="ideal")
    p_eq = (10e5 * 20 + 1e5 * 30) / 50
    assert r.p[0, -1] == pytest.approx(p_eq, rel=1e-5)
    assert r.p[1, -1] == pytest.approx(p_eq, rel=1e-5)
    m_tot = r.m[0] + r.m[1]
    np.testing.assert_allclose(m_tot, m_tot[0], rtol=1e-10)


def test_reverse_flow():
    q = airtank.flow_rate(C1, "2 bar(a)", "5 bar(a)")
    assert q["qm_kg_s"] < 0 and "reverse" in q["direction"]
    f = airtank.flow_rate(C1, "5 bar(a)", "2 bar(a)")
    assert f["qm_kg_s"] == pytest.approx(-q["qm_kg_s"])


def test_series_network_engine():
    # two equal valves in series discharge slower than one
    one = airtank.discharge(p0=8e5, until=2e5, back=1e5, outlet=C1, volume=0.01, thermal="isothermal", gas="ideal")
    two = airtank.discharge(p0=8e5, until=2e5, back=1e5, outlet=f"{C1}; {C1}", volume=0.01,
                            thermal="isothermal", gas="ideal")
    assert two.time_s > one.time_s * 1.2


def test_real_gas_at_300_bar_stores_less_than_ideal():
    # REFERENCE §3: ideal gas overstates the mass by ~10 % at 300 bar
    r = airtank.discharge(p0="300 bar(a)", until="200 bar(a)", outlet="d=2 mm, cd=0.8", volume="50 L",
                          thermal="isothermal", gas="real", T0=293.15)
    m_ideal = 300e5 * 0.05 / (287.05 * 293.15)
    assert r.m[0, 0] / m_ideal == pytest.approx(1 / 1.104, rel=5e-3)
    assert r.gas["model"] == "real"


def test_auto_gas_choice():
    lo = airtank.discharge(p0="7 bar(g)", until="1 bar(g)", outlet=C1, volume="10 L", thermal="isothermal")
    assert lo.gas["model"] == "ideal"
    hi = airtank.discharge(p0="200 bar(g)", until="150 bar(g)", outlet="d=1 mm, cd=0.8", volume="10 L",
                           thermal="isothermal")
    assert hi.gas["model"] == "real"
    assert any("auto" in a for a in hi.assumptions)


@pytest.mark.parametrize(
    ("kwargs", "param", "match"),
    [
        (dict(p0="7 bar"), "p0", "gauge or absolute"),
        (dict(until="9 bar(g)"), "until", "never reaches"),
        (dict(back="12 bar(g)"), "back", "not below the tank pressure"),
        (dict(outlet="C=1 dm3/(s*bar), b=1.5"), "outlet", r"outside \(0, 1\)"),
        (dict(outlet="C=1 dm3/(s*bar), b=0"), "outlet", r"outside \(0, 1\)"),
        (dict(outlet="C=1 dm3/(s*bar), b=0.3, q=2"), "outlet", "unknown key"),
        (dict(volume="-1 L"), "volume", "positive"),
        (dict(volume="0 L"), "volume", "positive"),
        (dict(thermal="magic"), "thermal", "unknown thermal"),
        (dict(thermal="polytropic"), "n", "needs the polytropic index"),
        (dict(gas="perfect"), "gas", "unknown gas"),
        (dict(fluid="helium"), "fluid", "unknown fluid"),
        (dict(p0="2000 bar(a)", until="10 bar(a)"), "p0", "outside the .* range"),
    ],
)
def test_bad_input(kwargs, param, match):
    base = dict(p0="8 bar(g)", until="2 bar(g)", outlet=C1, volume="10 L", thermal="isothermal")
    base.update(kwargs)
    with pytest.raises((InputError, ModelRangeError), match=match) as ei:
        airtank.discharge(**base)
    assert ei.value.param == param


def test_vessel_geometry_and_bad_vessel():
    r = airtank.discharge(p0="8 bar(g)", until="2 bar(g)", outlet=C1, vessel="D=0.2 m, L=0.515 m, wall=8 mm",
                          thermal="heat-transfer", gas="ideal")
    assert r.to_dict()["inputs"]["vessel"]["V_m3"] == pytest.approx(math.pi * 0.01 * 0.515)
    with pytest.raises(InputError, match="needs D="):
        airtank.discharge(p0="8 bar(g)", until="2 bar(g)", outlet=C1, vessel="L=1 m")
    with pytest.raises(InputError, match="either"):
        airtank.discharge(p0="8 bar(g)", until="2 bar(g)", outlet=C1, vessel="D=1 m, L=1 m", volume="1 L")


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(V=st.floats(5e-3, 5.0), p0=st.floats(2e5, 40e5), C=st.floats(0.05e-8, 100e-8), b=st.floats(0.1, 0.7))
def test_property_isothermal_engine_equals_closed_form(V, p0, C, b):
    # review ranges: tanks 5 L – 5 m³, valves 3–100 mm (C ≈ 0.05–100 dm3/(s bar))
    pe = 1e5 + 0.3 * (p0 - 1e5)
    r = airtank.discharge(p0=p0, until=pe, back=1e5, outlet=airtank.ISO6358(C, b), volume=V,
                          thermal="isothermal", gas="ideal", T0=293.15, points=50)
    ref = closed.discharge_time(p0, pe, 1e5, V, C, b, 293.15, 1.0)
    assert r.time_s == pytest.approx(ref, rel=1e-6)
    assert np.all(np.isfinite(r.p)) and np.all(np.diff(r.p[0]) <= 0)
