"""CLI of the plant audit from logged data (issue 17 item 8).

``airtank audit LOG --volume V --compressor "C1: fad=7.5 m3/min FAD" ... [--start T]
[--idle-below Q] [--case-out plant.toml] [--json]``

Reads a logger's record (receiver pressure and each compressor's power or load signal),
identifies each compressor's cycles, load factor, band and specific power, the leak
(pressure decay and load/unload time tests in the non-production hours) and the demand
profile by hour of the week, and writes the measured plant as a case that ``airtank
system`` runs directly.  Physics is imported inside the command
(:mod:`airtank.system.audit`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer

from airtank.cli._common import emit_json, emit_table


def register(app: typer.Typer) -> None:
    @app.command("audit")
    def audit(
        log: Path = typer.Argument(..., help="CSV or Excel log: time (s or clock times), receiver pressure "
                                             "('p [bar(g)]') and per compressor its power ('C1 power [kW]'), motor current ('C1 current [A]') or "
                                             "load signal ('C1 load')."),
        volume: str = typer.Option(..., "--volume", help="Receiver plus pipework volume, e.g. '12 m3'."),
        compressor: list[str] = typer.Option(..., "--compressor", help="One per machine: 'NAME: fad=7.5 m3/min FAD' "
                                             "[, power=52 kW][, unloaded=16 kW][, column=HEADER][, loaded_above=45 kW]"
                                             "[, off_below=3 kW]; the column defaults to the one named after NAME."),
        start: str | None = typer.Option(None, "--start", help="Clock time of the first row when the time column "
                                         "is in seconds, e.g. '2026-03-02 00:00' (default: Monday 00:00)."),
        idle_below: str | None = typer.Option(None, "--idle-below", help="Hours consuming less than this are the "
                                              "non-production hours of the leak test, e.g. '2 m3/min FAD' "
                                              "(default: the lowest fifth of the hourly range)."),
        temperature: str | None = typer.Option(None, "--temperature", help="Air temperature in the receiver "
                                               "(default: the log's T column, else the intake temperature)."),
        ambient: str | None = typer.Option(None, "--ambient", help="Intake temperature, the FAD reference (default 20 degC)."),
        p_atm: str | None = typer.Option(None, "--p-atm", help="Atmospheric pressure, e.g. '1.013 bar(a)'."),
        energy_price: str | None = typer.Option(None, "--energy-price", help="Written into the case, e.g. '0.15 EUR/kWh'."),
        sheet: str | None = typer.Option(None, "--sheet", help="Excel sheet (name or index)."),
        case_out: Path | None = typer.Option(None, "--case-out", help="Write the measured plant as a case TOML "
                                             "(run it with 'airtank system FILE')."),
        as_json: bool = typer.Option(False, "--json", help="Print one JSON object (SI units, unit in the key)."),
        hours: bool = typer.Option(False, "--hours/--no-hours", help="Include the hourly balance in --json."),
    ) -> None:
        """Audit a compressed-air plant from a logged week: compressor cycles, load factor and
        specific power, leak flow, demand profile by hour and weekday, and the plant case."""
        from airtank.system.audit import audit_log

        sh: Any = int(sheet) if sheet is not None and sheet.isdigit() else sheet
        res = audit_log(log, volume=volume, compressors=list(compressor), temperature=temperature,
                        ambient=ambient, p_atm=p_atm, start=start, idle_below=idle_below,
                        energy_price=energy_price, sheet=sh)
        if case_out is not None:
            _write_case(res.to_case(), case_out)
        if as_json:
            d = res.to_dict(hours=hours)
            if case_out is not None:
                d["case_file"] = str(case_out)
            emit_json(d)
            return
        _print_human(res.to_dict(), case_out)


def _write_case(case: dict[str, Any], path: Path) -> None:
    import re

    from airtank.cases._toml import case_to_toml
    from airtank.errors import InputError

    body = case_to_toml(case)
    # the weekly schedule one step per line (the writer puts an array on one line)
    body = re.sub(r"^schedule = \[(.*)\]$", lambda m: "schedule = [\n  " + m.group(1).replace("], [", "],\n  [")
                  + ",\n]", body, flags=re.M)
    text = ("# The plant measured by `airtank audit` (identified from a log); run it with\n"
            f"#   airtank system {path.name}\n" + body)
    try:
        path.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot write {str(path)!r}: {exc.strerror or exc}; give a file in an existing, "
                         "writable directory", param="case_out") from None


def _print_human(d: dict[str, Any], case_out: Path | None) -> None:
    from airtank.units import format_pressure

    pa = d["p_atm_Pa"]
    lk = d["leak"]
    ci = lk.get("q_m3_min_ci")
    rows = [
        ("log", f"{d['source']}, {d['duration_s'] / 86400:.3g} d from {d['start']}"),
        ("receiver + pipework", f"{d['receiver_volume_m3']:.4g} m3"),
        ("pressure min / mean / max", " / ".join(format_pressure(d[k], gauge=True, p_atm=pa)
                                                 for k in ("p_min_Pa", "p_mean_Pa", "p_max_Pa"))),
        ("energy", f"{d['energy_kWh']:.5g} kWh (mean {d['mean_power_kW']:.4g} kW)"),
        ("SPC", f"{d['spc_kWh_per_m3']:.4g} kWh/m3 FAD" if d["spc_kWh_per_m3"] else "-"),
        ("air consumed (mean)", f"{d['mean_consumption_m3_min']:.4g} m3/min FAD"),
        ("demand (mean)", f"{d['mean_demand_m3_min']:.4g} m3/min FAD, peak hour "
                          f"{d['demand']['peak_hour_m3_min']:.4g}"),
        ("leak", f"{lk['q_m3_min']:.4g} m3/min FAD at {format_pressure(lk['p_ref_Pa'], gauge=True, p_atm=pa)}"
                 + (f"  [{ci[0]:.4g}, {ci[1]:.4g}] (95 %, {lk['n_tests']} decay tests)" if ci else "")),
        ("leak (load/unload time test)", f"{lk['timing_test_m3_min']:.4g} m3/min FAD"),
        ("leak share of the air used", f"{d['leak_fraction']:.1%}"),
        ("non-production hours", f"{lk['idle_hours']} ({lk['idle_rule']})"),
    ]
    for c in d["compressors"]:
        band = (f"{format_pressure(c['load_pressure_Pa'], gauge=True, p_atm=pa)} - "
                f"{format_pressure(c['unload_pressure_Pa'], gauge=True, p_atm=pa)}")
        run_on = c["run_on_time_s"]
        rows.append((f"  {c['name']} ({c['signal']}, {c['control']})",
                     f"load {c['load_factor']:.1%}, {c['cycles_per_hour']:.3g} cycles/h, "
                     f"{c['starts_per_hour']:.3g} starts/h, band {band}, run-on "
                     + ("never stops" if run_on is None else f"{run_on:.0f} s")))
        rows.append(("", f"{c['power_loaded_kW']:.4g} / {c['power_unloaded_kW']:.4g} kW loaded/unloaded, "
                         f"{c['specific_power_kW_per_m3_min']:.3g} kW/(m3/min), {c['energy_kWh']:.5g} kWh, "
                     + (f"SPC {c['spc_kWh_per_m3']:.3g} kWh/m3" if c["spc_kWh_per_m3"] else "no air delivered")))
    wd = d["demand"]["by_weekday_m3_min"]
    rows.append(("demand by weekday", "  ".join(f"{k} {v:.3g}" for k, v in wd.items()) + " m3/min FAD"))
    hod = d["demand"]["by_hour_of_day_m3_min"]
    rows.append(("demand by hour of day", " ".join(f"{v:.2g}" for v in hod)))
    if case_out is not None:
        rows.append(("case written", f"{case_out} (run: airtank system {case_out})"))
    emit_table("airtank audit", rows)
    for w in d["warnings"]:
        typer.echo(f"warning: {w}", err=True)
    for n in d["notes"]:
        typer.echo(f"note: {n}", err=True)
