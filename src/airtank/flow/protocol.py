"""The flow-component protocol: what the engines may ask of a component.

Every built-in component (:class:`~airtank.flow.components.ISO6358` and the orifice built
on it, :class:`~airtank.flow.components.Nozzle`, the networks
:class:`~airtank.flow.network.Series` and :class:`~airtank.flow.network.Parallel`, the
vehicle's :class:`~airtank.vehicle.motor.MotorDemand`) implements :class:`FlowComponent`.
A user's own component needs only ``qm`` and ``to_dict``; :func:`as_component` wraps it in
an adapter that supplies the other members with documented defaults, so the single-run
engine (``airtank.discharge``, ``airtank.charge``, …) can run it.

>>> class Leak:                       # a laminar leak, q = k (pa - pb)
...     def __init__(self, k): self.k = k
...     def qm(self, pa, Ta, pb, Tb, gas=None): return self.k * (pa - pb)
...     def to_dict(self): return {"kind": "leak", "k_kg_s_Pa": self.k}
>>> c = as_component(Leak(1e-9))
>>> c.qm(2e5, 293.15, 1e5, 293.15), c.critical(2e5, 293.15), c.jet_diameter, c.batch_params()
(0.0001, 0.528, 0.0, None)
>>> isinstance(c, FlowComponent), isinstance(Leak(1e-9), FlowComponent)
(True, False)
"""

from __future__ import annotations

import inspect
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol, runtime_checkable

import numpy as np

from ..constants import T_ANR
from ..errors import InputError
from .iso6358 import R_LAM_DEFAULT

if TYPE_CHECKING:
    from ..gas.base import GasModel

__all__ = [
    "CRITICAL_DEFAULT",
    "KZ",
    "BatchParams",
    "ComponentAdapter",
    "FlowComponent",
    "as_component",
    "implements",
    "jet_diameter",
    "require_batch_params",
]

#: κ and Z of the two end states of a component, ``((kappa_a, Z_a), (kappa_b, Z_b))``
KZ = tuple[tuple[float, float], tuple[float, float]]

#: critical pressure ratio assumed for a user component that gives neither ``critical`` nor ``b``
CRITICAL_DEFAULT = 0.528


@runtime_checkable
class FlowComponent(Protocol):
    """A flow component between side a and side b of an engine link.

    All pressures absolute [Pa], temperatures [K], mass flows [kg/s].  ``gas`` is a gas
    backend of :mod:`airtank.gas` (``None`` = ideal air); a component never writes into it.
    """

    def qm(self, pa: float, Ta: float, pb: float, Tb: float, gas: GasModel | None = None,
           kz: KZ | None = None) -> float:
        """Signed mass flow from side a to side b [kg/s]; negative when b is upstream.

        ``kz`` = ``((kappa_a, Z_a), (kappa_b, Z_b))`` of the two end states, passed by the
        engine for a real gas; a component that needs κ or Z computes them from ``gas``
        when ``kz`` is None.
        """
        ...

    def qm_max(self, p1: float, T1: float, gas: GasModel | None = None) -> float:
        """Choked (maximum) mass flow from the upstream state p1, T1 [kg/s]."""
        ...

    def critical(self, p1: float, T1: float, gas: GasModel | None = None) -> float:
        """Critical pressure ratio p2/p1 at the upstream state p1, T1 [-]."""
        ...

    def regime(self, p1: float, p2: float) -> str:
        """Flow regime from upstream p1 to downstream p2: 'choked', 'subsonic', 'laminar' or 'none'."""
        ...

    @property
    def r_lam(self) -> float:
        """Start of the laminar band p2/p1 [-]; 1 = no band."""
        ...

    @property
    def jet_diameter(self) -> float:
        """Effective diameter of the jet blown into a downstream tank [m] (0 = no jet term)."""
        ...

    def batch_params(self) -> BatchParams | None:
        """Parameters of the batch engine, or None if it cannot run this component."""
        ...

    def to_dict(self) -> dict[str, Any]:
        """Parameters as JSON, SI keys with the unit in the name (``C_m3_s_Pa``, ``d_m``)."""
        ...


#: the members of the protocol, with whether each is a method
_MEMBERS: tuple[tuple[str, bool], ...] = (
    ("qm", True), ("qm_max", True), ("critical", True), ("regime", True), ("r_lam", False),
    ("jet_diameter", False), ("batch_params", True), ("to_dict", True),
)


@dataclass(frozen=True)
class BatchParams:
    """What the batch engine (:mod:`airtank.sim.batch`) needs of one component.

    Parameters
    ----------
    C : float — sonic conductance [m³/(s·Pa)]; 0 for a nozzle (its flow follows d, cd, κ)
    b : float — critical pressure ratio [-] (κ = 1.4 value for a nozzle)
    m : float — subsonic index of ISO 6358 [-]
    nozzle : bool — isentropic nozzle (True) or ISO 6358 characteristic (False)
    d : float — nozzle diameter [m] (0 unless ``nozzle``)
    cd : float — nozzle discharge coefficient [-] (0 unless ``nozzle``)
    r_lam : float — start of the laminar band [-] (the batch engine uses 0.999 throughout)
    reverse : bool — reverse flow allowed (False for a check valve without cracking pressure)

    >>> from airtank.flow.components import Orifice
    >>> bp = Orifice(3e-3, 0.8).batch_params()
    >>> bp.nozzle, round(bp.C / 1e-8, 4), bp.b
    (False, 1.1251, 0.528)
    >>> bp.component().qm(5e5, 293.15, 1e5, 293.15) == Orifice(3e-3, 0.8).qm(5e5, 293.15, 1e5, 293.15)
    True
    """

    C: float
    b: float
    m: float
    nozzle: bool
    d: float = 0.0
    cd: float = 0.0
    r_lam: float = R_LAM_DEFAULT
    reverse: bool = True

    @property
    def jet_diameter(self) -> float:
        """Effective inlet-jet diameter [m], the same rule as the components' ``jet_diameter``."""
        return float(jet_diameter(self.C, self.nozzle, self.d, self.cd))

    def component(self) -> FlowComponent:
        """The component these parameters describe (ISO 6358 element or nozzle)."""
        from .components import ISO6358, Nozzle

        if self.nozzle:
            return Nozzle(self.d, self.cd, reverse=self.reverse, r_lam=self.r_lam)
        return ISO6358(self.C, self.b, self.m, reverse=self.reverse, r_lam=self.r_lam)

    def to_dict(self) -> dict[str, Any]:
        return {"C_m3_s_Pa": self.C, "b": self.b, "m": self.m, "nozzle": self.nozzle, "d_m": self.d,
                "cd": self.cd, "r_lam": self.r_lam, "reverse": self.reverse}


def jet_diameter(C: Any, nozzle: Any = False, d: Any = 0.0, cd: Any = 0.0) -> Any:
    """The inlet-jet diameter rule [m], for one component or arrays of cases.

    A nozzle of diameter d and discharge coefficient C_d blows a jet of d·√C_d (its vena
    contracta); any other component the jet of the sharp orifice with the same sonic
    conductance C [m³/(s·Pa)]:

    .. math:: d_{jet} = \\sqrt{4 C / (\\pi K)},\\qquad K = \\Psi_{max}\\sqrt{2 R_N T_N}/p_N

    (review eqs. 48–50 solved for d; K ≈ 1.99e-3 m/(s·Pa) for κ = 1.4), which is d·√C_d
    again for an orifice.  The inner heat transfer (:func:`airtank.thermo.heat.h_inner`)
    uses it; the components' ``jet_diameter`` and :attr:`BatchParams.jet_diameter` call it.

    >>> from airtank.flow.components import orifice_C
    >>> round(jet_diameter(orifice_C(4e-3, 0.81)) * 1e3, 9)     # 4 mm · √0.81
    3.6
    >>> jet_diameter(np.array([0.0, orifice_C(4e-3, 0.81)]), np.array([True, False]),
    ...              np.array([3e-3, 0.0]), np.array([0.64, 0.0])).round(9)
    array([0.0024, 0.0036])
    """
    from .components import orifice_K

    if np.ndim(C) == 0 and np.ndim(nozzle) == 0:
        if nozzle:
            return float(d) * math.sqrt(float(cd))
        return math.sqrt(4.0 * float(C) / (math.pi * orifice_K()))
    Ca, na = np.asarray(C, dtype=float), np.asarray(nozzle, dtype=bool)
    with np.errstate(invalid="ignore"):
        return np.where(na, np.asarray(d, dtype=float) * np.sqrt(np.asarray(cd, dtype=float)),
                        np.sqrt(4.0 * Ca / (math.pi * orifice_K())))


def _static(obj: Any, name: str) -> Any:
    """Attribute of ``obj`` without running a property (``_MISSING`` if absent)."""
    try:
        return inspect.getattr_static(obj, name)
    except AttributeError:
        return _MISSING


_MISSING = object()


def _takes(fn: Any) -> tuple[bool, bool]:
    """Whether the callable ``qm`` accepts (the gas as 5th positional argument, ``kz=``)."""
    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):  # builtins without a signature: assume the full form
        return True, True
    params = sig.parameters.values()
    var_kw = any(p.kind is p.VAR_KEYWORD for p in params)
    var_pos = any(p.kind is p.VAR_POSITIONAL for p in params)
    positional = [p for p in params if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
    takes_gas = var_pos or len(positional) >= 5
    kz = sig.parameters.get("kz")
    takes_kz = var_kw or (kz is not None and kz.kind is not kz.POSITIONAL_ONLY)
    return takes_gas, takes_kz


def implements(obj: Any) -> bool:
    """True if ``obj`` has every member of :class:`FlowComponent` (callable where it is a
    method) and its ``qm`` accepts ``kz=``.  Properties are not evaluated."""
    for name, method in _MEMBERS:
        attr = _static(obj, name)
        if attr is _MISSING:
            return False
        if method and not callable(getattr(obj, name)):
            return False
    return _takes(obj.qm) == (True, True)


class ComponentAdapter:
    """A user component with ``qm`` and ``to_dict`` completed to a :class:`FlowComponent`.

    Members the wrapped object has are used; the others default to:

    * ``critical`` → the object's ``b`` if it has one, else 0.528 (:data:`CRITICAL_DEFAULT`);
    * ``regime`` → from the pressure ratio: 'none' when p1 ≤ p2, 'choked' at or below the
      critical ratio (``critical`` evaluated at 293.15 K), 'laminar' above ``r_lam`` (if
      < 1), else 'subsonic';
    * ``r_lam`` → 1 (no laminar band);
    * ``jet_diameter`` → 0 m: no inlet-jet term in the inner heat transfer (said in ``note``,
      which the runs copy to their assumptions);
    * ``batch_params`` → None (the batch engine cannot run it);
    * ``qm_max`` → ``qm(p1, T1, 0, T1, gas)``;
    * ``qm`` without a ``kz`` keyword (or without ``gas``) is called without it.

    Any other attribute (``C``, ``b``, ``note`` …) is read from the wrapped object.
    """

    def __init__(self, wrapped: Any, port: str = "component") -> None:
        self.wrapped = wrapped
        self.port = port
        self._gas_arg, self._kz_arg = _takes(wrapped.qm)
        name = type(wrapped).__name__
        notes = []
        if _static(wrapped, "jet_diameter") is _MISSING:
            notes.append(f"{name} gives no jet_diameter: no inlet-jet term in the heat transfer (0 m)")
        if _static(wrapped, "critical") is _MISSING and _static(wrapped, "b") is _MISSING:
            notes.append(f"{name} gives no critical ratio: {CRITICAL_DEFAULT} assumed for its regime events")
        self.defaults_note = "; ".join(notes)

    def __getattr__(self, name: str) -> Any:
        if name == "wrapped":  # not yet set (copy, pickle): no recursion
            raise AttributeError(name)
        return getattr(self.wrapped, name)

    def __repr__(self) -> str:
        return f"ComponentAdapter({self.wrapped!r})"

    @property
    def note(self) -> str:
        own = str(getattr(self.wrapped, "note", "") or "")
        return "; ".join(x for x in (own, self.defaults_note) if x)

    def qm(self, pa: float, Ta: float, pb: float, Tb: float, gas: GasModel | None = None,
           kz: KZ | None = None) -> float:
        w = self.wrapped
        if self._kz_arg:
            return float(w.qm(pa, Ta, pb, Tb, gas, kz=kz))
        if self._gas_arg:
            return float(w.qm(pa, Ta, pb, Tb, gas))
        return float(w.qm(pa, Ta, pb, Tb))

    def qm_max(self, p1: float, T1: float, gas: GasModel | None = None) -> float:
        if _static(self.wrapped, "qm_max") is not _MISSING:
            return float(self.wrapped.qm_max(p1, T1, gas))
        return self.qm(p1, T1, 0.0, T1, gas)

    def critical(self, p1: float, T1: float, gas: GasModel | None = None) -> float:
        w = self.wrapped
        if _static(w, "critical") is not _MISSING:
            return float(w.critical(p1, T1, gas))
        if _static(w, "b") is not _MISSING:
            return float(w.b)
        return CRITICAL_DEFAULT

    @property
    def r_lam(self) -> float:
        if _static(self.wrapped, "r_lam") is not _MISSING:
            return float(self.wrapped.r_lam)
        return 1.0

    @property
    def jet_diameter(self) -> float:
        if _static(self.wrapped, "jet_diameter") is not _MISSING:
            return float(self.wrapped.jet_diameter)
        return 0.0

    def regime(self, p1: float, p2: float) -> str:
        w = self.wrapped
        if _static(w, "regime") is not _MISSING:
            return str(w.regime(p1, p2))
        if p1 <= p2:
            return "none"
        r = p2 / p1
        if r <= self.critical(p1, T_ANR):
            return "choked"
        rl = self.r_lam
        if rl < 1.0 and r > rl:
            return "laminar"
        return "subsonic"

    def batch_params(self) -> BatchParams | None:
        if _static(self.wrapped, "batch_params") is not _MISSING:
            bp = self.wrapped.batch_params()
            return bp if isinstance(bp, BatchParams) else None
        return None

    def to_dict(self) -> dict[str, Any]:
        return dict(self.wrapped.to_dict())


def as_component(obj: Any, port: str = "component") -> FlowComponent:
    """Return ``obj`` as a :class:`FlowComponent`.

    ``obj`` itself if it implements the whole protocol (see :func:`implements`), else a
    :class:`ComponentAdapter` around it.  An adapter passed again is returned unchanged.

    Parameters
    ----------
    obj : object with ``qm(pa, Ta, pb, Tb, gas=None)`` [kg/s] and ``to_dict()``
    port : the parameter name for error messages (``outlet``, ``inlet``, …)

    Raises
    ------
    InputError
        if ``qm`` is missing or not callable, or ``to_dict`` is missing.
    """
    if isinstance(obj, ComponentAdapter):
        return obj
    name = type(obj).__name__
    qm = getattr(obj, "qm", None)
    if qm is None or not callable(qm):
        what = "has no method qm" if qm is None else "has a qm that is not callable"
        raise InputError(
            f"{port}: {name} {what}: a flow component needs qm(pa, Ta, pb, Tb, gas=None) returning the "
            "signed mass flow from side a to side b [kg/s] (or give a SPEC such as 'd=3 mm, cd=0.8')",
            param=port)
    td = getattr(obj, "to_dict", None)
    if td is None or not callable(td):
        raise InputError(
            f"{port}: {name} has no method to_dict: a flow component needs to_dict() returning its "
            "parameters with SI keys (e.g. {'kind': 'leak', 'k_kg_s_Pa': 1e-9}) for the run's inputs",
            param=port)
    if implements(obj):
        return obj  # type: ignore[no-any-return]
    return ComponentAdapter(obj, port)


def require_batch_params(comp: Any, port: str = "component") -> BatchParams:
    """Batch parameters of a component object or SPEC string, or an InputError saying why
    the batch engine cannot run it (cracking pressure; networks and other components).

    >>> require_batch_params("d=3 mm, cd=0.8", "inlet").C > 0
    True
    >>> require_batch_params("C=1 dm3/(s*bar), b=0.3; C=2 dm3/(s*bar), b=0.3", "outlet")
    Traceback (most recent call last):
    ...
    airtank.errors.InputError: outlet: Series is not supported by the batch engine (one ISO 6358 component, orifice or nozzle): use airtank.discharge/charge for networks
    """
    from .components import ISO6358

    if isinstance(comp, str):
        from .spec import component

        comp = component(comp, port)
    c = as_component(comp, port)
    bp = c.batch_params()
    if bp is not None:
        return bp
    inner = c.wrapped if isinstance(c, ComponentAdapter) else c
    if isinstance(inner, ISO6358) and inner.dp_crack:
        raise InputError(f"{port}: the batch engine has no cracking pressure (dp_crack = {inner.dp_crack:g} Pa): "
                         "use airtank.discharge/charge for check valves", param=port)
    raise InputError(f"{port}: {type(inner).__name__} is not supported by the batch engine (one ISO 6358 "
                     "component, orifice or nozzle): use airtank.discharge/charge for networks", param=port)
