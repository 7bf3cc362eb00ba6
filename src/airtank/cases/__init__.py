"""TOML case files: one file holds a whole design, ``airtank check`` validates it and
``airtank run`` turns it into a report.

A case says what it runs with a top-level ``kind``:

* engine scenarios (:mod:`airtank.cases.engine`): ``discharge``, ``charge``,
  ``charge-discharge``, ``transfer`` and ``sequence`` (``[[step]]`` tables run one after
  the other on the same tank);
* ``system``: a compressed-air plant simulated by :mod:`airtank.system` (its own schema,
  see ``examples/system-*.toml``; a file without ``kind`` that has ``[[compressor]]`` is a
  system case);
* ``brake``, ``caes``, ``recovery`` (:mod:`airtank.apps`) and ``sweep`` (:mod:`airtank.sweep`,
  a file with a ``[sweep]`` table) are adapted in :mod:`airtank.cases._areas`;
* ``calc`` and ``fit`` cases name commands of the CLI and their options; they run the same
  functions (:mod:`airtank.calc.solve`, :mod:`airtank.measure.fits`; see
  :class:`airtank.cases._areas.CliPlan` and :mod:`airtank.cases.calculators`);
* the other areas (``vehicle``) are dispatched lazily to their package, which provides
  ``run_case(data, base_dir=...)`` (and optionally ``check_case``) in ``airtank.<area>.case``
  or ``airtank.<area>``.  A kind whose package is not installed gives a clear error.

Every quantity is a string with a unit; pressures say gauge or absolute.  Errors are
:class:`~airtank.errors.InputError` whose ``param`` is the TOML key (``"tank.p0"``,
``"step[1].outlet"``) and whose message starts with ``file:line:`` for files.

>>> case = parse_case({"kind": "discharge", "model": {"gas": "ideal"},
...                    "tank": {"volume": "50 L", "p0": "7 bar"}, "discharge": {"outlet": "d=3 mm"}})
Traceback (most recent call last):
...
airtank.errors.InputError: tank.p0 '7 bar' does not say gauge or absolute: write '7 bar(g)' (gauge) or '7 bar(a)' (absolute)
>>> case = parse_case({"kind": "discharge", "model": {"gas": "ideal", "thermal": "isothermal"},
...                    "tank": {"volume": "50 L", "p0": "10 bar(a)"},
...                    "discharge": {"outlet": "C=1 dm3/(s*bar), b=0.5", "until": "2 bar(a)", "back": "1 bar(a)"}})
>>> case.describe()["steps"][0]["function"]
'airtank.discharge'
>>> round(run_case(case).to_dict()["result"]["total_time_s"], 3)
80.701
"""

from __future__ import annotations

import importlib
import importlib.util
import re
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from airtank._display import Display

from ..errors import AirtankError, InputError
from ._toml import format_key, locate, parse_toml, read_toml

__all__ = ["ENGINE_KINDS", "KINDS", "Case", "CaseResult", "load_case", "parse_case", "parse_key", "run_case"]

ENGINE_KINDS = ("discharge", "charge", "charge-discharge", "transfer", "sequence")

#: kind -> package that runs it ("engine" and "system" are adapted here)
KINDS: dict[str, str] = {
    **{k: "engine" for k in ENGINE_KINDS},
    "system": "airtank.system",
    "vehicle": "airtank.vehicle",
    "fit": "airtank.measure",
    "measure": "airtank.measure",
    "sweep": "airtank.sweep",
    "brake": "airtank.apps",
    "recovery": "airtank.apps",
    "caes": "airtank.apps",
    "calc": "airtank.calc",
}


def parse_key(key: str) -> tuple[Any, ...]:
    """``"step[1].outlet"`` → ``("step", 1, "outlet")``.

    Parameters
    ----------
    key : str
        A dotted TOML key with list indices, as in an error's ``param``.

    Returns
    -------
    tuple
        Its parts: table names (str) and list indices (int).

    References
    ----------
    The case-file format of DESIGN.md (TOML, every quantity a string with its unit) and
    docs/cli.md (``airtank check``, ``airtank run``).

    Examples
    --------
    >>> parse_key("compressor[0].fad"), parse_key("tank.p0")
    (('compressor', 0, 'fad'), ('tank', 'p0'))
    """
    out: list[Any] = []
    for part in re.findall(r"\[(\d+)\]|([^.\[\]]+)", key):
        if part[0]:
            out.append(int(part[0]))
        else:
            out.append(part[1])
    return tuple(out)


@dataclass
class Case:
    """A validated case file, ready to run (made by :func:`parse_case` or :func:`load_case`).

    Parameters
    ----------
    kind : str
        What the case runs (``"discharge"``, ``"system"``, ... ; see ``KINDS``).
    title : str
        Its title.
    data : dict
        The case as read (TOML tables as dicts).
    plan : object
        The area's parsed case (engine: :class:`~airtank.cases.engine.EnginePlan`).
    source : str, optional
        File name for messages.
    text : str, optional
        TOML text (for line numbers).
    base_dir : pathlib.Path, optional
        Directory that relative side-file paths are read from.
    notes : list of str
        Assumptions made by the case layer.

    References
    ----------
    The case-file format of DESIGN.md (TOML, every quantity a string with its unit) and
    docs/cli.md (``airtank check``, ``airtank run``).

    Examples
    --------
    >>> case = parse_case({"kind": "discharge", "model": {"gas": "ideal", "thermal": "isothermal"},
    ...          "tank": {"volume": "50 L", "p0": "10 bar(a)"},
    ...          "discharge": {"outlet": "C=1 dm3/(s*bar), b=0.5", "until": "2 bar(a)", "back": "1 bar(a)"}})
    >>> case.kind, case.describe()["steps"][0]["function"]
    ('discharge', 'airtank.discharge')
    """

    kind: str
    title: str
    data: dict[str, Any]
    plan: Any  #: the area's parsed case (engine: :class:`~airtank.cases.engine.EnginePlan`)
    source: str | None = None  #: file name for messages
    text: str | None = None  #: TOML text (for line numbers)
    base_dir: Path | None = None
    notes: list[str] = field(default_factory=list)  #: assumptions made by the case layer

    def locate(self, key: str) -> int | None:
        return locate(self.text, parse_key(key))

    def describe(self) -> dict[str, Any]:
        """What would run, as a JSON-able dict (``airtank check --json``)."""
        d: dict[str, Any] = {"kind": self.kind, "title": self.title, "source": self.source,
                             "assumptions": list(self.notes)}
        if KINDS.get(self.kind) == "engine":
            d["steps"] = [s.describe() for s in self.plan.steps]
            d["assumptions"] += list(self.plan.notes)
        elif hasattr(self.plan, "describe"):
            d.update(self.plan.describe())
        return d


@dataclass
class CaseResult(Display):
    """The result of :func:`run_case`: the case, the area's result and run metadata.

    Parameters
    ----------
    case : Case
        The case that ran.
    result : object
        The area's result (e.g. :class:`airtank.TankResult` for an engine case).
    elapsed_s : float
        Run time [s].
    version : str
        airtank version that ran it.

    References
    ----------
    The case-file format of DESIGN.md (TOML, every quantity a string with its unit) and
    docs/cli.md (``airtank check``, ``airtank run``).

    Examples
    --------
    >>> r = run_case({"kind": "discharge", "model": {"gas": "ideal", "thermal": "isothermal"},
    ...          "tank": {"volume": "50 L", "p0": "10 bar(a)"},
    ...          "discharge": {"outlet": "C=1 dm3/(s*bar), b=0.5", "until": "2 bar(a)", "back": "1 bar(a)"}})
    >>> r.kind, sorted(r.to_dict())[:3]
    ('discharge', ['airtank_version', 'assumptions', 'case'])
    """

    case: Case
    result: Any
    elapsed_s: float
    version: str

    @property
    def kind(self) -> str:
        return self.case.kind

    def to_dict(self, series: bool = True) -> dict[str, Any]:
        res = self.result
        try:
            body = res.to_dict(series=series)
        except TypeError:
            body = res.to_dict()
        return {"airtank_version": self.version, "kind": self.case.kind, "title": self.case.title,
                "source": self.case.source, "case": self.case.data,
                "assumptions": self.case.describe()["assumptions"], "elapsed_s": self.elapsed_s,
                "result": body}


def _located(exc: AirtankError, source: str | None, text: str | None) -> AirtankError:
    if not source:
        return exc
    line = locate(text, parse_key(exc.param)) if exc.param and exc.param != "case" else None
    where = f"{source}:{line}: " if line else f"{source}: "
    return type(exc)(where + exc.message, param=exc.param)


def _infer_kind(data: dict[str, Any], notes: list[str]) -> str:
    kind = data.get("kind")
    if kind is None:
        if "compressor" in data:
            notes.append("kind not given: 'system' (the case has [[compressor]] tables)")
            return "system"
        for k in KINDS:
            if isinstance(data.get(k), dict):
                notes.append(f"kind not given: {k!r} (the case has a [{k}] table)")
                return k
        raise InputError("kind: say what the case runs, e.g. kind = \"discharge\" (one of "
                         f"{', '.join(KINDS)})", param="kind")
    if not isinstance(kind, str):
        raise InputError(f"kind: write it as a string, e.g. kind = \"discharge\" (got {kind!r})", param="kind")
    if kind not in KINDS:
        raise InputError(f"kind: unknown kind {kind!r}: use one of {', '.join(KINDS)}", param="kind")
    return kind


def _area_module(kind: str) -> Any:
    pkg = KINDS[kind]
    for name in (f"{pkg}.case", pkg):
        try:
            mod = importlib.import_module(name)
        except ModuleNotFoundError as exc:
            if exc.name is not None and (name == exc.name or name.startswith(exc.name + ".")):
                continue
            raise
        if hasattr(mod, "run_case"):
            return mod
    try:
        importlib.import_module(pkg)
    except ModuleNotFoundError:
        raise InputError(f"kind: {kind!r} cases need the {pkg} package, which is not installed in this "
                         f"version of airtank (available now: {', '.join(available_kinds())})",
                         param="kind") from None
    raise InputError(f"kind: {pkg} does not read case files yet (it has no run_case); "
                     f"available now: {', '.join(available_kinds())}", param="kind")


def available_kinds() -> list[str]:
    """The kinds this installation can run (engine, system and areas providing run_case)."""
    out = []
    for kind, pkg in KINDS.items():
        if pkg == "engine":
            out.append(kind)
            continue
        if kind in ("calc", "fit", "measure"):
            out.append(kind)
            continue
        if pkg == "airtank.system" or kind in ("brake", "caes", "recovery", "sweep"):
            if importlib.util.find_spec(pkg if kind not in ("brake", "caes", "recovery")
                                        else f"airtank.apps.{kind}") is not None:
                out.append(kind)
            continue
        for name in (f"{pkg}.case", pkg):
            try:
                if importlib.util.find_spec(name) is None:
                    continue
            except ModuleNotFoundError:
                continue
            try:
                mod = importlib.import_module(name)
            except Exception:
                continue
            if hasattr(mod, "run_case"):
                out.append(kind)
                break
    return out


#: the keys that name a side file of a case (``[fit] log``, ``[[demand]] csv``)
SIDE_FILE_KEYS = ("log", "csv")


def _side_files(data: Any, path: tuple[Any, ...] = ()) -> list[tuple[str, Any]]:
    """(key, value) of every side-file reference in a case, at any depth."""
    out: list[tuple[str, Any]] = []
    if isinstance(data, dict):
        for k, v in data.items():
            if k in SIDE_FILE_KEYS and not isinstance(v, dict | list):
                out.append((format_key([*path, k]), v))
            else:
                out += _side_files(v, (*path, k))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            out += _side_files(v, (*path, i))
    return out


def _check_side_files(data: dict[str, Any], files: dict[str, bytes]) -> None:
    """A case that came with its side files (a web request) names only those files."""
    import re

    for key, v in _side_files(data):
        if not isinstance(v, str) or v not in files:
            shown = repr(v[:100]) if isinstance(v, str) else repr(v)[:100]
            raise InputError(f"{key}: {shown} is not one of the files sent with the case "
                             f"({', '.join(map(repr, files)) or 'none was sent'}): send the file with the case and "
                             "name it here (a case run by the web app reads no file of the server)", param=key)
        if not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9._ -]{0,99}", v):
            raise InputError(f"{key}: name the file sent with the case by a plain file name (letters, digits, "
                             "'.', '_', '-'), not a path", param=key)


def parse_case(data: dict[str, Any], *, source: str | None = None, text: str | None = None,
               base_dir: Path | None = None, files: dict[str, bytes] | None = None) -> Case:
    """Validate a case given as a dict (read from TOML, or the web app's JSON).

    ``files``: the side files that came with the case (a web request), by name; when given,
    the case's ``log`` / ``csv`` keys must name one of them, no path is opened, ``base_dir`` and
    ``source`` are not looked up on disk.  None (the CLI): they are paths relative to ``base_dir``.

    Parameters
    ----------
    data : dict
        The case's tables.
    source : str, optional
        File name for messages (``file:line:``).
    text : str, optional
        TOML text, for line numbers in messages.
    base_dir : pathlib.Path, optional
        Directory of relative side-file paths.
    files : dict of str to bytes, optional
        Side files by name (a web request).

    Returns
    -------
    Case
        The validated case.

    Raises
    ------
    InputError
        With ``param`` the TOML key at fault (``"tank.p0"``).

    References
    ----------
    The case-file format of DESIGN.md (TOML, every quantity a string with its unit) and
    docs/cli.md (``airtank check``, ``airtank run``).

    Examples
    --------
    >>> parse_case({"kind": "discharge", "tank": {"volume": "50 L", "p0": "7 bar"}})
    Traceback (most recent call last):
    ...
    airtank.errors.InputError: tank.p0 '7 bar' does not say gauge or absolute: write '7 bar(g)' (gauge) or '7 bar(a)' (absolute)
    """
    if not isinstance(data, dict):
        raise InputError("a case must be a table of keys (a TOML document / JSON object)", param="case")
    notes: list[str] = []
    try:
        if files is not None:
            _check_side_files(data, files)
            base_dir = None
        kind = _infer_kind(data, notes)
        pkg = KINDS[kind]
        title = data.get("title") if isinstance(data.get("title"), str) else ""
        if pkg == "engine":
            from .engine import build_plan

            plan: Any = build_plan(data)
            title = plan.title
        elif pkg == "airtank.system":
            from ._system import SystemPlan

            if files is not None and _side_files(data):  # the demand CSVs sent with the case, in a private directory
                import tempfile

                with tempfile.TemporaryDirectory(prefix="airtank-case-") as d:
                    for _, name in _side_files(data):
                        (Path(d) / name).write_bytes(files[name])
                    plan = SystemPlan.build(data, Path(d))
            else:
                plan = SystemPlan.build(data, base_dir)
            title = plan.title
        elif kind in ("brake", "caes", "recovery"):
            from ._areas import AppPlan

            plan = AppPlan.build(kind, data, source if files is None else None)
            title = plan.title
        elif kind == "sweep":
            from ._areas import SweepPlan

            plan = SweepPlan.build(data)
            title = plan.title
        elif kind in ("calc", "fit", "measure"):
            from ._areas import CliPlan

            plan = CliPlan.build(kind, data, base_dir, files)
            title = plan.title
        else:
            mod = _area_module(kind)
            body = {k: v for k, v in data.items() if k != "kind"}
            plan = _AreaPlan(kind, mod, body, base_dir)
            plan.check()
    except AirtankError as exc:
        raise _located(exc, source, text) from None
    return Case(kind=kind, title=title or "", data=data, plan=plan, source=source, text=text,
                base_dir=base_dir, notes=notes)


@dataclass
class _AreaPlan:
    kind: str
    module: Any
    body: dict[str, Any]
    base_dir: Path | None
    checked: Any = None

    def describe(self) -> dict[str, Any]:
        d: dict[str, Any] = {"runs": f"{self.module.__name__}.run_case"}
        if isinstance(self.checked, dict):
            d["check"] = self.checked
        return d

    def _call(self, fn: Any) -> Any:
        import inspect

        try:
            names = set(inspect.signature(fn).parameters)
        except (TypeError, ValueError):
            names = set()
        if "base_dir" in names:
            return fn(self.body, base_dir=self.base_dir)
        return fn(self.body)

    def check(self) -> None:
        """Validate without running: the area's ``check_case``, else its ``parse_case``."""
        for name in ("check_case", "parse_case"):
            fn = getattr(self.module, name, None)
            if fn is not None:
                out = self._call(fn)
                self.checked = out if isinstance(out, dict) else None
                return

    def run(self) -> Any:
        return self._call(self.module.run_case)


def load_case(path: str | Path) -> Case:
    """Read and validate a TOML case file.

    Parameters
    ----------
    path : str or pathlib.Path
        The ``.toml`` file; side files (logs, CSV) are relative to its directory.

    Returns
    -------
    Case
        The validated case.

    References
    ----------
    The case-file format of DESIGN.md (TOML, every quantity a string with its unit) and
    docs/cli.md (``airtank check``, ``airtank run``).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (d / "tank.toml").write_text('''kind = "discharge"
    ... [tank]
    ... volume = "50 L"
    ... p0 = "10 bar(a)"
    ... [discharge]
    ... outlet = "d=3 mm, cd=0.8"
    ... ''')
    >>> load_case(d / "tank.toml").kind
    'discharge'
    """
    p = Path(path)
    data, text = read_toml(p)
    return parse_case(data, source=str(path), text=text, base_dir=p.resolve().parent)


def loads_case(text: str, name: str = "case.toml", files: dict[str, bytes] | None = None) -> Case:
    """Validate a case given as TOML text (the web app's upload; ``files``: its side files, see
    :func:`parse_case`)."""
    data = parse_toml(text, name)
    return parse_case(data, source=name, text=text, files=files)


def run_case(case: Case | str | Path | dict[str, Any], *,
             progress: Callable[[float], None] | None = None) -> CaseResult:
    """Run a case (a :class:`Case`, a TOML path or a case dict) and return its result.

    Parameters
    ----------
    case : Case or str or pathlib.Path or dict
        The case, a TOML file, or the case's tables.
    progress : callable, optional
        Called with the completed fraction (0..1) of an engine case's steps before each
        step (the CLI's progress bar).

    Returns
    -------
    CaseResult
        The area's result with the case and run metadata.

    References
    ----------
    The case-file format of DESIGN.md (TOML, every quantity a string with its unit) and
    docs/cli.md (``airtank check``, ``airtank run``).

    Examples
    --------
    An isothermal choked discharge of 50 L from 10 to 2 bar(a) through C = 1 dm³/(s·bar):
    t = V/(R T C ρ₀)·ln(p₀/p₁), ρ₀ = 1.185 kg/m³ (ISO 6358 reference air):

    >>> import math
    >>> r = run_case({"kind": "discharge", "model": {"gas": "ideal", "thermal": "isothermal"},
    ...          "tank": {"volume": "50 L", "p0": "10 bar(a)"},
    ...          "discharge": {"outlet": "C=1 dm3/(s*bar), b=0.5", "until": "2 bar(a)", "back": "1 bar(a)"}})
    >>> round(r.to_dict()["result"]["total_time_s"], 1), round(0.05 / (287.05 * 293.15 * 1e-8 * 1.185) * math.log(5), 1)
    (80.7, 80.7)
    """
    from .. import __version__

    if isinstance(case, str | Path):
        case = load_case(case)
    elif isinstance(case, dict):
        case = parse_case(case)
    t0 = time.perf_counter()
    try:
        if KINDS[case.kind] == "engine":
            from .engine import run_plan

            res = run_plan(case.plan, None if progress is None else (lambda k, n, _name: progress(k / n)))
        else:
            res = case.plan.run()
    except AirtankError as exc:
        raise _located(exc, case.source, case.text) from None
    return CaseResult(case=case, result=res, elapsed_s=time.perf_counter() - t0, version=__version__)


_ = format_key
