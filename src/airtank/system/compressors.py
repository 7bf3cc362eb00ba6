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
from typing import Any

from airtank.errors import InputError

from .partload import PARTLOAD, blowdown_energy

__all__ = ["CONTROLS", "LOADED", "MODULATED", "OFF", "STARTING", "STATE_NAMES", "UNLOADED", "Compressor", "Machine"]

OFF, STARTING, LOADED, UNLOADED = 0, 1, 2, 3
STATE_NAMES = ("off", "starting", "loaded", "unloaded")
CONTROLS = ("load_unload", "start_stop", "modulation", "vsd", "modulation_unload",
            "variable_displacement", "centrifugal")
#: controls whose delivery follows the pressure in a band (piecewise-affine segments)
MODULATED = ("modulation", "vsd", "modulation_unload", "variable_displacement", "centrifugal")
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
    setpoint: float | None = None
    proportional_band: float | None = None
    integral_time: float | None = None
    # derived
    flow_curve: tuple[tuple[float, float], ...] = field(init=False, repr=False, default=())
    power_points: tuple[tuple[float, float], ...] = field(init=False, repr=False, default=())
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
        if self.setpoint is not None and self.control != "vsd":
            raise bad(f"setpoint (a PI pressure controller) is for control = 'vsd', not {self.control!r}",
                      "setpoint")
        if self.setpoint is not None and (self.full_flow_pressure is not None
                                          or self.min_flow_pressure is not None):
            raise bad("a vsd with a PI controller (setpoint) sets its speed from the pressure error: "
                      "full_flow_pressure/min_flow_pressure belong to the proportional vsd", "setpoint")
        if self.control in MODULATED:
            self._build_modulated(bad)
        else:
            self.breakpoints = ()
            self.segments = ((self.fad, 0.0, self.power_loaded, 0.0),)
            self.power_points = ()
        if self.setpoint is not None:
            self._build_pi(bad)
            # the PI machine's speed is a state of its own: one loaded segment at full
            # speed for the pressure-only code paths (starved receiver)
            self.breakpoints = ()
            self.segments = ((self.fad, 0.0, self.power_loaded, 0.0),)

    def _build_modulated(self, bad: object) -> None:
        err = bad  # callable
        fad, p_l, ctl = self.fad, self.power_loaded, self.control
        if self.min_flow is None:
            if ctl == "vsd":
                raise err("a vsd compressor needs min_flow (the delivery at minimum speed)", "min_flow")  # type: ignore[operator]
            self.min_flow = PARTLOAD[ctl][0] * fad
        if self.power_at_min_flow is None:
            if ctl == "vsd":
                raise err("a vsd compressor needs power_at_min_flow", "power_at_min_flow")  # type: ignore[operator]
            # the control's default straight part-load line (airtank.system.partload)
            _, a = PARTLOAD[ctl]
            self.power_at_min_flow = p_l * (a + (1.0 - a) * self.min_flow / fad)
        qmin = self.min_flow
        if ctl == "centrifugal" and not qmin > 0:
            raise err("a centrifugal compressor needs a positive min_flow (the surge-line flow)", "min_flow")  # type: ignore[operator]
        if not 0 <= qmin < fad:
            raise err(f"min_flow {qmin:g} kg/s must lie in [0, fad = {fad:g} kg/s)", "min_flow")  # type: ignore[operator]
        pf = self.load_pressure if self.full_flow_pressure is None else self.full_flow_pressure
        if self.min_flow_pressure is None:
            # centrifugal: the IGV reach the surge line half way up the band, the blow-off
            # valve opens over the upper half
            pm = (0.5 * (pf + self.unload_pressure) if ctl == "centrifugal" else self.unload_pressure)
        else:
            pm = self.min_flow_pressure
        self.full_flow_pressure, self.min_flow_pressure = pf, pm
        if not pf < pm:
            raise err(f"full_flow_pressure {pf:g} Pa(a) must be below min_flow_pressure {pm:g} Pa(a)",  # type: ignore[operator]
                      "full_flow_pressure")
        if pm > self.unload_pressure or (ctl == "centrifugal" and pm >= self.unload_pressure):
            raise err(f"min_flow_pressure {pm:g} Pa(a) must {'be below' if ctl == 'centrifugal' else 'not exceed'} "  # type: ignore[operator]
                      f"unload_pressure {self.unload_pressure:g} Pa(a)", "min_flow_pressure")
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
        flow_pts = [(pf, fad), (pm, qmin)]
        if ctl == "centrifugal":
            # blow-off: the machine keeps compressing the surge flow at the surge power and
            # vents what the plant does not take; delivered flow falls to 0 at cut-out
            flow_pts.append((self.unload_pressure, 0.0))
            pts.insert(0, (0.0, float(self.power_at_min_flow)))
        self.flow_curve = tuple(flow_pts)
        self.power_points = tuple(pts)
        self.breakpoints, self.segments = _affine_segments(self.flow_curve, self.power_points)

    def _build_pi(self, bad: object) -> None:
        err = bad  # callable
        sp = self.setpoint
        assert sp is not None
        if not self.load_pressure < sp < self.unload_pressure:
            raise err(f"setpoint {sp:g} Pa(a) must lie between load_pressure {self.load_pressure:g} Pa(a) "  # type: ignore[operator]
                      f"(start) and unload_pressure {self.unload_pressure:g} Pa(a) (stop)", "setpoint")
        if self.proportional_band is None:
            self.proportional_band = 0.5e5
        if self.integral_time is None:
            self.integral_time = 20.0
        for key in ("proportional_band", "integral_time"):
            v = getattr(self, key)
            if not (math.isfinite(v) and v > 0):
                raise err(f"{key} must be positive and finite, got {v!r}", key)  # type: ignore[operator]

    @property
    def pi(self) -> bool:
        """True for a ``vsd`` with a PI pressure controller (``setpoint`` given)."""
        return self.setpoint is not None

    def power_of_flow(self, q: float) -> float:
        """Power when loaded and delivering ``q`` [W] (the power-vs-flow curve)."""
        pts = self.power_points
        if not pts:
            return self.power_loaded
        if q <= pts[0][0]:
            return pts[0][1]
        for (qa, wa), (qb, wb) in itertools.pairwise(pts):
            if q <= qb:
                return wa + (wb - wa) * (q - qa) / (qb - qa)
        return pts[-1][1]

    def flow_at(self, p: float) -> float:
        """Delivery when loaded at receiver pressure ``p`` [kg/s]."""
        q0, q1, _, _ = self.segments[bisect.bisect_right(self.breakpoints, p)]
        return q0 + q1 * p

    def power_at(self, p: float) -> float:
        """Power when loaded at receiver pressure ``p`` [W]."""
        _, _, w0, w1 = self.segments[bisect.bisect_right(self.breakpoints, p)]
        return w0 + w1 * p


def _affine_segments(flow_pts: tuple[tuple[float, float], ...], power_pts: tuple[tuple[float, float], ...],
                     ) -> tuple[tuple[float, ...], tuple[tuple[float, float, float, float], ...]]:
    """Breakpoints [Pa] and per-segment ``(q0, q1, P0, P1)`` of a piecewise-linear delivery
    vs pressure (``flow_pts``: (p, q), p increasing, q decreasing) combined with a
    piecewise-linear power vs delivery (``power_pts``: (q, P), q increasing)."""
    bps: list[float] = []
    pieces: list[tuple[float, float, float, float]] = []  # (p_a, p_b, a, b) with q = a + b p
    for (pa, qa), (pb, qb) in itertools.pairwise(flow_pts):
        b = -(qa - qb) / (pb - pa)
        pieces.append((pa, pb, qa - b * pa, b))
        bps.append(pa)
        for q, _ in power_pts[::-1]:
            if qb < q < qa:
                bps.append(pa + (qa - q) / (qa - qb) * (pb - pa))
    bps.append(flow_pts[-1][0])

    def power_piece(q: float) -> tuple[float, float, float]:
        # (q_lo, P_lo, slope) of the power piece containing q
        for (qa, wa), (qb, wb) in itertools.pairwise(power_pts):
            if q <= qb:
                return qa, wa, (wb - wa) / (qb - qa)
        (qa, wa), (qb, wb) = power_pts[-2], power_pts[-1]
        return qa, wa, (wb - wa) / (qb - qa)

    def pw(q: float) -> float:
        q_lo, w_lo, s = power_piece(q)
        return w_lo + s * (q - q_lo)

    q_first, q_last = flow_pts[0][1], flow_pts[-1][1]
    segs: list[tuple[float, float, float, float]] = [(q_first, 0.0, pw(q_first), 0.0)]
    for pa, pb in itertools.pairwise(bps):
        mid = 0.5 * (pa + pb)
        _, _, a, b = next(pc for pc in pieces if pc[0] <= mid <= pc[1])
        q_lo, w_lo, s = power_piece(a + b * mid)
        segs.append((a, b, w_lo + s * (a - q_lo), s * b))
    segs.append((q_last, 0.0, pw(q_last), 0.0))
    return tuple(bps), tuple(segs)


class Machine:
    """Run-time state of one compressor: control state machine and accumulators."""

    __slots__ = (
        "E_J",
        "blow_extra_J",
        "c",
        "load_times",
        "loads",
        "m_kg",
        "min_start_interval",
        "p_at_unload_W",
        "pi_u",
        "pi_w",
        "seg",
        "seq",
        "starts",
        "state",
        "t_last_start",
        "t_loaded",
        "t_state",
        "t_timer",
        "t_unl",
        "xi",
    )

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
        # PI vsd: integrator state (speed fraction), current speed fraction and power; seg is
        # the mode: 0 full speed, 1 PI modulating, 2 minimum speed
        self.xi = 0.0
        self.pi_u = 1.0
        self.pi_w = c.power_loaded
        self.seq: Any = None  # a shared-band sequencer (airtank.system.sequencer) gating load/unload

    @property
    def state_name(self) -> str:
        return STATE_NAMES[self.state]

    def coeffs(self) -> tuple[float, float, float, float]:
        """(q0 [kg/s], q1 [kg/(s Pa)], P0 [W], P1 [W/Pa]) of the current state."""
        s = self.state
        if s == LOADED:
            if self.c.pi:
                return (self.c.fad * self.pi_u, 0.0, self.pi_w, 0.0)
            return self.c.segments[self.seg]
        if s == OFF:
            return (0.0, 0.0, 0.0, 0.0)
        return (0.0, 0.0, self.c.power_unloaded, 0.0)

    def thresholds(self, t: float) -> tuple[float, float, float]:
        """(lower p [Pa], upper p [Pa], next timer [s]) that end the current state."""
        lo, hi, tt = self._thresholds(t)
        sq = self.seq
        if sq is not None:
            s = self.state
            if s in (OFF, UNLOADED) and not sq.may_load(self, t):
                lo = -_INF
            elif s == LOADED and not sq.may_unload(self, t) and hi >= self.c.unload_pressure:
                hi = _INF
            tt = min(tt, sq.next_time(t))
        return lo, hi, tt

    def _thresholds(self, t: float) -> tuple[float, float, float]:
        c, s = self.c, self.state
        if s == LOADED and c.pi:
            t_ok = self.t_loaded + c.min_load_time
            if t >= t_ok:
                return -_INF, c.unload_pressure, _INF
            return -_INF, _INF, t_ok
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
        c = self.c
        if c.pi:  # a VSD starts at minimum speed; the PI controller takes it from there
            assert c.setpoint is not None and c.proportional_band is not None and c.min_flow is not None
            self.seg = 1
            self.pi_u = c.min_flow / c.fad
            self.xi = self.pi_u - (c.setpoint - p) / c.proportional_band
            self.pi_w = c.power_of_flow(c.min_flow)
        self.loads += 1
        self.load_times.append(t)

    def _leave_unloaded(self, t: float) -> None:
        if self.state != UNLOADED:
            return
        self.blow_extra_J += blowdown_energy(self.p_at_unload_W - self.c.power_unloaded,
                                             t - self.t_unl, self.c.blowdown_time)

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
        sq = self.seq
        if s == LOADED:
            if (p >= c.unload_pressure and t >= self.t_loaded + c.min_load_time
                    and (sq is None or sq.may_unload(self, t))):
                if sq is not None:
                    sq.changed(t)
                if c.run_on_time <= 0:
                    self.state = OFF
                else:
                    self.state = UNLOADED
                    self.t_unl = t
                    self.p_at_unload_W = self.pi_w if c.pi else c.power_at(p)
                return True
            if c.pi:
                return False
            seg = self._seg_for(p, sgn)
            if seg != self.seg:
                self.seg = seg
                return True
            return False
        if s == UNLOADED:
            if p <= c.load_pressure and (sq is None or sq.may_load(self, t)):
                if sq is not None:
                    sq.changed(t)
                self._enter_loaded(p, t, sgn)
                return True
            if t >= self.t_unl + c.run_on_time:
                self._leave_unloaded(t)
                self.state = OFF
                return True
            return False
        if s == OFF:
            if (p <= c.load_pressure and t >= self.t_last_start + self.min_start_interval
                    and (sq is None or sq.may_load(self, t))):
                if sq is not None:
                    sq.changed(t)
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
