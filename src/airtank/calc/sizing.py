r"""Receiver sizing: the review's eqs. (1)–(5) and the audit methods of REFERENCE.md §4.

Every method is the same isothermal balance of free air: a receiver of volume ``V``
whose pressure falls by ``Δp`` releases the free-air volume

.. math:: D = V \, \Delta p / p_a

(measured at the atmospheric pressure ``p_a`` and the tank temperature).  The methods
differ in how the free air ``D`` to be supplied is found: given directly (*general*),
``t·Q`` for an event of duration ``t`` (*dedicated storage*, review eq. 3), ``t·(Q − q_m)``
when a metering valve refills at ``q_m`` (*metered storage*), ``(L/v)·Q`` while the
pressure wave travels the distance ``L`` to the compressor room (*bridging*), or the
load/unload balance of a compressor (review eq. 1, *cycle*).

Units: volumes [m³], pressures [Pa abs] (differences [Pa]), flows are free-air volume
flows [m³/s] at ``p_atm`` (and the tank temperature), times [s], cycle rates [1/s].
The temperature is taken constant (review §2: "the influence of temperature is ignored
in the technical calculations"); the results are therefore isothermal figures.

>>> round(general_volume(150 * 0.3048**3, 3 * 6894.757, p_atm=14.7 * 6894.757) / 0.003785411784, 1)
5498.2
"""

from __future__ import annotations

from typing import Any

import numpy as np

from airtank._check import arr, below, out, pa_check
from airtank.constants import P_ATM_DEFAULT
from airtank.errors import InputError

__all__ = [
    "bridging_volume",
    "cycle_receiver",
    "cycle_times",
    "dedicated_duration",
    "dedicated_pressure_end",
    "dedicated_volume",
    "demand_drop_rate",
    "demand_drop_time",
    "demand_volume",
    "general_dp",
    "general_free_air",
    "general_volume",
    "loadunload_cycles",
    "loadunload_dp",
    "loadunload_volume",
    "mass_change",
    "metered_net_flow",
    "metered_volume",
    "usable_free_air",
]


def _end_above_atm(p_end: np.ndarray, pa: np.ndarray) -> None:
    if np.any(p_end < pa):
        raise InputError(f"the end pressure {float(np.min(p_end)) / 1e5:.6g} bar(a) is below the atmospheric "
                         f"pressure {float(np.min(pa)) / 1e5:.6g} bar(a): a receiver delivers no air below "
                         "it; check gauge/absolute, e.g. '5.5 bar(g)'", param="p_end")


def _dp(dp: Any) -> np.ndarray:
    return arr(dp, "dp", what="allowed pressure drop", unit="Pa", positive=True)


def _pair(p_start: Any, p_end: Any) -> tuple[np.ndarray, np.ndarray]:
    p1 = arr(p_start, "p_start", what="start pressure", unit="Pa abs", positive=True)
    p2 = arr(p_end, "p_end", what="end pressure", unit="Pa abs", positive=True)
    below(p2, p1, "the end pressure", "the start pressure", param="p_end",
          hint="the tank supplies air while its pressure falls; swap the two or raise --p-start")
    return p1, p2


# --- general ---------------------------------------------------------------------------
def general_volume(free_air: Any, dp: Any, p_atm: Any = P_ATM_DEFAULT) -> Any:
    r"""Receiver volume that supplies the free-air volume ``free_air`` within a drop ``dp``.

    .. math:: V = D \, p_a / \Delta p

    (REFERENCE.md §4 "general"; US DOE sourcebook / MEASUR receiver-tank calculator.)

    Parameters
    ----------
    free_air : float or array — free-air volume to be supplied from storage [m³ at p_atm]
    dp : float or array — allowed pressure drop of the receiver [Pa]
    p_atm : float — atmospheric pressure [Pa abs]

    Returns
    -------
    V : receiver volume [m³]

    >>> general_volume(1.0, 1e5, p_atm=1e5)
    1.0
    """
    D = arr(free_air, "demand", what="free-air volume", unit="m³", nonnegative=True)
    return out(D * pa_check(p_atm) / _dp(dp))


def general_free_air(V: Any, dp: Any, p_atm: Any = P_ATM_DEFAULT) -> Any:
    """Free-air volume [m³ at p_atm] a receiver of ``V`` [m³] releases over a drop ``dp`` [Pa].

    >>> general_free_air(0.5, 2e5, p_atm=1e5)
    1.0
    """
    v = arr(V, "volume", what="receiver volume", unit="m³", positive=True)
    return out(v * _dp(dp) / pa_check(p_atm))


def general_dp(V: Any, free_air: Any, p_atm: Any = P_ATM_DEFAULT) -> Any:
    """Pressure drop [Pa] of a receiver ``V`` [m³] that delivers ``free_air`` [m³ at p_atm].

    >>> general_dp(1.0, 2.0, p_atm=1e5)
    200000.0
    """
    v = arr(V, "volume", what="receiver volume", unit="m³", positive=True)
    D = arr(free_air, "demand", what="free-air volume", unit="m³", nonnegative=True)
    return out(D * pa_check(p_atm) / v)


# --- review eqs. (3)-(5) -----------------------------------------------------------------
def demand_volume(demand: Any, duration: Any, dp: Any, p_atm: Any = P_ATM_DEFAULT) -> Any:
    r"""Review eq. (3): volume for an average demand ``q_d`` over ``t`` within ``Δp``.

    .. math:: V = \frac{p_a}{p_1 - p_2} q_d t

    Parameters
    ----------
    demand : free-air flow drawn from the receiver [m³/s at p_atm]
    duration : time the receiver alone must supply it [s]
    dp : allowed pressure drop p1 − p2 [Pa]
    p_atm : atmospheric pressure [Pa abs]

    >>> round(demand_volume(1.0 / 60, 60.0, 1e5, p_atm=1e5), 12)
    1.0
    """
    q = arr(demand, "demand", what="demand", unit="m³/s", nonnegative=True)
    t = arr(duration, "duration", what="duration", unit="s", nonnegative=True)
    return out(pa_check(p_atm) * q * t / _dp(dp))


def demand_drop_time(V: Any, dp: Any, demand: Any, p_atm: Any = P_ATM_DEFAULT) -> Any:
    r"""Review eq. (4): time [s] until the pressure has fallen by ``Δp``, :math:`t = V Δp/(p_a q_d)`.

    >>> demand_drop_time(1.0, 1e5, 0.5, p_atm=1e5)
    2.0
    """
    v = arr(V, "volume", what="receiver volume", unit="m³", positive=True)
    q = arr(demand, "demand", what="demand", unit="m³/s", positive=True)
    return out(v * _dp(dp) / (pa_check(p_atm) * q))


def demand_drop_rate(V: Any, demand: Any, p_atm: Any = P_ATM_DEFAULT) -> Any:
    r"""Review eq. (5): rate of pressure fall [Pa/s], :math:`Δp/t = (p_a/V) q_d = K q_d`.

    >>> demand_drop_rate(2.0, 0.01, p_atm=1e5)
    500.0
    """
    v = arr(V, "volume", what="receiver volume", unit="m³", positive=True)
    q = arr(demand, "demand", what="demand", unit="m³/s", nonnegative=True)
    return out(pa_check(p_atm) / v * q)


# --- dedicated / metered storage -------------------------------------------------------
def dedicated_volume(duration: Any, flow: Any, p_start: Any, p_end: Any,
                     p_atm: Any = P_ATM_DEFAULT) -> Any:
    r"""Dedicated storage: :math:`V = t\,Q\,p_a/(p_i - p_f)` (REFERENCE.md §4, review eq. 3).

    Parameters
    ----------
    duration : length of the event [s]
    flow : free-air flow of the event [m³/s at p_atm]
    p_start, p_end : receiver pressure at the start and the lowest acceptable pressure [Pa abs]
    p_atm : atmospheric pressure [Pa abs]

    >>> round(dedicated_volume(60.0, 1.0 / 60, 8e5, 6e5, p_atm=1e5), 12)
    0.5
    """
    t = arr(duration, "duration", what="duration", unit="s", nonnegative=True)
    q = arr(flow, "flow", what="flow", unit="m³/s", nonnegative=True)
    p1, p2 = _pair(p_start, p_end)
    pa = pa_check(p_atm)
    _end_above_atm(p2, pa)
    return out(t * q * pa / (p1 - p2))


def dedicated_duration(V: Any, flow: Any, p_start: Any, p_end: Any,
                       p_atm: Any = P_ATM_DEFAULT) -> Any:
    """Time [s] a receiver ``V`` [m³] supplies ``flow`` [m³/s at p_atm] from p_start to p_end.

    >>> dedicated_duration(0.5, 1.0 / 60, 8e5, 6e5, p_atm=1e5)
    60.0
    """
    v = arr(V, "volume", what="receiver volume", unit="m³", positive=True)
    q = arr(flow, "flow", what="flow", unit="m³/s", positive=True)
    p1, p2 = _pair(p_start, p_end)
    pa = pa_check(p_atm)
    _end_above_atm(p2, pa)
    return out(v * (p1 - p2) / (pa * q))


def dedicated_pressure_end(V: Any, duration: Any, flow: Any, p_start: Any,
                           p_atm: Any = P_ATM_DEFAULT) -> Any:
    """Pressure [Pa abs] left in a receiver ``V`` after supplying ``flow`` for ``duration``.

    Raises InputError when the receiver would be emptied to atmospheric pressure before.

    >>> dedicated_pressure_end(0.5, 60.0, 1.0 / 60, 8e5, p_atm=1e5)
    600000.0
    """
    v = arr(V, "volume", what="receiver volume", unit="m³", positive=True)
    t = arr(duration, "duration", what="duration", unit="s", nonnegative=True)
    q = arr(flow, "flow", what="flow", unit="m³/s", nonnegative=True)
    p1 = arr(p_start, "p_start", what="start pressure", unit="Pa abs", positive=True)
    pa = pa_check(p_atm)
    p2 = p1 - pa * q * t / v
    if np.any(p2 <= pa):
        raise InputError("the receiver would fall to atmospheric pressure before the end of the "
                         "event: use a larger --volume, a shorter --duration or a higher --p-start",
                         param="duration")
    return out(p2)


def metered_volume(duration: Any, flow: Any, metered_flow: Any, p_start: Any, p_end: Any,
                   p_atm: Any = P_ATM_DEFAULT) -> Any:
    r"""Metered storage: :math:`V = t\,(Q - q_m)\,p_a/(p_i - p_f)` (REFERENCE.md §4).

    The receiver is refilled through a metering valve at ``metered_flow`` while the event
    draws ``flow``; only the difference comes out of storage.

    >>> round(metered_volume(60.0, 2.0 / 60, 1.0 / 60, 8e5, 6e5, p_atm=1e5), 12)
    0.5
    """
    return dedicated_volume(duration, metered_net_flow(flow, metered_flow), p_start, p_end, p_atm)


def metered_net_flow(flow: Any, metered_flow: Any) -> Any:
    """Flow [m³/s] drawn from storage when a metering valve refills at ``metered_flow``.

    Use it with :func:`dedicated_duration` / :func:`dedicated_pressure_end` to solve the
    metered method for the time or the end pressure.

    >>> metered_net_flow(0.3, 0.1)
    0.19999999999999998
    """
    q = arr(flow, "flow", what="flow", unit="m³/s", nonnegative=True)
    qm = arr(metered_flow, "metered_flow", what="metered refill flow", unit="m³/s", nonnegative=True)
    if np.any(qm >= q):
        raise InputError("metered refill flow is not below the event flow: the receiver never "
                         "empties, no storage is needed; lower --metered-flow or check --flow",
                         param="metered_flow")
    return out(q - qm)


def bridging_volume(distance: Any, velocity: Any, flow: Any, dp: Any,
                    p_atm: Any = P_ATM_DEFAULT) -> Any:
    r"""Bridging a compressor's reaction delay: :math:`V = (L/v)\,Q\,p_a/\Delta p`.

    The demand change must travel the pipe length ``L`` to the compressor room at the
    speed ``v`` before the compressor reacts; the receiver supplies ``Q`` meanwhile
    (REFERENCE.md §4, MEASUR "bridging compressor reaction delay").

    Parameters
    ----------
    distance : pipe distance to the compressor room [m]
    velocity : speed at which the signal/air travels [m/s]
    flow : free-air flow to be bridged [m³/s at p_atm]
    dp : allowed pressure drop [Pa]

    >>> round(bridging_volume(100.0, 10.0, 0.1, 1e5, p_atm=1e5), 12)
    1.0
    """
    L = arr(distance, "distance", what="distance", unit="m", nonnegative=True)
    v = arr(velocity, "velocity", what="velocity", unit="m/s", positive=True)
    q = arr(flow, "flow", what="flow", unit="m³/s", nonnegative=True)
    return out(L / v * q * pa_check(p_atm) / _dp(dp))


# --- load/unload compressor: review eqs. (1)-(2) ----------------------------------------
def _lu(capacity: Any, demand: Any) -> tuple[np.ndarray, np.ndarray]:
    qc = arr(capacity, "capacity", what="compressor capacity", unit="m³/s", positive=True)
    qr = arr(demand, "demand", what="demand", unit="m³/s", positive=True)
    if np.any(qr >= qc):
        raise InputError("demand is not below the compressor capacity: the compressor never "
                         "unloads (σ = q_r/q_c must be below 1); lower --demand or raise --capacity",
                         param="demand")
    return qc, qr


def _band(p_max: Any, p_min: Any) -> np.ndarray:
    p1 = arr(p_max, "p_max", what="cut-out pressure", unit="Pa abs", positive=True)
    p2 = arr(p_min, "p_min", what="cut-in pressure", unit="Pa abs", positive=True)
    below(p2, p1, "the cut-in pressure --p-min", "the cut-out pressure --p-max", param="p_min",
          hint="the compressor loads at p_min and unloads at p_max")
    return p1 - p2


def loadunload_volume(capacity: Any, demand: Any, cycles: Any, p_max: Any, p_min: Any,
                      p_atm: Any = P_ATM_DEFAULT) -> Any:
    r"""Review eq. (1): receiver volume for a load/unload compressor.

    .. math:: V = \frac{p_a\, q_c\, (\sigma - \sigma^2)}{f_c\,(p_{max} - p_{min})},
              \qquad \sigma = q_r/q_c \quad (2)

    written in SI (the review's factor 60 converts m³/min and 1/h).  It follows from the
    cycle time ``t_load + t_unload = 1/f_c`` with ``t_unload = VΔp/(p_a q_r)`` and
    ``t_load = VΔp/(p_a (q_c − q_r))``; the need is largest at σ = 0.5.

    Parameters
    ----------
    capacity : compressor free-air delivery q_c [m³/s at p_atm]
    demand : average free-air demand q_r [m³/s at p_atm], below q_c
    cycles : allowed load/unload cycles f_c [1/s] (30/h = 30/3600)
    p_max, p_min : cut-out and cut-in pressures [Pa abs]

    >>> round(loadunload_volume(10 / 60, 5 / 60, 30 / 3600, 8e5, 7e5, p_atm=1e5), 12)  # σ = 0.5
    5.0
    """
    qc, qr = _lu(capacity, demand)
    f = arr(cycles, "cycles", what="allowed cycles", unit="1/s", positive=True)
    s = qr / qc
    return out(pa_check(p_atm) * qc * (s - s * s) / (f * _band(p_max, p_min)))


def loadunload_cycles(V: Any, capacity: Any, demand: Any, p_max: Any, p_min: Any,
                      p_atm: Any = P_ATM_DEFAULT) -> Any:
    """Eq. (1) solved for the cycle rate f_c [1/s] of a receiver ``V`` [m³].

    >>> round(loadunload_cycles(5.0, 10 / 60, 5 / 60, 8e5, 7e5, p_atm=1e5) * 3600, 9)
    30.0
    """
    v = arr(V, "volume", what="receiver volume", unit="m³", positive=True)
    qc, qr = _lu(capacity, demand)
    s = qr / qc
    return out(pa_check(p_atm) * qc * (s - s * s) / (v * _band(p_max, p_min)))


def loadunload_dp(V: Any, capacity: Any, demand: Any, cycles: Any,
                  p_atm: Any = P_ATM_DEFAULT) -> Any:
    """Eq. (1) solved for the pressure band p_max − p_min [Pa].

    >>> round(loadunload_dp(5.0, 10 / 60, 5 / 60, 30 / 3600, p_atm=1e5), 6)
    100000.0
    """
    v = arr(V, "volume", what="receiver volume", unit="m³", positive=True)
    qc, qr = _lu(capacity, demand)
    f = arr(cycles, "cycles", what="allowed cycles", unit="1/s", positive=True)
    s = qr / qc
    return out(pa_check(p_atm) * qc * (s - s * s) / (v * f))


def cycle_times(V: Any, capacity: Any, demand: Any, dp: Any,
                p_atm: Any = P_ATM_DEFAULT) -> tuple[Any, Any]:
    r"""Load and unload times [s] of a load/unload compressor on a receiver ``V`` [m³].

    .. math:: t_{load} = \frac{V\Delta p}{p_a (q_c - q_r)}, \qquad
              t_{unload} = \frac{V\Delta p}{p_a q_r}

    >>> cycle_times(1.0, 0.2, 0.1, 1e5, p_atm=1e5)
    (10.0, 10.0)
    """
    v = arr(V, "volume", what="receiver volume", unit="m³", positive=True)
    qc, qr = _lu(capacity, demand)
    stored = v * _dp(dp) / pa_check(p_atm)
    return out(stored / (qc - qr)), out(stored / qr)


def cycle_receiver(capacity: Any, t_load: Any, t_unload: Any, dp: Any,
                   p_atm: Any = P_ATM_DEFAULT) -> tuple[Any, Any]:
    r"""Receiver volume [m³] and demand [m³/s] from measured load and unload times.

    Inverts :func:`cycle_times`: the free air stored in the band, ``VΔp/p_a``, is
    refilled at ``q_c − q_r`` during ``t_load`` and drawn at ``q_r`` during ``t_unload``:

    .. math:: q_r = q_c \frac{t_{load}}{t_{load} + t_{unload}}, \qquad
              V = \frac{p_a}{\Delta p} q_c \frac{t_{load}\, t_{unload}}{t_{load} + t_{unload}}

    The demand share ``t_load/(t_load + t_unload)`` is also the leak share of the
    load/unload timing test (:func:`airtank.calc.leaks.timing_leak`).

    >>> cycle_receiver(0.2, 10.0, 10.0, 1e5, p_atm=1e5)
    (1.0, 0.1)
    """
    qc = arr(capacity, "capacity", what="compressor capacity", unit="m³/s", positive=True)
    tl = arr(t_load, "load_time", what="load time", unit="s", positive=True)
    tu = arr(t_unload, "unload_time", what="unload time", unit="s", positive=True)
    V = pa_check(p_atm) / _dp(dp) * qc * tl * tu / (tl + tu)
    return out(V), out(qc * tl / (tl + tu))


# --- usable capacity -------------------------------------------------------------------
def usable_free_air(V: Any, p_start: Any, p_end: Any, p_atm: Any = P_ATM_DEFAULT) -> Any:
    r"""Usable capacity: free air [m³ at p_atm] released between two pressures.

    .. math:: D = V (p_{start} - p_{end}) / p_a

    (isothermal; MEASUR's "usable capacity" with 14.7 psia replaced by ``p_atm``).

    >>> usable_free_air(1.0, 8e5, 6e5, p_atm=1e5)
    2.0
    """
    v = arr(V, "volume", what="receiver volume", unit="m³", positive=True)
    p1, p2 = _pair(p_start, p_end)
    return out(v * (p1 - p2) / pa_check(p_atm))


def mass_change(V: Any, p1: Any, T1: Any, p2: Any, T2: Any, R: float | None = None) -> Any:
    r"""Review eq. (6): change of the air mass in a rigid tank between two states [kg].

    .. math:: \Delta m = \frac{V}{R}\left(\frac{p_2}{T_2} - \frac{p_1}{T_1}\right)

    (ideal gas; positive = air added).  Unlike the sizing methods above, the temperature
    of each state counts: a tank charged hot and read again after it has cooled holds the
    same mass at a lower pressure.

    Parameters
    ----------
    V : tank volume [m³]
    p1, T1 : first state [Pa abs], [K]
    p2, T2 : second state [Pa abs], [K]
    R : specific gas constant [J/(kg K)] (default air, 287.05)

    >>> round(mass_change(1.0, 1e5, 293.15, 8e5, 293.15), 4)     # 1 m³, 1 -> 8 bar(a), 20 °C
    8.3186
    """
    from airtank.constants import R_AIR

    Vv = arr(V, "volume", what="volume", unit="m³", positive=True)
    a = arr(p1, "p_start", what="first pressure", unit="Pa abs", positive=True)
    b = arr(p2, "p_end", what="second pressure", unit="Pa abs", positive=True)
    t1 = arr(T1, "T_start", what="first temperature", unit="K", positive=True)
    t2 = arr(T2, "T_end", what="second temperature", unit="K", positive=True)
    r = R_AIR if R is None else float(R)
    return out(Vv / r * (b / t2 - a / t1))
