"""Batched engine (issue 8, items 1 and 5): one vectorised integration for a batch of
single-tank ideal-gas charges/discharges equals the single-run engine case by case;
per-case masks and early finishers; vectorised twins of the models; bad input."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

import airtank
from airtank.errors import InputError, ModelRangeError
from airtank.flow.components import ISO6358, Nozzle, Orifice, orifice_C
from airtank.flow.network import Series
from airtank.sim.batch import batch_charge, batch_discharge, nozzle_mass_flow_array
from airtank.sim.tank import Vessel
from airtank.thermo.heat import h_inner, h_inner_jets, jet_nusselt

THERMALS = [("isothermal", None), ("adiabatic", None), ("polytropic", 1.25), ("heat-transfer", None)]


def _component(kind: str, d: float, cd: float, b: float, m: float, kc: float):
    if kind == "orifice":
        return Orifice(d, cd)
    if kind == "nozzle":
        return Nozzle(d, cd)
    return ISO6358(orifice_C(d, cd) * kc, b, m)


# the review's ranges for the ideal gas: tanks 5 L–5 m3, 2–40 bar, orifices 3–100 mm
_case = st.tuples(
    st.floats(2e5, 40e5),                     # high pressure (p0 of a discharge, supply of a charge)
    st.floats(0.05, 0.95),                    # where until lies between low and high
    st.floats(5e-3, 5.0),                     # V
    st.sampled_from(["orifice", "nozzle", "iso"]),
    st.floats(3e-3, 0.1),                     # d
    st.floats(0.6, 0.9),                      # cd
    st.floats(0.1, 0.7),                      # b (iso)
    st.floats(0.4, 0.7),                      # m (iso)
    st.floats(0.5, 1.5),                      # C factor (iso)
    st.floats(263.0, 313.0),                  # T0
    st.floats(263.0, 313.0),                  # ambient
)


def _check(df, results, until):
    for i, r in enumerate(results):
        d = r.to_dict(series=False)
        fin = d["final"]
        row = df.iloc[i]
        assert row["reached"] and row["status"] == "reached"
        # 1e-6: the criterion; both integrate at rtol 1e-10 (measured agreement ~1e-9)
        assert row["time_s"] == pytest.approx(r.time_s, rel=1e-6)
        assert row["p_end_Pa"] == pytest.approx(until[i], rel=1e-9)
        assert row["p_end_Pa"] == pytest.approx(fin["p_Pa"], rel=1e-6)
        assert row["T_end_K"] == pytest.approx(fin["T_K"], rel=1e-6)
        assert row["m_end_kg"] == pytest.approx(fin["m_kg"], rel=1e-6)
        assert row["Tw_end_K"] == pytest.approx(fin["Tw_K"], rel=1e-6)
        # the engine takes extremes over its samples (400 points + steps); the batch over the
        # cubic interpolant of every step: the batch's minimum may be slightly lower
        assert row["T_min_K"] == pytest.approx(d["T_min_K"], rel=1e-5)
        assert row["T_max_K"] == pytest.approx(d["T_max_K"], rel=1e-5)
        assert row["T_min_K"] <= d["T_min_K"] * (1 + 1e-6)
        assert row["T_max_K"] >= d["T_max_K"] * (1 - 1e-6)
        choked = [ph for ph in d["phases"] if ph["regime"] == "choked"]
        t_ch = choked[0]["t_end_s"] if choked else 0.0
        assert row["t_choked_end_s"] == pytest.approx(t_ch, rel=1e-6, abs=1e-9 * r.time_s)
        U0 = abs(d["energy"]["U_start_J"])
        assert abs(row["energy_balance_error_J"]) < 1e-6 * U0
        assert abs(row["mass_balance_error_kg"]) < 1e-9 * max(fin["m_kg"], row["m_end_kg"])


@pytest.mark.slow
@pytest.mark.parametrize(("thermal", "n"), THERMALS)
@settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow],
          phases=[Phase.explicit, Phase.reuse, Phase.generate])  # no shrinking: each example runs the engine
@given(cases=st.lists(_case, min_size=5, max_size=5))
def test_random_discharges_batch_equals_loop(thermal, n, cases):
    p0 = np.array([c[0] for c in cases])
    back = np.full(len(cases), 101325.0)
    until = back + (p0 - back) * np.array([c[1] for c in cases])
    V = np.array([c[2] for c in cases])
    comps = [_component(*c[3:9]) for c in cases]
    T0 = np.array([c[9] for c in cases])
    amb = np.array([c[10] for c in cases])
    kw = {"n": n} if n else {}
    df = batch_discharge(p0, until, back, V=V, outlet=comps, T0=T0, ambient=amb, thermal=thermal, **kw)
    res = [airtank.discharge(float(p0[i]), float(until[i]), float(back[i]), comps[i], volume=float(V[i]),
                             thermal=thermal, T0=float(T0[i]), ambient=float(amb[i]), gas="ideal", **kw)
           for i in range(len(cases))]
    _check(df, res, until)


@pytest.mark.slow
@pytest.mark.parametrize(("thermal", "n"), THERMALS)
@settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow],
          phases=[Phase.explicit, Phase.reuse, Phase.generate])  # no shrinking: each example runs the engine
@given(cases=st.lists(_case, min_size=5, max_size=5), lows=st.lists(st.floats(0.0, 1.0), min_size=5, max_size=5))
def test_random_charges_batch_equals_loop(thermal, n, cases, lows):
    ps = np.array([c[0] for c in cases])
    # p0 from 1 bar(a) to 60 % of the supply
    p0 = 1e5 + (0.6 * ps - 1e5) * np.array(lows)
    until = p0 + (ps - p0) * np.array([c[1] for c in cases])
    V = np.array([c[2] for c in cases])
    comps = [_component(*c[3:9]) for c in cases]
    T0 = np.array([c[9] for c in cases])
    amb = np.array([c[10] for c in cases])
    Ts = amb + 10.0
    kw = {"n": n} if n else {}
    df = batch_charge(p0, until, ps, T_supply=Ts, V=V, inlet=comps, T0=T0, ambient=amb, thermal=thermal, **kw)
    res = [airtank.charge(float(p0[i]), float(until[i]), float(ps[i]), float(Ts[i]), comps[i], volume=float(V[i]),
                          thermal=thermal, T0=float(T0[i]), ambient=float(amb[i]), gas="ideal", **kw)
           for i in range(len(cases))]
    _check(df, res, until)


def test_arrays_and_objects_give_the_same_table():
    d = np.array([3e-3, 10e-3, 50e-3])
    cd = np.array([0.8, 0.7, 0.9])
    a = batch_discharge(10e5, 3e5, 1e5, V=[0.01, 0.5, 5.0], d=d, cd=cd, nozzle=[False, True, False])
    b = batch_discharge(10e5, 3e5, 1e5, V=[0.01, 0.5, 5.0],
                        outlet=[Orifice(3e-3, 0.8), Nozzle(10e-3, 0.7), "d=50 mm, cd=0.9"])
    # the same equations; only the summation order of SIMD loops may differ with the batch size
    np.testing.assert_allclose(a["time_s"].to_numpy(), b["time_s"].to_numpy(), rtol=1e-12)
    c = batch_discharge(10e5, 3e5, 1e5, V=0.01, C=orifice_C(3e-3, 0.8), b=0.528)
    assert c["time_s"][0] == pytest.approx(a["time_s"][0], rel=1e-12)


def test_vessel_arrays_equal_vessel_objects_and_the_engine():
    ves = [Vessel(0.3, 0.7, 0.005), Vessel(0.5, 2.0, 0.008, "vertical", "aluminium"),
           Vessel(1.2, 3.0, 0.012, "horizontal", "stainless")]
    a = batch_discharge(20e5, 4e5, vessel=ves, d=8e-3, cd=0.8, T0=300.0, ambient=290.0, h_out=8.0)
    b = batch_discharge(20e5, 4e5, D=[0.3, 0.5, 1.2], L=[0.7, 2.0, 3.0], wall=[0.005, 0.008, 0.012],
                        orientation=["horizontal", "vertical", "horizontal"],
                        material=["steel", "aluminium", "stainless"], d=8e-3, cd=0.8, T0=300.0, ambient=290.0,
                        h_out=8.0)
    for col in ("time_s", "T_end_K", "Tw_end_K", "T_min_K"):
        np.testing.assert_allclose(a[col].to_numpy(), b[col].to_numpy(), rtol=1e-13)
    r = airtank.discharge(20e5, 4e5, None, "d=8 mm, cd=0.8", vessel=ves[1], T0=300.0, ambient=290.0, h_out=8.0,
                          gas="ideal")
    assert a["time_s"][1] == pytest.approx(r.time_s, rel=1e-6)
    assert a["Tw_end_K"][1] == pytest.approx(r.final["Tw_K"], rel=1e-6)


def test_early_finishers_and_t_max_are_masked_out():
    # time scales from milliseconds to hours in one batch; the short t_max of case 3 stops it
    V = np.array([5e-3, 5.0, 0.05, 5.0])
    d = np.array([0.1, 3e-3, 0.01, 3e-3])
    t_max = np.array([1e6, 1e6, 1e6, 10.0])
    df = batch_discharge(40e5, 2e5, 1e5, V=V, d=d, cd=0.8, t_max=t_max)
    assert df["reached"].tolist() == [True, True, True, False]
    assert df["status"][3] == "t_max" and df["time_s"][3] == pytest.approx(10.0, rel=1e-12)
    assert df["time_s"][1] / df["time_s"][0] > 1e4
    for i in range(3):  # each case as if it were alone
        one = batch_discharge(40e5, 2e5, 1e5, V=V[i], d=d[i], cd=0.8)
        assert one["time_s"][0] == pytest.approx(df["time_s"][i], rel=1e-12)
        assert one["T_end_K"][0] == pytest.approx(df["T_end_K"][i], rel=1e-12)
    # the state at t_max is the engine's state at 10 s
    eng = airtank.discharge(40e5, None, 1e5, "d=3 mm, cd=0.8", volume=5.0, t_max=10.0, gas="ideal")
    assert df["p_end_Pa"][3] == pytest.approx(float(eng.pressure_at(10.0)), rel=1e-6)


def test_condensing_states_are_flagged_as_the_engine_refuses_them():
    df = batch_discharge(40e5, 1.5e5, 1e5, V=0.05, d=5e-3, cd=0.8, T0=[200.0, 293.15], ambient=293.15,
                         thermal="adiabatic")
    assert df["status"].tolist() == ["condensing", "reached"]
    assert df["reached"].tolist() == [False, True]
    with pytest.raises(ModelRangeError, match="liquid or condensing"):
        airtank.discharge(40e5, 1.5e5, 1e5, "d=5 mm, cd=0.8", volume=0.05, T0=200.0, ambient=293.15,
                          thermal="adiabatic", gas="ideal")


def test_broadcasting_flattens_in_c_order():
    p0 = np.array([[10e5], [20e5]])
    V = np.array([0.05, 0.5, 5.0])
    df = batch_discharge(p0, 2e5, 1e5, V=V, C=1e-8, b=0.4, thermal="isothermal")
    assert len(df) == 6 and df["case"].tolist() == list(range(6))
    t = df["time_s"].to_numpy().reshape(2, 3)
    np.testing.assert_allclose(t[:, 1] / t[:, 0], 10.0, rtol=1e-9)  # isothermal: t ∝ V


def test_choked_phase_end():
    # b = 0.5, back 1 bar: choked down to 2 bar(a); stop at 1.5 bar(a)
    df = batch_discharge([10e5, 1.8e5], 1.5e5, 1e5, V=0.05, C=1e-8, b=0.5, thermal="isothermal")
    r = airtank.discharge(10e5, 1.5e5, 1e5, "C=1e-8 m^3/(s*Pa), b=0.5", volume=0.05, thermal="isothermal",
                          gas="ideal")
    ch = next(ph for ph in r.phases if ph["regime"] == "choked")
    assert df["t_choked_end_s"][0] == pytest.approx(ch["t_end_s"], rel=1e-8)
    assert df["t_choked_end_s"][1] == 0.0   # 1.8 bar(a) < 2 bar(a): never choked
    up = batch_charge(1e5, 1.5e5, 8e5, V=0.05, C=1e-8, b=0.3, thermal="adiabatic")
    assert up["t_choked_end_s"][0] == up["time_s"][0]  # 1.5 < 0.3·8 bar: choked throughout


@settings(max_examples=60, deadline=None)
@given(T=st.floats(150, 500), Tw=st.floats(150, 500), rho=st.floats(0.01, 60.0), L=st.floats(0.05, 5.0),
       q=st.sampled_from([0.0, 1e-4, 0.3]), d=st.floats(1e-3, 0.1), fluid=st.sampled_from(["air", "nitrogen"]))
def test_h_inner_array_equals_scalar(T, Tw, rho, L, q, d, fluid):
    # the kernel's one correlation on arrays (batch) equals its scalar call (single runs);
    # the jet refers to the vessel diameter D, here L (a horizontal vessel)
    ref = h_inner(T, Tw, rho, 1004.7, L, fluid, q, d)
    nu = jet_nusselt(np.array([q, 0.0]), d, np.array([T, T]), fluid)
    got = h_inner_jets(np.array([T, T]), np.array([Tw, Tw]), rho, 1004.7, L, fluid, nu, L)
    assert got[0] == pytest.approx(ref, rel=1e-13)
    assert got[1] == pytest.approx(h_inner(T, Tw, rho, 1004.7, L, fluid), rel=1e-13)


@settings(max_examples=60, deadline=None)
@given(p1=st.floats(1e5, 40e5), r=st.floats(0.0, 1.0), T1=st.floats(200, 400), d=st.floats(3e-3, 0.1),
       cd=st.floats(0.5, 1.0))
def test_nozzle_array_equals_component(p1, r, T1, d, cd):
    noz = Nozzle(d, cd)
    ref = noz.qm(p1, T1, r * p1, T1, airtank.get_gas("air", "ideal"))
    got = nozzle_mass_flow_array(noz.A, np.array([p1]), T1, np.array([r * p1]), 1.4, 287.05)
    assert got[0] == pytest.approx(ref, rel=1e-12, abs=1e-300)


@pytest.mark.parametrize(("kw", "param", "match"), [
    ({"p0": [10e5, 8e5, 6e5, 3e5], "until": 4e5}, "until", r"case 3: until 4 bar\(a\) is not between"),
    ({"p0": 10e5, "until": 4e5, "back": [1e5, 12e5]}, "back", r"case 1: back pressure 12 bar\(a\) is not below"),
    ({"V": [0.05, -1.0]}, "V", r"case 1: tank volume V = -1 m3 must be positive"),
    ({"b": [0.5, 1.2]}, "b", r"case 1: critical pressure ratio b = 1.2"),
    ({"C": [1e-8, 0.0]}, "C", r"case 1: sonic conductance"),
    ({"m": 3.0}, "m", r"subsonic index m = 3"),
    ({"thermal": "warm"}, "thermal", "unknown thermal model"),
    ({"thermal": "polytropic"}, "n", "needs the polytropic index"),
    ({"thermal": "polytropic", "n": [1.2, 2.5]}, "n", r"case 1: polytropic index n = 2.5"),
    ({"n": 1.2}, "n", "only used with"),
    ({"T0": [293.15, np.nan]}, "T0", r"case 1: T0 = nan is not a finite number"),
    ({"p0": [10e5, 8e5], "V": [0.05, 0.1, 0.2]}, "p0", "do not broadcast"),
    ({"until": None}, "until", "target pressure"),
    ({"h_out": -1.0}, "h_out", "h_out"),
    ({"C": None, "b": None}, "outlet", "needs an outlet"),
    ({"V": None}, "V", "needs a size"),
    ({"vessel": "D=0.3 m, L=0.7 m"}, "vessel", "one of V, vessel"),
    ({"C": None, "b": None, "outlet": [ISO6358(1e-8, 0.5, dp_crack=1e4)]}, "outlet", "cracking pressure"),
    ({"C": None, "b": None, "outlet": Series([ISO6358(1e-8, 0.5), ISO6358(1e-8, 0.5)])}, "outlet",
     "not supported by the batch engine"),
    ({"d": 3e-3, "nozzle": True}, "C", "not both"),
    ({"C": None, "d": [3e-3, 2e-3], "cd": [0.8, 1.5]}, "cd", r"case 1: discharge coefficient cd = 1.5"),
    ({"rtol": 1.0}, "rtol", "rtol"),
])
def test_bad_input_names_the_parameter_and_the_case(kw, param, match):
    args = {"p0": 10e5, "until": 2e5, "back": 1e5, "V": 0.05, "C": 1e-8, "b": 0.5, "thermal": "adiabatic"}
    args.update(kw)
    with pytest.raises(InputError, match=match) as ei:
        batch_discharge(**args)
    assert ei.value.param == param


def test_bad_charge_input():
    with pytest.raises(InputError, match=r"case 1: until 9 bar\(a\) is not between p0") as ei:
        batch_charge(1e5, [5e5, 9e5], 8e5, V=0.05, C=1e-8, b=0.5)
    assert ei.value.param == "until"
    with pytest.raises(InputError, match=r"case 0: supply pressure") as ei:
        batch_charge(9e5, 9.5e5, 8e5, V=0.05, C=1e-8, b=0.5)
    assert ei.value.param == "supply"
    with pytest.raises(InputError, match="one per case") as ei:
        batch_charge(1e5, 5e5, 8e5, vessel=[Vessel(0.3, 0.7)] * 3, C=[1e-8, 2e-8], b=0.5)
    assert ei.value.param == "vessel"


def test_public_names():
    assert airtank.batch_discharge is batch_discharge
    assert airtank.batch_charge is batch_charge


@settings(max_examples=40, deadline=None)
@given(p=st.floats(1e4, 60e5), T=st.floats(70.0, 139.0), fluid=st.sampled_from(["air", "nitrogen"]))
def test_dew_line_table_agrees_with_the_engine_check(p, T, fluid):
    from airtank.errors import ModelRangeError as MRE
    from airtank.gas.select import check_gas_phase, dew_temperature
    from airtank.sim.batch import _condensing

    Td = dew_temperature(fluid, p)
    if Td is not None and abs(T - Td) < 0.05:  # the table interpolates the dew line to ~0.01 K
        return
    try:
        check_gas_phase(fluid, p, T)
        refused = False
    except MRE:
        refused = True
    assert bool(_condensing(fluid, np.array([p]), np.array([T]))[0]) == refused


def test_nitrogen_heat_transfer_charge_equals_engine():
    df = batch_charge(1e5, [5e5, 9e5], 10e5, T_supply=300.0, V=[0.02, 2.0], d=[4e-3, 20e-3], cd=0.8,
                      nozzle=[True, False], T0=290.0, ambient=295.0, fluid="nitrogen")
    for i, (pu, V, comp) in enumerate([(5e5, 0.02, "nozzle, d=4 mm, cd=0.8"), (9e5, 2.0, "d=20 mm, cd=0.8")]):
        r = airtank.charge(1e5, pu, 10e5, 300.0, comp, volume=V, T0=290.0, ambient=295.0, fluid="nitrogen",
                           gas="ideal")
        assert df["time_s"][i] == pytest.approx(r.time_s, rel=1e-6)
        assert df["T_end_K"][i] == pytest.approx(r.final["T_K"], rel=1e-6)
        assert df["Tw_end_K"][i] == pytest.approx(r.final["Tw_K"], rel=1e-6)
