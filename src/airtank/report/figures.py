"""Plotly figures of case results (plotting only: the numbers come from the workflows).

Engine cases: pressure (bar(a)), gas and wall temperature, mass flows, all steps on one
time axis; choked phases shaded, choked/subsonic switches and step boundaries marked.
System cases: receiver and end-use pressure, compressor power.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from airtank._extras import require

__all__ = ["engine_figure", "figures_for", "system_figure"]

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


def system_figure(res: Any) -> Any:
    """Receiver pressure and compressor power of a system simulation."""
    make_subplots = require("plotly.subplots", extra="report", what="a plot or report").make_subplots

    s = res.result.series
    t_h = np.asarray(s["time_s"]) / 3600.0
    fig = make_subplots(rows=2, cols=1, shared_xaxes=True, vertical_spacing=0.08,
                        subplot_titles=("pressure [bar(a)]", "compressor power [kW]"))
    fig.add_scattergl(x=t_h, y=np.asarray(s["p_Pa"]) / 1e5, name="receiver", row=1, col=1)
    fig.add_scattergl(x=t_h, y=np.asarray(s["p_enduse_Pa"]) / 1e5, name="end use", row=1, col=1)
    for c, w in zip(res.result.compressors, s["P_W"], strict=True):
        fig.add_scattergl(x=t_h, y=np.asarray(w) / 1e3, name=c["name"], row=2, col=1)
    fig.update_xaxes(title_text="time [h]", row=2, col=1)
    fig.update_layout(height=640, template="plotly_white", margin={"l": 60, "r": 20, "t": 50, "b": 50})
    return fig


def figures_for(case_result: Any) -> list[tuple[str, Any]]:
    """``[(title, plotly figure), ...]`` for a :class:`~airtank.cases.CaseResult`."""
    from ..cases import KINDS

    res = case_result.result
    kind = case_result.kind
    if KINDS.get(kind) == "engine":
        return [("Pressure, temperature and flow", engine_figure(res))]
    if kind == "system":
        return [("Receiver pressure and compressor power", system_figure(res)), *system_scenario_figures(res)]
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
