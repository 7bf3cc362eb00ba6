"""Run a sweep in chunks, resumably, on this process, local processes or Dask.

Output layout: ``OUT.parquet`` is a directory (a Parquet dataset that pandas, pyarrow,
polars and DuckDB read as one table) holding ``part-NNNNNN.parquet``, one per chunk of
cases, and ``_sweep.json`` (the sweep's fingerprint, the chunk size and the count).  A
chunk is written to a temporary name and renamed, so a part either exists complete or
not at all: a crashed or interrupted sweep restarts with the missing chunks only and
the table ends up without gaps or duplicates.  ``OUT.csv`` keeps its parts in
``OUT.csv.parts/`` and is assembled when the last chunk is done.

Backends: in-process (``workers=1``), local processes (``workers=N``,
:class:`concurrent.futures.ProcessPoolExecutor`) or a Dask distributed scheduler
(``scheduler="dask://HOST:PORT"`` or ``"tcp://..."``; with ``scheduler="local"`` a
:class:`distributed.LocalCluster` of ``workers`` processes is started and closed).  Every
backend runs the same chunk function, so the table is the same.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from airtank._display import Display
from airtank._extras import require

from ..errors import InputError
from .batch import OUTPUTS, evaluate_block, is_batchable, is_closed_form, word_values
from .spec import Sweep

__all__ = ["SweepSummary", "chunk_table", "default_chunk", "read_table", "run_sweep"]

_MANIFEST = "_sweep.json"
_FORMAT = 1


def chunk_table(sw: Sweep, k: int, chunk: int) -> Any:
    """Chunk ``k`` of the sweep as a :class:`pyarrow.Table` (the unit of work)."""
    pa = require("pyarrow", extra="sweep", what="a sweep")

    start = k * chunk
    stop = min(sw.n_cases, start + chunk)
    return pa.table(_arrow(evaluate_block(sw, start, stop)))


def _arrow(cols: dict[str, Any]) -> dict[str, Any]:
    """Arrow arrays of a block's columns (outputs of failed cases are nulls)."""
    pa = require("pyarrow", extra="sweep", what="a sweep")

    arrays = {}
    for name, v in cols.items():
        if name in OUTPUTS:
            arr = np.asarray(v)
            mask = ~np.isfinite(arr)
            arrays[name] = pa.array(arr, mask=mask if mask.any() else None, type=pa.float64())
        elif name == "error":
            arrays[name] = (pa.nulls(len(v), pa.string()) if v.count(None) == len(v)
                            else pa.array(v, type=pa.string()))
        else:
            arrays[name] = pa.array(v)
    return arrays


def default_chunk(sw: Sweep) -> int:
    """Cases per chunk: large for closed forms (Parquet row groups), small for engine runs."""
    th = word_values(sw, "thermal", None)
    ga = word_values(sw, "gas", "auto")
    if all(is_closed_form(sw, t, g) for t in th for g in ga):
        return 1 << 18
    if all(is_closed_form(sw, t, g) or is_batchable(sw, t, g) for t in th for g in ga):
        # the batched engine: a few thousand cases per vectorised integration
        return max(1, min(8192, -(-sw.n_cases // 2)))
    return max(1, min(64, -(-sw.n_cases // 64)))


class SweepSummary(Display, dict):  # type: ignore[type-arg]
    """The JSON summary of a sweep (a dict; ``to_dict()`` returns it)."""

    def to_dict(self) -> dict[str, Any]:
        return dict(self)

    def _frame_columns(self) -> dict[str, Any]:
        """The sweep's table (one row per case), read from ``out``."""
        return self._table().to_pandas().to_dict("series")  # type: ignore[no-any-return]

    def _table(self) -> Any:
        out = Path(self["out"])
        if out.suffix.lower() == ".csv":
            return require("pyarrow.csv", extra="sweep", what="a sweep").read_csv(str(out))
        return read_table(out)

    def figure(self) -> Any:
        """The chart of the sweep's first output (:func:`airtank.sweep.chart.figure`)."""
        from .chart import figure

        sw = getattr(self, "sweep_spec", None)
        if sw is None:
            raise InputError("this sweep summary was not made by run_sweep: chart the table with "
                             "airtank.sweep.chart.figure(sweep, table)", param="out")
        return figure(sw, self._table())


def _paths(out: Path) -> tuple[Path, Path | None]:
    suf = out.suffix.lower()
    if suf == ".parquet":
        return out, None
    if suf == ".csv":
        return out.with_name(out.name + ".parts"), out
    raise InputError(f"--out {str(out)!r}: use a .parquet (directory dataset) or .csv name", param="out")


def _prepare(sw: Sweep, parts: Path, chunk: int, overwrite: bool) -> set[int]:
    man = {"format": _FORMAT, "fingerprint": sw.fingerprint(), "n_cases": sw.n_cases, "chunk": chunk}
    mpath = parts / _MANIFEST
    if parts.exists() and overwrite:
        if not (mpath.exists() or not any(parts.iterdir())):
            raise InputError(f"--out {str(parts)!r} exists and is not a sweep output: refusing to delete it",
                             param="out")
        shutil.rmtree(parts)
    if parts.exists():
        if not parts.is_dir():
            raise InputError(f"--out {str(parts)!r} exists and is not a directory", param="out")
        if mpath.exists():
            old = json.loads(mpath.read_text())
            if old.get("fingerprint") != man["fingerprint"] or old.get("n_cases") != man["n_cases"]:
                raise InputError(f"--out {str(parts)!r} holds a different sweep (other case, axes or seed): "
                                 "choose another --out or add --overwrite", param="out")
            if old.get("chunk") != chunk:
                raise InputError(f"--out {str(parts)!r} was written with --chunk {old.get('chunk')}: resume with "
                                 "the same chunk size or add --overwrite", param="chunk")
        elif any(parts.iterdir()):
            raise InputError(f"--out {str(parts)!r} is a non-empty directory that is not a sweep output",
                             param="out")
    parts.mkdir(parents=True, exist_ok=True)
    tmp = mpath.with_suffix(".tmp")
    tmp.write_text(json.dumps(man, indent=1))
    os.replace(tmp, mpath)
    done = set()
    for p in parts.glob("part-*.parquet"):
        try:
            done.add(int(p.stem.split("-")[1]))
        except ValueError:
            continue
    for p in parts.glob("*.tmp"):
        p.unlink()  # a chunk that was being written when the run stopped
    return done


def _write(parts: Path, k: int, table: Any) -> None:
    pq = require("pyarrow.parquet", extra="sweep", what="a sweep")

    final = parts / f"part-{k:06d}.parquet"
    tmp = parts / f".part-{k:06d}.parquet.tmp"
    # dictionary encoding only where it pays (words, messages): on float columns it costs
    # ten times the rest of the write
    strings = [f.name for f in table.schema if f.type == "string"]
    pq.write_table(table, tmp, compression="snappy", use_dictionary=strings)
    os.replace(tmp, final)


def _results(sw: Sweep, todo: list[int], chunk: int, workers: int, scheduler: str | None) -> Iterator[tuple[int, Any]]:
    """Yield (chunk index, table) as chunks finish, on the chosen backend."""
    if scheduler is None and workers <= 1:
        for k in todo:
            yield k, chunk_table(sw, k, chunk)
        return
    if scheduler is None:
        from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

        with ProcessPoolExecutor(max_workers=workers) as ex:
            pending: dict[Any, int] = {}
            it = iter(todo)
            for k in it:
                pending[ex.submit(chunk_table, sw, k, chunk)] = k
                if len(pending) >= 2 * workers:
                    break
            while pending:
                fin, _ = wait(pending, return_when=FIRST_COMPLETED)
                for f in fin:
                    k = pending.pop(f)
                    yield k, f.result()
                    nxt = next(it, None)
                    if nxt is not None:
                        pending[ex.submit(chunk_table, sw, nxt, chunk)] = nxt
        return
    yield from _dask_results(sw, todo, chunk, workers, scheduler)


def _dask_results(sw: Sweep, todo: list[int], chunk: int, workers: int, scheduler: str) -> Iterator[tuple[int, Any]]:
    _m = require("distributed", extra="sweep", what="--scheduler (Dask distributed)", param="scheduler")
    Client, LocalCluster, as_completed = _m.Client, _m.LocalCluster, _m.as_completed
    cluster = None
    s = scheduler.strip()
    if s == "local":
        cluster = LocalCluster(n_workers=max(1, workers), threads_per_worker=1, processes=True,
                               dashboard_address=None)
        address: Any = cluster
    elif s.startswith("dask://"):
        address = "tcp://" + s[len("dask://"):]
    elif s.startswith(("tcp://", "tls://", "inproc://", "ws://", "wss://")):
        address = s
    else:
        raise InputError(f"--scheduler {scheduler!r}: use dask://HOST:PORT, tcp://HOST:PORT or local",
                         param="scheduler")
    try:
        client = Client(address, timeout="20s", set_as_default=False)
    except OSError as exc:
        if cluster is not None:
            cluster.close()
        raise InputError(f"cannot reach the Dask scheduler {scheduler!r}: {exc}", param="scheduler") from None
    try:
        [swf] = client.scatter([sw], broadcast=True)
        futs = {client.submit(chunk_table, swf, k, chunk, key=f"airtank-sweep-{sw.fingerprint()}-{k}", pure=False): k
                for k in todo}
        for f in as_completed(list(futs), loop=client.loop):
            k = futs[f]
            yield k, f.result()
            f.release()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def read_table(out: str | Path, columns: list[str] | None = None) -> Any:
    """The sweep's result as one pyarrow Table in case order (the parts are in case order)."""
    pa = require("pyarrow", extra="sweep", what="a sweep")
    pq = require("pyarrow.parquet", extra="sweep", what="a sweep")

    parts, _ = _paths(Path(out))
    files = sorted(parts.glob("part-*.parquet"))
    if not files:
        raise InputError(f"{str(parts)!r} holds no sweep results", param="out")
    return pa.concat_tables([pq.read_table(f, columns=columns) for f in files])


def _stats(tab: Any) -> dict[str, Any]:
    pc = require("pyarrow.compute", extra="sweep", what="a sweep")

    ok = pc.is_null(tab.column("error"))
    res: dict[str, Any] = {}
    for name in OUTPUTS:
        col = tab.column(name).filter(ok).to_numpy(zero_copy_only=False)
        col = col[np.isfinite(col)]
        if col.size == 0:
            continue
        q = np.percentile(col, [5, 25, 50, 75, 95])
        res[name] = {"min": float(col.min()), "p5": float(q[0]), "p25": float(q[1]), "p50": float(q[2]),
                     "p75": float(q[3]), "p95": float(q[4]), "max": float(col.max()), "mean": float(col.mean())}
    return res


#: default limit of the cases of one sweep (``--max-cases``): 10⁷ cases are about 1.5 GB
#: of CSV and a few seconds of closed forms, but hours of engine runs
MAX_CASES = 10_000_000
#: estimated bytes per value of the output table (measured: a 40 000-case grid writes
#: 12.3 B/value as CSV, 1.3 B/value as Parquet; Monte-Carlo draws compress less, so 8)
_BYTES_PER_VALUE = {"csv": 13.0, "parquet": 8.0}


def estimate_bytes(sw: Sweep, *, csv: bool) -> float:
    """Estimated size [bytes] of the output table of ``sw``: cases × columns × bytes per value
    (the columns: ``case``, one per varied or sampled parameter, the outputs, three flags)."""
    from .batch import OUTPUTS

    columns = 1 + len(sw.axes) + len(sw.dists) + len(OUTPUTS) + 3
    return float(sw.n_cases) * columns * _BYTES_PER_VALUE["csv" if csv else "parquet"]


def _size(b: float) -> str:
    for unit, f in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if b >= f:
            return f"{b / f:.3g} {unit}"
    return f"{b:.0f} B"


def check_size(sw: Sweep, out: Path, *, max_cases: int | None = None, csv: bool = False) -> None:
    """Refuse a sweep larger than ``max_cases`` (default :data:`MAX_CASES`) or whose estimated
    output (:func:`estimate_bytes`) does not fit the free space of the output's disk, before
    anything is computed or written; the message says how to go beyond the limit."""
    import shutil

    limit = MAX_CASES if max_cases is None else int(max_cases)
    if limit < 1:
        raise InputError(f"--max-cases must be at least 1, got {limit}", param="max_cases")
    est = estimate_bytes(sw, csv=csv)
    if sw.n_cases > limit:
        raise InputError(f"the sweep has {sw.n_cases:,} cases (output about {_size(est)}), more than the limit of "
                         f"{limit:,}: use fewer points, or raise the limit with --max-cases {sw.n_cases} and, for "
                         "more than a machine holds, run it on Dask (--scheduler tcp://HOST:PORT) into a .parquet "
                         "output", param="max_cases" if max_cases is not None else "vary")
    d = out.resolve().parent
    while not d.exists() and d != d.parent:
        d = d.parent
    free = shutil.disk_usage(d).free
    if est > free:
        raise InputError(f"the sweep's output is estimated at {_size(est)} ({sw.n_cases:,} cases), more than the "
                         f"{_size(free)} free on {str(d)!r}: write it elsewhere, use a .parquet output, or use "
                         "fewer points", param="out")


def run_sweep(sw: Sweep, out: str | Path, *, chunk: int | None = None, workers: int = 1,
              scheduler: str | None = None, progress: bool | None = None, overwrite: bool = False,
              max_chunks: int | None = None, max_cases: int | None = None) -> SweepSummary:
    """Run (or resume) the sweep into ``out``; return the summary.

    The size is checked before anything is written (:func:`check_size`): more than
    ``max_cases`` cases (default :data:`MAX_CASES`) or an estimated output larger than the
    free disk space is refused.

    ``max_chunks`` stops after that many new chunks (an interrupted run, for tests and
    for splitting a long sweep over sessions).
    """
    t_wall = time.perf_counter()
    if workers < 1:
        raise InputError(f"--workers must be at least 1, got {workers}", param="workers")
    ch = default_chunk(sw) if chunk is None else int(chunk)
    if ch < 1:
        raise InputError(f"--chunk must be at least 1, got {ch}", param="chunk")
    if sw.n_cases < 1:
        raise InputError("the sweep has no cases", param="vary")
    parts, csv = _paths(Path(out))
    check_size(sw, parts if csv is None else csv, max_cases=max_cases, csv=csv is not None)
    done = _prepare(sw, parts, ch, overwrite)
    n_chunks = -(-sw.n_cases // ch)
    done &= set(range(n_chunks))
    todo = [k for k in range(n_chunks) if k not in done]
    if max_chunks is not None:
        todo = todo[:max_chunks]
    bar = None
    show = sys.stderr.isatty() if progress is None else progress
    if show:
        tqdm = require("tqdm", extra="sweep", what="a sweep").tqdm

        bar = tqdm(total=sw.n_cases, initial=sum(min(ch, sw.n_cases - k * ch) for k in done), unit="case",
                   unit_scale=True, desc="sweep", file=sys.stderr, dynamic_ncols=True)
    require("pyarrow.parquet", extra="sweep", what="a sweep")

    from ..sim import closed  # noqa: F401

    if sw.dists:
        import scipy.special  # noqa: F401
    t0 = time.perf_counter()
    computed = 0
    n_before = len(done)
    n_new = 0
    try:
        for k, table in _results(sw, todo, ch, workers, scheduler):
            _write(parts, k, table)
            computed += table.num_rows
            done.add(k)
            n_new += 1
            if bar is not None:
                bar.update(table.num_rows)
    finally:
        if bar is not None:
            bar.close()
    compute_s = time.perf_counter() - t0
    complete = len(done) == n_chunks
    summary: dict[str, Any] = {
        "sweep": sw.describe(),
        "out": str(csv if csv is not None else parts),
        "complete": complete,
        "chunks": {"size": ch, "total": n_chunks, "done": len(done), "skipped": n_before, "computed": n_new},
        "backend": ("dask " + scheduler) if scheduler else (f"processes x{workers}" if workers > 1 else "in-process"),
    }
    if complete:
        pc = require("pyarrow.compute", extra="sweep", what="a sweep")

        tab = read_table(out) if csv is not None else \
            read_table(out, columns=["case", *OUTPUTS, "closed_form", "error"])
        n_err = int(pc.sum(pc.is_valid(tab.column("error"))).as_py() or 0)
        n_closed = int(pc.sum(tab.column("closed_form")).as_py() or 0)
        summary["counts"] = {"cases": tab.num_rows, "ok": tab.num_rows - n_err, "failed": n_err,
                             "closed_form": n_closed, "engine": tab.num_rows - n_err - n_closed}
        if n_err:
            first = tab.filter(pc.is_valid(tab.column("error"))).slice(0, 1)
            summary["first_error"] = {"case": int(first.column("case")[0].as_py()),
                                      "error": first.column("error")[0].as_py()}
        summary["outputs"] = _stats(tab)
        if csv is not None:
            pacsv = require("pyarrow.csv", extra="sweep", what="a sweep")

            tmp = csv.with_name(csv.name + ".tmp")
            pacsv.write_csv(tab, tmp)
            os.replace(tmp, csv)
    else:
        summary["counts"] = {"cases": sw.n_cases, "done": sum(min(ch, sw.n_cases - k * ch) for k in done)}
    wall = time.perf_counter() - t_wall
    summary["timing"] = {"wall_s": wall, "compute_write_s": compute_s, "cases_computed": computed,
                         "cases_per_s": computed / compute_s if compute_s > 0 and computed else 0.0}
    out_summary = SweepSummary(summary)
    out_summary.sweep_spec = sw  # type: ignore[attr-defined]  # for figure(): not in the JSON
    return out_summary
