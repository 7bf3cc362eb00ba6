"""Two receivers joined by a pipe: primary at the compressors, secondary at a consumer.

Model (isothermal, stated): both receivers at the temperature ``T``; the pipe between
them is a linear flow resistance ``q_12 = G (p_1 - p_2)`` (``G`` from a pressure drop at a
design flow, ``G = q_design / dp_design`` -- a linearisation of the pipe around its design
point); compressors deliver into and sense the primary receiver; each receiver has its own
demand and choked leak ``k_i p_i``:

.. math:: \\frac{V_1}{R T}\\dot p_1 = \\sum q_i(p_1) - d_1 - k_1 p_1 - G (p_1 - p_2), \\qquad
          \\frac{V_2}{R T}\\dot p_2 = G (p_1 - p_2) - d_2 - k_2 p_2 .

Between events this is ``x' = A x + b`` with constant ``A`` per control state; ``A`` is
similar to a symmetric matrix, so its eigenvalues are real and non-positive and each
eigen-coordinate is a scalar affine recurrence, integrated over all demand steps at once
exactly like the single receiver.  A switching pressure of the primary receiver is located
in closed form per sub-step by bisection on the exact solution; demand steps are split so
that no sub-step is longer than a quarter of the faster time constant (where ``p_1`` can be
non-monotone).  The secondary receiver's pressure is the end-use pressure.

>>> from airtank.system import Compressor, ConstantDemand, Plant
>>> c = Compressor("A", fad=0.15, power_loaded=45e3, power_unloaded=12e3,
...                load_pressure=7.5e5, unload_pressure=8.5e5)
>>> plant = Plant(1.0, 293.15, [c], ConstantDemand(0.0), p0=8.5e5)
>>> sec = Secondary(volume=1.0, conductance=0.1 / 2e4, demand=ConstantDemand(0.075))
>>> raw = run_network(plant, sec, 600.0, 60.0)
>>> raw.machines[0].loads > 3 and raw.p2_min < raw.p_min
True
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from airtank.errors import ConvergenceError, InputError, ModelRangeError

from .compressors import UNLOADED, Machine
from .demand import Demand
from .engine import F64, Plant, RawRun, _int_p, _phi, _scan

__all__ = ["NetworkRun", "Secondary", "run_network"]


@dataclass
class Secondary:
    """Secondary receiver near a consumer (SI).

    Parameters
    ----------
    volume : float
        Secondary receiver volume [m³].
    conductance : float
        Pipe conductance ``G`` [kg/(s Pa)]: mass flow per pressure difference.
    demand : Demand
        Demand drawn from the secondary receiver [kg/s].
    leak_coefficient : float
        Leak ``k_2`` of the secondary side [kg/(s Pa)].
    """

    volume: float
    conductance: float
    demand: Demand
    leak_coefficient: float = 0.0

    def __post_init__(self) -> None:
        if not (self.volume > 0 and math.isfinite(self.volume)):
            raise InputError(f"secondary receiver volume must be positive, got {self.volume!r} m³",
                             param="secondary.volume")
        if not (self.conductance > 0 and math.isfinite(self.conductance)):
            raise InputError(f"pipe conductance must be positive, got {self.conductance!r} kg/(s Pa)",
                             param="secondary.pressure_drop")


@dataclass
class NetworkRun(RawRun):
    """RawRun plus the secondary receiver's figures."""

    p2_end: float = 0.0
    p2_min: float = 0.0
    int_p2: float = 0.0
    pipe_kg: float = 0.0


def _modes(A: F64) -> tuple[F64, F64, F64]:
    lam, S = np.linalg.eig(A)
    lam = np.real(lam)
    S = np.real(S)
    return lam, S, np.linalg.inv(S)


def run_network(plant: Plant, sec: Secondary, duration: float, output_step: float) -> NetworkRun:
    """Integrate the two-receiver plant over ``[0, duration]`` (see module docstring)."""
    RT = plant.R * plant.temperature
    c1, c2 = RT / plant.volume, RT / sec.volume
    k1, k2, G = plant.leak_coefficient, sec.leak_coefficient, sec.conductance
    machines = [Machine(c) for c in plant.compressors]
    for m, s in zip(machines, plant.initial_states, strict=False):
        m.state = s
        if s == UNLOADED:
            m.t_unl = -1e300
    p_floor, p_req = plant.p_atm, plant.min_pressure
    t, p1, p2 = 0.0, float(plant.p0), float(plant.p0)
    p_min = p_max = p1
    p2_min = p2
    int_p1 = int_p2 = dem_kg = below = 0.0
    n_events = 0
    span = 600.0
    cache: dict[float, tuple[F64, F64, F64]] = {}
    ts_all: list[F64] = []
    p1_all: list[F64] = []
    p2_all: list[F64] = []
    st_all: list[list[F64]] = [[] for _ in machines]
    w_all: list[list[F64]] = [[] for _ in machines]
    q_all: list[list[F64]] = [[] for _ in machines]
    d_all: list[F64] = []
    j_s = 0
    zero = 0
    while t < duration:
        d_now = float(plant.demand.values_at(np.array([t + 1e-9]))[0])
        for _ in range(4 * len(machines) + 4):
            q0s = sum(m.coeffs()[0] for m in machines)
            q1s = sum(m.coeffs()[1] for m in machines)
            sgn = q0s + q1s * p1 - d_now - k1 * p1 - G * (p1 - p2)
            if not any([m.transition(p1, t, sgn) for m in machines]):
                break
        else:  # pragma: no cover
            raise ConvergenceError(f"controls do not settle at t = {t:g} s", param="compressor")
        coeffs = [m.coeffs() for m in machines]
        q0s = sum(c[0] for c in coeffs)
        q1s = sum(c[1] for c in coeffs)
        lo, hi, t_timer = p_floor, math.inf, math.inf
        for m in machines:
            a_, b_, c_ = m.thresholds(t)
            lo, hi, t_timer = max(lo, a_), min(hi, b_), min(t_timer, c_)
        if q1s not in cache:
            A = np.array([[-c1 * (k1 + G - q1s), c1 * G], [c2 * G, -c2 * (G + k2)]])
            cache[q1s] = _modes(A)
        lam, S, Si = cache[q1s]
        hmax = 0.25 / max(float(np.max(-lam)), 1e-12)
        t_end = min(t + span, t_timer, duration)
        tb = np.union1d(plant.demand.boundaries(t, t_end), sec.demand.boundaries(t, t_end))
        grid = np.concatenate(([t], tb, [t_end]))
        h0 = np.diff(grid)
        nsub = np.maximum(np.ceil(h0 / hmax).astype(np.int64), 1)
        if nsub.sum() > 2_000_000:  # keep a chunk's arrays bounded
            t_end = min(t_end, t + 2_000_000 * hmax * 0.5)
            tb = np.union1d(plant.demand.boundaries(t, t_end), sec.demand.boundaries(t, t_end))
            grid = np.concatenate(([t], tb, [t_end]))
            h0 = np.diff(grid)
            nsub = np.maximum(np.ceil(h0 / hmax).astype(np.int64), 1)
        h = np.repeat(h0 / nsub, nsub)
        g = np.concatenate(([t], t + np.cumsum(h)))
        g[-1] = t_end
        mid = g[:-1] + 0.5 * h
        d1 = plant.demand.values_at(mid)
        d2 = sec.demand.values_at(mid)
        b1 = c1 * (q0s - d1)
        b2 = -c2 * d2
        gm = Si @ np.vstack((b1, b2))  # inputs of the modes
        y0 = Si @ np.array([p1, p2])
        Y = np.vstack([_scan(float(y0[i]), float(-lam[i]), h, gm[i]) for i in range(2)])
        X = S @ Y
        P1, P2 = X[0], X[1]
        hit = (P1[1:] >= hi) | (P1[1:] <= lo)
        event = False
        if hit.any():
            k = int(np.argmax(hit))
            thr = hi if P1[k + 1] >= hi else lo

            def p_at(tau: float, k: int = k, lam: F64 = lam, Y: F64 = Y, gm: F64 = gm,
                     S: F64 = S) -> tuple[float, float]:
                yy = []
                for i in range(2):
                    x_ = -lam[i] * tau
                    phi = 1.0 - 0.5 * x_ if abs(x_) < 1e-9 else -math.expm1(-x_) / x_
                    yy.append(Y[i, k] * math.exp(-x_) + gm[i, k] * tau * phi)
                v = S @ np.array(yy)
                return float(v[0]), float(v[1])

            a_, b_ = 0.0, float(h[k])
            s0 = P1[k] - thr
            for _ in range(60):
                mdl = 0.5 * (a_ + b_)
                if (p_at(mdl)[0] - thr) * s0 > 0:
                    a_ = mdl
                else:
                    b_ = mdl
            tau = b_
            n = k + 1
            h = h[:n].copy()
            h[-1] = tau
            g = g[: n + 1].copy()
            g[-1] = g[k] + tau
            _, q2e = p_at(tau)
            P1 = np.append(P1[:n], thr)
            P2 = np.append(P2[:n], q2e)
            Y = np.column_stack((Y[:, :n], Si @ np.array([thr, q2e])))
            gm, d1, d2 = gm[:, :n], d1[:n], d2[:n]
            t_new, p1_new, p2_new = float(g[-1]), float(thr), float(q2e)
            event = True
        else:
            t_new, p1_new, p2_new = float(t_end), float(P1[-1]), float(P2[-1])
            event = t_new == t_timer
        if float(np.min(P2)) < p_floor:
            raise ModelRangeError(
                f"the secondary receiver empties at t ≈ {t_new:g} s: its demand exceeds what the "
                "pipe can pass; enlarge the pipe (secondary.pressure_drop) or the secondary receiver",
                param="secondary")
        Iy = np.array([float(np.sum(_int_p(Y[i, :-1], h, gm[i], float(-lam[i])))) for i in range(2)])
        Ip1, Ip2 = (float(v) for v in S @ Iy)
        T_c = t_new - t
        int_p1 += Ip1
        int_p2 += Ip2
        dem_kg += float(np.dot(d1 + d2, h))
        p_min, p_max = min(p_min, float(np.min(P1))), max(p_max, float(np.max(P1)))
        p2_min = min(p2_min, float(np.min(P2)))
        if p_req > 0:  # end use = secondary receiver; linear between sub-steps (<= tau/4)
            a, b = P2[:-1], P2[1:]
            both = (a < p_req) & (b < p_req)
            cross = (a < p_req) != (b < p_req)
            frac = np.where(cross, (p_req - a) / np.where(b != a, b - a, 1.0), 0.0)
            below += float(np.sum(h[both])) + float(np.sum(np.where(cross & (a < p_req), frac * h, 0.0)))
            below += float(np.sum(np.where(cross & (a >= p_req), (1 - frac) * h, 0.0)))
        for m, (q0, q1, w0, w1) in zip(machines, coeffs, strict=True):
            m.E_J += w0 * T_c + w1 * Ip1
            m.m_kg += q0 * T_c + q1 * Ip1
            m.t_state[m.state] += T_c
        # samples at j * output_step in [t, t_new)
        j1 = math.floor(t_new / output_step)
        if j1 * output_step >= t_new:
            j1 -= 1
        if j1 >= j_s:
            ts = np.arange(j_s, j1 + 1, dtype=float) * output_step
            j_s = j1 + 1
            idx = np.clip(np.searchsorted(g, ts, side="right") - 1, 0, h.size - 1)
            tau_s = ts - g[idx]
            ys = np.vstack([Y[i, idx] * np.exp(lam[i] * tau_s) + gm[i, idx] * tau_s * _phi(-lam[i] * tau_s)
                            for i in range(2)])
            xs = S @ ys
            ts_all.append(ts)
            p1_all.append(xs[0])
            p2_all.append(xs[1])
            d_all.append(d1[idx] + d2[idx])
            for i, (m, (q0, q1, w0, w1)) in enumerate(zip(machines, coeffs, strict=True)):
                pp = p1_all[-1]
                st_all[i].append(np.full(ts.size, float(m.state)))
                q_all[i].append(q0 + q1 * pp)
                w_all[i].append(w0 + w1 * pp)
        if event:
            n_events += 1
            span = max(3.0 * (t_new - t), 10.0)
            zero = zero + 1 if t_new == t else 0
            if zero > 1000:  # pragma: no cover
                raise ConvergenceError(f"events do not advance at t = {t:g} s", param="compressor")
        else:
            span *= 2.0
        t, p1, p2 = t_new, p1_new, p2_new
    for m in machines:
        m.finish(duration)
        m.E_J += m.blow_extra_J
    if j_s * output_step <= duration * (1 + 1e-12):  # final sample at t = duration
        ts_all.append(np.array([duration]))
        p1_all.append(np.array([p1]))
        p2_all.append(np.array([p2]))
        d_all.append(plant.demand.values_at(np.array([duration - 1e-9]))
                     + sec.demand.values_at(np.array([duration - 1e-9])))
        for i, m in enumerate(machines):
            q0, q1, w0, w1 = m.coeffs()
            st_all[i].append(np.array([float(m.state)]))
            q_all[i].append(np.array([q0 + q1 * p1]))
            w_all[i].append(np.array([w0 + w1 * p1]))

    def cat(x: list[F64]) -> F64:
        return np.concatenate(x) if x else np.empty(0)

    samples: dict[str, Any] = {
        "time_s": cat(ts_all), "p_Pa": cat(p1_all), "p2_Pa": cat(p2_all), "demand_kg_s": cat(d_all),
        "state": [cat(x) for x in st_all], "qm_kg_s": [cat(x) for x in q_all],
        "P_W": [cat(x) for x in w_all],
    }
    return NetworkRun(duration=duration, p_end=p1, p_min=p_min, p_max=p_max, p_enduse_min=p2_min,
                      int_p=int_p1, demand_kg=dem_kg, leak_kg=k1 * int_p1 + k2 * int_p2,
                      unserved_kg=0.0, starved_s=0.0, below_s=below, n_events=n_events,
                      machines=machines, samples=samples, p2_end=p2, p2_min=p2_min,
                      int_p2=int_p2, pipe_kg=G * (int_p1 - int_p2))
