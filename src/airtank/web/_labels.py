"""Labels, help texts (with units) and choices of the fields of the workflow forms
(``/workflow/{kind}``), read from the places that define the case keys:

* enumerations from the case schemas (``Literal[...]`` of the pydantic models in
  :mod:`airtank.system.case`, :mod:`airtank.vehicle.case`, :mod:`airtank.cases.schema`, the
  ``enum`` of their ``json_schema_extra``, the choices of :data:`airtank.params.TABLE`) and, for
  the applications (brake, recovery, CAES), the ``'a' | 'b'`` alternatives of their functions'
  documented parameters;
* help texts from the schema's ``Field(description=...)``, the parameter table
  (:data:`airtank.params.TABLE`), the ``Parameters`` section of the application functions
  (:func:`airtank.apps.brake.brake`...), and for the system and vehicle cases (whose schemas
  carry no descriptions) the table :data:`HELP` below, keyed by ``(kind, "table.key")``;
  ``tests/test_web_forms.py`` checks that every key of those schemas has an entry, so the table
  cannot go stale.

>>> d = describe("system", ["compressor", 0, "control"])
>>> d["label"], d["choices"]
('Control', ['load_unload', 'start_stop', 'modulation', 'vsd', 'modulation_unload', 'variable_displacement', 'centrifugal'])
>>> describe("system", ["compressor", 0, "power_unloaded"])["help"]
"Electric power while running unloaded, e.g. '12 kW' (default 25 % of loaded)."
"""

from __future__ import annotations

import functools
import re
import types
import typing
from typing import Any, Literal

__all__ = ["HELP", "describe", "humanise", "schema_keys"]

#: words written in capitals (or otherwise) in a label
_WORDS = {"fad": "FAD", "co2": "CO₂", "csv": "CSV", "vsd": "VSD", "p": "p", "t": "t", "hp": "HP", "lp": "LP",
          "spc": "SPC", "id": "ID"}


def humanise(key: str) -> str:
    """A label from a key: ``power_unloaded`` -> 'Power unloaded', ``T_supply`` -> 'T supply'."""
    words = [w for w in re.split(r"[_\-]+", key) if w]
    out = [_WORDS.get(w.lower(), w) if w.lower() in _WORDS or not w[:1].isupper() else w for w in words]
    if out and out[0] == out[0].lower() and out[0] not in ("p", "t"):
        out[0] = out[0][:1].upper() + out[0][1:]
    return " ".join(out)


_S = "system"
_V = "vehicle"
#: help of the keys of the system and vehicle cases (their schemas have no descriptions)
HELP: dict[tuple[str, str], str] = {
    (_S, "title"): "Title of the case (report heading).",
    (_S, "site.atmospheric_pressure"): "Atmospheric pressure at the site, e.g. '1.01325 bar(a)' (default 1 atm).",
    (_S, "site.ambient_temperature"): "Ambient (intake) temperature, e.g. '20 degC': the FAD reference state.",
    (_S, "receiver.volume"): "Receiver volume, e.g. '2 m3' or '500 L'.",
    (_S, "receiver.temperature"): "Air temperature in the receiver (isothermal), e.g. '25 degC' (default ambient).",
    (_S, "receiver.initial_pressure"): "Pressure at t = 0, e.g. '7 bar(g)' (default the highest cut-out).",
    (_S, "compressor.name"): "Name of the machine (used by [sequencer] order and in the plots).",
    (_S, "compressor.control"): "Capacity control: load/unload, start/stop, modulation (inlet throttle), "
                                "modulation with unload, variable displacement, variable speed (vsd) or "
                                "centrifugal (inlet guide vanes, blow-off).",
    (_S, "compressor.fad"): "Free air delivery at full load, e.g. '7.5 m3/min FAD' or '265 scfm'.",
    (_S, "compressor.power_loaded"): "Electric power while loaded (at full flow), e.g. '45 kW'.",
    (_S, "compressor.power_unloaded"): "Electric power while running unloaded, e.g. '12 kW' (default 25 % of "
                                       "loaded).",
    (_S, "compressor.load_pressure"): "Cut-in pressure: the machine loads below it, e.g. '6.5 bar(g)'.",
    (_S, "compressor.unload_pressure"): "Cut-out pressure: the machine unloads above it, e.g. '7.5 bar(g)'.",
    (_S, "compressor.run_on_time"): "Time it runs unloaded before stopping, e.g. '10 min' ('inf' = never stops).",
    (_S, "compressor.blowdown_time"): "Time the unloaded power takes to decay after unloading, e.g. '45 s'.",
    (_S, "compressor.min_load_time"): "Shortest loaded period, e.g. '20 s'.",
    (_S, "compressor.start_time"): "Delay from start to delivering air, e.g. '10 s'.",
    (_S, "compressor.max_starts_per_hour"): "Motor starts allowed per hour (a number, e.g. 6).",
    (_S, "compressor.min_flow"): "Lowest delivery of a modulating or VSD machine, e.g. '2 m3/min FAD'.",
    (_S, "compressor.full_flow_pressure"): "Modulation: pressure at which delivery starts to fall, e.g. "
                                           "'7 bar(g)'.",
    (_S, "compressor.min_flow_pressure"): "Modulation: pressure at which delivery reaches min_flow, e.g. "
                                          "'7.5 bar(g)'.",
    (_S, "compressor.power_at_min_flow"): "Electric power at min_flow, e.g. '20 kW'.",
    (_S, "compressor.power_curve"): "Power against delivery: rows of [flow, power], e.g. "
                                    "[[\"2 m3/min FAD\", \"15 kW\"], ...].",
    (_S, "compressor.initial_state"): "State at t = 0: off, loaded or unloaded (default from the pressure).",
    (_S, "sequencer.order"): "Machine names by priority: the n-th gets the band lowered by n x step.",
    (_S, "sequencer.load_pressure"): "Cut-in pressure of the first machine, e.g. '6.5 bar(g)'.",
    (_S, "sequencer.unload_pressure"): "Cut-out pressure of the first machine, e.g. '7.5 bar(g)'.",
    (_S, "sequencer.step"): "Pressure step between machines of the cascade, e.g. '0.2 bar'.",
    (_S, "demand.name"): "Name of the demand (in the report).",
    (_S, "demand.flow"): "Constant demand, e.g. '4 m3/min FAD' (or give a schedule or a CSV).",
    (_S, "demand.schedule"): "Steps of [start time, flow], e.g. [[\"0 h\", \"2 m3/min FAD\"], "
                             "[\"6 h\", \"7 m3/min FAD\"]]; repeats every period.",
    (_S, "demand.period"): "Period of the schedule, e.g. '1 d'.",
    (_S, "demand.csv"): "CSV file of a logged demand (next to the case file).",
    (_S, "demand.time_column"): "Column of the CSV with the time.",
    (_S, "demand.flow_column"): "Column of the CSV with the flow.",
    (_S, "demand.time_unit"): "Unit of the CSV time column, e.g. 's' or 'min'.",
    (_S, "demand.flow_unit"): "Unit of the CSV flow column, e.g. 'm3/min FAD'.",
    (_S, "demand.repeat"): "Repeat the CSV series when the run is longer.",
    (_S, "demand.scale"): "Factor on this demand (a number, e.g. 1.2).",
    (_S, "demand.at"): "Where the demand draws: the primary receiver or the secondary one.",
    (_S, "secondary.volume"): "Secondary receiver volume, e.g. '1 m3'.",
    (_S, "secondary.pressure_drop"): "Pipe pressure drop from the primary at design_flow, e.g. '0.3 bar'.",
    (_S, "secondary.design_flow"): "Flow at which the pressure drop applies, e.g. '6 m3/min FAD'.",
    (_S, "secondary.leak_flow"): "Leak flow of the secondary network, e.g. '0.5 m3/min FAD'.",
    (_S, "secondary.leak_reference_pressure"): "Pressure at which leak_flow applies, e.g. '6 bar(g)'.",
    (_S, "leaks.fraction"): "Leaks as a fraction of demand + leaks, e.g. '20 %'.",
    (_S, "leaks.flow"): "Leak flow at reference_pressure, e.g. '1 m3/min FAD'.",
    (_S, "leaks.reference_pressure"): "Pressure at which the leak flow applies, e.g. '7 bar(g)'.",
    (_S, "leaks.hole_diameter"): "Equivalent leak hole diameter, e.g. '3 mm' (choked flow).",
    (_S, "leaks.holes"): "Number of such holes (a whole number).",
    (_S, "leaks.discharge_coefficient"): "Discharge coefficient of the holes (a number, default 0.61).",
    (_S, "network.min_pressure"): "End-use pressure requirement, e.g. '6 bar(g)' (default the lowest cut-in).",
    (_S, "network.pipe_pressure_drop"): "Pipe pressure drop to the end use at pipe_design_flow, e.g. '0.2 bar'.",
    (_S, "network.pipe_design_flow"): "Flow at which the pipe pressure drop applies, e.g. '8 m3/min FAD'.",
    (_S, "simulation.duration"): "Simulated time, e.g. '1 d' or '8 h'.",
    (_S, "simulation.output_step"): "Time step of the output series, e.g. '10 s'.",
    (_S, "economics.energy_price"): "Price of electricity, e.g. '0.15 EUR/kWh'.",
    (_S, "economics.co2_intensity"): "CO₂ per kWh of electricity, e.g. '0.2958 kg/kWh'.",
    (_S, "study.receiver_volumes"): "Receiver volumes to compare, e.g. [\"1 m3\", \"3 m3\", \"5 m3\"].",
    (_S, "study.pressure_reductions"): "Pressure reductions to study, e.g. [\"0.25 bar\", \"0.5 bar\"] (air and energy saved vs the ERR rule).",
    (_S, "scenario"): "What-if scenarios: each a name and overrides of the base case, e.g. receiver.volume = '5 m3'.",
    (_S, "compressor.setpoint"): "PI pressure setpoint of a VSD, e.g. '7 bar(g)'.",
    (_S, "compressor.proportional_band"): "PI proportional band: pressure error over the whole speed range, e.g. '0.5 bar'.",
    (_S, "compressor.integral_time"): "PI integral time, e.g. '20 s'.",
    (_S, "sequencer.mode"): "Sequencer mode: 'cascade' (bands stepped by priority) or 'shared_band'.",
    (_S, "sequencer.start_delay"): "Shared band: delay before the next machine loads, e.g. '10 s'.",
    (_S, "sequencer.stop_delay"): "Shared band: delay before the last loaded machine unloads, e.g. '10 s'.",
    (_S, "sequencer.rotation_period"): "Shared band: period of the rotation of the order, e.g. '168 h'.",
    (_S, "demand.regulated"): "Whether the end use has a pressure regulator (false: flow follows the pressure).",
    (_S, "demand.reference_pressure"): "Unregulated demand: pressure at which its flow is given, e.g. '7 bar(g)'.",
    (_S, "treatment.name"): "Name of the dryer or filter.",
    (_S, "treatment.kind"): "Kind: refrigerated, heatless, heated, hoc or filter.",
    (_S, "treatment.rated_flow"): "Rated flow, e.g. '10 m3/min FAD'.",
    (_S, "treatment.pressure_drop"): "Pressure drop at the rated flow, e.g. '0.2 bar'.",
    (_S, "treatment.purge"): "Purge air: a share of the rated flow, e.g. '15 %', or a flow.",
    (_S, "treatment.power"): "Electrical power, e.g. '1.5 kW'.",
    (_S, "treatment.dew_point"): "Stated pressure dew point, e.g. '3 degC' (reported, not simulated).",
    # vehicle
    (_V, "kind"): "Case kind ('vehicle').",
    (_V, "title"): "Title of the case (report heading).",
    (_V, "site.atmospheric_pressure"): "Atmospheric pressure, e.g. '1.01325 bar(a)' (default 1 atm).",
    (_V, "site.ambient_temperature"): "Ambient temperature, e.g. '20 degC'.",
    (_V, "vehicle.name"): "Name of the vehicle.",
    (_V, "vehicle.mass"): "Total mass with rider and load, e.g. '120 kg'.",
    (_V, "vehicle.wheel_diameter"): "Driven wheel diameter, e.g. '20 in' or '0.5 m'.",
    (_V, "vehicle.rolling_coefficient"): "Rolling-resistance coefficient (a number, e.g. 0.01).",
    (_V, "vehicle.drag_area"): "Drag area Cd·A, e.g. '0.5 m2' (or drag_coefficient and frontal_area).",
    (_V, "vehicle.drag_coefficient"): "Aerodynamic drag coefficient Cd (a number, e.g. 0.9).",
    (_V, "vehicle.frontal_area"): "Frontal area, e.g. '0.6 m2'.",
    (_V, "vehicle.air_density"): "Air density for the drag, e.g. '1.2 kg/m3' (default from the site).",
    (_V, "vehicle.rotating_mass_factor"): "Factor on the mass for rotating inertia (a number, e.g. 1.05).",
    (_V, "vehicle.wind"): "Head wind speed, e.g. '10 km/h'.",
    (_V, "transmission.kind"): "Kind of transmission (chain, belt, gear...).",
    (_V, "transmission.ratio"): "Motor turns per wheel turn, e.g. '57/19' or 3.",
    (_V, "transmission.efficiency"): "Transmission efficiency (a number, e.g. 0.97).",
    (_V, "motor.name"): "Name of the air motor.",
    (_V, "motor.max_power"): "Rated shaft power, e.g. '250 W'.",
    (_V, "motor.stall_torque"): "Torque at zero speed, e.g. '17.2 N*m'.",
    (_V, "motor.free_speed"): "Speed without load, e.g. '556 rpm'.",
    (_V, "motor.consumption"): "Air consumption at max power, e.g. '6 L/s ANR'.",
    (_V, "motor.displacement"): "Swept volume per revolution, e.g. '0.1 L'.",
    (_V, "motor.filling"): "Filling factor of the displacement (a number, default 0.6).",
    (_V, "motor.flow_efficiency"): "Flow efficiency (a number, default 0.9).",
    (_V, "motor.reference_pressure"): "Supply pressure of the rated data, e.g. '6.3 bar(g)'.",
    (_V, "motor.correction"): "Correction table: rows of pressure with speed, torque, air (and power) factors.",
    (_V, "cylinder.name"): "Name of the cylinder.",
    (_V, "cylinder.bore"): "Cylinder bore, e.g. '50 mm'.",
    (_V, "cylinder.stroke"): "Stroke, e.g. '60 mm'.",
    (_V, "cylinder.rod"): "Piston-rod diameter, e.g. '12 mm'.",
    (_V, "cylinder.dead_volume"): "Dead (clearance) volume, e.g. '5 cm3'.",
    (_V, "cylinder.double_acting"): "Both sides of the piston work.",
    (_V, "cylinder.cylinders"): "Number of cylinders (a whole number).",
    (_V, "cylinder.cutoff"): "Admission cut-off as a fraction of the stroke (a number, e.g. 0.3).",
    (_V, "cylinder.inlet_closes"): "Crank angle at which the inlet closes, e.g. '90 deg'.",
    (_V, "cylinder.expansion"): "Expansion process: adiabatic, isothermal or polytropic.",
    (_V, "cylinder.n"): "Polytropic index of the expansion (a number in [1, 1.4]).",
    (_V, "cylinder.connecting_rod"): "Connecting-rod length, e.g. '120 mm'.",
    (_V, "cylinder.mechanical_efficiency"): "Mechanical efficiency (a number, default 1).",
    (_V, "cylinder.free_speed"): "Speed without load, e.g. '600 rpm'.",
    (_V, "cylinder.max_pressure"): "Highest admission pressure, e.g. '10 bar(g)'.",
    (_V, "pedal.power"): "Rider's pedalling power, e.g. '100 W'.",
    (_V, "heater.source"): "Heat source (ambient, burner...).",
    (_V, "heater.effectiveness"): "Heat-exchanger effectiveness (a number in [0, 1]).",
    (_V, "heater.temperature"): "Source temperature, e.g. '80 degC'.",
    (_V, "heater.burner_efficiency"): "Burner efficiency (a number, default 1).",
    (_V, "regen.efficiency"): "Efficiency of regenerative braking into the tank (a number).",
    (_V, "regen.max_pressure"): "Highest pressure regeneration charges to, e.g. '300 bar(g)'.",
    (_V, "regen.max_power"): "Largest regenerated power, e.g. '2 kW'.",
    (_V, "regen.process"): "Compression process of the regeneration: adiabatic or isothermal.",
    (_V, "tank.volume"): "Volume of one tank, e.g. '9 L'.",
    (_V, "tank.count"): "Number of tanks (a whole number).",
    (_V, "tank.pressure"): "Filling pressure, e.g. '250 bar(g)'.",
    (_V, "tank.temperature"): "Initial gas temperature, e.g. '20 degC' (default ambient).",
    (_V, "tank.thermal"): "Thermal model of the tank: isothermal, adiabatic or heat-transfer.",
    (_V, "tank.gas"): "Gas model: real, ideal or auto.",
    (_V, "tank.vessel"): "Vessel geometry SPEC for heat transfer, e.g. 'D=0.2 m, L=0.5 m, wall=5 mm'.",
    (_V, "tank.outer_heat_transfer"): "Outer heat-transfer coefficient, e.g. '5 W/(m^2*K)'.",
    (_V, "regulator.set_pressure"): "Regulated (motor supply) pressure, e.g. '6.3 bar(g)'.",
    (_V, "regulator.min_drop"): "Least pressure drop across the regulator, e.g. '1 bar'.",
    (_V, "regulator.capacity"): "Flow capacity as a component SPEC, e.g. 'C=2 dm3/(s*bar), b=0.3'.",
    (_V, "buffer.volume"): "Low-pressure buffer tank volume, e.g. '2 L'.",
    (_V, "valve.component"): "Throttle valve as a component SPEC, e.g. 'C=1 dm3/(s*bar), b=0.3'.",
    (_V, "profile.speed"): "Constant cruising speed, e.g. '15 km/h'.",
    (_V, "profile.grade"): "Road grade, e.g. '2 %'.",
    (_V, "profile.cycle"): "Drive cycle: rows of [time, speed], e.g. [[\"0 s\", \"0 km/h\"], [\"10 s\", \"15 km/h\"]].",
    (_V, "profile.standard"): "A standard drive cycle by name (instead of cycle).",
    (_V, "profile.repeat"): "Repeat the cycle until the tank is empty.",
    (_V, "profile.name"): "Name of the profile.",
    (_V, "ebike.battery"): "Battery energy of the electric comparison, e.g. '400 W*h'.",
    (_V, "ebike.efficiency"): "Battery-to-wheel efficiency (a number, default 0.8).",
    (_V, "ebike.speed"): "Speed of the comparison, e.g. '25 km/h'.",
    (_V, "simulation.t_max"): "Longest simulated time, e.g. '2 h' (default until the tank is empty).",
    (_V, "simulation.points"): "Output samples (a whole number, default 400).",
}
# [engine] shares the keys of [cylinder] (PistonIn)
HELP.update({(_V, "engine." + k[len("cylinder."):]): v for (kd, k), v in list(HELP.items())
             if kd == _V and k.startswith("cylinder.")})
#: keys of array tables the vehicle schema models as rows of a sub-table
HELP.update({(_V, f"motor.correction.{k}"): f"{k.capitalize()} of the row." for k in
             ("pressure", "speed", "torque", "air", "power")})


#: keys of a case parsed by a shared parameter of :data:`airtank.params.TABLE` (its choices)
_SHARED = {"vehicle": {"tank.gas": "gas"}}
#: keys naming a thermal model of the registry (:mod:`airtank.sim.thermal`), with its context
_THERMAL = {"vehicle": {"tank.thermal": "vehicle"}}

_GENERIC = {"kind": "Kind of the case.", "title": "Title of the case (report heading).",
            "description": "Description of the case (in the report).",
            "scenario": "What the engine runs: discharge, charge, charge-discharge or transfer.",
            "step.scenario": "What this step runs: discharge, charge, charge-discharge or transfer.",
            "step.name": "Name of the step.", "name": "Name of the run.",
            "sweep.vary": "Grid axes 'name=lo..hi UNIT:n[:log]', e.g. [\"volume=20..200 L:4:log\", "
                          "\"outlet.d=2..5 mm:3\"] (the first varies slowest).",
            "sweep.dist": "Sampled parameters 'name=normal(mean, sd) UNIT' | uniform(lo, hi) | "
                          "triangular(lo, mode, hi), e.g. [\"outlet.b=uniform(0.25, 0.35)\"].",
            "sweep.sample": "How many parameter sets are drawn: 'monte-carlo:N' or 'lhs:N'.",
            "sweep.seed": "Seed of the random draws (a whole number: the same seed, the same sample)."}
#: keys every case kind may have at its top
_TOP = {"kind": "Kind of the case (which workflow runs it).", "title": "Title of the case (report heading).",
        "description": "Description of the case (in the report)."}


def _models() -> dict[str, Any]:
    from ..cases.schema import EngineCaseIn
    from ..system.case import CaseIn as SystemIn
    from ..vehicle.case import CaseIn as VehicleIn

    return {"system": SystemIn, "vehicle": VehicleIn, "engine": EngineCaseIn}


def _model_of(ann: Any) -> Any:
    """The pydantic model inside an annotation (``X | None``, ``list[X]``), else None."""
    from pydantic import BaseModel

    if isinstance(ann, type) and issubclass(ann, BaseModel):
        return ann
    for a in typing.get_args(ann):
        m = _model_of(a)
        if m is not None:
            return m
    return None


def _literal(ann: Any) -> list[str] | None:
    if typing.get_origin(ann) is Literal:
        return [str(a) for a in typing.get_args(ann)]
    if typing.get_origin(ann) in (typing.Union, types.UnionType):
        for a in typing.get_args(ann):
            lit = _literal(a)
            if lit:
                return lit
    return None


_SECOND = {"p0_2": "p0", "T0_2": "T0", "volume_2": "volume", "vessel_2": "vessel"}


def sweep_scenario_keys(scenario: Any) -> list[str] | None:
    """The keys a sweep case of ``scenario`` may write next to ``[sweep]``: the parameters of the
    engine function it runs (:func:`airtank.sweep.spec` refuses others); None if unknown."""
    import inspect

    from ..sim import api
    from ..sweep.spec import SCENARIOS

    fn = SCENARIOS.get(str(scenario).strip().lower())
    if fn is None:
        return None
    return [k for k in inspect.signature(getattr(api, fn)).parameters if k != "points"]


def _sweep_keys() -> dict[str, dict[str, Any]]:
    """A sweep case: ``scenario``, the engine function's keyword parameters, ``[sweep]``."""
    import inspect

    from .. import params
    from ..sim import api, thermal
    from ..sweep.spec import SCENARIOS, SWEEP_KEYS

    engine = schema_keys("engine")
    flat = {k.rsplit(".", 1)[-1]: v for k, v in engine.items() if v.get("help")}
    out: dict[str, dict[str, Any]] = {"scenario": {"help": _GENERIC["scenario"], "choices": list(SCENARIOS),
                                                   "type": "str"}}
    for fn in dict.fromkeys(SCENARIOS.values()):
        for name, prm in inspect.signature(getattr(api, fn)).parameters.items():
            if name == "points" or name in out:
                continue
            base = _SECOND.get(name, name)
            p = params.TABLE.get(base)
            hlp = p.help if p else (flat.get(base) or {}).get("help")
            if hlp and name in _SECOND:
                hlp = "Second tank: " + hlp[:1].lower() + hlp[1:]
            choices = list(thermal.names("engine")) if base == "thermal" else (
                list(dict.fromkeys(p.choices.values())) if p and p.choices else None)
            kinds = {"number": "float", "integer": "int"}
            typ = kinds.get(p.kind, "str") if p else "bool" if isinstance(prm.default, bool) else "str"
            out[name] = {"help": hlp, "choices": choices, "type": typ}
    for k in SWEEP_KEYS:
        out[f"sweep.{k}"] = {"help": _GENERIC[f"sweep.{k}"], "choices": None,
                             "type": "array" if k in ("vary", "dist") else "int" if k == "seed" else "str"}
    return out


def _type(ann: Any) -> str:
    """The form type of an annotation: bool, int, float, array or str (text with a unit)."""
    args = [a for a in typing.get_args(ann) if a is not type(None)] if typing.get_origin(ann) in (
        typing.Union, types.UnionType) else [ann]
    if any(a is str or typing.get_origin(a) is Literal for a in args):
        return "str"
    if any(typing.get_origin(a) is list for a in args):
        return "array"
    for t in (bool, int, float):
        if any(a is t for a in args):
            return "float" if t is int and float in args else t.__name__
    return "str"


def _app_functions(kind: str) -> list[Any]:
    """The functions an application case runs (their signatures and documented parameters)."""
    from ..apps import brake, caes, recovery

    fns: dict[str, list[Any]] = {"brake": [brake.brake], "recovery": [recovery.recovery],
                                 "caes": [caes.caes, caes.cavern]}
    return fns[kind]


def _app_type(kind: str, key: str) -> str:
    """The form type of an application keyword, from its default in the function's signature."""
    import inspect

    for fn in _app_functions(kind):
        prm = inspect.signature(fn).parameters.get(key)
        if prm is not None and prm.default is not inspect.Parameter.empty and prm.default is not None:
            d = prm.default
            return "bool" if isinstance(d, bool) else "int" if isinstance(d, int) else "str"
    return "str"


@functools.lru_cache(maxsize=8)
def schema_keys(kind: str) -> dict[str, dict[str, Any]]:
    """Every key of a kind's case schema as ``"table.key"`` (``"key"`` at the top) ->
    ``{help, choices}`` from the schema alone (help None where it has none)."""
    from .. import params

    out: dict[str, dict[str, Any]] = {}
    models = _models()
    if kind == "sweep":
        return _sweep_keys()
    if kind in models:
        def walk(model: Any, prefix: str) -> None:
            for name, f in model.model_fields.items():
                key = prefix + (f.alias or name)
                sub = _model_of(f.annotation)
                if sub is not None:
                    walk(sub, key + ".")
                    continue
                extra = f.json_schema_extra if isinstance(f.json_schema_extra, dict) else {}
                enum = extra.get("enum")
                choices = [str(x) for x in enum] if isinstance(enum, list) else _literal(f.annotation)
                out[key] = {"help": f.description, "choices": choices, "type": _type(f.annotation)}
        walk(models[kind], "")
        for key, name in _SHARED.get(kind, {}).items():  # keys parsed by a shared parameter
            out[key]["choices"] = list(dict.fromkeys(params.TABLE[name].choices.values()))
        from ..sim import thermal

        for key, context in _THERMAL.get(kind, {}).items():
            out[key]["choices"] = list(thermal.names(context))
    elif kind in ("brake", "recovery", "caes"):
        for key, (hlp, choices) in _app_docs(kind).items():
            out[f"{kind}.{key}"] = {"help": hlp, "choices": choices, "type": _app_type(kind, key)}
    return out


_ALT = re.compile(r"'([A-Za-z][\w\-]*)'(?:\s*\([^)]*\))?(?=\s*\|)|(?<=\|)\s*'([A-Za-z][\w\-]*)'")


def _choices_in(text: str) -> list[str] | None:
    """The ``'a' | 'b' | 'c'`` alternatives written in a parameter's documentation."""
    if "|" not in text:
        return None
    names = [a or b for a, b in _ALT.findall(text)]
    return list(dict.fromkeys(names)) or None


def _parse_parameters(doc: str) -> dict[str, str]:
    """``name : text`` entries of the numpydoc ``Parameters`` section (``a, b : text`` and
    ``a : x; b : y`` on one line too)."""
    m = re.search(r"Parameters\n\s*-+\n(.*?)(?:\n\s*\n|\Z)", doc, re.S)
    if not m:
        return {}
    out: dict[str, str] = {}
    current: list[str] = []
    for line in m.group(1).splitlines():
        entry = re.match(r"^ {4}(\w[\w ,/]*?) : (.*)$", line)
        if entry:
            parts = re.split(r"; (?=\w+ : )", entry.group(2))
            current = [n.strip() for n in re.split(r"[,/]", entry.group(1)) if n.strip()]
            for n in current:
                out[n] = parts[0].strip()
            for extra in parts[1:]:
                n, _, t = extra.partition(" : ")
                out[n.strip()] = t.strip()
                current.append(n.strip())
        elif current and line.startswith("        "):
            for n in current:
                out[n] += " " + line.strip()
    return out


@functools.lru_cache(maxsize=4)
def _app_docs(kind: str) -> dict[str, tuple[str | None, list[str] | None]]:
    from .. import params
    from ..apps.case import _keys

    docs: dict[str, str] = {}
    for fn in reversed(_app_functions(kind)):  # the first function's text wins
        docs.update(_parse_parameters(fn.__doc__ or ""))
    if kind == "caes":  # run_table's switch between the two functions
        docs.setdefault("plant", "Plant model: 'tank' (a small CAES tank, default) | 'cavern' (a large cavern)")
    generic = {"title": "Title of the case (report heading).",
               "reference": "Reference state of free-air flows (ANR, FAD...), e.g. 'ANR'.",
               "leak_time": "Duration of the idle leak-down check, e.g. '5 min'.",
               "leak_limit": "Largest pressure loss allowed in the leak-down check, e.g. '0.2 bar'.",
               "max_cycles": "Most cycles run while waiting for a steady state (a whole number, default 200).",
               "turbine_efficiency": "Isentropic efficiency of the turbines (a number, e.g. 0.85).",
               "combustor_efficiency": "Efficiency of the combustors (a number, e.g. 0.98)."}
    out: dict[str, tuple[str | None, list[str] | None]] = {}
    for key in sorted(_keys(kind)):
        hlp = docs.get(key) or generic.get(key)
        if hlp is None and key in params.TABLE:
            hlp = params.TABLE[key].help
        if hlp and hlp[:1] in "'[{(":  # the text is only the values: say what they are of
            hlp = f"{humanise(key)}: {hlp}"
        if hlp:
            hlp = hlp[:1].upper() + hlp[1:]
        lists = (hlp or "").lower().startswith(("list", "{"))  # alternatives inside a sub-table
        out[key] = (hlp, None if lists else _choices_in(hlp or ""))
    return out


def _sub_keys(text: str) -> dict[str, str]:
    """The keys of a sub-table written in a parameter's text as ``{name, reservoir [m³ or '30 L'],
    chambers ('4 x 1.2 L'...), ...}`` or ``{delivery: [[pressure, flow], ...]}``: key -> its text."""
    out: dict[str, str] = {}
    for body in re.findall(r"\{((?:[^{}]|\{[^{}]*\})*)\}", text):
        depth, item, items = 0, "", []
        for ch in body:
            if ch == "," and depth == 0:
                items.append(item)
                item = ""
                continue
            depth += 1 if ch in "([{" else -1 if ch in ")]}" else 0
            item += ch
        items.append(item)
        for it in items:
            m = re.match(r"\s*(\w+)\s*:?\s*(.*)$", it, re.S)
            if m:
                name, rest = m.group(1), " ".join(m.group(2).split())
                out.setdefault(name, humanise(name) + (": " + rest if rest else ""))
    return out


def _table_key(path: list[Any]) -> str:
    """``["compressor", 0, "fad"]`` -> ``"compressor.fad"`` (indexes dropped)."""
    return ".".join(str(p) for p in path if not isinstance(p, int))


def describe(kind: str | None, path: list[Any]) -> dict[str, Any]:
    """``{label, help, choices}`` of the field at ``path`` of a case of ``kind`` (help and
    choices None where the schema says nothing)."""
    key = _table_key(path)
    name = str(next((p for p in reversed(path) if not isinstance(p, int)), ""))
    info = schema_keys(kind).get(key, {}) if kind else {}
    hlp = HELP.get((kind or "", key)) or info.get("help") or (_GENERIC.get(key) if info else None) or _TOP.get(key)
    if hlp is None and kind in ("brake", "recovery", "caes"):
        if key.startswith("reference."):
            hlp = "A note on where the example's values come from (the run does not read it)."
        elif key.count(".") == 2:  # a key of a sub-table documented in its parameter's text
            hlp = _sub_keys(schema_keys(kind).get(key.rsplit(".", 1)[0], {}).get("help") or "").get(name)
    return {"label": humanise(name), "help": hlp, "choices": info.get("choices")}
