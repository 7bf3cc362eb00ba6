"""Design-space sweeps (issue 8): grids, Monte-Carlo / Latin-hypercube sampling,
vectorised closed-form batches, engine fan-out, resumable Parquet output, local
processes or Dask distributed.

>>> from airtank.sweep import sweep_case
>>> sw = sweep_case({"scenario": "discharge", "p0": "10 bar(a)", "until": "2 bar(a)", "back": "1 bar(a)",
...                  "outlet": "C=1 dm3/(s*bar), b=0.5", "volume": "50 L", "thermal": "isothermal",
...                  "gas": "ideal"}, vary=["volume=50..100 L:2"])
>>> cols = evaluate(sw)
>>> [round(float(t), 3) for t in cols["time_s"]], bool(cols["closed_form"].all())
([80.701, 161.402], True)
>>> table(sw).column_names[:3]
['case', 'volume_m3', 'time_s']
"""

from __future__ import annotations

from typing import Any

from airtank._extras import require

from .batch import OUTPUTS, evaluate_block, is_closed_form
from .run import SweepSummary, read_table, run_sweep
from .spec import (
    Axis,
    Dist,
    Sweep,
    build_sweep,
    load_case,
    normalise_case,
    parse_dist,
    parse_sample,
    parse_vary,
)

__all__ = [
    "OUTPUTS", "Axis", "Dist", "Sweep", "SweepSummary", "build_sweep", "evaluate", "evaluate_block",
    "is_closed_form", "load_case", "parse_dist", "parse_sample", "parse_vary", "read_table", "run_sweep",
    "sweep", "sweep_case", "table",
]


def sweep_case(case: dict[str, Any], vary: list[str] | None = None, sample: str | None = None,
               dist: list[str] | None = None, seed: int | None = None) -> Sweep:
    """A :class:`Sweep` from a case dict (``scenario`` + API parameters, as in a case file)."""
    return build_sweep(normalise_case(case, "case"), vary, sample, dist, seed)


def evaluate(sw: Sweep, start: int = 0, stop: int | None = None, *, engine_only: bool = False) -> dict[str, Any]:
    """All (or a range of) cases of a sweep in memory: columns as NumPy arrays / lists."""
    return evaluate_block(sw, start, sw.n_cases if stop is None else stop, engine_only=engine_only)


def table(sw: Sweep, start: int = 0, stop: int | None = None) -> Any:
    """Cases ``start..stop-1`` (default all) as a :class:`pyarrow.Table` (``.to_pandas()``
    for a DataFrame) — the same table a run writes."""
    pa = require("pyarrow", extra="sweep", what="a sweep")

    from .run import _arrow

    return pa.table(_arrow(evaluate(sw, start, stop)))


def sweep(case: Any, out: Any, vary: list[str] | None = None, sample: str | None = None,
          dist: list[str] | None = None, seed: int | None = None, **kw: Any) -> SweepSummary:
    """Run a sweep of a case (a TOML path or a dict) into ``out`` (.parquet or .csv);
    keywords as :func:`run_sweep` (``chunk``, ``workers``, ``scheduler``, ``progress``...)."""
    c = normalise_case(case, "case") if isinstance(case, dict) else load_case(case)
    return run_sweep(build_sweep(c, vary, sample, dist, seed), out, **kw)
