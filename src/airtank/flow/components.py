"""Flow components: ISO 6358 (C, b, m, Δp_c), sharp orifice (review eqs. 48–52) and
isentropic nozzle; conversions from S, Cv, Kv (approximate).

Every component implements :class:`airtank.flow.protocol.FlowComponent`:
``qm(pa, Ta, pb, Tb, gas=None, kz=None)`` → signed mass flow from side a to side b [kg/s]
(negative when b is upstream: flow reverses when the pressures swap), ``qm_max``,
``critical`` and ``regime`` for the regime events, ``r_lam``, ``jet_diameter`` (inner heat
transfer), ``batch_params()`` (batch engine) and ``to_dict()``.

>>> v = ISO6358(C=2e-8, b=0.3)                  # 2 dm³/(s·bar)
>>> round(v.qm(5e5, 293.15, 4e5, 293.15) / 1.185 * 6e4)   # dm³/min (ANR)
420
>>> round(orifice_C(1e-3, 1.0) / 1e-8, 4)         # 1 mm, C_d = 1: C in dm³/(s·bar)
0.1563
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

from ..constants import DM3_S_BAR, KAPPA_AIR, P_ANR, R_AIR, R_ANR, T_ANR
from ..errors import InputError
from .isentropic import critical_state, isentropic_flux
from .iso6358 import R_LAM_DEFAULT, regime, signed_mass_flow_scalar
from .protocol import KZ, BatchParams, jet_diameter

__all__ = [
    "ISO6358",
    "Nozzle",
    "Orifice",
    "S_to_C",
    "critical_ratio",
    "cv_to_C",
    "kv_to_C",
    "nozzle_mass_flow",
    "orifice_C",
    "psi_max",
]


def psi_max(kappa: float = KAPPA_AIR) -> float:
    """Maximum flow function Ψ_max (review eq. 51); 0.4842 for κ = 1.4.

    Parameters
    ----------
    kappa : float
        Ratio of specific heats [-] (1.4 for air).

    Returns
    -------
    float
        Ψ_max [-].

    Examples
    --------
    >>> round(psi_max(1.4), 4)
    0.4842
    """
    return (2.0 / (kappa + 1.0)) ** (1.0 / (kappa - 1.0)) * math.sqrt(kappa / (kappa + 1.0))


def critical_ratio(kappa: float = KAPPA_AIR) -> float:
    """Critical pressure ratio of an isentropic nozzle (review eq. 52); 0.5283 for κ = 1.4.

    Parameters
    ----------
    kappa : float
        Ratio of specific heats [-] (1.4 for air).

    Returns
    -------
    float
        p*/p₁ [-].

    Examples
    --------
    >>> round(critical_ratio(1.4), 4)
    0.5283
    """
    return (2.0 / (kappa + 1.0)) ** (kappa / (kappa - 1.0))


def orifice_K(kappa: float = KAPPA_AIR) -> float:
    """Factor K = Ψ_max √(2 R_N T_N)/p_N of review eq. (50) [m/(s·Pa)] ≈ 1.99e-3.

    >>> round(orifice_K() * 1e3, 3)
    1.99
    """
    return psi_max(kappa) * math.sqrt(2.0 * R_ANR * T_ANR) / P_ANR


def orifice_C(d: float, cd: float = 1.0, kappa: float = KAPPA_AIR) -> float:
    """Sonic conductance of an orifice, C = A·C_d·K (review eqs. 48–50) [m³/(s·Pa)].

    Parameters
    ----------
    d : float
        Orifice diameter [m].
    cd : float
        Discharge coefficient [-].
    kappa : float
        Ratio of specific heats [-] (1.4 for air).

    Returns
    -------
    float
        Sonic conductance C [m³/(s·Pa)].

    Examples
    --------
    >>> round(orifice_C(1e-3, 1.0) / 1e-8, 4)   # 1 mm, C_d = 1: C in dm³/(s·bar)
    0.1563
    """
    return math.pi * d * d / 4.0 * cd * orifice_K(kappa)


def S_to_C(S: float) -> float:
    """JIS B 8390 effective area S [m²] → C [m³/(s·Pa)]: S[mm²] = 5·C[dm³/(s·bar)].

    Parameters
    ----------
    S : float
        Effective area [m²].

    Returns
    -------
    float
        Sonic conductance C [m³/(s·Pa)].

    Examples
    --------
    >>> round(S_to_C(5e-6) / 1e-8, 9)
    1.0
    """
    return S * 1e6 / 5.0 * DM3_S_BAR


def cv_to_C(cv: float) -> float:
    """Cv → C ≈ 4.0·Cv dm³/(s·bar) (approximation, used with b = 0.3).

    Parameters
    ----------
    cv : float
        Flow coefficient Cv [US gal/min at 1 psi ΔP of water].

    Returns
    -------
    float
        Sonic conductance C [m³/(s·Pa)].

    References
    ----------
    Cv of ANSI/NFPA T3.21.3; the conversion of REFERENCE.md §2 (approximate).

    Examples
    --------
    >>> round(cv_to_C(1.0) / 1e-8, 9)   # dm³/(s·bar)
    4.0
    """
    return 4.0 * cv * DM3_S_BAR


def kv_to_C(kv: float) -> float:
    """Kv → C ≈ 4.78·Kv dm³/(s·bar) (approximation, used with b = 0.3).

    Parameters
    ----------
    kv : float
        Flow coefficient Kv [m³/h of water at 1 bar ΔP].

    Returns
    -------
    float
        Sonic conductance C [m³/(s·Pa)].

    References
    ----------
    Kv of VDI/VDE 2173; the conversion of REFERENCE.md §2 (approximate).

    Examples
    --------
    >>> round(kv_to_C(1.0) / 1e-8, 9)   # dm³/(s·bar)
    4.78
    """
    return 4.78 * kv * DM3_S_BAR


def _gas_R(gas: Any) -> float:
    return R_AIR if gas is None else float(gas.R)


@dataclass
class ISO6358:
    """A component characterised by ISO 6358 (C, b, m) and optional cracking pressure.

    Parameters
    ----------
    C : float
        Sonic conductance [m³/(s·Pa)].
    b : float
        Critical pressure ratio [-], 0 < b < 1.
    m : float
        Subsonic index [-] (0.5 = ISO 6358:1989 ellipse), 0 < m ≤ 2.
    dp_crack : float
        Cracking pressure [Pa] (check valves); 0 for none.
    reverse : bool
        Allow reverse flow (False for a check valve).
    r_lam : float
        Pressure ratio where the laminar band starts [-] (1 disables it).
    kind : str
        Kind written by ``to_dict()`` (``'iso6358'``, ``'orifice'``).
    note : str
        Free text carried to ``to_dict()``.
    source : dict
        The parameters the component was made from (e.g. ``d_m``, ``cd``), for ``to_dict()``.

    References
    ----------
    ISO 6358-1:2013 (and ISO 6358:1989 for m = 0.5); the review's eqs. (46)–(47).

    Examples
    --------
    >>> v = ISO6358(C=2e-8, b=0.3)                  # 2 dm³/(s·bar)
    >>> round(v.qm(5e5, 293.15, 4e5, 293.15) * 1e3, 4), v.regime(5e5, 4e5)   # g/s: C p1 ρ0 √(1 − ((0.8−b)/(1−b))²)
    (8.2933, 'subsonic')
    """

    C: float
    b: float
    m: float = 0.5
    dp_crack: float = 0.0
    reverse: bool = True
    r_lam: float = R_LAM_DEFAULT
    kind: str = "iso6358"
    note: str = ""
    source: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.C) and self.C > 0):
            raise InputError(f"sonic conductance C must be positive, got {self.C:g} m3/(s*Pa)", param="C")
        if not (0.0 < self.b < 1.0):
            raise InputError(f"critical pressure ratio b = {self.b:g} is outside (0, 1)", param="b")
        if not (0.0 < self.m <= 2.0):
            raise InputError(f"subsonic index m = {self.m:g} is outside (0, 2]", param="m")
        if self.dp_crack < 0:
            raise InputError(f"cracking pressure must not be negative, got {self.dp_crack:g} Pa", param="dp_crack")
        if not (self.b < self.r_lam <= 1.0):
            self.r_lam = 1.0 if self.r_lam >= 1.0 else max(self.r_lam, self.b + 1e-9)

    def qm(self, pa: float, Ta: float, pb: float, Tb: float, gas: Any = None, kz: KZ | None = None) -> float:
        """Signed mass flow a → b [kg/s] (review eqs. 46–47); ``kz`` is not needed (the
        characteristic scales with √(R_air/R) only)."""
        kR = 1.0 if gas is None else math.sqrt(R_AIR / gas.R)
        return signed_mass_flow_scalar(self.C, self.b, self.m, pa, Ta, pb, Tb, kR,
                                       self.dp_crack, self.r_lam, self.reverse)

    def qm_max(self, p1: float, T1: float, gas: Any = None) -> float:
        """Choked (maximum) mass flow at upstream p1, T1 [kg/s]."""
        return self.qm(p1, T1, 0.0, T1, gas)

    def critical(self, p1: float, T1: float, gas: Any = None, rho1: float | None = None) -> float:
        """Critical pressure ratio [-]: ``b``, whatever the upstream state."""
        return self.b

    def regime(self, p1: float, p2: float) -> str:
        """'choked', 'subsonic', 'laminar' or 'none' (upstream seen as p1 − Δp_c)."""
        return regime(p1 - self.dp_crack, p2, self.b, self.r_lam)

    @property
    def jet_diameter(self) -> float:
        """Inlet-jet diameter [m]: the orifice of the same C, √(4C/(πK)) (d·√C_d for an orifice)."""
        return float(jet_diameter(self.C))

    def batch_params(self) -> BatchParams | None:
        """(C, b, m) for the batch engine; None with a cracking pressure (not modelled there)."""
        if self.dp_crack:
            return None
        return BatchParams(float(self.C), float(self.b), float(self.m), False, r_lam=float(self.r_lam),
                           reverse=bool(self.reverse))

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"kind": self.kind, "C_m3_s_Pa": self.C, "b": self.b, "m": self.m}
        if self.dp_crack:
            d["dp_crack_Pa"] = self.dp_crack
        if not self.reverse:
            d["reverse"] = False
        if self.note:
            d["note"] = self.note
        d.update(self.source)
        return d


def Orifice(d: float, cd: float = 0.8, b: float | None = None, m: float = 0.5) -> ISO6358:
    """Orifice of diameter ``d`` [m] and discharge coefficient ``cd`` as an ISO 6358
    component, C = A·C_d·K (review eqs. 48–52), b = 0.528 unless given.

    Parameters
    ----------
    d : float
        Orifice diameter [m].
    cd : float
        Discharge coefficient [-], 0 < C_d ≤ 1.
    b : float, optional
        Critical pressure ratio [-] (default 0.528).
    m : float
        Subsonic index [-].

    Returns
    -------
    ISO6358
        The component, ``kind='orifice'``.

    Examples
    --------
    >>> o = Orifice(3e-3, 0.84)
    >>> round(o.C / 1e-8, 4), o.b
    (1.1813, 0.528)
    """
    if not (math.isfinite(d) and d > 0):
        raise InputError(f"orifice diameter must be positive, got {d:g} m", param="d")
    if not (0.0 < cd <= 1.0):
        raise InputError(f"discharge coefficient cd = {cd:g} is outside (0, 1]", param="cd")
    return ISO6358(orifice_C(d, cd), 0.528 if b is None else b, m, kind="orifice",
                   source={"d_m": d, "cd": cd})


def nozzle_mass_flow(A_eff: float, p1: float, T1: float, p2: float, kappa: float, R: float,
                     Z: float = 1.0) -> float:
    """Isentropic nozzle mass flow [kg/s] for p1 ≥ p2 (choked below the critical ratio).

    .. math:: \\dot m = A_{eff}\\,p_1\\sqrt{\\frac{2\\kappa}{(\\kappa-1) Z R T_1}
              \\bigl(r^{2/\\kappa}-r^{(\\kappa+1)/\\kappa}\\bigr)}

    with r = max(p₂/p₁, b) and b the critical ratio (review eqs. 49–52, de Saint-Venant–Wantzel).

    Parameters
    ----------
    A_eff : float
        Effective area C_d·A [m²].
    p1 : float
        Upstream stagnation pressure [Pa abs].
    T1 : float
        Upstream stagnation temperature [K].
    p2 : float
        Downstream pressure [Pa abs].
    kappa : float
        Ratio of specific heats [-].
    R : float
        Specific gas constant [J/(kg·K)].
    Z : float
        Compressibility factor at the upstream state [-].

    Returns
    -------
    float
        Mass flow [kg/s], 0 when p1 ≤ p2.

    Examples
    --------
    >>> q = nozzle_mass_flow(1e-6, 8e5, 293.15, 1e5, 1.4, 287.05)
    >>> round(q * 1e3, 4)      # choked: A p1 Ψmax √(2/(R T1))
    1.8884
    """
    if p1 <= p2:
        return 0.0
    r = max(p2 / p1, critical_ratio(kappa))
    f = r ** (2.0 / kappa) - r ** ((kappa + 1.0) / kappa)
    return A_eff * p1 * math.sqrt(2.0 * kappa / ((kappa - 1.0) * Z * R * T1) * max(f, 0.0))


@dataclass
class Nozzle:
    """Isentropic nozzle (orifice) of diameter ``d`` [m] and discharge coefficient ``cd``.

    Ideal gas (``gas`` None or ``gas.name == "ideal"``): the perfect-gas formula
    :func:`nozzle_mass_flow` with κ and Z = 1 of the upstream state (κ and Z from ``kz``
    when given) and the critical ratio b = (2/(κ+1))^(κ/(κ−1)).  Real gas: the isentropic
    expansion of the backend's own equation of state
    (:func:`airtank.flow.isentropic.isentropic_flux`), ṁ = C_d·A·G with G = ρ√(2(h₁ − h))
    at the throat — subsonic at the downstream pressure, choked at the sonic state — whose
    low-pressure limit is the perfect-gas formula; the upstream density comes from Z in
    ``kz`` (no (p, T) flash) when the engine passes it.  Near p2/p1 → 1 a laminar band
    (r > ``r_lam``, 0.999) keeps the slope finite, as for ISO 6358: the flow at r_lam
    times (1 − r)/(1 − r_lam).  The nozzle never writes into the gas backend.

    Parameters
    ----------
    d : float
        Diameter [m].
    cd : float
        Discharge coefficient [-].
    reverse : bool
        Allow reverse flow.
    r_lam : float
        Pressure ratio where the laminar band starts [-].
    kind : str
        Kind written by ``to_dict()``.

    References
    ----------
    The isentropic nozzle of the review's eqs. (49)–(52); real gas: the isentropic
    expansion of the equation of state (:mod:`airtank.flow.isentropic`).

    Examples
    --------
    >>> n = Nozzle(1e-3, 0.84)
    >>> round(n.qm(8e5, 293.15, 1e5, 293.15) * 1e3, 4), round(n.critical(8e5, 293.15), 4)
    (1.2458, 0.5283)
    """

    d: float
    cd: float = 0.84
    reverse: bool = True
    r_lam: float = R_LAM_DEFAULT
    kind: str = "nozzle"

    def __post_init__(self) -> None:
        if not (math.isfinite(self.d) and self.d > 0):
            raise InputError(f"nozzle diameter must be positive, got {self.d:g} m", param="d")
        if not (0.0 < self.cd <= 1.0):
            raise InputError(f"discharge coefficient cd = {self.cd:g} is outside (0, 1]", param="cd")
        self.A = math.pi * self.d**2 / 4.0 * self.cd

    # (the engine's (κ, Z) pair ``kz`` travels whole with the index ``side`` of the upstream
    # end, and every None test is on an argument: the methods compile, airtank.sim._compiled)
    def _kz(self, p1: float, T1: float, gas: Any, kz: KZ | None = None, side: int = 0) -> tuple[float, float, float]:
        """(κ, Z, R) at the upstream state: ``kz[side]`` if the engine passed it, else from ``gas``."""
        R = R_AIR if gas is None else float(gas.R)
        if kz is not None:
            return float(kz[side][0]), float(kz[side][1]), R
        if gas is None:
            return KAPPA_AIR, 1.0, R_AIR
        if gas.name == "ideal":
            return gas.kappa(p1, T1), 1.0, R
        k = gas.kappa(p1, T1)
        rho = gas.rho(p1, T1)
        return k, p1 / (rho * R * T1), R

    def _G(self, p1: float, T1: float, p2: float, gas: Any, kz: KZ | None, side: int) -> float:
        """Mass flow for p1 > p2 ≥ 0 without the laminar band [kg/s]; the upstream density
        from Z of ``kz[side]`` (Z = p/(ρRT)) when given, else the expansion flashes (p, T)."""
        if gas is None or gas.name == "ideal":
            k, Z, R = self._kz(p1, T1, gas, kz, side)
            return nozzle_mass_flow(self.A, p1, T1, p2, k, R, Z)
        if kz is None:
            return self.A * isentropic_flux(gas, p1, T1, p2).G
        return self.A * isentropic_flux(gas, p1, T1, p2, p1 / (float(kz[side][1]) * float(gas.R) * T1)).G

    def _q(self, p1: float, T1: float, p2: float, gas: Any, kz: KZ | None = None, side: int = 0) -> float:
        r = p2 / p1
        if self.r_lam < 1.0 and r > self.r_lam:
            ql = self._G(p1, T1, self.r_lam * p1, gas, kz, side)
            return ql * (1.0 - r) / (1.0 - self.r_lam)
        return self._G(p1, T1, p2, gas, kz, side)

    def qm(self, pa: float, Ta: float, pb: float, Tb: float, gas: Any = None, kz: KZ | None = None) -> float:
        """Signed mass flow a → b [kg/s]: the perfect-gas formula for the ideal gas (κ and Z
        of the upstream side from ``kz`` or ``gas``), the real-gas isentropic expansion for a
        real-gas backend (the upstream density from Z in ``kz``)."""
        if pa >= pb:
            return self._q(pa, Ta, pb, gas, kz, 0) if pa > pb else 0.0
        if not self.reverse:
            return 0.0
        return -self._q(pb, Tb, pa, gas, kz, 1)

    def qm_max(self, p1: float, T1: float, gas: Any = None) -> float:
        """Choked mass flow at upstream p1, T1 [kg/s]."""
        return self._q(p1, T1, 0.0, gas)

    def critical(self, p1: float, T1: float, gas: Any = None, rho1: float | None = None) -> float:
        """Critical pressure ratio p*/p1 [-] at the upstream state p1, T1 (density ``rho1``
        [kg/m³] if known, else flashed from (p1, T1)): (2/(κ+1))^(κ/(κ−1))
        with κ of the ideal gas (review eq. 52); for a real gas the sonic state of the
        isentropic expansion (:func:`airtank.flow.isentropic.critical_state`; 0.410 for air
        at 500 bar(a), 300 K, where the perfect-gas value with κ = c_p/c_v is 0.481)."""
        if gas is None or gas.name == "ideal":
            k = KAPPA_AIR if gas is None else self._kz(p1, T1, gas)[0]
            return critical_ratio(k)
        return critical_state(gas, p1, T1, rho1).p / p1

    @property
    def b(self) -> float:
        """Critical ratio of air, κ = 1.4 [-] (0.5283)."""
        return critical_ratio(KAPPA_AIR)

    def regime(self, p1: float, p2: float) -> str:
        """'choked', 'subsonic', 'laminar' or 'none' (critical ratio of air)."""
        return regime(p1, p2, self.b, self.r_lam)

    @property
    def jet_diameter(self) -> float:
        """Inlet-jet diameter [m]: d·√C_d, the vena contracta of the nozzle."""
        return float(jet_diameter(0.0, True, self.d, self.cd))

    def batch_params(self) -> BatchParams | None:
        """Nozzle parameters for the batch engine (C = 0: its flow follows d, cd and κ)."""
        return BatchParams(0.0, critical_ratio(), 0.5, True, float(self.d), float(self.cd),
                           r_lam=float(self.r_lam), reverse=bool(self.reverse))

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "nozzle", "d_m": self.d, "cd": self.cd, "A_eff_m2": self.A}
