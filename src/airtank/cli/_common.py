"""Helpers shared by the CLI topic modules: JSON emission, tables and the progress bar.

``to_jsonable`` lives in :mod:`airtank._json` (it is re-exported here for the topic modules).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

import typer

from airtank._json import dumps_one, to_jsonable

__all__ = ["LazyBar", "emit_json", "emit_table", "progress_bar", "stderr_is_terminal", "to_jsonable"]


def emit_json(obj: Any) -> None:
    """Print one JSON object on stdout: exactly the result's ``to_dict()`` (a result that
    reads free-air volumes states their reference states in its own ``assumptions``, as the
    calculators do through :meth:`airtank.cases.calculators.Calculator.run`)."""
    typer.echo(dumps_one(obj))


def emit_table(title: str, rows: list[tuple[str, str]]) -> None:
    """Print a two-column table of name/value with rich (and an ``assumed`` row for the
    reference state of each free-air unit read)."""
    from rich.console import Console

    from airtank.report.text import table
    from airtank.units import current_notes

    shown = {v for _k, v in rows}
    rows = [*rows, *(("assumed", n) for n in current_notes() if n not in shown)]
    Console().print(table(title, rows))


def stderr_is_terminal() -> bool:
    """Whether stderr is a terminal (a person watching), not a file, a pipe or a test."""
    import sys

    try:
        return sys.stderr.isatty()
    except (AttributeError, ValueError):
        return False


class LazyBar:
    """A progress callback (completed fraction 0..1) that shows a rich bar on stderr only
    once the work has taken ``delay`` seconds and is not nearly done: a run that answers at
    once prints nothing and does not import rich.  The one progress bar of the CLI (issue 13
    item 5): plant runs, volume studies, bootstrap fits, multi-step case runs."""

    def __init__(self, label: str = "simulating", delay: float = 1.0, console: Any = None) -> None:
        import time

        self._clock = time.perf_counter
        self._t0 = self._clock()
        self.label = label
        self.delay = delay
        self.console = console
        self.bar: Any = None
        self.task: Any = None

    def __call__(self, f: float) -> None:
        if self.bar is None:
            if f >= 0.9 or self._clock() - self._t0 < self.delay:
                return
            from rich.console import Console
            from rich.markup import escape
            from rich.progress import (
                BarColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )

            self.bar = Progress(TextColumn(escape(self.label)), BarColumn(), TextColumn("{task.percentage:>3.0f}%"),
                                TimeElapsedColumn(), TimeRemainingColumn(),
                                console=self.console or Console(stderr=True), transient=True)
            self.bar.start()
            self.task = self.bar.add_task(self.label, total=1.0)
        self.bar.update(self.task, completed=min(max(f, 0.0), 1.0))

    def close(self) -> None:
        if self.bar is not None:
            self.bar.stop()
            self.bar = None


@contextmanager
def progress_bar(enabled: bool = True, label: str = "simulating", *, as_json: bool = False,
                 delay: float = 1.0) -> Iterator[Callable[[float], None] | None]:
    """``with progress_bar(...) as bar:`` a :class:`LazyBar` to give the slow work as its
    progress callback, or None (no bar) when ``enabled`` is false, with ``--json``
    (``as_json``) or when stderr is not a terminal.  The bar is removed at the end."""
    bar = LazyBar(label, delay) if enabled and not as_json and stderr_is_terminal() else None
    try:
        yield bar
    finally:
        if bar is not None:
            bar.close()
