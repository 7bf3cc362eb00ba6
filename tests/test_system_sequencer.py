"""Shared-band master sequencer (issue 17 item 2): the trim machine starts only when the
base cannot hold the band; timings by hand; lead rotation evens the running hours."""

from __future__ import annotations

import pytest

from airtank.constants import R_AIR
from airtank.errors import InputError
from airtank.system import load_unload_times, parse_case, simulate
from airtank.system.engine import run

T = 293.15
P_ATM = 101325.0
RHO = P_ATM / (R_AIR * T)


def _case(demand, **seq):
    return {
        "site": {"ambient_temperature": "20 degC", "atmospheric_pressure": "1.01325 bar(a)"},
        "receiver": {"volume": "4 m3", "initial_pressure": "7.5 bar(g)"},
        "compressor": [
            {"name": "base", "fad": "10 m3/min FAD", "power_loaded": "55 kW", "power_unloaded": "15 kW"},
            {"name": "trim", "fad": "6 m3/min FAD", "power_loaded": "35 kW", "power_unloaded": "10 kW"},
        ],
        "sequencer": {"mode": "shared_band", "order": ["base", "trim"], "load_pressure": "6.5 bar(g)",
                      "unload_pressure": "7.5 bar(g)", **seq},
        "demand": [{"flow": demand}],
        "simulation": {"duration": "2 h"},
    }


def test_base_holds_the_band_trim_never_starts():
    # 7 m3/min < 10 m3/min: the base alone cycles in the shared band with the period of
    # review eq. (1) (receiver at the FAD temperature: exact), the trim never runs
    r = simulate(_case("7 m3/min FAD", start_delay="20 s"))
    base, trim = r.compressors
    assert trim["starts"] == 0 and trim["loaded_time_s"] == 0.0 and trim["energy_kWh"] == 0.0
    t_l, t_u = load_unload_times(4.0, 10.0 / 60, 0.7, 1e5, P_ATM)
    assert base["cycles_per_hour"] == pytest.approx(3600 / (t_l + t_u), rel=0.02)  # whole cycles in 2 h
    assert r["p_min_Pa"] == pytest.approx(6.5e5 + P_ATM, rel=1e-9)


def test_trim_starts_only_when_base_cannot_hold_after_the_start_delay():
    # 13 m3/min > 10 m3/min: from 7.5 bar(g) the receiver empties at c d to the band's
    # bottom (base loads at t1 = dp / (c d)); below it, still falling at c (d - F_base),
    # the trim loads exactly start_delay later
    case = parse_case(_case("13 m3/min FAD", start_delay="20 s"))
    raw = run(case.plant, 3600.0, 10.0, fast=False, skip_cycles=False)
    base, trim = raw.machines
    c = R_AIR * T / 4.0
    d = 13.0 / 60 * RHO
    t1 = 1e5 / (c * d)
    assert base.load_times[0] == pytest.approx(t1, rel=1e-12)
    assert trim.load_times[0] == pytest.approx(t1 + 20.0, rel=1e-12)
    assert trim.starts >= 1
    # with both loaded (16 > 13 m3/min) the pressure rises to the band top: the trim (the
    # last loaded) unloads, the base stays loaded through the whole run
    assert base.loads == 1 and trim.loads > 3
    # pressure after the delay: hand value p = p_lo - c (d - F_base) x 20 s
    assert raw.p_min == pytest.approx(6.5e5 + P_ATM - c * (d - 10.0 / 60 * RHO) * 20.0, rel=1e-12)


def test_rotation_shares_the_running_hours():
    r = simulate(_case("5 m3/min FAD", rotation_period="30 min"))
    base, trim = r.compressors
    assert base["loaded_time_s"] > 0 and trim["loaded_time_s"] > 0
    share = base["loaded_time_s"] / (base["loaded_time_s"] + trim["loaded_time_s"])
    # the 10 m3/min machine leads half the time (load 0.5) and the 6 m3/min one the other
    # half (load 0.83): loaded-time share 0.5 x 0.5 / (0.5 x 0.5 + 0.5 x 0.833) = 0.375
    assert share == pytest.approx(0.375, abs=0.03)


def test_sequencer_keys_are_checked():
    bad = _case("5 m3/min FAD")
    bad["sequencer"]["step"] = "0.2 bar"
    with pytest.raises(InputError, match=r"sequencer\.step"):
        parse_case(bad)
    bad = _case("5 m3/min FAD")
    bad["sequencer"]["mode"] = "cascade"
    bad["sequencer"]["start_delay"] = "5 s"
    with pytest.raises(InputError, match=r"sequencer\.start_delay"):
        parse_case(bad)
    bad = _case("5 m3/min FAD")
    bad["sequencer"]["order"] = ["base", "base"]
    with pytest.raises(InputError, match="twice"):
        parse_case(bad)
