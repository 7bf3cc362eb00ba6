"""TOML case files for the vehicle model: schema (pydantic) and conversion to SI.

Every quantity is a string with its unit (``"120 kg"``, ``"20 in"``, ``"15 km/h"``,
``"17.2 N*m"``, ``"556 rpm"``, ``"6 L/s ANR"``); pressures say gauge or absolute
(``"250 bar(g)"``); dimensionless numbers (efficiencies, coefficients) may be plain
numbers.  Unknown keys are refused and every error names the TOML key.  See
``examples/vehicle-*.toml``.

>>> data = {
...     "vehicle": {"mass": "120 kg", "wheel_diameter": "20 in", "rolling_coefficient": 0.01},
...     "transmission": {"ratio": "57/19", "efficiency": 0.97},
...     "motor": {"max_power": "250 W", "stall_torque": "17.2 N*m", "consumption": "6 L/s ANR"},
...     "tank": {"volume": "9 L", "count": 2, "pressure": "250 bar(g)"},
...     "regulator": {"set_pressure": "6.3 bar(g)"},
...     "profile": {"speed": "15 km/h"}}
>>> case = parse_case(data)
>>> round(case.transmission.ratio, 12), round(case.body.wheel_diameter, 4), round(case.tank.V, 12)
(3.0, 0.508, 0.018)
>>> data["vehicle"]["mass"] = "120"
>>> parse_case(data)
Traceback (most recent call last):
...
airtank.errors.InputError: vehicle.mass: '120' has no unit: write it with one, e.g. '120 kg'
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, ValidationError

from airtank import params, units
from airtank.constants import P_ATM_DEFAULT, T_AMB_DEFAULT
from airtank.errors import AirtankError, InputError

from .heater import Heater
from .model import (
    BufferTank,
    HighPressureTank,
    Regen,
    Regulator,
    VehicleBody,
    VehicleResult,
    simulate,
)
from .motor import ATLAS_COPCO, AirMotor, CorrectionTable
from .profile import SpeedProfile
from .transmission import Transmission

__all__ = ["VehicleCase", "load_case", "parse_case", "run_case", "run_vehicle"]

Q = str
Num = str | float | int


class _M(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)


class SiteIn(_M):
    atmospheric_pressure: Q | None = None
    ambient_temperature: Q | None = None


class VehicleIn(_M):
    name: str | None = None
    mass: Q
    wheel_diameter: Q
    rolling_coefficient: Num = 0.01
    drag_area: Q | None = None
    drag_coefficient: Num | None = None
    frontal_area: Q | None = None
    air_density: Q | None = None
    rotating_mass_factor: Num = 1.0
    wind: Q | None = None


class TransmissionIn(_M):
    kind: str | None = None
    ratio: Num
    efficiency: Num = 0.97


class CorrectionRow(_M):
    pressure: Q
    speed: Num
    torque: Num
    air: Num
    power: Num | None = None


class MotorIn(_M):
    name: str | None = None
    max_power: Q | None = None
    stall_torque: Q | None = None
    free_speed: Q | None = None
    consumption: Q | None = None
    displacement: Q | None = None
    filling: Num = 0.6
    flow_efficiency: Num = 0.9
    reference_pressure: Q | None = None
    correction: list[CorrectionRow] | None = None


class PistonIn(_M):
    """[cylinder] (the air bike's cylinder and crank, Fig. 14) or [engine] (a converted piston
    engine, Fig. 17)."""

    name: str | None = None
    bore: Q
    stroke: Q
    rod: Q | None = None
    dead_volume: Q | None = None
    double_acting: bool | None = None
    cylinders: int = 1
    cutoff: Num | None = None
    inlet_closes: Q | None = None
    expansion: str = "adiabatic"
    n: Num | None = None
    connecting_rod: Q | None = None
    mechanical_efficiency: Num = 1.0
    free_speed: Q
    max_pressure: Q | None = None


class PedalIn(_M):
    power: Q


class HeaterIn(_M):
    source: str
    effectiveness: Num
    temperature: Q
    burner_efficiency: Num = 1.0


class RegenIn(_M):
    efficiency: Num
    max_pressure: Q
    max_power: Q | None = None
    process: str = "adiabatic"


class TankIn(_M):
    volume: Q
    count: int = 1
    pressure: Q
    temperature: Q | None = None
    thermal: str = "isothermal"
    gas: str = "real"
    vessel: Q | None = None
    outer_heat_transfer: Q | None = None


class RegulatorIn(_M):
    set_pressure: Q
    min_drop: Q | None = None
    capacity: Q | None = None


class BufferIn(_M):
    volume: Q


class ValveIn(_M):
    component: Q


class ProfileIn(_M):
    speed: Q | None = None
    grade: Q | None = None
    cycle: list[list[Q]] | None = None
    standard: str | None = None
    repeat: bool = True
    name: str | None = None


class EbikeIn(_M):
    battery: Q
    efficiency: Num = 0.8
    speed: Q | None = None


class SimulationIn(_M):
    t_max: Q | None = None
    points: int = 400


class CaseIn(_M):
    kind: str | None = None
    title: str | None = None
    site: SiteIn = SiteIn()
    vehicle: VehicleIn
    transmission: TransmissionIn
    motor: MotorIn | None = None
    cylinder: PistonIn | None = None
    engine: PistonIn | None = None
    pedal: PedalIn | None = None
    heater: HeaterIn | None = None
    regen: RegenIn | None = None
    tank: TankIn
    regulator: RegulatorIn
    buffer: BufferIn | None = None
    valve: ValveIn | None = None
    profile: ProfileIn
    ebike: EbikeIn | None = None
    simulation: SimulationIn = SimulationIn()


@dataclass
class VehicleCase:
    """A parsed case: SI parameter objects ready for :func:`~airtank.vehicle.simulate`."""

    title: str
    body: VehicleBody
    transmission: Transmission
    motor: Any  #: AirMotor or PistonMotor
    tank: HighPressureTank
    regulator: Regulator
    profile: SpeedProfile
    valve: Any = None
    buffer: BufferTank | None = None
    ebike: dict[str, float] | None = None
    T_amb: float = T_AMB_DEFAULT
    p_atm: float = P_ATM_DEFAULT
    t_max: float = 86400.0
    points: int = 400
    notes: list[str] = field(default_factory=list)
    speed_override: bool = False
    pedal: float = 0.0
    heater: Heater | None = None
    regen: Regen | None = None


# --- helpers --------------------------------------------------------------------------
def _wrap(key: str, fn: Any, *a: Any, **kw: Any) -> Any:
    try:
        return fn(*a, **kw)
    except AirtankError as exc:
        msg = exc.message
        raise InputError(f"{key}: {msg}", param=key) from None


def _qty(key: str, text: Any, target: str, **kw: Any) -> float:
    t = text
    if isinstance(t, str):
        t = re.sub(r"(?<=\d)\s*Nm\b|\s+Nm\b|\bN\s*m\b|\bN·m\b", " N*m", t)
        t = t.replace("km/h", "km/hour").replace("kph", "km/hour")
    if isinstance(text, str) and not units.parse_number_unit(text, key)[1]:
        num = units.parse_number_unit(text, key)[0]
        raise InputError(f"{key}: {text!r} has no unit: write it with one, e.g. '{num:g} {_EXAMPLE_UNIT.get(target, target)}'",
                         param=key)
    return float(_wrap(key, units.quantity, t, target, key, what=key.split(".")[-1].replace("_", " "), **kw))


_EXAMPLE_UNIT = {"kg": "kg", "m": "m", "m/s": "km/h", "N*m": "N*m", "W": "W", "J": "Wh", "m^3": "L",
                 "m^2": "m2", "revolution/minute": "rpm", "s": "s", "kg/m^3": "kg/m3", "Pa": "bar",
                 "W/(m^2*K)": "W/(m2*K)"}


def _num(key: str, v: Any, lo: float, hi: float, *, lo_open: bool = True) -> float:
    x: float
    if isinstance(v, str):
        s = v.strip()
        try:
            if s.endswith("%"):
                x = float(s[:-1]) / 100.0
            elif "/" in s:
                a, b = s.split("/", 1)
                x = float(a) / float(b)
            else:
                x = float(s)
        except (ValueError, ZeroDivisionError):
            raise InputError(f"{key}: cannot read {v!r} as a number (e.g. '0.97', '97 %' or '57/19')",
                             param=key) from None
    else:
        x = float(v)
    ok = (x > lo if lo_open else x >= lo) and x <= hi and math.isfinite(x)
    if not ok:
        raise InputError(f"{key}: {v!r} is outside {'(' if lo_open else '['}{lo:g}, {hi:g}]", param=key)
    return x


def _grade(key: str, v: Any) -> float:
    if v is None:
        return 0.0
    return _num(key, v, -1.0, 1.0, lo_open=False)


def _pressure(key: str, text: str, p_atm: float) -> float:
    return float(_wrap(key, units.pressure, text, key, p_atm=p_atm, what=key))


def _validation_message(exc: ValidationError) -> InputError:
    err = exc.errors()[0]
    loc = [str(x) for x in err.get("loc", ()) if not isinstance(x, int)]
    key = ".".join(loc) or "case"
    typ = err.get("type", "")
    if typ == "extra_forbidden":
        msg = "unknown key (check the spelling; see examples/vehicle-*.toml)"
    elif typ == "missing" and len(loc) == 1 and loc[0] in CaseIn.model_fields:
        # a whole table is missing: say which table and where to see one
        msg = (f"the case has no [{loc[0]}] table: a vehicle case needs [vehicle], [transmission], "
               "[motor] (or [cylinder] or [engine]), [tank], [regulator] and [profile] (see "
               "examples/vehicle-htb.toml)")
    elif typ == "missing":
        msg = "missing: give it (with its unit)"
    elif "string_type" in typ or "str" in typ:
        msg = f"must be a string with a unit, e.g. \"10 L\" (got {err.get('input')!r})"
    else:
        msg = err.get("msg", "invalid value")
    return InputError(f"{key}: {msg}", param=key)


# --- parsing --------------------------------------------------------------------------
def _obj(table: str, fn: Any, *a: Any, **kw: Any) -> Any:
    """Build a parameter object; its error names the key ``table.param``."""
    try:
        return fn(*a, **kw)
    except AirtankError as exc:
        key = f"{table}.{exc.param}" if exc.param else table
        raise type(exc)(f"{key}: {exc.message}", param=key) from None


def _piston(kind: str, e: PistonIn, p_atm: float) -> Any:
    """[cylinder] or [engine]: a piston drive (airtank.vehicle.piston)."""
    from .piston import PistonMotor, crank_kinematics

    k = kind
    bore = _qty(f"{k}.bore", e.bore, "m", positive=True)
    stroke = _qty(f"{k}.stroke", e.stroke, "m", positive=True)
    crod = _qty(f"{k}.connecting_rod", e.connecting_rod, "m", positive=True) if e.connecting_rod else None
    if e.cutoff is not None and e.inlet_closes is not None:
        raise InputError(f"{k}.cutoff: give either cutoff (fraction of the stroke) or inlet_closes (crank "
                         "angle after the dead centre), not both", param=f"{k}.cutoff")
    cutoff = 1.0
    if e.cutoff is not None:
        cutoff = _num(f"{k}.cutoff", e.cutoff, 0.0, 1.0)
    elif e.inlet_closes is not None:
        ang = _qty(f"{k}.inlet_closes", e.inlet_closes, "degree", positive=True)
        if ang > 180.0:
            raise InputError(f"{k}.inlet_closes: {e.inlet_closes!r} is past the bottom dead centre (180 deg)",
                             param=f"{k}.inlet_closes")
        import math

        cutoff = float(crank_kinematics(math.radians(ang), stroke, crod)[0]) / stroke
    double = e.double_acting if e.double_acting is not None else kind == "cylinder"
    return _obj(k, PistonMotor, bore, stroke,
                _qty(f"{k}.free_speed", e.free_speed, "revolution/minute", positive=True),
                rod=_qty(f"{k}.rod", e.rod, "m", nonnegative=True) if e.rod else 0.0,
                dead_volume=_qty(f"{k}.dead_volume", e.dead_volume, "m^3", nonnegative=True) if e.dead_volume else 0.0,
                double_acting=double, cylinders=e.cylinders, cutoff=cutoff, expansion=e.expansion,
                n=_num(f"{k}.n", e.n, 0.999, 2.0) if e.n is not None else None, connecting_rod=crod,
                mechanical_efficiency=_num(f"{k}.mechanical_efficiency", e.mechanical_efficiency, 0.0, 1.0),
                max_pressure=_pressure(f"{k}.max_pressure", e.max_pressure, p_atm) if e.max_pressure else 11e5,
                p_atm=p_atm, kind="cylinder-crank" if kind == "cylinder" else "piston-engine",
                name=e.name or kind)


def _air_motor(m: MotorIn, p_atm: float, T_amb: float) -> AirMotor:
    """[motor]: an air motor from its data (eqs. 98-103)."""
    table = ATLAS_COPCO
    if m.correction is not None:
        rows = []
        for j, row in enumerate(m.correction):
            k = f"motor.correction[{j}]"
            pg = _pressure(k + ".pressure", row.pressure, p_atm) - p_atm
            rows.append((pg, _num(k + ".speed", row.speed, 0, 10), _num(k + ".torque", row.torque, 0, 10),
                         _num(k + ".air", row.air, 0, 10)))
        rows.sort()
        if m.reference_pressure is None:
            raise InputError("motor.reference_pressure: a custom correction table needs the pressure at "
                             "which its factors are 1, e.g. \"6.3 bar(g)\"", param="motor.reference_pressure")
        pref = _pressure("motor.reference_pressure", m.reference_pressure, p_atm) - p_atm
        table = _wrap("motor.correction", CorrectionTable, tuple(r[0] for r in rows), tuple(r[1] for r in rows),
                      tuple(r[2] for r in rows), tuple(r[3] for r in rows), pref, name="case file table")
    elif m.reference_pressure is not None:
        pref = _pressure("motor.reference_pressure", m.reference_pressure, p_atm) - p_atm
        if abs(pref - ATLAS_COPCO.p_ref_gauge) > 1.0:
            raise InputError(f"motor.reference_pressure: the built-in Atlas Copco table refers to 6.3 bar(g), "
                             f"not {m.reference_pressure!r}; give [[motor.correction]] rows for another "
                             "reference", param="motor.reference_pressure")
    kw: dict[str, Any] = {"table": table, "p_atm": p_atm}
    if m.consumption is not None and m.displacement is not None:
        raise InputError("motor.consumption: give either consumption (data sheet, at maximum power) or "
                         "displacement (eq. 98), not both", param="motor.consumption")
    if m.consumption is not None:
        kw["consumption"] = float(_wrap("motor.consumption", units.mass_flow, m.consumption,
                                        "motor.consumption", p_atm=p_atm, T_amb=T_amb))
    elif m.displacement is not None:
        kw["displacement"] = _qty("motor.displacement", m.displacement, "m^3", positive=True)
        kw["filling"] = _num("motor.filling", m.filling, 0.0, 1.0)
        kw["flow_efficiency"] = _num("motor.flow_efficiency", m.flow_efficiency, 0.0, 1.0)
    else:
        raise InputError("motor.consumption: give the air consumption at maximum power (e.g. \"6 L/s ANR\") "
                         "or the displacement (e.g. \"50 cm3\") for eq. 98", param="motor.consumption")
    T_s = _qty("motor.stall_torque", m.stall_torque, "N*m", positive=True) if m.stall_torque else None
    n0 = _qty("motor.free_speed", m.free_speed, "revolution/minute", positive=True) if m.free_speed else None
    if m.max_power is not None:
        P = _qty("motor.max_power", m.max_power, "W", positive=True)
        if T_s is not None and n0 is not None:
            raise InputError("motor.max_power: give two of max_power, stall_torque and free_speed "
                             "(P_max = π/30·T_s·n_0/4)", param="motor.max_power")
        motor: AirMotor = _wrap("motor", AirMotor.from_power, P, T_s, n0, **kw)
    else:
        if T_s is None or n0 is None:
            raise InputError("motor.stall_torque: give two of max_power, stall_torque and free_speed",
                             param="motor.stall_torque")
        motor = _wrap("motor", AirMotor, T_s, n0, **kw)
    return motor


def parse_case(data: dict[str, Any], *, speed: Any = None) -> VehicleCase:
    """Validate a case dictionary (the parsed TOML) and convert it to SI objects.

    ``speed`` (text with unit or m/s) overrides the profile with a constant speed.
    """
    try:
        c = CaseIn.model_validate(data)
    except ValidationError as exc:
        raise _validation_message(exc) from None
    if c.kind is not None and c.kind != "vehicle":
        raise InputError(f"kind: this is a vehicle case reader; kind = {c.kind!r} belongs elsewhere "
                         "(write kind = \"vehicle\" or leave it out)", param="kind")
    notes: list[str] = []
    p_atm = P_ATM_DEFAULT
    if c.site.atmospheric_pressure is not None:
        key = "site.atmospheric_pressure"  # absolute by definition: the shared rule (airtank.params)
        p_atm = float(_wrap(key, params.parse, "p_atm", str(c.site.atmospheric_pressure).strip(), param=key))
    T_amb = T_AMB_DEFAULT
    if c.site.ambient_temperature is not None:
        key = "site.ambient_temperature"
        T_amb = float(_wrap(key, params.parse, "ambient", c.site.ambient_temperature, param=key))
    # vehicle
    v = c.vehicle
    if v.drag_area is not None and (v.drag_coefficient is not None or v.frontal_area is not None):
        raise InputError("vehicle.drag_area: give either drag_area or drag_coefficient with frontal_area",
                         param="vehicle.drag_area")
    cda = 0.0
    if v.drag_area is not None:
        cda = _qty("vehicle.drag_area", v.drag_area, "m^2", nonnegative=True)
    elif v.drag_coefficient is not None or v.frontal_area is not None:
        if v.drag_coefficient is None or v.frontal_area is None:
            raise InputError("vehicle.drag_coefficient: give both drag_coefficient and frontal_area",
                             param="vehicle.drag_coefficient")
        cda = (_num("vehicle.drag_coefficient", v.drag_coefficient, 0.0, 3.0)
               * _qty("vehicle.frontal_area", v.frontal_area, "m^2", positive=True))
    else:
        notes.append("no aerodynamic drag given (vehicle.drag_area): drag neglected")
    rho_air = (_qty("vehicle.air_density", v.air_density, "kg/m^3", positive=True)
               if v.air_density is not None else p_atm / (287.05 * T_amb))
    body = _wrap("vehicle", VehicleBody,
                 _qty("vehicle.mass", v.mass, "kg", positive=True),
                 _qty("vehicle.wheel_diameter", v.wheel_diameter, "m", positive=True),
                 _num("vehicle.rolling_coefficient", v.rolling_coefficient, 0.0, 0.5, lo_open=False),
                 cda, rho_air, _num("vehicle.rotating_mass_factor", v.rotating_mass_factor, 0.999, 3.0),
                 _qty("vehicle.wind", v.wind, "m/s") if v.wind is not None else 0.0)
    # transmission
    tr = Transmission(_num("transmission.ratio", c.transmission.ratio, 0.0, 1000.0),
                      _num("transmission.efficiency", c.transmission.efficiency, 0.0, 1.0))
    # motor: an air motor, a cylinder with crank, or a converted engine
    drives = [k for k in ("motor", "cylinder", "engine") if getattr(c, k) is not None]
    if len(drives) != 1:
        raise InputError("motor: give exactly one drive: [motor] (an air motor), [cylinder] (a pneumatic "
                         "cylinder with crank, Fig. 14) or [engine] (a converted piston engine, Fig. 17)"
                         + (f"; the case has {', '.join(drives)}" if drives else ""), param="motor")
    if c.motor is None:
        motor: Any = _piston(drives[0], getattr(c, drives[0]), p_atm)
    else:
        motor = _air_motor(c.motor, p_atm, T_amb)
    # tank
    t = c.tank
    vessel = None
    if t.vessel is not None:
        from ..sim.tank import parse_vessel

        vessel = _wrap("tank.vessel", parse_vessel, t.vessel, "tank.vessel")
        if abs(vessel.V - _qty("tank.volume", t.volume, "m^3", positive=True)) > 0.05 * vessel.V:
            notes.append(f"tank.vessel inner volume {vessel.V * 1e3:.3g} L differs from tank.volume; "
                         "the volume is used for the gas, the vessel for heat transfer")
    T0 = float(_wrap("tank.temperature", params.parse, "T0", t.temperature, param="tank.temperature")) \
        if t.temperature is not None else None
    h_out = float(_wrap("tank.outer_heat_transfer", params.parse, "h_out", t.outer_heat_transfer,
                        param="tank.outer_heat_transfer"))
    tank = _wrap("tank", HighPressureTank, _qty("tank.volume", t.volume, "m^3", positive=True),
                 _pressure("tank.pressure", t.pressure, p_atm), T0, t.count, vessel, t.thermal,
                 _wrap("tank.gas", params.parse, "gas", t.gas, param="tank.gas"), h_out)
    # regulator, buffer, valve
    rg = c.regulator
    cap = None
    if rg.capacity is not None:
        from ..flow.spec import component

        cap = _wrap("regulator.capacity", component, rg.capacity)
    if rg.min_drop is None:
        notes.append("regulator.min_drop not given: the regulator holds its set pressure down to a tank "
                     "pressure equal to it")
    reg = _wrap("regulator", Regulator, _pressure("regulator.set_pressure", rg.set_pressure, p_atm),
                float(_wrap("regulator.min_drop", units.pressure_difference, rg.min_drop, "regulator.min_drop",
                            positive=False)) if rg.min_drop is not None else 0.0, cap)
    buffer = BufferTank(_qty("buffer.volume", c.buffer.volume, "m^3", positive=True)) if c.buffer else None
    valve = None
    if c.valve is not None:
        from ..flow.spec import component

        valve = _wrap("valve.component", component, c.valve.component)
    # profile
    pr = c.profile
    if speed is not None:
        sp = _qty("speed", speed, "m/s", positive=True) if isinstance(speed, str) else float(speed)
        profile = _wrap("speed", SpeedProfile.constant, sp, _grade("profile.grade", pr.grade))
    elif sum(x is not None for x in (pr.speed, pr.cycle, pr.standard)) != 1:
        raise InputError("profile: give either speed (constant, e.g. \"15 km/h\"), cycle (a table of "
                         "[\"time\", \"speed\"] rows) or standard (a shipped drive cycle, e.g. \"ECE-15\")",
                         param="profile")
    elif pr.standard is not None:
        from .cycles import standard_cycle

        profile = _wrap("profile.standard", standard_cycle, pr.standard, pr.repeat, _grade("profile.grade", pr.grade))
    elif pr.speed is not None:
        profile = _wrap("profile.speed", SpeedProfile.constant,
                        _qty("profile.speed", pr.speed, "m/s", positive=True), _grade("profile.grade", pr.grade))
    else:
        assert pr.cycle is not None
        ts, vs, gs = [], [], []
        for j, crow in enumerate(pr.cycle):
            k = f"profile.cycle[{j}]"
            if len(crow) not in (2, 3):
                raise InputError(f"{k}: write [\"time\", \"speed\"] or [\"time\", \"speed\", \"grade\"], e.g. "
                                 "[\"10 s\", \"15 km/h\"]", param="profile.cycle")
            ts.append(_qty(k, crow[0], "s", nonnegative=True))
            vs.append(_qty(k, crow[1], "m/s", nonnegative=True))
            gs.append(_grade(k, crow[2]) if len(crow) == 3 else _grade("profile.grade", pr.grade))
        profile = _wrap("profile.cycle", SpeedProfile.cycle, ts, vs, gs, pr.repeat, pr.name or "cycle")
    eb = None
    if c.ebike is not None:
        eb = {"battery_J": _qty("ebike.battery", c.ebike.battery, "J", positive=True),
              "efficiency": _num("ebike.efficiency", c.ebike.efficiency, 0.0, 1.0)}
        if c.ebike.speed is not None:
            eb["speed"] = _qty("ebike.speed", c.ebike.speed, "m/s", positive=True)
    t_max = (float(_wrap("simulation.t_max", params.parse, "t_max", c.simulation.t_max, param="simulation.t_max"))
             if c.simulation.t_max else 86400.0)
    points = int(_wrap("simulation.points", params.parse, "points", c.simulation.points, param="simulation.points"))
    pedal = _qty("pedal.power", c.pedal.power, "W", nonnegative=True) if c.pedal is not None else 0.0
    heater = None
    if c.heater is not None:
        hi = c.heater
        heater = _obj("heater", Heater, hi.source, _num("heater.effectiveness", hi.effectiveness, 0.0, 1.0),
                      float(_wrap("heater.temperature", units.temperature, hi.temperature, "heater.temperature")),
                      _num("heater.burner_efficiency", hi.burner_efficiency, 0.0, 1.0))
        _obj("heater", heater.outlet, T_amb)
    regen = None
    if c.regen is not None:
        ri = c.regen
        regen = _obj("regen", Regen, _num("regen.efficiency", ri.efficiency, 0.0, 1.0),
                     _pressure("regen.max_pressure", ri.max_pressure, p_atm),
                     _qty("regen.max_power", ri.max_power, "W", positive=True) if ri.max_power else None,
                     ri.process)
    return VehicleCase(c.title or "vehicle", body, tr, motor, tank, reg, profile, valve, buffer, eb, T_amb,
                       p_atm, t_max, points, notes, speed_override=speed is not None, pedal=pedal,
                       heater=heater, regen=regen)


#: simulation parameter names → the TOML keys they come from (for error messages)
_RUN_KEYS = {"pressure": "tank.pressure", "set_pressure": "regulator.set_pressure", "speed": "profile.speed",
             "grade": "profile.grade", "cycle": "profile.cycle", "points": "simulation.points",
             "thermal": "tank.thermal", "gas": "tank.gas"}


def load_case(path: str | Path, *, speed: Any = None) -> VehicleCase:
    """Read and parse a TOML case file."""
    p = Path(path)
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(f"case file {str(p)!r} not found", param="case") from None
    except IsADirectoryError:
        raise InputError(f"case file {str(p)!r} is a directory: give a TOML file", param="case") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"cannot read the case file {str(p)!r}: {getattr(exc, 'strerror', None) or exc}",
                         param="case") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"case file {str(p)!r} is not valid TOML: {exc}", param="case") from None
    return parse_case(data, speed=speed)


def run_case(case: VehicleCase | dict[str, Any] | str | Path, *, speed: Any = None) -> VehicleResult:
    """Run a case (object, dictionary or TOML path); adds the e-bike comparison if the
    case has an ``[ebike]`` section."""
    from .model import ebike_comparison

    if isinstance(case, dict):
        case = parse_case(case, speed=speed)
    elif isinstance(case, str | Path):
        case = load_case(case, speed=speed)
    elif speed is not None:
        raise InputError("speed override needs a case dictionary or file", param="speed")
    try:
        res = _simulate(case, case.heater)
        if case.heater is not None:   # the range gained: the same case without the heater
            base = _simulate(case, None)
            h = res.summary["heater"]
            h["range_without_heater_m"] = base.summary["range_m"]
            h["travel_time_without_heater_s"] = base.summary["travel_time_s"]
            h["range_gain"] = res.summary["range_m"] / base.summary["range_m"] - 1.0
        if case.regen is not None:    # the range gained by regenerative braking
            base = simulate(case.body, case.motor, case.transmission, case.tank, case.regulator, case.profile,
                            valve=case.valve, buffer=case.buffer, T_amb=case.T_amb, p_atm=case.p_atm,
                            t_max=case.t_max, points=case.points, pedal=case.pedal, heater=case.heater)
            r = res.summary["regen"]
            r["range_without_regen_m"] = base.summary["range_m"]
            r["travel_time_without_regen_s"] = base.summary["travel_time_s"]
            r["range_gain"] = res.summary["range_m"] / base.summary["range_m"] - 1.0
    except AirtankError as exc:
        key = _RUN_KEYS.get(exc.param or "")
        if key is None or (case.speed_override and exc.param == "speed"):
            raise
        raise type(exc)(f"{key}: {exc.message}", param=key) from None
    res.assumptions = list(dict.fromkeys(case.notes + res.assumptions))
    res.summary["title"] = case.title
    from .piston import PistonMotor

    if isinstance(case.motor, PistonMotor):
        res.summary["piston"] = piston_summary(case.motor, case.regulator.set_pressure, case.T_amb)
    if case.ebike is not None:
        eb = dict(case.ebike)
        v = eb.pop("speed", res.summary["average_speed_m_s"])
        res.ebike = ebike_comparison(case.body, v, eb["battery_J"], eb["efficiency"],
                                     grade=float(max(case.profile.grade)))
    return res


def _simulate(case: VehicleCase, heater: Heater | None) -> VehicleResult:
    return simulate(case.body, case.motor, case.transmission, case.tank, case.regulator, case.profile,
                    valve=case.valve, buffer=case.buffer, T_amb=case.T_amb, p_atm=case.p_atm,
                    t_max=case.t_max, points=case.points, pedal=case.pedal, heater=heater, regen=case.regen)


def piston_summary(motor: Any, p_s: float, T: float) -> dict[str, Any]:
    """The piston drive at supply pressure p_s [Pa abs]: its indicator cycle (torque against
    crank angle every 5°), work and air per revolution, and work, air and efficiency against
    the inlet cut-off (the converted engine's valve timing, Fig. 17)."""
    from dataclasses import replace

    cyc = motor.cycle(p_s, points=73)
    table = []
    for phi in (0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0):
        try:
            m = replace(motor, cutoff=phi, assumptions=[])
        except AirtankError:
            continue
        W = m.work_per_rev(p_s)
        if W <= 0:
            continue
        table.append({"cutoff": phi, "work_per_rev_J": W, "air_per_rev_kg": m.air_per_rev(p_s, T),
                      "indicated_efficiency": m.indicated_efficiency(p_s, T),
                      "work_per_kg_J_kg": W / m.air_per_rev(p_s, T)})
    return {"supply_Pa": p_s, "cycle": cyc, "work_per_rev_J": motor.work_per_rev(p_s),
            "free_air_per_rev_m3": motor.free_air_per_rev(p_s), "air_per_rev_kg": motor.air_per_rev(p_s, T),
            "indicated_efficiency": motor.indicated_efficiency(p_s, T),
            "mean_torque_standstill_Nm": motor.stall(p_s), "cutoff_sweep": table}


#: public alias (``airtank.run_vehicle``)
run_vehicle = run_case
