"""Plotly figures of case results (plotting only: the numbers come from the workflows).

Engine cases: pressure (bar(a)), gas and wall temperature, mass flows, all steps on one
time axis; choked phases shaded, choked/subsonic switches and step boundaries marked.
System cases: receiver and end-use pressure, compressor power.
"""

from __future__ import annotations

import itertools
from typing import Any

import numpy as np

from airtank._extras import require

__all__ = ["engine_figure", "envelope", "figures_for", "hourly_figure", "system_figure"]

_CHOKED = "rgba(255,140,0,0.15)"


def engine_figure(res: Any) -> Any:
    """One figure for all steps of an :class:`~airtank.cases.engine.EngineResult`."""
    make_subplots = require("plotly.subplots", extra="report", what="a plot or report").make_subplots

    fig = make_subplots(rows=3, cols=1, shared_xaxes=True, vertical_spacing=0.06,
                        subplot_titles=("pressure [bar(a)]", "temperature [°C]", "mass flow [g/s]"))
    colors = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#8c564b", "#17becf"]
    for k, s in enumerate(res.steps):
        r = s.result
        t = r.t + s.t_offset
        c = colors[k % len(colors)]
        nm = s.name
        fig.add_scatter(x=t, y=r.p[0] / 1e5, name=f"p ({nm})", line={"color": c}, row=1, col=1,
                        legendgroup=nm)
        fig.add_scatter(x=t, y=r.T[0] - 273.15, name=f"T gas ({nm})", line={"color": c}, row=2, col=1,
                        legendgroup=nm)
        if r.thermal == "heat-transfer":
            fig.add_scatter(x=t, y=r.Tw[0] - 273.15, name=f"T wall ({nm})", line={"color": c, "dash": "dot"},
                            row=2, col=1, legendgroup=nm)
        if len(r.tank_names) > 1:
            for i, tn in enumerate(r.tank_names[1:], start=1):
                fig.add_scatter(x=t, y=r.p[i] / 1e5, name=f"p {tn} ({nm})", line={"color": c, "dash": "dash"},
                                row=1, col=1, legendgroup=nm)
                fig.add_scatter(x=t, y=r.T[i] - 273.15, name=f"T {tn} ({nm})",
                                line={"color": c, "dash": "dash"}, row=2, col=1, legendgroup=nm)
        if np.any(r.qm_in[0] != 0):
            fig.add_scatter(x=t, y=r.qm_in[0] * 1e3, name=f"in ({nm})", line={"color": c}, row=3, col=1,
                            legendgroup=nm)
        if np.any(r.qm_out[0] != 0):
            fig.add_scatter(x=t, y=r.qm_out[0] * 1e3, name=f"out ({nm})", line={"color": c, "dash": "dash"},
                            row=3, col=1, legendgroup=nm)
        for ph in r.phases:
            if ph["regime"] == "choked":
                for row in (1, 2, 3):
                    fig.add_vrect(x0=ph["t_start_s"] + s.t_offset, x1=ph["t_end_s"] + s.t_offset,
                                  fillcolor=_CHOKED, line_width=0, layer="below", row=row, col=1)
        for ev in r.events:
            fig.add_vline(x=ev["t_s"] + s.t_offset, line={"color": "darkorange", "dash": "dash", "width": 1},
                          row=1, col=1)
            fig.add_annotation(x=ev["t_s"] + s.t_offset, y=1.0, yref="y domain", showarrow=False,
                               text=f"{ev['port']}: {ev['from']}→{ev['to']}", font={"size": 10},
                               xanchor="left", row=1, col=1)
        if k > 0:
            for row in (1, 2, 3):
                fig.add_vline(x=s.t_offset, line={"color": "grey", "width": 1.5}, row=row, col=1)
    fig.update_xaxes(title_text="time [s]", row=3, col=1)
    fig.update_layout(height=820, template="plotly_white", margin={"l": 60, "r": 20, "t": 50, "b": 50},
                      legend={"orientation": "h", "y": -0.08})
    return fig


MAX_BINS = 1500  # plotted points per trace <= 2 x MAX_BINS: a year's report stays a few MB


def envelope(t: Any, y: Any, bins: int = MAX_BINS) -> tuple[Any, Any]:
    """``(t, y)`` decimated to the min and the max of each of ``bins`` equal runs of samples,
    in time order: every extreme survives (a pressure dip below the minimum stays visible),
    at most ``2 * bins`` points.  Shorter series are returned as they are.

    Parameters
    ----------
    t : array
        Sample times [any unit, e.g. h]; returned decimated alongside ``y``.
    y : array
        Sampled values [any unit, e.g. bar(a)].
    bins : int
        Number of equal runs of samples; each keeps its min and its max.

    Returns
    -------
    tuple of arrays
        ``(t, y)`` with at most ``2 * bins`` points, each one a sample of the input.

    The design (a min/max envelope for plots at page scale) is in docs/architecture.md.

    >>> t, y = envelope(np.arange(10_000.0), np.sin(np.arange(10_000.0)), bins=100)
    >>> len(y) <= 200, bool(y.max() == np.sin(np.arange(10_000.0)).max())
    (True, True)
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    n = len(y)
    if n <= 2 * bins:
        return t, y
    edges = np.linspace(0, n, bins + 1).astype(int)
    idx = []
    for a, b in itertools.pairwise(edges):
        seg = y[a:b]
        i, j = a + int(np.argmin(seg)), a + int(np.argmax(seg))
        idx += [i, j] if i <= j else [j, i]
    k = np.asarray(idx)
    return t[k], y[k]


def system_figure(res: Any) -> Any:
    """Receiver pressure and compressor power of a system simulation (each trace decimated to
    its min/max envelope, :func:`envelope`)."""
    make_subplots = require("plotly.subplots", extra="report", what="a plot or report").make_subplots

    s = res.result.series
    t_h = np.asarray(s["time_s"]) / 3600.0
    fig = make_subplots(rows=2, cols=1, shared_xaxes=True, vertical_spacing=0.08,
                        subplot_titles=("pressure [bar(a)]", "compressor power [kW]"))
    for name, y in (("receiver", s["p_Pa"]), ("end use", s["p_enduse_Pa"])):
        x, yy = envelope(t_h, np.asarray(y) / 1e5)
        fig.add_scattergl(x=x, y=yy, name=name, row=1, col=1)
    for c, w in zip(res.result.compressors, s["P_W"], strict=True):
        x, yy = envelope(t_h, np.asarray(w) / 1e3)
        fig.add_scattergl(x=x, y=yy, name=c["name"], row=2, col=1)
    fig.update_xaxes(title_text="time [h]", row=2, col=1)
    fig.update_layout(height=640, template="plotly_white", margin={"l": 60, "r": 20, "t": 50, "b": 50})
    return fig


def hourly_figure(res: Any) -> Any:
    """Energy [kWh] of each compressor per hour (per day for runs over 31 days; stacked bars)
    and the end-use pressure range per hour (day): a week or a year at the scale of the question."""
    make_subplots = require("plotly.subplots", extra="report", what="a plot or report").make_subplots

    s = res.result.series
    t = np.asarray(s["time_s"], dtype=float)
    daily = t[-1] - t[0] > 31 * 86400
    step, unit = (86400.0, "day") if daily else (3600.0, "hour")
    hour = np.floor(t[:-1] / step).astype(int)
    dt = np.diff(t)
    nh = int(hour.max()) + 1
    fig = make_subplots(rows=2, cols=1, shared_xaxes=True, vertical_spacing=0.1,
                        subplot_titles=(f"energy per {unit} [kWh]",
                                        f"end-use pressure per {unit}: min / max [bar(a)]"))
    x = (np.arange(nh) + 0.5) * (24.0 if daily else 1.0)
    for c, w in zip(res.result.compressors, s["P_W"], strict=True):
        e = np.bincount(hour, weights=np.asarray(w, dtype=float)[:-1] * dt, minlength=nh) / 3.6e6
        fig.add_bar(x=x, y=e, name=c["name"], row=1, col=1)
    pe = np.asarray(s["p_enduse_Pa"], dtype=float)[:-1] / 1e5
    lo = np.full(nh, np.inf)
    hi = np.full(nh, -np.inf)
    np.minimum.at(lo, hour, pe)
    np.maximum.at(hi, hour, pe)
    fig.add_scatter(x=x, y=lo, name="min", line={"color": "#d62728"}, row=2, col=1)
    fig.add_scatter(x=x, y=hi, name="max", line={"color": "#1f77b4"}, row=2, col=1, fill="tonexty")
    fig.update_layout(barmode="stack", height=560, template="plotly_white",
                      margin={"l": 60, "r": 20, "t": 50, "b": 50})
    fig.update_xaxes(title_text="time [h]", row=2, col=1)
    return fig


def figures_for(case_result: Any) -> list[tuple[str, Any]]:
    """``[(title, plotly figure), ...]`` for a :class:`~airtank.cases.CaseResult`."""
    from ..cases import KINDS

    res = case_result.result
    kind = case_result.kind
    if KINDS.get(kind) == "engine":
        return [("Pressure, temperature and flow", engine_figure(res))]
    if kind == "system":
        figs = [("Receiver pressure and compressor power", system_figure(res))]
        t = res.result.series["time_s"]
        if len(t) > 1 and t[-1] - t[0] > 2 * 86400:  # longer than two days: hourly (daily) profiles too
            unit = "Daily" if t[-1] - t[0] > 31 * 86400 else "Hourly"
            figs.insert(0, (f"{unit} energy and end-use pressure", hourly_figure(res)))
        return [*figs, *system_scenario_figures(res)]
    if hasattr(res, "figure"):
        return [(kind, res.figure())]
    fig = series_figure(res)
    return [(f"{kind}: time series", fig)] if fig is not None else []


def series_figure(res: Any, max_panels: int = 8) -> Any:
    """Generic figure of a result whose ``to_dict()`` has ``series`` with a time column."""
    make_subplots = require("plotly.subplots", extra="report", what="a plot or report").make_subplots

    try:
        s = res.to_dict().get("series")
    except Exception:
        return None
    if not isinstance(s, dict):
        return None
    tkey = next((k for k in ("t_s", "time_s") if k in s), None)
    if tkey is None:
        return None
    cols = [k for k, v in s.items() if k != tkey and isinstance(v, list) and len(v) == len(s[tkey])
            and all(isinstance(x, int | float) for x in v[:5])][:max_panels]
    if not cols:
        return None
    fig = make_subplots(rows=len(cols), cols=1, shared_xaxes=True, vertical_spacing=0.02 + 0.1 / len(cols),
                        subplot_titles=cols)
    for i, k in enumerate(cols, start=1):
        fig.add_scatter(x=s[tkey], y=s[k], name=k, row=i, col=1, showlegend=False)
    fig.update_xaxes(title_text=tkey, row=len(cols), col=1)
    fig.update_layout(height=180 * len(cols) + 80, template="plotly_white",
                      margin={"l": 60, "r": 20, "t": 40, "b": 50})
    return fig


def system_scenario_figures(res: Any) -> list[tuple[str, Any]]:
    """The ``[[scenario]]`` comparison bars of a system case (none without scenarios)."""
    r = getattr(res, "result", res)
    if not getattr(r, "scenario_study", None):
        return []
    return [("Scenarios: energy, cost, cycles per hour, lowest pressure", r.scenario_figure())]
