"""Entry point of the ``airtank`` command.

Each topic module ``airtank.cli._<topic>`` defines ``register(app)`` and adds its
commands; modules must import only typer at module level (physics is imported inside the
command functions) so that ``airtank --help`` stays fast.

User errors print one line on stderr, ``error: --option: message``, and exit with 2.
"""

from __future__ import annotations

import importlib
import sys
import warnings
from collections.abc import Sequence

import typer

from airtank.errors import AirtankError

_TOPICS = (
    "_engine",  # discharge, charge, both, transfer, flow, convert (issue 2)
    "_calc",  # size, indicators, leak, cylinder, energy, savings (issue 3)
    "_measure",  # fit ... (issue 4)
    "_vehicle",  # vehicle (issue 5)
    "_system",  # system (issue 6)
    "_apps",  # brake, recovery, caes (issue 7)
    "_sweep",  # sweep (issue 8)
    "_cases",  # check, run, report (issue 9)
    "_web",  # serve (issue 9)
    "_examples",  # examples, examples copy (issue 19)
)


def build_app() -> typer.Typer:
    app = typer.Typer(
        name="airtank",
        help="Compressed-air receiver tanks: valve-tank-valve engine, calculators, "
        "measurement analysis, propulsion and system simulation.  Pressures must say "
        "gauge or absolute: '7 bar(g)', '8 bar(a)', '100 psig'.",
        no_args_is_help=True,
        add_completion=False,
        pretty_exceptions_enable=False,
        context_settings={"help_option_names": ["-h", "--help"]},
    )

    @app.callback(invoke_without_command=True)
    def _root(
        ctx: typer.Context,
        version: bool = typer.Option(False, "--version", help="Print the version and exit."),
    ) -> None:
        if version:
            from airtank import __version__

            typer.echo(__version__)
            raise typer.Exit(0)
        if ctx.invoked_subcommand is None:
            typer.echo(ctx.get_help())
            raise typer.Exit(0)

    for name in _TOPICS:
        try:
            mod = importlib.import_module(f"airtank.cli.{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"airtank.cli.{name}":
                continue
            raise
        mod.register(app)
    return app


def one_line(text: str) -> str:
    """An error message as one printable line: control characters a user typed (a CR or a
    newline inside a quoted value) are shown escaped, so the message stays one line."""
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in str(text))


def _option_name(param: str | None) -> str:
    if not param:
        return ""
    return "--" + param.replace("_", "-") + ": "


def _click_kind(exc: BaseException) -> str:
    """Classify click exceptions (real click or typer's vendored copy) by class name."""
    names = {c.__name__ for c in type(exc).__mro__}
    for kind in ("Exit", "Abort", "UsageError", "ClickException"):
        if kind in names:
            return kind
    return ""


def _numeric_warning(w: warnings.WarningMessage) -> bool:
    """A floating-point RuntimeWarning (overflow, invalid value, divide by zero) of NumPy,
    SciPy or airtank's own array code."""
    text = str(w.message)
    return issubclass(w.category, RuntimeWarning) and any(
        k in text for k in ("overflow", "invalid value", "divide by zero", "underflow", "Mean of empty slice",
                            "Degrees of freedom"))


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the exit code (0 ok, 2 user error).

    NumPy/SciPy floating-point warnings never reach stderr: a run that fails says why in
    its one ``error:`` line, and a run that succeeds has passed the engine's checks
    (finite states, mass and energy balances), so the warnings of its trial steps (an
    overflow in a rejected step of the integrator) are noise.  Other warnings are shown.
    """
    with warnings.catch_warnings(record=True) as caught:
        rc = _main(argv)
    for w in caught:
        if not _numeric_warning(w):  # to stderr itself (showwarning may be redirected, e.g. by pytest)
            sys.stderr.write(warnings.formatwarning(w.message, w.category, w.filename, w.lineno))
    return rc


def _main(argv: Sequence[str] | None = None) -> int:
    app = build_app()
    args = list(sys.argv[1:] if argv is None else argv)
    try:
        rv = app(args=args, prog_name="airtank", standalone_mode=False)
    except AirtankError as exc:
        typer.echo(one_line(f"error: {_option_name(exc.param)}{exc.message}"), err=True)
        return 2
    except BrokenPipeError:  # pragma: no cover
        return 0
    except KeyboardInterrupt:
        # Ctrl-C: no traceback; files are written whole (temporary name, then renamed), so
        # what is on disk is complete, and a sweep resumes from its finished chunks
        typer.echo("error: interrupted (Ctrl-C); files already written are complete, a sweep resumes "
                   "where it stopped", err=True)
        return 130
    except Exception as exc:
        kind = _click_kind(exc)
        if kind == "Exit":
            return int(getattr(exc, "exit_code", 0) or 0)
        if kind == "Abort":
            typer.echo("error: aborted", err=True)
            return 130
        if kind in ("UsageError", "ClickException"):
            hint = ""
            ctx = getattr(exc, "ctx", None)
            if ctx is not None:
                hint = f" (see '{ctx.command_path} --help')"
            typer.echo(one_line(f"error: {exc.format_message()}{hint}"), err=True)  # type: ignore[attr-defined]
            return 2
        if isinstance(exc, OSError):
            fn = getattr(exc, "filename", None)
            typer.echo(one_line(f"error: {exc.strerror or exc}" + (f": {fn}" if fn else "")), err=True)
            return 2
        raise
    if isinstance(rv, int):
        return rv
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
