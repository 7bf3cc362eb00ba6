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
('isothermal', 'adiabatic', 'polytropic', 'heat-transfer')
>>> resolve("ht"), resolve(None), resolve(None, context="apps")
('heat-transfer', 'heat-transfer', 'isothermal')
>>> get("polytropic").needs_n, get("heat-transfer").needs_vessel
(True, True)
"""

from __future__ import annotations

from typing import Any, ClassVar

from ..errors import InputError

__all__ = ["CONTEXTS", "DEFAULTS", "ThermalModel", "describe", "get", "names", "register", "resolve"]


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


#: contexts in which thermal models are offered: the engine (single runs, batches,
#: sweeps), the vehicle's high-pressure tank, the applications' receivers (brake, CAES,
#: recovery) and the flow fits of measured logs
CONTEXTS = ("engine", "vehicle", "apps", "fit")

#: the default thermal model of each context, stated once.  The engine's default is the
#: physically right one (the review's point: isothermal and adiabatic assumptions mislead);
#: the applications' receivers and the flow fits default to isothermal, the assumption of
#: the review's and the standards' own methods there (eqs. 1-5, 18-35; ISO 6358-2's
#: isothermal tank).
DEFAULTS: dict[str, str] = {"engine": "heat-transfer", "vehicle": "heat-transfer", "apps": "isothermal",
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


def _key(text: str) -> str:
    return str(text).strip().lower().replace("_", "-").replace(" ", "-")


@register
class Isothermal(ThermalModel):
    name = "isothermal"
    aliases = ("iso",)
    summary = "gas at its initial temperature throughout (the heat that keeps it so is reported)"
    fixed_T = True
    contexts = frozenset(CONTEXTS)


@register
class Adiabatic(ThermalModel):
    name = "adiabatic"
    summary = "no heat exchanged: the full energy balance of the open tank"
    contexts = frozenset(CONTEXTS)


@register
class Polytropic(ThermalModel):
    name = "polytropic"
    aliases = ("poly",)
    summary = "p/rho^n = const in each tank (the review's eqs. 41-45, 53; needs n)"
    needs_n = True
    fixed_T = True
    contexts = frozenset({"engine", "fit"})


@register
class HeatTransfer(ThermalModel):
    name = "heat-transfer"
    aliases = ("ht", "heat", "heattransfer")
    summary = ("natural convection and the inlet jet inside, a lumped wall, h_out outside "
               "(airtank.thermo.heat)")
    needs_vessel = True
    has_wall = True
    contexts = frozenset(CONTEXTS)


def names(context: str = "engine") -> tuple[str, ...]:
    """Canonical names of the thermal models offered in ``context``, in registry order."""
    if context not in CONTEXTS:
        raise ValueError(f"unknown context {context!r}")
    return tuple(n for n, c in _REGISTRY.items() if context in c.contexts)


def resolve(thermal: Any, *, context: str = "engine", param: str = "thermal",
            assumptions: list[str] | None = None, extra: tuple[str, ...] = ()) -> str:
    """Canonical name of ``thermal`` (an alias, any case, ``_`` for ``-``) in ``context``;
    None gives the context's default (noted in ``assumptions`` when a list is given).
    ``extra`` admits context-specific pseudo-models by exact name (the fits' ``measured``).
    Raises InputError naming the choices."""
    if thermal is None:
        d = DEFAULTS[context]
        if assumptions is not None:
            assumptions.append(f"thermal model not given: {d} ({_REGISTRY[d].summary})")
        return d
    k = _key(thermal)
    if k in extra:
        return k
    name = _ALIASES.get(k)
    choices = (*names(context), *extra)
    if name is None or name not in choices:
        raise InputError(f"unknown thermal model {thermal!r}: use {', '.join(choices)}", param=param)
    return name


def get(name: str) -> type[ThermalModel]:
    """The model class of a canonical name (see :func:`resolve`)."""
    return _REGISTRY[resolve(name)]


def describe(context: str = "engine") -> str:
    """Help text listing the models of ``context`` and the default."""
    items = "; ".join(f"{n}: {_REGISTRY[n].summary}" for n in names(context))
    return f"{items} (default {DEFAULTS[context]})"
