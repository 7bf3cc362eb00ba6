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
from functools import lru_cache
from typing import Any

from .constants import (
    P_ATM_DEFAULT,
    P_NORMAL,
    P_SCF,
    PSI,
    R_AIR,
    RHO_ANR,
    RHO_NORMAL,
    RHO_SCF,
    T_AMB_DEFAULT,
    T_ZERO_C,
)
from .errors import InputError

__all__ = [
    "air_mass",
    "format_pressure",
    "mass_flow",
    "parse_number_unit",
    "pressure",
    "pressure_difference",
    "quantity",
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
_REF_TOKENS = re.compile(r"\s*(\(ANR\)|ANR|\(normal\)|normal|\(FAD\)|FAD|free|\(free\)|\(n\))\s*$", re.I)


def _reference_density(tag: str, p_atm: float, T_amb: float) -> float:
    tag = tag.lower().strip("()")
    if tag == "anr":
        return RHO_ANR
    if tag in ("normal", "n"):
        return RHO_NORMAL
    if tag in ("scf", "standard"):
        return RHO_SCF
    return p_atm / (R_AIR * T_amb)  # FAD / free air at the site


def _split_reference(text: str, param: str | None) -> tuple[float, str, str | None]:
    num, unit = parse_number_unit(text, param)
    u = unit.strip()
    tag: str | None = None
    m = _REF_TOKENS.search(u)
    if m:
        tag = m.group(1)
        u = u[: m.start()].strip()
    # Nm3/h, Nm^3/min, Nl/min, NL/min
    m2 = re.match(r"^N(m3|m\^3|l|L|dm3|dm\^3)(.*)$", u)
    if m2:
        if tag is not None:
            raise InputError(f"{text!r} names two reference states (N… is normal and {tag}): keep one",
                             param=param)
        tag = "normal"
        u = m2.group(1) + m2.group(2)
    m3 = re.match(r"^s(cfm|cfh|cf|cfs)$", u)
    if m3:
        if tag is not None:
            raise InputError(f"{text!r} names two reference states (s… is US standard and {tag}): keep one",
                             param=param)
        tag = "scf"
        u = {"cfm": "ft^3/min", "cfh": "ft^3/hour", "cf": "ft^3", "cfs": "ft^3/s"}[m3.group(1)]
    if u in ("sL/min", "slpm", "SLPM"):
        tag, u = "anr", "L/min"
    return num, u, tag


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
    num, unit, tag = _split_reference(value, param)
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
    return qv * _reference_density(tag, p_atm, T_amb)


def air_mass(value: Any, param: str | None = None, *, p_atm: float = P_ATM_DEFAULT,
             T_amb: float = T_AMB_DEFAULT, what: str = "amount of air") -> float:
    """Parse an amount of air (``kg``, or a free-air volume with a reference state); kg.

    >>> round(air_mass("1 Nm3"), 3)
    1.292
    """
    if not isinstance(value, str):
        return quantity(value, "kg", param, what=what, nonnegative=True)
    num, unit, tag = _split_reference(value, param)
    if not unit:
        raise InputError(f"{param or what} {value!r} has no unit: write e.g. '{num:g} kg', '{num:g} m3 FAD' "
                         f"or '{num:g} Nm3'", param=param)
    if tag is None:
        return quantity(f"{num} {unit}", "kg", param, what=what, nonnegative=True)
    V = quantity(f"{num} {unit}", "m^3", param, what=what, nonnegative=True)
    return V * _reference_density(tag, p_atm, T_amb)


def reference_density(state: str, *, p_atm: float = P_ATM_DEFAULT, T_amb: float = T_AMB_DEFAULT) -> float:
    """Density [kg/m³] of free air at a named reference state (anr, normal, scf, fad).

    >>> reference_density("anr")
    1.185
    """
    s = state.lower()
    if s not in ("anr", "normal", "scf", "fad", "free"):
        raise InputError(f"unknown reference state {state!r}: use anr, normal, scf or fad", param="reference")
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
