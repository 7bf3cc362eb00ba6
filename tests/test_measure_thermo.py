"""Polytropic index (review eqs. 56–57) and heat transfer from temperature recovery
(airtank.measure.thermo), against engine runs with known parameters."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

from airtank.errors import InputError
from airtank.flow.components import ISO6358
from airtank.gas import get_gas
from airtank.measure.log import Log, read_log
from airtank.measure.thermo import fit_heat, fit_polytropic
from airtank.sim.engine import Link, Network, Reservoir, TankNode, run

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("make_logs", ROOT / "examples" / "logs" / "make_logs.py")
assert _spec and _spec.loader
make_logs = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(make_logs)
GAS = get_gas("air", "ideal")


def _log(tmp_path: Path, name: str):
    cols, truth = make_logs.LOGS[name]()
    path = tmp_path / f"{name}.csv"
    make_logs.write_csv(path, cols, "test copy")
    return read_log(path), truth


def test_polytropic_slope_method_recovers_n(tmp_path):
    log, truth = _log(tmp_path, "polytropic")
    r = fit_polytropic(log)
    assert r["n_ci"][0] <= truth["n"] <= r["n_ci"][1]
    assert r["n_ci"][1] - r["n_ci"][0] < 0.02
    assert r["K"] == pytest.approx(r["n"] / (r["n"] - 1), rel=1e-12)     # the review's K
    inst = r.series["instantaneous"]
    sec = np.asarray(inst["n_secant"])[np.asarray(inst["secant_valid"])]
    # the secant of eq. (57) is n itself on a polytrope: median within 0.02 once T has moved
    assert sec.size > 50 and np.median(sec) == pytest.approx(truth["n"], abs=0.02)
    loc = np.asarray(inst["n_local"])[np.asarray(inst["local_valid"])]
    assert np.median(loc) == pytest.approx(truth["n"], abs=0.03)


def test_polytropic_from_pressure_alone_given_the_component(tmp_path):
    log, truth = _log(tmp_path, "polytropic")
    lg = Log(log.t, log.p, {"p": log.channel("p")}, {"p": "p"})       # drop the T column
    r = fit_polytropic(lg, volume="5 L", component=truth["component"], T0="293.15 K")
    assert r["n_ci"][0] <= truth["n"] <= r["n_ci"][1]
    with pytest.raises(InputError, match="needs the tank --volume and the --component") as e:
        fit_polytropic(lg)
    assert e.value.param == "component"


def test_adiabatic_discharge_gives_kappa():
    V, T0 = 0.01, 293.15
    net = Network([TankNode(V, 8e5, T0)], [Reservoir(1e5, T0)], [Link(0, 1, ISO6358(1e-8, 0.4))], GAS, "adiabatic")
    raw = run(net, 20.0, None, rtol=1e-11)
    t = np.linspace(0, 20, 200)
    Y = raw.sol(t)
    p, T = Y[0] * GAS.R * Y[1] / V, Y[1]
    rng = np.random.default_rng(11)
    p, T = p + rng.normal(0, 300, t.size), T + rng.normal(0, 0.1, t.size)
    r = fit_polytropic(Log(t, p, {"p": (t, p), "T": (t, T)}, {"p": "p", "T": "T"}))
    # the ideal-gas adiabatic discharge is the isentrope n = κ = 1.4
    assert r["n_ci"][0] <= 1.4 <= r["n_ci"][1]


def test_isothermal_record_warns_K_unbounded():
    t = np.linspace(0, 10, 100)
    rng = np.random.default_rng(1)
    p = 8e5 * np.exp(-t / 5)
    T = 293.15 + rng.normal(0, 0.1, t.size)
    r = fit_polytropic(Log(t, p, {"p": (t, p), "T": (t, T)}, {"p": "p", "T": "T"}))
    assert r["n_ci"][0] <= 1.0 <= r["n_ci"][1]
    assert any("isothermal" in w for w in r.warnings)


def test_heat_recovery_gives_the_engine_inner_coefficient_and_sensor_lag(tmp_path):
    log, truth = _log(tmp_path, "recovery")
    r = fit_heat(log, vessel=truth["vessel"])
    # the valve closing is found
    assert r["t_start_s"] == pytest.approx(truth["t_close_s"], abs=1.5)
    # h at the start of the recovery against the engine's Woodfield correlation at the
    # closing state: within 10 % (the law h ∝ ΔT^β and the moving wall are approximations)
    assert r["h_W_m2K"] == pytest.approx(truth["h_start_W_m2K"], rel=0.10)
    # β of natural convection (Woodfield: Ra^0.352 → h ∝ ΔT^0.352) within ±0.1
    assert r["beta"] == pytest.approx(0.352, abs=0.1)
    # the thermocouple's 2 s lag is identified from the temperature channel
    assert r["sensor_lag_s_ci"][0] - 0.2 <= truth["sensor_lag_s"] <= r["sensor_lag_s_ci"][1] + 0.2
    assert r["tau_T_s"] == pytest.approx(r["tau_s"], rel=0.1)


def test_heat_exponential_law_exact_on_exponential_data():
    rng = np.random.default_rng(4)
    t = np.linspace(0, 200, 300)
    tau = 35.0
    p = 4e5 + 3e4 * np.exp(-t / tau) + rng.normal(0, 50, t.size)
    r = fit_heat(Log(t, p, {"p": (t, p)}, {"p": "p"}), "50 L", law="exponential", T_wall="20 degC")
    assert r["tau_s_ci"][0] <= tau <= r["tau_s_ci"][1]
    from airtank.sim.tank import vessel_for_volume

    ves = vessel_for_volume(0.05)
    m = r["p_inf_Pa"] * 0.05 / (287.05 * 293.15)
    h = 1 / (r["tau_s"] * ves.A_inner * (1 / (m * 287.05 / 0.4) + 1 / (ves.wall_mass * ves.wall_cp)))
    assert r["h_W_m2K"] == pytest.approx(h, rel=1e-9)


def test_heat_errors():
    t = np.linspace(0, 10, 50)
    p = np.full(t.size, 5e5)
    with pytest.raises(InputError, match="no temperature recovery"):
        fit_heat(Log(t, p, {"p": (t, p)}, {"p": "p"}), "50 L")
    with pytest.raises(InputError, match="needs the tank --volume"):
        fit_heat(Log(t, p, {"p": (t, p)}, {"p": "p"}))
    with pytest.raises(InputError, match="unknown recovery law"):
        fit_heat(Log(t, p + t, {"p": (t, p + t)}, {"p": "p"}), "50 L", law="cubic")


def test_heat_refuses_a_record_with_the_valve_open(tmp_path):
    log, _ = _log(tmp_path, "polytropic")
    with pytest.raises(InputError, match="the valve seems to be open") as e:
        fit_heat(log, "5 L")
    assert e.value.param == "t_start"


def test_polytropic_secant_is_undefined_at_the_first_sample(tmp_path):
    # issue 18: at t = 0, ln(p/p0) = ln(T/T0) = 0 and the secant n of eq. (57) is 0/0: it is
    # reported as undefined (null in JSON), never as n = 0
    import json

    log, _truth = _log(tmp_path, "polytropic")
    r = fit_polytropic(log)
    inst = r.series["instantaneous"]
    assert not inst["secant_valid"][0] and inst["n_secant"][0] is None
    d = json.loads(json.dumps(r.to_dict()))
    assert d["instantaneous"]["n_secant"][0] is None
    assert all(v is None for v, ok in zip(d["instantaneous"]["n_secant"], d["instantaneous"]["secant_valid"],
                                          strict=True) if not ok)
    assert all(isinstance(v, float) for v, ok in zip(d["instantaneous"]["n_local"],
                                                     d["instantaneous"]["local_valid"], strict=True) if ok)


def test_heat_recovery_with_the_known_sensor_lag(tmp_path):
    # the log's thermocouple has a 2 s lag (make_logs: the truth); given it as sensor_tau,
    # the lag is not fitted and the temperature's τ still agrees with the pressure's to 10 %
    log, truth = _log(tmp_path, "recovery")
    r = fit_heat(log, vessel=truth["vessel"], sensor_tau=f"{truth['sensor_lag_s']} s")
    assert r["sensor_lag_s"] == truth["sensor_lag_s"] and r["sensor_lag_s_ci"] == [truth["sensor_lag_s"]] * 2
    assert r["tau_T_s"] == pytest.approx(r["tau_s"], rel=0.1)
    assert any("known tau" in a for a in r.assumptions)
    with pytest.raises(InputError, match="needs sensor_lag"):
        fit_heat(log, vessel=truth["vessel"], sensor_tau="2 s", sensor_lag=False)
