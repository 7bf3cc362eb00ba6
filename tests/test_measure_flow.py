"""Flow characteristics from tank records (airtank.measure.flow): the quadrature model
against the engine, round trips on engine-generated logs (noise, sensor lag, jitter,
gaps) recovering C, b, m inside their intervals, JIS B 8390 and the error paths."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest

from airtank.constants import DM3_S_BAR, P_ATM_DEFAULT
from airtank.errors import InputError
from airtank.flow.components import ISO6358, Orifice
from airtank.gas import get_gas
from airtank.measure.flow import fit_flow, jis_effective_area, tank_pressure
from airtank.measure.log import Log, read_log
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


def _inside(value: float, ci) -> bool:
    return ci[0] <= value <= ci[1]


@pytest.mark.parametrize(("scenario", "thermal"), [("discharge", "isothermal"), ("discharge", "adiabatic"),
                                                   ("discharge", "polytropic"), ("charge", "isothermal"),
                                                   ("charge", "adiabatic"), ("charge", "polytropic")])
def test_quadrature_model_matches_the_engine(scenario, thermal):
    V, C, b, m, T0 = 0.02, 1.0e-8, 0.4, 0.6, 293.15
    n = 1.2 if thermal == "polytropic" else None
    if scenario == "discharge":
        p0, pr = 9e5, 1e5
        net = Network([TankNode(V, p0, T0)], [Reservoir(pr, T0)], [Link(0, 1, ISO6358(C, b, m))], GAS, thermal, n)
    else:
        p0, pr = 1e5, 8e5
        net = Network([TankNode(V, p0, T0)], [Reservoir(pr, T0)], [Link(1, 0, ISO6358(C, b, m))], GAS, thermal, n)
    raw = run(net, 80.0, None, rtol=1e-11)
    t = np.linspace(0, 80, 161)
    Y = raw.sol(t)
    if thermal == "polytropic":
        from airtank.sim.engine import Model

        mod = Model(net)
        p_eng = np.array([mod.tank_state(Y[:, k], 0)[0] for k in range(t.size)])
    else:
        p_eng = Y[0] * GAS.R * (Y[1] if thermal != "isothermal" else T0) / V
    p_q = tank_pressure(t, p0, V=V, C=C, b=b, m=m, p_ref=pr, T0=T0, scenario=scenario, thermal=thermal, n=n,
                        R=GAS.R)
    # 4000-node quadrature in log|p - p_inf|: relative error below 2e-5 of the engine (rtol 1e-11)
    assert np.max(np.abs(p_q - p_eng) / p_eng) < 2e-5


def test_discharge_round_trip_recovers_C_and_b_within_their_intervals(tmp_path):
    log, truth = _log(tmp_path, "discharge_isothermal")
    r = fit_flow(log, "10 L")
    assert _inside(truth["C_m3_s_Pa"], r["C_m3_s_Pa_ci"])
    assert _inside(truth["b"], r["b_ci"])
    # the interval is informative: C to better than 0.5 %, b to ±0.02
    lo, hi = r["C_m3_s_Pa_ci"]
    assert (hi - lo) / truth["C_m3_s_Pa"] < 0.005 and r["b_ci"][1] - r["b_ci"][0] < 0.04
    assert r["t_start_s"] == pytest.approx(truth["t_open_s"], abs=0.05)    # valve opening found
    assert r["rmse_Pa"] < 1.3 * truth["noise_Pa"]
    assert not r.warnings
    # instantaneous flow and characteristic: q/q* follows the fitted ellipse within noise
    fl = r.series["flow"]
    qr, qm = np.asarray(fl["q_ratio"]), np.asarray(fl["q_ratio_model"])
    ch = np.asarray(fl["r"]) < truth["b"] - 0.05
    assert np.median(np.abs(qr[ch] - 1.0)) < 0.02
    sub = (np.asarray(fl["r"]) > truth["b"] + 0.05) & (np.asarray(fl["r"]) < 0.9)
    assert sub.sum() > 10 and np.median(np.abs(qr[sub] - qm[sub])) < 0.05


def test_charge_round_trip_recovers_m_of_iso6358_2013(tmp_path):
    log, truth = _log(tmp_path, "charge_m")
    r = fit_flow(log, "20 L", supply="6 bar(g)", fit_m=True)
    for key, ci in (("C_m3_s_Pa", "C_m3_s_Pa_ci"), ("b", "b_ci"), ("m", "m_ci")):
        assert _inside(truth[key], r[ci]), (key, r[key], r[ci])
    assert r["scenario"] == "charge" and not r["m_fixed"]


def test_measured_temperature_and_heat_transfer_models(tmp_path):
    log, truth = _log(tmp_path, "discharge_heat")
    # with the logged gas temperature (0.05 s thermocouple lag): C within 0.3 %, b within 0.01
    rm = fit_flow(log, truth["V_m3"], thermal="measured")
    assert rm["C_m3_s_Pa"] == pytest.approx(truth["C_m3_s_Pa"], rel=3e-3)
    assert rm["b"] == pytest.approx(truth["b"], abs=0.01)
    # with the engine's heat-transfer model the fit is the generating model: inside the interval
    rh = fit_flow(log, truth["V_m3"], thermal="heat-transfer", vessel=truth["vessel"])
    assert _inside(truth["C_m3_s_Pa"], rh["C_m3_s_Pa_ci"])
    assert _inside(truth["b"], rh["b_ci"])
    # the isothermal model on this record is flagged, not silently wrong
    ri = fit_flow(log, truth["V_m3"], thermal="isothermal")
    assert any("does not describe this record" in w for w in ri.warnings)


@pytest.mark.parametrize(("V", "d", "p0_bar", "t_end"), [
    (0.005, 0.003, 10.0, 20.0),     # 5 L, 3 mm, 10 bar
    (5.0, 0.1, 8.0, 30.0),          # 5 m3, 100 mm
    (0.05, 0.01, 300.0, 8.0),       # 50 L, 10 mm, 300 bar (ideal gas in generator and fit)
    (1.0, 0.02, 50.0, 60.0),        # 1 m3, 20 mm, 50 bar
    (0.5, 0.05, 2.0, 10.0),         # 500 L, 50 mm, 2 bar: mostly subsonic
    (0.005, 0.003, 500.0, 20.0),    # 5 L, 3 mm, 500 bar (ideal gas; the fit warns about Z)
])
def test_round_trip_over_the_review_ranges(V, d, p0_bar, t_end):
    rng = np.random.default_rng(int(V * 1000 + d * 1e4))
    comp = Orifice(d, 0.8, b=0.45)
    p0 = p0_bar * 1e5
    net = Network([TankNode(V, p0, 293.15)], [Reservoir(P_ATM_DEFAULT, 293.15)], [Link(0, 1, comp)], GAS,
                  "isothermal")
    raw = run(net, t_end * 1.01, None, rtol=1e-10)
    t = np.sort(rng.uniform(0, t_end, 400))
    t[0] = 0.0
    Y = raw.sol(t)
    sig = 1e-3 * p0                                      # 0.1 % of full scale
    p = Y[0] * GAS.R * 293.15 / V + rng.normal(0, sig, t.size)
    r = fit_flow(Log(t, p, {"p": (t, p)}, {"p": "p"}), V)
    assert _inside(comp.C, r["C_m3_s_Pa_ci"]), (r["C_m3_s_Pa"], comp.C)
    if r["identified"].get("b", False):
        assert _inside(comp.b, r["b_ci"])


def test_polytropic_thermal_model_round_trip(tmp_path):
    log, truth = _log(tmp_path, "polytropic")
    r = fit_flow(log, "5 L", thermal="polytropic", n=truth["n"], T0="293.15 K")
    assert _inside(truth["C_m3_s_Pa"], r["C_m3_s_Pa_ci"])
    assert _inside(truth["b"], r["b_ci"])


def test_choked_only_record_warns_that_b_is_not_identified():
    V, C, b = 0.05, 1e-8, 0.4
    net = Network([TankNode(V, 10e5, 293.15)], [Reservoir(1e5, 293.15)], [Link(0, 1, ISO6358(C, b))], GAS,
                  "isothermal")
    raw = run(net, 30.0, None, rtol=1e-10)
    t = np.linspace(0, 30, 300)            # p stays above 1e5/0.4 = 2.5 bar: choked throughout
    rng = np.random.default_rng(3)
    p = raw.sol(t)[0] * GAS.R * 293.15 / V + rng.normal(0, 500, t.size)
    assert p.min() > 1e5 / b
    r = fit_flow(Log(t, p, {"p": (t, p)}, {"p": "p"}), V, back=1e5)
    assert any("hardly leaves the choked regime" in w for w in r.warnings)
    assert r["identified"]["b"] is False
    assert _inside(C, r["C_m3_s_Pa_ci"])
    assert r["b_ci"][0] <= 1e5 / p.min() + 0.01


def test_bootstrap_interval_also_covers_the_truth(tmp_path):
    log, truth = _log(tmp_path, "discharge_isothermal")
    r = fit_flow(log, "10 L", bootstrap=40)
    assert "bootstrap" in r["ci_method"]
    assert _inside(truth["C_m3_s_Pa"], r["C_m3_s_Pa_ci"])


def test_jis_b8390_formula_and_isothermal_check(tmp_path):
    log, truth = _log(tmp_path, "jis")
    r = jis_effective_area(log, "10 L")
    Ps = (r["p_start_Pa"] - P_ATM_DEFAULT) / 1e6
    S_hand = 12.1 * 10.0 / r["t_discharge_s"] * math.log10((Ps + 0.1) / (0.25 + 0.1)) * math.sqrt(293 / 293.15)
    assert r["S_mm2"] == pytest.approx(S_hand, rel=1e-12)     # the published formula, algebra only
    # the record is an isothermal choked discharge: the isothermal constant
    # 5e5·ln10/(R ρ_N √(T_N·293)) = 11.549 instead of 12.1 gives 5 C, inside the interval
    K_iso = 5e5 * math.log(10) / (287.05 * 1.185 * math.sqrt(293.15 * 293.0))
    assert r["S_isothermal_mm2"] == pytest.approx(r["S_mm2"] * K_iso / 12.1, rel=1e-12)
    assert _inside(truth["S_mm2"], [c * K_iso / 12.1 for c in r["S_mm2_ci"]])
    assert r["S_mm2"] / truth["S_mm2"] == pytest.approx(12.1 / K_iso, rel=0.01)   # JIS is ~4.8 % above 5 C
    assert r["C_dm3_s_bar"] == pytest.approx(r["S_mm2"] / 5)
    with pytest.raises(InputError, match="never falls to p_end"):
        jis_effective_area(log, "10 L", p_end="0.05 MPa(g)")


def test_flow_error_paths(tmp_path):
    log, _ = _log(tmp_path, "discharge_isothermal")
    with pytest.raises(InputError, match="not below the lowest logged tank pressure") as e:
        fit_flow(log, "10 L", back="3 bar(g)")
    assert e.value.param == "back"
    with pytest.raises(InputError, match="pressure falls") as e:
        fit_flow(log, "10 L", supply="8 bar(g)")
    assert e.value.param == "supply"
    with pytest.raises(InputError, match="needs --n"):
        fit_flow(log, "10 L", thermal="polytropic")
    with pytest.raises(InputError, match="needs a temperature column"):
        fit_flow(log, "10 L", thermal="measured")
    with pytest.raises(InputError, match="unknown thermal model"):
        fit_flow(log, "10 L", thermal="magic")
    with pytest.raises(InputError, match="must be positive"):
        fit_flow(log, "-1 L")
    with pytest.raises(InputError, match="ideal-gas quadrature"):
        fit_flow(log, "10 L", gas="real")
    with pytest.raises(InputError, match=r"b = 1\.2 is outside"):
        fit_flow(log, "10 L", b=1.2)
    clog, _ = _log(tmp_path, "charge_m")
    with pytest.raises(InputError, match="needs the supply pressure"):
        fit_flow(clog, "20 L")
    _ = DM3_S_BAR


def test_jacobian_intervals_have_their_nominal_coverage():
    """150 noise realisations of one engine discharge fitted with the model and interval
    machinery of fit_flow (tank_pressure + least_squares_ci; fit_flow gives the same numbers,
    see the round trips): the 95 % intervals of C and b must cover the truth in at least
    135 of 150 (binomial mean 142.5, sd 2.7: a correct interval fails this with P ≈ 0.3 %,
    an interval 1.4 times too narrow (coverage ≈ 85 %) passes it with P < 1e-4)."""
    from airtank.measure.fitting import least_squares_ci

    V, C, b = 0.01, 1e-8, 0.4
    net = Network([TankNode(V, 7e5, 293.15)], [Reservoir(1e5, 293.15)], [Link(0, 1, ISO6358(C, b))], GAS,
                  "isothermal")
    raw = run(net, 25.0, None, rtol=1e-11)
    t = np.linspace(0, 25, 150)
    p_true = raw.sol(t)[0] * GAS.R * 293.15 / V
    hits_C = hits_b = 0
    for seed in range(150):
        rng = np.random.default_rng(1000 + seed)
        p = p_true + rng.normal(0, 700.0, t.size)

        def resid(x, p=p):
            return tank_pressure(t, x[2], V=V, C=x[0], b=x[1], p_ref=1e5, R=GAS.R) - p

        r = least_squares_ci(resid, [1.2e-8, 0.3, 7e5], names=["C", "b", "p0"], lower=[1e-10, 0.02, 6e5],
                             upper=[1e-6, 0.98, 8e5], log=[True, False, False])
        hits_C += _inside(C, r.ci["C"])
        hits_b += _inside(b, r.ci["b"])
    assert hits_C >= 135 and hits_b >= 135, (hits_C, hits_b)


def test_constant_pressure_is_refused():
    t = np.linspace(0, 10, 50)
    p = np.full(t.size, 7e5)
    with pytest.raises(InputError, match="does not change over the record"):
        fit_flow(Log(t, p, {"p": (t, p)}, {"p": "p"}), "10 L")


def test_fit_stops_where_the_valve_closed(tmp_path):
    log, truth = _log(tmp_path, "recovery")
    # discharge 8 → 3 bar(a) (choked throughout: b fixed), then the valve closes and p recovers
    r = fit_flow(log, truth["V_m3"], thermal="heat-transfer", vessel=truth["vessel"], b=0.4)
    assert any("valve closed" in a for a in r.assumptions)
    assert max(r.series["residuals"]["time_s"]) <= truth["t_close_s"]
    assert _inside(2e-8, r["C_m3_s_Pa_ci"])
