"""The shared parameters of airtank, as one table: name, CLI flag, parser, SI unit,
allowed range, default, help text and an example.

The public API (:func:`airtank.discharge` and the other workflows), the CLI options, the
case files and the web form read their shared parameters from :data:`TABLE` and parse
them with :func:`parse`, so the same input is accepted or refused the same way, with the
same message, everywhere.  The thermal model is not a parameter of this table: it has
its own registry, :mod:`airtank.sim.thermal` (its names, aliases and per-context
defaults).  This module is foundation: it imports only the standard library,
:mod:`airtank.constants`, :mod:`airtank.units` and :mod:`airtank.errors`, and nothing
heavy (``airtank --help`` reads it).

The rules, decided once (and why)
---------------------------------
``p_atm`` -- the atmospheric pressure is absolute by definition: it is the zero of every
    gauge pressure, so a gauge value for it is circular and refused.  An absolute marker
    (``'1.01325 bar(a)'``, ``'14.7 psia'``) or a bare pressure unit (``'101.325 kPa'``,
    ``'1 atm'``) is accepted; a float is Pa.  Range [50, 120] kPa, closed: 50 kPa is the
    barometric pressure at about 5500 m (above the highest permanent settlements), 120
    kPa is above the highest sea-level pressure recorded (108.4 kPa) with room for deep
    mines.  Anything outside is a typo (a gauge value, a bar read as kPa), not a site.
``p0``, ``supply``, ``back``, ``until`` -- pressures that may be gauge or absolute must say
    which (:func:`airtank.units.pressure`); gauge values are converted with the ``p_atm``
    given as context.  Absolute pressure > 0; the gas backends check their own range.
``T0``, ``ambient``, ``T_supply``, ``T_wall0`` -- temperatures with a unit (``'20 degC'``, ``'293.15 K'``)
    or a float in K; range [70, 1500] K, closed: the range of the gas models
    (:data:`T_GAS_MIN`, :data:`T_GAS_MAX`), so that a temperature is refused by the
    parameter it belongs to, not later by a pressure check.
``n`` -- the polytropic index keeps the public API's [1, 2], closed: 1 is isothermal, κ =
    1.4 adiabatic for air; between them lies every real tank, and up to 2 leaves room for
    a fitted index.  (The single-run engine allowed [0.5, 2]: below 1 the gas would warm
    while it expands, which no tank does.)
``h_out`` -- outer heat-transfer coefficient in W/(m² K), a plain number (SI) or a
    quantity with its unit; [0, 1e5], closed: 0 is an insulated tank, 1e5 is beyond
    condensing steam; above it the wall is at ambient anyway and the integration only
    gets stiff.
``gas`` -- ``auto`` | ``ideal`` | ``real`` (any case); ``auto`` chooses real gas where the
    ideal-gas density error exceeds 0.5 %.
``fluid`` -- ``air`` | ``nitrogen`` (any case; ``n2`` is nitrogen): the spellings of
    :func:`airtank.gas.base.check_fluid`.
``t_max`` -- longest simulated time, a duration with its unit (or a float in s), > 0.
``rtol`` -- relative tolerance of the integrator, [1e-12, 1e-3]: the engine does not go
    below 1e-12, and above 1e-3 the balances lose their meaning.
``points`` -- output samples of a run, a whole number in [2, 100000].

A value of ``None`` gives the entry's default (noted in ``assumptions`` when a list is
given); an entry whose default is ``None`` is required or derived by the caller (``ambient``
defaults to ``T0``, ``t_max`` to 1000 time constants) and :func:`parse` returns ``None``.

>>> parse("p_atm", "101.325 kPa"), parse("p_atm", "14.7 psia") == 14.7 * 6894.757293168
(101325.0, True)
>>> parse("p_atm", "1 bar(g)")
Traceback (most recent call last):
...
airtank.errors.InputError: atmospheric pressure '1 bar(g)' is absolute by definition (gauge pressures are measured from it): write e.g. '101.325 kPa', '1.01325 bar(a)' or '14.7 psia'
>>> parse("n", 0.8)
Traceback (most recent call last):
...
airtank.errors.InputError: polytropic index n = 0.8 is outside 1–2 (1 isothermal, 1.4 adiabatic for air): give e.g. n = 1.3
>>> parse("p0", "7 bar(g)", p_atm=1e5), parse("fluid", "N2"), parse("gas", None)
(800000.0, 'nitrogen', 'auto')
>>> str(get("h_out").range), get("h_out").flag
('[0, 100000]', '--h-out')
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from . import units
from .constants import P_ATM_DEFAULT, P_STD_ATM
from .errors import InputError

__all__ = ["FLUIDS", "GASES", "TABLE", "T_GAS_MAX", "T_GAS_MIN", "Param", "Range", "get", "names", "parse"]

#: temperature range of the gas models [K] (the same numbers as ``airtank.gas.base``,
#: checked by a test): every temperature parameter is refused outside it
T_GAS_MIN = 70.0
T_GAS_MAX = 1500.0

#: the fluids and their accepted spellings (lower case) → canonical name
FLUIDS: dict[str, str] = {"air": "air", "nitrogen": "nitrogen", "n2": "nitrogen"}
#: the gas models
GASES: dict[str, str] = {"auto": "auto", "ideal": "ideal", "real": "real"}


def _g(x: float) -> str:
    return f"{x:g}"


@dataclass(frozen=True)
class Range:
    """An interval of allowed SI values; ``None`` is an open infinite end.

    >>> r = Range(0.0, None, lo_open=True)
    >>> str(r), r.contains(0.0), r.contains(1e300)
    ('(0, ∞)', False, True)
    """

    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False

    def contains(self, x: float) -> bool:
        if self.lo is not None and (x < self.lo or (self.lo_open and x == self.lo)):
            return False
        return not (self.hi is not None and (x > self.hi or (self.hi_open and x == self.hi)))

    def interval(self, factor: float = 1.0) -> str:
        """Mathematical notation, in the unit ``1/factor`` of SI: ``[1, 2]``, ``(0, ∞)``."""
        lo = "-∞" if self.lo is None else _g(self.lo / factor)
        hi = "∞" if self.hi is None else _g(self.hi / factor)
        a = "(" if (self.lo_open or self.lo is None) else "["
        b = ")" if (self.hi_open or self.hi is None) else "]"
        return f"{a}{lo}, {hi}{b}"

    def __str__(self) -> str:
        return self.interval()

    def words(self, unit: str = "", factor: float = 1.0) -> str:
        """How a value outside the range is described: ``is outside 50–120 kPa``."""
        u = f" {unit}" if unit else ""
        if self.hi is None and self.lo is not None:
            if self.lo == 0.0 and self.lo_open:
                return "must be positive"
            return f"must be {'above' if self.lo_open else 'at least'} {_g(self.lo / factor)}{u}"
        if self.lo is None and self.hi is not None:
            return f"must be {'below' if self.hi_open else 'at most'} {_g(self.hi / factor)}{u}"
        if self.lo is not None and self.hi is not None and not (self.lo_open or self.hi_open):
            return f"is outside {_g(self.lo / factor)}–{_g(self.hi / factor)}{u}"
        return f"is outside {self.interval(factor)}{u}"


@dataclass(frozen=True)
class Param:
    """One shared parameter.

    Attributes
    ----------
    name : the API keyword (and, with ``_`` → ``-``, the CLI option)
    flag : the CLI option, e.g. ``--p-atm``
    kind : how text is read: ``p_atm`` (absolute, no gauge), ``pressure`` (gauge or
        absolute marker), ``temperature``, ``quantity`` (a unit convertible to ``unit``),
        ``number``, ``integer`` or ``choice``
    unit : SI unit of the parsed value (``"1"`` for a pure number, ``""`` for a word)
    range : allowed SI values, or None (choices, or checked by a model)
    default : SI value used when the value is None; None means required or derived
    help : one line, the CLI help text (and the case-file and web-form description)
    example : a valid value as a user writes it
    what : the quantity in messages ("atmospheric pressure")
    case_key : the key in an engine case file, when it has one
    display : (unit, factor) of the range in messages: value / factor in unit
    why : why the range is what it is, shown after a refusal ("(sea level to 5500 m)")
    fix : the advice of a refusal
    default_note : what ``assumptions`` says when the default (or the derivation) is used
    choices : canonical choices of a ``choice`` (spelling → canonical, lower case)
    plain_si : a number written as text without unit is SI (``--h-out 5``)
    """

    name: str
    flag: str
    kind: str
    unit: str
    range: Range | None
    default: Any
    help: str
    example: str
    what: str
    case_key: str | None = None
    display: tuple[str, float] | None = None
    why: str = ""
    fix: str = ""
    default_note: str = ""
    choices: dict[str, str] = field(default_factory=dict)
    plain_si: bool = False

    def describe(self) -> str:
        """One line for the docs: the help, the unit, the range and the default."""
        parts = [self.help]
        if self.range is not None:
            u, f = self.display or (self.unit, 1.0)
            parts.append(f"range {self.range.interval(f)}{' ' + u if u not in ('', '1') else ''}")
        if self.choices:
            parts.append("choices " + " | ".join(dict.fromkeys(self.choices.values())))
        if self.default is not None:
            u = f" {self.unit}" if isinstance(self.default, float) and self.unit not in ("", "1") else ""
            parts.append(f"default {self.default:g}{u}" if isinstance(self.default, float) else
                         f"default {self.default}")
        else:
            parts.append(f"default: {self.default_note}" if self.default_note else "required")
        return "; ".join(parts)


_TEMP_RANGE = Range(T_GAS_MIN, T_GAS_MAX)
_TEMP_WHY = " (the gas models' range)"

TABLE: dict[str, Param] = {p.name: p for p in (
    Param("p_atm", "--p-atm", "p_atm", "Pa", Range(50e3, 120e3), P_ATM_DEFAULT,
          "Atmospheric pressure (absolute), e.g. '101.325 kPa', '1.01325 bar(a)' or '14.7 psia' "
          "(default 101.325 kPa).",
          "101.325 kPa", "atmospheric pressure", "site.atmospheric_pressure", ("kPa", 1e3),
          " (sea level to about 5500 m)", "give the site's barometric pressure, e.g. '101.325 kPa'",
          f"p_atm not given: {P_STD_ATM / 1e3:g} kPa (the standard atmosphere)"),
    Param("p0", "--p0", "pressure", "Pa", Range(0.0, None, lo_open=True), None,
          "Initial tank pressure, e.g. '7 bar(g)' or '8 bar(a)'.", "7 bar(g)", "initial pressure", "tank.p0",
          ("Pa", 1.0), fix="write a positive absolute pressure, e.g. '7 bar(g)'"),
    Param("supply", "--supply", "pressure", "Pa", Range(0.0, None, lo_open=True), None,
          "Supply pressure, e.g. '8 bar(g)'.", "8 bar(g)", "supply pressure", None, ("Pa", 1.0),
          fix="write a positive absolute pressure, e.g. '8 bar(g)'"),
    Param("back", "--back", "pressure", "Pa", Range(0.0, None, lo_open=True), None,
          "Back pressure (default: the atmosphere).", "0 bar(g)", "back pressure", None, ("Pa", 1.0),
          fix="write a positive absolute pressure, e.g. '0 bar(g)'", default_note="the atmosphere, p_atm"),
    Param("until", "--until", "pressure", "Pa", Range(0.0, None, lo_open=True), None,
          "Stop pressure (default: run to equilibrium or t_max).", "2 bar(g)", "stop pressure", None, ("Pa", 1.0),
          fix="write a positive absolute pressure, e.g. '2 bar(g)'", default_note="none: runs to equilibrium or t_max"),
    Param("T0", "--T0", "temperature", "K", _TEMP_RANGE, None,
          "Initial gas temperature, e.g. '20 degC' (default: the ambient, or 20 °C).", "20 degC",
          "initial gas temperature", "tank.T0", ("K", 1.0), _TEMP_WHY, "write e.g. '20 degC' or '293.15 K'",
          "equal to ambient, or 293.15 K (20 °C) without one"),
    Param("ambient", "--ambient", "temperature", "K", _TEMP_RANGE, None,
          "Ambient temperature, e.g. '20 degC' (default: T0, or 20 °C).", "20 degC", "ambient temperature",
          "site.ambient", ("K", 1.0), _TEMP_WHY, "write e.g. '20 degC' or '293.15 K'",
          "equal to T0, or 293.15 K (20 °C) without one"),
    Param("T_supply", "--T-supply", "temperature", "K", _TEMP_RANGE, None,
          "Supply temperature, e.g. '20 degC' (default: the ambient).", "25 degC", "supply temperature",
          None, ("K", 1.0), _TEMP_WHY, "write e.g. '20 degC' or '293.15 K'", "equal to ambient"),
    Param("T_wall0", "--T-wall0", "temperature", "K", _TEMP_RANGE, None,
          "Initial wall temperature with heat-transfer, e.g. '20 degC' (default: the ambient).", "20 degC",
          "initial wall temperature", "tank.T_wall0", ("K", 1.0), _TEMP_WHY, "write e.g. '20 degC' or '293.15 K'",
          "equal to ambient"),
    Param("n", "--n", "number", "1", Range(1.0, 2.0), None,
          "Polytropic index of the polytropic thermal model, in [1, 2] (1 isothermal, 1.4 adiabatic air).", "1.3",
          "polytropic index n", "model.n", ("", 1.0), " (1 isothermal, 1.4 adiabatic for air)", "give e.g. n = 1.3",
          "required by thermal = polytropic"),
    Param("h_out", "--h-out", "quantity", "W/(m^2*K)", Range(0.0, 1e5), 5.0,
          "Outer heat-transfer coefficient [W/(m2 K)] with heat-transfer, e.g. 25 or '25 W/(m^2*K)' (default 5, still air).",
          "5 W/(m^2*K)", "outer heat-transfer coefficient h_out", "model.h_out", ("W/(m2 K)", 1.0),
          " (0 insulated, about 5 still air, 1e5 beyond condensing steam)", "give e.g. 5 (W/(m2 K), still air)",
          "h_out not given: 5 W/(m2 K) (still air)", plain_si=True),
    Param("gas", "--gas", "choice", "", None, "auto",
          "Gas model: auto (real gas where the ideal-gas density error exceeds 0.5 %) | ideal | real.", "real",
          "gas model", "model.gas", fix="use auto, ideal or real", choices=GASES,
          default_note="gas not given: auto"),
    Param("fluid", "--fluid", "choice", "", None, "air", "Fluid: air | nitrogen.", "nitrogen", "fluid",
          "model.fluid", fix="use air or nitrogen", choices=FLUIDS, default_note="fluid not given: air"),
    Param("t_max", "--t-max", "quantity", "s", Range(0.0, None, lo_open=True), None,
          "Longest simulated time, e.g. '10 min' (default: 1000 time constants of the run).", "10 min",
          "maximum simulated time t_max", None, ("s", 1.0), fix="give a duration with its unit, e.g. '10 min'",
          default_note="1000 time constants of the run"),
    Param("rtol", "--rtol", "number", "1", Range(1e-12, 1e-3), 1e-10,
          "Relative tolerance of the integrator, in [1e-12, 1e-3] (default 1e-10).", "1e-9",
          "relative tolerance rtol", None, ("", 1.0), " (the engine's finest; above 1e-3 the balances drift)",
          "give e.g. 1e-9"),
    Param("points", "--points", "integer", "1", Range(2.0, 100_000.0), 250,
          "Output samples of a run, a whole number in [2, 100000] (default 250).", "400",
          "number of output samples (points)", "model.points", ("", 1.0), "", "give e.g. 400"),
    # issue 14: the wall model and the gas-temperature sensor (heat-transfer)
    Param("wall", "--wall", "choice", "", None, "auto",
          "Wall model with heat-transfer: auto (lumped unless the conduction drop across the wall exceeds 1 K, "
          "then 1-D) | lumped | 1d.", "1d", "wall model", "model.wall", fix="use auto, lumped or 1d",
          choices={"auto": "auto", "lumped": "lumped", "1d": "1d", "1-d": "1d"},
          default_note="wall model not given: auto"),
    Param("sensor_tau", "--sensor-tau", "quantity", "s", Range(0.0, 1e4), None,
          "Time constant of a first-order gas-temperature sensor, e.g. '2 s' (default: no sensor).", "2 s",
          "sensor time constant sensor_tau", "model.sensor_tau", ("s", 1.0), " (0 reads the gas itself)",
          "give a duration with its unit, e.g. '2 s'", plain_si=True),
    Param("sensor_d", "--sensor-d", "quantity", "m", Range(0.0, 0.02, lo_open=True), None,
          "Bead diameter of a thermocouple in the gas, e.g. '0.5 mm': its time constant follows (default: "
          "no sensor).", "0.5 mm", "thermocouple bead diameter sensor_d", "model.sensor_d", ("mm", 1e-3),
          " (a bead up to 20 mm)", "give a length with its unit, e.g. '0.5 mm'"),
)}


def get(name: str) -> Param:
    """The table entry of ``name`` (the API keyword)."""
    try:
        return TABLE[name]
    except KeyError:
        raise KeyError(f"{name!r} is not a shared parameter: one of {', '.join(TABLE)}") from None


def names() -> tuple[str, ...]:
    """The names of the shared parameters, in table order."""
    return tuple(TABLE)


# ----------------------------------------------------------------------- parsers -----
def _p_atm(p: Param, value: Any, param: str, **_: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        raise InputError(f"{p.what} must be a pressure with its unit, e.g. '101.325 kPa', got {value!r}", param=param)
    if not isinstance(value, str):
        return float(units.quantity(value, "Pa", param, what=p.what))
    text = value.strip()
    num, unit = units.parse_number_unit(text, param)
    if not math.isfinite(num):
        raise InputError(f"{p.what} must be a finite number, got {value!r}: {p.fix}", param=param)
    if not unit:
        raise InputError(f"{p.what} {text!r} has no unit: write e.g. '{num:g} Pa', '101.325 kPa' or '14.7 psia'",
                         param=param)
    base, mark = units._split_marker(unit)
    if mark == "g":
        raise InputError(f"{p.what} {text!r} is absolute by definition (gauge pressures are measured from it): "
                         "write e.g. '101.325 kPa', '1.01325 bar(a)' or '14.7 psia'", param=param)
    return float(units.quantity(f"{num!r} {base}", "Pa", param, what=p.what))


def _pressure(p: Param, value: Any, param: str, *, p_atm: float | None = None, **_: Any) -> float:
    return float(units.pressure(value, param, p_atm=P_ATM_DEFAULT if p_atm is None else p_atm, what=p.what))


def _temperature(p: Param, value: Any, param: str, **_: Any) -> float:
    return float(units.temperature(value, param, what=p.what))


def _quantity(p: Param, value: Any, param: str, **_: Any) -> float:
    if p.plain_si and isinstance(value, str):
        try:
            float(value)
        except ValueError:
            pass
        else:
            return _number(p, value, param)
    return float(units.quantity(value, p.unit, param, what=p.what, default_unit=p.unit if p.plain_si else None))


def _number(p: Param, value: Any, param: str, **_: Any) -> float:
    if isinstance(value, bool):
        raise InputError(f"{p.what} must be a number, got {value!r}: {p.fix}", param=param)
    try:
        x = float(value.strip() if isinstance(value, str) else value)
    except (TypeError, ValueError):
        raise InputError(f"{p.what} must be a number, got {value!r}: {p.fix}", param=param) from None
    if not math.isfinite(x):
        raise InputError(f"{p.what} must be a finite number, got {value!r}: {p.fix}", param=param)
    return x


def _integer(p: Param, value: Any, param: str, **_: Any) -> int:
    x = _number(p, value, param)
    if x != int(x):
        raise InputError(f"{p.what} must be a whole number, got {value!r}: {p.fix}", param=param)
    return int(x)


def _choice(p: Param, value: Any, param: str, **_: Any) -> str:
    name = p.choices.get(str(value).strip().lower()) if isinstance(value, str) else None
    if name is None:
        raise InputError(f"unknown {p.what} {value!r}: {p.fix}", param=param)
    return name


def _short(value: Any) -> str:
    """repr of a value for a message, cut when long (a 400-digit integer)."""
    r = repr(value)
    return r if len(r) <= 40 else f"{r[:16]}… ({len(r)} characters)"


def _plain(p: Param, value: Any, param: str) -> Any:
    """``value`` as text or a Python float: NumPy and other real scalars become floats (an
    ``np.int64`` reads as an ``int`` does, an ``np.float32`` as a float), a NumPy boolean
    becomes a bool (which the parsers refuse), bytes and a number too large for a float are
    refused."""
    if isinstance(value, str):
        return value
    if isinstance(value, bool) or getattr(getattr(value, "dtype", None), "kind", "") == "b":
        return bool(value)  # each parser refuses a boolean in its own words
    if isinstance(value, bytes | bytearray):
        raise InputError(f"{p.what} must be text (str), not bytes, got {value!r}: {p.fix}", param=param)
    if isinstance(value, numbers.Real):
        try:
            return float(value)
        except OverflowError:
            raise InputError(f"{p.what} must be a finite number, got {_short(value)}: {p.fix}",
                             param=param) from None
    return value


_PARSERS: dict[str, Callable[..., Any]] = {
    "p_atm": _p_atm, "pressure": _pressure, "temperature": _temperature, "quantity": _quantity,
    "number": _number, "integer": _integer, "choice": _choice,
}


def parse(name: str, value: Any, *, p_atm: float | None = None, assumptions: list[str] | None = None,
          param: str | None = None) -> Any:
    """Parse the shared parameter ``name`` into its SI value, or raise InputError.

    Parameters
    ----------
    name : str
        The API keyword (a key of :data:`TABLE`).
    value : str, float, int or None
        Text with a unit (``"101.325 kPa"``, ``"20 degC"``), a number in SI, a word for
        the choices; None gives the default (or None when the entry has none).
    p_atm : float, optional
        Atmospheric pressure [Pa abs] for gauge pressures (default 101325 Pa).
    assumptions : list of str, optional
        When given, a default that is used is noted in it.
    param : str, optional
        The name the error carries (default ``name``; e.g. ``"site.atmospheric_pressure"``).

    Returns
    -------
    The SI value (float; int for ``points``; the canonical word for a choice), or None.

    >>> parse("T0", "20 degC"), parse("h_out", "5"), parse("t_max", "10 min")
    (293.15, 5.0, 600.0)
    >>> notes = []
    >>> parse("p_atm", None, assumptions=notes), notes
    (101325.0, ['p_atm not given: 101.325 kPa (the standard atmosphere)'])
    """
    p = get(name)
    key = param or name
    if value is None:
        if p.default is not None and assumptions is not None and p.default_note:
            assumptions.append(p.default_note)
        return p.default
    if p.kind == "choice" and not isinstance(value, str):
        raise InputError(f"unknown {p.what} {value!r}: {p.fix}", param=key)
    value = _plain(p, value, key)
    try:
        out = _PARSERS[p.kind](p, value, key, p_atm=p_atm)
    except OverflowError:
        raise InputError(f"{p.what} must be a finite number, got {_short(value)}: {p.fix}", param=key) from None
    if isinstance(out, float) and not math.isfinite(out):
        raise InputError(f"{p.what} must be a finite number, got {value!r} (= {out}): {p.fix}", param=key)
    if p.range is not None and not (isinstance(out, int | float) and p.range.contains(float(out))):
        u, f = p.display or (p.unit, 1.0)
        num = f"{out / f:.6g}{' ' + u if u else ''}"
        if not isinstance(value, str) or p.kind in ("number", "integer"):
            head = f"{p.what} = {num}"
        else:
            head = f"{p.what} {value!r}" + ("" if value.strip() == num else f" = {num}")
        raise InputError(f"{head} {p.range.words(u, f)}{p.why}: {p.fix}", param=key)
    return out
