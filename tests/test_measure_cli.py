"""``airtank fit ...`` through the CLI entry point: JSON on the example logs (parameters
inside their intervals), plots, and one-line errors with exit code 2."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from airtank.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
LOGS = ROOT / "examples" / "logs"
TRUTH = json.loads((LOGS / "truth.json").read_text())


def _json(capsys, *args: str) -> dict:
    code = main(["fit", *args, "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    return json.loads(out)


def _error(capsys, *args: str) -> str:
    code = main(["fit", *args])
    _out, err = capsys.readouterr()
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in err
    return lines[0]


def test_fit_flow_json(capsys):
    d = _json(capsys, "flow", str(LOGS / "discharge_isothermal.csv"), "--volume", "10 L")
    tr = TRUTH["discharge_isothermal"]
    assert d["C_m3_s_Pa_ci"][0] <= tr["C_m3_s_Pa"] <= d["C_m3_s_Pa_ci"][1]
    assert d["b_ci"][0] <= tr["b"] <= d["b_ci"][1]
    assert set(d["residuals"]) == {"time_s", "p_Pa", "p_fit_Pa", "residual_Pa"}
    assert {"qm_kg_s", "r", "q_ratio"} <= set(d["flow"])
    assert "Jacobian" in d["ci_method"]


def test_fit_flow_charge_with_m(capsys):
    d = _json(capsys, "flow", str(LOGS / "charge_m.csv"), "--volume", "20 L", "--supply", "6 bar(g)", "--fit-m",
              "--no-series")
    tr = TRUTH["charge_m"]
    assert d["m_ci"][0] <= tr["m"] <= d["m_ci"][1]
    assert "residuals" not in d


def test_fit_jis_receiving_polytropic_heat_leak(capsys):
    d = _json(capsys, "jis", str(LOGS / "jis.csv"), "--volume", "10 L")
    assert d["S_mm2_ci"][0] < d["S_mm2"] < d["S_mm2_ci"][1]
    d = _json(capsys, "receiving", str(LOGS / "valve_signal.csv"), "--volume", "50 L")
    assert d["characteristic"]["u"] == TRUTH["valve_signal"]["u_V"]
    d = _json(capsys, "polytropic", str(LOGS / "polytropic.csv"))
    assert d["n_ci"][0] <= TRUTH["polytropic"]["n"] <= d["n_ci"][1]
    d = _json(capsys, "heat", str(LOGS / "recovery.csv"), "--vessel", TRUTH["recovery"]["vessel"])
    assert d["h_W_m2K"] == pytest.approx(TRUTH["recovery"]["h_start_W_m2K"], rel=0.1)
    d = _json(capsys, "leak", str(LOGS / "leak.csv"), "--volume", "500 L", "--rate", "0.2")
    assert d["tau_s_ci"][0] <= TRUTH["leak"]["tau_s"] <= d["tau_s_ci"][1]
    assert d["cost_per_year"] == pytest.approx(0.2 * d["energy_kWh_per_year"], rel=1e-12)
    q = TRUTH["leak_two_interval"]["reference_flow_L_min_ANR"]
    d = _json(capsys, "leak", str(LOGS / "leak_two_interval.csv"), "--volume", "300 L", "--two-interval",
              "--reference-flow", f"{q:.10g} L/min ANR")
    assert d["qm_kg_s_ci"][0] <= TRUTH["leak_two_interval"]["qm_leak_kg_s"] <= d["qm_kg_s_ci"][1]


def test_human_output_and_plot(capsys, tmp_path):
    html = tmp_path / "fit.html"
    code = main(["fit", "flow", str(LOGS / "discharge_isothermal.csv"), "--volume", "10 L", "--plot", str(html)])
    out, _ = capsys.readouterr()
    assert code == 0 and "dm³/(s·bar)" in out
    text = html.read_text()
    assert "plotly" in text and "residual" in text
    line = _error(capsys, "flow", str(LOGS / "discharge_isothermal.csv"), "--volume", "10 L", "--plot", "x.png")
    assert "--plot" in line and ".html" in line


def test_excel_log_through_the_cli(capsys, tmp_path):
    import pandas as pd

    df = pd.read_csv(LOGS / "leak.csv", comment="#")
    path = tmp_path / "leak.xlsx"
    with pd.ExcelWriter(path) as w:
        pd.DataFrame({"x": [1]}).to_excel(w, sheet_name="notes", index=False)
        df.to_excel(w, sheet_name="log", index=False)
    d = _json(capsys, "leak", str(path), "--sheet", "log", "--volume", "500 L")
    assert d["tau_s_ci"][0] <= TRUTH["leak"]["tau_s"] <= d["tau_s_ci"][1]


def test_cli_errors(capsys, tmp_path):
    line = _error(capsys, "flow", str(LOGS / "discharge_isothermal.csv"))
    assert line.startswith("error: --volume:")
    bad = tmp_path / "bad.csv"
    bad.write_text("t [s],p [bar(g)]\n0,6\n1,5.5\n2,five\n3,4.5\n")
    line = _error(capsys, "leak", str(bad), "--volume", "1 m3")
    assert "column 'p [bar(g)]', row 3 (line 4)" in line
    bare = tmp_path / "bare.csv"
    bare.write_text("t [s],p [bar]\n" + "".join(f"{k},{6 * 0.99**k:.5f}\n" for k in range(30)))
    line = _error(capsys, "leak", str(bare), "--volume", "1 m3")
    assert "--p-unit" in line and "bar(g)" in line
    assert main(["fit", "leak", str(bare), "--volume", "1 m3", "--p-unit", "bar(g)", "--json"]) == 0
    capsys.readouterr()
    line = _error(capsys, "flow", str(LOGS / "discharge_isothermal.csv"), "--volume", "10 L", "--back", "7 bar")
    assert "gauge or absolute" in line
    line = _error(capsys, "flow", str(tmp_path / "none.csv"), "--volume", "10 L")
    assert "does not exist" in line
    line = _error(capsys, "leak", str(LOGS / "leak.csv"), "--volume", "500 L", "--two-interval")
    assert "--reference-flow" in line


def test_fit_help_does_not_import_physics():
    code = ("import sys; import typer; from airtank.cli import _measure; app = typer.Typer(); "
            "_measure.register(app); "
            "bad = [m for m in ('scipy', 'airtank.measure', 'plotly', 'CoolProp') if m in sys.modules]; "
            "print(bad); sys.exit(1 if bad else 0)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stdout + r.stderr
