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
from typing import Any

import typer

from airtank.errors import AirtankError

_TOPICS = (
    "_engine",  # discharge, charge, both, transfer, flow, convert (issue 2)
    "_calc",  # size, indicators, leak, cylinder, energy, savings (issue 3)
    "_measure",  # fit ... (issue 4)
    "_vehicle",  # vehicle (issue 5)
    "_system",  # system (issue 6)
    "_compressor",  # compressor calculator (issue 17)
    "_audit",  # audit (issue 17 item 8)
    "_apps",  # brake, recovery, caes (issue 7)
    "_sweep",  # sweep (issue 8)
    "_cases",  # check, run, report (issue 9)
    "_web",  # serve (issue 9)
    "_examples",  # examples, examples copy (issue 19)
)

#: command (or command group) -> the topic module that registers it.  ``airtank CMD ...``
#: imports only CMD's topic (issue 13: a fast start); a command missing here still works
#: (every topic is imported to find it), and ``tests/test_cold_start.py`` asks for its line.
_COMMANDS: dict[str, str] = {
    "discharge": "_engine", "charge": "_engine", "both": "_engine", "transfer": "_engine",
    "flow": "_engine", "convert": "_engine",
    "indicators": "_calc", "savings": "_calc", "cylinder": "_calc", "size": "_calc", "leak": "_calc",
    "energy": "_calc", "mass-balance": "_calc", "air-power": "_calc", "inlet-savings": "_calc",
    "humidity": "_calc",
    "fit": "_measure",
    "vehicle": "_vehicle",
    "system": "_system",
    "audit": "_audit",
    "compressor": "_compressor",
    "brake": "_apps", "recovery": "_apps", "caes": "_apps",
    "sweep": "_sweep",
    "check": "_cases", "run": "_cases", "cli-reference": "_cases",
    "serve": "_web",
    "examples": "_examples",
}


def _plain_coercion() -> None:
    """Read plain ``str`` options (and ``bool`` flags) without pydantic.

    typer >= 0.2x coerces every parameter value through a pydantic ``TypeAdapter``: the
    first option of a command costs 0.1-0.2 s of CPU to import pydantic and build the
    adapters (issue 13: ``airtank CMD --help`` <= 0.25 s).  Almost every airtank option is a
    ``str`` that the units layer reads; for those a value that is already a ``str`` (as
    every command-line value is) is returned unchanged, which is what the adapter does, and
    any other value (and every other annotation) goes to typer's own coercion.  With a typer
    that has no such internals this does nothing.
    """
    try:
        from typer import _coercion, core

        base = _coercion.RuntimeParam
        typer_build = core.build_runtime_param
    except (ImportError, AttributeError):  # pragma: no cover - another typer
        return
    if getattr(typer_build, "airtank_plain", False):
        return
    simple = {str: str, bool: bool}

    class _Plain(base):  # type: ignore[misc, valid-type]
        def _coerce_value(self, value: Any, param: Any, ctx: Any) -> Any:
            if type(value) is simple[self.annotation]:
                return value
            return typer_build(_coercion.resolve_type_descriptor(self.annotation, self.parameter_info)) \
                ._coerce_value(value, param=param, ctx=ctx)

    def build(descriptor: Any) -> Any:
        info = descriptor.parameter_info
        if (descriptor.annotation in simple and descriptor.file_annotation is None
                and getattr(info, "parser", None) is None and not descriptor.is_choice):
            return _Plain(parameter_info=info, annotation=descriptor.annotation)
        return typer_build(descriptor)

    build.airtank_plain = True  # type: ignore[attr-defined]
    core.build_runtime_param = build


def _command_of(args: Sequence[str]) -> str | None:
    """The command a command line names (its first word that is not an option), or None."""
    for a in args:
        if a == "--":
            return None
        if not a.startswith("-"):
            return a
    return None


def build_app(command: str | None = None) -> typer.Typer:
    """The ``airtank`` app with every command, or (``command`` given and known in
    :data:`_COMMANDS`) with just that command's topic, which is all a run or its ``--help``
    needs."""
    app = typer.Typer(
        name="airtank",
        help="Compressed-air receiver tanks: valve-tank-valve engine, calculators, "
        "measurement analysis, propulsion and system simulation.  Pressures must say "
        "gauge or absolute: '7 bar(g)', '8 bar(a)', '100 psig'.",
        no_args_is_help=True,
        add_completion=False,
        pretty_exceptions_enable=False,
        rich_markup_mode=None,  # plain help: rich's panels cost 0.1-0.25 s of CPU (issue 13)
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

    topic = _COMMANDS.get(command or "")
    for name in _TOPICS if topic is None or topic not in _TOPICS else (topic,):
        try:
            mod = importlib.import_module(f"airtank.cli.{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"airtank.cli.{name}":
                continue
            raise
        mod.register(app)
    _short_helps(app)
    return app


def _short_help(text: str | None, limit: int = 60) -> str | None:
    """The first paragraph of a help text, cut at a word before ``limit`` characters (click
    would cut it at the first full stop, "... (review eq.")."""
    if not text:
        return None
    first = " ".join(text.strip().split("\n\n")[0].split())
    if len(first) <= limit:
        return first
    return first[:limit - 1].rsplit(" ", 1)[0].rstrip(" ,;:(.") + "…"


def _short_helps(app: typer.Typer) -> None:
    """Give every command and group of the root listing its short help (``airtank --help``)."""
    for c in app.registered_commands:
        if c.short_help is None:
            c.short_help = _short_help(c.help or (c.callback.__doc__ if c.callback else None))
    for g in app.registered_groups:  # (typer's unset values are DefaultPlaceholder objects)
        inst = g.typer_instance
        if not isinstance(g.short_help, str) and inst is not None and not isinstance(inst.info.short_help, str):
            text = g.help if isinstance(g.help, str) else inst.info.help
            if isinstance(text, str):
                g.short_help = _short_help(text)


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
    args = list(sys.argv[1:] if argv is None else argv)
    _plain_coercion()
    app = build_app(_command_of(args))
    from airtank.units import noting

    try:
        with noting():  # the reference states of free-air units, for the assumptions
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
