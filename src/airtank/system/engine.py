"""Event-to-event analytic integration of a compressed-air plant with one receiver.

Model (isothermal lumped receiver, stated): the air in the receiver, the pipes and the
dryers is one volume ``V`` at the constant temperature ``T``; its pressure obeys the
mass balance (review eq. 6 at constant T)

.. math:: \\frac{V}{R T} \\frac{dp}{dt} = \\sum_i q_i(p) - d(t) - k_L p

with the compressors' delivery ``q_i = q_{0,i} + q_{1,i} p`` (constant for load/unload,
affine in a modulation band), the demand ``d(t)`` piecewise constant over the steps of
its profile and the leak ``k_L p`` (choked orifices).  Between two control events the
equation is linear with constant coefficients on each demand step,
``dp/dt = alpha_k - beta p``, so over a step of length ``h``

.. math:: p_{k+1} = p_k e^{-\\beta h} + \\alpha_k h \\, \\varphi(\\beta h), \\qquad
          \\varphi(x) = \\frac{1 - e^{-x}}{x},

which is evaluated for thousands of steps at once (an affine recurrence: a linear filter
on uniform steps, a cumulative product otherwise).  A switching pressure ``p_s`` reached
inside a step is found in closed form,

.. math:: \\tau = \\frac{p_s - p_k}{\\alpha_k - \\beta p_k} \\,
          \\frac{-\\ln(1 - r)}{r}, \\qquad r = \\frac{\\beta (p_s - p_k)}{\\alpha_k - \\beta p_k},

timers (run-on, minimum load time, start lock-out, run-up) end a chunk at a known time,
and integrals of pressure (energy of modulated machines, leak mass) are closed forms too.
No time stepping is involved: the cost is proportional to the number of demand steps
(vectorised) plus the number of control events (a Python loop).

If the compressors cannot hold the pressure above atmospheric the receiver is *starved*:
its pressure stays at ``p_floor`` and the part of the demand that cannot be served is
booked as ``unserved`` (the result reports it instead of a wrong average).
"""

from __future__ import annotations

import bisect
import math
import time as _time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from airtank.errors import ConvergenceError, InputError

from .compressors import LOADED, STARTING, UNLOADED, Compressor, Machine
from .demand import Demand

F64 = NDArray[np.float64]
_INF = math.inf


@dataclass
class Plant:
    """A plant in SI units: receiver, compressors, demand, leaks, end-use requirement.

    Parameters
    ----------
    volume : float
        Receiver (plus pipe) volume [m³].
    temperature : float
        Receiver temperature, constant (isothermal model) [K].
    compressors : list of Compressor
    demand : Demand
        Total demand of the consumers [kg/s].
    leak_coefficient : float
        ``k_L`` in ``q_leak = k_L p`` [kg/(s Pa)].
    p0 : float
        Initial receiver pressure [Pa abs].
    p_atm : float
        Atmospheric pressure [Pa abs] (the floor of the receiver pressure).
    min_pressure : float
        End-use pressure requirement [Pa abs] (for ``time_below_min_s``).
    pipe_dp : float
        Pressure drop receiver -> end use at ``pipe_flow`` [Pa]; scales with the demand
        squared (turbulent, quasi-steady pipe).
    pipe_flow : float
        Demand at which ``pipe_dp`` is given [kg/s].
    R : float
        Gas constant [J/(kg K)].
    """

    volume: float
    temperature: float
    compressors: list[Compressor]
    demand: Demand
    leak_coefficient: float = 0.0
    p0: float = 0.0
    p_atm: float = 101325.0
    min_pressure: float = 0.0
    pipe_dp: float = 0.0
    pipe_flow: float = 1.0
    R: float = 287.05
    initial_states: list[int] = field(default_factory=list)
    #: a shared-band master sequencer (airtank.system.sequencer.SequencerSpec) or None
    sequencer: Any = None
    #: unregulated end uses: flow ``k_u p`` [kg/(s Pa)] (open blowing, unregulated tools:
    #: orifices choked like the leaks, so their flow follows the absolute pressure)
    unregulated_coefficient: float = 0.0


@dataclass
class RawRun:
    """What the integrator measured (SI); turned into a SystemResult by the workflow."""

    duration: float
    p_end: float
    p_min: float
    p_max: float
    p_enduse_min: float
    int_p: float
    demand_kg: float
    leak_kg: float
    unserved_kg: float
    starved_s: float
    below_s: float
    n_events: int
    machines: list[Machine]
    samples: dict[str, Any]
    unregulated_kg: float = 0.0


def _phi(x: F64) -> F64:
    """(1 - e^-x)/x, stable at 0."""
    small = np.abs(x) < 1e-6
    xs = np.where(small, 1.0, x)
    return np.where(small, 1.0 - 0.5 * x + x * x / 6.0, -np.expm1(-xs) / xs)


def _psi(x: F64) -> F64:
    """(x - 1 + e^-x)/x^2, stable at 0 (so that int_0^h p dt = p0 h + (a - b p0) h^2 psi)."""
    small = np.abs(x) < 1e-4
    xs = np.where(small, 1.0, x)
    return np.where(small, 0.5 - x / 6.0 + x * x / 24.0, (xs + np.expm1(-xs)) / (xs * xs))


def _phis(x: float) -> float:
    return 1.0 - 0.5 * x + x * x / 6.0 if abs(x) < 1e-6 else -math.expm1(-x) / x


def _cross_scalar(pk: float, h: float, alpha: float, beta: float, thr: float) -> float:
    """Scalar version of :func:`_cross_time`."""
    f0 = alpha - beta * pk
    if f0 == 0.0:
        return h
    lin = (thr - pk) / f0
    r = beta * lin
    if r >= 1.0:
        return h
    L = 1.0 + 0.5 * r if abs(r) < 1e-8 else -math.log1p(-r) / r
    return min(max(lin * L, 0.0), h)


def _scan(p0: float, beta: float, h: F64, alpha: F64, uniform: bool = False) -> F64:
    """Pressures at the ends of the steps of an affine recurrence (length len(h)+1)."""
    n = h.size
    if uniform and n > 8:
        hp = np.empty(n)
        hp[1:-1] = h[1] * _phis(beta * h[1])
        hp[0] = h[0] * _phis(beta * h[0])
        hp[-1] = h[-1] * _phis(beta * h[-1])
        inc = alpha * hp
    else:
        inc = alpha * h * _phi(beta * h)
    out = np.empty(n + 1)
    out[0] = p0
    if beta == 0.0:
        np.cumsum(inc, out=out[1:])
        out[1:] += p0
        return out
    x = beta * h
    if n > 8 and (uniform or np.ptp(h[1:-1]) == 0.0) and beta * (h[1] * n) > 240.0:
        from scipy.signal import lfilter

        a0 = math.exp(-x[0])
        p1 = a0 * p0 + inc[0]
        ai = math.exp(-x[1])
        y, _ = lfilter([1.0], [1.0, -ai], inc[1:-1], zi=[ai * p1])
        out[1] = p1
        out[2:-1] = y
        out[-1] = math.exp(-x[-1]) * out[-2] + inc[-1]
        return out
    # irregular steps: p_n = A_n (p0 + sum_j inc_j / A_{j+1}) in blocks with bounded growth
    E = np.cumsum(x)
    start, pk, e0 = 0, p0, 0.0
    while start < n:
        stop = int(np.searchsorted(E, e0 + 30.0, side="right"))
        if stop <= start + 1:
            out[start + 1] = math.exp(-x[start]) * pk + inc[start]
            start, pk, e0 = start + 1, out[start + 1], E[start]
            continue
        Eb = E[start:stop] - e0
        s = np.cumsum(inc[start:stop] * np.exp(Eb))
        out[start + 1: stop + 1] = np.exp(-Eb) * (pk + s)
        start, pk, e0 = stop, out[stop], E[stop - 1]
    return out


def _one_pole(x: F64, bh: float, out: F64) -> None:
    """``out[n] = w out[n-1] + x[n]`` from rest, ``w = e^-bh`` (a one-pole filter).

    In blocks of ``bh m <= 30``: ``out[s+j] = w^j (w out[s-1] + sum_{i<=j} x[s+i] w^-i)``,
    a cumulative sum with factors up to e^30 (the error is that of a cumulative sum: about
    1e-16 x the block length relative).  No SciPy import (``scipy.signal`` costs ~0.5 s).
    """
    n = x.size
    if bh <= 0.0:
        np.cumsum(x, out=out)
        return
    if bh * 64 > 30.0:  # short memory: the truncated sum of the last K inputs (w^K < 1e-17)
        w = math.exp(-bh)
        out[:] = x
        wk = 1.0
        for k in range(1, min(math.ceil(39.0 / bh), n)):
            wk *= w
            out[k:] += wk * x[:-k]
        return
    L = n if bh * n <= 30.0 else int(30.0 / bh)
    e = bh * np.arange(L, dtype=float)
    up, dn = np.exp(e), np.exp(-e)
    w = math.exp(-bh)
    carry = 0.0
    for s in range(0, n, L):
        m = min(L, n - s)
        blk = out[s: s + m]
        np.multiply(x[s: s + m], up[:m], out=blk)
        np.cumsum(blk, out=blk)
        blk += w * carry
        blk *= dn[:m]
        carry = float(blk[-1])


class _UniformScan:
    """Affine recurrence on uniform steps with cached growth factors.

    For steps of equal length ``h`` the pressures are
    ``p_j = w^-j (p_0 + sum_{i<j} inc_i w^(i+1))`` with ``w = e^(beta h)``; the powers are
    kept between chunks (beta changes only when a modulating machine changes segment),
    and a chunk is limited to ``beta h n <= 30`` so that the powers stay well scaled.
    """

    __slots__ = ("beta", "dn", "h", "hphi", "up")

    def __init__(self) -> None:
        self.beta = math.nan
        self.h = math.nan
        self.up = np.empty(0)
        self.dn = np.empty(0)
        self.hphi = 0.0

    def max_steps(self, beta: float, h: float) -> int:
        x = beta * h
        return 1 << 62 if x <= 0.0 else max(int(30.0 / x), 1)

    def __call__(self, p0: float, beta: float, grid: F64, alpha: F64) -> F64:
        h = grid[2] - grid[1]
        n = alpha.size
        if beta != self.beta or h != self.h or self.up.size < n:
            m = max(n, 2 * self.up.size if (beta == self.beta and h == self.h) else n, 64)
            m = min(m, self.max_steps(beta, h) + 2)
            e = beta * h * np.arange(1, m + 1, dtype=float)
            self.up, self.dn = np.exp(e), np.exp(-e)
            self.beta, self.h = beta, h
            self.hphi = h * _phis(beta * h)
        out = np.empty(n + 1)
        out[0] = p0
        h0 = grid[1] - grid[0]
        p1 = p0 * math.exp(-beta * h0) + alpha[0] * h0 * _phis(beta * h0)
        out[1] = p1
        inc = alpha[1:] * self.hphi
        m = n - 1
        out[2:] = self.dn[:m] * (p1 + np.cumsum(inc * self.up[:m]))
        # last step may be shorter: redo it exactly
        hl = grid[-1] - grid[-2]
        if hl != h and n >= 2:
            out[-1] = out[-2] * math.exp(-beta * hl) + alpha[-1] * hl * _phis(beta * hl)
        return out


def _int_p(pk: F64, h: F64, alpha: F64, beta: float) -> F64:
    """Integral of p over each step [Pa s]."""
    return pk * h + (alpha - beta * pk) * h * h * _psi(beta * h)


def _time_below(pa: F64, pb: F64, h: F64, alpha: F64, beta: float, thr: F64) -> float:
    """Time spent with p < thr inside steps whose end pressures are pa, pb (monotone)."""
    below_a, below_b = pa < thr, pb < thr
    total = float(np.sum(h[below_a & below_b]))
    cross = below_a != below_b
    if np.any(cross):
        tau = _cross_time(pa[cross], h[cross], alpha[cross], beta, thr[cross])
        total += float(np.sum(np.where(below_a[cross], tau, h[cross] - tau)))
    return total


def _cross_time(pk: F64 | float, h: F64 | float, alpha: F64 | float, beta: float,
                thr: F64 | float) -> Any:
    """Time from p_k to reach thr inside a step (closed form), clipped to [0, h]."""
    f0 = np.asarray(alpha - beta * np.asarray(pk), dtype=float)
    dp = np.asarray(thr - np.asarray(pk), dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        lin = np.where(f0 != 0.0, dp / np.where(f0 != 0.0, f0, 1.0), np.asarray(h, dtype=float))
        r = beta * lin
        small = np.abs(r) < 1e-8
        rr = np.where(small | (r >= 1.0), 0.5, r)
        L = np.where(small, 1.0 + 0.5 * r, -np.log1p(-rr) / rr)
    tau = np.where(r >= 1.0, h, lin * L)
    return np.clip(tau, 0.0, h)


class _Samples:
    def __init__(self, step: float, n_machines: int) -> None:
        self.step = step
        self.j = 0
        self.t: list[F64] = []
        self.p: list[F64] = []
        self.d: list[F64] = []
        self.states: list[list[F64]] = [[] for _ in range(n_machines)]
        self.flow: list[list[F64]] = [[] for _ in range(n_machines)]
        self.power: list[list[F64]] = [[] for _ in range(n_machines)]

    def take(self, t0: float, grid: F64, pk: F64, alpha: F64, beta: float, t_stop: float,
             d: F64, machines: list[Machine], coeffs: list[tuple[float, float, float, float]],
             inclusive: bool = False) -> None:
        """Record samples at j*step within [t0, t_stop) (or ] if inclusive)."""
        j0 = self.j
        j1 = math.floor(t_stop / self.step)
        if not inclusive and j1 * self.step >= t_stop:
            j1 -= 1
        if j1 < j0:
            return
        ts = np.arange(j0, j1 + 1, dtype=float) * self.step
        self.j = j1 + 1
        k = np.clip(np.searchsorted(grid, ts, side="right") - 1, 0, pk.size - 1)
        tau = ts - grid[k]
        ps = pk[k] + (alpha[k] - beta * pk[k]) * tau * _phi(beta * tau)
        self.t.append(ts)
        self.p.append(ps)
        self.d.append(d[k])
        for i, (m, (q0, q1, w0, w1)) in enumerate(zip(machines, coeffs, strict=True)):
            self.states[i].append(np.full(ts.size, float(m.state)))
            self.flow[i].append(q0 + q1 * ps)
            w = w0 + w1 * ps
            if m.state == UNLOADED and m.c.blowdown_time > 0:
                ramp = np.clip(1.0 - (ts - m.t_unl) / m.c.blowdown_time, 0.0, 1.0)
                w = w + (m.p_at_unload_W - m.c.power_unloaded) * ramp
            self.power[i].append(w)

    def arrays(self) -> dict[str, Any]:
        def cat(x: list[F64]) -> F64:
            return np.concatenate(x) if x else np.empty(0)

        return {
            "time_s": cat(self.t),
            "p_Pa": cat(self.p),
            "demand_kg_s": cat(self.d),
            "state": [cat(s) for s in self.states],
            "qm_kg_s": [cat(s) for s in self.flow],
            "P_W": [cat(s) for s in self.power],
        }


class _FastGrid:
    """Whole-run precomputation for a demand on a uniform grid (the 1 s year case).

    With only constant-flow compressor states the decay rate ``beta = R T k_L / V`` is the
    same in every control state, so the pressure is the sum of the response to the demand
    alone, ``y`` (one linear filter over the whole run), and a state-dependent part
    ``z_n = z_m w^k + alpha_0 k h phi(beta k h)`` (``k = n - m``, ``w = e^(-beta h)``; the
    closed form ``B + (z_m - B) w^k`` with ``B = alpha_0 / beta`` written without ``B``,
    which loses all digits for a tiny leak) that restarts at each event:
    ``p_n = y_n + z_n``.  A chunk then costs a few array
    operations; the demand mass comes from a prefix sum.
    """

    def __init__(self, grid_src: tuple[float, F64, bool], duration: float, cst: float,
                 beta: float) -> None:
        h, fl, repeat = grid_src
        N = max(math.ceil(duration / h - 1e-9), 1) + 1
        if repeat:
            d = np.resize(fl, N)
        else:
            d = np.concatenate((fl, np.full(max(N - fl.size, 0), fl[-1])))[:N]
        self.h, self.N, self.d, self.beta, self.cst = h, N, d, beta, cst
        self.w = math.exp(-beta * h)
        self.hphi = h * _phis(beta * h)
        x = -cst * self.hphi * d
        y = np.empty(N + 1)
        y[0] = 0.0
        _one_pole(x, beta * h, y[1:])
        self.y = y
        self.Dc = np.concatenate(([0.0], np.cumsum(d * h)))
        self.wpow = np.empty(0)
        self.ramp = np.empty(0)

    def y_at(self, t: F64) -> F64:
        """Zero-state demand response y at arbitrary times [Pa]."""
        h = self.h
        k = np.minimum((t // h).astype(np.int64), self.N - 1)
        tau = t - k * h
        x = self.beta * tau
        return self.y[k] * np.exp(-x) - self.cst * self.d[k] * tau * _phi(x)

    def y_scalar(self, t: float) -> float:
        h = self.h
        k = min(int(t // h), self.N - 1)
        tau = t - k * h
        x = self.beta * tau
        return float(self.y[k]) * math.exp(-x) - self.cst * float(self.d[k]) * tau * _phis(x)

    def _pow(self, K: int) -> F64:
        if self.wpow.size < K:
            n = max(K, 2 * self.wpow.size, 1024)
            k = np.arange(n, dtype=float)
            x = self.beta * self.h * k
            self.wpow = np.exp(-x)
            self.ramp = k * self.h * _phi(x)  # (1 - w^k) / beta, stable as beta -> 0
        return self.wpow[:K]

    def demand_mass(self, t0: float, t1: float) -> float:
        h = self.h

        def D(x: float) -> float:
            k = min(int(x // h), self.N - 1)
            return float(self.Dc[k]) + float(self.d[k]) * (x - k * h)

        return D(t1) - D(t0)

    def chunk(self, t: float, p: float, t_end: float, a0: float, lo: float,
              hi: float) -> tuple[float, float, bool, float, float, float, float,
                                  Callable[[], tuple[F64, F64, F64, F64]]]:
        """Advance from (t, p) to the first crossing of lo/hi or to t_end.

        Returns t_new, p_new, event, p_min, p_max, int_p, demand mass and a builder of the step arrays
        (grid, p at step starts, demand, alpha) for the rarely needed detail work.
        """
        h, d, beta, cst = self.h, self.d, self.beta, self.cst
        i = int(t // h)
        if (i + 1) * h <= t:
            i += 1
        tb1 = min((i + 1) * h, t_end)
        tau1 = tb1 - t
        al = a0 - cst * float(d[i])
        p1 = p * math.exp(-beta * tau1) + al * tau1 * _phis(beta * tau1)
        blk: F64 | None = None
        m = i + 1
        if p1 >= hi or p1 <= lo:
            thr = hi if p1 >= hi else lo
            tau = _cross_scalar(p, tau1, al, beta, thr)
            t_new, p_new, event, q_end = t + tau, thr, True, -1
        elif tb1 >= t_end:
            t_new, p_new, event, q_end = t_end, p1, False, -1
        else:
            j_end = int(t_end // h)
            if j_end * h > t_end:
                j_end -= 1
            K = j_end - m + 1
            y = self.y
            # z_n = z w^k + a0 (1 - w^k) / beta (no a0 / beta: it cancels for a tiny leak)
            blk = y[m: m + K] + ((p1 - y[m]) * self._pow(K) + a0 * self.ramp[:K])
            blk[0] = p1
            bmax = float(blk.max())
            bmin = float(blk.min())
            q = 0
            if bmax >= hi or bmin <= lo:
                if bmax >= hi:
                    hit = blk >= hi
                    if bmin <= lo:
                        hit |= blk <= lo
                else:
                    hit = blk <= lo
                q = int(np.argmax(hit))
            if q > 0:
                s = m + q - 1
                ps_ = float(blk[q - 1])
                thr = hi if blk[q] >= hi else lo
                al_s = a0 - cst * float(d[s])
                tau = _cross_scalar(ps_, h, al_s, beta, thr)
                t_new, p_new, event, q_end = s * h + tau, thr, True, q - 1
            else:
                pe = float(blk[-1])
                tl = t_end - j_end * h
                q_end = K - 1
                if tl > 0.0:
                    al_e = a0 - cst * float(d[j_end])
                    p_e = pe * math.exp(-beta * tl) + al_e * tl * _phis(beta * tl)
                    if p_e >= hi or p_e <= lo:
                        thr = hi if p_e >= hi else lo
                        tau = _cross_scalar(pe, tl, al_e, beta, thr)
                        t_new, p_new, event = j_end * h + tau, thr, True
                    else:
                        t_new, p_new, event = t_end, p_e, False
                else:
                    t_new, p_new, event = t_end, pe, False

        if blk is not None and q_end >= 0:
            used = blk[: q_end + 1]
            pmin = min(float(used.min()), p, p_new)
            pmax = max(float(used.max()), p, p_new)
        else:
            used = None
            pmin, pmax = min(p, p_new), max(p, p_new)
        T_c = t_new - t
        Dm = self.demand_mass(t, t_new)

        def build() -> tuple[F64, F64, F64, F64]:
            if used is None:
                grid = np.array([t, t_new])
                pk = np.array([p])
                k0 = np.array([i])
            else:
                nb = used.size
                grid = np.empty(nb + 2)
                grid[0] = t
                grid[1:-1] = (m + np.arange(nb)) * h
                grid[-1] = t_new
                pk = np.empty(nb + 1)
                pk[0] = p
                pk[1:] = used
                k0 = np.arange(i, i + nb + 1)
                if grid[-1] <= grid[-2]:  # the event sits on the last boundary
                    grid, pk, k0 = grid[:-1], pk[:-1], k0[:-1]
                    grid[-1] = t_new
            dd = d[np.minimum(k0, self.N - 1)]
            return grid, pk, dd, a0 - cst * dd

        if beta * T_c > 1e-6:
            Ip = (a0 * T_c - cst * Dm - (p_new - p)) / beta
        else:
            grid, pk, _dd, alpha = build()
            Ip = float(np.sum(_int_p(pk, np.diff(grid), alpha, beta)))
        return t_new, p_new, event, pmin, pmax, Ip, Dm, build


class _LazySamples:
    """Sample records of fast-path chunks, evaluated in one vectorised pass at flush."""

    def __init__(self, fg: _FastGrid, nm: int) -> None:
        self.fg = fg
        self.nm = nm
        self._clear()

    def _clear(self) -> None:
        self.t0: list[float] = []
        self.z0: list[float] = []
        self.a0: list[float] = []
        self.j0: list[int] = []
        self.j1: list[int] = []
        self.mach: list[list[tuple[float, float, float, float, float, float]]] = [[] for _ in range(self.nm)]

    def add(self, samples: _Samples, t: float, p: float, t_new: float, a0: float,
            machines: list[Machine], coeffs: list[tuple[float, float, float, float]]) -> None:
        step = samples.step
        j0 = samples.j
        j1 = math.floor(t_new / step)
        if j1 * step >= t_new:
            j1 -= 1
        if j1 < j0:
            return
        samples.j = j1 + 1
        self.t0.append(t)
        self.z0.append(p - self.fg.y_scalar(t))
        self.a0.append(a0)
        self.j0.append(j0)
        self.j1.append(j1)
        for i, (m, (q0, _q1, w0, _w1)) in enumerate(zip(machines, coeffs, strict=True)):
            bd = m.c.blowdown_time
            dP = m.p_at_unload_W - m.c.power_unloaded if (m.state == UNLOADED and bd > 0) else 0.0
            self.mach[i].append((float(m.state), q0, w0, m.t_unl, dP, bd if bd > 0 else 1.0))

    def flush(self, samples: _Samples) -> None:
        if not self.t0:
            return
        j0 = np.asarray(self.j0)
        cnt = np.asarray(self.j1) - j0 + 1
        R = j0.size
        rec = np.repeat(np.arange(R), cnt)
        starts = np.cumsum(cnt) - cnt
        jj = j0[rec] + (np.arange(int(cnt.sum())) - starts[rec])
        ts = jj.astype(float) * samples.step
        fg = self.fg
        dt = ts - np.asarray(self.t0)[rec]
        a0 = np.asarray(self.a0)[rec]
        z0 = np.asarray(self.z0)[rec]
        z = z0 + (a0 - fg.beta * z0) * dt * _phi(fg.beta * dt)
        ps = fg.y_at(ts) + z
        k = np.minimum((ts // fg.h).astype(np.int64), fg.N - 1)
        samples.t.append(ts)
        samples.p.append(ps)
        samples.d.append(fg.d[k])
        for i in range(self.nm):
            arr = np.asarray(self.mach[i])[rec]
            samples.states[i].append(arr[:, 0])
            samples.flow[i].append(arr[:, 1])
            ramp = np.clip(1.0 - (ts - arr[:, 3]) / arr[:, 5], 0.0, 1.0)
            samples.power[i].append(arr[:, 2] + arr[:, 4] * ramp)
        self._clear()


def _snapshot(machines: list[Machine], acc: tuple[float, ...]) -> tuple[float, ...]:
    """Run totals ``acc`` then, per machine, everything that a repeated span adds to."""
    out = list(acc)
    for m in machines:
        out += [m.E_J, m.m_kg, m.blow_extra_J, *m.t_state, float(m.loads), float(m.starts),
                float(len(m.load_times))]
    return tuple(out)


_NACC = 5  #: run totals in a snapshot: t, int_p, demand_kg, below_s, n_events


def _repeat_span(machines: list[Machine], n: int, P: float, s0: tuple[float, ...],
                 s1: tuple[float, ...]) -> tuple[float, ...]:
    """Add ``n`` more copies of the span between snapshots s0 and s1 (length P [s]) to the
    machines (totals, counts, load instants, timers); return the run totals' increments."""
    inc = tuple(b - a for a, b in zip(s0[:_NACC], s1[:_NACC], strict=True))
    shift = n * P
    for i, m in enumerate(machines):
        o = _NACC + 10 * i
        d = [s1[o + j] - s0[o + j] for j in range(10)]
        m.E_J += n * d[0]
        m.m_kg += n * d[1]
        m.blow_extra_J += n * d[2]
        for s in range(4):
            m.t_state[s] += n * d[3 + s]
        m.loads += n * round(d[7])
        m.starts += n * round(d[8])
        lt0, lt1 = round(s0[o + 9]), round(s1[o + 9])
        if lt1 > lt0:
            base = np.asarray(m.load_times[lt0:lt1])
            reps = (base[None, :] + P * np.arange(1, n + 1)[:, None]).ravel()
            m.load_times.extend(reps.tolist())
        for name in ("t_loaded", "t_unl", "t_last_start", "t_timer"):
            v = getattr(m, name)
            if math.isfinite(v) and v > -1e299:
                setattr(m, name, v + shift)
    return inc


def _signature(machines: list[Machine], caps: list[tuple[float, float, float]],
               t: float) -> tuple[tuple[Any, ...], list[float]]:
    """State of the controls at t: discrete states, and the times since the instants the
    timers count from, capped where the timer no longer matters [s]."""
    disc: list[Any] = []
    rel: list[float] = []
    for m, (c_load, c_unl, c_start) in zip(machines, caps, strict=True):
        disc.append(m.state)
        disc.append(m.seg)
        rel.append(min(t - m.t_loaded, c_load) if m.state == LOADED else 0.0)
        rel.append(min(t - m.t_unl, c_unl) if m.state == UNLOADED else 0.0)
        rel.append(min(t - m.t_last_start, c_start))
        rel.append(m.t_timer - t if m.state == STARTING else 0.0)
    return tuple(disc), rel


def _timer_caps(machines: list[Machine]) -> list[tuple[float, float, float]]:
    caps = []
    for m in machines:
        c = m.c
        ro = c.run_on_time if math.isfinite(c.run_on_time) else 0.0
        caps.append((c.min_load_time, max(ro, c.blowdown_time), m.min_start_interval))
    return caps


_TOL_S = 1e-6  #: relative times equal to this [s] (their rounding at t ~ 3e7 s is ~1e-8 s)


class _Periods:
    """Whole periods of a periodic demand (a weekly schedule), skipped once they repeat.

    The demand repeats with period ``T_d``; if the state of the controls after the first
    pressure event of a period (its phase in the period, the switching pressure, the
    discrete states, the relative timer times) equals the one of the period before, the
    whole trajectory repeats with period ``T_d`` to the end of the run: every total grows
    by the previous period's increment per period, and the samples of the skipped periods
    are those of the reference period (from the chunk records kept for it).
    """

    def __init__(self, fg: _FastGrid, period: float, machines: list[Machine],
                 duration: float) -> None:
        self.fg = fg
        self.T = period
        self.machines = machines
        self.duration = duration
        self.caps = _timer_caps(machines)
        self.next_b = period
        self.ref: tuple[float, tuple[Any, ...], list[float], tuple[float, ...]] | None = None
        self.rec: list[tuple[float, float, float, tuple[tuple[float, ...], ...]]] = []
        self.rec_arr: list[tuple[F64, F64, F64, list[F64]]] = []

    def invalidate(self) -> None:
        self.ref = None
        self.rec.clear()
        self.rec_arr.clear()

    def record_chunk(self, t: float, p: float, a0: float) -> None:
        if self.ref is None:
            return
        self.rec.append((t, p - self.fg.y_scalar(t), a0, _chunk_info(self.machines)))

    def record_cycles(self, chunks: list[tuple[float, float, float, tuple[tuple[float, ...], ...]]],
                      n: int, P: float) -> None:
        """The chunks of n skipped copies of a cycle (records of the cycle: t, p, a0, info)."""
        if self.ref is None or not chunks:
            return
        self._pack()
        sh = (P * np.arange(1, n + 1))[:, None]
        t0 = (np.array([c[0] for c in chunks])[None, :] + sh).ravel()
        p0 = np.tile(np.array([c[1] for c in chunks]), n)
        a0 = np.tile(np.array([c[2] for c in chunks]), n)
        info = [np.tile(np.array([c[3][i] for c in chunks]), (n, 1)) for i in range(len(self.machines))]
        for x in info:  # t_unl of the copies
            x[:, 3] += np.repeat(P * np.arange(1, n + 1), len(chunks))
        self.rec_arr.append((t0, p0 - self.fg.y_at(t0), a0, info))

    def _pack(self) -> None:
        if self.rec:
            r = self.rec
            info = [np.array([c[3][i] for c in r]) for i in range(len(self.machines))]
            self.rec_arr.append((np.array([c[0] for c in r]), np.array([c[1] for c in r]),
                                 np.array([c[2] for c in r]), info))
            self.rec = []

    def at_event(self, t: float, p: float, acc: tuple[float, ...]) -> tuple[int, tuple[float, ...]] | None:
        """At a pressure event after the controls settled; returns (periods skipped,
        increments of the run totals per period) after applying the skip, or None."""
        if t < self.next_b:
            return None
        k = math.floor(t / self.T)
        self.next_b = (k + 1) * self.T
        disc, rel = _signature(self.machines, self.caps, t)
        phase = t - k * self.T
        snap = _snapshot(self.machines, acc)
        ref = self.ref
        if (ref is not None and ref[1] == (p, *disc) and abs(ref[0] - phase) <= _TOL_S
                and all(abs(a - b) <= _TOL_S for a, b in zip(rel, ref[2], strict=True))
                and math.isclose(t - ref[3][0], self.T, rel_tol=0.0, abs_tol=2 * _TOL_S)):
            n = math.floor((self.duration - t) / self.T) - 1
            if n >= 1:
                self._pack()
                self._t_ref = ref[3][0]
                return n, _repeat_span(self.machines, n, self.T, ref[3], snap)
        self.invalidate()
        self.ref = (phase, (p, *disc), rel, snap)
        return None

    def samples(self, samples: _Samples, t_j: float, n: int) -> None:
        """Samples of the skipped span [t_j, t_j + n T_d) from the reference period."""
        step = samples.step
        t_end = t_j + n * self.T
        j0 = samples.j
        j1 = math.floor(t_end / step)
        if j1 * step >= t_end:
            j1 -= 1
        if j1 < j0:
            return
        samples.j = j1 + 1
        fg = self.fg
        ts = np.arange(j0, j1 + 1, dtype=float) * step
        per = self.T / step
        if per == round(per) and self._copy(samples, j0, j1, round(per)):
            return
        tr = self._t_ref + np.mod(ts - t_j, self.T)
        t0 = np.concatenate([r[0] for r in self.rec_arr])
        order = np.argsort(t0, kind="stable")
        t0 = t0[order]
        z0 = np.concatenate([r[1] for r in self.rec_arr])[order]
        a0 = np.concatenate([r[2] for r in self.rec_arr])[order]
        k = np.clip(np.searchsorted(t0, tr, side="right") - 1, 0, t0.size - 1)
        dt = tr - t0[k]
        z = z0[k] + (a0[k] - fg.beta * z0[k]) * dt * _phi(fg.beta * dt)
        samples.t.append(ts)
        samples.p.append(fg.y_at(tr) + z)
        samples.d.append(fg.d[np.minimum((tr // fg.h).astype(np.int64), fg.N - 1)])
        for i in range(len(self.machines)):
            arr = np.concatenate([r[3][i] for r in self.rec_arr])[order][k]
            samples.states[i].append(arr[:, 0])
            samples.flow[i].append(arr[:, 1])
            ramp = np.clip(1.0 - (tr - arr[:, 3]) / arr[:, 5], 0.0, 1.0)
            samples.power[i].append(arr[:, 2] + arr[:, 4] * ramp)
        self.invalidate()


    @staticmethod
    def _copy(samples: _Samples, j0: int, j1: int, per: int) -> bool:
        """A whole number of samples per period: the skipped span's samples are the last
        period's, copied (the trajectory repeats with the period)."""
        tt = np.concatenate(samples.t) if samples.t else np.empty(0)
        if tt.size < per or tt[-per] != (j0 - per) * samples.step:
            return False
        take = tt.size - per + (np.arange(j1 - j0 + 1) % per)

        def extend(lst: list[F64]) -> None:
            a = np.concatenate(lst)
            lst[:] = [a, a[take]]

        samples.t[:] = [tt, np.arange(j0, j1 + 1, dtype=float) * samples.step]
        extend(samples.p)
        extend(samples.d)
        for group in (samples.states, samples.flow, samples.power):
            for lst in group:
                extend(lst)
        return True


def _chunk_info(machines: list[Machine]) -> tuple[tuple[float, ...], ...]:
    """Per machine (state, q0, P0, t_unl, blow-down power step, blow-down time) of a chunk."""
    info = []
    for m in machines:
        q0, _, w0, _ = m.coeffs()
        bd = m.c.blowdown_time
        dP = m.p_at_unload_W - m.c.power_unloaded if (m.state == UNLOADED and bd > 0) else 0.0
        info.append((float(m.state), q0, w0, m.t_unl, dP, bd if bd > 0 else 1.0))
    return tuple(info)


class _Cycles:
    """Exact periodic cycles of the controls, skipped in closed form.

    While the demand is constant and only constant-flow states run, the plant is an
    autonomous hybrid system whose state at a pressure-switching event is the switching
    pressure (exact: it is the threshold), the machines' discrete states and the times
    since their timer-relevant instants.  When the state after an event equals the state
    after an earlier event in the same constant-demand run, and no timer ended between
    the two, the trajectory repeats that cycle exactly until the demand steps: the engine
    adds whole cycles at once (each total grows by its increment over the cycle, load
    instants and samples are the cycle's, shifted) and steps the last cycle or two before
    the demand step as usual.  Relative times are compared to ``_TOL_S``.
    """

    _MAX_ENTRIES = 48

    def __init__(self, fg: _FastGrid, machines: list[Machine], duration: float) -> None:
        d = fg.d
        self.h = fg.h
        self.N = fg.N
        self.duration = duration
        # starts of the runs of equal demand (grid indices)
        self.chg = (np.flatnonzero(d[1:] != d[:-1]) + 1).tolist()
        self.machines = machines
        self.caps = _timer_caps(machines)
        self.run = -1
        self.entries: list[tuple[tuple[Any, ...], tuple[float, ...], list[float], int]] = []
        self.chunks: list[tuple[float, float, float, tuple[tuple[float, ...], ...]]] = []
        self.cycle_chunks: list[tuple[float, float, float, tuple[tuple[float, ...], ...]]] = []
        self._t_ref = 0.0

    @staticmethod
    def worth_it(fg: _FastGrid) -> bool:
        """Only demands with long constant runs (schedules, constants) repeat cycles."""
        if fg.N > 2_000_000:
            return False
        return int(np.count_nonzero(fg.d[1:] != fg.d[:-1])) <= 0.5 * fg.N

    def clear(self) -> None:
        self.entries.clear()
        self.chunks.clear()

    def _run_of(self, t: float) -> tuple[int, float]:
        i = min(int(t // self.h), self.N - 1)
        r = bisect.bisect_right(self.chg, i)
        end = self.chg[r] * self.h if r < len(self.chg) else math.inf
        return r, min(end, self.duration)

    def record_chunk(self, t: float, p: float, a0: float) -> None:
        if self.entries:
            self.chunks.append((t, p, a0, _chunk_info(self.machines)))

    def at_event(self, t: float, p: float, acc: tuple[float, ...]) -> tuple[int, float, tuple[float, ...]] | None:
        """Called after the controls settled at a pressure event (t, p); ``acc`` are the
        run totals (t, int_p, demand_kg, below_s, n_events).

        Returns (cycles skipped, period [s], increments of ``acc`` per cycle) after
        applying the skip to the machines, or None."""
        r, t_lim = self._run_of(t)
        if r != self.run:
            self.run = r
            self.clear()
        disc, rel = _signature(self.machines, self.caps, t)
        key = (p, *disc)
        snap = _snapshot(self.machines, acc)
        for k in range(len(self.entries) - 1, -1, -1):
            key_k, snap_k, rel_k, ci = self.entries[k]
            if key_k != key or any(abs(a - b) > _TOL_S for a, b in zip(rel, rel_k, strict=True)):
                continue
            P = t - snap_k[0]
            if not P > 0.0:
                continue
            n = math.floor((t_lim - t) / P) - 1
            if n < 1:
                return None
            inc = _repeat_span(self.machines, n, P, snap_k, snap)
            self.cycle_chunks = self.chunks[ci:]
            self._t_ref = snap_k[0]
            self.clear()
            return n, P, inc
        if len(self.entries) >= self._MAX_ENTRIES:
            self.clear()
        self.entries.append((key, snap, rel, len(self.chunks)))
        return None

    def samples(self, samples: _Samples, t_j: float, n: int, P: float, d_run: float,
                beta: float, cst: float) -> None:
        """Record the samples of the skipped span [t_j, t_j + n P) from the reference cycle."""
        step = samples.step
        t_end = t_j + n * P
        j0 = samples.j
        j1 = math.floor(t_end / step)
        if j1 * step >= t_end:
            j1 -= 1
        if j1 < j0:
            return
        samples.j = j1 + 1
        ts = np.arange(j0, j1 + 1, dtype=float) * step
        ch = self.cycle_chunks
        t0 = np.array([c[0] for c in ch])
        p0 = np.array([c[1] for c in ch])
        a0 = np.array([c[2] for c in ch])
        tr = self._t_ref + np.mod(ts - t_j, P)
        k = np.clip(np.searchsorted(t0, tr, side="right") - 1, 0, t0.size - 1)
        dt = tr - t0[k]
        al = a0[k] - cst * d_run
        ps = p0[k] + (al - beta * p0[k]) * dt * _phi(beta * dt)
        samples.t.append(ts)
        samples.p.append(ps)
        samples.d.append(np.full(ts.size, d_run))
        for i in range(len(self.machines)):
            arr = np.array([c[3][i] for c in ch])[k]
            samples.states[i].append(arr[:, 0])
            samples.flow[i].append(arr[:, 1])
            ramp = np.clip(1.0 - (tr - arr[:, 3]) / arr[:, 5], 0.0, 1.0)
            samples.power[i].append(arr[:, 2] + arr[:, 4] * ramp)


def uniform_grid_of(demand: Demand, duration: float) -> tuple[float, F64, bool] | None:
    """The demand as (step h [s], flows per step, repeat) on a uniform grid, if it is one.

    A uniform time series is one already; a schedule whose step starts and period are whole
    seconds becomes a grid of their greatest common divisor; a constant is a single step.
    Sums are supported with one varying part plus constants.
    """
    from .demand import ConstantDemand, ScheduleDemand, SeriesDemand, TotalDemand

    const = 0.0
    if isinstance(demand, TotalDemand):
        if len(demand._varying) > 1:
            return None
        const = demand._const
        if not demand._varying:
            return (max(min(duration, 3600.0), 1e-3), np.array([const]), True)
        demand = demand._varying[0]
    if isinstance(demand, ConstantDemand):
        return (max(min(duration, 3600.0), 1e-3), np.array([demand.flow + const]), True)
    if isinstance(demand, SeriesDemand):
        if not demand.uniform:
            return None
        fl = demand.flows
        n_need = math.ceil(duration / demand.dt) + 2
        if fl.size > n_need:  # a long series and a short run: use only what is needed
            fl = fl[:n_need]
        return (demand.dt, fl + const if const else fl, demand.repeat)
    if isinstance(demand, ScheduleDemand):
        vals = [*demand.starts.tolist(), demand.period]
        if any(v != round(v) for v in vals):
            return None
        g = 0
        for v in vals:
            g = math.gcd(g, round(v))
        if g <= 0:
            return None
        n = round(demand.period) // g
        tt = (np.arange(n) + 0.5) * g
        return (float(g), demand.values_at(tt) + const, True)
    return None


def run(plant: Plant, duration: float, output_step: float,
        progress: Callable[[float], None] | None = None, *, fast: bool = True,
        skip_cycles: bool = True) -> RawRun:
    """Integrate ``plant`` over ``[0, duration]`` event to event (see module docstring).

    ``fast`` uses the whole-run demand response on a uniform demand grid
    (:class:`_FastGrid`); ``skip_cycles`` adds exactly repeating control cycles at once
    while the demand is constant (:class:`_Cycles`).  Both change only the rounding of
    the results; ``False`` gives the plain event-by-event reference."""
    V, T, R = plant.volume, plant.temperature, plant.R
    cst = R * T / V  # Pa per kg
    k_unreg = plant.unregulated_coefficient
    kL = plant.leak_coefficient + k_unreg  # everything that flows out in proportion to p
    demand = plant.demand
    machines = [Machine(c) for c in plant.compressors]
    for m, s in zip(machines, plant.initial_states, strict=False):
        m.state = s
        if s == UNLOADED:
            m.t_unl = -1e300
        if s == LOADED:
            m.seg = m._seg_for(plant.p0, -1.0)
            if m.c.pi:  # starts the run at full speed; the PI path finds its mode
                assert m.c.setpoint is not None and m.c.proportional_band is not None
                m.seg, m.pi_u = 0, 1.0
                m.xi = 1.0 - (m.c.setpoint - plant.p0) / m.c.proportional_band
    if plant.sequencer is not None:
        from .sequencer import SharedBand

        by_name = {m.c.name: m for m in machines}
        SharedBand([by_name[n] for n in plant.sequencer.order], plant.sequencer)
    pis = [m for m in machines if m.c.pi]
    if len(pis) > 1:
        raise InputError(f"compressors {', '.join(m.c.name for m in pis)}: only one vsd may have a PI "
                         "controller (setpoint): it is the trim machine; give the others a band",
                         param="compressor.setpoint")
    pi_path = None
    if pis:
        from .pi import PIPath

        pi_path = PIPath(pis[0], R * T / V, kL)
    p_floor = plant.p_atm
    p_req = plant.min_pressure
    dp_pipe_coef = plant.pipe_dp / plant.pipe_flow**2 if plant.pipe_dp > 0 else 0.0
    samples = _Samples(output_step, len(machines))

    t, p = 0.0, float(plant.p0)
    p_min = p_max = p
    p_eu_min = math.inf
    int_p = demand_kg = unserved = starved_s = below_s = 0.0
    n_events = 0
    hint = demand.step_hint if math.isfinite(demand.step_hint) else 60.0
    span_max = max(3600.0, 2e5 * hint)
    span = min(max(60.0, 50.0 * hint), span_max)
    last_event_t = 0.0
    zero_steps = 0
    wall_next = _time.perf_counter() + 0.25

    def rates(tq: float) -> float:
        # demand just after tq (the step that starts at or contains tq)
        return float(demand.values_at(np.array([tq + 1e-9 * max(1.0, abs(tq))]))[0])

    fg: _FastGrid | None = None
    src = uniform_grid_of(demand, duration) if fast else None
    dp_pipe_max = 0.0
    if src is not None:
        fg = _FastGrid(src, duration, cst, cst * kL)
        dp_pipe_max = dp_pipe_coef * float(np.max(fg.d)) ** 2
    lazy = _LazySamples(fg, len(machines)) if fg is not None else None
    nm = len(machines)
    has_bps = any(m.c.breakpoints for m in machines)
    cyc = (_Cycles(fg, machines, duration)
           if fg is not None and skip_cycles and not has_bps and pi_path is None
           and plant.sequencer is None and _Cycles.worth_it(fg)
           else None)
    per: _Periods | None = None
    if cyc is not None and src is not None and src[2] and src[0] * src[1].size <= duration / 3.0:
        assert fg is not None
        per = _Periods(fg, src[0] * src[1].size, machines, duration)
    pending = False  # the last fast chunk ended at a pressure event: look for a cycle
    uscan = _UniformScan()
    varying = getattr(demand, "_varying", None)
    uniform_demand = bool(getattr(demand, "uniform", False)) or (
        varying is not None and len(varying) == 1 and bool(getattr(varying[0], "uniform", False)))
    prev_gap = 0.0
    while t < duration:
        # --- settle the controls at (t, p) ---
        d_now = rates(t) if (has_bps or p <= p_floor) else 0.0
        sgn = 0.0
        for _ in range(4 * nm + 4):
            if has_bps:
                q0s = q1s = 0.0
                for m in machines:
                    c0, c1, _, _ = m.coeffs()
                    q0s += c0
                    q1s += c1
                sgn = q0s + q1s * p - d_now - kL * p
            changed = False
            for m in machines:
                if m.transition(p, t, sgn):
                    changed = True
            if not changed:
                break
        else:  # pragma: no cover - controls oscillating at one instant
            raise ConvergenceError(f"compressor controls do not settle at t = {t:g} s, p = {p:g} Pa",
                                   param="compressor")
        lo, hi, t_timer = -_INF, _INF, _INF
        coeffs = []
        q0s = q1s = 0.0
        for m in machines:
            cf = m.coeffs()
            coeffs.append(cf)
            q0s += cf[0]
            q1s += cf[1]
            l_, h_, tt_ = m.thresholds(t)
            if l_ > lo:
                lo = l_
            if h_ < hi:
                hi = h_
            if tt_ < t_timer:
                t_timer = tt_
        beta = cst * (kL - q1s)
        a0 = cst * q0s
        starved = p <= p_floor and (a0 - beta * p - cst * d_now) <= 0.0
        if not starved and p_floor > lo:
            lo = p_floor
        t_end = min(t + span, t_timer, duration)
        if uniform_demand and beta > 0.0:
            t_end = min(t_end, t + hint * uscan.max_steps(beta, hint))
        if t_end <= t:
            t_end = min(duration, math.nextafter(t, _INF))
        if pi_path is not None and pi_path.m.state == LOADED and not starved:
            if lazy is not None:
                lazy.flush(samples)
            pm_ = pi_path.m
            Q0 = Q1 = 0.0
            for m, cf in zip(machines, coeffs, strict=True):
                if m is not pm_:
                    Q0 += cf[0]
                    Q1 += cf[1]
            r_ = pi_path.chunk(t, p, t_end, lo, hi, Q0, Q1, demand, output_step, samples.j,
                               p_req, dp_pipe_coef)
            t_new, p_new, event = r_["t_new"], r_["p_new"], r_["event"] or r_["t_new"] == t_timer
            T_c = t_new - t
            Ip = r_["Ip"]
            int_p += Ip
            demand_kg += r_["Dm"]
            below_s += r_["below"]
            p_min = min(p_min, r_["p_lo"])
            p_max = max(p_max, r_["p_hi"])
            p_eu_min = min(p_eu_min, r_["eu_min"] if dp_pipe_coef > 0.0 else r_["p_lo"])
            if r_["samp_t"]:
                rows = r_["samp_x"]
                ps_, qs_, ws_ = pi_path.sample_rows(rows, r_["mode"])
                pa_ = np.asarray(ps_)
                samples.t.append(np.asarray(r_["samp_t"]))
                samples.p.append(pa_)
                samples.d.append(np.asarray([row[2] for row in rows]))
                for i, (m, (q0, q1, w0, w1)) in enumerate(zip(machines, coeffs, strict=True)):
                    samples.states[i].append(np.full(pa_.size, float(m.state)))
                    if m is pm_:
                        samples.flow[i].append(np.asarray(qs_))
                        samples.power[i].append(np.asarray(ws_))
                    else:
                        samples.flow[i].append(q0 + q1 * pa_)
                        w = w0 + w1 * pa_
                        if m.state == UNLOADED and m.c.blowdown_time > 0:
                            ts_ = np.asarray(r_["samp_t"])
                            ramp = np.clip(1.0 - (ts_ - m.t_unl) / m.c.blowdown_time, 0.0, 1.0)
                            w = w + (m.p_at_unload_W - m.c.power_unloaded) * ramp
                        samples.power[i].append(w)
                samples.j = r_["j_next"]
            for m, (q0, q1, w0, w1) in zip(machines, coeffs, strict=True):
                if m is pm_:
                    m.E_J += r_["E"]
                    m.m_kg += r_["m_kg"]
                else:
                    m.E_J += w0 * T_c + w1 * Ip
                    m.m_kg += q0 * T_c + q1 * Ip
                m.t_state[m.state] += T_c
            if event:
                n_events += 1
                gap = t_new - last_event_t
                last_event_t = t_new
                span = min(max(1.25 * max(gap, prev_gap), 4.0 * hint, 1.0), span_max)
                prev_gap = gap
                zero_steps = zero_steps + 1 if t_new == t else 0
                if zero_steps > 1000:  # pragma: no cover - defensive
                    raise ConvergenceError(f"events do not advance time at t = {t:g} s", param="compressor")
            else:
                span = min(2.0 * span, span_max)
            t, p = t_new, p_new
            if progress is not None and _time.perf_counter() > wall_next:
                progress(min(t / duration, 1.0))
                wall_next = _time.perf_counter() + 0.25
            continue
        if fg is not None and not starved and q1s == 0.0 and all(cf[3] == 0.0 for cf in coeffs):
            if cyc is not None:
                if pending:
                    pending = False
                    acc = (t, int_p, demand_kg, below_s, float(n_events))
                    pskip = per.at_event(t, p, acc) if per is not None else None
                    if pskip is not None and per is not None:
                        n_c, inc = pskip
                        if lazy is not None:
                            lazy.flush(samples)
                        per.samples(samples, t, n_c)
                        per.invalidate()
                        cyc.clear()
                        int_p += n_c * inc[1]
                        demand_kg += n_c * inc[2]
                        below_s += n_c * inc[3]
                        n_events += n_c * round(inc[4])
                        t += n_c * per.T
                        last_event_t = t
                        continue
                    skip = cyc.at_event(t, p, acc)
                    if skip is not None:
                        n_c, P_c, inc = skip
                        if lazy is not None:
                            lazy.flush(samples)
                        if samples.j * output_step < t + n_c * P_c:
                            d_run = float(fg.d[min(int(t // fg.h), fg.N - 1)])
                            cyc.samples(samples, t, n_c, P_c, d_run, fg.beta, cst)
                        if per is not None:
                            per.record_cycles(cyc.cycle_chunks, n_c, P_c)
                        int_p += n_c * inc[1]
                        demand_kg += n_c * inc[2]
                        below_s += n_c * inc[3]
                        n_events += n_c * round(inc[4])
                        t += n_c * P_c
                        last_event_t = t
                        continue
                cyc.record_chunk(t, p, a0)
                if per is not None:
                    per.record_chunk(t, p, a0)
            t_new, p_new, event, p_lo_c, p_hi_c, Ip, Dm, build = fg.chunk(t, p, t_end, a0, lo, hi)
            if cyc is not None and event:
                if t_new == t_timer:
                    cyc.clear()
                else:
                    pending = True
            event = event or t_new == t_timer
            T_c = t_new - t
            int_p += Ip
            demand_kg += Dm
            if p_lo_c < p_min:
                p_min = p_lo_c
            if p_hi_c > p_max:
                p_max = p_hi_c
            need_below = p_req > 0.0 and p_lo_c < p_req + dp_pipe_max
            need_eu = p_lo_c - dp_pipe_max < p_eu_min
            if samples.j * output_step < t_new and lazy is not None:
                lazy.add(samples, t, p, t_new, a0, machines, coeffs)
            if need_below or need_eu:
                if dp_pipe_coef == 0.0:
                    p_eu_min = min(p_eu_min, p_lo_c)
                if need_below or dp_pipe_coef > 0.0:
                    grid, pk, dn, an = build()
                    pe = np.empty(pk.size)
                    pe[:-1] = pk[1:]
                    pe[-1] = p_new
                    if dp_pipe_coef > 0.0:
                        dpp = dp_pipe_coef * dn * dn
                        p_eu_min = min(p_eu_min, float(np.min(np.minimum(pk, pe) - dpp)))
                        thr_arr = p_req + dpp
                    else:
                        thr_arr = np.full(pk.size, p_req)
                    if need_below:
                        below_s += _time_below(pk, pe, np.diff(grid), an, beta, thr_arr)
            for m, (q0, _q1, w0, _w1) in zip(machines, coeffs, strict=True):
                m.E_J += w0 * T_c
                m.m_kg += q0 * T_c
                m.t_state[m.state] += T_c
            if event:
                n_events += 1
                gap = t_new - last_event_t
                last_event_t = t_new
                span = min(max(1.25 * max(gap, prev_gap), 4.0 * hint, 1.0), span_max)
                prev_gap = gap
                zero_steps = zero_steps + 1 if t_new == t else 0
                if zero_steps > 1000:  # pragma: no cover - defensive
                    raise ConvergenceError(f"events do not advance time at t = {t:g} s", param="compressor")
            else:
                span = min(2.0 * span, span_max)
            t, p = t_new, p_new
            if progress is not None and _time.perf_counter() > wall_next:
                progress(min(t / duration, 1.0))
                wall_next = _time.perf_counter() + 0.25
            continue
        if lazy is not None:
            lazy.flush(samples)
        if cyc is not None:
            cyc.clear()
            pending = False
        if per is not None:
            per.invalidate()
        grid, d, uniform = demand.chunk(t, t_end)
        h = np.diff(grid)
        alpha = a0 - cst * d
        event = False
        if starved:
            net = alpha - beta * p_floor
            pos = np.flatnonzero(net > 0.0)
            k = int(pos[0]) if pos.size else h.size
            hh, nn = h[:k], net[:k]
            T_c = float(grid[k] - t)
            unserved += float(np.dot(-nn, hh)) / cst
            starved_s += T_c
            Ip = p_floor * T_c
            int_p += Ip
            demand_kg += float(np.dot(d[:k], hh))
            if p_floor < p_req:
                below_s += T_c
            p_eu_min = min(p_eu_min, p_floor - (dp_pipe_coef * float(np.max(d[:k])) ** 2 if k else 0.0))
            p_min = min(p_min, p_floor)
            kk = max(k, 1)
            if samples.j * output_step < t + T_c:
                samples.take(t, grid[:kk], np.full(kk, p_floor), np.full(kk, beta * p_floor), beta,
                             t + T_c, d[:kk], machines, coeffs)
            t_new, p_new = float(grid[k]), p_floor
            event = k < h.size or t_new == t_timer
        else:
            n = h.size
            if uniform and n > 8 and beta > 0.0:
                ps = uscan(p, beta, grid, alpha)
            else:
                ps = _scan(p, beta, h, alpha, uniform)
            p_lo_c = float(ps.min())
            p_hi_c = float(ps.max())
            crossed = p_hi_c >= hi or p_lo_c <= lo
            if crossed:
                if hi < _INF and p_hi_c >= hi:
                    hit = ps[1:] >= hi
                    if p_lo_c <= lo:
                        hit |= ps[1:] <= lo
                else:
                    hit = ps[1:] <= lo
                k = int(np.argmax(hit))
                crossed = bool(hit[k])
            if crossed:
                thr = hi if ps[k + 1] >= hi else lo
                tau = _cross_scalar(float(ps[k]), float(h[k]), float(alpha[k]), beta, thr)
                event = True
                t_new = float(grid[k]) + tau
                p_new = float(thr)
                n = k + 1
                Dm = float(np.dot(d[:k], h[:k])) + float(d[k]) * tau
                p_lo_c = min(float(np.min(ps[: k + 1])), p_new)
                p_hi_c = max(float(np.max(ps[: k + 1])), p_new)
            else:
                t_new = float(t_end)
                p_new = float(ps[-1])
                event = t_new == t_timer
                Dm = float(np.dot(d, h))
            T_c = t_new - t
            if beta * T_c > 1e-6:
                Ip = (a0 * T_c - cst * Dm - (p_new - p)) / beta
            else:
                hs = h[:n].copy()
                hs[-1] = T_c - (float(grid[n - 1]) - t)
                Ip = float(np.sum(_int_p(ps[:n], hs, alpha[:n], beta)))
            int_p += Ip
            demand_kg += Dm
            if p_lo_c < p_min:
                p_min = p_lo_c
            if p_hi_c > p_max:
                p_max = p_hi_c
            need_below = p_req > 0.0 and p_lo_c < p_req + (
                dp_pipe_coef * float(np.max(d[:n])) ** 2 if dp_pipe_coef > 0.0 else 0.0)
            need_samples = samples.j * output_step < t_new
            if dp_pipe_coef > 0.0 or need_below or need_samples:
                hs = h[:n].copy()
                hs[-1] = T_c - (float(grid[n - 1]) - t)
                pk = ps[:n]
                pe = ps[1: n + 1].copy()
                pe[-1] = p_new
                dn, an = d[:n], alpha[:n]
                if dp_pipe_coef > 0.0:
                    dpp = dp_pipe_coef * dn * dn
                    p_eu_min = min(p_eu_min, float(np.min(np.minimum(pk, pe) - dpp)))
                    thr_arr = p_req + dpp
                else:
                    p_eu_min = min(p_eu_min, p_lo_c)
                    thr_arr = np.full(n, p_req)
                if need_below:
                    below_s += _time_below(pk, pe, hs, an, beta, thr_arr)
                if need_samples:
                    samples.take(t, grid[:n], pk, an, beta, t_new, dn, machines, coeffs)
            elif p_lo_c < p_eu_min:
                p_eu_min = p_lo_c
        for m, (q0, q1, w0, w1) in zip(machines, coeffs, strict=True):
            m.E_J += w0 * T_c + w1 * Ip
            m.m_kg += q0 * T_c + q1 * Ip
            m.t_state[m.state] += T_c
        # chunk sizing: about three event intervals, grow while nothing happens
        if event:
            n_events += 1
            gap = t_new - last_event_t
            last_event_t = t_new
            span = min(max(1.25 * max(gap, prev_gap), 4.0 * hint, 1.0), span_max)
            prev_gap = gap
            zero_steps = zero_steps + 1 if t_new == t else 0
            if zero_steps > 1000:  # pragma: no cover - defensive
                raise ConvergenceError(f"events do not advance time at t = {t:g} s", param="compressor")
        else:
            span = min(2.0 * span, span_max)
        t, p = t_new, p_new
        if progress is not None and _time.perf_counter() > wall_next:
            progress(min(t / duration, 1.0))
            wall_next = _time.perf_counter() + 0.25
    for m in machines:
        m.finish(duration)
        m.E_J += m.blow_extra_J
    if lazy is not None:
        lazy.flush(samples)
    # final sample at t = duration
    if samples.j * output_step <= duration + 1e-9 * max(1.0, duration):
        d_end = demand.values_at(np.array([duration - 1e-9 * max(1.0, duration)]))
        coeffs = [m.coeffs() for m in machines]
        samples.take(duration, np.array([duration]), np.array([p]), np.zeros(1), 0.0, duration,
                     d_end, machines, coeffs, inclusive=True)
    if progress is not None:
        progress(1.0)
    if not math.isfinite(p_eu_min):
        p_eu_min = p_min
    leak_kg = plant.leak_coefficient * int_p
    unreg_kg = k_unreg * int_p  # part of the demand (served while the receiver is not empty)
    return RawRun(duration=duration, p_end=p, p_min=p_min, p_max=p_max, p_enduse_min=p_eu_min,
                  int_p=int_p, demand_kg=demand_kg + unreg_kg, leak_kg=leak_kg, unregulated_kg=unreg_kg, unserved_kg=unserved,
                  starved_s=starved_s, below_s=below_s, n_events=n_events, machines=machines,
                  samples=samples.arrays())
