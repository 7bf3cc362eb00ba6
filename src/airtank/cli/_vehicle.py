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
    pc = d.get("piston")
    if pc:
        rows.append(("piston drive", f"{pc['work_per_rev_J']:.4g} J and {pc['free_air_per_rev_m3'] * 1e3:.4g} L free "
                                     f"air per revolution at {(pc['supply_Pa'] - pa) / 1e5:.4g} bar(g); mean "
                                     f"torque {pc['mean_torque_standstill_Nm']:.4g} N*m (peak "
                                     f"{pc['cycle']['peak_torque_Nm']:.4g}); indicated efficiency "
                                     f"{pc['indicated_efficiency'] * 100:.3g} %"))
        if len(pc["cutoff_sweep"]) > 1:
            rows.append(("efficiency vs cut-off", ", ".join(f"{e['cutoff']:g}: {e['indicated_efficiency'] * 100:.3g} %"
                                                            for e in pc["cutoff_sweep"])))
    pd = d.get("pedal")
    if pd:
        rows.append(("rider (human + air)", f"up to {pd['pedal_power_W']:.4g} W: {pd['energy_pedal_J'] / 1e3:.4g} kJ, "
                                            f"{pd['pedal_share'] * 100:.3g} % of the wheel energy (air: the rest)"))
    ht = d.get("heater")
    if ht:
        txt = (f"{ht['source']}, ε {ht['effectiveness']:g}: air at the motor {ht['T_motor_K'] - 273.15:.4g} °C, "
               f"heat {ht['heat_J'] / 1e3:.4g} kJ")
        if ht["source"] == "fuel":
            txt += f" (fuel {ht['fuel_J'] / 1e3:.4g} kJ)"
        if "range_without_heater_m" in ht:
            txt += (f"; range {ht['range_without_heater_m'] / 1e3:.4g} km without it → "
                    f"{d['range_m'] / 1e3:.4g} km (+{ht['range_gain'] * 100:.3g} %)")
        rows.append(("heater", txt))
    rg = d.get("regen")
    if rg:
        txt = (f"braking {rg['energy_braking_J'] / 1e3:.4g} kJ at the wheel, {rg['energy_recovered_J'] / 1e3:.4g} kJ "
               f"into the tank ({rg['recovery_efficiency'] * 100:.3g} %), {rg['air_recovered_kg']:.4g} kg of air")
        if "range_without_regen_m" in rg:
            txt += (f"; range {rg['range_without_regen_m'] / 1e3:.4g} km without it → {d['range_m'] / 1e3:.4g} km "
                    f"(+{rg['range_gain'] * 100:.3g} %)")
        rows.append(("regenerative braking", txt))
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
        pedal: str | None = typer.Option(None, "--pedal", help="Rider's power at the wheel for the combined human + air mode, e.g. '40 W' (replaces [pedal] power)."),
        implied: str | None = typer.Option(None, "--implied-efficiency", help="Instead of a run: the motor efficiency that a published 'distance, time[, motor power]' implies for the case's tanks and vehicle, e.g. '7.5 km, 30 min, 250 W' (the review's HTB)."),
    ) -> None:
        """Air-powered vehicle: tank → regulator → valve → air motor → chain → wheel (review eqs. 94-103)."""
        from airtank.errors import AirtankError, InputError
        from airtank.vehicle.case import load_case, run_case

        if implied is not None:
            _implied(case, implied, json_out)
            return
        try:
            c0 = load_case(case, speed=speed)
            if pedal is not None:
                from airtank.units import quantity

                c0.pedal = quantity(pedal, "W", "pedal", what="pedal power", nonnegative=True)
            res = run_case(c0)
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
                                          buffer=c.buffer, T_amb=c.T_amb, p_atm=c.p_atm, t_max=c.t_max,
                                          pedal=c0.pedal, heater=c.heater, regen=c.regen)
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


def _implied(case: Path, text: str, json_out: bool) -> None:
    from airtank.errors import InputError
    from airtank.units import quantity
    from airtank.vehicle.case import load_case
    from airtank.vehicle.implied import implied_motor_efficiency

    parts = [x.strip() for x in text.split(",") if x.strip()]
    if len(parts) not in (2, 3):
        raise InputError("give 'distance, time' or 'distance, time, motor power', e.g. '7.5 km, 30 min, 250 W'",
                         param="implied-efficiency")
    S = quantity(parts[0], "m", "implied-efficiency", what="distance", positive=True)
    t = quantity(parts[1], "s", "implied-efficiency", what="travel time", positive=True)
    P = quantity(parts[2], "W", "implied-efficiency", what="motor power", positive=True) if len(parts) == 3 else None
    d = implied_motor_efficiency(load_case(case), travel_time=t, distance=S, motor_power=P)
    if json_out:
        emit_json({"implied": d})
        return
    rows = [("published", f"{S / 1e3:.4g} km in {t / 60:.4g} min ({d['speed_m_s'] * 3.6:.4g} km/h)"),
            ("air the tanks deliver", f"{d['air_deliverable_kg']:.4g} kg down to the regulator's stop pressure"),
            ("its energy at the motor", f"{d['energy_air_at_motor_J'] / 1e3:.4g} kJ (eq. 99 at the set pressure; "
                                        f"stored exergy {d['energy_stored_J'] / 1e3:.4g} kJ)"),
            ("road load at that speed", f"{d['road_force_N']:.4g} N, shaft {d['shaft_power_road_load_W']:.4g} W: "
                                        f"motor efficiency {d['efficiency_road_load']:.3g}")]
    if P is not None:
        rows.append(("motor power for the time", f"{P:.4g} W x {t / 60:.4g} min = "
                                                 f"{d['shaft_energy_motor_power_J'] / 1e3:.4g} kJ: motor efficiency "
                                                 f"{d['efficiency_motor_power']:.3g}"))
    emit_table("implied motor efficiency (eq. 101)", rows)
