"""The HTML report of a case: ``airtank run CASE.toml --out DIR``.

:func:`write_report` writes

* ``DIR/report.html`` -- self-contained (plotly.js inlined, no network needed): the inputs
  as written, every default that was filled in, the model and gas backend, the results
  table, interactive plots with the choked/subsonic switch marked, phases and the energy
  balance;
* ``DIR/results.json`` -- the same numbers in SI (units in the keys);
* ``DIR/series.csv`` -- the time series (engine cases: all steps on one time axis).

:func:`render_html` gives the HTML as a string (the web app's report download).
"""

from __future__ import annotations

import datetime as _dt
import json
import math
from pathlib import Path
from typing import Any

from airtank._extras import require

__all__ = ["render_html", "results_json", "series_csv", "write_report"]

P_STD = 101325.0


def _env() -> Any:
    jinja2 = require("jinja2", extra="report", what="a plot or report")

    env = jinja2.Environment(loader=jinja2.PackageLoader("airtank.report", "templates"),
                             autoescape=jinja2.select_autoescape(["html", "j2"]),
                             undefined=jinja2.StrictUndefined, trim_blocks=True, lstrip_blocks=True)
    env.filters["num"] = _num
    env.filters["wbr"] = _wbr
    return env


def _wbr(name: Any) -> Any:
    """A column name (``cycles_per_hour``) that may break after each ``_``: wide tables fit the page."""
    from markupsafe import Markup, escape

    return Markup(str(escape(str(name))).replace("_", "_<wbr>"))


def _num(v: Any, digits: int = 5) -> str:
    if v is None:
        return "–"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            return str(v)
        if v == 0:
            return "0"
        return f"{v:.{digits}g}"
    return str(v)


def results_json(case_result: Any) -> str:
    """The case result as one JSON document (SI, units in the keys)."""
    from .._json import to_jsonable

    return json.dumps(to_jsonable(case_result.to_dict(series=True)), indent=1)


def series_csv(case_result: Any) -> str | None:
    """The time series as CSV text, or None if the result has none."""
    import csv
    import io

    from ..cases import KINDS

    res = case_result.result
    if KINDS.get(case_result.kind) == "engine":
        cols = res.series_columns()
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        names = list(cols)
        w.writerow(names)
        for row in zip(*(cols[n] for n in names), strict=True):
            w.writerow([v if isinstance(v, str) else f"{v:.10g}" for v in row])
        return buf.getvalue()
    if hasattr(res, "to_csv"):
        import tempfile

        with tempfile.TemporaryDirectory() as d:
            p = Path(d) / "series.csv"
            res.to_csv(p)
            return p.read_text()
    return None


def _flatten(d: Any, prefix: str = "") -> list[tuple[str, Any]]:
    out: list[tuple[str, Any]] = []
    if isinstance(d, dict):
        for k, v in d.items():
            out += _flatten(v, f"{prefix}.{k}" if prefix else str(k))
    elif isinstance(d, list) and d and all(isinstance(x, dict) for x in d):
        for i, v in enumerate(d):
            out += _flatten(v, f"{prefix}[{i}]")
    else:
        out.append((prefix, d))
    return out


def _engine_context(case_result: Any) -> dict[str, Any]:
    res = case_result.result
    steps = []
    for s in res.steps:
        r = s.result
        d = r.to_dict(series=False)
        fin = d["final"]
        e = r.energy
        pa = float(s.arguments.get("p_atm", P_STD))
        rows = [
            ("time to target" if d["reached"] else "run time", f"{_num(d['time_s'])} s"
             + ("" if d["reached"] else " (target not set: end of run)")),
            ("final pressure", f"{_num(fin['p_Pa'] / 1e5)} bar(a) = {_num((fin['p_Pa'] - pa) / 1e5)} bar(g)"),
            ("final gas temperature", f"{_num(fin['T_K'] - 273.15, 4)} °C ({_num(fin['T_K'])} K)"),
            ("min / max gas temperature", f"{_num(d['T_min_K'] - 273.15, 4)} / {_num(d['T_max_K'] - 273.15, 4)} °C"),
            ("final mass of air", f"{_num(fin['m_kg'])} kg"),
        ]
        if r.thermal == "heat-transfer":
            rows.append(("final wall temperature", f"{_num(fin['Tw_K'] - 273.15, 4)} °C"))
        if "steady_state" in d:
            ss = d["steady_state"]
            rows.append(("steady state (isothermal)", f"{_num(ss['p_Pa'] / 1e5)} bar(a), {_num(ss['qm_kg_s'] * 1e3)} g/s"))
        if "equalisation_isothermal_p_Pa" in d:
            rows.append(("equalisation pressure (isothermal)", f"{_num(d['equalisation_isothermal_p_Pa'] / 1e5)} bar(a)"))
        if "tanks" in d:
            for tk in d["tanks"]:
                rows.append((f"{tk['name']}: final", f"{_num(tk['final']['p_Pa'] / 1e5)} bar(a), "
                             f"{_num(tk['final']['T_K'] - 273.15, 4)} °C"))
        energy = []
        for i, en in enumerate(e):
            energy.append({"tank": r.tank_names[i], **{k: float(v) for k, v in en.items()}})
        steps.append({"name": s.name, "scenario": s.scenario, "t_offset_s": s.t_offset, "rows": rows,
                      "phases": [{**ph, "t_start_s": ph["t_start_s"] + s.t_offset,
                                  "t_end_s": ph["t_end_s"] + s.t_offset} for ph in r.phases],
                      "events": r.events, "energy": energy, "assumptions": r.assumptions, "gas": r.gas,
                      "thermal": r.thermal,
                      "arguments": {k: v for k, v in s.arguments.items() if v is not None},
                      "inputs_si": _flatten({k: v for k, v in r.inputs.items() if v is not None})})
    gases = sorted({f"{s['gas']['backend']} ({s['gas']['fluid']})" for s in steps})
    thermals = sorted({s["thermal"] for s in steps})
    return {"steps": steps, "gas_backend": ", ".join(gases), "thermal": ", ".join(thermals),
            "total_time_s": res.steps[-1].t_offset + float(res.steps[-1].result.time_s)}


def _generic_context(case_result: Any) -> dict[str, Any]:
    d = case_result.result.to_dict()
    scalars = [(k, v) for k, v in _flatten(d) if not isinstance(v, list | dict)]
    ctx: dict[str, Any] = {"scalars": scalars[:400], "tables": [], "warnings": d.get("warnings", []),
                           "result_assumptions": [str(a) for a in d.get("assumptions", []) if isinstance(a, str)]}
    for k, v in d.items():
        if isinstance(v, list) and v and all(isinstance(x, dict) for x in v):
            cols = list(dict.fromkeys(c for row in v for c in row))
            ctx["tables"].append({"name": k, "cols": cols, "rows": [[row.get(c) for c in cols] for row in v]})
    ctx["scalars"] = [(k, v) for k, v in scalars if not any(k.startswith(t["name"] + "[") for t in ctx["tables"])]
    groups: dict[str, list[tuple[str, Any]]] = {}
    for k, v in ctx["scalars"]:
        top, _, rest = k.partition(".")
        if not rest:
            top, rest = "", k
        groups.setdefault(top, []).append((rest, v))
    ctx["groups"] = list(groups.items())
    ctx["model"] = d.get("model", "")
    return ctx


def render_html(case_result: Any, *, links: bool = True) -> str:
    """The report as one self-contained HTML string."""
    pio = require("plotly.io", extra="report", what="a plot or report")
    get_plotlyjs = require("plotly.offline", extra="report", what="a plot or report").get_plotlyjs

    from .. import __version__
    from ..cases import KINDS
    from .figures import figures_for

    case = case_result.case
    figs = []
    for i, (title, fig) in enumerate(figures_for(case_result)):
        figs.append({"title": title, "html": pio.to_html(fig, full_html=False, include_plotlyjs=False,
                                                         div_id=f"plot-{i}", config={"responsive": True})})
    ctx: dict[str, Any] = {
        "title": case.title or f"airtank {case.kind} case",
        "kind": case.kind, "source": case.source, "version": __version__,
        "generated": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "case_text": case.text, "case_keys": _flatten(case.data),
        "notes": case.describe()["assumptions"], "figures": figs, "plotlyjs": get_plotlyjs(),
        "elapsed_s": case_result.elapsed_s, "links": links, "engine": KINDS.get(case.kind) == "engine",
    }
    if ctx["engine"]:
        ctx.update(_engine_context(case_result))
    else:
        ctx.update(_generic_context(case_result))
    ctx["plant"] = None
    if case.kind == "system":
        from .summary import plant_summary

        ctx["plant"] = plant_summary(case_result)
    return str(_env().get_template("report.html.j2").render(**ctx))


def write_report(case_result: Any, out: str | Path) -> dict[str, Path]:
    """Write ``report.html``, ``results.json`` and ``series.csv`` into the directory ``out``."""
    from ..errors import InputError

    d = Path(out)
    if d.exists() and not d.is_dir():
        raise InputError(f"--out {str(d)!r} exists and is not a directory", param="out")
    d.mkdir(parents=True, exist_ok=True)
    paths: dict[str, Path] = {}
    paths["results"] = d / "results.json"
    paths["results"].write_text(results_json(case_result), encoding="utf-8")
    csv_text = series_csv(case_result)
    if csv_text is not None:
        paths["series"] = d / "series.csv"
        paths["series"].write_text(csv_text, encoding="utf-8")
    paths["report"] = d / "report.html"
    from .._extras import MissingExtra

    try:
        page = render_html(case_result, links=True)
    except MissingExtra as exc:  # a core install: the numbers are written, the report needs its extra
        done = "results.json and series.csv are" if "series" in paths else "results.json is"
        raise MissingExtra(f"{exc.message} ({done} written in {d})", param=exc.param) from None
    paths["report"].write_text(page, encoding="utf-8")
    return paths
