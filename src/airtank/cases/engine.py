"""Engine case files: discharge, charge, charge-discharge, transfer and sequences.

The case is validated by :mod:`airtank.cases.schema`, every quantity is parsed once here
(so ``airtank check`` reports a bad unit with its key and line without running anything),
and :func:`run_plan` calls the engine's public workflows (:mod:`airtank.sim.api`) with
the strings as written: no physics is repeated here.

>>> plan = build_plan({"kind": "discharge", "model": {"gas": "ideal", "thermal": "isothermal"},
...                    "tank": {"volume": "50 L", "p0": "10 bar(a)"},
...                    "discharge": {"outlet": "C=1 dm3/(s*bar), b=0.5", "until": "2 bar(a)",
...                                  "back": "1 bar(a)"}})
>>> [(s.scenario, s.kwargs["outlet"]) for s in plan.steps]
[('discharge', 'C=1 dm3/(s*bar), b=0.5')]
>>> res = run_plan(plan)
>>> round(res.steps[0].result.time_s, 3)     # the engine's doctest: closed form 80.701 s
80.701
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from pydantic import ValidationError

from airtank._display import Display

from .. import params
from ..constants import P_ATM_DEFAULT
from ..errors import AirtankError, InputError
from ..sim import thermal as _thermal
from .schema import REQUIRED, SCENARIO_FIELDS, EngineCaseIn

__all__ = ["EnginePlan", "EngineResult", "Step", "StepResult", "build_plan", "run_plan"]

_API_FUNCS = {"discharge": "discharge", "charge": "charge", "charge-discharge": "charge_discharge",
              "transfer": "tank_to_tank"}

_EXAMPLES = {
    "outlet": "d=3 mm, cd=0.8", "inlet": "C=1.2 dm3/(s*bar), b=0.45", "component": "C=1 dm3/(s*bar), b=0.4",
    "supply": "8 bar(g)", "p0": "0 bar(g)", "volume": "50 L",
}


# --------------------------------------------------------------- field parsing -----
def _shared(name: str) -> Callable[[str, str, float], Any]:
    """The reader of the shared parameter ``name``: :func:`airtank.params.parse` (the rule
    and message of the API and the CLI), gauge pressures converted with the site's p_atm."""

    def read(v: str, key: str, p_atm: float) -> Any:
        return params.parse(name, v, p_atm=p_atm, param=key)

    read.__name__ = f"_{name}"
    return read


def _time(v: str, key: str, p_atm: float) -> float:
    from ..units import quantity

    return quantity(v, "s", key, what=key, positive=True)


def _volume(v: str, key: str, p_atm: float) -> float:
    from ..units import quantity

    return quantity(v, "m^3", key, what=key, positive=True)


def _component(v: str, key: str, p_atm: float) -> Any:
    from ..flow.spec import component

    return component(v, key)


def _vessel(v: str, key: str, p_atm: float) -> Any:
    from ..sim.tank import parse_vessel

    return parse_vessel(v, key)


#: the shared parameters among the keys of a case (airtank.params.TABLE)
_SHARED = ("p0", "until", "back", "supply", "T0", "T_supply", "ambient", "t_max", "h_out", "T_wall0", "sensor_tau",
           "sensor_d")

#: how each key of a case is read (the same function checks the web form's fields live)
FIELD_PARSERS: dict[str, Callable[[str, str, float], Any]] = {
    **{name: _shared(name) for name in _SHARED},
    "duration": _time, "volume": _volume, "vessel": _vessel,
    "outlet": _component, "inlet": _component, "component": _component,
}


def parse_field(name: str, value: str, key: str | None = None, p_atm: float = P_ATM_DEFAULT) -> Any:
    """Parse one field of a case (``name`` is the last part of its key) or raise InputError.

    >>> parse_field("p0", "7 bar(g)")
    801325.0
    >>> parse_field("p0", "7 bar", "tank.p0")
    Traceback (most recent call last):
    ...
    airtank.errors.InputError: tank.p0 '7 bar' does not say gauge or absolute: write '7 bar(g)' (gauge) or '7 bar(a)' (absolute)
    """
    fn = FIELD_PARSERS.get(name)
    if fn is None:
        return value
    k = key or name
    try:
        return fn(value, k, p_atm)
    except InputError as exc:
        raise InputError(exc.message, param=k) from None


# ------------------------------------------------------------------------ plan -----
@dataclass
class Step:
    """One engine run of a case: the API function, its keyword arguments (strings as
    written in the case) and where each argument came from (API name → case key)."""

    name: str
    scenario: str
    kwargs: dict[str, Any]
    keys: dict[str, str]
    chained: bool = False  #: p0/T0 taken from the end of the previous step
    prefix: str = ""  #: case key of the step's table ("discharge", "step[1]")

    def describe(self) -> dict[str, Any]:
        args = {k: v for k, v in self.kwargs.items() if v is not None}
        if self.chained:
            args["p0"] = "(end of the previous step)"
            if self.keys.get("T0") in (None, "tank.T0"):
                args["T0"] = "(end of the previous step)"
        return {"name": self.name, "scenario": self.scenario, "function": f"airtank.{_API_FUNCS[self.scenario]}",
                "arguments": args, "starts_from_previous_step": self.chained, "defaults": self.defaults()}

    def defaults(self) -> list[str]:
        """The defaults the engine will fill in for what the case does not give."""
        kw = self.kwargs
        out = []
        if "thermal" not in kw:
            out.append("thermal model: heat-transfer (natural/forced convection inside, steel wall)")
        if kw.get("thermal", "heat-transfer") == "heat-transfer":
            if "vessel" not in kw:
                out.append("vessel geometry: horizontal steel cylinder, L = 3 D, 3 mm wall")
            if "h_out" not in kw:
                out.append("outer heat-transfer coefficient: 5 W/(m2 K)")
        if "ambient" not in kw:
            if self.chained:
                out.append("ambient: as in the previous step")
            elif "T0" in kw:
                out.append("ambient: equal to T0")
            else:
                out.append("T0 and ambient: 20 degC")
        elif "T0" not in kw and not self.chained:
            out.append("T0: equal to ambient")
        if self.scenario in ("discharge", "charge-discharge") and "back" not in kw:
            out.append("back pressure: the atmosphere")
        if self.scenario in ("charge", "charge-discharge") and "T_supply" not in kw:
            out.append("T_supply: equal to ambient")
        if kw.get("gas", "auto") == "auto":
            out.append("gas model: auto (real gas where the ideal-gas density error exceeds 0.5 %)")
        if "p_atm" not in kw:
            out.append("atmospheric pressure: 1.01325 bar(a)")
        if "until" not in kw and "duration" not in kw:
            out.append("no stop pressure: runs to equilibrium (or t_max)")
        return out


@dataclass
class EnginePlan:
    kind: str
    title: str
    steps: list[Step]
    notes: list[str] = field(default_factory=list)
    case: EngineCaseIn | None = None


def _loc_of(err: Any) -> tuple[Any, ...]:
    loc = tuple(err["loc"])
    return loc


def _pydantic_error(exc: ValidationError) -> InputError:
    from ._toml import format_key

    err = exc.errors()[0]
    loc = _loc_of(err)
    key = format_key(loc)
    t = err["type"]
    inp = err.get("input")
    if t == "string_type":
        last = str(loc[-1]) if loc else ""
        ex = _EXAMPLES.get(last, "50 L")
        msg = f"write this value as a string with its unit, e.g. \"{ex}\" (got {inp!r})"
    elif t == "extra_forbidden":
        msg = "unknown key (check the spelling; see examples/case-*.toml)"
    elif t == "missing":
        msg = "this key is required"
    elif t == "literal_error":
        msg = f"{inp!r} is not allowed: {err.get('ctx', {}).get('expected', '')}"
    elif t in ("string_too_long", "too_long"):
        msg = f"too long ({err['msg']})"
    else:
        msg = err["msg"]
    return InputError(f"{key}: {msg}" if key else msg, param=key or "case")


def build_plan(data: dict[str, Any]) -> EnginePlan:
    """Validate an engine case (the dict read from TOML or sent as JSON) into a plan.

    Every field is parsed (units, gauge/absolute, component SPECs); the errors name the
    key (``param`` = ``"tank.p0"``, ``"step[1].outlet"``).
    """
    try:
        case = EngineCaseIn.model_validate(data)
    except ValidationError as exc:
        raise _pydantic_error(exc) from None
    notes: list[str] = []
    p_atm = P_ATM_DEFAULT
    if case.site.atmospheric_pressure is not None:
        p_atm = params.parse("p_atm", case.site.atmospheric_pressure, param="site.atmospheric_pressure")
    common: dict[str, Any] = {}
    keys: dict[str, str] = {}

    def put(api: str, value: Any, key: str, parse: bool = True) -> None:
        if value is None:
            return
        if parse and isinstance(value, str):
            parse_field(key.rsplit(".", 1)[-1], value, key, p_atm)
        common[api] = value
        keys[api] = key

    if case.site.atmospheric_pressure is not None:
        common["p_atm"] = p_atm
        keys["p_atm"] = "site.atmospheric_pressure"
    put("ambient", case.site.ambient, "site.ambient")
    m = case.model
    put("thermal", m.thermal, "model.thermal", parse=False)
    if m.n is not None:
        if m.thermal is None or not _thermal.get(m.thermal).needs_n:
            raise InputError("model.n is only used with thermal = \"polytropic\" or \"polytropic-review\"",
                             param="model.n")
        put("n", float(m.n), "model.n", parse=False)
    elif m.thermal is not None and _thermal.get(m.thermal).needs_n:
        raise InputError(f"model.n: thermal = \"{m.thermal}\" needs the polytropic index, e.g. n = 1.3",
                         param="model.n")
    put("gas", m.gas, "model.gas", parse=False)
    put("fluid", m.fluid, "model.fluid", parse=False)
    if m.h_out is not None:
        if m.thermal is not None and not _thermal.get(m.thermal).has_wall:
            raise InputError(f"model.h_out is only used with thermal = \"heat-transfer\" (got {m.thermal!r})",
                             param="model.h_out")
        put("h_out", parse_field("h_out", m.h_out, "model.h_out", p_atm), "model.h_out", parse=False)
    if m.wall is not None:
        put("wall", m.wall, "model.wall", parse=False)
    put("sensor_tau", m.sensor_tau, "model.sensor_tau")
    put("sensor_d", m.sensor_d, "model.sensor_d")
    common["points"] = m.points
    keys["points"] = "model.points"

    tk = case.tank
    if (tk.volume is None) == (tk.vessel is None):
        raise InputError("tank: give its size as either volume = \"50 L\" or vessel = \"D=0.3 m, L=0.7 m, "
                         "wall=5 mm\"" + (" (not both)" if tk.volume else ""), param="tank.volume")
    put("volume", tk.volume, "tank.volume")
    put("vessel", tk.vessel, "tank.vessel")
    put("T0", tk.T0, "tank.T0")
    put("T_wall0", tk.T_wall0, "tank.T_wall0")
    if tk.p0 is not None:
        put("p0", tk.p0, "tank.p0")

    kind = case.kind
    raw_steps: list[tuple[str, str, Any, str]] = []  # (scenario, name, table, key prefix)
    if kind == "sequence":
        if not case.step:
            raise InputError("step: a sequence needs at least one [[step]] table", param="step")
        for tbl in ("discharge", "charge", "charge_discharge", "transfer"):
            if getattr(case, tbl) is not None:
                raise InputError(f"{tbl.replace('_', '-')}: a sequence takes its scenarios as [[step]] tables "
                                 "with scenario = \"...\"", param=tbl.replace("_", "-"))
        for i, st in enumerate(case.step):
            raw_steps.append((st.scenario, st.name or f"{i + 1}: {st.scenario}", st, f"step[{i}]"))
    else:
        if case.step:
            raise InputError(f"step: [[step]] tables need kind = \"sequence\" (this case is kind = {kind!r})",
                             param="step")
        attr = kind.replace("-", "_")
        for tbl in ("discharge", "charge", "charge_discharge", "transfer"):
            if tbl != attr and getattr(case, tbl) is not None:
                raise InputError(f"{tbl.replace('_', '-')}: this case is kind = {kind!r}; its parameters go in "
                                 f"[{kind}]", param=tbl.replace("_", "-"))
        table = getattr(case, attr)
        if table is None:
            raise InputError(f"{kind}: a kind = {kind!r} case needs a [{kind}] table with its parameters "
                             f"({', '.join(SCENARIO_FIELDS[kind])})", param=kind)
        raw_steps.append((kind, kind, table, kind))

    steps: list[Step] = []
    for i, (scen, name, table, prefix) in enumerate(raw_steps):
        kw = dict(common)
        ks = dict(keys)
        allowed = set(SCENARIO_FIELDS[scen]) | {"p0", "T0", "scenario", "name"}
        for fname in type(table).model_fields:
            v = getattr(table, fname)
            if v is None or fname in ("scenario", "name"):
                continue
            key = f"{prefix}.{fname}"
            if fname not in allowed:
                raise InputError(f"{key}: a {scen} step does not use {fname!r} (it takes "
                                 f"{', '.join(SCENARIO_FIELDS[scen])}, and p0/T0 to restart)", param=key)
            parse_field(fname, v, key, p_atm)
            kw[fname] = v
            ks[fname] = key
        for req in REQUIRED[scen]:
            if req not in kw:
                raise InputError(f"{prefix}.{req}: a {scen} step needs {req} (e.g. {req} = "
                                 f"\"{_EXAMPLES.get(req, '')}\")", param=f"{prefix}.{req}")
        chained = False
        if "p0" not in kw:
            if i == 0:
                raise InputError("tank.p0: the initial pressure is required, e.g. p0 = \"0 bar(g)\"",
                                 param="tank.p0")
            chained = True
        elif i > 0 and ks["p0"] == "tank.p0":
            # later steps continue from the previous one unless they restate p0
            chained = True
        if scen == "transfer":
            t2 = case.tank2
            if t2 is None:
                raise InputError(f"tank2: a transfer needs the receiving tank: [tank2] with volume and p0 "
                                 f"(step {prefix})", param="tank2")
            if (t2.volume is None) == (t2.vessel is None):
                raise InputError("tank2: give its size as either volume or vessel", param="tank2.volume")
            if t2.p0 is None:
                raise InputError("tank2.p0: the initial pressure of tank 2 is required", param="tank2.p0")
            for f2, api in (("volume", "volume_2"), ("vessel", "vessel_2"), ("p0", "p0_2"), ("T0", "T0_2")):
                v = getattr(t2, f2)
                if v is not None:
                    parse_field(f2, v, f"tank2.{f2}", p_atm)
                    kw[api] = v
                    ks[api] = f"tank2.{f2}"
        elif case.tank2 is not None and kind != "sequence":
            raise InputError(f"tank2: only a transfer uses a second tank (this case is kind = {kind!r})",
                             param="tank2")
        steps.append(Step(name=name, scenario=scen, kwargs=kw, keys=ks, chained=chained, prefix=prefix))
    if len(steps) > 1:
        notes.append("each step starts from the pressure and gas temperature at the end of the previous "
                     "step (unless it gives p0/T0); the engine starts the tank wall at that gas temperature")
    return EnginePlan(kind=kind, title=case.title or "", steps=steps, notes=notes, case=case)


# ------------------------------------------------------------------------- run -----
@dataclass
class StepResult:
    name: str
    scenario: str
    result: Any  #: airtank.sim.result.TankResult
    t_offset: float  #: start time of the step on the case's time axis [s]
    arguments: dict[str, Any]


@dataclass
class EngineResult(Display):
    plan: EnginePlan
    steps: list[StepResult]

    def to_dict(self, series: bool = True) -> dict[str, Any]:
        out = []
        for s in self.steps:
            d = s.result.to_dict(series=series)
            out.append({"name": s.name, "scenario": s.scenario, "t_offset_s": s.t_offset,
                        "arguments": {k: v for k, v in s.arguments.items() if v is not None}, **d})
        last = self.steps[-1].result
        total = self.steps[-1].t_offset + float(last.time_s)
        return {"steps": out, "total_time_s": total, "final": last.final}

    def series_columns(self) -> dict[str, list[Any]]:
        """The time series of all steps on one time axis (for the CSV and the plots)."""
        import numpy as np

        cols: dict[str, list[Any]] = {"step": [], "t_s": [], "t_step_s": [], "p_Pa": [], "T_K": [], "Tw_K": [],
                                      "m_kg": [], "qm_in_kg_s": [], "qm_out_kg_s": []}
        for s in self.steps:
            r = s.result
            n = r.t.size
            cols["step"] += [s.name] * n
            cols["t_s"] += (r.t + s.t_offset).tolist()
            cols["t_step_s"] += r.t.tolist()
            cols["p_Pa"] += r.p[0].tolist()
            cols["T_K"] += r.T[0].tolist()
            cols["Tw_K"] += r.Tw[0].tolist()
            cols["m_kg"] += r.m[0].tolist()
            cols["qm_in_kg_s"] += r.qm_in[0].tolist()
            cols["qm_out_kg_s"] += r.qm_out[0].tolist()
        for k, v in cols.items():
            if k != "step" and not np.all(np.isfinite(np.asarray(v, dtype=float))):
                from ..errors import ConvergenceError

                raise ConvergenceError(f"non-finite values in {k}")
        return cols


def _remap(exc: AirtankError, step: Step) -> AirtankError:
    """Translate an engine error's API parameter to the case key it came from."""
    if exc.param in ("p0", "T0") and step.chained:
        key = f"{step.prefix}.{exc.param}"
    else:
        key = step.keys.get(exc.param or "") or exc.param or "case"
    msg = exc.message
    if step.chained and exc.param in ("p0", "until", "back", "supply"):
        msg += f" (step {step.name!r} starts where the previous step ended)"
    if not msg.startswith(key):
        msg = f"{key}: {msg}"
    return type(exc)(msg, param=key)


def run_plan(plan: EnginePlan, progress: Callable[[int, int, str], None] | None = None) -> EngineResult:
    """Run the steps of a plan with :mod:`airtank.sim.api`."""
    from ..sim import api

    results: list[StepResult] = []
    t_off = 0.0
    prev = None
    for k, step in enumerate(plan.steps):
        if progress:
            progress(k, len(plan.steps), step.name)
        kw = dict(step.kwargs)
        if step.chained and prev is not None:
            kw["p0"] = prev.final["p_Pa"]
            if step.keys.get("T0") in (None, "tank.T0"):
                kw["T0"] = prev.final["T_K"]
            if "ambient" not in kw:  # not the gas temperature of the previous step
                kw["ambient"] = prev.inputs["ambient_K"]
        fn = getattr(api, _API_FUNCS[step.scenario])
        try:
            res = fn(**kw)
        except AirtankError as exc:
            raise _remap(exc, step) from None
        if step.chained and prev is not None:
            res.assumptions.insert(0, f"starts from the end of the previous step: p0 = {kw['p0'] / 1e5:.6g} bar(a), "
                                      f"T0 = {kw.get('T0', 0.0):.5g} K")
        results.append(StepResult(step.name, step.scenario, res, t_off, kw))
        t_off += float(res.time_s)
        prev = res
    return EngineResult(plan, results)
