r"""The one physics kernel of a tank: mass and energy balances, inner heat transfer, wall.

Every engine path — single runs (:mod:`airtank.sim.engine`), batches
(:mod:`airtank.sim.batch`, and through it the sweeps) and the vehicle's high-pressure tank
(:mod:`airtank.vehicle.model`) — computes the rates of a tank with these functions and
with the thermal models of :mod:`airtank.sim.thermal`, which are built from them.  They are
plain arithmetic on floats or NumPy arrays: one case, or N cases at once, by the same code
(no branch on values, no Python objects), so that they can later be compiled.

The balances of a rigid tank of volume V holding gas of mass m, temperature T, specific
internal energy u(ρ, T), ρ = m/V, with the links' net mass rate ṁ = Σ q_in − Σ q_out and
net enthalpy rate Ḣ = Σ q_in h_up − Σ q_out h (review eqs. 39–45, generalised to the
full energy balance of an open control volume) and the heat Q̇ from the wall:

.. math::

    \frac{d(m u)}{dt} = \dot H + \dot Q, \qquad
    m c_v \dot T = \dot H + \dot Q - \dot m\,u
                   - m \Bigl(\frac{\partial u}{\partial\rho}\Bigr)_T \frac{\dot m}{V}

with (∂u/∂ρ)_T = 0 for the ideal gas.  A thermal model either integrates T from this
balance (adiabatic: Q̇ = 0; heat transfer: Q̇ = h_i A_i (T_w − T)) or imposes T(t)
(isothermal, polytropic) and then reports the Q̇ the balance needs for it.  The lumped
wall: m_w c_w Ṫ_w = h_o A_o (T_amb − T_w) − Q̇.

>>> # 1 kg of ideal air (cv 717.6) at 293.15 K takes 0.01 kg/s at 293.15 K (cp T):
>>> cv, cp, T = 717.625, 1004.675, 293.15
>>> round(gas_temperature_rate(1.0, 0.1, cv * T, cv, 0.0, 0.01, 0.01 * cp * T, 0.0), 4)
1.1726
>>> round(0.01 * (cp - cv) * T / (1.0 * cv), 4)  # = q (h_in − u) / (m c_v)
1.1726
"""

from __future__ import annotations

from typing import Any

from ..thermo.heat import h_inner_jets, jet_momentum, jet_nusselt, jet_stirred_nusselt

__all__ = [
    "gas_temperature_rate",
    "h_inner_jets",
    "heat_for_temperature_rate",
    "jet_momentum",
    "jet_nusselt",
    "jet_stirred_nusselt",
    "polytropic_cv_temperature_rate",
    "polytropic_cv_temperature_rate_real",
    "polytropic_temperature",
    "polytropic_temperature_rate",
    "wall_conduction_rates",
    "wall_heat",
    "wall_temperature_rate",
]


def gas_temperature_rate(m: Any, V: Any, u: Any, cv: Any, dudrho: Any, dm: Any, dH: Any, Q: Any) -> Any:
    """dT/dt of the gas from the energy balance [K/s].

    Parameters
    ----------
    m : gas mass [kg];  V : tank volume [m³]
    u : specific internal energy [J/kg];  cv : isochoric heat capacity [J/(kg K)]
    dudrho : (∂u/∂ρ)_T [J m³/kg²] (0 for the ideal gas)
    dm : net mass rate into the tank [kg/s];  dH : net enthalpy rate into the tank [W]
    Q : heat rate into the gas [W]
    """
    return (dH + Q - dm * u - m * dudrho * dm / V) / (m * cv)


def heat_for_temperature_rate(m: Any, V: Any, u: Any, cv: Any, dudrho: Any, dm: Any, dH: Any, dTdt: Any) -> Any:
    """Heat rate [W] the energy balance needs for the gas to follow dT/dt (0 for the
    isothermal tank, the polytrope's rate for the polytropic one): the inverse of
    :func:`gas_temperature_rate`.

    >>> heat_for_temperature_rate(1.0, 0.1, 2e5, 717.6, 0.0, 0.0, 0.0, 0.0)
    0.0
    """
    return dm * u + m * (cv * dTdt + dudrho * dm / V) - dH


def polytropic_temperature(p0: Any, rho0: Any, rho: Any, n: Any, R: Any) -> Any:
    """Ideal-gas temperature on the polytrope p/ρⁿ = p0/ρ0ⁿ through the initial state [K]
    (review eq. 53): T = p0 (ρ/ρ0)ⁿ / (ρ R).

    >>> round(polytropic_temperature(1e5, 1.2, 1.2, 1.3, 287.05), 4)
    290.3095
    """
    return p0 * (rho / rho0) ** n / (rho * R)


def polytropic_temperature_rate(n: Any, T: Any, rho: Any, drho: Any) -> Any:
    """dT/dt along the ideal-gas polytrope [K/s]: (n − 1) T/ρ · dρ/dt."""
    return (n - 1.0) * T / rho * drho


def polytropic_cv_temperature_rate(m: Any, T: Any, qin: Any, qout: Any, qTin: Any, n: Any) -> Any:
    """dT/dt of the control-volume polytrope [K/s] (ideal-gas form of the pneumatics
    literature): m dT/dt = Σ q_in (n T_in − T) − q_out (n − 1) T, with ``qTin`` = Σ q_in T_in
    [kg K/s]; n = κ is the adiabatic energy balance of the ideal gas, n = 1 the isothermal tank.

    >>> kappa, m, T, Tin, q = 1.4, 0.5, 280.0, 310.0, 0.02     # = the adiabatic rate at n = κ
    >>> round(polytropic_cv_temperature_rate(m, T, q, 0.0, q * Tin, kappa), 9), round(q * (kappa * Tin - T) / m, 9)
    (6.16, 6.16)
    """
    return (n * qTin - qin * T - (n - 1.0) * T * qout) / m


def polytropic_cv_temperature_rate_real(m: Any, T: Any, qin: Any, qTin: Any, dT_adiabatic: Any, n: Any,
                                        kappa0: Any) -> Any:
    r"""dT/dt of the control-volume polytrope for any gas [K/s]: the ideal-gas law of
    :func:`polytropic_cv_temperature_rate` is the isothermal-mixing rate Σ q_in (T_in − T)/m
    moved towards the adiabatic rate by (n − 1)/(κ0 − 1),

    .. math:: \dot T = \dot T_{mix} + \frac{n - 1}{\kappa_0 - 1}(\dot T_{ad} - \dot T_{mix}),

    with ``dT_adiabatic`` the energy balance's rate at Q̇ = 0 (:func:`gas_temperature_rate`)
    and κ0 the fluid's ideal-gas κ: n = κ0 is the adiabatic tank and n = 1 the isothermal one
    for the real gas too, and for the ideal gas it is the same law.

    >>> kappa, m, T, Tin, q = 1.4, 0.5, 280.0, 310.0, 0.02
    >>> ad = q * (kappa * Tin - T) / m                       # the ideal gas's adiabatic rate
    >>> a = polytropic_cv_temperature_rate_real(m, T, q, q * Tin, ad, 1.2, kappa)
    >>> b = polytropic_cv_temperature_rate(m, T, q, 0.0, q * Tin, 1.2)
    >>> abs(a - b) < 1e-12
    True
    """
    mix = (qTin - qin * T) / m
    return mix + (n - 1.0) / (kappa0 - 1.0) * (dT_adiabatic - mix)


def wall_heat(h_i: Any, A_i: Any, Tw: Any, T: Any) -> Any:
    """Heat rate from the wall into the gas [W]: h_i A_i (T_w − T)."""
    return h_i * A_i * (Tw - T)


def wall_temperature_rate(Q: Any, h_out: Any, A_out: Any, T_amb: Any, Tw: Any, mc_wall: Any) -> Any:
    """dT_w/dt of the lumped wall [K/s]: (h_o A_o (T_amb − T_w) − Q̇) / (m_w c_w)."""
    return (h_out * A_out * (T_amb - Tw) - Q) / mc_wall


def wall_conduction_rates(Tn: Any, Q: Any, h_out: Any, A_out: Any, T_amb: Any, C: Any, G: Any) -> Any:
    r"""dT/dt of the nodes of a 1-D wall [K/s] (finite volumes through the thickness).

    Node 0 is the inner surface (it gives the heat Q̇ [W] to the gas), node N−1 the outer
    surface (it takes h_o A_o (T_amb − T_{N−1}) from the ambient); between nodes j and j+1
    the conductance G_j = k A_{j+½}/Δx [W/K]; C_j [J/K] the nodes' heat capacities:

    .. math:: C_j \dot T_j = G_{j-1}(T_{j-1} - T_j) + G_j (T_{j+1} - T_j) + \dot Q_j^{ext}

    ``Tn``, ``C`` of length N ≥ 2, ``G`` of length N − 1 (NumPy arrays).  With G → ∞ the
    nodes share one temperature and the sum is the lumped wall of
    :func:`wall_temperature_rate` (its thin-wall limit).

    >>> import numpy as np
    >>> r = wall_conduction_rates(np.array([300.0, 300.0]), 10.0, 5.0, 1.0, 300.0, np.array([5.0, 5.0]),
    ...                           np.array([1e3]))
    >>> [round(float(x), 6) for x in r]          # the gas takes 10 W from the inner node
    [-2.0, 0.0]
    """
    import numpy as np

    flux = G * (Tn[1:] - Tn[:-1])  # W from node j+1 to node j
    q = np.zeros_like(Tn)
    q[:-1] += flux
    q[1:] -= flux
    q[0] -= Q
    q[-1] += h_out * A_out * (T_amb - Tn[-1])
    return q / C
