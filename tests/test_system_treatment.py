"""Dryers and filters (issue 17 item 3): purge air is delivered by the compressors and
booked apart, electrical power apart, the pressure-drop penalty by hand (eq. 93 ratio)."""

from __future__ import annotations

import pytest

from airtank.constants import R_AIR
from airtank.errors import InputError
from airtank.system import parse_case, simulate

T = 293.15
P_ATM = 101325.0
RHO = P_ATM / (R_AIR * T)


def _case(treatment):
    return {
        "site": {"ambient_temperature": "20 degC", "atmospheric_pressure": "1.01325 bar(a)"},
        "receiver": {"volume": "3 m3", "initial_pressure": "7.5 bar(g)"},
        "compressor": [{"name": "A", "fad": "10 m3/min FAD", "power_loaded": "55 kW", "power_unloaded": "15 kW",
                        "load_pressure": "6.5 bar(g)", "unload_pressure": "7.5 bar(g)"}],
        "demand": [{"flow": "5 m3/min FAD"}],
        "treatment": treatment,
        "simulation": {"duration": "4 h"},
    }


def test_heatless_dryer_purge_and_refrigerated_power():
    base = simulate(_case([]))
    r = simulate(_case([{"kind": "heatless", "rated_flow": "10 m3/min FAD", "pressure_drop": "0 bar"},
                        {"kind": "refrigerated", "rated_flow": "10 m3/min FAD", "pressure_drop": "0 bar",
                         "power": "2 kW"}]))
    tr = r["treatment"]
    # default heatless purge 15 % of rated flow: 1.5 m3/min for 4 h, delivered by the compressor
    assert tr["purge_m3"] == pytest.approx(1.5 * 240, rel=1e-12)
    assert r["delivered_m3"] - base["delivered_m3"] == pytest.approx(1.5 * 240, rel=2e-3)  # less the end-state
    assert tr["electric_energy_kWh"] == pytest.approx(2 * 4, rel=1e-12)
    assert tr["pressure_drop_energy_kWh"] == 0.0
    assert r["plant_energy_kWh"] == pytest.approx(r["energy_kWh"] + 8.0, rel=1e-12)
    assert "class 2" in tr["items"][0]["dew_point"]


def test_filter_pressure_drop_penalty_by_hand():
    # one load/unload compressor delivering 10 m3/min when loaded through a filter of
    # 0.3 bar at 10 m3/min: its loaded energy costs ratio(p + 0.3 bar, p) - 1 more, p the
    # mean receiver pressure (eq. 93 power ratio written out, kappa = 1.4)
    r = simulate(_case([{"kind": "filter", "rated_flow": "10 m3/min FAD", "pressure_drop": "0.3 bar"}]))
    c = r.compressors[0]
    p = r["p_mean_Pa"]
    e = 0.4 / 1.4
    ratio = (((p + 0.3e5) / P_ATM) ** e - 1) / ((p / P_ATM) ** e - 1)
    e_loaded = 55.0 * c["loaded_time_s"] / 3600
    assert r["treatment"]["pressure_drop_energy_kWh"] == pytest.approx(e_loaded * (ratio - 1), rel=1e-9)
    assert r["treatment"]["pressure_drop_max_Pa"] == pytest.approx(0.3e5, rel=1e-12)


def test_treatment_validation():
    with pytest.raises(InputError, match="power"):
        parse_case(_case([{"kind": "refrigerated", "rated_flow": "10 m3/min FAD", "pressure_drop": "0.2 bar"}]))
    with pytest.raises(InputError, match="purge"):
        parse_case(_case([{"kind": "filter", "rated_flow": "10 m3/min FAD", "pressure_drop": "0.2 bar",
                           "purge": "5 %"}]))
    with pytest.raises(InputError, match="kind"):
        parse_case(_case([{"kind": "membrane", "rated_flow": "10 m3/min FAD", "pressure_drop": "0.2 bar"}]))
