"""TOML case files for the system simulation: schema (pydantic) and conversion to SI.

Every quantity is a string with its unit; pressures say gauge or absolute
(``"7 bar(g)"``); free-air flows name their reference state (``"7.5 m3/min FAD"``,
``"450 Nm3/h"``, ``"265 scfm"``).  Unknown keys are refused (typos do not pass silently)
and every error names the TOML key.  See ``examples/system-*.toml``.

Tables and keys (optional ones in brackets):

* ``[site]`` [atmospheric_pressure = "1.01325 bar(a)"], [ambient_temperature = "20 degC"]
  (intake = FAD reference state).
* ``[receiver]`` volume; [temperature] (isothermal receiver, default ambient);
  [initial_pressure] (default the highest cut-out pressure).
* ``[[compressor]]`` name, control (load_unload | start_stop | modulation | vsd |
  modulation_unload | variable_displacement | centrifugal), fad,
  power_loaded, [power_unloaded] (default 25 % of loaded), load_pressure, unload_pressure,
  [run_on_time] ("inf" = never stops), [blowdown_time], [min_load_time], [start_time],
  [max_starts_per_hour] (a number), [min_flow], [full_flow_pressure], [min_flow_pressure],
  [power_at_min_flow], [power_curve = [["flow", "power"], ...]], [initial_state];
  a ``vsd`` with [setpoint] has a PI pressure controller with [proportional_band = "0.5 bar"]
  (the pressure error that moves the speed over its whole range) and
  [integral_time = "20 s"]; it starts at load_pressure and stops at unload_pressure.
  Default part-load curves: :mod:`airtank.system.partload`.
* ``[sequencer]`` order = [names], load_pressure, unload_pressure, [mode = "cascade"]:
  ``cascade``: [step = "0.2 bar"], the n-th machine in ``order`` gets the band lowered by
  n x step (a cascade set by priority); ``shared_band``: one band for all, the next
  machine in order loads at load_pressure only [start_delay = "10 s"] after the last
  change, the last loaded unloads at unload_pressure [stop_delay = "10 s"] after it, the order
  rotates every [rotation_period] (:mod:`airtank.system.sequencer`).
* ``[[demand]]`` one of flow | schedule = [["start", "flow"], ...] with period | csv with
  flow_unit, [time_column], [flow_column], [time_unit = "s"], [repeat = true]; [scale].
  Several tables add up.  [regulated = true]; ``regulated = false`` (a constant ``flow``
  given at [reference_pressure], default the highest cut-out) is an unregulated end use
  whose flow follows the absolute pressure (orifice law, like the leaks).
* ``[secondary]`` volume, pressure_drop at design_flow (pipe from the primary receiver,
  linearised: G = design_flow / pressure_drop), [leak_flow] at [leak_reference_pressure];
  demands with ``at = "secondary"`` draw from it and its pressure is the end-use pressure.
* ``[leaks]`` one of fraction (of demand + leaks) | flow, at [reference_pressure], or
  hole_diameter with [holes], [discharge_coefficient = 0.61].
* ``[network]`` [min_pressure] (end-use requirement, default the lowest cut-in),
  [pipe_pressure_drop] at [pipe_design_flow].
* ``[simulation]`` [duration = "1 d"], [output_step].
* ``[economics]`` [energy_price = "0.15 EUR/kWh"], [co2_intensity = "0.2958 kg/kWh"].
* ``[[treatment]]`` kind (refrigerated | heatless | heated | hoc | filter), rated_flow,
  pressure_drop (at rated flow), [purge] ("15 %" of rated flow or a flow), [power],
  [dew_point] (stated): dryers and filters between compressors and receiver, their air
  and energy reported apart (:mod:`airtank.system.treatment`).
* ``[study]`` [receiver_volumes = ["1 m3", ...]] (receiver-upsizing comparison),
  [pressure_reductions = ["0.5 bar", ...]] (pressure-reduction study: air and energy
  saved against the review's ERR rule, :mod:`airtank.system.studies`).
* ``[[scenario]]`` name and overrides of the base case (``receiver.volume = "10 m3"``,
  ``leaks.flow = "0.5 m3/min FAD"``, ``sequencer.mode = "shared_band"``, a compressor by
  name: ``compressor.B.control = "vsd"``): each is the base case with its overrides,
  validated like the base, simulated and compared (:func:`airtank.system.studies.scenario_study`).

>>> case = parse_case({
...     "receiver": {"volume": "2 m3"},
...     "compressor": [{"name": "A", "fad": "7.5 m3/min FAD", "power_loaded": "45 kW",
...                     "power_unloaded": "12 kW", "load_pressure": "6.5 bar(g)",
...                     "unload_pressure": "7.5 bar(g)"}],
...     "demand": [{"flow": "4 m3/min FAD"}],
...     "simulation": {"duration": "1 h"}})
>>> case.plant.volume, case.duration, round(case.plant.p0)
(2.0, 3600.0, 851325)
>>> parse_case({"receiver": {"volume": "2 m3"}, "compressor": [], "demand": []})
Traceback (most recent call last):
...
airtank.errors.InputError: [[compressor]]: at least one compressor is needed
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, ValidationError

from airtank import params, units
from airtank.constants import R_AIR, T_AMB_DEFAULT
from airtank.errors import InputError

from .compressors import LOADED, OFF, UNLOADED, Compressor
from .demand import (
    ConstantDemand,
    Demand,
    ScheduleDemand,
    SeriesDemand,
    TotalDemand,
    choked_leak_coefficient,
)
from .engine import Plant
from .network import Secondary

__all__ = ["SystemCase", "load_case", "parse_case"]

Q = str  # a quantity written with its unit


class _M(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)


class SiteIn(_M):
    atmospheric_pressure: Q | None = None
    ambient_temperature: Q | None = None


class ReceiverIn(_M):
    volume: Q
    temperature: Q | None = None
    initial_pressure: Q | None = None


class CompressorIn(_M):
    name: str | None = None
    control: Literal["load_unload", "start_stop", "modulation", "vsd", "modulation_unload",
                     "variable_displacement", "centrifugal"] = "load_unload"
    fad: Q
    power_loaded: Q
    power_unloaded: Q | None = None
    load_pressure: Q | None = None
    unload_pressure: Q | None = None
    run_on_time: Q | None = None
    blowdown_time: Q | None = None
    min_load_time: Q | None = None
    start_time: Q | None = None
    max_starts_per_hour: float | int | None = None
    min_flow: Q | None = None
    full_flow_pressure: Q | None = None
    min_flow_pressure: Q | None = None
    power_at_min_flow: Q | None = None
    power_curve: list[list[Q]] | None = None
    setpoint: Q | None = None
    proportional_band: Q | None = None
    integral_time: Q | None = None
    initial_state: Literal["off", "loaded", "unloaded"] | None = None


class SequencerIn(_M):
    order: list[str]
    load_pressure: Q
    unload_pressure: Q
    mode: Literal["cascade", "shared_band"] = "cascade"
    step: Q | None = None
    start_delay: Q | None = None
    stop_delay: Q | None = None
    rotation_period: Q | None = None


class DemandIn(_M):
    name: str | None = None
    flow: Q | None = None
    schedule: list[list[Q]] | None = None
    period: Q | None = None
    csv: str | None = None
    time_column: str | None = None
    flow_column: str | None = None
    time_unit: str = "s"
    flow_unit: str | None = None
    repeat: bool = True
    scale: float | int = 1.0
    at: Literal["primary", "secondary"] = "primary"
    regulated: bool = True
    reference_pressure: Q | None = None


class SecondaryIn(_M):
    volume: Q
    pressure_drop: Q
    design_flow: Q
    leak_flow: Q | None = None
    leak_reference_pressure: Q | None = None


class LeaksIn(_M):
    fraction: Q | None = None
    flow: Q | None = None
    reference_pressure: Q | None = None
    hole_diameter: Q | None = None
    holes: int = 1
    discharge_coefficient: float | int = 0.61


class NetworkIn(_M):
    min_pressure: Q | None = None
    pipe_pressure_drop: Q | None = None
    pipe_design_flow: Q | None = None


class SimulationIn(_M):
    duration: Q = "1 d"
    output_step: Q | None = None


class EconomicsIn(_M):
    energy_price: Q | None = None
    co2_intensity: Q | None = None


class TreatmentIn(_M):
    name: str | None = None
    kind: Literal["refrigerated", "heatless", "heated", "hoc", "filter"]
    rated_flow: Q
    pressure_drop: Q
    purge: Q | None = None
    power: Q | None = None
    dew_point: str | None = None


class StudyIn(_M):
    receiver_volumes: list[Q] = []
    pressure_reductions: list[Q] = []


class CaseIn(_M):
    title: str | None = None
    site: SiteIn = SiteIn()
    receiver: ReceiverIn
    compressor: list[CompressorIn]
    sequencer: SequencerIn | None = None
    secondary: SecondaryIn | None = None
    demand: list[DemandIn]
    leaks: LeaksIn | None = None
    network: NetworkIn = NetworkIn()
    simulation: SimulationIn = SimulationIn()
    economics: EconomicsIn = EconomicsIn()
    study: StudyIn = StudyIn()
    treatment: list[TreatmentIn] = []
    scenario: list[dict[str, Any]] = []


@dataclass
class SystemCase:
    """A parsed case: the plant in SI plus run and economics settings."""

    plant: Plant
    duration: float
    output_step: float | None = None
    energy_price: float = 0.0  #: per kWh
    currency: str = "EUR"
    co2_intensity: float = 0.2958  #: kg/kWh (EU 2016, review eq. 12)
    title: str = ""
    study_volumes: list[float] = field(default_factory=list)
    study_pressures: list[float] = field(default_factory=list)  #: pressure reductions [Pa]
    leak_note: str = ""
    base_dir: Path | None = None
    t_amb: float = T_AMB_DEFAULT  #: inlet (FAD) temperature [K]
    secondary: Secondary | None = None  #: second receiver behind a pipe
    treatment: list[Any] = field(default_factory=list)  #: dryers and filters (system.treatment)
    scenarios: list[tuple[str, SystemCase]] = field(default_factory=list)  #: ``[[scenario]]`` (name, case)


def _loc(loc: tuple[Any, ...]) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


def _validation_message(exc: ValidationError) -> InputError:
    err = exc.errors()[0]
    key = _loc(tuple(p for p in err["loc"] if p not in ("str", "float", "int", "list[str]")))
    msg = err["msg"]
    if err["type"] == "string_type":
        msg = (f"write this quantity as a string with its unit, e.g. \"7 bar(g)\", \"2 m3\", "
               f"\"30 s\" (got {err.get('input')!r})")
    elif err["type"] == "extra_forbidden":
        msg = "unknown key (check the spelling; see examples/system-plant.toml)"
    elif err["type"] == "missing":
        msg = "this key is required"
    return InputError(f"{key}: {msg}", param=key.replace("[", ".").replace("]", "") or "case")


def _fraction(text: str, key: str) -> float:
    m = re.match(r"^\s*([-+]?[0-9.eE+-]+)\s*(%?)\s*$", text)
    if not m:
        raise InputError(f"{key}: cannot read {text!r} as a fraction: write e.g. '15 %' or '0.15'",
                         param=key)
    v = float(m.group(1)) / (100.0 if m.group(2) else 1.0)
    if not 0 <= v < 1:
        raise InputError(f"{key}: {text!r} must lie in [0 %, 100 %)", param=key)
    return v


def parse_case(data: dict[str, Any], base_dir: Path | None = None) -> SystemCase:
    """Validate a case (the dict read from TOML) and convert it to SI."""
    try:
        ci = CaseIn.model_validate(data)
    except ValidationError as exc:
        raise _validation_message(exc) from None
    if not ci.compressor:
        raise InputError("[[compressor]]: at least one compressor is needed", param="compressor")
    if not ci.demand:
        raise InputError("[[demand]]: at least one demand is needed (use flow = \"0 m3/min FAD\" "
                         "for none)", param="demand")

    def P(v: str, key: str) -> float:
        return units.pressure(v, key, p_atm=p_atm, what=key)

    def Qty(v: str, target: str, key: str, **kw: Any) -> float:
        return units.quantity(v, target, key, what=key, **kw)

    def F(v: str, key: str) -> float:
        return units.mass_flow(v, key, p_atm=p_atm, T_amb=T_amb, what=key)

    # the shared parameters by the shared rules (airtank.params): p_atm absolute by
    # definition, 50-120 kPa; temperatures with a unit, in the gas models' 70-1500 K
    p_atm = float(params.parse("p_atm", ci.site.atmospheric_pressure, param="site.atmospheric_pressure"))
    T_amb = T_AMB_DEFAULT
    if ci.site.ambient_temperature is not None:
        T_amb = float(params.parse("ambient", ci.site.ambient_temperature, param="site.ambient_temperature"))
    T_rec = (float(params.parse("T0", ci.receiver.temperature, param="receiver.temperature"))
             if ci.receiver.temperature else T_amb)
    V = Qty(ci.receiver.volume, "m^3", "receiver.volume", positive=True)
    T_rec = (units.temperature(ci.receiver.temperature, "receiver.temperature")
             if ci.receiver.temperature else T_amb)

    # sequencer: per-machine bands stepped down in priority order
    seq_bands: dict[str, tuple[float, float]] = {}
    seq_spec: Any = None
    if ci.sequencer is not None:
        s = ci.sequencer
        lo = P(s.load_pressure, "sequencer.load_pressure")
        hi = P(s.unload_pressure, "sequencer.unload_pressure")
        shared = s.mode == "shared_band"
        if shared and s.step is not None:
            raise InputError("sequencer.step: a shared band has no step (it is the cascade's band offset)",
                             param="sequencer.step")
        if not shared:
            for key in ("start_delay", "stop_delay", "rotation_period"):
                if getattr(s, key) is not None:
                    raise InputError(f"sequencer.{key}: belongs to mode = \"shared_band\" (the cascade "
                                     "staggers the bands instead)", param=f"sequencer.{key}")
        st = (0.0 if shared else
              units.pressure_difference(s.step or "0.2 bar", "sequencer.step", what="sequencer.step", positive=False))
        names = [c.name or f"C{i + 1}" for i, c in enumerate(ci.compressor)]
        if len(set(s.order)) != len(s.order):
            raise InputError("sequencer.order: a compressor is listed twice", param="sequencer.order")
        for j, nm in enumerate(s.order):
            if nm not in names:
                raise InputError(f"sequencer.order: {nm!r} is not a compressor name ({', '.join(names)})",
                                 param="sequencer.order")
            seq_bands[nm] = (lo - j * st, hi - j * st)
        if shared:
            from .sequencer import SequencerSpec

            def dly(v: str | None, key: str, default: float) -> float:
                # positive: the sequencer changes one machine at a time
                return default if v is None else Qty(v, "s", f"sequencer.{key}", positive=True)

            rot = (math.inf if s.rotation_period is None or s.rotation_period.strip().lower() in ("inf", "never")
                   else Qty(s.rotation_period, "s", "sequencer.rotation_period", positive=True))
            seq_spec = SequencerSpec(order=tuple(s.order), start_delay=dly(s.start_delay, "start_delay", 10.0),
                                     stop_delay=dly(s.stop_delay, "stop_delay", 10.0), rotation_period=rot)

    comps: list[Compressor] = []
    states: list[int] = []
    for i, c in enumerate(ci.compressor):
        k = f"compressor[{i}]"
        name = c.name or f"C{i + 1}"
        if name in seq_bands:
            p_lo, p_hi = seq_bands[name]
        else:
            if c.load_pressure is None or c.unload_pressure is None:
                raise InputError(f"{k}.load_pressure/unload_pressure: give both (or list {name!r} in "
                                 "[sequencer] order)", param=f"{k}.load_pressure")
            p_lo = P(c.load_pressure, f"{k}.load_pressure")
            p_hi = P(c.unload_pressure, f"{k}.unload_pressure")
        kw: dict[str, Any] = {}
        for key in ("run_on_time", "blowdown_time", "min_load_time", "start_time"):
            v = getattr(c, key)
            if v is not None:
                kw[key] = (math.inf if v.strip().lower() in ("inf", "never") else
                           Qty(v, "s", f"{k}.{key}", nonnegative=True))
        if c.max_starts_per_hour is not None:
            kw["max_starts_per_hour"] = float(c.max_starts_per_hour)
        if c.min_flow is not None:
            kw["min_flow"] = F(c.min_flow, f"{k}.min_flow")
        if c.full_flow_pressure is not None:
            kw["full_flow_pressure"] = P(c.full_flow_pressure, f"{k}.full_flow_pressure")
        if c.min_flow_pressure is not None:
            kw["min_flow_pressure"] = P(c.min_flow_pressure, f"{k}.min_flow_pressure")
        if c.power_at_min_flow is not None:
            kw["power_at_min_flow"] = Qty(c.power_at_min_flow, "W", f"{k}.power_at_min_flow", nonnegative=True)
        if c.setpoint is not None:
            kw["setpoint"] = P(c.setpoint, f"{k}.setpoint")
        elif c.proportional_band is not None or c.integral_time is not None:
            raise InputError(f"{k}.setpoint: proportional_band and integral_time tune the PI pressure "
                             "controller of a vsd; give its setpoint too, e.g. setpoint = \"7 bar(g)\"",
                             param=f"{k}.setpoint")
        if c.proportional_band is not None:
            kw["proportional_band"] = units.pressure_difference(
                c.proportional_band, f"{k}.proportional_band", what=f"{k}.proportional_band")
        if c.integral_time is not None:
            kw["integral_time"] = Qty(c.integral_time, "s", f"{k}.integral_time", positive=True)
        if c.power_curve:
            pts = []
            for j, pt in enumerate(c.power_curve):
                if len(pt) != 2:
                    raise InputError(f"{k}.power_curve[{j}]: write [\"flow\", \"power\"], e.g. "
                                     "[\"4 m3/min FAD\", \"25 kW\"]", param=f"{k}.power_curve")
                pts.append((F(pt[0], f"{k}.power_curve[{j}]"), Qty(pt[1], "W", f"{k}.power_curve[{j}]")))
            kw["power_curve"] = tuple(pts)
        pw_l = Qty(c.power_loaded, "W", f"{k}.power_loaded", positive=True)
        pw_u = (Qty(c.power_unloaded, "W", f"{k}.power_unloaded", nonnegative=True)
                if c.power_unloaded is not None else 0.25 * pw_l)
        fad = F(c.fad, f"{k}.fad")
        try:
            comps.append(Compressor(name=name, fad=fad, power_loaded=pw_l,
                                    power_unloaded=pw_u, load_pressure=p_lo, unload_pressure=p_hi,
                                    control=c.control, **kw))
        except InputError as exc:
            raise InputError(f"{k}.{exc.param}: {exc.message}", param=f"{k}.{exc.param}") from None
        states.append({"off": OFF, "loaded": LOADED, "unloaded": UNLOADED, None: OFF}[c.initial_state])

    duration = Qty(ci.simulation.duration, "s", "simulation.duration", positive=True)
    parts: list[Demand] = []
    parts2: list[Demand] = []
    p_top = max(c.unload_pressure for c in comps)
    k_unreg = 0.0
    for i, d in enumerate(ci.demand):
        k = f"demand[{i}]"
        if not d.regulated:
            # an unregulated end use is an orifice at the network pressure: its flow is
            # proportional to the absolute pressure (choked, as the leaks)
            if d.flow is None or d.at == "secondary":
                raise InputError(f"{k}.regulated: an unregulated demand is a constant 'flow' at its "
                                 "reference_pressure on the primary receiver (its flow then follows the "
                                 "pressure)", param=f"{k}.regulated")
            if d.scale <= 0:
                raise InputError(f"{k}.scale must be positive, got {d.scale!r}", param=f"{k}.scale")
            pr = P(d.reference_pressure, f"{k}.reference_pressure") if d.reference_pressure else p_top
            if pr <= p_atm:
                raise InputError(f"{k}.reference_pressure must be above atmospheric", param=f"{k}.reference_pressure")
            k_unreg += float(d.scale) * F(d.flow, f"{k}.flow") / pr
            continue
        if d.reference_pressure is not None:
            raise InputError(f"{k}.reference_pressure: only for an unregulated demand (regulated = false)",
                             param=f"{k}.reference_pressure")
        (parts2 if d.at == "secondary" else parts).append(
            _demand(d, k, F, Qty, base_dir, p_atm, T_amb))
    if parts2 and ci.secondary is None:
        raise InputError("demand: a demand is 'at = \"secondary\"' but there is no [secondary] receiver",
                         param="secondary")
    if not parts:
        parts = [ConstantDemand(0.0)]
    demand = parts[0] if len(parts) == 1 else TotalDemand(parts)
    demand2 = (parts2[0] if len(parts2) == 1 else TotalDemand(parts2)) if parts2 else ConstantDemand(0.0)

    from .treatment import KINDS, Treatment

    treats: list[Treatment] = []
    for i, tr in enumerate(ci.treatment):
        k = f"treatment[{i}]"
        q_r = F(tr.rated_flow, f"{k}.rated_flow")
        if q_r <= 0:
            raise InputError(f"{k}.rated_flow must be positive", param=f"{k}.rated_flow")
        dp_r = units.pressure_difference(tr.pressure_drop, f"{k}.pressure_drop", what=f"{k}.pressure_drop",
                                         positive=False)
        if dp_r < 0:
            raise InputError(f"{k}.pressure_drop must not be negative", param=f"{k}.pressure_drop")
        purge_frac, dew, cls = KINDS[tr.kind]
        purge = purge_frac * q_r
        if tr.purge is not None:
            purge = (_fraction(tr.purge, f"{k}.purge") * q_r if tr.purge.strip().endswith("%")
                     else F(tr.purge, f"{k}.purge"))
        if purge > 0 and tr.kind in ("refrigerated", "hoc", "filter"):
            raise InputError(f"{k}.purge: a {tr.kind} {'filter' if tr.kind == 'filter' else 'dryer'} takes no "
                             "purge air", param=f"{k}.purge")
        pw = Qty(tr.power, "W", f"{k}.power", nonnegative=True) if tr.power is not None else 0.0
        if tr.kind == "refrigerated" and tr.power is None:
            raise InputError(f"{k}.power: give the refrigerated dryer's electrical power, e.g. \"1.5 kW\"",
                             param=f"{k}.power")
        treats.append(Treatment(name=tr.name or f"{tr.kind}{i + 1}", kind=tr.kind, rated_flow=q_r,
                                pressure_drop=dp_r, purge_flow=purge, power=pw,
                                dew_point=tr.dew_point or (f"{dew} pressure dew point ({cls} of ISO 8573-1), "
                                                           "stated, not modelled" if dew else "")))
    purge_total = sum(t.purge_flow for t in treats)
    p0 = P(ci.receiver.initial_pressure, "receiver.initial_pressure") if ci.receiver.initial_pressure else p_top

    kL, note = 0.0, ""
    if ci.leaks is not None:
        total = demand if not parts2 else TotalDemand([*parts, *parts2])
        kL, note = _leaks(ci.leaks, total, duration, P, F, Qty, T_rec, p_top)
    secondary = None
    if ci.secondary is not None:
        if k_unreg > 0:
            raise InputError("demand.regulated: unregulated (pressure-dependent) demand runs on one receiver; "
                             "not yet with a [secondary] receiver", param="demand.regulated")
        if seq_spec is not None:
            raise InputError("sequencer.mode: the shared-band sequencer runs on one receiver; it is not "
                             "available with a [secondary] receiver yet (use the cascade)", param="sequencer.mode")
        sc_ = ci.secondary
        if ci.network.pipe_pressure_drop is not None:
            raise InputError("network.pipe_pressure_drop: with a [secondary] receiver the pipe is "
                             "described there (secondary.pressure_drop, secondary.design_flow)",
                             param="network.pipe_pressure_drop")
        V2 = Qty(sc_.volume, "m^3", "secondary.volume", positive=True)
        dp2 = units.pressure_difference(sc_.pressure_drop, "secondary.pressure_drop",
                                        what="secondary.pressure_drop")
        q2 = F(sc_.design_flow, "secondary.design_flow")
        if q2 <= 0:
            raise InputError("secondary.design_flow must be positive", param="secondary.design_flow")
        k2 = 0.0
        if sc_.leak_flow is not None:
            pr = (P(sc_.leak_reference_pressure, "secondary.leak_reference_pressure")
                  if sc_.leak_reference_pressure else p_top)
            k2 = F(sc_.leak_flow, "secondary.leak_flow") / pr
        secondary = Secondary(volume=V2, conductance=q2 / dp2, demand=demand2, leak_coefficient=k2)
    net = ci.network
    p_min = P(net.min_pressure, "network.min_pressure") if net.min_pressure else min(c.load_pressure for c in comps)
    pipe_dp = pipe_q = 0.0
    if net.pipe_pressure_drop is not None:
        pipe_dp = units.pressure_difference(net.pipe_pressure_drop, "network.pipe_pressure_drop",
                                            what="network.pipe_pressure_drop")
        if net.pipe_design_flow is None:
            raise InputError("network.pipe_design_flow: give the flow at which pipe_pressure_drop "
                             "occurs, e.g. \"8 m3/min FAD\"", param="network.pipe_design_flow")
        pipe_q = F(net.pipe_design_flow, "network.pipe_design_flow")
        if pipe_q <= 0:
            raise InputError("network.pipe_design_flow must be positive", param="network.pipe_design_flow")
    if purge_total > 0:  # dryer purge: compressed air the compressors deliver (after the leak split)
        if secondary is not None:
            raise InputError("treatment: dryers with purge run on one receiver; not yet with a [secondary] "
                             "receiver", param="treatment")
        demand = TotalDemand([demand, ConstantDemand(purge_total)])
    plant = Plant(volume=V, temperature=T_rec, compressors=comps, demand=demand, leak_coefficient=kL,
                  p0=p0, p_atm=p_atm, min_pressure=p_min, pipe_dp=pipe_dp, pipe_flow=pipe_q or 1.0,
                  R=R_AIR, initial_states=states, sequencer=seq_spec, unregulated_coefficient=k_unreg)
    out_step = (Qty(ci.simulation.output_step, "s", "simulation.output_step", positive=True)
                if ci.simulation.output_step else None)
    price, currency = 0.0, "EUR"
    if ci.economics.energy_price:
        price, currency = _price(ci.economics.energy_price)
    co2 = 0.2958
    if ci.economics.co2_intensity:
        co2 = Qty(ci.economics.co2_intensity, "kg/kWh", "economics.co2_intensity", nonnegative=True)
    vols = [Qty(v, "m^3", f"study.receiver_volumes[{j}]", positive=True)
            for j, v in enumerate(ci.study.receiver_volumes)]
    return SystemCase(plant=plant, duration=duration, output_step=out_step, energy_price=price,
                      currency=currency, co2_intensity=co2, title=ci.title or "",
                      study_volumes=vols, leak_note=note,
                      study_pressures=[units.pressure_difference(v, f"study.pressure_reductions[{j}]",
                                                                 what=f"study.pressure_reductions[{j}]",
                                                                 positive=False)
                                       for j, v in enumerate(ci.study.pressure_reductions)], base_dir=base_dir, t_amb=T_amb,
                      secondary=secondary, treatment=treats,
                      scenarios=_scenarios(data, ci.scenario, base_dir))


def _scenarios(data: dict[str, Any], overs: list[dict[str, Any]],
               base_dir: Path | None) -> list[tuple[str, SystemCase]]:
    out = [_scenario(data, sc, j, base_dir) for j, sc in enumerate(overs)]
    names = [n for n, _ in out]
    for n in names:
        if n == "base" or names.count(n) > 1:
            raise InputError(f"scenario {n!r}: " + ("'base' names the base case in the comparison"
                                                    if n == "base" else "two scenarios have this name"),
                             param=f"scenario.{n}.name")
    return out


def _merge(base: Any, over: Any, where: str) -> Any:
    """``over`` merged into ``base``: tables key by key, a table over an array of named
    tables (``[[compressor]]``, ``[[demand]]``) by name, anything else replaced."""
    if isinstance(over, dict) and isinstance(base, dict):
        out = dict(base)
        for k, v in over.items():
            path = k.split(".") if isinstance(k, str) else [k]
            if len(path) > 1:   # a quoted dotted key, "receiver.volume" = ...
                nested: Any = v
                for part in reversed(path[1:]):
                    nested = {part: nested}
                k, v = path[0], nested
            out[k] = _merge(out.get(k), v, f"{where}.{k}") if k in out else v
        return out
    if isinstance(over, dict) and isinstance(base, list):
        out_l = [dict(x) if isinstance(x, dict) else x for x in base]
        names = [x.get("name") if isinstance(x, dict) else None for x in out_l]
        for nm, v in over.items():
            if nm not in names:
                known = ", ".join(repr(n) for n in names if n is not None) or "none has a name"
                raise InputError(f"{where}: no entry named {nm!r} to override (names: {known})",
                                 param=f"{where}.{nm}")
            i = names.index(nm)
            out_l[i] = _merge(out_l[i], v, f"{where}.{nm}")
        return out_l
    return over


def _scenario(data: dict[str, Any], over: dict[str, Any], j: int,
              base_dir: Path | None) -> tuple[str, SystemCase]:
    """Scenario ``j``: the base case with the overrides, validated by :func:`parse_case`."""
    name = over.get("name")
    if not isinstance(name, str) or not name.strip():
        raise InputError(f"scenario[{j}].name: every [[scenario]] needs a name, e.g. name = \"leak repair\"",
                         param=f"scenario[{j}].name")
    for k in ("scenario", "study"):
        if k in over:
            raise InputError(f"scenario {name!r}: [{k}] cannot be overridden in a scenario (it belongs "
                             "to the base case)", param=f"scenario.{name}.{k}")
    base = {k: v for k, v in data.items() if k not in ("scenario", "study")}
    try:
        merged = _merge(base, {k: v for k, v in over.items() if k != "name"}, "")
        case = parse_case(merged, base_dir=base_dir)
    except InputError as exc:
        msg, key = exc.message.lstrip("."), (exc.param or "").lstrip(".")
        if key and key not in msg:
            msg = f"{key}: {msg}"
        raise InputError(f"scenario {name!r}: {msg}", param=f"scenario.{name}.{key}".rstrip(".")) from None
    return name, case


def _price(text: str) -> tuple[float, str]:
    m = re.match(r"^\s*([0-9.eE+-]+)\s*([A-Za-z€$£]+)\s*/\s*(kWh|MWh)\s*$", text)
    if not m:
        raise InputError(f"economics.energy_price: cannot read {text!r}: write e.g. '0.15 EUR/kWh'",
                         param="economics.energy_price")
    v = float(m.group(1)) / (1000.0 if m.group(3) == "MWh" else 1.0)
    if v < 0 or not math.isfinite(v):
        raise InputError("economics.energy_price must not be negative", param="economics.energy_price")
    cur = {"€": "EUR", "$": "USD", "£": "GBP"}.get(m.group(2), m.group(2))
    return v, cur


def _demand(d: DemandIn, k: str, F: Any, Qty: Any, base_dir: Path | None, p_atm: float,
            T_amb: float) -> Demand:
    given = [x for x in ("flow", "schedule", "csv") if getattr(d, x) is not None]
    if len(given) != 1:
        raise InputError(f"{k}: give exactly one of flow, schedule or csv (got {', '.join(given) or 'none'})",
                         param=k)
    if d.scale <= 0:
        raise InputError(f"{k}.scale must be positive, got {d.scale!r}", param=f"{k}.scale")
    sc = float(d.scale)
    if d.flow is not None:
        return ConstantDemand(sc * F(d.flow, f"{k}.flow"))
    if d.schedule is not None:
        if d.period is None:
            raise InputError(f"{k}.period: a schedule needs its period, e.g. \"24 h\" or \"168 h\"",
                             param=f"{k}.period")
        period = Qty(d.period, "s", f"{k}.period", positive=True)
        starts, flows = [], []
        for j, row in enumerate(d.schedule):
            if len(row) != 2:
                raise InputError(f"{k}.schedule[{j}]: write [\"start\", \"flow\"], e.g. [\"6 h\", "
                                 "\"8 m3/min FAD\"]", param=f"{k}.schedule")
            starts.append(Qty(row[0], "s", f"{k}.schedule[{j}]", nonnegative=True))
            flows.append(sc * F(row[1], f"{k}.schedule[{j}]"))
        try:
            return ScheduleDemand(period, starts, flows)
        except InputError as exc:
            raise InputError(f"{k}.schedule: {exc.message}", param=f"{k}.schedule") from None
    return _csv_demand(d, k, F, Qty, base_dir, sc)


def _csv_demand(d: DemandIn, k: str, F: Any, Qty: Any, base_dir: Path | None, sc: float) -> Demand:
    import numpy as np
    import pandas as pd

    path = Path(str(d.csv))
    if not path.is_absolute() and base_dir is not None:
        path = base_dir / path
    if not path.exists():
        raise InputError(f"{k}.csv: file {str(path)!r} not found", param=f"{k}.csv")
    if d.flow_unit is None:
        raise InputError(f"{k}.flow_unit: say the unit of the flow column, e.g. \"m3/min FAD\" or \"kg/s\"",
                         param=f"{k}.flow_unit")
    try:
        df = pd.read_csv(path, engine="pyarrow") if path.stat().st_size > 1e6 else pd.read_csv(path)
    except Exception as exc:
        raise InputError(f"{k}.csv: cannot read {str(path)!r}: {exc}", param=f"{k}.csv") from None
    tc = d.time_column or df.columns[0]
    fc = d.flow_column or (df.columns[1] if len(df.columns) > 1 else None)
    for col, key in ((tc, "time_column"), (fc, "flow_column")):
        if col is None or col not in df.columns:
            raise InputError(f"{k}.{key}: column {col!r} not in {str(path)!r} (columns: "
                             f"{', '.join(map(str, df.columns))})", param=f"{k}.{key}")
    t_scale = Qty(f"1 {d.time_unit}", "s", f"{k}.time_unit", positive=True)
    f_scale = F(f"1 {d.flow_unit}", f"{k}.flow_unit")
    t = pd.to_numeric(df[tc], errors="coerce").to_numpy(dtype=float) * t_scale
    f = pd.to_numeric(df[fc], errors="coerce").to_numpy(dtype=float) * f_scale * sc
    bad = ~np.isfinite(t) | ~np.isfinite(f)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise InputError(f"{k}.csv: row {i + 2} of {path.name} is not numeric", param=f"{k}.csv")
    try:
        return SeriesDemand(t, f, repeat=d.repeat)
    except InputError as exc:
        raise InputError(f"{k}.csv: {exc.message}", param=f"{k}.csv") from None


def _leaks(lk: LeaksIn, demand: Demand, duration: float, P: Any, F: Any, Qty: Any, T: float,
           p_top: float) -> tuple[float, str]:
    given = [x for x in ("fraction", "flow", "hole_diameter") if getattr(lk, x) is not None]
    if len(given) != 1:
        raise InputError(f"leaks: give exactly one of fraction, flow or hole_diameter (got "
                         f"{', '.join(given) or 'none'})", param="leaks")
    if lk.hole_diameter is not None:
        dia = Qty(lk.hole_diameter, "m", "leaks.hole_diameter", positive=True)
        if lk.holes < 1:
            raise InputError("leaks.holes must be at least 1", param="leaks.holes")
        try:
            k = lk.holes * choked_leak_coefficient(dia, float(lk.discharge_coefficient), T)
        except InputError as exc:
            raise InputError(f"leaks.{exc.param}: {exc.message}", param=f"leaks.{exc.param}") from None
        return k, f"{lk.holes} hole(s) of {lk.hole_diameter}, C_d = {lk.discharge_coefficient}"
    p_ref = P(lk.reference_pressure, "leaks.reference_pressure") if lk.reference_pressure else p_top
    if lk.flow is not None:
        q = F(lk.flow, "leaks.flow")
        return q / p_ref, f"{lk.flow} at {lk.reference_pressure or 'the top cut-out pressure'}"
    frac = _fraction(str(lk.fraction), "leaks.fraction")
    mean = demand.mean(min(duration, 366 * 86400.0))
    q = frac / (1.0 - frac) * mean
    return q / p_ref, (f"leaks = {frac:.1%} of (demand + leaks) at "
                       f"{lk.reference_pressure or 'the top cut-out pressure'}")


def load_case(path: str | Path) -> SystemCase:
    """Read a system case from a TOML file."""
    p = Path(path)
    if not p.exists():
        raise InputError(f"case file {str(p)!r} not found", param="case")
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{p.name} is not valid TOML: {exc}", param="case") from None
    return parse_case(data, base_dir=p.parent)
