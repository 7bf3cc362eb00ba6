r"""Humidity in compressed air: condensate in the receiver and the energy of drying
(review §7.4: "wet compressed air requires complete drying, which consumes a lot of heat
energy"; §1: a receiver "cools the air and collects condensate").

Moist air as an ideal mixture of dry air and water vapour (Dalton), pressures [Pa abs],
temperatures [K], masses [kg], flows [kg/s] or free-air [m³/s at the intake]:

* saturation pressure of water :func:`p_sat`: IAPWS 1992 (Wagner & Pruß) over liquid
  water for T ≥ 273.16 K (within 0.01 % of IAPWS-95, CoolProp, from 0 to 100 °C), IAPWS
  2011 sublimation curve over ice below (frost points of desiccant dryers); the Magnus
  form (Alduchov & Eskridge 1996) is 0.1–0.3 % low from 0 to 50 °C;
* humidity ratio :math:`x = 0.62198\, p_v/(p - p_v)` [kg water / kg dry air];
* the enhancement factor of water vapour in compressed air (f ≈ 1.004 at 1 bar,
  ≈ 1.02–1.04 at 8–10 bar, Greenspan 1976) is neglected, as in ISO 8573-1 practice: the
  saturated water content at 8 bar(a) is then 2–4 % low and the condensate ≤ 1 % high.

Condensate: air taken in at (p_a, T_a, RH) carries x_in per kg of dry air; compressed to p
and cooled to T it can hold at most x_sat(p, T); the rest, x_in − x_sat, condenses
(in the aftercooler and the receiver).  A dryer takes the air further down to its
pressure dew point.

Drying energy (per m³ of free air, J/m³):

* refrigerated dryer: heat removed to cool from the receiver temperature to the pressure
  dew point (sensible heat of air and vapour, latent heat h_fg of the condensate), less
  the share recovered in the air-to-air pre-cooler (effectiveness ε), over the COP of the
  refrigeration circuit;
* heatless desiccant dryer: the purge air (a share of the dried air vented to desorb the
  bed) counted at the compressor's specific power;
* heated desiccant dryer: purge air plus the desorption heat (≈ 1.2·h_fg per kg of water
  taken out, the heat of adsorption on silica gel/alumina exceeds condensation) over the
  heater efficiency.

>>> round(p_sat(293.15), 1)            # 20 °C (IAPWS-95: 2339.3 Pa)
2339.2
>>> round(humidity_ratio(0.7 * p_sat(293.15), 101325.0), 5)
0.01022
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from airtank._check import arr, out
from airtank.errors import InputError

__all__ = ["DRYERS", "EPS_WATER", "condensate", "dew_point", "drying_energy", "humidity_ratio", "p_sat", "p_sat_magnus"]

#: ratio of the molar masses of water and dry air, 18.01528/28.9647
EPS_WATER = 18.01528 / 28.9647
#: specific gas constant of dry air [J/(kg K)] (the humid-air split needs the dry part)
R_DRY = 287.05
#: specific heats [J/(kg K)] of dry air, water vapour and liquid water near ambient
CP_DRY, CP_VAP, CP_LIQ = 1005.0, 1860.0, 4186.0
#: latent heat of vaporisation at 0 °C [J/kg] (h_fg(T) = H_FG0 − (CP_LIQ − CP_VAP)·t)
H_FG0 = 2.5010e6
#: dryer kinds and their default pressure dew point [K]
DRYERS = {"refrigerated": 276.15, "desiccant-heatless": 233.15, "desiccant-heated": 233.15}

_TC, _PC = 647.096, 22.064e6
_A = (-7.85951783, 1.84408259, -11.7866497, 22.6807411, -15.9618719, 1.80122502)
_TT, _PT = 273.16, 611.657


def p_sat(T: Any) -> Any:
    r"""Saturation pressure of water [Pa] at T [K]: over liquid water (IAPWS 1992,
    Wagner & Pruß) from 273.16 K to the critical point, over ice (IAPWS 2011) below.

    .. math:: \ln\frac{p}{p_c} = \frac{T_c}{T}\left(a_1\tau + a_2\tau^{1.5} + a_3\tau^3
              + a_4\tau^{3.5} + a_5\tau^4 + a_6\tau^{7.5}\right),\quad \tau = 1 - T/T_c

    Valid from 190 K; InputError outside 190–647 K.

    >>> round(p_sat(373.124) / 101325.0, 4)       # the normal boiling point
    1.0
    """
    t = arr(T, "temperature", what="temperature", unit="K", positive=True)
    if np.any((t < 190.0) | (t >= _TC)):
        raise InputError(f"water saturation pressure is defined here from 190 K to {_TC} K, got "
                         f"{float(np.ravel(t)[0]):.6g} K", param="temperature")
    tau = 1.0 - t / _TC
    a1, a2, a3, a4, a5, a6 = _A
    liq = _PC * np.exp(_TC / t * (a1 * tau + a2 * tau**1.5 + a3 * tau**3 + a4 * tau**3.5
                                  + a5 * tau**4 + a6 * tau**7.5))
    th = t / _TT
    ice = _PT * np.exp(-13.928169 * (1.0 - th**-1.5) + 34.7078238 * (1.0 - th**-1.25))
    return out(np.where(t >= _TT, liq, ice))


def p_sat_magnus(T: Any) -> Any:
    """The Magnus form over water (Alduchov & Eskridge 1996): 610.94·exp(17.625 t/(t + 243.04)) [Pa],
    t in °C; 0.1–0.3 % below :func:`p_sat` from 0 to 50 °C (for comparison; below 0 °C it is
    the pressure over supercooled water, not over ice).

    >>> round(p_sat_magnus(293.15) / p_sat(293.15), 3)
    0.998
    """
    t = arr(T, "temperature", what="temperature", unit="K", positive=True) - 273.15
    return out(610.94 * np.exp(17.625 * t / (t + 243.04)))


def humidity_ratio(p_v: Any, p: Any) -> Any:
    """Humidity ratio x = ε p_v/(p − p_v) [kg water per kg dry air] of vapour at partial
    pressure p_v in moist air at total pressure p [Pa abs]."""
    pv = arr(p_v, "p_v", what="vapour pressure", unit="Pa", nonnegative=True)
    pp = arr(p, "pressure", what="pressure", unit="Pa abs", positive=True)
    if np.any(pv >= pp):
        raise InputError("the vapour pressure reaches the total pressure: no dry air left (the "
                         "temperature is at or above the boiling point at this pressure)", param="pressure")
    return out(EPS_WATER * pv / (pp - pv))


def dew_point(p_v: Any) -> Any:
    """Dew (or frost) point [K] of vapour at partial pressure p_v [Pa]: p_sat(T_d) = p_v
    (bisection, 1e-9 K).

    >>> round(dew_point(p_sat(276.15)) - 273.15, 6)
    3.0
    """
    pv = arr(p_v, "p_v", what="vapour pressure", unit="Pa", positive=True)
    lo, hi = np.full(pv.shape, 190.0), np.full(pv.shape, 640.0)
    if np.any(pv < float(p_sat(190.0))) or np.any(pv > float(p_sat(640.0))):
        raise InputError("vapour pressure outside the dew-point range 190–640 K", param="p_v")
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        below = np.asarray(p_sat(mid)) < pv
        lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
    return out(0.5 * (lo + hi))


def _h_fg(T: float) -> float:
    return H_FG0 - (CP_LIQ - CP_VAP) * (T - 273.15)


def condensate(flow_free: float, p_atm: float, T_in: float, p_v_in: float, p: float, T: float) -> dict[str, Any]:
    """Water carried and condensed when air taken in at (p_atm, T_in) with vapour pressure
    p_v_in is compressed to p and cooled to T.

    Parameters
    ----------
    flow_free : free-air flow at the intake [m³/s of moist air at p_atm, T_in]
    p_atm, T_in : intake pressure [Pa abs] and temperature [K]
    p_v_in : vapour partial pressure at the intake [Pa] (RH·p_sat(T_in) or p_sat(dew point))
    p, T : receiver pressure [Pa abs] and temperature [K]

    Returns
    -------
    dict: ``qm_dry_kg_s`` dry air, ``x_in`` and ``x_sat`` [kg/kg], ``water_in_kg_s``,
    ``condensate_kg_s`` (0 if the air stays unsaturated), ``water_out_kg_s``,
    ``rh_receiver`` (after condensing, ≤ 1), ``pressure_dew_point_K`` of the air leaving
    (None for dry air).

    >>> r = condensate(10 / 60, 101325.0, 293.15, 0.7 * p_sat(293.15), 801325.0, 298.15)
    >>> round(r["condensate_kg_s"] * 3600, 2)     # kg/h
    5.51
    """
    if p_v_in >= p_atm:
        raise InputError("intake vapour pressure is not below the intake pressure", param="rh")
    qda = flow_free * (p_atm - p_v_in) / (R_DRY * T_in)
    x_in = float(humidity_ratio(p_v_in, p_atm))
    psat = float(p_sat(T))
    if psat >= p:
        raise InputError(f"the receiver temperature {T - 273.15:.4g} °C is at or above the boiling point at "
                         f"{p / 1e5:.4g} bar(a)", param="t_receiver")
    x_sat = float(humidity_ratio(psat, p))
    x_out = min(x_in, x_sat)
    pv_out = p * x_out / (EPS_WATER + x_out)
    return {"qm_dry_kg_s": qda, "x_in": x_in, "x_sat": x_sat, "water_in_kg_s": qda * x_in,
            "condensate_kg_s": qda * (x_in - x_out), "water_out_kg_s": qda * x_out,
            "rh_receiver": pv_out / psat,
            "pressure_dew_point_K": float(dew_point(pv_out)) if pv_out > 0 else None}


def drying_energy(dryer: str, qm_dry: float, x_from: float, T_from: float, p: float, T_pdp: float, *,
                  cop: float = 3.0, precooler: float = 0.5, purge: float | None = None,
                  spc_per_kg: float | None = None, heater_efficiency: float = 0.9) -> dict[str, float]:
    """Power [W] of a dryer taking air (dry-air flow ``qm_dry`` [kg/s], humidity ratio
    ``x_from`` at ``T_from`` [K], pressure ``p``) to the pressure dew point ``T_pdp`` [K].

    ``refrigerated``: Q = qm_dry[(c_pa + x c_pv)(1 − ε)(T_from − T_pdp) + Δx h_fg], P = Q/COP.
    ``desiccant-heatless``: purge share (default 0.15) of the dried air at ``spc_per_kg``
    [J per kg of air]; ``desiccant-heated``: purge (default 0.02) plus 1.2 Δx h_fg/η_heater.
    Returns ``P_W``, ``water_removed_kg_s``, ``x_out``, ``purge_fraction``, ``Q_W`` (heat).
    """
    if dryer not in DRYERS:
        raise InputError(f"dryer {dryer!r}: use none, {', '.join(DRYERS)}", param="dryer")
    if T_pdp >= T_from:
        raise InputError(f"the pressure dew point {T_pdp - 273.15:.4g} °C is not below the air temperature "
                         f"{T_from - 273.15:.4g} °C entering the dryer: nothing to dry", param="pdp")
    x_out = min(x_from, float(humidity_ratio(p_sat(T_pdp), p)))
    dx = x_from - x_out
    out_d: dict[str, float] = {"x_out": x_out, "water_removed_kg_s": qm_dry * dx}
    if dryer == "refrigerated":
        if not (math.isfinite(cop) and cop > 0):
            raise InputError(f"cop must be positive, got {cop:g}", param="cop")
        if not (0.0 <= precooler < 1.0):
            raise InputError(f"precooler effectiveness must lie in [0, 1), got {precooler:g}", param="precooler")
        sens = qm_dry * (CP_DRY + x_from * CP_VAP) * (1.0 - precooler) * (T_from - T_pdp)
        lat = qm_dry * dx * _h_fg(T_pdp)
        out_d.update({"Q_W": sens + lat, "P_W": (sens + lat) / cop, "purge_fraction": 0.0})
        return out_d
    share = (0.15 if dryer == "desiccant-heatless" else 0.02) if purge is None else purge
    if not (0.0 <= share < 1.0):
        raise InputError(f"purge must be a share of the dried air in [0, 1), got {share:g}", param="purge")
    if spc_per_kg is None or spc_per_kg <= 0:
        raise InputError("a desiccant dryer's purge needs the compressor's specific power (--spc)", param="spc")
    P = share * qm_dry * (1.0 + x_out) * spc_per_kg
    Q = 0.0
    if dryer == "desiccant-heated":
        if not (0.0 < heater_efficiency <= 1.0):
            raise InputError("heater efficiency must lie in (0, 1]", param="heater_efficiency")
        Q = 1.2 * qm_dry * dx * _h_fg(T_pdp) / heater_efficiency
    out_d.update({"Q_W": Q, "P_W": P + Q, "purge_fraction": share})
    return out_d
