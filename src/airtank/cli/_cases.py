"""CLI of the case files (issue 9): ``airtank check CASE`` and ``airtank run CASE --out DIR``."""

from __future__ import annotations

from typing import Any

import typer

from airtank.cli._common import emit_json, progress_bar

_JSON = typer.Option(False, "--json", help="Print one JSON object instead of the human summary.")


def _fail(exc: Any) -> None:
    """A case error: one line on stderr (``error: file:line: key: message``), exit 2."""
    from airtank.cli.main import one_line

    typer.echo(one_line(f"error: {exc.message}"), err=True)
    raise typer.Exit(2)


def _load(path: str) -> Any:
    from airtank.cases import load_case
    from airtank.errors import AirtankError

    try:
        return load_case(path)
    except AirtankError as exc:
        _fail(exc)


def _show_args(args: dict[str, Any]) -> str:
    return ", ".join(f"{k}={v}" for k, v in args.items() if k != "points")


def register(app: typer.Typer) -> None:
    @app.command("check")
    def check(
        case: str = typer.Argument(..., help="TOML case file, e.g. examples/demo.toml."),
        json_: bool = _JSON,
    ) -> None:
        """Validate a case file: print what would run and the defaults it would fill in.

        Every quantity is checked (units, gauge/absolute, component SPECs) without running;
        errors name the file, line and key.  Example: airtank check examples/demo.toml
        """
        c = _load(case)
        d = c.describe()
        if json_:
            emit_json({"valid": True, **d})
            return
        from rich.console import Console

        con = Console(highlight=False, markup=False, soft_wrap=True)
        con.print(f"{case}: valid {d['kind']} case" + (f" — {d['title']}" if d["title"] else ""))
        for i, st in enumerate(d.get("steps", []), start=1):
            con.print(f"  {i}. {st['name']}: {st['function']}({_show_args(st['arguments'])})", soft_wrap=True)
            for a in st["defaults"]:
                con.print(f"       default: {a}")
        for k, v in d.items():
            if k not in ("kind", "title", "source", "assumptions", "steps"):
                con.print(f"  {k}: {v}", soft_wrap=True)
        for a in d["assumptions"]:
            con.print(f"  assumption: {a}", soft_wrap=True)
        con.print(f"run it with: airtank run {case} --out DIR")

    @app.command("run")
    def run(
        case: str = typer.Argument(..., help="TOML case file, e.g. examples/demo.toml."),
        out: str = typer.Option(..., "--out", "-o", help="Output directory (created): report.html, "
                                "results.json, series.csv."),
        json_: bool = _JSON,
        no_report: bool = typer.Option(False, "--no-report", help="Write results.json and series.csv only."),
        pdf: bool = typer.Option(False, "--pdf", help="Also write report.pdf (A4, static plots), printed by "
                                 "a headless Chromium through Playwright (pip install playwright; apt-get "
                                 "install chromium)."),
    ) -> None:
        """Run a case file and write the HTML report, results.json and series.csv.

        DIR/report.html is self-contained (plotly.js inlined: it opens offline) and states
        the inputs, the defaults filled in, the model and gas backend, the results, plots,
        phases and the energy balance.  Example: airtank run examples/demo.toml --out demo-out
        """
        from pathlib import Path

        from airtank.cases import run_case
        from airtank.errors import AirtankError

        c = _load(case)
        try:
            with progress_bar(True, "running the case", as_json=json_) as bar:
                res = run_case(c, progress=bar)
            if no_report and pdf:
                raise AirtankError("--pdf prints the report: it cannot be combined with --no-report", param="pdf")
            if no_report:
                from airtank.report import results_json, series_csv

                d = Path(out)
                if d.exists() and not d.is_dir():
                    raise AirtankError(f"--out {out!r} exists and is not a directory", param="out")
                d.mkdir(parents=True, exist_ok=True)
                (d / "results.json").write_text(results_json(res), encoding="utf-8")
                text = series_csv(res)
                paths = {"results": d / "results.json"}
                if text is not None:
                    (d / "series.csv").write_text(text, encoding="utf-8")
                    paths["series"] = d / "series.csv"
            else:
                from airtank.report import write_report

                paths = write_report(res, out)
                if pdf:
                    from airtank.report.pdf import html_to_pdf

                    paths["pdf"] = html_to_pdf(paths["report"], Path(out) / "report.pdf")
        except AirtankError as exc:
            _fail(exc)
        if json_:
            emit_json({"files": {k: str(v) for k, v in paths.items()}, **res.to_dict(series=False)})
            return
        summary = res.to_dict(series=False)["result"]
        if "steps" in summary:
            for st in summary["steps"]:
                fin = st["final"]
                typer.echo(f"{st['name']}: {st['time_s']:.5g} s, p = {fin['p_Pa'] / 1e5:.5g} bar(a), "
                           f"T = {fin['T_K'] - 273.15:.4g} degC ({st['gas']['backend']}, {st['thermal']})")
        for k, v in paths.items():
            typer.echo(f"wrote {k}: {v}")

    @app.command("cli-reference", hidden=True)
    def cli_reference(
        out: str = typer.Option("docs/cli.md", "--out", help="Markdown file to write."),
        no_run: bool = typer.Option(False, "--no-run", help="Do not run the examples."),
    ) -> None:
        """Write the CLI reference (docs/cli.md) from this app, running every example."""
        from pathlib import Path

        from airtank.cli.clidoc import generate

        text, problems = generate(Path(out).resolve().parent.parent, run_examples=not no_run)
        Path(out).write_text(text, encoding="utf-8")
        typer.echo(f"wrote {out}")
        for p in problems:
            typer.echo(f"warning: {p}", err=True)
        if problems:
            raise typer.Exit(1)
