"""Heat transfer between the gas in a tank, its wall and the ambient.

Inside (gas ↔ wall), after Woodfield, Monde & Mitsutake (2007, J. Therm. Sci. Tech. 2,
180–191), used by HydDown for the same purpose:

.. math::

    Nu_D = 0.104\\,Ra^{0.352}\\;[+\\,0.56\\,Re_d^{0.67}\\ \\text{while filling}],
    \\qquad h_i = Nu\\,k/L

with Ra = g β |T_w − T| L³ ρ² c_p/(μ k) over the characteristic length L (the inner
diameter for a horizontal vessel, the inner length for a vertical one), β = 1/T, and Re_d
= 4 ṁ/(π d μ) of the inlet jet of effective diameter d.  Outside (wall ↔ ambient) a given
coefficient h_o (default 5 W/(m² K), still air).  Transport properties of the dilute
gas: Sutherland viscosity and a power-law conductivity (good to ≈2 % for air and nitrogen
between 150 and 500 K at low density; the density dependence is neglected — an
assumption reported with every heat-transfer run).

>>> round(viscosity(293.15, "air") * 1e6, 2), round(conductivity(293.15, "air"), 4)
(18.13, 0.0256)
"""

from __future__ import annotations

import math

from ..constants import G0

#: Sutherland constants (μ_ref [Pa s], T_ref [K], S [K]) and conductivity law (k_ref, exponent)
_TRANSPORT = {
    "air": (1.716e-5, 273.15, 110.4, 0.02414, 0.82),
    "nitrogen": (1.663e-5, 273.15, 107.0, 0.02400, 0.80),
}

NU_NAT_C, NU_NAT_N = 0.104, 0.352  #: Woodfield natural-convection correlation
NU_JET_C, NU_JET_N = 0.56, 0.67  #: Woodfield forced (inlet jet) correlation


def viscosity(T: float, fluid: str = "air") -> float:
    """Dynamic viscosity of the dilute gas (Sutherland) [Pa s]."""
    mu0, T0, S, *_ = _TRANSPORT[fluid]
    return mu0 * (T / T0) ** 1.5 * (T0 + S) / (T + S)


def conductivity(T: float, fluid: str = "air") -> float:
    """Thermal conductivity of the dilute gas [W/(m K)]."""
    *_, k0, e = _TRANSPORT[fluid]
    return k0 * (T / 273.15) ** e


def h_inner(T: float, Tw: float, rho: float, cp: float, L: float, fluid: str = "air",
            qm_in: float = 0.0, d_in: float = 0.0) -> float:
    """Inner heat-transfer coefficient [W/(m² K)] (natural + inlet-jet forced convection).

    Parameters
    ----------
    T, Tw : gas and wall temperature [K]
    rho, cp : gas density [kg/m³] and isobaric heat capacity [J/(kg K)]
    L : characteristic length [m]
    qm_in : mass flow entering through the inlet [kg/s] (≥ 0)
    d_in : effective inlet diameter [m]

    >>> round(h_inner(280.0, 293.0, 1.2, 1005.0, 0.2), 2)   # still air, ΔT = 13 K
    3.99
    """
    Tm = 0.5 * (T + Tw)
    mu = viscosity(Tm, fluid)
    k = conductivity(Tm, fluid)
    Ra = G0 * abs(Tw - T) / Tm * L**3 * rho * rho * cp / (mu * k)
    Nu = NU_NAT_C * Ra**NU_NAT_N
    if qm_in > 0.0 and d_in > 0.0:
        Re = 4.0 * qm_in / (math.pi * d_in * viscosity(T, fluid))
        Nu += NU_JET_C * Re**NU_JET_N
    return Nu * k / L
