"""The import contract of src/airtank: layers import downwards only.

foundation → models → workflows → interfaces, and within the interfaces
cases ← report ← web ← cli (the CLI may start the web app; the web app never imports the
CLI; the report imports neither; cases import none of them).  Every module is parsed with
``ast``: module-level and function-level imports, absolute and relative, ``from airtank
import name`` resolved through the lazy ``_EXPORTS`` of ``airtank/__init__.py``, and
``importlib.import_module("airtank....")`` with a literal name.  ``airtank/__init__.py``
itself (the lazy public API) is outside the contract.

A violation that is known and not yet fixed is listed in :data:`KNOWN_VIOLATIONS`; the
list must only shrink: the test fails when an entry no longer occurs, so remove it then.
"""

from __future__ import annotations

import ast
from dataclasses import dataclass
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "airtank"

#: each top-level package or module of airtank and its place: (layer, position in the layer).
#: An import must go to a lower layer, or within a layer to a lower position; packages of
#: the same position may import each other, but not in a circle.
PLACES: dict[str, tuple[int, int]] = {
    # foundation
    "constants": (0, 0), "errors": (0, 0), "units": (0, 0), "_json": (0, 0), "params": (0, 0), "_check": (0, 0),
    "_extras": (0, 0), "_display": (0, 0),  # optional packages; the notebook display of results
    # models: flow components and gases; thermodynamics; the calculators (which use both)
    "gas": (1, 0), "flow": (1, 0), "thermo": (1, 1), "calc": (1, 2),
    # workflows: the engine, then what composes it
    "sim": (2, 0),
    "measure": (2, 1), "system": (2, 1), "vehicle": (2, 1), "apps": (2, 1), "sweep": (2, 1),
    # interfaces: cases <- report <- web <- cli
    "cases": (3, 0), "report": (3, 1), "web": (3, 2), "cli": (3, 3), "__main__": (3, 3),
}
LAYERS = ("foundation", "models", "workflows", "interfaces")

#: known violations, as "importing file -> imported module" (without line numbers, so that
#: edits elsewhere in the file do not matter).  Fix them and delete their entry.
KNOWN_VIOLATIONS: set[str] = set()


@dataclass(frozen=True)
class Edge:
    file: str  #: relative to src/airtank
    line: int
    importer: str  #: dotted module name
    imported: str  #: dotted module name

    @property
    def key(self) -> str:
        return f"{self.file} -> {self.imported}"

    def __str__(self) -> str:
        return f"{self.file}:{self.line} {self.importer} -> {self.imported}"


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _exports() -> dict[str, str]:
    """The lazy public names of ``airtank/__init__.py`` (``_EXPORTS``): name -> module."""
    tree = ast.parse((SRC / "__init__.py").read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        target = node.target if isinstance(node, ast.AnnAssign) else (
            node.targets[0] if isinstance(node, ast.Assign) else None)
        if isinstance(target, ast.Name) and target.id == "_EXPORTS" and isinstance(node.value, ast.Dict):
            return {ast.literal_eval(k): ast.literal_eval(v) for k, v in zip(node.value.keys, node.value.values,
                                                                              strict=True) if k is not None}
    return {}


def _is_module(dotted: str) -> bool:
    p = SRC.parent.joinpath(*dotted.split("."))
    return p.with_suffix(".py").is_file() or (p / "__init__.py").is_file()


def _imports(path: Path, exports: dict[str, str]) -> list[Edge]:
    """Every import of airtank in one file, each as the module it imports."""
    me = _module_name(path)
    package = me if path.name == "__init__.py" else me.rpartition(".")[0]
    rel = str(path.relative_to(SRC))
    out: list[Edge] = []

    def add(node: ast.AST, target: str) -> None:
        if target == "airtank" or target.startswith("airtank."):
            out.append(Edge(rel, getattr(node, "lineno", 0), me, target))

    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                add(node, alias.name)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                mod = ".".join([*base, node.module] if node.module else base)
            else:
                mod = node.module or ""
            for alias in node.names:
                sub = f"{mod}.{alias.name}"
                if _is_module(sub):
                    add(node, sub)
                elif mod == "airtank" and alias.name in exports:
                    add(node, exports[alias.name])
                elif mod != "airtank":  # `from airtank import __version__` touches no layer
                    add(node, mod)
        elif isinstance(node, ast.Call):
            fn = node.func
            name = fn.attr if isinstance(fn, ast.Attribute) else (fn.id if isinstance(fn, ast.Name) else "")
            if name in ("import_module", "__import__") and node.args:
                arg = node.args[0]
                if isinstance(arg, ast.Constant) and isinstance(arg.value, str):
                    add(node, arg.value)
                elif isinstance(arg, ast.JoinedStr) and arg.values and isinstance(arg.values[0], ast.Constant):
                    prefix = str(arg.values[0].value).rstrip(".")  # f"airtank.apps.{kind}" -> airtank.apps
                    if prefix.count("."):
                        add(node, prefix)
    return out


def _unit(dotted: str) -> str:
    parts = dotted.split(".")
    return parts[1] if len(parts) > 1 else ""


def _place(unit: str) -> tuple[int, int]:
    if unit not in PLACES:
        raise AssertionError(f"airtank.{unit} has no place in the layers: add it to PLACES in {__file__}")
    return PLACES[unit]


def all_edges() -> list[Edge]:
    exports = _exports()
    edges: list[Edge] = []
    for path in sorted(SRC.rglob("*.py")):
        if path == SRC / "__init__.py":
            continue  # the lazy public API is outside the contract
        edges += [e for e in _imports(path, exports) if _unit(e.importer) != _unit(e.imported)
                  and _unit(e.imported)]
    return edges


def _cycles(edges: list[Edge]) -> set[Edge]:
    """The edges between packages of the same place that lie on a circle of packages."""
    graph: dict[str, set[str]] = {}
    for e in edges:
        graph.setdefault(_unit(e.importer), set()).add(_unit(e.imported))

    def reaches(a: str, b: str) -> bool:
        seen, todo = set(), [a]
        while todo:
            n = todo.pop()
            if n == b:
                return True
            if n not in seen:
                seen.add(n)
                todo += graph.get(n, ())
        return False

    return {e for e in edges if _place(_unit(e.importer)) == _place(_unit(e.imported))
            and reaches(_unit(e.imported), _unit(e.importer))}


def violations(edges: list[Edge]) -> list[Edge]:
    """Edges that go up, or sideways in a circle."""
    bad = [e for e in edges if _place(_unit(e.importer)) < _place(_unit(e.imported))]
    return sorted(set(bad) | _cycles(edges), key=str)


def _describe(e: Edge) -> str:
    a, b = _place(_unit(e.importer)), _place(_unit(e.imported))
    where = (f"{LAYERS[a[0]]} imports {LAYERS[b[0]]}" if a[0] != b[0] else
             f"{_unit(e.importer)} imports {_unit(e.imported)}, " + ("above it" if a < b else "in a circle"))
    return f"{e}   ({where})"


def test_every_package_has_a_place():
    units = {p.relative_to(SRC).parts[0].removesuffix(".py") for p in SRC.glob("*") if
             (p.suffix == ".py" and p.name != "__init__.py") or (p / "__init__.py").is_file()}
    assert units - set(PLACES) == set(), "add these to PLACES"


def test_imports_go_downwards_only():
    edges = all_edges()
    assert edges, "no import found: the parser is broken"
    bad = [e for e in violations(edges) if e.key not in KNOWN_VIOLATIONS]
    assert not bad, "imports against the layers (importer -> imported):\n" + "\n".join(map(_describe, bad))


def test_known_violations_still_occur():
    """An entry of KNOWN_VIOLATIONS that was fixed must be deleted, so the list cannot rot."""
    found = {e.key for e in violations(all_edges())}
    gone = sorted(KNOWN_VIOLATIONS - found)
    assert not gone, "fixed, delete from KNOWN_VIOLATIONS: " + ", ".join(gone)


@pytest.mark.parametrize(("code", "expect"), [
    ("from ..cli._common import to_jsonable", ["airtank.cli._common"]),
    ("from .. import web", ["airtank.web"]),
    ("def f():\n    from airtank.web.app import case_to_toml", ["airtank.web.app"]),
    ("from airtank import units, __version__, discharge", ["airtank.units", "airtank.sim.api"]),
    ("import importlib\nimportlib.import_module('airtank.cli.main')", ["airtank.cli.main"]),
    ("import importlib\nkind = 'x'\nimportlib.import_module(f'airtank.apps.{kind}')", ["airtank.apps"]),
    ("import json, airtank.sweep.run", ["airtank.sweep.run"]),
])
def test_the_parser_sees_every_kind_of_import(tmp_path, monkeypatch, code, expect):
    """Relative, function-level, lazy-export and importlib imports are all edges."""
    f = SRC / "report" / "figures.py"  # any module two levels down: only its name is used
    monkeypatch.setattr(Path, "read_text", lambda self, encoding=None: code if self == f else _read(self))
    assert [e.imported for e in _imports(f, _exports())] == expect


_read = Path.read_text


def test_an_upward_import_is_reported_with_file_and_line():
    up = Edge("report/__init__.py", 56, "airtank.report", "airtank.cli._common")
    down = Edge("cli/_cases.py", 9, "airtank.cli._cases", "airtank.report")
    assert violations([up, down]) == [up]
    assert _describe(up) == ("report/__init__.py:56 airtank.report -> airtank.cli._common   "
                             "(report imports cli, above it)")
    side = [Edge("calc/a.py", 1, "airtank.calc.a", "airtank.thermo"), Edge("thermo/b.py", 2, "airtank.thermo.b",
                                                                          "airtank.calc")]
    assert violations(side) == [side[1]]  # calc sits above thermo: only thermo -> calc goes up
    loop = [Edge("apps/a.py", 1, "airtank.apps.a", "airtank.sweep"), Edge("sweep/b.py", 2, "airtank.sweep.b",
                                                                        "airtank.apps")]
    assert violations(loop) == sorted(loop, key=str)  # siblings, in a circle
