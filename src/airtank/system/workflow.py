"""Run a compressed-air plant and report the audit figures.

``simulate(case)`` takes a TOML path, a case dict or a :class:`SystemCase`, integrates it
event to event (:mod:`airtank.system.engine`) and returns a :class:`SystemResult` whose
``to_dict()`` is what ``airtank system CASE.toml --json`` prints.

Definitions used in the result (all over the simulated duration):

* ``cycles_per_hour`` -- load events (unloaded/stopped -> loaded) per hour, summed over
  the compressors; per compressor in ``compressors``.
* ``load_factor`` -- air delivered / (capacity x duration); for a load/unload machine
  this is the fraction of time loaded (the review's sigma of eq. 2 in steady state).
* ``energy_kWh`` -- electrical energy incl. unloaded running and blow-down.
* ``spc_kWh_per_m3`` -- energy / delivered free air (m³ FAD at the site's atmospheric
  pressure and ambient temperature, ISO 1217 inlet conditions); ``spc_kWh_per_Nm3`` the
  same per normal m³ (DIN 1343), as in the review's eq. (8).
* ``cost`` = energy x price (review eq. 11); ``co2_kg`` = energy x intensity.
* ``time_below_min_s`` -- time the end-use pressure (receiver minus pipe drop) is below
  the minimum pressure requirement.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from airtank._display import Display
from airtank.constants import KWH, RHO_NORMAL
from airtank.errors import InputError

from .case import SystemCase, load_case, parse_case
from .compressors import STATE_NAMES
from .engine import Plant, RawRun, run

__all__ = ["SystemResult", "simulate", "simulate_system", "volume_study"]


@dataclass
class SystemResult(Display):
    """Result of :func:`simulate`: summary figures, per-compressor breakdown, time series."""

    summary: dict[str, Any]
    compressors: list[dict[str, Any]]
    series: dict[str, Any] = field(repr=False)
    load_times: list[np.ndarray] = field(repr=False, default_factory=list)
    warnings: list[str] = field(default_factory=list)
    volume_study: list[dict[str, Any]] = field(default_factory=list)
    pressure_study: list[dict[str, Any]] = field(default_factory=list)
    scenario_study: list[dict[str, Any]] = field(default_factory=list)
    currency: str = "EUR"
    p_atm: float = 101325.0  #: site atmospheric pressure [Pa]

    def __getitem__(self, key: str) -> Any:
        return self.summary[key]

    def to_dict(self) -> dict[str, Any]:
        out = dict(self.summary)
        out["compressors"] = [dict(c) for c in self.compressors]
        out["warnings"] = list(self.warnings)
        if self.volume_study:
            out["volume_study"] = [dict(v) for v in self.volume_study]
        if self.pressure_study:
            out["pressure_study"] = [dict(v) for v in self.pressure_study]
        if self.scenario_study:
            out["scenarios"] = [dict(v) for v in self.scenario_study]
        return out

    def to_csv(self, path: str | Path) -> None:
        """Write the sampled time series (time, pressure, demand, each compressor)."""
        s = self.series
        cols: dict[str, Any] = {"time_s": s["time_s"], "p_Pa": s["p_Pa"],
                                "p_enduse_Pa": s["p_enduse_Pa"], "demand_kg_s": s["demand_kg_s"]}
        for c, st, q, w in zip(self.compressors, s["state"], s["qm_kg_s"], s["P_W"], strict=True):
            n = c["name"]
            cols[f"{n}_state"] = np.asarray(STATE_NAMES, dtype=object)[st.astype(int)] if st.size else st
            cols[f"{n}_qm_kg_s"] = q
            cols[f"{n}_P_W"] = w
        import pandas as pd

        pd.DataFrame(cols).to_csv(path, index=False, float_format="%.9g")

    def figure(self) -> Any:
        """The plotly figure of receiver and end-use pressure and compressor power."""
        import plotly.graph_objects as go
        from plotly.subplots import make_subplots

        s = self.series
        t_h = s["time_s"] / 3600.0
        fig = make_subplots(rows=2, cols=1, shared_xaxes=True,
                            subplot_titles=("receiver pressure [bar(a)]", "power [kW]"))
        fig.add_trace(go.Scattergl(x=t_h, y=s["p_Pa"] / 1e5, name="receiver"), row=1, col=1)
        fig.add_trace(go.Scattergl(x=t_h, y=s["p_enduse_Pa"] / 1e5, name="end use"), row=1, col=1)
        for c, w in zip(self.compressors, s["P_W"], strict=True):
            fig.add_trace(go.Scattergl(x=t_h, y=w / 1e3, name=c["name"]), row=2, col=1)
        fig.update_xaxes(title_text="time [h]", row=2, col=1)
        return fig

    def scenario_figure(self) -> Any:
        """The plotly bars of the ``[[scenario]]`` comparison (energy, cost, cycles per
        hour, lowest pressure); :class:`InputError` when the case has no scenarios."""
        if not self.scenario_study:
            raise InputError("the case has no [[scenario]] to compare", param="scenario")
        from .studies import scenario_figure

        return scenario_figure(self.scenario_study, self.currency, self.p_atm)

    def plot(self, path: str | Path) -> None:
        """Write an interactive HTML plot (plotly) of pressure and compressor power."""
        self.figure().write_html(str(path), include_plotlyjs="cdn")


def _as_case(case_or_path: Any) -> SystemCase:
    if isinstance(case_or_path, SystemCase):
        return case_or_path
    if isinstance(case_or_path, str | Path):
        return load_case(case_or_path)
    if isinstance(case_or_path, dict):
        return parse_case(case_or_path)
    raise InputError(f"simulate() needs a TOML path, a case dict or a SystemCase, got "
                     f"{type(case_or_path).__name__}", param="case")


_MAX_SAMPLES = 4e6  #: most samples of the recorded time series per run (memory: ~100 B each)
_MIN_CYCLE_S = 1.0  #: shortest load/unload cycle accepted [s]; below it the receiver is no receiver


def _default_output_step(duration: float) -> float:
    if duration <= 86400.0:
        return 1.0
    return float(max(1.0, math.ceil(duration / 100_000.0)))


def simulate(case_or_path: Any, *, duration: float | str | None = None,
             output_step: float | str | None = None, receiver_volume: float | str | None = None,
             progress: Callable[[float], None] | None = None,
             study: bool = True) -> SystemResult:
    """Simulate a compressed-air plant and return the audit figures.

    Parameters
    ----------
    case_or_path : str, Path, dict or SystemCase
        A TOML case file, its content as a dict, or a parsed case.
    duration : float or str, optional
        Overrides ``[simulation] duration`` [s] (e.g. ``"365 d"``).
    output_step : float or str, optional
        Sampling step of the recorded time series [s]; does not affect the figures.
    receiver_volume : float or str, optional
        Overrides the receiver volume [m³].
    progress : callable, optional
        Called with the completed fraction (0..1) during long runs.
    study : bool
        Also run ``[study] receiver_volumes`` (the receiver-upsizing comparison).

    Returns
    -------
    SystemResult

    Examples
    --------
    >>> r = simulate({
    ...     "receiver": {"volume": "2 m3"},
    ...     "compressor": [{"name": "A", "fad": "7.5 m3/min FAD", "power_loaded": "45 kW",
    ...                     "power_unloaded": "12 kW", "load_pressure": "6.5 bar(g)",
    ...                     "unload_pressure": "7.5 bar(g)"}],
    ...     "demand": [{"flow": "3.75 m3/min FAD"}],
    ...     "site": {"ambient_temperature": "20 degC"},
    ...     "simulation": {"duration": "10 h"}})
    >>> round(r["load_factor"], 3), round(r["cycles_per_hour"], 1)   # eq. (1): 57.0 /h
    (0.5, 57.0)
    """
    from airtank import units

    case = _as_case(case_or_path)
    if duration is not None:
        case = replace(case, duration=units.quantity(duration, "s", "duration", positive=True))
    if output_step is not None:
        case = replace(case, output_step=units.quantity(output_step, "s", "output_step", positive=True))
    if receiver_volume is not None:
        V = units.quantity(receiver_volume, "m^3", "receiver_volume", positive=True)
        case = replace(case, plant=replace(case.plant, volume=V))
    n_runs = 1 + ((len(case.study_volumes) + len(case.study_pressures) + len(case.scenarios)) if study else 0)
    res = _run_case(case, _part(progress, 0, n_runs))
    if study and case.study_volumes:
        nv = len(case.study_volumes)
        study_progress = None if progress is None else (
            lambda f: progress((1.0 + f * nv) / n_runs))
        res.volume_study = volume_study(case, case.study_volumes, progress=study_progress, _known=res)
    if study and case.study_pressures:
        from .studies import pressure_study

        n0 = 1 + len(case.study_volumes)
        res.pressure_study = pressure_study(
            case, case.study_pressures, run_case=_run_case, base=res,
            progress=None if progress is None else (lambda f: progress((n0 + f * len(case.study_pressures)) / n_runs)))
    if study and case.scenarios:
        from .studies import scenario_study

        n1 = 1 + len(case.study_volumes) + len(case.study_pressures)
        res.scenario_study = scenario_study(
            case, run_case=_run_case, base=res,
            progress=None if progress is None else (lambda f: progress((n1 + f * len(case.scenarios)) / n_runs)))
    if progress is not None:
        progress(1.0)
    return res


def _part(progress: Callable[[float], None] | None, i: int,
          n: int) -> Callable[[float], None] | None:
    """Progress of run i of n as a fraction of the whole (the runs taken as equal)."""
    if progress is None:
        return None
    return lambda f: progress((i + f) / n)


simulate_system = simulate  #: the name under which :func:`simulate` is exported as ``airtank.simulate_system``


def volume_study(case_or_path: Any, volumes: list[float], *,
                 progress: Callable[[float], None] | None = None,
                 _known: SystemResult | None = None) -> list[dict[str, Any]]:
    """Run the case for each receiver volume [m³]; the review's "bigger tank, fewer cycles".

    Returns one row per volume with the main figures and their change against the first
    (``*_change``, a fraction).  ``mean_idle_period_s`` is the idle (unloaded or stopped)
    time per load cycle: the length of one idle period, which grows with V, while the total
    idle time is set by the demand.  ``progress`` is called with the completed fraction of
    the study (0..1).  A volume equal to the case's own is not run again when its result is
    given (``_known``: the figures do not depend on the output step).
    """
    case = _as_case(case_or_path)
    rows: list[dict[str, Any]] = []
    nv = max(len(volumes), 1)
    for iv, V in enumerate(volumes):
        c = replace(case, plant=replace(case.plant, volume=float(V)),
                    output_step=max(case.duration / 1000.0, 1.0))
        try:
            if _known is not None and float(V) == case.plant.volume:
                r = _known
            else:
                r = _run_case(c, _part(progress, iv, nv))
        except InputError as exc:
            if exc.param != "receiver.volume":
                raise
            raise InputError(f"volume study: {exc.message}", param="volumes") from None
        s = r.summary
        idle = sum(x["unloaded_time_s"] + x["off_time_s"] for x in r.compressors)
        n_loads = sum(x["loads"] for x in r.compressors)
        rows.append({"receiver_volume_m3": float(V), "cycles_per_hour": s["cycles_per_hour"],
                     "starts_per_hour": s["starts_per_hour"], "energy_kWh": s["energy_kWh"],
                     "spc_kWh_per_m3": s["spc_kWh_per_m3"], "cost": s["cost"], "co2_kg": s["co2_kg"],
                     "p_min_Pa": s["p_min_Pa"], "time_below_min_s": s["time_below_min_s"],
                     "idle_time_s": idle,
                     "mean_idle_period_s": idle / n_loads if n_loads else c.duration})
    if rows:
        base = rows[0]
        for r_ in rows:
            for key in ("cycles_per_hour", "energy_kWh", "idle_time_s", "mean_idle_period_s"):
                b = base[key]
                r_[f"{key}_change"] = (r_[key] / b - 1.0) if b else 0.0
    if progress is not None:
        progress(1.0)
    return rows


def _run_case(case: SystemCase, progress: Callable[[float], None] | None) -> SystemResult:
    plant = case.plant
    dur = case.duration
    step = case.output_step or _default_output_step(dur)
    if plant.p0 <= plant.p_atm:
        raise InputError(f"receiver.initial_pressure {plant.p0:g} Pa(a) must be above atmospheric "
                         f"{plant.p_atm:g} Pa(a)", param="receiver.initial_pressure")
    n_samples = dur / step
    if n_samples > _MAX_SAMPLES:
        raise InputError(f"output_step {step:g} s over {dur:g} s would record {n_samples:.3g} samples, more "
                         f"than {_MAX_SAMPLES:.0e}: give an output step of at least "
                         f"{math.ceil(dur / _MAX_SAMPLES):g} s (it does not change the figures)",
                         param="output_step")
    for c in plant.compressors:
        if c.control not in ("load_unload", "start_stop"):
            continue
        # fastest possible load/unload cycle: fill and empty the band at the full delivery
        t_min = 4.0 * plant.volume * (c.unload_pressure - c.load_pressure) / (plant.R * plant.temperature * c.fad)
        if t_min < _MIN_CYCLE_S:
            raise InputError(f"receiver volume {plant.volume:g} m3 is too small for compressor {c.name!r}: "
                             f"it could load and unload every {t_min:.3g} s (a real compressor needs at "
                             f"least {_MIN_CYCLE_S:g} s); enlarge the receiver or widen the pressure band",
                             param="receiver.volume")
    raw: RawRun
    if case.secondary is not None:
        from .network import run_network

        raw = run_network(plant, case.secondary, dur, step)
        if progress is not None:
            progress(1.0)
    else:
        raw = run(plant, dur, step, progress)
    return _summarise(case, raw)


def _summarise(case: SystemCase, raw: RawRun) -> SystemResult:
    plant: Plant = case.plant
    dur = raw.duration
    hours = dur / 3600.0
    rho_fad = plant.p_atm / (plant.R * _t_amb(case))
    E_J = sum(m.E_J for m in raw.machines)
    E_kWh = E_J / KWH
    delivered = sum(m.m_kg for m in raw.machines)
    cap = sum(m.c.fad for m in raw.machines)
    served = raw.demand_kg - raw.unserved_kg
    m_change = plant.volume / (plant.R * plant.temperature) * (raw.p_end - plant.p0)
    sec = case.secondary
    if sec is not None:
        m_change += sec.volume / (plant.R * plant.temperature) * (getattr(raw, "p2_end", plant.p0) - plant.p0)
    balance = delivered - raw.leak_kg - served - m_change
    warnings: list[str] = []
    mean_dem = raw.demand_kg / dur
    leak_at_min = plant.leak_coefficient * plant.min_pressure
    exceeds = raw.unserved_kg > 1e-9 * max(raw.demand_kg, 1e-12) or mean_dem + leak_at_min > cap
    if raw.unserved_kg > 0:
        warnings.append(f"demand exceeds capacity: {raw.unserved_kg:.4g} kg of air "
                        f"({raw.unserved_kg / max(raw.demand_kg, 1e-30):.2%} of the demand) could not be "
                        f"supplied; the receiver was empty for {raw.starved_s:.4g} s")
    elif mean_dem + leak_at_min > cap:
        warnings.append(f"mean demand plus leaks ({(mean_dem + leak_at_min) / rho_fad * 60:.4g} m3/min FAD) "
                        f"exceed the total capacity ({cap / rho_fad * 60:.4g} m3/min FAD): the receiver "
                        "is being drained and the averages describe a transient")
    if raw.below_s > 0:
        from airtank.units import format_pressure

        warnings.append(f"end-use pressure below the minimum "
                        f"{format_pressure(plant.min_pressure, gauge=True, p_atm=plant.p_atm)} "
                        f"for {raw.below_s:.4g} s ({raw.below_s / dur:.2%} of the time)")
    comps = []
    for m in raw.machines:
        c = m.c
        e_kwh = m.E_J / KWH
        v_fad = m.m_kg / rho_fad
        comps.append({
            "name": c.name, "control": c.control,
            "cycles_per_hour": m.loads / hours, "starts_per_hour": m.starts / hours,
            "loads": m.loads, "starts": m.starts,
            "load_factor": m.m_kg / (c.fad * dur),
            "loaded_time_s": m.t_state[2], "unloaded_time_s": m.t_state[3],
            "off_time_s": m.t_state[0], "starting_time_s": m.t_state[1],
            "energy_kWh": e_kwh, "mean_power_kW": m.E_J / dur / 1e3,
            "delivered_kg": m.m_kg, "delivered_m3": v_fad,
            "spc_kWh_per_m3": e_kwh / v_fad if v_fad > 0 else 0.0,
            "cost": e_kwh * case.energy_price, "co2_kg": e_kwh * case.co2_intensity,
        })
    v_del = delivered / rho_fad
    s = raw.samples
    if plant.pipe_dp > 0:
        p_eu = s["p_Pa"] - plant.pipe_dp / plant.pipe_flow**2 * s["demand_kg_s"] ** 2
    else:
        p_eu = s["p_Pa"]
    if "p2_Pa" in s:
        p_eu = s["p2_Pa"]
    s["p_enduse_Pa"] = p_eu
    summary: dict[str, Any] = {
        "title": case.title,
        "model": "isothermal lumped receiver, event-to-event analytic integration",
        "duration_s": dur,
        "receiver_volume_m3": plant.volume,
        "cycles_per_hour": sum(m.loads for m in raw.machines) / hours,
        "starts_per_hour": sum(m.starts for m in raw.machines) / hours,
        "load_factor": delivered / (cap * dur),
        "energy_kWh": E_kWh,
        "mean_power_kW": E_J / dur / 1e3,
        "spc_kWh_per_m3": E_kWh / v_del if v_del > 0 else 0.0,
        "spc_kWh_per_Nm3": E_kWh / (delivered / RHO_NORMAL) if delivered > 0 else 0.0,
        "spc_reference": "m3 of free air delivered (FAD) at the site's atmospheric pressure and ambient temperature",
        "cost": E_kWh * case.energy_price,
        "currency": case.currency,
        "energy_price_per_kWh": case.energy_price,
        "co2_kg": E_kWh * case.co2_intensity,
        "co2_intensity_kg_per_kWh": case.co2_intensity,
        "p_min_Pa": raw.p_min,
        "p_max_Pa": raw.p_max,
        "p_mean_Pa": raw.int_p / dur,
        "p_end_Pa": raw.p_end,
        "p_enduse_min_Pa": raw.p_enduse_min,
        "min_pressure_Pa": plant.min_pressure,
        "time_below_min_s": raw.below_s,
        "capacity_kg_s": cap,
        "mean_demand_kg_s": mean_dem,
        "delivered_kg": delivered,
        "delivered_m3": v_del,
        "demand_kg": raw.demand_kg,
        "demand_m3": raw.demand_kg / rho_fad,
        "leak_kg": raw.leak_kg,
        "leak_m3": raw.leak_kg / rho_fad,
        "leak_fraction": raw.leak_kg / (raw.leak_kg + served) if raw.leak_kg + served > 0 else 0.0,
        "unregulated_kg": raw.unregulated_kg,
        "unregulated_m3": raw.unregulated_kg / rho_fad,
        "unregulated_model": ("none" if plant.unregulated_coefficient == 0 else
                              "k_u p: orifice law, the flow follows the absolute pressure"),
        "leak_model": case.leak_note or ("none" if plant.leak_coefficient == 0 else "k p"),
        "unserved_kg": raw.unserved_kg,
        "starved_time_s": raw.starved_s,
        "demand_exceeds_capacity": bool(exceeds),
        "mass_balance_error_kg": balance,
        "n_events": raw.n_events,
        "output_step_s": case.output_step or _default_output_step(dur),
    }
    if case.treatment:
        from .treatment import treatment_figures

        tr = treatment_figures(case.treatment, raw.machines, dur, raw.int_p / dur, plant.p_atm, rho_fad, KWH)
        summary["treatment"] = tr
        extra = tr["electric_energy_kWh"] + tr["pressure_drop_energy_kWh"]
        summary["plant_energy_kWh"] = E_kWh + extra   # compressors + treatment
        summary["plant_cost"] = (E_kWh + extra) * case.energy_price
        tr["cost"] = extra * case.energy_price
    sq = plant.sequencer
    if sq is not None:
        summary["sequencer"] = {"mode": "shared_band", "order": list(sq.order), "start_delay_s": sq.start_delay,
                                "stop_delay_s": sq.stop_delay,
                                "rotation_period_s": sq.rotation_period if math.isfinite(sq.rotation_period) else None}
    if sec is not None:
        summary["secondary"] = {
            "receiver_volume_m3": sec.volume,
            "pipe_conductance_kg_s_Pa": sec.conductance,
            "p_min_Pa": getattr(raw, "p2_min", 0.0),
            "p_end_Pa": getattr(raw, "p2_end", 0.0),
            "p_mean_Pa": getattr(raw, "int_p2", 0.0) / dur,
            "pipe_flow_kg": getattr(raw, "pipe_kg", 0.0),
            "model": "second isothermal receiver behind a linearised pipe; its pressure is the end-use pressure",
        }
    return SystemResult(summary=summary, compressors=comps, series=s,
                        load_times=[np.asarray(m.load_times) for m in raw.machines],
                        warnings=warnings, currency=case.currency, p_atm=plant.p_atm)


def _t_amb(case: SystemCase) -> float:
    return case.t_amb
