"""CLI of the local web app (issue 9): ``airtank serve [--host 127.0.0.1] [--port 8000]``."""

from __future__ import annotations

import typer


def register(app: typer.Typer) -> None:
    @app.command("serve")
    def serve(
        host: str = typer.Option("127.0.0.1", "--host", help="Address to bind; the default serves this "
                                 "machine only (use 0.0.0.0 to serve the network)."),
        port: int = typer.Option(8000, "--port", min=0, max=65535, help="TCP port (0: any free port)."),
    ) -> None:
        """Start the local web app (form, plot, downloads, JSON API) in your browser.

        Pages: a form for discharge, charge, charge-discharge and transfer with live validation,
        the plot, the numbers and JSON/CSV/report downloads, loading and saving TOML case files
        (/); the calculators (sizing, indicators, leaks, cylinders, energy, savings: /calc);
        vehicle, system, brake, recovery, CAES and sweep cases as forms (/workflow/KIND); upload a
        tank log and fit C, b (/fit); run a case file of any kind and read its report (/case).  The JSON API is under /api/ (OpenAPI at /openapi.json, docs at /docs).  It binds to this
        machine only unless --host says otherwise.  Example: airtank serve --port 8000, then
        open http://127.0.0.1:8000/
        """
        import uvicorn

        from airtank.web.app import create_app

        typer.echo(f"airtank web app on http://{host}:{port}/  (Ctrl-C to stop)")
        uvicorn.run(create_app(), host=host, port=port, log_level="warning")
