"""CLI of the air-powered vehicle model (issue 5): ``airtank vehicle CASE.toml``.

Runs a TOML case (``examples/vehicle-*.toml``) end to end: travel time, range, energy,
tank-to-wheel efficiency and the time series.  ``--speed`` replaces the case's profile
by a constant speed; ``--sweep`` lists range against several constant speeds.
Physics is imported inside the command.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer

from airtank.cli._common import emit_json, emit_table


def _write_output(write: Any, path: Any, param: str) -> None:
    """Run ``write(path)``; an unwritable path is a user error naming the option."""
    try:
        write(path)
    except OSError as exc:
        from airtank.errors import InputError

        raise InputError(f"cannot write {str(path)!r}: {exc.strerror or exc}; give a file in an existing, "
                         "writable directory", param=param) from None


def _fmt_rows(d: dict[str, Any]) -> list[tuple[str, str]]:
    from airtank.constants import P_ATM_DEFAULT

    pa = d.get("parameters", {}).get("p_atm_Pa", P_ATM_DEFAULT)
    rows = [
        ("stop", f"{d['stop_reason']}: {d['stop_text']}"),
        ("travel time", f"{d['travel_time_s'] / 60:.4g} min"),
        ("range", f"{d['range_m'] / 1e3:.4g} km"),
        ("average speed", f"{d['average_speed_m_s'] * 3.6:.4g} km/h"),
        ("highest steady speed", f"{d['max_speed_m_s'] * 3.6:.4g} km/h (full set pressure)"),
        ("air used", f"{d['air_used_kg']:.4g} kg of {d['air_start_kg']:.4g} kg"),
        ("tank", f"{(d['p_tank_start_Pa'] - pa) / 1e5:.4g} → {(d['p_tank_end_Pa'] - pa) / 1e5:.4g} bar(g), "
                 f"ends at {d['T_tank_end_K'] - 273.15:.3g} °C ({d['thermal']}, {d['gas']} gas)"),
        ("energy stored (exergy)", f"{d['energy_stored_J'] / 1e3:.4g} kJ"),
        ("energy used", f"{d['energy_used_J'] / 1e3:.4g} kJ"),
        ("air at motor / shaft / wheel", f"{d['energy_air_at_motor_J'] / 1e3:.4g} / "
                                         f"{d['energy_shaft_J'] / 1e3:.4g} / {d['energy_wheel_J'] / 1e3:.4g} kJ"),
        ("efficiency tank→wheel", f"{d['efficiency'] * 100:.3g} %"),
        ("motor efficiency (eq. 101)", f"{d['efficiency_motor'] * 100:.3g} %"),
    ]
    eb = d.get("ebike")
    if eb:
        rows.append(("e-bike, same load", f"{eb['range_m'] / 1e3:.4g} km in {eb['travel_time_s'] / 60:.4g} min "
                                          f"at {eb['speed_m_s'] * 3.6:.4g} km/h"))
    for a in d.get("assumptions", []):
        rows.append(("assumed", a))
    return rows


def register(app: typer.Typer) -> None:
    @app.command("vehicle")
    def vehicle(
        case: Path = typer.Argument(..., help="TOML case file (see examples/vehicle-*.toml)."),
        speed: str | None = typer.Option(None, "--speed", help="Constant speed instead of the case's profile, e.g. '15 km/h'."),
        sweep: str | None = typer.Option(None, "--sweep", help="Comma-separated constant speeds for a range-vs-speed table, e.g. '5 km/h, 10 km/h, 15 km/h'."),
        json_out: bool = typer.Option(False, "--json", help="Print one JSON object (SI units, unit in the key)."),
        csv: Path | None = typer.Option(None, "--csv", help="Write the time series to this CSV file."),
        plot: Path | None = typer.Option(None, "--plot", help="Write an interactive plot (HTML) to this file."),
    ) -> None:
        """Air-powered vehicle: tank → regulator → valve → air motor → chain → wheel (review eqs. 94-103)."""
        from airtank.errors import AirtankError, InputError
        from airtank.vehicle.case import load_case, run_case

        try:
            res = run_case(load_case(case, speed=speed))
        except AirtankError as exc:
            # case-file errors name their TOML key in the message: print "CASE: key: ..."
            if exc.param == "speed" and speed is not None:
                raise type(exc)(exc.message.removeprefix("speed: "), param="speed") from None
            if exc.param and exc.message.startswith(exc.param + ":"):
                raise type(exc)(f"{case}: {exc.message}") from None
            raise
        out = res.to_dict()
        if sweep is not None:
            from airtank.units import quantity
            from airtank.vehicle.model import range_vs_speed

            parts = [s for s in sweep.split(",") if s.strip()]
            if not parts:
                raise InputError("give at least one speed, e.g. --sweep '5 km/h, 10 km/h'", param="sweep")
            c = load_case(case)
            vs = [quantity(s.strip().replace("km/h", "km/hour"), "m/s", "sweep", what="sweep speed",
                           positive=True) for s in parts]
            out["sweep"] = range_vs_speed(vs, c.body, c.motor, c.transmission, c.tank, c.regulator,
                                          grade=float(max(c.profile.grade)), valve=c.valve,
                                          buffer=c.buffer, T_amb=c.T_amb, p_atm=c.p_atm, t_max=c.t_max)
        if csv is not None:
            _write_output(res.to_csv, csv, "csv")
        if plot is not None:
            _write_output(res.plot, plot, "plot")
        if json_out:
            emit_json(out)
            return
        emit_table(out.get("title", "vehicle"), _fmt_rows(out))
        if "sweep" in out:
            rows = []
            for e in out["sweep"]:
                key = f"{e['speed_m_s'] * 3.6:.4g} km/h"
                rows.append((key, e["error"] if "error" in e else
                             f"{e['range_m'] / 1e3:.4g} km, {e['travel_time_s'] / 60:.4g} min, "
                             f"η {e['efficiency'] * 100:.3g} %"))
            emit_table("range against speed", rows)
