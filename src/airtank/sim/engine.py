"""Core of the valve–tank–valve engine: tanks and reservoirs joined by flow components.

Each tank carries mass m, gas temperature T and wall temperature T_w.  The balances are
(review eqs. 39–45 generalised to a full energy balance):

.. math::

    \\dot m = \\sum_{in} q_j - \\sum_{out} q_j, \\qquad
    \\frac{d(m u)}{dt} = \\sum_{in} q_j h_{up,j} - \\sum_{out} q_j h + \\dot Q

    m c_v \\dot T = \\sum_{in} q_j (h_{up,j}-u) - \\sum_{out} q_j (h-u)
                   - m \\Bigl(\\frac{\\partial u}{\\partial \\rho}\\Bigr)_T \\frac{\\dot m}{V} + \\dot Q

with ρ = m/V and (∂u/∂ρ)_T = 0 for the ideal gas.  Thermal models (the registry
:mod:`airtank.sim.thermal`; the rates are the kernel's, :mod:`airtank.sim.physics`):

* ``isothermal``: T = T0 (the heat that keeps it so is reported);
* ``adiabatic``: Q̇ = 0 (the full energy balance — not a polytrope with n = κ when
  charging: the entering enthalpy raises T, see docs/seed-equations.md on eq. 54);
* ``polytropic``: the control-volume polytrope m Ṫ = Σ q_in (n T_in − T) − q_out (n − 1) T
  (n = κ adiabatic, n = 1 isothermal for the ideal gas; the heat that makes the balance
  hold is reported);
* ``polytropic-review``: p/ρⁿ = const of the tank gas, also while charging (the review's
  form, eqs. 41–45, 53);
* ``heat-transfer``: Q̇ = h_i A_i (T_w − T), m_w c_w Ṫ_w = h_o A_o (T_amb − T_w) − Q̇
  (:mod:`airtank.thermo.heat`).

Integration: SciPy ``solve_ivp`` (DOP853, rtol 1e-10 by default) with events at every
choked/subsonic/laminar switch of every component and at the stop pressure.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from .. import params
from ..errors import ConvergenceError, InputError, ModelRangeError
from ..flow.protocol import as_component
from . import physics
from . import thermal as _thermal
from .tank import Vessel

if TYPE_CHECKING:
    from ..flow.protocol import KZ, FlowComponent

#: the engine's thermal models, from the registry (:mod:`airtank.sim.thermal`)
THERMAL = _thermal.names("engine")

#: right-hand-side evaluations after which DOP853 hands a (stiff) run to LSODA
STIFF_CALLS = 20_000


class _TooStiff(Exception):
    pass


@dataclass
class TankNode:
    """A tank in the network: volume [m³], initial pressure [Pa abs] and gas temperature
    [K], vessel, name, and the initial wall temperature ``Tw0`` [K] of a model with a wall
    (default: the tank's initial gas temperature T0, the engine's rule before ``T_wall0``
    existed, which the applications' and fits' networks state in their assumptions; the
    public workflows, :func:`airtank.discharge` and the others, pass ``Tw0`` explicitly,
    the ambient unless ``T_wall0`` is given)."""

    V: float
    p0: float
    T0: float
    vessel: Vessel | None = None
    name: str = "tank"
    Tw0: float | None = None


@dataclass
class Reservoir:
    """A boundary at fixed pressure [Pa abs] and temperature [K] (supply, atmosphere)."""

    p: float
    T: float
    name: str = "reservoir"


@dataclass
class Link:
    """A component between node ``a`` and node ``b`` (indices into tanks + reservoirs)."""

    a: int
    b: int
    component: FlowComponent
    name: str = "link"

    def __post_init__(self) -> None:
        # any object with qm (and to_dict) works: the protocol's adapter supplies the rest
        self.component = as_component(self.component, self.name)


@dataclass
class Stop:
    """Terminal condition: tank ``tank`` reaches pressure ``p`` [Pa abs]."""

    tank: int
    p: float


@dataclass
class Network:
    tanks: list[TankNode]
    reservoirs: list[Reservoir]
    links: list[Link]
    gas: Any
    thermal: str = _thermal.DEFAULTS["engine"]
    n: float | None = None
    T_amb: float = 293.15
    h_out: float = 5.0
    #: wall model of a thermal model with a wall: "lumped" (one temperature), "1d" (radial
    #: conduction through the thickness, :data:`airtank.sim.tank.WALL_NODES` nodes) or
    #: "auto" (:func:`run` keeps the lumped wall unless the conduction drop it neglects,
    #: q t/k = Bi (T_w − T), exceeds :data:`airtank.sim.tank.WALL_DT_LIMIT_K`)
    wall: str = "auto"

    def node_is_tank(self, i: int) -> bool:
        return i < len(self.tanks)


@dataclass
class RawRun:
    t: np.ndarray
    y: np.ndarray
    sol: Any
    t_events: list[np.ndarray]
    stopped: bool
    status: str
    net: Network
    rhs_calls: int = 0
    #: conduction drop across the wall of the lumped-wall run [K] (:func:`wall_drop`)
    wall_dT: float = 0.0


class Model:
    """Right-hand side and helpers for a :class:`Network` (state: m, T, T_w per tank, then
    cumulative H_in, H_out, Q, m_in, m_out, W_in, W_out per tank).  The rates of each tank
    come from its thermal model (:mod:`airtank.sim.thermal`) and the kernel
    (:mod:`airtank.sim.physics`); nothing is written into the gas backend or the
    components during a run."""

    NS = 3  # m, T, Tw (the inner surface of a 1-D wall)
    NC = 7  # H_in, H_out, Q, m_in, m_out, W_in, W_out (flow work p/ρ·dm)
    # then, with the 1-D wall, nodes 1 … N−1 of each tank's wall (outer surface last)

    def __init__(self, net: Network) -> None:
        name = _thermal.resolve(net.thermal)
        tm = _thermal.get(name)
        if tm.needs_n:
            if net.n is None:
                raise InputError(f"thermal model '{name}' needs the polytropic index n (e.g. --n 1.3)", param="n")
            _thermal.check_n(net.n)
        params.parse("h_out", net.h_out)
        params.parse("ambient", net.T_amb)
        self.net = net
        self.tm = tm
        self.n_poly = float(net.n) if net.n is not None else 1.0
        g = net.gas
        self.nt = len(net.tanks)
        self.res_h = [g.h_pT(r.p, r.T) for r in net.reservoirs]
        self.res_pv = [r.p / g.rho(r.p, r.T) for r in net.reservoirs]
        self.real = g.name != "ideal"
        # (κ, Z) of the reservoirs, passed to the components that use them (nozzles)
        self.res_kz: list[tuple[float, float]] = []
        for r in net.reservoirs:
            if self.real:
                rho_r = g.rho(r.p, r.T)
                self.res_kz.append((g.kappa(r.p, r.T), r.p / (rho_r * g.R * r.T)))
            else:
                self.res_kz.append((g.kappa(r.p, r.T), 1.0))
        self.rho0 = [g.rho(t_.p0, t_.T0) for t_ in net.tanks]
        self.calls = 0
        self.bad_trials = 0
        self.vessels = [tk.vessel for tk in net.tanks]
        # real gas: the end states' (κ, Z) go to the components (the nozzles use them; the
        # others ignore them); for the ideal gas they follow from the gas itself
        self.kz_links = [self.real] * len(net.links)
        self.jet_d = [lk.component.jet_diameter for lk in net.links] if tm.has_wall else [0.0] * len(net.links)
        # wall data per tank (heat-transfer): natural-convection length, vessel diameter (the
        # jets' length scale), inner/outer area, wall heat capacity m c
        self.wall: list[tuple[float, float, float, float, float] | None] = []
        for i, v in enumerate(self.vessels):
            if not tm.needs_vessel:
                self.wall.append(None)
                continue
            if v is None:
                raise InputError(f"tank '{net.tanks[i].name}' needs a vessel geometry for the {name} model",
                                 param="vessel")
            self.wall.append((v.L_char, v.D, v.A_inner, v.A_outer, v.wall_mass * v.wall_cp))
        # the 1-D wall: capacities and conductances of its nodes per tank
        self.nw = 1
        self.wall_CG: list[tuple[np.ndarray, np.ndarray]] = []
        if tm.has_wall and net.wall == "1d":
            from .tank import WALL_NODES, wall_nodes

            self.nw = WALL_NODES
            for v in self.vessels:
                C, G = wall_nodes(v, WALL_NODES)  # type: ignore[arg-type]
                self.wall_CG.append((np.array(C), np.array(G)))
        self.xw0 = (self.NS + self.NC) * self.nt  # first extra wall node in the state

    def wall_index(self, i: int) -> list[int]:
        """State indices of the wall nodes of tank i, inner surface first."""
        extra = [self.xw0 + (self.nw - 1) * i + j for j in range(self.nw - 1)]
        return [3 * i + 2, *extra]

    # -- state helpers ------------------------------------------------------------------
    def y0(self) -> np.ndarray:
        y = []
        for i, tk in enumerate(self.net.tanks):
            if self.tm.has_wall:
                Tw0 = tk.T0 if tk.Tw0 is None else tk.Tw0
            else:
                Tw0 = self.net.T_amb
            y += [self.rho0[i] * tk.V, tk.T0, Tw0]
        y += [0.0] * (self.NC * self.nt)
        for i in range(self.nt):
            y += [y[3 * i + 2]] * (self.nw - 1)
        return np.array(y, dtype=float)

    def _T(self, i: int, rho: float, T_state: float) -> float:
        """Gas temperature of tank i: imposed by a fixed-T model, else the state."""
        if not self.tm.fixed_T:
            return T_state
        tk = self.net.tanks[i]
        return float(self.tm.imposed_T(self.net.gas, rho, tk.T0, tk.p0, self.rho0[i], self.n_poly))

    def tank_state(self, y: np.ndarray, i: int) -> tuple[float, float, float, float]:
        """(p, T, rho, Tw) of tank i from the state vector."""
        tk = self.net.tanks[i]
        m, Tw = y[3 * i], y[3 * i + 2]
        rho = m / tk.V
        if not rho > 0.0:
            raise ModelRangeError(f"tank '{tk.name}' state left the physical range (m = {m:g} kg)")
        T = self._T(i, rho, y[3 * i + 1])
        if not T > 0.0:
            raise ModelRangeError(f"tank '{tk.name}' state left the physical range (m = {m:g} kg, T = {T:g} K)")
        if self.tm.fixed_T:
            return float(self.tm.imposed_p(self.net.gas, rho, T, tk.p0, self.rho0[i], self.n_poly)), T, rho, Tw
        return self.net.gas.pressure(rho, T), T, rho, Tw

    def pressures(self, y: np.ndarray) -> list[float]:
        return [self.tank_state(y, i)[0] for i in range(self.nt)]

    def node_pT(self, y: np.ndarray, j: int) -> tuple[float, float]:
        if j < self.nt:
            p, T, _, _ = self.tank_state(y, j)
            return p, T
        r = self.net.reservoirs[j - self.nt]
        return r.p, r.T

    def states(self, y: np.ndarray) -> list[tuple[float, float, float, float]]:
        """(p, T, rho, Tw) of every tank."""
        return [self.tank_state(y, i) for i in range(self.nt)]

    def _kz(self, j: int, p: float, T: float, rho: float, kappa: float | None = None) -> tuple[float, float]:
        """(κ, Z) of node j at (p, T, ρ): a reservoir's are fixed; a real-gas tank's κ is
        cp/cv (``kappa`` when the caller has it, else from the backend) and Z = p/(ρRT)."""
        g = self.net.gas
        if j >= self.nt:
            return self.res_kz[j - self.nt]
        if not self.real:
            return g.kappa(p, T), 1.0
        if kappa is None:
            _p, _u, _h, cv, _d, cp = g.props_cp(rho, T)
            kappa = cp / cv
        return kappa, p / (rho * g.R * T)

    def _qm(self, li: int, pa: float, Ta: float, pb: float, Tb: float, kz: KZ | None) -> float:
        return float(self.net.links[li].component.qm(pa, Ta, pb, Tb, self.net.gas, kz=kz))

    def link_flows(self, t: float, y: np.ndarray,
                   states: list[tuple[float, float, float, float]] | None = None) -> list[float]:
        """Signed mass flow of every link at state y [kg/s]."""
        st = self.states(y) if states is None else states
        nt = self.nt
        out = []
        for li, lk in enumerate(self.net.links):
            ends = []
            for j in (lk.a, lk.b):
                if j < nt:
                    p, T, rho, _ = st[j]
                else:
                    r = self.net.reservoirs[j - nt]
                    p, T, rho = r.p, r.T, 0.0
                ends.append((p, T, rho, j))
            (pa, Ta, ra, ja), (pb, Tb, rb, jb) = ends
            kz = (self._kz(ja, pa, Ta, ra), self._kz(jb, pb, Tb, rb)) if self.kz_links[li] else None
            out.append(self._qm(li, pa, Ta, pb, Tb, kz))
        return out

    # -- right-hand side ------------------------------------------------------------------
    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        self.calls += 1
        net = self.net
        g = net.gas
        nt = self.nt
        tm = self.tm
        dy = np.zeros_like(y)
        need_cp = tm.has_wall or self.real
        st = []
        for i in range(nt):
            tk = net.tanks[i]
            m, Tw = y[3 * i], y[3 * i + 2]
            rho = m / tk.V
            if not rho > 0.0:
                self.bad_trials += 1
                return np.full_like(y, np.nan)
            try:
                T = self._T(i, rho, y[3 * i + 1])
                if not (T > 1.0 and Tw > 1.0):
                    # a trial step of the explicit solver overshot (the gas, or the wall's inner
                    # surface of a stiff 1-D wall): NaN makes it reject the step
                    self.bad_trials += 1
                    return np.full_like(y, np.nan)
                if need_cp:
                    p, u, h, cv, dudrho, cp = g.props_cp(rho, T)
                else:
                    p, u, h, cv, dudrho = g.props(rho, T)
                    cp = 0.0
            except ModelRangeError:
                self.bad_trials += 1
                return np.full_like(y, np.nan)
            st.append((p, T, rho, Tw, u, h, cv, dudrho, m, cp))
        dm = [0.0] * nt
        dH = [0.0] * nt
        Hin = [0.0] * nt
        Hout = [0.0] * nt
        qin = [0.0] * nt
        qout = [0.0] * nt
        Win = [0.0] * nt
        Wout = [0.0] * nt
        nu_jet = [0.0] * nt
        J = [0.0] * nt
        qTin = [0.0] * nt
        for li, lk in enumerate(net.links):
            if lk.a < nt:
                sa = st[lk.a]
                pa, Ta, ha, pva = sa[0], sa[1], sa[5], sa[0] / sa[2]
            else:
                r = net.reservoirs[lk.a - nt]
                pa, Ta, ha, pva = r.p, r.T, self.res_h[lk.a - nt], self.res_pv[lk.a - nt]
            if lk.b < nt:
                sb = st[lk.b]
                pb, Tb, hb, pvb = sb[0], sb[1], sb[5], sb[0] / sb[2]
            else:
                r = net.reservoirs[lk.b - nt]
                pb, Tb, hb, pvb = r.p, r.T, self.res_h[lk.b - nt], self.res_pv[lk.b - nt]
            kz = None
            if self.kz_links[li]:  # real gas: κ = cp/cv of the states just evaluated
                ka = st[lk.a][9] / st[lk.a][6] if lk.a < nt else None
                kb = st[lk.b][9] / st[lk.b][6] if lk.b < nt else None
                kz = (self._kz(lk.a, pa, Ta, st[lk.a][2] if lk.a < nt else 0.0, ka),
                      self._kz(lk.b, pb, Tb, st[lk.b][2] if lk.b < nt else 0.0, kb))
            q = self._qm(li, pa, Ta, pb, Tb, kz)
            if q == 0.0:
                continue
            hup = ha if q > 0 else hb
            pvup = pva if q > 0 else pvb
            Tup = Ta if q > 0 else Tb
            src, dst = (lk.a, lk.b) if q > 0 else (lk.b, lk.a)
            aq = abs(q)
            if src < nt:
                dm[src] -= aq
                dH[src] -= aq * hup
                Hout[src] += aq * hup
                qout[src] += aq
                Wout[src] += aq * pvup
            if dst < nt:
                dm[dst] += aq
                dH[dst] += aq * hup
                Hin[dst] += aq * hup
                qin[dst] += aq
                qTin[dst] += aq * Tup
                Win[dst] += aq * pvup
                if self.jet_d[li] > 0.0:
                    # the jet's momentum flux once expanded to the tank pressure; κ of the
                    # upstream state (a tank's cp/cv, a reservoir's fixed κ)
                    k_up = st[src][9] / st[src][6] if src < nt else self.res_kz[src - nt][0]
                    p_up, p_dn = (pa, pb) if q > 0 else (pb, pa)
                    J[dst] += physics.jet_momentum(aq, pvup, k_up, p_up, p_dn, self.jet_d[li])
        c0 = 3 * nt
        for i in range(nt):
            p, T, rho, Tw, u, h, cv, dudrho, m, cp = st[i]
            tk = net.tanks[i]
            if J[i] > 0.0:
                nu_jet[i] = physics.jet_stirred_nusselt(J[i], rho, T, cp, g.fluid)
            dTdt = 0.0
            if tm.fixed_T:
                dTdt = tm.imposed_T_rate(g, rho, T, dm[i] / tk.V, tk.T0, tk.p0, self.rho0[i], self.n_poly)
            dT, dTw, Q = tm.rates(m, tk.V, T, Tw, rho, u, cv, dudrho, cp, dm[i], dH[i], qin[i], qout[i], qTin[i],
                                  dTdt, nu_jet[i], self.wall[i], net.h_out, net.T_amb, g.fluid, self.n_poly)
            dy[3 * i] = dm[i]
            dy[3 * i + 1] = dT
            if self.nw > 1:
                idx = self.wall_index(i)
                C, G = self.wall_CG[i]
                dy[idx] = physics.wall_conduction_rates(y[idx], Q, net.h_out, self.wall[i][3],  # type: ignore[index]
                                                        net.T_amb, C, G)
            else:
                dy[3 * i + 2] = dTw
            k = c0 + self.NC * i
            dy[k] = Hin[i]
            dy[k + 1] = Hout[i]
            dy[k + 2] = Q
            dy[k + 3] = qin[i]
            dy[k + 4] = qout[i]
            dy[k + 5] = Win[i]
            dy[k + 6] = Wout[i]
        return dy

    # -- events -------------------------------------------------------------------------
    def regime_events(self) -> list[Any]:
        evs = []
        for li, lk in enumerate(self.net.links):
            comp = lk.component
            for kind in ("b", "lam"):
                if kind == "lam" and comp.r_lam >= 1.0:
                    continue

                def ev(t: float, y: np.ndarray, lk: Link = lk, kind: str = kind) -> float:
                    pa, Ta = self.node_pT(y, lk.a)
                    pb, _ = self.node_pT(y, lk.b)
                    hi, lo = (pa, pb) if pa >= pb else (pb, pa)
                    if kind == "b":
                        return lo - lk.component.critical(hi, Ta, self.net.gas) * hi
                    return lo - lk.component.r_lam * hi

                ev.terminal = False  # type: ignore[attr-defined]
                ev.link = li  # type: ignore[attr-defined]
                ev.kind = kind  # type: ignore[attr-defined]
                evs.append(ev)
        return evs


WALLS = ("auto", "lumped", "1d")


def wall_drop(raw: RawRun) -> float:
    """The conduction drop across a tank wall of a run [K] (largest over the tanks):
    ΔT_wall = q̄ t_w/k_w with q̄ = |Q|/(A_i t_end) the run's mean gas-side heat flux — the
    mean Bi·|T_w − T|, Bi = h̄_i t_w/k_w with the mean h of the run
    (:func:`airtank.sim.tank.wall_drop_of`, the batch engine's rule too).  0 for a model
    without a wall or a run of zero length."""
    from .tank import wall_drop_of

    model = Model(raw.net)
    t_end = float(raw.t[-1])
    if not model.tm.has_wall or not t_end > 0.0:
        return 0.0
    worst = 0.0
    for i, v in enumerate(model.vessels):
        Q = float(raw.y[3 * model.nt + Model.NC * i + 2, -1])
        if v is not None and np.isfinite(Q):
            worst = max(worst, float(wall_drop_of(Q, t_end, v.A_inner, v.wall, v.material)))
    return worst


def run(net: Network, t_max: float, stop: Stop | None = None, *, rtol: float = 1e-10,
        atol_scale: float = 1e-12, max_step: float = math.inf, equilibrium: bool | str = False,
        tau: float = 1.0, engine: str | None = None) -> RawRun:
    """Integrate a network until ``stop`` (terminal), ``t_max`` or equilibrium (relative mass
    rate below 1e-9 per time scale ``tau`` [s]).  ``engine``: "python" (the reference),
    "compiled" (:mod:`airtank.sim._compiled`, where it covers the network: the lumped wall
    only) or "auto" (default, or ``$AIRTANK_ENGINE``; the Python path for a single run): see
    :mod:`airtank.sim.engine_choice`.

    The wall (a thermal model with a wall): ``net.wall = "auto"`` runs the lumped wall and
    repeats the run with the 1-D wall when the conduction drop the lumped wall neglects
    (:func:`wall_drop`) exceeds :data:`airtank.sim.tank.WALL_DT_LIMIT_K`; the returned
    run's ``net.wall`` says which it is and ``wall_dT`` the lumped run's drop [K]."""
    import dataclasses

    from .tank import WALL_DT_LIMIT_K

    if net.wall not in WALLS:
        raise InputError(f"unknown wall model {net.wall!r}: use {', '.join(WALLS)}", param="wall")
    kw = {"rtol": rtol, "atol_scale": atol_scale, "max_step": max_step, "equilibrium": equilibrium, "tau": tau,
          "engine": engine}
    if net.wall != "auto":
        raw = _run_one(net, t_max, stop, **kw)  # type: ignore[arg-type]
        raw.wall_dT = wall_drop(raw) if net.wall == "lumped" else math.nan
        return raw
    raw = _run_one(dataclasses.replace(net, wall="lumped"), t_max, stop, **kw)  # type: ignore[arg-type]
    dT = wall_drop(raw)
    raw.wall_dT = dT
    if dT <= WALL_DT_LIMIT_K:
        return raw
    raw = _run_one(dataclasses.replace(net, wall="1d"), t_max, stop, **kw)  # type: ignore[arg-type]
    raw.wall_dT = dT
    return raw


def _run_one(net: Network, t_max: float, stop: Stop | None = None, *, rtol: float = 1e-10,
             atol_scale: float = 1e-12, max_step: float = math.inf, equilibrium: bool | str = False,
             tau: float = 1.0, engine: str | None = None) -> RawRun:
    from ._ode import solver_for

    model = Model(net)
    from .engine_choice import choose

    if choose(net, equilibrium, engine):
        from . import _compiled

        try:
            raw_c = _compiled.run(net, t_max, stop, rtol, atol_scale, max_step, STIFF_CALLS, model)
        except (ModelRangeError, InputError):
            raise
        except (ValueError, ZeroDivisionError, FloatingPointError, ConvergenceError):
            raw_c = None  # the reference path decides (and words the error)
        if raw_c is not None:
            return raw_c
    y0 = model.y0()
    nt = model.nt
    scale = np.ones_like(y0)
    for i, tk in enumerate(net.tanks):
        scale[3 * i] = max(y0[3 * i], 1e-9)
        scale[3 * i + 1] = tk.T0
        scale[model.wall_index(i)] = tk.T0
    c0 = 3 * nt
    for i in range(nt):
        k = c0 + Model.NC * i
        m0 = max(y0[3 * i], 1e-9)
        scale[k:k + 3] = m0 * 3e5
        scale[k + 3:k + 5] = m0
        scale[k + 5:k + 7] = m0 * 1e5
    atol = np.maximum(scale * atol_scale, 1e-300)
    events = model.regime_events()
    if stop is not None:
        def ev_stop(t: float, y: np.ndarray) -> float:
            return model.tank_state(y, stop.tank)[0] - stop.p

        ev_stop.terminal = True  # type: ignore[attr-defined]
        events.append(ev_stop)
    if equilibrium == "pressure":
        # mechanical equilibrium: every component sees |Δp| < 1e-9·p (the wall may still be
        # warming the gas, which would take hours of simulated time and change nothing else)
        def ev_eq(t: float, y: np.ndarray) -> float:
            worst = 0.0
            for lk in net.links:
                pa, _ = model.node_pT(y, lk.a)
                pb, _ = model.node_pT(y, lk.b)
                worst = max(worst, abs(pa - pb) / max(pa, pb))
            return worst - 1e-9

        ev_eq.terminal = True  # type: ignore[attr-defined]
        ev_eq.direction = -1  # type: ignore[attr-defined]
        events.append(ev_eq)
    elif equilibrium:
        def ev_eq(t: float, y: np.ndarray) -> float:
            d = model.rhs(t, y)
            rate = max(abs(d[3 * i]) / max(y[3 * i], 1e-30) for i in range(nt))
            return rate * tau - 1e-9

        ev_eq.terminal = True  # type: ignore[attr-defined]
        ev_eq.direction = -1  # type: ignore[attr-defined]
        events.append(ev_eq)
    sol = None
    # DOP853 (explicit, 8th order) for the usual non-stiff runs; LSODA (switches to BDF when
    # stiff) first for runs to equilibrium, where the fast flow near Δp → 0 meets the slow
    # thermal relaxation of the wall, and as the fallback when DOP853 fails or needs more
    # than STIFF_CALLS right-hand-side evaluations (small volumes behind large valves).
    methods = ("LSODA", "DOP853", "Radau") if equilibrium else ("DOP853", "LSODA", "Radau")
    for method in methods:
        budget = STIFF_CALLS if method == "DOP853" else None

        def fun(t: float, y: np.ndarray, budget: int | None = budget) -> np.ndarray:
            if budget is not None and model.calls > budget:
                raise _TooStiff
            return model.rhs(t, y)

        model.calls = 0
        try:  # (DOP853 is SciPy's, ported to NumPy: a plain run imports no SciPy, issue 13)
            sol = solver_for(method)(fun, (0.0, t_max), y0, method=method, rtol=max(rtol, 1e-12),
                            atol=atol, dense_output=True, events=events, max_step=max_step)
        except _TooStiff:
            sol = None
            continue
        except (ModelRangeError, InputError):
            raise
        except (ValueError, ZeroDivisionError, FloatingPointError) as exc:
            raise ModelRangeError(f"gas state left the backend's range during the run: {exc}") from None
        if sol.status >= 0 and np.all(np.isfinite(sol.y[:, -1])):
            break
    if sol is None:
        raise ConvergenceError("the integration failed with every method (the problem is too stiff)")
    if sol.status < 0 or not np.all(np.isfinite(sol.y[:, -1])):
        raise ConvergenceError(f"the integration failed: {sol.message} (a state may have left the gas "
                               "model's range: check temperatures and pressures)")
    stopped = sol.status == 1
    return RawRun(sol.t, sol.y, sol.sol, list(sol.t_events), stopped, f"{method}: {sol.message}", net, model.calls)
