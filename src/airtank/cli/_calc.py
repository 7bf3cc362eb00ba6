"""CLI of the engineering calculators (issue 3).

Commands: ``size general|dedicated|metered|bridging|cycle|loadunload|usable``,
``indicators``, ``savings``, ``leak decay|timing|two-interval|orifice|bag|cost``,
``cylinder``, ``energy stored|usable|density``.

Options are quantities with units (``--volume "500 gal"``, ``--flow "100 scfm"``,
``--p-start "7 bar(g)"``).  Free-air volumes and flows must name their reference state
(``Nm3``, ``scfm``, ``L/min ANR``, ``m3/min FAD``); results are reported as free air at
``--p-atm`` and ``--temperature`` (keys ``free_air_m3``, ``q_free_m3_s``, with the state
in ``free_air_reference``).  ``--json`` prints SI; ``--units imperial`` only changes the
human-readable table.  Physics is imported inside the commands.
"""

from __future__ import annotations

import re
from typing import Any

import typer

from airtank.cli._common import emit_json, emit_table

_JSON = typer.Option(False, "--json", help="Print one JSON object (SI units, unit in the key).")
_UNITS = typer.Option("si", "--units", help="Human output in 'si' or 'imperial' units (JSON stays SI).")
_PATM = typer.Option(None, "--p-atm", help="Atmospheric pressure, e.g. '101.325 kPa' or '14.7 psia' (default 101.325 kPa).")
_TEMP = typer.Option(None, "--temperature", help="Air (ambient) temperature, e.g. '20 degC' (default 20 °C); also the free-air reference temperature.")

# ---------------------------------------------------------------- parsing helpers ----


def _err(msg: str, param: str) -> Exception:
    from airtank.errors import InputError

    return InputError(msg, param=param)


def _need(value: Any, param: str, example: str) -> Any:
    if value is None:
        raise _err(f"missing --{param.replace('_', '-')}: give it with a unit, e.g. '{example}'", param)
    return value


def _p_atm(text: str | None) -> float:
    from airtank.constants import P_ATM_DEFAULT
    from airtank.units import parse_number_unit, pressure, quantity

    if text is None:
        return P_ATM_DEFAULT
    _, unit = parse_number_unit(text, "p_atm")
    if re.search(r"(\(g\)|g|gauge)\s*$", unit) and unit not in ("kg", "g"):
        raise _err(f"atmospheric pressure {text!r} is absolute by definition: write e.g. "
                   "'101.325 kPa' or '14.7 psia'", "p_atm")
    if re.search(r"(\(a\)|a|abs)\s*$", unit) and unit not in ("Pa", "kPa", "MPa", "hPa", "atm"):
        return pressure(text, "p_atm", what="atmospheric pressure")
    return quantity(text, "Pa", "p_atm", what="atmospheric pressure", positive=True)


def _temp(text: str | None) -> float:
    from airtank.constants import T_AMB_DEFAULT
    from airtank.units import temperature

    return T_AMB_DEFAULT if text is None else temperature(text, "temperature")


def _p(text: str | None, param: str, p_atm: float, example: str = "7 bar(g)") -> float:
    from airtank.units import pressure

    return pressure(_need(text, param, example), param, p_atm=p_atm, what=param.replace("_", " "))


def _dp(text: str | None, param: str = "dp") -> float:
    from airtank.units import pressure_difference

    return pressure_difference(_need(text, param, "1 bar"), param, what="pressure drop")


def _q(text: str | None, param: str, unit: str, example: str, **kw: Any) -> float:
    from airtank.units import quantity

    return quantity(_need(text, param, example), unit, param, what=param.replace("_", " "), **kw)


def _vol(text: str | None, param: str = "volume") -> float:
    return _q(text, param, "m^3", "500 L", positive=True)


def _time(text: str | None, param: str) -> float:
    return _q(text, param, "s", "10 min", positive=True)


def _has_unit(text: str, param: str, what: str, examples: str) -> None:
    from airtank.units import parse_number_unit

    if not parse_number_unit(str(text), param)[1].strip():
        raise _err(f"{what} {str(text)!r} has no unit and no reference state: write e.g. {examples}", param)


def _free_flow(text: str | None, param: str, p_atm: float, T: float) -> float:
    """Flow with reference state -> free-air flow [m³/s] at (p_atm, T)."""
    from airtank.constants import R_AIR
    from airtank.units import mass_flow

    _has_unit(_need(text, param, "100 scfm"), param, "free-air flow", "'100 scfm', '3 Nm3/min' or '600 L/min ANR'")
    qm = mass_flow(text, param, p_atm=p_atm, T_amb=T, what=param.replace("_", " "))
    return qm * R_AIR * T / p_atm


def _free_volume(text: str | None, param: str, p_atm: float, T: float) -> float:
    """Free-air volume (or air mass) with reference state -> free-air volume [m³] at (p_atm, T)."""
    from airtank.constants import R_AIR
    from airtank.errors import InputError
    from airtank.units import air_mass

    t = str(_need(text, param, "10 Nm3"))
    _has_unit(t, param, "free-air volume", "'150 scf', '4 Nm3' or '4 m3 FAD'")
    try:
        m = air_mass(t, param, p_atm=p_atm, T_amb=T, what=param.replace("_", " "))
    except InputError as exc:
        if "wrong dimension" not in exc.message:
            raise
        raise _err(f"free-air volume {t!r} does not name its reference state: write e.g. "
                   f"'{t} FAD' (free air at the site), '{t} ANR', 'Nm3' (normal) or 'scf'", param) from None
    return m * R_AIR * T / p_atm


def _rate(text: str | None, param: str, example: str = "30/h") -> float:
    """Cycle rate such as '30/h', '10 /min', '0.5 1/s', '12 per hour' -> 1/s."""
    from airtank.units import parse_number_unit, quantity

    t = str(_need(text, param, example)).strip()
    if not re.match(r"^\s*[-+]?[0-9.]", t):
        raise _err(f"cannot read cycle rate {t!r}: write e.g. '{example}', '10/min' or '0.5 1/s'", param)
    m = re.match(r"^\s*([-+0-9.eE_,]+)\s*(?:/|per\s+|1/)\s*([A-Za-z]+)\s*$", t)
    if m:
        num, _ = parse_number_unit(m.group(1), param)
        u = {"hour": "h", "hours": "h", "minute": "min", "minutes": "min", "second": "s"}.get(m.group(2), m.group(2))
        return quantity(f"{num} 1/{u}", "1/s", param, what="cycle rate", positive=True)
    return quantity(t, "1/s", param, what="cycle rate", positive=True)


def _hours(text: str | None) -> float:
    from airtank.units import parse_number_unit, quantity

    t = str(_need(text, "hours", "8760 h"))
    num, unit = parse_number_unit(t, "hours")
    u = unit.replace("/year", "").replace("/yr", "").replace("/a", "").strip() or "h"
    return quantity(f"{num} {u}", "h", "hours", what="annual hours", nonnegative=True)


def _power(text: str | None, param: str = "power") -> float:
    return _q(text, param, "W", "75 kW", nonnegative=True)


def _ei(text: str | None) -> float:
    from airtank.calc.indicators import EI_EU_2016
    from airtank.units import parse_number_unit, quantity

    if text is None:
        return EI_EU_2016
    num, unit = parse_number_unit(text, "ei")
    u = unit.replace("CO2", "").replace("CO₂", "").strip()
    if not u:
        raise _err(f"CO2 intensity {text!r} has no unit: write e.g. '0.2958 kg/kWh'", "ei")
    return quantity(f"{num} {u}", "kg/kWh", "ei", what="CO2 intensity", nonnegative=True)


def _rate_price(text: str | None) -> tuple[float, str]:
    """Electricity price '0.15 EUR/kWh' or '0.15' -> (per kWh, currency label)."""
    from airtank.units import parse_number_unit

    if text is None:
        return 0.0, ""
    num, unit = parse_number_unit(text, "rate")
    cur = ""
    u = unit.strip()
    if u:
        m = re.match(r"^([A-Za-z€$£]*)\s*/\s*(kWh|MWh)$", u)
        if not m:
            raise _err(f"electricity rate {text!r}: write e.g. '0.15 EUR/kWh' or '0.15'", "rate")
        cur = m.group(1)
        if m.group(2) == "MWh":
            num /= 1000.0
    if num < 0:
        raise _err(f"electricity rate must not be negative, got {text!r}", "rate")
    return num, cur


def _spc(text: str | None, p_atm: float, T: float) -> float:
    """Specific power '0.1 kWh/Nm3', '0.2 kW/scfm', '6.5 kW/(m3/min FAD)' -> J per free-air m³."""
    from airtank.constants import R_AIR
    from airtank.units import air_mass, mass_flow, parse_number_unit, quantity

    t = str(_need(text, "spc", "0.1 kWh/Nm3"))
    num, unit = parse_number_unit(t, "spc")
    if "/" not in unit:
        raise _err(f"specific power {t!r}: write energy per free-air volume ('0.1 kWh/Nm3') or "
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
        raise _err(f"specific power must be positive, got {t!r}", "spc")
    return per_kg * rho_free


def _above_atm(p: float, p_atm: float, param: str, what: str, example: str) -> None:
    if p <= p_atm:
        raise _err(f"{what} {p / 1e5:.6g} bar(a) is not above the atmospheric pressure "
                   f"{p_atm / 1e5:.6g} bar(a): give it as gauge, e.g. '{example}'", param)


def _choice(value: str, allowed: tuple[str, ...], param: str) -> str:
    if value not in allowed:
        raise _err(f"{value!r} is not one of {', '.join(allowed)}", param)
    return value


# --------------------------------------------------------------- output helpers -----
_FT3 = 0.3048**3
_GAL = 3.785411784e-3
_PSI = 6894.757293168


def _ref(p_atm: float, T: float) -> dict[str, Any]:
    return {"name": "free air at p_atm and T", "p_Pa": p_atm, "T_K": T}


def _fmt(kind: str, v: float, units: str, p_atm: float, T: float) -> str:
    imp = units == "imperial"
    if kind == "V":
        return f"{v / _GAL:.5g} gal ({v / _FT3:.5g} ft³)" if imp else f"{v:.5g} m³ ({v * 1e3:.5g} L)"
    if kind in ("free", "q"):
        from airtank.constants import R_AIR, RHO_SCF

        to_std = p_atm / (R_AIR * T) / RHO_SCF / _FT3  # free-air m³ -> scf (14.7 psia, 68 °F)
        if kind == "free":
            return f"{v * to_std:.5g} scf" if imp else f"{v:.5g} m³ free air" + _refstr(p_atm, T)
        return f"{v * 60 * to_std:.5g} scfm" if imp else f"{v * 60:.5g} m³/min free air" + _refstr(p_atm, T)
    if kind == "p":
        from airtank.units import format_pressure

        return format_pressure(v, "psi" if imp else "bar", gauge=True, p_atm=p_atm) + " = " + \
            format_pressure(v, "psi" if imp else "bar", p_atm=p_atm)
    if kind == "dp":
        return f"{v / _PSI:.5g} psi" if imp else f"{v / 1e5:.5g} bar"
    if kind == "t":
        return f"{v:.5g} s ({v / 60:.4g} min)"
    if kind == "E":
        return f"{v / 3.6e6:.5g} kWh ({v / 1055.05585:.5g} Btu)" if imp else f"{v / 3.6e6:.5g} kWh ({v / 1e3:.5g} kJ)"
    if kind == "P":
        return f"{v / 745.699872:.5g} hp ({v / 1e3:.5g} kW)" if imp else f"{v / 1e3:.5g} kW"
    if kind == "m":
        return f"{v / 0.45359237:.5g} lb" if imp else f"{v:.5g} kg"
    if kind == "%":
        return f"{100 * v:.4g} %"
    if kind == "rate":
        return f"{v * 3600:.5g} /h"
    if kind == "kWh":
        return f"{v:.6g} kWh/year"
    if kind == "co2":
        return f"{v / 0.45359237:.6g} lb CO₂/year" if imp else f"{v:.6g} kg CO₂/year"
    return f"{v:.6g}"


def _refstr(p_atm: float, T: float) -> str:
    return f" at {p_atm / 1e3:.6g} kPa, {T - 273.15:.4g} °C"


def _show(title: str, data: dict[str, Any], rows: list[tuple[str, str, str]], as_json: bool,
          units: str, p_atm: float, T: float) -> None:
    """rows: (label, key in data, kind)."""
    _choice(units, ("si", "imperial"), "units")
    if as_json:
        emit_json(data)
        return
    out = []
    for label, key, kind in rows:
        if key in data and data[key] is not None:
            v = data[key]
            txt = v if isinstance(v, str) else _fmt(kind, float(v), units, p_atm, T)
            if key == "cost_per_year" and data.get("currency") and data["currency"] not in label:
                txt = f"{txt} {data['currency']}"
            out.append((label, txt))
    emit_table(title, out)


def _solve_one(names: dict[str, Any]) -> str:
    missing = [k for k, v in names.items() if v is None]
    if len(missing) != 1:
        opts = ", ".join("--" + k.replace("_", "-") for k in names)
        raise _err(f"give all but one of {opts} (the missing one is solved for); "
                   f"{'missing ' + ', '.join('--' + k.replace('_', '-') for k in missing) if missing else 'all were given'}",
                   missing[0] if missing else next(iter(names)))
    return missing[0]


_SPC = typer.Option(None, "--spc", help="Specific power for the leak cost, e.g. '0.2 kW/scfm' or '0.1 kWh/Nm3' (default: the review's 0.10 kWh/Nm3).")
_HOURS = typer.Option(None, "--hours", help="Hours per year under pressure; gives power, energy, cost and CO2 of the leak.")
_RATE = typer.Option(None, "--rate", help="Electricity price, e.g. '0.15 EUR/kWh'.")
_EIO = typer.Option(None, "--ei", help="CO2 intensity, e.g. '0.2958 kg/kWh' (default EU 2016).")
_COST_ROWS = [("power", "P_W", "P"), ("energy", "energy_kWh_per_year", "kWh"),
              ("cost per year", "cost_per_year", ""), ("CO₂", "co2_kg_per_year", "co2")]


def _add_cost(data: dict[str, Any], q: float | None, spc: str | None, hours: str | None,
              rate: str | None, ei: str | None, p_atm: float, T: float, need: str = "capacity") -> None:
    """With --hours: add P_W, energy_kWh_per_year, cost_per_year, co2_kg_per_year (eqs. 19-22)."""
    if hours is None:
        for name, v in (("spc", spc), ("rate", rate), ("ei", ei)):
            if v is not None:
                raise _err(f"--{name} needs --hours (the hours per year under pressure) to give a "
                           "yearly energy, cost and CO2", "hours")
        return
    if q is None:
        raise _err(f"the air flow is unknown: give --{need} to cost it", need)
    from airtank.calc import leaks
    from airtank.calc.indicators import SPC_REVIEW
    from airtank.constants import R_AIR, RHO_NORMAL

    s = _spc(spc, p_atm, T) if spc is not None else SPC_REVIEW / RHO_NORMAL * p_atm / (R_AIR * T)
    price, cur = _rate_price(rate)
    data.update(leaks.leak_cost(q, s, _hours(hours), price, _ei(ei)))
    data.update({"spc_J_per_m3": s, "spc_assumed": spc is None, "currency": cur})


# ----------------------------------------------------------------------- register ---
def register(app: typer.Typer) -> None:
    size = typer.Typer(help="Receiver sizing (review eqs. 1-5; US DOE/MEASUR methods).", no_args_is_help=True)
    leak = typer.Typer(help="Leak tests, orifice estimate and leak cost (review eqs. 18-35).", no_args_is_help=True)
    energy = typer.Typer(help="Stored and usable energy of a tank (review eqs. 37, 88-92).", no_args_is_help=True)
    app.add_typer(size, name="size")
    app.add_typer(leak, name="leak")
    app.add_typer(energy, name="energy")
    _register_size(size)
    _register_leak(leak)
    _register_energy(energy)
    _register_single(app)


def _register_size(size: typer.Typer) -> None:
    @size.command("general")
    def general(
        demand: str | None = typer.Option(None, "--demand", help="Free-air volume to supply, e.g. '150 scf', '4 Nm3', '4 m3 FAD'."),
        dp: str | None = typer.Option(None, "--dp", help="Allowed pressure drop, e.g. '1 bar', '3 psi'."),
        volume: str | None = typer.Option(None, "--volume", help="Receiver volume (give it instead of --dp or --demand to solve for that)."),
        p_atm: str | None = _PATM, temperature: str | None = _TEMP, units: str = _UNITS, as_json: bool = _JSON,
    ) -> None:
        """General method: V = D·p_a/Δp (solve for V, Δp or D)."""
        from airtank.calc import sizing

        pa, T = _p_atm(p_atm), _temp(temperature)
        unknown = _solve_one({"volume": volume, "dp": dp, "demand": demand})
        if unknown == "volume":
            D, d = _free_volume(demand, "demand", pa, T), _dp(dp)
            V = sizing.general_volume(D, d, pa)
        elif unknown == "dp":
            V, D = _vol(volume), _free_volume(demand, "demand", pa, T)
            d = sizing.general_dp(V, D, pa)
        else:
            V, d = _vol(volume), _dp(dp)
            D = sizing.general_free_air(V, d, pa)
        data = {"method": "general", "solved_for": unknown, "V_m3": V, "dp_Pa": d, "free_air_m3": D,
                "p_atm_Pa": pa, "free_air_reference": _ref(pa, T)}
        _show("Receiver sizing: general", data, [("volume", "V_m3", "V"), ("pressure drop", "dp_Pa", "dp"),
              ("free air supplied", "free_air_m3", "free")], as_json, units, pa, T)

    @size.command("dedicated")
    def dedicated(
        duration: str | None = typer.Option(None, "--duration", help="Duration of the event, e.g. '2 min'."),
        flow: str | None = typer.Option(None, "--flow", help="Flow drawn, with reference state: '100 scfm', '3 Nm3/min', '600 L/min ANR'."),
        p_start: str | None = typer.Option(None, "--p-start", help="Receiver pressure at the start, e.g. '7 bar(g)'."),
        p_end: str | None = typer.Option(None, "--p-end", help="Lowest acceptable pressure, e.g. '5.5 bar(g)'."),
        volume: str | None = typer.Option(None, "--volume", help="Receiver volume (give it instead of --duration or --p-end to solve for that)."),
        p_atm: str | None = _PATM, temperature: str | None = _TEMP, units: str = _UNITS, as_json: bool = _JSON,
    ) -> None:
        """Dedicated storage: V = t·Q·p_a/(p_i − p_f) (solve for V, t or p_f)."""
        from airtank.calc import sizing

        pa, T = _p_atm(p_atm), _temp(temperature)
        q = _free_flow(flow, "flow", pa, T)
        p1 = _p(p_start, "p_start", pa)
        unknown = _solve_one({"volume": volume, "duration": duration, "p_end": p_end})
        if unknown == "volume":
            t, p2 = _q(duration, "duration", "s", "2 min", nonnegative=True), _p(p_end, "p_end", pa)
            V = sizing.dedicated_volume(t, q, p1, p2, pa)
        elif unknown == "duration":
            V, p2 = _vol(volume), _p(p_end, "p_end", pa)
            t = sizing.dedicated_duration(V, q, p1, p2, pa)
        else:
            V, t = _vol(volume), _q(duration, "duration", "s", "2 min", nonnegative=True)
            p2 = sizing.dedicated_pressure_end(V, t, q, p1, pa)
        data = {"method": "dedicated", "solved_for": unknown, "V_m3": V, "t_s": t, "q_free_m3_s": q,
                "p_start_Pa": p1, "p_end_Pa": p2, "free_air_m3": q * t, "p_atm_Pa": pa,
                "free_air_reference": _ref(pa, T)}
        _show("Receiver sizing: dedicated storage", data, [("volume", "V_m3", "V"), ("duration", "t_s", "t"),
              ("flow", "q_free_m3_s", "q"), ("start pressure", "p_start_Pa", "p"), ("end pressure", "p_end_Pa", "p"),
              ("free air supplied", "free_air_m3", "free")], as_json, units, pa, T)

    @size.command("metered")
    def metered(
        duration: str | None = typer.Option(None, "--duration", help="Duration of the event, e.g. '2 min'."),
        flow: str | None = typer.Option(None, "--flow", help="Flow of the event, with reference state."),
        metered_flow: str | None = typer.Option(None, "--metered-flow", help="Refill flow through the metering valve, with reference state."),
        p_start: str | None = typer.Option(None, "--p-start", help="Receiver pressure at the start."),
        p_end: str | None = typer.Option(None, "--p-end", help="Lowest acceptable pressure."),
        volume: str | None = typer.Option(None, "--volume", help="Receiver volume (give it instead of --duration or --p-end to solve for that)."),
        p_atm: str | None = _PATM, temperature: str | None = _TEMP, units: str = _UNITS, as_json: bool = _JSON,
    ) -> None:
        """Metered storage: V = t·(Q − q_m)·p_a/(p_i − p_f) (solve for V, t or p_f)."""
        from airtank.calc import sizing

        pa, T = _p_atm(p_atm), _temp(temperature)
        q = _free_flow(flow, "flow", pa, T)
        qm = _free_flow(metered_flow, "metered_flow", pa, T)
        net = sizing.metered_net_flow(q, qm)
        p1 = _p(p_start, "p_start", pa)
        unknown = _solve_one({"volume": volume, "duration": duration, "p_end": p_end})
        if unknown == "volume":
            t, p2 = _q(duration, "duration", "s", "2 min", nonnegative=True), _p(p_end, "p_end", pa)
            V = sizing.metered_volume(t, q, qm, p1, p2, pa)
        elif unknown == "duration":
            V, p2 = _vol(volume), _p(p_end, "p_end", pa)
            t = sizing.dedicated_duration(V, net, p1, p2, pa)
        else:
            V, t = _vol(volume), _q(duration, "duration", "s", "2 min", nonnegative=True)
            p2 = sizing.dedicated_pressure_end(V, t, net, p1, pa)
        data = {"method": "metered", "solved_for": unknown, "V_m3": V, "t_s": t, "q_free_m3_s": q,
                "q_metered_free_m3_s": qm, "p_start_Pa": p1, "p_end_Pa": p2, "free_air_m3": net * t,
                "p_atm_Pa": pa, "free_air_reference": _ref(pa, T)}
        _show("Receiver sizing: metered storage", data, [("volume", "V_m3", "V"), ("duration", "t_s", "t"),
              ("event flow", "q_free_m3_s", "q"), ("metered refill", "q_metered_free_m3_s", "q"),
              ("start pressure", "p_start_Pa", "p"), ("end pressure", "p_end_Pa", "p"),
              ("free air from storage", "free_air_m3", "free")], as_json, units, pa, T)

    @size.command("bridging")
    def bridging(
        distance: str | None = typer.Option(None, "--distance", help="Pipe distance to the compressor room, e.g. '250 ft'."),
        velocity: str | None = typer.Option(None, "--velocity", help="Speed of the air/pressure signal, e.g. '25 ft/s'."),
        flow: str | None = typer.Option(None, "--flow", help="Flow to bridge, with reference state."),
        dp: str | None = typer.Option(None, "--dp", help="Allowed pressure drop."),
        volume: str | None = typer.Option(None, "--volume", help="Receiver volume (instead of --dp: find the pressure drop)."),
        p_atm: str | None = _PATM, temperature: str | None = _TEMP, units: str = _UNITS, as_json: bool = _JSON,
    ) -> None:
        """Bridging a compressor's reaction delay: V = (L/v)·Q·p_a/Δp (solve for V or Δp)."""
        from airtank.calc import sizing

        pa, T = _p_atm(p_atm), _temp(temperature)
        L = _q(distance, "distance", "m", "100 m", nonnegative=True)
        v = _q(velocity, "velocity", "m/s", "10 m/s", positive=True)
        q = _free_flow(flow, "flow", pa, T)
        unknown = _solve_one({"volume": volume, "dp": dp})
        if unknown == "volume":
            d = _dp(dp)
            V = sizing.bridging_volume(L, v, q, d, pa)
        else:
            V = _vol(volume)
            d = sizing.general_dp(V, q * L / v, pa)
        data = {"method": "bridging", "solved_for": unknown, "V_m3": V, "t_s": L / v, "q_free_m3_s": q,
                "dp_Pa": d, "free_air_m3": q * L / v, "p_atm_Pa": pa, "free_air_reference": _ref(pa, T)}
        _show("Receiver sizing: bridging the reaction delay", data, [("volume", "V_m3", "V"),
              ("reaction delay", "t_s", "t"), ("flow", "q_free_m3_s", "q"), ("pressure drop", "dp_Pa", "dp")],
              as_json, units, pa, T)

    @size.command("cycle")
    def cycle(
        capacity: str | None = typer.Option(None, "--capacity", help="Compressor free air delivery, with reference state."),
        dp: str | None = typer.Option(None, "--dp", help="Pressure band between cut-in and cut-out."),
        load_time: str | None = typer.Option(None, "--load-time", help="Measured time loaded per cycle."),
        unload_time: str | None = typer.Option(None, "--unload-time", help="Measured time unloaded per cycle."),
        volume: str | None = typer.Option(None, "--volume", help="Receiver volume (with --demand: predict the cycle)."),
        demand: str | None = typer.Option(None, "--demand", help="Average demand (with --volume)."),
        p_atm: str | None = _PATM, temperature: str | None = _TEMP, units: str = _UNITS, as_json: bool = _JSON,
    ) -> None:
        """Compressor cycle: receiver and demand from load/unload times, or the cycle of a receiver."""
        from airtank.calc import sizing

        pa, T = _p_atm(p_atm), _temp(temperature)
        qc, d = _free_flow(capacity, "capacity", pa, T), _dp(dp)
        if volume is not None or demand is not None:
            if load_time is not None or unload_time is not None:
                raise _err("give either --load-time/--unload-time (to find the receiver) or "
                           "--volume/--demand (to predict the cycle), not both", "volume")
            V, qd = _vol(volume), _free_flow(demand, "demand", pa, T)
            tl, tu = sizing.cycle_times(V, qc, qd, d, pa)
            solved = "cycle"
        else:
            tl, tu = _time(load_time, "load_time"), _time(unload_time, "unload_time")
            V, qd = sizing.cycle_receiver(qc, tl, tu, d, pa)
            solved = "volume"
        data = {"method": "cycle", "solved_for": solved, "V_m3": V, "q_free_m3_s": qd, "q_capacity_free_m3_s": qc,
                "t_load_s": tl, "t_unload_s": tu, "t_s": tl + tu, "cycles_per_h": 3600.0 / (tl + tu),
                "load_fraction": tl / (tl + tu), "dp_Pa": d, "p_atm_Pa": pa, "free_air_reference": _ref(pa, T)}
        _show("Compressor cycle", data, [("volume", "V_m3", "V"), ("demand", "q_free_m3_s", "q"),
              ("capacity", "q_capacity_free_m3_s", "q"), ("time loaded", "t_load_s", "t"),
              ("time unloaded", "t_unload_s", "t"), ("cycles per hour", "cycles_per_h", ""),
              ("load fraction", "load_fraction", "%")], as_json, units, pa, T)

    @size.command("loadunload")
    def loadunload(
        capacity: str | None = typer.Option(None, "--capacity", help="Compressor capacity q_c, with reference state."),
        demand: str | None = typer.Option(None, "--demand", help="Average demand q_r, with reference state."),
        cycles: str | None = typer.Option(None, "--cycles", help="Allowed load/unload cycles, e.g. '30/h'."),
        p_max: str | None = typer.Option(None, "--p-max", help="Cut-out pressure, e.g. '8 bar(g)'."),
        p_min: str | None = typer.Option(None, "--p-min", help="Cut-in pressure, e.g. '7 bar(g)'."),
        volume: str | None = typer.Option(None, "--volume", help="Receiver volume (instead of --cycles: find the cycle rate)."),
        p_atm: str | None = _PATM, temperature: str | None = _TEMP, units: str = _UNITS, as_json: bool = _JSON,
    ) -> None:
        """Review eq. (1): V = p_a·q_c·(σ − σ²)/(f_c·(p_max − p_min)), σ = q_r/q_c."""
        from airtank.calc import sizing

        pa, T = _p_atm(p_atm), _temp(temperature)
        qc, qr = _free_flow(capacity, "capacity", pa, T), _free_flow(demand, "demand", pa, T)
        p1, p2 = _p(p_max, "p_max", pa, "8 bar(g)"), _p(p_min, "p_min", pa)
        unknown = _solve_one({"volume": volume, "cycles": cycles})
        if unknown == "volume":
            f = _rate(cycles, "cycles")
            V = sizing.loadunload_volume(qc, qr, f, p1, p2, pa)
        else:
            V = _vol(volume)
            f = sizing.loadunload_cycles(V, qc, qr, p1, p2, pa)
        tl, tu = sizing.cycle_times(V, qc, qr, p1 - p2, pa)
        data = {"method": "loadunload", "solved_for": unknown, "V_m3": V, "cycles_per_h": f * 3600.0,
                "sigma": qr / qc, "q_free_m3_s": qr, "q_capacity_free_m3_s": qc, "t_load_s": tl,
                "t_unload_s": tu, "p_max_Pa": p1, "p_min_Pa": p2, "p_atm_Pa": pa, "free_air_reference": _ref(pa, T)}
        _show("Receiver sizing: load/unload compressor (eq. 1)", data, [("volume", "V_m3", "V"),
              ("cycles per hour", "cycles_per_h", ""), ("σ = q_r/q_c", "sigma", ""),
              ("time loaded", "t_load_s", "t"), ("time unloaded", "t_unload_s", "t")], as_json, units, pa, T)

    @size.command("usable")
    def usable(
        volume: str | None = typer.Option(None, "--volume", help="Receiver volume, e.g. '1000 gal'."),
        p_start: str | None = typer.Option(None, "--p-start", help="Pressure at the start, e.g. '110 psig'."),
        p_end: str | None = typer.Option(None, "--p-end", help="Lowest usable pressure, e.g. '90 psig'."),
        p_atm: str | None = _PATM, temperature: str | None = _TEMP, units: str = _UNITS, as_json: bool = _JSON,
    ) -> None:
        """Usable capacity: free air released between two pressures, D = V·(p1 − p2)/p_a."""
        from airtank.calc import sizing
        from airtank.constants import R_AIR
        from airtank.thermo.energy import usable_energy

        pa, T = _p_atm(p_atm), _temp(temperature)
        V, p1, p2 = _vol(volume), _p(p_start, "p_start", pa), _p(p_end, "p_end", pa, "5 bar(g)")
        D = sizing.usable_free_air(V, p1, p2, pa)
        data = {"V_m3": V, "free_air_m3": D, "m_kg": D * pa / (R_AIR * T), "p_start_Pa": p1, "p_end_Pa": p2,
                "E_J": usable_energy(V, p1, p2, pa, "isothermal", T), "p_atm_Pa": pa,
                "free_air_reference": _ref(pa, T)}
        _show("Usable receiver capacity", data, [("volume", "V_m3", "V"), ("usable free air", "free_air_m3", "free"),
              ("air mass", "m_kg", "m"), ("isothermal usable energy", "E_J", "E")], as_json, units, pa, T)


def _register_leak(leak: typer.Typer) -> None:
    @leak.command("decay")
    def decay(
        volume: str | None = typer.Option(None, "--volume", help="Volume under test (receiver + piping)."),
        p_start: str | None = typer.Option(None, "--p-start", help="Pressure at the start of the test."),
        p_end: str | None = typer.Option(None, "--p-end", help="Pressure at the end of the test."),
        duration: str | None = typer.Option(None, "--duration", help="Test duration, e.g. '5 min'."),
        n: float = typer.Option(1.0, "--n", help="Polytropic index during the test (1 isothermal ... 1.4 adiabatic)."),
        factor: float = typer.Option(1.0, "--factor", help="Practice factor (US practice 1.25 when p_end ≈ p_start/2)."),
        spc: str | None = _SPC, hours: str | None = _HOURS, rate: str | None = _RATE, ei: str | None = _EIO,
        p_atm: str | None = _PATM, temperature: str | None = _TEMP, units: str = _UNITS, as_json: bool = _JSON,
    ) -> None:
        """Pressure-decay test (review eqs. 18, 25): q_L = k·V·(p1 − p2)/(n·p_a·t)."""
        from airtank.calc import leaks

        pa, T = _p_atm(p_atm), _temp(temperature)
        V, t = _vol(volume), _time(duration, "duration")
        p1, p2 = _p(p_start, "p_start", pa), _p(p_end, "p_end", pa, "5 bar(g)")
        q = leaks.decay_leak(V, p1, p2, t, pa, n, factor)
        data = {"method": "decay", "q_free_m3_s": q, "V_m3": V, "t_s": t, "p_start_Pa": p1, "p_end_Pa": p2,
                "n": n, "factor": factor, "p_atm_Pa": pa, "free_air_reference": _ref(pa, T)}
        _add_cost(data, data["q_free_m3_s"], spc, hours, rate, ei, pa, T)
        _show("Leak: pressure decay", data, [("leak flow", "q_free_m3_s", "q"), ("volume", "V_m3", "V"),
              ("duration", "t_s", "t"), *_COST_ROWS], as_json, units, pa, T)

    @leak.command("timing")
    def timing(
        load_time: str | None = typer.Option(None, "--load-time", help="Average time loaded, e.g. '20 s'."),
        unload_time: str | None = typer.Option(None, "--unload-time", help="Average time unloaded, e.g. '60 s'."),
        capacity: str | None = typer.Option(None, "--capacity", help="Compressor free air delivery (optional), with reference state."),
        spc: str | None = _SPC, hours: str | None = _HOURS, rate: str | None = _RATE, ei: str | None = _EIO,
        p_atm: str | None = _PATM, temperature: str | None = _TEMP, units: str = _UNITS, as_json: bool = _JSON,
    ) -> None:
        """Load/unload timing test with no demand: leakage = T/(T + t)."""
        from airtank.calc import leaks

        pa, T = _p_atm(p_atm), _temp(temperature)
        tl = _time(load_time, "load_time")
        tu = _q(_need(unload_time, "unload_time", "60 s"), "unload_time", "s", "60 s", nonnegative=True)
        qc = None if capacity is None else _free_flow(capacity, "capacity", pa, T)
        share, q = leaks.timing_leak(tl, tu, qc)
        data = {"method": "timing", "leak_fraction": share, "q_free_m3_s": q, "t_load_s": tl, "t_unload_s": tu,
                "p_atm_Pa": pa, "free_air_reference": _ref(pa, T)}
        _add_cost(data, data["q_free_m3_s"], spc, hours, rate, ei, pa, T)
        _show("Leak: load/unload timing", data, [("leakage (share of capacity)", "leak_fraction", "%"),
              ("leak flow", "q_free_m3_s", "q"), *_COST_ROWS], as_json, units, pa, T)

    @leak.command("two-interval")
    def two_interval(
        reference_flow: str | None = typer.Option(None, "--reference-flow", help="Known flow opened in interval 2 (flowmeter or calibrated orifice), with reference state."),
        p_start1: str | None = typer.Option(None, "--p-start1", help="Interval 1 (leaks only): start pressure."),
        p_end1: str | None = typer.Option(None, "--p-end1", help="Interval 1: end pressure."),
        duration1: str | None = typer.Option(None, "--duration1", help="Interval 1: duration."),
        p_start2: str | None = typer.Option(None, "--p-start2", help="Interval 2 (leaks + reference flow): start pressure."),
        p_end2: str | None = typer.Option(None, "--p-end2", help="Interval 2: end pressure."),
        duration2: str | None = typer.Option(None, "--duration2", help="Interval 2: duration."),
        method: str = typer.Option("log", "--method", help="'log' (review eq. 32) or 'linear' (eq. 35)."),
        volume: str | None = typer.Option(None, "--volume", help="Volume under test (optional): adds the direct estimate of eq. (30)."),
        n: float = typer.Option(1.0, "--n", help="Polytropic index for eq. (30) (1 isothermal)."),
        spc: str | None = _SPC, hours: str | None = _HOURS, rate: str | None = _RATE, ei: str | None = _EIO,
        p_atm: str | None = _PATM, temperature: str | None = _TEMP, units: str = _UNITS, as_json: bool = _JSON,
    ) -> None:
        """The review's two-interval leak measurement (eqs. 28-32 log, 33-35 linear)."""
        from airtank.calc import leaks

        pa, T = _p_atm(p_atm), _temp(temperature)
        _choice(method, ("log", "linear"), "method")
        q_ref = _free_flow(reference_flow, "reference_flow", pa, T)
        a = (_p(p_start1, "p_start1", pa), _p(p_end1, "p_end1", pa), _time(duration1, "duration1"))
        b = (_p(p_start2, "p_start2", pa), _p(p_end2, "p_end2", pa), _time(duration2, "duration2"))
        for k, (lo, nm) in enumerate(((a[1], "p_end1"), (b[1], "p_end2"))):
            if lo < pa:
                raise _err(f"the end pressure of interval {k + 1}, {lo / 1e5:.6g} bar(a), is below the "
                           f"atmospheric pressure {pa / 1e5:.6g} bar(a): a leak cannot empty the volume "
                           "below it; check gauge/absolute", nm)
        fn = leaks.two_interval_log if method == "log" else leaks.two_interval_linear
        q = fn(q_ref, *a, *b)
        data = {"method": f"two-interval-{method}", "q_free_m3_s": q, "q_reference_free_m3_s": q_ref,
                "p_atm_Pa": pa, "free_air_reference": _ref(pa, T)}
        if volume is not None:
            # eq. (30): volume flow at the tank pressure; as free air at the start of interval 1
            qv = leaks.log_decay_flow(_vol(volume), a[0], a[1], a[2], n)
            data.update({"q_eq30_m3_s": qv, "q_eq30_free_m3_s": qv * a[0] / pa})
        _add_cost(data, data["q_free_m3_s"], spc, hours, rate, ei, pa, T)
        _show("Leak: two-interval method", data, [("leak flow", "q_free_m3_s", "q"),
              ("leak flow, eq. 30 at the start pressure", "q_eq30_free_m3_s", "q"),
              ("reference flow", "q_reference_free_m3_s", "q"), *_COST_ROWS], as_json, units, pa, T)

    @leak.command("orifice")
    def orifice(
        diameter: str | None = typer.Option(None, "--diameter", help="Hole diameter, e.g. '3 mm', '1/8 in' as '0.125 in'."),
        pressure: str | None = typer.Option(None, "--pressure", help="Line pressure, e.g. '100 psig'."),
        cd: float = typer.Option(1.0, "--cd", help="Discharge coefficient (0.61 sharp-edged, 0.97 rounded, 1 ideal)."),
        count: int = typer.Option(1, "--count", help="Number of such holes."),
        spc: str | None = _SPC, hours: str | None = _HOURS, rate: str | None = _RATE, ei: str | None = _EIO,
        p_atm: str | None = _PATM, temperature: str | None = _TEMP, units: str = _UNITS, as_json: bool = _JSON,
    ) -> None:
        """Orifice estimate: isentropic nozzle flow × C_d (choked or subsonic)."""
        from airtank.calc import leaks
        from airtank.constants import R_AIR, RHO_NORMAL, RHO_SCF

        pa, T = _p_atm(p_atm), _temp(temperature)
        d = _q(diameter, "diameter", "m", "3 mm", positive=True)
        p = _p(pressure, "pressure", pa, "100 psig")
        if count < 1:
            raise _err(f"--count must be at least 1, got {count}", "count")
        qm = count * leaks.orifice_leak(d, p, cd, T, pa)
        data = {"method": "orifice", "qm_kg_s": qm, "q_free_m3_s": qm * R_AIR * T / pa,
                "scfm": qm / RHO_SCF / _FT3 * 60.0, "q_normal_m3_s": qm / RHO_NORMAL,
                "diameter_m": d, "p_Pa": p, "cd": cd, "count": count, "T_K": T, "p_atm_Pa": pa,
                "free_air_reference": _ref(pa, T)}
        _add_cost(data, data["q_free_m3_s"], spc, hours, rate, ei, pa, T)
        _show("Leak: orifice estimate", data, [("leak flow", "q_free_m3_s", "q"), ("leak flow (scfm)", "scfm", ""),
              ("mass flow, kg/s", "qm_kg_s", ""), ("line pressure", "p_Pa", "p"), *_COST_ROWS], as_json, units, pa, T)

    @leak.command("bag")
    def bag(
        fill_time: str | None = typer.Option(None, "--fill-time", help="Time to fill the bag, e.g. '12 s'."),
        volume: str | None = typer.Option(None, "--volume", help="Bag volume (or give --diameter and --height)."),
        diameter: str | None = typer.Option(None, "--diameter", help="Diameter of the (cylindrical) bag."),
        height: str | None = typer.Option(None, "--height", help="Height of the bag."),
        count: int = typer.Option(1, "--count", help="Number of similar leaks."),
        spc: str | None = _SPC, hours: str | None = _HOURS, rate: str | None = _RATE, ei: str | None = _EIO,
        p_atm: str | None = _PATM, temperature: str | None = _TEMP, units: str = _UNITS, as_json: bool = _JSON,
    ) -> None:
        """Bag test: leak flow = bag volume / fill time (free air at the site)."""
        import math

        from airtank.calc import leaks

        pa, T = _p_atm(p_atm), _temp(temperature)
        if volume is not None:
            if diameter is not None or height is not None:
                raise _err("give either --volume or --diameter and --height, not both", "volume")
            Vb = _vol(volume)
        else:
            dd = _q(diameter, "diameter", "m", "10 in", positive=True)
            hh = _q(height, "height", "m", "20 in", positive=True)
            Vb = math.pi / 4 * dd * dd * hh
        if count < 1:
            raise _err(f"--count must be at least 1, got {count}", "count")
        q = leaks.bag_leak(Vb, _time(fill_time, "fill_time"), count)
        data = {"method": "bag", "q_free_m3_s": q, "V_m3": Vb, "count": count, "p_atm_Pa": pa,
                "free_air_reference": _ref(pa, T)}
        _add_cost(data, data["q_free_m3_s"], spc, hours, rate, ei, pa, T)
        _show("Leak: bag test", data, [("leak flow", "q_free_m3_s", "q"), ("bag volume", "V_m3", "V"), *_COST_ROWS],
              as_json, units, pa, T)

    @leak.command("cost")
    def cost(
        flow: str | None = typer.Option(None, "--flow", help="Leak flow with reference state, e.g. '20 scfm', '15 Nm3/h'."),
        spc: str | None = typer.Option(None, "--spc", help="Specific power, e.g. '0.1 kWh/Nm3' or '0.2 kW/scfm'."),
        hours: str | None = typer.Option(None, "--hours", help="Hours per year the system is pressurised, e.g. '8760 h'."),
        rate: str | None = typer.Option(None, "--rate", help="Electricity price, e.g. '0.15 EUR/kWh'."),
        ei: str | None = typer.Option(None, "--ei", help="CO2 intensity, e.g. '0.2958 kg/kWh' (default EU 2016)."),
        p_atm: str | None = _PATM, temperature: str | None = _TEMP, units: str = _UNITS, as_json: bool = _JSON,
    ) -> None:
        """Leak power, annual energy, cost and CO2 (review eqs. 19-22, CO2 tied to the leak flow)."""
        from airtank.calc import leaks

        pa, T = _p_atm(p_atm), _temp(temperature)
        q = _free_flow(flow, "flow", pa, T)
        s = _spc(spc, pa, T)
        price, cur = _rate_price(rate)
        r = leaks.leak_cost(q, s, _hours(hours), price, _ei(ei))
        data = {"q_free_m3_s": q, "spc_J_per_m3": s, **r, "currency": cur, "p_atm_Pa": pa,
                "free_air_reference": _ref(pa, T)}
        _show("Leak cost", data, [("leak flow", "q_free_m3_s", "q"), ("power", "P_W", "P"),
              ("energy", "energy_kWh_per_year", "kWh"), (f"cost per year {cur}".strip(), "cost_per_year", ""),
              ("CO₂", "co2_kg_per_year", "co2")], as_json, units, pa, T)


def _register_energy(energy: typer.Typer) -> None:
    _GAS = typer.Option("ideal", "--gas", help="'ideal' or 'real' (CoolProp HEOS air; use above ~50 bar).")

    @energy.command("stored")
    def stored(
        volume: str | None = typer.Option(None, "--volume", help="Tank volume."),
        pressure: str | None = typer.Option(None, "--pressure", help="Tank pressure, e.g. '300 bar(g)'."),
        gas: str = _GAS,
        p_atm: str | None = _PATM, temperature: str | None = _TEMP, units: str = _UNITS, as_json: bool = _JSON,
    ) -> None:
        """Energy in a charged tank: exergy (E_J) and the review's gas-volume figures (eqs. 88, 90)."""
        from airtank.constants import R_AIR
        from airtank.thermo import energy as en

        pa, T = _p_atm(p_atm), _temp(temperature)
        _choice(gas, ("ideal", "real"), "gas")
        V, p = _vol(volume), _p(pressure, "pressure", pa)
        _above_atm(p, pa, "pressure", "tank pressure", "300 bar(g)")
        X = en.tank_exergy(V, p, T, pa, gas)
        ad = en.usable_energy(V, p, pa, pa, "adiabatic", T, "ideal") if gas == "ideal" else None
        data = {"V_m3": V, "p_Pa": p, "T_K": T, "gas": gas, "E_J": X,
                "E_isothermal_discharge_J": X, "E_adiabatic_discharge_J": ad,
                "E_gas_volume_adiabatic_expansion_J": en.expansion_work(V, p, pa, "adiabatic"),
                "E_gas_volume_adiabatic_compression_J": en.compression_work(V, pa, p, "adiabatic"),
                "E_charge_isothermal_J": en.charge_work(V, pa, p, pa, "isothermal"),
                "E_charge_adiabatic_J": en.charge_work(V, pa, p, pa, "adiabatic"),
                "m_kg": p * V / (R_AIR * T), "p_atm_Pa": pa,
                "note": ("E_J is the exergy of the tank contents (most work from discharging it to "
                         "p_atm at ambient temperature); the gas-volume figures are the review's eqs. "
                         "(90)·V and (88) with V the tank volume")}
        if gas == "real":
            data["m_kg"] = _real_mass(V, p, T)
            data["E_charge_isothermal_J"] = X - float(en.tank_exergy(V, pa, T, pa, "real"))
            data["E_charge_adiabatic_J"] = None  # ideal-gas formula only
        _show("Stored energy", data, [("exergy of the tank contents", "E_J", "E"),
              ("adiabatic discharge to p_atm", "E_adiabatic_discharge_J", "E"),
              ("review eq. 90·V (gas volume)", "E_gas_volume_adiabatic_expansion_J", "E"),
              ("review eq. 88 (gas volume)", "E_gas_volume_adiabatic_compression_J", "E"),
              ("adiabatic charge from p_atm", "E_charge_adiabatic_J", "E"), ("air mass", "m_kg", "m")],
              as_json, units, pa, T)

    @energy.command("usable")
    def usable(
        volume: str | None = typer.Option(None, "--volume", help="Tank volume."),
        p_start: str | None = typer.Option(None, "--p-start", help="Charged pressure."),
        p_end: str | None = typer.Option(None, "--p-end", help="Operating pressure where the discharge stops (default p_atm)."),
        process: str = typer.Option("isothermal", "--process", help="'isothermal' or 'adiabatic' tank."),
        regulated: bool = typer.Option(False, "--regulated", help="Air is delivered through a regulator set at --p-end."),
        gas: str = _GAS,
        p_atm: str | None = _PATM, temperature: str | None = _TEMP, units: str = _UNITS, as_json: bool = _JSON,
    ) -> None:
        """Usable energy of a tank whose pressure falls from --p-start to --p-end."""
        from airtank.thermo import energy as en

        pa, T = _p_atm(p_atm), _temp(temperature)
        _choice(process, ("isothermal", "adiabatic"), "process")
        _choice(gas, ("ideal", "real"), "gas")
        V, p1 = _vol(volume), _p(p_start, "p_start", pa)
        _above_atm(p1, pa, "p_start", "start pressure", "300 bar(g)")
        p2 = pa if p_end is None else _p(p_end, "p_end", pa, "6 bar(g)")
        if regulated:
            if process != "isothermal" or gas != "ideal":
                raise _err("--regulated is computed for an isothermal ideal-gas tank only", "regulated")
            E = en.regulated_energy(V, p1, p2, pa)
        else:
            E = en.usable_energy(V, p1, p2, pa, process, T, gas)
        from airtank.constants import R_AIR

        data = {"V_m3": V, "p_start_Pa": p1, "p_end_Pa": p2, "process": process, "gas": gas,
                "regulated": regulated, "E_J": E, "E_J_per_m3": E / V,
                "free_air_m3": _delivered_mass(V, p1, p2, T, pa, process, gas) * R_AIR * T / pa,
                "p_atm_Pa": pa, "free_air_reference": _ref(pa, T)}
        _show("Usable energy", data, [("usable energy", "E_J", "E"), ("free air delivered", "free_air_m3", "free")],
              as_json, units, pa, T)

    @energy.command("density")
    def density(
        pressure: str | None = typer.Option(None, "--pressure", help="Charged (design) pressure, e.g. '300 bar(g)'."),
        p_end: str | None = typer.Option(None, "--p-end", help="Operating pressure where the discharge stops (default p_atm)."),
        process: str = typer.Option("isothermal", "--process", help="'isothermal' or 'adiabatic'."),
        material: str = typer.Option("steel", "--material", help="steel, stainless, aluminium (or give --stress and --material-density)."),
        stress: str | None = typer.Option(None, "--stress", help="Allowable wall stress, e.g. '300 MPa'."),
        material_density: str | None = typer.Option(None, "--material-density", help="Wall material density, e.g. '1600 kg/m3'."),
        aspect: float = typer.Option(3.0, "--aspect", help="Tank length/diameter (1 = sphere)."),
        gas: str = _GAS,
        p_atm: str | None = _PATM, temperature: str | None = _TEMP, units: str = _UNITS, as_json: bool = _JSON,
    ) -> None:
        """Energy density per volume and per tank mass, compared with batteries and fuels."""
        from airtank.thermo import energy as en

        pa, T = _p_atm(p_atm), _temp(temperature)
        _choice(process, ("isothermal", "adiabatic"), "process")
        _choice(gas, ("ideal", "real"), "gas")
        p = _p(pressure, "pressure", pa, "300 bar(g)")
        _above_atm(p, pa, "pressure", "charged pressure", "300 bar(g)")
        pe = None if p_end is None else _p(p_end, "p_end", pa, "6 bar(g)")
        sig = None if stress is None else _q(stress, "stress", "Pa", "300 MPa", positive=True)
        rho = None if material_density is None else _q(material_density, "material_density", "kg/m^3", "1600 kg/m3", positive=True)
        r = en.energy_density(p, pe, pa, process, T, gas, material, aspect, rho, sig)
        data = {"p_Pa": p, "p_end_Pa": pa if pe is None else pe, "process": process, "gas": gas,
                "material": material if sig is None and rho is None else "custom", **r,
                "comparison": {k: {"E_J_per_kg": v[0], "E_J_per_m3": v[1], "source": v[2]}
                               for k, v in en.COMPARISON.items()},
                "material_source": (en.MATERIALS.get(material, (0, 0, "user input"))[2] if sig is None and rho is None
                                    else f"allowable stress: {'user input' if sig is not None else material}, "
                                         f"density: {'user input' if rho is not None else material}")}
        if as_json:
            emit_json(data)
            return
        _choice(units, ("si", "imperial"), "units")
        rows = [("air tank, per volume", f"{r['E_J_per_m3'] / 3.6e6:.4g} kWh/m³"),
                ("air tank, per mass (tank + air)", f"{r['E_J_per_kg'] / 3.6e3:.4g} Wh/kg"),
                ("tank wall mass", _fmt("m", r["tank_mass_kg_per_m3"], units, pa, T) + " per m³")]
        rows += [(k, f"{v[0] / 3.6e3:.4g} Wh/kg, {v[1] / 3.6e6:.4g} kWh/m³  ({v[2]})") for k, v in en.COMPARISON.items()]
        emit_table("Energy density", rows)


def _delivered_mass(V: float, p1: float, p2: float, T: float, pa: float, process: str, gas: str) -> float:
    """Air mass [kg] leaving a rigid tank while its pressure falls from p1 to p2: at constant
    temperature, or along the isentrope from (p1, T) for an adiabatic tank."""
    from airtank.constants import KAPPA_AIR, R_AIR

    if gas == "ideal":
        m1 = p1 * V / (R_AIR * T)
        return m1 * (1.0 - (p2 / p1 if process == "isothermal" else (p2 / p1) ** (1.0 / KAPPA_AIR)))
    import CoolProp.CoolProp as CP

    st = CP.AbstractState("HEOS", "Air")
    st.update(CP.PT_INPUTS, p1, T)
    rho1, s1 = st.rhomass(), st.smass()
    if process == "isothermal":
        st.update(CP.PT_INPUTS, p2, T)
    else:
        st.update(CP.PSmass_INPUTS, p2, s1)
    return float((rho1 - st.rhomass()) * V)


def _real_mass(V: float, p: float, T: float) -> float:
    import CoolProp.CoolProp as CP

    st = CP.AbstractState("HEOS", "Air")
    st.update(CP.PT_INPUTS, p, T)
    return float(st.rhomass() * V)


def _register_single(app: typer.Typer) -> None:
    @app.command("indicators")
    def indicators(
        power: str | None = typer.Option(None, "--power", help="Average compressor electrical power, e.g. '75 kW'."),
        flow: str | None = typer.Option(None, "--flow", help="Free air delivery with reference state, e.g. '12 Nm3/min', '400 scfm'."),
        pressure: str | None = typer.Option(None, "--pressure", help="Discharge pressure, e.g. '7 bar(g)' (for the isothermal efficiency)."),
        hours: str | None = typer.Option(None, "--hours", help="Operating hours per year, e.g. '6000 h'."),
        rate: str | None = typer.Option(None, "--rate", help="Electricity price, e.g. '0.15 EUR/kWh'."),
        ei: str | None = typer.Option(None, "--ei", help="CO2 intensity, e.g. '0.667 kg/kWh' (default EU 2016: 0.2958)."),
        load_fraction: float | None = typer.Option(None, "--load-fraction", help="Loaded share of the running time (0-1) for the loaded/unloaded split."),
        unloaded_power: float = typer.Option(0.3, "--unloaded-power", help="Unloaded power as share of --power (with --load-fraction)."),
        p_atm: str | None = _PATM, temperature: str | None = _TEMP, units: str = _UNITS, as_json: bool = _JSON,
    ) -> None:
        """Energy indicators: SPC (eq. 8), isothermal air power (7), annual energy, cost, CO2 (10-12)."""
        from airtank.calc import indicators as ind
        from airtank.constants import R_AIR, RHO_NORMAL

        pa, T = _p_atm(p_atm), _temp(temperature)
        P = _power(power)
        q = _free_flow(flow, "flow", pa, T)
        qm = q * pa / (R_AIR * T)
        spc = ind.specific_power(P, q)
        spc_n = P / (qm / RHO_NORMAL)
        data: dict[str, Any] = {"P_W": P, "q_free_m3_s": q, "qm_kg_s": qm, "spc_J_per_m3": spc,
                                "spc_kWh_per_m3": spc / 3.6e6, "spc_kWh_per_Nm3": spc_n / 3.6e6,
                                "spc_kW_per_scfm": ind.spc_kw_per_scfm(spc_n),
                                "cer_kg_per_m3": ind.co2_emission_ratio(spc, _ei(ei)),
                                "p_atm_Pa": pa, "free_air_reference": _ref(pa, T)}
        if pressure is not None:
            p = _p(pressure, "pressure", pa)
            _above_atm(p, pa, "pressure", "discharge pressure", "7 bar(g)")
            Piso = ind.isothermal_air_power(q, p, pa)
            data.update({"p_Pa": p, "P_isothermal_W": Piso, "isothermal_efficiency": Piso / P if P > 0 else None,
                         "P_adiabatic_W": ind.adiabatic_air_power(q, p, pa)})
        if hours is None:
            for name, v in (("rate", rate), ("load_fraction", load_fraction)):
                if v is not None:
                    raise _err(f"--{name.replace('_', '-')} needs --hours (operating hours per year) to give a "
                               "yearly energy and cost", "hours")
        if hours is not None:
            H = _hours(hours)
            price, cur = _rate_price(rate)
            if load_fraction is not None:
                oc = ind.operating_cost(P, H, price, load_fraction, unloaded_power)
                E = oc["energy_kWh_per_year"]
                data.update({k: v for k, v in oc.items() if k not in ("energy_kWh_per_year", "cost_per_year")})
            else:
                E = ind.annual_energy(P, H)
            data.update({"hours_per_year": H, "energy_kWh_per_year": E, "cost_per_year": ind.annual_cost(E, price),
                         "co2_kg_per_year": ind.annual_co2(E, _ei(ei)), "currency": cur})
        _show("Energy indicators", data, [("power", "P_W", "P"), ("free air delivery", "q_free_m3_s", "q"),
              ("SPC, kWh/m³ free air", "spc_kWh_per_m3", ""), ("SPC, kWh/Nm³", "spc_kWh_per_Nm3", ""),
              ("SPC, kW/scfm", "spc_kW_per_scfm", ""), ("isothermal air power", "P_isothermal_W", "P"),
              ("isothermal efficiency", "isothermal_efficiency", "%"), ("energy", "energy_kWh_per_year", "kWh"),
              ("cost per year", "cost_per_year", ""), ("CO₂", "co2_kg_per_year", "co2")], as_json, units, pa, T)

    @app.command("savings")
    def savings(
        power: str | None = typer.Option(None, "--power", help="Present compressor power, e.g. '90 kW'."),
        p_old: str | None = typer.Option(None, "--p-old", help="Present discharge pressure, e.g. '7 bar(g)'."),
        p_new: str | None = typer.Option(None, "--p-new", help="Reduced discharge pressure, e.g. '6 bar(g)'."),
        hours: str | None = typer.Option(None, "--hours", help="Operating hours per year."),
        rate: str | None = typer.Option(None, "--rate", help="Electricity price, e.g. '0.15 EUR/kWh'."),
        ei: str | None = typer.Option(None, "--ei", help="CO2 intensity, e.g. '0.2958 kg/kWh'."),
        n: float = typer.Option(1.4, "--n", help="Polytropic index of compression (1.4 isentropic as in review eq. 93; 1 isothermal)."),
        p_atm: str | None = _PATM, temperature: str | None = _TEMP, units: str = _UNITS, as_json: bool = _JSON,
    ) -> None:
        """Savings from a lower discharge pressure (polytropic power ratio; review ERR eq. 93)."""
        from airtank.calc import indicators as ind

        pa, T = _p_atm(p_atm), _temp(temperature)
        P = _power(power)
        p0, p1 = _p(p_old, "p_old", pa), _p(p_new, "p_new", pa, "6 bar(g)")
        if p1 >= p0:
            raise _err("--p-new is not below --p-old: a pressure reduction saves energy only when the new "
                       "pressure is lower", "p_new")
        price, cur = _rate_price(rate)
        r = ind.pressure_reduction_savings(P, p1, p0, _hours(_need(hours, "hours", "8760 h")), price, pa, n, _ei(ei))
        data = {**r, "P_old_W": P, "p_old_Pa": p0, "p_new_Pa": p1, "n": n, "currency": cur,
                "err": ind.energy_reduction_rate(p1, p0, pa) if n == 1.4 else r["fraction_saved"], "p_atm_Pa": pa}
        _show("Pressure-reduction savings", data, [("new power", "P_W", "P"), ("power saved", "P_saved_W", "P"),
              ("fraction saved", "fraction_saved", "%"), ("energy saved", "energy_kWh_per_year", "kWh"),
              ("cost saved per year", "cost_per_year", ""), ("CO₂ saved", "co2_kg_per_year", "co2")],
              as_json, units, pa, T)

    @app.command("cylinder")
    def cylinder(
        bore: str | None = typer.Option(None, "--bore", help="Piston diameter, e.g. '50 mm'."),
        rod: str | None = typer.Option(None, "--rod", help="Rod diameter, e.g. '20 mm' (0 for none)."),
        stroke: str | None = typer.Option(None, "--stroke", help="Stroke, e.g. '200 mm'."),
        p_extend: str | None = typer.Option(None, "--p-extend", help="Supply pressure when extending, e.g. '6 bar(g)'."),
        p_retract: str | None = typer.Option(None, "--p-retract", help="Supply pressure when retracting (default --p-extend)."),
        rate: str | None = typer.Option(None, "--rate", help="Cycles per time, e.g. '10/min'."),
        single_acting: bool = typer.Option(False, "--single-acting", help="Spring return: air on the extend stroke only."),
        dead_volume: str | None = typer.Option(None, "--dead-volume", help="Dead volume per chamber incl. tubing, e.g. '5 cm3'."),
        spc: str | None = _SPC, hours: str | None = _HOURS, rate_price: str | None = typer.Option(None, "--price", help="Electricity price, e.g. '0.15 EUR/kWh'."), ei: str | None = _EIO,
        p_atm: str | None = _PATM, temperature: str | None = _TEMP, units: str = _UNITS, as_json: bool = _JSON,
    ) -> None:
        """Cylinder air consumption (review eq. 36, cycles multiply) and energy (eqs. 37-38)."""
        from airtank.calc import cylinders as cy

        pa, T = _p_atm(p_atm), _temp(temperature)
        D = _q(bore, "bore", "m", "50 mm", positive=True)
        d = _q(_need(rod, "rod", "20 mm"), "rod", "m", "20 mm", nonnegative=True)
        s = _q(stroke, "stroke", "m", "200 mm", positive=True)
        pe = _p(p_extend, "p_extend", pa, "6 bar(g)")
        pr = None if p_retract is None else _p(p_retract, "p_retract", pa, "3 bar(g)")
        if single_acting and pr is not None:
            raise _err("--p-retract has no meaning with --single-acting (a spring retracts the piston): "
                       "drop one of them", "p_retract")
        n = None if rate is None else _rate(rate, "rate", "10/min")
        V0 = 0.0 if dead_volume is None else _q(dead_volume, "dead_volume", "m^3", "5 cm3", nonnegative=True)
        air = cy.cylinder_air(D, d, s, pe, pr, n, pa, not single_acting, V0)
        en = cy.cylinder_energy(D, d, s, pe, pr, n, pa, not single_acting, V0)
        data: dict[str, Any] = {**air, **en, "p_extend_Pa": pe, "p_retract_Pa": pe if pr is None else pr,
                                "double_acting": not single_acting, "p_atm_Pa": pa,
                                "free_air_reference": _ref(pa, T)}
        if pr is not None and not single_acting:
            a, e = cy.retract_reduction(pr, pe, pa)
            data.update({"retract_air_saving": a, "retract_energy_saving": e})
        cost: dict[str, Any] = {}
        _add_cost(cost, data.get("q_free_m3_s"), spc, hours, rate_price, ei, pa, T, need="rate")
        if "P_W" in cost:  # keep P_W for the air power drawn from the receiver (eq. 37 × rate)
            cost["P_compressor_W"] = cost.pop("P_W")
        data.update(cost)
        _show("Cylinder", data, [("free air per cycle", "free_air_m3", "free"), ("air flow", "q_free_m3_s", "q"),
              ("energy per cycle", "E_J", "E"), ("power", "P_W", "P"),
              ("retract air saved vs --p-extend", "retract_air_saving", "%"),
              ("retract energy saved vs --p-extend", "retract_energy_saving", "%"),
              ("compressor power for this air", "P_compressor_W", "P"), *_COST_ROWS[1:]], as_json, units, pa, T)

