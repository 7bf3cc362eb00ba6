"""System case files (issue 6): TOML schema, unit rules, errors naming the key, examples,
the workflow result and the receiver-upsizing study."""

from __future__ import annotations

import copy
import itertools
import json
from pathlib import Path

import numpy as np
import pytest

from airtank.constants import R_AIR
from airtank.errors import InputError
from airtank.system import load_case, parse_case, simulate, volume_study

EX = Path(__file__).resolve().parents[1] / "examples"

BASE = {
    "site": {"ambient_temperature": "20 degC"},
    "receiver": {"volume": "2 m3"},
    "compressor": [{"name": "A", "fad": "7.5 m3/min FAD", "power_loaded": "45 kW",
                    "power_unloaded": "12 kW", "load_pressure": "6.5 bar(g)",
                    "unload_pressure": "7.5 bar(g)"}],
    "demand": [{"flow": "3 m3/min FAD"}],
    "simulation": {"duration": "2 h"},
}


def case(**patch):
    d = copy.deepcopy(BASE)
    for k, v in patch.items():
        sect, _, key = k.partition("__")
        if key:
            tgt = d[sect][0] if isinstance(d[sect], list) else d.setdefault(sect, {})
            tgt[key] = v
        else:
            d[sect] = v
    return d


@pytest.mark.parametrize(
    ("patch", "match"),
    [
        ({"compressor__load_pressure": "6.5 bar"}, r"compressor\[0\]\.load_pressure.*does not say gauge or absolute"),
        ({"compressor__fad": "7.5 m3/min"}, r"compressor\[0\]\.fad.*reference state"),
        ({"compressor__fad": 7.5}, r"compressor\[0\]\.fad: write this quantity as a string with its unit"),
        ({"compressor__powr_loaded": "45 kW"}, r"compressor\[0\]\.powr_loaded: unknown key"),
        ({"receiver": {}}, r"receiver\.volume: this key is required"),
        ({"receiver__volume": "-2 m3"}, r"receiver\.volume must be positive"),
        ({"compressor__unload_pressure": "6 bar(g)"}, r"load_pressure .* must be below unload_pressure"),
        ({"compressor__control": "turbo"}, r"compressor\[0\]\.control"),
        ({"demand": [{"flow": "1 m3/min FAD", "csv": "x.csv"}]}, r"demand\[0\]: give exactly one of"),
        ({"demand": [{"schedule": [["0 h", "1 m3/min FAD"]]}]}, r"demand\[0\]\.period"),
        ({"demand": [{"schedule": [["1 h", "1 m3/min FAD"]], "period": "24 h"}]}, r"first schedule step must start at 0 h"),
        ({"demand": [{"csv": "missing.csv", "flow_unit": "kg/s"}]}, r"demand\[0\]\.csv: file .* not found"),
        ({"leaks": {"fraction": "150 %"}}, r"leaks\.fraction"),
        ({"leaks": {"fraction": "10 %", "flow": "1 m3/min FAD"}}, r"leaks: give exactly one"),
        ({"economics": {"energy_price": "cheap"}}, r"economics\.energy_price"),
        ({"simulation": {"duration": "0 h"}}, r"simulation\.duration must be positive"),
        ({"sequencer": {"order": ["Z"], "load_pressure": "6 bar(g)", "unload_pressure": "7 bar(g)"}},
         r"sequencer\.order: 'Z' is not a compressor"),
        ({"compressor__control": "vsd"}, r"vsd compressor needs min_flow"),
    ],
)
def test_bad_cases_name_the_key(patch, match):
    with pytest.raises(InputError, match=match):
        parse_case(case(**patch))


def test_units_are_converted():
    c = parse_case(case(compressor__run_on_time="10 min", leaks={"flow": "0.5 m3/min FAD",
                                                                 "reference_pressure": "7 bar(g)"}))
    comp = c.plant.compressors[0]
    assert comp.load_pressure == pytest.approx(6.5e5 + 101325.0)
    assert comp.run_on_time == 600.0
    rho = 101325.0 / (R_AIR * 293.15)
    assert comp.fad == pytest.approx(7.5 / 60 * rho, rel=1e-12)
    assert c.plant.leak_coefficient * (7e5 + 101325.0) == pytest.approx(0.5 / 60 * rho, rel=1e-12)


def test_leak_fraction_definition():
    # 15 % of (demand + leaks) at the reference pressure: leak = 0.15/0.85 x demand there
    c = parse_case(case(leaks={"fraction": "15 %", "reference_pressure": "7 bar(g)"}))
    dem = c.plant.demand.mean(3600.0)
    assert c.plant.leak_coefficient * (7e5 + 101325.0) == pytest.approx(0.15 / 0.85 * dem, rel=1e-12)


def test_sequencer_steps_bands_down():
    d = case(sequencer={"order": ["B", "A"], "load_pressure": "6.5 bar(g)",
                        "unload_pressure": "7.5 bar(g)", "step": "0.2 bar"})
    d["compressor"].append(dict(d["compressor"][0], name="B"))
    for comp in d["compressor"]:
        del comp["load_pressure"], comp["unload_pressure"]
    c = parse_case(d)
    a, b = c.plant.compressors
    assert b.load_pressure == pytest.approx(6.5e5 + 101325.0)
    assert a.load_pressure == pytest.approx(6.3e5 + 101325.0)
    assert a.unload_pressure == pytest.approx(7.3e5 + 101325.0)


def test_simulate_result_matches_eq1_and_calc():
    r = simulate(case(simulation={"duration": "10 h"}))
    sigma = 3 / 7.5
    d = r.to_dict()
    assert d["load_factor"] == pytest.approx(sigma, abs=2e-3)
    try:
        from airtank.calc.sizing import loadunload_cycles
    except ImportError:  # pragma: no cover - other area not present
        pytest.skip("airtank.calc not available")
    f = float(loadunload_cycles(2.0, 7.5 / 60, 3 / 60, 7.5e5 + 101325.0, 6.5e5 + 101325.0, p_atm=101325.0))
    # whole cycles in 10 h: the count can differ from the rate by one cycle
    assert d["cycles_per_hour"] == pytest.approx(f * 3600, abs=1 / 10 + 1e-9)
    json.dumps(d)  # plain JSON types
    c = d["compressors"][0]
    assert c["energy_kWh"] == pytest.approx(d["energy_kWh"])
    # energy of a load/unload machine: P_load t_loaded + P_unloaded t_unloaded
    assert d["energy_kWh"] == pytest.approx((45 * c["loaded_time_s"] + 12 * c["unloaded_time_s"]) / 3600, rel=1e-12)
    assert d["spc_kWh_per_m3"] == pytest.approx(d["energy_kWh"] / d["delivered_m3"])
    assert d["cost"] == 0.0 and d["co2_kg"] == pytest.approx(0.2958 * d["energy_kWh"])


def test_example_plant_runs_and_upsizing_reduces_cycles(tmp_path):
    r = simulate(EX / "system-plant.toml", duration="2 d")
    d = r.to_dict()
    for key in ("cycles_per_hour", "load_factor", "energy_kWh", "spc_kWh_per_m3", "cost", "co2_kg",
                "p_min_Pa", "time_below_min_s"):
        assert np.isfinite(d[key]), key
    assert len(d["compressors"]) == 2
    assert abs(d["mass_balance_error_kg"]) < 1e-9 * d["delivered_kg"]
    assert 0.10 < d["leak_fraction"] < 0.20
    vs = d["volume_study"]
    assert [v["receiver_volume_m3"] for v in vs] == [1.0, 2.0, 4.0, 8.0]
    cyc = [v["cycles_per_hour"] for v in vs]
    assert all(a > b for a, b in itertools.pairwise(cyc))
    # eq. (1): cycle rate ~ 1/V; the cascade and the schedule keep it within 15 %
    assert cyc[0] / cyc[2] == pytest.approx(4.0, rel=0.15)
    r.to_csv(tmp_path / "s.csv")
    head = (tmp_path / "s.csv").read_text().splitlines()[0]
    assert head.startswith("time_s,p_Pa,p_enduse_Pa,demand_kg_s,A-37kW_state")


def test_csv_demand_example_runs():
    c = load_case(EX / "system-vsd-csv.toml")
    assert c.plant.demand.times.size == 1440
    r = simulate(c, duration="6 h")
    assert r["energy_kWh"] > 0 and r.to_dict()["compressors"][1]["control"] == "vsd"


def test_volume_study_api():
    rows = volume_study(case(), [1.0, 4.0])
    assert rows[1]["cycles_per_hour"] == pytest.approx(rows[0]["cycles_per_hour"] / 4, rel=0.05)
    assert rows[1]["cycles_per_hour_change"] == pytest.approx(-0.75, abs=0.05)


def test_progress_callback_reaches_one():
    seen = []
    simulate(case(simulation={"duration": "2 d"}), progress=seen.append)
    assert seen and seen[-1] == 1.0 and all(0 <= f <= 1 for f in seen)


def test_simulate_rejects_wrong_types():
    with pytest.raises(InputError, match="TOML path, a case dict or a SystemCase"):
        simulate(42)
    with pytest.raises(InputError, match=r"receiver\.initial_pressure"):
        simulate(case(receiver={"volume": "2 m3", "initial_pressure": "0.5 bar(a)"}))


def test_review_upsizing_claim_idle_period():
    # review §1: "a tank upsizing from 2.5 m3 to 4.2 m3 should increase the compressor idle
    # time by 62 %".  Under eq. (1)'s assumptions each idle period grows as V (+68 %), the
    # total idle time does not change (it is set by the demand).
    rows = volume_study(case(simulation={"duration": "20 h"}), [2.5, 4.2])
    assert rows[1]["mean_idle_period_s_change"] == pytest.approx(4.2 / 2.5 - 1, abs=0.01)
    assert rows[1]["idle_time_s_change"] == pytest.approx(0.0, abs=0.01)


@pytest.mark.parametrize("value", ["101.325 kPa", "1.01325 bar(a)", "14.7 psia", "95 kPa"])
def test_site_atmospheric_pressure_by_the_shared_rule(value):
    """The system case reads p_atm by airtank.params: a bare unit is absolute, and the gauge
    pressures of the case are measured from it."""
    from airtank import params

    pa = params.parse("p_atm", value)
    c = parse_case(case(site={"atmospheric_pressure": value}))
    assert c.plant.compressors[0].load_pressure == pytest.approx(6.5e5 + pa, rel=1e-12)


@pytest.mark.parametrize("key, value, name", [
    ("atmospheric_pressure", "1 bar(g)", "p_atm"), ("atmospheric_pressure", "14.7 psig", "p_atm"),
    ("atmospheric_pressure", "5 bar(a)", "p_atm"), ("atmospheric_pressure", "40 kPa", "p_atm"),
    ("ambient_temperature", "2000 K", "ambient"), ("ambient_temperature", "20", "ambient"),
])
def test_site_parameters_refused_with_the_table_message(key, value, name):
    from airtank import params

    with pytest.raises(InputError) as want:
        params.parse(name, value, param=f"site.{key}")
    with pytest.raises(InputError) as ei:
        parse_case(case(site={key: value}))
    assert (ei.value.param, ei.value.message) == (f"site.{key}", want.value.message)
