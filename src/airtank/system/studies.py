"""Pressure-reduction study of a plant (issue 17 item 5): the air and energy a lower
system pressure saves, simulated, against the review's ERR rule (eq. 93).

Lowering every compressor's pressures (bands, modulation points, PI setpoint; the
sequencer's band with them) by ``dp`` saves in two ways:

1. *compression*: each compressor works against a lower discharge pressure; its loaded
   power (and its power curve) is scaled by the polytropic power ratio of review eq. (93)
   (:func:`airtank.calc.indicators.compression_power_ratio`, kappa = 1.4) between the
   middle of its new and old band -- the no-load power is left as it is (friction and
   blow-down do not scale with the discharge pressure);
2. *artificial demand*: the leaks and the unregulated end uses are orifices whose flow is
   proportional to the absolute pressure (orifice law); at a lower pressure they take less
   air, so the compressors deliver less.  Regulated demand does not change.

The study simulates each reduction and reports both savings against the ERR rule alone
(``err_rule_fraction``: eq. 93 at the simulated mean receiver pressures, which counts only
the first effect for unchanged air).  The end-use requirement ``network.min_pressure``
is kept, so ``time_below_min_s`` shows whether the reduction is admissible.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace
from typing import Any

from airtank.constants import KWH

from .case import SystemCase
from .compressors import Compressor

__all__ = ["lowered_case", "pressure_study", "scenario_figure", "scenario_study"]


def _lower(c: Compressor, dp: float, p_atm: float) -> Compressor:
    from airtank.calc.indicators import compression_power_ratio

    p_old = c.setpoint if c.setpoint is not None else 0.5 * (c.load_pressure + c.unload_pressure)
    ratio = float(compression_power_ratio(p_old - dp, p_old, p_atm))

    def sh(p: float | None) -> float | None:
        return None if p is None else p - dp

    kw: dict[str, Any] = {
        "load_pressure": c.load_pressure - dp, "unload_pressure": c.unload_pressure - dp,
        "power_loaded": c.power_loaded * ratio,
        "power_unloaded": min(c.power_unloaded, c.power_loaded * ratio),
        "setpoint": sh(c.setpoint),
        "power_curve": tuple((q, w * ratio) for q, w in c.power_curve),
    }
    if c.power_at_min_flow is not None:
        kw["power_at_min_flow"] = c.power_at_min_flow * ratio
    if c.pi:
        kw["full_flow_pressure"] = kw["min_flow_pressure"] = None
    else:
        kw["full_flow_pressure"] = sh(c.full_flow_pressure)
        kw["min_flow_pressure"] = sh(c.min_flow_pressure)
    return replace(c, **kw)


def lowered_case(case: SystemCase, dp: float) -> SystemCase:
    """The case with every compressor pressure lowered by ``dp`` [Pa] and the compression
    power scaled by review eq. (93) (see the module docstring)."""
    from airtank.errors import InputError

    pl = case.plant
    if not (math.isfinite(dp) and dp >= 0):
        raise InputError(f"pressure reduction must be a non-negative pressure difference, got {dp!r} Pa",
                         param="pressure_reductions")
    if min(c.load_pressure for c in pl.compressors) - dp <= pl.p_atm * 1.9:
        raise InputError(f"a pressure reduction of {dp / 1e5:.4g} bar brings a cut-in pressure below "
                         "about 1.9 bar(a), where leaks are no longer choked", param="pressure_reductions")
    comps = [_lower(c, dp, pl.p_atm) for c in pl.compressors]
    return replace(case, plant=replace(pl, compressors=comps, p0=pl.p0 - dp))


def pressure_study(case: SystemCase, reductions: list[float], *, run_case: Callable[..., Any],
                   base: Any = None, progress: Callable[[float], None] | None = None) -> list[dict[str, Any]]:
    """One row per pressure reduction [Pa] (0 = the case itself) with the simulated savings
    and the ERR-rule estimate."""
    from airtank.calc.indicators import energy_reduction_rate

    if base is None:
        base = run_case(case, None)
    b = base.summary
    rows: list[dict[str, Any]] = []
    n = max(len(reductions), 1)
    for i, dp in enumerate(reductions):
        r = base if dp == 0 else run_case(lowered_case(case, float(dp)),
                                           None if progress is None else (lambda f, i=i: progress((i + f) / n)))
        s = r.summary
        err = (float(energy_reduction_rate(s["p_mean_Pa"], b["p_mean_Pa"], case.plant.p_atm))
               if dp > 0 else 0.0)
        e_saved = b["energy_kWh"] - s["energy_kWh"]
        rows.append({
            "pressure_reduction_Pa": float(dp),
            "p_mean_Pa": s["p_mean_Pa"], "p_min_Pa": s["p_min_Pa"], "time_below_min_s": s["time_below_min_s"],
            "energy_kWh": s["energy_kWh"], "energy_saved_kWh": e_saved,
            "energy_saved_fraction": e_saved / b["energy_kWh"] if b["energy_kWh"] > 0 else 0.0,
            "err_rule_fraction": err, "err_rule_saved_kWh": err * b["energy_kWh"],
            "delivered_m3": s["delivered_m3"], "air_saved_m3": b["delivered_m3"] - s["delivered_m3"],
            "leak_m3": s["leak_m3"], "unregulated_m3": s["unregulated_m3"],
            "cost_saved": e_saved * case.energy_price, "co2_saved_kg": e_saved * case.co2_intensity,
            "mean_power_kW": s["energy_kWh"] * KWH / s["duration_s"] / 1e3,
        })
    if progress is not None:
        progress(1.0)
    return rows


#: the figures compared per scenario (summary keys of :func:`airtank.system.simulate`)
_SCENARIO_KEYS = ("energy_kWh", "cost", "co2_kg", "cycles_per_hour", "starts_per_hour", "load_factor",
                  "p_min_Pa", "time_below_min_s", "spc_kWh_per_m3", "delivered_m3", "leak_m3")


def scenario_study(case: SystemCase, *, run_case: Callable[..., Any] | None = None, base: Any = None,
                   progress: Callable[[float], None] | None = None) -> list[dict[str, Any]]:
    """Simulate the base case and each of its ``[[scenario]]`` cases and compare them.

    Every scenario runs over the base case's duration and output step, so the figures
    compare the same time (design: docs/system.md, "Scenario studies").

    Parameters
    ----------
    case : SystemCase
        The parsed base case; its ``scenarios`` are ``(name, SystemCase)`` pairs.
    run_case : callable, optional
        ``run_case(case, progress) -> SystemResult`` (default: the plant simulation).
    base : SystemResult, optional
        The base case's result when already simulated.
    progress : callable, optional
        Called with the completed fraction of the study [-].

    Returns
    -------
    list of dict
        One row per case, the base first (``name = "base"``): ``energy_kWh``, ``cost``,
        ``co2_kg``, ``cycles_per_hour``, ``load_factor``, ``p_min_Pa``, ``spc_kWh_per_m3``, ...
        and the savings against the base (``energy_saved_kWh``, ``energy_saved_fraction``,
        ``cost_saved``, ``co2_saved_kg``, ``cycles_per_hour_change``).

    Examples
    --------
    >>> from airtank.system import parse_case
    >>> case = parse_case({
    ...     "receiver": {"volume": "2 m3"},
    ...     "compressor": [{"name": "A", "fad": "7.5 m3/min FAD", "power_loaded": "45 kW",
    ...                     "load_pressure": "6.5 bar(g)", "unload_pressure": "7.5 bar(g)"}],
    ...     "demand": [{"flow": "3 m3/min FAD"}], "simulation": {"duration": "1 h"},
    ...     "scenario": [{"name": "same"}, {"name": "4 m3", "receiver": {"volume": "4 m3"}}]})
    >>> rows = scenario_study(case)
    >>> [(r["name"], r["energy_saved_kWh"]) for r in rows][:2]
    [('base', 0.0), ('same', 0.0)]
    >>> rows[2]["cycles_per_hour"] < rows[0]["cycles_per_hour"]   # review eq. (1): N ~ 1/V
    True
    """
    if run_case is None:
        from .workflow import _run_case

        run_case = _run_case
    run: Callable[..., Any] = run_case
    if base is None:
        base = run(case, None)
    b = base.summary
    named: list[tuple[str, Any]] = [("base", base)]
    n = max(len(case.scenarios), 1)
    for i, (name, sc) in enumerate(case.scenarios):
        sc = replace(sc, duration=case.duration, output_step=case.output_step)
        named.append((name, run(sc, None if progress is None else (lambda f, i=i: progress((i + f) / n)))))
    rows: list[dict[str, Any]] = []
    for name, r in named:
        s = r.summary
        row: dict[str, Any] = {"name": name, **{k: s[k] for k in _SCENARIO_KEYS},
                               "receiver_volume_m3": s["receiver_volume_m3"]}
        e_saved = b["energy_kWh"] - s["energy_kWh"]
        row["energy_saved_kWh"] = e_saved
        row["energy_saved_fraction"] = e_saved / b["energy_kWh"] if b["energy_kWh"] > 0 else 0.0
        row["cost_saved"] = b["cost"] - s["cost"]
        row["co2_saved_kg"] = b["co2_kg"] - s["co2_kg"]
        row["cycles_per_hour_change"] = (s["cycles_per_hour"] / b["cycles_per_hour"] - 1.0
                                         if b["cycles_per_hour"] else 0.0)
        row["warnings"] = list(r.warnings)
        rows.append(row)
    if progress is not None:
        progress(1.0)
    return rows


def scenario_figure(rows: list[dict[str, Any]], currency: str = "EUR", p_atm: float = 101325.0) -> Any:
    """Plotly figure of a scenario study: bars of energy, cost, cycles per hour and the
    lowest receiver pressure per scenario (design: docs/system.md, "Scenario studies").

    Parameters
    ----------
    rows : list of dict
        The rows of :func:`scenario_study` (``name``, ``energy_kWh``, ``cost``,
        ``cycles_per_hour``, ``p_min_Pa``).
    currency : str
        Currency of the cost.
    p_atm : float
        Site atmospheric pressure [Pa], for the gauge pressure shown.

    Returns
    -------
    plotly.graph_objects.Figure
        Four bar panels; the pressure in bar(g).

    Examples
    --------
    >>> fig = scenario_figure([{"name": "base", "energy_kWh": 10.0, "cost": 1.5,
    ...                         "cycles_per_hour": 30.0, "p_min_Pa": 701325.0}])
    >>> len(fig.data), fig.data[3].y[0]
    (4, 6.0)
    """
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    names = [r["name"] for r in rows]
    panels = [("energy [kWh]", [r["energy_kWh"] for r in rows]),
              (f"cost [{currency}]", [r["cost"] for r in rows]),
              ("cycles per hour", [r["cycles_per_hour"] for r in rows]),
              ("min receiver pressure [bar(g)]", [(r["p_min_Pa"] - p_atm) / 1e5 for r in rows])]
    fig = make_subplots(rows=2, cols=2, subplot_titles=[t for t, _ in panels])
    for k, (title, ys) in enumerate(panels):
        fig.add_trace(go.Bar(x=names, y=ys, name=title, showlegend=False), row=k // 2 + 1, col=k % 2 + 1)
    fig.update_layout(title_text="scenarios")
    return fig
