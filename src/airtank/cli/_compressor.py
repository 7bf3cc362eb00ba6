"""CLI of the compressor calculator (issue 17): ``airtank compressor``.

Part-load power at a flow or load fraction, or the flow at a power, for one compressor and
its control -- from options or a data sheet (``--sheet FILE.toml``) -- with the plant
simulation's own part-load laws (:mod:`airtank.system.calculator`).  Physics is imported
inside the command.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer

from airtank.cli._common import emit_json, emit_table


def register(app: typer.Typer) -> None:
    @app.command("compressor")
    def compressor(
        sheet: Path | None = typer.Option(None, "--sheet", help="Data sheet (TOML): a [compressor] table with the keys of a plant case's [[compressor]] or the CAGI names (rated_capacity, package_input_power, no_load_power, points), optional receiver_volume and [site]; options below override it."),
        control: str | None = typer.Option(None, "--control", help="load_unload, start_stop, modulation, modulation_unload, variable_displacement, vsd, centrifugal."),
        fad: str | None = typer.Option(None, "--fad", help="Rated capacity, e.g. '10 m3/min FAD', '350 scfm'."),
        power: str | None = typer.Option(None, "--power-loaded", help="Full-load package power, e.g. '55 kW'."),
        no_load: str | None = typer.Option(None, "--power-unloaded", help="Unloaded (no-load) power, e.g. '15 kW' (default 25 % of full load)."),
        load_pressure: str | None = typer.Option(None, "--load-pressure", help="Cut-in pressure, e.g. '6.5 bar(g)'."),
        unload_pressure: str | None = typer.Option(None, "--unload-pressure", help="Cut-out pressure, e.g. '7.5 bar(g)'."),
        volume: str | None = typer.Option(None, "--receiver-volume", help="Receiver plus pipe volume, e.g. '3 m3' (needed where the machine cycles with a blow-down or run-on timer)."),
        blowdown: str | None = typer.Option(None, "--blowdown-time", help="Sump blow-down time after unloading, e.g. '40 s'."),
        run_on: str | None = typer.Option(None, "--run-on-time", help="Time unloaded before the motor stops, e.g. '10 min' ('inf' = never)."),
        min_flow: str | None = typer.Option(None, "--min-flow", help="Turndown flow (modulating controls, vsd minimum speed, centrifugal surge line)."),
        power_min: str | None = typer.Option(None, "--power-at-min-flow", help="Power at the turndown flow, e.g. '18 kW'."),
        setpoint: str | None = typer.Option(None, "--setpoint", help="vsd: PI pressure setpoint, e.g. '7 bar(g)'."),
        flow: str | None = typer.Option(None, "--flow", help="Answer at this steady demand, e.g. '4 m3/min FAD'."),
        load: str | None = typer.Option(None, "--load", help="Answer at this load fraction of the rated capacity, e.g. '60 %'."),
        at_power: str | None = typer.Option(None, "--power", help="Answer the flow at which the compressor draws this power, e.g. '40 kW'."),
        as_json: bool = typer.Option(False, "--json", help="Print one JSON object (SI units, unit in the key)."),
    ) -> None:
        """Compressor calculator: part-load power at a flow or load fraction, or the flow at a
        power, for each control (the plant simulation's part-load laws); with no --flow,
        --load or --power the part-load table from 0 to 100 %."""
        from airtank.system.calculator import calculate, load_sheet

        spec: dict[str, Any] = load_sheet(sheet) if sheet is not None else {"compressor": {}}
        comp = spec["compressor"]
        for key, val in (("control", control), ("fad", fad), ("power_loaded", power),
                         ("power_unloaded", no_load), ("load_pressure", load_pressure),
                         ("unload_pressure", unload_pressure), ("blowdown_time", blowdown),
                         ("run_on_time", run_on), ("min_flow", min_flow), ("power_at_min_flow", power_min),
                         ("setpoint", setpoint)):
            if val is not None:
                comp[key] = val
        if volume is not None:
            spec["receiver_volume"] = volume
        _require(comp)
        res = calculate(spec, flow=flow, load=load, power=at_power)
        if as_json:
            emit_json(res)
            return
        _print_human(res)


def _require(comp: dict[str, Any]) -> None:
    from airtank.errors import InputError

    for key, opt in (("fad", "--fad"), ("power_loaded", "--power-loaded"),
                     ("load_pressure", "--load-pressure"), ("unload_pressure", "--unload-pressure")):
        if key not in comp and not (key == "fad" and "rated_capacity" in comp) and not (
                key == "power_loaded" and "package_input_power" in comp):
            raise InputError(f"give {opt} (or {key} in the --sheet's [compressor])", param=opt.lstrip("-"))


def _fmt(r: dict[str, Any]) -> str:
    txt = (f"{r['flow_m3_min_FAD']:.4g} m3/min FAD ({r['load_fraction']:.0%}): {r['power_kW']:.4g} kW "
           f"({r['power_fraction']:.0%}), {r['mode']}")
    if r.get("cycle_s"):
        txt += f", cycle {r['cycle_s']:.4g} s"
    return txt


def _print_human(d: dict[str, Any]) -> None:
    rows = [("control", d["control"]),
            ("rated", f"{d['fad_m3_min_FAD']:.4g} m3/min FAD, {d['power_loaded_kW']:.4g} kW loaded, "
                      f"{d['power_unloaded_kW']:.4g} kW unloaded")]
    if d.get("receiver_volume_m3"):
        rows.append(("receiver", f"{d['receiver_volume_m3']:.4g} m3"))
    if "point" in d:
        rows.append(("operating point", _fmt(d["point"])))
        if d["point"].get("specific_power_kW_per_m3_min"):
            rows.append(("specific power", f"{d['point']['specific_power_kW_per_m3_min']:.4g} kW/(m3/min)"))
    for r in d.get("table", []):
        rows.append((f"  {r['load_fraction']:.0%}", _fmt(r)))
    emit_table("airtank compressor", rows)
