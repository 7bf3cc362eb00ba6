"""Parse a component SPEC (CLI, case files, API strings) into a flow component.

Grammar: ``key=value`` pairs separated by commas; components separated by ``;`` are in
series, by ``|`` in parallel (``;`` binds weaker than ``|``).

* ``C=1.2 dm3/(s*bar), b=0.45[, m=0.5][, dpc=0.2 bar][, check]`` — ISO 6358
* ``d=3 mm, cd=0.8[, b=0.5]`` — orifice as ISO 6358, C = A·C_d·K (review eq. 48)
* ``nozzle, d=3 mm, cd=0.84`` — isentropic nozzle (κ, Z of the gas)
* ``S=5 mm2[, b=0.5]`` — JIS effective area, C = S/5 (b default 0.5)
* ``cv=0.6`` / ``kv=0.5`` [``, b=0.3``] — approximate conversions (C ≈ 4.0·Cv, 4.78·Kv)

Each single component is made by a *builder* from a registry: the first builder whose
keyword is among the keys (or whose predicate accepts them) builds it.  A user adds a
kind of component with :func:`register_builder` (tried before the built-in ones).

>>> c = component("C=1.2 dm3/(s*bar), b=0.45")
>>> round(c.C, 12), c.b, c.m
(1.2e-08, 0.45, 0.5)
>>> component("S=5 mm2").note
'C from the JIS effective area S (S = 5 C), b = 0.5 assumed'
>>> component("d=3 mm, cd=0.8, q=1")
Traceback (most recent call last):
...
airtank.errors.InputError: unknown key 'q' in component 'd=3 mm, cd=0.8, q=1': use C, b, m, dpc, check, d, cd, S, cv, kv, nozzle
>>> component("d=3 mm, cd=0.8 || cv=0.5")
Traceback (most recent call last):
...
airtank.errors.InputError: empty element in component SPEC 'd=3 mm, cd=0.8 || cv=0.5' ('|' separates parallel components, with one on each side; '||' is not an operator): remove the extra '|'

Elements are strict: an empty element (``;;``, ``||``, ``,,``, a separator at an end) or a
key without a value is an error; a default the SPEC leaves out (the nozzle's cd = 0.84,
the b of S=, cv=, kv=) is stated in the component's ``note``, which the engine lists in
``assumptions``.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

from ..errors import InputError
from ..units import pressure_difference, quantity
from .components import ISO6358, Nozzle, Orifice, S_to_C, cv_to_C, kv_to_C
from .network import Parallel, Series
from .protocol import FlowComponent, as_component

__all__ = ["SpecFields", "component", "register_builder", "unregister_builder"]

#: a builder makes one component from the fields of its SPEC
Builder = Callable[["SpecFields"], Any]
#: which SPECs a builder takes: a keyword that must be among the keys, or a predicate on them
Match = str | Callable[[Mapping[str, str]], bool]

#: the size keys of the built-in components: a SPEC gives exactly one of them
_SIZE_KEYS = ("C", "d", "S", "cv", "kv")
#: spelling (lower case) → key, for the built-in keys
_BUILTIN_ALIASES = {"c": "C", "s": "S", "a": "S", "dp_crack": "dpc", "dpc": "dpc", "cd": "cd", "d": "d",
                    "b": "b", "m": "m", "cv": "cv", "kv": "kv", "check": "check", "nozzle": "nozzle",
                    "orifice": "orifice"}
#: the keys the error message lists, in this order
_BUILTIN_KEYS = ("C", "b", "m", "dpc", "check", "d", "cd", "S", "cv", "kv", "nozzle")
#: keys that only mark a SPEC (dropped): ``orifice, d=3 mm, cd=0.8`` is an orifice anyway
_IGNORED = ("orifice",)


def _num(v: str, key: str, spec: str, param: str) -> float:
    try:
        x = float(v)
    except ValueError:
        raise InputError(f"{key}={v!r} in component {spec!r} is not a number", param=param) from None
    return x


@dataclass
class SpecFields:
    """The keys of one component SPEC, handed to a builder.

    ``values`` maps each key (in its registered spelling) to its text ('' for a flag such
    as ``check``).  The modifiers every built-in component shares are parsed already:
    ``b`` (None if not given), ``m`` (default 0.5), ``dp_crack`` [Pa] (``dpc=``, default 0)
    and ``reverse`` (False with ``check``).
    """

    spec: str
    param: str
    values: dict[str, str]
    b: float | None = None
    m: float = 0.5
    dp_crack: float = 0.0
    reverse: bool = True
    _kind: str | None = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        v, spec, param = self.values, self.spec, self.param
        if "b" in v:
            self.b = _num(v["b"], "b", spec, param)
        if "m" in v:
            self.m = _num(v["m"], "m", spec, param)
        if "dpc" in v:
            self.dp_crack = pressure_difference(v["dpc"], param, what="cracking pressure", positive=False)
        self.reverse = "check" not in v

    def number(self, key: str, default: str | None = None) -> float:
        """The value of ``key`` as a plain number (``default`` text if the key is absent)."""
        text = self.values.get(key, default)
        if text is None:
            raise InputError(f"component {self.spec!r} needs {key}=", param=self.param)
        return _num(text, key, self.spec, self.param)

    def quantity(self, key: str, unit: str, what: str, *, default_unit: str | None = None) -> float:
        """The value of ``key`` converted to ``unit`` (SI), which must be positive
        (:func:`airtank.units.quantity`; a bare number is in ``default_unit`` if given)."""
        if key not in self.values:
            raise InputError(f"component {self.spec!r} needs {key}= ({what})", param=self.param)
        return quantity(self.values[key], unit, self.param, what=what, positive=True, default_unit=default_unit)

    @property
    def kind(self) -> str:
        """The one size key of a built-in component (C, d, S, cv or kv) the SPEC gives."""
        if self._kind is None:
            kinds = [k for k in _SIZE_KEYS if k in self.values]
            if len(kinds) != 1:
                raise InputError(
                    f"component {self.spec!r} must give exactly one of C=, d=, S=, cv=, kv= "
                    f"(got {', '.join(kinds) or 'none'})", param=self.param)
            self._kind = kinds[0]
        return self._kind


@dataclass
class _Entry:
    match: Match
    test: Callable[[Mapping[str, str]], bool]
    builder: Builder
    sized: bool  # built-in: the SPEC must give exactly one size key (checked before building)
    keys: tuple[str, ...] = ()


_USER: list[_Entry] = []
_BUILTIN: list[_Entry] = []
_USER_KEYS: dict[str, str] = {}  # lower-case spelling → key, added by register_builder


def _test(match: Match) -> Callable[[Mapping[str, str]], bool]:
    if isinstance(match, str):
        return lambda kv: match in kv
    if callable(match):
        return match
    raise TypeError(f"a builder matches a keyword (str) or a predicate on the keys, got {match!r}")


def register_builder(match: Match, builder: Builder, *, keys: Iterable[str] = ()) -> Builder:
    """Add a kind of component to the SPEC parser.

    Parameters
    ----------
    match : str or callable
        A keyword that selects the builder when it is among the SPEC's keys (``"leak"``
        for ``leak, k=2e-9``; it becomes a key itself), or a predicate on the dict of keys.
    builder : callable
        ``builder(fields: SpecFields) -> component``; raise ``InputError(..., param=fields.param)``
        for a bad value.  A result that is not a full protocol component is wrapped by
        :func:`~airtank.flow.protocol.as_component`.
    keys : iterable of str
        The other keys the builder reads (``("k",)``); accepted in any letter case.

    User builders are tried before the built-in ones, in the order they were registered.
    Returns ``builder`` (so that it can be used as ``register_builder("leak", f)`` or kept
    for :func:`unregister_builder`).

    >>> from airtank.flow.components import ISO6358
    >>> def half_inch(f):
    ...     return ISO6358(f.number("C", "4.5") * 1e-8, f.b or 0.3, note="1/2 inch line")
    >>> _ = register_builder("halfinch", half_inch)
    >>> component("halfinch").C
    4.5e-08
    >>> unregister_builder("halfinch")
    """
    names = tuple(keys) + ((match,) if isinstance(match, str) else ())
    for k in names:
        if not (isinstance(k, str) and k.isidentifier()):
            raise TypeError(f"SPEC keys are identifiers, got {k!r}")
    _USER.append(_Entry(match, _test(match), builder, False, names))
    for k in names:
        if k.lower() not in _BUILTIN_ALIASES:
            _USER_KEYS.setdefault(k.lower(), k)
    return builder


def unregister_builder(match: Match) -> None:
    """Remove the user builder registered with ``match`` (and the keys only it added)."""
    gone = [e for e in _USER if e.match is match or (isinstance(match, str) and e.match == match)]
    if not gone:
        raise KeyError(f"no user builder registered for {match!r}")
    for e in gone:
        _USER.remove(e)
    still = {k.lower() for e in _USER for k in e.keys}
    for e in gone:
        for k in e.keys:
            if k.lower() not in still:
                _USER_KEYS.pop(k.lower(), None)


def _builtin(keyword: str) -> Callable[[Builder], Builder]:
    def deco(fn: Builder) -> Builder:
        _BUILTIN.append(_Entry(keyword, _test(keyword), fn, True))
        return fn

    return deco


@_builtin("nozzle")
def _nozzle(f: SpecFields) -> Nozzle:
    if f.kind != "d":
        raise InputError(f"a nozzle needs d= and cd=, got {f.spec!r}", param=f.param)
    extra = [k for k in ("b", "m", "dpc") if k in f.values]
    if extra:
        raise InputError(f"a nozzle takes its critical ratio from κ of the gas: remove {extra[0]}= from {f.spec!r} "
                         "(or drop 'nozzle' to use an ISO 6358 orifice with that b)", param=f.param)
    d = f.quantity("d", "m", "nozzle diameter")
    noz = Nozzle(d, f.number("cd", "0.84"), reverse=f.reverse)
    if "cd" not in f.values:
        # the engine lists a component's ``note`` in ``assumptions``
        noz.note = "nozzle cd = 0.84 assumed (not given; add ', cd=...' to set it)"  # type: ignore[attr-defined]
    return noz


@_builtin("C")
def _iso6358(f: SpecFields) -> ISO6358:
    C = f.quantity("C", "m^3/(s*Pa)", "sonic conductance C")
    if f.b is None:
        raise InputError(f"component {f.spec!r} gives C but no b: add e.g. ', b=0.3'", param=f.param)
    return ISO6358(C, f.b, f.m, f.dp_crack, f.reverse)


@_builtin("d")
def _orifice(f: SpecFields) -> ISO6358:
    d = f.quantity("d", "m", "orifice diameter")
    if "cd" not in f.values:
        raise InputError(f"orifice {f.spec!r} needs a discharge coefficient: add e.g. ', cd=0.8'", param=f.param)
    o = Orifice(d, f.number("cd"), f.b, f.m)
    o.dp_crack, o.reverse = f.dp_crack, f.reverse
    return o


@_builtin("S")
def _jis_area(f: SpecFields) -> ISO6358:
    S = f.quantity("S", "m^2", "effective area S")
    return ISO6358(S_to_C(S), 0.5 if f.b is None else f.b, f.m, f.dp_crack, f.reverse, kind="S",
                   note="C from the JIS effective area S (S = 5 C)" + (", b = 0.5 assumed" if f.b is None else ""),
                   source={"S_m2": S})


def _flow_factor(f: SpecFields) -> ISO6358:
    kind = f.kind
    x = f.number(kind)
    if not x > 0:
        raise InputError(f"{kind} must be positive, got {x:g}", param=f.param)
    C = cv_to_C(x) if kind == "cv" else kv_to_C(x)
    return ISO6358(C, 0.3 if f.b is None else f.b, f.m, f.dp_crack, f.reverse, kind=kind,
                   note=f"approximate: C from {kind.capitalize()} (C ≈ {'4.0' if kind == 'cv' else '4.78'}·"
                   f"{kind.capitalize()} dm3/(s*bar))" + (", b = 0.3 assumed" if f.b is None else ""),
                   source={kind: x})


_builtin("cv")(_flow_factor)
_builtin("kv")(_flow_factor)


def _keys_message() -> str:
    return ", ".join((*_BUILTIN_KEYS, *(k for k in _USER_KEYS.values() if k not in _BUILTIN_KEYS)))


def _fields(spec: str, param: str) -> dict[str, str]:
    kv: dict[str, str] = {}
    for part in spec.split(","):
        part = part.strip()
        if not part:
            raise InputError(f"empty element in component {spec!r} (two commas, or a comma at an end): "
                             "remove it", param=param)
        if "=" in part:
            k, v = part.split("=", 1)
            k, v = k.strip(), v.strip()
            if not v:
                raise InputError(f"{k}= has no value in component {spec!r}", param=param)
        else:
            k, v = part, ""
        key = _USER_KEYS.get(k.lower()) or _BUILTIN_ALIASES.get(k.lower())
        if key in _IGNORED:
            continue
        if key is None:
            raise InputError(f"unknown key {k!r} in component {spec!r}: use {_keys_message()}", param=param)
        if key in kv:
            raise InputError(f"key {k!r} given twice in component {spec!r}", param=param)
        kv[key] = v
    return kv


def _single(text: str, param: str) -> FlowComponent:
    spec = text.strip()
    f = SpecFields(spec, param, _fields(spec, param))
    entry = next((e for e in (*_USER, *_BUILTIN) if e.test(f.values)), None)
    if entry is None or entry.sized:
        _ = f.kind  # exactly one size key (the message lists them)
    assert entry is not None  # every size key has a built-in builder
    try:
        built = entry.builder(f)
    except InputError as exc:
        if exc.param in (None, "C", "b", "m", "d", "cd", "dp_crack"):
            raise InputError(f"component {spec!r}: {exc.message}", param=param) from None
        raise
    return as_component(built, param)


def component(spec: Any, param: str = "outlet") -> Any:
    """Return a flow component (a :class:`~airtank.flow.protocol.FlowComponent`) from a SPEC
    string, a dict of the same keys, or a component object.

    An object with a ``qm`` method is returned through
    :func:`~airtank.flow.protocol.as_component` (itself if it implements the whole
    protocol, else wrapped with the documented defaults).
    """
    if hasattr(spec, "qm"):
        return as_component(spec, param)
    if isinstance(spec, dict):
        spec = ", ".join(k if v is True else f"{k}={v}" for k, v in spec.items())
    if not isinstance(spec, str) or not spec.strip():
        raise InputError("missing component SPEC, e.g. 'C=1.2 dm3/(s*bar), b=0.45' or 'd=3 mm, cd=0.8'",
                         param=param)
    if not spec.strip(" \t;|"):
        raise InputError(f"component SPEC {spec!r} has no component, e.g. 'C=1.2 dm3/(s*bar), b=0.45'",
                         param=param)
    series = spec.split(";")
    parts: list[FlowComponent] = []
    for s in series:
        if not s.strip():
            raise InputError(f"empty element in component SPEC {spec!r} (';' separates components in series, "
                             "with one on each side): remove the extra ';'", param=param)
        par = s.split("|")
        if any(not p.strip() for p in par):
            raise InputError(f"empty element in component SPEC {spec!r} ('|' separates parallel components, "
                             "with one on each side; '||' is not an operator): remove the extra '|'", param=param)
        els = [_single(p, param) for p in par]
        parts.append(els[0] if len(els) == 1 else Parallel(els))
    return parts[0] if len(parts) == 1 else Series(parts)
