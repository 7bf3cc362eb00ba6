"""Parse a component SPEC (CLI, case files, API strings) into a flow component.

Grammar: ``key=value`` pairs separated by commas; components separated by ``;`` are in
series, by ``|`` in parallel (``;`` binds weaker than ``|``).

* ``C=1.2 dm3/(s*bar), b=0.45[, m=0.5][, dpc=0.2 bar][, check]`` — ISO 6358
* ``d=3 mm, cd=0.8[, b=0.5]`` — orifice as ISO 6358, C = A·C_d·K (review eq. 48)
* ``nozzle, d=3 mm, cd=0.84`` — isentropic nozzle (κ, Z of the gas backend)
* ``S=5 mm2[, b=0.5]`` — JIS effective area, C = S/5 (b default 0.5)
* ``cv=0.6`` / ``kv=0.5`` [``, b=0.3``] — approximate conversions (C ≈ 4.0·Cv, 4.78·Kv)

>>> c = component("C=1.2 dm3/(s*bar), b=0.45")
>>> round(c.C, 12), c.b, c.m
(1.2e-08, 0.45, 0.5)
>>> component("S=5 mm2").note
'C from the JIS effective area S (S = 5 C), b = 0.5 assumed'
>>> component("d=3 mm, cd=0.8, q=1")
Traceback (most recent call last):
...
airtank.errors.InputError: unknown key 'q' in component 'd=3 mm, cd=0.8, q=1': use C, b, m, dpc, check, d, cd, S, cv, kv, nozzle
"""

from __future__ import annotations

from typing import Any

from ..constants import DM3_S_BAR
from ..errors import InputError
from ..units import pressure_difference, quantity
from .components import ISO6358, Nozzle, Orifice, S_to_C, cv_to_C, kv_to_C
from .network import Parallel, Series

_KEYS = ("C", "b", "m", "dpc", "check", "d", "cd", "S", "cv", "kv", "nozzle")


def _num(v: str, key: str, spec: str, param: str) -> float:
    try:
        x = float(v)
    except ValueError:
        raise InputError(f"{key}={v!r} in component {spec!r} is not a number", param=param) from None
    return x


def _single(text: str, param: str) -> Any:
    spec = text.strip()
    kv: dict[str, str] = {}
    for part in spec.split(","):
        part = part.strip()
        if not part:
            continue
        if "=" in part:
            k, v = part.split("=", 1)
            k, v = k.strip(), v.strip()
        else:
            k, v = part, ""
        key = {"c": "C", "s": "S", "a": "S", "dp_crack": "dpc", "dpc": "dpc", "cd": "cd",
               "d": "d", "b": "b", "m": "m", "cv": "cv", "kv": "kv", "check": "check",
               "nozzle": "nozzle", "orifice": "orifice"}.get(k.lower())
        if key == "orifice":
            continue
        if key is None:
            raise InputError(f"unknown key {k!r} in component {spec!r}: use {', '.join(_KEYS)}", param=param)
        if key in kv:
            raise InputError(f"key {k!r} given twice in component {spec!r}", param=param)
        kv[key] = v
    b = _num(kv["b"], "b", spec, param) if "b" in kv else None
    m = _num(kv["m"], "m", spec, param) if "m" in kv else 0.5
    dpc = pressure_difference(kv["dpc"], param, what="cracking pressure", positive=False) if "dpc" in kv else 0.0
    rev = "check" not in kv
    kinds = [k for k in ("C", "d", "S", "cv", "kv") if k in kv]
    if len(kinds) != 1:
        raise InputError(
            f"component {spec!r} must give exactly one of C=, d=, S=, cv=, kv= (got {', '.join(kinds) or 'none'})",
            param=param,
        )
    kind = kinds[0]
    try:
        if "nozzle" in kv:
            if kind != "d":
                raise InputError(f"a nozzle needs d= and cd=, got {spec!r}", param=param)
            extra = [k for k in ("b", "m", "dpc") if k in kv]
            if extra:
                raise InputError(f"a nozzle takes its critical ratio from κ of the gas: remove {extra[0]}= from {spec!r} "
                                 "(or drop 'nozzle' to use an ISO 6358 orifice with that b)", param=param)
            d = quantity(kv["d"], "m", param, what="nozzle diameter", positive=True)
            cd = _num(kv.get("cd", "0.84"), "cd", spec, param)
            return Nozzle(d, cd, reverse=rev)
        if kind == "C":
            C = quantity(kv["C"], "m^3/(s*Pa)", param, what="sonic conductance C", positive=True,
                         default_unit=None)
            if b is None:
                raise InputError(f"component {spec!r} gives C but no b: add e.g. ', b=0.3'", param=param)
            return ISO6358(C, b, m, dpc, rev)
        if kind == "d":
            d = quantity(kv["d"], "m", param, what="orifice diameter", positive=True)
            if "cd" not in kv:
                raise InputError(f"orifice {spec!r} needs a discharge coefficient: add e.g. ', cd=0.8'", param=param)
            cd = _num(kv["cd"], "cd", spec, param)
            o = Orifice(d, cd, b, m)
            o.dp_crack, o.reverse = dpc, rev
            return o
        if kind == "S":
            S = quantity(kv["S"], "m^2", param, what="effective area S", positive=True)
            return ISO6358(S_to_C(S), 0.5 if b is None else b, m, dpc, rev, kind="S",
                           note="C from the JIS effective area S (S = 5 C)" + (", b = 0.5 assumed" if b is None else ""),
                           source={"S_m2": S})
        x = _num(kv[kind], kind, spec, param)
        if not x > 0:
            raise InputError(f"{kind} must be positive, got {x:g}", param=param)
        C = cv_to_C(x) if kind == "cv" else kv_to_C(x)
        return ISO6358(C, 0.3 if b is None else b, m, dpc, rev, kind=kind,
                       note=f"approximate: C from {kind.capitalize()} (C ≈ {'4.0' if kind == 'cv' else '4.78'}·{kind.capitalize()} dm3/(s*bar))"
                       + (", b = 0.3 assumed" if b is None else ""),
                       source={kind: x})
    except InputError as exc:
        if exc.param in (None, "C", "b", "m", "d", "cd", "dp_crack"):
            raise InputError(f"component {spec!r}: {exc.message}", param=param) from None
        raise


def component(spec: Any, param: str = "outlet") -> Any:
    """Return a flow component from a SPEC string, a dict of the same keys, or a component."""
    if hasattr(spec, "qm"):
        return spec
    if isinstance(spec, dict):
        spec = ", ".join(k if v is True else f"{k}={v}" for k, v in spec.items())
    if not isinstance(spec, str) or not spec.strip():
        raise InputError("missing component SPEC, e.g. 'C=1.2 dm3/(s*bar), b=0.45' or 'd=3 mm, cd=0.8'",
                         param=param)
    series = [s for s in spec.split(";") if s.strip(" |\t")]
    parts = []
    for s in series:
        par = [p for p in s.split("|") if p.strip()]
        els = [_single(p, param) for p in par]
        parts.append(els[0] if len(els) == 1 else Parallel(els))
    if not parts:
        raise InputError(f"component SPEC {spec!r} has no component, e.g. 'C=1.2 dm3/(s*bar), b=0.45'",
                         param=param)
    return parts[0] if len(parts) == 1 else Series(parts)


_ = DM3_S_BAR
