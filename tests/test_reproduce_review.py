"""docs/reproducing-the-review.md cannot go stale: every command of its table runs, the value
its "JSON value" column names is read from the command's JSON output and must equal the
"airtank" column to the digits shown (half a unit of the last digit), and every phrase the
"paper" column quotes must be in the review's text (when ../shared/seed/cart-review.txt is there;
a fresh clone has no copy of the paper).

Commands run in this process (``airtank ...`` through the CLI's entry point, ``python -c`` with
``exec``), from the repository root, each distinct command once.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import shlex
from functools import cache
from pathlib import Path

import pytest

from airtank.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "reproducing-the-review.md"
REVIEW = ROOT.parent / "shared" / "seed" / "cart-review.txt"
NUM = re.compile(r"[-+]?\d+(?:\.\d+)?")


def _rows() -> list[dict[str, str]]:
    rows = []
    for line in PAGE.read_text(encoding="utf-8").splitlines():
        if not re.match(r"^\| R\d+ \|", line):
            continue
        cells = [c.strip() for c in line.strip().strip("|").split(" | ")]
        assert len(cells) == 7, f"row has {len(cells)} cells, not 7: {line[:80]}"
        rid, review, cmd, value, paper, airtank, why = cells
        rows.append({"id": rid, "review": review, "command": cmd.strip("`"), "value": value.strip("`"),
                     "paper": paper, "airtank": airtank, "why": why})
    return rows


ROWS = _rows()


@cache
def _run(command: str) -> dict:
    argv = shlex.split(command)
    out, err = io.StringIO(), io.StringIO()
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            if argv[0] == "airtank":
                rc = main(argv[1:])
            else:
                assert argv[:2] == ["python", "-c"] and len(argv) == 3, command
                exec(compile(argv[2], "<page>", "exec"), {"__name__": "__page__"})
                rc = 0
    finally:
        os.chdir(cwd)
    assert rc == 0, f"{command}\n{err.getvalue()}"
    return json.loads(out.getvalue())


def _value(data: dict, spec: str) -> float:
    path, *ops = spec.split()
    v = data
    for k in path.split("."):
        v = v[int(k)] if isinstance(v, list) else v[k]
    x = float(v)
    for op in ops:
        if op.startswith("×"):
            x *= float(op[1:])
        elif op.startswith("/"):
            x /= float(op[1:])
        else:
            raise AssertionError(f"unknown operation {op!r} in {spec!r}")
    return x


def test_the_page_has_its_rows():
    ids = [r["id"] for r in ROWS]
    assert len(ids) >= 25 and len(set(ids)) == len(ids)
    assert "vehicle.md#reproducing-the-htb-figures" in PAGE.read_text(encoding="utf-8")


@pytest.mark.parametrize("row", ROWS, ids=lambda r: r["id"])
def test_airtank_value_is_what_the_command_prints(row):
    shown = NUM.search(row["airtank"].replace("×10⁻³", ""))
    assert shown, row["airtank"]
    text = shown.group(0)
    digits = len(text.split(".")[1]) if "." in text else 0
    got = _value(_run(row["command"]), row["value"])
    assert abs(got - float(text)) <= 0.5 * 10.0**-digits * (1 + 1e-9), (
        f"{row['id']}: the command gives {got!r}, the page shows {row['airtank']!r}")


@pytest.mark.skipif(not REVIEW.exists(), reason="the review's text is not available")
@pytest.mark.parametrize("row", ROWS, ids=lambda r: r["id"])
def test_paper_quotes_are_in_the_review(row):
    text = " ".join(REVIEW.read_text(encoding="utf-8").replace("$", "").split())
    quotes = re.findall(r'\("([^"]+)"\)', row["paper"])
    for q in quotes:
        assert " ".join(q.split()) in text, f"{row['id']}: {q!r} is not in the review"
    value = NUM.search(row["paper"])
    if quotes and value and "=" not in row["paper"].split("(")[0]:
        # a value read from the text (not derived): it is in the quoted phrase
        assert any(value.group(0) in q for q in quotes), f"{row['id']}: {value.group(0)} not in {quotes}"
