"""The calculators as the interfaces name them: the options, help texts and human tables of
``airtank size ...``, ``airtank leak ...``, ``airtank energy ...``, ``indicators``,
``savings`` and ``cylinder``.

The computing is in :mod:`airtank.calc.solve` (one function per calculator, imported when
it runs); this table says how the interfaces present it, so that they agree:

* the CLI makes one command per :class:`Calculator` (``--<option>`` per :class:`Option`,
  plus ``--units`` and ``--json``);
* the web app makes one form per calculator (``/calc``, ``/api/calc/...``);
* a ``kind = "calc"`` case names a calculator by its path (``command = "size general"``)
  and its options by name.

Options given by name as loosely typed values (a case's TOML table, the web form's JSON) go
through :meth:`Calculator.bind`, which checks the names and converts the values the way
the CLI's option parser would.  Importing this module imports no physics.

>>> calc = find("size general")
>>> [o.name for o in calc.options], calc.group, calc.command
(['demand', 'dp', 'volume', 'p_atm', 'temperature'], 'size', 'general')
>>> calc.bind({"demand": "10 m3 FAD", "dp": "1 bar", "volume": ""})
{'demand': '10 m3 FAD', 'dp': '1 bar'}
>>> round(calc.run(demand="10 m3 FAD", dp="1 bar")["V_m3"], 4)
10.1325
>>> find("leak decay").bind({"n": "abc"})
Traceback (most recent call last):
...
airtank.errors.InputError: 'abc' is not a valid float
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from .. import params
from ..errors import InputError

__all__ = ["CALCULATORS", "GROUPS", "Calculator", "Option", "find"]

#: the CLI's command groups and their help
GROUPS: dict[str, str] = {
    "size": "Receiver sizing (review eqs. 1-5; US DOE/MEASUR methods).",
    "leak": "Leak tests, orifice estimate and leak cost (review eqs. 18-35).",
    "energy": "Stored and usable energy of a tank (review eqs. 37, 88-92).",
}

_ON = (True, "true", "on", "1", "yes")
_OFF = (False, "", "false", "off", "0", "no")
_TYPE_NAME = {float: "float", int: "integer"}


@dataclass(frozen=True)
class Option:
    """One keyword of a calculator: the CLI option ``--<name>``, a field of the web form."""

    name: str  #: the keyword of the calculator function (``p_start``)
    help: str
    type: type = str  #: str (text with units), float, int or bool (a switch)
    default: Any = None
    flag: str = ""  #: the CLI option, if not ``--`` + the name with dashes

    @property
    def cli_flag(self) -> str:
        return self.flag or "--" + self.name.replace("_", "-")

    @property
    def annotation(self) -> Any:
        """The Python type of the keyword (``str | None`` for an optional text)."""
        return self.type | None if self.default is None and self.type is not bool else self.type

    def convert(self, value: Any) -> Any:
        """A loosely typed value (TOML, JSON, form text) read as the CLI's parser reads it;
        ``None`` (and blank text) = not given."""
        if value is None or (isinstance(value, str) and not value.strip() and self.type is not bool):
            return None
        if self.type is bool:
            if isinstance(value, str):
                value = value.strip().lower()
            if value in _ON:
                return True
            if value in _OFF:
                return False
            raise InputError(f"is a switch: true or false, got {value!r}", param=self.name)
        if isinstance(value, bool) or not isinstance(value, str | int | float):
            raise InputError("write the value as a string with its unit", param=self.name)
        if self.type is str:
            return str(value).strip()
        try:
            if self.type is int and isinstance(value, float) and not value.is_integer():
                raise ValueError
            return self.type(value)
        except ValueError:
            raise InputError(f"{value!r} is not a valid {_TYPE_NAME[self.type]}", param=self.name) from None


@dataclass(frozen=True)
class Calculator:
    """One calculator: its path (``size general``), the function that computes it, its help,
    the title and rows of its human table, and its options in the CLI's order."""

    path: str
    function: str  #: name in :mod:`airtank.calc.solve`
    title: str
    help: str
    rows: tuple[tuple[str, str, str], ...]  #: (label, key of the result, kind of value)
    options: tuple[Option, ...]
    units_with_json: bool = True  #: ``--units`` is checked even with ``--json`` (all but energy density)

    @property
    def group(self) -> str | None:
        return self.path.split()[0] if " " in self.path else None

    @property
    def command(self) -> str:
        return self.path.split()[-1]

    def option(self, name: str) -> Option | None:
        return next((o for o in self.options if o.name == name), None)

    def load(self) -> Callable[..., dict[str, Any]]:
        """The function of :mod:`airtank.calc.solve` (imported now)."""
        return getattr(importlib.import_module("airtank.calc.solve"), self.function)  # type: ignore[no-any-return]

    def run(self, **options: Any) -> dict[str, Any]:
        """Compute: keywords as the function takes them (text with units, or None).  The
        reference state of each free-air volume read is added to ``assumptions``."""
        from airtank.units import noting

        with noting() as notes:
            data = self.load()(**options)
        if notes and isinstance(data, dict):
            have = data.get("assumptions") or []
            data["assumptions"] = [*have, *(n for n in notes if n not in have)]
        _bounds(data, self.path, [o for o in self.options if options.get(o.name) is not None])
        return data

    def bind(self, options: Mapping[str, Any]) -> dict[str, Any]:
        """Check the names of loosely typed options (``p_start`` or ``p-start``) and convert
        their values; options left empty are left out.  Errors name the option (``param``)."""
        out: dict[str, Any] = {}
        for key, value in options.items():
            name = str(key).strip().lstrip("-").replace("-", "_")
            opt = self.option(name)
            if opt is None:
                import difflib

                near = difflib.get_close_matches(name, [o.name for o in self.options], n=1)
                hint = f"; did you mean {near[0]!r}?" if near else ""
                raise InputError(f"unknown option of airtank {self.path} (options: "
                                 f"{', '.join(o.cli_flag for o in self.options)}){hint}", param=str(key))
            v = opt.convert(value)
            if v is not None:
                out[name] = v
        return out

    def argv(self, options: Mapping[str, Any]) -> list[str]:
        """The CLI command that computes the same (``bind``-ed options), without ``--json``."""
        out = self.path.split()
        for name, v in options.items():
            opt = self.option(name)
            flag = opt.cli_flag if opt else "--" + name.replace("_", "-")
            if v is True:
                out.append(flag)
            elif v not in (None, False):
                out.append(f"{flag}={v}")
        return out


def _bounds(data: Any, path: str, given: list[Option], key: str = "") -> None:
    """Refuse a result that violates a physical bound instead of printing it: a number that
    is not finite, or a negative energy (keys ``E_*_J``).  The message names the options
    given, which are what to check."""
    if isinstance(data, dict):
        for k, v in data.items():
            if k != "comparison":
                _bounds(v, path, given, str(k))
        return
    if isinstance(data, list | tuple):
        for v in data:
            _bounds(v, path, given, key)
        return
    if isinstance(data, bool) or not isinstance(data, int | float):
        return
    bad = None
    if not math.isfinite(data):
        bad = f"{key} = {data}"
    elif key.startswith("E_") and key.endswith("_J") and data < -1e-9 * max(1.0, abs(data)):
        bad = f"a negative energy {key} = {data:.6g} J"
    if bad:
        flags = ", ".join(o.cli_flag for o in given) or "the inputs"
        raise InputError(f"airtank {path} gives {bad}, which is not physical: check {flags}",
                         param=given[0].name if len(given) == 1 else None)


def find(path: str) -> Calculator | None:
    """The calculator of ``path`` (``"size general"``, ``"indicators"``), or None."""
    return _BY_PATH.get(" ".join(path.split()))


P_ATM = Option("p_atm", params.get("p_atm").help)
TEMPERATURE = Option("temperature", "Air (ambient) temperature, e.g. '20 degC' (default 20 °C); also the "
                     "free-air reference temperature.")
SPC = Option("spc", "Specific power for the leak cost, e.g. '0.2 kW/scfm' or '0.1 kWh/Nm3' (default: the "
             "review's 0.10 kWh/Nm3).")
HOURS = Option("hours", "Hours per year under pressure; gives power, energy, cost and CO2 of the leak.")
RATE = Option("rate", "Electricity price, e.g. '0.15 EUR/kWh'.")
EI = Option("ei", "CO2 intensity, e.g. '0.2958 kg/kWh' (default EU 2016).")
GAS = Option("gas", "'ideal' or 'real' (CoolProp HEOS air; use above ~50 bar).", str, "ideal")

_COST_ROWS = (("power", "P_W", "P"), ("energy", "energy_kWh_per_year", "kWh"),
              ("cost per year", "cost_per_year", ""), ("CO₂", "co2_kg_per_year", "co2"))
_DENSITY_ROWS = (("air tank, per volume", "E_J_per_m3", "kWh/m3"),
                 ("review eq. 90, per volume", "E_eq90_J_per_m3", "kWh/m3"),
                 ("tank exergy, per volume", "E_tank_exergy_J_per_m3", "kWh/m3"),
                 ("air tank, per mass (tank + air)", "E_J_per_kg", "Wh/kg"),
                 ("tank wall mass", "tank_mass_kg_per_m3", "kg/m3"),
                 ("", "comparison", "comparison"))  # one row per battery or fuel compared

#: every calculator, in the CLI's order
CALCULATORS: tuple[Calculator, ...] = (
    Calculator("size general", "size_general", "Receiver sizing: general",
               "General method: V = D·p_a/Δp (solve for V, Δp or D).",
               rows=(
                   ("volume", "V_m3", "V"),
                   ("pressure drop", "dp_Pa", "dp"),
                   ("free air supplied", "free_air_m3", "free"),
               ),
               options=(
                   Option("demand", "Free-air volume to supply, e.g. '150 scf', '4 Nm3', '4 m3 FAD'."),
                   Option("dp", "Allowed pressure drop, e.g. '1 bar', '3 psi'."),
                   Option("volume", "Receiver volume (give it instead of --dp or --demand to solve for that)."),
                   P_ATM,
                   TEMPERATURE,
               )),
    Calculator("size dedicated", "size_dedicated", "Receiver sizing: dedicated storage",
               "Dedicated storage: V = t·Q·p_a/(p_i − p_f) (solve for V, t or p_f).",
               rows=(
                   ("volume", "V_m3", "V"),
                   ("duration", "t_s", "t"),
                   ("flow", "q_free_m3_s", "q"),
                   ("start pressure", "p_start_Pa", "p"),
                   ("end pressure", "p_end_Pa", "p"),
                   ("free air supplied", "free_air_m3", "free"),
               ),
               options=(
                   Option("duration", "Duration of the event, e.g. '2 min'."),
                   Option("flow", "Flow drawn, with reference state: '100 scfm', '3 Nm3/min', '600 L/min ANR'."),
                   Option("p_start", "Receiver pressure at the start, e.g. '7 bar(g)'."),
                   Option("p_end", "Lowest acceptable pressure, e.g. '5.5 bar(g)'."),
                   Option("volume", "Receiver volume (give it instead of --duration or --p-end to solve for that)."),
                   P_ATM,
                   TEMPERATURE,
               )),
    Calculator("size metered", "size_metered", "Receiver sizing: metered storage",
               "Metered storage: V = t·(Q − q_m)·p_a/(p_i − p_f) (solve for V, t or p_f).",
               rows=(
                   ("volume", "V_m3", "V"),
                   ("duration", "t_s", "t"),
                   ("event flow", "q_free_m3_s", "q"),
                   ("metered refill", "q_metered_free_m3_s", "q"),
                   ("start pressure", "p_start_Pa", "p"),
                   ("end pressure", "p_end_Pa", "p"),
                   ("free air from storage", "free_air_m3", "free"),
               ),
               options=(
                   Option("duration", "Duration of the event, e.g. '2 min'."),
                   Option("flow", "Flow of the event, with reference state."),
                   Option("metered_flow", "Refill flow through the metering valve, with reference state."),
                   Option("p_start", "Receiver pressure at the start."),
                   Option("p_end", "Lowest acceptable pressure."),
                   Option("volume", "Receiver volume (give it instead of --duration or --p-end to solve for that)."),
                   P_ATM,
                   TEMPERATURE,
               )),
    Calculator("size bridging", "size_bridging", "Receiver sizing: bridging the reaction delay",
               "Bridging a compressor's reaction delay: V = (L/v)·Q·p_a/Δp (solve for V or Δp).",
               rows=(
                   ("volume", "V_m3", "V"),
                   ("reaction delay", "t_s", "t"),
                   ("flow", "q_free_m3_s", "q"),
                   ("pressure drop", "dp_Pa", "dp"),
               ),
               options=(
                   Option("distance", "Pipe distance to the compressor room, e.g. '250 ft'."),
                   Option("velocity", "Speed of the air/pressure signal, e.g. '25 ft/s'."),
                   Option("flow", "Flow to bridge, with reference state."),
                   Option("dp", "Allowed pressure drop."),
                   Option("volume", "Receiver volume (instead of --dp: find the pressure drop)."),
                   P_ATM,
                   TEMPERATURE,
               )),
    Calculator("size cycle", "size_cycle", "Compressor cycle",
               "Compressor cycle: receiver and demand from load/unload times, or the cycle of a receiver.",
               rows=(
                   ("volume", "V_m3", "V"),
                   ("demand", "q_free_m3_s", "q"),
                   ("capacity", "q_capacity_free_m3_s", "q"),
                   ("time loaded", "t_load_s", "t"),
                   ("time unloaded", "t_unload_s", "t"),
                   ("cycles per hour", "cycles_per_h", ""),
                   ("load fraction", "load_fraction", "%"),
               ),
               options=(
                   Option("capacity", "Compressor free air delivery, with reference state."),
                   Option("dp", "Pressure band between cut-in and cut-out."),
                   Option("load_time", "Measured time loaded per cycle."),
                   Option("unload_time", "Measured time unloaded per cycle."),
                   Option("volume", "Receiver volume (with --demand: predict the cycle)."),
                   Option("demand", "Average demand (with --volume)."),
                   P_ATM,
                   TEMPERATURE,
               )),
    Calculator("size loadunload", "size_loadunload", "Receiver sizing: load/unload compressor (eq. 1)",
               "Review eq. (1): V = p_a·q_c·(σ − σ²)/(f_c·(p_max − p_min)), σ = q_r/q_c.",
               rows=(
                   ("volume", "V_m3", "V"),
                   ("cycles per hour", "cycles_per_h", ""),
                   ("σ = q_r/q_c", "sigma", ""),
                   ("time loaded", "t_load_s", "t"),
                   ("time unloaded", "t_unload_s", "t"),
               ),
               options=(
                   Option("capacity", "Compressor capacity q_c, with reference state."),
                   Option("demand", "Average demand q_r, with reference state."),
                   Option("cycles", "Allowed load/unload cycles, e.g. '30/h'."),
                   Option("p_max", "Cut-out pressure, e.g. '8 bar(g)'."),
                   Option("p_min", "Cut-in pressure, e.g. '7 bar(g)'."),
                   Option("volume", "Receiver volume (instead of --cycles: find the cycle rate)."),
                   P_ATM,
                   TEMPERATURE,
               )),
    Calculator("size usable", "size_usable", "Usable receiver capacity",
               "Usable capacity: free air released between two pressures, D = V·(p1 − p2)/p_a.",
               rows=(
                   ("volume", "V_m3", "V"),
                   ("usable free air", "free_air_m3", "free"),
                   ("air mass", "m_kg", "m"),
                   ("isothermal usable energy", "E_J", "E"),
               ),
               options=(
                   Option("volume", "Receiver volume, e.g. '1000 gal'."),
                   Option("p_start", "Pressure at the start, e.g. '110 psig'."),
                   Option("p_end", "Lowest usable pressure, e.g. '90 psig'."),
                   P_ATM,
                   TEMPERATURE,
               )),
    Calculator("leak decay", "leak_decay", "Leak: pressure decay",
               "Pressure-decay test (review eqs. 18, 25): q_L = k·V·(p1 − p2)/(n·p_a·t).",
               rows=(
                   ("leak flow", "q_free_m3_s", "q"),
                   ("volume", "V_m3", "V"),
                   ("duration", "t_s", "t"),
                   *_COST_ROWS,
               ),
               options=(
                   Option("volume", "Volume under test (receiver + piping)."),
                   Option("p_start", "Pressure at the start of the test."),
                   Option("p_end", "Pressure at the end of the test."),
                   Option("duration", "Test duration, e.g. '5 min'."),
                   Option("n", "Polytropic index during the test (1 isothermal ... 1.4 adiabatic).", float, 1.0),
                   Option("factor", "Practice factor (US practice 1.25 when p_end ≈ p_start/2).", float, 1.0),
                   SPC,
                   HOURS,
                   RATE,
                   EI,
                   P_ATM,
                   TEMPERATURE,
               )),
    Calculator("leak timing", "leak_timing", "Leak: load/unload timing",
               "Load/unload timing test with no demand: leakage = T/(T + t).",
               rows=(
                   ("leakage (share of capacity)", "leak_fraction", "%"),
                   ("leak flow", "q_free_m3_s", "q"),
                   *_COST_ROWS,
               ),
               options=(
                   Option("load_time", "Average time loaded, e.g. '20 s'."),
                   Option("unload_time", "Average time unloaded, e.g. '60 s'."),
                   Option("capacity", "Compressor free air delivery (optional), with reference state."),
                   SPC,
                   HOURS,
                   RATE,
                   EI,
                   P_ATM,
                   TEMPERATURE,
               )),
    Calculator("leak two-interval", "leak_two_interval", "Leak: two-interval method",
               "The review's two-interval leak measurement (eqs. 28-32 log, 33-35 linear).",
               rows=(
                   ("leak flow", "q_free_m3_s", "q"),
                   ("leak flow, eq. 30 at the start pressure", "q_eq30_free_m3_s", "q"),
                   ("reference flow", "q_reference_free_m3_s", "q"),
                   *_COST_ROWS,
               ),
               options=(
                   Option("reference_flow", "Known flow opened in interval 2 (flowmeter or calibrated orifice), with reference state."),
                   Option("p_start1", "Interval 1 (leaks only): start pressure."),
                   Option("p_end1", "Interval 1: end pressure."),
                   Option("duration1", "Interval 1: duration."),
                   Option("p_start2", "Interval 2 (leaks + reference flow): start pressure."),
                   Option("p_end2", "Interval 2: end pressure."),
                   Option("duration2", "Interval 2: duration."),
                   Option("method", "'log' (review eq. 32) or 'linear' (eq. 35).", str, "log"),
                   Option("volume", "Volume under test (optional): adds the direct estimate of eq. (30)."),
                   Option("n", "Polytropic index for eq. (30) (1 isothermal).", float, 1.0),
                   SPC,
                   HOURS,
                   RATE,
                   EI,
                   P_ATM,
                   TEMPERATURE,
               )),
    Calculator("leak orifice", "leak_orifice", "Leak: orifice estimate",
               "Orifice estimate: isentropic nozzle flow × C_d (choked or subsonic).",
               rows=(
                   ("leak flow", "q_free_m3_s", "q"),
                   ("leak flow (scfm)", "scfm", ""),
                   ("mass flow, kg/s", "qm_kg_s", ""),
                   ("line pressure", "p_Pa", "p"),
                   *_COST_ROWS,
               ),
               options=(
                   Option("diameter", "Hole diameter, e.g. '3 mm', '1/8 in' as '0.125 in'."),
                   Option("pressure", "Line pressure, e.g. '100 psig'."),
                   Option("cd", "Discharge coefficient (0.61 sharp-edged, 0.97 rounded, 1 ideal).", float, 1.0),
                   Option("count", "Number of such holes.", int, 1),
                   SPC,
                   HOURS,
                   RATE,
                   EI,
                   P_ATM,
                   TEMPERATURE,
               )),
    Calculator("leak bag", "leak_bag", "Leak: bag test",
               "Bag test: leak flow = bag volume / fill time (free air at the site).",
               rows=(
                   ("leak flow", "q_free_m3_s", "q"),
                   ("bag volume", "V_m3", "V"),
                   *_COST_ROWS,
               ),
               options=(
                   Option("fill_time", "Time to fill the bag, e.g. '12 s'."),
                   Option("volume", "Bag volume (or give --diameter and --height)."),
                   Option("diameter", "Diameter of the (cylindrical) bag."),
                   Option("height", "Height of the bag."),
                   Option("count", "Number of similar leaks.", int, 1),
                   SPC,
                   HOURS,
                   RATE,
                   EI,
                   P_ATM,
                   TEMPERATURE,
               )),
    Calculator("leak cost", "leak_cost", "Leak cost",
               "Leak power, annual energy, cost and CO2 (review eqs. 19-22, CO2 tied to the leak flow).",
               rows=(
                   ("leak flow", "q_free_m3_s", "q"),
                   ("power", "P_W", "P"),
                   ("energy", "energy_kWh_per_year", "kWh"),
                   ("cost per year {currency}", "cost_per_year", ""),
                   ("CO₂", "co2_kg_per_year", "co2"),
               ),
               options=(
                   Option("flow", "Leak flow with reference state, e.g. '20 scfm', '15 Nm3/h'."),
                   Option("spc", "Specific power, e.g. '0.1 kWh/Nm3' or '0.2 kW/scfm'."),
                   Option("hours", "Hours per year the system is pressurised, e.g. '8760 h'."),
                   Option("rate", "Electricity price, e.g. '0.15 EUR/kWh'."),
                   Option("ei", "CO2 intensity, e.g. '0.2958 kg/kWh' (default EU 2016)."),
                   P_ATM,
                   TEMPERATURE,
               )),
    Calculator("energy stored", "energy_stored", "Stored energy",
               "Energy in a charged tank: exergy (E_J) and the review's gas-volume figures (eqs. 88, 90).",
               rows=(
                   ("exergy of the tank contents", "E_J", "E"),
                   ("adiabatic discharge to p_atm", "E_adiabatic_discharge_J", "E"),
                   ("review eq. 90·V (gas volume)", "E_gas_volume_adiabatic_expansion_J", "E"),
                   ("review eq. 88 (gas volume)", "E_gas_volume_adiabatic_compression_J", "E"),
                   ("adiabatic charge from p_atm", "E_charge_adiabatic_J", "E"),
                   ("air mass", "m_kg", "m"),
               ),
               options=(
                   Option("volume", "Tank volume."),
                   Option("pressure", "Tank pressure, e.g. '300 bar(g)'."),
                   GAS,
                   P_ATM,
                   TEMPERATURE,
               )),
    Calculator("energy usable", "energy_usable", "Usable energy",
               "Usable energy of a tank whose pressure falls from --p-start to --p-end.",
               rows=(
                   ("usable energy", "E_J", "E"),
                   ("free air delivered", "free_air_m3", "free"),
               ),
               options=(
                   Option("volume", "Tank volume."),
                   Option("p_start", "Charged pressure."),
                   Option("p_end", "Operating pressure where the discharge stops (default p_atm)."),
                   Option("process", "'isothermal' or 'adiabatic' tank.", str, "isothermal"),
                   Option("regulated", "Air is delivered through a regulator set at --p-end.", bool, False),
                   GAS,
                   P_ATM,
                   TEMPERATURE,
               )),
    Calculator("energy density", "energy_density", "Energy density",
               "Energy density per volume and per tank mass, compared with batteries and fuels.",
               rows=_DENSITY_ROWS,
               options=(
                   Option("pressure", "Charged (design) pressure, e.g. '300 bar(g)'."),
                   Option("p_end", "Operating pressure where the discharge stops (default p_atm)."),
                   Option("process", "'isothermal' or 'adiabatic'.", str, "isothermal"),
                   Option("material", "steel, stainless, aluminium (or give --stress and --material-density).", str, "steel"),
                   Option("stress", "Allowable wall stress, e.g. '300 MPa'."),
                   Option("material_density", "Wall material density, e.g. '1600 kg/m3'."),
                   Option("aspect", "Tank length/diameter (1 = sphere).", float, 3.0),
                   GAS,
                   Option("form", "'tank' (default: what a tank delivers as its pressure falls) or 'review' "
                          "(the review's eq. 90, adiabatic expansion work of a gas volume; eq. 92 with --p-end).",
                          str, "tank"),
                   P_ATM,
                   TEMPERATURE,
               ), units_with_json=False),
    Calculator("indicators", "indicators", "Energy indicators",
               "Energy indicators: SPC (eq. 8), isothermal air power (7), annual energy, cost, CO2 (10-12).",
               rows=(
                   ("power", "P_W", "P"),
                   ("free air delivery", "q_free_m3_s", "q"),
                   ("SPC, kWh/m³ free air", "spc_kWh_per_m3", ""),
                   ("SPC, kWh/Nm³", "spc_kWh_per_Nm3", ""),
                   ("SPC, kW/scfm", "spc_kW_per_scfm", ""),
                   ("isothermal air power", "P_isothermal_W", "P"),
                   ("isothermal efficiency", "isothermal_efficiency", "%"),
                   ("energy", "energy_kWh_per_year", "kWh"),
                   ("cost per year", "cost_per_year", ""),
                   ("CO₂", "co2_kg_per_year", "co2"),
               ),
               options=(
                   Option("power", "Average compressor electrical power, e.g. '75 kW'."),
                   Option("flow", "Free air delivery with reference state, e.g. '12 Nm3/min', '400 scfm'."),
                   Option("pressure", "Discharge pressure, e.g. '7 bar(g)' (for the isothermal efficiency)."),
                   Option("hours", "Operating hours per year, e.g. '6000 h'."),
                   Option("rate", "Electricity price, e.g. '0.15 EUR/kWh'."),
                   Option("ei", "CO2 intensity, e.g. '0.667 kg/kWh' (default EU 2016: 0.2958)."),
                   Option("load_fraction", "Loaded share of the running time (0-1) for the loaded/unloaded split.", float, None),
                   Option("unloaded_power", "Unloaded power as share of --power (with --load-fraction).", float, 0.3),
                   P_ATM,
                   TEMPERATURE,
               )),
    Calculator("savings", "savings", "Pressure-reduction savings",
               "Savings from a lower discharge pressure (polytropic power ratio; review ERR eq. 93).",
               rows=(
                   ("new power", "P_W", "P"),
                   ("power saved", "P_saved_W", "P"),
                   ("fraction saved", "fraction_saved", "%"),
                   ("energy saved", "energy_kWh_per_year", "kWh"),
                   ("cost saved per year", "cost_per_year", ""),
                   ("CO₂ saved", "co2_kg_per_year", "co2"),
               ),
               options=(
                   Option("power", "Present compressor power, e.g. '90 kW'."),
                   Option("p_old", "Present discharge pressure, e.g. '7 bar(g)'."),
                   Option("p_new", "Reduced discharge pressure, e.g. '6 bar(g)'."),
                   Option("hours", "Operating hours per year."),
                   Option("rate", "Electricity price, e.g. '0.15 EUR/kWh'."),
                   Option("ei", "CO2 intensity, e.g. '0.2958 kg/kWh'."),
                   Option("n", "Polytropic index of compression (1.4 isentropic as in review eq. 93; 1 isothermal).", float, 1.4),
                   P_ATM,
                   TEMPERATURE,
               )),
    Calculator("cylinder", "cylinder", "Cylinder",
               "Cylinder air consumption (review eq. 36, cycles multiply) and energy (eqs. 37-38).",
               rows=(
                   ("free air per cycle", "free_air_m3", "free"),
                   ("air flow", "q_free_m3_s", "q"),
                   ("energy per cycle", "E_J", "E"),
                   ("power", "P_W", "P"),
                   ("retract air saved vs --p-extend", "retract_air_saving", "%"),
                   ("retract energy saved vs --p-extend", "retract_energy_saving", "%"),
                   ("compressor power for this air", "P_compressor_W", "P"),
                   *_COST_ROWS[1:],
               ),
               options=(
                   Option("bore", "Piston diameter, e.g. '50 mm'."),
                   Option("rod", "Rod diameter, e.g. '20 mm' (0 for none)."),
                   Option("stroke", "Stroke, e.g. '200 mm'."),
                   Option("p_extend", "Supply pressure when extending, e.g. '6 bar(g)'."),
                   Option("p_retract", "Supply pressure when retracting (default --p-extend)."),
                   Option("rate", "Cycles per time, e.g. '10/min'."),
                   Option("single_acting", "Spring return: air on the extend stroke only.", bool, False),
                   Option("dead_volume", "Dead volume per chamber incl. tubing, e.g. '5 cm3'."),
                   SPC,
                   HOURS,
                   Option("rate_price", "Electricity price, e.g. '0.15 EUR/kWh'.", flag="--price"),
                   EI,
                   P_ATM,
                   TEMPERATURE,
               )),
)

#: issue 18: the review's eqs. (6), (7), the inlet-temperature rule (§1), humidity (§7.4)
CALCULATORS += (
    Calculator("mass-balance", "mass_balance", "Mass balance of a tank (eq. 6)",
               "Review eq. (6): mass change of a tank between two states, dm = V/R (p2/T2 - p1/T1).",
               rows=(
                   ("mass change", "dm_kg", "m"),
                   ("mass at the start", "m_start_kg", "m"),
                   ("mass at the end", "m_end_kg", "m"),
                   ("as free air", "free_air_m3", "free"),
               ),
               options=(
                   Option("volume", "Tank volume, e.g. '1 m3'."),
                   Option("p_start", "First pressure, e.g. '0 bar(g)'."),
                   Option("t_start", "First temperature, e.g. '20 degC' (default --temperature)."),
                   Option("p_end", "Second pressure, e.g. '7 bar(g)'."),
                   Option("t_end", "Second temperature (default the first)."),
                   P_ATM,
                   TEMPERATURE,
               )),
    Calculator("air-power", "air_power", "Isothermal air power (eq. 7)",
               "Review eq. (7): isothermal power of a flow of compressed air, P = q p ln(p/p_a).",
               rows=(
                   ("isothermal air power", "P_isothermal_W", "P"),
                   ("adiabatic (one stage)", "P_adiabatic_W", "P"),
                   ("free-air flow", "q_free_m3_s", "q"),
                   ("flow at line pressure, m³/s", "q_line_m3_s", ""),
               ),
               options=(
                   Option("flow", "Flow: free air with its reference state ('600 L/min ANR'), or with --form review "
                          "the volume flow at the line pressure ('0.1 m3/min')."),
                   Option("pressure", "Line pressure, e.g. '6 bar(g)'."),
                   Option("form", "'free-air' (default) or 'review' (eq. 7 as printed: flow at line pressure).",
                          str, "free-air"),
                   P_ATM,
                   TEMPERATURE,
               )),
    Calculator("inlet-savings", "inlet_savings", "Cooler intake savings",
               "Savings from a cooler compressor intake for the same delivered air (P proportional to T_in).",
               rows=(
                   ("new power", "P_W", "P"),
                   ("power saved", "P_saved_W", "P"),
                   ("fraction saved", "fraction_saved", "%"),
                   ("saving per kelvin", "saving_per_K", "%"),
                   ("review §1 rule (3 × relative T reduction)", "review_rule_fraction", "%"),
                   ("energy saved", "energy_kWh_per_year", "kWh"),
                   ("cost saved per year", "cost_per_year", ""),
                   ("CO₂ saved", "co2_kg_per_year", "co2"),
               ),
               options=(
                   Option("power", "Present compressor power, e.g. '90 kW'."),
                   Option("t_old", "Present intake temperature, e.g. '35 degC'."),
                   Option("t_new", "New intake temperature (e.g. outside air), e.g. '25 degC'."),
                   Option("hours", "Operating hours per year."),
                   Option("rate", "Electricity price, e.g. '0.15 EUR/kWh'."),
                   Option("ei", "CO2 intensity, e.g. '0.2958 kg/kWh'."),
                   P_ATM,
                   TEMPERATURE,
               )),
    Calculator("humidity", "humidity", "Humidity, condensate and drying",
               "Water and condensate of compressed air in the receiver, and the energy of drying it.",
               rows=(
                   ("water taken in, kg/h", "water_in_kg_per_h", ""),
                   ("condensate in aftercooler + receiver, kg/h", "condensate_kg_per_h", ""),
                   ("condensate per m³ free air, g", "condensate_g_per_m3", ""),
                   ("relative humidity in the receiver", "rh_receiver", "%"),
                   ("dryer power", "dryer_P_W", "P"),
                   ("drying energy, kWh/m³ free air", "drying_kWh_per_m3", ""),
                   ("water removed by the dryer, kg/h", "dryer_water_kg_per_h", ""),
                   ("drying energy", "energy_kWh_per_year", "kWh"),
               ),
               options=(
                   Option("flow", "Free air delivery with reference state, e.g. '10 m3/min FAD'."),
                   Option("pressure", "Receiver pressure, e.g. '7 bar(g)'."),
                   Option("rh", "Relative humidity of the intake air, 0-1 (0.7 for 70 %).", float, None),
                   Option("dew_point", "Atmospheric dew point of the intake air (instead of --rh), e.g. '14 degC'."),
                   Option("t_receiver", "Air temperature in the receiver (after the aftercooler), e.g. '25 degC' "
                          "(default --temperature)."),
                   Option("dryer", "none (default), refrigerated, desiccant-heatless or desiccant-heated.", str, "none"),
                   Option("pdp", "Pressure dew point after the dryer (default 3 degC refrigerated, -40 degC desiccant)."),
                   Option("cop", "Refrigerated dryer: COP of the refrigeration circuit.", float, 3.0),
                   Option("precooler", "Refrigerated dryer: effectiveness of the air-to-air pre-cooler (0-1).", float, 0.5),
                   Option("purge", "Desiccant dryer: purge share of the dried air (default 0.15 heatless, 0.02 heated).",
                          float, None),
                   Option("spc", "Specific power for the purge air (default the review's 0.10 kWh/Nm3)."),
                   Option("hours", "Operating hours per year (yearly drying energy)."),
                   P_ATM,
                   Option("temperature", "Intake air temperature, e.g. '20 degC' (default 20 °C); also the "
                          "free-air reference temperature."),
               )),
)

_BY_PATH = {c.path: c for c in CALCULATORS}
