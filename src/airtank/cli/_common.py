"""Helpers shared by the CLI topic modules: JSON emission and tables.

``to_jsonable`` lives in :mod:`airtank._json` (it is re-exported here for the topic modules).
"""

from __future__ import annotations

from typing import Any

import typer

from airtank._json import dumps_one, to_jsonable

__all__ = ["emit_json", "emit_table", "to_jsonable"]


def emit_json(obj: Any) -> None:
    """Print one JSON object on stdout."""
    typer.echo(dumps_one(obj))


def emit_table(title: str, rows: list[tuple[str, str]]) -> None:
    """Print a two-column table of name/value with rich."""
    from rich.console import Console

    from airtank.report.text import table

    Console().print(table(title, rows))
