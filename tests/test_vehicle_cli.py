"""``airtank vehicle`` through the CLI entry point, and the review's examples (issue 5)."""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path

import pytest

from airtank.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
HTB = ROOT / "examples" / "vehicle-htb.toml"
AIRPOD = ROOT / "examples" / "vehicle-airpod.toml"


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


@pytest.fixture(scope="module")
def htb_json():
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = main(["vehicle", str(HTB), "--json"])
    assert rc == 0
    return json.loads(buf.getvalue())


def test_htb_json_keys_and_consistency(htb_json):
    d = htb_json
    for k in ("travel_time_s", "range_m", "energy_used_J", "energy_stored_J", "efficiency", "stop_reason",
              "average_speed_m_s", "air_used_kg", "max_speed_m_s"):
        assert k in d and (isinstance(d[k], str) or math.isfinite(d[k])), k
    s = d["series"]
    n = len(s["t_s"])
    assert n == 300 and all(len(s[k]) == n for k in ("p_tank_Pa", "speed_m_s", "soc", "qm_kg_s"))
    assert d["range_m"] == pytest.approx(d["average_speed_m_s"] * d["travel_time_s"], rel=1e-12)
    assert d["average_speed_m_s"] == pytest.approx(15 / 3.6, rel=1e-9)
    # energy chain: wheel ≤ shaft ≤ air at the motor ≤ used ≤ stored
    e = [d[k] for k in ("energy_wheel_J", "energy_shaft_J", "energy_air_at_motor_J", "energy_used_J",
                        "energy_stored_J")]
    assert all(a < b for a, b in itertools.pairwise(e))
    assert d["energy_wheel_J"] == pytest.approx(0.97 * d["energy_shaft_J"], rel=1e-9)


def test_htb_reads_the_review_figures_correctly(htb_json):
    d = htb_json
    # "2 x 9 m3" means 2 x 9 L at 25 MPa: about 5 kg of air.  Outside reference: REFERENCE.md
    # §3 Z(200 bar) = 1.026, Z(300 bar) = 1.104 → Z(251 bar(a)) ≈ 1.066 by interpolation
    p = 25e6 + 101325
    Z = 1.026 + (p / 1e5 - 200) / 100 * (1.104 - 1.026)
    m = p * 0.018 / (Z * 287.05 * 293.15)
    assert d["air_start_kg"] == pytest.approx(m, rel=0.01)     # linear Z interpolation: 1 %
    assert d["parameters"]["tank"]["V_total_m3"] == pytest.approx(0.018)
    # the review's 30 min / 7.5 km is S = v t: airtank's travel matches its own S = v t, and
    # the review's claim is longer than the air allows on the level (see the example's notes)
    assert d["travel_time_s"] < 1800.0 and d["range_m"] < 7500.0
    # the review's e-tricycle: 500 Wh at 25 km/h
    assert d["ebike"]["speed_m_s"] == pytest.approx(25 / 3.6)
    assert d["ebike"]["range_m"] > 10 * d["range_m"]
    assert d["stop_reason"] == "tank_below_set_pressure"
    assert d["p_tank_end_Pa"] == pytest.approx(d["p_stop_Pa"], rel=1e-6)


def test_airpod_runs_and_explains_the_review_range(capsys):
    d = _json(capsys, ["vehicle", str(AIRPOD), "--json"])
    assert d["stop_reason"] == "tank_below_set_pressure"
    # the review's 220 km would need more wheel energy than the tank's whole exergy
    v = 45 / 3.6
    F = 370 * 9.80665 * 0.012 + 0.5 * d["parameters"]["vehicle"]["rho_air_kg_m3"] * 0.6 * 2.1 * v * v
    assert F * 220e3 > d["energy_stored_J"]
    assert d["range_m"] < 220e3
    assert d["average_speed_m_s"] < 45 / 3.6
    assert d["series"]["speed_m_s"][0] == 0.0 and max(d["series"]["speed_m_s"]) == pytest.approx(v, rel=1e-2)
    # the figures quoted in the example's comments (documentation check)
    assert d["air_start_kg"] == pytest.approx(63.3, rel=0.01)
    assert d["energy_stored_J"] / 1e6 == pytest.approx(25.1, rel=0.01)
    assert d["range_m"] / 1e3 == pytest.approx(7.0, rel=0.05)
    assert d["energy_lost_before_motor_J"] / d["energy_used_J"] == pytest.approx(0.74, abs=0.02)
    # near the end the regulator cannot pass the acceleration peaks: the buffer carries them
    assert min(d["series"]["p_buffer_Pa"]) < d["set_pressure_Pa"] * 0.99


def test_speed_override_csv_plot_and_table(capsys, tmp_path):
    csv, html = tmp_path / "run.csv", tmp_path / "run.html"
    d = _json(capsys, ["vehicle", str(HTB), "--speed", "9 km/h", "--json", "--csv", str(csv), "--plot", str(html)])
    assert d["average_speed_m_s"] == pytest.approx(2.5, rel=1e-9)
    head = csv.read_text().splitlines()
    assert head[0].startswith("t_s,p_tank_Pa,") and len(head) == 301
    assert "plotly" in html.read_text()[:5000].lower()
    rc = main(["vehicle", str(HTB), "--sweep", "6 km/h, 20 km/h"])
    out = capsys.readouterr().out
    assert rc == 0 and "range against speed" in out and "6 km/h" in out and "20 km/h" in out


def test_sweep_json(capsys):
    d = _json(capsys, ["vehicle", str(HTB), "--json", "--sweep", "6 km/h, 12 km/h, 30 km/h"])
    sw = d["sweep"]
    assert [("error" in e) for e in sw] == [False, False, True]
    assert sw[0]["range_m"] > sw[1]["range_m"]     # slower goes further with this motor


def _case(tmp_path, old, new):
    text = HTB.read_text().replace(old, new)
    assert text != HTB.read_text()
    p = tmp_path / "case.toml"
    p.write_text(text)
    return str(p)


def test_bad_input_one_line_exit_2(capsys, tmp_path):
    err = _err(capsys, ["vehicle", _case(tmp_path, 'mass = "120 kg"', 'mass = "120"'), "--json"])
    assert "vehicle.mass" in err and "has no unit" in err
    err = _err(capsys, ["vehicle", _case(tmp_path, 'pressure = "25 MPa(g)"', 'pressure = "25 MPa"')])
    assert "tank.pressure" in err and "gauge or absolute" in err
    err = _err(capsys, ["vehicle", _case(tmp_path, "count = 2", "count = 2\ncolour = \"red\"")])
    assert "tank.colour" in err and "unknown key" in err
    err = _err(capsys, ["vehicle", str(HTB), "--speed", "30 km/h"])
    assert "free speed" in err
    err = _err(capsys, ["vehicle", _case(tmp_path, 'speed = "15 km/h"', 'speed = "15 km/h"\ngrade = "30 %"')])
    assert "grade" in err
    err = _err(capsys, ["vehicle", str(tmp_path / "missing.toml")])
    assert "not found" in err
    err = _err(capsys, ["vehicle", _case(tmp_path, 'set_pressure = "6.3 bar(g)"', 'set_pressure = "12 bar(g)"')])
    assert "regulator.set_pressure" in err or "set-pressure" in err


def test_example_notes_match_what_airtank_predicts(htb_json, capsys):
    """The figures quoted in the examples' comments (documentation check; 5 % allows for
    changes of the heat-transfer correlation)."""
    d = htb_json
    assert d["travel_time_s"] / 60 == pytest.approx(7.6, rel=0.05)
    assert d["range_m"] / 1e3 == pytest.approx(1.9, rel=0.05)
    assert d["energy_lost_before_motor_J"] / d["energy_used_J"] == pytest.approx(0.69, abs=0.02)
    assert d["efficiency_motor"] == pytest.approx(0.06, abs=0.005)
    assert d["max_speed_m_s"] * 3.6 == pytest.approx(15.6, rel=0.01)
    assert d["ebike"]["range_m"] / 1e3 == pytest.approx(49.3, rel=0.01)
    sw = _json(capsys, ["vehicle", str(HTB), "--json", "--sweep", "5 km/h, 8 km/h"])["sweep"]
    assert [e["range_m"] / 1e3 for e in sw] == pytest.approx([5.2, 4.4], rel=0.05)
    assert max(e["range_m"] for e in sw) < 7500.0     # the review's 7.5 km is not reached


def test_error_lines_name_the_file_key_or_option(capsys, tmp_path):
    err = _err(capsys, ["vehicle", _case(tmp_path, 'mass = "120 kg"', 'mass = "120"')])
    assert err.startswith(f"error: {tmp_path / 'case.toml'}: vehicle.mass: ")
    assert _err(capsys, ["vehicle", str(HTB), "--speed", "30"]).startswith("error: --speed: '30' has no unit")
    assert _err(capsys, ["vehicle", str(HTB), "--sweep", "x"]).startswith("error: --sweep:")


def test_displacement_motor_custom_table_and_one_shot_cycle(capsys, tmp_path):
    """A motor from its displacement (eq. 98), its own correction rows, a non-repeating table."""
    text = HTB.read_text()
    text = text.replace('consumption = "6 L/s ANR"', 'displacement = "400 cm3"\nfilling = 0.6\nflow_efficiency = 0.9\n'
                        'reference_pressure = "6 bar(g)"\n'
                        '[[motor.correction]]\npressure = "2 bar(g)"\nspeed = 0.8\ntorque = 0.35\nair = 0.4\n'
                        '[[motor.correction]]\npressure = "6 bar(g)"\nspeed = 1.0\ntorque = 1.0\nair = 1.0\n'
                        '[[motor.correction]]\npressure = "8 bar(g)"\nspeed = 1.05\ntorque = 1.3\nair = 1.3\n')
    text = text.replace('speed = "15 km/h"            # review: maximum speed 15 km/h',
                        'cycle = [["0 s", "0 km/h"], ["10 s", "10 km/h"], ["70 s", "10 km/h"], ["80 s", "0 km/h"]]\n'
                        'repeat = false')
    p = tmp_path / "disp.toml"
    p.write_text(text)
    d = _json(capsys, ["vehicle", str(p), "--json"])
    assert d["stop_reason"] == "profile_end"
    assert d["travel_time_s"] == pytest.approx(80.0, rel=1e-9)
    # distance of the table: ½·10 s·v + 60 s·v + ½·10 s·v with v = 10 km/h
    assert d["range_m"] == pytest.approx(70.0 * 10 / 3.6, rel=1e-6)
    assert d["parameters"]["motor"]["displacement_m3"] == pytest.approx(400e-6)
    assert d["parameters"]["motor"]["correction"] == "case file table"
    # eq. 98 at the cruise point: ṁ = δ/η_q V_g n/60 ρ(p_motor) (ideal-gas ρ within 0.3 % at 6 bar)
    s = d["series"]
    i = next(k for k, t in enumerate(s["t_s"]) if 30 < t < 50)
    rho = s["p_motor_Pa"][i] / (287.05 * 293.15)
    assert s["qm_kg_s"][i] == pytest.approx(0.6 / 0.9 * 400e-6 * s["motor_speed_rpm"][i] / 60 * rho, rel=3e-3)
