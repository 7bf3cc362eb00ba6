"""Air demand profiles and leaks for the system simulation (SI: kg/s, s, Pa).

A demand is a piecewise-constant mass flow in time.  Each profile answers two questions
for the event-to-event integrator, both vectorised:

* ``boundaries(ta, tb)`` -- the times strictly inside ``(ta, tb)`` where the flow steps;
* ``values_at(t)`` -- the flow at times ``t`` (an array; ``t`` lies inside a step).

Profiles: :class:`ConstantDemand`, :class:`ScheduleDemand` (a periodic table of steps,
e.g. shifts over a day or a week) and :class:`SeriesDemand` (a measured time series held
constant from one sample to the next, optionally repeated).  :class:`TotalDemand` adds
several consumers.

Leaks are orifices: a choked orifice passes a mass flow proportional to the absolute
upstream pressure, ``q_leak = k p`` (REFERENCE.md §2: ``q_m = C rho_0 p_1`` for
``p_2/p_1 <= b``), valid while the receiver pressure is above about
``p_atm / 0.528 ≈ 1.9 bar(a)``.

>>> d = ScheduleDemand(86400.0, [0.0, 6 * 3600.0, 22 * 3600.0], [0.02, 0.1, 0.02])
>>> d.boundaries(0.0, 86400.0 * 2).tolist()
[21600.0, 79200.0, 86400.0, 108000.0, 165600.0]
>>> d.values_at([3600.0, 7 * 3600.0, 86400.0 + 7 * 3600.0]).tolist()
[0.02, 0.1, 0.1]
>>> round(choked_leak_coefficient(0.003, 0.61, 293.15) * 8e5, 5)   # kg/s through a 3 mm hole at 8 bar(a)
0.00814
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from airtank.constants import KAPPA_AIR, R_AIR
from airtank.errors import InputError

__all__ = [
    "ConstantDemand",
    "Demand",
    "ScheduleDemand",
    "SeriesDemand",
    "TotalDemand",
    "choked_leak_coefficient",
]

F64 = NDArray[np.float64]
_EMPTY = np.empty(0)


class Demand:
    """Base class: a piecewise-constant demand [kg/s]."""

    #: typical step length [s] (used to size integration chunks)
    step_hint: float = math.inf

    def boundaries(self, ta: float, tb: float) -> F64:
        raise NotImplementedError

    def values_at(self, t: ArrayLike) -> F64:
        raise NotImplementedError

    def chunk(self, ta: float, tb: float) -> tuple[F64, F64, bool]:
        """Step grid of ``[ta, tb]`` (ends included), the flow on each step, and whether
        the interior steps are all of equal length."""
        tb_ = self.boundaries(ta, tb)
        grid = np.empty(tb_.size + 2)
        grid[0] = ta
        grid[1:-1] = tb_
        grid[-1] = tb
        h = np.diff(grid)
        return grid, self.values_at(grid[:-1] + 0.5 * h), False

    def mean(self, duration: float) -> float:
        """Time-average demand over ``[0, duration]`` [kg/s]."""
        tb = self.boundaries(0.0, duration)
        grid = np.concatenate(([0.0], tb, [duration]))
        h = np.diff(grid)
        return float(np.dot(self.values_at(grid[:-1] + 0.5 * h), h) / duration)

    def maximum(self, duration: float) -> float:
        """Largest demand step in ``[0, duration]`` [kg/s]."""
        tb = self.boundaries(0.0, duration)
        grid = np.concatenate(([0.0], tb, [duration]))
        return float(np.max(self.values_at(grid[:-1] + 0.5 * np.diff(grid))))


class ConstantDemand(Demand):
    """A constant demand ``flow`` [kg/s].

    >>> ConstantDemand(0.05).values_at([0.0, 1e6]).tolist()
    [0.05, 0.05]
    """

    def __init__(self, flow: float) -> None:
        if not (math.isfinite(flow) and flow >= 0):
            raise InputError(f"demand flow must be a non-negative finite number, got {flow!r} kg/s",
                             param="demand")
        self.flow = float(flow)

    def boundaries(self, ta: float, tb: float) -> F64:
        return _EMPTY

    def values_at(self, t: ArrayLike) -> F64:
        return np.full(np.shape(t), self.flow)

    def chunk(self, ta: float, tb: float) -> tuple[F64, F64, bool]:
        return np.array([ta, tb]), np.array([self.flow]), True


class ScheduleDemand(Demand):
    """A periodic table of steps: ``flows[i]`` from ``starts[i]`` to the next start [kg/s].

    Parameters
    ----------
    period : float
        Length of the repeating pattern [s] (e.g. 86400 for a day, 604800 for a week).
    starts : sequence of float
        Start time of each step within the period [s]; the first must be 0.
    flows : sequence of float
        Demand in each step [kg/s].
    """

    def __init__(self, period: float, starts: Sequence[float], flows: Sequence[float]) -> None:
        st = np.asarray(starts, dtype=float)
        fl = np.asarray(flows, dtype=float)
        if not (math.isfinite(period) and period > 0):
            raise InputError(f"schedule period must be positive, got {period!r} s", param="period")
        if st.size == 0 or st.shape != fl.shape:
            raise InputError("a schedule needs one flow per step start, and at least one step",
                             param="schedule")
        if st[0] != 0.0:
            raise InputError(f"the first schedule step must start at 0 h, got {st[0] / 3600:g} h",
                             param="schedule")
        if np.any(np.diff(st) <= 0) or st[-1] >= period:
            raise InputError(f"schedule start times must increase and stay below the period "
                             f"{period / 3600:g} h", param="schedule")
        if np.any(~np.isfinite(fl)) or np.any(fl < 0):
            raise InputError("schedule flows must be non-negative", param="schedule")
        self.period = float(period)
        self.starts = st
        self.flows = fl
        self.step_hint = float(np.min(np.diff(np.append(st, period))))

    def boundaries(self, ta: float, tb: float) -> F64:
        P = self.period
        c0, c1 = math.floor(ta / P), math.floor(tb / P)
        cyc = np.arange(c0, c1 + 1, dtype=float)[:, None] * P
        b = (cyc + self.starts[None, :]).ravel()
        return b[(b > ta) & (b < tb)]

    def values_at(self, t: ArrayLike) -> F64:
        tt = np.mod(np.asarray(t, dtype=float), self.period)
        i = np.searchsorted(self.starts, tt, side="right") - 1
        return self.flows[i]


class SeriesDemand(Demand):
    """A measured time series, each sample held until the next one [kg/s].

    Parameters
    ----------
    times : sequence of float
        Sample times [s], increasing; shifted so that the first sample is at t = 0.
    flows : sequence of float
        Demand at each sample [kg/s].
    repeat : bool
        Repeat the series (its period is its length plus one sampling step) when the
        simulation is longer; otherwise the last value holds.

    >>> s = SeriesDemand([0.0, 1.0, 2.0], [0.1, 0.2, 0.3], repeat=True)
    >>> s.boundaries(0.0, 4.5).tolist()
    [1.0, 2.0, 3.0, 4.0]
    >>> s.values_at([0.5, 2.5, 3.5]).tolist()
    [0.1, 0.3, 0.1]
    """

    def __init__(self, times: ArrayLike, flows: ArrayLike, *, repeat: bool = True) -> None:
        t = np.asarray(times, dtype=float)
        f = np.asarray(flows, dtype=float)
        if t.ndim != 1 or t.size < 2 or t.shape != f.shape:
            raise InputError("a demand time series needs at least two samples with a flow each",
                             param="csv")
        if np.any(~np.isfinite(t)) or np.any(np.diff(t) <= 0):
            raise InputError("demand time series: times must increase strictly", param="csv")
        if np.any(~np.isfinite(f)) or np.any(f < 0):
            i = int(np.flatnonzero(~np.isfinite(f) | (f < 0))[0])
            raise InputError(f"demand time series: flow at sample {i} is {f[i]!r}: flows must be "
                             "non-negative numbers", param="csv")
        t = t - t[0]
        dt = np.diff(t)
        self.uniform = bool(np.ptp(dt) <= 1e-9 * dt[0])
        self.dt = float(dt[0]) if self.uniform else float(np.median(dt))
        self.times = t
        self.flows = f
        self.repeat = repeat
        self.period = float(t[-1] + self.dt)
        self.step_hint = float(np.min(dt))

    @classmethod
    def regular(cls, step: float, flows: ArrayLike, *, repeat: bool = True) -> SeriesDemand:
        """A series sampled every ``step`` [s] from t = 0: the same as
        ``SeriesDemand(step * arange(n), flows)`` without building and checking the times
        (a year at 1 s is 31.5 million samples).

        >>> SeriesDemand.regular(60.0, [0.1, 0.2]).values_at([30.0, 90.0, 150.0]).tolist()
        [0.1, 0.2, 0.1]
        """
        f = np.asarray(flows, dtype=float)
        if f.ndim != 1 or f.size < 2:
            raise InputError("a demand time series needs at least two samples with a flow each",
                             param="csv")
        if not (math.isfinite(step) and step > 0):
            raise InputError(f"demand time series: the sampling step must be positive, got {step!r} s",
                             param="csv")
        if not (bool(np.all(f >= 0.0)) and math.isfinite(float(f.max()))):  # NaN fails f >= 0
            i = int(np.flatnonzero(~np.isfinite(f) | ~(f >= 0))[0])
            raise InputError(f"demand time series: flow at sample {i} is {float(f[i])!r}: flows must be "
                             "non-negative numbers", param="csv")
        self = cls.__new__(cls)
        self.times = np.arange(f.size, dtype=float) * step
        self.flows = f
        self.uniform = True
        self.dt = float(step)
        self.repeat = repeat
        self.period = float(f.size * step)
        self.step_hint = float(step)
        return self

    def boundaries(self, ta: float, tb: float) -> F64:
        P = self.period
        if self.uniform:
            dt = self.dt
            k0 = math.floor(ta / dt) + 1
            k1 = math.ceil(tb / dt) - 1
            if not self.repeat:
                k1 = min(k1, self.times.size - 1)
            if k1 < k0:
                return _EMPTY
            b = np.arange(k0, k1 + 1, dtype=float) * dt
            return b[(b > ta) & (b < tb)]
        if not self.repeat:
            b = self.times[1:]
            return b[(b > ta) & (b < tb)]
        c0, c1 = math.floor(ta / P), math.floor(tb / P)
        cyc = np.arange(c0, c1 + 1, dtype=float)[:, None] * P
        b = (cyc + self.times[None, :]).ravel()
        return b[(b > ta) & (b < tb)]

    def chunk(self, ta: float, tb: float) -> tuple[F64, F64, bool]:
        if not self.uniform:
            return Demand.chunk(self, ta, tb)
        dt, n = self.dt, self.times.size
        i0 = math.floor(ta / dt)
        i1 = max(math.ceil(tb / dt) - 1, i0)
        if (i0 + 1) * dt <= ta:  # rounding: ta sits on a boundary
            i0 += 1
            i1 = max(i1, i0)
        m = i1 - i0 + 1
        grid = np.arange(i0, i1 + 2, dtype=float) * dt
        grid[0] = ta
        grid[-1] = tb
        if self.repeat:
            j0 = i0 % n
            if j0 + m <= n:
                vals = self.flows[j0: j0 + m]
            else:
                vals = self.flows[np.arange(j0, j0 + m) % n]
        else:
            idx = np.minimum(np.arange(i0, i1 + 1), n - 1)
            vals = self.flows[idx]
            if i0 >= n - 1:
                return np.array([ta, tb]), np.array([self.flows[-1]]), True
        return grid, vals, True

    def values_at(self, t: ArrayLike) -> F64:
        tt = np.asarray(t, dtype=float)
        n = self.times.size
        if self.repeat:
            tt = np.mod(tt, self.period)
        if self.uniform:
            i = np.minimum(np.floor(tt / self.dt).astype(np.int64), n - 1)
        else:
            i = np.searchsorted(self.times, tt, side="right") - 1
        return self.flows[i]


class TotalDemand(Demand):
    """The sum of several consumers' demands."""

    def __init__(self, parts: Sequence[Demand]) -> None:
        if not parts:
            raise InputError("at least one demand is needed (a [[demand]] table)", param="demand")
        self.parts = list(parts)
        self._varying = [d for d in self.parts if not isinstance(d, ConstantDemand)]
        self._const = sum(d.flow for d in self.parts if isinstance(d, ConstantDemand))
        self.step_hint = min((d.step_hint for d in self.parts), default=math.inf)

    def boundaries(self, ta: float, tb: float) -> F64:
        if not self._varying:
            return _EMPTY
        if len(self._varying) == 1:
            return self._varying[0].boundaries(ta, tb)
        return np.unique(np.concatenate([d.boundaries(ta, tb) for d in self._varying]))

    def chunk(self, ta: float, tb: float) -> tuple[F64, F64, bool]:
        if len(self._varying) == 1:
            g, v, u = self._varying[0].chunk(ta, tb)
            return g, v + self._const, u
        return Demand.chunk(self, ta, tb)

    def values_at(self, t: ArrayLike) -> F64:
        out = np.full(np.shape(t), self._const)
        for d in self._varying:
            out = out + d.values_at(t)
        return out


def choked_leak_coefficient(diameter: float, cd: float, T: float, *, R: float = R_AIR,
                            kappa: float = KAPPA_AIR) -> float:
    """Leak coefficient ``k`` [kg/(s Pa)] of a round hole: ``q_leak = k p`` when choked.

    .. math:: k = C_d \\frac{\\pi d^2}{4} \\sqrt{\\frac{\\kappa}{R T}}
              \\left(\\frac{2}{\\kappa + 1}\\right)^{\\frac{\\kappa + 1}{2(\\kappa - 1)}}

    Parameters
    ----------
    diameter : float
        Hole diameter [m].
    cd : float
        Discharge coefficient [-] (0.61 sharp-edged, 0.97 rounded; REFERENCE.md §4).
    T : float
        Upstream temperature [K].

    Valid while ``p_atm / p <= 0.528`` (choked flow).  A 1/8 in hole with C_d = 1 at
    100 psig passes about 26 scfm (REFERENCE.md §4):

    >>> k = choked_leak_coefficient(0.125 * 0.0254, 1.0, 293.15)
    >>> round(k * (100 * 6894.757 + 101325) / 1.2045 * 60 / 0.3048**3, 1)   # scfm
    26.0
    """
    if not (diameter > 0 and math.isfinite(diameter)):
        raise InputError(f"leak hole diameter must be positive, got {diameter!r} m", param="diameter")
    if not 0 < cd <= 1:
        raise InputError(f"discharge coefficient must lie in (0, 1], got {cd!r}", param="discharge_coefficient")
    area = math.pi * diameter**2 / 4
    psi = math.sqrt(kappa / (R * T)) * (2 / (kappa + 1)) ** ((kappa + 1) / (2 * (kappa - 1)))
    return cd * area * psi
