"""docs/cli.md is generated from the typer app and its examples run."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from airtank.cli.clidoc import EXAMPLES, _run, commands, generate

ROOT = Path(__file__).resolve().parents[1]


def test_generator_documents_every_command():
    text, problems = generate(ROOT, run_examples=False)
    paths = [p for p, _ in commands()]
    assert {"check", "run", "serve"} <= set(paths)
    for p in paths:
        assert f"\n## airtank {p}\n" in text
    assert not [x for x in problems if x.split(":")[0] in ("check", "run", "serve")]
    assert "cli-reference" not in paths          # hidden


def test_committed_page_names_only_real_commands():
    page = (ROOT / "docs" / "cli.md").read_text()
    documented = re.findall(r"^## airtank (.+)$", page, flags=re.M)
    real = {p for p, _ in commands()}
    assert documented and set(documented) <= real
    assert {"check", "run", "serve"} <= set(documented)


def test_case_examples_in_the_page_run(tmp_path):
    for path in ("check", "run"):
        rc, out = _run(EXAMPLES[path], ROOT, tmp_path)
        assert rc == 0, out
    assert (tmp_path / "demo-out" / "report.html").exists()
    assert (tmp_path / "demo-out" / "results.json").exists()


@pytest.mark.slow
def test_every_example_of_the_page_runs():
    """Each command's example runs (exit 0) when the page is generated: a stale example
    (such as ``fit polytropic`` with the pressure-only options on a log with T) fails here,
    not when docs/cli.md is next regenerated (about 10 s: every example runs once)."""
    _, problems = generate(ROOT)
    assert not problems, "\n".join(problems)
