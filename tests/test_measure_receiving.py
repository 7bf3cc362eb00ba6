"""Flow from the pressure rise in a receiving tank (review eqs. 13–17) and q = f(u)
(airtank.measure.receiving), against engine charges with known valves."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from airtank.errors import InputError
from airtank.flow.components import ISO6358
from airtank.gas import get_gas
from airtank.measure.log import Log, read_log
from airtank.measure.receiving import receiving_flow
from airtank.sim.engine import Link, Model, Network, Reservoir, TankNode, run

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("make_logs", ROOT / "examples" / "logs" / "make_logs.py")
assert _spec and _spec.loader
make_logs = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(make_logs)
GAS = get_gas("air", "ideal")


def _engine_charge(thermal: str = "adiabatic"):
    V, T1, p1 = 0.02, 293.15, 7e5
    net = Network([TankNode(V, 1e5, T1)], [Reservoir(p1, T1)], [Link(1, 0, ISO6358(1e-8, 0.3))], GAS, thermal)
    raw = run(net, 10.0, None, rtol=1e-12)
    t = np.linspace(0.0, 10.0, 501)
    Y = raw.sol(t)
    p = Y[0] * GAS.R * (Y[1] if thermal != "isothermal" else T1) / V
    mod = Model(net)
    qin = np.array([mod.rhs(float(t[k]), Y[:, k])[0] for k in range(t.size)])   # dm/dt of the tank
    return Log(t, p, {"p": (t, p)}, {"p": "p"}), V, p1, T1, qin


def test_energy_balance_form_equals_the_engine_flow():
    log, V, p1, T1, qin = _engine_charge("adiabatic")
    r = receiving_flow(log, V, p1=p1, T1=T1)
    fl = r.series["flow"]
    t = np.asarray(fl["time_s"])
    q = np.asarray(fl["qm_kg_s"])
    q_eng = np.interp(t, log.t, qin)
    # derivative of noise-free data by local quadratics (window 15 samples): the bias
    # |p'''|·h²/10 of the subsonic curvature stays below 1e-4 (median) and 1e-3 at the
    # kink of the choked/subsonic switch
    rel = np.abs(q - q_eng) / q_eng
    assert np.median(rel) < 1e-4 and np.max(rel) < 1e-3


def test_review_eq16_differs_by_the_isentropic_factor():
    log, V, p1, T1, _ = _engine_charge("adiabatic")
    re_ = receiving_flow(log, V, p1=p1, T1=T1, method="review")
    en = receiving_flow(log, V, p1=p1, T1=T1, method="energy")
    p = np.asarray(en.series["flow"]["p_Pa"])
    ratio = np.asarray(re_.series["flow"]["qm_kg_s"]) / np.asarray(en.series["flow"]["qm_kg_s"])
    # eq. (16) / energy balance = (p1/p)^((κ-1)/κ) exactly (algebra)
    assert np.allclose(ratio, (p1 / p) ** (0.4 / 1.4), rtol=1e-12)
    # eq. (17): q_v = ϑ1 q_m with ϑ1 = R T1/p1
    assert np.allclose(np.asarray(re_.series["flow"]["qv1_m3_s"]),
                       np.asarray(re_.series["flow"]["qm_kg_s"]) * 287.05 * T1 / p1, rtol=1e-12)


def test_isothermal_receiving_tank():
    log, V, p1, T1, qin = _engine_charge("isothermal")
    r = receiving_flow(log, V, p1=p1, T1=T1, method="isothermal")
    fl = r.series["flow"]
    q_eng = np.interp(np.asarray(fl["time_s"]), log.t, qin)
    assert np.median(np.abs(np.asarray(fl["qm_kg_s"]) - q_eng) / q_eng) < 1e-4   # as above


def test_static_characteristic_q_of_u(tmp_path):
    cols, truth = make_logs.make_valve_signal()
    path = tmp_path / "valve.csv"
    make_logs.write_csv(path, cols)
    log = read_log(path)
    assert log.has("u") and log.has("p1")
    r = receiving_flow(log, truth["V_m3"], T1=truth["T1_K"])
    ch = r.series["characteristic"]
    assert list(ch["u"]) == truth["u_V"]
    for q, lo, hi, qt in zip(ch["qm_kg_s"], ch["qm_kg_s_ci_low"], ch["qm_kg_s_ci_high"], truth["qm_kg_s"],
                             strict=True):
        assert lo <= qt <= hi, (q, lo, hi, qt)
        assert (hi - lo) / qt < 0.05
    # proportional valve: q linear in u through the origin (C = 0.05 u dm3/(s bar))
    slope = np.polyfit(ch["u"], ch["qm_kg_s"], 1)
    assert abs(slope[1]) < 0.02 * max(ch["qm_kg_s"])


def test_receiving_errors():
    t = np.linspace(0, 1, 20)
    p = 1e5 + 1e5 * t
    lg = Log(t, p, {"p": (t, p)}, {"p": "p"})
    with pytest.raises(InputError, match="upstream pressure is needed") as e:
        receiving_flow(lg, "10 L")
    assert e.value.param == "p1"
    with pytest.raises(InputError, match="is not above the receiving-tank pressure"):
        receiving_flow(lg, "10 L", p1="1.5 bar(a)")
    with pytest.raises(InputError, match="unknown method"):
        receiving_flow(lg, "10 L", p1="6 bar(g)", method="magic")


def test_receiving_needs_enough_samples_per_window():
    t = np.array([0.0, 1.0, 2.0])
    p = np.array([1e5, 1.1e5, 1.2e5])
    with pytest.raises(InputError, match="derivative window") as e:
        receiving_flow(Log(t, p, {"p": (t, p)}, {"p": "p"}), "10 L", p1="6 bar(g)")
    assert e.value.param == "window"
