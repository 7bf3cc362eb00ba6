"""The units layer without pint (issue 13), the named reference states of free air, acfm
and icfm (issue 19 item 8), and the exact Cv/Kv conversion (issue 18)."""

from __future__ import annotations

import json
import math

import pytest

from airtank import units
from airtank.cli.main import main
from airtank.constants import CV_PER_KV, PSI
from airtank.errors import InputError

# --- the pint-free unit algebra against pint ---------------------------------------------

COMPOUND = ["dm^3/(s*bar)", "L/(s*bar)", "W/(m^2*K)", "kJ/kg", "J/(kg*K)", "kg/s", "g/min", "L/min", "m^3/h",
            "ft^3/min", "gallon/min", "kWh/h", "kW/(m^3/min)", "N/mm^2", "lb/h", "mm^2", "in^2", "m/s^2",
            "kg/m^3", "MJ/kg", "Pa*s", "W/m/K", "kPa/min", "mbar/s", "m^3/(s*Pa)", "in^3"]


def _pint_si(unit: str) -> tuple[float, str]:
    q = units._ureg().Quantity(1.0, unit).to_base_units()
    return float(q.magnitude), str(q.dimensionality)


@pytest.mark.parametrize("unit", [*units._FAST_UNITS, *COMPOUND])
def test_fast_units_agree_with_pint(unit):
    # pint is the reference (its definitions file); 1e-12: the same exact factors, a
    # different order of multiplication
    fast = units._fast_unit(unit)
    assert fast is not None, unit
    mag, dim = _pint_si(unit)
    assert fast[0] == pytest.approx(mag, rel=1e-12), unit
    si = " * ".join(f"{b}**{e}" for b, e in zip(("m", "kg", "s", "K"), fast[1], strict=True) if e) or "dimensionless"
    assert dim == str(units._ureg().Quantity(1.0, si).dimensionality), unit


def test_fast_path_never_needs_pint_for_the_common_units():
    for text, target, expect in (("1.2 dm3/(s*bar)", "m^3/(s*Pa)", 1.2e-8), ("5 W/(m^2*K)", "W/(m^2*K)", 5.0),
                                 ("2 kWh", "J", 7.2e6), ("3 ft3/min", "m^3/s", 3 * 0.3048**3 / 60)):
        assert units._convert(float(text.split()[0]), text.split()[1], target, None, "x") == pytest.approx(expect,
                                                                                                       rel=1e-12)
    with pytest.raises(InputError, match="wrong dimension"):
        units.quantity("3 kg", "m")
    # what is not in the table still goes to pint (a degF difference, a torr)
    assert units.quantity("760 torr", "Pa") == pytest.approx(101325.0, rel=1e-9)


# --- reference states --------------------------------------------------------------------

CF_MIN = 0.3048**3 / 60  # 1 ft³/min in m³/s


@pytest.mark.parametrize(("state", "p", "T", "rho"), [
    # density of dry air p/(R T), R = 287.05 J/(kg K); ANR is the standard's own 1.185
    ("cagi", 14.5 * PSI, 293.15, 14.5 * PSI / (287.05 * 293.15)),
    ("us60", 101325.0, 288.7055556, 101325.0 / (287.05 * (15.5555556 + 273.15))),
    ("us68", 14.7 * PSI, 293.15, 14.7 * PSI / (287.05 * 293.15)),
    ("iso1217", 1e5, 293.15, 1e5 / (287.05 * 293.15)),
    ("din1343", 101325.0, 273.15, 101325.0 / (287.05 * 273.15)),
    ("anr", 1e5, 293.15, 1.185),
])
def test_named_states_are_the_standards(state, p, T, rho):
    st = units.REFERENCE_STATES[state]
    assert st.p_Pa == pytest.approx(p, rel=1e-9) and st.T_K == pytest.approx(T, rel=1e-9)
    assert st.rho == pytest.approx(rho, rel=1e-7)
    assert units.reference_density(state) == st.rho
    # the density in published units: CAGI 0.07417 lb/ft³, 60 °F standard 0.07633 lb/ft³
    lb_ft3 = st.rho / 0.45359237 * 0.3048**3
    if state == "cagi":
        assert lb_ft3 == pytest.approx(0.07417, abs=5e-5)
    if state == "us60":
        assert lb_ft3 == pytest.approx(0.07633, abs=5e-5)


def test_scfm_names_its_state_and_says_it():
    with units.noting() as notes:
        default = units.mass_flow("100 scfm")
        cagi = units.mass_flow("100 scfm (cagi)")
        us60 = units.mass_flow("100 scfm (US60)")
    assert default == pytest.approx(100 * CF_MIN * 14.7 * PSI / (287.05 * 293.15), rel=1e-12)
    assert cagi / default == pytest.approx(14.5 / 14.7, rel=1e-12)  # same T, pressure ratio
    assert us60 / default == pytest.approx(101325 / (14.7 * PSI) * 293.15 / (15.5555556 + 273.15), rel=1e-8)
    assert len(notes) == 3 and "14.7 psia, 68 °F" in notes[0] and "CAGI" in notes[1] and "60 °F" in notes[2]
    assert units.mass_flow("5 Nm3/h") == units.mass_flow("5 m3/h (din1343)") == units.mass_flow("5 m3/h normal")
    assert units.mass_flow("600 L/min (anr)") == units.mass_flow("600 L/min ANR") == pytest.approx(0.01185)
    assert units.air_mass("1 m3 (iso1217)") == pytest.approx(1e5 / (287.05 * 293.15), rel=1e-12)


def test_acfm_needs_its_conditions():
    with pytest.raises(InputError, match=r"acfm is a flow at the actual conditions.*@ 7 bar\(g\), 35 degC") as e:
        units.mass_flow("100 acfm", "flow")
    assert e.value.param == "flow"
    # 100 ft³/min at 7 bar(g) (p_atm 101325 Pa), 35 °C, ideal dry air: rho = p/(R T)
    q = units.mass_flow("100 acfm @ 7 bar(g), 35 degC")
    assert q == pytest.approx(100 * CF_MIN * 801325.0 / (287.05 * 308.15), rel=1e-12)
    assert units.mass_flow("2 m3/min @ 8 bar(a), 20 degC") == pytest.approx(2 / 60 * 8e5 / (287.05 * 293.15))
    for bad, msg in (("100 acfm @ 7 bar(g)", "pressure and a temperature"), ("100 acfm @ 7 bar, 20 degC", "gauge"),
                     ("100 scfm @ 7 bar(g), 20 degC", "fixed conditions"), ("1 m3/min (foo)", "unknown reference"),
                     ("5 Nm3/h (cagi)", "two reference states"), ("1 m3/min", "without a reference state")):
        with pytest.raises(InputError, match=msg):
            units.mass_flow(bad)


def test_icfm_is_at_the_inlet():
    # at the site's atmosphere and ambient temperature unless given
    q = units.mass_flow("100 icfm", p_atm=95000.0, T_amb=303.15)
    assert q == pytest.approx(100 * CF_MIN * 95000.0 / (287.05 * 303.15), rel=1e-12)
    assert units.mass_flow("100 icfm @ 0.98 bar(a), 40 degC") == pytest.approx(
        100 * CF_MIN * 98000.0 / (287.05 * 313.15), rel=1e-12)


def test_cli_prints_the_state_in_its_assumptions(capsys):
    args = ["size", "dedicated", "--duration", "30 s", "--flow", "100 scfm (cagi)", "--p-start", "7 bar(g)",
            "--p-end", "5 bar(g)"]
    assert main([*args, "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert any("CAGI: 14.5 psia, 68 °F" in a for a in d["assumptions"])
    assert main(args) == 0
    assert "CAGI" in capsys.readouterr().out
    assert main(["size", "dedicated", "--duration", "30 s", "--flow", "100 acfm", "--p-start", "7 bar(g)",
                 "--p-end", "5 bar(g)"]) == 2
    assert "error: --flow:" in capsys.readouterr().err


# --- Cv and Kv -----------------------------------------------------------------------------

def test_cv_kv_is_the_exact_unit_conversion():
    # from the definitions: Kv = m³/h of water at 1 bar; Cv = US gal/min at 1 psi, flow ∝ √Δp;
    # US gallon = 231 in³, in = 25.4 mm, psi = lbf/in² = 0.45359237 kg · 9.80665 m/s² / in²
    inch = 0.0254
    gallon = 231 * inch**3
    psi = 0.45359237 * 9.80665 / inch**2
    cv_of_kv1 = (1.0 / 60.0) / gallon * math.sqrt(psi / 1e5)  # 1 m³/h at 1 psi, in gal/min
    assert CV_PER_KV == pytest.approx(cv_of_kv1, rel=1e-12)
    assert round(CV_PER_KV, 3) == 1.156 and round(CV_PER_KV, 2) == 1.16  # the review prints 1.16
    assert round(1 / 1.16, 3) == 0.862  # the review's K_v = 0.862 C_v is 1/1.16 (exact: 0.865)


def test_convert_kv_1_gives_cv_1_156(capsys):
    assert main(["convert", "-c", "kv=1", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["kv"] == 1.0 and d["cv"] == pytest.approx(1.15609, rel=1e-5)
    assert d["kv_approx"] == pytest.approx(1.0) and "approximate" in d["note"]  # C = 4.78 Kv round-trips
    assert main(["convert", "-c", "cv=2", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["cv"] == 2.0 and d["kv"] == pytest.approx(2 / 1.15609, rel=1e-5)
    assert d["C_dm3_s_bar"] == pytest.approx(8.0)  # C ≈ 4.0 Cv
    assert main(["convert", "-c", "C=4 dm3/(s*bar), b=0.3", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["cv"] == pytest.approx(1.0) and d["kv"] == pytest.approx(1 / CV_PER_KV, rel=1e-12)
    assert d["cv_kv_basis"].startswith("C by the air-flow approximation")
