"""The local web app of airtank (``airtank serve``): see :mod:`airtank.web.app`."""

from __future__ import annotations

__all__ = ["create_app"]


def create_app() -> object:
    """Build the FastAPI application (imports FastAPI lazily)."""
    from .app import create_app as _create

    return _create()
