"""Components in series and in parallel (ISO 6358-3 approach: solved numerically).

Series: the same mass flow passes every element; the intermediate pressures are found so
that each element's flow equals it (the gas temperature is taken constant along the chain,
i.e. isenthalpic throttling of an ideal gas).  Parallel: flows add.  ``equivalent()``
fits the C and b (m fixed or fitted) of the chain to its computed characteristic.

>>> from airtank.flow.components import ISO6358
>>> s = Series([ISO6358(2e-8, 0.3), ISO6358(2e-8, 0.3)])
>>> eq = s.equivalent()
>>> round(eq.C / 1e-8, 3), round(eq.b, 3)
(1.514, 0.205)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..constants import RHO_ANR, T_ANR
from ..errors import ConvergenceError, InputError
from .components import ISO6358
from .protocol import KZ, BatchParams, FlowComponent, as_component, jet_diameter


def _bisect(f: Any, lo: float, hi: float, tol: float = 1e-13, it: int = 200) -> float:
    flo = f(lo)
    for _ in range(it):
        mid = 0.5 * (lo + hi)
        fm = f(mid)
        if (fm > 0) == (flo > 0):
            lo, flo = mid, fm
        else:
            hi = mid
        if hi - lo <= tol * max(abs(hi), 1.0):
            break
    return 0.5 * (lo + hi)


def _brent(f: Any, lo: float, hi: float, xtol: float) -> float:
    from scipy.optimize import brentq

    return float(brentq(f, lo, hi, xtol=xtol, rtol=1e-13, maxiter=200))


class _Network:
    """What Series and Parallel share: the fitted equivalent and the protocol members
    that follow from it (:class:`airtank.flow.protocol.FlowComponent`)."""

    elements: list[FlowComponent]
    _eq: ISO6358 | None

    def equivalent(self, fit_m: bool = False, T: float = T_ANR, gas: Any = None) -> ISO6358:
        """ISO 6358 (C, b[, m]) fitted to the network's characteristic (ISO 6358-3 approach).

        The default fit (m = ½, T = 293.15 K, ideal air) is computed once per network."""
        if fit_m or T != T_ANR or gas is not None:
            return _equivalent(self, fit_m, T, gas)
        if self._eq is None:
            self._eq = _equivalent(self, False, T_ANR, None)
        return self._eq

    @property
    def b(self) -> float:
        """Critical ratio of the fitted equivalent [-]."""
        return self.equivalent().b

    def critical(self, p1: float, T1: float, gas: Any = None) -> float:
        """Critical ratio of the fitted equivalent [-]."""
        return self.b

    def regime(self, p1: float, p2: float) -> str:
        """Regime of the fitted equivalent."""
        return self.equivalent().regime(p1, p2)

    @property
    def r_lam(self) -> float:
        """1: the network itself declares no laminar band (its elements have theirs)."""
        return 1.0

    @property
    def jet_diameter(self) -> float:
        """Inlet-jet diameter [m] of the orifice with the network's equivalent C."""
        return float(jet_diameter(_choked(self, T_ANR, None)[1]))

    def batch_params(self) -> BatchParams | None:
        """None: the batch engine runs single components only."""
        return None


@dataclass
class Series(_Network):
    """Components in series (listed upstream → downstream).

    Elements that are not full :class:`~airtank.flow.protocol.FlowComponent` s are wrapped
    by :func:`~airtank.flow.protocol.as_component`.  ``kz`` reaches the element of a
    one-element series; in a longer chain the inner nodes' κ, Z come from the gas.
    """

    elements: list[Any]
    kind: str = "series"
    _eq: ISO6358 | None = field(default=None, init=False, repr=False, compare=False)
    _reversed: list[FlowComponent] = field(default_factory=list, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if len(self.elements) < 1:
            raise InputError("a series needs at least one component", param="component")
        self.elements = [as_component(e, "component") for e in self.elements]
        self._reversed = self.elements[::-1]

    def qm(self, pa: float, Ta: float, pb: float, Tb: float, gas: Any = None, kz: KZ | None = None) -> float:
        """Signed mass flow a → b [kg/s] through the chain."""
        if len(self.elements) == 1:
            return float(self.elements[0].qm(pa, Ta, pb, Tb, gas, kz=kz))
        if pa == pb:
            return 0.0
        if pa < pb:
            if not self.reverse:
                return 0.0
            return -_chain_qm(self._reversed, pb, Tb, pa, gas)
        return _chain_qm(self.elements, pa, Ta, pb, gas)

    def qm_max(self, p1: float, T1: float, gas: Any = None) -> float:
        """Choked mass flow of the chain at upstream p1, T1 [kg/s]."""
        return self.qm(p1, T1, 1e-6 * p1, T1, gas)

    @property
    def reverse(self) -> bool:
        """Reverse flow is possible only if every element lets it through."""
        return all(getattr(e, "reverse", True) for e in self.elements)

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "series", "elements": [e.to_dict() for e in self.elements]}


def _downstream(el: FlowComponent, p_up: float, T: float, q: float, gas: Any) -> float:
    """Pressure downstream of ``el`` that passes mass flow q from p_up (≥ 0)."""
    qmax = el.qm(p_up, T, 0.0, T, gas)
    if q >= qmax:
        return 0.0
    return _brent(lambda p2: el.qm(p_up, T, p2, T, gas) - q, 0.0, p_up, xtol=1e-9 * p_up)


def _end_pressure(elements: list[FlowComponent], q: float, p1: float, T1: float, gas: Any) -> float:
    p = p1
    for el in elements:
        p = _downstream(el, p, T1, q, gas)
        if p <= 0.0:
            return -1.0
    return p


def _chain_qm(elements: list[FlowComponent], p1: float, T1: float, p2: float, gas: Any) -> float:
    """Mass flow [kg/s] through elements in series from p1, T1 to p2 < p1 (T constant along)."""
    qhi = min(el.qm(p1, T1, 0.0, T1, gas) for el in elements)
    if _end_pressure(elements, qhi * (1 - 1e-12), p1, T1, gas) >= p2:
        return qhi
    try:
        return _brent(lambda q: _end_pressure(elements, q, p1, T1, gas) - p2, 0.0, qhi * (1 - 1e-12),
                      xtol=1e-12 * qhi)
    except ValueError as exc:  # pragma: no cover - defensive
        raise ConvergenceError(f"series network did not converge: {exc}") from None


@dataclass
class Parallel(_Network):
    """Components in parallel (flows add; each element sees both end states, and ``kz``)."""

    elements: list[Any]
    kind: str = "parallel"
    _eq: ISO6358 | None = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if len(self.elements) < 1:
            raise InputError("a parallel group needs at least one component", param="component")
        self.elements = [as_component(e, "component") for e in self.elements]

    def qm(self, pa: float, Ta: float, pb: float, Tb: float, gas: Any = None, kz: KZ | None = None) -> float:
        """Signed mass flow a → b [kg/s], the sum over the elements."""
        return float(sum(el.qm(pa, Ta, pb, Tb, gas, kz=kz) for el in self.elements))

    def qm_max(self, p1: float, T1: float, gas: Any = None) -> float:
        """Choked mass flow at upstream p1, T1 [kg/s]."""
        return self.qm(p1, T1, 0.0, T1, gas)

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "parallel", "elements": [e.to_dict() for e in self.elements]}


def _choked(net: Any, T: float, gas: Any) -> tuple[float, float]:
    """Choked mass flow [kg/s] at p1 = 7 bar(a), p2 → 0, and the equivalent sonic
    conductance C [m³/(s·Pa)] it gives."""
    p1 = 7e5
    qmax = net.qm(p1, T, 1e-9 * p1, T, gas)
    return qmax, float(qmax / (RHO_ANR * p1 * math.sqrt(T_ANR / T)))


def _equivalent(net: Any, fit_m: bool, T: float, gas: Any) -> ISO6358:
    """Fit C, b (and m) of an ISO 6358 characteristic to a network (ISO 6358-3 approach).

    C from the choked flow at p2 → 0; b (and m) by least squares on the subsonic branch
    of the computed characteristic at 60 pressure ratios.
    """
    from scipy.optimize import least_squares

    p1 = 7e5
    qmax, C = _choked(net, T, gas)
    r = np.linspace(0.02, 0.995, 60)
    q = np.array([net.qm(p1, T, ri * p1, T, gas) for ri in r]) / qmax

    def model(x: np.ndarray) -> np.ndarray:
        b = x[0]
        m = x[1] if fit_m else 0.5
        xx = np.clip((r - b) / (1 - b), 0.0, 1.0)
        return np.where(r <= b, 1.0, (1 - xx**2) ** m) - q

    x0 = [0.3, 0.5] if fit_m else [0.3]
    lo = [1e-4, 0.05] if fit_m else [1e-4]
    hi = [0.999, 2.0] if fit_m else [0.999]
    sol = least_squares(model, x0, bounds=(lo, hi))
    return ISO6358(C, float(sol.x[0]), float(sol.x[1]) if fit_m else 0.5, kind="equivalent",
                   note="equivalent C and b fitted to the network characteristic (ISO 6358-3 approach)")


def series_S_approx(S: list[float]) -> float:
    """Closed approximation for JIS effective areas in series: 1/S² = Σ 1/S_i².

    >>> round(series_S_approx([5.0, 5.0]), 4)
    3.5355
    """
    return 1.0 / math.sqrt(sum(1.0 / s**2 for s in S))
