"""Adapters of the other areas' case files (their own schemas) to ``airtank check/run``.

* ``brake``, ``caes``, ``recovery``: :mod:`airtank.apps` (``<kind>_case(path)``); these
  models are fast, so ``check`` runs them to validate and ``run`` reuses the result.
* ``sweep``: :mod:`airtank.sweep` (``scenario`` + engine parameters + ``[sweep]``), evaluated
  in memory for the report (at most :data:`MAX_SWEEP_CASES` cases; bigger sweeps belong to
  ``airtank sweep``, which writes Parquet in chunks).
* ``calc``, ``fit`` (``measure``): the calculators of :mod:`airtank.calc.solve` (options as
  :mod:`airtank.cases.calculators` describes them) and the fits of :mod:`airtank.measure.fits`,
  called directly with the options of the case.
"""

from __future__ import annotations

import importlib
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from airtank._display import Display
from airtank._extras import require

from ..errors import InputError

__all__ = ["APP_KINDS", "MAX_SWEEP_CASES", "AppPlan", "SweepOutcome", "SweepPlan"]

APP_KINDS = ("brake", "caes", "recovery")
MAX_SWEEP_CASES = 200_000


def _module(name: str, kind: str) -> Any:
    try:
        return importlib.import_module(name)
    except ModuleNotFoundError as exc:
        if exc.name and name.startswith(exc.name):
            raise InputError(f"kind: {kind!r} cases need {name}, which is not installed in this version "
                             "of airtank", param="kind") from None
        raise


@dataclass
class AppPlan:
    """A brake / caes / recovery case: validated by running the application model."""

    kind: str
    source: Path | None
    data: dict[str, Any]
    result: Any = None
    title: str = ""

    @classmethod
    def build(cls, kind: str, data: dict[str, Any], source: str | None) -> AppPlan:
        plan = cls(kind, Path(source) if source else None, data)
        plan.title = str(data.get("title", "")) if isinstance(data.get("title"), str) else ""
        if not isinstance(data.get(kind), dict):
            raise InputError(f"{kind}: a kind = {kind!r} case needs a [{kind}] table", param=kind)
        plan.result = plan._run()
        return plan

    def _run(self) -> Any:
        mod = _module(f"airtank.apps.{self.kind}", self.kind)
        fn = getattr(mod, f"{self.kind}_case")
        if self.source is not None and self.source.exists():
            return fn(self.source)
        from ._toml import case_to_toml

        with tempfile.TemporaryDirectory() as d:
            p = Path(d) / "case.toml"
            p.write_text(case_to_toml(self.data), encoding="utf-8")
            return fn(p)

    def describe(self) -> dict[str, Any]:
        return {"runs": f"airtank.apps.{self.kind}.{self.kind}_case",
                "checked": "the model ran without error (it is fast; run reuses this result)"}

    def run(self) -> Any:
        return self.result if self.result is not None else self._run()


@dataclass
class SweepOutcome(Display):
    sweep: Any
    columns: dict[str, Any]
    rows_in_json: int = 2000

    def table(self) -> Any:
        pa = require("pyarrow", extra="sweep", what="a sweep")

        cols = {k: (list(v) if isinstance(v, list) else v) for k, v in self.columns.items()}
        return pa.table(cols)

    def to_dict(self, series: bool = True) -> dict[str, Any]:
        import numpy as np

        sw = self.sweep
        out: dict[str, Any] = {"scenario": sw.scenario, "n_cases": int(sw.n_cases),
                               "axes": [{"name": a.name, "values": len(a)} for a in sw.axes]}
        errs = [e for e in self.columns.get("error", []) if e]
        out["failed_cases"] = len(errs)
        if errs:
            out["first_error"] = str(errs[0])
        stats = {}
        for k, v in self.columns.items():
            if k in ("case", "error", "closed_form"):
                continue
            a = np.asarray(v, dtype=float)
            a = a[np.isfinite(a)]
            if a.size:
                stats[k] = {"min": float(a.min()), "median": float(np.median(a)), "max": float(a.max())}
        out["statistics"] = stats
        if "closed_form" in self.columns:
            out["closed_form_fraction"] = float(np.mean(np.asarray(self.columns["closed_form"], dtype=float)))
        if series and sw.n_cases <= self.rows_in_json:
            out["table"] = {k: [None if (isinstance(x, float) and not np.isfinite(x)) else x
                                for x in np.asarray(v).tolist()] for k, v in self.columns.items()}
        return out

    def to_csv(self, path: str | Path) -> None:
        pcsv = require("pyarrow.csv", extra="sweep", what="a sweep")

        pcsv.write_csv(self.table(), str(path))

    def figure(self) -> Any:
        from airtank.sweep.chart import figure

        return figure(self.sweep, self.table())


@dataclass
class SweepPlan:
    data: dict[str, Any]
    sweep: Any = None
    title: str = ""
    notes: list[str] = field(default_factory=list)

    @classmethod
    def build(cls, data: dict[str, Any]) -> SweepPlan:
        mod = _module("airtank.sweep", "sweep")
        body = {k: v for k, v in data.items() if k not in ("kind", "title", "description")}
        sw = mod.build_sweep(mod.normalise_case(body, "case"), None, None, None, None)
        if sw.n_cases > MAX_SWEEP_CASES:
            raise InputError(f"sweep: {sw.n_cases:,} cases is more than a report holds ({MAX_SWEEP_CASES:,}): "
                             "run it with 'airtank sweep CASE --out FILE.parquet'", param="sweep")
        title = data.get("title") if isinstance(data.get("title"), str) else ""
        return cls(data=data, sweep=sw, title=title or f"sweep of a {sw.scenario}")

    def describe(self) -> dict[str, Any]:
        sw = self.sweep
        return {"runs": "airtank.sweep.evaluate", "scenario": sw.scenario, "n_cases": int(sw.n_cases),
                "axes": [f"{a.name}: {len(a)} values" for a in sw.axes]}

    def run(self) -> SweepOutcome:
        from airtank.sweep import evaluate

        return SweepOutcome(self.sweep, evaluate(self.sweep))


# --- calculators and fits: a case names commands and their options ------------------
def _calc_words() -> tuple[str, ...]:
    """The first words of the calculators' paths, from their one table (groups and single commands)."""
    from .calculators import CALCULATORS

    return tuple(dict.fromkeys(c.path.split()[0] for c in CALCULATORS))


CLI_KINDS = {"calc": _calc_words(),
             "fit": ("flow", "jis", "receiving", "polytropic", "heat", "leak"),
             "measure": ("flow", "jis", "receiving", "polytropic", "heat", "leak")}


@dataclass
class CliResult(Display):
    """Results of the commands of a ``calc`` or ``fit`` case (what their ``--json`` prints)."""

    kind: str
    runs: list[dict[str, Any]]

    def to_dict(self, series: bool = True) -> dict[str, Any]:
        """``{"kind", "commands": [...], "<command>": <its --json output>, ...}`` (a command
        that appears twice gets " (2)" appended)."""
        out: dict[str, Any] = {"kind": self.kind, "commands": [r["command"] for r in self.runs]}
        for r in self.runs:
            label = r["label"]
            k, n = label, 2
            while k in out:
                k, n = f"{label} ({n})", n + 1
            res = r["result"]
            if not series and isinstance(res, dict):
                res = {a: b for a, b in res.items() if a != "series"}
            out[k] = res
        return out


def _fit_options(fn: Any) -> dict[str, Any]:
    """The keyword options of a fit of :mod:`airtank.measure.fits`, as calculator options
    (name, type, default), so that a case's values are read as the CLI reads them."""
    import inspect
    import typing

    from .calculators import Option

    hints = typing.get_type_hints(fn)
    out = {}
    for p in inspect.signature(fn).parameters.values():
        if p.kind is not inspect.Parameter.KEYWORD_ONLY:
            continue
        base = next((t for t in typing.get_args(hints[p.name]) if t is not type(None)), hints[p.name])
        out[p.name] = Option(p.name, "", base, p.default)
    return out


@dataclass
class CliPlan:
    """A ``kind = "calc"`` or ``kind = "fit"`` case.

    Each ``[[calc]]`` (or ``[calc]``) table has ``command`` (e.g. ``"size general"``,
    ``"leak decay"``; for fits ``"flow"``, ``"leak"`` …, plus ``log`` = the file, relative
    to the case file) and the command's options by name (``demand = "10 m3 FAD"``,
    ``dp = "1 bar"``; ``true`` for flags).  They run the functions that
    ``airtank <command> --<option> <value> ... --json`` runs (:mod:`airtank.calc.solve`,
    :mod:`airtank.measure.fits`) and give the same numbers; a user error names the key.

    >>> plan = CliPlan.build("calc", {"calc": {"command": "size general", "demand": "10 m3 FAD", "dp": "1 bar"}}, None)
    >>> round(plan.run().to_dict()["size general"]["V_m3"], 3)
    10.132
    """

    kind: str
    entries: list[dict[str, Any]]
    base_dir: Path | None
    title: str = ""
    #: the side files that came with the case (a web request): ``log`` names one of them and no
    #: path is opened; None (the CLI): ``log`` is a path relative to the case file
    files: dict[str, bytes] | None = None

    @classmethod
    def build(cls, kind: str, data: dict[str, Any], base_dir: Path | None,
              files: dict[str, bytes] | None = None) -> CliPlan:
        table = data.get(kind)
        if isinstance(table, dict):
            entries = [table]
        elif isinstance(table, list) and table and all(isinstance(t, dict) for t in table):
            entries = list(table)
        else:
            raise InputError(f"{kind}: a kind = {kind!r} case needs a [{kind}] table (or [[{kind}]] tables) "
                             "with command = ... and the command's options", param=kind)
        unknown = set(data) - {"kind", "title", kind}
        if unknown:
            raise InputError(f"{sorted(unknown)[0]}: unknown key in a {kind} case (use title and [{kind}])",
                             param=sorted(unknown)[0])
        plan = cls(kind, entries, base_dir, str(data.get("title", "")) if isinstance(data.get("title"), str) else "",
                   files=files)
        for i, e in enumerate(entries):
            plan._bind(i, e)
        return plan

    def _key(self, i: int, k: str) -> str:
        return f"{self.kind}[{i}].{k}" if len(self.entries) > 1 else f"{self.kind}.{k}"

    def _words(self, i: int, e: dict[str, Any]) -> list[str]:
        cmd = e.get("command")
        if not isinstance(cmd, str) or not cmd.split():
            raise InputError(f"{self._key(i, 'command')}: say which command runs, e.g. command = "
                             f"\"{'size general' if self.kind == 'calc' else 'flow'}\"", param=self._key(i, "command"))
        words = cmd.split()
        allowed = CLI_KINDS[self.kind]
        if words[0] not in allowed:
            raise InputError(f"{self._key(i, 'command')}: unknown command {cmd!r}: use one of {', '.join(allowed)}",
                             param=self._key(i, "command"))
        return words

    def _log(self, i: int, e: dict[str, Any]) -> Path:
        log = e.get("log")
        if not isinstance(log, str) or not log:
            raise InputError(f"{self._key(i, 'log')}: a fit needs the log file, e.g. log = \"logs/run.csv\"",
                             param=self._key(i, "log"))
        if self.files is not None:  # only the names of the files sent with the case: no path on this machine
            if log not in self.files:
                raise InputError(f"{self._key(i, 'log')}: {log[:100]!r} is not one of the files sent with the case "
                                 f"({', '.join(map(repr, self.files)) or 'none was sent'}): send the log with the "
                                 "case and name it here (a case run by the web app reads no file of the server)",
                                 param=self._key(i, "log"))
            return Path(log)
        p = Path(log)
        if not p.is_absolute() and self.base_dir is not None:
            p = self.base_dir / p
        if not p.exists():
            raise InputError(f"{self._key(i, 'log')}: no such file {str(p)!r}", param=self._key(i, "log"))
        return p

    def _target(self, i: int, e: dict[str, Any]) -> tuple[Any, dict[str, Any]]:
        """The calculator (or fit function) of entry ``i`` and its options by name."""
        words = self._words(i, e)
        if self.kind == "calc":
            from .calculators import find

            calc = find(" ".join(words))
            if calc is None:
                from .calculators import CALCULATORS

                raise InputError(f"{self._key(i, 'command')}: unknown command {e['command']!r}: use one of "
                                 f"{', '.join(c.path for c in CALCULATORS)}", param=self._key(i, "command"))
            return calc.run, {o.name: o for o in calc.options}
        if len(words) > 1:
            raise InputError(f"{self._key(i, 'command')}: a fit is one word: use one of "
                             f"{', '.join(CLI_KINDS[self.kind])}", param=self._key(i, "command"))
        from airtank.measure.fits import FITS

        fn = FITS[words[0]]
        return fn, _fit_options(fn)

    def _bind(self, i: int, e: dict[str, Any]) -> tuple[Any, dict[str, Any], dict[str, Any], bool]:
        """(function, its options, the keyword arguments of entry ``i``, series); every key checked."""
        fn, options = self._target(i, e)
        kw: dict[str, Any] = {}
        series = True
        if self.kind != "calc":
            log = self._log(i, e)
            kw["log"] = self.files[str(log)] if self.files is not None else str(log)
        for k, v in e.items():
            if k in ("command", "log"):
                continue
            if k in ("json", "plot", "csv"):
                raise InputError(f"{self._key(i, k)}: the case runs the command with --json itself; remove {k}",
                                 param=self._key(i, k))
            name = k.replace("-", "_")
            if self.kind != "calc" and name == "series":  # the time series in the results (--series)
                if not isinstance(v, bool):
                    raise InputError(f"{self._key(i, k)}: write true or false, got {v!r}", param=self._key(i, k))
                series = v
                continue
            opt = options.get(name)
            if opt is None:
                import difflib

                near = difflib.get_close_matches(name, list(options), n=1)
                hint = f" (did you mean {near[0]!r}?)" if near else ""
                raise InputError(f"{self._key(i, k)}: {self._label(e)} has no option {k!r}{hint}: use one of "
                                 f"{', '.join(options)}", param=self._key(i, k))
            try:
                value = opt.convert(v)
            except InputError as exc:
                raise InputError(f"{self._key(i, k)}: {exc.message}", param=self._key(i, k)) from None
            if value is not None:
                kw[name] = value
        return fn, options, kw, series

    def _label(self, e: dict[str, Any]) -> str:
        return str(e["command"]) if self.kind == "calc" else "fit " + str(e["command"])

    def _argv(self, i: int, e: dict[str, Any]) -> list[str]:
        """The airtank command line that computes the same."""
        _, options = self._target(i, e)
        argv = (["fit"] if self.kind != "calc" else []) + self._words(i, e)
        if self.kind != "calc":
            argv.append(str(self._log(i, e)))
        for k, v in e.items():
            if k in ("command", "log"):
                continue
            flag = "--" + k.replace("_", "-")
            opt = options.get(k.replace("-", "_"))
            if v is False:  # a switch that is on unless turned off: --no-split, --no-series
                if (opt is not None and opt.default is True) or k == "series":
                    argv.append("--no-" + flag[2:])
                continue
            argv += [flag] if v is True else [flag, str(v)]
        return [*argv, "--json"]

    def describe(self) -> dict[str, Any]:
        import shlex

        return {"runs": [shlex.join(["airtank", *self._argv(i, e)]) for i, e in enumerate(self.entries)]}

    def run(self) -> CliResult:
        import shlex

        from .._json import to_jsonable

        runs = []
        for i, e in enumerate(self.entries):
            fn, options, kw, series = self._bind(i, e)
            try:
                res = fn(**kw)
            except InputError as exc:  # the key of the option refused, else the command's
                key = self._key(i, exc.param if exc.param in options else "command")
                raise InputError(f"{key}: {exc.message}", param=key) from None
            result = res if isinstance(res, dict) else res.to_dict(series=series)
            runs.append({"command": shlex.join(["airtank", *self._argv(i, e)]), "label": self._label(e),
                         "result": to_jsonable(result)})
        return CliResult(self.kind, runs)

