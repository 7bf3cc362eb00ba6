"""Compressor models and their controls for the system simulation (SI units).

A compressor is described by its free-air delivery at full load (as a mass flow, kg/s),
its shaft/electrical power loaded and unloaded, and a control:

``load_unload``
    Loads at the cut-in pressure ``load_pressure`` and unloads at the cut-out pressure
    ``unload_pressure``.  Unloaded it runs on for ``run_on_time`` (the unload or run-on
    timer; ``inf`` = continuous load/unload, never stops) and then stops.  After unloading
    the power falls linearly from the loaded value to ``power_unloaded`` over
    ``blowdown_time`` (sump blow-down).  ``min_load_time`` keeps it loaded at least that
    long; ``max_starts_per_hour`` locks out a restart until ``3600/max_starts_per_hour``
    seconds after the previous start; ``start_time`` is the run-up (star-delta) time in
    which the motor runs unloaded before delivering.
``start_stop``
    As ``load_unload`` with ``run_on_time = 0``: the motor stops at cut-out.
``modulation``
    Inlet modulation: full flow at or below ``full_flow_pressure``, falling linearly with
    pressure to ``min_flow`` at ``min_flow_pressure``; power linear in flow between
    ``power_at_min_flow`` and ``power_loaded``; unloads at ``unload_pressure``.
``vsd``
    Variable speed: flow falls linearly from ``fad`` at ``full_flow_pressure`` to
    ``min_flow`` at ``min_flow_pressure`` (a proportional pressure controller), power from
    a piecewise-linear power-vs-flow curve; stops (after ``run_on_time``) at
    ``unload_pressure``.

In every state the delivered mass flow and the power are affine in the receiver pressure
(``q = q0 + q1 p``, ``P = P0 + P1 p``) -- constant for load/unload, piecewise linear in
the modulation band -- which keeps the receiver equation linear between events and lets
:mod:`airtank.system.engine` integrate it in closed form.

>>> c = Compressor("C1", fad=0.15, power_loaded=52e3, power_unloaded=15e3,
...                load_pressure=7.5e5, unload_pressure=8.5e5)
>>> c.control, c.run_on_time
('load_unload', inf)
>>> m = Machine(c)
>>> m.coeffs()          # stopped: no flow, no power
(0.0, 0.0, 0.0, 0.0)
>>> m.transition(7.4e5, 0.0, -1.0)   # below cut-in: starts and loads
True
>>> m.state_name, m.coeffs()
('loaded', (0.15, 0.0, 52000.0, 0.0))
"""

from __future__ import annotations

import bisect
import itertools
import math
from dataclasses import dataclass, field

from airtank.errors import InputError

__all__ = ["CONTROLS", "LOADED", "OFF", "STARTING", "STATE_NAMES", "UNLOADED", "Compressor", "Machine"]

OFF, STARTING, LOADED, UNLOADED = 0, 1, 2, 3
STATE_NAMES = ("off", "starting", "loaded", "unloaded")
CONTROLS = ("load_unload", "start_stop", "modulation", "vsd")
_INF = math.inf


@dataclass
class Compressor:
    """Parameters of one compressor (SI: kg/s, W, Pa absolute, s).

    Parameters
    ----------
    name : str
        Label used in the results.
    fad : float
        Free-air delivery at full load as a mass flow [kg/s].
    power_loaded, power_unloaded : float
        Electrical power at full load and running unloaded [W].
    load_pressure, unload_pressure : float
        Cut-in and cut-out pressure [Pa abs]; ``load_pressure < unload_pressure``.
    control : str
        One of ``load_unload``, ``start_stop``, ``modulation``, ``vsd``.
    run_on_time : float
        Time running unloaded before the motor stops [s] (``inf`` never stops;
        ``start_stop`` forces 0).
    blowdown_time : float
        Time for the unloaded power to fall from loaded to unloaded [s].
    min_load_time : float
        Minimum time loaded once loaded [s].
    start_time : float
        Run-up time from a start to delivering air [s] (power unloaded, no flow).
    max_starts_per_hour : float
        Motor start limit [1/h] (``inf`` no limit).
    min_flow : float
        Minimum delivery of ``modulation``/``vsd`` [kg/s].
    full_flow_pressure, min_flow_pressure : float
        Pressures of full and minimum delivery of ``modulation``/``vsd`` [Pa abs].
    power_at_min_flow : float
        Power at ``min_flow`` [W] (``modulation``/``vsd``).
    power_curve : tuple of (flow [kg/s], power [W])
        Extra interior points of the power-vs-flow curve (``vsd``), between ``min_flow``
        and ``fad``.
    """

    name: str
    fad: float
    power_loaded: float
    power_unloaded: float
    load_pressure: float
    unload_pressure: float
    control: str = "load_unload"
    run_on_time: float = _INF
    blowdown_time: float = 0.0
    min_load_time: float = 0.0
    start_time: float = 0.0
    max_starts_per_hour: float = _INF
    min_flow: float | None = None
    full_flow_pressure: float | None = None
    min_flow_pressure: float | None = None
    power_at_min_flow: float | None = None
    power_curve: tuple[tuple[float, float], ...] = ()
    # derived
    breakpoints: tuple[float, ...] = field(init=False, repr=False, default=())
    segments: tuple[tuple[float, float, float, float], ...] = field(init=False, repr=False, default=())

    def __post_init__(self) -> None:
        name = self.name

        def bad(msg: str, param: str) -> InputError:
            return InputError(f"compressor {name!r}: {msg}", param=param)

        if self.control not in CONTROLS:
            raise bad(f"control {self.control!r} is not one of {', '.join(CONTROLS)}", "control")
        for key in ("fad", "power_loaded"):
            v = getattr(self, key)
            if not (math.isfinite(v) and v > 0):
                raise bad(f"{key} must be positive and finite, got {v!r}", key)
        if not (0 <= self.power_unloaded <= self.power_loaded):
            raise bad(f"power_unloaded {self.power_unloaded:g} W must lie between 0 and "
                      f"power_loaded {self.power_loaded:g} W", "power_unloaded")
        if not self.load_pressure < self.unload_pressure:
            raise bad(f"load_pressure {self.load_pressure:g} Pa(a) must be below unload_pressure "
                      f"{self.unload_pressure:g} Pa(a): widen the pressure band", "load_pressure")
        for key in ("blowdown_time", "min_load_time", "start_time", "run_on_time"):
            v = getattr(self, key)
            if not v >= 0 or math.isnan(v):
                raise bad(f"{key} must not be negative, got {v!r} s", key)
        if not self.max_starts_per_hour > 0:
            raise bad(f"max_starts_per_hour must be positive, got {self.max_starts_per_hour!r}",
                      "max_starts_per_hour")
        if self.control == "start_stop":
            self.run_on_time = 0.0
        if self.control in ("modulation", "vsd"):
            self._build_modulated(bad)
        else:
            self.breakpoints = ()
            self.segments = ((self.fad, 0.0, self.power_loaded, 0.0),)

    def _build_modulated(self, bad: object) -> None:
        err = bad  # callable
        fad, p_l = self.fad, self.power_loaded
        if self.min_flow is None:
            if self.control == "vsd":
                raise err("a vsd compressor needs min_flow (the delivery at minimum speed)", "min_flow")  # type: ignore[operator]
            self.min_flow = 0.4 * fad
        if self.power_at_min_flow is None:
            if self.control == "vsd":
                raise err("a vsd compressor needs power_at_min_flow", "power_at_min_flow")  # type: ignore[operator]
            # typical inlet-modulation curve: 70 % power at zero flow, + 30 % x capacity
            self.power_at_min_flow = p_l * (0.7 + 0.3 * self.min_flow / fad)
        qmin = self.min_flow
        if not 0 <= qmin < fad:
            raise err(f"min_flow {qmin:g} kg/s must lie in [0, fad = {fad:g} kg/s)", "min_flow")  # type: ignore[operator]
        pf = self.load_pressure if self.full_flow_pressure is None else self.full_flow_pressure
        pm = self.unload_pressure if self.min_flow_pressure is None else self.min_flow_pressure
        self.full_flow_pressure, self.min_flow_pressure = pf, pm
        if not pf < pm:
            raise err(f"full_flow_pressure {pf:g} Pa(a) must be below min_flow_pressure {pm:g} Pa(a)",  # type: ignore[operator]
                      "full_flow_pressure")
        if pm > self.unload_pressure:
            raise err(f"min_flow_pressure {pm:g} Pa(a) must not exceed unload_pressure "  # type: ignore[operator]
                      f"{self.unload_pressure:g} Pa(a)", "min_flow_pressure")
        pts = [(qmin, float(self.power_at_min_flow))]
        for q, pw in sorted(self.power_curve):
            if not qmin < q < fad:
                raise err(f"power_curve flow {q:g} kg/s must lie strictly between min_flow and fad",  # type: ignore[operator]
                          "power_curve")
            pts.append((q, pw))
        pts.append((fad, p_l))
        for _, pw in pts:
            if not 0 <= pw <= 10 * p_l:
                raise err(f"power_curve power {pw:g} W is not plausible", "power_curve")  # type: ignore[operator]
        # q(p) = a + b p in the band
        b = -(fad - qmin) / (pm - pf)
        a = fad - b * pf

        def p_of_q(q: float) -> float:
            return pf + (fad - q) / (fad - qmin) * (pm - pf)

        bps = [pf]
        segs: list[tuple[float, float, float, float]] = [(fad, 0.0, p_l, 0.0)]
        # curve points from high flow (low p) to low flow (high p)
        rev = pts[::-1]
        for (q_hi, w_hi), (q_lo, w_lo) in itertools.pairwise(rev):
            s = (w_hi - w_lo) / (q_hi - q_lo)  # dP/dq
            # P = w_lo + s (q - q_lo) = w_lo + s (a + b p - q_lo)
            segs.append((a, b, w_lo + s * (a - q_lo), s * b))
            bps.append(p_of_q(q_lo))
        bps[-1] = pm
        segs.append((qmin, 0.0, float(self.power_at_min_flow), 0.0))
        self.breakpoints = tuple(bps)
        self.segments = tuple(segs)

    def flow_at(self, p: float) -> float:
        """Delivery when loaded at receiver pressure ``p`` [kg/s]."""
        q0, q1, _, _ = self.segments[bisect.bisect_right(self.breakpoints, p)]
        return q0 + q1 * p

    def power_at(self, p: float) -> float:
        """Power when loaded at receiver pressure ``p`` [W]."""
        _, _, w0, w1 = self.segments[bisect.bisect_right(self.breakpoints, p)]
        return w0 + w1 * p


class Machine:
    """Run-time state of one compressor: control state machine and accumulators."""

    __slots__ = ("E_J", "blow_extra_J", "c", "load_times", "loads", "m_kg", "min_start_interval",
                 "p_at_unload_W", "seg", "starts", "state", "t_last_start", "t_loaded",
                 "t_state", "t_timer", "t_unl")

    def __init__(self, c: Compressor, state: int = OFF) -> None:
        self.c = c
        self.state = state
        self.seg = len(c.breakpoints)
        self.t_last_start = -_INF
        self.t_loaded = -_INF
        self.t_unl = -_INF
        self.t_timer = _INF
        self.p_at_unload_W = c.power_unloaded
        self.min_start_interval = 3600.0 / c.max_starts_per_hour
        self.loads = 0
        self.starts = 0
        self.load_times: list[float] = []
        self.E_J = 0.0
        self.blow_extra_J = 0.0
        self.m_kg = 0.0
        self.t_state = [0.0, 0.0, 0.0, 0.0]

    @property
    def state_name(self) -> str:
        return STATE_NAMES[self.state]

    def coeffs(self) -> tuple[float, float, float, float]:
        """(q0 [kg/s], q1 [kg/(s Pa)], P0 [W], P1 [W/Pa]) of the current state."""
        s = self.state
        if s == LOADED:
            return self.c.segments[self.seg]
        if s == OFF:
            return (0.0, 0.0, 0.0, 0.0)
        return (0.0, 0.0, self.c.power_unloaded, 0.0)

    def thresholds(self, t: float) -> tuple[float, float, float]:
        """(lower p [Pa], upper p [Pa], next timer [s]) that end the current state."""
        c, s = self.c, self.state
        if s == LOADED:
            bps = c.breakpoints
            lo = bps[self.seg - 1] if self.seg > 0 else -_INF
            hi = bps[self.seg] if self.seg < len(bps) else _INF
            t_ok = self.t_loaded + c.min_load_time
            if t >= t_ok:
                return lo, min(hi, c.unload_pressure), _INF
            return lo, hi, t_ok
        if s == UNLOADED:
            return c.load_pressure, _INF, self.t_unl + c.run_on_time
        if s == OFF:
            t_ok = self.t_last_start + self.min_start_interval
            if t >= t_ok:
                return c.load_pressure, _INF, _INF
            return -_INF, _INF, t_ok
        return -_INF, _INF, self.t_timer  # STARTING

    def _seg_for(self, p: float, sgn: float) -> int:
        bps = self.c.breakpoints
        if not bps:
            return 0
        if sgn < 0:
            return bisect.bisect_left(bps, p)
        return bisect.bisect_right(bps, p)

    def _enter_loaded(self, p: float, t: float, sgn: float) -> None:
        self._leave_unloaded(t)
        self.state = LOADED
        self.t_loaded = t
        self.seg = self._seg_for(p, sgn)
        self.loads += 1
        self.load_times.append(t)

    def _leave_unloaded(self, t: float) -> None:
        if self.state != UNLOADED:
            return
        tb = self.c.blowdown_time
        dP = self.p_at_unload_W - self.c.power_unloaded
        if tb > 0 and dP > 0:
            tau = t - self.t_unl
            self.blow_extra_J += dP * (tau - tau * tau / (2 * tb) if tau < tb else tb / 2)

    def finish(self, t: float) -> None:
        """Close the accounting at the end of the run (blow-down energy in progress)."""
        if self.state == UNLOADED:
            self._leave_unloaded(t)
            self.t_unl = t  # no double counting if called twice
            self.p_at_unload_W = self.c.power_unloaded

    def transition(self, p: float, t: float, sgn: float) -> bool:
        """Apply one control transition at pressure ``p`` [Pa], time ``t`` [s].

        ``sgn`` is the sign of dp/dt (chooses the side of a modulation breakpoint).
        Returns True if the state or the flow segment changed.
        """
        c, s = self.c, self.state
        if s == LOADED:
            if p >= c.unload_pressure and t >= self.t_loaded + c.min_load_time:
                if c.run_on_time <= 0:
                    self.state = OFF
                else:
                    self.state = UNLOADED
                    self.t_unl = t
                    self.p_at_unload_W = c.power_at(p)
                return True
            seg = self._seg_for(p, sgn)
            if seg != self.seg:
                self.seg = seg
                return True
            return False
        if s == UNLOADED:
            if p <= c.load_pressure:
                self._enter_loaded(p, t, sgn)
                return True
            if t >= self.t_unl + c.run_on_time:
                self._leave_unloaded(t)
                self.state = OFF
                return True
            return False
        if s == OFF:
            if p <= c.load_pressure and t >= self.t_last_start + self.min_start_interval:
                self.starts += 1
                self.t_last_start = t
                if c.start_time > 0:
                    self.state = STARTING
                    self.t_timer = t + c.start_time
                else:
                    self._enter_loaded(p, t, sgn)
                return True
            return False
        # STARTING
        if t >= self.t_timer:
            self.t_timer = _INF
            self._enter_loaded(p, t, sgn)
            return True
        return False
