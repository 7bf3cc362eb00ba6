"""Helpers shared by the CLI topic modules: JSON emission and tables."""

from __future__ import annotations

import json
import math
from typing import Any

import typer

from airtank.errors import AirtankError


def to_jsonable(obj: Any) -> Any:
    """Convert numpy scalars/arrays, tuples and dataclass-likes to JSON types; refuse NaN."""
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [to_jsonable(v) for v in obj]
    if hasattr(obj, "tolist") and not isinstance(obj, str | bytes):
        return to_jsonable(obj.tolist())
    if hasattr(obj, "to_dict"):
        return to_jsonable(obj.to_dict())
    if isinstance(obj, float):
        if not math.isfinite(obj):
            raise AirtankError(f"internal error: non-finite number {obj!r} in a result")
        return obj
    return obj


def emit_json(obj: Any) -> None:
    """Print one JSON object on stdout."""
    typer.echo(json.dumps(to_jsonable(obj), indent=None, separators=(",", ":")))


def emit_table(title: str, rows: list[tuple[str, str]]) -> None:
    """Print a two-column table of name/value with rich."""
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    t = Table(title=title, show_header=False, box=None, pad_edge=False)
    t.add_column(style="bold")
    t.add_column()
    for k, v in rows:
        t.add_row(escape(str(k)), escape(str(v)))
    Console().print(t)
