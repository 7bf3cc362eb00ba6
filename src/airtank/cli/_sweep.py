"""CLI of design-space sweeps: ``airtank sweep CASE.toml --vary ... --out FILE``."""

from __future__ import annotations

from typing import Any

import typer

from ._common import emit_json, emit_table, stderr_is_terminal

_VARY = ("Grid axis NAME=START..STOP:N[:log] or NAME=A,B,C, e.g. 'volume=10..1000 L:20:log', "
         "'p0=5..10 bar(g):6', 'outlet.C=1..3 dm3/(s*bar):5', 'thermal=isothermal,adiabatic'. Repeat for a grid.")
_DIST = ("Sampled parameter NAME=KIND(A, B) [UNIT]: normal(mu, sigma), uniform(lo, hi), loguniform(lo, hi), "
         "triangular(lo, mode, hi), lognormal(median, s); e.g. 'outlet.b=normal(0.45, 0.02)'.")


def register(app: typer.Typer) -> None:
    @app.command("sweep")
    def sweep_cmd(
        case: str = typer.Argument(..., help="Case file (TOML): scenario = 'discharge' | 'charge' | 'both' | "
                                   "'transfer' and the engine's parameters, e.g. p0 = '10 bar(g)'."),
        vary: list[str] = typer.Option(None, "--vary", help=_VARY),
        sample: str = typer.Option(None, "--sample", help="monte-carlo:N or lhs:N draws of the --dist parameters."),
        dist: list[str] = typer.Option(None, "--dist", help=_DIST),
        seed: int = typer.Option(None, "--seed", help="Random seed of the sampling (default 0 or the case's)."),
        out: str = typer.Option(..., "--out", help="Result table: FILE.parquet (a directory dataset) or FILE.csv."),
        chunk: int = typer.Option(None, "--chunk", help="Cases per chunk (the unit of resumption)."),
        workers: int = typer.Option(1, "--workers", help="Local worker processes (with --scheduler local: "
                                    "the Dask LocalCluster's)."),
        scheduler: str = typer.Option(None, "--scheduler", help="Dask scheduler: dask://HOST:PORT, "
                                      "tcp://HOST:PORT, or 'local' for a LocalCluster."),
        overwrite: bool = typer.Option(False, "--overwrite", help="Discard an existing output instead of resuming."),
        progress: bool = typer.Option(None, "--progress/--no-progress", help="Progress bar on stderr "
                                      "(default: when stderr is a terminal, and not with --json)."),
        chart: str = typer.Option(None, "--chart", help="Write a chart (HTML): a contour of the output over the "
                                  "first two numeric axes, a line for one, a histogram for samples."),
        output: str = typer.Option("time_s", "--output", help="Output charted: time_s, T_end_K, m_end_kg, ..."),
        max_cases: int = typer.Option(None, "--max-cases", help="Most cases the sweep may have (default "
                                      "10,000,000, checked with the estimated output size before anything "
                                      "runs); beyond a machine, use Dask (--scheduler)."),
        json_: bool = typer.Option(False, "--json", help="Print the summary as one JSON object."),
    ) -> None:
        """Sweep a case over a grid and/or samples; resumable, local or on Dask."""
        from airtank.sweep import build_sweep, load_case, run_sweep

        sw = build_sweep(_load(case, load_case), vary or None, sample, dist or None, seed)
        show = (stderr_is_terminal() if progress is None else progress) and not json_  # never with --json
        summary = run_sweep(sw, out, chunk=chunk, workers=workers, scheduler=scheduler, progress=show,
                            overwrite=overwrite, max_cases=max_cases)
        if chart:
            from airtank.sweep.chart import write_chart

            summary["chart"] = write_chart(sw, out, chart, output)
        if json_:
            emit_json(summary)
            return
        _table(summary)


def _load(case: str, load_case: Any) -> Any:
    """``load_case(case)``; an unknown key is reported at its line (``file:line: ...``)."""
    from airtank.errors import InputError

    try:
        return load_case(case)
    except InputError as exc:
        if exc.param in (None, "case"):
            raise
        from pathlib import Path

        from airtank.cases import parse_key
        from airtank.cases._toml import locate

        line = locate(Path(case).read_text(encoding="utf-8"), parse_key(exc.param))
        msg = exc.message
        if line and msg.startswith(f"{case}: "):
            msg = f"{case}:{line}: " + msg[len(case) + 2:]
        raise InputError(msg, param=None) from None


def _table(s: dict[str, Any]) -> None:
    c = s["counts"]
    t = s["timing"]
    rows = [
        ("cases", f"{s['sweep']['n_cases']:,}" + ("" if s["complete"] else f" ({c.get('done', 0):,} done)")),
        ("chunks", f"{s['chunks']['done']}/{s['chunks']['total']} done, up to {s['chunks']['size']:,} cases each "
                   f"({s['chunks']['skipped']} resumed, {s['chunks']['computed']} computed)"),
        ("backend", s["backend"]),
        ("throughput", f"{t['cases_per_s']:,.0f} cases/s ({t['cases_computed']:,} in {t['compute_write_s']:.3g} s)"),
        ("output", s["out"]),
    ]
    if s["complete"]:
        rows.insert(1, ("ok / failed", f"{c['ok']:,} / {c['failed']:,}  (closed form {c['closed_form']:,}, "
                                       f"engine {c['engine']:,})"))
        for name, st in s.get("outputs", {}).items():
            rows.append((name, f"min {st['min']:.5g}  p50 {st['p50']:.5g}  max {st['max']:.5g}"))
        if "first_error" in s:
            rows.append(("first error", f"case {s['first_error']['case']}: {s['first_error']['error']}"))
    if "chart" in s:
        rows.append(("chart", s["chart"]["path"]))
    emit_table("airtank sweep", rows)
