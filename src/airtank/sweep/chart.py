"""Charts of a sweep's table (plotly, HTML): a selection chart of an output over two
numeric axes (contours, e.g. charge time against tank volume and valve C), a line with
the 5–95 % band over one axis, or a histogram of sampled results.  Over the dimensions
not shown the median is plotted (and the band is the spread of the samples)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from airtank._extras import require

from ..errors import InputError
from .batch import OUTPUTS
from .run import read_table
from .spec import Sweep, column_name

__all__ = ["figure", "write_chart"]


def figure(sw: Sweep, table: Any, output: str = "time_s") -> Any:
    """A plotly figure of ``output`` from the sweep table."""
    go = require("plotly.graph_objects", extra="report", what="a plot or report")

    if output not in OUTPUTS:
        raise InputError(f"--output {output!r}: chart one of {', '.join(OUTPUTS)}", param="output")
    num = [a for a in sw.axes if a.numeric and len(a) > 1]
    z = table.column(output).to_numpy(zero_copy_only=False).astype(float)
    full = np.full(sw.n_cases, np.nan)
    full[table.column("case").to_numpy()] = z
    arr = full.reshape(sw.dims)
    names = [a.name for a in sw.axes]
    if len(num) >= 2:
        ix, iy = names.index(num[0].name), names.index(num[1].name)
        other = tuple(k for k in range(arr.ndim) if k not in (ix, iy))
        med = np.nanmedian(np.moveaxis(arr, (ix, iy), (0, 1)).reshape(len(num[0]), len(num[1]), -1), axis=2) \
            if other else arr
        fig = go.Figure(go.Contour(x=num[0].values, y=num[1].values, z=med.T, colorbar={"title": output},
                                   contours={"showlabels": True}))
        fig.update_layout(xaxis_title=column_name(num[0].name), yaxis_title=column_name(num[1].name))
        if num[0].spec.endswith(":log"):
            fig.update_xaxes(type="log")
        if num[1].spec.endswith(":log"):
            fig.update_yaxes(type="log")
    elif len(num) == 1:
        ix = names.index(num[0].name)
        flat = np.moveaxis(arr, ix, 0).reshape(len(num[0]), -1)
        q = np.nanpercentile(flat, [5, 50, 95], axis=1)
        x = num[0].values
        fig = go.Figure([
            go.Scatter(x=x, y=q[2], line={"width": 0}, showlegend=False, hoverinfo="skip"),
            go.Scatter(x=x, y=q[0], fill="tonexty", line={"width": 0}, name="5–95 %"),
            go.Scatter(x=x, y=q[1], name="median", mode="lines+markers"),
        ])
        fig.update_layout(xaxis_title=column_name(num[0].name), yaxis_title=output)
    else:
        fig = go.Figure(go.Histogram(x=z[np.isfinite(z)], nbinsx=60))
        fig.update_layout(xaxis_title=output, yaxis_title="cases")
    fig.update_layout(title=f"airtank sweep: {sw.scenario}, {sw.n_cases:,} cases")
    return fig


def write_chart(sw: Sweep, out: Any, path: str, output: str = "time_s") -> dict[str, Any]:
    """Write the chart of a finished sweep to ``path`` (.html)."""
    p = Path(path)
    if p.suffix.lower() not in (".html", ".htm"):
        raise InputError(f"--chart {path!r}: write an .html file", param="chart")
    if sw.n_cases > 5_000_000:
        raise InputError("--chart: more than 5 million cases; chart a smaller sweep or read the table",
                         param="chart")
    fig = figure(sw, read_table(out), output)
    fig.write_html(str(p), include_plotlyjs=True, full_html=True)
    return {"path": str(p), "output": output}
