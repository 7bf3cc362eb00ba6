"""CLI of the compressed-air system simulation (issue 6).

``airtank system CASE.toml [--duration T] [--output-step T] [--volumes "1 m3,2 m3"]
[--pressure-reductions "0.25 bar,0.5 bar"] [--scenarios/--no-scenarios] [--json] [--csv FILE] [--plot FILE]``

Runs the plant described in the case file (see ``examples/system-*.toml``) event to
event and prints the audit figures; ``--json`` prints one object with (at least)
``cycles_per_hour``, ``load_factor``, ``energy_kWh``, ``spc_kWh_per_m3``, ``cost``,
``co2_kg``, ``p_min_Pa``, ``time_below_min_s`` and a per-compressor breakdown under
``compressors``.  Physics is imported inside the command.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer

from airtank.cli._common import emit_json, emit_table, progress_bar


def register(app: typer.Typer) -> None:
    @app.command("system")
    def system(
        case: Path = typer.Argument(..., help="TOML case file of the plant (see examples/system-plant.toml)."),
        duration: str | None = typer.Option(None, "--duration", help="Simulated time, e.g. '8 h', '7 d', '365 d' (overrides simulation.duration of the case)."),
        output_step: str | None = typer.Option(None, "--output-step", help="Sampling step of the time series in --csv/--plot, e.g. '10 s' (does not change the figures)."),
        volumes: str | None = typer.Option(None, "--volumes", help="Receiver-upsizing study: comma-separated volumes, e.g. '1 m3,2 m3,4 m3' (overrides study.receiver_volumes)."),
        pressures: str | None = typer.Option(None, "--pressure-reductions", help="Pressure-reduction study: comma-separated reductions of every compressor pressure, e.g. '0.25 bar,0.5 bar' (overrides study.pressure_reductions): air and energy saved against the review's ERR rule (eq. 93)."),
        scenarios: bool = typer.Option(True, "--scenarios/--no-scenarios", help="Compare the case's [[scenario]] tables (base case with overrides: receiver, leaks, pressures, controls, sequencer) side by side: energy, cost, CO2, cycles/h, min pressure, SPC and savings against the base."),
        as_json: bool = typer.Option(False, "--json", help="Print one JSON object (SI units, unit in the key)."),
        csv: Path | None = typer.Option(None, "--csv", help="Write the pressure/compressor time series to this CSV file."),
        plot: Path | None = typer.Option(None, "--plot", help="Write an interactive HTML plot to this file."),
        progress: bool = typer.Option(True, "--progress/--no-progress", help="Show a progress bar on stderr when a run takes more than a second (never with --json or when stderr is not a terminal)."),
    ) -> None:
        """Simulate a compressed-air plant (compressors, controls, receiver, demand, leaks)
        and report cycles, load factor, energy, SPC, cost, CO2 and pressure figures."""
        from dataclasses import replace

        from airtank import units
        from airtank.system import load_case, simulate

        _not_a_plant(case)
        sc = load_case(case)
        if duration is not None:
            sc = replace(sc, duration=units.quantity(duration, "s", "duration", positive=True))
        if output_step is not None:
            sc = replace(sc, output_step=units.quantity(output_step, "s", "output_step", positive=True))
        _bounded(sc, "duration" if duration is not None else "simulation.duration",
                 writes=csv is not None or plot is not None)
        if csv is None and plot is None and output_step is None:
            # no time series is written: sample coarsely (the figures do not depend on it; a year
            # at the case's 10 s step would hold 3e6 samples, ~1 GB)
            sc = replace(sc, output_step=max(sc.output_step or 0.0, sc.duration / 2000.0, 1.0))
        vols: list[float] | None = None
        if volumes is not None:
            vols = [units.quantity(v.strip(), "m^3", "volumes", positive=True)
                    for v in volumes.split(",") if v.strip()]
        if pressures is not None:
            sc = replace(sc, study_pressures=[
                units.pressure_difference(v.strip(), "pressure-reductions", what="pressure-reductions",
                                          positive=False)
                for v in pressures.split(",") if v.strip()])
        if vols is not None:
            sc = replace(sc, study_volumes=vols)
        if not scenarios:
            sc = replace(sc, scenarios=[])
        with progress_bar(progress, "simulating", as_json=as_json) as bar:
            res = simulate(sc, progress=bar)
        if csv is not None:
            _write_output(res.to_csv, csv, "csv")
        if plot is not None:
            _write_output(res.plot, plot, "plot")
        if as_json:
            emit_json(res.to_dict())
            return
        _print_human(res.to_dict())


#: longest plant simulation [s]: ten years (a plant's year repeats; a longer run only
#: takes hours, and the figures are yearly anyway)
MAX_DURATION_S = 3660 * 86400.0
#: most samples of a written time series (CSV/plot): 10⁷ rows are ~1 GB of CSV
MAX_SAMPLES = 10_000_000


def _not_a_plant(case: Any) -> None:
    """Refuse a case of another kind with the command that runs it (the plant reader would
    report its first key as unknown)."""
    import tomllib
    from pathlib import Path

    from airtank.errors import InputError

    try:
        data = tomllib.loads(Path(case).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return  # the plant reader says what is wrong with the file
    kind = data.get("kind")
    if isinstance(kind, str) and kind != "system":
        cmd = {"vehicle": f"airtank vehicle {case}", "sweep": f"airtank sweep {case} --out FILE.parquet",
               "brake": f"airtank brake --case {case}", "recovery": f"airtank recovery --case {case}",
               "caes": f"airtank caes --case {case}"}.get(kind, f"airtank run {case} --out DIR")
        raise InputError(f"{case} is a {kind} case, not a plant (kind = \"system\"): run it with {cmd}",
                         param=None)


def _bounded(sc: Any, where: str, *, writes: bool) -> None:
    """Refuse, before running, a plant run longer than :data:`MAX_DURATION_S` or a written
    time series of more than :data:`MAX_SAMPLES` samples."""
    from airtank.errors import InputError

    if sc.duration > MAX_DURATION_S:
        raise InputError(f"{where} = {sc.duration / 86400:.6g} d is longer than the limit of "
                         f"{MAX_DURATION_S / 86400:.0f} d (ten years): a plant's year repeats, so simulate "
                         "a year (--duration '365 d') and scale the yearly figures",
                         param="duration" if where == "duration" else None)
    step = sc.output_step or 0.0
    if writes and step > 0 and sc.duration / step > MAX_SAMPLES:
        raise InputError(f"the time series would hold {sc.duration / step:.3g} samples (duration "
                         f"{sc.duration:.6g} s / output step {step:.6g} s), more than {MAX_SAMPLES:,}: give a "
                         "coarser --output-step or a shorter --duration", param="output_step")


def _write_output(write: Any, path: Any, param: str) -> None:
    """Run ``write(path)``; an unwritable path is a user error naming the option."""
    try:
        write(path)
    except OSError as exc:
        from airtank.errors import InputError

        raise InputError(f"cannot write {str(path)!r}: {exc.strerror or exc}; give a file in an existing, "
                         "writable directory", param=param) from None


def _print_human(d: dict[str, Any]) -> None:
    from airtank.units import format_pressure

    cur = d["currency"]
    rows = [
        ("duration", f"{d['duration_s'] / 3600:.4g} h"),
        ("receiver", f"{d['receiver_volume_m3']:.4g} m3 (isothermal)"),
        ("cycles per hour", f"{d['cycles_per_hour']:.3g}"),
        ("load factor", f"{d['load_factor']:.1%}"),
        ("energy", f"{d['energy_kWh']:.5g} kWh"),
        ("SPC", f"{d['spc_kWh_per_m3']:.4g} kWh/m3 FAD"),
        ("cost", f"{d['cost']:.5g} {cur}"),
        ("CO2", f"{d['co2_kg']:.5g} kg"),
        ("p min (receiver)", format_pressure(d["p_min_Pa"], gauge=True)),
        *([("p min (secondary receiver)", format_pressure(d["secondary"]["p_min_Pa"], gauge=True))]
          if "secondary" in d else []),
        *([("p min (end use)", format_pressure(d["p_enduse_min_Pa"], gauge=True))]
          if d.get("p_enduse_min_Pa") is not None else []),
        ("time below min (end use)", f"{d['time_below_min_s']:.4g} s below "
                                     + format_pressure(d["min_pressure_Pa"], gauge=True)
         if d.get("min_pressure_Pa") is not None else f"{d['time_below_min_s']:.4g} s"),
        ("leaks", f"{d['leak_fraction']:.1%} of the air used"),
    ]
    if "treatment" in d:
        tr = d["treatment"]
        rows.append(("treatment", f"purge {tr['purge_m3']:.4g} m3 FAD, electric {tr['electric_energy_kWh']:.4g} kWh, "
                                  f"pressure drop {tr['pressure_drop_energy_kWh']:.4g} kWh "
                                  f"(plant total {d['plant_energy_kWh']:.5g} kWh)"))
    for c in d["compressors"]:
        rows.append((f"  {c['name']} ({c['control']})",
                     f"{c['cycles_per_hour']:.3g} cycles/h, load {c['load_factor']:.1%}, "
                     f"{c['energy_kWh']:.5g} kWh"))
    for v in d.get("volume_study", []):
        rows.append((f"  V = {v['receiver_volume_m3']:.4g} m3",
                     f"{v['cycles_per_hour']:.3g} cycles/h ({v['cycles_per_hour_change']:+.0%}), "
                     f"{v['energy_kWh']:.5g} kWh ({v['energy_kWh_change']:+.1%})"))
    for v in d.get("pressure_study", []):
        rows.append((f"  p - {v['pressure_reduction_Pa'] / 1e5:.3g} bar",
                     f"{v['energy_kWh']:.5g} kWh, saves {v['energy_saved_fraction']:.1%} "
                     f"(ERR rule eq. 93: {v['err_rule_fraction']:.1%}), air {v['air_saved_m3']:.4g} m3 FAD"))
    emit_table("airtank system", rows)
    if d.get("scenarios"):
        _print_scenarios(d["scenarios"], cur)
    for w in d["warnings"]:
        typer.echo(f"warning: {w}", err=True)
    for sc in d.get("scenarios", [])[1:]:
        for w in sc["warnings"]:
            typer.echo(f"warning: scenario {sc['name']!r}: {w}", err=True)


def _print_scenarios(rows: list[dict[str, Any]], cur: str) -> None:
    """The ``[[scenario]]`` comparison as one table (a column per figure)."""
    from rich.console import Console
    from rich.table import Table

    from airtank.units import format_pressure

    t = Table(title="scenarios (savings against the base)")
    for col in ("scenario", "energy kWh", "saved", f"cost {cur}", "CO2 kg", "cycles/h",
                "p min (receiver)", "SPC kWh/m3", "time below min"):
        t.add_column(col, justify="left" if col == "scenario" else "right")
    for r in rows:
        t.add_row(r["name"], f"{r['energy_kWh']:.5g}", f"{r['energy_saved_fraction']:+.1%}",
                  f"{r['cost']:.5g}", f"{r['co2_kg']:.5g}",
                  f"{r['cycles_per_hour']:.3g}", format_pressure(r["p_min_Pa"], gauge=True),
                  f"{r['spc_kWh_per_m3']:.4g}", f"{r['time_below_min_s']:.4g} s")
    Console(width=max(Console().width, 120)).print(t)
