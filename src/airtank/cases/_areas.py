"""Adapters of the other areas' case files (their own schemas) to ``airtank check/run``.

* ``brake``, ``caes``, ``recovery``: :mod:`airtank.apps` (``<kind>_case(path)``); these
  models are fast, so ``check`` runs them to validate and ``run`` reuses the result.
* ``sweep``: :mod:`airtank.sweep` (``scenario`` + engine parameters + ``[sweep]``), evaluated
  in memory for the report (at most :data:`MAX_SWEEP_CASES` cases; bigger sweeps belong to
  ``airtank sweep``, which writes Parquet in chunks).
"""

from __future__ import annotations

import importlib
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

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
        from airtank.web.app import case_to_toml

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
class SweepOutcome:
    sweep: Any
    columns: dict[str, Any]
    rows_in_json: int = 2000

    def table(self) -> Any:
        import pyarrow as pa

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
        import pyarrow.csv as pcsv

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
