"""``airtank vehicle`` with the issue-18 options and case tables, through the CLI entry point:
JSON keys with units, the implied efficiency of the review's HTB, the rider override and
errors that name the key (one line, exit 2)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from airtank.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
HTB = ROOT / "examples" / "vehicle-htb.toml"


def _json(capsys, args):
    rc = main(args)
    out = capsys.readouterr()
    assert rc == 0, out.err
    return json.loads(out.out)


def _err(capsys, args):
    rc = main(args)
    out = capsys.readouterr()
    assert rc == 2
    assert "Traceback" not in out.err and out.err.count("\n") == 1, out.err
    return out.err


def test_implied_efficiency_of_the_review_htb(capsys):
    d = _json(capsys, ["vehicle", str(HTB), "--implied-efficiency", "7.5 km, 30 min, 250 W", "--json"])["implied"]
    # 250 W x 1800 s over the air's energy at the motor (issue 18: "near 0.7")
    assert d["shaft_energy_motor_power_J"] == pytest.approx(450e3, rel=1e-12)
    assert d["efficiency_motor_power"] == pytest.approx(450e3 / d["energy_air_at_motor_J"], rel=1e-12)
    assert 0.65 < d["efficiency_motor_power"] < 0.8 and d["efficiency_road_load"] < d["efficiency_motor_power"]
    assert d["speed_m_s"] == pytest.approx(15 / 3.6, rel=1e-12)
    rc = main(["vehicle", str(HTB), "--implied-efficiency", "7.5 km, 30 min"])
    out = capsys.readouterr().out
    assert rc == 0 and "road load" in out and "motor power for the time" not in out
    assert "implied-efficiency" in _err(capsys, ["vehicle", str(HTB), "--implied-efficiency", "7.5 km"])
    assert "wrong dimension" in _err(capsys, ["vehicle", str(HTB), "--implied-efficiency", "30 min, 7.5 km"])


def test_airbike_json_has_the_crank_cycle_with_units(capsys):
    d = _json(capsys, ["vehicle", str(ROOT / "examples" / "vehicle-airbike.toml"), "--json"])
    pc = d["piston"]
    assert {"work_per_rev_J", "free_air_per_rev_m3", "air_per_rev_kg", "indicated_efficiency", "supply_Pa",
            "mean_torque_standstill_Nm", "cutoff_sweep", "cycle"} <= set(pc)
    assert {"angle_deg", "torque_Nm", "p_head_Pa", "p_rod_Pa", "force_N", "mean_torque_Nm"} <= set(pc["cycle"])
    # mean of the torque curve = work per revolution / 2π × η_m (0.9), on the 5° grid to 1 %
    assert pc["cycle"]["mean_torque_Nm"] == pytest.approx(pc["work_per_rev_J"] * 0.9 / (2 * 3.141592653589793),
                                                          rel=0.01)
    assert d["motor_kind"] == "cylinder-crank" and d["parameters"]["motor"]["double_acting"] is True


def test_pedal_override_and_bad_values(capsys, tmp_path):
    case = ROOT / "examples" / "vehicle-airbike.toml"
    d = _json(capsys, ["vehicle", str(case), "--pedal", "30 W", "--speed", "10 km/h", "--json"])
    assert d["pedal"]["pedal_power_W"] == 30.0 and 0 < d["pedal"]["pedal_share"] < 1
    assert "pedal" in _err(capsys, ["vehicle", str(case), "--pedal", "-3 W"])
    text = case.read_text().replace("cutoff = 1.0 ", "cutoff = 1.5 ")
    p = tmp_path / "bad.toml"
    p.write_text(text)
    assert "cylinder.cutoff" in _err(capsys, ["vehicle", str(p)])
    p.write_text(text.replace("cutoff = 1.5 ", "cutoff = 1.0 ") + '\n[heater]\nsource = "ambient"\n'
                 'effectiveness = 0.5\ntemperature = "20 degC"\n')
    assert "heater.source" in _err(capsys, ["vehicle", str(p)])
