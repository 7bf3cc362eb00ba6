"""Leaks from pressure-decay logs (airtank.measure.leak) against engine runs with known
leak orifices: single decay, two intervals (eqs. 28–35), automatic split, cost."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from airtank.calc.leaks import decay_leak, leak_cost
from airtank.constants import RHO_NORMAL
from airtank.errors import InputError
from airtank.measure.leak import decay_intervals, fit_leak
from airtank.measure.log import Log, read_log

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("make_logs", ROOT / "examples" / "logs" / "make_logs.py")
assert _spec and _spec.loader
make_logs = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(make_logs)


def _log(tmp_path: Path, name: str):
    cols, truth = make_logs.LOGS[name]()
    path = tmp_path / f"{name}.csv"
    make_logs.write_csv(path, cols, "test copy")
    return read_log(path), truth


def test_single_decay_recovers_the_leak_flow(tmp_path):
    log, truth = _log(tmp_path, "leak")
    r = fit_leak(log, "500 L")
    assert r["tau_s_ci"][0] <= truth["tau_s"] <= r["tau_s_ci"][1]
    # the leak mass flow at the reference pressure of the fit, against the leak orifice itself
    from airtank.flow.spec import component

    q_true = component(truth["leak"]).qm(r["p_ref_Pa"], truth["T_K"], 101325.0, truth["T_K"])
    lo, hi = r["qm_kg_s_ci"]
    assert lo <= q_true <= hi
    assert (hi - lo) / q_true < 0.02
    # eq. (18) on the fitted line equals calc.leaks.decay_leak on the same numbers
    iv = r["intervals"][0]
    assert iv["q_free_eq18_m3_s"] > 0
    # the linear eq. (18) counts the average slope: below the start-pressure exponential flow
    assert iv["q_free_eq18_m3_s"] < r["q_free_m3_s"]
    # cost through calc.leaks.leak_cost with the normal flow and 0.1 kWh/Nm3
    c = leak_cost(r["qm_kg_s"] / RHO_NORMAL, 0.1 * 3.6e6, 8760.0, 0.0, 0.2958)
    assert r["P_W"] == pytest.approx(float(c["P_W"]), rel=1e-12)
    assert r["co2_kg_per_year"] == pytest.approx(float(c["co2_kg_per_year"]), rel=1e-12)


def test_eq18_matches_calc_on_a_straight_decay():
    t = np.linspace(0, 100, 101)
    p = 8e5 - 1000.0 * t          # exactly linear
    r = fit_leak(Log(t, p, {"p": (t, p)}, {"p": "p"}), 1.0, split=False)
    ref = float(decay_leak(1.0, 8e5, 8e5 - 1e5, 100.0, 101325.0, 1.0))
    assert r["intervals"][0]["q_free_eq18_m3_s"] == pytest.approx(ref, rel=1e-9)


def test_two_interval_method_recovers_the_leak(tmp_path):
    log, truth = _log(tmp_path, "leak_two_interval")
    q_ref = f"{truth['reference_flow_L_min_ANR']:.10g} L/min ANR"
    r = fit_leak(log, "300 L", reference_flow=q_ref)
    assert r["method"].startswith("two-interval")
    lo, hi = r["qm_kg_s_ci"]
    assert lo <= truth["qm_leak_kg_s"] <= hi
    # the literal endpoint forms of eqs. (32) and (35): eq. 32 within 2 %, eq. 35 (first order
    # in Δp/p, drops of several % here) within 10 %
    assert r["qm_eq32_kg_s"] == pytest.approx(truth["qm_leak_kg_s"], rel=0.02)
    assert r["qm_eq35_kg_s"] == pytest.approx(truth["qm_leak_kg_s"], rel=0.10)
    # V and n cancel: another volume gives the same leak
    r2 = fit_leak(log, "3 m3", reference_flow=q_ref)
    assert r2["qm_kg_s"] == pytest.approx(r["qm_kg_s"], rel=1e-9)
    # the same with explicit time ranges instead of the mark column
    r3 = fit_leak(log, "300 L", reference_flow=q_ref, interval1="2..298", interval2="302..478")
    assert r3["qm_kg_s_ci"][0] <= truth["qm_leak_kg_s"] <= r3["qm_kg_s_ci"][1]


def test_long_record_is_split_into_its_decays(tmp_path):
    log, truth = _log(tmp_path, "leak_long")
    iv = decay_intervals(log.t, log.p)
    assert len(iv) == truth["cycles"]
    r = fit_leak(log, "1 m3")
    assert len(r["intervals"]) == truth["cycles"]
    assert r["tau_s_ci"][0] <= truth["tau_s"] <= r["tau_s_ci"][1]
    # each interval on its own: 95 % intervals, so allow one of three to miss, but by
    # no more than its own half-width
    hits = 0
    for one in r["intervals"]:
        lo, hi = one["tau_s_ci"]
        hits += lo <= truth["tau_s"] <= hi
        assert lo - (hi - lo) / 2 <= truth["tau_s"] <= hi + (hi - lo) / 2
    assert hits >= 2


def test_leak_errors(tmp_path):
    log, _ = _log(tmp_path, "leak_two_interval")
    with pytest.raises(InputError, match="needs --interval1 too"):
        fit_leak(log, "300 L", reference_flow="40 L/min ANR", interval2="300..470")
    with pytest.raises(InputError, match="without a reference state"):
        fit_leak(log, "300 L", reference_flow="40 L/min")
    with pytest.raises(InputError, match="does not fall faster"):
        fit_leak(log, "300 L", reference_flow="40 L/min ANR", interval1="302..478", interval2="2..298")
    with pytest.raises(InputError, match=r"'start\.\.end'"):
        fit_leak(log, "300 L", interval1="10-20")
    with pytest.raises(InputError, match=r"between 1 \(isothermal\) and 1\.4"):
        fit_leak(log, "300 L", n=2.0)
    t = np.linspace(0, 100, 101)
    p = 5e5 + 1000 * t
    with pytest.raises(InputError, match="no decay interval"):
        fit_leak(Log(t, p, {"p": (t, p)}, {"p": "p"}), "1 m3")
