"""Public workflows of the engine: ``discharge``, ``charge``, ``charge_discharge``,
``tank_to_tank`` and ``flow_rate``.  They take the CLI's parameters by the same names, as SI
floats (Pa absolute, K, m³) or strings with units (``"7 bar(g)"``, ``"20 degC"``,
``"50 L"``), and return a :class:`~airtank.sim.result.TankResult` whose ``to_dict()`` is
what ``airtank ... --json`` prints.

>>> r = discharge(p0="10 bar(a)", until="2 bar(a)", back="1 bar(a)", outlet="C=1 dm3/(s*bar), b=0.5",
...               volume="50 L", thermal="isothermal", gas="ideal")
>>> round(r.time_s, 3)            # = closed form discharge_time(...) = 80.701 s
80.701
>>> [ph["regime"] for ph in r.phases]      # choked until p_out/p = b, i.e. p = 2 bar(a)
['choked']
"""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np

from .. import params
from ..constants import KAPPA_AIR, R_AIR, T_AMB_DEFAULT
from ..errors import InputError
from ..flow.spec import component as parse_component
from ..gas import get_gas
from ..units import quantity
from . import thermal as _thermal_models
from .engine import Link, Model, Network, Reservoir, Stop, TankNode, run
from .result import TankResult
from .tank import Vessel, parse_vessel, vessel_for_volume

__all__ = ["charge", "charge_discharge", "discharge", "flow_rate", "tank_to_tank"]

def _thermal(thermal: str | None, assumptions: list[str]) -> str:
    return _thermal_models.resolve(thermal, context="engine", assumptions=assumptions)


def _tank_geometry(volume: Any, vessel: Any, thermal: str, assumptions: list[str],
                   pv: str = "volume", pg: str = "vessel") -> tuple[float, Vessel | None]:
    ov, og = pv.replace("_", "-"), pg.replace("_", "-")
    if volume is not None and vessel is not None:
        raise InputError(f"give either --{ov} or --{og}, not both", param=pv)
    if volume is None and vessel is None:
        raise InputError(f"the tank needs a size: --{ov} (e.g. '50 L') or --{og} ('D=0.3 m, L=0.7 m, wall=5 mm')",
                         param=pv)
    if vessel is not None:
        ves = parse_vessel(vessel, pg)
        assumptions.extend(ves.assumed)
        return ves.V, ves
    V = quantity(volume, "m^3", pv, what="tank volume", positive=True)
    if _thermal_models.get(thermal).needs_vessel:
        ves = vessel_for_volume(V)
        assumptions.extend(ves.assumed)
        return V, ves
    return V, None


def _pressures_ok(gas: Any, ps: dict[str, float], temps: list[float]) -> None:
    for name, p in ps.items():
        for T in temps:
            gas.check(p, T, name)


def _path(p_hi: float, p_lo: float, T_start: float, thermal: str, n: float | None,
          kappa: float = KAPPA_AIR) -> list[tuple[float, float]]:
    """(p, T) points a tank may pass through while its pressure goes from p_hi to p_lo:
    the adiabat (the coldest path) unless isothermal; used for the gas-model choice."""
    import numpy as np

    ps = np.geomspace(p_hi, p_lo, 12)
    if thermal == "isothermal":
        return [(float(p), T_start) for p in ps]
    e = ((n - 1.0) / n) if (thermal == "polytropic" and n) else (kappa - 1.0) / kappa
    return [(float(p), T_start * (float(p) / p_hi) ** e) for p in ps]


def _select_gas(gas: Any, fluid: Any, p_named: Any, T_all: list[float], assumptions: list[str],
                path: list[tuple[float, float]] | None = None) -> Any:
    if isinstance(p_named, dict):
        names = list(p_named)
        p_all = [p_named[k] for k in names]
    else:
        p_all = list(p_named)
        names = [None] * len(p_all)
    if hasattr(gas, "props"):
        return gas
    g = params.parse("gas", gas)
    f = params.parse("fluid", fluid, assumptions=assumptions)
    from ..gas.base import range_check
    from ..gas.select import check_gas_phase, choose_model_path

    pts = [(p, T) for p in p_all for T in T_all] + list(path or [])
    for p, name in zip(p_all, names, strict=True):
        for T in T_all:
            range_check(p, T, name, "ideal" if g == "ideal" else "real")
            check_gas_phase(f, p, T, name)
    if g == "auto":
        m, worst = choose_model_path(f, pts)
        pmax = max(p_all)
        word = "above" if m == "real" else "below"
        assumptions.append(f"gas={'auto' if gas is not None else 'not given, auto'}: chose {m} (ideal-gas density "
                           f"error up to {100 * worst:.2g} % over the run's pressures and temperatures, {word} 0.5 %; "
                           f"p up to {pmax / 1e5:.4g} bar(a))")
        if m == "real":
            # the fitted EOS where it holds CoolProp to 1e-4 over the run's states (no CoolProp
            # import), else CoolProp; a run that leaves the fit's range is redone with CoolProp
            from ..gas.select import backend_name, real_backend

            g_ = real_backend(f, points=pts)
            assumptions.append(f"real gas: {backend_name(g_)}")
            return g_
        g = m
    return get_gas(f, g)


class _LeftFitRange(Exception):
    """A run on the fitted EOS reached a state outside its range (redone on a backend that
    covers the run's states).  Carries where, the run's assumptions so far (the gas choice
    is kept in the rerun's) and the (p [Pa], T [K]) states of the run."""

    def __init__(self, where: str, assumptions: list[str] | None = None,
                 states: list[tuple[float, float]] | None = None) -> None:
        super().__init__(where)
        self.where = where
        self.assumptions = list(assumptions or [])
        self.states = list(states or [])


def _fit_range_fallback(fn: Any) -> Any:
    """Redo a workflow when its run on the fitted EOS left the fit's range: on the narrowest
    fitted range that holds every state of the run (the states of the first run are the
    fit's extrapolation, so the rerun checks them again), else on CoolProp HEOS.  The
    first run's gas choice (``gas=auto: chose real …``) is kept in the assumptions."""
    import functools
    import inspect

    sig = inspect.signature(fn)

    @functools.wraps(fn)
    def wrapper(*args: Any, **kw: Any) -> Any:
        from ..gas.select import backend_name, real_backend

        bound = sig.bind(*args, **kw)
        bound.apply_defaults()
        notes: list[str] = []
        tried: set[str] = set()
        for _attempt in range(4):
            try:
                res = fn(*bound.args, **bound.kwargs)
            except _LeftFitRange as exc:
                fluid = params.parse("fluid", bound.arguments.get("fluid"))
                choice = [a for a in exc.assumptions if a.startswith("gas=")]
                notes = notes or choice
                tried.add(str(getattr(bound.arguments.get("gas"), "backend", "")))
                ref = real_backend(fluid, points=exc.states) if exc.states else None
                if ref is None or str(getattr(ref, "backend", "")) in tried or not hasattr(ref, "in_range"):
                    ref = get_gas(fluid, "real")  # CoolProp HEOS
                bound.arguments["gas"] = ref
                notes.append(f"real gas: the run left the fitted EOS's range ({exc.where}): redone with "
                             f"{backend_name(ref)}")
                continue
            if notes:
                at = next((i for i, a in enumerate(res.assumptions) if a.startswith("real gas")),
                          len(res.assumptions))
                res.assumptions[at:at] = [a for a in notes if a not in res.assumptions]
            return res
        raise AssertionError("unreachable: CoolProp has no fitted range")  # pragma: no cover

    return wrapper


def _temps(T0: Any, ambient: Any, assumptions: list[str]) -> tuple[float, float]:
    if T0 is None and ambient is None:
        assumptions.append("T0 and ambient not given: 293.15 K (20 °C)")
        return T_AMB_DEFAULT, T_AMB_DEFAULT
    if ambient is None:
        t0 = params.parse("T0", T0)
        assumptions.append("ambient not given: equal to T0")
        return t0, t0
    amb = params.parse("ambient", ambient)
    if T0 is None:
        assumptions.append("T0 not given: equal to ambient")
        return amb, amb
    return params.parse("T0", T0), amb


def _wall(wall: Any, thermal: str, assumptions: list[str]) -> str:
    """The wall model of the run (params ``wall``: auto | lumped | 1d; heat-transfer only)."""
    if not _thermal_models.get(thermal).has_wall:
        if wall is not None and params.parse("wall", wall) != "auto":
            raise InputError(f"wall is only used by a thermal model with a wall (heat-transfer), not {thermal}",
                             param="wall")
        return "auto"
    return str(params.parse("wall", wall))


def _sensed(sensor_tau: Any, sensor_d: Any, res: TankResult) -> TankResult:
    """Add the reading of a gas-temperature sensor to a result (``sensor_tau`` [s] or a
    thermocouple bead ``sensor_d`` [m], :func:`airtank.thermo.heat.bead_time_constant`)."""
    if sensor_tau is None and sensor_d is None:
        return res
    if sensor_tau is not None and sensor_d is not None:
        raise InputError("give the sensor as sensor_tau (time constant) or sensor_d (bead diameter), not both",
                         param="sensor_tau")
    from ..thermo.heat import bead_time_constant, sensor_response

    T = res.T
    if sensor_tau is not None:
        tau = float(params.parse("sensor_tau", sensor_tau))
        taus = np.full_like(T, tau)
        res.sensor = {"model": "first-order", "tau_s": tau}
        res.assumptions.append(f"sensor: first-order lag of the gas temperature, tau = {tau:.4g} s (T_sensed)")
    else:
        d = float(params.parse("sensor_d", sensor_d))
        taus = bead_time_constant(d, T, res.gas["fluid"])
        res.sensor = {"model": "thermocouple bead", "bead_d_m": d, "tau_s_min": float(taus.min()),
                      "tau_s_max": float(taus.max())}
        res.assumptions.append(
            f"sensor: thermocouple bead d = {d * 1e3:.4g} mm, lumped sphere (type K, 8700 kg/m3, 450 J/(kg K)) "
            f"in still gas (Nu = 2, the slowest case): tau = {taus.min():.3g}-{taus.max():.3g} s (T_sensed)")
    res.T_sensed = np.array([sensor_response(res.t, T[i], taus[i]) for i in range(T.shape[0])])
    return res


def _wall0(T_wall0: Any, thermal: str, tamb: float, assumptions: list[str]) -> float | None:
    """Initial wall temperature [K] of a model with a wall (default: the ambient)."""
    if not _thermal_models.get(thermal).has_wall:
        if T_wall0 is not None:
            raise InputError(f"T_wall0 is only used by a thermal model with a wall (heat-transfer), not {thermal}",
                             param="T_wall0")
        return None
    if T_wall0 is None:
        assumptions.append(f"T_wall0 not given: equal to ambient, {tamb:.6g} K")
        return tamb
    return float(params.parse("T_wall0", T_wall0))


def _shared(h_out: Any, rtol: Any, points: Any) -> tuple[float, float, int]:
    """The run's h_out [W/(m² K)], rtol and output points, by the parameter table."""
    return params.parse("h_out", h_out), params.parse("rtol", rtol), params.parse("points", points)


def _n(n: Any, thermal: str) -> float | None:
    if not _thermal_models.get(thermal).needs_n:
        if n is not None:
            users = ", ".join(m for m in _thermal_models.names() if _thermal_models.get(m).needs_n)
            raise InputError(f"--n is only used with --thermal {users} (got thermal={thermal})", param="n")
        return None
    if n is None:
        raise InputError(f"thermal model '{thermal}' needs the polytropic index: add e.g. --n 1.3", param="n")
    return _thermal_models.check_n(n)


#: at most this many interior temperature extrema are located per tank and run
_MAX_EXTREMA = 64


def _temperature_extrema(raw: Any, model: Model, ts: np.ndarray) -> np.ndarray:
    """Times of the interior extrema of each tank's gas temperature, located on the
    solver's dense output (bounded Brent between the neighbours of a sampled extremum), so
    that the reported T_min/T_max are the run's, not the nearest sample's."""
    from ._ode import minimize_bounded  # SciPy's bounded Brent without importing SciPy (issue 13)

    if model.tm.fixed_T and not model.tm.needs_n:
        return np.empty(0)
    out: list[float] = []
    Y = raw.sol(ts)
    T_of = getattr(raw, "T_of", None)  # a compiled run's T(t) (airtank.sim._compiled)
    for i in range(model.nt):
        T = T_of(ts, i) if T_of else np.array([model.tank_state(Y[:, k], i)[1] for k in range(ts.size)])
        d1, d2 = T[1:-1] - T[:-2], T[2:] - T[1:-1]
        floor = 1e-10 * np.abs(T[1:-1])
        turn = np.flatnonzero((d1 * d2 < 0.0) & (np.abs(d1) > floor) & (np.abs(d2) > floor)) + 1
        # the sampled global minimum and maximum first (they decide T_min/T_max), then the
        # earliest other turns up to the cap: integrator noise on a long run near equilibrium
        # can give many tiny turns, and the cap must not drop the extremum that matters
        glob = [k for k in (int(np.argmin(T)), int(np.argmax(T))) if k in set(turn.tolist())]
        ks = list(dict.fromkeys([*glob, *turn.tolist()]))[:max(_MAX_EXTREMA, len(glob))]
        for k in ks:
            sign = 1.0 if T[k] < T[k - 1] else -1.0  # a minimum, else a maximum
            a, b = float(ts[k - 1]), float(ts[k + 1])

            def f(t: float, i: int = i, sign: float = sign) -> float:
                return sign * (T_of(t, i) if T_of else model.tank_state(raw.sol(t), i)[1])

            out.append(minimize_bounded(f, (a, b), xatol=1e-10 * (b - a) + 1e-300))
    return np.asarray(out)


def _sample(raw: Any, model: Model, t_end: float, points: int) -> dict[str, np.ndarray]:
    ts = np.union1d(raw.t[raw.t <= t_end], np.linspace(0.0, t_end, points))
    ev_times = [te for te in raw.t_events if len(te)]
    if ev_times:
        ts = np.union1d(ts, np.concatenate(ev_times)[np.concatenate(ev_times) <= t_end])
    ts = np.union1d(ts, _temperature_extrema(raw, model, ts))
    if getattr(raw, "sample", None) is not None:  # a compiled run samples itself (sim._compiled)
        smp: dict[str, np.ndarray] = raw.sample(ts)
        smp.setdefault("Tw_outer", smp["Tw"])  # it runs the lumped wall only: one wall temperature
        return smp
    nt = model.nt
    P = np.zeros((nt, ts.size))
    T = np.zeros_like(P)
    Tw = np.zeros_like(P)
    Two = np.zeros_like(P)
    M = np.zeros_like(P)
    Qin = np.zeros_like(P)
    Qout = np.zeros_like(P)
    Y = raw.sol(ts)
    links = model.net.links
    ht = model.tm.has_wall
    for k in range(ts.size):
        y = Y[:, k]
        st = model.states(y)
        for i in range(nt):
            p, Ti, _, twi = st[i]
            P[i, k], T[i, k], M[i, k] = p, Ti, y[3 * i]
            Tw[i, k] = twi if ht else Ti
            Two[i, k] = y[model.wall_index(i)[-1]] if ht else Ti
        for lk, q in zip(links, model.link_flows(float(ts[k]), y, st), strict=True):
            src, dst = (lk.a, lk.b) if q > 0 else (lk.b, lk.a)
            if src < nt:
                Qout[src, k] += abs(q)
            if dst < nt:
                Qin[dst, k] += abs(q)
    return {"t": ts, "p": P, "T": T, "Tw": Tw, "Tw_outer": Two, "m": M, "qin": Qin, "qout": Qout, "Y": Y}


def _phases(raw: Any, model: Model, port_links: dict[str, int], t_end: float) -> tuple[list[dict[str, Any]], list[dict[str, Any]]]:
    """Phases (choked / subsonic) and switch events per port, from the solver's events."""
    evs = model.regime_events()
    phases: list[dict[str, Any]] = []
    events: list[dict[str, Any]] = []
    for port, li in port_links.items():
        times = [0.0, t_end]
        for k, ev in enumerate(evs):
            if ev.link == li and k < len(raw.t_events):
                times += [float(x) for x in raw.t_events[k] if 0 < x < t_end]
        times = sorted(set(times))
        lk = model.net.links[li]
        segs: list[tuple[str, float, float]] = []
        for a, b in itertools.pairwise(times):
            tm = 0.5 * (a + b)
            y = raw.sol(tm)
            pa, _ = model.node_pT(y, lk.a)
            pb, _ = model.node_pT(y, lk.b)
            hi, lo = max(pa, pb), min(pa, pb)
            reg = lk.component.regime(hi, lo)
            if reg != "none" and model.link_flows(tm, y)[li] == 0.0:
                reg = "none"
            if segs and segs[-1][0] == reg:
                segs[-1] = (reg, segs[-1][1], b)
            else:
                if segs:
                    events.append({"t_s": a, "port": port, "from": segs[-1][0], "to": reg})
                segs.append((reg, a, b))
        merged: list[list[Any]] = []
        for reg, a, b in segs:
            r2 = "subsonic" if reg == "laminar" else reg
            if r2 == "none":
                r2 = "no-flow"
            if merged and merged[-1][0] == r2:
                merged[-1][2] = b
            else:
                merged.append([r2, a, b])
        for r2, a, b in merged:
            phases.append({"port": port, "regime": r2, "t_start_s": a, "t_end_s": b})
    return phases, events


def _energy(raw: Any, model: Model, y_end: np.ndarray) -> list[dict[str, float]]:
    out = []
    g = model.net.gas
    nt = model.nt
    y0 = model.y0()
    for i in range(nt):
        c = 3 * nt + Model.NC * i
        tk = model.net.tanks[i]
        _p0, T0, rho0, _ = model.tank_state(y0, i)
        _p1, T1, rho1, _Tw1 = model.tank_state(y_end, i)
        U0 = y0[3 * i] * g.props(rho0, T0)[1]
        U1 = y_end[3 * i] * g.props(rho1, T1)[1]
        Hin, Hout, Q, min_, mout, Win, Wout = (float(y_end[c + k]) for k in range(7))
        err = U1 - U0 - (Hin - Hout + Q)
        out.append({
            "Q_J": Q, "H_in_J": Hin, "H_out_J": Hout, "m_in_kg": min_, "m_out_kg": mout,
            "flow_work_in_J": Win, "flow_work_out_J": Wout,
            "U_start_J": U0, "U_end_J": U1, "energy_balance_error_J": err,
            "mass_balance_error_kg": float(y_end[3 * i] - y0[3 * i] - (min_ - mout)),
            "V_m3": tk.V,
        })
    return out


def _finish(scenario: str, net: Network, raw: Any, t_end: float, reached: bool,
            port_links: dict[str, int], assumptions: list[str], inputs: dict[str, Any],
            points: int, extra: dict[str, Any] | None = None) -> TankResult:
    from ..gas.select import backend_name

    net = raw.net  # the wall model the run chose (engine.run, wall = "auto")
    model = Model(net)
    s = _sample(raw, model, t_end, points)
    in_range = getattr(net.gas, "in_range", None)
    if in_range is not None:  # the fitted EOS: every state of the run must lie in its range
        states = [(float(s["p"][i, j]), float(s["T"][i, j])) for i in range(model.nt) for j in range(s["t"].size)]
        for j, (p_, T_) in enumerate(states):
            if not in_range(p_, T_):
                t_ = s["t"][j % s["t"].size]
                raise _LeftFitRange(f"{p_ / 1e5:.4g} bar(a), {T_:.4g} K at t = {t_:.4g} s", assumptions, states)
    from ..errors import ModelRangeError
    from ..gas.select import COLD_CHECK_K, check_gas_phase

    for i in range(model.nt):
        for k in np.nonzero(s["T"][i] < COLD_CHECK_K)[0]:
            try:
                check_gas_phase(net.gas.fluid, float(s["p"][i, k]), float(s["T"][i, k]), None,
                                when=f"(tank '{net.tanks[i].name}' at t = {s['t'][k]:.4g} s) ")
            except ModelRangeError as exc:
                raise ModelRangeError(f"{exc.message}; the expansion cools the gas to its dew point: use the "
                                      "heat-transfer model, a higher T0 or a higher until") from None
    phases, events = _phases(raw, model, port_links, t_end)
    y_end = raw.sol(t_end)
    energy = _energy(raw, model, y_end)
    res = TankResult(
        scenario=scenario, t=s["t"], p=s["p"], T=s["T"], Tw=s["Tw"], m=s["m"], qm_in=s["qin"],
        qm_out=s["qout"], time_s=t_end, reached=reached, phases=phases, events=events,
        energy=energy, gas={"model": net.gas.name, "fluid": net.gas.fluid, "backend": backend_name(net.gas)},
        thermal=net.thermal, assumptions=assumptions, inputs=inputs,
        tank_names=[t.name for t in net.tanks], extra=extra or {}, Tw_outer=s["Tw_outer"],
        wall=_wall_info(raw, model, assumptions),
    )
    res._check_finite()
    return res


def _wall_info(raw: Any, model: Model, assumptions: list[str]) -> dict[str, Any] | None:
    """The wall model the run used, for the result and its assumptions (None: no wall)."""
    from .tank import WALL_DT_LIMIT_K

    if not model.tm.has_wall:
        return None
    assumptions.append(
        "inner heat transfer: free convection Churchill-Chu (vertical surface over the vessel's vertical extent) "
        "blended with the inlet jets' forced convection as Nu^3 = Nu_F^3 + Nu_N^3; jet: momentum flux J of the "
        "expanded jet, Re_J = sqrt(J rho)/mu, Nu_D = 0.023 Re_J^0.8 Pr^(1/3) (jet-stirred tank); dilute-gas "
        "transport properties")
    dT = float(raw.wall_dT)
    if model.nw > 1:
        why = (f"the lumped wall's conduction drop q t/k = Bi (T_w - T) reached {dT:.3g} K > "
               f"{WALL_DT_LIMIT_K:g} K" if math.isfinite(dT) else "wall = 1d")
        assumptions.append(f"wall: 1-D radial conduction, {model.nw} nodes from the inner to the outer surface "
                           f"({why})")
    else:
        assumptions.append(f"wall: lumped, one temperature (conduction drop across the wall q t/k = Bi (T_w - T) "
                           f"at most {dT:.3g} K; the 1-D wall above {WALL_DT_LIMIT_K:g} K)")
    return {"model": "1d" if model.nw > 1 else "lumped", "nodes": model.nw,
            "conduction_drop_lumped_K": dT if math.isfinite(dT) else None}


def _tau(gas: Any, V: float, p: float, T: float, comp: Any) -> float:
    """Mass / choked flow: a time scale of the run [s]."""
    q = comp.qm(p, T, 0.0, T, gas)
    return gas.rho(p, T) * V / max(q, 1e-30)


def _p(table: str, value: Any, patm: float, param: str | None = None) -> float:
    """A pressure [Pa abs] by the parameter table's rule for ``table`` (gauge or absolute
    marker, finite, positive), carrying ``param`` in its errors."""
    entry = params.get(table)
    if value is None:
        raise InputError(f"{param or table} is required: the {entry.what}, e.g. '{entry.example}'",
                         param=param or table)
    return float(params.parse(table, value, p_atm=patm, param=param))


def _common(p_atm: Any) -> float:
    return float(params.parse("p_atm", p_atm))


@_fit_range_fallback
def discharge(p0: Any, until: Any = None, back: Any = None, outlet: Any = None, volume: Any = None,
              vessel: Any = None, thermal: str | None = None, n: Any = None, T0: Any = None,
              ambient: Any = None, gas: Any = "auto", fluid: Any = "air", *, t_max: Any = None,
              h_out: Any = 5.0, T_wall0: Any = None, wall: Any = None, sensor_tau: Any = None,
              sensor_d: Any = None, p_atm: Any = None, rtol: Any = 1e-10, points: Any = 250) -> TankResult:
    """Discharge a tank through an outlet component to a back pressure.

    Parameters
    ----------
    p0 : initial tank pressure [Pa abs] or text (``"10 bar(g)"``)
    until : stop pressure [Pa abs] (back < until < p0); None runs to ``t_max`` or equilibrium
    back : back pressure [Pa abs] (default: the atmosphere, 101325 Pa)
    outlet : component SPEC (``"C=1.2 dm3/(s*bar), b=0.45"``, ``"d=3 mm, cd=0.8"``) or object
    volume : tank volume [m³] or text (``"50 L"``); or ``vessel``: geometry SPEC or Vessel
    thermal : a model of the registry :mod:`airtank.sim.thermal`: isothermal | adiabatic |
        polytropic | polytropic-review | heat-transfer (default heat-transfer)
    n : polytropic index [-], [1, 2] (the models that need it: polytropic, polytropic-review)
    T0, ambient : initial gas and ambient temperature [K] or text (default 293.15 K)
    gas : auto | ideal | real;  fluid : air | nitrogen
    t_max : longest simulated time [s] (default: 1000 time constants)
    h_out : outer heat-transfer coefficient [W/(m² K)] (heat-transfer only)
    T_wall0 : initial wall temperature [K] or text (heat-transfer only; default: the ambient)
    wall : wall model (heat-transfer only): ``"auto"`` (default: the lumped wall unless the
        conduction drop across it, Bi·|T_w − T| with the run's mean heat flux, exceeds 1 K;
        then the run is repeated with the 1-D wall), ``"lumped"`` or ``"1d"``
        (:data:`airtank.sim.tank.WALL_NODES` nodes through the thickness; ``Tw`` is the inner
        surface, ``Tw_outer`` the outer one)
    sensor_tau, sensor_d : a gas-temperature sensor: a first-order lag of time constant
        ``sensor_tau`` [s], or a thermocouple bead of diameter ``sensor_d`` [m] whose τ follows
        (:func:`airtank.thermo.heat.bead_time_constant`); the result's ``T_sensed``
    """
    assumptions: list[str] = []
    patm = _common(p_atm)
    h_out, rtol, points = _shared(h_out, rtol, points)
    thermal_ = _thermal(thermal, assumptions)
    nn = _n(n, thermal_)
    P0 = _p("p0", p0, patm)
    if back is None:
        pb = patm
        assumptions.append(f"back pressure not given: the atmosphere, {patm:g} Pa")
    else:
        pb = _p("back", back, patm)
    if not pb < P0:
        raise InputError(f"back pressure {pb / 1e5:.6g} bar(a) is not below the tank pressure p0 "
                         f"{P0 / 1e5:.6g} bar(a): nothing would flow out", param="back")
    pu = None if until is None else _p("until", until, patm)
    if pu is not None and not (pb < pu < P0):
        raise InputError(f"until {pu / 1e5:.6g} bar(a) is not between the back pressure {pb / 1e5:.6g} "
                         f"and p0 {P0 / 1e5:.6g} bar(a): the discharge never reaches it", param="until")
    if outlet is None:
        raise InputError("the discharge needs an outlet component: e.g. --outlet 'C=1.2 dm3/(s*bar), b=0.45'",
                         param="outlet")
    comp = parse_component(outlet, "outlet")
    V, ves = _tank_geometry(volume, vessel, thermal_, assumptions)
    t0, tamb = _temps(T0, ambient, assumptions)
    g = _select_gas(gas, fluid, {"p0": P0, "back": pb, **({"until": pu} if pu else {})}, [t0, tamb], assumptions,
                    path=_path(P0, pu or pb, t0, thermal_, nn))
    _note_component(comp, assumptions, "outlet")
    tw0 = _wall0(T_wall0, thermal_, tamb, assumptions)
    net = Network([TankNode(V, P0, t0, ves, "tank", tw0)], [Reservoir(pb, tamb, "back")],
                  [Link(0, 1, comp, "outlet")], g, thermal_, nn, tamb, h_out, _wall(wall, thermal_, assumptions))
    tm = _tmax(t_max, g, V, P0, t0, comp)
    raw, reached, t_end = _run_until(net, tm, pu, rtol, _tau(g, V, P0, t0, comp), t_max is not None)
    inputs = {"p0_Pa": P0, "until_Pa": pu, "back_Pa": pb, "V_m3": V, "T0_K": t0, "ambient_K": tamb,
              "outlet": comp.to_dict(), "n": nn, "vessel": ves.to_dict() if ves else None, "T_wall0_K": tw0}
    return _sensed(sensor_tau, sensor_d, _finish("discharge", net, raw, t_end, reached, {"outlet": 0}, assumptions,
                                                 inputs, points))


def _never_opens(net: Network) -> None:
    """Refuse a run whose every link is shut from the start by a cracking pressure above the
    pressure difference across it (a check valve that never opens): it would run to t_max."""
    model = Model(net)
    y0 = model.y0()
    if any(q != 0.0 for q in model.link_flows(0.0, y0)):
        return
    for lk in net.links:
        dpc = float(getattr(lk.component, "dp_crack", 0.0) or 0.0)
        if dpc > 0.0:
            pa, _ = model.node_pT(y0, lk.a)
            pb, _ = model.node_pT(y0, lk.b)
            port = "component" if lk.name == "transfer" else lk.name
            raise InputError(f"the {port}'s cracking pressure dpc = {dpc / 1e5:.6g} bar is above the pressure "
                             f"difference across it, {abs(pa - pb) / 1e5:.6g} bar: it never opens; lower dpc or "
                             "raise the pressure difference", param=port)


def _run_until(net: Network, t_max: float, pu: float | None, rtol: float, tau: float,
               t_max_given: bool = False) -> tuple[Any, bool, float]:
    """Run to the stop pressure ``pu`` or, without one, to mechanical equilibrium or
    ``t_max``; returns (raw run, reached, end time [s]).  A stop pressure not reached within
    a ``t_max`` the user gave is a result (``reached = False``); within the default t_max
    (1000 time constants) it is an error."""
    _never_opens(net)
    raw = run(net, t_max, Stop(0, pu) if pu is not None else None, rtol=rtol,
              equilibrium="pressure" if pu is None else False, tau=tau)
    reached = bool(pu is not None and raw.stopped)
    if pu is not None and not reached and not t_max_given:
        raise InputError(f"the tank did not reach until = {pu / 1e5:.6g} bar(a) within t_max = {t_max:g} s",
                         param="until")
    return raw, reached, float(raw.t[-1])


def _tmax(t_max: Any, g: Any, V: float, p: float, T: float, comp: Any) -> float:
    if t_max is not None:
        return float(params.parse("t_max", t_max))
    return 1000.0 * _tau(g, V, p, T, comp) + 1.0


def _note_component(comp: Any, assumptions: list[str], port: str) -> None:
    note = getattr(comp, "note", "")
    if note:
        assumptions.append(f"{port}: {note}")
    for el in getattr(comp, "elements", []):
        _note_component(el, assumptions, port)


@_fit_range_fallback
def charge(p0: Any, until: Any = None, supply: Any = None, T_supply: Any = None, inlet: Any = None,
           volume: Any = None, vessel: Any = None, thermal: str | None = None, n: Any = None,
           T0: Any = None, ambient: Any = None, gas: Any = "auto", fluid: Any = "air", *,
           t_max: Any = None, h_out: Any = 5.0, T_wall0: Any = None, wall: Any = None, sensor_tau: Any = None,
              sensor_d: Any = None, p_atm: Any = None, rtol: Any = 1e-10,
           points: Any = 250) -> TankResult:
    """Charge a tank from a supply at fixed pressure and temperature through an inlet.

    Parameters as :func:`discharge`, plus ``supply`` [Pa abs] (p0 < until < supply),
    ``T_supply`` [K] (default ambient) and ``inlet`` (component SPEC).
    """
    assumptions: list[str] = []
    patm = _common(p_atm)
    h_out, rtol, points = _shared(h_out, rtol, points)
    thermal_ = _thermal(thermal, assumptions)
    nn = _n(n, thermal_)
    P0 = _p("p0", p0, patm)
    if supply is None:
        raise InputError("the charge needs a supply pressure: e.g. --supply '8 bar(g)'", param="supply")
    ps = _p("supply", supply, patm)
    if not ps > P0:
        raise InputError(f"supply pressure {ps / 1e5:.6g} bar(a) is not above the tank pressure p0 "
                         f"{P0 / 1e5:.6g} bar(a): nothing would flow in", param="supply")
    pu = None if until is None else _p("until", until, patm)
    if pu is not None and not (P0 < pu < ps):
        raise InputError(f"until {pu / 1e5:.6g} bar(a) is not between p0 {P0 / 1e5:.6g} and the supply "
                         f"{ps / 1e5:.6g} bar(a): the charge never reaches it", param="until")
    if inlet is None:
        raise InputError("the charge needs an inlet component: e.g. --inlet 'C=1.2 dm3/(s*bar), b=0.45'",
                         param="inlet")
    comp = parse_component(inlet, "inlet")
    V, ves = _tank_geometry(volume, vessel, thermal_, assumptions)
    t0, tamb = _temps(T0, ambient, assumptions)
    if T_supply is None:
        ts = tamb
        assumptions.append("T_supply not given: equal to ambient")
    else:
        ts = params.parse("T_supply", T_supply)
    g = _select_gas(gas, fluid, {"p0": P0, "supply": ps, **({"until": pu} if pu else {})}, [t0, tamb, ts], assumptions)
    _note_component(comp, assumptions, "inlet")
    tw0 = _wall0(T_wall0, thermal_, tamb, assumptions)
    net = Network([TankNode(V, P0, t0, ves, "tank", tw0)], [Reservoir(ps, ts, "supply")],
                  [Link(1, 0, comp, "inlet")], g, thermal_, nn, tamb, h_out, _wall(wall, thermal_, assumptions))
    tm = _tmax(t_max, g, V, ps, ts, comp)
    raw, reached, t_end = _run_until(net, tm, pu, rtol, _tau(g, V, ps, ts, comp), t_max is not None)
    inputs = {"p0_Pa": P0, "until_Pa": pu, "supply_Pa": ps, "T_supply_K": ts, "V_m3": V, "T0_K": t0,
              "ambient_K": tamb, "inlet": comp.to_dict(), "n": nn, "vessel": ves.to_dict() if ves else None, "T_wall0_K": tw0}
    return _sensed(sensor_tau, sensor_d, _finish("charge", net, raw, t_end, reached, {"inlet": 0}, assumptions,
                                                 inputs, points))


@_fit_range_fallback
def charge_discharge(p0: Any, supply: Any = None, back: Any = None, inlet: Any = None, outlet: Any = None,
                     volume: Any = None, vessel: Any = None, until: Any = None, duration: Any = None,
                     T_supply: Any = None, thermal: str | None = None, n: Any = None, T0: Any = None,
                     ambient: Any = None, gas: Any = "auto", fluid: Any = "air", *, h_out: Any = 5.0,
                     T_wall0: Any = None, wall: Any = None, sensor_tau: Any = None,
              sensor_d: Any = None, p_atm: Any = None, rtol: Any = 1e-10, points: Any = 250) -> TankResult:
    """Charge and discharge at once: supply → inlet → tank → outlet → back pressure.

    Runs until ``until`` (a pressure between p0 and the steady state), for ``duration``, or
    to the steady state.  The isothermal steady-state pressure, where inflow equals outflow,
    is reported as ``steady_state`` {p_Pa, qm_kg_s}.
    """
    assumptions: list[str] = []
    patm = _common(p_atm)
    h_out, rtol, points = _shared(h_out, rtol, points)
    thermal_ = _thermal(thermal, assumptions)
    nn = _n(n, thermal_)
    P0 = _p("p0", p0, patm)
    if supply is None:
        raise InputError("needs a supply pressure: e.g. --supply '8 bar(g)'", param="supply")
    ps = _p("supply", supply, patm)
    pb = patm if back is None else _p("back", back, patm)
    if back is None:
        assumptions.append(f"back pressure not given: the atmosphere, {patm:g} Pa")
    if not pb < ps:
        raise InputError(f"back pressure {pb / 1e5:.6g} bar(a) is not below the supply {ps / 1e5:.6g} bar(a)",
                         param="back")
    if inlet is None or outlet is None:
        raise InputError("needs both --inlet and --outlet components", param="inlet" if inlet is None else "outlet")
    cin = parse_component(inlet, "inlet")
    cout = parse_component(outlet, "outlet")
    V, ves = _tank_geometry(volume, vessel, thermal_, assumptions)
    t0, tamb = _temps(T0, ambient, assumptions)
    ts = tamb if T_supply is None else params.parse("T_supply", T_supply)
    if T_supply is None:
        assumptions.append("T_supply not given: equal to ambient")
    g = _select_gas(gas, fluid, {"p0": P0, "supply": ps, "back": pb}, [t0, tamb, ts], assumptions,
                    path=_path(ps, pb, min(t0, ts), thermal_, nn))
    # isothermal steady state: q_in(ps -> p) = q_out(p -> pb)
    from scipy.optimize import brentq

    Tss = ts if thermal_ == "isothermal" else tamb

    def bal(p: float) -> float:
        return cin.qm(ps, ts, p, Tss, g) - cout.qm(p, Tss, pb, tamb, g)

    lo, hi = pb * (1 + 1e-12), ps * (1 - 1e-12)
    f_lo, f_hi = bal(lo), bal(hi)
    if f_hi >= 0.0:  # the outlet passes nothing below the supply pressure (e.g. cracking)
        p_ss = ps
    elif f_lo <= 0.0:  # the inlet passes nothing above the back pressure
        p_ss = pb
    else:
        p_ss = float(brentq(bal, lo, hi, xtol=1e-9, rtol=1e-13))
    q_ss = cout.qm(p_ss, Tss, pb, tamb, g)
    pu = None if until is None else _p("until", until, patm)
    if pu is not None and not (min(P0, p_ss) < pu < max(P0, p_ss)):
        raise InputError(f"until {pu / 1e5:.6g} bar(a) is not between p0 {P0 / 1e5:.6g} and the steady state "
                         f"{p_ss / 1e5:.6g} bar(a)", param="until")
    _note_component(cin, assumptions, "inlet")
    _note_component(cout, assumptions, "outlet")
    tw0 = _wall0(T_wall0, thermal_, tamb, assumptions)
    net = Network([TankNode(V, P0, t0, ves, "tank", tw0)], [Reservoir(ps, ts, "supply"), Reservoir(pb, tamb, "back")],
                  [Link(1, 0, cin, "inlet"), Link(0, 2, cout, "outlet")], g, thermal_, nn, tamb, h_out, _wall(wall, thermal_, assumptions))
    tau = min(_tau(g, V, ps, ts, cin), _tau(g, V, max(P0, p_ss), t0, cout))
    if duration is not None:
        tm = quantity(duration, "s", "duration", what="duration", positive=True)
    else:
        tm = 1000.0 * tau + 1.0
    raw = run(net, tm, Stop(0, pu) if pu is not None else None, rtol=rtol,
              equilibrium=(pu is None and duration is None), tau=tau)
    reached = bool(pu is not None and raw.stopped)
    t_end = float(raw.t[-1])
    inputs = {"p0_Pa": P0, "supply_Pa": ps, "back_Pa": pb, "until_Pa": pu, "V_m3": V, "T0_K": t0,
              "T_supply_K": ts, "ambient_K": tamb, "inlet": cin.to_dict(), "outlet": cout.to_dict(), "n": nn,
              "T_wall0_K": tw0}
    return _sensed(sensor_tau, sensor_d, _finish("charge-discharge", net, raw, t_end, reached, {"inlet": 0, "outlet": 1}, assumptions, inputs,
                   points, extra={"steady_state": {"p_Pa": p_ss, "qm_kg_s": q_ss,
                                                   "note": "isothermal steady state (inflow = outflow)"}}))


@_fit_range_fallback
def tank_to_tank(p0: Any, p0_2: Any, component: Any, volume: Any = None, volume_2: Any = None,
                 vessel: Any = None, vessel_2: Any = None, until: Any = None, thermal: str | None = None,
                 n: Any = None, T0: Any = None, T0_2: Any = None, ambient: Any = None, gas: Any = "auto",
                 fluid: Any = "air", *, t_max: Any = None, h_out: Any = 5.0, T_wall0: Any = None, wall: Any = None, sensor_tau: Any = None,
              sensor_d: Any = None, p_atm: Any = None,
                 rtol: Any = 1e-10, points: Any = 250) -> TankResult:
    """Transfer air from tank 1 (p0) to tank 2 (p0_2 < p0) through a component.

    Stops when tank 1 reaches ``until`` (above the equalisation pressure), or at
    equalisation.  Both tanks follow the same thermal model.
    """
    assumptions: list[str] = []
    patm = _common(p_atm)
    h_out, rtol, points = _shared(h_out, rtol, points)
    thermal_ = _thermal(thermal, assumptions)
    nn = _n(n, thermal_)
    P1 = _p("p0", p0, patm)
    P2 = _p("p0", p0_2, patm, "p0_2")
    if not P2 < P1:
        raise InputError(f"tank 2 pressure {P2 / 1e5:.6g} bar(a) is not below tank 1's {P1 / 1e5:.6g} bar(a)",
                         param="p0_2")
    comp = parse_component(component, "component")
    V1, ves1 = _tank_geometry(volume, vessel, thermal_, assumptions)
    V2, ves2 = _tank_geometry(volume_2, vessel_2, thermal_, assumptions, "volume_2", "vessel_2")
    t1, tamb = _temps(T0, ambient, assumptions)
    t2 = t1 if T0_2 is None else params.parse("T0", T0_2, param="T0_2")
    g = _select_gas(gas, fluid, {"p0": P1, "p0_2": P2}, [t1, t2, tamb], assumptions,
                    path=_path(P1, P2, t1, thermal_, nn))
    p_eq_iso = (P1 * V1 / t1 + P2 * V2 / t2) / (V1 / t1 + V2 / t2)
    pu = None if until is None else _p("until", until, patm)
    if pu is not None and not (p_eq_iso < pu < P1):
        raise InputError(f"until {pu / 1e5:.6g} bar(a) (tank 1) is not between the equalisation pressure "
                         f"{p_eq_iso / 1e5:.6g} and p0 {P1 / 1e5:.6g} bar(a)", param="until")
    _note_component(comp, assumptions, "component")
    tw0 = _wall0(T_wall0, thermal_, tamb, assumptions)
    net = Network([TankNode(V1, P1, t1, ves1, "tank1", tw0), TankNode(V2, P2, t2, ves2, "tank2", tw0)], [],
                  [Link(0, 1, comp, "transfer")], g, thermal_, nn, tamb, h_out, _wall(wall, thermal_, assumptions))
    tm = _tmax(t_max, g, min(V1, V2), P1, t1, comp)
    raw, reached, t_end = _run_until(net, tm, pu, rtol, _tau(g, min(V1, V2), P1, t1, comp), t_max is not None)
    inputs = {"p0_Pa": P1, "p0_2_Pa": P2, "V_m3": V1, "V_2_m3": V2, "T0_K": t1, "T0_2_K": t2,
              "ambient_K": tamb, "component": comp.to_dict(), "until_Pa": pu, "n": nn, "T_wall0_K": tw0}
    return _sensed(sensor_tau, sensor_d, _finish("transfer", net, raw, t_end, reached, {"transfer": 0}, assumptions, inputs, points,
                   extra={"equalisation_isothermal_p_Pa": p_eq_iso}))


def flow_rate(component: Any, p1: Any, p2: Any, T1: Any = None, *, fluid: Any = "air", gas: Any = "ideal",
         p_atm: Any = None) -> dict[str, Any]:
    """Mass flow through a component at given upstream/downstream pressures.

    Returns ``{qm_kg_s, q_anr_m3_s, q_normal_m3_s, q_scfm, regime, r, component}``; flow from
    1 to 2 is positive (negative if p2 > p1: reverse flow).

    >>> d = flow_rate("C=2 dm3/(s*bar), b=0.3", "0.4 MPa(g)", "0.3 MPa(g)", "20 degC", p_atm="0.1 MPa(a)")
    >>> round(d["q_anr_m3_s"] * 60000), d["regime"]
    (420, 'subsonic')
    """
    from ..constants import RHO_ANR, RHO_NORMAL, RHO_SCF

    patm = _common(p_atm)
    comp = parse_component(component, "component")
    P1 = _p("p0", p1, patm, "p1")
    P2 = _p("p0", p2, patm, "p2")
    t1 = T_AMB_DEFAULT if T1 is None else params.parse("T0", T1, param="T1")
    g = _select_gas(gas, fluid, {"p1": P1, "p2": P2}, [t1], [])
    q = comp.qm(P1, t1, P2, t1, g)
    hi, lo = max(P1, P2), min(P1, P2)
    reg = comp.regime(hi, lo)
    if q == 0.0:
        reg = "none"
    assumptions: list[str] = []
    _note_component(comp, assumptions, "component")
    if T1 is None:
        assumptions.append("T1 not given: 293.15 K")
    return {"qm_kg_s": q, "q_anr_m3_s": q / RHO_ANR, "q_normal_m3_s": q / RHO_NORMAL,
            "q_scfm": q / RHO_SCF / 0.3048**3 * 60.0, "regime": reg, "r": lo / hi,
            "direction": "1->2" if P1 >= P2 else "2->1 (reverse)", "component": comp.to_dict(),
            "gas": {"model": g.name, "fluid": g.fluid}, "assumptions": assumptions}


_ = (KAPPA_AIR, R_AIR)
