"""Compressor controls of issue 17: steady part-load power against the published part-load
lines (the defaults of airtank.system.partload, written out here by hand), the PI VSD
against the closed-form response of a second-order loop and against the independent
fixed-step reference."""

from __future__ import annotations

import math

import numpy as np
import pytest

from airtank.errors import InputError
from airtank.system import Compressor, ConstantDemand, Plant, ScheduleDemand, simulate_fixed_step
from airtank.system.compressors import LOADED
from airtank.system.engine import run

T = 293.15
R = 287.05
FAD = 0.2          # kg/s at full load
PFL = 60e3         # W
LO, HI = 7.0e5, 8.0e5


def _steady(control, C, **kw):
    """Mean power [W] and final pressure of a machine settled at demand C x FAD."""
    c = Compressor("A", fad=FAD, power_loaded=PFL, power_unloaded=15e3, load_pressure=LO,
                   unload_pressure=HI, control=control, **kw)
    raw = run(Plant(4.0, T, [c], ConstantDemand(C * FAD), p0=LO), 4000.0, 10.0,
              fast=False, skip_cycles=False)
    w = raw.samples["P_W"][0]
    return float(w[-1]), raw.p_end, c


@pytest.mark.parametrize(("control", "C", "a", "c_min"), [
    # the sourcebook lines, by hand: P/P_fl = a + (1 - a) C down to the turndown c_min
    ("modulation_unload", 0.55, 0.70, 0.40),
    ("modulation_unload", 0.90, 0.70, 0.40),
    ("variable_displacement", 0.60, 0.25, 0.50),
    ("variable_displacement", 0.95, 0.25, 0.50),
    ("centrifugal", 0.80, 0.50, 0.70),
])
def test_modulating_controls_follow_their_part_load_line(control, C, a, c_min):
    # inside the modulating range the machine settles where its delivery equals the
    # demand; the steady power must be the published straight line (rtol 1e-9: after
    # 4000 s the settling transient, time constant V/(R T |dq/dp|) < 60 s, is gone)
    w, p_end, _ = _steady(control, C)
    assert w == pytest.approx(PFL * (a + (1 - a) * C), rel=1e-9)
    # and the pressure is the hand-computed point on the flow-vs-pressure line
    pf = LO
    pm = 0.5 * (LO + HI) if control == "centrifugal" else HI
    p_star = pf + (1 - C) / (1 - c_min) * (pm - pf)
    assert p_end == pytest.approx(p_star, rel=1e-9)


def test_centrifugal_blow_off_holds_surge_power():
    # below the surge line (70 % of FAD) the blow-off valve vents the excess: the delivered
    # flow equals the demand, the power stays at the surge-point power 0.85 P_fl
    w, p_end, _ = _steady("centrifugal", 0.40)
    assert w == pytest.approx(0.85 * PFL, rel=1e-9)
    # blow-off line from (7.5 bar, 0.7 FAD) to (8 bar, 0): 0.4 FAD at 7.5 + 0.5 x 3/7 bar
    assert p_end == pytest.approx(7.5e5 + 0.5e5 * (0.7 - 0.4) / 0.7, rel=1e-9)


def test_modulation_unload_below_turndown_cycles_and_unloads():
    # below the 40 % unload point the machine must load and unload (power between the
    # unloaded and the unload-point power)
    c = Compressor("A", fad=FAD, power_loaded=PFL, power_unloaded=15e3, load_pressure=LO,
                   unload_pressure=HI, control="modulation_unload")
    raw = run(Plant(4.0, T, [c], ConstantDemand(0.2 * FAD), p0=LO), 4000.0, 10.0)
    m = raw.machines[0]
    assert m.loads > 5 and m.t_state[3] > 0
    mean = m.E_J / 4000.0
    assert 15e3 < mean < PFL * (0.7 + 0.3 * 0.4)


def _pi(**kw):
    base = {"fad": FAD, "power_loaded": PFL, "power_unloaded": 0.0, "load_pressure": LO,
            "unload_pressure": HI, "control": "vsd", "min_flow": 0.05, "power_at_min_flow": 18e3,
            "setpoint": 7.5e5}
    base.update(kw)
    return Compressor("V", **base)


def test_pi_vsd_step_response_is_the_second_order_closed_form():
    # one PI VSD, no leak: e = p_set - p obeys e'' + c F K_p e' + c F K_i e = 0 after a
    # demand step (c = R T / V), with e(0) = 0, e'(0) = c (d2 - d1): an underdamped
    # oscillator, e = e'(0) exp(-s t) sin(w t) / w.  The speed stays inside its range, so
    # the engine must reproduce it to round-off (rtol 1e-7 of the peak).
    V, d1, d2 = 5.0, 0.08, 0.15
    c = _pi(proportional_band=0.5e5, integral_time=10.0)
    t1 = 2000.0
    dem = ScheduleDemand(4000.0, [0.0, t1], [d1, d2])
    raw = run(Plant(V, T, [c], dem, p0=7.5e5, R=R, initial_states=[LOADED]), 2600.0, 0.5)
    cst = R * T / V
    Kp, Ki = 1 / 0.5e5, 1 / 0.5e5 / 10.0
    a, b = cst * FAD * Kp, cst * FAD * Ki
    s, w = a / 2, math.sqrt(b - a * a / 4)
    ts, ps = raw.samples["time_s"], raw.samples["p_Pa"]
    sel = ts >= t1
    tau = ts[sel] - t1
    e = cst * (d2 - d1) * np.exp(-s * tau) * np.sin(w * tau) / w
    peak = float(np.max(np.abs(e)))
    assert peak > 1e3    # a real dip (> 10 mbar)
    np.testing.assert_allclose(7.5e5 - ps[sel], e, rtol=0, atol=1e-7 * peak)
    # integral action: no steady offset, power on the curve at d2 (hand interpolation)
    assert raw.p_end == pytest.approx(7.5e5, abs=1e-3)
    assert raw.samples["P_W"][0][-1] == pytest.approx(18e3 + (60e3 - 18e3) * (d2 - 0.05) / 0.15, rel=1e-9)


def test_pi_vsd_with_a_base_machine_against_fixed_step_reference():
    # PI trim VSD (saturating at full speed and at minimum speed, stopping and restarting)
    # beside a load/unload base machine, schedule demand: against the independent fixed-step
    # reference (Heun, dt = 0.02 s, its own PI code); its error is first order in dt, hence
    # the tolerances (energy 1e-3, delivered mass 1e-3, pressure 100 Pa, counts exact)
    v = _pi(power_unloaded=2e3, power_curve=((0.12, 36e3),), run_on_time=30.0)
    b = Compressor("B", fad=0.12, power_loaded=40e3, power_unloaded=10e3, load_pressure=7.2e5,
                   unload_pressure=7.8e5)
    d = ScheduleDemand(3000.0, [0.0, 1000.0, 2000.0], [0.1, 0.25, 0.02])
    pl = Plant(3.0, T, [v, b], d, p0=7.5e5, leak_coefficient=1e-8, min_pressure=7.3e5)
    raw = run(pl, 3000.0, 1.0)
    ref = simulate_fixed_step(pl, 3000.0, 0.02)
    for m, e_ref, m_ref in zip(raw.machines, ref["energy_J"], ref["delivered_kg"], strict=True):
        assert m.E_J == pytest.approx(e_ref, rel=1e-3)
        assert m.m_kg == pytest.approx(m_ref, rel=1e-3)
    assert [m.loads for m in raw.machines] == ref["loads"]
    assert [m.starts for m in raw.machines] == ref["starts"]
    assert raw.p_min == pytest.approx(ref["p_min_Pa"], abs=100.0)
    # time below the minimum: the reference's value converges on the engine's as dt -> 0
    # (380.1, 379.7, 378.8 s at dt = 0.04, 0.02, 0.01 s against 378.6 s): 1.5 s at 0.02 s
    assert raw.below_s == pytest.approx(ref["time_below_min_s"], abs=1.5)
    # the VSD really went through its modes: it reached its stop pressure (run-on time
    # unloaded) after having started
    assert raw.machines[0].starts >= 1 and raw.machines[0].t_state[3] > 0


def test_pi_vsd_validation():
    with pytest.raises(InputError, match="setpoint"):
        _pi(setpoint=8.5e5)
    with pytest.raises(InputError, match="for control = 'vsd'"):
        Compressor("A", fad=FAD, power_loaded=PFL, power_unloaded=1e3, load_pressure=LO,
                   unload_pressure=HI, setpoint=7.5e5)
    with pytest.raises(InputError, match="proportional_band"):
        _pi(proportional_band=0.0)
    two = [_pi(), _pi()]
    with pytest.raises(InputError, match="only one vsd"):
        run(Plant(3.0, T, two, ConstantDemand(0.1), p0=7.5e5), 100.0, 1.0)
