"""Shared helpers of the applications (private): engine runs on small networks, a
compressor as a flow component, integrals over a run, parsing of case files.

The applications build their networks with :mod:`airtank.sim.engine` (tanks, reservoirs
and links) and read the final state back; nothing here re-implements flow or
thermodynamics.
"""

from __future__ import annotations

import itertools
import math
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from airtank import params
from airtank.constants import T_AMB_DEFAULT
from airtank.errors import InputError
from airtank.sim import thermal as _thermal
from airtank.units import mass_flow, pressure, pressure_difference, quantity, temperature

THERMAL_APPS = _thermal.names("apps")

#: Gauss–Legendre nodes/weights on [0, 1] (4 points) for integrals over solver steps
_GL_X, _GL_W = np.polynomial.legendre.leggauss(4)
_GL_X = 0.5 * (_GL_X + 1.0)
_GL_W = 0.5 * _GL_W


def thermal_model(thermal: Any, param: str = "thermal") -> str:
    """The thermal model of an application's receiver: a name of the registry
    :mod:`airtank.sim.thermal` offered to the applications (default isothermal)."""
    return _thermal.resolve(thermal, context="apps", param=param)


def p_abs(value: Any, param: str, p_atm: float, what: str | None = None) -> float:
    """A pressure with a gauge/absolute marker (or SI Pa abs) → Pa absolute."""
    if value is None:
        raise InputError(f"missing {param}: give it as e.g. '8 bar(g)'", param=param)
    from airtank.calc._inputs import gas_range

    return gas_range(pressure(value, param, p_atm=p_atm, what=what or param.replace("_", " ")), param)


def p_atm_of(value: Any) -> float:
    """The atmospheric pressure [Pa abs] by the shared rule (:func:`airtank.params.parse`)."""
    return float(params.parse("p_atm", value))


def temp(value: Any, param: str, default: float = T_AMB_DEFAULT) -> float:
    """A temperature [K]: ``ambient`` and ``T_supply`` by the shared rule
    (:func:`airtank.params.parse`: a unit, 70–1500 K), any other by its unit only."""
    if value is None:
        return default
    if param in params.TABLE:
        return float(params.parse(param, value))
    return temperature(value, param)


def volume(value: Any, param: str, *, allow_zero: bool = False) -> float:
    if value is None:
        raise InputError(f"missing {param}: give a volume with a unit, e.g. '30 L'", param=param)
    return quantity(value, "m^3", param, what=param.replace("_", " "), positive=not allow_zero,
                    nonnegative=allow_zero)


def length(value: Any, param: str, *, allow_zero: bool = False) -> float:
    if value is None:
        raise InputError(f"missing {param}: give a length with a unit, e.g. '50 mm'", param=param)
    return quantity(value, "m", param, what=param.replace("_", " "), positive=not allow_zero,
                    nonnegative=allow_zero)


def duration(value: Any, param: str) -> float:
    return quantity(value, "s", param, what=param.replace("_", " "), positive=True)


def dp(value: Any, param: str) -> float:
    return pressure_difference(value, param, what=param.replace("_", " "))


def fraction(value: Any, param: str, *, lo: float = 0.0, hi: float = 1.0, lo_open: bool = True) -> float:
    """A number in (lo, hi]; '85 %' is accepted."""
    if isinstance(value, str) and value.strip().endswith("%"):
        try:
            x = float(value.strip()[:-1]) / 100.0
        except ValueError:
            raise InputError(f"{param} {value!r} is not a number", param=param) from None
    else:
        try:
            x = float(value)
        except (TypeError, ValueError):
            raise InputError(f"{param} {value!r} is not a number", param=param) from None
    if not math.isfinite(x) or x > hi or x < lo or (lo_open and x == lo):
        raise InputError(f"{param} = {x:g} is outside {'(' if lo_open else '['}{lo:g}, {hi:g}]", param=param)
    return x


def rate(value: Any, param: str = "rate") -> float:
    """Cycle rate such as '12/min', '0.5 Hz', '30 /h' → 1/s."""
    if value is None:
        raise InputError(f"missing {param}: give a cycle rate, e.g. '12/min'", param=param)
    if isinstance(value, int | float):
        r = float(value)
    else:
        t = str(value).strip().replace("per ", "/").replace("cycles", "").replace("cycle", "")
        t = re.sub(r"^\s*([0-9.eE+-]+)\s*/\s*", r"\1 1/", t)
        r = quantity(t, "1/s", param, what="cycle rate", positive=True)
    if not (math.isfinite(r) and r > 0):
        raise InputError(f"cycle rate must be positive, got {value!r}", param=param)
    return r


def flow(value: Any, param: str, p_atm: float, T_amb: float) -> float:
    """A flow with its reference state ('300 L/min ANR', '12 scfm') → kg/s."""
    return mass_flow(value, param, p_atm=p_atm, T_amb=T_amb, what=param.replace("_", " "))


def price(value: Any, param: str = "price") -> tuple[float, str]:
    """'0.15 EUR/kWh' → (0.15, 'EUR') per kWh."""
    if value is None:
        return 0.0, ""
    if isinstance(value, int | float):
        return float(value), ""
    m = re.match(r"^\s*([0-9.eE+-]+)\s*([A-Za-z€$£]+)\s*/\s*(kWh|MWh)\s*$", str(value))
    if not m:
        raise InputError(f"cannot read the price {value!r}: write e.g. '0.15 EUR/kWh'", param=param)
    v = float(m.group(1)) / (1000.0 if m.group(3) == "MWh" else 1.0)
    if not (math.isfinite(v) and v >= 0):
        raise InputError(f"price must not be negative, got {value!r}", param=param)
    return v, {"€": "EUR", "$": "USD", "£": "GBP"}.get(m.group(2), m.group(2))


def money(value: Any, param: str) -> tuple[float, str]:
    """'23780 USD' → (23780.0, 'USD')."""
    m = re.match(r"^\s*([0-9.eE+_,-]+)\s*([A-Za-z€$£]*)\s*$", str(value))
    if not m:
        raise InputError(f"cannot read the cost {value!r}: write e.g. '23780 USD'", param=param)
    from airtank.units import comma_check

    comma_check(value, param)
    try:
        v = float(m.group(1).replace("_", ""))
    except ValueError:
        raise InputError(f"cannot read the cost {value!r}: write e.g. '23780 USD'", param=param) from None
    if not (math.isfinite(v) and v >= 0):
        raise InputError(f"cost must not be negative, got {value!r}", param=param)
    return v, {"€": "EUR", "$": "USD", "£": "GBP"}.get(m.group(2), m.group(2))


# ------------------------------------------------------------------ engine helpers --
def ideal_air() -> Any:
    from airtank.gas import get_gas

    return get_gas("air", "ideal")


def component(spec: Any, param: str) -> Any:
    from airtank.flow.spec import component as parse

    return parse(spec, param)


@dataclass
class CompressorFlow:
    """A positive-displacement compressor as a flow component of the engine.

    Delivers the mass flow of its delivery curve at the current downstream (tank)
    pressure, linear between the points and constant beyond the ends, and nothing at or
    above ``p_max`` (the governor's cut-out).  No reverse flow (delivery check valve).

    Parameters
    ----------
    p : pressures of the curve [Pa abs], increasing
    q : delivered mass flow at those pressures [kg/s]
    p_max : pressure at which delivery stops [Pa abs]
    """

    p: tuple[float, ...]
    q: tuple[float, ...]
    p_max: float = math.inf
    b: float = 0.0  # the engine's regime events compare p_low with b·p_high: never crosses
    r_lam: float = 1.0

    def __post_init__(self) -> None:
        if len(self.p) != len(self.q) or not self.p:
            raise InputError("the compressor delivery curve needs pairs of (pressure, flow)", param="delivery")
        if any(b <= a for a, b in zip(self.p, self.p[1:], strict=False)):
            raise InputError("the pressures of the delivery curve must increase", param="delivery")
        if any(not (math.isfinite(x) and x > 0) for x in self.q):
            raise InputError("every flow of the delivery curve must be positive", param="delivery")

    def delivery(self, p: Any) -> Any:
        """Delivered mass flow [kg/s] at tank pressure ``p`` [Pa abs] (below cut-out)."""
        return np.interp(p, self.p, self.q)

    def qm(self, pa: float, Ta: float, pb: float, Tb: float, gas: Any = None) -> float:
        if pb >= self.p_max:
            return 0.0
        return float(np.interp(pb, self.p, self.q))

    def regime(self, p1: float, p2: float) -> str:
        return "compressor"

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "compressor", "p_Pa": list(self.p), "qm_kg_s": list(self.q)}


def iso_fill_time(comp: CompressorFlow, V: float, p1: float, p2: float, R: float, T: float) -> float:
    r"""Isothermal filling time [s] of volume V from p1 to p2 by a compressor curve.

    .. math:: t = \frac{V}{R T}\int_{p_1}^{p_2}\frac{dp}{q(p)}

    exactly, segment by segment of the piecewise-linear curve
    (∫ dp/(a + b p) = ln((a + b p₂)/(a + b p₁))/b).
    """
    knots = sorted({p1, p2, *[x for x in comp.p if p1 < x < p2]})
    total = 0.0
    for a, b in itertools.pairwise(knots):
        qa, qb = float(comp.delivery(a)), float(comp.delivery(b))
        if abs(qb - qa) <= 1e-14 * max(qa, qb):
            total += (b - a) / qa
        else:
            slope = (qb - qa) / (b - a)
            total += math.log(qb / qa) / slope
    return V / (R * T) * total


class NoFlow:
    """A closed link (no flow); lets a network hold a tank without any outlet."""

    b = 0.0
    r_lam = 1.0

    def qm(self, pa: float, Ta: float, pb: float, Tb: float, gas: Any = None) -> float:
        return 0.0

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "closed"}


@dataclass
class TankState:
    p: float
    T: float
    m: float


def run_network(tanks: list[tuple[float, float, float, str]], reservoirs: list[tuple[float, float, str]],
                links: list[tuple[int, int, Any, str]], thermal: str, T_amb: float, *,
                stop: tuple[int, float] | None = None, t_max: float, equilibrium: bool = False,
                rtol: float = 1e-9, gas: Any = None,
                max_step: float = math.inf, bound_steps: bool = True) -> tuple[Any, Any, list[TankState], float]:
    """Integrate a small network; returns (raw run, model, final tank states, end time).

    ``tanks`` are (V [m³], p0 [Pa abs], T0 [K], name); heat-transfer tanks get the
    engine's default vessel for their volume (:func:`airtank.sim.tank.vessel_for_volume`).
    ``max_step`` bounds the solver step (default: half the shortest fill time constant
    ρV/q_choked of the links): near equalisation a large trial step can overshoot into a
    negative mass, which the engine reports as an error instead of rejecting the step.
    """
    from airtank.sim.engine import Link, Model, Network, Reservoir, Stop, TankNode, run
    from airtank.sim.tank import vessel_for_volume

    g = gas if gas is not None else ideal_air()
    if max_step == math.inf and bound_steps:
        p_hi = max([t[1] for t in tanks] + [r[0] for r in reservoirs])
        taus = []
        for a, b, comp, _nm in links:
            Vs = [tanks[i][0] for i in (a, b) if i < len(tanks)]
            q = abs(comp.qm(p_hi, T_amb, 0.0, T_amb, g))
            if Vs and q > 0:
                taus.append(g.rho(p_hi, T_amb) * min(Vs) / q)
        if taus:
            max_step = 0.5 * min(taus)
    # the applications chain runs phase by phase (charge, hold, discharge) from the previous
    # phase's gas state; the wall starts at that gas temperature (the engine's default is the
    # ambient): carrying the wall's own state between phases is still to do
    from airtank.sim import thermal as _thermal

    needs_vessel = _thermal.get(thermal).needs_vessel
    nodes = [TankNode(V, p, T, vessel_for_volume(V) if needs_vessel else None, nm, Tw0=T)
             for V, p, T, nm in tanks]
    net = Network(nodes, [Reservoir(p, T, nm) for p, T, nm in reservoirs],
                  [Link(a, b, c, nm) for a, b, c, nm in links], g, thermal, None, T_amb, 5.0)
    raw = run(net, t_max, Stop(*stop) if stop is not None else None, rtol=rtol, equilibrium=equilibrium,
              max_step=max_step)
    model = Model(net)
    t_end = float(raw.t[-1])
    y = raw.y[:, -1]
    states = []
    for i in range(len(nodes)):
        p, T, _, _ = model.tank_state(y, i)
        states.append(TankState(float(p), float(T), float(y[3 * i])))
    return raw, model, states, t_end


def balances(model: Any, raw: Any) -> list[dict[str, float]]:
    """Mass and energy balance residuals of every tank over a run [kg], [J]."""
    y0, y1 = model.y0(), raw.y[:, -1]
    nt = model.nt
    g = model.net.gas
    out = []
    for i in range(nt):
        c = 3 * nt + model.NC * i
        _, T0, rho0, _ = model.tank_state(y0, i)
        _, T1, rho1, _ = model.tank_state(y1, i)
        U0 = y0[3 * i] * g.props(rho0, T0)[1]
        U1 = y1[3 * i] * g.props(rho1, T1)[1]
        Hin, Hout, Q, mi, mo = (float(y1[c + k]) for k in range(5))
        out.append({"mass_error_kg": float(y1[3 * i] - y0[3 * i] - (mi - mo)),
                    "energy_error_J": float(U1 - U0 - (Hin - Hout + Q)),
                    "m_in_kg": mi, "m_out_kg": mo, "Q_J": Q, "H_in_J": Hin, "H_out_J": Hout})
    return out


def integrate(raw: Any, f: Any) -> float:
    """∫ f(t, y) dt over a run, 4-point Gauss–Legendre on every solver step (dense output)."""
    t = raw.t
    total = 0.0
    for a, b in itertools.pairwise(t):
        h = b - a
        if h <= 0:
            continue
        ts = a + h * _GL_X
        Y = raw.sol(ts)
        total += h * sum(w * f(float(tk), Y[:, k]) for k, (w, tk) in enumerate(zip(_GL_W, ts, strict=True)))
    return float(total)


# ------------------------------------------------------------------ case files ------
def load_case(path: Any, section: str) -> dict[str, Any]:
    """Read a TOML case file and return the keyword arguments of its ``[section]`` table."""
    p = Path(path)
    try:
        text = p.read_text()
    except OSError as exc:
        raise InputError(f"cannot read the case file {str(p)!r}: {exc.strerror}", param="case") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"case file {str(p)!r} is not valid TOML: {exc}", param="case") from None
    return case_table(data, section, repr(str(p)))


_APPS = ("brake", "recovery", "caes")
#: keys of [brake], [recovery] and [caes] that are plain numbers (counts, ratios, efficiencies)
_DIMENSIONLESS = {"applications", "booster_ratio", "booster_efficiency", "cycles", "max_cycles", "equalisation",
                  "stages", "compressor_efficiency", "motor_efficiency", "expander_efficiency",
                  "generator_efficiency", "points",
                  # [caes] plant = "cavern" (issue 18)
                  "turbine_efficiency", "combustor_efficiency", "recuperator", "store_efficiency",
                  "reference_plant_efficiency"}
_UNIT_HINT = {"rate": "/min", "hours": "h", "spc": "kWh/Nm3", "price": "EUR/kWh", "p_atm": "kPa", "tank": "L",
              "volume": "L", "supply": "L", "hold": "h", "bore": "mm", "rod": "mm", "stroke": "mm",
              "dead_volume": "cm3", "flow": "L/min ANR", "ambient": "degC", "T_supply": "degC",
              "application_time": "s", "leak_time": "min", "leak_limit": "bar", "leak_flow": "L/min ANR"}


def case_kind(data: dict[str, Any]) -> str:
    """Which application a case dict runs: its ``kind``, else its one [brake|recovery|caes] table."""
    kind = data.get("kind")
    if kind is not None:
        if kind not in _APPS:
            raise InputError(f"kind {kind!r} is not an application: use {', '.join(_APPS)}", param="kind")
        return str(kind)
    found = [k for k in _APPS if isinstance(data.get(k), dict)]
    if len(found) != 1:
        raise InputError("an application case needs exactly one table [brake], [recovery] or [caes] "
                         f"(found: {', '.join(found) or 'none'})", param="kind")
    return found[0]


def case_table(data: dict[str, Any], section: str, where: str = "the case") -> dict[str, Any]:
    """The keyword arguments of ``[section]`` plus the top-level ``title`` and ``[reference]``."""
    if data.get("kind", section) != section:
        raise InputError(f"{where} has kind = {data['kind']!r}, not {section!r}", param="kind")
    if section not in data:
        raise InputError(f"{where} has no [{section}] table (it has: {', '.join(data) or 'nothing'})",
                         param=section)
    tab = data[section]
    if not isinstance(tab, dict):
        raise InputError(f"[{section}] in {where} must be a table", param=section)
    extra = [k for k in data if k not in (section, "kind", "title", "reference", "notes")]
    if extra:
        raise InputError(f"{where}: unknown top-level key(s) {', '.join(extra)}: put the parameters "
                         f"under [{section}] (top level: kind, title, [reference], notes)", param=extra[0])
    for k, v in tab.items():  # a case file is user text: quantities carry their unit (DESIGN.md)
        if isinstance(v, int | float) and not isinstance(v, bool) and k not in _DIMENSIONLESS:
            raise InputError(f"{section}.{k} = {v!r} in {where} has no unit: write it as a string with its "
                             f"unit, e.g. {k} = \"{v:g} {_UNIT_HINT.get(k, '...')}\"", param=k)
    out = dict(tab)
    if "title" in data:
        out.setdefault("title", data["title"])
    if "reference" in data:
        if not isinstance(data["reference"], dict):
            raise InputError("[reference] must be a table of the published figures", param="reference")
        out.setdefault("reference", data["reference"])
    return out


def check_keys(kwargs: dict[str, Any], allowed: set[str], where: str, param: str | None = None) -> None:
    """Refuse unknown keys; ``param`` names the table (default: the first unknown key)."""
    bad = sorted(set(kwargs) - allowed)
    if bad:
        raise InputError(f"unknown key(s) {', '.join(bad)} in {where}: use {', '.join(sorted(allowed))}",
                         param=param or bad[0])


# ------------------------------------------------------------------ output ----------
def write_csv(path: Any, columns: dict[str, list[Any]]) -> None:
    """Write equal-length columns as CSV (units in the header names)."""
    import csv

    names = list(columns)
    n = len(columns[names[0]]) if names else 0
    if any(len(columns[k]) != n for k in names):  # pragma: no cover - internal misuse
        raise ValueError("columns of different lengths")
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for i in range(n):
            w.writerow(["" if columns[k][i] is None else
                        (f"{columns[k][i]:.10g}" if isinstance(columns[k][i], float) else columns[k][i])
                        for k in names])


def write_plot(fig: Any, path: Any) -> None:
    """Write a plotly figure as a self-contained-ish HTML file (plotly.js from the CDN)."""
    p = Path(path)
    if p.suffix.lower() not in (".html", ".htm"):
        raise InputError(f"plot file {str(p)!r} must end in .html", param="plot")
    fig.write_html(str(p), include_plotlyjs="cdn")
