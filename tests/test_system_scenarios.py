"""[[scenario]] what-if studies of one plant (issue 17 item 7)."""

from __future__ import annotations

import copy
import json
import tomllib
from pathlib import Path

import pytest

from airtank.cli.main import main
from airtank.errors import InputError
from airtank.system import parse_case, simulate

EX = Path(__file__).resolve().parents[1] / "examples"

FAD, DEMAND, LEAK, LEAK_FIXED = 7.5, 3.0, 1.5, 0.5  # m3/min FAD

BASE = {
    "receiver": {"volume": "2 m3", "initial_pressure": "7.5 bar(g)"},
    "compressor": [{"name": "A", "fad": f"{FAD} m3/min FAD", "power_loaded": "45 kW",
                    "power_unloaded": "12 kW", "load_pressure": "6.5 bar(g)",
                    "unload_pressure": "7.5 bar(g)", "run_on_time": "inf", "blowdown_time": "0 s"}],
    "demand": [{"flow": f"{DEMAND} m3/min FAD"}],
    # leak given at the middle of the band: its time mean over the cycles is the stated flow
    "leaks": {"flow": f"{LEAK} m3/min FAD", "reference_pressure": "7 bar(g)"},
    "site": {"ambient_temperature": "20 degC"},
    "simulation": {"duration": "10 h"},
    "economics": {"energy_price": "0.2 EUR/kWh"},
}


def _case(*scenarios):
    d = copy.deepcopy(BASE)
    d["scenario"] = list(scenarios)
    return d


def test_a_scenario_identical_to_the_base_saves_nothing_exactly():
    rows = simulate(_case({"name": "same"}, {"name": "same volume", "receiver": {"volume": "2 m3"}})).scenario_study
    assert [r["name"] for r in rows] == ["base", "same", "same volume"]
    for r in rows:
        assert r["energy_saved_kWh"] == 0.0 and r["cost_saved"] == 0.0 and r["co2_saved_kg"] == 0.0
        assert r["cycles_per_hour_change"] == 0.0 and r["energy_kWh"] == rows[0]["energy_kWh"]


def test_leak_repair_lowers_the_loaded_time_by_the_mass_balance():
    """Hand calculation, load/unload at constant demand: load factor = (demand + leak) / FAD,
    energy = (P_loaded sigma + P_unloaded (1 - sigma)) T.  Tolerance 1 %: the leak follows
    the absolute pressure (+-6 % over the 1 bar band) and the run starts at the top of the
    band, both second order over 10 h of ~1-minute cycles."""
    res = simulate(_case({"name": "leak repair", "leaks": {"flow": f"{LEAK_FIXED} m3/min FAD"}}))
    base, fixed = res.scenario_study
    s0, s1 = (DEMAND + LEAK) / FAD, (DEMAND + LEAK_FIXED) / FAD   # 0.6, 0.4667
    assert base["load_factor"] == pytest.approx(s0, rel=0.01)
    assert fixed["load_factor"] == pytest.approx(s1, rel=0.01)
    e_hand = lambda s: (45.0 * s + 12.0 * (1 - s)) * 10.0          # kWh over 10 h  # noqa: E731
    assert fixed["energy_saved_kWh"] == pytest.approx(e_hand(s0) - e_hand(s1), rel=0.03)
    assert fixed["cost_saved"] == pytest.approx(0.2 * fixed["energy_saved_kWh"], rel=1e-12)


def test_compressor_override_by_name_and_dotted_keys():
    d = _case({"name": "vsd", "compressor": {"A": {"control": "vsd", "min_flow": "2 m3/min FAD",
                                                   "power_at_min_flow": "15 kW"}}},
              {"name": "big", "receiver.volume": "8 m3"})
    case = parse_case(d)
    (n1, c1), (n2, c2) = case.scenarios
    assert (n1, c1.plant.compressors[0].control) == ("vsd", "vsd")
    assert (n2, c2.plant.volume) == ("big", 8.0)
    assert case.plant.compressors[0].control == "load_unload" and case.plant.volume == 2.0


@pytest.mark.parametrize("over, words", [
    ({"receiver": {"volume": "ten m3"}}, ["receiver.volume"]),
    ({"receiver": {"volum": "3 m3"}}, ["receiver", "volum"]),
    ({"compressor": {"Z": {"control": "vsd"}}}, ["compressor", "'Z'", "'A'"]),
    ({"compressor": {"A": {"control": "turbo"}}}, ["compressor", "control"]),
])
def test_a_bad_override_names_the_scenario_and_the_key(over, words):
    with pytest.raises(InputError) as e:
        parse_case(_case({"name": "bad one", **over}))
    msg = str(e.value)
    assert "scenario 'bad one'" in msg
    for w in words:
        assert w in msg
    assert e.value.param.startswith("scenario.bad one")


def test_a_scenario_needs_a_name():
    with pytest.raises(InputError, match=r"scenario\[0\]\.name"):
        parse_case(_case({"receiver": {"volume": "3 m3"}}))


def test_cli_json_and_table(tmp_path, capsys):
    rc = main(["system", str(EX / "system-scenarios.toml"), "--json"])
    d = json.loads(capsys.readouterr().out)
    assert rc in (0, None)
    rows = d["scenarios"]
    names = [r["name"] for r in rows]
    assert names[0] == "base" and len(names) == 1 + len(tomllib.loads(
        (EX / "system-scenarios.toml").read_text())["scenario"])
    for k in ("energy_kWh", "cost", "co2_kg", "cycles_per_hour", "p_min_Pa", "spc_kWh_per_m3",
              "energy_saved_kWh", "energy_saved_fraction", "cost_saved", "co2_saved_kg"):
        assert all(isinstance(r[k], float) for r in rows), k
    leak = rows[names.index("leak repair")]
    assert leak["energy_saved_fraction"] > 0.05 and leak["leak_m3"] < rows[0]["leak_m3"]
    main(["system", str(EX / "system-scenarios.toml")])
    out = capsys.readouterr().out
    assert "scenarios" in out and "leak repair" in out
    main(["system", str(EX / "system-scenarios.toml"), "--no-scenarios", "--json"])
    assert "scenarios" not in json.loads(capsys.readouterr().out)


def test_figure_has_the_four_panels():
    res = simulate(_case({"name": "big", "receiver": {"volume": "6 m3"}}))
    fig = res.scenario_figure()
    assert len(fig.data) == 4 and list(fig.data[0].x) == ["base", "big"]
    assert fig.data[3].y[0] == pytest.approx((res.scenario_study[0]["p_min_Pa"] - 101325.0) / 1e5)
    with pytest.raises(InputError):
        simulate(BASE).scenario_figure()


def test_system_report_has_the_scenario_table_and_bars():
    from airtank.cases import run_case
    from airtank.report import render_html

    text = render_html(run_case(EX / "system-scenarios.toml"))
    assert 'id="plot-1"' in text and "<h3>scenarios</h3>" in text and "leak repair" in text


def test_web_form_keeps_the_scenarios_round_trip():
    """The web app's system workflow builds its form from the TOML: the scenarios are one
    TOML field and come back unchanged."""
    from airtank.web._workflow import assemble, example_text, form_from_case

    _, text = example_text("system", "system-scenarios.toml")
    data = tomllib.loads(text)
    fields = [f for s in form_from_case(data, "system") for f in s["fields"]]
    assert [f["type"] for f in fields if f["key"] == "scenario"] == ["toml"]
    back = assemble(fields)
    assert back["scenario"] == data["scenario"]
    assert [n for n, _ in parse_case(back).scenarios] == [s["name"] for s in data["scenario"]]


@pytest.mark.parametrize("names", [["a", "a"], ["base"]])
def test_scenario_names_are_unique_and_not_base(names):
    with pytest.raises(InputError, match="scenario"):
        parse_case(_case(*({"name": n} for n in names)))
