"""The thermal models of a tank, as one registry.

Every path that names a thermal model — the single-run engine, the batched engine, the
vehicle, the applications, the fits, the CLI choices, the case schema, the web form, the
sweep and the docs — takes the names, aliases, defaults and requirements from here.  A
model is one class: its name, what it needs (a vessel geometry, a polytropic index), and
its hooks into the kernel (:mod:`airtank.sim.physics`): the gas temperature it imposes (if
any) and the heat it exchanges.  Adding a thermal model is one class here plus its tests;
see docs/architecture.md.

This module imports nothing heavy (it is read by ``airtank --help``).

>>> names()
('isothermal', 'adiabatic', 'polytropic', 'polytropic-review', 'heat-transfer')
>>> resolve("ht"), resolve(None), resolve(None, context="apps")
('heat-transfer', 'heat-transfer', 'isothermal')
>>> get("polytropic").needs_n, get("heat-transfer").needs_vessel
(True, True)
"""

from __future__ import annotations

from typing import Any, ClassVar

from .. import params as _params
from ..errors import InputError
from ..gas.base import FLUIDS
from . import physics

__all__ = ["CONTEXTS", "DEFAULTS", "ThermalModel", "check_n", "describe", "get", "names", "register", "resolve", "unregister"]


class ThermalModel:
    """A thermal model of the gas in a tank (base class of the registry).

    Class attributes
    ----------------
    name : canonical name (the CLI choice, the case-file value, the JSON ``thermal``)
    aliases : other spellings accepted on input
    summary : one line for help texts and docs
    needs_vessel : the model needs the vessel geometry (a volume alone gets the default
        vessel of :func:`airtank.sim.tank.vessel_for_volume`, stated in ``assumptions``)
    needs_n : the model needs the polytropic index ``n``
    has_wall : the wall temperature is a state of the model (otherwise it stays at ambient)
    fixed_T : the gas temperature is imposed by the model (isothermal, polytropic) rather
        than integrated from the energy balance
    contexts : where the model is offered (see :data:`CONTEXTS`)
    """

    name: ClassVar[str] = ""
    aliases: ClassVar[tuple[str, ...]] = ()
    summary: ClassVar[str] = ""
    needs_vessel: ClassVar[bool] = False
    needs_n: ClassVar[bool] = False
    has_wall: ClassVar[bool] = False
    fixed_T: ClassVar[bool] = False
    contexts: ClassVar[frozenset[str]] = frozenset()
    closed_form: ClassVar[bool] = False
    #: a form kept to reproduce the review's numbers, not a physical model of its own
    #: (left out of the validation against measurements)
    review_form: ClassVar[bool] = False

    @staticmethod
    def polytropic_index(kappa: Any, n: Any) -> Any:
        """The index of the polytrope p/ρⁿ the model follows in a discharge, the exponent of
        the closed forms (:mod:`airtank.sim.closed`); closed_form models only."""
        raise NotImplementedError

    # -- hooks into the kernel (airtank.sim.physics); floats or arrays, same code --------
    @staticmethod
    def imposed_T(gas: Any, rho: Any, T0: Any, p0: Any, rho0: Any, n: Any) -> Any:
        """The gas temperature a fixed-T model imposes at density ρ [K] (fixed_T only)."""
        raise NotImplementedError

    @staticmethod
    def imposed_p(gas: Any, rho: Any, T: Any, p0: Any, rho0: Any, n: Any) -> Any:
        """The pressure on the imposed path at density ρ and temperature T [Pa abs]
        (fixed_T only; by default the gas's p(ρ, T))."""
        return gas.pressure(rho, T)

    @staticmethod
    def imposed_T_rate(gas: Any, rho: Any, T: Any, drho: Any, T0: Any, p0: Any, rho0: Any, n: Any) -> Any:
        """dT/dt along the imposed path at density rate dρ/dt [K/s] (fixed_T only)."""
        raise NotImplementedError

    @staticmethod
    def rates(m: Any, V: Any, T: Any, Tw: Any, rho: Any, u: Any, cv: Any, dudrho: Any, cp: Any, dm: Any, dH: Any,
              qin: Any, qout: Any, qTin: Any, dTdt: Any, nu_jet: Any, wall: Any, h_out: Any, T_amb: Any,
              fluid: str, n: Any = None) -> tuple[Any, Any, Any]:
        """(dT/dt [K/s], dT_w/dt [K/s], Q̇ [W]) of a tank: gas mass m [kg], volume V [m³],
        state T, T_w, ρ and properties u, c_v, (∂u/∂ρ)_T, c_p; the links' net mass and
        enthalpy rates dm [kg/s], dH [W], the inflow and outflow qin, qout [kg/s] and the
        inflows' Σ q T_up [kg K/s]; dTdt the imposed rate (fixed-T models, else 0);
        nu_jet the inlet jets' Nusselt number; wall = (L_nat, D, A_i, A_o, m_w c_w) [m, m, m²,
        m², J/K] (heat-transfer only, else None); h_out [W/(m² K)], T_amb [K]; n the
        polytropic index (models that need it)."""
        raise NotImplementedError


#: contexts in which thermal models are offered: the engine (single runs, batches,
#: sweeps), the vehicle's high-pressure tank, the applications' receivers (brake, CAES,
#: recovery) and the flow fits of measured logs
CONTEXTS = ("engine", "vehicle", "apps", "fit")

#: the default thermal model of each context, stated once.  The engine's default is the
#: physically right one (the review's point: isothermal and adiabatic assumptions mislead);
#: the applications' receivers and the flow fits default to isothermal, the assumption of
#: the review's and the standards' own methods there (eqs. 1-5, 18-35; ISO 6358-2's
#: isothermal tank); the vehicle's tank to isothermal, the review's HTB calculation (§8:
#: travel time from the tank's discharge between two pressures) — over a ride of minutes
#: to hours the tank gas stays near ambient.
DEFAULTS: dict[str, str] = {"engine": "heat-transfer", "vehicle": "isothermal", "apps": "isothermal",
                            "fit": "isothermal"}

_REGISTRY: dict[str, type[ThermalModel]] = {}
_ALIASES: dict[str, str] = {}


def register(cls: type[ThermalModel]) -> type[ThermalModel]:
    """Add a thermal model class to the registry (a class decorator)."""
    if not cls.name or cls.name in _REGISTRY:
        raise ValueError(f"thermal model name {cls.name!r} is empty or taken")
    _REGISTRY[cls.name] = cls
    for a in (cls.name, *cls.aliases):
        _ALIASES[_key(a)] = cls.name
    return cls


def unregister(name: str) -> None:
    """Remove a model from the registry (plug-in models and tests; the built-in ones stay)."""
    cls = _REGISTRY.pop(name)
    for a in (cls.name, *cls.aliases):
        _ALIASES.pop(_key(a), None)


def _key(text: str) -> str:
    return str(text).strip().lower().replace("_", "-").replace(" ", "-")


@register
class Isothermal(ThermalModel):
    name = "isothermal"
    aliases = ("iso",)
    summary = "gas at its initial temperature throughout (the heat that keeps it so is reported)"
    fixed_T = True
    contexts = frozenset(CONTEXTS)
    closed_form = True

    @staticmethod
    def polytropic_index(kappa: Any, n: Any) -> Any:
        return 1.0 + 0.0 * kappa

    @staticmethod
    def imposed_T(gas: Any, rho: Any, T0: Any, p0: Any, rho0: Any, n: Any) -> Any:
        return T0

    @staticmethod
    def imposed_T_rate(gas: Any, rho: Any, T: Any, drho: Any, T0: Any, p0: Any, rho0: Any, n: Any) -> Any:
        return 0.0 * drho

    @staticmethod
    def rates(m: Any, V: Any, T: Any, Tw: Any, rho: Any, u: Any, cv: Any, dudrho: Any, cp: Any, dm: Any, dH: Any,
              qin: Any, qout: Any, qTin: Any, dTdt: Any, nu_jet: Any, wall: Any, h_out: Any, T_amb: Any,
              fluid: str, n: Any = None) -> tuple[Any, Any, Any]:
        return 0.0 * dm, 0.0 * dm, physics.heat_for_temperature_rate(m, V, u, cv, dudrho, dm, dH, dTdt)


@register
class Adiabatic(ThermalModel):
    name = "adiabatic"
    summary = "no heat exchanged: the full energy balance of the open tank"
    contexts = frozenset(CONTEXTS)
    closed_form = True

    @staticmethod
    def polytropic_index(kappa: Any, n: Any) -> Any:
        return kappa

    @staticmethod
    def rates(m: Any, V: Any, T: Any, Tw: Any, rho: Any, u: Any, cv: Any, dudrho: Any, cp: Any, dm: Any, dH: Any,
              qin: Any, qout: Any, qTin: Any, dTdt: Any, nu_jet: Any, wall: Any, h_out: Any, T_amb: Any,
              fluid: str, n: Any = None) -> tuple[Any, Any, Any]:
        Q = 0.0 * dm
        return physics.gas_temperature_rate(m, V, u, cv, dudrho, dm, dH, Q), 0.0 * dm, Q


@register
class Polytropic(ThermalModel):
    r"""The polytropic tank as the pneumatics literature writes it for a control volume
    (ideal-gas form; e.g. Richer & Hurmuzlu 2000, Beater 2007):

    .. math:: \frac{dp}{dt} = \frac{R}{V}\bigl(n\,T_{in}\,\dot m_{in} - n\,T\,\dot m_{out}\bigr),
        \qquad m\,\dot T = \dot m_{in}(n T_{in} - T) - \dot m_{out}(n - 1) T

    n = κ is the adiabatic energy balance, n = 1 the isothermal tank (with T_in = T), and a
    discharge follows p/ρⁿ = const; in a charge the gas stays between the isothermal and the
    adiabatic temperature for 1 ≤ n ≤ κ.  The heat that makes the balance hold is reported.
    For the real gas the law is written as the isothermal-mixing rate moved towards the
    energy balance's adiabatic rate by (n − 1)/(κ0 − 1), κ0 the fluid's ideal-gas κ
    (:func:`airtank.sim.physics.polytropic_cv_temperature_rate_real`): the same law for the
    ideal gas, and n = κ0 stays the adiabatic tank (the ideal-gas form was 5.6 K hotter than
    the adiabatic charge of air to 35 bar(a) at n = 1.4, with heat put in).
    The review's literal form (p/ρⁿ = const of the gas in the tank also while charging,
    eqs. 41–45, 53–54), which is hotter than the adiabatic charge for every n < κ, is
    ``polytropic-review``."""

    name = "polytropic"
    aliases = ("poly",)
    summary = ("control-volume polytrope m dT/dt = q_in (n T_in - T) - q_out (n - 1) T: n = kappa adiabatic, "
               "n = 1 isothermal (needs n)")
    needs_n = True
    contexts = frozenset({"engine", "fit"})
    closed_form = True

    @staticmethod
    def polytropic_index(kappa: Any, n: Any) -> Any:
        return n

    @staticmethod
    def rates(m: Any, V: Any, T: Any, Tw: Any, rho: Any, u: Any, cv: Any, dudrho: Any, cp: Any, dm: Any, dH: Any,
              qin: Any, qout: Any, qTin: Any, dTdt: Any, nu_jet: Any, wall: Any, h_out: Any, T_amb: Any,
              fluid: str, n: Any = None) -> tuple[Any, Any, Any]:
        # the real-gas form of the law (for the ideal gas the same as
        # physics.polytropic_cv_temperature_rate): n = κ0 is the energy balance's adiabatic
        # rate also where (∂u/∂ρ)_T ≠ 0 and h ≠ c_p T
        dT_ad = physics.gas_temperature_rate(m, V, u, cv, dudrho, dm, dH, 0.0 * dm)
        dT = physics.polytropic_cv_temperature_rate_real(m, T, qin, qTin, dT_ad, n, FLUIDS[fluid][2])
        return dT, 0.0 * dm, physics.heat_for_temperature_rate(m, V, u, cv, dudrho, dm, dH, dT)

    #: the accepted polytropic index [-], the parameter table's rule (airtank.params "n")
    N_RANGE = (_params.get("n").range.lo, _params.get("n").range.hi)  # type: ignore[union-attr]


@register
class PolytropicReview(ThermalModel):
    """The review's polytropic tank (eqs. 41–45, 53–55): p/ρⁿ = const of the gas in the tank
    through its initial state, charging and discharging alike (T follows
    T0 (p/p0)^((n−1)/n)).  In a discharge of the ideal gas it equals ``polytropic``; in a charge it ignores
    the enthalpy the inflow brings, so it is hotter than the adiabatic energy balance for
    every n < κ (docs/seed-equations.md, eq. 54).  Kept to reproduce the review's numbers."""

    name = "polytropic-review"
    aliases = ("review-polytropic",)
    summary = "the review's p/rho^n = const of the tank gas, also while charging (eqs. 41-45, 53; needs n)"
    needs_n = True
    fixed_T = True
    contexts = frozenset({"engine", "fit"})
    closed_form = True
    review_form = True

    @staticmethod
    def polytropic_index(kappa: Any, n: Any) -> Any:
        return n

    @staticmethod
    def imposed_T(gas: Any, rho: Any, T0: Any, p0: Any, rho0: Any, n: Any) -> Any:
        if gas.name == "ideal":
            return physics.polytropic_temperature(p0, rho0, rho, n, gas.R)
        return gas.T_from_rho_p(rho, p0 * (rho / rho0) ** n)

    @staticmethod
    def imposed_p(gas: Any, rho: Any, T: Any, p0: Any, rho0: Any, n: Any) -> Any:
        return p0 * (rho / rho0) ** n

    @staticmethod
    def imposed_T_rate(gas: Any, rho: Any, T: Any, drho: Any, T0: Any, p0: Any, rho0: Any, n: Any) -> Any:
        if gas.name == "ideal":
            return physics.polytropic_temperature_rate(n, T, rho, drho)
        # real gas: on the polytrope p(ρ, T(ρ)) = p0 (ρ/ρ0)ⁿ, so
        # dT/dρ = (n p/ρ − (∂p/∂ρ)_T) / (∂p/∂T)_ρ, the partials of the explicit p(ρ, T) by
        # central differences (smooth, no inner solve: ~1e-10 relative; a difference of the
        # implicit T(ρ) carried its solver's noise into the heat and the step control)
        er, eT = 1e-6 * rho, 1e-6 * T
        dpdr = (gas.pressure(rho + er, T) - gas.pressure(rho - er, T)) / (2.0 * er)
        dpdT = (gas.pressure(rho, T + eT) - gas.pressure(rho, T - eT)) / (2.0 * eT)
        return (n * p0 * (rho / rho0) ** n / rho - dpdr) / dpdT * drho

    rates = Isothermal.rates



@register
class HeatTransfer(ThermalModel):
    name = "heat-transfer"
    aliases = ("ht", "heat", "heattransfer")
    summary = ("free convection (Churchill-Chu) and the jet-stirred inlet jet (Colburn) inside, "
               "a lumped or 1-D wall, h_out outside (airtank.thermo.heat)")
    needs_vessel = True
    has_wall = True
    contexts = frozenset(CONTEXTS)

    @staticmethod
    def rates(m: Any, V: Any, T: Any, Tw: Any, rho: Any, u: Any, cv: Any, dudrho: Any, cp: Any, dm: Any, dH: Any,
              qin: Any, qout: Any, qTin: Any, dTdt: Any, nu_jet: Any, wall: Any, h_out: Any, T_amb: Any,
              fluid: str, n: Any = None) -> tuple[Any, Any, Any]:
        L_nat, D, A_i, A_o, mc = wall
        h_i = physics.h_inner_jets(T, Tw, rho, cp, L_nat, fluid, nu_jet, D)
        Q = physics.wall_heat(h_i, A_i, Tw, T)
        dT = physics.gas_temperature_rate(m, V, u, cv, dudrho, dm, dH, Q)
        return dT, physics.wall_temperature_rate(Q, h_out, A_o, T_amb, Tw, mc), Q


def check_n(n: Any, param: str = "n") -> float:
    """The polytropic index as a float, or InputError outside the parameter table's range
    (:data:`airtank.params.TABLE` ``"n"``: [1, 2])."""
    return float(_params.parse("n", n, param=param))


def names(context: str = "engine") -> tuple[str, ...]:
    """Canonical names of the thermal models offered in ``context``, in registry order."""
    _context(context)
    return tuple(n for n, c in _REGISTRY.items() if context in c.contexts)


def _context(context: str) -> str:
    if context not in CONTEXTS:
        raise ValueError(f"unknown context {context!r}: one of {', '.join(CONTEXTS)}")
    return context


def resolve(thermal: Any, *, context: str = "engine", param: str = "thermal",
            assumptions: list[str] | None = None, extra: tuple[str, ...] = ()) -> str:
    """Canonical name of ``thermal`` (an alias, any case, ``_`` for ``-``, surrounding
    blanks ignored) in ``context``; None gives the context's default (noted in
    ``assumptions`` when a list is given).  ``extra`` admits context-specific pseudo-models
    by exact name (the fits' ``measured``).  Raises InputError naming the choices (also for a model
    of another context), ValueError for an unknown context."""
    _context(context)
    if thermal is None:
        d = DEFAULTS[context]
        if assumptions is not None:
            assumptions.append(f"thermal model not given: {d} ({_REGISTRY[d].summary})")
        return d
    choices = (*names(context), *extra)
    if not isinstance(thermal, str) or not thermal.strip():
        what = "is empty" if isinstance(thermal, str) else f"must be a name, got {thermal!r}"
        raise InputError(f"thermal model {what}: use {', '.join(choices)}", param=param)
    k = _key(thermal)
    if k in extra:
        return k
    name = _ALIASES.get(k)
    if name is None or name not in choices:
        raise InputError(f"unknown thermal model {thermal!r}: use {', '.join(choices)}", param=param)
    return name


def get(name: Any) -> type[ThermalModel]:
    """The model class of a name or alias, in any context (None: the engine's default).

    >>> get("ht").name, get(None).name
    ('heat-transfer', 'heat-transfer')
    """
    if name is None:
        return _REGISTRY[DEFAULTS["engine"]]
    canon = _ALIASES.get(_key(name)) if isinstance(name, str) else None
    if canon is None:
        raise InputError(f"unknown thermal model {name!r}: use {', '.join(_REGISTRY)}", param="thermal")
    return _REGISTRY[canon]


def describe(context: str = "engine") -> str:
    """Help text listing the models of ``context`` and the default."""
    items = "; ".join(f"{n}: {_REGISTRY[n].summary}" for n in names(context))
    return f"{items} (default {DEFAULTS[context]})"
