"""The measured datasets (examples/logs/validation/, copied from ../shared/data/validation
with their source notes) analysed with airtank.measure: the polytropic index through each
run and the effective sonic conductance of the orifice.  The bounds are the errors found
when this test was written (docs/seed-equations.md, measurement section) plus a margin:
the test fails if they grow."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from airtank.flow.components import orifice_C
from airtank.measure.flow import fit_flow
from airtank.measure.log import Log, read_log
from airtank.measure.thermo import fit_polytropic

VAL = Path(__file__).resolve().parents[1] / "examples" / "logs" / "validation"


def _haque() -> Log:
    d = VAL / "haque1992-n2-blowdown-I1"
    lp = read_log(d / "pressure.csv")
    hi = read_log(d / "temperature_gas_high.csv", p_col="temperature_K", p_unit="Pa(a)")
    lo = read_log(d / "temperature_gas_low.csv", p_col="temperature_K", p_unit="Pa(a)")
    # digitised curves have their own time stamps: the mean gas temperature is interpolated
    # onto the pressure times (inside the digitised range only)
    T = 0.5 * (np.interp(lp.t, hi.t, hi.p) + np.interp(lp.t, lo.t, lo.p))
    return Log(lp.t, lp.p, {"p": (lp.t, lp.p), "T": (lp.t, T)}, {"p": "pressure", "T": "T mean"}, p_atm=101300.0)


def _thorncroft() -> Log:
    d = VAL / "thorncroft2007-air-fill-vacuum"
    lp = read_log(d / "pressure.csv")
    th = read_log(d / "temperature_gas_high.csv", p_col="temperature_K", p_unit="Pa(a)")
    T = np.interp(lp.t, th.t, th.p)
    return Log(lp.t, lp.p, {"p": (lp.t, lp.p), "T": (lp.t, T)}, {"p": "pressure", "T": "T high"}, p_atm=1e5)


def test_haque_polytropic_index_through_the_run():
    log = _haque()
    cool = fit_polytropic(log.window(None, 30.0))      # expansion phase (gas cooling)
    whole = fit_polytropic(log)                        # cooling, then warming by the wall
    # expansion phase: n = 1.27 [1.20, 1.36] when written; between isothermal and κ(N2) = 1.4
    assert 1.15 < cool["n"] < 1.40
    assert cool["n_ci"][0] > 1.0
    # over the whole blowdown the wall heats the gas back: effective n close to 1
    assert 0.9 < whole["n"] < 1.15


def test_haque_effective_conductance_of_the_orifice():
    log = _haque()
    V = math.pi / 4 * 0.273**2 * 1.524
    C_nom = orifice_C(0.00635, 0.8)          # d = 6.35 mm, cd = 0.8 (conditions.toml)
    r = fit_flow(log, V, back="101300 Pa(a)", thermal="heat-transfer", fluid="nitrogen", b=0.528, t_start=0,
                 vessel="D=0.273 m, L=1.524 m, wall=25 mm, vertical")
    # ideal gas at 150 bar (Z of N2 ≈ 1.0 at 288 K) and the engine's heat transfer: C within
    # 3.0 % of the nominal orifice when written; fail if the error exceeds 5 %
    assert r["C_m3_s_Pa"] / C_nom == pytest.approx(1.0, abs=0.05)
    # real gas (CoolProp): the residuals fall from 2.8 to 1.1 bar rms; C is then 5.1 % below
    # the nominal cd = 0.8 (a value "commonly used to match this run", not measured)
    rr = fit_flow(log, V, back="101300 Pa(a)", thermal="heat-transfer", fluid="nitrogen", b=0.528, t_start=0,
                  vessel="D=0.273 m, L=1.524 m, wall=25 mm, vertical", gas="real")
    assert rr["rmse_Pa"] < 0.5 * r["rmse_Pa"]
    assert rr["C_m3_s_Pa"] / C_nom == pytest.approx(1.0, abs=0.08)


def test_thorncroft_effective_conductance_and_n():
    log = _thorncroft()
    V = math.pi / 4 * 0.2**2 * 0.515
    C_nom = orifice_C(0.00271, 0.84)
    r = fit_flow(log.window(None, 20.0), V, supply="1 bar(a)", thermal="heat-transfer", b=0.528, t_start=0,
                 T0="295 K", vessel="D=0.2 m, L=0.515 m, wall=8.18 mm")
    # +10.3 % when written (ISO 6358 ellipse with b = 0.528 for a thin orifice filling from
    # vacuum); fail above 13 %
    assert r["C_m3_s_Pa"] / C_nom == pytest.approx(1.0, abs=0.13)
    n = fit_polytropic(log.window(None, 13.5))
    # the thermocouple near the top lags the fill: the apparent n stays near 1 (1.008 when
    # written) — the reason the pressure-based methods are preferred for such sensors
    assert 1.0 <= n["n"] < 1.05
