"""The calculators as functions (airtank.calc.solve) and their table for the interfaces
(airtank.cases.calculators): the function is what the CLI runs, number for number; the
table's options are the function's keywords; loose values are read as the CLI reads them."""

from __future__ import annotations

import contextlib
import inspect
import io
import json
import subprocess
import sys

import pytest

from airtank.calc import solve
from airtank.cases.calculators import CALCULATORS, GROUPS, find
from airtank.cli.main import main
from airtank.errors import InputError


def cli(*argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(list(argv))
    return rc, out.getvalue(), err.getvalue()


@pytest.mark.parametrize("calc", CALCULATORS, ids=lambda c: c.path)
def test_the_table_describes_the_function(calc):
    fn = getattr(solve, calc.function)
    params = inspect.signature(fn).parameters
    assert [o.name for o in calc.options] == list(params)
    for o in calc.options:
        p = params[o.name]
        assert p.kind is inspect.Parameter.KEYWORD_ONLY and p.default == o.default, o.name
    assert inspect.getdoc(fn).split("\n\n")[0] == calc.help  # the CLI's help is the function's summary
    assert calc.group is None or calc.group in GROUPS
    assert calc.function in solve.__all__


def test_every_cli_calculator_is_in_the_table():
    rc, out, _ = cli("--help")
    assert rc == 0
    singles = {c.command for c in CALCULATORS if c.group is None}
    for name in [*GROUPS, *singles]:
        assert name in out
    assert find("size  general") is find("size general") and find("size") is None


@pytest.mark.parametrize(("path", "options"), [
    ("size general", {"demand": "150 scf", "dp": "3 psi", "p_atm": "14.7 psia", "temperature": "68 degF"}),
    ("size dedicated", {"volume": "1 m3", "flow": "100 scfm", "p_start": "7 bar(g)", "duration": "60 s"}),
    ("leak decay", {"volume": "2 m3", "p_start": "7 bar(g)", "p_end": "6 bar(g)", "duration": "5 min",
                    "n": 1.2, "hours": "8760 h", "rate": "0.15 EUR/kWh"}),
    ("leak orifice", {"diameter": "1 mm", "pressure": "7 bar(g)", "cd": 0.61, "count": 3}),
    ("energy usable", {"volume": "50 L", "p_start": "300 bar(g)", "p_end": "10 bar(g)", "regulated": True}),
    ("energy density", {"pressure": "300 bar(g)", "material": "aluminium"}),
    ("cylinder", {"bore": "50 mm", "rod": "20 mm", "stroke": "200 mm", "p_extend": "6 bar(g)", "rate": "10/min",
                  "hours": "4000 h", "rate_price": "0.2 EUR/kWh"}),
])
def test_the_function_gives_the_clis_json_and_table(path, options):
    from airtank._json import to_jsonable
    from airtank.report.text import calculator_rows, table_text

    calc = find(path)
    data = calc.run(**options)
    argv = calc.argv(options)
    rc, out, err = cli(*argv, "--json")
    assert rc == 0, err
    assert json.loads(out) == to_jsonable(data)  # exactly, not approximately: the same code
    for units in ("si", "imperial"):
        rc, human, _ = cli(*argv, "--units", units)
        assert rc == 0
        assert human == table_text(calc.title, calculator_rows(calc, data, units))


def test_an_error_of_the_function_is_the_clis_error():
    with pytest.raises(InputError, match="gauge or absolute") as ei:
        solve.size_usable(volume="1 m3", p_start="7 bar", p_end="5 bar(g)")
    assert ei.value.param == "p_start"
    rc, _, err = cli("size", "usable", "--volume", "1 m3", "--p-start", "7 bar", "--p-end", "5 bar(g)")
    assert rc == 2 and err.strip() == f"error: --p-start: {ei.value.message}"


@pytest.mark.parametrize(("path", "options", "expect"), [
    ("energy usable", {"regulated": "yes", "p-start": " 300 bar(g) ", "volume": None},
     {"regulated": True, "p_start": "300 bar(g)"}),
    ("energy usable", {"regulated": "off", "volume": ""}, {"regulated": False}),
    ("leak decay", {"n": "1.2", "factor": 1}, {"n": 1.2, "factor": 1.0}),
    ("leak orifice", {"count": "3", "diameter": 3}, {"count": 3, "diameter": "3"}),
])
def test_bind_reads_loose_values_as_the_cli_does(path, options, expect):
    assert find(path).bind(options) == expect


@pytest.mark.parametrize(("path", "options", "param", "match"), [
    ("leak decay", {"n": "abc"}, "n", "not a valid float"),
    ("leak orifice", {"count": 2.5}, "count", "not a valid integer"),
    ("leak orifice", {"diameter": True}, "diameter", "string with its unit"),
    ("energy usable", {"regulated": "maybe"}, "regulated", "switch"),
    ("size general", {"bogus": "1 m"}, "bogus", "unknown option of airtank size general .*--demand"),
])
def test_bind_refuses_naming_the_option(path, options, param, match):
    with pytest.raises(InputError, match=match) as ei:
        find(path).bind(options)
    assert ei.value.param == param


def test_the_table_imports_no_physics():
    code = ("import sys; import airtank.cases.calculators as c; c.find('size general').options; "
            "print([m for m in ('airtank.calc', 'airtank.thermo', 'numpy', 'fastapi', 'typer') if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
