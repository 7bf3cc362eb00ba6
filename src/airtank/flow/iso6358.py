"""ISO 6358 flow-rate characteristic (review eqs. 46–47; ISO 6358-1:2013).

.. math::

    q_m = C\\,\\rho_0\\,p_1\\sqrt{T_0/T_1}\\;\\varphi(r),\\qquad r = p_2/p_1

    \\varphi(r) = 1 \\ (r \\le b),\\qquad
    \\varphi(r) = \\Bigl[1-\\Bigl(\\frac{r-b}{1-b}\\Bigr)^2\\Bigr]^m \\ (b < r \\le 1)

with ρ₀ = 1.185 kg/m³ and T₀ = 293.15 K (ANR, ISO 8778).  ISO 6358:1989 is m = ½ (the
ellipse of the review).  Near r → 1 the slope of φ is infinite; within a *laminar band*
``r > r_lam`` (default 0.999) φ is replaced by the straight line through
(r_lam, φ(r_lam)) and (1, 0), as simulators commonly do, so that ODE solvers stay
efficient and the flow reverses smoothly.  ``r_lam = 1`` switches the band off.

Other gases: the flow scales with √(R_air/R) (same C, same b), see ISO 6358-1 annex on
gases other than air.

>>> from airtank.constants import DM3_S_BAR
>>> q = mass_flow(2 * DM3_S_BAR, 0.3, 0.5, 5e5, 4e5, 293.15)   # SMC: P + 0.1 MPa
>>> round(q / 1.185 * 60000, 1)        # dm³/min (ANR); SMC VX example: 0.70 × 600 ≈ 420
419.9
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..constants import R_AIR, RHO_ANR, T_ANR

R_LAM_DEFAULT = 0.999


def phi(r: Any, b: Any, m: Any = 0.5, r_lam: float = R_LAM_DEFAULT) -> Any:
    """Subsonic flow factor φ(r) of ISO 6358 with the laminar band; 0 ≤ φ ≤ 1.

    Parameters
    ----------
    r : float or array — downstream/upstream absolute pressure ratio, 0 ≤ r ≤ 1
    b : float or array — critical pressure ratio, 0 < b < 1
    m : float or array — subsonic index (0.5 for ISO 6358:1989)
    r_lam : float — start of the laminar band (b < r_lam ≤ 1)

    >>> phi(0.2, 0.3), phi(1.0, 0.3)
    (1.0, 0.0)
    >>> round(float(phi(0.65, 0.3)), 6)     # sqrt(1 - 0.5**2)
    0.866025
    """
    r_a = np.asarray(r, dtype=float)
    b_a = np.asarray(b, dtype=float)
    m_a = np.asarray(m, dtype=float)
    rc = np.clip(r_a, 0.0, 1.0)
    rl = np.maximum(r_lam, b_a + 1e-12) if r_lam < 1.0 else np.ones_like(b_a)
    x = (np.minimum(rc, rl) - b_a) / (1.0 - b_a)
    x = np.clip(x, 0.0, 1.0)
    ph = np.power(np.maximum(1.0 - x * x, 0.0), m_a)
    if r_lam < 1.0:
        xl = (rl - b_a) / (1.0 - b_a)
        phl = np.power(np.maximum(1.0 - xl * xl, 0.0), m_a)
        lam = phl * (1.0 - rc) / (1.0 - rl)
        ph = np.where(rc > rl, lam, ph)
    out = np.where(rc <= b_a, 1.0, ph)
    return float(out) if out.ndim == 0 else out


def phi_scalar(r: float, b: float, m: float = 0.5, r_lam: float = R_LAM_DEFAULT) -> float:
    """Fast scalar version of :func:`phi` (used inside the ODE right-hand side)."""
    if r <= b:
        return 1.0
    if r >= 1.0:
        return 0.0
    if r_lam < 1.0:
        rl = r_lam if r_lam > b else b + 1e-12
        if r > rl:
            xl = (rl - b) / (1.0 - b)
            return (1.0 - xl * xl) ** m * (1.0 - r) / (1.0 - rl)
    x = (r - b) / (1.0 - b)
    return (1.0 - x * x) ** m


def mass_flow(C: Any, b: Any, m: Any, p1: Any, p2: Any, T1: Any, *, R: float = R_AIR,
              dp_crack: Any = 0.0, r_lam: float = R_LAM_DEFAULT) -> Any:
    """Mass flow [kg/s] from port 1 to port 2 through an ISO 6358 component (p1 ≥ p2).

    Parameters
    ----------
    C : sonic conductance [m³/(s·Pa)] (1 dm³/(s·bar) = 1e-8)
    b : critical pressure ratio (0, 1)
    m : subsonic index
    p1, p2 : upstream / downstream pressure [Pa abs]
    T1 : upstream temperature [K]
    R : gas constant of the gas [J/(kg K)]; flow scales with √(R_air/R)
    dp_crack : cracking pressure [Pa] (airtank's model: the component sees p1 − Δp_c as
        its upstream pressure; no flow while p1 − p2 ≤ Δp_c)

    Vectorised over all array arguments.  Negative ``p1 - p2`` gives zero (use
    :func:`signed_mass_flow` for reverse flow).
    """
    p1a = np.asarray(p1, dtype=float) - dp_crack
    p2a = np.asarray(p2, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.where(p1a > 0, p2a / np.where(p1a > 0, p1a, 1.0), 1.0)
    q = np.asarray(C) * RHO_ANR * np.maximum(p1a, 0.0) * np.sqrt(T_ANR / np.asarray(T1, dtype=float))
    q = q * phi(np.minimum(r, 1.0), b, m, r_lam) * math.sqrt(R_AIR / R)
    q = np.where(p1a > p2a, q, 0.0)
    return float(q) if q.ndim == 0 else q


def signed_mass_flow_scalar(C: float, b: float, m: float, pa: float, Ta: float, pb: float,
                            Tb: float, kR: float = 1.0, dp_crack: float = 0.0,
                            r_lam: float = R_LAM_DEFAULT, reverse: bool = True) -> float:
    """Scalar mass flow from side a to side b [kg/s]; negative when b is upstream.

    ``kR = √(R_air/R)`` gas factor.  ``reverse=False`` blocks reverse flow (check valve).
    """
    if pa >= pb:
        p1, p2, T1, sign = pa - dp_crack, pb, Ta, 1.0
    else:
        if not reverse:
            return 0.0
        p1, p2, T1, sign = pb - dp_crack, pa, Tb, -1.0
    if p1 <= p2:
        return 0.0
    q = C * RHO_ANR * p1 * math.sqrt(T_ANR / T1) * phi_scalar(p2 / p1, b, m, r_lam) * kR
    return sign * q


def regime(p1: float, p2: float, b: float, r_lam: float = R_LAM_DEFAULT) -> str:
    """Flow regime for upstream p1 and downstream p2: choked, subsonic, laminar or none."""
    if p1 <= p2:
        return "none"
    r = p2 / p1
    if r <= b:
        return "choked"
    if r_lam < 1.0 and r > max(r_lam, b):
        return "laminar"
    return "subsonic"
