"""The CLI's one progress bar (issue 13 item 5): shown on a terminal for slow work (plant
runs, bootstrap fits, multi-step case runs), never with --json or when stderr is not a
terminal, and the progress callbacks of the fits and the case runner."""

from __future__ import annotations

import io
import json
from pathlib import Path

import pytest

from airtank.cli import _common
from airtank.cli.main import main

EX = Path(__file__).resolve().parents[1] / "examples"
LOG = EX / "logs" / "discharge_isothermal.csv"


class _Recorder:
    """Stands in for LazyBar: records the fractions and whether it was closed."""

    made: list[_Recorder] = []

    def __init__(self, label: str = "", delay: float = 1.0) -> None:
        self.label, self.fractions, self.closed = label, [], False
        _Recorder.made.append(self)

    def __call__(self, f: float) -> None:
        self.fractions.append(f)

    def close(self) -> None:
        self.closed = True


@pytest.fixture
def terminal(monkeypatch):
    _Recorder.made = []
    monkeypatch.setattr(_common, "stderr_is_terminal", lambda: True)
    monkeypatch.setattr(_common, "LazyBar", _Recorder)
    return _Recorder.made


def test_lazy_bar_waits_then_draws_on_the_console():
    from rich.console import Console

    buf = io.StringIO()
    con = Console(file=buf, force_terminal=True, width=80)
    quick = _common.LazyBar("quick", delay=60.0, console=con)
    quick(0.5)
    quick.close()
    assert buf.getvalue() == "" and quick.bar is None  # answered before the delay: nothing
    slow = _common.LazyBar("bootstrap refits", delay=0.0, console=con)
    slow(0.25)
    slow(0.5)
    assert slow.bar is not None
    slow.close()
    assert "bootstrap refits" in buf.getvalue()


def test_no_bar_with_json_or_without_a_terminal(monkeypatch):
    with _common.progress_bar(True, "x") as bar:  # pytest's stderr is not a terminal
        assert bar is None
    monkeypatch.setattr(_common, "stderr_is_terminal", lambda: True)
    with _common.progress_bar(True, "x", as_json=True) as bar:
        assert bar is None
    with _common.progress_bar(False, "x") as bar:
        assert bar is None
    with _common.progress_bar(True, "x") as bar:
        assert isinstance(bar, _common.LazyBar)


def test_fit_flow_bootstrap_reports_progress_and_the_same_result():
    from airtank.measure.flow import fit_flow
    from airtank.measure.log import read_log

    lg = read_log(str(LOG))
    seen: list[float] = []
    a = fit_flow(lg, "10 L", bootstrap=20, progress=seen.append).to_dict(series=False)
    b = fit_flow(lg, "10 L", bootstrap=20).to_dict(series=False)
    assert a == b  # reporting does not change the fit (same seed, same refits)
    assert seen == sorted(seen) and seen[0] > 0 and seen[-1] == 1.0 and len(seen) == 20


def test_cli_fit_bootstrap_shows_the_bar_on_a_terminal_only(terminal, capsys):
    args = ["fit", "flow", str(LOG), "--volume", "10 L", "--bootstrap", "20", "--no-series"]
    assert main(args) == 0
    assert len(terminal) == 1 and terminal[0].label == "bootstrap refits" and terminal[0].closed
    assert terminal[0].fractions[-1] == 1.0
    capsys.readouterr()
    terminal.clear()
    assert main([*args, "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["kind"] == "flow" and terminal == []
    assert main([*args[:-3], "--no-series"]) == 0 and terminal == []  # no bootstrap: nothing to wait for


def test_cli_run_reports_the_steps_of_a_case(terminal, tmp_path, capsys):
    assert main(["run", str(EX / "demo.toml"), "--out", str(tmp_path / "o"), "--no-report"]) == 0
    assert len(terminal) == 1 and terminal[0].closed
    fr = terminal[0].fractions
    assert fr and fr[0] == 0.0 and fr == sorted(fr) and fr[-1] < 1.0  # called before each step


def test_cli_system_uses_the_shared_bar(terminal, capsys):
    assert main(["system", str(EX / "system-plant.toml"), "--duration", "1 h"]) == 0
    assert len(terminal) == 1 and terminal[0].label == "simulating" and terminal[0].closed
