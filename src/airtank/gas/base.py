"""Ideal-gas backend and the common range checks."""

from __future__ import annotations

import math
from typing import Protocol

from ..constants import KAPPA_AIR, KAPPA_N2, R_AIR, R_N2
from ..errors import InputError, ModelRangeError

#: validity range shared by the backends (CoolProp's air/nitrogen EOS is wider; we stop
#: at 1000 bar, far beyond the review's 500 bar, and keep clear of liquefaction)
P_MIN = 1.0  #: [Pa abs]
P_MAX = 100e6  #: [Pa abs] (1000 bar)
T_MIN = 70.0  #: [K]
T_MAX = 1500.0  #: [K]

FLUIDS = {
    # name: (CoolProp name, R [J/(kg K)], kappa, Tc [K], pc [Pa], acentric factor)
    "air": ("Air", R_AIR, KAPPA_AIR, 132.53, 3.7860e6, 0.0335),
    "nitrogen": ("Nitrogen", R_N2, KAPPA_N2, 126.19, 3.3958e6, 0.0372),
}


def check_fluid(fluid: str) -> str:
    f = str(fluid).lower().strip()
    if f in ("n2",):
        f = "nitrogen"
    if f not in FLUIDS:
        raise InputError(f"unknown fluid {fluid!r}: use air or nitrogen", param="fluid")
    return f


class GasModel(Protocol):
    """The interface every gas backend implements (ideal, CoolProp real, fitted fast).

    States are given as (ρ [kg/m³], T [K]) — the engine's state variables — or (p [Pa abs],
    T [K]); energies are specific [J/kg].  ``props`` returns ``(p, u, h, cv, (∂u/∂ρ)_T)``,
    ``kappa`` the isentropic exponent [-], ``Z`` the compressibility factor [-], and
    ``check`` raises :class:`airtank.errors.ModelRangeError` outside the backend's range.

    Attributes
    ----------
    name : str
        ``"ideal"``, ``"real"`` or ``"fast"``.
    fluid : str
        ``"air"`` or ``"nitrogen"``.
    R : float
        Specific gas constant [J/(kg·K)].

    References
    ----------
    The gas layer of docs/architecture.md; equations of state: REFERENCE.md §3.

    Examples
    --------
    >>> from airtank.gas import get_gas
    >>> g: GasModel = get_gas("air")
    >>> round(g.rho(1e5, 293.15), 4), g.Z(1.2, 293.15)
    (1.1884, 1.0)
    """

    name: str
    fluid: str
    R: float

    def rho(self, p: float, T: float) -> float: ...
    def pressure(self, rho: float, T: float) -> float: ...
    def props(self, rho: float, T: float) -> tuple[float, float, float, float, float]: ...
    def props_cp(self, rho: float, T: float) -> tuple[float, float, float, float, float, float]: ...
    def h_pT(self, p: float, T: float) -> float: ...
    def kappa(self, p: float, T: float) -> float: ...
    def Z(self, rho: float, T: float) -> float: ...
    def T_from_rho_p(self, rho: float, p: float) -> float: ...
    def check(self, p: float, T: float, param: str | None = None) -> None: ...


def range_check(p: float, T: float, param: str | None, backend: str) -> None:
    """Raise ModelRangeError if (p, T) is outside the backends' validity range."""
    if not (math.isfinite(p) and P_MIN <= p <= P_MAX):
        raise ModelRangeError(
            f"pressure {p / 1e5:.6g} bar(a) is outside the {backend} gas model's range "
            f"{P_MIN / 1e5:g}–{P_MAX / 1e5:g} bar(a)",
            param=param,
        )
    if not (math.isfinite(T) and T_MIN <= T <= T_MAX):
        raise ModelRangeError(
            f"temperature {T:.6g} K is outside the {backend} gas model's range {T_MIN:g}–{T_MAX:g} K",
            param=param,
        )


class IdealGas:
    """Calorically perfect ideal gas: p = ρRT, u = c_v T, h = c_p T.

    Parameters
    ----------
    fluid : str
        ``"air"`` (R = 287.05 J/(kg K), κ = 1.4) or ``"nitrogen"`` (R = 296.80, κ = 1.4).
    kappa : float, optional
        Ratio of specific heats [-], to override the fluid's.

    References
    ----------
    The calorically perfect gas that the review's equations assume (constant κ = 1.4 for
    air); the gas constants of :mod:`airtank.constants` (R = 287.05 J/(kg·K), dry air).

    Examples
    --------
    >>> g = IdealGas("air")
    >>> p, u, h, cv, dudrho = g.props(1.2, 290.0)
    >>> round(p, 1), round(h - u - p / 1.2, 9)
    (99893.4, 0.0)
    """

    name = "ideal"

    def __init__(self, fluid: str = "air", kappa: float | None = None) -> None:
        self.fluid = check_fluid(fluid)
        _, self.R, k, *_ = FLUIDS[self.fluid]
        self._k = float(kappa) if kappa is not None else k
        self.cv = self.R / (self._k - 1.0)
        self.cp = self.cv + self.R

    def rho(self, p: float, T: float) -> float:
        return p / (self.R * T)

    def pressure(self, rho: float, T: float) -> float:
        return rho * self.R * T

    def props(self, rho: float, T: float) -> tuple[float, float, float, float, float]:
        """Return ``(p, u, h, cv, (∂u/∂ρ)_T)`` at (ρ, T)."""
        return rho * self.R * T, self.cv * T, self.cp * T, self.cv, 0.0

    def props_cp(self, rho: float, T: float) -> tuple[float, float, float, float, float, float]:
        """Return ``(p, u, h, cv, (∂u/∂ρ)_T, cp)`` at (ρ, T)."""
        return rho * self.R * T, self.cv * T, self.cp * T, self.cv, 0.0, self.cp

    def h_pT(self, p: float, T: float) -> float:
        return self.cp * T

    def u_pT(self, p: float, T: float) -> float:
        return self.cv * T

    def kappa(self, p: float, T: float) -> float:
        return self._k

    def Z(self, rho: float, T: float) -> float:
        return 1.0

    def T_from_rho_p(self, rho: float, p: float) -> float:
        return p / (rho * self.R)

    def T_from_rho_u(self, rho: float, u: float) -> float:
        return u / self.cv

    def sound_speed(self, p: float, T: float) -> float:
        return math.sqrt(self._k * self.R * T)

    def check(self, p: float, T: float, param: str | None = None) -> None:
        range_check(p, T, param, "ideal")

    def __repr__(self) -> str:
        return f"IdealGas({self.fluid!r})"
