"""Plain fixed-step reference simulation of a plant (for checks and benchmarks).

This is the obvious way to simulate the plant -- and the baseline the event-analytic
engine is measured against: a loop over time steps of length ``dt`` in which the
controls look at the pressure at the start of each step and the receiver equation
``V/(RT) dp/dt = sum q_i(p) - d(t) - k_L p`` is advanced with Heun's method.  It is
written independently of :mod:`airtank.system.engine` (its own control code, delivery and
power found by interpolation of the compressor data, no closed forms), so agreement
between the two is a real check.  Its switching times are late by up to ``dt``, so its
error is first order in ``dt``.

>>> from airtank.system import Compressor, ConstantDemand, Plant
>>> c = Compressor("A", fad=0.15, power_loaded=45e3, power_unloaded=12e3,
...                load_pressure=7.5e5, unload_pressure=8.5e5)
>>> plant = Plant(2.0, 293.15, [c], ConstantDemand(0.075), p0=8.5e5)
>>> r = simulate_fixed_step(plant, 600.0, 0.01)
>>> r["loads"]
[9]
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from airtank.errors import InputError

from .engine import Plant

__all__ = ["simulate_fixed_step"]

_OFF, _STARTING, _LOADED, _UNLOADED = 0, 1, 2, 3


def _curves(c: Any) -> tuple[list[float], list[float], list[float], list[float]]:
    """Delivery vs pressure and power vs delivery as interpolation tables."""
    if c.flow_curve:
        pq = [p for p, _ in c.flow_curve]
        qq = [q for _, q in c.flow_curve]
        return pq, qq, [q for q, _ in c.power_points], [w for _, w in c.power_points]
    return [0.0, 1.0], [c.fad, c.fad], [0.0, c.fad], [c.power_loaded, c.power_loaded]


def simulate_fixed_step(plant: Plant, duration: float, dt: float,
                        record_every: int = 0) -> dict[str, Any]:
    """Simulate ``plant`` for ``duration`` [s] with fixed steps ``dt`` [s].

    Returns a dict with ``energy_kWh``, ``loads`` and ``starts`` (per compressor),
    ``delivered_kg`` (per compressor), ``leak_kg``, ``demand_kg``, ``unserved_kg``,
    ``p_min_Pa``, ``p_end_Pa``, ``time_below_min_s``, ``cycles_per_hour``; with
    ``record_every = m > 0`` also ``time_s``/``p_Pa`` every m steps.
    """
    if not (dt > 0 and duration > 0):
        raise InputError("dt and duration must be positive", param="dt")
    n = round(duration / dt)
    cst = plant.R * plant.temperature / plant.volume
    kL = plant.leak_coefficient + plant.unregulated_coefficient
    comps = plant.compressors
    nm = len(comps)
    tabs = [_curves(c) for c in comps]
    state = [_OFF] * nm
    for i, s in enumerate(plant.initial_states[:nm]):
        state[i] = s
    t_loaded = [-math.inf] * nm
    t_unl = [-1e300] * nm
    t_start = [-math.inf] * nm
    t_timer = [math.inf] * nm
    p_unl_w = [c.power_unloaded for c in comps]
    loads = [0] * nm
    starts = [0] * nm
    E = [0.0] * nm
    mdel = [0.0] * nm
    interval = [3600.0 / c.max_starts_per_hour for c in comps]
    # PI vsd: speed fraction and integrator, clamped with back-calculation (its own code)
    xi = [0.0] * nm
    u_pi = [1.0] * nm
    kp_ = [1.0 / c.proportional_band if c.proportional_band else 0.0 for c in comps]
    ki_ = [k / c.integral_time if c.integral_time else 0.0 for k, c in zip(kp_, comps, strict=True)]
    umin_ = [(c.min_flow or 0.0) / c.fad for c in comps]
    sp_ = [c.setpoint or 0.0 for c in comps]
    for i, c in enumerate(comps):
        if c.setpoint is not None and state[i] == _LOADED:
            xi[i] = 1.0 - kp_[i] * (sp_[i] - plant.p0)
    p = float(plant.p0)
    p_min = p
    leak = dem = unserved = below = 0.0
    p_req = plant.min_pressure
    dpc = plant.pipe_dp / plant.pipe_flow**2 if plant.pipe_dp > 0 else 0.0
    block = 100_000
    rec_t: list[float] = [0.0] if record_every else []
    rec_p: list[float] = [p] if record_every else []
    for b0 in range(0, n, block):
        b1 = min(n, b0 + block)
        dvals = plant.demand.values_at((np.arange(b0, b1) + 0.5) * dt).tolist()
        for k in range(b0, b1):
            t = k * dt
            d = dvals[k - b0]
            for i, c in enumerate(comps):
                s = state[i]
                if s == _LOADED:
                    if p >= c.unload_pressure and t - t_loaded[i] >= c.min_load_time - 1e-9:
                        pq, qq, qw, ww = tabs[i]
                        w_now = float(np.interp(float(np.interp(p, pq, qq)), qw, ww))
                        if c.setpoint is not None:
                            w_now = float(np.interp(c.fad * u_pi[i], qw, ww))
                        if c.run_on_time <= 0:
                            state[i] = _OFF
                        else:
                            state[i] = _UNLOADED
                            t_unl[i] = t
                            p_unl_w[i] = w_now
                elif s == _UNLOADED:
                    if p <= c.load_pressure:
                        if c.setpoint is not None:
                            xi[i] = umin_[i] - kp_[i] * (sp_[i] - p)
                        state[i] = _LOADED
                        t_loaded[i] = t
                        loads[i] += 1
                    elif t - t_unl[i] >= c.run_on_time - 1e-9:
                        state[i] = _OFF
                elif s == _OFF:
                    if p <= c.load_pressure and t - t_start[i] >= interval[i] - 1e-9:
                        starts[i] += 1
                        t_start[i] = t
                        if c.start_time > 0:
                            state[i] = _STARTING
                            t_timer[i] = t + c.start_time
                        else:
                            if c.setpoint is not None:
                                xi[i] = umin_[i] - kp_[i] * (sp_[i] - p)
                            state[i] = _LOADED
                            t_loaded[i] = t
                            loads[i] += 1
                elif t >= t_timer[i] - 1e-9:
                    state[i] = _LOADED
                    t_loaded[i] = t
                    loads[i] += 1

            for i, c in enumerate(comps):
                if c.setpoint is not None and state[i] == _LOADED:
                    e = sp_[i] - p
                    un = kp_[i] * e + xi[i]
                    u_pi[i] = min(max(un, umin_[i]), 1.0)
                    if un != u_pi[i]:
                        xi[i] = u_pi[i] - kp_[i] * e       # back-calculation at the limit
                    xi[i] += ki_[i] * e * dt

            def qsum(pp: float) -> float:
                q = 0.0
                for i in range(nm):
                    if state[i] == _LOADED and comps[i].setpoint is not None:
                        q += comps[i].fad * u_pi[i]
                    elif state[i] == _LOADED:
                        pq, qq, _, _ = tabs[i]
                        q += float(np.interp(pp, pq, qq)) if pq[0] > 0 else comps[i].fad
                return q

            q1 = qsum(p)
            f1 = cst * (q1 - d - kL * p)
            pe = p + dt * f1
            q2 = qsum(pe)
            f2 = cst * (q2 - d - kL * pe)
            p_new = p + 0.5 * dt * (f1 + f2)
            starved = 0.0
            if p_new < plant.p_atm:
                starved = (plant.p_atm - p_new) / cst
                p_new = plant.p_atm
            pm = 0.5 * (p + p_new)
            tm = t + 0.5 * dt
            for i, c in enumerate(comps):
                s = state[i]
                if s == _LOADED:
                    pq, qq, qw, ww = tabs[i]
                    q = float(np.interp(pm, pq, qq)) if pq[0] > 0 else c.fad
                    if c.setpoint is not None:
                        q = c.fad * u_pi[i]
                    E[i] += float(np.interp(q, qw, ww)) * dt
                    mdel[i] += q * dt
                elif s in (_UNLOADED, _STARTING):
                    w = c.power_unloaded
                    if s == _UNLOADED and c.blowdown_time > 0:
                        w += (p_unl_w[i] - c.power_unloaded) * max(0.0, 1.0 - (tm - t_unl[i]) / c.blowdown_time)
                    E[i] += w * dt
            leak += plant.leak_coefficient * pm * dt
            dem += (d + plant.unregulated_coefficient * pm) * dt
            unserved += starved
            if pm - dpc * d * d < p_req:
                below += dt
            p = p_new
            p_min = min(p_min, p)
            if record_every and (k + 1) % record_every == 0:
                rec_t.append((k + 1) * dt)
                rec_p.append(p)
    hours = duration / 3600.0
    return {
        "energy_kWh": sum(E) / 3.6e6, "energy_J": E, "loads": loads, "starts": starts,
        "delivered_kg": mdel, "leak_kg": leak, "demand_kg": dem, "unserved_kg": unserved,
        "p_min_Pa": p_min, "p_end_Pa": p, "time_below_min_s": below,
        "cycles_per_hour": sum(loads) / hours,
        "time_s": np.asarray(rec_t), "p_Pa": np.asarray(rec_p),
    }
