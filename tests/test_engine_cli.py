"""The engine's CLI through its entry point: JSON keys, CSV, plot, errors (one line, exit 2)."""

import json
import subprocess
import sys

import pytest

from airtank.cli.main import main

BASE = ["--p0", "10 bar(a)", "--until", "2 bar(a)", "--back", "1 bar(a)", "--outlet", "C=1 dm3/(s*bar), b=0.5",
        "--volume", "50 L", "--thermal", "isothermal", "--gas", "ideal"]


def test_discharge_json(capsys):
    assert main(["discharge", *BASE, "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    # tau = V/(R T C rho0) = 50.08 s; choked to p_out/b = 2 bar: t = tau ln 5
    tau = 0.05 / (287.05 * 293.15 * 1e-8 * 1.185)
    assert d["time_s"] == pytest.approx(tau * 1.6094379124341003, rel=1e-6)
    assert d["final"]["p_Pa"] == pytest.approx(2e5, rel=1e-9)
    assert d["phases"][0]["regime"] == "choked"
    assert d["gas"]["model"] == "ideal"
    assert len(d["series"]["t_s"]) == len(d["series"]["p_Pa"]) > 100


def test_charge_json_csv_plot(tmp_path, capsys):
    csv = tmp_path / "s.csv"
    html = tmp_path / "p.html"
    rc = main(["charge", "--p0", "0 bar(g)", "--until", "6 bar(g)", "--supply", "7 bar(g)", "--T-supply", "25 degC",
               "--inlet", "d=4 mm, cd=0.8", "--vessel", "D=0.3 m, L=0.7 m, wall=5 mm", "--json",
               "--csv", str(csv), "--plot", str(html)])
    assert rc == 0
    d = json.loads(capsys.readouterr().out)
    assert d["reached"] and d["T_max_K"] > 298.15
    assert csv.read_text().splitlines()[0].startswith("t_s,p_Pa,T_K")
    assert "plotly" in html.read_text()[:5000].lower()
    assert any("thermal model not given" in a for a in d["assumptions"])


def test_both_transfer_flow_convert(capsys):
    assert main(["both", "--p0", "1 bar(a)", "--supply", "8 bar(a)", "--inlet", "C=1 dm3/(s*bar), b=0.3",
                 "--outlet", "C=1 dm3/(s*bar), b=0.3", "--volume", "10 L", "--thermal", "isothermal",
                 "--json"]) == 0
    assert "steady_state" in json.loads(capsys.readouterr().out)
    assert main(["transfer", "--p0", "10 bar(a)", "--p0-2", "1 bar(a)", "--component", "d=3 mm, cd=0.8",
                 "--volume", "20 L", "--volume-2", "20 L", "--thermal", "isothermal", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["tanks"][1]["final"]["p_Pa"] == pytest.approx(5.5e5, rel=1e-4)
    assert main(["flow", "-c", "C=2 dm3/(s*bar), b=0.3", "--p1", "0.4 MPa(g)", "--p2", "0.3 MPa(g)",
                 "--p-atm", "0.1 MPa(a)", "--json"]) == 0
    f = json.loads(capsys.readouterr().out)
    assert f["q_anr_m3_s"] * 60000 == pytest.approx(420, rel=1e-3)  # SMC VX worked example
    assert main(["convert", "-c", "S=10 mm2", "--json"]) == 0
    c = json.loads(capsys.readouterr().out)
    assert c["C_dm3_s_bar"] == pytest.approx(2.0)


@pytest.mark.parametrize(
    ("args", "opt"),
    [
        (["--p0", "10 bar"], "--p0"),
        (["--until", "0.5 bar(a)"], "--until"),
        (["--back", "20 bar(a)"], "--back"),
        (["--outlet", "C=1 dm3/(s*bar), b=1.5"], "--outlet"),
        (["--outlet", "z=1"], "--outlet"),
        (["--volume", "-3 L"], "--volume"),
        (["--p0", "3000 bar(a)", "--gas", "real"], "--p0"),
    ],
)
def test_bad_input_one_line_exit_2(args, opt, capsys):
    argv = list(BASE)
    for k, v in zip(args[::2], args[1::2], strict=True):
        argv[argv.index(k) + 1] = v
    assert main(["discharge", *argv, "--json"]) == 2
    cap = capsys.readouterr()
    assert cap.out == ""
    lines = cap.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: {opt}:")
    assert "Traceback" not in cap.err and "nan" not in cap.err.lower()


def test_usage_errors_exit_2(capsys):
    assert main(["discharge", "--bogus", "1"]) == 2
    assert "error:" in capsys.readouterr().err
    assert main(["nonexistent-command"]) == 2


def test_console_script_and_module():
    out = subprocess.run([sys.executable, "-m", "airtank", "--version"], capture_output=True, text=True, check=True)
    assert out.stdout.strip()
    r = subprocess.run([sys.executable, "-m", "airtank", "discharge", "--p0", "7 bar", "--until", "1 bar(g)",
                        "--outlet", "d=1 mm, cd=0.8", "--volume", "1 L"], capture_output=True, text=True)
    assert r.returncode == 2 and r.stderr.count("\n") == 1


def test_help_does_not_import_heavy_modules():
    code = ("import sys; from airtank.cli.main import main; "
            "import contextlib, io\n"
            "with contextlib.redirect_stdout(io.StringIO()): main(['--help'])\n"
            "bad = [m for m in ('scipy', 'CoolProp', 'plotly', 'pint', 'pandas') if m in sys.modules]\n"
            "print(','.join(bad))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""
