"""The docs cannot rot (issue 16 item 6): every ``$ airtank ...`` example of docs/cli.md and
every ``airtank ...`` command of README.md (its code blocks and its example column) runs
with exit 0 (``serve`` excepted: it does not return), and where docs/cli.md shows the
output, the output still matches it (lines that carry timings excepted).

The examples run as :mod:`airtank.cli.clidoc` runs them when it writes the page: from a
scratch directory, with ``examples/`` paths pointing into the repository and 100 columns.
"""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

from airtank.cli.clidoc import NOT_RUN, _run

ROOT = Path(__file__).resolve().parent.parent
#: lines of an output that change from run to run (timings, throughput)
VOLATILE = re.compile(r"throughput|cases/s|wall|elapsed|\bin \d[\d.]* s\)")


def _cli_examples() -> list[tuple[str, list[str]]]:
    """``[(command, shown output lines), ...]`` of docs/cli.md."""
    out: list[tuple[str, list[str]]] = []
    lines = (ROOT / "docs" / "cli.md").read_text(encoding="utf-8").splitlines()
    for i, line in enumerate(lines):
        if line.startswith("$ airtank "):
            shown = []
            for nxt in lines[i + 1:]:
                if nxt.startswith("```"):
                    break
                shown.append(nxt)
            out.append((line[2:], shown))
    return out


def _readme_examples() -> list[str]:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    cmds: list[str] = []
    for block in re.findall(r"```(?:sh|bash|console)?\n(.*?)```", text, flags=re.S):
        for cmd in block.replace("\\\n", " ").splitlines():
            cmd = cmd.strip().removeprefix("$ ")
            if cmd.startswith("airtank "):
                cmds.append(cmd)
    for row in text.splitlines():
        if row.startswith("|") and row.count("|") >= 4:
            last = row.strip("|").split("|")[-1]
            # the example column: backticked commands (not the syntax column's placeholders)
            cmds += [c for c in re.findall(r"`(airtank [^`]+)`", last)]
    return cmds


def _name(cmd: str) -> str:
    words = shlex.split(cmd)[1:3]
    return " ".join(w for w in words if not w.startswith("-") and "/" not in w and "." not in w)


CLI = _cli_examples()
README = _readme_examples()


def test_examples_found():
    assert len(CLI) >= 40 and len(README) >= 10
    assert any("fit receiving" in c and "'50 L'" in c for c, _ in CLI)  # the log's true volume


@pytest.mark.parametrize(("cmd", "shown"), CLI, ids=[c for c, _ in CLI])
def test_cli_md_example_runs_and_matches(cmd, shown, tmp_path):
    if _name(cmd).split()[0] in NOT_RUN:
        pytest.skip("serve does not return")
    rc, out = _run(cmd, ROOT, tmp_path)
    assert rc == 0, out
    got = out.rstrip().splitlines()
    for k, want in enumerate(shown):
        if want.startswith("... (") and want.endswith("more lines)"):
            break
        if VOLATILE.search(want):
            continue
        assert k < len(got) and got[k].rstrip() == want.rstrip(), (
            f"{cmd}: output line {k + 1} changed (regenerate with airtank cli-reference --out docs/cli.md)\n"
            f"page: {want!r}\nnow:  {got[k] if k < len(got) else None!r}")


@pytest.mark.parametrize("cmd", README, ids=README)
def test_readme_example_runs(cmd, tmp_path):
    if _name(cmd).split()[0] in NOT_RUN:
        pytest.skip("serve does not return")
    rc, out = _run(cmd, ROOT, tmp_path)
    assert rc == 0, out
