"""System simulation engine (issue 6): event-analytic integration against closed forms
(review eq. 1, leak decay, modulation steady state), solve_ivp and a fixed-step
reference; mass balance; capacity deficit; independence of the output resolution."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from airtank.constants import R_AIR
from airtank.system import (
    Compressor,
    ConstantDemand,
    Plant,
    ScheduleDemand,
    SeriesDemand,
    TotalDemand,
    cycle_frequency_eq1,
    load_unload_times,
    simulate_fixed_step,
)
from airtank.system.compressors import LOADED
from airtank.system.engine import run

T = 293.15
P_ATM = 101325.0
RHO_FAD = P_ATM / (R_AIR * T)


def _lu(name="A", fad_m3_min=7.5, lo=7.5e5, hi=8.5e5, **kw):
    return Compressor(name, fad=fad_m3_min / 60 * RHO_FAD, power_loaded=45e3, power_unloaded=12e3,
                      load_pressure=lo, unload_pressure=hi, **kw)


@pytest.mark.parametrize("sigma", [0.1, 0.3, 0.5, 0.7, 0.9])
@pytest.mark.parametrize("V", [0.5, 2.0, 8.0])
def test_cycle_period_matches_eq1(sigma, V):
    # constant demand, no leak, receiver at the FAD temperature: eq. (1) is exact, so the
    # simulated period between loads must equal t_L + t_U to round-off (rtol 1e-9)
    q_c = 7.5 / 60
    c = _lu()
    d = ConstantDemand(sigma * q_c * RHO_FAD)
    t_l, t_u = load_unload_times(V, q_c, sigma, 1e5, P_ATM)
    dur = 6 * (t_l + t_u)
    raw = run(Plant(V, T, [c], d, p0=8.5e5, p_atm=P_ATM), dur, dur / 10)
    lt = np.asarray(raw.machines[0].load_times)
    assert lt.size >= 5
    np.testing.assert_allclose(np.diff(lt), t_l + t_u, rtol=1e-9)
    f = cycle_frequency_eq1(V, q_c, sigma, 1e5, P_ATM)
    assert 1 / np.mean(np.diff(lt)) == pytest.approx(f, rel=1e-9)
    # loaded fraction of whole cycles = sigma (review eq. 2)
    m = raw.machines[0]
    assert m.t_state[LOADED] / dur == pytest.approx(sigma, abs=(t_l + t_u) / dur)


def test_cycles_most_frequent_at_half_load():
    sig = np.linspace(0.05, 0.95, 19)
    rates = []
    for s in sig:
        raw = run(Plant(2.0, T, [_lu()], ConstantDemand(s * 7.5 / 60 * RHO_FAD), p0=8.5e5), 4 * 3600.0, 600.0)
        rates.append(raw.machines[0].loads)
    assert sig[int(np.argmax(rates))] == pytest.approx(0.5)
    # symmetric in sigma <-> 1 - sigma (eq. 1 has sigma (1 - sigma)); +-1 counted cycle
    assert abs(rates[2] - rates[-3]) <= 1


def test_leak_decay_closed_form():
    # compressor never loads (cut-in below the run): p = p0 exp(-R T k t / V)
    k = 0.02 / 8e5
    c = _lu(lo=1.5e5, hi=2e5)
    raw = run(Plant(1.0, T, [c], ConstantDemand(0.0), leak_coefficient=k, p0=8e5), 600.0, 10.0)
    t = raw.samples["time_s"]
    np.testing.assert_allclose(raw.samples["p_Pa"], 8e5 * np.exp(-R_AIR * T * k * t / 1.0), rtol=1e-12)
    assert raw.leak_kg == pytest.approx(1.0 / (R_AIR * T) * (8e5 - raw.p_end), rel=1e-10)


def test_against_solve_ivp_with_series_demand_and_modulation():
    # modulating machine inside its band (q affine in p) + leak + 1 s demand noise: the
    # closed-form steps must match a tight solve_ivp solution (rtol 1e-8 of p)
    from scipy.integrate import solve_ivp

    rng = np.random.default_rng(3)
    n = 300
    flows = 0.10 + 0.01 * rng.standard_normal(n)
    dem = SeriesDemand(np.arange(n, dtype=float), flows)
    c = Compressor("M", fad=0.15, power_loaded=45e3, power_unloaded=12e3, load_pressure=6e5,
                   unload_pressure=9.5e5, control="modulation", min_flow=0.03,
                   full_flow_pressure=6e5, min_flow_pressure=9e5)
    k = 1e-8
    plant = Plant(2.0, T, [c], dem, leak_coefficient=k, p0=7.5e5, initial_states=[LOADED])
    raw = run(plant, float(n), 1.0)
    cst = R_AIR * T / 2.0
    ps = [7.5e5]
    for i in range(n):  # integrate each demand step separately (the rhs is smooth inside)
        sol = solve_ivp(lambda _t, p, i=i: cst * (c.flow_at(p[0]) - flows[i] - k * p[0]),
                        (i, i + 1), [ps[-1]], rtol=1e-12, atol=1e-6, method="DOP853")
        ps.append(sol.y[0, -1])
    assert np.all((np.array(ps) > 6e5) & (np.array(ps) < 9e5))
    np.testing.assert_allclose(raw.samples["p_Pa"], ps, rtol=1e-8)


def test_modulation_steady_state_closed_form():
    # constant demand inside the modulation range, no leak: p -> p* with q(p*) = d and
    # power -> P(d) on the line between (q_min, P_min) and (fad, P_load)
    fad, qmin, pf, pm = 0.15, 0.06, 7e5, 8e5
    c = Compressor("M", fad=fad, power_loaded=45e3, power_unloaded=12e3, load_pressure=7e5,
                   unload_pressure=8.2e5, control="modulation", min_flow=qmin,
                   power_at_min_flow=36e3, full_flow_pressure=pf, min_flow_pressure=pm)
    d = 0.09
    raw = run(Plant(1.0, T, [c], ConstantDemand(d), p0=7.6e5, initial_states=[LOADED]), 3600.0, 600.0)
    p_star = pf + (fad - d) / (fad - qmin) * (pm - pf)
    assert raw.p_end == pytest.approx(p_star, rel=1e-9)
    P_d = 36e3 + (45e3 - 36e3) * (d - qmin) / (fad - qmin)
    assert raw.samples["P_W"][0][-1] == pytest.approx(P_d, rel=1e-9)


def _plant_two(dem, V=1.5, leak=0.015 / 8e5):
    a = _lu("A", 6.0, 7.5e5, 8.5e5, run_on_time=240.0, blowdown_time=30.0, min_load_time=20.0,
            start_time=5.0, max_starts_per_hour=10)
    b = _lu("B", 4.0, 7.2e5, 8.2e5, run_on_time=60.0, blowdown_time=20.0)
    return Plant(V, T, [a, b], dem, leak_coefficient=leak, p0=8.4e5, min_pressure=7.3e5)


def test_against_fixed_step_reference_two_compressors():
    # cascade with run-on, blow-down, minimum load time, run-up and start lock-out under a
    # stepped demand: the fixed-step reference (dt = 4 ms) must agree; its switching is
    # late by up to dt per event, hence tolerances of a few dt/period (~1e-3)
    dem = ScheduleDemand(1800.0, [0.0, 300.0, 700.0, 1200.0], [0.05, 0.13, 0.19, 0.08])
    plant = _plant_two(dem)
    dur = 1800.0
    raw = run(plant, dur, 1.0)
    ref = simulate_fixed_step(plant, dur, 0.004)
    assert [m.loads for m in raw.machines] == ref["loads"]
    assert [m.starts for m in raw.machines] == ref["starts"]
    E = sum(m.E_J for m in raw.machines) / 3.6e6
    assert E == pytest.approx(ref["energy_kWh"], rel=2e-3)
    for m, mref in zip(raw.machines, ref["delivered_kg"], strict=True):
        assert m.m_kg == pytest.approx(mref, rel=2e-3, abs=1e-3)
    assert raw.p_min == pytest.approx(ref["p_min_Pa"], abs=200.0)
    assert raw.leak_kg == pytest.approx(ref["leak_kg"], rel=1e-3)
    assert raw.below_s == pytest.approx(ref["time_below_min_s"], abs=2.0)


def test_vsd_against_fixed_step_reference():
    c = Compressor("V", fad=0.12, power_loaded=40e3, power_unloaded=4e3, load_pressure=6.6e5 + P_ATM,
                   unload_pressure=7.1e5 + P_ATM, control="vsd", min_flow=0.03, power_at_min_flow=12e3,
                   power_curve=((0.06, 21e3), (0.09, 30e3)), full_flow_pressure=6.6e5 + P_ATM,
                   min_flow_pressure=6.9e5 + P_ATM, run_on_time=30.0)
    dem = ScheduleDemand(1200.0, [0.0, 200.0, 500.0, 900.0], [0.05, 0.1, 0.01, 0.08])
    plant = Plant(1.0, T, [c], dem, leak_coefficient=5e-9, p0=7.0e5 + P_ATM, min_pressure=6.5e5 + P_ATM)
    raw = run(plant, 1200.0, 1.0)
    ref = simulate_fixed_step(plant, 1200.0, 0.004, record_every=250)
    assert [m.loads for m in raw.machines] == ref["loads"]
    assert raw.machines[0].E_J / 3.6e6 == pytest.approx(ref["energy_kWh"], rel=1e-3)
    np.testing.assert_allclose(raw.samples["p_Pa"], ref["p_Pa"], atol=300.0)


def test_mass_balance_closes_and_output_resolution_does_not_matter():
    rng = np.random.default_rng(7)
    n = 7200
    dem = SeriesDemand(np.arange(n, dtype=float), np.abs(0.12 + 0.04 * rng.standard_normal(n)))
    plant = _plant_two(dem)
    runs = [run(plant, float(n), step) for step in (1.0, 7.0, 600.0)]
    for r in runs:
        delivered = sum(m.m_kg for m in r.machines)
        dm = plant.volume / (R_AIR * T) * (r.p_end - plant.p0)
        # closes to round-off of the summed chunk integrals
        assert delivered - r.leak_kg - (r.demand_kg - r.unserved_kg) - dm == pytest.approx(0.0, abs=1e-9 * delivered)
    base = runs[0]
    for r in runs[1:]:
        assert r.n_events == base.n_events
        assert sum(m.E_J for m in r.machines) == pytest.approx(sum(m.E_J for m in base.machines), rel=1e-12)
        assert r.p_min == base.p_min and r.below_s == pytest.approx(base.below_s, rel=1e-12)
        assert [m.loads for m in r.machines] == [m.loads for m in base.machines]
    # the coarse series is the fine one sampled
    np.testing.assert_allclose(runs[1].samples["p_Pa"], base.samples["p_Pa"][::7], rtol=1e-12)


def test_demand_above_capacity_is_reported_not_averaged():
    # 1.5 x capacity: the receiver empties in closed form, then the deficit is unserved
    c = _lu(fad_m3_min=6.0)
    qc = c.fad
    d = 1.5 * qc
    V, p0 = 2.0, 8.5e5
    raw = run(Plant(V, T, [c], ConstantDemand(d), p0=p0, p_atm=P_ATM, min_pressure=6e5), 3600.0, 10.0)
    # compressor loads at 7.5e5 after (p0 - 7.5e5) V/(R T d); from there net outflow d - qc
    t_load = (p0 - 7.5e5) * V / (R_AIR * T) / d
    t_empty = t_load + (7.5e5 - P_ATM) * V / (R_AIR * T) / (d - qc)
    assert raw.starved_s == pytest.approx(3600.0 - t_empty, rel=1e-9)
    assert raw.unserved_kg == pytest.approx((d - qc) * (3600.0 - t_empty), rel=1e-9)
    assert raw.p_min == P_ATM


def test_start_stop_respects_start_limit():
    c = _lu(control="start_stop", max_starts_per_hour=4)
    raw = run(Plant(0.5, T, [c], ConstantDemand(0.5 * c.fad), p0=8.5e5), 4 * 3600.0, 60.0)
    m = raw.machines[0]
    assert m.starts <= 4 * 4 + 1
    assert np.all(np.diff(m.load_times) >= 900.0 - 1e-9)
    assert m.t_state[3] == 0.0  # never idles unloaded


@pytest.mark.parametrize("kind", ["series", "schedule", "constant", "total"])
def test_fast_uniform_path_equals_general_path(kind):
    # the whole-run precomputation on a uniform grid (y + z split) must reproduce the
    # general chunked integration: same events, energies and pressures to round-off
    rng = np.random.default_rng(11)
    n = 4 * 3600
    ser = SeriesDemand(np.arange(n, dtype=float), np.abs(0.12 + 0.05 * rng.standard_normal(n)))
    sch = ScheduleDemand(3600.0, [0.0, 600.0, 1500.0, 2400.0], [0.05, 0.13, 0.19, 0.08])
    dem = {"series": ser, "schedule": sch, "constant": ConstantDemand(0.15),
           "total": TotalDemand([sch, ConstantDemand(0.02)])}[kind]
    plant = _plant_two(dem)
    if kind == "total":  # with a pipe drop to the end use
        plant.pipe_dp, plant.pipe_flow = 0.4e5, 0.2
    fast = run(plant, float(n) + 0.5, 5.0, fast=True)
    slow = run(plant, float(n) + 0.5, 5.0, fast=False)
    assert fast.n_events == slow.n_events > 10
    assert [m.loads for m in fast.machines] == [m.loads for m in slow.machines]
    for a, b in zip(fast.machines, slow.machines, strict=True):
        assert a.E_J == pytest.approx(b.E_J, rel=1e-11)
        np.testing.assert_allclose(a.load_times, b.load_times, rtol=1e-11)
    assert fast.below_s == pytest.approx(slow.below_s, rel=1e-9)
    assert fast.p_enduse_min == pytest.approx(slow.p_enduse_min, rel=1e-12)
    assert fast.int_p == pytest.approx(slow.int_p, rel=1e-11)
    assert fast.demand_kg == pytest.approx(slow.demand_kg, rel=1e-12)
    np.testing.assert_allclose(fast.samples["p_Pa"], slow.samples["p_Pa"], rtol=1e-11)


@settings(max_examples=25, deadline=None)
@given(V=st.floats(0.05, 5.0), sigma=st.floats(0.05, 0.95), band=st.floats(0.2e5, 2e5),
       p_lo_g=st.floats(2e5, 12e5), leak=st.one_of(st.just(0.0), st.floats(0.0, 0.2)))
def test_property_balance_bounds_and_eq1(V, sigma, band, p_lo_g, leak):
    # receivers 50 L - 5 m³, bands 0.2-2 bar, cut-in 2-12 bar(g), leaks 0-20 % of capacity
    lo = p_lo_g + P_ATM
    hi = lo + band
    c = _lu(lo=lo, hi=hi)
    kL = leak * c.fad / hi
    dem = ConstantDemand(max(sigma * c.fad - kL * 0.5 * (lo + hi), 0.0))
    t_l, t_u = load_unload_times(V, 7.5 / 60, sigma, band, P_ATM)
    dur = 8 * (t_l + t_u)
    raw = run(Plant(V, T, [c], dem, leak_coefficient=kL, p0=hi, p_atm=P_ATM), dur, dur / 50)
    m = raw.machines[0]
    dm = V / (R_AIR * T) * (raw.p_end - hi)
    assert m.m_kg - raw.leak_kg - raw.demand_kg - dm == pytest.approx(0.0, abs=1e-9 * max(m.m_kg, 1.0))
    # the pressure stays in the band (no overshoot without timers)
    assert lo * (1 - 1e-12) <= raw.p_min and raw.p_max <= hi * (1 + 1e-12)
    lt = np.asarray(m.load_times)
    if kL == 0.0 and lt.size > 3:
        assert np.mean(np.diff(lt[1:])) == pytest.approx(t_l + t_u, rel=1e-8)
