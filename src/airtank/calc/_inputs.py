"""Text with units -> SI for the calculators of :mod:`airtank.calc.solve` (private).

Each reader names the option it reads (``param``: the calculator's keyword, which is the
CLI option without dashes) in its :class:`~airtank.errors.InputError` and says how to
write the value.  Free-air volumes and flows must name their reference state; they are
returned as free air at the site (``p_atm``, ``T``).
"""

from __future__ import annotations

import re
from typing import Any

from airtank import params
from airtank.constants import R_AIR, RHO_NORMAL, T_AMB_DEFAULT
from airtank.errors import InputError
from airtank.units import (
    air_mass,
    mass_flow,
    parse_number_unit,
    pressure,
    pressure_difference,
    quantity,
)

from . import leaks
from .indicators import EI_EU_2016, SPC_REVIEW


def refuse(msg: str, param: str) -> InputError:
    return InputError(msg, param=param)


def need(value: Any, param: str, example: str) -> Any:
    if value is None:
        raise refuse(f"missing --{param.replace('_', '-')}: give it with a unit, e.g. '{example}'", param)
    return value


def atm_pressure(text: str | None) -> float:
    """Atmospheric pressure [Pa abs] by the shared rule (:func:`airtank.params.parse`):
    absolute by definition (a bare unit is absolute, a gauge value is refused), 50–120 kPa;
    None gives 101.325 kPa."""
    return float(params.parse("p_atm", text))


def air_temperature(text: str | None) -> float:
    """Air (ambient) temperature [K] by the shared rule of ``ambient`` (a unit, 70–1500 K);
    None gives 20 °C."""
    return T_AMB_DEFAULT if text is None else float(params.parse("ambient", text, param="temperature"))


def abs_pressure(text: str | None, param: str, p_atm: float, example: str = "7 bar(g)") -> float:
    return gas_range(pressure(need(text, param, example), param, p_atm=p_atm, what=param.replace("_", " ")), param)


def pressure_drop(text: str | None, param: str = "dp") -> float:
    return pressure_difference(need(text, param, "1 bar"), param, what="pressure drop")


def quantity_of(text: str | None, param: str, unit: str, example: str, **kw: Any) -> float:
    return quantity(need(text, param, example), unit, param, what=param.replace("_", " "), **kw)


def volume_of(text: str | None, param: str = "volume") -> float:
    return quantity_of(text, param, "m^3", "500 L", positive=True)


def duration_of(text: str | None, param: str) -> float:
    return quantity_of(text, param, "s", "10 min", positive=True)


def _has_unit(text: str, param: str, what: str, examples: str) -> None:
    if not parse_number_unit(str(text), param)[1].strip():
        raise refuse(f"{what} {str(text)!r} has no unit and no reference state: write e.g. {examples}", param)


def free_flow(text: str | None, param: str, p_atm: float, T: float) -> float:
    """Flow with reference state -> free-air flow [m³/s] at (p_atm, T)."""
    _has_unit(need(text, param, "100 scfm"), param, "free-air flow", "'100 scfm', '3 Nm3/min' or '600 L/min ANR'")
    qm = mass_flow(text, param, p_atm=p_atm, T_amb=T, what=param.replace("_", " "))
    return qm * R_AIR * T / p_atm


def free_volume(text: str | None, param: str, p_atm: float, T: float) -> float:
    """Free-air volume (or air mass) with reference state -> free-air volume [m³] at (p_atm, T)."""
    t = str(need(text, param, "10 Nm3"))
    _has_unit(t, param, "free-air volume", "'150 scf', '4 Nm3' or '4 m3 FAD'")
    try:
        m = air_mass(t, param, p_atm=p_atm, T_amb=T, what=param.replace("_", " "))
    except InputError as exc:
        if "wrong dimension" not in exc.message:
            raise
        raise refuse(f"free-air volume {t!r} does not name its reference state: write e.g. "
                     f"'{t} FAD' (free air at the site), '{t} ANR', 'Nm3' (normal) or 'scf'", param) from None
    return m * R_AIR * T / p_atm


def cycle_rate(text: str | None, param: str, example: str = "30/h") -> float:
    """Cycle rate such as '30/h', '10 /min', '0.5 1/s', '12 per hour' -> 1/s."""
    t = str(need(text, param, example)).strip()
    if not re.match(r"^\s*[-+]?[0-9.]", t):
        raise refuse(f"cannot read cycle rate {t!r}: write e.g. '{example}', '10/min' or '0.5 1/s'", param)
    m = re.match(r"^\s*([-+0-9.eE_,]+)\s*(?:/|per\s+|1/)\s*([A-Za-z]+)\s*$", t)
    if m:
        num, _ = parse_number_unit(m.group(1), param)
        u = {"hour": "h", "hours": "h", "minute": "min", "minutes": "min", "second": "s"}.get(m.group(2), m.group(2))
        return quantity(f"{num} 1/{u}", "1/s", param, what="cycle rate", positive=True)
    return quantity(t, "1/s", param, what="cycle rate", positive=True)


def annual_hours(text: str | None) -> float:
    t = str(need(text, "hours", "8760 h"))
    num, unit = parse_number_unit(t, "hours")
    u = unit.replace("/year", "").replace("/yr", "").replace("/a", "").strip() or "h"
    return quantity(f"{num} {u}", "h", "hours", what="annual hours", nonnegative=True)


def power_of(text: str | None, param: str = "power") -> float:
    return quantity_of(text, param, "W", "75 kW", nonnegative=True)


def co2_intensity(text: str | None) -> float:
    if text is None:
        return EI_EU_2016
    num, unit = parse_number_unit(text, "ei")
    u = unit.replace("CO2", "").replace("CO₂", "").strip()
    if not u:
        raise refuse(f"CO2 intensity {text!r} has no unit: write e.g. '0.2958 kg/kWh'", "ei")
    return quantity(f"{num} {u}", "kg/kWh", "ei", what="CO2 intensity", nonnegative=True)


def electricity_price(text: str | None) -> tuple[float, str]:
    """Electricity price '0.15 EUR/kWh' or '0.15' -> (per kWh, currency label)."""
    if text is None:
        return 0.0, ""
    num, unit = parse_number_unit(text, "rate")
    cur = ""
    u = unit.strip()
    if u:
        m = re.match(r"^([A-Za-z€$£]*)\s*/\s*(kWh|MWh)$", u)
        if not m:
            raise refuse(f"electricity rate {text!r}: write e.g. '0.15 EUR/kWh' or '0.15'", "rate")
        cur = m.group(1)
        if m.group(2) == "MWh":
            num /= 1000.0
    if num < 0:
        raise refuse(f"electricity rate must not be negative, got {text!r}", "rate")
    return num, cur


def specific_power(text: str | None, p_atm: float, T: float) -> float:
    """Specific power '0.1 kWh/Nm3', '0.2 kW/scfm', '6.5 kW/(m3/min FAD)' -> J per free-air m³."""
    t = str(need(text, "spc", "0.1 kWh/Nm3"))
    num, unit = parse_number_unit(t, "spc")
    if "/" not in unit:
        raise refuse(f"specific power {t!r}: write energy per free-air volume ('0.1 kWh/Nm3') or "
                     "power per flow ('0.2 kW/scfm')", "spc")
    top, bottom = unit.split("/", 1)
    bottom = bottom.strip()
    if bottom.startswith("(") and bottom.endswith(")"):
        bottom = bottom[1:-1]
    rho_free = p_atm / (R_AIR * T)
    try:
        E = quantity(f"{num} {top}", "J", "spc", what="specific power")
        m = air_mass(f"1 {bottom}", "spc", p_atm=p_atm, T_amb=T, what="specific power volume")
        per_kg = E / m
    except Exception:
        P = quantity(f"{num} {top}", "W", "spc", what="specific power")
        qm = mass_flow(f"1 {bottom}", "spc", p_atm=p_atm, T_amb=T, what="specific power flow")
        per_kg = P / qm
    if per_kg <= 0:
        raise refuse(f"specific power must be positive, got {t!r}", "spc")
    return per_kg * rho_free


def above_atm(p: float, p_atm: float, param: str, what: str, example: str) -> None:
    if p <= p_atm:
        raise refuse(f"{what} {p / 1e5:.6g} bar(a) is not above the atmospheric pressure "
                     f"{p_atm / 1e5:.6g} bar(a): give it as gauge, e.g. '{example}'", param)


def choice(value: str, allowed: tuple[str, ...], param: str) -> str:
    if value not in allowed:
        raise refuse(f"{value!r} is not one of {', '.join(allowed)}", param)
    return value


def free_air_reference(p_atm: float, T: float) -> dict[str, Any]:
    return {"name": "free air at p_atm and T", "p_Pa": p_atm, "T_K": T}


def solve_one(names: dict[str, Any]) -> str:
    missing = [k for k, v in names.items() if v is None]
    if len(missing) != 1:
        opts = ", ".join("--" + k.replace("_", "-") for k in names)
        raise refuse(f"give all but one of {opts} (the missing one is solved for); "
                     f"{'missing ' + ', '.join('--' + k.replace('_', '-') for k in missing) if missing else 'all were given'}",
                     missing[0] if missing else next(iter(names)))
    return missing[0]


def add_cost(data: dict[str, Any], q: float | None, spc: str | None, hours: str | None,
              rate: str | None, ei: str | None, p_atm: float, T: float, need: str = "capacity") -> None:
    """With --hours: add P_W, energy_kWh_per_year, cost_per_year, co2_kg_per_year (eqs. 19-22)."""
    if hours is None:
        for name, v in (("spc", spc), ("rate", rate), ("ei", ei)):
            if v is not None:
                raise refuse(f"--{name} needs --hours (the hours per year under pressure) to give a "
                             "yearly energy, cost and CO2", "hours")
        return
    if q is None:
        raise refuse(f"the air flow is unknown: give --{need} to cost it", need)

    s = specific_power(spc, p_atm, T) if spc is not None else SPC_REVIEW / RHO_NORMAL * p_atm / (R_AIR * T)
    price, cur = electricity_price(rate)
    data.update(leaks.leak_cost(q, s, annual_hours(hours), price, co2_intensity(ei)))
    data.update({"spc_J_per_m3": s, "spc_assumed": spc is None, "currency": cur})


def gas_range(p: float, param: str, T: float = 293.15) -> float:
    """Check an absolute pressure [Pa] (and a temperature [K]) against the gas models'
    range by the backends' own check (:func:`airtank.gas.base.range_check`), so that a
    calculator or an application refuses what the engine refuses; returns ``p``.

    Used by the applications too (:mod:`airtank.apps`).

    >>> gas_range(8e5, "pressure")
    800000.0
    >>> gas_range(5001e5, "pressure")
    Traceback (most recent call last):
    ...
    airtank.errors.ModelRangeError: pressure 5001 bar(a) is outside the ideal/real gas model's range 1e-05–1000 bar(a)
    """
    from airtank.gas.base import range_check

    range_check(float(p), float(T), param, "ideal/real")
    return p

