"""The local web app: ``airtank serve`` (FastAPI).

The page ``/`` has a form for the engine scenarios (discharge, charge,
charge-discharge, transfer): live validation of every field as you type, a run button,
the plot and the numbers, downloads (results JSON, series CSV, the HTML report) and
loading/saving the form as a TOML case file; ``/calc`` has a form for every calculator command
of the CLI (:mod:`airtank.web._calc`: sizing, indicators, leaks, cylinders, energy, savings, each
computed by its function of :mod:`airtank.calc.solve` by ``/api/calc/...``); ``/workflow/{kind}`` (system, vehicle, brake,
recovery, caes, sweep) turns a case file into a form (:mod:`airtank.web._workflow`), checks it
live and runs it through the case API; ``/fit`` uploads a tank log and fits C, b (and m)
(:func:`airtank.measure.flow.fit_flow`); ``/case`` runs a TOML case file of any kind and shows
its report.  The pages only talk to the JSON API under
``/api/`` (OpenAPI schema at ``/openapi.json``, docs at ``/docs``); the case JSON is the
same document as a TOML case file.  Everything is served locally: plotly.js comes from
the installed plotly package and Swagger UI from ``static/swagger-ui/``, so the app works offline.

Safety (issue 15, :mod:`airtank.web._guard`): the ``Host`` must name this machine (421),
posts need JSON or the page's token and no foreign origin (403), bodies are bounded on the
bytes read (413), every response has a strict Content-Security-Policy and the other browser
headers; a request never names a file of the server (side files come with it, see
:class:`CaseFileIn`); input is bounded before any parser sees it, so no input gives a 5xx.

Limits: request bodies above :data:`MAX_BODY` bytes (:data:`MAX_UPLOAD` for logs and case
files with side files) get 413; runs and fits execute in worker processes
(:mod:`airtank.web._pool`, ``create_app(workers=...)``), each stopped after ``timeout_s``
(504); at most :data:`QUEUE_MAX` wait, each at most :data:`QUEUE_WAIT_S` s (429/503); the
last :data:`KEEP_RUNS` runs are kept for download, compressed, at most :data:`KEEP_BYTES`
together and :data:`MAX_RUN_BYTES` each.  Bad input gives 422 with ``detail[0].param`` = the
case key (``"tank.p0"``).

>>> from fastapi.testclient import TestClient
>>> c = TestClient(create_app())
>>> r = c.post("/api/validate", json={"kind": "discharge", "tank": {"volume": "50 L", "p0": "7 bar"},
...                                   "discharge": {"outlet": "d=3 mm, cd=0.8"}})
>>> r.json()["errors"][0]["param"]
'tank.p0'
"""

from __future__ import annotations

import asyncio
import functools
import gzip
import io
import secrets
import threading
import uuid
from collections import OrderedDict
from pathlib import Path
from typing import Annotated, Any, Literal

from fastapi import FastAPI, File, Form, Request, UploadFile
from fastapi.exceptions import RequestValidationError
from fastapi.responses import (
    FileResponse,
    HTMLResponse,
    JSONResponse,
    PlainTextResponse,
    Response,
    StreamingResponse,
)
from fastapi.staticfiles import StaticFiles
from pydantic import BaseModel, ConfigDict, Field

from .. import params as _params
from ..cases._toml import case_to_toml
from ..cases.schema import EngineCaseIn
from ..errors import AirtankError, InputError
from ..sim import thermal as _thermal
from ._guard import REPORT_CSP, Guard, check_data, check_text_depth

__all__ = ["CHECK_TIMEOUT_S", "KEEP_BYTES", "KEEP_RUNS", "MAX_BODY", "MAX_RUN_BYTES", "MAX_UPLOAD",
           "MAX_WEB_SWEEP", "QUEUE_MAX", "QUEUE_WAIT_S", "RUN_TIMEOUT_S", "create_app"]

MAX_BODY = 256_000
MAX_UPLOAD = 4_000_000  #: measurement logs (POST /api/fit/...) and case files with their side files
RUN_TIMEOUT_S = 60.0  #: a run or fit past this is stopped (its worker killed): airtank serve --timeout
CHECK_TIMEOUT_S = 30.0  #: validation and calculators (threads, beside the workers)
QUEUE_MAX = 8  #: runs waiting for a worker; more: 429
QUEUE_WAIT_S = 30.0  #: a run that waited this long for a worker: 503
KEEP_RUNS = 32  #: runs kept for download, and at most KEEP_BYTES (compressed) together
KEEP_BYTES = 256_000_000
MAX_RUN_BYTES = 32_000_000  #: the kept files of one run (compressed); past it the series and report are not kept

_HERE = Path(__file__).parent

_ERR_422 = {"description": "Invalid input: detail[0].param names the case key, detail[0].msg says what "
                           "is wrong and how to fix it",
            "content": {"application/json": {"schema": {"type": "object"}}}}
_ERR_404 = {"description": "Unknown run id (runs are kept in memory, the last 32)",
            "content": {"application/json": {"schema": {"type": "object"}}}}
_ERR_404C = {"description": "Unknown calculator (GET /api/calc lists them)",
             "content": {"application/json": {"schema": {"type": "object"}}}}
_ERR_413 = {"description": "Request body too large", "content": {"application/json": {"schema": {"type": "object"}}}}
_ERR_BUSY = {"description": "Every worker is busy: 429 the queue is full, 503 no worker within the wait limit "
                            "(Retry-After says when to try again)",
             "content": {"application/json": {"schema": {"type": "object"}}}}
_ERR_TIMEOUT = {"description": "The run passed the time limit and was stopped (its worker killed)",
                "content": {"application/json": {"schema": {"type": "object"}}}}


_JSON_OBJ = {"application/json": {"schema": {"type": "object"}}}
#: what the guard at the edge may answer on any route (airtank.web._guard)
_ERR_EDGE: dict[int | str, dict[str, Any]] = {
    400: {"description": "The body cannot be read (not UTF-8 JSON, a bad Content-Length)", "content": _JSON_OBJ},
    403: {"description": "A cross-site request, or a post that is neither JSON nor carries the page's token",
          "content": _JSON_OBJ},
    413: {"description": "Request body too large", "content": _JSON_OBJ},
    421: {"description": "The Host header does not name this machine (localhost or an IP address, the port "
                         "served)", "content": _JSON_OBJ},
}


def _file(media: str) -> dict[str, Any]:
    return {"description": f"the file ({media})", "content": {media: {"schema": {"type": "string"}}}}


class _Store:
    """The kept runs: their files, compressed, the last :data:`KEEP_RUNS` and at most
    :data:`KEEP_BYTES` together (the oldest go first)."""

    def __init__(self) -> None:
        self._runs: OrderedDict[str, dict[str, Any]] = OrderedDict()
        self._lock = threading.Lock()

    @staticmethod
    def _size(files: dict[str, Any]) -> int:
        return sum(len(v) if isinstance(v, bytes) else sum(len(x) for x in v if x) for v in files.values())

    def add(self, kept: dict[str, Any]) -> str:
        rid = uuid.uuid4().hex[:12]
        with self._lock:
            self._runs[rid] = kept["files"]
            while len(self._runs) > KEEP_RUNS or (len(self._runs) > 1 and self.bytes() > KEEP_BYTES):
                self._runs.popitem(last=False)
        return rid

    def bytes(self) -> int:
        return sum(self._size(f) for f in self._runs.values())

    def get(self, rid: str) -> dict[str, Any] | None:
        with self._lock:
            return self._runs.get(rid)

    def links(self, rid: str) -> dict[str, str]:
        base = f"/api/runs/{rid}"
        names = {"json": "results.json", "csv": "series.csv", "report": "report.html", "toml": "case.toml"}
        files = self.get(rid) or {}
        return {k: f"{base}/{n}" for k, n in names.items() if n in files}

    def __len__(self) -> int:
        return len(self._runs)


MAX_WEB_SWEEP = 5_000  #: cases of a sweep run from the web app (bigger: airtank sweep)

# the form fields of the engine and fit pages: the thermal models from the registry
# (airtank.sim.thermal, default first), the shared parameters' help from airtank.params
_FIT_THERMAL = (*_thermal.names("fit"), "measured")
_FIT_THERMAL_HELP = ("thermal model of the fit: " + _thermal.describe("fit")
                     + "; measured: the log's gas temperature column")


def _thermal_options(context: str) -> list[tuple[str, str]]:
    """(name, summary) of the thermal models of ``context``, the default first."""
    d = _thermal.DEFAULTS[context]
    ns = sorted(_thermal.names(context), key=lambda n: n != d)
    return [(n, _thermal.get(n).summary) for n in ns]


def _engine_form() -> dict[str, Any]:
    """What the engine page's form takes from the registry and the table."""
    return {"thermal_options": _thermal_options("engine"), "help": {k: p.help for k, p in _params.TABLE.items()},
            "gas_options": list(_params.GASES)}


def _fit_form() -> dict[str, Any]:
    return {"thermal_options": [*_thermal_options("fit"), ("measured", "the log's gas temperature column")],
            "help": {k: p.help for k, p in _params.TABLE.items()}}


def _bound(case: Any) -> None:
    """Refuse runs that would take long, before starting them."""
    if case.kind == "sweep" and case.plan.sweep.n_cases > MAX_WEB_SWEEP:
        raise InputError(f"sweep: {case.plan.sweep.n_cases:,} cases is more than the web app runs "
                         f"({MAX_WEB_SWEEP:,}): use 'airtank sweep CASE --out FILE.parquet'", param="sweep")
    if case.kind == "system":
        sc = case.plan.case
        step = sc.output_step or max(1.0, sc.duration / 100_000.0)
        if sc.duration > 400 * 86400.0 or sc.duration / step > 2_000_000:
            raise InputError(f"simulation.duration: {sc.duration / 86400:.4g} days at a {step:g} s output step "
                             "is more than the web app runs (at most 400 days, 2 million samples): use "
                             "'airtank system CASE'", param="simulation.duration")


_FILE_NAME = r"^[A-Za-z0-9][A-Za-z0-9._ -]{0,99}$"


class CaseFileIn(BaseModel):
    """A TOML case file of any kind, as text, with the side files it names (``[fit] log``,
    ``[[demand]] csv``): the app opens no file of its own machine for a request."""

    model_config = ConfigDict(extra="forbid")
    toml: str = Field(..., max_length=MAX_BODY)
    name: str | None = Field(None, max_length=200, description="file name (for messages)")
    files: dict[Annotated[str, Field(pattern=_FILE_NAME)], Annotated[str, Field(max_length=MAX_UPLOAD)]] = Field(
        default_factory=dict, max_length=8,
        description="side files by the name the case gives them: the text of a CSV log or demand profile, "
                    "or 'base64:' and the base64 of a binary file (.xlsx)",
        examples=[{"run.csv": "t [s],p [bar(a)]\n0,8\n1,6.5\n"}])

    def side_files(self) -> dict[str, bytes]:
        """The side files as bytes (a bad base64 text is refused with the file named)."""
        import base64
        import binascii

        out: dict[str, bytes] = {}
        for k, v in self.files.items():
            if v.startswith("base64:"):
                try:
                    out[k] = base64.b64decode(v[7:], validate=True)
                except (binascii.Error, ValueError):
                    raise InputError(f"files.{k}: not valid base64 after 'base64:'", param=f"files.{k}") from None
            else:
                out[k] = v.encode("utf-8")
        if sum(map(len, out.values())) > MAX_UPLOAD:
            raise InputError(f"files: more than {MAX_UPLOAD // 1_000_000} MB of side files", param="files")
        return out


class CalcIn(BaseModel):
    """The options of a calculator command, by option name (``p_start`` or ``p-start``): values are
    strings with units (``"7 bar(g)"``); switches (``regulated``) are true/false."""

    model_config = ConfigDict(extra="forbid")
    options: dict[Annotated[str, Field(max_length=60)], Annotated[str, Field(max_length=400)] | bool | None] = Field(
        default_factory=dict, max_length=40,
        examples=[{"demand": "150 scf", "dp": "1 bar"}])
    units: Literal["si", "imperial"] = Field("si", description="units of the human-readable table (the JSON stays SI)")


class FormField(BaseModel):
    """One field of a workflow form: the key path in the case, its type and the text typed."""

    model_config = ConfigDict(extra="ignore")
    path: list[Annotated[str, Field(max_length=100)] | Annotated[int, Field(ge=0, le=999)]] = Field(
        ..., min_length=1, max_length=12)
    type: Literal["str", "int", "float", "bool", "bool?", "array", "toml"] = "str"
    value: Annotated[str, Field(max_length=MAX_BODY)] | bool | None = None


class FormIn(BaseModel):
    """The fields of a workflow form (``/workflow/KIND``)."""

    model_config = ConfigDict(extra="forbid")
    fields: list[FormField] = Field(..., max_length=2000)


class TomlIn(BaseModel):
    """A TOML case file as text (the page's "load case")."""

    model_config = ConfigDict(extra="forbid")
    toml: str = Field(..., max_length=MAX_BODY)


def _detail(param: str, msg: str, typ: str = "input_error") -> dict[str, Any]:
    from ..cases import parse_key

    return {"loc": ["body", *parse_key(param)] if param not in ("", "case", "body") else ["body"],
            "param": param or "body", "msg": msg, "type": typ}


def _input_error_response(exc: AirtankError) -> JSONResponse:
    return JSONResponse(status_code=422, content={"detail": [_detail(exc.param or "case", exc.message)]})


def _plotly_js() -> Path:
    import plotly

    return Path(plotly.__file__).parent / "package_data" / "plotly.min.js"


@functools.lru_cache(maxsize=1)
def _plotly_style_ids() -> tuple[str, ...]:
    """The ids of the ``<style>`` blocks plotly.js injects unless an element with that id exists
    (the MapLibre CSS: the app draws no maps): the pages hold an empty placeholder of each, so
    the strict CSP has nothing to block."""
    import re

    try:
        js = _plotly_js().read_text(encoding="utf-8", errors="replace")
    except OSError:  # pragma: no cover - plotly is a dependency of the web app
        return ()
    pat = r'getElementById\("([0-9A-Za-z_-]{8,80})"\)\)\{var \w+=document\.createElement\("style"\)'
    return tuple(dict.fromkeys(re.findall(pat, js)))


_SKIP_SUMMARY = ("series", "table", "inputs", "assumptions", "reference", "case", "warnings")


def _summary(result: Any, limit: int = 80) -> dict[str, Any]:
    """The numbers (and short texts) of a result, flattened to ``{"a.b": value}``, for the page's table.

    >>> _summary({"cycles_per_hour": 4.5, "cost": {"total": 3.0}, "series": {"t_s": [0, 1]}})
    {'cycles_per_hour': 4.5, 'cost.total': 3.0}
    """
    out: dict[str, Any] = {}

    def walk(v: Any, key: str, depth: int) -> None:
        if len(out) >= limit:
            return
        if isinstance(v, dict):
            if depth >= 3:
                return
            for k, x in v.items():
                if str(k) in _SKIP_SUMMARY:
                    continue
                walk(x, f"{key}.{k}" if key else str(k), depth + 1)
        elif isinstance(v, bool) or isinstance(v, int | float) or (isinstance(v, str) and len(v) <= 120):
            out[key] = v

    walk(result, "", 0)
    return out


def validate_fields(data: dict[str, Any]) -> list[dict[str, Any]]:
    """Every field error of an engine case (not only the first), then the structural one."""
    from ..cases import parse_case
    from ..cases.engine import FIELD_PARSERS, parse_field
    from ..constants import P_ATM_DEFAULT

    errors: list[dict[str, Any]] = []
    p_atm = P_ATM_DEFAULT
    site = data.get("site") or {}
    if isinstance(site, dict) and site.get("atmospheric_pressure"):
        try:
            p_atm = _params.parse("p_atm", site["atmospheric_pressure"], param="site.atmospheric_pressure")
        except InputError as exc:
            errors.append(_detail(exc.param or "", exc.message))

    def walk(tbl: Any, prefix: str) -> None:
        if not isinstance(tbl, dict):
            return
        for k, v in tbl.items():
            key = f"{prefix}.{k}" if prefix else k
            if key == "site.atmospheric_pressure":
                continue
            if isinstance(v, str) and k in FIELD_PARSERS:
                try:
                    parse_field(k, v, key, p_atm)
                except InputError as exc:
                    errors.append(_detail(exc.param or key, exc.message))

    for k, v in data.items():
        if isinstance(v, dict):
            walk(v, k)
        elif isinstance(v, list):
            for i, st in enumerate(v):
                walk(st, f"{k}[{i}]")
    if not errors:
        try:
            parse_case(data)
        except AirtankError as exc:
            errors.append(_detail(exc.param or "case", exc.message))
    return errors


def _parser_exceptions() -> tuple[type[Exception], ...]:
    """What a unit or TOML parser may raise on bad text besides InputError (pint's tokenizer
    raises :class:`tokenize.TokenError` on an unbalanced bracket)."""
    import tokenize

    out: list[type[Exception]] = [tokenize.TokenError, RecursionError, OverflowError]
    try:
        import pint

        out.append(pint.errors.PintError)
    except ImportError:  # pragma: no cover - pint is a dependency
        pass
    return tuple(out)


def _text_case(text: str, name: str, files: dict[str, bytes] | None = None) -> Any:
    """A TOML case text received by the app, bounded (depth, value lengths) and validated; its
    side files are those sent with it (``files``), never paths of this machine."""
    from ..cases import parse_case
    from ..cases._toml import parse_toml

    check_text_depth(text)
    data = parse_toml(text, name)
    check_data(data)
    return parse_case(data, source=name, text=text, files=files or {})


def _toml_data(text: str, name: str) -> dict[str, Any]:
    from ..cases._toml import parse_toml

    check_text_depth(text)
    data = parse_toml(text, name)
    check_data(data)
    return data


def create_app(port: int | None = None, *, workers: int | None = None, timeout_s: float = RUN_TIMEOUT_S,
               token_required: bool | None = None) -> FastAPI:
    """Build the FastAPI application (``uvicorn.run(create_app(port=8000))``).

    ``workers``: the worker processes of the runs and fits (default 1 on one core, else 2);
    ``timeout_s``: the time limit of a run, past which its worker is killed.

    ``port`` is the port served: the ``Host`` header must carry it.  None: the app is used
    in-process (a TestClient), any port of this machine's names and TestClient's
    ``testserver`` are accepted, and uploads (non-JSON posts) need the token only if
    ``token_required`` says so (the default: when a port is served).  Cross-site origins are
    refused either way."""
    from .. import __version__

    app = FastAPI(title="airtank", version=__version__,
                  description="Local web app and JSON API of airtank: run the valve–tank–valve engine "
                              "from a case (the same document as a TOML case file).  Quantities are "
                              "strings with units; pressures say gauge or absolute ('7 bar(g)').",
                  docs_url=None, redoc_url=None,  # /docs is served below from the package (no CDN)
                  responses=_ERR_EDGE)
    from ._pool import Busy, Pool, RunTimeout, WorkerFailed, default_workers

    pool = Pool(workers or default_workers(), queue=QUEUE_MAX, wait_s=QUEUE_WAIT_S, timeout_s=timeout_s)
    app.state.pool = pool
    app.router.on_startup.append(pool.prestart)
    app.router.on_shutdown.append(pool.close)
    store = _Store()
    app.state.runs = store
    checks = asyncio.Semaphore(4)  # validation in threads: bounded, never behind a run
    token = secrets.token_urlsafe(24)

    async def _work(job: str, *args: Any, what: str, fix: str) -> Any:
        """Run ``job`` in a worker; busy, timed out or failed: the JSON answer saying what to change."""
        try:
            return await pool.submit(job, *args)
        except Busy as exc:
            return JSONResponse(status_code=exc.status, headers={"Retry-After": "5"},
                                content={"detail": [_detail("case", exc.message, "busy")]})
        except RunTimeout:
            return JSONResponse(status_code=504, content={"detail": [_detail(
                "case", f"the {what} did not finish within the web app's limit of {pool.timeout_s:g} s and was "
                        f"stopped: {fix} (or start the app with a longer --timeout)", "timeout")]})
        except WorkerFailed as exc:
            return JSONResponse(status_code=503, content={"detail": [_detail(
                "case", f"the {what} stopped its worker ({exc}): {fix}", "worker_failed")]})
        except (OSError, RuntimeError, AssertionError) as exc:  # no worker could be started
            return JSONResponse(status_code=503, content={"detail": [_detail(
                "case", f"no worker process could be started ({type(exc).__name__}): {fix}", "worker_failed")]})
    app.state.token = token
    app.add_middleware(Guard, token=token, port=port, max_body=MAX_BODY, max_upload=MAX_UPLOAD,
                       upload_prefixes=("/api/fit/", "/api/case/run", "/api/case/check"),
                       token_required=port is not None if token_required is None else token_required,
                       case_paths=frozenset({"/api/validate", "/api/run", "/api/case/toml"}))

    async def _unreadable(request: Request, exc: Exception) -> JSONResponse:
        """A parser failed on a value in a way it should have worded (a bug to report, not a 500)."""
        what = "a value is nested too deeply" if isinstance(exc, RecursionError) else \
            f"a value could not be read ({type(exc).__name__})"
        return JSONResponse(status_code=422, content={"detail": [_detail(
            "body", f"{what}: check the units and brackets of the values (e.g. '10 L', 'C=1 dm3/(s*bar)')")]})

    for exc_type in _parser_exceptions():
        app.add_exception_handler(exc_type, _unreadable)

    @app.exception_handler(RequestValidationError)
    async def _validation(request: Request, exc: RequestValidationError) -> JSONResponse:
        from ..cases._toml import format_key

        out = []
        for e in exc.errors():
            loc = [p for p in e.get("loc", ()) if p != "body"]
            if e.get("type") == "json_invalid":
                loc = []
            key = format_key(loc) or "body"
            msg = e.get("msg", "invalid")
            if e.get("type") == "string_type":
                msg = f"write this value as a string with its unit (got {e.get('input')!r})"
            elif e.get("type") == "extra_forbidden":
                msg = "unknown key"
            elif e.get("type") == "missing":
                msg = "this key is required"
            out.append({"loc": ["body", *loc], "param": key, "msg": f"{key}: {msg}", "type": e.get("type")})
        return JSONResponse(status_code=422, content={"detail": out})

    @app.exception_handler(AirtankError)
    async def _airtank(request: Request, exc: AirtankError) -> JSONResponse:
        return _input_error_response(exc)

    app.mount("/static", StaticFiles(directory=_HERE / "static"), name="static")

    import jinja2

    env = jinja2.Environment(loader=jinja2.FileSystemLoader(_HERE / "templates"), autoescape=True)

    def _page(name: str, status_code: int = 200, **ctx: Any) -> HTMLResponse:
        """A page of the app (autoescaped: whatever it echoes is text, not markup)."""
        return HTMLResponse(env.get_template(name).render(version=__version__, token=token,
                                                          plotly_style_ids=_plotly_style_ids(), **ctx),
                            status_code=status_code)

    @app.get("/", response_class=HTMLResponse, include_in_schema=False)
    def index() -> HTMLResponse:
        return _page("index.html", **_engine_form())

    @app.get("/docs", response_class=HTMLResponse, include_in_schema=False)
    def docs() -> HTMLResponse:
        """Swagger UI of the API, from ``static/swagger-ui/`` (swagger-ui-dist, Apache-2.0)."""
        return _page("docs.html")

    @app.get("/calc", response_class=HTMLResponse, include_in_schema=False)
    def calc_page() -> HTMLResponse:
        from ._calc import catalogue

        return _page("calc.html", commands=catalogue())

    @app.get("/api/calc", summary="The calculator commands and their options (the forms of /calc)")
    def calc_list() -> list[dict[str, Any]]:
        from ._calc import catalogue

        return catalogue()

    async def _calc(group: str | None, command: str, body: CalcIn) -> Any:
        from starlette.concurrency import run_in_threadpool

        from ._calc import CalcError, find, run_calc

        check_data(body.options)
        if find(group, command) is None:
            name = f"{group} {command}" if group else command
            return JSONResponse(status_code=404, content={"detail": [_detail(
                "command", f"no calculator 'airtank {name}': see GET /api/calc")]})
        try:
            async with checks:  # closed forms and small solves: threads, beside the runs' workers
                try:
                    return await asyncio.wait_for(run_in_threadpool(run_calc, group, command, body.options, body.units),
                                                  CHECK_TIMEOUT_S)
                except TimeoutError:
                    raise CalcError(f"the calculator did not finish within {CHECK_TIMEOUT_S:g} s",
                                    param="body") from None
        except CalcError as exc:
            param = exc.param or "body"
            flag = "--" + param.replace("_", "-") if param not in ("body", "command") else None
            return JSONResponse(status_code=422, content={"detail": [{
                "loc": ["body", "options", param] if flag else ["body"], "param": param, "option": flag,
                "msg": exc.message, "type": "input_error"}]})

    @app.post("/api/calc/{group}/{command}", summary="Run a calculator (airtank GROUP COMMAND --json)",
              responses={404: _ERR_404C, 422: _ERR_422, 413: _ERR_413})
    async def calc_group(group: str, command: str, body: CalcIn) -> Any:
        """Computes what ``airtank GROUP COMMAND --opt=value ... --json`` prints (``size general``,
        ``leak decay``, ``energy stored``...) and returns ``{"command": argv, "result": <the CLI's
        JSON, SI>}``; a refused value gives 422 with ``detail[0].param`` = the option
        (``p_start``) and ``detail[0].option`` = ``--p-start``."""
        return await _calc(group, command, body)

    @app.post("/api/calc/{command}", summary="Run a single calculator (indicators, savings, cylinder)",
              responses={404: _ERR_404C, 422: _ERR_422, 413: _ERR_413})
    async def calc_single(command: str, body: CalcIn) -> Any:
        """``airtank COMMAND --opt=value ... --json`` for the calculators without a group."""
        return await _calc(None, command, body)

    @app.get("/workflow/{kind}", response_class=HTMLResponse, include_in_schema=False)
    def workflow_page(kind: str) -> HTMLResponse:
        from ._workflow import TITLES, WORKFLOW_KINDS

        if kind not in WORKFLOW_KINDS:
            return _page("404.html", status_code=404, what=f"no workflow page {kind[:100]!r}",
                         links=[(f"/workflow/{k}", k) for k in WORKFLOW_KINDS])
        return _page("workflow.html", kind=kind, title=TITLES[kind])

    @app.get("/api/workflow/{kind}", summary="The form of a workflow, generated from its example case file",
             responses={404: _ERR_404C, 422: _ERR_422})
    def workflow_form(kind: str, example: str | None = None) -> Any:
        """``{kind, title, examples, example, toml, form}``: the sections and fields of the form
        (``form[i].fields[j] = {key, path, label, type, value}``) built from the example
        ``example`` (default: the workflow's main example in examples/)."""
        from ._workflow import TITLES, WORKFLOW_KINDS, example_text, examples_for, form_from_case

        if kind not in WORKFLOW_KINDS:
            return JSONResponse(status_code=404, content={"detail": [_detail(
                "kind", f"no workflow {kind!r}: one of {', '.join(WORKFLOW_KINDS)}")]})
        name, text = example_text(kind, example)
        return {"kind": kind, "title": TITLES[kind], "examples": examples_for(kind), "example": name,
                "toml": text, "form": form_from_case(_toml_data(text, name), kind)}

    @app.post("/api/workflow/form", summary="Read a TOML case file into a workflow form (the page's 'load')",
              responses={422: _ERR_422, 413: _ERR_413})
    def workflow_load(body: CaseFileIn) -> dict[str, Any]:
        from ._workflow import case_kind, form_from_case

        data = _toml_data(body.toml, Path(body.name or "case.toml").name or "case.toml")
        return {"kind": case_kind(data), "toml": body.toml, "form": form_from_case(data)}

    @app.post("/api/workflow/toml", summary="Assemble the fields of a workflow form into a TOML case file",
              responses={422: _ERR_422, 413: _ERR_413})
    def workflow_toml(body: FormIn) -> dict[str, Any]:
        """``{"toml": text, "case": dict}``; a field that cannot be read (a bad TOML array) gives 422
        naming its key.  Check the case with ``/api/case/check``, run it with ``/api/case/run``."""
        from ._workflow import assemble

        fields = [f.model_dump() for f in body.fields]
        for f in fields:
            if f["type"] in ("array", "toml") and isinstance(f["value"], str):
                check_text_depth(f["value"], "fields")
        data = assemble(fields)
        check_data(data)
        return {"toml": case_to_toml(data), "case": data}

    @app.get("/fit", response_class=HTMLResponse, include_in_schema=False)
    def fit_page() -> HTMLResponse:
        return _page("fit.html", **_fit_form())

    @app.get("/vendor/plotly.min.js", include_in_schema=False)
    def plotly_js() -> FileResponse:
        return FileResponse(_plotly_js(), media_type="application/javascript",
                            headers={"Cache-Control": "max-age=86400"})

    from ._workflow import WORKFLOW_KINDS

    @app.get("/api/version", summary="airtank version and the case kinds this installation runs")
    def version() -> dict[str, Any]:
        from ..cases import available_kinds

        return {"version": __version__, "kinds": available_kinds(),
                "web_kinds": ["discharge", "charge", "charge-discharge", "transfer", "sequence"],
                "pages": {"engine": "/", "calculators": "/calc", "fit": "/fit", "case": "/case",
                          **{k: f"/workflow/{k}" for k in WORKFLOW_KINDS}}}

    @app.post("/api/validate", summary="Check a case without running it",
              responses={422: _ERR_422, 413: _ERR_413})
    def validate(case: EngineCaseIn) -> dict[str, Any]:
        """Returns ``{"valid": bool, "errors": [{param, msg}], "plan": ...}``: every field with a
        bad unit or value is listed (the page shows each message next to its field)."""
        from ..cases import parse_case

        data = case.model_dump(by_alias=True, exclude_none=True, exclude_unset=True)
        check_data(data)
        errors = validate_fields(data)
        plan = None
        if not errors:
            plan = parse_case(data).describe()
        return {"valid": not errors, "errors": errors, "plan": plan}

    @app.post("/api/run", summary="Run a case with the engine",
              responses={422: _ERR_422, 413: _ERR_413, 429: _ERR_BUSY, 503: _ERR_BUSY, 504: _ERR_TIMEOUT})
    async def run(case: EngineCaseIn) -> Any:
        """Runs the case (the same document as a TOML case file) in a worker process and returns
        the results in SI (units in the keys), the plotly figure, and links to download JSON, CSV
        and the report."""
        from ..cases import parse_case

        data = case.model_dump(by_alias=True, exclude_none=True, exclude_unset=True)
        check_data(data)
        parse_case(data)  # the input errors at once, before waiting for a worker
        kept = await _work("run_engine", data, MAX_RUN_BYTES, what="run",
                           fix="use fewer points or a stop pressure (until), or run it with 'airtank run CASE.toml'")
        if isinstance(kept, JSONResponse):
            return kept
        rid = store.add(kept)
        return {"run_id": rid, **kept["response"], "links": store.links(rid), "notes": kept["notes"]}

    def _missing(rid: str, name: str = "") -> JSONResponse:
        what = f"no {name} kept for run {rid[:40]!r}" if name else f"no run {rid[:40]!r}"
        return JSONResponse(status_code=404, content={"detail": [_detail("run_id", f"{what} (the app keeps the "
                            f"last {KEEP_RUNS} runs, at most {KEEP_BYTES // 1_000_000} MB, in memory)")]})

    def _download(rid: str, name: str, media: str, request: Request, inline: bool = False) -> Response:
        files = store.get(rid)
        if files is None or name not in files:
            return _missing(rid, name if files is not None else "")
        disp = "inline" if inline else "attachment"
        headers = {"Content-Disposition": f'{disp}; filename="{name}"'}
        blob = files[name]
        if name == "report.html":  # streamed: the kept page around the installed plotly.js
            head, tail = blob
            headers.update({"Content-Security-Policy": REPORT_CSP, "X-Frame-Options": "SAMEORIGIN"})

            def parts() -> Any:
                yield gzip.decompress(head)
                if tail is not None:
                    with _plotly_js().open("rb") as fh:
                        while chunk := fh.read(1 << 20):
                            yield chunk
                    yield gzip.decompress(tail)

            return StreamingResponse(parts(), media_type="text/html; charset=utf-8", headers=headers)
        if "gzip" in request.headers.get("accept-encoding", ""):
            headers["Content-Encoding"] = "gzip"
            return Response(blob, media_type=media, headers=headers)

        def plain() -> Any:
            with gzip.GzipFile(fileobj=io.BytesIO(blob)) as fh:
                while chunk := fh.read(1 << 20):
                    yield chunk

        return StreamingResponse(plain(), media_type=media, headers=headers)

    @app.get("/api/runs/{run_id}/results.json", summary="Download the results (JSON, SI)",
             responses={200: _file("application/json"), 404: _ERR_404})
    def results_json(run_id: str, request: Request) -> Response:
        return _download(run_id, "results.json", "application/json", request)

    @app.get("/api/runs/{run_id}/series.csv", summary="Download the time series (CSV)",
             responses={200: _file("text/csv"), 404: _ERR_404})
    def series(run_id: str, request: Request) -> Response:
        return _download(run_id, "series.csv", "text/csv", request)

    @app.get("/api/runs/{run_id}/report.html", summary="Download the self-contained HTML report",
             responses={200: _file("text/html"), 404: _ERR_404})
    def report(run_id: str, request: Request, inline: bool = False) -> Response:
        """The report; ``?inline=true`` shows it in the page instead of downloading it."""
        return _download(run_id, "report.html", "text/html", request, inline=inline)

    @app.post("/api/case/run", summary="Run a TOML case file of any kind (engine, system, vehicle, apps, sweep)",
              responses={422: _ERR_422, 413: _ERR_413, 429: _ERR_BUSY, 503: _ERR_BUSY, 504: _ERR_TIMEOUT})
    async def run_toml_case(body: CaseFileIn) -> Any:
        """Validates and runs the case like ``airtank run`` in a worker process, with the side files
        sent with it (``files``); returns the summary (SI) and the links to the report,
        results.json and series.csv.  Bounded: sweeps up to :data:`MAX_WEB_SWEEP` cases, runs up
        to the app's time limit (``airtank serve --timeout``)."""
        name = Path(body.name or "case.toml").name or "case.toml"
        kept = await _work("run_text", body.toml, name, body.side_files(), MAX_RUN_BYTES, _bound, what="run",
                           fix=f"run it with 'airtank run {name} --out DIR'")
        if isinstance(kept, JSONResponse):
            return kept
        rid = store.add(kept)
        links = store.links(rid)
        return {"run_id": rid, **kept["response"], "links": links, "notes": kept["notes"]}

    @app.post("/api/case/check", summary="Check a TOML case file of any kind without running it (airtank check)",
              responses={422: _ERR_422, 413: _ERR_413})
    async def check_toml_case(body: CaseFileIn) -> dict[str, Any]:
        """Validates the case like ``airtank check`` (brake, recovery and CAES cases run their fast
        model to check it) and the web app's bounds: ``{"valid": true, "kind", "title"}``, or 422
        with ``detail[0].param`` = the case key and the message with its line.  It does not wait
        for the workers of the runs."""
        from starlette.concurrency import run_in_threadpool

        name = Path(body.name or "case.toml").name or "case.toml"
        async with checks:
            try:
                c = await asyncio.wait_for(run_in_threadpool(_text_case, body.toml, name, body.side_files()),
                                           CHECK_TIMEOUT_S)
            except TimeoutError:
                raise InputError(f"checking the case took longer than {CHECK_TIMEOUT_S:g} s: use "
                                 f"'airtank check {name}'", param="case") from None
        _bound(c)
        return {"valid": True, "kind": c.kind, "title": c.title}

    @app.get("/case", response_class=HTMLResponse, include_in_schema=False)
    def case_page() -> HTMLResponse:
        return _page("case.html")

    @app.get("/api/runs/{run_id}/case.toml", summary="Download the case of a run as a TOML case file",
             responses={200: _file("application/toml"), 404: _ERR_404})
    def run_toml(run_id: str, request: Request) -> Response:
        return _download(run_id, "case.toml", "application/toml", request)

    @app.post("/api/case/toml", summary="Write a case as a TOML case file (the page's 'save case')",
              response_class=PlainTextResponse, responses={200: _file("application/toml"), 422: _ERR_422,
                                                           413: _ERR_413})
    def to_toml(case: EngineCaseIn) -> PlainTextResponse:
        data = case.model_dump(by_alias=True, exclude_none=True, exclude_unset=True)
        check_data(data)
        return PlainTextResponse(case_to_toml(data), media_type="application/toml",
                                 headers={"Content-Disposition": 'attachment; filename="case.toml"'})

    @app.post("/api/case/parse", summary="Read a TOML case file into the case JSON (the page's 'load case')",
              responses={422: _ERR_422, 413: _ERR_413})
    def parse(body: TomlIn) -> dict[str, Any]:
        from ..cases import ENGINE_KINDS

        data = _toml_data(body.toml, "case.toml")
        kind = data.get("kind")
        if kind not in ENGINE_KINDS:
            raise InputError(f"the web app runs engine cases (kind = {', '.join(ENGINE_KINDS)}); this file has "
                             f"kind = {kind!r}: run it with 'airtank run'", param="kind")
        _text_case(body.toml, "case.toml")  # validates, errors with the line
        return {"case": data}

    @app.post("/api/fit/flow", summary="Fit C, b (and m) of a component from an uploaded tank log",
              responses={422: _ERR_422, 413: _ERR_413})
    async def fit_flow(
        log: UploadFile = File(..., description="CSV (or .xlsx) log: time and tank pressure columns with "
                                                "units in the headers, e.g. 't [s]', 'p [bar(g)]'"),
        volume: str = Form(..., max_length=200, description="tank volume, e.g. '10 L'"),
        back: str | None = Form(None, max_length=200, description="back pressure of a discharge"),
        supply: str | None = Form(None, max_length=200, description="supply pressure of a charge"),
        thermal: str = Form(_thermal.DEFAULTS["fit"], max_length=40, description=_FIT_THERMAL_HELP,
                            json_schema_extra={"enum": list(_FIT_THERMAL)}),
        n: float | None = Form(None, description=_params.get("n").help),
        vessel: str | None = Form(None, max_length=400, description="vessel SPEC (heat-transfer)"),
        fit_m: bool = Form(False, description="also fit the subsonic index m"),
    ) -> dict[str, Any]:
        """The ISO 6358-2 tank method (airtank.measure.flow.fit_flow) on an uploaded record:
        the identified values with confidence intervals, warnings, assumptions and the plot of
        data, fit and residuals."""

        data = await log.read(MAX_UPLOAD + 1)
        if len(data) > MAX_UPLOAD:
            raise InputError(f"log: the file is larger than {MAX_UPLOAD // 1_000_000} MB", param="log")
        check_data({"volume": volume, "back": back, "supply": supply, "thermal": thermal, "vessel": vessel})
        kw: dict[str, Any] = {"thermal": thermal, "fit_m": fit_m, "n": _params.parse("n", n)}
        for k, v in (("back", back), ("supply", supply), ("vessel", vessel)):
            if v not in (None, ""):
                kw[k] = v
        return await _work("fit_flow", data, volume, kw, what="fit", fix="use 'airtank fit flow LOG' for long records")

    return app
