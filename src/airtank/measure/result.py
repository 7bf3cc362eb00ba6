"""Result of a measurement fit: parameters with intervals, residuals, plot."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from airtank._display import Display
from airtank._extras import require

from ..errors import ConvergenceError, InputError


@dataclass
class Panel:
    """One panel of the plot: traces of (x, y) arrays."""

    title: str
    xlabel: str
    ylabel: str
    traces: list[tuple[str, np.ndarray, np.ndarray, str]] = field(default_factory=list)  # name, x, y, mode


@dataclass
class FitResult(Display):
    """Parameters identified from a log.

    Attributes
    ----------
    kind : "flow" | "jis" | "receiving" | "polytropic" | "heat" | "leak"
    values : parameters in SI with the unit in the key; intervals as ``<key>_ci`` = [low, high]
    series : named arrays (residuals, instantaneous values) printed under their keys
    warnings : what the data cannot tell, what was assumed
    panels : the plot (data, fit, residuals)
    """

    kind: str
    values: dict[str, Any]
    series: dict[str, dict[str, np.ndarray]]
    warnings: list[str]
    assumptions: list[str]
    panels: list[Panel]

    def __getitem__(self, key: str) -> Any:
        return self.values[key]

    def to_dict(self, series: bool = True) -> dict[str, Any]:
        """What ``airtank fit ... --json`` prints."""
        d: dict[str, Any] = {"kind": self.kind}
        d.update(_clean(self.values))
        d["warnings"] = list(self.warnings)
        d["assumptions"] = list(self.assumptions)
        if series:
            for k, s in self.series.items():
                d[k] = {kk: _clean(np.asarray(v).tolist()) for kk, v in s.items()}
        return d

    def figure(self) -> Any:
        make_subplots = require("plotly.subplots", extra="report", what="a plot or report").make_subplots

        n = len(self.panels)
        fig = make_subplots(rows=n, cols=1, vertical_spacing=0.1 if n < 4 else 0.06,
                            subplot_titles=[p.title for p in self.panels])
        for i, pn in enumerate(self.panels, start=1):
            for name, x, y, mode in pn.traces:
                fig.add_scatter(x=np.asarray(x), y=np.asarray(y), name=name, mode=mode, row=i, col=1,
                                marker={"size": 4})
            fig.update_xaxes(title_text=pn.xlabel, row=i, col=1)
            fig.update_yaxes(title_text=pn.ylabel, row=i, col=1)
        fig.update_layout(title=f"airtank fit {self.kind}", height=320 * n, template="plotly_white")
        return fig

    def plot(self, path: Any) -> None:
        """Write the plot of data, fit and residuals: ``.html`` (plotly)."""
        from pathlib import Path

        p = Path(path)
        if p.suffix.lower() not in (".html", ".htm"):
            raise InputError(f"plot file {str(path)!r} must end in .html", param="plot")
        self.figure().write_html(str(p), include_plotlyjs="cdn")


def _clean(v: Any) -> Any:
    if isinstance(v, dict):
        return {k: _clean(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_clean(x) for x in v]
    if isinstance(v, np.generic):
        v = v.item()
    if isinstance(v, float) and not math.isfinite(v):
        raise ConvergenceError("internal error: a fit produced a non-finite number")
    return v
