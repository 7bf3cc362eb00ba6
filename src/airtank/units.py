"""Unit parsing at the edges (CLI, case files, web app).

Inside airtank every quantity is an SI float: absolute pressure in Pa, temperature in K,
volume in m³, mass flow in kg/s.  This module turns user text such as ``"7 bar(g)"``,
``"10 L"``, ``"3 mm"``, ``"100 scfm"`` or ``"20 degC"`` into those floats.  pint does the
unit algebra and is imported only when a string has to be parsed.

The gauge/absolute rule (DESIGN.md): a pressure that can be gauge or absolute must say
which -- ``7 bar(g)``, ``8 bar(a)``, ``100 psig``, ``114.7 psia``, ``0.7 MPa(g)``,
``8 bara``.  A bare ``bar``/``psi``/``Pa`` is refused with a message showing both
spellings.  Pressure *differences* take plain units (``1 bar``).  A plain number is taken
as SI (Pa absolute, K, m³ ...), which is what the Python API documents.

Free-air volumes and flows name their reference state (REFERENCE.md §1): ``ANR``
(ISO 8778), ``normal``/``Nm3``/``Nl`` (DIN 1343), ``scf``/``scfm`` (14.7 psia, 68 °F),
or ``FAD``/``free`` (the given atmospheric pressure and ambient temperature).
They are converted to mass (kg) or mass flow (kg/s).

>>> pressure("7 bar(g)")
801325.0
>>> pressure("100 psig") == 100 * 6894.757293168 + 101325
True
>>> round(temperature("20 degC"), 2)
293.15
>>> quantity("10 L", "m^3")
0.01
>>> round(mass_flow("600 L/min ANR"), 6)   # 600 dm³/min at 1.185 kg/m³
0.01185
"""

from __future__ import annotations

import math
import re
import tokenize
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

from .constants import (
    P_ANR,
    P_ATM_DEFAULT,
    P_CAGI,
    P_ISO1217,
    P_NORMAL,
    P_SCF,
    P_US60,
    PSI,
    R_AIR,
    RHO_ANR,
    RHO_NORMAL,
    RHO_SCF,
    T_AMB_DEFAULT,
    T_ANR,
    T_CAGI,
    T_ISO1217,
    T_NORMAL,
    T_SCF,
    T_US60,
    T_ZERO_C,
)
from .errors import InputError

__all__ = [
    "REFERENCE_STATES",
    "ReferenceState",
    "air_mass",
    "current_notes",
    "format_pressure",
    "mass_flow",
    "noting",
    "parse_number_unit",
    "pressure",
    "pressure_difference",
    "quantity",
    "reference_density",
    "temperature",
    "temperature_difference",
]

Number = int | float

_NUM_RE = re.compile(r"^\s*([-+]?(?:\d+(?:[.,_]\d*)?|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")

# unit aliases that pint does not know or spells differently
_ALIASES = {
    "°C": "degC",
    "℃": "degC",
    "C": "degC",
    "°F": "degF",
    "F": "degF",
    "°R": "degR",
    "l": "L",
    "ltr": "L",
    "cfm": "ft^3/min",
    "cfh": "ft^3/hour",
    "gpm": "gallon/min",
    "mm2": "mm^2",
    "cm2": "cm^2",
    "m2": "m^2",
    "in2": "in^2",
    "dm3": "dm^3",
    "cm3": "cm^3",
    "mm3": "mm^3",
    "m3": "m^3",
    "ft3": "ft^3",
    "in3": "in^3",
    "lpm": "L/min",
}

_PRESSURE_UNITS = ("Pa", "kPa", "MPa", "GPa", "hPa", "bar", "mbar", "psi", "ksi", "atm",
                   "at", "mmHg", "inHg", "torr", "kgf/cm^2", "kgf/cm2", "inH2O", "mmH2O")


@lru_cache(maxsize=1)
def _ureg() -> Any:
    import pint

    ureg: Any = pint.UnitRegistry(autoconvert_offset_to_baseunit=True)
    ureg.define("kgf_cm2 = kilogram_force / centimeter ** 2")
    return ureg


def _normalise_unit(unit: str) -> str:
    u = unit.strip()
    if u in _ALIASES:
        return _ALIASES[u]
    u = u.replace("²", "^2").replace("³", "^3").replace("·", "*").replace("µ", "u")
    # dm3 -> dm^3 inside compound units, e.g. dm3/(s*bar)
    u = re.sub(r"(?<![A-Za-z^])((?:[munkcd]|)(?:m|L|l|ft|in))([23])(?![0-9])", r"\1^\2", u)
    u = re.sub(r"\bl\b", "L", u)
    return u


def parse_number_unit(text: str, param: str | None = None) -> tuple[float, str]:
    """Split ``"7.5 bar(g)"`` into ``(7.5, "bar(g)")``.

    >>> parse_number_unit("1e-3 m3/s")
    (0.001, 'm3/s')
    """
    comma_check(text, param)
    m = _NUM_RE.match(str(text))
    if not m:
        raise InputError(
            f"cannot read {text!r} as a number with a unit (e.g. '7 bar(g)', '10 L')",
            param=param,
        )
    num = float(m.group(1).replace("_", ""))
    if not math.isfinite(num):
        raise InputError(f"{text!r}: the number overflows (more than about 1.8e308): give a finite value",
                         param=param)
    return num, m.group(2)


_COMMA_RE = re.compile(r"^\s*[-+]?[\d.,_]*\d,[\d.,_]*")


def comma_check(text: Any, param: str | None = None) -> None:
    """Refuse a comma in a number: ``'1,000 L'`` (thousands) and ``'7,5 bar(g)'`` (decimal
    comma) would otherwise be misread; the decimal mark is ``'.'`` and there is no
    thousands separator.

    >>> comma_check("7.5 bar(g)")
    >>> comma_check("1,000 L")
    Traceback (most recent call last):
    ...
    airtank.errors.InputError: '1,000 L': a comma in a number is ambiguous: write 1000 L; the decimal mark is '.'
    >>> comma_check("7,5 bar(g)")
    Traceback (most recent call last):
    ...
    airtank.errors.InputError: '7,5 bar(g)': a comma in a number is ambiguous: write 7.5 bar(g); the decimal mark is '.'
    """
    t = str(text)
    m = _COMMA_RE.match(t)
    if not m:
        return
    num = m.group(0).strip()
    rest = t[m.end():].strip()
    parts = num.split(",")
    thousands = len(parts) > 1 and all(len(x) == 3 and x.isdigit() for x in parts[1:]) and "." not in num
    fixed = num.replace(",", "") if thousands else num.replace(",", ".", 1).replace(",", "")
    raise InputError(f"{t!r}: a comma in a number is ambiguous: write {fixed} {rest}".rstrip()
                     + "; the decimal mark is '.'", param=param)


def _finite(value: float, param: str | None, what: str) -> float:
    if not math.isfinite(value):
        raise InputError(f"{what} must be a finite number, got {value!r}", param=param)
    return value


_FAST = {
    ("Pa", "Pa"): 1.0, ("kPa", "Pa"): 1e3, ("MPa", "Pa"): 1e6, ("hPa", "Pa"): 100.0,
    ("bar", "Pa"): 1e5, ("mbar", "Pa"): 100.0, ("psi", "Pa"): PSI, ("atm", "Pa"): 101325.0,
    ("kgf/cm^2", "Pa"): 98066.5, ("at", "Pa"): 98066.5,
    ("m", "m"): 1.0, ("mm", "m"): 1e-3, ("cm", "m"): 1e-2, ("in", "m"): 0.0254, ("ft", "m"): 0.3048,
    ("m^3", "m^3"): 1.0, ("L", "m^3"): 1e-3, ("dm^3", "m^3"): 1e-3, ("ft^3", "m^3"): 0.3048**3,
    ("s", "s"): 1.0, ("min", "s"): 60.0, ("h", "s"): 3600.0, ("ms", "s"): 1e-3,
    ("kg", "kg"): 1.0, ("g", "kg"): 1e-3, ("K", "K"): 1.0,
    ("dm^3/(s*bar)", "m^3/(s*Pa)"): 1e-8, ("L/(s*bar)", "m^3/(s*Pa)"): 1e-8,
    ("m^3/(s*Pa)", "m^3/(s*Pa)"): 1.0, ("mm^2", "m^2"): 1e-6, ("m^2", "m^2"): 1.0,
}


# --- the common units without pint (issue 13: pint's registry costs 0.3-0.5 s to build) --
# symbol -> (factor to SI, dimension exponents of (length, mass, time, temperature)).  Exact
# factors; tests/test_units_fast.py checks every entry against pint.  Offset temperatures
# (degC, degF) are not here: inside a compound unit they go to pint, as before.
_L, _M, _T, _K = (1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1)
_PRESSURE_DIM = (-1, 1, -2, 0)
_ENERGY_DIM = (2, 1, -2, 0)
_POWER_DIM = (2, 1, -3, 0)
_FAST_UNITS: dict[str, tuple[float, tuple[int, int, int, int]]] = {
    "m": (1.0, _L), "mm": (1e-3, _L), "cm": (1e-2, _L), "dm": (0.1, _L), "km": (1e3, _L), "um": (1e-6, _L),
    "in": (0.0254, _L), "inch": (0.0254, _L), "ft": (0.3048, _L), "foot": (0.3048, _L), "yd": (0.9144, _L),
    "L": (1e-3, (3, 0, 0, 0)), "mL": (1e-6, (3, 0, 0, 0)), "gallon": (3.785411784e-3, (3, 0, 0, 0)),
    "kg": (1.0, _M), "g": (1e-3, _M), "mg": (1e-6, _M), "lb": (0.45359237, _M),
    "s": (1.0, _T), "ms": (1e-3, _T), "min": (60.0, _T), "h": (3600.0, _T), "hr": (3600.0, _T),
    "hour": (3600.0, _T), "d": (86400.0, _T), "day": (86400.0, _T),
    "K": (1.0, _K), "kelvin": (1.0, _K),
    "Pa": (1.0, _PRESSURE_DIM), "hPa": (100.0, _PRESSURE_DIM), "kPa": (1e3, _PRESSURE_DIM),
    "MPa": (1e6, _PRESSURE_DIM), "GPa": (1e9, _PRESSURE_DIM), "bar": (1e5, _PRESSURE_DIM),
    "mbar": (100.0, _PRESSURE_DIM), "psi": (PSI, _PRESSURE_DIM), "atm": (101325.0, _PRESSURE_DIM),
    "N": (1.0, (1, 1, -2, 0)), "kN": (1e3, (1, 1, -2, 0)),
    "J": (1.0, _ENERGY_DIM), "kJ": (1e3, _ENERGY_DIM), "MJ": (1e6, _ENERGY_DIM), "Wh": (3600.0, _ENERGY_DIM),
    "kWh": (3.6e6, _ENERGY_DIM), "MWh": (3.6e9, _ENERGY_DIM),
    "W": (1.0, _POWER_DIM), "kW": (1e3, _POWER_DIM), "MW": (1e6, _POWER_DIM),
}
_UNIT_TOKEN = re.compile(r"\s*(\*\*|[*/^()]|[-+]?\d+(?:\.\d+)?|[A-Za-z_]+)")


@lru_cache(maxsize=512)
def _fast_unit(unit: str) -> tuple[float, tuple[int, ...]] | None:
    """(factor to SI, dimension) of a product/quotient of the units in :data:`_FAST_UNITS`
    (``dm^3/(s*bar)``, ``W/(m^2*K)``, ``kJ/kg``), or None if any part is not there (pint
    then reads it).

    >>> f, dim = _fast_unit("dm^3/(s*bar)")
    >>> round(f / 1e-8, 12), dim
    (1.0, (4, -1, 1, 0))
    >>> _fast_unit("degC/s") is None
    True
    """
    toks: list[str] = []
    pos, text = 0, unit.strip()
    while pos < len(text):
        m = _UNIT_TOKEN.match(text, pos)
        if not m:
            return None
        toks.append(m.group(1))
        pos = m.end()
    if not toks:
        return None
    i = 0

    def atom() -> tuple[float, tuple[int, ...]] | None:
        nonlocal i
        if i >= len(toks):
            return None
        tok = toks[i]
        i += 1
        if tok == "(":
            inner = expr()
            if inner is None or i >= len(toks) or toks[i] != ")":
                return None
            i += 1
            base = inner
        elif tok in _FAST_UNITS:
            base = _FAST_UNITS[tok]
        else:
            return None
        if i < len(toks) and toks[i] in ("^", "**"):
            if i + 1 >= len(toks):
                return None
            try:
                k = int(toks[i + 1])
            except ValueError:
                return None
            i += 2
            base = (base[0] ** k, tuple(d * k for d in base[1]))
        return base

    def expr() -> tuple[float, tuple[int, ...]] | None:
        nonlocal i
        left = atom()
        while left is not None and i < len(toks) and toks[i] in ("*", "/"):
            op = toks[i]
            i += 1
            right = atom()
            if right is None:
                return None
            sign = 1 if op == "*" else -1
            left = (left[0] * right[0] if sign > 0 else left[0] / right[0],
                    tuple(a + sign * b for a, b in zip(left[1], right[1], strict=True)))
        return left

    out = expr()
    return out if out is not None and i == len(toks) else None


def _convert(value: float, unit: str, target: str, param: str | None, what: str) -> float:
    out = _convert_any(value, unit, target, param, what)
    if not math.isfinite(out):
        raise InputError(f"{what} '{value:g} {unit}' overflows in {target} (more than about 1.8e308): give a "
                         "finite value", param=param)
    return out


def _convert_any(value: float, unit: str, target: str, param: str | None, what: str) -> float:
    u = _normalise_unit(unit)
    fast = _FAST.get((u, target))
    if fast is not None:
        return value * fast
    if u == target and _fast_unit(u) is not None:
        return value
    a, b = _fast_unit(u), _fast_unit(target)
    if a is not None and b is not None:
        if a[1] != b[1]:
            raise InputError(
                f"{what} {value:g} {unit} has the wrong dimension: expected something convertible to {target}",
                param=param)
        return value * (a[0] / b[0])
    ureg = _ureg()
    import pint

    try:
        q = ureg.Quantity(value, _normalise_unit(unit))
        return float(q.to(target).magnitude)
    except pint.errors.DimensionalityError:
        raise InputError(
            f"{what} {value:g} {unit} has the wrong dimension: expected something convertible to {target}",
            param=param,
        ) from None
    except (pint.errors.UndefinedUnitError, AttributeError, TypeError, ValueError,
            AssertionError, pint.errors.DefinitionSyntaxError, tokenize.TokenError, SyntaxError):
        # (pint's tokenizer raises TokenError on an unbalanced bracket: '10 l/(s')
        raise InputError(f"unknown unit {unit!r} in {what} '{value:g} {unit}'", param=param) from None


def quantity(
    value: Any,
    target: str,
    param: str | None = None,
    *,
    what: str | None = None,
    positive: bool = False,
    nonnegative: bool = False,
    default_unit: str | None = None,
) -> float:
    """Convert ``value`` (number in SI, or text with a unit) to a float in ``target`` units.

    Parameters
    ----------
    value : float or str
        A number (taken to be in ``target`` units, or ``default_unit`` if given) or text
        such as ``"10 L"``.
    target : str
        pint unit string of the result, e.g. ``"m^3"``, ``"m"``, ``"s"``, ``"kg/s"``.
    param : str, optional
        Parameter name for error messages.
    positive, nonnegative : bool
        Refuse values ``<= 0`` / ``< 0``.

    >>> quantity("3 mm", "m")
    0.003
    >>> quantity("2 h", "s")
    7200.0
    >>> quantity(-1, "m^3", "volume", positive=True)
    Traceback (most recent call last):
    ...
    airtank.errors.InputError: volume must be positive, got -1 m^3
    """
    what = what or (param or "value")
    if isinstance(value, bool):
        raise InputError(f"{what} must be a number with a unit, got {value!r}", param=param)
    if isinstance(value, Number):
        out = float(value)
        if default_unit is not None:
            out = _convert(out, default_unit, target, param, what)
        shown = f"{value:g} {default_unit or target}"
    else:
        num, unit = parse_number_unit(str(value), param)
        if not unit:
            if default_unit is None:
                raise InputError(
                    f"{what} {value!r} has no unit: write it with one, e.g. '{num:g} {target}'",
                    param=param,
                )
            unit = default_unit
        out = _convert(num, unit, target, param, what)
        shown = str(value).strip()
    _finite(out, param, what)
    if positive and not out > 0:
        raise InputError(f"{what} must be positive, got {shown}", param=param)
    if nonnegative and out < 0:
        raise InputError(f"{what} must not be negative, got {shown}", param=param)
    return out


_GAUGE_RE = re.compile(r"^(?P<u>.*?)\s*(?:\((?P<m1>g|a|gauge|abs|absolute|ga|gage)\)|(?P<m2>\s(?:gauge|gage|abs|absolute|g|a)))$", re.I)
_SUFFIX = {"psig": ("psi", "g"), "psia": ("psi", "a"), "barg": ("bar", "g"), "bara": ("bar", "a"),
           "kPag": ("kPa", "g"), "kPaa": ("kPa", "a"), "MPag": ("MPa", "g"), "MPaa": ("MPa", "a"),
           "Pag": ("Pa", "g"), "Paa": ("Pa", "a"), "mbarg": ("mbar", "g"), "mbara": ("mbar", "a"),
           "atma": ("atm", "a")}


def _split_marker(unit: str) -> tuple[str, str | None]:
    u = unit.strip()
    if u in _SUFFIX:
        return _SUFFIX[u]
    m = _GAUGE_RE.match(u)
    if m:
        mark = (m.group("m1") or m.group("m2") or "").strip().lower()
        return m.group("u").strip(), ("g" if mark in ("g", "gauge", "gage", "ga") else "a")
    return u, None


def pressure(
    value: Any,
    param: str | None = None,
    *,
    p_atm: float = P_ATM_DEFAULT,
    what: str = "pressure",
    allow_vacuum: bool = True,
) -> float:
    """Parse a pressure that must be marked gauge or absolute; return Pa absolute.

    Parameters
    ----------
    value : float or str
        A number is Pa absolute.  Text must carry a marker: ``7 bar(g)``, ``8 bar(a)``,
        ``100 psig``, ``114.7 psia``, ``0.7 MPa(g)``, ``8 bara``.
    p_atm : float
        Atmospheric pressure used for gauge values [Pa abs].

    >>> pressure("8 bar(a)")
    800000.0
    >>> pressure("0.7 MPa(g)", p_atm=100000.0)
    800000.0
    >>> pressure("7 bar", "p0")
    Traceback (most recent call last):
    ...
    airtank.errors.InputError: p0 '7 bar' does not say gauge or absolute: write '7 bar(g)' (gauge) or '7 bar(a)' (absolute)
    """
    if isinstance(value, bool):
        raise InputError(f"{what} must be a number with a unit, got {value!r}", param=param)
    if isinstance(value, Number):
        p = _finite(float(value), param, what)
    else:
        text = str(value).strip()
        num, unit = parse_number_unit(text, param)
        name = param or what
        if not unit:
            raise InputError(
                f"{name} {text!r} has no unit: write e.g. '{num:g} bar(g)' (gauge) or '{num:g} bar(a)' (absolute)",
                param=param,
            )
        base, mark = _split_marker(unit)
        if mark is None:
            b = base if base else "bar"
            if base in ("psi",):
                hint = f"'{num:g} psig' (gauge) or '{num:g} psia' (absolute)"
            else:
                hint = f"'{num:g} {b}(g)' (gauge) or '{num:g} {b}(a)' (absolute)"
            raise InputError(f"{name} {text!r} does not say gauge or absolute: write {hint}", param=param)
        p = _convert(num, base, "Pa", param, what)
        if mark == "g":
            p += p_atm
    if p <= 0.0:
        raise InputError(
            f"{param or what} {value!r} is {p:g} Pa absolute: an absolute pressure must be positive",
            param=param,
        )
    if not allow_vacuum and p < p_atm:
        raise InputError(f"{param or what} {value!r} is below atmospheric pressure", param=param)
    return p


def pressure_difference(value: Any, param: str | None = None, *, what: str = "pressure difference",
                        positive: bool = True) -> float:
    """Parse a pressure difference (plain units, no gauge/absolute marker) to Pa.

    >>> pressure_difference("1 bar")
    100000.0
    >>> pressure_difference("2 psi") == 2 * 6894.757293168
    True
    """
    if isinstance(value, str):
        num, unit = parse_number_unit(value, param)
        base, mark = _split_marker(unit)
        if mark is not None:
            raise InputError(
                f"{param or what} {value!r} is a pressure difference: write it without (g)/(a), e.g. '{num:g} {base}'",
                param=param,
            )
        if base == "psid":
            base = "psi"
        value = f"{num} {base}"
    return quantity(value, "Pa", param, what=what, positive=positive, nonnegative=not positive)


def temperature(value: Any, param: str | None = None, *, what: str = "temperature") -> float:
    """Parse a temperature; a number is kelvin.  Returns K (> 0).

    >>> temperature("68 degF")
    293.15
    >>> temperature("-10 °C")
    263.15
    """
    if isinstance(value, str):
        num, unit = parse_number_unit(value, param)
        u = _normalise_unit(unit)
        if u in ("degC", "celsius"):
            t = num + T_ZERO_C
        elif u in ("degF", "fahrenheit"):
            t = (num - 32.0) / 1.8 + T_ZERO_C
        elif u in ("K", "kelvin"):
            t = num
        elif u in ("degR", "R", "rankine"):
            t = num / 1.8
        elif not u:
            raise InputError(f"{param or what} {value!r} has no unit: write e.g. '20 degC' or '293.15 K'", param=param)
        else:
            raise InputError(f"unknown temperature unit {unit!r} in {param or what}: use K, degC or degF", param=param)
        t = round(t, 12)
    else:
        t = float(quantity(value, "K", param, what=what))
    _finite(t, param, what)
    if t <= 0:
        raise InputError(f"{param or what} {value!r} is at or below absolute zero", param=param)
    return t


def temperature_difference(value: Any, param: str | None = None) -> float:
    """Parse a temperature difference (``5 K``, ``9 delta_degF``); returns K."""
    if isinstance(value, str):
        num, unit = parse_number_unit(value, param)
        u = _normalise_unit(unit)
        if u in ("degC", "K"):
            return num
        if u == "degF":
            return num / 1.8
    return quantity(value, "K", param, what="temperature difference")


# --- free air ------------------------------------------------------------------------
@dataclass(frozen=True)
class ReferenceState:
    """A named reference state of free air: a volume "at" it is a mass (``rho`` × volume)."""

    name: str
    p_Pa: float
    T_K: float
    rh: float  #: relative humidity (0 = dry)
    rho: float  #: density [kg/m³]
    label: str  #: what the assumptions print
    source: str


def _dry(p: float, T: float) -> float:
    return p / (R_AIR * T)


#: the named reference states (docs/units.md has the table).  ``scf``/``scfm`` without a
#: name are ``us68``, ``Nm3``/``Nl`` are ``din1343``, ``ANR`` is ``anr``.
REFERENCE_STATES: dict[str, ReferenceState] = {s.name: s for s in (
    ReferenceState("anr", P_ANR, T_ANR, 0.65, RHO_ANR, "ANR (ISO 8778): 100 kPa, 20 °C, 65 % RH, 1.185 kg/m³",
                   "ISO 8778:2003; the reference of ISO 6358 flows"),
    ReferenceState("iso1217", P_ISO1217, T_ISO1217, 0.0, _dry(P_ISO1217, T_ISO1217),
                   "ISO 1217 standard inlet: 100 kPa, 20 °C, dry", "ISO 1217:2009 Annex C (compressor FAD)"),
    ReferenceState("din1343", P_NORMAL, T_NORMAL, 0.0, RHO_NORMAL, "normal (DIN 1343): 101.325 kPa, 0 °C, dry",
                   "DIN 1343:1990; Nm³, kWh/Nm³"),
    ReferenceState("cagi", P_CAGI, T_CAGI, 0.0, _dry(P_CAGI, T_CAGI), "CAGI: 14.5 psia, 68 °F, 0 % RH",
                   "CAGI performance data sheets (ISO 1217 in US units)"),
    ReferenceState("us68", P_SCF, T_SCF, 0.0, RHO_SCF, "US standard: 14.7 psia, 68 °F, dry",
                   "US audit practice (the default of scf/scfm here)"),
    ReferenceState("us60", P_US60, T_US60, 0.0, _dry(P_US60, T_US60), "US standard at 60 °F: 14.696 psia, 60 °F, dry",
                   "ANSI/API standard conditions (US gas industry)"),
)}
_STATE_ALIASES = {"normal": "din1343", "n": "din1343", "iso8778": "anr", "scf": "us68", "standard": "us68"}
_SITE = ("fad", "free")  # free air at the site: p_atm and T_amb
_STATE_NAMES = (*REFERENCE_STATES, *_STATE_ALIASES, *_SITE)
_REF_TOKENS = re.compile(r"\s*(?:\((?P<p>[A-Za-z0-9]+)\)|\b(?P<w>ANR|anr|normal|FAD|fad|free))\s*$")

#: the free-air texts read in this context by the state they were read at (see :func:`noting`)
_NOTES: ContextVar[dict[str, list[str]] | None] = ContextVar("airtank_unit_notes", default=None)


@contextmanager
def noting() -> Iterator[list[str]]:
    """Within the block, every free-air volume read (``100 scfm``, ``5 Nm3/h``, ``100 acfm @
    7 bar(g), 35 degC``) adds one line to the yielded list saying which reference state and
    density it was read at: the CLI prints them among the ``assumptions``.

    Texts read at the same state share one line.

    >>> with noting() as notes:
    ...     _ = mass_flow("100 scfm (cagi)"), mass_flow("2 m3/min FAD"), mass_flow("1 m3/min FAD")
    >>> notes
    ["'100 scfm (cagi)' read at CAGI: 14.5 psia, 68 °F, 0 % RH (1.1881 kg/m³)", "'2 m3/min FAD', '1 m3/min FAD' read as free air at the site, 1.01325 bar(a), 20 °C, dry (1.2041 kg/m³)"]
    """
    by_state: dict[str, list[str]] = {}
    notes: list[str] = []
    token = _NOTES.set(by_state)
    try:
        yield notes
    finally:
        _NOTES.reset(token)
        notes[:] = _render(by_state)


def _render(by_state: dict[str, list[str]]) -> list[str]:
    return [f"{', '.join(repr(t) for t in texts)} {state}" for state, texts in by_state.items()]


def current_notes() -> list[str]:
    """The notes of the enclosing :func:`noting` block so far (empty outside one)."""
    return _render(_NOTES.get() or {})


def _note(text: str, state: str) -> None:
    by_state = _NOTES.get()
    if by_state is not None:
        texts = by_state.setdefault(state, [])
        if text not in texts:
            texts.append(text)


def _state(tag: str, param: str | None) -> ReferenceState | None:
    """The named state of a tag (None: free air at the site)."""
    t = tag.lower().strip("()")
    t = _STATE_ALIASES.get(t, t)
    if t in _SITE:
        return None
    if t not in REFERENCE_STATES:
        raise InputError(f"unknown reference state {tag!r}: use {', '.join(REFERENCE_STATES)}, normal or FAD "
                         "(docs/units.md)", param=param)
    return REFERENCE_STATES[t]


def _reference_density(tag: str, p_atm: float, T_amb: float) -> float:
    st = _state(tag, None)
    return _dry(p_atm, T_amb) if st is None else st.rho  # FAD / free air at the site


def _actual(cond: str, text: str, param: str | None, p_atm: float) -> tuple[float, float]:
    parts = [c.strip() for c in cond.split(",")]
    if len(parts) != 2 or not all(parts):
        raise InputError(f"{text!r}: give the actual conditions after '@' as a pressure and a temperature, "
                         f"e.g. '@ 7 bar(g), 35 degC'", param=param)
    return pressure(parts[0], param, p_atm=p_atm, what="actual pressure"), temperature(parts[1], param)


def _split_reference(text: str, param: str | None, p_atm: float = P_ATM_DEFAULT,
                     T_amb: float = T_AMB_DEFAULT) -> tuple[float, str, float | None, str | None]:
    """``(number, volume unit, density [kg/m³] or None, what the density is)`` of a free-air
    text; density None: no reference state (a mass, or a volume that lacks one)."""
    head, at, cond = str(text).partition("@")
    num, unit = parse_number_unit(head, param)
    u = unit.strip()
    tag: str | None = None
    m = _REF_TOKENS.search(u)
    if m and (m.group("w") or m.group("p").lower() in _STATE_NAMES):
        tag = m.group("w") or m.group("p")
        u = u[: m.start()].strip()
    elif m and _fast_unit(_normalise_unit(u[: m.start()])) is not None:
        _state(m.group("p"), param)  # '1 m3/min (foo)': says which names there are
    kind: str | None = None  # "normal", "standard", "actual", "inlet"
    m2 = re.match(r"^N(m3|m\^3|l|L|dm3|dm\^3)(.*)$", u)
    if m2:
        kind, u = "normal", m2.group(1) + m2.group(2)
    m3 = re.match(r"^([sai])(cfm|cfh|cf|cfs)$", u)
    if m3:
        kind = {"s": "standard", "a": "actual", "i": "inlet"}[m3.group(1)]
        u = {"cfm": "ft^3/min", "cfh": "ft^3/hour", "cf": "ft^3", "cfs": "ft^3/s"}[m3.group(2)]
    if u in ("sL/min", "slpm", "SLPM"):
        if tag is not None:
            raise InputError(f"{text!r} names two reference states ({u} is ANR and {tag}): keep one", param=param)
        tag, u = "anr", "L/min"
    shown = str(text).strip()
    if at:
        if tag is not None or kind in ("normal", "standard"):
            raise InputError(f"{shown!r}: a standard or normal volume has fixed conditions; '@ p, T' is for an "
                             "actual volume: write e.g. '100 acfm @ 7 bar(g), 35 degC' or '100 scfm (cagi)'",
                             param=param)
        p, T = _actual(cond, shown, param, p_atm)
        what = "inlet" if kind == "inlet" else "actual"
        _note(shown, f"read at the {what} conditions {p / 1e5:.6g} bar(a), {T - T_ZERO_C:.4g} °C, dry air "
                     f"(ideal gas, {_dry(p, T):.5g} kg/m³)")
        return num, u, _dry(p, T), what
    if kind == "actual":
        raise InputError(f"{shown!r}: acfm is a flow at the actual conditions: give their pressure and temperature, "
                         f"e.g. '{num:g} {unit.strip()} @ 7 bar(g), 35 degC'", param=param)
    if kind == "inlet":
        if tag is not None:
            raise InputError(f"{shown!r}: icfm is at the inlet conditions; write '@ p, T' for others", param=param)
        _note(shown, f"read at the inlet conditions of the site, {p_atm / 1e5:.6g} bar(a), "
                     f"{T_amb - T_ZERO_C:.4g} °C, dry air ({_dry(p_atm, T_amb):.5g} kg/m³; give others as '@ p, T')")
        return num, u, _dry(p_atm, T_amb), "inlet"
    if kind == "normal":
        if tag is not None and _state(tag, param) is not REFERENCE_STATES["din1343"]:
            raise InputError(f"{shown!r} names two reference states (N… is normal and {tag}): keep one", param=param)
        tag = "din1343"
    if kind == "standard":
        if tag is None:
            tag = "us68"
        elif _state(tag, param) is None or _state(tag, param) in (REFERENCE_STATES["din1343"],
                                                                  REFERENCE_STATES["anr"]):
            raise InputError(f"{shown!r} names two reference states (s… is US standard and {tag}): keep one, or "
                             "name the standard: (cagi), (us68), (us60), (iso1217)", param=param)
    if tag is None:
        return num, u, None, None
    st = _state(tag, param)
    if st is None:
        _note(shown, f"read as free air at the site, {p_atm / 1e5:.6g} bar(a), {T_amb - T_ZERO_C:.4g} °C, dry "
                     f"({_dry(p_atm, T_amb):.5g} kg/m³)")
        return num, u, _dry(p_atm, T_amb), "fad"
    _note(shown, f"read at {st.label}" + ("" if "kg/m³" in st.label else f" ({st.rho:.5g} kg/m³)"))
    return num, u, st.rho, st.name


def mass_flow(value: Any, param: str | None = None, *, p_atm: float = P_ATM_DEFAULT,
              T_amb: float = T_AMB_DEFAULT, what: str = "flow", nonnegative: bool = True) -> float:
    """Parse a mass flow or a free-air volume flow with its reference state; return kg/s.

    Accepts ``kg/s``, ``g/min``; ``L/min ANR``, ``dm3/min (ANR)``, ``Nm3/h``, ``scfm``,
    ``m3/min FAD`` (free air at ``p_atm`` and ``T_amb``).  A volumetric flow without a
    reference state is refused.  A number is kg/s.

    >>> round(mass_flow("100 scfm"), 4)
    0.0568
    >>> mass_flow("1 m3/min")
    Traceback (most recent call last):
    ...
    airtank.errors.InputError: flow '1 m3/min' is a volume flow without a reference state: write '1 m3/min ANR', '1 Nm3/min' (normal), '1 m3/min FAD' (free air at the site) or use scfm
    """
    if not isinstance(value, str):
        return quantity(value, "kg/s", param, what=what, nonnegative=nonnegative)
    num, unit, rho, tag = _split_reference(value, param, p_atm, T_amb)
    if not unit:
        raise InputError(
            f"{param or what} {value!r} has no unit: write e.g. '{num:g} g/s', '{num:g} L/min ANR', "
            f"'{num:g} Nm3/h' or '{num:g} scfm'", param=param)
    fu = _fast_unit(_normalise_unit(unit))
    if fu is not None:
        is_mass_flow = fu[1] == (0, 1, -1, 0)
    else:
        ureg = _ureg()
        try:
            dim = ureg.Quantity(1.0, _normalise_unit(unit)).dimensionality
        except Exception:
            raise InputError(f"unknown unit {unit!r} in {param or what} {value!r}", param=param) from None
        is_mass_flow = dim == ureg.Quantity(1.0, "kg/s").dimensionality
    if is_mass_flow:
        if tag:
            raise InputError(f"{param or what} {value!r}: a mass flow has no reference state", param=param)
        return quantity(f"{num} {unit}", "kg/s", param, what=what, nonnegative=nonnegative)
    if tag is None:
        raise InputError(
            f"{param or what} {value!r} is a volume flow without a reference state: write "
            f"'{num:g} {unit} ANR', '{num:g} N{unit}' (normal), '{num:g} {unit} FAD' (free air at the site) or use scfm",
            param=param,
        )
    qv = quantity(f"{num} {unit}", "m^3/s", param, what=what, nonnegative=nonnegative)
    assert rho is not None
    return qv * rho


def air_mass(value: Any, param: str | None = None, *, p_atm: float = P_ATM_DEFAULT,
             T_amb: float = T_AMB_DEFAULT, what: str = "amount of air") -> float:
    """Parse an amount of air (``kg``, or a free-air volume with a reference state); kg.

    >>> round(air_mass("1 Nm3"), 3)
    1.292
    """
    if not isinstance(value, str):
        return quantity(value, "kg", param, what=what, nonnegative=True)
    num, unit, rho, _tag = _split_reference(value, param, p_atm, T_amb)
    if not unit:
        raise InputError(f"{param or what} {value!r} has no unit: write e.g. '{num:g} kg', '{num:g} m3 FAD' "
                         f"or '{num:g} Nm3'", param=param)
    if rho is None:
        return quantity(f"{num} {unit}", "kg", param, what=what, nonnegative=True)
    V = quantity(f"{num} {unit}", "m^3", param, what=what, nonnegative=True)
    return V * rho


def reference_density(state: str, *, p_atm: float = P_ATM_DEFAULT, T_amb: float = T_AMB_DEFAULT) -> float:
    """Density [kg/m³] of free air at a named reference state (:data:`REFERENCE_STATES`:
    anr, iso1217, din1343 or normal, cagi, us68 or scf, us60; fad: the site's p_atm, T_amb).

    >>> reference_density("anr")
    1.185
    >>> round(reference_density("cagi"), 4)
    1.1881
    """
    s = state.lower()
    if s not in _STATE_NAMES:
        raise InputError(f"unknown reference state {state!r}: use {', '.join(REFERENCE_STATES)}, normal, scf "
                         "or fad", param="reference")
    return _reference_density(s, p_atm, T_amb)


def format_pressure(p: float, unit: str = "bar", *, gauge: bool = False, p_atm: float = P_ATM_DEFAULT,
                    digits: int = 4) -> str:
    """Format an absolute pressure [Pa] for people: ``format_pressure(8e5)`` → ``'8 bar(a)'``.

    >>> format_pressure(801325.0, gauge=True)
    '7 bar(g)'
    >>> format_pressure(8e5, "psi")
    '116 psia'
    """
    factor = {"bar": 1e5, "Pa": 1.0, "kPa": 1e3, "MPa": 1e6, "psi": PSI}[unit]
    v = (p - p_atm if gauge else p) / factor
    s = f"{v:.{digits}g}"
    if unit == "psi":
        return f"{s} psi{'g' if gauge else 'a'}"
    return f"{s} {unit}({'g' if gauge else 'a'})"


_ = (P_NORMAL, P_SCF)  # re-exported names used by docs
