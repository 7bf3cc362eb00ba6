"""``airtank brake|recovery|caes`` through the CLI entry point, the case files and the
examples (issue 7)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from airtank.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
EX = ROOT / "examples"
PA = 101325.0


def run_json(capsys, args):
    assert main([*args, "--json"]) == 0
    out = capsys.readouterr().out
    assert out.count("\n") == 1          # one JSON object
    return json.loads(out)


def test_brake_options_json(capsys):
    d = run_json(capsys, ["brake", "--circuit", "name=service, reservoir=40 L, chambers=4 x 0.75 L",
                          "--cut-out", "8 bar(g)", "--fad", "300 L/min ANR", "--p-secondary", "4 bar(g)",
                          "--leak-flow", "1 L/min ANR"])
    ps = d["applications"]["circuits"][0]["p_Pa"]
    assert ps[8] - PA == pytest.approx(8e5 * (40 / 43) ** 8, rel=1e-7)   # the gauge law
    names = {c["name"]: c for c in d["checks"]}
    assert names["8 applications (service)"]["pass"] is True
    assert names["idle leak-down"]["value"] > 0
    assert d["charging"]["fmvss_85_100_psi"]["time_s"] > 0
    assert names["reservoir volume"]["value"] == pytest.approx(40 / 3)
    assert d["passed"] == all(c["pass"] in (True, None) for c in d["checks"])


def test_brake_human_table(capsys):
    assert main(["brake", "--circuit", "name=s, reservoir=40 L, chambers=2 L", "--cut-out", "8 bar(g)",
                 "--applications", "2"]) == 0
    out = capsys.readouterr().out
    assert "PASS" in out and "reservoir volume" in out


def test_recovery_options_json(capsys):
    d = run_json(capsys, ["recovery", "--bore", "32 mm", "--rod", "12 mm", "--stroke", "100 mm",
                          "--p-extend", "6 bar(g)", "--p-retract", "3 bar(g)", "--rate", "10/min",
                          "--tank", "0.5 L", "--price", "0.2 EUR/kWh"])
    assert d["per_cycle"]["saved_fraction"] > 0.1
    assert d["per_year"]["currency"] == "EUR"
    assert d["balances"]["mass_balance_rel_error"] < 1e-12
    none = run_json(capsys, ["recovery", "--bore", "32 mm", "--rod", "12 mm", "--stroke", "100 mm",
                             "--p-extend", "6 bar(g)", "--rate", "10/min", "--tank", "0 L"])
    assert none["per_cycle"]["m_saved_kg"] == 0.0


def test_caes_options_json(capsys):
    d = run_json(capsys, ["caes", "--volume", "50 L", "--p-max", "10 bar(g)", "--p-min", "2 bar(g)",
                          "--compressor", "isothermal", "--expander-process", "isothermal",
                          "--thermal", "isothermal"])
    assert d["round_trip_efficiency"] == pytest.approx(1.0, abs=1e-6)
    assert len(d["series"]["t_s"]) == len(d["series"]["P_W"]) > 10


@pytest.mark.parametrize(("args", "option"), [
    (["brake", "--circuit", "name=s, reservoir=2 L, chambers=2 x 2 L", "--cut-out", "8 bar(g)"],
     "--circuits[0].chambers"),
    (["brake", "--cut-out", "8 bar(g)"], "--circuit"),
    (["brake", "--circuit", "name=s reservoir=30 L", "--cut-out", "8 bar(g)"], "--circuit"),
    (["brake", "--circuit", "name=s, reservoir=30 L, chambers=1 L", "--cut-out", "8 bar"], "--cut-out"),
    (["recovery", "--bore", "32 mm", "--stroke", "100 mm", "--p-extend", "6 bar(g)", "--rate", "10/min",
      "--mode", "booster", "--booster-ratio", "0.5"], "--booster-ratio"),
    (["recovery", "--bore", "32 mm", "--stroke", "100 mm", "--p-extend", "6 bar(g)"], "--rate"),
    (["caes", "--volume", "50 L", "--p-max", "10 bar(g)", "--p-min", "12 bar(g)"], "--p-min"),
    (["caes", "--volume", "50 L", "--p-max", "10 bar(g)", "--motor-efficiency", "1.5"], "--motor-efficiency"),
    (["caes", "--case", "no-such-file.toml"], "--case"),
])
def test_bad_input_one_line_exit_2(capsys, args, option):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"error: {option}: ")
    assert "Traceback" not in err and "nan" not in err.lower()


def test_case_with_cli_override(capsys):
    d = run_json(capsys, ["brake", "--case", str(EX / "brake-truck.toml"), "--applications", "8",
                          "--p-secondary", "7 bar(g)"])
    assert d["title"].startswith("4x2 truck")
    assert any(c["pass"] is False for c in d["checks"] if c["standard"] == "ECE R13 Annex 7")
    assert d["reference"]["source"].startswith("review")


def test_case_unknown_key(tmp_path, capsys):
    p = tmp_path / "c.toml"
    p.write_text('kind = "caes"\n[caes]\nvolume = "50 L"\np_max = "10 bar(g)"\ncolour = "red"\n')
    assert main(["caes", "--case", str(p)]) == 2
    assert "unknown key" in capsys.readouterr().err
    q = tmp_path / "d.toml"
    q.write_text('kind = "brake"\n[caes]\nvolume = "50 L"\n')
    assert main(["caes", "--case", str(q)]) == 2
    assert "kind" in capsys.readouterr().err


@pytest.mark.parametrize("path", sorted(EX.glob("brake-*.toml")) + sorted(EX.glob("recovery-*.toml"))
                         + sorted(EX.glob("caes-*.toml")), ids=lambda p: p.name)
def test_examples_run(path, capsys):
    kind = path.name.split("-")[0]
    d = run_json(capsys, [kind, "--case", str(path)])
    assert d["title"] and d["reference"]
    if kind == "brake":
        assert d["applications"]["mass_balance_rel_error"] < 1e-10
        assert all(c["pass"] in (True, False, None) for c in d["checks"])
    elif kind == "recovery":
        assert d["balances"]["mass_balance_rel_error"] < 1e-12
    else:
        assert 0 < d["round_trip_efficiency"] < 1
        assert d["balances"]["max_mass_rel_error"] < 1e-12


def test_review_figures_beside_predictions(capsys):
    # the examples carry the review's figures; airtank's predictions are computed, not stored
    fig11 = run_json(capsys, ["recovery", "--case", str(EX / "recovery-fig11.toml")])
    p5 = fig11["cycles"]["p_tank_Pa"][4]
    assert 3.5e5 < p5 - PA < 4.5e5          # same order as the review's 4.36 bar after 5 cycles
    ehu = run_json(capsys, ["caes", "--case", str(EX / "caes-harvesting.toml")])
    assert ehu["discharge"]["E_out_J"] == pytest.approx(7.7e3, rel=0.02)   # fitted (tank, C)
    assert ehu["discharge"]["P_max_W"] == pytest.approx(289.0, rel=0.02)   # fitted
    assert 50 < ehu["discharge"]["P_mean_W"] < 200                        # predicted (review 92 W)
    cost = run_json(capsys, ["caes", "--case", str(EX / "caes-vs-lead-acid.toml")])
    e = cost["economics"]
    assert e["cost_per_kWh"] == pytest.approx(23780 / 840, rel=1e-12)
    assert e["compare"][0]["cost_per_kWh"] == pytest.approx(130307 / 1400, rel=1e-12)
    assert e["V_needed_m3"] > 100
