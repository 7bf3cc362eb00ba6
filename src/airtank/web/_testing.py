"""Helpers to drive the web app in a real browser (the browser tests and
``docs/screenshots/take.py`` share them): start the app with uvicorn in a thread on a
free port, and launch Debian's headless Chromium through Playwright.
"""

from __future__ import annotations

import contextlib
import os
import socket
import threading
import time
from collections.abc import Iterator
from typing import Any

from airtank._extras import require

__all__ = ["CHROMIUM", "CHROMIUM_ARGS", "chromium", "free_port", "serve"]

CHROMIUM = os.environ.get("AIRTANK_CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run"]


class _URL(str):
    """The base URL of a served app; ``.app`` is the app (its ``state.pool``, ``state.runs``)."""

    app: Any = None


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@contextlib.contextmanager
def serve(host: str = "127.0.0.1", port: int | None = None, **app_options: Any) -> Iterator[str]:
    """Run the app with uvicorn in a daemon thread; yields its base URL (``app_options``: of
    :func:`~airtank.web.app.create_app`, e.g. ``workers``, ``timeout_s``)."""
    uvicorn = require("uvicorn", extra="web", what="the web app")

    from .app import create_app

    port = port or free_port()
    app = create_app(port=port, **app_options)
    server = uvicorn.Server(uvicorn.Config(app, host=host, port=port, log_level="warning",
                                           lifespan="off"))
    th = threading.Thread(target=server.run, daemon=True)
    th.start()
    t0 = time.monotonic()
    while not server.started:
        if time.monotonic() - t0 > 20 or not th.is_alive():
            raise RuntimeError("the airtank web app did not start")
        time.sleep(0.05)
    try:
        url = _URL(f"http://{host}:{port}")
        url.app = app
        yield url
    finally:
        server.should_exit = True
        th.join(10)
        app.state.pool.close()


@contextlib.contextmanager
def chromium() -> Iterator[Any]:
    """A Playwright Chromium browser (Debian's binary, headless)."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS, headless=True)
        try:
            yield browser
        finally:
            browser.close()
