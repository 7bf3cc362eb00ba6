"""What the web app's worker processes compute (:mod:`airtank.web._pool`): a run of a case or a
fit, turned into what the app answers and keeps — JSON-able dicts and compressed bytes, so
nothing but plain data crosses the process boundary.

The kept files of a run are bounded in bytes: each is stored gzip-compressed, the report
without its copy of plotly.js (it is streamed in from the installed package on download: a
4.8 MB report is kept as ~0.1 MB), and a run whose kept files exceed ``max_bytes`` keeps
the results JSON only (the series and report are left out with a note: run it with the CLI).
"""

from __future__ import annotations

import gzip
import json
from collections.abc import Callable
from typing import Any

from airtank._extras import require

__all__ = ["Kept", "fit_flow", "run_engine", "run_text"]

Kept = dict[str, Any]  #: {"response": dict, "files": {name: gz bytes | (gz head, gz tail)}, "notes": [...]}


def _gz(text: str | bytes) -> bytes:
    return gzip.compress(text.encode("utf-8") if isinstance(text, str) else text, compresslevel=3)


def _keep(res: Any, case_toml: str, max_bytes: int) -> tuple[dict[str, Any], list[str]]:
    """The downloads of a run, compressed; the report split around plotly.js."""
    get_plotlyjs = require("plotly.offline", extra="report", what="a plot or report").get_plotlyjs

    from ..report import render_html, results_json, series_csv

    files: dict[str, Any] = {"results.json": _gz(results_json(res)), "case.toml": _gz(case_toml)}
    notes: list[str] = []
    csv = series_csv(res)
    if csv is not None:
        files["series.csv"] = _gz(csv)
        del csv
    html = render_html(res, links=False)
    js = get_plotlyjs()
    i = html.find(js)
    files["report.html"] = (_gz(html[:i]), _gz(html[i + len(js):])) if i >= 0 else (_gz(html), None)
    del html

    def size() -> int:
        return sum(len(v) if isinstance(v, bytes) else sum(len(x) for x in v if x) for v in files.values())

    for name in ("series.csv", "report.html"):
        if size() > max_bytes and name in files:
            del files[name]
            notes.append(f"{name} is not kept: more than {max_bytes // 1_000_000} MB compressed (the web app's "
                         "limit per run); run the case with 'airtank run CASE --out DIR'")
    return files, notes


def run_engine(data: dict[str, Any], max_bytes: int) -> Kept:
    """An engine case (the page's JSON): the response of ``/api/run`` and the kept files."""
    from .._json import to_jsonable
    from ..cases import parse_case, run_case
    from ..cases._toml import case_to_toml
    from ..report.figures import figures_for

    c = parse_case(data)
    c.text = case_to_toml(data)
    res = run_case(c)
    figs = [json.loads(f.to_json()) for _, f in figures_for(res)]
    body = to_jsonable(res.to_dict(series=True))
    files, notes = _keep(res, c.text, max_bytes)
    return {"response": {**body, "figure": figs[0] if figs else None}, "files": files, "notes": notes}


def run_text(text: str, name: str, files_in: dict[str, bytes], max_bytes: int, bound: Any = None) -> Kept:
    """A TOML case of any kind with its side files: the response of ``/api/case/run``."""
    from .._json import to_jsonable
    from ..cases import run_case
    from .app import _summary, _text_case

    c = _text_case(text, name, files_in)
    if bound is not None:
        bound(c)
    res = run_case(c)
    files, notes = _keep(res, text, max_bytes)
    resp = {"kind": res.kind, "title": res.case.title, "elapsed_s": res.elapsed_s,
            "assumptions": to_jsonable(res.case.describe()["assumptions"]),
            "summary": _summary(to_jsonable(res.to_dict(series=False)["result"]))}
    return {"response": resp, "files": files, "notes": notes}


def fit_flow(data: bytes, volume: str, kw: dict[str, Any]) -> dict[str, Any]:
    """The web fit of an uploaded log (``/api/fit/flow``)."""
    from .._json import to_jsonable
    from ..errors import InputError
    from ..measure.flow import fit_flow as _fit
    from ..measure.log import read_log

    try:
        lg = read_log(data)
    except InputError as exc:
        raise InputError(f"log: {exc.message}", param="log") from None
    res = _fit(lg, volume, **kw)
    return {"result": to_jsonable(res.to_dict(series=False)), "figure": json.loads(res.figure().to_json())}


def sleep(seconds: float) -> float:
    """A job that only waits (the tests of the timeout and the queue)."""
    import time

    time.sleep(seconds)
    return seconds


JOBS: dict[str, Callable[..., Any]] = {"run_engine": run_engine, "run_text": run_text, "fit_flow": fit_flow, "sleep": sleep}
