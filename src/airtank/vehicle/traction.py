r"""Traction: the force, torque and power a vehicle needs at its driven wheel
(review section 8.1–8.2, eqs. 94–96, corrected and extended).

The review's eq. (94) keeps only rolling resistance (constant speed on the level).  The
general road-load equation adds grade, aerodynamic drag and acceleration:

.. math::

    F_P = \underbrace{M g c \cos\theta}_{\text{rolling (eq. 94)}}
        + M g \sin\theta + \tfrac12 \rho_a C_d A\,(v - v_w)\,|v - v_w| + k_m M a

with :math:`\theta = \arctan(\text{grade})`, :math:`k_m \ge 1` the rotating-mass
factor.  The wheel torque is eq. (95), :math:`T_P = F_P D/2`, the wheel speed
:math:`n_P = 60\,v/(\pi D)` [rpm] (section 8.1, :math:`n_P = v/L` per second).

Eq. (96) as printed, :math:`P_P = \eta_P F_P v/60`, has two errors (REFERENCE.md §7
item 5): with :math:`v` in m/s there is no "/60" (it belongs to :math:`n` in rpm in the
second form :math:`\frac{\pi}{30} T_P n_P`), and the drivetrain efficiency must *divide*
the wheel power to give the power the propulsion system has to deliver:

.. math:: P_{wheel} = F_P v = \frac{\pi}{30} T_P n_P, \qquad
          P_{required} = P_{wheel} / \eta_P

Units: M [kg], v [m/s], a [m/s²], D [m], F [N], T [N·m], n [rpm], P [W].

>>> F = tractive_force(4.1667, M=120.0, c=0.01)        # 15 km/h, rolling only (eq. 94)
>>> round(F, 3)                                          # M g c
11.768
>>> round(wheel_power(F, 4.1667), 2), round(required_power(F, 4.1667, 0.97), 2)
(49.03, 50.55)
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..constants import G0
from ..errors import InputError

__all__ = [
    "aero_force",
    "grade_force",
    "inertia_force",
    "required_power",
    "rolling_force",
    "tractive_force",
    "wheel_power",
    "wheel_speed_rpm",
    "wheel_torque",
]


def _out(a: Any) -> Any:
    a = np.asarray(a, dtype=float)
    return float(a) if a.ndim == 0 else a


def _pos(x: float, name: str, what: str, unit: str) -> float:
    if not (isinstance(x, int | float) and math.isfinite(x) and x > 0):
        raise InputError(f"{what} must be a positive number [{unit}], got {x!r}", param=name)
    return float(x)


def rolling_force(M: float, c: float, grade: Any = 0.0, g: float = G0) -> Any:
    r"""Rolling resistance [N], review eq. (94) on a grade: :math:`F_R = M g c \cos\theta`.

    Parameters
    ----------
    M : total mass with load [kg]
    c : coefficient of rolling resistance [-] (0.004–0.015 for bicycle and car tyres)
    grade : road grade rise/run [-] (0.05 = 5 %), scalar or array

    >>> round(rolling_force(100.0, 0.01), 4)
    9.8066
    """
    if not (math.isfinite(c) and 0.0 <= c < 1.0):
        raise InputError(f"rolling resistance coefficient c = {c!r} is outside [0, 1): typical "
                         "values are 0.004–0.015", param="rolling_coefficient")
    th = np.arctan(np.asarray(grade, dtype=float))
    return _out(M * g * c * np.cos(th))


def grade_force(M: float, grade: Any, g: float = G0) -> Any:
    r"""Weight component along a grade [N]: :math:`M g \sin(\arctan(\text{grade}))`.

    >>> round(grade_force(100.0, 0.1), 3)
    97.58
    """
    th = np.arctan(np.asarray(grade, dtype=float))
    return _out(M * g * np.sin(th))


def aero_force(v: Any, cda: float, rho_air: float = 1.2, wind: float = 0.0) -> Any:
    r"""Aerodynamic drag [N]: :math:`\tfrac12 \rho_a C_d A (v - v_w)|v - v_w|`.

    Parameters
    ----------
    v : vehicle speed [m/s]
    cda : drag area C_d·A [m²]
    rho_air : air density [kg/m³]
    wind : head-wind (negative) or tail-wind (positive) speed along the road [m/s]

    >>> round(aero_force(10.0, 0.5), 3)
    30.0
    """
    w = np.asarray(v, dtype=float) - wind
    return _out(0.5 * rho_air * cda * w * np.abs(w))


def inertia_force(M: float, a: Any, k_m: float = 1.0) -> Any:
    """Force to accelerate the vehicle [N]: k_m·M·a (k_m ≥ 1 rotating-mass factor).

    >>> inertia_force(100.0, 0.5, 1.05)
    52.5
    """
    return _out(k_m * M * np.asarray(a, dtype=float))


def tractive_force(v: Any, M: float, c: float, *, a: Any = 0.0, grade: Any = 0.0,
                   cda: float = 0.0, rho_air: float = 1.2, wind: float = 0.0,
                   k_m: float = 1.0, g: float = G0) -> Any:
    r"""Total propulsive force at the wheel [N] (eq. 94 generalised).

    .. math:: F_P = M g c\cos\theta + M g\sin\theta
              + \tfrac12\rho_a C_dA\,(v-v_w)|v-v_w| + k_m M a

    Rolling resistance acts only while the vehicle moves (v > 0).

    >>> round(tractive_force(10.0, 100.0, 0.01, cda=0.5, a=0.1), 3)
    49.807
    """
    _pos(M, "mass", "vehicle mass M", "kg")
    vv = np.asarray(v, dtype=float)
    moving = (vv > 0).astype(float)
    F = (moving * np.asarray(rolling_force(M, c, grade, g)) + np.asarray(grade_force(M, grade, g))
         + np.asarray(aero_force(vv, cda, rho_air, wind)) + np.asarray(inertia_force(M, a, k_m)))
    return _out(F)


def wheel_torque(F: Any, D: float) -> Any:
    """Propulsive torque at the wheel [N·m], review eq. (95): T_P = F_P·D/2.

    >>> wheel_torque(20.0, 0.5)
    5.0
    """
    _pos(D, "wheel_diameter", "wheel diameter D", "m")
    return _out(np.asarray(F, dtype=float) * D / 2.0)


def wheel_speed_rpm(v: Any, D: float) -> Any:
    r"""Wheel rotational speed [rpm], section 8.1: :math:`n_P = v/L = v/(\pi D)` per second.

    >>> round(wheel_speed_rpm(15 / 3.6, 0.508), 2)
    156.65
    """
    _pos(D, "wheel_diameter", "wheel diameter D", "m")
    return _out(60.0 * np.asarray(v, dtype=float) / (math.pi * D))


def wheel_power(F: Any, v: Any) -> Any:
    r"""Power at the wheel [W], review eq. (96) corrected: :math:`P = F_P v = \frac{\pi}{30}T_P n_P`.

    (No "/60": v is in m/s; the π/30 form takes n_P in rpm.)

    >>> T, n = wheel_torque(20.0, 0.5), wheel_speed_rpm(5.0, 0.5)
    >>> abs(wheel_power(20.0, 5.0) - math.pi / 30 * T * n) < 1e-12
    True
    """
    return _out(np.asarray(F, dtype=float) * np.asarray(v, dtype=float))


def required_power(F: Any, v: Any, eta: float) -> Any:
    r"""Power the propulsion system must deliver [W], eq. (96) corrected: :math:`F_P v/\eta_P`.

    The review multiplies by :math:`\eta_P`; an efficiency below one must *raise* the
    power the motor supplies, so it divides.

    >>> required_power(20.0, 5.0, 0.8)
    125.0
    """
    if not (math.isfinite(eta) and 0.0 < eta <= 1.0):
        raise InputError(f"drivetrain efficiency {eta!r} is outside (0, 1]", param="efficiency")
    return _out(np.asarray(wheel_power(F, v)) / eta)
