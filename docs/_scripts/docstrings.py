"""Docstring coverage of the public names (numpydoc): ``python docs/_scripts/docstrings.py``
prints it; ``tests/test_docstrings.py`` holds it with a ratchet (``tests/docstring_baseline.txt``,
the names still lacking sections, may only shrink; ``--update`` rewrites it).

For each public function or class (``public_names.py``; constants have no docstring of their
own and are not counted) the checks are:

summary     a docstring of its own;
parameters  a ``Parameters`` section naming every parameter of the signature (a class: of
            ``__init__``; ``self``, ``*args``, ``**kwargs`` excepted), if it has any;
units       every parameter annotated ``float``, an array or ``Any`` (a number in SI or a
            string with its unit) says its unit in brackets
            (``p : float`` / ``Absolute pressure [Pa].``; a dimensionless one writes ``[-]``);
returns     a ``Returns`` (or ``Yields``) section, for a function that returns something;
reference   the review's equation number or the source: ``eq.``, ``equation``, ``review``,
            ``§``, a ``References`` section, a standard (ISO, IEC, JIS, CAGI, DIN, EN), or for
            code without physics the design it follows (REFERENCE.md, DESIGN.md, docs/*.md);
example     an example that runs as a doctest (a ``>>>`` line).
"""

from __future__ import annotations

import importlib.util
import inspect
import re
import sys
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
BASELINE = ROOT / "tests" / "docstring_baseline.txt"
CHECKS = ("summary", "parameters", "units", "returns", "reference", "example")

_HEADER = re.compile(r"^\s*([A-Z][A-Za-z ]+)\n\s*-{3,}\s*$", re.M)
_REF = re.compile(r"\beqs?\.|\bequations?\b|\breview\b|§|\bISO\b|\bIEC\b|\bJIS\b|\bCAGI\b|\bDIN\b|\bEN \d|"
                  r"\bReferences\b|REFERENCE\.md|DESIGN\.md|docs/[\w-]+\.md", re.I)
# a quantity: a float or an array, or Any (in airtank, a number in SI or a string with its unit)
_NUMERIC = re.compile(r"^\s*(?:float|Any)\s*$|ndarray|ArrayLike|NDArray|\bnp\.|\b(?:list|Sequence|tuple|Iterable)\[float\]")


def _is_quantity(annotation: str, entry: str = "") -> bool:
    """A float or array parameter; or ``Any`` unless its documented type is not a number."""
    parts = [a.strip() for a in annotation.split("|")]
    if any(p != "Any" and _NUMERIC.search(p) for p in parts):
        return True
    if "Any" not in parts:
        return False
    doc_type = entry.split("\n")[0].partition(":")[2].strip()
    return not doc_type or bool(re.search(r"float|array|int|number|quantity", doc_type))


def _load_names() -> Any:
    spec = importlib.util.spec_from_file_location("_airtank_public_names", HERE / "public_names.py")
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


def sections(doc: str) -> dict[str, str]:
    """Section title -> body; the text before the first header is under ''."""
    out: dict[str, str] = {}
    marks = list(_HEADER.finditer(doc))
    out[""] = doc[: marks[0].start()] if marks else doc
    for i, m in enumerate(marks):
        end = marks[i + 1].start() if i + 1 < len(marks) else len(doc)
        out[m.group(1).strip()] = doc[m.end():end]
    return out


def _entries(body: str) -> dict[str, str]:
    """Parameter name -> its entry (the 'name : type' line and the description)."""
    entries: dict[str, str] = {}
    current: str | None = None
    lines = body.strip("\n").splitlines()
    base = min((len(ln) - len(ln.lstrip()) for ln in lines if ln.strip()), default=0)
    for ln in lines:
        if ln.strip() and len(ln) - len(ln.lstrip()) == base:
            head = ln.strip().split(":")[0]
            current = head
            for name in re.split(r",\s*", head):
                entries[name.strip().lstrip("*")] = ln
        elif current is not None:
            for name in re.split(r",\s*", current):
                entries[name.strip().lstrip("*")] += "\n" + ln
    return entries


def _own_doc(obj: Any) -> str:
    doc = obj.__dict__.get("__doc__") if inspect.isclass(obj) else getattr(obj, "__doc__", None)
    return inspect.cleandoc(doc) if isinstance(doc, str) else ""


def _params(obj: Any) -> list[tuple[str, str]]:
    target = obj
    if inspect.isclass(obj):
        init = obj.__dict__.get("__init__")
        if init is None:  # dataclass-generated or inherited
            init = obj.__init__ if obj.__init__ is not object.__init__ else None
        if init is None:
            return []
        target = init
    try:
        sig = inspect.signature(target)
    except (TypeError, ValueError):
        return []
    out = []
    for p in sig.parameters.values():
        if p.name in ("self", "cls") or p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
            continue
        ann = p.annotation
        out.append((p.name, ann if isinstance(ann, str) else getattr(ann, "__name__", str(ann))))
    return out


def _returns_something(obj: Any) -> bool:
    if inspect.isclass(obj):
        return False
    try:
        ann = inspect.signature(obj).return_annotation
    except (TypeError, ValueError):
        return True
    return ann not in (None, "None", type(None))


def missing(obj: Any) -> list[str]:
    """The checks (CHECKS) that the docstring of ``obj`` fails."""
    doc = _own_doc(obj)
    if inspect.isclass(obj):
        init = obj.__dict__.get("__init__")
        if init is not None and init.__doc__:
            doc += "\n\n" + inspect.cleandoc(init.__doc__)
    if not doc:
        return list(CHECKS)
    secs = sections(doc)
    lack = []
    params = _params(obj)
    entries: dict[str, str] = {}
    for title in ("Parameters", "Other Parameters", "Attributes"):
        entries.update(_entries(secs.get(title, "")))
    if params and not all(name in entries for name, _ in params):
        lack.append("parameters")
    numeric = [name for name, ann in params if _is_quantity(ann, entries.get(name, ""))]
    if any("[" not in entries.get(name, "") for name in numeric):
        lack.append("units")
    if _returns_something(obj) and not ({"Returns", "Yields"} & set(secs)):
        lack.append("returns")
    if not _REF.search(doc):
        lack.append("reference")
    if ">>>" not in doc:
        lack.append("example")
    return lack


def coverage() -> tuple[dict[str, list[str]], int]:
    """qualname -> missing checks for every public function and class; and the number of
    public constants (not counted)."""
    result: dict[str, list[str]] = {}
    constants = 0
    for pn in _load_names().public_names():
        if inspect.isfunction(pn.obj) or inspect.isclass(pn.obj) or inspect.ismethod(pn.obj):
            result[pn.qualname] = missing(pn.obj)
        elif callable(pn.obj) and hasattr(pn.obj, "__wrapped__"):
            result[pn.qualname] = missing(pn.obj.__wrapped__)
        else:
            constants += 1
    return result, constants


def read_baseline(path: Path = BASELINE) -> dict[str, set[str]]:
    base: dict[str, set[str]] = {}
    if path.is_file():
        for line in path.read_text(encoding="utf-8").splitlines():
            if line.strip() and not line.startswith("#"):
                name, _, rest = line.partition(":")
                base[name.strip()] = {c for c in rest.split() if c}
    return base


def write_baseline(cov: dict[str, list[str]], path: Path = BASELINE) -> None:
    lines = ["# Public names whose docstrings still lack numpydoc sections (docs/_scripts/docstrings.py).",
             "# This list may only shrink: write the sections, then remove the entry.",
             *(f"{name}: {' '.join(m)}" for name, m in sorted(cov.items()) if m)]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")


def report(cov: dict[str, list[str]], constants: int) -> str:
    n = len(cov)
    lines = [f"{n} public functions and classes ({constants} constants not counted)"]
    for check in CHECKS:
        ok = sum(check not in m for m in cov.values())
        lines.append(f"  {check:<11} {ok:4d} / {n}  {100 * ok / n:5.1f} %")
    full = sum(not m for m in cov.values())
    lines.append(f"  {'complete':<11} {full:4d} / {n}  {100 * full / n:5.1f} %")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT / "src"))
    cov, constants = coverage()
    print(report(cov, constants))
    if "--update" in sys.argv:
        write_baseline(cov)
        print(f"wrote {BASELINE.relative_to(ROOT)}")
