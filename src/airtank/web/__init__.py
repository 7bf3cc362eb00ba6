"""The local web app of airtank (``airtank serve``): see :mod:`airtank.web.app`."""

from __future__ import annotations

from airtank._extras import require

# the web app needs the ``web`` extra: say so in one line before anything imports FastAPI
for _mod in ("fastapi", "uvicorn", "jinja2", "plotly"):
    require(_mod, extra="web", what="the web app (airtank serve)")

__all__ = ["create_app"]


def create_app() -> object:
    """Build the FastAPI application (imports FastAPI lazily)."""
    from .app import create_app as _create

    return _create()
