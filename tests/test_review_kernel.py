"""Regression tests of the review of issue 12 (one physics kernel): each test failed on the
code as merged and names the defect it locks."""

from __future__ import annotations

import numpy as np
import pytest

import airtank
from airtank.errors import InputError
from airtank.flow.spec import component
from airtank.gas import get_gas
from airtank.sim import thermal
from airtank.sim.engine import Link, Model, Network, Reservoir, TankNode
from airtank.sim.tank import vessel_for_volume


# -- the wall start of a network built directly (apps, fits) ----------------------------
def test_tank_node_wall_starts_at_the_gas_temperature_by_default():
    # T_wall0 (issue 14) moved the engine's default wall start from T0 to the ambient; the
    # applications (CAES, recovery, brakes) and the flow fits build TankNode without Tw0 and
    # state "the wall starts each phase at the gas temperature": their numbers moved (the CAES
    # example's 7.7 kJ became 7.53 kJ).  The public workflows pass Tw0 explicitly.
    g = get_gas("air", "ideal")
    ves = vessel_for_volume(0.028)
    net = Network([TankNode(0.028, 6e5, 340.0, ves, "tank")], [Reservoir(1e5, 293.15, "atm")],
                  [Link(0, 1, component("d=1 mm, cd=0.8"), "out")], g, "heat-transfer",
                  None, 293.15, 5.0)
    assert Model(net).y0()[2] == 340.0
    net.tanks[0].Tw0 = 300.0
    assert Model(net).y0()[2] == 300.0
    # the public workflow's default stays the ambient (stated in assumptions)
    r = airtank.discharge("6 bar(a)", "2 bar(a)", outlet="d=1 mm, cd=0.8", volume="28 L", gas="ideal",
                          T0="340 K", ambient="293.15 K")
    assert r.Tw[0][0] == 293.15


# -- the thermal registry ---------------------------------------------------------------
@pytest.fixture
def apps_only_model():
    @thermal.register
    class AppsOnly(thermal.ThermalModel):
        name = "review-apps-only"
        summary = "a plug-in offered to the applications only"
        fixed_T = True
        contexts = frozenset({"apps"})
        imposed_T = thermal.Isothermal.imposed_T
        imposed_T_rate = thermal.Isothermal.imposed_T_rate
        rates = thermal.Isothermal.rates

    yield AppsOnly
    thermal.unregister("review-apps-only")


def test_get_finds_a_model_of_any_context(apps_only_model):
    # get() resolved in the engine's context, so a plug-in model of the applications or the
    # vehicle (looked up by get() in vehicle/model.py and the web form) was "unknown"
    assert thermal.get("review-apps-only") is apps_only_model
    assert thermal.get(" Review_Apps_Only ") is apps_only_model
    assert thermal.resolve("review-apps-only", context="apps") == "review-apps-only"
    with pytest.raises(InputError, match="unknown thermal model 'review-apps-only': use isothermal"):
        thermal.resolve("review-apps-only")


@pytest.mark.parametrize("bad", [1.4, True, b"ht", ["ht"], "", "   "])
def test_resolve_odd_input_is_an_input_error(bad):
    with pytest.raises(InputError, match="thermal model") as e:
        thermal.resolve(bad)
    assert "isothermal" in str(e.value)


def test_unknown_context_is_a_value_error():
    # resolve(None, context=...) raised a bare KeyError
    with pytest.raises(ValueError, match="unknown context"):
        thermal.resolve(None, context="bogus")


# -- the parameter table with odd types --------------------------------------------------
@pytest.mark.parametrize(("name", "value"), [
    ("p_atm", 10**400), ("p0", 10**400), ("T0", 10**400), ("n", 10**400), ("h_out", 10**400), ("points", 10**400),
    ("t_max", 10**400), ("p0", "1e400 bar(a)"), ("p_atm", "1e400 kPa"), ("n", b"1.3"), ("h_out", b"5"),
], ids=lambda v: repr(v)[:12])
def test_parse_refuses_huge_infinite_and_bytes_with_an_input_error(name, value):
    # a 400-digit int raised OverflowError (a traceback), '1e400 bar(a)' parsed to inf for p0,
    # p_atm said "cannot read 'inf kPa'", and bytes were read for n but refused for h_out
    from airtank import params

    # (text with a unit is refused by airtank.units as it reads the number: "overflows ... finite")
    with pytest.raises(InputError, match=r"finite number|not bytes|overflows .*give a finite value") as e:
        params.parse(name, value)
    assert len(str(e.value)) < 200


@pytest.mark.parametrize(("name", "value", "si"), [
    ("p_atm", np.int64(101325), 101325.0), ("p0", np.float32(5e5), 5e5), ("points", np.int64(300), 300),
    ("T0", np.float64(300.0), 300.0),
])
def test_parse_takes_numpy_scalars_as_numbers(name, value, si):
    # np.int64 was refused for p_atm ("must be a pressure with its unit") where np.float64
    # was accepted; np.float32 for p0 was read as text ("'500000.0' has no unit")
    from airtank import params

    assert params.parse(name, value) == si


def test_parse_refuses_numpy_booleans_as_booleans():
    from airtank import params

    with pytest.raises(InputError, match="must be a number"):
        params.parse("n", np.bool_(True))


def test_workflow_pressures_follow_the_table_no_warning_leaks():
    # p0 = '1e400 bar(a)' reached _path's geomspace as inf (RuntimeWarnings on stderr) before
    # a range check named it 'inf bar(a)'
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InputError, match=r"'1e400 bar\(a\)': the number overflows .*give a finite value") as e:
            airtank.discharge("1e400 bar(a)", "2 bar(a)", outlet="d=2 mm, cd=0.8", volume="5 L", gas="ideal")
    assert e.value.param == "p0"
    with pytest.raises(InputError, match="finite") as e:
        airtank.tank_to_tank("10 bar(a)", 10**400, "d=2 mm, cd=0.8", volume="5 L", volume_2="5 L", gas="ideal")
    assert e.value.param == "p0_2"
    with pytest.raises(InputError, match="p0 is required"):
        airtank.discharge(None, "2 bar(a)", outlet="d=2 mm, cd=0.8", volume="5 L", gas="ideal")


# -- the fitted EOS's fall-back ----------------------------------------------------------
def test_fit_fallback_keeps_the_gas_choice_and_takes_the_wider_fit():
    # an adiabatic charge from a 350 K supply heats the gas to 476 K, past the narrow fit's
    # 450 K: the rerun went to CoolProp (30 s instead of 2 s) although the wide fit (≤ 500 K)
    # holds every state, and the rerun's assumptions lost the "gas=auto: chose real" line
    r = airtank.charge("1 bar(a)", "35 bar(a)", "38 bar(a)", "350 K", "d=2 mm, cd=0.8", volume="5 L",
                       thermal="adiabatic")
    assert r.gas["backend"] == "airtank fitted EOS (HEOS fit, 100–500 K, ≤ 300 bar)"
    assert float(r.T.max()) > 470.0
    assert any(a.startswith("gas=auto: chose real") for a in r.assumptions)
    redone = [a for a in r.assumptions if "left the fitted EOS's range" in a]
    assert len(redone) == 1 and redone[0].endswith("redone with airtank fitted EOS (HEOS fit, 100–500 K, ≤ 300 bar)")
    from airtank.gas.fast import FastGas

    wide = FastGas("air", "wide")
    assert all(wide.in_range(float(p), float(T)) for p, T in zip(r.p[0], r.T[0], strict=True))


# -- the located temperature extrema -----------------------------------------------------
def test_extremum_cap_never_drops_the_global_extremum(monkeypatch):
    # the single run located the first _MAX_EXTREMA sampled turns of T only: on a long run
    # whose integrator noise gives many tiny turns first, T_max fell back to the nearest sample
    from airtank.sim import api

    kw = dict(p0="1 bar(a)", supply="8 bar(a)", inlet="d=2 mm, cd=0.8", outlet="d=1.5 mm, cd=0.8", volume="50 L",
              gas="ideal", thermal="adiabatic", points=60)
    located = api.charge_discharge(**kw).to_dict(series=False)["T_max_K"]
    monkeypatch.setattr(api, "_MAX_EXTREMA", 0)
    capped = api.charge_discharge(**kw).to_dict(series=False)["T_max_K"]
    assert capped == located


# -- the review's polytrope on the real gas ----------------------------------------------
def test_review_polytrope_real_gas_heat_closes_the_energy_balance():
    # the heat that holds the real gas on p/ρⁿ = const used a forward difference of the
    # implicit T(ρ) on the polytrope: its solver noise left 5e-9 of the enthalpy unbalanced
    # (and cost steps); the analytic slope with central differences of p(ρ, T) leaves ~6e-11.
    # Bound 5e-10: the partials' roundoff (~1e-10) times a few.
    r = airtank.discharge("30 bar(a)", "2 bar(a)", outlet="d=2 mm, cd=0.8", volume="5 L",
                          thermal="polytropic-review", n=1.2, gas="real")
    e = r.energy[0]
    assert abs(e["energy_balance_error_J"]) < 5e-10 * e["H_out_J"]


# -- the docs' code examples run ---------------------------------------------------------
def _python_blocks(name):
    import pathlib
    import re

    text = (pathlib.Path(__file__).resolve().parent.parent / "docs" / name).read_text(encoding="utf-8")
    return re.findall(r"```python\n(.*?)```", text, re.S)


def test_architecture_thermal_model_example_runs():
    # the example gave rates() 17 parameters where the engines pass 21 (qin, qout, qTin, n):
    # "adding a thermal model is one class" failed with a TypeError in every path
    from airtank.sim.batch import batch_discharge

    (block,) = _python_blocks("architecture.md")
    ns: dict = {}
    exec(compile(block, "docs/architecture.md", "exec"), ns)
    try:
        r = airtank.discharge("10 bar(a)", "2 bar(a)", outlet="d=2 mm, cd=0.8", volume="5 L", thermal="constant-h",
                              gas="ideal")
        d = batch_discharge(10e5, 2e5, V=0.005, d=2e-3, cd=0.8, thermal="constant-h")
        assert d["time_s"][0] == pytest.approx(r.time_s, rel=1e-8)
        assert abs(r.energy[0]["energy_balance_error_J"]) < 1e-9 * r.energy[0]["H_out_J"]
    finally:
        thermal.unregister("constant-h")


def test_components_examples_run(capsys):
    ns: dict = {}  # the blocks build on each other (the builder registers the Leak above it)
    for block in _python_blocks("components.md"):
        exec(compile(block, "docs/components.md", "exec"), ns)
    assert "372.19" in capsys.readouterr().out


def test_n_messages_name_the_model_given():
    # the messages said 'polytropic' for polytropic-review too
    with pytest.raises(InputError, match="thermal model 'polytropic-review' needs the polytropic index"):
        airtank.discharge("10 bar(a)", "2 bar(a)", outlet="d=2 mm, cd=0.8", volume="5 L", gas="ideal",
                          thermal="polytropic-review")
    with pytest.raises(InputError, match="only used with --thermal polytropic, polytropic-review"):
        airtank.discharge("10 bar(a)", "2 bar(a)", outlet="d=2 mm, cd=0.8", volume="5 L", gas="ideal",
                          thermal="adiabatic", n=1.3)


# -- drift: the default and the wall test come from the registry ---------------------------
def test_batch_default_thermal_model_is_the_registry_default(monkeypatch):
    # batch_discharge/batch_charge wrote thermal="heat-transfer" in their signatures, a second
    # statement of the engine's default
    from airtank.sim.batch import batch_discharge

    monkeypatch.setitem(thermal.DEFAULTS, "engine", "adiabatic")
    d = batch_discharge(10e5, 2e5, 1e5, V=0.05, C=1e-8, b=0.5)
    assert round(float(d["time_s"][0]), 3) == 64.809      # the adiabatic doctest's number


def test_wall_curve_of_a_plug_in_model_with_a_wall():
    # TankResult.figure drew the wall curve only for thermal == "heat-transfer"
    pytest.importorskip("plotly")

    @thermal.register
    class Walled(thermal.HeatTransfer):
        name = "review-walled"
        aliases = ()

    try:
        r = airtank.discharge("10 bar(a)", "2 bar(a)", outlet="d=2 mm, cd=0.8", volume="5 L", gas="ideal",
                              thermal="review-walled")
        names = [tr.name for tr in r.figure().data]
        assert "wall tank [K]" in names
    finally:
        thermal.unregister("review-walled")


# -- the control-volume polytrope on the real gas ------------------------------------------
def test_control_volume_polytrope_real_gas_bounds():
    # thermal='polytropic' took the ideal-gas law m dT/dt = q_in (n T_in − T) − q_out (n − 1) T
    # for the real gas too: at n = κ = 1.4 a charge of air to 35 bar(a) ended 5.6 K hotter
    # than the adiabatic one, with 1 % of the inflow's enthalpy put in as heat; the law is now
    # written so that n = κ0 is the energy balance's adiabatic tank for any gas
    from airtank.gas.fast import FastGas

    g = FastGas("air")
    kw = dict(inlet="d=2 mm, cd=0.8", volume="5 L", gas=g, T0="293.15 K", ambient="293.15 K")
    ad = airtank.charge("1 bar(a)", "35 bar(a)", "38 bar(a)", thermal="adiabatic", **kw)
    pk = airtank.charge("1 bar(a)", "35 bar(a)", "38 bar(a)", thermal="polytropic", n=1.4, **kw)
    e = pk.energy[0]
    assert abs(e["Q_J"]) < 1e-9 * e["H_in_J"]
    assert pk.time_s == pytest.approx(ad.time_s, rel=1e-8)
    assert pk.final["T_K"] == pytest.approx(ad.final["T_K"], rel=1e-9)
    # n between 1 and κ0: between the isothermal (T_supply = T0) and the adiabatic charge
    mid = airtank.charge("1 bar(a)", "35 bar(a)", "38 bar(a)", thermal="polytropic", n=1.2, **kw)
    assert 293.15 < mid.final["T_K"] < ad.final["T_K"]
    iso = airtank.charge("1 bar(a)", "35 bar(a)", "38 bar(a)", thermal="polytropic", n=1.0, **kw)
    assert iso.final["T_K"] == pytest.approx(293.15, rel=1e-9)


# -- defects in files owned elsewhere (strict xfail: they pass once fixed) -----------------
def test_case_file_runs_the_review_polytrope(tmp_path):
    import pathlib

    from airtank.cases import load_case, run_case

    ex = pathlib.Path(__file__).resolve().parent.parent / "examples" / "case-discharge.toml"
    text = ex.read_text(encoding="utf-8").replace('thermal = "isothermal"', 'thermal = "polytropic-review"\nn = 1.3')
    (tmp_path / "c.toml").write_text(text, encoding="utf-8")
    run_case(load_case(tmp_path / "c.toml"))


def test_apps_network_gives_a_plug_in_wall_model_its_vessel():
    from airtank.apps import _common

    @thermal.register
    class AppsWall(thermal.HeatTransfer):
        name = "review-apps-wall"
        aliases = ()
        contexts = frozenset({"engine", "apps"})

    try:
        _common.run_network([(0.02, 8e5, 293.15, "tank")], [(1e5, 293.15, "atm")],
                            [(0, 1, component("d=1 mm, cd=0.8"), "out")], "review-apps-wall", 293.15,
                            stop=(0, 4e5), t_max=1e4)
    finally:
        thermal.unregister("review-apps-wall")


@pytest.mark.xfail(strict=True, reason="sim/engine.py run(): DOP853 steps straddle the choked/subsonic kink "
                   "(the flow is only C1 at r = b), so the dense output inside that step, where the regime event, "
                   "the sampled series, the located extrema and a stop event in that step are read, is off by up to ~1e-4 "
                   "(the hypothesis case's time_s: 4.2e-4 from the batch's); the batch retakes "
                   "such steps to end at the kink. Fix: make the regime events terminal and restart there "
                   "(piecewise OdeSolution), not done in this review")
def test_single_run_choked_end_equals_the_closed_form():
    # isothermal choked charge: p rises linearly until p = b p_s, t = (b p_s − p0) V / (q R T0)
    # (hypothesis found it: tests/test_batch_engine.py::test_random_charges_batch_equals_loop).
    # Whether a step straddles the kink depends on the step sizes, so several nearby cases
    # are run: on the merged code 8.7e-5 is the worst of them
    from airtank.flow.components import ISO6358

    g = get_gas("air", "ideal")
    c = ISO6358(1.0156147295342638e-05, 0.528, 0.5)
    ps, Ts, V = 3395800.0, 273.6109983795892, 0.0289647
    q = c.qm(ps, Ts, 1e5, 263.0, g)
    worst = 0.0
    for k in range(8):
        T0 = 263.00000000000006 + 0.37 * k
        p0 = 493034.1507633246 * (1.0 + 0.011 * k)
        t_exact = (0.528 * ps - p0) * V / (c.qm(ps, Ts, 1e5, T0, g) * g.R * T0)
        r = airtank.charge(p0, 2296148.088228437, ps, Ts, c, volume=V, thermal="isothermal", T0=T0,
                           ambient=263.6109983795892, gas="ideal")
        assert r.phases[0]["regime"] == "choked"
        worst = max(worst, abs(r.phases[0]["t_end_s"] / t_exact - 1.0))
    assert q > 0 and worst < 1e-8


# -- the batch's choked phase entered later ------------------------------------------------
def test_batch_locates_a_choked_phase_entered_after_the_start():
    # a heat-transfer charge of a warm tank (T0 380 K, supply 283 K, wall 263 K) from
    # p0/p_s = 0.542 > b: the gas cools faster than it fills, p falls below b p_s at 2.7 s
    # and the inlet chokes until 22.7 s; the batch said t_choked_end_s = 0 ("never choked")
    # (hypothesis found it: tests/test_batch_engine.py::test_random_charges_batch_equals_loop,
    # at T0 302.75 K / wall 273 K with the inlet-jet law before issue 14, whose stronger jet
    # cooled the gas faster)
    from airtank.flow.components import Orifice
    from airtank.sim.batch import batch_charge

    c = Orifice(0.005, 0.605930699682069)
    kw = dict(T0=380.0, ambient=263.15, thermal="heat-transfer")
    p0, pu, ps, V, Ts = 163336.41039750283, 217894.99781867722, 301276.2204260656, 0.544694550039127, 283.15
    d = batch_charge(p0, pu, ps, T_supply=Ts, V=V, inlet=c, **kw)
    r = airtank.charge(p0, pu, ps, Ts, c, volume=V, gas="ideal", **kw)
    choked = [ph for ph in r.phases if ph["regime"] == "choked"]
    assert choked and choked[0]["t_start_s"] > 1.0
    # 1e-6: the parity criterion (both at rtol 1e-10)
    assert d["t_choked_end_s"][0] == pytest.approx(choked[0]["t_end_s"], rel=1e-6)
    assert d["time_s"][0] == pytest.approx(r.time_s, rel=1e-6)
