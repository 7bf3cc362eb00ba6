"""Unit parsing at the edges: gauge/absolute rule, reference states, errors."""

import math

import pytest

from airtank.constants import PSI, RHO_ANR, RHO_NORMAL
from airtank.errors import InputError
from airtank.units import air_mass, mass_flow, pressure, pressure_difference, quantity, temperature


@pytest.mark.parametrize(
    ("text", "pa"),
    [
        ("7 bar(g)", 801325.0),
        ("8 bar(a)", 8e5),
        ("8 bara", 8e5),
        ("7 barg", 801325.0),
        ("100 psig", 100 * PSI + 101325.0),
        ("114.7 psia", 114.7 * PSI),
        ("0.7 MPa(g)", 801325.0),
        ("800 kPa(a)", 8e5),
        ("8e5 Pa(a)", 8e5),
        ("7 bar (g)", 801325.0),
    ],
)
def test_pressure_markers(text, pa):
    assert pressure(text) == pytest.approx(pa, rel=1e-12)


@pytest.mark.parametrize("text", ["7 bar", "100 psi", "8e5 Pa", "0.7 MPa"])
def test_bare_pressure_refused_with_both_spellings(text):
    with pytest.raises(InputError, match=r"gauge.*absolute") as ei:
        pressure(text, "p0")
    assert ei.value.param == "p0"
    msg = str(ei.value)
    assert ("(g)" in msg and "(a)" in msg) or ("psig" in msg and "psia" in msg)


def test_gauge_uses_given_atmosphere():
    assert pressure("1 bar(g)", p_atm=95000.0) == pytest.approx(195000.0)


def test_negative_absolute_refused():
    with pytest.raises(InputError, match="absolute pressure must be positive"):
        pressure("-2 bar(g)")


def test_pressure_difference_plain_units():
    assert pressure_difference("1 bar") == 1e5
    with pytest.raises(InputError, match="without"):
        pressure_difference("1 bar(g)")


def test_quantities():
    assert quantity("10 L", "m^3") == pytest.approx(0.01)
    assert quantity("150 ft^3", "m^3") == pytest.approx(150 * 0.3048**3)
    assert quantity("1.2 dm3/(s*bar)", "m^3/(s*Pa)") == pytest.approx(1.2e-8)
    assert quantity("5 mm2", "m^2") == pytest.approx(5e-6)
    with pytest.raises(InputError, match="unknown unit"):
        quantity("3 blorps", "m")
    with pytest.raises(InputError, match="wrong dimension"):
        quantity("3 kg", "m")
    with pytest.raises(InputError, match="no unit"):
        quantity("3", "m")
    with pytest.raises(InputError, match="positive"):
        quantity("-3 mm", "m", positive=True)
    with pytest.raises(InputError, match="finite"):
        quantity(math.nan, "m")


def test_temperature():
    assert temperature("20 degC") == pytest.approx(293.15)
    assert temperature("20 °C") == pytest.approx(293.15)
    assert temperature("68 degF") == pytest.approx(293.15)
    assert temperature(300.0) == 300.0
    with pytest.raises(InputError, match="absolute zero"):
        temperature("-300 degC")


def test_flows_and_reference_states():
    assert mass_flow("1 m3/s ANR") == pytest.approx(RHO_ANR)
    assert mass_flow("3600 Nm3/h") == pytest.approx(RHO_NORMAL)
    assert mass_flow("60 L/min (ANR)") == pytest.approx(1e-3 * RHO_ANR)
    assert mass_flow("2 g/s") == pytest.approx(2e-3)
    fad = mass_flow("1 m3/s FAD", p_atm=1e5, T_amb=300.0)
    assert fad == pytest.approx(1e5 / (287.05 * 300.0))
    with pytest.raises(InputError, match="reference state"):
        mass_flow("1 m3/min")
    assert air_mass("1 Nm3") == pytest.approx(RHO_NORMAL)
