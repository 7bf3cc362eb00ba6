"""Forms for the case-file workflows of the web app (``/workflow/{kind}``): vehicle, system,
brake, recovery, CAES and sweep.

A form is generated from a case (the workflow's example in ``examples/``, or a file the user
loads): its TOML tables become labelled text fields (values as strings with their units),
arrays of simple tables become repeated groups, anything deeper stays a TOML text area.  The
page sends the fields back (:func:`assemble`) to get the case as TOML, which it checks and
runs through the case API (``/api/case/check``, ``/api/case/run``): no physics here.

>>> form = form_from_case({"title": "t", "receiver": {"volume": "2 m3"},
...                        "compressor": [{"name": "A", "fad": "6.5 m3/min FAD"}]})
>>> [(s["title"], [f["key"] for f in s["fields"] if not f.get("optional")]) for s in form]
[('general', ['title']), ('receiver', ['receiver.volume']), ('compressor 1', ['compressor[0].name', 'compressor[0].fad'])]
>>> form[1]["fields"][0]["label"], form[1]["fields"][0]["help"]
('Volume', "Receiver volume, e.g. '2 m3' or '500 L'.")
>>> fields = [{"path": f["path"], "type": f["type"], "value": f["value"]} for s in form for f in s["fields"]]
>>> assemble(fields) == {"title": "t", "receiver": {"volume": "2 m3"},
...                      "compressor": [{"name": "A", "fad": "6.5 m3/min FAD"}]}
True
"""

from __future__ import annotations

import functools
import math
import tomllib
from pathlib import Path
from typing import Any

from ..errors import InputError

__all__ = ["DEFAULT_EXAMPLE", "WORKFLOW_KINDS", "assemble", "case_kind", "example_text", "examples_dir",
           "examples_for", "form_from_case"]

WORKFLOW_KINDS = ("system", "vehicle", "brake", "recovery", "caes", "sweep")
DEFAULT_EXAMPLE = {"system": "system-plant.toml", "vehicle": "vehicle-htb.toml", "brake": "brake-truck.toml",
                   "recovery": "recovery-booster.toml", "caes": "caes-harvesting.toml",
                   "sweep": "sweep-discharge-heat.toml"}
TITLES = {"system": "compressed-air system (compressors, receiver, demand)", "vehicle": "compressed-air vehicle",
          "brake": "air-brake circuits", "recovery": "exhaust-air recovery", "caes": "small CAES / energy storage",
          "sweep": "parameter sweep of the engine"}


def examples_dir() -> Path | None:
    """The example cases: the installed package's ``airtank/examples`` (the wheel carries them),
    else the source tree's ``examples/`` (:func:`airtank.cases.examples.examples_dir`)."""
    from ..cases.examples import examples_dir as _dir

    return _dir()


def case_kind(data: dict[str, Any]) -> str | None:
    """The kind of a case dict as :func:`airtank.cases.parse_case` infers it."""
    k = data.get("kind")
    if isinstance(k, str):
        return k
    if isinstance(data.get("sweep"), dict):
        return "sweep"
    if "compressor" in data:
        return "system"
    return None


def _needs_files(text: str) -> bool:
    """Cases that read other files (CSV logs, demand profiles) next to them cannot run from text."""
    import re

    return bool(re.search(r"^\s*(csv|log|file|path)\s*=", text, re.MULTILINE))


def _within_limits(data: dict[str, Any]) -> bool:
    """A case the web app would run (sweeps and system runs have bounds: :func:`airtank.web.app._bound`)."""
    if case_kind(data) not in ("sweep", "system"):
        return True
    from ..cases import parse_case
    from ..errors import AirtankError
    from .app import _bound

    try:
        _bound(parse_case(data))
    except AirtankError:
        return False
    return True


def examples_for(kind: str) -> list[str]:
    """The example files of a workflow that run from their text alone and within the web app's
    limits (default first)."""
    return list(_examples_for(kind))


@functools.lru_cache(maxsize=16)
def _examples_for(kind: str) -> tuple[str, ...]:
    d = examples_dir()
    if d is None:
        return ()
    out = []
    for p in sorted(d.glob("*.toml")):
        try:
            text = p.read_text(encoding="utf-8")
            data = tomllib.loads(text)
        except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
            continue
        if case_kind(data) == kind and not _needs_files(text) and _within_limits(data):
            out.append(p.name)
    dflt = DEFAULT_EXAMPLE.get(kind)
    if dflt in out:
        out.remove(dflt)
        out.insert(0, dflt)
    return tuple(out)


def example_text(kind: str, name: str | None) -> tuple[str, str]:
    """``(name, TOML text)`` of an example of ``kind`` (the default one if ``name`` is None)."""
    names = examples_for(kind)
    if not names:
        raise InputError(f"no example case of kind {kind!r} found (examples/ is not installed): load a case "
                         "file instead", param="example")
    name = name or names[0]
    if name not in names:
        raise InputError(f"example {name!r} is not a {kind} example: choose one of {', '.join(names)}",
                         param="example")
    d = examples_dir()
    assert d is not None
    return name, (d / name).read_text(encoding="utf-8")


def _scalar(v: Any) -> bool:
    return isinstance(v, str | int | float | bool)


def _simple_array(v: Any) -> bool:
    """An array of scalars (or of arrays of scalars): one text field with a TOML array."""
    return isinstance(v, list) and all(_scalar(x) or (isinstance(x, list) and all(_scalar(y) for y in x))
                                       for x in v)


def _key(path: list[Any]) -> str:
    from ..cases._toml import format_key

    return format_key(path)


def _field(path: list[Any], v: Any, label: str, kind: str | None = None) -> dict[str, Any]:
    from ..cases._toml import case_to_toml
    from ._labels import describe

    val: str | bool
    if isinstance(v, bool):
        typ, val = "bool", v
    elif isinstance(v, int):
        typ, val = "int", str(v)
    elif isinstance(v, float):
        typ, val = "float", repr(v)
    elif isinstance(v, str):
        typ, val = "str", v
    elif _simple_array(v):
        typ, val = "array", case_to_toml({"x": v})[len("x = "):].strip()
        if len(val) > 60 and v and all(isinstance(x, list) for x in v):  # a table: one row a line
            val = "[\n" + "".join("  " + case_to_toml({"x": x})[len("x = "):].strip() + ",\n" for x in v) + "]"
    else:  # anything deeper: the TOML text of this key
        typ, val = "toml", case_to_toml({str(path[-1]): v}).strip()
    out = {"key": _key(path), "path": path, "label": label, "type": typ, "value": val}
    d = describe(kind, path)
    if typ != "toml":
        out["label"] = d["label"]
    out["help"] = d["help"]
    if typ == "str" and d["choices"]:  # a dropdown; a value the schema does not list stays one
        out["choices"] = list(d["choices"]) + ([val] if val and val not in d["choices"] else [])
    return out


def _absent(kind: str | None, path: list[Any], present: set[str], data: dict[str, Any]) -> list[dict[str, Any]]:
    """Empty fields for the schema's keys of a table the case leaves out (the defaults apply
    while they stay empty: :func:`assemble` drops empty values)."""
    from ._labels import schema_keys, sweep_scenario_keys

    if not kind:
        return []
    if kind == "sweep" and not path:  # the keys of the scenario's engine function only
        allowed = sweep_scenario_keys(data.get("scenario")) or []
        present = present | {k for k in schema_keys(kind) if "." not in k and k not in allowed}
    prefix = ".".join(str(p) for p in path if not isinstance(p, int))
    prefix = prefix + "." if prefix else ""
    out = []
    for key, info in schema_keys(kind).items():
        if not key.startswith(prefix):
            continue
        name = key[len(prefix):]
        if "." in name or name in present or (not prefix and kind in ("brake", "recovery", "caes")):
            continue
        typ = info.get("type", "str")
        f = _field([*path, name], "", name, kind)
        f["type"] = "bool?" if typ == "bool" else typ
        f["optional"] = True
        if typ == "bool":
            f["choices"] = ["", "true", "false"]
        out.append(f)
    return out


def form_from_case(data: dict[str, Any], kind: str | None = None) -> list[dict[str, Any]]:
    """The sections of the form of a case dict: ``[{title, key, group?, fields: [{key, path, label,
    help, choices?, optional?, type, value}]}]``; ``type`` is str/int/float/bool, ``bool?`` (empty,
    true or false), ``array`` (a TOML array literal) or ``toml`` (a TOML fragment for a part too
    deep for fields).  Labels, help (with units) and choices come from the case schema of
    ``kind`` (default: the case's own) through :mod:`airtank.web._labels`; the schema's keys the
    case leaves out of its tables are empty ``optional`` fields."""
    kind = kind or case_kind(data)
    sections: list[dict[str, Any]] = []
    top: dict[str, Any] = {"title": "general", "key": "", "fields": []}  # the keys outside any table
    sections.append(top)

    def table(tbl: dict[str, Any], path: list[Any], sec: dict[str, Any]) -> None:
        subs: list[tuple[str, Any]] = []
        for k, v in tbl.items():
            if isinstance(v, dict) or (isinstance(v, list) and v and all(isinstance(x, dict) for x in v)):
                subs.append((k, v))
            else:
                sec["fields"].append(_field([*path, k], v, k, kind))
        sec["fields"].extend(_absent(kind, path, set(tbl), data))
        for k, v in subs:
            p = [*path, k]
            if isinstance(v, dict):
                s: dict[str, Any] = {"title": _key(p), "key": _key(p), "fields": []}
                sections.append(s)
                table(v, p, s)
            elif all(all(_scalar(x) or _simple_array(x) for x in it.values()) for it in v):
                for i, it in enumerate(v):
                    g: dict[str, Any] = {"title": f"{_key(p)} {i + 1}", "key": _key([*p, i]), "group": _key(p),
                                         "group_path": p, "fields": []}
                    sections.append(g)
                    for k2, v2 in it.items():
                        g["fields"].append(_field([*p, i, k2], v2, k2, kind))
                    g["fields"].extend(_absent(kind, [*p, i], set(it), data))
            else:
                sec["fields"].append(_field(p, v, f"{k} (TOML)", kind))

    table(data, [], top)
    if not top["fields"]:
        sections.remove(top)
    return sections


def _convert(f: dict[str, Any], key: str) -> Any:
    typ, v = f.get("type", "str"), f.get("value")
    if typ == "bool?":  # an optional flag: empty = not given
        if v is None or str(v).strip() == "":
            return None
        typ = "bool"
    if typ == "bool":
        if isinstance(v, bool):
            return v
        if str(v).strip().lower() in ("true", "on", "yes", "1"):
            return True
        if str(v).strip().lower() in ("false", "off", "no", "0", ""):
            return False
        raise InputError(f"{key}: write true or false, got {v!r}", param=key)
    if v is None:
        return None
    text = str(v).strip()
    if text == "":
        return None
    if typ in ("int", "float"):
        try:
            return int(text) if typ == "int" else float(text)
        except ValueError:
            try:
                return float(text)
            except ValueError:
                return text  # the case validation names the key and says what it wants
    if typ == "array":
        try:
            return tomllib.loads("x = " + text)["x"]
        except tomllib.TOMLDecodeError as exc:
            raise InputError(f"{key}: write a TOML array such as [\"0 h\", \"1 m3/min FAD\"] ({exc})",
                             param=key) from None
    if typ == "toml":
        try:
            doc = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise InputError(f"{key}: not valid TOML: {exc}", param=key) from None
        return _Fragment(doc)
    return text


class _Fragment(dict):  # type: ignore[type-arg]
    """A parsed TOML fragment: its keys go into the parent table."""


def assemble(fields: list[dict[str, Any]]) -> dict[str, Any]:
    """Build the case dict from the form's fields (``[{path, type, value}]``); empty values are
    left out (the workflow's defaults apply).  Errors name the field's key."""
    data: dict[str, Any] = {}
    for f in fields:
        path = list(f.get("path") or [])
        if not path or not all(isinstance(p, str | int) and not isinstance(p, bool) for p in path):
            raise InputError("every field needs a path of keys and indexes", param="fields")
        key = _key(path)
        val = _convert(f, key)
        if val is None:
            continue
        node: Any = data
        for i, part in enumerate(path[:-1]):
            nxt = path[i + 1]
            if isinstance(part, int):
                if not isinstance(node, list):
                    raise InputError(f"{key}: the path does not fit the case", param=key)
                while len(node) <= part:
                    node.append({} if isinstance(nxt, str) else [])
                node = node[part]
            else:
                if not isinstance(node, dict):
                    raise InputError(f"{key}: the path does not fit the case", param=key)
                node = node.setdefault(part, [] if isinstance(nxt, int) else {})
        last = path[-1]
        if isinstance(val, _Fragment):
            if not isinstance(node, dict):
                raise InputError(f"{key}: the path does not fit the case", param=key)
            node.update(dict(val))
        elif isinstance(last, int):
            if not isinstance(node, list):
                raise InputError(f"{key}: the path does not fit the case", param=key)
            while len(node) <= last:
                node.append(None)
            node[last] = val
        else:
            if not isinstance(node, dict):
                raise InputError(f"{key}: the path does not fit the case", param=key)
            node[last] = val
    return _drop_holes(data)


def _drop_holes(v: Any) -> Any:
    """Remove the gaps a group left empty on the form (``[None, {...}]`` -> ``[{...}]``)."""
    if isinstance(v, dict):
        return {k: _drop_holes(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_drop_holes(x) for x in v if x is not None]
    if isinstance(v, float) and not math.isfinite(v):
        return str(v)  # JSON has no nan/inf: the case check refuses the text with the key named
    return v
