r"""Energy performance indicators of compressed air: review eqs. (7)–(12) and (93).

Power [W], energy [J] (annual figures in kWh/year, as auditors quote them), free-air
flows [m³/s at the stated atmospheric pressure], specific power [J/m³ = W·s/m³]
(1 kWh/Nm³ = 3.6e6 J/Nm³), CO₂ intensity [kg/kWh], cost rate [currency/kWh].

Typical specific power of compressors (REFERENCE.md §4, kW per scfm at ~100 psig):
``TYPICAL_KW_PER_SCFM``.  The review's SPC ≈ 0.10 kWh/Nm³ corresponds to 0.16 kW/scfm,
i.e. a reciprocating compressor:

>>> round(spc_kw_per_scfm(0.10 * 3.6e6), 3)
0.158
"""

from __future__ import annotations

from typing import Any

import numpy as np

from airtank._check import arr, out, pa_check
from airtank.constants import KAPPA_AIR, KWH, P_ATM_DEFAULT, RHO_NORMAL, RHO_SCF
from airtank.errors import InputError

__all__ = [
    "EI_EU_2016",
    "EI_POLAND_2022",
    "SPC_REVIEW",
    "TYPICAL_KW_PER_SCFM",
    "adiabatic_air_power",
    "annual_co2",
    "annual_cost",
    "annual_energy",
    "co2_emission_ratio",
    "compression_power_ratio",
    "energy_reduction_rate",
    "fad_from_normal",
    "inlet_temperature_savings",
    "isothermal_air_power",
    "isothermal_air_power_review",
    "operating_cost",
    "pressure_reduction_savings",
    "spc_kw_per_scfm",
    "specific_power",
]

#: review §2: SPC ≈ 0.10 kWh/Nm³ [J per m³ normal]
SPC_REVIEW = 0.10 * KWH
#: review eq. (12): CO₂ intensity of electricity, EU 2016 [kg/kWh]
EI_EU_2016 = 0.2958
#: review eq. (12): CO₂ intensity of electricity, Poland 2022 [kg/kWh]
EI_POLAND_2022 = 0.667
#: REFERENCE.md §4 (US DOE / CAGI practice): typical package specific power [kW per scfm]
TYPICAL_KW_PER_SCFM = {
    "reciprocating": 0.16,
    "lubricant-injected screw": 0.20,
    "lubricant-free screw": 0.23,
    "centrifugal": 0.21,
}

_SCFM_MASS = RHO_SCF * 0.3048**3 / 60.0  # kg/s of one scfm (14.7 psia, 68 °F)
_NM3H_MASS = RHO_NORMAL / 3600.0  # kg/s of one Nm³/h


def spc_kw_per_scfm(spc_J_per_Nm3: Any) -> Any:
    """Convert a specific power [J per Nm³ (DIN 1343)] to kW per scfm (14.7 psia, 68 °F).

    The conversion goes through the mass of air (REFERENCE.md §1: never mix reference states).

    >>> round(spc_kw_per_scfm(0.20 / spc_kw_per_scfm(1.0)), 12)
    0.2
    """
    s = arr(spc_J_per_Nm3, "spc", what="specific power", unit="J/Nm³", nonnegative=True)
    # W per (kg/s): s / rho_N ; per scfm: × scfm mass flow ; → kW
    return out(s / RHO_NORMAL * _SCFM_MASS / 1e3)


def isothermal_air_power(flow: Any, p: Any, p_atm: Any = P_ATM_DEFAULT) -> Any:
    r"""Review eq. (7): isothermal power of compressed air [W].

    .. math:: P = p_a\, q_a \ln\frac{p}{p_a} = q_p\, p \ln\frac{p}{p_a}

    The review writes :math:`q_r p \ln(p/p_a)` with :math:`q_r` the volume flow at the line
    pressure ``p``; here the flow is the free-air flow ``q_a = q_p p/p_a`` at ``p_atm``
    (same temperature), which is what meters and data sheets give.

    Parameters
    ----------
    flow : free-air flow [m³/s at p_atm]
    p : line pressure [Pa abs]
    p_atm : atmospheric pressure [Pa abs]

    >>> round(isothermal_air_power(1.0, 1e5 * np.e, p_atm=1e5), 9)
    100000.0
    """
    q = arr(flow, "flow", what="flow", unit="m³/s", nonnegative=True)
    pp = arr(p, "pressure", what="pressure", unit="Pa abs", positive=True)
    pa = pa_check(p_atm)
    return out(pa * q * np.log(pp / pa))


def isothermal_air_power_review(flow_line: Any, p: Any, p_atm: Any = P_ATM_DEFAULT) -> Any:
    r"""Review eq. (7) as printed: P = q_r·p·ln(p/p_a) [W], q_r the volume flow at the line
    pressure p [m³/s at p].

    Equal to :func:`isothermal_air_power` of the free-air flow q_r·p/p_a (same
    temperature); airtank's calculators default to the free-air form because flows are
    metered and quoted as free air (FAD, Nm³, scfm), not at line pressure.

    >>> round(isothermal_air_power_review(1.0 / np.e, 1e5 * np.e, p_atm=1e5), 9)
    100000.0
    """
    q = arr(flow_line, "flow", what="flow at line pressure", unit="m³/s", nonnegative=True)
    pp = arr(p, "pressure", what="pressure", unit="Pa abs", positive=True)
    pa = pa_check(p_atm)
    return out(q * pp * np.log(pp / pa))


def inlet_temperature_savings(T_old: Any, T_new: Any) -> Any:
    r"""Share of compressor energy saved by taking the intake air cooler, for the same
    delivered air (mass, i.e. Nm³) at the same pressure ratio [0..1].

    .. math:: 1 - \frac{P_{new}}{P_{old}} = 1 - \frac{T_{new}}{T_{old}}

    Every ideal compression work (isothermal R T ln(p/p_a), polytropic
    n/(n − 1) R T [(p/p_a)^((n−1)/n) − 1], staged) is proportional to the absolute intake
    temperature at a given pressure ratio, so the saving is the relative reduction of the
    *absolute* temperature: 1 % of T (about 2.9 K at 20 °C) saves about 1 %, i.e. about
    1 % per 3 °C, the practice rule of energy audits.  The review (§1) writes "reducing
    the air-inlet temperature by 1 % results in energy savings of 3 %", which this does not
    support (see docs/reproducing-the-review.md).

    Parameters
    ----------
    T_old, T_new : present and new intake temperature [K]

    >>> round(100 * inlet_temperature_savings(303.15, 293.15), 2)   # 30 °C -> 20 °C
    3.3
    """
    a = arr(T_old, "t_old", what="present intake temperature", unit="K", positive=True)
    b = arr(T_new, "t_new", what="new intake temperature", unit="K", positive=True)
    return out(1.0 - b / a)


def adiabatic_air_power(flow: Any, p: Any, p_atm: Any = P_ATM_DEFAULT,
                        kappa: float = KAPPA_AIR) -> Any:
    r"""Single-stage isentropic compression power [W] for a free-air flow (cf. eq. 88).

    .. math:: P = \frac{\kappa}{\kappa-1} p_a q_a \left[(p/p_a)^{(\kappa-1)/\kappa} - 1\right]

    >>> round(adiabatic_air_power(1.0, 1e5, p_atm=1e5), 12)
    0.0
    """
    q = arr(flow, "flow", what="flow", unit="m³/s", nonnegative=True)
    pp = arr(p, "pressure", what="pressure", unit="Pa abs", positive=True)
    pa = pa_check(p_atm)
    e = (kappa - 1.0) / kappa
    return out(pa * q / e * ((pp / pa) ** e - 1.0))


def specific_power(power: Any, flow: Any) -> Any:
    r"""Review eq. (8): specific power consumption SPC = P_A / q_FAD [J/m³].

    Divide by 3.6e6 for kWh/m³.  ``flow`` is in the reference state the SPC is quoted in
    (Nm³ for the review's kWh/Nm³).

    >>> specific_power(36e3, 0.1) / 3.6e6    # 36 kW for 360 m³/h
    0.1
    """
    P = arr(power, "power", what="compressor power", unit="W", nonnegative=True)
    q = arr(flow, "flow", what="free air delivery", unit="m³/s", positive=True)
    return out(P / q)


def fad_from_normal(q_normal: Any, p_inlet: Any, T_inlet: Any,
                    p_normal: float = 101325.0, T_normal: float = 273.15) -> Any:
    r"""Review eq. (9): free air delivery at inlet conditions from a normal flow.

    .. math:: q_{FAD} = q_{cn} \frac{p_n}{T_n} \frac{T_i}{p_i}

    Parameters
    ----------
    q_normal : flow at normal conditions (DIN 1343: 101.325 kPa, 273.15 K) [m³/s]
    p_inlet : compressor inlet pressure [Pa abs]
    T_inlet : compressor inlet temperature [K]

    >>> round(fad_from_normal(1.0, 101325.0, 293.15), 6)
    1.07322
    """
    q = arr(q_normal, "flow", what="normal flow", unit="m³/s", nonnegative=True)
    p = arr(p_inlet, "p_inlet", what="inlet pressure", unit="Pa abs", positive=True)
    T = arr(T_inlet, "T_inlet", what="inlet temperature", unit="K", positive=True)
    return out(q * p_normal / T_normal * T / p)


def annual_energy(power: Any, hours: Any) -> Any:
    """Review eq. (10): EC = P_A·H, annual energy [kWh/year] from power [W] and hours [h/year].

    >>> annual_energy(10e3, 8760)
    87600.0
    """
    P = arr(power, "power", what="power", unit="W", nonnegative=True)
    H = arr(hours, "hours", what="annual operating hours", unit="h/year", nonnegative=True)
    if np.any(H > 8784):
        raise InputError(f"annual operating hours must not exceed 8784 h (a leap year), got "
                         f"{float(np.max(H)):g}", param="hours")
    return out(P / 1e3 * H)


def annual_cost(energy_kWh: Any, rate: Any) -> Any:
    """Review eq. (11): AEC = EC·ER [currency/year] from kWh/year and the rate [currency/kWh].

    >>> round(annual_cost(87600.0, 0.15), 6)
    13140.0
    """
    E = arr(energy_kWh, "energy", what="annual energy", unit="kWh", nonnegative=True)
    r = arr(rate, "rate", what="electricity rate", unit="per kWh", nonnegative=True)
    return out(E * r)


def annual_co2(energy_kWh: Any, intensity: Any = EI_EU_2016) -> Any:
    """Annual CO₂ [kg/year] = EC·EI, from kWh/year and the CO₂ intensity [kg/kWh].

    >>> round(annual_co2(1000.0, 0.667), 9)
    667.0
    """
    E = arr(energy_kWh, "energy", what="annual energy", unit="kWh", nonnegative=True)
    ei = arr(intensity, "ei", what="CO₂ intensity", unit="kg/kWh", nonnegative=True)
    return out(E * ei)


def co2_emission_ratio(spc: Any, intensity: Any = EI_EU_2016) -> Any:
    r"""Review eq. (12): CER = EI·SPC, kg CO₂ per m³ of compressed air (free air).

    The review's unit "kgCO₂/m³/h" is kg per m³: multiplied by a flow in m³/h it gives kg/h.

    Parameters
    ----------
    spc : specific power [J/m³]
    intensity : CO₂ intensity [kg/kWh]

    >>> round(co2_emission_ratio(SPC_REVIEW, EI_EU_2016), 5)   # kg CO₂ per Nm³
    0.02958
    """
    s = arr(spc, "spc", what="specific power", unit="J/m³", nonnegative=True)
    ei = arr(intensity, "ei", what="CO₂ intensity", unit="kg/kWh", nonnegative=True)
    return out(ei * s / KWH)


def operating_cost(power_loaded: Any, hours: Any, rate: Any, load_fraction: Any = 1.0,
                   unloaded_power_fraction: Any = 0.0) -> dict[str, Any]:
    r"""Annual energy and cost of a load/unload compressor.

    .. math:: E = H\,P_L\,[f + (1 - f)\,u]

    with the loaded electrical power ``P_L``, the loaded share of the running time ``f``
    and the unloaded power as a share ``u`` of the loaded power (typically 0.25–0.35).
    The same split is used by the US DOE MEASUR "operating cost" calculator.

    Parameters
    ----------
    power_loaded : electrical input at full load [W]
    hours : running hours per year [h/year]
    rate : electricity price [currency/kWh]
    load_fraction : share of running time loaded [0..1]
    unloaded_power_fraction : unloaded power / loaded power [0..1]

    Returns
    -------
    dict with ``energy_loaded_kWh_per_year``, ``energy_unloaded_kWh_per_year``,
    ``energy_kWh_per_year``, ``cost_loaded_per_year``, ``cost_unloaded_per_year``,
    ``cost_per_year``.

    >>> r = operating_cost(100e3, 8000, 0.1, load_fraction=0.6, unloaded_power_fraction=0.3)
    >>> round(r["energy_kWh_per_year"]), round(r["cost_per_year"])
    (576000, 57600)
    """
    P = arr(power_loaded, "power", what="loaded power", unit="W", nonnegative=True)
    f = arr(load_fraction, "load_fraction", what="loaded share of running time", unit="")
    u = arr(unloaded_power_fraction, "unloaded_power", what="unloaded power share", unit="")
    for a, name in ((f, "load_fraction"), (u, "unloaded_power")):
        if np.any((a < 0) | (a > 1)):
            raise InputError(f"{name.replace('_', ' ')} must lie between 0 and 1 (write 0.6 "
                             f"for 60 %), got {float(np.ravel(a)[0]):g}", param=name)
    EL = annual_energy(P * f, hours)
    EU = annual_energy(P * (1 - f) * u, hours)
    return {
        "energy_loaded_kWh_per_year": EL,
        "energy_unloaded_kWh_per_year": EU,
        "energy_kWh_per_year": EL + EU,
        "cost_loaded_per_year": annual_cost(EL, rate),
        "cost_unloaded_per_year": annual_cost(EU, rate),
        "cost_per_year": annual_cost(EL + EU, rate),
    }


def compression_power_ratio(p_new: Any, p_old: Any, p_atm: Any = P_ATM_DEFAULT,
                            n: float = KAPPA_AIR) -> Any:
    r"""Ratio of polytropic compression power at a new discharge pressure to the old one.

    .. math:: \frac{P_{new}}{P_{old}} =
              \frac{(p_{new}/p_a)^{(n-1)/n} - 1}{(p_{old}/p_a)^{(n-1)/n} - 1}

    for the same free-air flow.  ``n = κ = 1.4`` (isentropic) by default, as in the
    review's eq. (93); ``n → 1`` gives the isothermal ratio ln(p_new/p_a)/ln(p_old/p_a).

    >>> round(compression_power_ratio(7e5, 8e5, p_atm=1e5), 4)
    0.9164
    """
    p1 = arr(p_new, "p_new", what="new pressure", unit="Pa abs", positive=True)
    p0 = arr(p_old, "p_old", what="present pressure", unit="Pa abs", positive=True)
    pa = pa_check(p_atm)
    if np.any(p0 <= pa):
        raise InputError("present discharge pressure must be above atmospheric pressure",
                         param="p_old")
    if np.any(p1 < pa):
        raise InputError("new discharge pressure must not be below atmospheric pressure",
                         param="p_new")
    if not (np.isfinite(n) and n >= 1.0):
        raise InputError(f"polytropic index must be at least 1 (1 isothermal, 1.4 "
                         f"isentropic), got {n:g}", param="n")
    if n == 1.0:
        return out(np.log(p1 / pa) / np.log(p0 / pa))
    e = (n - 1.0) / n
    return out(((p1 / pa) ** e - 1.0) / ((p0 / pa) ** e - 1.0))


def energy_reduction_rate(p_reduced: Any, p_charge: Any, p_atm: Any = P_ATM_DEFAULT,
                          kappa: float = KAPPA_AIR) -> Any:
    r"""Review eq. (93): ERR = (E_c − E_r)/E_c of lowering the charge pressure [0..1].

    .. math:: ERR = 1 - \frac{(p_r/p_a)^{(\kappa-1)/\kappa} - 1}{(p_c/p_a)^{(\kappa-1)/\kappa} - 1}

    The review's "reducing the charge pressure by 1 bar reduces energy consumption by 8 %"
    holds for 8 → 7 bar(a) (7 → 6 bar(g)) at p_a = 1 bar:

    >>> round(100 * energy_reduction_rate(7e5, 8e5, p_atm=1e5), 1)
    8.4
    """
    return out(1.0 - np.asarray(compression_power_ratio(p_reduced, p_charge, p_atm, kappa)))


def pressure_reduction_savings(power: Any, p_new: Any, p_old: Any, hours: Any, rate: Any,
                               p_atm: Any = P_ATM_DEFAULT, n: float = KAPPA_AIR,
                               intensity: Any = EI_EU_2016) -> dict[str, Any]:
    """Savings of lowering the discharge pressure of a compressor delivering a fixed flow.

    The new power is ``power × compression_power_ratio(p_new, p_old)``.

    Returns
    -------
    dict with ``P_W`` (new power), ``P_saved_W``, ``fraction_saved``,
    ``energy_kWh_per_year`` (saved), ``cost_per_year`` (saved), ``co2_kg_per_year`` (saved).

    >>> r = pressure_reduction_savings(100e3, 7e5, 8e5, 8000, 0.1, p_atm=1e5)
    >>> round(r["fraction_saved"], 4), round(r["energy_kWh_per_year"])
    (0.0836, 66852)
    """
    P = arr(power, "power", what="compressor power", unit="W", nonnegative=True)
    ratio = np.asarray(compression_power_ratio(p_new, p_old, p_atm, n))
    saved = P * (1 - ratio)
    E = annual_energy(saved, hours) if np.all(saved >= 0) else -np.asarray(annual_energy(-saved, hours))
    return {
        "P_W": out(P * ratio),
        "P_saved_W": out(saved),
        "fraction_saved": out(1 - ratio),
        "energy_kWh_per_year": out(E),
        "cost_per_year": out(np.asarray(E) * arr(rate, "rate", what="electricity rate", unit="per kWh", nonnegative=True)),
        "co2_kg_per_year": out(np.asarray(E) * arr(intensity, "ei", what="CO₂ intensity", unit="kg/kWh", nonnegative=True)),
    }
