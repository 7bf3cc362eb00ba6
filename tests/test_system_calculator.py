"""Compressor calculator (issue 17 item 6): the steady part-load power of each control
against hand calculations (review eq. 1 cycle times, the published part-load lines) and
against the event simulation over whole cycles; the CLI answers for every control."""

from __future__ import annotations

import json
import math

import pytest

from airtank.cli.main import main
from airtank.constants import R_AIR
from airtank.errors import InputError
from airtank.system import Compressor, ConstantDemand, Plant, load_unload_times
from airtank.system.calculator import calculate, flow_at_power, part_load
from airtank.system.compressors import CONTROLS
from airtank.system.engine import run

T = 293.15
P_ATM = 101325.0
RHO = P_ATM / (R_AIR * T)
F = 10.0 / 60 * RHO        # 10 m3/min FAD
PFL, PNL = 55e3, 15e3
LO, HI = 7.5e5, 8.5e5


def _lu(**kw):
    return Compressor("A", fad=F, power_loaded=PFL, power_unloaded=PNL, load_pressure=LO,
                      unload_pressure=HI, **kw)


@pytest.mark.parametrize("C", [0.1, 0.3, 0.5, 0.8])
@pytest.mark.parametrize("V", [0.5, 3.0, 20.0])
def test_load_unload_power_depends_on_storage_through_blowdown(C, V):
    # hand calculation: cycle times from review eq. (1) (cycles.load_unload_times, its own
    # code), energy = P_fl t_L + P_nl t_U + the blow-down ramp (P_fl - P_nl) over tb = 40 s
    # interrupted at reload; the receiver at the FAD temperature makes eq. (1) exact
    tb = 40.0
    t_l, t_u = load_unload_times(V, 10.0 / 60, C, HI - LO, P_ATM)
    blow = (PFL - PNL) * (tb / 2 if t_u >= tb else t_u - t_u * t_u / (2 * tb))
    hand = (PFL * t_l + PNL * t_u + blow) / (t_l + t_u)
    r = part_load(_lu(blowdown_time=tb), flow=C * F, volume=V, temperature=T)
    assert r["mode"] == "cycling"
    assert r["power_W"] == pytest.approx(hand, rel=1e-12)
    assert r["cycle_s"] == pytest.approx(t_l + t_u, rel=1e-12)


def test_load_unload_limits():
    # no blow-down: storage does not matter, P = C P_fl + (1 - C) P_nl (the sourcebook's
    # "ideal" load/unload line); a huge receiver approaches it with a blow-down too
    for V in (0.5, 50.0):
        r = part_load(_lu(), flow=0.4 * F, volume=V, temperature=T)
        assert r["power_W"] == pytest.approx(0.4 * PFL + 0.6 * PNL, rel=1e-12)
    assert part_load(_lu(), flow=0.4 * F, volume=None, temperature=T)["power_W"] == pytest.approx(
        0.4 * PFL + 0.6 * PNL, rel=1e-12)
    big = part_load(_lu(blowdown_time=40.0), flow=0.4 * F, volume=1e4, temperature=T)["power_W"]
    assert big == pytest.approx(0.4 * PFL + 0.6 * PNL, rel=1e-3)
    # start/stop: no power between runs: P = C P_fl
    assert part_load(_lu(control="start_stop"), flow=0.3 * F, volume=2.0, temperature=T)["power_W"] == \
        pytest.approx(0.3 * PFL, rel=1e-12)
    with pytest.raises(InputError, match="receiver_volume"):
        part_load(_lu(blowdown_time=40.0), flow=0.4 * F, volume=None, temperature=T)


@pytest.mark.parametrize(("control", "C", "a"), [
    ("modulation_unload", 0.6, 0.70), ("variable_displacement", 0.7, 0.25), ("centrifugal", 0.85, 0.50)])
def test_modulating_point_is_the_published_line(control, C, a):
    r = part_load(_lu(control=control), flow=C * F, volume=None, temperature=T)
    assert r["mode"] == "modulating"
    assert r["power_W"] == pytest.approx(PFL * (a + (1 - a) * C), rel=1e-12)


def _sim_mean_power(c, flow, V):
    """Mean power between the 3rd and last load of the event simulation (whole cycles)."""
    def go(dur):
        return run(Plant(V, T, [c], ConstantDemand(flow), p0=HI, R=R_AIR), dur, dur)

    lt = go(4000.0).machines[0].load_times
    ta, tb = lt[3], lt[-1]
    return (go(tb).machines[0].E_J - go(ta).machines[0].E_J) / (tb - ta)


@pytest.mark.parametrize(("control", "C"), [("modulation_unload", 0.2), ("variable_displacement", 0.3),
                                            ("load_unload", 0.45)])
def test_cycling_closed_form_matches_the_simulation(control, C):
    # below the turndown the machine cycles through its modulating band: the calculator's
    # closed-form cycle (log integrals per affine segment) against the event engine over
    # whole cycles (rtol 1e-8: both exact, they differ by round-off of event times)
    c = _lu(control=control, blowdown_time=20.0)
    r = part_load(c, flow=C * F, volume=2.0, temperature=T)
    assert r["mode"] == "cycling"
    assert r["power_W"] == pytest.approx(_sim_mean_power(c, C * F, 2.0), rel=1e-8)


def test_pi_vsd_points_and_inverse():
    c = Compressor("V", fad=F, power_loaded=PFL, power_unloaded=0.0, load_pressure=LO,
                   unload_pressure=HI, control="vsd", min_flow=0.25 * F, power_at_min_flow=16e3,
                   setpoint=8.0e5, run_on_time=30.0)
    # above turndown: the power curve at q = D (hand interpolation), at the setpoint
    r = part_load(c, flow=0.6 * F, volume=3.0, temperature=T)
    assert r["power_W"] == pytest.approx(16e3 + (PFL - 16e3) * (0.6 - 0.25) / 0.75, rel=1e-12)
    assert r["p_steady_Pa"] == 8.0e5
    # below turndown: it starts and stops; the mean lies under the minimum-speed power
    # times the loaded fraction bound (delivered = demanded over a cycle)
    lo = part_load(c, flow=0.1 * F, volume=3.0, temperature=T)
    assert lo["method"].startswith("event simulation") and 0 < lo["power_W"] < 16e3
    # the inverse returns the flow of a given power
    q = flow_at_power(c, 30e3, volume=3.0, temperature=T)
    assert q["power_W"] == pytest.approx(30e3, rel=1e-8)
    with pytest.raises(InputError, match="outside"):
        flow_at_power(c, 70e3, volume=3.0, temperature=T)


BASE = ["compressor", "--fad", "10 m3/min FAD", "--power-loaded", "55 kW", "--power-unloaded", "15 kW",
        "--load-pressure", "6.5 bar(g)", "--unload-pressure", "7.5 bar(g)", "--receiver-volume", "3 m3"]


@pytest.mark.parametrize("control", CONTROLS)
def test_cli_answers_for_every_control(control, capsys):
    extra = ["--min-flow", "3 m3/min FAD", "--power-at-min-flow", "20 kW"] if control == "vsd" else []
    rc = main([*BASE, "--control", control, *extra, "--load", "60 %", "--json"])
    out = capsys.readouterr().out
    assert rc == 0, out
    d = json.loads(out)
    p = d["point"]
    assert p["flow_m3_min_FAD"] == pytest.approx(6.0, rel=1e-9)
    assert 0 < p["power_kW"] <= 55.0 and p["control"] == control
    assert {"power_kW", "flow_kg_s", "load_fraction", "cycle_s", "p_steady_Pa"} <= set(p)


def test_cli_table_sheet_and_errors(tmp_path, capsys):
    sheet = tmp_path / "vsd.toml"
    sheet.write_text('receiver_volume = "3 m3"\n[compressor]\ncontrol = "vsd"\n'
                     'rated_capacity = "10 m3/min FAD"\npackage_input_power = "55 kW"\nno_load_power = "0 kW"\n'
                     'load_pressure = "6.5 bar(g)"\nunload_pressure = "7.5 bar(g)"\nsetpoint = "7 bar(g)"\n'
                     'run_on_time = "30 s"\n'
                     'points = [["2.5 m3/min FAD", "16 kW"], ["5 m3/min FAD", "28 kW"], ["10 m3/min FAD", "55 kW"]]\n')
    rc = main(["compressor", "--sheet", str(sheet), "--flow", "5 m3/min FAD", "--json"])
    out = capsys.readouterr().out
    assert rc == 0, out
    assert json.loads(out)["point"]["power_kW"] == pytest.approx(28.0, rel=1e-9)
    assert main([*BASE, "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["table"]
    assert [round(r["load_fraction"], 9) for r in rows] == [i / 10 for i in range(11)]
    assert rows[-1]["power_kW"] == pytest.approx(55.0)
    for args, msg in [(["compressor", "--fad", "10 m3/min FAD"], "--power-loaded"),
                      ([*BASE, "--load", "120 %"], "0 to 100 %"),
                      ([*BASE, "--power", "80 kW"], "outside"),
                      ([*BASE, "--control", "turbo"], "control")]:
        rc = main(args)
        err = capsys.readouterr().err
        assert rc == 2 and msg in err and len(err.strip().splitlines()) == 1, err


def test_spec_api_keeps_units():
    d = calculate({"compressor": {"fad": "10 m3/min FAD", "power_loaded": "55 kW", "load_pressure": "6.5 bar(g)",
                                  "unload_pressure": "7.5 bar(g)", "control": "modulation_unload"}},
                  flow="6 m3/min FAD")
    assert d["point"]["power_kW"] == pytest.approx(55 * (0.7 + 0.3 * 0.6), rel=1e-9)
    assert math.isclose(d["fad_m3_min_FAD"], 10.0)
