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
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..constants import RHO_ANR, T_ANR
from ..errors import ConvergenceError, InputError
from .components import ISO6358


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


@dataclass
class Series:
    """Components in series (listed upstream → downstream)."""

    elements: list[Any]
    kind: str = "series"

    def __post_init__(self) -> None:
        if len(self.elements) < 1:
            raise InputError("a series needs at least one component", param="component")

    def _downstream(self, el: Any, p_up: float, T: float, q: float, gas: Any) -> float:
        """Pressure downstream of ``el`` that passes mass flow q from p_up (≥ 0)."""
        qmax = el.qm(p_up, T, 0.0, T, gas)
        if q >= qmax:
            return 0.0
        return _brent(lambda p2: el.qm(p_up, T, p2, T, gas) - q, 0.0, p_up, xtol=1e-9 * p_up)

    def _end_pressure(self, q: float, p1: float, T1: float, gas: Any) -> float:
        p = p1
        for el in self.elements:
            p = self._downstream(el, p, T1, q, gas)
            if p <= 0.0:
                return -1.0
        return p

    def qm(self, pa: float, Ta: float, pb: float, Tb: float, gas: Any = None) -> float:
        if len(self.elements) == 1:
            return float(self.elements[0].qm(pa, Ta, pb, Tb, gas))
        if pa == pb:
            return 0.0
        if pa < pb:
            if not self.reverse:
                return 0.0
            return -Series(self.elements[::-1]).qm(pb, Tb, pa, Ta, gas)
        qhi = min(el.qm(pa, Ta, 0.0, Ta, gas) for el in self.elements)
        if self._end_pressure(qhi * (1 - 1e-12), pa, Ta, gas) >= pb:
            return qhi
        try:
            return _brent(lambda q: self._end_pressure(q, pa, Ta, gas) - pb, 0.0, qhi * (1 - 1e-12),
                          xtol=1e-12 * qhi)
        except ValueError as exc:  # pragma: no cover - defensive
            raise ConvergenceError(f"series network did not converge: {exc}") from None

    def qm_max(self, p1: float, T1: float, gas: Any = None) -> float:
        return self.qm(p1, T1, 1e-6 * p1, T1, gas)

    @property
    def reverse(self) -> bool:
        """Reverse flow is possible only if every element lets it through."""
        return all(getattr(e, "reverse", True) for e in self.elements)

    @property
    def b(self) -> float:
        return self.equivalent().b

    def critical(self, p1: float, T1: float, gas: Any = None) -> float:
        return self.b

    def regime(self, p1: float, p2: float) -> str:
        eq = self.equivalent()
        return eq.regime(p1, p2)

    def equivalent(self, fit_m: bool = False, T: float = T_ANR, gas: Any = None) -> ISO6358:
        return _equivalent(self, fit_m, T, gas)

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "series", "elements": [e.to_dict() for e in self.elements]}


@dataclass
class Parallel:
    """Components in parallel (flows add)."""

    elements: list[Any]
    kind: str = "parallel"

    def __post_init__(self) -> None:
        if len(self.elements) < 1:
            raise InputError("a parallel group needs at least one component", param="component")

    def qm(self, pa: float, Ta: float, pb: float, Tb: float, gas: Any = None) -> float:
        return float(sum(el.qm(pa, Ta, pb, Tb, gas) for el in self.elements))

    def qm_max(self, p1: float, T1: float, gas: Any = None) -> float:
        return self.qm(p1, T1, 0.0, T1, gas)

    @property
    def b(self) -> float:
        return self.equivalent().b

    def critical(self, p1: float, T1: float, gas: Any = None) -> float:
        return self.b

    def regime(self, p1: float, p2: float) -> str:
        return self.equivalent().regime(p1, p2)

    def equivalent(self, fit_m: bool = False, T: float = T_ANR, gas: Any = None) -> ISO6358:
        return _equivalent(self, fit_m, T, gas)

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "parallel", "elements": [e.to_dict() for e in self.elements]}


_EQ_CACHE: dict[int, tuple[Any, ISO6358]] = {}


def _equivalent(net: Any, fit_m: bool, T: float, gas: Any) -> ISO6358:
    """Fit C, b (and m) of an ISO 6358 characteristic to a network (ISO 6358-3 approach).

    C from the choked flow at p2 → 0; b (and m) by least squares on the subsonic branch
    of the computed characteristic at 60 pressure ratios.
    """
    key = id(net)
    hit = _EQ_CACHE.get(key)
    if hit is not None and hit[0] is net and not fit_m:
        return hit[1]
    from scipy.optimize import least_squares

    p1 = 7e5
    qmax = net.qm(p1, T, 1e-9 * p1, T, gas)
    C = qmax / (RHO_ANR * p1 * math.sqrt(T_ANR / T))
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
    eq = ISO6358(C, float(sol.x[0]), float(sol.x[1]) if fit_m else 0.5, kind="equivalent",
                 note="equivalent C and b fitted to the network characteristic (ISO 6358-3 approach)")
    if not fit_m:
        _EQ_CACHE[key] = (net, eq)
    return eq


def series_S_approx(S: list[float]) -> float:
    """Closed approximation for JIS effective areas in series: 1/S² = Σ 1/S_i².

    >>> round(series_S_approx([5.0, 5.0]), 4)
    3.5355
    """
    return 1.0 / math.sqrt(sum(1.0 / s**2 for s in S))
