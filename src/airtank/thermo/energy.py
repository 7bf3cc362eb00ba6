r"""Stored and usable energy of compressed air (review eqs. 37, 88–92).

The review's eqs. (88)–(92) mix two different things (REFERENCE.md §7 item 7):

1. the work of a *gas volume* at one state — compressing the air that occupies
   ``V`` at ``p1`` to ``p2`` (eq. 88, :func:`compression_work`), or expanding the air that
   occupies ``V`` at ``p`` through an ideal machine to ``p_a`` (eqs. 37, 90,
   :func:`expansion_work`);
2. the energy recoverable from a *tank whose pressure falls* from ``p_start`` to an
   operating pressure ``p_end`` (:func:`usable_energy`), and its upper bound, the
   exergy of the tank contents (:func:`tank_exergy`).

For a rigid tank these differ by a factor of two or more: the review's eq. (90) times V
for 8 bar(a) in 1 m³ gives 1.25 MJ (the tank's air as if it were all at 8 bar while it
flows out), while a tank that falls from 8 bar(a) to 1 bar(a) delivers at most 0.96 MJ
isothermally (heat from the surroundings keeps it at ambient) and 0.55 MJ adiabatically:

>>> round(expansion_work(1.0, 8e5, 1e5, process="adiabatic") / 1e6, 3)
1.254
>>> round(usable_energy(1.0, 8e5, 1e5, 1e5, process="isothermal") / 1e6, 3)
0.964
>>> round(usable_energy(1.0, 8e5, 1e5, 1e5, process="adiabatic") / 1e6, 3)
0.554

Real gas: :func:`tank_exergy` and :func:`usable_energy` take ``gas="real"`` (CoolProp
HEOS for air, imported only then) and use u, h, s of the real fluid — necessary above
~50 bar (REFERENCE.md §3).  Units: V [m³], p [Pa abs], T [K], E [J].
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from airtank._check import arr, below, out, pa_check
from airtank.constants import KAPPA_AIR, P_ATM_DEFAULT, R_AIR, T_AMB_DEFAULT
from airtank.errors import InputError, ModelRangeError

__all__ = [
    "COMPARISON",
    "MATERIALS",
    "charge_work",
    "compression_work",
    "energy_density",
    "expansion_work",
    "regulated_energy",
    "review_effective_energy_density",
    "tank_exergy",
    "tank_mass",
    "usable_energy",
]

_PROCESSES = ("isothermal", "adiabatic")


def _process(process: str) -> str:
    if process not in _PROCESSES:
        raise InputError(f"process must be 'isothermal' or 'adiabatic', got {process!r}",
                         param="process")
    return process


def _kappa(kappa: float) -> float:
    if not (math.isfinite(kappa) and kappa > 1.0):
        raise InputError(f"ratio of specific heats kappa must exceed 1, got {kappa:g}", param="kappa")
    return kappa


def compression_work(V_in: Any, p_in: Any, p_out: Any, process: str = "adiabatic",
                     kappa: float = KAPPA_AIR) -> Any:
    r"""Review eq. (88): ideal work to compress the gas volume ``V_in`` at ``p_in`` to ``p_out``.

    .. math::
        E_{ad} = \frac{\kappa}{\kappa-1} p_1 V_1 \left[(p_2/p_1)^{(\kappa-1)/\kappa} - 1\right],
        \qquad E_{iso} = p_1 V_1 \ln(p_2/p_1)

    The technical (flow) work of an ideal single-stage compressor; ``V_in`` is the volume
    of the air *at the intake state* — the review's eq. (88) uses the tank volume there,
    which counts only the air that was in the tank at p₁.  To fill a tank use
    :func:`charge_work`.

    Parameters
    ----------
    V_in : float or array_like
        Volume of the gas at the intake state [m³].
    p_in : float or array_like
        Intake pressure [Pa abs].
    p_out : float or array_like
        Delivery pressure [Pa abs].
    process : {'isothermal', 'adiabatic'}
        The ideal process.
    kappa : float
        Ratio of specific heats [-] (1.4 for air).

    Returns
    -------
    float or numpy.ndarray
        Compression work [J].

    Examples
    --------
    >>> round(compression_work(1.0, 1e5, 1e5 * np.e, process="isothermal"), 9)
    100000.0
    """
    V = arr(V_in, "volume", what="intake volume", unit="m³", nonnegative=True)
    p1 = arr(p_in, "p_start", what="intake pressure", unit="Pa abs", positive=True)
    p2 = arr(p_out, "pressure", what="delivery pressure", unit="Pa abs", positive=True)
    if np.any(p2 < p1):
        raise InputError("delivery pressure is below the intake pressure: that is an "
                         "expansion; use expansion_work", param="pressure")
    if _process(process) == "isothermal":
        return out(p1 * V * np.log(p2 / p1))
    e = (_kappa(kappa) - 1.0) / kappa
    return out(p1 * V / e * ((p2 / p1) ** e - 1.0))


def expansion_work(V: Any, p: Any, p_atm: Any = P_ATM_DEFAULT, process: str = "adiabatic",
                   kappa: float = KAPPA_AIR) -> Any:
    r"""Review eqs. (37), (90)×V: ideal expansion work of the gas volume ``V`` at ``p`` to ``p_a``.

    .. math::
        E_{ad} = \frac{\kappa}{\kappa-1} p V \left[1 - (p_a/p)^{(\kappa-1)/\kappa}\right],
        \qquad E_{iso} = p V \ln(p/p_a)

    The technical work of air that occupies ``V`` at ``p`` and flows through an ideal
    expander to ``p_a`` at constant inlet state — not the energy of a tank, whose
    pressure falls as it empties (that is :func:`usable_energy`).

    Parameters
    ----------
    V : float or array_like
        Volume of the gas at ``p`` [m³].
    p : float or array_like
        Its pressure [Pa abs].
    p_atm : float or array_like
        Pressure it expands to [Pa abs].
    process : {'isothermal', 'adiabatic'}
        The ideal process.
    kappa : float
        Ratio of specific heats [-] (1.4 for air).

    Returns
    -------
    float or numpy.ndarray
        Expansion work [J].

    Examples
    --------
    >>> round(expansion_work(1.0, 1e5 * np.e, 1e5, process="isothermal"), 6)
    271828.182846
    """
    v = arr(V, "volume", what="volume", unit="m³", nonnegative=True)
    pp = arr(p, "pressure", what="pressure", unit="Pa abs", positive=True)
    pa = pa_check(p_atm)
    if np.any(pp < pa):
        raise InputError("pressure is below atmospheric pressure: nothing to expand; give it "
                         "as gauge, e.g. '7 bar(g)'", param="pressure")
    if _process(process) == "isothermal":
        return out(pp * v * np.log(pp / pa))
    e = (_kappa(kappa) - 1.0) / kappa
    return out(pp * v / e * (1.0 - (pa / pp) ** e))


def review_effective_energy_density(p_store: Any, p_oper: Any, p_atm: Any = P_ATM_DEFAULT,
                                    kappa: float = KAPPA_AIR) -> dict[str, Any]:
    r"""The review's eqs. (90)–(92) as printed [J/m³]: E_d(2,a), E_du(o,a), E_de(2,o).

    :math:`E_{de} = E_{d(2,a)} - E_{du(o,a)}` subtracts the expansion work per volume of
    gas at ``p_oper`` from that of gas at ``p_store``.  It is kept for comparison with the
    review; the energy a tank actually delivers between the two pressures is
    :func:`usable_energy` (smaller, see the module docstring).

    Parameters
    ----------
    p_store : float or array_like
        Storage pressure p₂ [Pa abs].
    p_oper : float or array_like
        Operating pressure p_o [Pa abs].
    p_atm : float or array_like
        Atmospheric pressure [Pa abs].
    kappa : float
        Ratio of specific heats [-] (1.4 for air).

    Returns
    -------
    dict
        ``E_d_J_m3`` (eq. 90), ``E_du_J_m3`` (eq. 91) and ``E_de_J_m3`` (eq. 92) [J/m³].

    Examples
    --------
    >>> r = review_effective_energy_density(8e5, 1e5, 1e5)
    >>> round(r["E_d_J_m3"] / 1e6, 3), r["E_du_J_m3"]
    (1.254, 0.0)
    """
    e2 = np.asarray(expansion_work(1.0, p_store, p_atm, "adiabatic", kappa))
    eo = np.asarray(expansion_work(1.0, p_oper, p_atm, "adiabatic", kappa))
    return {"E_d_J_m3": out(e2), "E_du_J_m3": out(eo), "E_de_J_m3": out(e2 - eo)}


# --- the tank ------------------------------------------------------------------------
def _real_state() -> Any:
    from .._extras import require

    CP = require("CoolProp.CoolProp", extra="real", what="the real-gas exergy (or use gas='ideal')",
                 param="gas")
    return CP, CP.AbstractState("HEOS", "Air")


def _real_exergy(V: float, p: float, T0: float, p0: float) -> float:
    CP, st = _real_state()
    st.update(CP.PT_INPUTS, p0, T0)
    u0, s0, v0 = st.umass(), st.smass(), 1.0 / st.rhomass()
    st.update(CP.PT_INPUTS, p, T0)
    m = st.rhomass() * V
    return float(m * ((st.umass() - u0) - T0 * (st.smass() - s0) + p0 * (1.0 / st.rhomass() - v0)))


def _gas(gas: str) -> str:
    if gas not in ("ideal", "real"):
        raise InputError(f"gas must be 'ideal' or 'real', got {gas!r}", param="gas")
    return gas


def _real_range(p: np.ndarray, T: np.ndarray) -> None:
    if np.any(p > 1e8):
        raise ModelRangeError(f"pressure {float(np.max(p)) / 1e5:.6g} bar(a) is above 1000 bar, the limit "
                              "of the real-gas air model (CoolProp HEOS) used here", param="pressure")
    if np.any(T < 60.0) or np.any(T > 2000.0):
        bad = float(np.ravel(T)[np.flatnonzero((np.ravel(T) < 60.0) | (np.ravel(T) > 2000.0))[0]])
        raise ModelRangeError(f"temperature {bad:.6g} K is outside 60–2000 K, the range of the real-gas "
                              "air model (CoolProp HEOS) used here", param="temperature")


def tank_exergy(V: Any, p: Any, T: Any = T_AMB_DEFAULT, p_atm: Any = P_ATM_DEFAULT,
                gas: str = "ideal") -> Any:
    r"""Exergy [J] of the air in a rigid tank at ``p`` and ambient temperature ``T``.

    .. math:: X = m[(u - u_0) + p_0 (v - v_0) - T_0 (s - s_0)]
              \;\overset{ideal}{=}\; V\left[p \ln\frac{p}{p_0} - (p - p_0)\right]

    The most work any process can get from the tank contents with the atmosphere at
    (p₀, T₀) — the isothermal discharge to ``p_atm`` through an ideal expander.

    Parameters
    ----------
    V : float or array_like
        Tank volume [m³].
    p : float or array_like
        Tank pressure [Pa abs].
    T : float or array_like
        Tank and ambient temperature [K].
    p_atm : float or array_like
        Atmospheric (dead-state) pressure p₀ [Pa abs].
    gas : {'ideal', 'real'}
        Ideal gas, or real air (CoolProp HEOS).

    Returns
    -------
    float or numpy.ndarray
        Exergy [J].

    References
    ----------
    The exergy of a closed system (Çengel & Boles, *Thermodynamics: an engineering
    approach*, ch. 8); the review's energy densities, eqs. (90)–(92), for comparison.

    Examples
    --------
    >>> round(tank_exergy(1.0, 8e5, p_atm=1e5) / 1e6, 4)
    0.9636
    """
    v = arr(V, "volume", what="tank volume", unit="m³", positive=True)
    pp = arr(p, "pressure", what="tank pressure", unit="Pa abs", positive=True)
    TT = arr(T, "temperature", what="temperature", unit="K", positive=True)
    pa = pa_check(p_atm)
    if _gas(gas) == "ideal":
        return out(v * (pp * np.log(pp / pa) - (pp - pa)))
    _real_range(pp, TT)
    b = np.broadcast_arrays(v, pp, TT, pa)
    res = np.vectorize(_real_exergy, otypes=[float])(*b)
    return out(res)


def usable_energy(V: Any, p_start: Any, p_end: Any, p_atm: Any = P_ATM_DEFAULT,
                  process: str = "isothermal", T: Any = T_AMB_DEFAULT, gas: str = "ideal",
                  kappa: float = KAPPA_AIR) -> Any:
    r"""Work recoverable [J] from a rigid tank discharged from ``p_start`` to ``p_end``.

    Each kilogram that leaves expands in an ideal machine to ``p_atm``.

    *Isothermal* (tank and machine exchange heat with the surroundings at ``T``):
    the exergy difference

    .. math:: W = X(p_s) - X(p_e) = V\left[p\ln\frac{p}{p_a} - p\right]_{p_e}^{p_s}

    *Adiabatic* (no heat exchange; the tank gas follows an isentrope from
    (p_start, T), each leaving parcel expands isentropically to p_a):

    .. math:: W = (m u)_s - (m u)_e - (m_s - m_e)\, h(s_s, p_a)
              \;\overset{ideal}{=}\; \frac{V}{\kappa-1}\left[(p_s - p_e)
              - \kappa\, p_a^{(\kappa-1)/\kappa}\left(p_s^{1/\kappa} - p_e^{1/\kappa}\right)\right]

    With ``p_end = p_atm`` the isothermal value is :func:`tank_exergy`.

    Parameters
    ----------
    V : float or array_like
        Tank volume [m³].
    p_start : float or array_like
        Initial tank pressure [Pa abs].
    p_end : float or array_like
        Pressure at which the discharge stops (operating pressure) [Pa abs].
    p_atm : float or array_like
        Atmospheric pressure [Pa abs].
    process : {'isothermal', 'adiabatic'}
        The ideal process.
    T : float or array_like
        Initial (= ambient) temperature [K].
    gas : {'ideal', 'real'}
        Ideal gas, or real air (CoolProp HEOS).
    kappa : float
        Ratio of specific heats [-] (1.4 for air).

    Returns
    -------
    float or numpy.ndarray
        Recoverable work [J].

    References
    ----------
    Derived from the exergy of a closed system (see :func:`tank_exergy`); it replaces the
    review's eq. (92) as the energy a tank delivers between two pressures.

    Examples
    --------
    >>> round(usable_energy(1.0, 8e5, 7e5, 1e5) / 1e3, 1)   # kJ in the top bar, about V·Δp·ln(7.5)
    201.4
    """
    v = arr(V, "volume", what="tank volume", unit="m³", positive=True)
    ps = arr(p_start, "p_start", what="start pressure", unit="Pa abs", positive=True)
    pe = arr(p_end, "p_end", what="end pressure", unit="Pa abs", positive=True)
    pa = pa_check(p_atm)
    TT = arr(T, "temperature", what="temperature", unit="K", positive=True)
    below(pe, ps, "the end pressure", "the start pressure", param="p_end",
          hint="the tank delivers energy while its pressure falls")
    if np.any(pe < pa):
        raise InputError("end pressure is below atmospheric pressure: the discharge stops at "
                         "p_atm at the lowest", param="p_end")
    proc = _process(process)
    if _gas(gas) == "ideal":
        if proc == "isothermal":
            def f(p: np.ndarray) -> np.ndarray:
                return p * np.log(p / pa) - p
            return out(v * (f(ps) - f(pe)))
        k = _kappa(kappa)
        e = (k - 1.0) / k
        return out(v / (k - 1.0) * ((ps - pe) - k * pa**e * (ps ** (1 / k) - pe ** (1 / k))))
    if proc == "isothermal":
        return out(np.asarray(tank_exergy(v, ps, TT, pa, "real")) - np.asarray(tank_exergy(v, pe, TT, pa, "real")))
    _real_range(ps, TT)
    b = np.broadcast_arrays(v, ps, pe, pa, TT)
    return out(np.vectorize(_real_adiabatic, otypes=[float])(*b))


def _real_adiabatic(V: float, ps: float, pe: float, pa: float, T: float) -> float:
    CP, st = _real_state()
    st.update(CP.PT_INPUTS, ps, T)
    s = st.smass()
    m_s, u_s = st.rhomass() * V, st.umass()
    try:
        st.update(CP.PSmass_INPUTS, pe, s)
        m_e, u_e = st.rhomass() * V, st.umass()
        st.update(CP.PSmass_INPUTS, pa, s)
        h_out, T_out = st.hmass(), st.T()
    except ValueError as exc:
        raise ModelRangeError(f"real-gas isentropic expansion from {ps / 1e5:g} bar(a), {T:g} K "
                              f"to {pa / 1e5:g} bar(a) leaves the gas region of CoolProp's air "
                              f"model ({exc}); use process='isothermal' or gas='ideal'",
                              param="process") from None
    if T_out < 90.0:
        raise ModelRangeError(f"isentropic expansion from {ps / 1e5:g} bar(a) and {T:g} K to "
                              f"{pa / 1e5:g} bar(a) ends at {T_out:.0f} K, where air would "
                              "condense: the adiabatic figure has no real-gas meaning; use "
                              "process='isothermal'", param="process")
    return float(m_s * u_s - m_e * u_e - (m_s - m_e) * h_out)


def regulated_energy(V: Any, p_start: Any, p_reg: Any, p_atm: Any = P_ATM_DEFAULT) -> Any:
    r"""Energy [J] of the air a tank delivers through a regulator set at ``p_reg``.

    The tank (isothermal, ideal gas) falls from ``p_start`` to ``p_reg``; the air throttled
    to ``p_reg`` keeps only its isothermal expansion work at ``p_reg``:

    .. math:: W = V (p_{start} - p_{reg}) \ln(p_{reg}/p_a)

    The difference to :func:`usable_energy` is the exergy destroyed in the regulator.

    Parameters
    ----------
    V : float or array_like
        Tank volume [m³].
    p_start : float or array_like
        Initial tank pressure [Pa abs].
    p_reg : float or array_like
        Regulator set pressure [Pa abs].
    p_atm : float or array_like
        Atmospheric pressure [Pa abs].

    Returns
    -------
    float or numpy.ndarray
        Energy delivered [J].

    References
    ----------
    Isothermal expansion work of the throttled air (the review's eq. (37) in its
    isothermal limit, per volume as in eq. (90)).

    Examples
    --------
    >>> round(regulated_energy(1.0, 8e5, 7e5, 1e5) / 1e3, 1)
    194.6
    """
    v = arr(V, "volume", what="tank volume", unit="m³", positive=True)
    ps = arr(p_start, "p_start", what="start pressure", unit="Pa abs", positive=True)
    pr = arr(p_reg, "p_end", what="regulated pressure", unit="Pa abs", positive=True)
    pa = pa_check(p_atm)
    below(pr, ps, "the regulated pressure", "the start pressure", param="p_end",
          hint="the regulator must be set below the tank pressure")
    if np.any(pr < pa):
        raise InputError("regulated pressure is below atmospheric pressure", param="p_end")
    return out(v * (ps - pr) * np.log(pr / pa))


def charge_work(V: Any, p_start: Any, p_end: Any, p_atm: Any = P_ATM_DEFAULT,
                process: str = "isothermal", kappa: float = KAPPA_AIR) -> Any:
    r"""Ideal work [J] to charge a rigid tank from ``p_start`` to ``p_end`` with air from ``p_atm``.

    The compressor delivers at the current tank pressure and the tank stays at ambient
    temperature.  Isothermal compression: :math:`W = X(p_e) - X(p_s)`; adiabatic
    single-stage compression (heat of compression lost in the aftercooler/tank):

    .. math:: W = \frac{\kappa V}{\kappa - 1}\left[\frac{p^{1+e}}{(1+e)\,p_a^{e}} - p\right]_{p_s}^{p_e},
              \quad e = \frac{\kappa-1}{\kappa}

    Parameters
    ----------
    V : float or array_like
        Tank volume [m³].
    p_start, p_end : float or array_like
        Tank pressures before and after the charge [Pa abs].
    p_atm : float or array_like
        Intake (atmospheric) pressure [Pa abs].
    process : {'isothermal', 'adiabatic'}
        The ideal process.
    kappa : float
        Ratio of specific heats [-] (1.4 for air).

    Returns
    -------
    float or numpy.ndarray
        Compressor work [J].

    References
    ----------
    The review's eq. (88) integrated over the charge (the delivery pressure follows the
    tank pressure); isothermal: the exergy difference (see :func:`tank_exergy`).

    Examples
    --------
    >>> round(charge_work(1.0, 1e5, 8e5, 1e5) / 1e6, 4) == round(tank_exergy(1.0, 8e5, p_atm=1e5) / 1e6, 4)
    True
    """
    v = arr(V, "volume", what="tank volume", unit="m³", positive=True)
    ps = arr(p_start, "p_start", what="start pressure", unit="Pa abs", positive=True)
    pe = arr(p_end, "p_end", what="end pressure", unit="Pa abs", positive=True)
    pa = pa_check(p_atm)
    below(ps, pe, "the start pressure", "the end pressure", param="p_start",
          hint="charging raises the pressure")
    if np.any(ps < pa):
        raise InputError("start pressure is below atmospheric pressure", param="p_start")
    if _process(process) == "isothermal":
        def f(p: np.ndarray) -> np.ndarray:
            return p * np.log(p / pa) - p
        return out(v * (f(pe) - f(ps)))
    k = _kappa(kappa)
    e = (k - 1.0) / k

    def g(p: np.ndarray) -> np.ndarray:
        return p ** (1 + e) / ((1 + e) * pa**e) - p
    return out(v / e * (g(pe) - g(ps)))


# --- energy density ------------------------------------------------------------------
#: Pressure-vessel materials: density [kg/m³], allowable membrane stress [Pa], source.
MATERIALS: dict[str, tuple[float, float, str]] = {
    "steel": (7850.0, 137.9e6, "carbon steel SA-516 Gr.70, allowable stress 20.0 ksi "
              "(ASME BPVC VIII-1: min. tensile 70 ksi / 3.5)"),
    "stainless": (8000.0, 137.9e6, "stainless SA-240 304, allowable stress 20.0 ksi "
                  "(ASME BPVC II-D, ambient)"),
    "aluminium": (2700.0, 82.7e6, "aluminium SB-209 6061-T6, allowable 12.0 ksi "
                  "(min. tensile 42 ksi / 3.5, not welded)"),
}

#: Energy densities of other stores (gravimetric [J/kg], volumetric [J/m³], source).
#: Typical published values; the review's Fig. 21 (after Papson et al., 2010) shows the
#: same ordering on a log scale.
COMPARISON: dict[str, tuple[float, float, str]] = {
    "gasoline": (46.4e6, 34.2e9, "Wikipedia 'Energy density' table (HHV), 2024"),
    "diesel": (45.6e6, 38.6e9, "Wikipedia 'Energy density' table (HHV), 2024"),
    "CNG 250 bar": (53.6e6, 9.0e9, "Wikipedia 'Energy density' table, 2024"),
    "Li-ion battery": (0.36e6, 0.9e9, "lower end of Wikipedia 'Energy density' (0.36–0.875 MJ/kg)"),
    "NiMH battery": (0.288e6, 0.504e9, "Wikipedia 'Energy density' table, 2024"),
    "lead-acid battery": (0.17e6, 0.56e9, "Wikipedia 'Energy density' table, 2024"),
}


def tank_mass(V: Any, p: Any, p_atm: Any = P_ATM_DEFAULT, material: str = "steel",
              aspect: Any = 3.0, rho_material: float | None = None,
              stress: float | None = None) -> Any:
    r"""Minimum wall mass [kg] of a thin-walled tank: cylinder with hemispherical heads.

    Membrane theory at the gauge pressure ``p_g = p − p_a``: shell thickness
    :math:`t = p_g r/σ`, heads :math:`t = p_g r/(2σ)`, so

    .. math:: M = \frac{\rho_m p_g}{\sigma}\, 2\pi r^2 (L + r), \qquad
              V = \pi r^2 L + \tfrac43 \pi r^3

    with ``aspect`` = overall length / diameter ≥ 1 (1 is a sphere, M = 1.5 p_g V ρ/σ; a
    long cylinder tends to 2 p_g V ρ/σ).  No corrosion allowance, nozzles or supports: a
    lower bound for the real tank.

    Parameters
    ----------
    V : float or array_like
        Tank volume [m³].
    p : float or array_like
        Design pressure [Pa abs].
    p_atm : float or array_like
        Atmospheric pressure [Pa abs].
    material : str
        A key of ``MATERIALS`` (density and allowable stress), e.g. ``'steel'``.
    aspect : float or array_like
        Overall length / diameter [-], ≥ 1.
    rho_material : float, optional
        Wall density [kg/m³], overrides the material's.
    stress : float, optional
        Allowable wall stress [Pa], overrides the material's.

    Returns
    -------
    float or numpy.ndarray
        Wall mass [kg].

    References
    ----------
    Membrane stresses of thin-walled pressure vessels (Roark's *Formulas for Stress and
    Strain*, thin-walled pressure vessels).

    Examples
    --------
    >>> rho, sigma, _ = MATERIALS["steel"]
    >>> round(tank_mass(1.0, 1e6 + 1e5, 1e5, aspect=1.0) / (1.5 * 1e6 * rho / sigma), 12)
    1.0
    """
    v = arr(V, "volume", what="tank volume", unit="m³", positive=True)
    pp = arr(p, "pressure", what="design pressure", unit="Pa abs", positive=True)
    pa = pa_check(p_atm)
    lam = arr(aspect, "aspect", what="length/diameter ratio", unit="")
    if np.any(lam < 1.0):
        raise InputError(f"length/diameter ratio must be at least 1 (1 = sphere), got "
                         f"{float(np.ravel(lam)[0]):g}", param="aspect")
    if material not in MATERIALS and (rho_material is None or stress is None):
        raise InputError(f"unknown material {material!r}: use one of {', '.join(MATERIALS)} "
                         "or give both the material density and the allowable stress",
                         param="material")
    rho_m, sig, _ = MATERIALS.get(material, (0.0, 0.0, ""))
    rho_m = float(rho_material) if rho_material is not None else rho_m
    sig = float(stress) if stress is not None else sig
    if not (rho_m > 0 and sig > 0 and math.isfinite(rho_m) and math.isfinite(sig)):
        raise InputError("material density and allowable stress must be positive",
                         param="stress")
    pg = np.maximum(pp - pa, 0.0)
    # L = 2 r (λ − 1): V = π r³ [2(λ − 1) + 4/3]
    r = (v / (math.pi * (2.0 * (lam - 1.0) + 4.0 / 3.0))) ** (1.0 / 3.0)
    L = 2.0 * r * (lam - 1.0)
    return out(rho_m * pg / sig * 2.0 * math.pi * r * r * (L + r))


def energy_density(p_start: Any, p_end: Any | None = None, p_atm: Any = P_ATM_DEFAULT,
                   process: str = "isothermal", T: Any = T_AMB_DEFAULT, gas: str = "ideal",
                   material: str = "steel", aspect: Any = 3.0, rho_material: float | None = None,
                   stress: float | None = None) -> dict[str, Any]:
    r"""Usable energy per tank volume [J/m³] and per tank mass [J/kg].

    The usable energy (:func:`usable_energy`, down to ``p_end``, default ``p_atm``) of
    1 m³, divided by 1 m³ and by :func:`tank_mass` of a 1 m³ tank designed for
    ``p_start`` (the ratio is independent of size for thin walls).  The air's own mass is
    included in the mass figure.

    Parameters
    ----------
    p_start : float or array_like
        Storage (and design) pressure [Pa abs].
    p_end : float or array_like, optional
        Pressure the discharge stops at [Pa abs], default ``p_atm``.
    p_atm : float or array_like
        Atmospheric pressure [Pa abs].
    process : {'isothermal', 'adiabatic'}
        The ideal process (:func:`usable_energy`).
    T : float or array_like
        Ambient temperature [K].
    gas : {'ideal', 'real'}
        Ideal gas, or real air (CoolProp HEOS).
    material : str
        A key of ``MATERIALS``.
    aspect : float or array_like
        Overall length / diameter [-], ≥ 1.
    rho_material : float, optional
        Wall density [kg/m³].
    stress : float, optional
        Allowable wall stress [Pa].

    Returns
    -------
    dict
        ``E_J_per_m3`` [J/m³], ``E_J_per_kg`` [J/kg], ``tank_mass_kg_per_m3`` and
        ``air_mass_kg_per_m3`` [kg/m³].

    References
    ----------
    Compare the review's energy densities, eqs. (90)–(92).

    Examples
    --------
    >>> r = energy_density(300e5 + 1e5, p_atm=1e5)
    >>> round(r["E_J_per_m3"] / 3.6e6, 1), round(r["E_J_per_kg"] / 3.6e3, 2)   # kWh/m³, Wh/kg
    (39.4, 11.06)
    """
    pa = pa_check(p_atm)
    pe = pa if p_end is None else p_end
    E = np.asarray(usable_energy(1.0, p_start, pe, pa, process, T, gas))
    M = np.asarray(tank_mass(1.0, p_start, pa, material, aspect, rho_material, stress))
    TT = arr(T, "temperature", what="temperature", unit="K", positive=True)
    ps = np.asarray(p_start, dtype=float)
    if gas == "real":
        CP, st = _real_state()
        m_air = np.vectorize(lambda p, t: (st.update(CP.PT_INPUTS, p, t), st.rhomass())[1],
                             otypes=[float])(ps, TT)
    else:
        m_air = ps / (R_AIR * TT)
    return {"E_J_per_m3": out(E), "E_J_per_kg": out(E / (M + m_air)),
            "tank_mass_kg_per_m3": out(M), "air_mass_kg_per_m3": out(m_air)}
