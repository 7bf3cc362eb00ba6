"""Pressure-dependent demand and the pressure-reduction study (issue 17 item 5): the
unregulated demand follows the orifice law (closed-form decay), the regulated does not;
a PI VSD plant lowered by 0.5 bar saves the hand-computed air and energy, more than the
review's ERR rule (eq. 93) alone."""

from __future__ import annotations

import math

import numpy as np
import pytest

from airtank.constants import R_AIR
from airtank.errors import InputError
from airtank.system import parse_case, simulate
from airtank.system.engine import run

T = 293.15
P_ATM = 101325.0
RHO = P_ATM / (R_AIR * T)


def _decay_case(regulated):
    return {
        "site": {"ambient_temperature": "20 degC", "atmospheric_pressure": "1.01325 bar(a)"},
        "receiver": {"volume": "2 m3", "initial_pressure": "8 bar(a)"},
        # a compressor that never loads in the run (cut-in far below)
        "compressor": [{"name": "A", "fad": "5 m3/min FAD", "power_loaded": "30 kW",
                        "load_pressure": "2 bar(a)", "unload_pressure": "3 bar(a)"}],
        "demand": [{"flow": "3 m3/min FAD", "regulated": regulated,
                    **({} if regulated else {"reference_pressure": "8 bar(a)"})}],
        "simulation": {"duration": "5 min", "output_step": "1 s"},
    }


def test_unregulated_demand_follows_the_orifice_law():
    # d = q_ref p / p_ref: the receiver decays exponentially, p = p0 exp(-c q_ref t / p_ref)
    # (c = R T / V); a regulated demand of the same flow empties it linearly
    case = parse_case(_decay_case(False))
    raw = run(case.plant, 300.0, 1.0)
    c = R_AIR * T / 2.0
    q = 3.0 / 60 * RHO
    t = raw.samples["time_s"]
    np.testing.assert_allclose(raw.samples["p_Pa"], 8e5 * np.exp(-c * q / 8e5 * t), rtol=1e-12)
    # the unregulated air is booked as demand, not as leak
    assert raw.unregulated_kg == pytest.approx(q / 8e5 * raw.int_p, rel=1e-12) and raw.leak_kg == 0.0
    reg = run(parse_case(_decay_case(True)).plant, 200.0, 1.0)   # before it reaches the 2 bar(a) cut-in
    np.testing.assert_allclose(reg.samples["p_Pa"], 8e5 - c * q * reg.samples["time_s"], rtol=1e-12)


def _vsd_plant(**study):
    return {
        "site": {"ambient_temperature": "20 degC", "atmospheric_pressure": "1.01325 bar(a)"},
        "receiver": {"volume": "5 m3", "initial_pressure": "7 bar(g)"},
        "compressor": [{"name": "V", "control": "vsd", "fad": "12 m3/min FAD", "power_loaded": "70 kW",
                        "power_unloaded": "0 kW", "min_flow": "3 m3/min FAD", "power_at_min_flow": "22 kW",
                        "load_pressure": "6.5 bar(g)", "unload_pressure": "7.5 bar(g)",
                        "setpoint": "7 bar(g)", "initial_state": "loaded"}],
        "demand": [{"flow": "4 m3/min FAD"},
                   {"flow": "2 m3/min FAD", "regulated": False, "reference_pressure": "7 bar(g)"}],
        "leaks": {"flow": "1.5 m3/min FAD", "reference_pressure": "7 bar(g)"},
        "network": {"min_pressure": "5.5 bar(g)"},
        "simulation": {"duration": "10 h"},
        "economics": {"energy_price": "0.2 EUR/kWh"},
        "study": study,
    }


def test_pressure_reduction_saves_the_hand_computed_air_and_energy():
    r = simulate(_vsd_plant(pressure_reductions=["0 bar", "0.5 bar"]))
    base, red = r.pressure_study
    assert base["energy_saved_kWh"] == 0.0
    # the PI VSD holds its setpoint: the pressure-dependent outflow (leaks 1.5 + unregulated
    # 2 m3/min FAD at 7 bar(g)) scales with p/p_ref, the regulated 4 m3/min does not
    p_ref = 7e5 + P_ATM
    k = 3.5 / 60 * RHO / p_ref
    dur = 36000.0
    air_hand = k * 0.5e5 * dur / RHO
    # tolerance 1e-3: the run starts at full speed and settles in < 200 s of the 10 h
    assert red["air_saved_m3"] == pytest.approx(air_hand, rel=1e-3)
    # energy: the linear VSD curve at the steady flow, scaled by eq. (93)'s power ratio
    e = 0.4 / 1.4
    ratio = (((p_ref - 0.5e5) / P_ATM) ** e - 1) / ((p_ref / P_ATM) ** e - 1)
    qmin, F = 3.0 / 60 * RHO, 12.0 / 60 * RHO

    def P(q):
        return 22e3 + (70e3 - 22e3) * (q - qmin) / (F - qmin)

    q_b = 4.0 / 60 * RHO + k * p_ref
    q_r = 4.0 / 60 * RHO + k * (p_ref - 0.5e5)
    e_hand = (P(q_b) - ratio * P(q_r)) * dur / 3.6e6
    assert red["energy_saved_kWh"] == pytest.approx(e_hand, rel=2e-3)
    # the ERR rule counts the compression effect only: smaller than the simulated saving
    assert red["err_rule_fraction"] == pytest.approx(1 - ratio, rel=1e-3)
    assert red["energy_saved_fraction"] > red["err_rule_fraction"] > 0
    assert red["cost_saved"] == pytest.approx(0.2 * red["energy_saved_kWh"], rel=1e-12)
    assert red["time_below_min_s"] == 0.0


def test_pressure_study_validation():
    with pytest.raises(InputError, match="regulated"):
        parse_case({**_decay_case(True), "demand": [{"schedule": [["0 h", "1 m3/min FAD"]], "period": "1 d",
                                                    "regulated": False}]})
    with pytest.raises(InputError, match="reference_pressure"):
        parse_case({**_decay_case(True), "demand": [{"flow": "1 m3/min FAD", "reference_pressure": "7 bar(g)"}]})
    with pytest.raises(InputError, match=r"1\.9 bar"):
        simulate(_vsd_plant(pressure_reductions=["6 bar"]))
    assert math.isfinite(simulate(_vsd_plant())["energy_kWh"])
