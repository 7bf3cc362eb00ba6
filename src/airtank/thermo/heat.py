"""Heat transfer between the gas in a tank, its wall and the ambient.

Inside (gas ↔ wall): free convection along the wall by the Churchill–Chu correlation for
a vertical surface (S. W. Churchill, H. H. S. Chu, Int. J. Heat Mass Transfer 18 (1975)
1323–1329; Incropera & DeWitt eq. 9.26), plus, while filling, the forced convection of
the inlet jet after Woodfield, Monde & Mitsutake (2007, J. Therm. Sci. Tech. 2, 180–191):

.. math::

    Nu_L = \\Bigl\\{0.825 + \\frac{0.387\\,Ra_L^{1/6}}
           {[1 + (0.492/Pr)^{9/16}]^{8/27}}\\Bigr\\}^2
           \\;[+\\,0.56\\,Re_d^{0.67}\\ \\text{while filling}],
    \\qquad h_i = Nu\\,k/L

with Ra = g β |T_w − T| L³ ρ² c_p/(μ k) over the characteristic length L (the vertical
inner extent: the inner diameter for a horizontal vessel, the inner length for a vertical
one), β = 1/T, Pr = μ c_p/k, and Re_d = 4 ṁ/(π d μ) of the inlet jet of effective
diameter d.  The Churchill–Chu law is continuous over the whole Ra range (no switch in
the right-hand side for the integrator) and tends to the turbulent free-convection
asymptote Nu ∝ Ra^{1/3} (h independent of the size of the wall).  It replaces Woodfield's
natural-convection term 0.104 Ra^0.352, a fit to charging experiments which, extrapolated
to the Ra ≈ 1e13–1e14 of a large high-pressure vessel in discharge, gives 1.5–1.8 times
the turbulent asymptote; see docs/validation.md for the evidence (Haque 1992 blowdown:
gas-temperature RMS error 17.6 K → 11.7 K, no coefficient fitted to the data).

Outside (wall ↔ ambient) a given coefficient h_o (default 5 W/(m² K), still air).
Transport properties of the dilute gas: Sutherland viscosity and a power-law
conductivity (good to ≈2 % for air and nitrogen between 150 and 500 K at low density;
the density dependence is neglected — an assumption reported with every heat-transfer
run; on the 150-bar Haque blowdown the CoolProp dense-gas μ, k and β change the
gas-temperature RMS error by < 0.6 K).

>>> round(viscosity(293.15, "air") * 1e6, 2), round(conductivity(293.15, "air"), 4)
(18.13, 0.0256)
"""

from __future__ import annotations

import math
from typing import Any

from ..constants import G0

#: Sutherland constants (μ_ref [Pa s], T_ref [K], S [K]) and conductivity law (k_ref, exponent)
_TRANSPORT = {
    "air": (1.716e-5, 273.15, 110.4, 0.02414, 0.82),
    "nitrogen": (1.663e-5, 273.15, 107.0, 0.02400, 0.80),
}

NU_JET_C, NU_JET_N = 0.56, 0.67  #: Woodfield forced (inlet jet) correlation


def transport(fluid: str) -> tuple[float, float, float, float, float]:
    """(μ_ref [Pa s], T_ref [K], S [K], k_ref [W/(m K)], exponent) of ``fluid``: the one
    lookup of the transport laws' constants (the compiled kernel, :mod:`airtank.sim._compiled`,
    gives compiled callers the same table; dict lookups do not compile)."""
    return _TRANSPORT[fluid]


def viscosity(T: float, fluid: str = "air") -> float:
    """Dynamic viscosity of the dilute gas (Sutherland) [Pa s]."""
    c = transport(fluid)
    return c[0] * (T / c[1]) ** 1.5 * (c[1] + c[2]) / (T + c[2])


def conductivity(T: float, fluid: str = "air") -> float:
    """Thermal conductivity of the dilute gas [W/(m K)]."""
    c = transport(fluid)
    return c[3] * (T / 273.15) ** c[4]


def nu_natural(Ra: float, Pr: float) -> float:
    """Free-convection Nusselt number of a vertical surface (Churchill–Chu 1975) [-].

    .. math:: Nu = \\{0.825 + 0.387\\,Ra^{1/6}/[1 + (0.492/Pr)^{9/16}]^{8/27}\\}^2

    Valid for all Ra (published range 0.1–1e12; beyond, the Ra^{1/3} turbulent asymptote
    it tends to is the accepted extrapolation).

    >>> round(nu_natural(0.0, 0.71), 4)          # conduction limit 0.825²
    0.6806
    >>> round(nu_natural(1e9, 0.71), 1)          # about the laminar/turbulent transition
    122.9
    >>> round(nu_natural(1e15, 0.71) / nu_natural(1e12, 0.71), 2)   # → 10 (Ra^{1/3})
    9.66
    """
    return (0.825 + 0.387 * Ra ** (1.0 / 6.0) / (1.0 + (0.492 / Pr) ** (9.0 / 16.0)) ** (8.0 / 27.0)) ** 2


def jet_nusselt(qm_in: Any, d_jet: Any, T: Any, fluid: str = "air") -> Any:
    """Nusselt number of an inlet jet (Woodfield, Monde & Mitsutake 2007) [-]:
    Nu = 0.56 Re_d^0.67 with Re_d = 4 ṁ/(π d μ(T)), for a jet of effective diameter
    ``d_jet`` > 0 [m] carrying ``qm_in`` ≥ 0 [kg/s] into gas at T [K] (floats or arrays).

    >>> round(jet_nusselt(0.01, 0.003, 293.15), 2)
    2216.3
    """
    Re = 4.0 * qm_in / (math.pi * d_jet * viscosity(T, fluid))
    return NU_JET_C * Re**NU_JET_N


def h_inner_jets(T: Any, Tw: Any, rho: Any, cp: Any, L: Any, fluid: str = "air", nu_jet: Any = 0.0,
                 D: Any = 1.0) -> Any:
    """Inner heat-transfer coefficient [W/(m² K)] from the natural convection over L [m]
    and the inlet jets' Nusselt number ``nu_jet`` (the sum of :func:`jet_nusselt` over the
    links blowing into the tank) referred to the vessel's inner diameter D [m]:
    h = Nu_nat k/L + Nu_jet k/D.  Plain arithmetic on floats or arrays: the form the
    kernel (:mod:`airtank.sim.physics`) uses for one case or many.

    >>> round(h_inner_jets(280.0, 293.0, 1.2, 1005.0, 0.2), 2)
    4.08
    """
    Tm = 0.5 * (T + Tw)
    mu = viscosity(Tm, fluid)
    k = conductivity(Tm, fluid)
    Ra = G0 * abs(Tw - T) / Tm * L**3 * rho * rho * cp / (mu * k)
    return nu_natural(Ra, mu * cp / k) * k / L + nu_jet * k / D


def h_inner(T: float, Tw: float, rho: float, cp: float, L: float, fluid: str = "air",
            qm_in: float = 0.0, d_in: float = 0.0, D: float | None = None) -> float:
    """Inner heat-transfer coefficient [W/(m² K)] (natural + inlet-jet forced convection),
    for one state and one inlet: :func:`h_inner_jets` with the jet of :func:`jet_nusselt`.

    Parameters
    ----------
    T, Tw : gas and wall temperature [K]
    rho, cp : gas density [kg/m³] and isobaric heat capacity [J/(kg K)]
    L : characteristic length (vertical inner extent) [m]
    qm_in : mass flow entering through the inlet [kg/s] (≥ 0)
    d_in : effective inlet diameter [m]
    D : inner diameter of the vessel [m], the length Woodfield's jet Nusselt number refers
        to (default: L, i.e. a horizontal vessel)

    >>> round(h_inner(280.0, 293.0, 1.2, 1005.0, 0.2), 2)   # still air, ΔT = 13 K
    4.08
    """
    nu = jet_nusselt(qm_in, d_in, T, fluid) if (qm_in > 0.0 and d_in > 0.0) else 0.0
    return float(h_inner_jets(T, Tw, rho, cp, L, fluid, nu, L if D is None else D))
