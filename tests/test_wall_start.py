"""The initial wall temperature T_wall0 (issue 14 item 3): a parameter of every engine path,
default the ambient, stated in assumptions."""

from __future__ import annotations

import pytest

import airtank
from airtank.cli.main import main
from airtank.errors import InputError
from airtank.sim.batch import batch_discharge
from airtank.sim.tank import parse_vessel

VES = "D=0.3 m, L=0.7 m, wall=5 mm"


def test_default_is_the_ambient_and_is_stated():
    r = airtank.discharge("10 bar(g)", "2 bar(g)", outlet="d=3 mm, cd=0.8", vessel=VES, gas="ideal",
                          T0="60 degC", ambient="20 degC")
    assert r.Tw[0][0] == pytest.approx(293.15, abs=1e-12)
    assert "T_wall0 not given: equal to ambient, 293.15 K" in r.assumptions
    same = airtank.discharge("10 bar(g)", "2 bar(g)", outlet="d=3 mm, cd=0.8", vessel=VES, gas="ideal",
                             T0="60 degC", ambient="20 degC", T_wall0="20 degC")
    assert same.time_s == r.time_s


def test_gas_and_wall_relax_to_the_energy_weighted_mean():
    # a nearly closed tank (C 1e-16 m3/(s*Pa)) insulated outside (h_out 0): the gas and the wall
    # exchange heat only, m c_v T + m_w c_w T_w is conserved, and both end at its mean
    T0, Tw0, p0 = 293.15, 353.15, 11e5
    ves = parse_vessel(VES)
    r = airtank.discharge(p0, back=1e5, outlet="C=1e-16 m^3/(s*Pa), b=0.3", vessel=ves, thermal="heat-transfer",
                          gas="ideal", T0=T0, ambient=T0, T_wall0=Tw0, h_out=0.0, t_max="6 h")
    cv = 287.05 / 0.4
    m = p0 * ves.V / (287.05 * T0)
    C = ves.wall_mass * ves.wall_cp
    T_eq = (m * cv * T0 + C * Tw0) / (m * cv + C)
    # tolerance: the leak takes 1e-5 of the mass over the 6 h (its enthalpy shifts the mean by
    # about as much), and the relaxation time is ~20 min, so 6 h is e^-18 from equilibrium
    assert r.final["T_K"] == pytest.approx(T_eq, rel=2e-5)
    assert r.Tw[0][-1] == pytest.approx(T_eq, rel=2e-5)


def test_single_run_and_batch_agree_with_a_wall_start():
    kw = dict(T0=333.15, ambient=293.15, T_wall0=313.15)
    r = airtank.discharge(11e5, 3e5, 1.01325e5, outlet="d=3 mm, cd=0.8", vessel=VES, gas="ideal", **kw)
    d = batch_discharge(11e5, 3e5, 1.01325e5, vessel=VES, d=3e-3, cd=0.8, **kw)
    assert d["time_s"][0] == pytest.approx(r.time_s, rel=1e-8)
    assert d["Tw_end_K"][0] == pytest.approx(r.to_dict()["final"]["Tw_K"], rel=1e-8)


def test_refused_without_a_wall_and_outside_the_range():
    with pytest.raises(InputError, match="T_wall0 is only used by a thermal model with a wall"):
        airtank.discharge("10 bar(g)", "2 bar(g)", outlet="d=3 mm, cd=0.8", volume="50 L", thermal="adiabatic",
                          T_wall0="40 degC")
    with pytest.raises(InputError, match="T_wall0 is only used"):
        batch_discharge(11e5, 3e5, V=0.05, d=3e-3, cd=0.8, thermal="isothermal", T_wall0=313.15)
    with pytest.raises(InputError, match="initial wall temperature '5 K' is outside 70–1500 K"):
        airtank.charge("0 bar(g)", "6 bar(g)", "8 bar(g)", inlet="d=3 mm, cd=0.8", volume="50 L", T_wall0="5 K")


def test_cli_option(capsys):
    import json

    assert main(["charge", "--p0", "0 bar(g)", "--until", "6 bar(g)", "--supply", "8 bar(g)", "--inlet",
                 "d=3 mm, cd=0.8", "--volume", "50 L", "--gas", "ideal", "--T-wall0", "40 degC", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["inputs"]["T_wall0_K"] == pytest.approx(313.15)
    assert main(["charge", "--p0", "0 bar(g)", "--until", "6 bar(g)", "--supply", "8 bar(g)", "--inlet",
                 "d=3 mm, cd=0.8", "--volume", "50 L", "--thermal", "isothermal", "--T-wall0", "40 degC"]) == 2
    assert capsys.readouterr().err.startswith("error: --T-wall0: T_wall0 is only used")
