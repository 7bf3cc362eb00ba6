"""Issue 16: every input checked like the engine's.

One test per reproduction of the issue (in its order): a bad input exits 2 with one
``error:`` line naming the option, a valid one gives the correct result.
"""

from __future__ import annotations

import json
import math

import pytest

from airtank.cli.main import main
from airtank.errors import InputError

EX = "examples"


def run(capsys, *args: str) -> tuple[int, str, str]:
    rc = main(list(args))
    cap = capsys.readouterr()
    return rc, cap.out, cap.err


def one_error(capsys, *args: str) -> str:
    """Run a command that must fail: exit 2 and exactly one stderr line ``error: ...``."""
    rc, _, err = run(capsys, *args)
    lines = err.strip().splitlines()
    assert rc == 2, err
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    return lines[0]


DIS = ("discharge", "--outlet", "d=3 mm, cd=0.8", "--until", "1 bar(g)", "--gas", "ideal",
       "--thermal", "isothermal")


# --------------------------------------------------------------- misread numbers --
@pytest.mark.parametrize(("opt", "value", "fix"), [
    ("--volume", "1,000 L", "write 1000 L; the decimal mark is '.'"),
    ("--p0", "7,5 bar(g)", "write 7.5 bar(g); the decimal mark is '.'"),
    ("--volume", "1,000,000 L", "write 1000000 L;"),
])
def test_comma_in_number_is_an_error(capsys, opt, value, fix):
    args = {"--volume": "50 L", "--p0": "7 bar(g)"}
    args[opt] = value
    line = one_error(capsys, *DIS, *[x for kv in args.items() for x in kv])
    assert line.startswith(f"error: {opt}: ") and fix in line


def test_comma_in_money_is_an_error():
    from airtank.apps._common import money

    with pytest.raises(InputError, match="decimal mark"):
        money("23,780 USD", "cost")
    with pytest.raises(InputError, match="cannot read the cost"):
        money("1e5e5 USD", "cost")


# ------------------------------------------------------------- the atmosphere (issue 12) --
@pytest.mark.parametrize("p_atm", ["1 bar(g)", "-1 bar(g)"])
def test_gauge_p_atm_refused_everywhere(capsys, p_atm):
    line = one_error(capsys, "flow", "--component", "C=2 dm3/(s*bar), b=0.3", "--p1", "0.4 MPa(g)",
                     "--p2", "0.3 MPa(g)", "--p-atm", p_atm)
    assert "absolute by definition" in line
    line = one_error(capsys, "size", "usable", "--volume", "500 L", "--p-start", "8 bar(g)",
                     "--p-end", "6 bar(g)", "--p-atm", p_atm)
    assert "absolute by definition" in line


def test_bare_kpa_p_atm_accepted(capsys):
    rc, out, err = run(capsys, "flow", "--component", "C=2 dm3/(s*bar), b=0.3", "--p1", "0.4 MPa(g)",
                       "--p2", "0.3 MPa(g)", "--p-atm", "101.325 kPa", "--json")
    assert rc == 0, err
    rc, out, err = run(capsys, "size", "usable", "--volume", "500 L", "--p-start", "8 bar(g)",
                       "--p-end", "6 bar(g)", "--p-atm", "101.325 kPa")
    assert rc == 0, err


# ------------------------------------------------------------------- lenient specs --
@pytest.mark.parametrize("spec", ["d=3 mm, cd=0.8 || cv=0.5", ";;d=3 mm, cd=0.8;;", "d=3 mm,, cd=0.8",
                                  "d=3 mm, cd=0.8,", "d=3 mm, cd=", "d=3 mm, cd=0.8 |", "; d=3 mm, cd=0.8"])
def test_strict_spec(capsys, spec):
    line = one_error(capsys, *DIS, "--p0", "7 bar(g)", "--volume", "50 L", "--outlet", spec)
    assert line.startswith("error: --outlet: ")


def test_nozzle_default_cd_is_an_assumption(capsys):
    rc, out, err = run(capsys, *DIS, "--p0", "7 bar(g)", "--volume", "50 L", "--outlet", "nozzle, d=3 mm",
                       "--json")
    assert rc == 0, err
    assert any("cd = 0.84 assumed" in a for a in json.loads(out)["assumptions"])
    rc, out, err = run(capsys, *DIS, "--p0", "7 bar(g)", "--volume", "50 L", "--outlet",
                       "nozzle, d=3 mm, cd=0.84", "--json")
    assert not any("cd = 0.84 assumed" in a for a in json.loads(out)["assumptions"])
