"""Batched engine (issue 8): many single-tank ideal-gas charges or discharges integrated
together, one vectorised step for all the cases of a batch.

Each case is the network that :func:`airtank.discharge` / :func:`airtank.charge` build
(one tank, one reservoir, one component) with exactly the engine's equations
(:mod:`airtank.sim.engine`): mass and energy balance of the gas, the lumped wall of the
heat-transfer model with Q̇ = h_i A_i (T_w − T) and h_i from :func:`airtank.thermo.heat.h_inner`
(vectorised here by :func:`h_inner_array`, the same correlation and transport laws),
ISO 6358 flow through :func:`airtank.flow.iso6358.mass_flow` (laminar band 0.999) and the
isentropic nozzle of :func:`airtank.flow.components.nozzle_mass_flow` (vectorised by
:func:`nozzle_mass_flow_array`).

Integration: an explicit embedded Runge–Kutta pair of order 8(5,3) (the DOP853
coefficients of Hairer, Nørsett & Wanner, as in SciPy's ``DOP853``) written in NumPy:
every case has its own step size and error control (the SciPy controller, mixed 5th/3rd
order error estimate, per case), finished cases leave the arrays, so one step advances
all the active cases.  The stop event (p crosses ``until``) and the end of the choked
phase are located per case by re-stepping from the start of the crossing step with a
bracketing secant (Illinois) on the step length — to the integrator's own accuracy, not
an interpolant's — for all crossing cases together at the end.  The extremes of the gas
temperature inside a step are found on the cubic Hermite interpolant.

>>> df = batch_discharge(p0=[10e5, 8e5], until=2e5, back=1e5, V=0.05, C=1e-8, b=0.5,
...                      thermal="isothermal")
>>> [round(t, 3) for t in df["time_s"]]          # = closed form discharge_time(...)
[80.701, 69.512]
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from types import SimpleNamespace
from typing import Any

import numpy as np

from .. import params
from ..constants import P_ATM_DEFAULT, T_AMB_DEFAULT
from ..errors import InputError
from ..flow.components import critical_ratio, orifice_C
from ..flow.iso6358 import R_LAM_DEFAULT, mass_flow
from ..flow.protocol import jet_diameter, require_batch_params
from ..gas.base import FLUIDS, P_MAX, P_MIN, T_MAX, T_MIN, IdealGas
from ..gas.select import COLD_CHECK_K
from . import physics
from . import thermal as _thermal
from .tank import MATERIALS, Vessel, parse_vessel, vessel_for_volume

__all__ = ["COLUMNS", "batch_charge", "batch_discharge", "nozzle_mass_flow_array"]

#: columns of the result table
COLUMNS = ("case", "time_s", "reached", "status", "p_end_Pa", "T_end_K", "m_end_kg", "Tw_end_K", "T_min_K",
           "T_max_K", "t_choked_end_s", "Q_J", "energy_balance_error_J", "mass_balance_error_kg", "steps")

_NS = 8  # state per case: m, T, Tw, H_in, H_out, Q, m_in, m_out
_ND = 3  # of which dynamic (the rest are quadratures that do not feed back)
_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0
_ERR_EXP = -1.0 / 8.0  # DOP853: error estimator of order 7


def _coefficients() -> dict[str, np.ndarray]:
    # the published DOP853 tableau and its 7th-order dense output (Hairer, Nørsett & Wanner),
    # as shipped with SciPy
    from scipy.integrate._ivp import dop853_coefficients as c

    n = c.N_STAGES
    return {"A": c.A[:n, :n].copy(), "B": c.B.copy(), "E3": c.E3.copy(), "E5": c.E5.copy(),
            "A_extra": c.A[n + 1:].copy(), "D": c.D.copy()}


# ----------------------------------------------------------------- vectorised models
def nozzle_mass_flow_array(A_eff: Any, p1: Any, T1: Any, p2: Any, kappa: float, R: float,
                           r_lam: float = R_LAM_DEFAULT) -> np.ndarray:
    """Array twin of :class:`airtank.flow.components.Nozzle` flow [kg/s] for p1 ≥ p2
    (:func:`~airtank.flow.components.nozzle_mass_flow`, ideal gas Z = 1, choked below the
    critical ratio, the laminar band r > ``r_lam`` as the straight line to zero).

    >>> from airtank.flow.components import nozzle_mass_flow
    >>> a = nozzle_mass_flow_array(1e-6, 8e5, 293.15, 1e5, 1.4, 287.05)
    >>> float(a) == nozzle_mass_flow(1e-6, 8e5, 293.15, 1e5, 1.4, 287.05)
    True
    """
    p1 = np.asarray(p1, dtype=float)
    p2 = np.asarray(p2, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.where(p1 > 0.0, p2 / np.where(p1 > 0.0, p1, 1.0), 1.0)
        rr = np.minimum(np.maximum(r, critical_ratio(kappa)), r_lam if r_lam < 1.0 else 1.0)
        f = np.maximum(rr ** (2.0 / kappa) - rr ** ((kappa + 1.0) / kappa), 0.0)
        q = A_eff * p1 * np.sqrt(2.0 * kappa / ((kappa - 1.0) * R * np.asarray(T1, dtype=float)) * f)
        if r_lam < 1.0:
            q = np.where(r > r_lam, q * (1.0 - r) / (1.0 - r_lam), q)
    return np.asarray(np.where(p1 > p2, q, 0.0), dtype=float)


_DEW: dict[str, tuple[np.ndarray, np.ndarray, float, float]] = {}


def _condensing(fluid: str, p: np.ndarray, T: np.ndarray) -> np.ndarray:
    """Mask of states that :func:`airtank.gas.select.check_gas_phase` refuses (cold states at
    or below the dew line, or below T_c above p_c); the dew line is tabulated once per fluid
    from the same CoolProp call (imported only when a state gets this cold)."""
    from ..gas.select import dew_temperature

    T = np.asarray(T, dtype=float)
    p = np.asarray(p, dtype=float)
    out = np.zeros(np.broadcast(p, T).shape, dtype=bool)
    cold = T < COLD_CHECK_K
    if not cold.any():
        return out
    if fluid not in _DEW:
        _name, _R, _k, Tc, pc, _w = FLUIDS[fluid]
        ps = np.geomspace(6e3, pc * (1.0 - 1e-9), 400)
        _DEW[fluid] = (np.log(ps), np.array([dew_temperature(fluid, float(x)) for x in ps]), Tc, pc)
    lp, Td, Tc, pc = _DEW[fluid]
    pp = np.broadcast_to(p, out.shape)[cold]
    limit = np.where(pp >= pc, Tc, np.interp(np.log(np.maximum(pp, 1.0)), lp, Td))
    out[cold] = np.broadcast_to(T, out.shape)[cold] <= limit
    return out


# ----------------------------------------------------------------- inputs
def _bad(name: str, mask: np.ndarray, msg: Any, param: str | None = None) -> None:
    """Raise an InputError naming the first failing case (``msg(i)`` the message for case i)."""
    bad = np.flatnonzero(~mask)
    if bad.size:
        i = int(bad[0])
        more = f" ({bad.size - 1} more case{'s' if bad.size > 2 else ''} fail the same check)" if bad.size > 1 else ""
        raise InputError(f"case {i}: {msg(i)}{more}", param=param or name)


def _as_float(name: str, v: Any) -> np.ndarray:
    try:
        a = np.asarray(v, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be numbers in SI units (Pa abs, K, m3, m3/(s*Pa), m), got {v!r}",
                         param=name) from None
    fin = np.isfinite(a).reshape(-1)
    if not fin.all():
        i = int(np.flatnonzero(~fin)[0])
        raise InputError(f"case {i}: {name} = {float(a.reshape(-1)[i])!r} is not a finite number", param=name)
    return a


def _component_arrays(comp: Any, port: str) -> tuple[float, float, float, bool, float, float, float]:
    """(C, b, m, nozzle, d, cd, r_lam) of a component object or SPEC (the component's own
    batch parameters, :meth:`airtank.flow.protocol.FlowComponent.batch_params`)."""
    bp = require_batch_params(comp, port)
    return bp.C, bp.b, bp.m, bp.nozzle, bp.d, bp.cd, bp.r_lam


def _geometry(shape: tuple[int, ...], N: int, V: Any, vessel: Any, D: Any, L: Any, wall: Any, orientation: Any,
              material: Any, heat: bool) -> dict[str, np.ndarray]:
    """Volume and wall data per case (V, L_char, A_in, A_out, mc_wall)."""
    given = [nm for nm, v in (("V", V), ("vessel", vessel), ("D", D)) if v is not None]
    if len(given) > 1:
        raise InputError(f"give the tank as one of V, vessel or D/L/wall (got {', '.join(given)})", param=given[1])
    if not given:
        raise InputError("the tank needs a size: V [m3], vessel (Vessel or SPEC, one or one per case) "
                         "or D, L, wall arrays [m]", param="V")
    out: dict[str, Any] = {k: np.empty(N) for k in ("V", "Lc", "Dj", "Ai", "Ao", "mc", "tw", "kw")}

    def from_vessels(vs: list[Vessel]) -> None:
        for i, v in enumerate(vs):
            out["V"][i], out["Lc"][i], out["Ai"][i], out["Ao"][i] = v.V, v.L_char, v.A_inner, v.A_outer
            out["Dj"][i] = v.D
            out["mc"][i] = v.wall_mass * v.wall_cp
            out["tw"][i], out["kw"][i] = v.wall, MATERIALS[v.material][2]
        out["_vessels"] = vs  # the cases a thick wall sends to the single-run engine (_thick_walls)

    if V is not None:
        Va = np.broadcast_to(_as_float("V", V), shape).reshape(-1)
        _bad("V", Va > 0, lambda i: f"tank volume V = {Va[i]:g} m3 must be positive")
        if not heat:
            out["V"][:] = Va
            return out
        uniq, inv = np.unique(Va, return_inverse=True)
        vs = [vessel_for_volume(float(x)) for x in uniq]
        from_vessels([vs[k] for k in inv.reshape(-1)])
        out["V"][:] = Va
        return out
    if vessel is not None:
        if isinstance(vessel, Vessel | str | dict):
            vs1 = parse_vessel(vessel)
            from_vessels([vs1] * N)
            return out
        items = list(vessel)
        if len(items) != N:
            raise InputError(f"vessel: give one vessel or one per case ({N} cases), got {len(items)}",
                             param="vessel")
        from_vessels([parse_vessel(v) for v in items])
        return out
    if L is None or wall is None:
        raise InputError("with D give L and wall too (inner length and wall thickness [m])",
                         param="L" if L is None else "wall")
    ns = SimpleNamespace(D=np.broadcast_to(_as_float("D", D), shape).reshape(-1),
                         L=np.broadcast_to(_as_float("L", L), shape).reshape(-1),
                         wall=np.broadcast_to(_as_float("wall", wall), shape).reshape(-1))
    for nm in ("D", "L", "wall"):
        a = getattr(ns, nm)
        _bad(nm, a > 0, lambda i, a=a, nm=nm: f"vessel {nm} = {a[i]:g} m must be positive")
    ori = np.broadcast_to(np.asarray(orientation, dtype=object), shape).reshape(-1)
    mat = np.broadcast_to(np.asarray(material, dtype=object), shape).reshape(-1)
    _bad("orientation", np.isin(ori, ["horizontal", "vertical"]),
         lambda i: f"orientation {ori[i]!r}: use horizontal or vertical")
    _bad("material", np.isin(mat, list(MATERIALS)), lambda i: f"unknown wall material {mat[i]!r}: use "
         f"{', '.join(MATERIALS)}")
    # the Vessel's own property code, evaluated on arrays
    out["tw"][:] = ns.wall
    out["kw"][:] = [MATERIALS[str(x)][2] for x in mat]
    out["_vessels"] = SimpleNamespace(D=ns.D, L=ns.L, wall=ns.wall, orientation=ori, material=mat)
    out["V"][:] = Vessel.V.fget(ns)  # type: ignore[attr-defined]
    out["Dj"][:] = ns.D
    ns.V = out["V"]
    out["Ai"][:] = Vessel.A_inner.fget(ns)  # type: ignore[attr-defined]
    out["Ao"][:] = Vessel.A_outer.fget(ns)  # type: ignore[attr-defined]
    for o in ("horizontal", "vertical"):
        for mname in set(mat.tolist()):
            sel = (ori == o) & (mat == mname)
            if not sel.any():
                continue
            sub = SimpleNamespace(D=ns.D[sel], L=ns.L[sel], wall=ns.wall[sel], V=ns.V[sel], material=mname,
                                  orientation=o)
            out["Lc"][sel] = Vessel.L_char.fget(sub)  # type: ignore[attr-defined]
            out["mc"][sel] = Vessel.wall_mass.fget(sub) * MATERIALS[mname][1]  # type: ignore[attr-defined]
    return out


def _orifice_defaults() -> tuple[float, float, float]:
    """(cd, b, m) an :func:`~airtank.flow.components.Orifice` takes when they are not given."""
    from ..flow.components import Orifice

    o = Orifice(1e-3)
    return float(o.source["cd"]), float(o.b), float(o.m)


def _thermal_name(thermal: str | None) -> str:
    return _thermal.resolve(thermal, context="engine")


def _prepare(scenario: str, p0: Any, until: Any, other: Any, *, V: Any, vessel: Any, D: Any, L: Any, wall: Any,
             orientation: Any, material: Any, C: Any, b: Any, m: Any, d: Any, cd: Any, nozzle: Any,
             component: Any, T0: Any, ambient: Any, T_supply: Any, thermal: str | None, n: Any, h_out: Any,
             fluid: str, t_max: Any, T_wall0: Any = None) -> tuple[dict[str, Any], tuple[int, ...]]:
    th = _thermal_name(thermal)
    tmodel = _thermal.get(th)
    r_lam = R_LAM_DEFAULT
    port = "outlet" if scenario == "discharge" else "inlet"
    oname = "back" if scenario == "discharge" else "supply"
    if until is None:
        raise InputError("the batch engine runs to a target pressure: give until [Pa abs]", param="until")
    if other is None:
        if scenario == "charge":
            raise InputError("the charge needs a supply pressure [Pa abs]", param="supply")
        other = P_ATM_DEFAULT
    arrays: dict[str, Any] = {"p0": p0, "until": until, oname: other, "h_out": h_out}
    if T0 is None and ambient is None:
        T0 = ambient = T_AMB_DEFAULT
    elif ambient is None:
        ambient = T0
    elif T0 is None:
        T0 = ambient
    arrays["T0"], arrays["ambient"] = T0, ambient
    if scenario == "charge":
        arrays["T_supply"] = ambient if T_supply is None else T_supply
    if tmodel.has_wall:
        arrays["T_wall0"] = ambient if T_wall0 is None else T_wall0
    elif T_wall0 is not None:
        raise InputError(f"T_wall0 is only used by a thermal model with a wall (heat-transfer), not {th}",
                         param="T_wall0")
    if tmodel.needs_n:
        if n is None:
            raise InputError(f"thermal model '{th}' needs the polytropic index n (e.g. n=1.3)", param="n")
        arrays["n"] = n
    elif n is not None:
        raise InputError(f"n is only used with thermal='polytropic' (got thermal={th})", param="n")
    # component
    if component is not None:
        if any(x is not None for x in (C, d)):
            raise InputError(f"give the {port} either as {port}= (component or SPEC) or as C/b/m or d/cd arrays",
                             param=port)
        comps = [component] if isinstance(component, str) or not isinstance(component, Sequence) else list(component)
        rows = [_component_arrays(c, port) for c in comps]
        cols = list(zip(*rows, strict=True))
        for nm, col in zip(("C", "b", "m", "nozzle", "d", "cd"), cols[:6], strict=True):
            arrays[nm] = np.asarray(col if len(comps) > 1 else col[0])
        bands = set(cols[6])
        if len(bands) > 1:
            raise InputError(f"{port}: the batch engine needs one laminar band for all cases (r_lam "
                             f"{', '.join(f'{x:g}' for x in sorted(bands))})", param=port)
        r_lam = bands.pop()
        arrays["nozzle"] = arrays["nozzle"].astype(bool)
    elif d is not None:
        if C is not None:
            raise InputError(f"give the {port} as C (ISO 6358) or as d/cd (orifice, nozzle), not both", param="C")
        # the orifice's own defaults (airtank.flow.components.Orifice: cd, b, m), not a copy
        o_cd, o_b, o_m = _orifice_defaults()
        arrays["d"] = d
        arrays["cd"] = o_cd if cd is None else cd
        noz = np.asarray(bool(nozzle) if np.ndim(nozzle) == 0 else nozzle, dtype=bool)
        arrays["nozzle"] = noz
        if b is not None and np.any(noz):
            raise InputError("a nozzle has no b (its critical ratio follows from the gas): drop b or nozzle",
                             param="b")
        arrays["b"] = o_b if b is None else b
        arrays["m"] = o_m if m is None else m
        arrays["C"] = 0.0
    elif C is not None:
        if b is None:
            raise InputError("ISO 6358 needs the critical pressure ratio b with C", param="b")
        arrays["C"], arrays["b"], arrays["m"] = C, b, 0.5 if m is None else m
        arrays["nozzle"], arrays["d"], arrays["cd"] = False, 0.0, 0.0
    else:
        raise InputError(f"the {scenario} needs an {port} component: {port}='C=1.2 dm3/(s*bar), b=0.45' or "
                         "C=[m3/(s*Pa)], b=... or d=[m], cd=...", param=port)
    if t_max is not None:
        arrays["t_max"] = t_max
    num = {k: (v if k == "nozzle" else _as_float(k, v)) for k, v in arrays.items()}
    shapes = [np.shape(v) for v in num.values()]
    for v in (V, D, L, wall):
        if v is not None:
            shapes.append(np.shape(v))
    try:
        shape = np.broadcast_shapes(*shapes)
    except ValueError:
        raise InputError("the parameter arrays do not broadcast to one shape: "
                         + ", ".join(f"{k} {np.shape(v)}" for k, v in num.items() if np.ndim(v)),
                         param="p0") from None
    if vessel is not None and not isinstance(vessel, Vessel | str | dict):
        nv = len(list(vessel))
        if shape == ():
            shape = (nv,)
        elif int(np.prod(shape, dtype=np.int64)) != nv:
            raise InputError(f"vessel: give one vessel or one per case ({int(np.prod(shape))} cases), got {nv}",
                             param="vessel")
    N = int(np.prod(shape, dtype=np.int64))
    if N == 0:
        raise InputError("the batch has no cases", param="p0")
    P: dict[str, Any] = {k: np.ascontiguousarray(np.broadcast_to(v, shape).reshape(-1)) for k, v in num.items()}
    geo = _geometry(shape, N, V, vessel, D, L, wall, orientation, material, tmodel.needs_vessel)
    vessels = geo.pop("_vessels", None)
    P.update(geo)
    # --- checks, in the single-run API's words
    p0a, pu, po = P["p0"], P["until"], P[oname]

    def bar(x: float) -> str:
        return f"{x / 1e5:.6g} bar(a)"

    for nm in ("p0", "until", oname):
        a = P[nm]
        _bad(nm, (a >= P_MIN) & (a <= P_MAX), lambda i, a=a, nm=nm: f"{nm} {bar(a[i])} is outside the ideal gas "
             f"model's range {P_MIN / 1e5:g}–{P_MAX / 1e5:g} bar(a)")
    for nm in ("T0", "ambient", "T_supply", "T_wall0"):
        if nm in P:
            a = P[nm]
            _bad(nm, (a >= T_MIN) & (a <= T_MAX), lambda i, a=a, nm=nm: f"{nm} {a[i]:.6g} K is outside the ideal "
                 f"gas model's range {T_MIN:g}–{T_MAX:g} K")
    if scenario == "discharge":
        _bad("back", po < p0a, lambda i: f"back pressure {bar(po[i])} is not below the tank pressure p0 "
             f"{bar(p0a[i])}: nothing would flow out")
        _bad("until", (po < pu) & (pu < p0a), lambda i: f"until {bar(pu[i])} is not between the back pressure "
             f"{bar(po[i])} and p0 {bar(p0a[i])}: the discharge never reaches it")
    else:
        _bad("supply", po > p0a, lambda i: f"supply pressure {bar(po[i])} is not above the tank pressure p0 "
             f"{bar(p0a[i])}: nothing would flow in")
        _bad("until", (p0a < pu) & (pu < po), lambda i: f"until {bar(pu[i])} is not between p0 {bar(p0a[i])} and "
             f"the supply {bar(po[i])}: the charge never reaches it")
    noz = P["nozzle"]
    Ca, ba, ma, da, cda = P["C"], P["b"], P["m"], P["d"], P["cd"]
    _bad("d", noz | (da == 0) | (da > 0), lambda i: f"diameter d = {da[i]:g} m must be positive")
    isd = da != 0
    _bad("d", ~isd | (da > 0), lambda i: f"orifice/nozzle diameter d = {da[i]:g} m must be positive")
    _bad("cd", ~isd | ((cda > 0) & (cda <= 1)), lambda i: f"discharge coefficient cd = {cda[i]:g} is outside (0, 1]")
    C_eff = np.where(isd & ~noz, orifice_C(da, cda), Ca)
    _bad("C", noz | (C_eff > 0), lambda i: f"sonic conductance C = {C_eff[i]:g} m3/(s*Pa) must be positive")
    _bad("b", noz | ((ba > 0) & (ba < 1)), lambda i: f"critical pressure ratio b = {ba[i]:g} is outside (0, 1)")
    _bad("m", noz | ((ma > 0) & (ma <= 2)), lambda i: f"subsonic index m = {ma[i]:g} is outside (0, 2]")
    hr = params.get("h_out").range
    assert hr is not None and hr.lo is not None and hr.hi is not None
    _bad("h_out", (P["h_out"] >= hr.lo) & (P["h_out"] <= hr.hi),
         lambda i: f"outer heat-transfer coefficient h_out = {P['h_out'][i]:g} W/(m2 K) {hr.words('W/(m2 K)')}")
    if tmodel.needs_n:
        na = P["n"]
        lo, hi = _thermal.Polytropic.N_RANGE
        _bad("n", (na >= lo) & (na <= hi), lambda i: f"polytropic index n = {na[i]:g} is outside [{lo:g}, {hi:g}] "
             "(1 isothermal, 1.4 adiabatic air)")
    if "t_max" in P:
        _bad("t_max", P["t_max"] > 0, lambda i: f"t_max = {P['t_max'][i]:g} s must be positive")
    gas = IdealGas(fluid)
    P["C"] = C_eff
    P["A"] = np.where(noz, math.pi * da**2 / 4.0 * cda, 0.0)
    P["b_ch"] = np.where(noz, critical_ratio(gas.kappa(1e5, 293.15)), ba)  # choked while p2/p1 <= b_ch
    meta = {"scenario": scenario, "thermal": th, "gas": gas, "other": oname, "r_lam": r_lam, "vessels": vessels,
            "fluid": fluid, "port": port,
            "any_nozzle": bool(noz.any()),
            "all_nozzle": bool(noz.all()), "m_half": bool(np.all(ma == 0.5))}
    P["_meta"] = meta
    return P, shape


# ----------------------------------------------------------------- the batched ODE
class _Batch:
    """Right-hand side of N single-tank networks (state (8, N)): the tank rates of the one
    kernel (:mod:`airtank.sim.physics` through the thermal model of
    :mod:`airtank.sim.thermal`), on arrays."""

    def __init__(self, P: dict[str, Any]) -> None:
        meta = P["_meta"]
        self.scen = meta["scenario"]
        self.th = meta["thermal"]
        self.tm = _thermal.get(self.th)
        g = meta["gas"]
        self.gas = g
        self.fluid, self.R, self.cv, self.cp, self.kappa = g.fluid, g.R, g.cv, g.cp, g.kappa(1e5, 293.15)
        self.any_noz, self.all_noz = meta["any_nozzle"], meta["all_nozzle"]
        self.P = P
        R = self.R
        self.rho0 = P["p0"] / (R * P["T0"])
        P["rho0"] = self.rho0
        P["m0"] = self.rho0 * P["V"]
        self.r_lam = meta["r_lam"]
        if self.scen == "charge":
            # the inlet jet's diameter: the components' rule (airtank.flow.protocol.jet_diameter)
            P["d_in"] = jet_diameter(P["C"], P["nozzle"], P["d"], P["cd"])

    def flow(self, S: dict[str, np.ndarray], p1: np.ndarray, T1: np.ndarray, p2: np.ndarray) -> np.ndarray:
        q: np.ndarray
        if not self.all_noz:
            q = mass_flow(S["C"], S["b"], S["m"], p1, p2, T1, R=self.R, r_lam=self.r_lam)
            if self.any_noz:
                qn = nozzle_mass_flow_array(S["A"], p1, T1, p2, self.kappa, self.R, self.r_lam)
                q = np.where(S["nozzle"], qn, q)
        else:
            q = nozzle_mass_flow_array(S["A"], p1, T1, p2, self.kappa, self.R, self.r_lam)
        return np.asarray(q, dtype=float)

    def state(self, y: np.ndarray, S: dict[str, np.ndarray]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(p, T, rho) from the state."""
        rho = y[0] / S["V"]
        tm = self.tm
        if tm.fixed_T:
            T = tm.imposed_T(self.gas, rho, S["T0"], S["p0"], S["rho0"], S.get("n"))
            return tm.imposed_p(self.gas, rho, T, S["p0"], S["rho0"], S.get("n")), T, rho
        T = y[1]
        return rho * self.R * T, T, rho

    def rhs(self, y: np.ndarray, S: dict[str, np.ndarray]) -> np.ndarray:
        m, Tw = y[0], y[2]
        p, T, rho = self.state(y, S)
        cv, cp = self.cv, self.cp
        tm = self.tm
        dy = np.zeros((_NS, y.shape[1]))
        nu_jet: Any = 0.0
        zero = 0.0 * m
        if self.scen == "discharge":
            q = self.flow(S, p, T, S["back"])
            qin, qout, qTin = zero, q, zero
            dm = -q
            dH = -q * (cp * T)
            dy[4] = -dH  # H_out
            dy[7] = q  # m_out
        else:
            q = self.flow(S, S["supply"], S["T_supply"], p)
            qin, qout, qTin = q, zero, q * S["T_supply"]
            dm = q
            dH = q * (cp * S["T_supply"])
            dy[3] = dH  # H_in
            dy[6] = q  # m_in
            if tm.has_wall:
                J = physics.jet_momentum(q, self.R * S["T_supply"], self.kappa, S["supply"], p, S["d_in"])
                nu_jet = physics.jet_stirred_nusselt(J, rho, T, cp, self.fluid)
        dy[0] = dm
        V = S["V"]
        dTdt: Any = 0.0
        if tm.fixed_T:
            dTdt = tm.imposed_T_rate(self.gas, rho, T, dm / V, S["T0"], S["p0"], S["rho0"], S.get("n"))
        wall = (S["Lc"], S["Dj"], S["Ai"], S["Ao"], S["mc"]) if tm.has_wall else None
        dT, dTw, Q = tm.rates(m, V, T, Tw, rho, cv * T, cv, 0.0, cp, dm, dH, qin, qout, qTin, dTdt, nu_jet, wall,
                              S["h_out"], S["ambient"], self.fluid, S.get("n"))
        dy[1] = dT
        dy[2] = dTw
        dy[5] = Q
        return dy

    def pressure(self, y: np.ndarray, S: dict[str, np.ndarray]) -> np.ndarray:
        return self.state(y, S)[0]


class _RK:
    """Vectorised DOP853 step with per-case error control, and its dense output."""

    def __init__(self, model: _Batch, rtol: float) -> None:
        self.f = model.rhs
        co = _coefficients()
        self.A, self.B, self.E3, self.E5 = co["A"], co["B"], co["E3"], co["E5"]
        self.A_extra, self.D = co["A_extra"], co["D"]
        self.E53 = np.stack([self.E5, self.E3])
        self.rtol = rtol
        self.calls = 0

    def step(self, y: np.ndarray, f0: np.ndarray, h: np.ndarray, S: dict[str, np.ndarray],
             atol: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(y_new, stages K (13, 8, ...) with K[12] = f(y_new), error norm) of one step of
        size h (per case) from (y, f0).  Only the dynamic states (m, T, T_w) enter the
        stages; the cumulative balances are quadratures, combined once per step."""
        ns = len(self.B)
        nd = _ND
        K = np.empty((ns + 1, *y.shape))
        K[0] = f0
        Kd = np.empty((ns + 1, nd, y.shape[1]))  # contiguous copy of the dynamic rows
        Kd[0] = f0[:nd]
        yd = y[:nd]
        for s in range(1, ns):
            K[s] = self.f(yd + np.tensordot(self.A[s, :s], Kd[:s], axes=1) * h, S)
            Kd[s] = K[s, :nd]
        # (einsum streams the (13, 8, N) stages once; BLAS' gemv on them is 2-3x slower
        # once they outgrow the cache)
        y_new = y + np.einsum("i,ijk->jk", self.B, K[:ns]) * h
        K[ns] = self.f(y_new, S)
        self.calls += ns
        scale = atol + np.maximum(np.abs(y), np.abs(y_new)) * self.rtol
        e53 = np.einsum("ei,ijk->ejk", self.E53, K)
        e5 = e53[0] / scale
        e3 = e53[1] / scale
        n5 = np.sum(e5 * e5, axis=0)
        n3 = np.sum(e3 * e3, axis=0)
        den = n5 + 0.01 * n3
        with np.errstate(divide="ignore", invalid="ignore"):
            err = np.where(den > 0, np.abs(h) * n5 / np.sqrt(np.where(den > 0, den, 1.0) * y.shape[0]), 0.0)
        err = np.where(np.isfinite(err) & np.all(np.isfinite(y_new), axis=0), err, np.inf)
        return y_new, K, err

    def dense(self, y: np.ndarray, y_new: np.ndarray, K: np.ndarray, h: np.ndarray,
              S: dict[str, np.ndarray]) -> np.ndarray:
        """Coefficients F (7, ...) of the 7th-order continuous extension of the steps."""
        Ke = np.empty((16, *y.shape))
        Ke[:13] = K
        for s, a in enumerate(self.A_extra, start=13):
            Ke[s] = self.f(y + np.tensordot(a[:s], Ke[:s], axes=1) * h, S)
        self.calls += 3
        dy = y_new - y
        F = np.empty((7, *y.shape))
        F[0] = dy
        F[1] = h * K[0] - dy
        F[2] = 2.0 * dy - h * (K[12] + K[0])
        F[3:] = h * np.tensordot(self.D, Ke, axes=1)
        return F

    @staticmethod
    def at(y: np.ndarray, F: np.ndarray, x: np.ndarray) -> np.ndarray:
        """State at the fraction x ∈ [0, 1] of the step (per case)."""
        out = np.zeros_like(y)
        for i, Fi in enumerate(F[::-1]):
            out += Fi
            out *= x if i % 2 == 0 else 1.0 - x
        return out + y


def _step_extrema(rk: _RK, model: _Batch, y0: np.ndarray, y1: np.ndarray, K: np.ndarray, h: np.ndarray,
                  S: dict[str, Any], T0: np.ndarray, T1: np.ndarray, f0: np.ndarray, f1: np.ndarray,
                  xhi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(min, max) of the gas temperature over the fraction [0, xhi] of each step: the ends,
    and where dT/dt changes sign between them an interior extremum located on the step's
    7th-order dense output (golden section), as the single-run engine locates it on its
    own dense output.  An imposed T(ρ) (isothermal, polytropic) is monotone over a step."""
    lo, hi = np.minimum(T0, T1), np.maximum(T0, T1)
    if model.tm.fixed_T:
        return lo, hi
    turn = np.flatnonzero(f0 * f1 < 0.0)
    if turn.size == 0:
        return lo, hi
    St = _take(S, turn)
    F = rk.dense(y0[:, turn], y1[:, turn], K[:, :, turn], h[turn], St)
    sign = np.where(f0[turn] < 0.0, 1.0, -1.0)  # falling then rising: a minimum

    def g(x: np.ndarray) -> np.ndarray:
        return sign * model.state(rk.at(y0[:, turn], F, x), St)[1]

    a, b = np.zeros(turn.size), np.asarray(xhi, dtype=float)[turn].copy()
    r = 0.5 * (math.sqrt(5.0) - 1.0)
    c, d = b - r * (b - a), a + r * (b - a)
    gc, gd = g(c), g(d)
    for _ in range(60):  # the bracket shrinks by 0.618^60 ≈ 3e-13
        left = gc < gd
        b = np.where(left, d, b)
        a = np.where(left, a, c)
        c2, d2 = b - r * (b - a), a + r * (b - a)
        c, d = c2, d2
        gc, gd = g(c), g(d)
    ext = sign * np.minimum(gc, gd)
    lo[turn] = np.minimum(lo[turn], ext)
    hi[turn] = np.maximum(hi[turn], ext)
    return lo, hi


def _take(S: dict[str, Any], idx: np.ndarray) -> dict[str, Any]:
    return {k: (v[idx] if isinstance(v, np.ndarray) and v.ndim == 1 else v) for k, v in S.items()}


def _integrate(P: dict[str, Any], rtol: float, max_steps: int, engine: str = "python") -> dict[str, np.ndarray]:
    model = _Batch(P)
    rk = _RK(model, rtol)
    N = P["p0"].size
    R = model.R
    scen = model.scen
    sgn = 1.0 if scen == "discharge" else -1.0  # g = sgn (p − until) > 0 before the stop
    # choked while p >= back/b (discharge) or p <= b·supply (charge)
    p_ch = P["back"] / P["b_ch"] if scen == "discharge" else P["b_ch"] * P["supply"]
    m0 = P["m0"]
    y0 = np.zeros((_NS, N))
    y0[0] = m0
    y0[1] = P["T0"]
    y0[2] = P["T_wall0"] if model.tm.has_wall else P["ambient"]
    # error scales of the single-run engine (engine.run)
    sc = np.empty((_NS, N))
    mref = np.maximum(m0, 1e-9)
    sc[0], sc[1], sc[2] = mref, P["T0"], P["T0"]
    sc[3:6] = mref * 3e5
    sc[6:8] = mref
    atol_all = np.maximum(sc * 1e-12, 1e-300)
    # default t_max as the API: 1000 time constants (mass / choked flow) + 1 s
    if scen == "discharge":
        q0 = model.flow(P, P["p0"], P["T0"], np.zeros(N))
        tau = P["m0"] / np.maximum(q0, 1e-30)
    else:
        q0 = model.flow(P, P["supply"], P["T_supply"], np.zeros(N))
        tau = P["supply"] / (R * P["T_supply"]) * P["V"] / np.maximum(q0, 1e-30)
    t_max = P["t_max"] if "t_max" in P else 1000.0 * tau + 1.0
    if engine == "compiled":
        from . import _compiled_batch

        if _compiled_batch.supports(P):
            tm_a = np.broadcast_to(np.asarray(t_max, dtype=float), (N,)).copy()
            res_c = _compiled_batch.integrate(P, rtol, max_steps, tau, tm_a, p_ch)
            cold_i = np.flatnonzero(res_c["status"] == 5)  # cold: the dew-line check runs in NumPy
            if cold_i.size:
                Pb = _take(P, cold_i)
                Pb["_meta"] = P["_meta"]
                if "t_max" in P:
                    Pb["t_max"] = tm_a[cold_i]
                rb = _integrate(Pb, rtol, max_steps)
                for col in ("t", "status", "tch", "Tmin", "Tmax", "steps"):
                    res_c[col][cold_i] = rb[col]
                res_c["yend"][:, cold_i] = rb["yend"]
            res_c["rhs_calls"] = np.array(0)
            return res_c
    f0 = model.rhs(y0, P)
    # initial step (Hairer's algorithm, as SciPy's select_initial_step), per case
    scale0 = atol_all + np.abs(y0) * rtol
    d0 = np.sqrt(np.mean((y0 / scale0) ** 2, axis=0))
    d1 = np.sqrt(np.mean((f0 / scale0) ** 2, axis=0))
    h0 = np.where((d0 < 1e-5) | (d1 < 1e-5), 1e-6 * tau, 0.01 * d0 / np.maximum(d1, 1e-300))
    h0 = np.minimum(h0, 0.01 * tau)
    y1 = y0 + h0 * f0
    f1 = model.rhs(y1, P)
    d2 = np.sqrt(np.mean(((f1 - f0) / scale0) ** 2, axis=0)) / h0
    dm = np.maximum(d1, d2)
    h1 = np.where(dm <= 1e-15, np.maximum(1e-6 * tau, h0 * 1e-3), (0.01 / np.maximum(dm, 1e-300)) ** (1.0 / 8.0))
    h_init = np.minimum(100.0 * h0, h1)

    res = {k: np.zeros(N) for k in ("t", "tch", "Tmin", "Tmax")}
    res["yend"] = np.zeros((_NS, N))
    res["status"] = np.zeros(N, dtype=np.int8)  # 0 running, 1 reached, 2 t_max, 3 failed, 4 condensing
    res["steps"] = np.zeros(N, dtype=np.int64)
    p_init = model.pressure(y0, P)
    res["tch"][:] = np.where(sgn * (p_init - p_ch) >= 0.0, np.nan, 0.0)  # nan: still choked
    res["Tmin"][:] = res["Tmax"][:] = P["T0"]
    # pending event locations: (case, t_n, y_n, f_n, h) to solve together at the end
    pend_stop: list[tuple[np.ndarray, ...]] = []
    pend_ch: list[tuple[np.ndarray, ...]] = []

    idx = np.arange(N)
    full = dict(P)
    full["p_ch"] = p_ch
    S = full
    y, f, t, h, atol = y0, f0, np.zeros(N), h_init, atol_all
    tmax_a = np.broadcast_to(np.asarray(t_max, dtype=float), (N,)).copy()
    rejected = np.zeros(N, dtype=bool)
    kinked = np.zeros(N, dtype=bool)
    p_old = model.pressure(y0, P)
    nsteps = np.zeros(N, dtype=np.int64)
    with np.errstate(all="ignore"):
        while idx.size:
            h = np.minimum(h, tmax_a - t)
            y_new, K, err = rk.step(y, f, h, S, atol)
            f_new = K[12]
            acc = err < 1.0
            fac = np.where(err == 0.0, _MAX_FACTOR, _SAFETY * err**_ERR_EXP)
            fac_acc = np.minimum(_MAX_FACTOR, fac)
            fac_acc = np.where(rejected, np.minimum(1.0, fac_acc), fac_acc)
            fac_rej = np.where(np.isfinite(err), np.maximum(_MIN_FACTOR, fac), _MIN_FACTOR)
            h_next = h * np.where(acc, fac_acc, fac_rej)
            rejected = ~acc
            p_new = model.pressure(y_new, S)
            # the choked/subsonic switch is a kink of the flow (φ is only C¹ at r = b): a step
            # that crosses it is retaken to end just past it (root of its dense output), so no
            # step straddles the kink and the error estimate stays valid
            kink = acc & ~kinked & (sgn * (p_new - S["p_ch"]) < 0.0) & (sgn * (p_old - S["p_ch"]) > 0.0)
            if kink.any():
                k = np.flatnonzero(kink)
                Sk = _take(S, k)
                x = _dense_root(rk, model, y[:, k], y_new[:, k], K[:, :, k], h[k], Sk, Sk["p_ch"], sgn)[0]
                acc[k] = False
                rejected[k] = False
                h_next[k] = h[k] * np.minimum(1.0, x * (1.0 + 1e-9) + 1e-12)
                kinked[k] = True
            nsteps += acc
            # a case that started subsonic can become choked later (a charge whose gas cools
            # faster than the inflow raises p: T0 above the supply and the wall): from then
            # on it is choked, and the end of that choked phase is located as from the start
            enter = acc & (res["tch"][idx] == 0.0) & (sgn * (p_new - S["p_ch"]) >= 0.0)
            if enter.any():
                res["tch"][idx[enter]] = np.nan
            stop = acc & (sgn * (p_new - S["until"]) <= 0.0)
            ch = acc & np.isnan(res["tch"][idx]) & (sgn * (p_new - S["p_ch"]) < 0.0)
            if ch.any():
                k = np.flatnonzero(ch)
                pend_ch.append((idx[k], t[k], y[:, k], y_new[:, k], K[:, :, k], h[k]))
                res["tch"][idx[k]] = -1.0  # located at the end
            cont = acc & ~stop
            cold = np.zeros(idx.size, dtype=bool)
            if cont.any():
                k = np.flatnonzero(cont)
                Tn, Tn1 = model.state(y, S)[1][k], model.state(y_new, S)[1][k]
                if np.any(Tn1 < COLD_CHECK_K):  # the engine refuses liquid / condensing states
                    cold[k] = _condensing(model.fluid, p_new[k], Tn1)
                lo, hi = _step_extrema(rk, model, y[:, k], y_new[:, k], K[:, :, k], h[k], _take(S, k), Tn, Tn1,
                                       f[1, k], f_new[1, k], np.ones(k.size))
                ci = idx[k]
                res["Tmin"][ci] = np.minimum(res["Tmin"][ci], lo)
                res["Tmax"][ci] = np.maximum(res["Tmax"][ci], hi)
            if stop.any():
                k = np.flatnonzero(stop)
                pend_stop.append((idx[k], t[k], y[:, k], y_new[:, k], K[:, :, k], h[k]))
            t = np.where(cont, t + h, t)
            p_old = np.where(cont, p_new, p_old)
            y = np.where(cont, y_new, y)
            f = np.where(cont, f_new, f)
            h = h_next
            out_t = cont & (t >= tmax_a * (1.0 - 1e-15))
            bad = ~stop & ~out_t & ((~acc & ((h_next < 1e-14 * np.maximum(t, tau[idx])) | ~np.isfinite(h_next)))
                                    | (nsteps >= max_steps))
            bad &= ~cold
            out_t &= ~cold
            done = stop | out_t | bad | cold
            if done.any():
                for mask, code in ((out_t, 2), (bad, 3), (cold, 4)):
                    ci = idx[mask]
                    res["status"][ci] = code
                    res["t"][ci] = t[mask]
                    res["yend"][:, ci] = y[:, mask]
                res["steps"][idx[done]] = nsteps[done]
                keep = ~done
                idx, y, f, t, h = idx[keep], y[:, keep], f[:, keep], t[keep], h[keep]
                atol, tmax_a, rejected, nsteps = atol[:, keep], tmax_a[keep], rejected[keep], nsteps[keep]
                kinked, p_old = kinked[keep], p_old[keep]
                S = _take(full, idx)

        # --- locate the events on the dense output of the crossing step
        if pend_stop:
            ci, tn, yn, yn1, Kn, hn = (np.concatenate(x, axis=-1) for x in zip(*pend_stop, strict=True))
            Sl = _take(P, ci)
            x, ys = _locate(rk, model, yn, yn1, Kn, hn, Sl, Sl["until"], sgn)
            s = x * hn
            res["t"][ci] = tn + s
            res["yend"][:, ci] = ys
            _p, T_s, _r = model.state(ys, Sl)
            res["status"][ci] = np.where(_condensing(model.fluid, _p, T_s), 4, 1)
            Tn, Ts = model.state(yn, Sl)[1], model.state(ys, Sl)[1]
            lo, hi = _step_extrema(rk, model, yn, yn1, Kn, hn, Sl, Tn, Ts, Kn[0, 1], model.rhs(ys, Sl)[1], x)
            res["Tmin"][ci] = np.minimum(res["Tmin"][ci], lo)
            res["Tmax"][ci] = np.maximum(res["Tmax"][ci], hi)
        if pend_ch:
            ci, tn, yn, yn1, Kn, hn = (np.concatenate(x, axis=-1) for x in zip(*pend_ch, strict=True))
            Sl = _take(P, ci)
            x, _ = _locate(rk, model, yn, yn1, Kn, hn, Sl, p_ch[ci], sgn)
            res["tch"][ci] = tn + x * hn
    # a case that ended (target, t_max) while still choked was choked throughout
    still = np.isnan(res["tch"]) | (res["tch"] > res["t"])
    res["tch"] = np.where(still, res["t"], res["tch"])
    res["tau"] = tau
    res["rhs_calls"] = np.array(rk.calls)
    return res


def _locate(rk: _RK, model: _Batch, yn: np.ndarray, yn1: np.ndarray, K: np.ndarray, hn: np.ndarray,
            S: dict[str, Any], target: np.ndarray, sgn: float) -> tuple[np.ndarray, np.ndarray]:
    """Fraction x ∈ (0, 1] of the crossing step where p = target, and the state there: root
    of the step's 7th-order dense output (Illinois' bracketing secant), then one exact step
    to it and a Newton correction."""
    b, _ = _dense_root(rk, model, yn, yn1, K, hn, S, target, sgn)
    # polish to the integrator's own accuracy: an exact step to the interpolated root and
    # one Newton correction along f there (the dense output is one order lower than the step)
    s = b * hn
    ys, Ks, _ = rk.step(yn, K[0], s, S, np.ones_like(yn))
    fs = Ks[12]
    with np.errstate(all="ignore"):
        g = model.pressure(ys, S) - target
        eps = 1e-6 * s
        dp = (model.pressure(ys + eps * fs, S) - model.pressure(ys, S)) / eps
        ds = np.where(np.isfinite(g / dp) & (dp != 0.0), -g / dp, 0.0)
    ds = np.clip(ds, -s, hn - s)
    return (s + ds) / hn, ys + fs * ds


def _dense_root(rk: _RK, model: _Batch, yn: np.ndarray, yn1: np.ndarray, K: np.ndarray, hn: np.ndarray,
                S: dict[str, Any], target: np.ndarray, sgn: float) -> tuple[np.ndarray, np.ndarray]:
    """Root x ∈ (0, 1] of sgn·(p − target) on the dense output of the steps (Illinois), and
    the dense-output coefficients."""
    F = rk.dense(yn, yn1, K, hn, S)
    a = np.zeros_like(hn)
    b = np.ones_like(hn)
    ga = sgn * (model.pressure(yn, S) - target)
    gb = sgn * (model.pressure(yn1, S) - target)
    gbt = gb.copy()  # the true g at b (gb may be halved by Illinois)
    side = np.zeros_like(hn)
    tol = 1e-14 * np.abs(target)
    for _ in range(100):
        conv = (np.abs(gbt) <= tol) | (b - a <= 1e-15)
        if conv.all():
            break
        with np.errstate(all="ignore"):
            x = b - gb * (b - a) / (gb - ga)
        x = np.where(np.isfinite(x) & (x > a) & (x < b), x, 0.5 * (a + b))
        gx = sgn * (model.pressure(rk.at(yn, F, x), S) - target)
        pos = (gx > 0.0) & ~conv
        neg = (gx <= 0.0) & ~conv
        # Illinois: halve the stale end's value when the same end moves twice
        ga = np.where(pos, gx, np.where(neg & (side == -1), 0.5 * ga, ga))
        gb = np.where(neg, gx, np.where(pos & (side == 1), 0.5 * gb, gb))
        gbt = np.where(neg, gx, gbt)
        a = np.where(pos, x, a)
        b = np.where(neg, x, b)
        side = np.where(pos, 1.0, np.where(neg, -1.0, side))
    return b, F


# ----------------------------------------------------------------- results
def _table(P: dict[str, Any], res: dict[str, np.ndarray]) -> Any:
    import pandas as pd

    model = _Batch(P)
    cv = model.cv
    y = res["yend"]
    p, T, _rho = model.state(y, P)
    T = np.broadcast_to(T, p.shape).copy()
    Tw = y[2] if model.tm.has_wall else T
    U0 = P["m0"] * cv * P["T0"]
    U1 = y[0] * cv * T
    e_err = U1 - U0 - (y[3] - y[4] + y[5])
    m_err = y[0] - P["m0"] - (y[6] - y[7])
    st = res["status"]
    names = np.array(["running", "reached", "t_max", "failed", "condensing"], dtype=object)
    return pd.DataFrame({
        "case": np.arange(p.size), "time_s": res["t"], "reached": st == 1, "status": names[st],
        "p_end_Pa": p, "T_end_K": T, "m_end_kg": y[0], "Tw_end_K": Tw,
        "T_min_K": np.minimum(res["Tmin"], T), "T_max_K": np.maximum(res["Tmax"], T),
        "t_choked_end_s": res["tch"], "Q_J": y[5], "energy_balance_error_J": e_err, "mass_balance_error_kg": m_err,
        "steps": res["steps"],
    })


def _run(scenario: str, p0: Any, until: Any, other: Any, kw: dict[str, Any]) -> Any:
    rtol = float(params.parse("rtol", kw.pop("rtol")))
    max_steps = int(kw.pop("max_steps"))
    from .engine_choice import choose_batch

    engine = choose_batch(kw.pop("engine", None))
    P, _shape = _prepare(scenario, p0, until, other, **kw)
    res = _integrate(P, rtol, max_steps, engine)
    df = _table(P, res)
    return _thick_walls(P, df, rtol)


def _thick_walls(P: dict[str, Any], df: Any, rtol: float) -> Any:
    """The cases whose wall the single-run engine would model in 1-D (its ``wall="auto"``
    rule, :func:`airtank.sim.engine.run`: the lumped run's conduction drop
    :func:`airtank.sim.tank.wall_drop_of` above :data:`airtank.sim.tank.WALL_DT_LIMIT_K`)
    are run by the single-run API, so that the batch agrees with it for every case; the
    batch integrates the lumped wall only."""
    from .tank import WALL_DT_LIMIT_K, wall_drop_of

    meta = P["_meta"]
    if not _thermal.get(meta["thermal"]).has_wall:
        return df
    t = df["time_s"].to_numpy()
    with np.errstate(all="ignore"):
        dT = wall_drop_of(df["Q_J"].to_numpy(), t, P["Ai"], P["tw"], P["kw"])
    ok = df["status"].isin(["reached", "t_max"]).to_numpy()
    thick = np.flatnonzero(ok & (t > 0) & (dT > WALL_DT_LIMIT_K))
    if thick.size == 0:
        return df
    from ..errors import AirtankError
    from ..flow.protocol import BatchParams
    from . import api

    vs = meta["vessels"]
    for i in thick.tolist():
        v = vs[i] if isinstance(vs, list) else Vessel(float(vs.D[i]), float(vs.L[i]), float(vs.wall[i]),
                                                      str(vs.orientation[i]), str(vs.material[i]))
        comp = BatchParams(float(P["C"][i]), float(P["b"][i]), float(P["m"][i]), bool(P["nozzle"][i]),
                           float(P["d"][i]), float(P["cd"][i]), meta["r_lam"]).component()
        kw: dict[str, Any] = {"vessel": v, "thermal": meta["thermal"], "T0": float(P["T0"][i]),
                              "ambient": float(P["ambient"][i]), "gas": "ideal", "fluid": meta["fluid"],
                              "h_out": float(P["h_out"][i]), "T_wall0": float(P["T_wall0"][i]), "rtol": rtol,
                              meta["port"]: comp}
        if "n" in P:
            kw["n"] = float(P["n"][i])
        if "t_max" in P:
            kw["t_max"] = float(P["t_max"][i])
        try:
            if meta["scenario"] == "charge":
                r = api.charge(float(P["p0"][i]), float(P["until"][i]), float(P["supply"][i]),
                               T_supply=float(P["T_supply"][i]), **kw)
            else:
                r = api.discharge(float(P["p0"][i]), float(P["until"][i]), float(P["back"][i]), **kw)
        except AirtankError:
            df.loc[i, "status"] = "failed"
            df.loc[i, "reached"] = False
            continue
        ch = [ph["t_end_s"] for ph in r.phases if ph["regime"] == "choked"]
        e = r.energy[0]
        row = {"time_s": r.time_s, "reached": r.reached, "status": "reached" if r.reached else "t_max",
               "p_end_Pa": r.final["p_Pa"], "T_end_K": r.final["T_K"], "m_end_kg": r.final["m_kg"],
               "Tw_end_K": r.final["Tw_K"], "T_min_K": float(r.T[0].min()), "T_max_K": float(r.T[0].max()),
               "t_choked_end_s": ch[0] if ch else 0.0, "Q_J": e["Q_J"],
               "energy_balance_error_J": e["energy_balance_error_J"],
               "mass_balance_error_kg": e["mass_balance_error_kg"]}
        for k_, val in row.items():
            df.loc[i, k_] = val
    return df


def batch_discharge(p0: Any, until: Any, back: Any = None, *, V: Any = None, vessel: Any = None, D: Any = None,
                    L: Any = None, wall: Any = None, orientation: Any = "horizontal", material: Any = "steel",
                    C: Any = None, b: Any = None, m: Any = None, d: Any = None, cd: Any = None,
                    nozzle: Any = False, outlet: Any = None, T0: Any = None, ambient: Any = None,
                    thermal: str | None = None, n: Any = None, h_out: Any = 5.0, fluid: str = "air",
                    t_max: Any = None, rtol: float = 1e-10, max_steps: int = 100_000, T_wall0: Any = None,
                    engine: str | None = None) -> Any:
    """Discharge many tanks at once (ideal gas, one component each) — the batch twin of
    :func:`airtank.discharge`; every numeric argument is an SI scalar or array, and they
    broadcast together to the cases (flattened in C order).

    Parameters
    ----------
    p0 : initial tank pressure [Pa abs]
    until : stop pressure [Pa abs], back < until < p0 per case
    back : back pressure [Pa abs] (default 101325 Pa)
    V : tank volume [m³] (heat-transfer: the default vessel of :func:`airtank.sim.tank.vessel_for_volume`);
        or ``vessel``: a :class:`~airtank.sim.tank.Vessel` / SPEC, or one per case; or ``D``, ``L``,
        ``wall`` [m] arrays with ``orientation`` and ``material`` (words or arrays of words)
    C, b, m : ISO 6358 sonic conductance [m³/(s·Pa)], critical pressure ratio, subsonic index (½);
        or ``d`` [m], ``cd`` [-]: an orifice (C = A C_d K; cd, b, m as :func:`~airtank.flow.components.Orifice`: 0.8, 0.528, 0.5) or, with
        ``nozzle=True`` (bool or per-case array), an isentropic nozzle; or ``outlet``: a component
        object / SPEC, or one per case
    T0, ambient : initial gas and ambient temperature [K] (default 293.15 K; one gives the other)
    T_wall0 : initial wall temperature [K] (heat-transfer; default the ambient)
    thermal : a model of the registry :mod:`airtank.sim.thermal` (isothermal | adiabatic |
        polytropic | polytropic-review, both with ``n`` [-] in [1, 2] | heat-transfer);
        None: the engine's default (``thermal.DEFAULTS["engine"]``, heat-transfer)
    h_out : outer heat-transfer coefficient [W/(m² K)]
    fluid : air | nitrogen (ideal gas)
    t_max : longest simulated time [s] (default 1000 time constants + 1 s, as the API)
    rtol : relative tolerance of the per-case error control (the engine's default 1e-10)
    engine : "python" (NumPy, the reference), "compiled" (the Numba kernel of
        :mod:`airtank.sim._compiled_batch`: ideal gas, adiabatic or heat-transfer; else NumPy)
        or "auto" (default, or ``$AIRTANK_ENGINE``: NumPy), see :mod:`airtank.sim.engine_choice`

    Returns
    -------
    pandas.DataFrame, one row per case: ``case, time_s, reached, status`` (reached | t_max |
    failed | condensing: a state at or below the dew line, which the single-run engine
    refuses), ``p_end_Pa, T_end_K, m_end_kg, Tw_end_K, T_min_K, T_max_K``, ``t_choked_end_s``
    (end of the first choked phase, also one entered later; 0 if never choked, time_s if
    choked to the end), ``Q_J`` (heat
    into the gas), ``energy_balance_error_J, mass_balance_error_kg`` (integration residuals of
    U₁ − U₀ = H_in − H_out + Q and of the mass), ``steps``.

    Raises InputError naming the first bad case (``case 3: until ... is not between ...``).

    >>> df = batch_discharge(10e5, 2e5, 1e5, V=[0.05, 0.1], C=1e-8, b=0.5, thermal="adiabatic")
    >>> [round(t, 3) for t in df["time_s"]], bool(df["reached"].all())
    ([64.809, 129.617], True)
    """
    kw = dict(V=V, vessel=vessel, D=D, L=L, wall=wall, orientation=orientation, material=material, C=C, b=b,
              m=m, d=d, cd=cd, nozzle=nozzle, component=outlet, T0=T0, ambient=ambient, T_supply=None,
              thermal=thermal, n=n, h_out=h_out, fluid=fluid, t_max=t_max, rtol=rtol, max_steps=max_steps,
              T_wall0=T_wall0, engine=engine)
    return _run("discharge", p0, until, back, kw)


def batch_charge(p0: Any, until: Any, supply: Any, *, T_supply: Any = None, V: Any = None, vessel: Any = None,
                 D: Any = None, L: Any = None, wall: Any = None, orientation: Any = "horizontal",
                 material: Any = "steel", C: Any = None, b: Any = None, m: Any = None, d: Any = None,
                 cd: Any = None, nozzle: Any = False, inlet: Any = None, T0: Any = None, ambient: Any = None,
                 thermal: str | None = None, n: Any = None, h_out: Any = 5.0, fluid: str = "air",
                 t_max: Any = None, rtol: float = 1e-10, max_steps: int = 100_000, T_wall0: Any = None,
                 engine: str | None = None) -> Any:
    """Charge many tanks at once from a supply — the batch twin of :func:`airtank.charge`.

    Parameters as :func:`batch_discharge`, with ``supply`` [Pa abs] (p0 < until < supply),
    ``T_supply`` [K] (default ambient) and ``inlet`` for the component; the inlet jet
    (forced convection while filling) has the API's effective diameter d√C_d (nozzle) or
    √(4C/(πK)).

    >>> df = batch_charge(1e5, 5e5, 8e5, V=0.05, C=[1e-8, 2e-8], b=0.3, thermal="isothermal")
    >>> [round(t, 3) for t in df["time_s"]]
    [25.722, 12.861]
    """
    kw = dict(V=V, vessel=vessel, D=D, L=L, wall=wall, orientation=orientation, material=material, C=C, b=b,
              m=m, d=d, cd=cd, nozzle=nozzle, component=inlet, T0=T0, ambient=ambient, T_supply=T_supply,
              thermal=thermal, n=n, h_out=h_out, fluid=fluid, t_max=t_max, rtol=rtol, max_steps=max_steps,
              T_wall0=T_wall0, engine=engine)
    return _run("charge", p0, until, supply, kw)
