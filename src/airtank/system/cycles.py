"""Closed forms of the load/unload cycle (review eqs. 1-5), SI units.

A load/unload compressor of capacity ``q_c`` (free air, m³/s at ``p_a``) feeding an
isothermal receiver of volume ``V`` with a constant demand ``q_r = sigma q_c`` loads for
``t_L = V dp / (p_a (q_c - q_r))`` and idles for ``t_U = V dp / (p_a q_r)`` (review
eq. 4 applied to each half-cycle), so the cycle frequency is

.. math:: f_c = \\frac{p_a q_c \\sigma (1 - \\sigma)}{V (p_{max} - p_{min})}

which is the review's eq. (1), ``V = 60 p_a q_c (sigma - sigma^2) / (f_c (p_max - p_min))``,
solved for ``f_c`` (the review's 60 converts q_c in m³/min and f_c in 1/h).  Cycles are
most frequent at ``sigma = 0.5``.  Assumptions: constant demand, no pressure-dependent
leak, receiver at the inlet (FAD) temperature, immediate load/unload at the set points.

>>> f = cycle_frequency_eq1(2.0, 7.5 / 60, 0.5, 1e5)      # 2 m³, 7.5 m³/min, 1 bar band
>>> round(f * 3600, 3)          # cycles per hour: p_a q_c sigma (1 - sigma) / (V dp)
56.995
>>> round(receiver_volume_eq1(7.5 / 60, 0.5, f, 1e5), 12)
2.0
"""

from __future__ import annotations

import math

from airtank.constants import P_STD_ATM
from airtank.errors import InputError

__all__ = ["cycle_frequency_eq1", "load_unload_times", "receiver_volume_eq1"]


def _check(q_c: float, sigma: float, dp: float, p_a: float) -> None:
    if not (q_c > 0 and math.isfinite(q_c)):
        raise InputError(f"compressor capacity must be positive, got {q_c!r} m³/s", param="q_c")
    if not 0 < sigma < 1:
        raise InputError(f"load factor sigma = q_r/q_c must lie strictly between 0 and 1, got {sigma!r}",
                         param="sigma")
    if not (dp > 0 and math.isfinite(dp)):
        raise InputError(f"pressure band p_max - p_min must be positive, got {dp!r} Pa", param="dp")
    if not p_a > 0:
        raise InputError(f"atmospheric pressure must be positive, got {p_a!r} Pa", param="p_a")


def load_unload_times(V: float, q_c: float, sigma: float, dp: float,
                      p_a: float = P_STD_ATM) -> tuple[float, float]:
    """Loaded and unloaded time of one cycle [s] (review eq. 4 for each half).

    Parameters
    ----------
    V : float
        Receiver volume [m³].
    q_c : float
        Compressor capacity as free air at ``p_a`` [m³/s].
    sigma : float
        Demand / capacity (review eq. 2) [-].
    dp : float
        Pressure band ``p_max - p_min`` [Pa].
    p_a : float
        Atmospheric pressure [Pa].

    >>> [round(x, 3) for x in load_unload_times(2.0, 0.125, 0.25, 1e5)]
    [21.054, 63.163]
    """
    _check(q_c, sigma, dp, p_a)
    if not V > 0:
        raise InputError(f"receiver volume must be positive, got {V!r} m³", param="V")
    return V * dp / (p_a * q_c * (1 - sigma)), V * dp / (p_a * q_c * sigma)


def cycle_frequency_eq1(V: float, q_c: float, sigma: float, dp: float,
                        p_a: float = P_STD_ATM) -> float:
    """Load/unload cycle frequency [1/s] from the review's eq. (1).

    Parameters as :func:`load_unload_times`.
    """
    t_l, t_u = load_unload_times(V, q_c, sigma, dp, p_a)
    return 1.0 / (t_l + t_u)


def receiver_volume_eq1(q_c: float, sigma: float, f_c: float, dp: float,
                        p_a: float = P_STD_ATM) -> float:
    """Receiver volume [m³] for an allowed cycle frequency ``f_c`` [1/s] (review eq. 1)."""
    _check(q_c, sigma, dp, p_a)
    if not f_c > 0:
        raise InputError(f"allowed cycle frequency must be positive, got {f_c!r} 1/s", param="f_c")
    return p_a * q_c * (sigma - sigma**2) / (f_c * dp)
