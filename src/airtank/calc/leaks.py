r"""Compressed-air leaks: tests, orifice estimate and their cost (review eqs. 18–35).

Leak flows are free-air volume flows [m³/s at ``p_atm`` and the tank temperature] unless
a function says otherwise; mass flows are [kg/s]; pressures [Pa abs]; times [s].

Test methods:

* pressure decay (eq. 18, with the polytropic index of eq. 25 and the optional US
  practice factor 1.25): :func:`decay_leak`;
* load/unload timing (REFERENCE.md §4): :func:`timing_leak`;
* the review's two-interval methods, logarithmic (eqs. 28–32) and linear (eqs. 33–35):
  :func:`two_interval_log`, :func:`two_interval_linear`;
* the orifice estimate (isentropic nozzle with a discharge coefficient):
  :func:`orifice_leak`; the bag test: :func:`bag_leak`;
* leak power, annual energy, cost and CO₂ (eqs. 19–22): :func:`leak_cost`.

At 100 psig and C_d = 1 a 1/8 in hole passes about 26 scfm (REFERENCE.md §4):

>>> from airtank.constants import INCH, PSI, RHO_SCF, CUBIC_FOOT
>>> qm = orifice_leak(INCH / 8, 100 * PSI + 14.7 * PSI, cd=1.0, T=293.15, p_atm=14.7 * PSI)
>>> round(qm / RHO_SCF / CUBIC_FOOT * 60, 1)
26.0
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from airtank._check import arr, below, out, pa_check
from airtank.constants import KAPPA_AIR, P_ATM_DEFAULT, R_AIR, T_AMB_DEFAULT
from airtank.errors import InputError

__all__ = [
    "PRACTICE_FACTOR",
    "bag_leak",
    "decay_leak",
    "leak_cost",
    "log_decay_flow",
    "nozzle_mass_flow",
    "orifice_leak",
    "timing_leak",
    "two_interval_linear",
    "two_interval_log",
]

#: US practice factor for the pressure-decay test (REFERENCE.md §4): corrects for the
#: lower leak flow at the lower pressure when p_end is about half of p_start.
PRACTICE_FACTOR = 1.25


def nozzle_mass_flow(area: Any, p0: Any, T0: Any, p_back: Any, kappa: float = KAPPA_AIR,
                     R: float = R_AIR) -> Any:
    r"""Isentropic (ideal) nozzle mass flow [kg/s] of a perfect gas, choked or subsonic.

    .. math::
        \dot m = A p_0 \sqrt{\frac{2\kappa}{(\kappa-1) R T_0}
                 \left[r^{2/\kappa} - r^{(\kappa+1)/\kappa}\right]},
        \quad r = \max\!\left(\frac{p_b}{p_0},
                 \left(\frac{2}{\kappa+1}\right)^{\kappa/(\kappa-1)}\right)

    (de Saint-Venant–Wantzel).  Choked below the critical ratio 0.528 (κ = 1.4), where
    :math:`\dot m = A p_0 \sqrt{\kappa/(R T_0)}\,(2/(\kappa+1))^{(\kappa+1)/(2(\kappa-1))}`.

    Parameters
    ----------
    area : float or array_like
        Throat area [m²].
    p0 : float or array_like
        Upstream stagnation pressure [Pa abs].
    T0 : float or array_like
        Upstream stagnation temperature [K].
    p_back : float or array_like
        Downstream (back) pressure [Pa abs].
    kappa : float
        Ratio of specific heats [-], > 1 (1.4 for air).
    R : float
        Specific gas constant [J/(kg·K)].

    Returns
    -------
    float or numpy.ndarray
        Mass flow [kg/s].

    References
    ----------
    The isentropic nozzle of ISO 6358-1 (its ideal limit C·ρ₀ with b = 0.528) and of
    REFERENCE.md §4 (the orifice leak table).

    Examples
    --------
    >>> round(nozzle_mass_flow(1e-6, 1e6, 293.15, 1e5) * 1e3, 4)   # g/s through 1 mm²
    2.3605
    """
    A = arr(area, "area", what="area", unit="m²", nonnegative=True)
    p = arr(p0, "pressure", what="upstream pressure", unit="Pa abs", positive=True)
    T = arr(T0, "temperature", what="temperature", unit="K", positive=True)
    pb = arr(p_back, "p_atm", what="back pressure", unit="Pa abs", positive=True)
    if not (np.isfinite(kappa) and kappa > 1.0):
        raise InputError(f"ratio of specific heats must exceed 1, got {kappa:g}", param="kappa")
    b = (2.0 / (kappa + 1.0)) ** (kappa / (kappa - 1.0))
    r = np.clip(pb / p, b, 1.0)
    psi = np.sqrt(2.0 * kappa / (kappa - 1.0) * (r ** (2.0 / kappa) - r ** ((kappa + 1.0) / kappa)))
    return out(A * p * psi / np.sqrt(R * T))


def orifice_leak(diameter: Any, p: Any, cd: Any = 1.0, T: Any = T_AMB_DEFAULT,
                 p_atm: Any = P_ATM_DEFAULT) -> Any:
    r"""Leak mass flow [kg/s] through a round hole of ``diameter`` at line pressure ``p``.

    :math:`\dot m = C_d \cdot \dot m_{ideal}(\pi d^2/4, p, T, p_a)` with
    :func:`nozzle_mass_flow`.  C_d ≈ 0.61 for a sharp-edged hole, 0.97 well rounded,
    1 for the figures tabulated at "C_d = 1" (REFERENCE.md §4).

    Parameters
    ----------
    diameter : float or array_like
        Hole diameter [m].
    p : float or array_like
        Line pressure upstream of the hole [Pa abs].
    cd : float or array_like
        Discharge coefficient [-], 0 < C_d ≤ 1.
    T : float or array_like
        Air temperature in the line [K].
    p_atm : float or array_like
        Pressure outside [Pa abs].

    Returns
    -------
    float or numpy.ndarray
        Leak mass flow [kg/s].

    Examples
    --------
    >>> round(orifice_leak(0.001, 8e5, cd=0.61, T=293.15, p_atm=1e5) * 1e3, 4)
    0.9047
    """
    d = arr(diameter, "diameter", what="hole diameter", unit="m", positive=True)
    c = arr(cd, "cd", what="discharge coefficient", unit="")
    if np.any((c <= 0) | (c > 1)):
        raise InputError(f"discharge coefficient must lie in (0, 1] (0.61 sharp-edged, 0.97 "
                         f"rounded), got {float(np.ravel(c)[0]):g}", param="cd")
    pa = pa_check(p_atm)
    pp = arr(p, "pressure", what="line pressure", unit="Pa abs", positive=True)
    if np.any(pp <= pa):
        raise InputError("line pressure is not above the atmospheric pressure: nothing leaks; "
                         "give it as gauge, e.g. '7 bar(g)'", param="pressure")
    return out(c * np.asarray(nozzle_mass_flow(math.pi / 4 * d * d, pp, T, pa)))


def decay_leak(V: Any, p_start: Any, p_end: Any, duration: Any, p_atm: Any = P_ATM_DEFAULT,
               n: Any = 1.0, factor: Any = 1.0) -> Any:
    r"""Pressure-decay test, review eqs. (18) and (25): leak free-air flow [m³/s at p_atm].

    .. math:: q_L = k\,\frac{V (p_1 - p_2)}{n\, p_a\, t}

    with all consumers shut off.  ``n`` is the polytropic index of the gas in the
    receiver during the test (1 when it stays at ambient temperature, the review's
    eq. 18; up to κ = 1.4 for a fast adiabatic test, eq. 25).  ``factor`` k = 1.25 is the US
    practice factor (:data:`PRACTICE_FACTOR`) for a test from p₁ to about p₁/2.

    Parameters
    ----------
    V : float or array_like
        Volume of receiver plus piping under test [m³].
    p_start, p_end : float or array_like
        Pressures at the start and end of the test [Pa abs].
    duration : float or array_like
        Test duration [s].
    p_atm : float or array_like
        Atmospheric pressure [Pa abs], the reference state of the free air.
    n : float or array_like
        Polytropic index [-], 1 ≤ n ≤ 1.4 for air.
    factor : float or array_like
        Practice factor k [-] (1 or 1.25).

    Returns
    -------
    float or numpy.ndarray
        Leak free-air flow [m³/s at p_atm].

    Examples
    --------
    >>> round(decay_leak(1.0, 8e5, 7e5, 100.0, p_atm=1e5), 12)
    0.01
    """
    v = arr(V, "volume", what="volume under test", unit="m³", positive=True)
    p1 = arr(p_start, "p_start", what="start pressure", unit="Pa abs", positive=True)
    p2 = arr(p_end, "p_end", what="end pressure", unit="Pa abs", positive=True)
    below(p2, p1, "the end pressure", "the start pressure", param="p_end",
          hint="in a decay test the pressure falls; check the order of --p-start and --p-end")
    t = arr(duration, "duration", what="test duration", unit="s", positive=True)
    pa = pa_check(p_atm)
    if np.any(p2 < pa):
        raise InputError(f"the end pressure {float(np.min(p2)) / 1e5:.6g} bar(a) is below the atmospheric "
                         f"pressure {float(np.min(pa)) / 1e5:.6g} bar(a): a leak cannot empty the volume "
                         "below it; check gauge/absolute", param="p_end")
    nn = arr(n, "n", what="polytropic index", unit="")
    if np.any((nn < 1.0) | (nn > KAPPA_AIR + 1e-12)):
        raise InputError(f"polytropic index n must lie between 1 (isothermal) and 1.4 "
                         f"(adiabatic), got {float(np.ravel(nn)[0]):g}", param="n")
    k = arr(factor, "factor", what="practice factor", unit="", positive=True)
    return out(k * v * (p1 - p2) / (nn * pa * t))


def timing_leak(t_load: Any, t_unload: Any, capacity: Any = None) -> tuple[Any, Any]:
    r"""Load/unload timing test with no demand: leak share and leak flow.

    .. math:: \text{leakage} = \frac{T}{T + t}, \qquad q_L = q_c \frac{T}{T + t}

    with ``T`` the average time loaded and ``t`` the average time unloaded (REFERENCE.md §4).

    Parameters
    ----------
    t_load, t_unload : float or array_like
        Average loaded and unloaded times [s].
    capacity : float or array_like, optional
        Compressor free-air delivery [m³/s].

    Returns
    -------
    share : float or numpy.ndarray
        Leak share of the capacity [-], 0..1.
    flow : float or numpy.ndarray or None
        Leak flow in the units of ``capacity`` [m³/s], None without ``capacity``.

    Examples
    --------
    >>> timing_leak(20.0, 60.0, 0.4)
    (0.25, 0.1)
    """
    T = arr(t_load, "load_time", what="load time", unit="s", positive=True)
    t = arr(t_unload, "unload_time", what="unload time", unit="s", nonnegative=True)
    share = T / (T + t)
    if capacity is None:
        return out(share), None
    qc = arr(capacity, "capacity", what="compressor capacity", unit="m³/s", positive=True)
    return out(share), out(share * qc)


def log_decay_flow(V: Any, p_up: Any, p_down: Any, duration: Any, n: Any = 1.0) -> Any:
    r"""Review eq. (30): :math:`q = V \ln(p_u/p_d)/(n t)` [m³/s].

    The volume flow out of the volume ``V`` counted at the *current tank pressure*
    (eq. 26, :math:`q_v = \dot m/\rho`); it is constant when the leak flow is
    proportional to the pressure (a choked hole), i.e. when the pressure decays
    exponentially.  Multiply by ``p/p_a`` for the free-air flow at pressure ``p``.

    Parameters
    ----------
    V : float or array_like
        Volume [m³].
    p_up, p_down : float or array_like
        Pressures at the start and end of the interval [Pa abs].
    duration : float or array_like
        Length of the interval [s].
    n : float or array_like
        Polytropic index [-].

    Returns
    -------
    float or numpy.ndarray
        Volume flow at the tank pressure [m³/s].

    Examples
    --------
    >>> round(log_decay_flow(1.0, 8e5, 8e5 / np.e, 100.0), 12)
    0.01
    """
    v = arr(V, "volume", what="volume", unit="m³", positive=True)
    pu = arr(p_up, "p_start", what="start pressure", unit="Pa abs", positive=True)
    pd = arr(p_down, "p_end", what="end pressure", unit="Pa abs", positive=True)
    below(pd, pu, "the end pressure", "the start pressure", param="p_end",
          hint="the pressure falls during the interval")
    t = arr(duration, "duration", what="duration", unit="s", positive=True)
    nn = arr(n, "n", what="polytropic index", unit="", positive=True)
    return out(v * np.log(pu / pd) / (nn * t))


def _interval(p_up: Any, p_down: Any, duration: Any, k: int) -> tuple[np.ndarray, ...]:
    pu = arr(p_up, f"p_start{k}", what=f"start pressure of interval {k}", unit="Pa abs", positive=True)
    pd = arr(p_down, f"p_end{k}", what=f"end pressure of interval {k}", unit="Pa abs", positive=True)
    below(pd, pu, f"the end pressure of interval {k}", "its start pressure", param=f"p_end{k}",
          hint="the pressure falls during each interval")
    t = arr(duration, f"duration{k}", what=f"duration of interval {k}", unit="s", positive=True)
    return pu, pd, t


def _ratio(q_ref: Any, a1: np.ndarray, a2: np.ndarray) -> Any:
    q = arr(q_ref, "reference_flow", what="reference (controlled) flow", unit="m³/s", positive=True)
    if np.any(a2 <= a1):
        raise InputError("the relative pressure fall with the reference flow open (interval 2) "
                         "is not faster than without it (interval 1): the reference flow must "
                         "add to the leak; check the order of the intervals", param="p_end2")
    return out(q * a1 / (a2 - a1))


def two_interval_log(q_ref: Any, p_up1: Any, p_down1: Any, t1: Any, p_up2: Any, p_down2: Any,
                     t2: Any) -> Any:
    r"""Review eq. (32): leak flow from two decays, the second with a known extra flow.

    .. math:: q_L = q_{vc}\frac{\ln(p_{Lu}/p_{Ld})\, t_{Lc}}
              {\ln(p_{Lcu}/p_{Lcd})\, t_L - \ln(p_{Lu}/p_{Ld})\, t_{Lc}}

    Interval 1: leaks only (eq. 30); interval 2: leaks plus the controlled flow
    ``q_ref`` (eq. 31).  The volume and polytropic index cancel.  Exact when both the
    leak and the controlled flow are proportional to the pressure (choked); ``q_L``
    comes out in the units and reference state of ``q_ref``.

    Parameters
    ----------
    q_ref : float or array_like
        The known (controlled) flow open during interval 2 [m³/s], any reference state.
    p_up1, p_down1 : float or array_like
        Start and end pressures of interval 1, leaks only [Pa abs].
    t1 : float or array_like
        Duration of interval 1 [s].
    p_up2, p_down2 : float or array_like
        Start and end pressures of interval 2, leaks plus ``q_ref`` [Pa abs].
    t2 : float or array_like
        Duration of interval 2 [s].

    Returns
    -------
    float or numpy.ndarray
        Leak flow [m³/s] in the reference state of ``q_ref``.

    Examples
    --------
    >>> round(two_interval_log(1.0, 8e5, 8e5 * np.exp(-0.1), 10.0, 8e5, 8e5 * np.exp(-0.3), 10.0), 12)
    0.5
    """
    pu1, pd1, T1 = _interval(p_up1, p_down1, t1, 1)
    pu2, pd2, T2 = _interval(p_up2, p_down2, t2, 2)
    return _ratio(q_ref, np.log(pu1 / pd1) / T1, np.log(pu2 / pd2) / T2)


def two_interval_linear(q_ref: Any, p_up1: Any, p_down1: Any, t1: Any, p_up2: Any,
                        p_down2: Any, t2: Any) -> Any:
    r"""Review eq. (35): the linear two-interval method with a calibrated orifice.

    .. math:: q_L = q_{vs}\frac{(\Delta p_1/p_1)\,\Delta t_2}
              {(\Delta p_2/p_2)\,\Delta t_1 - (\Delta p_1/p_1)\,\Delta t_2}

    with Δp = p_up − p_down and p the initial pressure of each range (eqs. 33–34).
    It is the first-order form of :func:`two_interval_log` (ln(p_u/p_d) ≈ Δp/p_u):
    keep the drops small (a few % of p) for it to agree.

    Parameters
    ----------
    q_ref : float or array_like
        The flow of the calibrated orifice open during interval 2 [m³/s], any reference state.
    p_up1, p_down1 : float or array_like
        Start and end pressures of interval 1, leaks only [Pa abs].
    t1 : float or array_like
        Duration of interval 1 [s].
    p_up2, p_down2 : float or array_like
        Start and end pressures of interval 2, leaks plus ``q_ref`` [Pa abs].
    t2 : float or array_like
        Duration of interval 2 [s].

    Returns
    -------
    float or numpy.ndarray
        Leak flow [m³/s] in the reference state of ``q_ref``.

    Examples
    --------
    >>> round(two_interval_linear(1.0, 8e5, 7.9e5, 10.0, 8e5, 7.7e5, 10.0), 12)
    0.5
    """
    pu1, pd1, T1 = _interval(p_up1, p_down1, t1, 1)
    pu2, pd2, T2 = _interval(p_up2, p_down2, t2, 2)
    return _ratio(q_ref, (pu1 - pd1) / pu1 / T1, (pu2 - pd2) / pu2 / T2)


def bag_leak(bag_volume: Any, fill_time: Any, count: Any = 1) -> Any:
    r"""Bag test: free-air leak flow [m³/s] = bag volume / time to fill it × number of leaks.

    The bag fills at about atmospheric pressure, so the result is a free-air flow at the
    site's atmospheric pressure and temperature.  MEASUR's bag method takes the bag as a
    cylinder of diameter d and height h: ``V = π d² h / 4``.

    Parameters
    ----------
    bag_volume : float or array_like
        Volume of the bag [m³].
    fill_time : float or array_like
        Time the leak takes to fill it [s].
    count : float or array_like
        Number of similar leaks [-].

    Returns
    -------
    float or numpy.ndarray
        Free-air leak flow [m³/s].

    References
    ----------
    The bag method of the U.S. DOE MEASUR tool (compressed-air leak survey).

    Examples
    --------
    >>> bag_leak(0.05, 10.0, count=2)
    0.01
    """
    V = arr(bag_volume, "bag_volume", what="bag volume", unit="m³", positive=True)
    t = arr(fill_time, "fill_time", what="fill time", unit="s", positive=True)
    c = arr(count, "count", what="number of similar leaks", unit="", positive=True)
    return out(V / t * c)


def leak_cost(flow: Any, spc: Any, hours: Any, rate: Any = 0.0, intensity: Any = 0.2958) -> dict[str, Any]:
    r"""Leak power, annual energy, cost and CO₂: review eqs. (19)–(22).

    .. math::
        P_L = q_L\,\mathrm{SPC}\ (19),\quad AEL = P_L H_L\ (20),\quad
        AECL = AEL\cdot ER\ (21),\quad CO_2 = AEL\cdot EI = q_L H_L\, (EI\cdot SPC)

    The review's eq. (22), CERL = EI·SPC, repeats eq. (12) and contains no leak flow
    (REFERENCE.md §7 item 6): it is the CO₂ *per m³* of air; the leak's CO₂ is that
    ratio times the leaked volume ``q_L H_L``, which is what ``co2_kg_per_year`` reports.

    Parameters
    ----------
    flow : float or array_like
        Leak flow [m³/s] in the reference state of ``spc`` (e.g. Nm³ for kWh/Nm³).
    spc : float or array_like
        Specific power [J/m³].
    hours : float or array_like
        Hours per year the system is pressurised [h/year].
    rate : float or array_like
        Electricity price [currency/kWh].
    intensity : float or array_like
        CO₂ intensity EI [kg/kWh].

    Returns
    -------
    dict
        ``P_W``, ``energy_kWh_per_year``, ``cost_per_year``, ``co2_kg_per_year``,
        ``co2_kg_per_m3`` (eq. 22).

    Examples
    --------
    >>> r = leak_cost(10 / 3600, 0.1 * 3.6e6, 8760, 0.2, 0.667)   # 10 Nm³/h at 0.1 kWh/Nm³
    >>> round(r["P_W"]), round(r["energy_kWh_per_year"]), round(r["co2_kg_per_year"], 1)
    (1000, 8760, 5842.9)
    """
    from .indicators import annual_co2, annual_cost, annual_energy, co2_emission_ratio

    q = arr(flow, "flow", what="leak flow", unit="m³/s", nonnegative=True)
    s = arr(spc, "spc", what="specific power", unit="J/m³", positive=True)
    P = q * s
    E = np.asarray(annual_energy(P, hours))
    return {
        "P_W": out(P),
        "energy_kWh_per_year": out(E),
        "cost_per_year": annual_cost(E, rate),
        "co2_kg_per_year": annual_co2(E, intensity),
        "co2_kg_per_m3": co2_emission_ratio(s, intensity),
    }
