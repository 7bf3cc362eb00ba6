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


def _pos(x: Any) -> Any:
    """max(x, 0) as plain arithmetic (floats or arrays, no branch)."""
    return 0.5 * (x + abs(x))


def jet_momentum(qm: Any, pv_up: Any, kappa: Any, p_up: Any, p_dn: Any, d_jet: Any) -> Any:
    r"""Momentum flux of an inlet jet once expanded to the tank pressure [N].

    The jet leaves the throat (effective diameter ``d_jet`` [m], area A = π d²/4) at the
    pressure p_e = max(p_dn, p*) — the critical pressure p* = p_up (2/(κ+1))^{κ/(κ−1)} when
    it is choked — with the isentropic speed v_e = √(2κ/(κ−1) (p/ρ)_up (1 − (p_e/p_up)^{(κ−1)/κ}))
    of the upstream gas (``pv_up`` = (p/ρ)_up [J/kg], κ of the upstream state).  The momentum
    balance of a control volume from the throat to where the (under-expanded) jet has
    reached the tank pressure p_dn gives the momentum flux that the free jet then carries
    unchanged into the tank (the "equivalent fully expanded jet" of the under-expanded-jet
    literature, e.g. Birch et al. 1987, Combust. Sci. Technol. 52, 161):

    .. math:: J = \dot m\,v_e + (p_e - p_{dn})\,A

    Subsonic (p_e = p_dn) it is ṁ v_e.  Plain arithmetic on floats or arrays.

    >>> # air from 1 bar(a), 295 K, choked through 2.48 mm into a 0.5 bar(a) tank
    >>> round(jet_momentum(1.14e-3, 287.05 * 295.0, 1.4, 1e5, 0.5e5, 2.484e-3), 3)
    0.372
    """
    r = p_dn / p_up
    rc = (2.0 / (kappa + 1.0)) ** (kappa / (kappa - 1.0))
    re = 0.5 * (r + rc + abs(r - rc))  # max(r, r*)
    v = (2.0 * kappa / (kappa - 1.0) * pv_up * _pos(1.0 - re ** ((kappa - 1.0) / kappa))) ** 0.5
    return qm * v + (re - r) * p_up * (math.pi * d_jet * d_jet / 4.0)


#: forced convection along the wall by the jet-driven circulation: Colburn's turbulent
#: correlation Nu = 0.023 Re^0.8 Pr^(1/3) (Colburn 1933; Incropera & DeWitt eq. 8.59)
NU_STIR_C, NU_STIR_N = 0.023, 0.8
#: exponent of the blend of forced and free convection, Nu³ = Nu_F³ + Nu_N³ (Churchill 1977)
NU_MIX_N = 3.0


def jet_stirred_nusselt(J: Any, rho: Any, T: Any, cp: Any, fluid: str = "air") -> Any:
    r"""Nusselt number (on the vessel diameter D) of the wall of a tank stirred by inlet
    jets of total momentum flux J [N] (:func:`jet_momentum`), gas density ρ [kg/m³],
    temperature T [K] and c_p [J/(kg K)]:

    .. math:: U = \sqrt{J/(\rho D^2)}, \qquad Re_J = \rho U D/\mu = \sqrt{J\rho}/\mu,
        \qquad Nu_D = 0.023\,Re_J^{0.8}\,Pr^{1/3}

    A free round jet conserves its momentum flux J while it entrains the gas of the tank;
    its centre-line speed falls as √(J/ρ)/x and its width grows as x, so its local
    Reynolds number is the same at every distance, ∝ √(Jρ)/μ, whatever the orifice —
    for a jet of the tank's density it is (√π/2) Re_d, Re_d = 4ṁ/(π d μ) the inlet
    Reynolds number of Woodfield et al. (2007).  The circulation the jet drives in a
    closed vessel of size D has the speed U = √(J/(ρ D²)) (the jet-stirred-tank scaling
    of the mixing time, t_mix ∝ D²/√(J/ρ): Fossett & Prosser 1949; Grenville & Tilton
    1996), so Re_J does not depend on D either, and the wall sees a turbulent forced
    convection at that Reynolds number: Colburn's law (fully developed turbulent flow,
    Re ≳ 1e4, 0.6 ≤ Pr ≤ 160).  No coefficient here is fitted to a tank fill.

    Against the inlet-diameter forms: Woodfield, Monde & Mitsutake (2007) fitted
    Nu_D = 0.56 Re_d^0.67 to hydrogen, nitrogen and argon fills of a small vessel (Re_d
    ≈ 1e4–1e6); Dicken & Mérida (2007) needed 0.14 Re_d^0.67 for a 74 L cylinder: the
    coefficient is not universal.  Woodfield's form with the orifice as jet diameter
    pinned the gas of the Thorncroft fill to the wall (h ≈ 75 W/(m² K)); with the vessel
    diameter in Re (HydDown) the same fill overshoots.  See docs/validation.md.

    >>> round(jet_stirred_nusselt(0.37, 0.58, 310.0, 1006.0), 1)     # mid-fill Thorncroft
    66.6
    """
    mu = viscosity(T, fluid)
    k = conductivity(T, fluid)
    Re = (_pos(J) * rho) ** 0.5 / mu
    return NU_STIR_C * Re**NU_STIR_N * (mu * cp / k) ** (1.0 / 3.0)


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
    h_n = nu_natural(Ra, mu * cp / k) * k / L
    h_f = nu_jet * k / D
    return (h_n**NU_MIX_N + h_f**NU_MIX_N) ** (1.0 / NU_MIX_N)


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


#: thermocouple bead: density [kg/m³] and specific heat [J/(kg K)] (chromel/alumel, type K)
BEAD_RHO, BEAD_C = 8700.0, 450.0


def bead_time_constant(d: Any, T: Any, fluid: str = "air") -> Any:
    r"""Time constant of a thermocouple bead of diameter d [m] in gas at T [K] [s]: a lumped
    sphere (ρ_b c_b d/6 per unit area, type-K alloy :data:`BEAD_RHO`, :data:`BEAD_C`) with the
    conduction limit of a sphere, Nu = h d/k = 2 (still gas; Ranz & Marshall 1952 add
    0.6 Re^½ Pr^⅓ in a flow, so this is the slowest the bead can be — an upper bound):

    .. math:: \\tau = \\frac{\\rho_b c_b d}{6 h} = \\frac{\\rho_b c_b d^2}{12\\,k(T)}

    Independent of the gas pressure (k of the dilute gas).

    >>> round(bead_time_constant(0.5e-3, 295.0), 2)
    3.17
    """
    return BEAD_RHO * BEAD_C * d * d / (12.0 * conductivity(T, fluid))


def sensor_response(t: Any, T: Any, tau: Any, T_s0: float | None = None) -> Any:
    """The reading of a first-order sensor, τ dT_s/dt = T − T_s, of the temperature series
    T(t) (NumPy arrays, t increasing) [K]: exact on each interval for T linear in t and τ
    constant there (τ a scalar or one value per point, the interval taking the mean of its
    ends); T_s(0) = T(0) unless ``T_s0`` is given.  τ = 0 returns T.

    >>> import numpy as np
    >>> t = np.linspace(0.0, 10.0, 11); T = 300.0 + 2.0 * t          # a ramp, τ = 1 s
    >>> round(float(sensor_response(t, T, 1.0)[-1]), 6), round(float(320.0 - 2.0 * (1 - np.exp(-10.0))), 6)
    (318.000091, 318.000091)
    """
    import numpy as np

    t = np.asarray(t, dtype=float)
    T = np.asarray(T, dtype=float)
    taus = np.broadcast_to(np.asarray(tau, dtype=float), T.shape)
    out = np.empty_like(T)
    out[0] = T[0] if T_s0 is None else T_s0
    for k in range(1, T.size):
        h = t[k] - t[k - 1]
        ta = 0.5 * (taus[k] + taus[k - 1])
        if not ta > 0.0 or not h > 0.0:
            out[k] = T[k] if not ta > 0.0 else out[k - 1]
            continue
        s = (T[k] - T[k - 1]) / h
        e = math.exp(-h / ta)
        # T_s(t) = T(t) − τ s + (T_s0 − T0 + τ s) e^{−(t−t0)/τ} on the interval
        out[k] = T[k] - ta * s + (out[k - 1] - T[k - 1] + ta * s) * e
    return out
