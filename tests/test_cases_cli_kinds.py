"""calc and fit case files: they run the CLI commands they name, errors name the TOML key."""

import json
from pathlib import Path

import pytest

from airtank.cases import load_case, parse_case, run_case
from airtank.cli.main import main
from airtank.errors import InputError

EX = Path(__file__).resolve().parent.parent / "examples"


def test_calc_case_equals_the_commands(capsys):
    res = run_case(load_case(EX / "case-calc-audit.toml")).to_dict()["result"]
    assert main(["size", "general", "--demand", "10 m3 FAD", "--dp", "1 bar", "--json"]) == 0
    direct = json.loads(capsys.readouterr().out)
    assert res["size general"] == direct
    # general method V = D p_a / Δp (US DOE): 10 m³ × 1.01325 bar / 1 bar
    assert res["size general"]["V_m3"] == pytest.approx(10.1325, rel=1e-12)
    assert res["leak decay"]["q_free_m3_s"] > 0
    assert len(res["commands"]) == 3


def test_fit_case_recovers_the_log_parameters():
    res = run_case(load_case(EX / "case-fit-flow.toml")).to_dict()["result"]
    truth = json.loads((EX / "logs" / "truth.json").read_text())["discharge_isothermal"]
    fit = res["fit flow"]
    lo, hi = fit["C_m3_s_Pa_ci"]
    assert lo <= truth["C_m3_s_Pa"] <= hi
    assert fit["b_ci"][0] <= truth["b"] <= fit["b_ci"][1]


def test_run_writes_report(tmp_path, capsys):
    assert main(["run", str(EX / "case-calc-audit.toml"), "--out", str(tmp_path)]) == 0
    html = (tmp_path / "report.html").read_text()
    assert "size general" in html and "V_m3" in html
    assert json.loads((tmp_path / "results.json").read_text())["result"]["kind"] == "calc"


@pytest.mark.parametrize(
    ("case", "param", "match"),
    [
        ({"kind": "calc", "calc": [{"command": "size general", "demand": "10 m3 FAD", "dp": "1 bar"},
                                   {"command": "leak decay", "volume": "2 m3", "p_start": "7 bar",
                                    "p_end": "6 bar(g)", "duration": "95 s"}]},
         "calc[1].p_start", "gauge or absolute"),
        ({"kind": "calc", "calc": {"command": "teleport"}}, "calc.command", "unknown command"),
        ({"kind": "calc", "calc": {"demand": "1 m3 FAD"}}, "calc.command", "which command"),
        ({"kind": "calc"}, "calc", "needs a"),
        ({"kind": "fit", "fit": {"command": "flow", "volume": "10 L"}}, "fit.log", "log file"),
        ({"kind": "fit", "fit": {"command": "flow", "log": "nope.csv", "volume": "10 L"}}, "fit.log", "no such file"),
        ({"kind": "calc", "calc": {"command": "size general", "demand": "10 m3 FAD", "dp": "1 bar", "json": True}},
         "calc.json", "remove"),
    ],
)
def test_errors_name_the_key(case, param, match):
    with pytest.raises(InputError, match=match) as ei:
        c = parse_case(case, base_dir=EX)
        run_case(c)
    assert ei.value.param == param
