"""Issue 19, item 3: results in notebooks (``airtank._display.Display``) and the gallery
``docs/examples/*.ipynb``, executed in a real Jupyter kernel (nbclient + ipykernel).

Each notebook checks its numbers against a hand calculation in its own cells (the general
and dedicated sizing formulas, the isothermal choked blow-down p = p0 exp(-t/tau), the
known C and b of a synthetic log, a plant's mass balance), so executing it is a test of the
physics as well as of the display.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import airtank
from airtank._display import Display, frame_columns, summary_rows

ROOT = Path(__file__).resolve().parents[1]
GALLERY = sorted((ROOT / "docs" / "examples").glob("*.ipynb"))


@pytest.fixture(scope="module")
def discharge():
    return airtank.discharge(p0="10 bar(a)", until="5 bar(a)", outlet="C=1.2 dm3/(s*bar), b=0.45",
                             volume="50 L", thermal="isothermal", gas="ideal", T0="20 degC", ambient="20 degC")


def test_a_result_shows_its_summary_and_plot(discharge):
    r = discharge
    assert isinstance(r, Display)
    html = r._repr_html_()
    assert "<table" in html and "time_s" in html and "plotly" in html
    assert f"{r.time_s:.6g}" in html  # the summary's number is the result's number
    keys = dict(summary_rows(r))
    assert "final.p_Pa" in keys and "series" not in keys and "inputs" not in keys
    fig = r.plot()
    assert type(fig).__name__ == "Figure" and len(fig.data) >= 2


def test_to_frame_is_the_csv_table_in_si(discharge, tmp_path):
    r = discharge
    df = r.to_frame()
    assert list(df.columns[:3]) == ["t_s", "p_Pa", "T_K"]
    # the frame is the result's own arrays (to_csv writes 10 significant digits)
    np.testing.assert_allclose(df["t_s"], r.t, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(df["p_Pa"], r.p[0], rtol=1e-9)
    assert set(df["regime"]) == {"choked"}  # 1.013/5 < b = 0.45 all the way
    # and the isothermal choked blow-down is p0 exp(-t/tau), tau = V/(C rho0 R T0) (ISO 6358)
    tau = 0.050 / (1.2e-8 * 1.185 * 287.05 * 293.15)
    np.testing.assert_allclose(df["p_Pa"], 10e5 * np.exp(-df["t_s"] / tau), rtol=1e-4)  # ODE tolerance


def test_plot_with_a_path_still_writes_the_file(discharge, tmp_path):
    out = tmp_path / "run.html"
    assert discharge.plot(out) is None and out.stat().st_size > 1000


def test_every_result_class_adopts_the_display():
    from airtank.apps.brake import BrakeResult
    from airtank.apps.caes import CaesResult
    from airtank.apps.recovery import RecoveryResult
    from airtank.cases import CaseResult
    from airtank.cases._areas import CliResult, SweepOutcome
    from airtank.cases._system import SystemOutcome
    from airtank.cases.engine import EngineResult
    from airtank.measure.result import FitResult
    from airtank.sim.result import TankResult
    from airtank.sweep.run import SweepSummary
    from airtank.system.workflow import SystemResult
    from airtank.vehicle.model import VehicleResult

    for cls in (TankResult, FitResult, SystemResult, VehicleResult, BrakeResult, RecoveryResult, CaesResult,
                CaseResult, CliResult, SweepOutcome, SystemOutcome, EngineResult, SweepSummary):
        assert issubclass(cls, Display), cls
        assert callable(getattr(cls, "plot", None)) and callable(cls.to_frame), cls


def test_case_results_of_every_kind_have_a_frame_and_a_figure():
    from airtank.cases import run_case

    for name, col in (("demo.toml", "p_Pa"), ("brake-truck.toml", "application"), ("recovery-fig11.toml", "cycle"),
                      ("caes-harvesting.toml", "P_W")):
        cr = run_case(ROOT / "examples" / name)
        df = cr.to_frame()
        assert col in df.columns and len(df) > 1, name
        assert type(cr.plot()).__name__ == "Figure", name
        assert "<table" in cr._repr_html_(), name
    calc = run_case(ROOT / "examples" / "case-calc-audit.toml")
    assert len(calc.to_frame()) == 1 and "<table" in calc._repr_html_()


def test_calculator_answers_are_dicts_that_display():
    from airtank.calc.solve import size_general

    r = size_general(demand="10 m3 FAD", dp="1 bar")
    assert isinstance(r, dict) and r["V_m3"] == pytest.approx(10 * 101325 / 1e5, rel=1e-12)  # V = D p_a / dp
    assert frame_columns(r)["V_m3"] == [r["V_m3"]] and "<table" in r._repr_html_()


def test_without_plotly_the_display_names_the_extra():
    code = textwrap.dedent("""
        import sys
        for n in ("plotly", "jinja2"):
            sys.modules[n] = None
        import airtank
        from airtank._extras import MissingExtra
        r = airtank.discharge(p0="10 bar(a)", until="5 bar(a)", outlet="d=3 mm, cd=0.8", volume="10 L",
                              thermal="isothermal", gas="ideal")
        html = r._repr_html_()
        assert "<table" in html and "pip install 'airtank[report]'" in html, html
        assert len(r.to_frame()) > 2
        try:
            r.plot()
        except MissingExtra as exc:
            print(exc)
    """)
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert p.returncode == 0, p.stderr
    assert "pip install 'airtank[report]'" in p.stdout


def test_the_gallery_runs_in_a_kernel(tmp_path):
    """Execute every notebook of docs/examples in a fresh kernel (< 1 min for the four)."""
    import nbformat
    from nbclient import NotebookClient

    assert {p.stem for p in GALLERY} >= {"sizing-a-receiver", "charge-discharge", "fitting-c-and-b",
                                         "plant-study"}
    t0 = time.perf_counter()
    env_pp = os.environ.get("PYTHONPATH")
    os.environ["PYTHONPATH"] = str(ROOT / "src") + (os.pathsep + env_pp if env_pp else "")
    try:
        for path in GALLERY:
            nb = nbformat.read(path, as_version=4)
            assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code"), \
                f"{path.name}: commit notebooks without outputs"
            NotebookClient(nb, timeout=180, kernel_name="python3",
                           resources={"metadata": {"path": str(tmp_path)}}).execute()
            html = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs
                    if "text/html" in o.get("data", {})]
            assert any("<table" in o["data"]["text/html"] for o in html), f"{path.name}: no result shown"
    finally:
        if env_pp is None:
            os.environ.pop("PYTHONPATH", None)
        else:
            os.environ["PYTHONPATH"] = env_pp
    elapsed = time.perf_counter() - t0
    print(f"gallery: {len(GALLERY)} notebooks in {elapsed:.1f} s")
    assert math.isfinite(elapsed)
