"""CLI of the local web app (issue 9, hardened in issue 15): ``airtank serve [--host 127.0.0.1]
[--port 8000] [--workers N] [--timeout S] [--open]``."""

from __future__ import annotations

import typer

#: the help of ``airtank serve``: one paragraph a line (the limits are those of airtank.web.app,
#: checked by tests/test_web_workers.py, written out here so that --help imports no FastAPI)
HELP = "\n\n".join([
    "Start the local web app (form, plot, downloads, JSON API). It does not open a browser unless --open "
    "says so: open the address it prints.",
    "Pages: the engine scenarios with live validation, plot, numbers, downloads and TOML case files (/); "
    "the calculators (/calc); vehicle, system, brake, recovery, CAES and sweep cases as forms "
    "(/workflow/KIND); fit C, b from an uploaded tank log (/fit); run a case file of any kind with the side "
    "files it names (/case). The JSON API is under /api/ (OpenAPI at /openapi.json, docs at /docs, served "
    "from the package: they work offline).",
    "Safety: it binds to this machine unless --host says otherwise and answers only requests whose Host is "
    "localhost or an IP address, with the port served; it opens no file named by a request (side files "
    "come with the request); posts need JSON or the page's token, so another web site cannot drive it.",
    "Limits: request bodies 256 kB (log uploads and case files with their side files 4 MB); runs and fits "
    "in --workers processes, each stopped after --timeout seconds (504); at most 8 runs wait for a worker "
    "(more: 429) and a run waits at most 30 s (then 503); sweeps up to 5000 cases, system runs up to 400 "
    "days or 2 million samples; the last 32 runs are kept for download, at most 256 MB compressed together "
    "and 32 MB each (past that a run keeps its results JSON only).",
    "Example: airtank serve --port 8000 --open",
])


def register(app: typer.Typer) -> None:
    @app.command("serve", help=HELP)
    def serve(
        host: str = typer.Option("127.0.0.1", "--host", help="Address to bind; the default serves this "
                                 "machine only (use 0.0.0.0 to serve the network: the app has no login)."),
        port: int = typer.Option(8000, "--port", min=0, max=65535, help="TCP port (0: any free port)."),
        workers: int = typer.Option(0, "--workers", min=0, max=32,
                                    help="Worker processes for runs and fits (0: 1 on a one-core machine, else 2)."),
        timeout: float = typer.Option(60.0, "--timeout", min=1.0, max=3600.0,
                                      help="Time limit of a run or fit [s]; past it the worker is killed and "
                                           "the request gets 504."),
        open_browser: bool = typer.Option(False, "--open", help="Open the app in the default web browser."),
    ) -> None:
        import threading
        import webbrowser

        from airtank._extras import require

        uvicorn = require("uvicorn", extra="web", what="airtank serve")
        from airtank.web.app import create_app

        url = f"http://{'127.0.0.1' if host in ('0.0.0.0', '::') else host}:{port}/"
        typer.echo(f"airtank web app on {url}  (Ctrl-C to stop)")
        if open_browser and port:
            threading.Timer(1.0, webbrowser.open, args=(url,)).start()
        uvicorn.run(create_app(port=port or None, workers=workers or None, timeout_s=timeout, token_required=True),
                    host=host, port=port,
                    log_level="warning")
