"""The case runner calls functions, not the CLI: calc and fit cases give the CLI's numbers
without importing the CLI or the web app, and their errors name the case key."""

from __future__ import annotations

import contextlib
import io
import json
import subprocess
import sys
from pathlib import Path

import pytest

from airtank.cases import parse_case, run_case
from airtank.cli.main import main
from airtank.errors import InputError
from airtank.measure import fits

EX = Path(__file__).resolve().parent.parent / "examples"
LOG = EX / "logs" / "discharge_isothermal.csv"


def cli_json(*argv: str) -> dict:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main([*argv, "--json"]) == 0
    return json.loads(out.getvalue())


def test_cases_import_neither_the_cli_nor_the_web_app():
    code = ("import sys; from airtank.cases import load_case, run_case; "
            f"run_case(load_case({str(EX / 'case-calc-audit.toml')!r})); "
            f"load_case({str(EX / 'brake-truck.toml')!r}); "
            "print([m for m in ('airtank.cli', 'airtank.web', 'fastapi', 'typer') if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == "[]"


def test_a_fit_case_equals_the_cli():
    case = {"kind": "fit", "fit": {"command": "flow", "log": str(LOG), "volume": "10 L", "b": 0.35}}
    res = run_case(parse_case(case)).to_dict()["result"]
    assert res["fit flow"] == cli_json("fit", "flow", str(LOG), "--volume", "10 L", "--b", "0.35")
    assert res["commands"] == [f"airtank fit flow {LOG} --volume '10 L' --b 0.35 --json"]


def test_the_fit_functions_are_the_cli_fit_commands():
    rc_out = io.StringIO()
    with contextlib.redirect_stdout(rc_out):
        main(["fit", "--help"])
    for name in fits.FITS:
        assert name in rc_out.getvalue()
    r = fits.FITS["jis"](str(EX / "logs" / "jis.csv"), volume="10 L")
    assert r.to_dict(series=False) == {k: v for k, v in cli_json("fit", "jis", str(EX / "logs" / "jis.csv"),
                                                                 "--volume", "10 L", "--no-series").items()}


def test_a_switch_that_is_on_can_be_turned_off():
    case = {"kind": "fit", "fit": {"command": "leak", "log": str(EX / "logs" / "leak.csv"), "volume": "500 L",
                                   "split": False, "series": False}}
    c = parse_case(case)
    assert c.describe()["runs"][0].endswith("--volume '500 L' --no-split --no-series --json")
    res = run_case(c).to_dict()["result"]["fit leak"]
    assert res == cli_json("fit", "leak", str(EX / "logs" / "leak.csv"), "--volume", "500 L", "--no-split",
                           "--no-series")


@pytest.mark.parametrize(("case", "param", "match"), [
    ({"kind": "calc", "calc": {"command": "size general", "dp": "1 bar"}}, "calc.volume", "give all but one"),
    ({"kind": "calc", "calc": {"command": "leak decay", "n": "abc"}}, "calc.n", "not a valid float"),
    ({"kind": "calc", "calc": {"command": "size general", "bogus": 1}}, "calc.bogus", "no option 'bogus'"),
    ({"kind": "calc", "calc": {"command": "size"}}, "calc.command", "unknown command 'size'"),
    ({"kind": "fit", "fit": {"command": "flow", "log": str(LOG)}}, "fit.volume", "tank volume is needed"),
    ({"kind": "fit", "fit": {"command": "flow", "log": str(LOG), "volume": "10 L", "bootstrap": "x"}},
     "fit.bootstrap", "not a valid integer"),
    ({"kind": "fit", "fit": {"command": "flow", "log": str(LOG), "volume": "10 L", "series": "no"}},
     "fit.series", "true or false"),
])
def test_errors_name_the_case_key(case, param, match):
    with pytest.raises(InputError, match=match) as ei:
        run_case(parse_case(case))
    assert ei.value.param == param
