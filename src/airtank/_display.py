"""Results in notebooks: one mixin that every result class adopts.

:class:`Display` gives a result

* ``_repr_html_()`` — what Jupyter shows: the summary table (the scalars of ``to_dict()``,
  SI with the unit in the key, as ``--json`` prints them) and the interactive plot;
* ``to_frame()`` — a :class:`pandas.DataFrame` of the time series (or per-cycle, per-case
  rows), the columns of ``to_csv`` (SI, the unit in each name: ``t_s``, ``p_Pa``, ``T_K``);
* ``plot()`` — the plotly figure (``figure()``); ``plot(path)`` still writes the file as
  before.

A class adopts it by inheriting (``class TankResult(Display):``); nothing else is needed:
it reuses the class's own ``to_dict``, ``to_csv`` and ``figure``.  A class whose
``plot(path)`` requires a path gets ``plot()`` without one returning the figure
(:meth:`Display.__init_subclass__` wraps it), and ``figure``/``plot`` say which extra to
install when plotly is missing.  Hooks a class may define: ``_frame_columns()`` (a dict
of equal-length columns, when there is no ``to_csv`` or a better table), and
``_display_title``.

>>> from dataclasses import dataclass
>>> @dataclass
... class R(Display):
...     p_Pa: float
...     def to_dict(self): return {"p_Pa": self.p_Pa, "final": {"T_K": 293.15}}
...     def _frame_columns(self): return {"t_s": [0.0, 1.0], "p_Pa": [2e5, 1e5]}
>>> R(1e5).to_frame().columns.tolist()
['t_s', 'p_Pa']
>>> summary_rows(R(1e5))
[('p_Pa', '100000'), ('final.T_K', '293.15')]
>>> "<table" in R(1e5)._repr_html_()
True
"""

from __future__ import annotations

import functools
import html
import math
from typing import Any

from ._extras import MissingExtra, require

__all__ = ["CalcResult", "Display", "figure_of", "frame_columns", "returns_result", "summary_rows"]

#: keys of ``to_dict()`` not shown in the summary table (the inputs, long series and tables)
_SKIP = {"series", "inputs", "parameters", "table", "case", "assumptions", "warnings", "samples", "tanks",
         "volume_study", "compressors", "cycles", "applications", "checks", "phases", "events", "reference"}
_MAX_ROWS = 60


def _fmt(v: Any) -> str:
    if isinstance(v, bool) or v is None:
        return str(v)
    if isinstance(v, float):
        return f"{v:.6g}" if math.isfinite(v) else str(v)
    if isinstance(v, int):
        return str(v)
    return str(v)


def _to_dict(obj: Any) -> dict[str, Any]:
    try:
        d = obj.to_dict(series=False)
    except TypeError:
        d = obj.to_dict()
    return d if isinstance(d, dict) else {}


def summary_rows(obj: Any) -> list[tuple[str, str]]:
    """``[(key, value), ...]``: the scalar results of ``obj.to_dict()``, nested tables as
    ``outer.inner`` (two levels), inputs and series left out."""
    rows: list[tuple[str, str]] = []

    def walk(d: dict[str, Any], prefix: str, depth: int) -> None:
        for k, v in d.items():
            if k in _SKIP or len(rows) >= _MAX_ROWS:
                continue
            key = f"{prefix}{k}"
            if isinstance(v, dict):
                if depth < 2:
                    walk(v, key + ".", depth + 1)
            elif isinstance(v, bool | int | float | str) or v is None:
                rows.append((key, _fmt(v)))
            elif isinstance(v, list | tuple) and 0 < len(v) <= 3 and all(isinstance(x, int | float) for x in v):
                rows.append((key, "[" + ", ".join(_fmt(x) for x in v) + "]"))

    walk(_to_dict(obj), "", 0)
    return rows


def frame_columns(obj: Any) -> dict[str, Any]:
    """The columns of ``obj.to_frame()``: the class's ``_frame_columns()``, else the columns
    ``to_csv`` writes (read back from a temporary file: one definition of the table), else
    the named series of the result."""
    for name in ("_frame_columns", "series_columns"):
        hook = getattr(obj, name, None)
        if callable(hook):
            return dict(hook())
    if callable(getattr(obj, "to_csv", None)):
        import os
        import tempfile

        import pandas as pd

        fd, name = tempfile.mkstemp(suffix=".csv")
        os.close(fd)
        try:
            obj.to_csv(name)
            df = pd.read_csv(name)
        finally:
            os.unlink(name)
        return {c: df[c].to_numpy() for c in df.columns}
    series = getattr(obj, "series", None)
    if isinstance(series, dict) and series and all(isinstance(v, dict) for v in series.values()):
        # groups of series (a fit: residuals, flow...): the longest group's length
        n = max(len(next(iter(v.values()), [])) for v in series.values())
        cols: dict[str, Any] = {}
        for g, s in series.items():
            for k, v in s.items():
                if len(v) == n:
                    cols[k if k not in cols else f"{g}.{k}"] = v
        return cols
    res = getattr(obj, "result", None)
    if res is not None and res is not obj and hasattr(res, "to_frame"):
        return {c: v.to_numpy() for c, v in res.to_frame().items()}
    s = _to_dict_series(obj)
    if s:
        return s
    # no series (a calculator's answer): one row of the scalar results
    return {k: [v] for k, v in _scalars(_to_dict(obj)).items()}


def _scalars(d: dict[str, Any], prefix: str = "", depth: int = 0) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in d.items():
        if k in _SKIP:
            continue
        if isinstance(v, dict) and depth < 2:
            out.update(_scalars(v, f"{prefix}{k}.", depth + 1))
        elif isinstance(v, bool | int | float | str) or v is None:
            out[f"{prefix}{k}"] = v
    return out


def _to_dict_series(obj: Any) -> dict[str, Any]:
    try:
        s = obj.to_dict().get("series")
    except Exception:
        return {}
    if not isinstance(s, dict):
        return {}
    lens = {len(v) for v in s.values() if isinstance(v, list)}
    if len(lens) != 1:
        return {}
    return {k: v for k, v in s.items() if isinstance(v, list)}


def figure_of(obj: Any) -> Any:
    """The plotly figure of a result: its ``figure()``, or that of the result it wraps."""
    require("plotly", extra="report", what="the plot of a result")
    for _ in range(3):  # a case result wraps an area's outcome, which may wrap the workflow's result
        if callable(getattr(obj, "figure", None)):
            return obj.figure()
        steps = getattr(obj, "steps", None)
        if isinstance(steps, list) and steps and all(hasattr(s, "t_offset") for s in steps):
            return _steps_figure(steps)
        obj = getattr(obj, "result", None)
        if obj is None:
            break
    return None


def _steps_figure(steps: list[Any]) -> Any:
    """The steps of an engine case on one time axis: each step's own figure (``TankResult.figure``),
    its traces and shaded phases moved by the step's start time."""
    fig = None
    for k, st in enumerate(steps):
        f = st.result.figure()
        off = float(st.t_offset)
        for tr in f.data:
            tr.x = [x + off for x in tr.x]
            tr.name = f"{tr.name} ({st.name})"
        shapes = [sh.update(x0=sh.x0 + off, x1=sh.x1 + off) for sh in (f.layout.shapes or ())]
        if fig is None:
            fig = f
            fig.layout.shapes = shapes
            continue
        fig.add_traces(list(f.data))
        fig.layout.shapes = (*fig.layout.shapes, *shapes)
        fig.add_vline(x=off, line={"color": "grey", "width": 1.5})
        del k
    if fig is not None:
        fig.update_layout(title=" → ".join(st.name for st in steps))
    return fig


def _needs_plotly(fn: Any) -> Any:
    if getattr(fn, "_airtank_display", False):
        return fn

    @functools.wraps(fn)
    def figure(self: Any, *args: Any, **kw: Any) -> Any:
        require("plotly", extra="report", what="the plot of a result")
        return fn(self, *args, **kw)

    figure._airtank_display = True  # type: ignore[attr-defined]
    return figure


def _plot_or_figure(fn: Any) -> Any:
    if getattr(fn, "_airtank_display", False):
        return fn

    @functools.wraps(fn)
    def plot(self: Any, path: Any = None, *args: Any, **kw: Any) -> Any:
        """Without ``path``: the plotly figure; with a path: write the plot there (as before)."""
        if path is None:
            return figure_of(self)
        require("plotly", extra="report", what="the plot of a result")
        return fn(self, path, *args, **kw)

    plot._airtank_display = True  # type: ignore[attr-defined]
    return plot


def _default_plot(self: Any, path: Any = None) -> Any:
    """The plotly figure; with ``path`` (``.html``) also written there."""
    fig = figure_of(self)
    if path is not None and fig is not None:
        fig.write_html(str(path), include_plotlyjs=True)
    return fig


class Display:
    """Mixin of the result classes: notebook display, ``to_frame()``, ``plot()`` → figure."""

    _display_title: str | None = None

    def __init_subclass__(cls, **kw: Any) -> None:
        super().__init_subclass__(**kw)
        if "figure" in cls.__dict__:
            cls.figure = _needs_plotly(cls.__dict__["figure"])  # type: ignore[attr-defined]
        if "plot" in cls.__dict__:
            cls.plot = _plot_or_figure(cls.__dict__["plot"])  # type: ignore[attr-defined]
        elif getattr(cls, "plot", None) is None:
            cls.plot = _default_plot  # type: ignore[attr-defined]

    def to_frame(self) -> Any:
        """The result's table as a :class:`pandas.DataFrame` (SI, the unit in each column name)."""
        import pandas as pd

        return pd.DataFrame(frame_columns(self))

    def _repr_html_(self) -> str:
        title = self._display_title or getattr(self, "title", None) \
            or getattr(getattr(self, "case", None), "title", None)
        title = title if isinstance(title, str) and title else type(self).__name__
        parts = [f'<div class="airtank-result"><p><b>{html.escape(title, quote=False)}</b></p>']
        try:
            rows = summary_rows(self)
        except Exception as exc:  # the display never raises in a notebook
            rows = [("(summary)", f"{type(exc).__name__}: {exc}")]
        parts.append('<table><thead><tr><th style="text-align:left">result</th>'
                     '<th style="text-align:right">value</th></tr></thead><tbody>')
        parts += [f'<tr><td style="text-align:left"><code>{html.escape(k, quote=False)}</code></td>'
                  f'<td style="text-align:right">{html.escape(v, quote=False)}</td></tr>' for k, v in rows]
        parts.append("</tbody></table>")
        try:
            fig = figure_of(self)
        except MissingExtra as exc:
            parts.append(f"<p><i>{html.escape(str(exc), quote=False)}</i></p>")
        except Exception as exc:
            parts.append(f"<p><i>no plot: {html.escape(type(exc).__name__, quote=False)}: {html.escape(str(exc), quote=False)}</i></p>")
        else:
            if fig is not None:
                parts.append(fig.to_html(full_html=False, include_plotlyjs="cdn"))
        parts.append("</div>")
        return "".join(parts)


class CalcResult(Display, dict):  # type: ignore[type-arg]
    """A calculator's answer (:mod:`airtank.calc.solve`): the dict its ``--json`` prints, with
    the notebook display (the table of its values; ``to_frame()`` is one row)."""

    def to_dict(self) -> dict[str, Any]:
        return dict(self)


def returns_result(fn: Any) -> Any:
    """Wrap a calculator so that its dict comes back as a :class:`CalcResult` (still a dict)."""

    @functools.wraps(fn)
    def calc(*args: Any, **kw: Any) -> Any:
        out = fn(*args, **kw)
        return CalcResult(out) if type(out) is dict else out

    return calc
