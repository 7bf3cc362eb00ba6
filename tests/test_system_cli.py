"""`airtank system` (issue 6) through the entry point: JSON, CSV, plot, bad input."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from airtank.cli.main import main

EX = Path(__file__).resolve().parents[1] / "examples"
CASE = """
[receiver]
volume = "2 m3"
[[compressor]]
name = "A"
fad = "7.5 m3/min FAD"
power_loaded = "45 kW"
power_unloaded = "12 kW"
load_pressure = "6.5 bar(g)"
unload_pressure = "7.5 bar(g)"
[[demand]]
flow = "{flow}"
[economics]
energy_price = "0.2 EUR/kWh"
[simulation]
duration = "3 h"
"""


def _write(tmp_path, **kw):
    p = tmp_path / "case.toml"
    p.write_text(CASE.format(**{"flow": "3.75 m3/min FAD", **kw}))
    return p


def test_json_has_the_audit_keys(tmp_path, capsys):
    rc = main(["system", str(_write(tmp_path)), "--json"])
    out = capsys.readouterr().out
    assert rc == 0
    d = json.loads(out)
    for key in ("cycles_per_hour", "load_factor", "energy_kWh", "spc_kWh_per_m3", "cost", "co2_kg",
                "p_min_Pa", "time_below_min_s", "compressors"):
        assert key in d
    # sigma = 0.5: eq. (1) gives p_a q_c / (4 V dp) = 57.0 /h (receiver at 20 degC = FAD)
    assert d["cycles_per_hour"] == pytest.approx(57.0, abs=0.34)
    assert d["load_factor"] == pytest.approx(0.5, abs=3e-3)
    assert d["cost"] == pytest.approx(0.2 * d["energy_kWh"])
    assert d["compressors"][0]["name"] == "A"


def test_duration_csv_plot_and_volumes(tmp_path, capsys):
    csv, html = tmp_path / "t.csv", tmp_path / "p.html"
    rc = main(["system", str(_write(tmp_path)), "--duration", "30 min", "--output-step", "10 s",
               "--csv", str(csv), "--plot", str(html), "--volumes", "1 m3,4 m3", "--json"])
    d = json.loads(capsys.readouterr().out)
    assert rc == 0 and d["duration_s"] == 1800.0
    assert len(csv.read_text().splitlines()) == 1800 // 10 + 2  # header + samples 0..1800 s
    assert html.stat().st_size > 1000
    assert [v["receiver_volume_m3"] for v in d["volume_study"]] == [1.0, 4.0]


def test_human_output_and_capacity_warning(tmp_path, capsys):
    rc = main(["system", str(_write(tmp_path, flow="12 m3/min FAD"))])
    cap = capsys.readouterr()
    assert rc == 0
    assert "cycles per hour" in cap.out
    assert "demand exceeds capacity" in cap.err


def test_example_plant_one_day(capsys):
    rc = main(["system", str(EX / "system-plant.toml"), "--duration", "1 d", "--volumes", "2 m3", "--json"])
    d = json.loads(capsys.readouterr().out)
    assert rc == 0 and len(d["compressors"]) == 2 and d["energy_kWh"] > 0


@pytest.mark.parametrize(
    ("args", "match"),
    [
        (["--duration", "-1 h"], "duration must be positive"),
        (["--duration", "3 parsecs"], "wrong dimension"),
        (["--duration", "3 blorbs"], "unknown unit"),
        (["--volumes", "2 bar"], "wrong dimension"),
    ],
)
def test_bad_options_exit_2(tmp_path, capsys, args, match):
    rc = main(["system", str(_write(tmp_path)), *args])
    err = capsys.readouterr().err
    assert rc == 2
    assert match in err and err.count("\n") == 1 and "Traceback" not in err


def test_bad_case_file_exit_2(tmp_path, capsys):
    p = tmp_path / "bad.toml"
    p.write_text(CASE.format(flow="3 m3/min").replace('"6.5 bar(g)"', '"6.5 bar"'))
    assert main(["system", str(p)]) == 2
    err = capsys.readouterr().err
    assert "compressor[0].load_pressure" in err and err.count("\n") == 1
    assert main(["system", str(tmp_path / "nope.toml")]) == 2
    assert "not found" in capsys.readouterr().err
    p.write_text("[receiver\nvolume=")
    assert main(["system", str(p)]) == 2
    assert "not valid TOML" in capsys.readouterr().err


def test_progress_bar_only_for_a_wait_on_a_terminal(monkeypatch):
    # issue 13 item 5: a bar only once the wait passes the delay, on a terminal, never --json
    import io

    from rich.console import Console

    from airtank.cli import _common as cs  # the CLI's one progress bar

    out = io.StringIO()
    bar = cs.LazyBar(delay=0.0, console=Console(file=out, force_terminal=True, width=80))
    bar(0.25)
    assert bar.bar is not None
    bar(0.5)
    bar.close()
    assert bar.bar is None
    quick = cs.LazyBar(delay=3600.0)
    quick(0.5)
    assert quick.bar is None
    quick.close()
    made: list[object] = []

    class Recorder:
        def __init__(self, *args: object) -> None:
            made.append(self)

        def __call__(self, f: float) -> None:
            pass

        def close(self) -> None:
            pass

    monkeypatch.setattr(cs, "stderr_is_terminal", lambda: True)
    monkeypatch.setattr(cs, "LazyBar", Recorder)
    assert main(["system", str(EX / "system-plant.toml"), "--duration", "1 d", "--json"]) == 0
    assert made == []  # --json: no bar
    assert main(["system", str(EX / "system-plant.toml"), "--duration", "1 d", "--no-progress"]) == 0
    assert made == []
    assert main(["system", str(EX / "system-plant.toml"), "--duration", "1 d"]) == 0
    assert len(made) == 1  # a terminal, no --json: the bar is armed (it shows after its delay)
    monkeypatch.setattr(cs, "stderr_is_terminal", lambda: False)
    assert main(["system", str(EX / "system-plant.toml"), "--duration", "1 d"]) == 0
    assert len(made) == 1  # stderr not a terminal: no bar
