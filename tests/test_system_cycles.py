"""Skipping exactly repeating control cycles (issue 13 item 4) changes nothing but rounding.

The skipped run is checked against the plain event-by-event run of the same engine
(``skip_cycles=False``) on the example plant (two machines in cascade, a weekly schedule,
leaks, pipe drop, run-on timers and start limits), and against the review's eq. (1) over
a month of constant demand, where all but the last cycles are skipped.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

from airtank.constants import R_AIR
from airtank.system import Compressor, ConstantDemand, Plant, cycle_frequency_eq1, load_case
from airtank.system.compressors import LOADED
from airtank.system.engine import run

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "system-plant.toml"
T = 293.15
P_ATM = 101325.0
RHO_FAD = P_ATM / (R_AIR * T)

# a total over n cycles (or periods) added as n x (one cycle) instead of n additions, and
# the cycle's increment taken as a difference of totals: relative rounding ~1e-16 x the
# number of events (<= 1e6); times: ~1e-16 x t (3e7 s) per event, summed
RTOL = 1e-10
ATOL_T = 1e-4  # s


def _compare(a, b):
    for f in ("p_end", "p_min", "p_max", "p_enduse_min", "int_p", "demand_kg", "leak_kg",
              "below_s", "unserved_kg", "starved_s"):
        assert getattr(b, f) == pytest.approx(getattr(a, f), rel=RTOL, abs=1e-9), f
    assert a.n_events == b.n_events
    for ma, mb in zip(a.machines, b.machines, strict=True):
        assert (ma.loads, ma.starts) == (mb.loads, mb.starts)
        assert mb.E_J == pytest.approx(ma.E_J, rel=RTOL)
        assert mb.m_kg == pytest.approx(ma.m_kg, rel=RTOL)
        np.testing.assert_allclose(mb.t_state, ma.t_state, rtol=0, atol=ATOL_T)
        np.testing.assert_allclose(mb.load_times, ma.load_times, rtol=0, atol=ATOL_T)
    sa, sb = a.samples, b.samples
    np.testing.assert_array_equal(sa["time_s"], sb["time_s"])
    np.testing.assert_allclose(sb["p_Pa"], sa["p_Pa"], rtol=0, atol=0.05)  # Pa
    np.testing.assert_array_equal(sa["demand_kg_s"], sb["demand_kg_s"])
    for key in ("state", "qm_kg_s"):
        for x, y in zip(sa[key], sb[key], strict=True):
            np.testing.assert_array_equal(x, y)
    for x, y in zip(sa["P_W"], sb["P_W"], strict=True):
        np.testing.assert_allclose(y, x, rtol=0, atol=0.01)  # W


@pytest.mark.parametrize("days, step", [(3.0, 60.0), (16.0, 317.0), (29.0, 20.0), (36.5, 601.0)])
def test_example_plant_skipping_equals_event_by_event(days, step):
    plant = load_case(EXAMPLE).plant
    dur = days * 86400.0
    a = run(plant, dur, step, skip_cycles=False)
    b = run(plant, dur, step)
    assert a.n_events > 2000
    _compare(a, b)


def test_eq1_month_of_constant_demand():
    # review eq. (1): 10 m3/min FAD, 5 m3 receiver, 1 bar band, 5 m3/min demand (sigma = 0.5),
    # receiver at the FAD temperature, no leak, FAD referred to p_atm = 1 bar(a):
    # f = q_c sigma (1 - sigma) p_atm / (V dp) = 30.0 /h and a load factor of 0.500,
    # exact for this model
    q_c = 10.0 / 60.0
    pa = 1e5
    rho = pa / (R_AIR * T)
    c = Compressor("c", fad=q_c * rho, power_loaded=55e3, power_unloaded=15e3,
                   load_pressure=6.5e5 + pa, unload_pressure=7.5e5 + pa)
    assert cycle_frequency_eq1(5.0, q_c, 0.5, 1e5, pa) * 3600 == pytest.approx(30.0, rel=1e-12)
    pl = Plant(5.0, T, [c], ConstantDemand(0.5 * q_c * rho), p0=7.5e5 + pa, p_atm=pa)
    dur = 30 * 86400.0
    b = run(pl, dur, 3600.0)
    m = b.machines[0]
    lt = np.asarray(m.load_times)
    assert lt.size == pytest.approx(30 * 24 * 30, abs=1)
    np.testing.assert_allclose(np.diff(lt), 120.0, rtol=1e-9)
    assert m.m_kg / (c.fad * dur) == pytest.approx(0.5, abs=120.0 / dur)
    assert m.t_state[LOADED] / dur == pytest.approx(0.5, abs=120.0 / dur)
    _compare(run(pl, dur, 3600.0, skip_cycles=False), b)


def test_study_reuses_the_main_run_and_progress_covers_it():
    from airtank.system import simulate

    seen: list[float] = []
    r = simulate(EXAMPLE, duration="21 d", progress=seen.append)
    assert seen and seen[-1] == 1.0 and all(b >= a for a, b in itertools.pairwise(seen))
    row = next(v for v in r.volume_study if v["receiver_volume_m3"] == 2.0)
    assert row["energy_kWh"] == r["energy_kWh"] and row["cycles_per_hour"] == r["cycles_per_hour"]
    other = simulate(EXAMPLE, duration="21 d", receiver_volume="4 m3", study=False)
    row4 = next(v for v in r.volume_study if v["receiver_volume_m3"] == 4.0)
    assert row4["energy_kWh"] == pytest.approx(other["energy_kWh"], rel=1e-12)
