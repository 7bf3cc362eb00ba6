"""CLI of the engineering calculators (issue 3).

Commands: ``size general|dedicated|metered|bridging|cycle|loadunload|usable``,
``indicators``, ``savings``, ``leak decay|timing|two-interval|orifice|bag|cost``,
``cylinder``, ``energy stored|usable|density``.

Options are quantities with units (``--volume "500 gal"``, ``--flow "100 scfm"``,
``--p-start "7 bar(g)"``).  Free-air volumes and flows must name their reference state
(``Nm3``, ``scfm``, ``L/min ANR``, ``m3/min FAD``); results are reported as free air at
``--p-atm`` and ``--temperature`` (keys ``free_air_m3``, ``q_free_m3_s``, with the state
in ``free_air_reference``).  ``--json`` prints SI; ``--units imperial`` only changes the
human-readable table.

The commands are made from :data:`airtank.cases.calculators.CALCULATORS` (options, help,
table rows); each runs its function of :mod:`airtank.calc.solve`, imported when it runs.
"""

from __future__ import annotations

import inspect
from typing import Any

import typer

from airtank.cli._common import emit_json, emit_table

_JSON = typer.Option(False, "--json", help="Print one JSON object (SI units, unit in the key).")
_UNITS = typer.Option("si", "--units", help="Human output in 'si' or 'imperial' units (JSON stays SI).")


def _check_units(units: str) -> None:
    if units not in ("si", "imperial"):
        from airtank.errors import InputError

        raise InputError(f"{units!r} is not one of si, imperial", param="units")


def _show(calc: Any, data: dict[str, Any], as_json: bool, units: str) -> None:
    if calc.units_with_json or not as_json:
        _check_units(units)
    if as_json:
        emit_json(data)
        return
    from airtank.report.text import calculator_rows

    emit_table(calc.title, calculator_rows(calc, data, units))


def _command(calc: Any) -> Any:
    """A typer command of ``calc``: its options, then ``--units`` and ``--json``."""

    def command(**options: Any) -> None:
        units, as_json = options.pop("units"), options.pop("as_json")
        _show(calc, calc.run(**options), as_json, units)

    kw = inspect.Parameter.KEYWORD_ONLY
    params = [inspect.Parameter(o.name, kw, annotation=o.annotation,
                                default=typer.Option(o.default, o.cli_flag, help=o.help)) for o in calc.options]
    params += [inspect.Parameter("units", kw, annotation=str, default=_UNITS),
               inspect.Parameter("as_json", kw, annotation=bool, default=_JSON)]
    command.__signature__ = inspect.Signature(params)  # type: ignore[attr-defined]
    command.__doc__ = calc.help
    command.__name__ = calc.function
    return command


def register(app: typer.Typer) -> None:
    from airtank.cases.calculators import CALCULATORS, GROUPS

    groups = {}
    for name, help_text in GROUPS.items():
        groups[name] = typer.Typer(help=help_text, no_args_is_help=True)
        app.add_typer(groups[name], name=name)
    for calc in CALCULATORS:
        (groups[calc.group] if calc.group else app).command(calc.command)(_command(calc))
