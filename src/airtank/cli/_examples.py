"""CLI of the built-in examples (issue 19): ``airtank examples`` lists the example cases, one
line each; ``airtank examples copy DIR [NAME...]`` writes them with their side files."""

from __future__ import annotations

from pathlib import Path

import typer

_JSON = typer.Option(False, "--json", help="Print one JSON object instead of the list.")


def register(app: typer.Typer) -> None:
    ex = typer.Typer(help="The built-in example cases: list them, copy them to a directory.",
                     no_args_is_help=False, invoke_without_command=True)

    @ex.callback(invoke_without_command=True)
    def examples(ctx: typer.Context, json_: bool = _JSON) -> None:
        """List the example cases that come with airtank (name, kind, title, side files).

        Run one after copying: airtank examples copy ex && airtank run ex/demo.toml --out out
        """
        if ctx.invoked_subcommand is not None:
            return
        from airtank.cases.examples import examples_dir, list_examples
        from airtank.cli._common import emit_json

        items = list_examples()
        if json_:
            emit_json({"dir": str(examples_dir()) if examples_dir() else None,
                       "examples": [{"name": e.name, "kind": e.kind, "title": e.title,
                                     "side_files": list(e.side_files)} for e in items]})
            return
        if not items:
            typer.echo("no example cases in this installation", err=True)
            raise typer.Exit(1)
        for e in items:
            typer.echo(e.line())

    @ex.command("copy")
    def copy(
        dir: str = typer.Argument(..., help="Directory to write into (created if missing)."),
        names: list[str] = typer.Argument(None, help="Example file names (default: all, with logs/)."),
        overwrite: bool = typer.Option(False, "--overwrite", help="Replace files that exist."),
        json_: bool = _JSON,
    ) -> None:
        """Copy the example cases with their side files (CSV logs, demand series) into DIR.

        Example: airtank examples copy ex && airtank run ex/demo.toml --out out
        """
        from airtank.cases.examples import copy_examples
        from airtank.cli._common import emit_json

        written = copy_examples(dir, names or None, overwrite=overwrite)
        if json_:
            emit_json({"dir": dir, "files": [str(p) for p in written]})
            return
        n_cases = sum(1 for p in written if p.suffix == ".toml" and p.parent == Path(dir))
        hint = f"; try: airtank run {Path(dir) / 'demo.toml'} --out out" if Path(dir, "demo.toml") in written else ""
        typer.echo(f"wrote {len(written)} files ({n_cases} cases) to {dir}{hint}")

    app.add_typer(ex, name="examples")
