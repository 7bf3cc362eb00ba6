"""Compiled kernel (issue 13): the single-tank engine's right-hand side and its DOP853 loop
compiled by Numba, from the same functions as the Python path.

Nothing here is a second copy of a law.  At import this module tells Numba how to compile
the originals:

* the kernel's plain functions (:mod:`airtank.sim.physics`, the thermal models' ``rates``
  of :mod:`airtank.sim.thermal`, :mod:`airtank.thermo.heat`, the flow laws of
  :mod:`airtank.flow.iso6358`, :mod:`airtank.flow.components` and
  :mod:`airtank.flow.isentropic`) are registered with ``numba.extending.register_jitable``:
  a compiled caller compiles the function object itself;
* the gas backends (:class:`~airtank.gas.base.IdealGas`, :class:`~airtank.gas.fast.FastGas`)
  and the components (:class:`~airtank.flow.components.Nozzle`,
  :class:`~airtank.flow.components.ISO6358`) get Numba types (``typeof_impl``): a gas is an
  empty value whose constants (R, c_v, …) are compile-time attributes of its type, with the
  backend's own methods (``IdealGas.props_cp``; for the fitted EOS the generated
  straight-line ``props_cp`` of :func:`airtank.gas.fast._compile`); a component is a struct of
  its parameters (unboxed from the object) whose methods are the class's own (``Nozzle.qm``,
  ``_q``, ``_G``, ``_kz``, ``critical``; ``ISO6358.qm``).

The loop below (:func:`_integrate`) is the single-run engine's integration
(:func:`airtank.sim.engine.run`: SciPy's ``solve_ivp`` DOP853 with dense output, its
regime events and the terminal stop event) step for step: SciPy's initial step, error
norm, step controller and 7th-order dense output, and the events located on the dense
output of the step where they change sign, so that a compiled run takes the same steps as
the reference one and their traces agree to rounding (tests/test_compiled.py).  The RHS
mirrors :meth:`airtank.sim.engine.Model.rhs` for one tank, one reservoir and one link.

Coverage (else :func:`run` returns None and the engine runs the Python path): one tank, one
reservoir and one link between them; thermal models ``adiabatic`` and ``heat-transfer``
(lumped wall); the ideal gas or the fitted EOS; an ISO 6358 component (orifice) without
cracking pressure or a nozzle; no equilibrium stop.  A run that needs more than
``engine.STIFF_CALLS`` right-hand sides also goes back to the Python path (LSODA).

Numba caches the compiled code on disk (``cache=True``): next to this file, or under
``NUMBA_CACHE_DIR`` — set here to the user's cache directory when the package directory is
not writable (an installed package).
"""

from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

_here = Path(__file__).resolve().parent
if "NUMBA_CACHE_DIR" not in os.environ and not os.access(_here, os.W_OK):
    _base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    try:
        os.makedirs(os.path.join(_base, "airtank", "numba"), exist_ok=True)
        os.environ["NUMBA_CACHE_DIR"] = os.path.join(_base, "airtank", "numba")
    except OSError:
        os.environ["NUMBA_CACHE_DIR"] = os.path.join(tempfile.gettempdir(), "airtank-numba")

import numba  # noqa: E402
from numba import types  # noqa: E402
from numba.core import cgutils  # noqa: E402
from numba.extending import (  # noqa: E402
    NativeValue,
    make_attribute_wrapper,
    models,
    overload,
    overload_attribute,
    overload_method,
    register_jitable,
    register_model,
    typeof_impl,
    unbox,
)

from ..errors import ConvergenceError, InputError  # noqa: E402
from ..flow import components as _components  # noqa: E402
from ..flow import isentropic as _isentropic  # noqa: E402
from ..flow import iso6358 as _iso6358  # noqa: E402
from ..flow.components import ISO6358, Nozzle  # noqa: E402
from ..gas.base import IdealGas  # noqa: E402
from ..gas.fast import FastGas  # noqa: E402
from ..thermo import heat as _heat  # noqa: E402
from . import physics, thermal  # noqa: E402

__all__ = ["THERMAL_IDS", "run", "supports"]

# ----------------------------------------------------------------- the gas backends
class GasType(types.Type):
    """Numba type of a gas backend: ``gkey`` = ("ideal", fluid, R, κ) or ("fast", fluid, range)."""

    def __init__(self, gkey: tuple[Any, ...]) -> None:
        self.gkey = gkey
        super().__init__(name=f"airtank_gas{gkey}")


def _gas_key(g: Any) -> tuple[Any, ...]:
    if type(g) is IdealGas:
        return ("ideal", g.fluid, float(g.R), float(g._k))
    return ("fast", g.fluid, g.range_name)


_GAS: dict[tuple[Any, ...], Any] = {}


def _gas_of(gkey: tuple[Any, ...]) -> Any:
    if gkey not in _GAS:
        _GAS[gkey] = IdealGas(gkey[1], gkey[3]) if gkey[0] == "ideal" else FastGas(gkey[1], gkey[2])
    return _GAS[gkey]


@typeof_impl.register(IdealGas)
@typeof_impl.register(FastGas)
def _typeof_gas(val: Any, c: Any) -> Any:
    return GasType(_gas_key(val))


@register_model(GasType)
class _GasModel(models.OpaqueModel):
    pass


@unbox(GasType)
def _unbox_gas(typ: Any, obj: Any, c: Any) -> Any:
    return NativeValue(c.context.get_dummy_value())


def _const_attr(name: str) -> None:
    def ov(g):  # type: ignore[no-untyped-def]
        if g.gkey[0] != "ideal" and name not in ("R", "name", "fluid"):
            return None
        v = getattr(_gas_of(g.gkey), name)
        return lambda g: v

    overload_attribute(GasType, name)(ov)


for _n in ("R", "cv", "cp", "_k", "name", "fluid"):
    _const_attr(_n)

_PCP: dict[tuple[Any, ...], Any] = {}


@overload_method(GasType, "props_cp")
def _ov_props_cp(g, rho, T):  # type: ignore[no-untyped-def]
    if g.gkey[0] == "ideal":
        f = register_jitable(IdealGas.props_cp)
        return lambda g, rho, T: f(g, rho, T)
    if g.gkey not in _PCP:
        # the fitted EOS's own generated props_cp (airtank.gas.fast._compile)
        _PCP[g.gkey] = numba.njit(_gas_of(g.gkey)._pcp)
    pcp = _PCP[g.gkey]
    return lambda g, rho, T: pcp(rho, T)


def _gas_method(name: str) -> None:
    ideal_fn = register_jitable(getattr(IdealGas, name))

    def ov(g, *args):  # type: ignore[no-untyped-def]
        if g.gkey[0] == "ideal":
            return lambda g, *args: ideal_fn(g, *args)

        def unreached(g, *args):  # type: ignore[no-untyped-def]
            # the fitted EOS's flashes are not compiled: the kernel always passes the
            # states' densities and (κ, Z), so the components never call these
            return math.nan

        return unreached

    overload_method(GasType, name)(ov)


for _n in ("rho", "kappa", "pressure"):
    _gas_method(_n)


# ----------------------------------------------------------------- the components
class NozzleType(types.Type):
    """Numba type of a :class:`~airtank.flow.components.Nozzle` (a struct of its parameters)."""

    def __init__(self) -> None:
        super().__init__(name="airtank_Nozzle")


class ISO6358Type(types.Type):
    """Numba type of an :class:`~airtank.flow.components.ISO6358` component."""

    def __init__(self) -> None:
        super().__init__(name="airtank_ISO6358")


def _struct_type(T: type, cls: type, fields: list[tuple[str, Any]]) -> None:
    # (module-level type classes: the on-disk cache compares the signatures' types by class)
    inst = T()

    @typeof_impl.register(cls)
    def _typeof(val: Any, c: Any) -> Any:
        return inst

    @register_model(T)
    class _M(models.StructModel):
        def __init__(self, dmm: Any, fe_type: Any) -> None:
            super().__init__(dmm, fe_type, fields)

    for name, _ in fields:
        make_attribute_wrapper(T, name, name)

    @unbox(T)
    def _unbox(typ: Any, obj: Any, c: Any) -> Any:
        s = cgutils.create_struct_proxy(typ)(c.context, c.builder)
        for name, ty in fields:
            a = c.pyapi.object_getattr_string(obj, name)
            setattr(s, name, c.unbox(ty, a).value)
            c.pyapi.decref(a)
        return NativeValue(s._getvalue())


def _make_ov(fn: Any, static: bool) -> Any:
    if static:
        def ov_s(self, *args):  # type: ignore[no-untyped-def]
            return lambda self, *args: fn(*args)
        return ov_s

    def ov(self, *args):  # type: ignore[no-untyped-def]
        return lambda self, *args: fn(self, *args)
    return ov


def _methods(T: Any, cls: type, names: tuple[str, ...]) -> None:
    for name in names:
        raw = cls.__dict__[name]
        static = isinstance(raw, staticmethod)
        fn = register_jitable(raw.__func__ if static else raw)
        overload_method(T, name)(_make_ov(fn, static))


_F8, _B = types.float64, types.boolean
_struct_type(NozzleType, Nozzle, [("A", _F8), ("r_lam", _F8), ("reverse", _B)])
_struct_type(ISO6358Type, ISO6358, [("C", _F8), ("b", _F8), ("m", _F8), ("dp_crack", _F8), ("r_lam", _F8),
                                    ("reverse", _B)])
_methods(NozzleType, Nozzle, ("qm", "_q", "_G", "_kz", "critical"))
_methods(ISO6358Type, ISO6358, ("qm", "critical"))

_MODULES = (_iso6358, _components, _isentropic, physics, _heat)
_JITABLE_FNS = (_iso6358.phi_scalar, _iso6358.signed_mass_flow_scalar, _components.nozzle_mass_flow,
           _components.critical_ratio, _isentropic._local, _isentropic._gamma, _isentropic._march,
           _isentropic._nudge, _isentropic._start, _isentropic._exponent, _isentropic._throat,
           _isentropic._critical, _isentropic._at_pressure, _isentropic.isentropic_flux,
           _isentropic.critical_state, physics.gas_temperature_rate, physics.wall_heat,
           physics.wall_temperature_rate, physics.h_inner_jets, physics.jet_nusselt,
           physics.jet_momentum, physics.jet_stirred_nusselt, _heat._pos,
           physics.heat_for_temperature_rate, _heat.viscosity, _heat.conductivity, _heat.nu_natural)
for _f in _JITABLE_FNS:
    register_jitable(_f)

#: (module, name, function) of everything compiled from a module attribute: a run whose
#: module attribute was replaced since (a patched law, e.g. bench_engine's diagnostic) goes to
#: the Python path, which reads the attribute at call time
_JITABLE = {id(f) for f in _JITABLE_FNS}
_COMPILED = [(mod, name, fn) for mod in _MODULES for name, fn in vars(mod).items() if id(fn) in _JITABLE]

_TR_AIR, _TR_N2 = _heat.transport("air"), _heat.transport("nitrogen")


@overload(_heat.transport)
def _ov_transport(fluid):  # type: ignore[no-untyped-def]
    # the table of airtank.thermo.heat, read at import (a dict does not compile)
    return lambda fluid: _TR_AIR if fluid == "air" else _TR_N2


@overload(_isentropic._fail)
def _ov_fail(code, a=0.0, b=0.0, c=0.0):  # type: ignore[no-untyped-def]
    def impl(code, a=0.0, b=0.0, c=0.0):  # type: ignore[no-untyped-def]
        if code <= 3:
            raise InputError("isentropic expansion: a pressure or temperature is out of range (compiled kernel)")
        raise ConvergenceError("isentropic expansion did not converge (compiled kernel)")
    return impl


#: the thermal models the compiled kernel covers, and their ids in it
THERMAL_IDS = {"adiabatic": 0, "heat-transfer": 1}
_rates_ad = register_jitable(thermal.get("adiabatic").rates)
_rates_ht = register_jitable(thermal.get("heat-transfer").rates)

# ----------------------------------------------------------------- right-hand side
# parameter vector P of a run
_V, _RP, _RT, _RH, _RPV, _RK, _RZ, _JET, _LN, _DV, _AI, _AO, _MC, _HO, _TA, _NP = range(16)
_NPAR = 16
_N = 10  # state: m, T, Tw, H_in, H_out, Q, m_in, m_out, W_in, W_out


@numba.njit(cache=True)
def _rhs(y: Any, dy: Any, gas: Any, comp: Any, P: Any, tank_a: bool, model: int, fluid: Any,
         real: bool) -> bool:
    """dy of the state y (engine.Model.rhs for one tank, one reservoir, one link); False for
    a state outside the physical range (the reference returns NaN: the step is rejected)."""
    V = P[_V]
    m, T, Tw = y[0], y[1], y[2]
    rho = m / V
    if not rho > 0.0 or not T > 1.0:
        for k in range(_N):
            dy[k] = math.nan
        return False
    p, u, h, cv, dudrho, cp = gas.props_cp(rho, T)
    if real:
        kz_t = (cp / cv, p / (rho * gas.R * T))
    else:
        kz_t = (gas.kappa(p, T), 1.0)
    kz_r = (P[_RK], P[_RZ])
    pr, Tr, hr, pvr = P[_RP], P[_RT], P[_RH], P[_RPV]
    if tank_a:
        q = comp.qm(p, T, pr, Tr, gas, (kz_t, kz_r))
    else:
        q = comp.qm(pr, Tr, p, T, gas, (kz_r, kz_t))
    dm = dH = Hin = Hout = qin = qout = Win = Wout = nu_jet = qTin = 0.0
    if q != 0.0:
        out_of_tank = (q > 0.0) == tank_a
        aq = abs(q)
        if out_of_tank:  # the tank is upstream
            dm = -aq
            dH = -aq * h
            Hout = aq * h
            qout = aq
            Wout = aq * p / rho
        else:
            dm = aq
            dH = aq * hr
            Hin = aq * hr
            qin = aq
            qTin = aq * Tr
            Win = aq * pvr
            if P[_JET] > 0.0:  # the reservoir upstream: its kappa, (p/rho), pressure
                J = physics.jet_momentum(aq, pvr, P[_RK], pr, p, P[_JET])
                nu_jet = physics.jet_stirred_nusselt(J, rho, T, cp, fluid)
    wall = (P[_LN], P[_DV], P[_AI], P[_AO], P[_MC])
    if model == 0:
        dT, dTw, Q = _rates_ad(m, V, T, Tw, rho, u, cv, dudrho, cp, dm, dH, qin, qout, qTin, 0.0, nu_jet, wall,
                               P[_HO], P[_TA], fluid, P[_NP])
    else:
        dT, dTw, Q = _rates_ht(m, V, T, Tw, rho, u, cv, dudrho, cp, dm, dH, qin, qout, qTin, 0.0, nu_jet, wall,
                               P[_HO], P[_TA], fluid, P[_NP])
    dy[0] = dm
    dy[1] = dT
    dy[2] = dTw
    dy[3] = Hin
    dy[4] = Hout
    dy[5] = Q
    dy[6] = qin
    dy[7] = qout
    dy[8] = Win
    dy[9] = Wout
    return True


@numba.njit(cache=True)
def _sample_flows(Y: Any, gas: Any, comp: Any, P: Any, tank_a: bool, real: bool) -> Any:
    """(p [Pa], signed link flow a → b [kg/s]) at the states Y (n, m): engine.Model.states
    and link_flows for one tank, one reservoir, one link (api._sample's loop)."""
    V = P[_V]
    m = Y.shape[1]
    p_out = np.empty(m)
    q_out = np.empty(m)
    kz_r = (P[_RK], P[_RZ])
    pr, Tr = P[_RP], P[_RT]
    for k in range(m):
        rho = Y[0, k] / V
        T = Y[1, k]
        p, _u, _h, cv, _d, cp = gas.props_cp(rho, T)
        if real:
            kz_t = (cp / cv, p / (rho * gas.R * T))
        else:
            kz_t = (gas.kappa(p, T), 1.0)
        if tank_a:
            q = comp.qm(p, T, pr, Tr, gas, (kz_t, kz_r))
        else:
            q = comp.qm(pr, Tr, p, T, gas, (kz_r, kz_t))
        p_out[k] = p
        q_out[k] = q
    return p_out, q_out


@numba.njit(cache=True)
def _events(y: Any, g: Any, gas: Any, comp: Any, P: Any, tank_a: bool, real: bool, n_lam: int,
            p_stop: float, has_stop: bool) -> None:
    """The engine's event functions at y: the link's choked/subsonic switch ("b"), its
    laminar band ("lam", if any) and the stop pressure (engine.Model.regime_events and
    engine.run's ev_stop), in that order."""
    V = P[_V]
    rho = y[0] / V
    T = y[1]
    p = gas.props_cp(rho, T)[0] if real else gas.pressure(rho, T)
    pr, Tr = P[_RP], P[_RT]
    if tank_a:
        pa, Ta, rhoa, pb = p, T, rho, pr
    else:
        pa, Ta, rhoa, pb = pr, Tr, pr / P[_RPV], p
    hi, lo = (pa, pb) if pa >= pb else (pb, pa)
    # the upstream density at (hi, Ta) — the node's own when hi is its pressure
    rho1 = rhoa if hi == pa else rhoa * hi / pa
    g[0] = lo - comp.critical(hi, Ta, gas, rho1) * hi
    k = 1
    if n_lam:
        g[1] = lo - comp.r_lam * hi
        k = 2
    if has_stop:
        g[k] = p - p_stop


# DOP853 (Hairer, Nørsett & Wanner), the coefficients SciPy ships
def _tableau() -> tuple[np.ndarray, ...]:
    from scipy.integrate._ivp import dop853_coefficients as c

    n = c.N_STAGES
    return (np.ascontiguousarray(c.A[:n, :n]), np.ascontiguousarray(c.B), np.ascontiguousarray(c.E3),
            np.ascontiguousarray(c.E5), np.ascontiguousarray(c.A[n + 1:]), np.ascontiguousarray(c.D))


@numba.njit(cache=True)
def _dense_at(yo: Any, F: Any, x: float, out: Any) -> None:
    n = yo.size
    for j in range(n):
        acc = 0.0
        for i in range(F.shape[0] - 1, -1, -1):
            acc += F[i, j]
            if (F.shape[0] - 1 - i) % 2 == 0:
                acc *= x
            else:
                acc *= 1.0 - x
        out[j] = acc + yo[j]


@numba.njit(cache=True)
def _integrate(y0: Any, atol: Any, rtol: float, t_max: float, max_step: float, gas: Any, comp: Any, P: Any,
               tank_a: bool, model: int, fluid: Any, real: bool, n_lam: int, p_stop: float, has_stop: bool,
               budget: int, A: Any, B: Any, E3: Any, E5: Any, AX: Any, D: Any) -> Any:
    n = _N
    ns = B.size  # 12 stages
    cap = 256
    ts = np.empty(cap)
    ys = np.empty((cap, n))
    Fs = np.empty((cap, 7, n))
    hs = np.empty(cap)
    ne = 1 + n_lam + (1 if has_stop else 0)
    tev = np.empty((ne, 64))
    nev = np.zeros(ne, dtype=np.int64)
    K = np.empty((16, n))
    y = y0.copy()
    f = np.empty(n)
    calls = 1
    _rhs(y, f, gas, comp, P, tank_a, model, fluid, real)
    # SciPy's select_initial_step (order 7)
    sc = np.empty(n)
    d0 = 0.0
    d1 = 0.0
    for j in range(n):
        sc[j] = atol[j] + abs(y[j]) * rtol
        d0 += (y[j] / sc[j]) ** 2
        d1 += (f[j] / sc[j]) ** 2
    d0 = math.sqrt(d0 / n)
    d1 = math.sqrt(d1 / n)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, t_max)
    y1 = np.empty(n)
    f1 = np.empty(n)
    for j in range(n):
        y1[j] = y[j] + h0 * f[j]
    _rhs(y1, f1, gas, comp, P, tank_a, model, fluid, real)
    calls += 1
    d2 = 0.0
    for j in range(n):
        d2 += ((f1[j] - f[j]) / sc[j]) ** 2
    d2 = math.sqrt(d2 / n) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 8.0)
    h_abs = min(100.0 * h0, h1, t_max, max_step)
    t = 0.0
    ts[0] = 0.0
    ys[0] = y
    nstep = 0
    g = np.empty(ne)
    g_new = np.empty(ne)
    g1 = np.empty(ne)
    _events(y, g, gas, comp, P, tank_a, real, n_lam, p_stop, has_stop)
    ynew = np.empty(n)
    fnew = np.empty(n)
    tmp = np.empty(n)
    status = 0  # 0 running, 1 stop event, 2 t_max, -1 step too small, -2 budget
    while status == 0:
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        if h_abs > max_step:
            h_abs = max_step
        elif h_abs < min_step:
            h_abs = min_step
        accepted = False
        rejected = False
        h = 0.0
        t_new = t
        while not accepted:
            if h_abs < min_step:
                status = -1
                break
            t_new = t + h_abs
            if t_new - t_max > 0.0:
                t_new = t_max
            h = t_new - t
            h_abs = abs(h)
            for j in range(n):
                K[0, j] = f[j]
            for s in range(1, ns):
                for j in range(n):
                    acc = 0.0
                    for r in range(s):
                        acc += K[r, j] * A[s, r]
                    tmp[j] = y[j] + acc * h
                _rhs(tmp, K[s], gas, comp, P, tank_a, model, fluid, real)
            for j in range(n):
                acc = 0.0
                for r in range(ns):
                    acc += K[r, j] * B[r]
                ynew[j] = y[j] + h * acc
            _rhs(ynew, fnew, gas, comp, P, tank_a, model, fluid, real)
            for j in range(n):
                K[ns, j] = fnew[j]
            calls += ns
            # error norm of DOP853 (SciPy's _estimate_error_norm)
            e5 = 0.0
            e3 = 0.0
            for j in range(n):
                scj = atol[j] + max(abs(y[j]), abs(ynew[j])) * rtol
                a5 = 0.0
                a3 = 0.0
                for r in range(ns + 1):
                    a5 += K[r, j] * E5[r]
                    a3 += K[r, j] * E3[r]
                e5 += (a5 / scj) ** 2
                e3 += (a3 / scj) ** 2
            if e5 == 0.0 and e3 == 0.0:
                err = 0.0
            else:
                err = abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * n)
            if err < 1.0:
                if err == 0.0:
                    factor = 10.0
                else:
                    factor = min(10.0, 0.9 * err ** (-1.0 / 8.0))
                if rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                accepted = True
            else:
                fac = 0.9 * err ** (-1.0 / 8.0)
                # NaN (a trial outside the physical range): the smallest factor, as Python's max
                h_abs *= fac if fac > 0.2 else 0.2
                rejected = True
            if calls > budget:
                status = -2
                break
        if status != 0:
            break
        # dense output of the step (SciPy's Dop853DenseOutput)
        for s in range(13, 16):
            for j in range(n):
                acc = 0.0
                for r in range(s):
                    acc += K[r, j] * AX[s - 13, r]
                tmp[j] = y[j] + acc * h
            _rhs(tmp, K[s], gas, comp, P, tank_a, model, fluid, real)
        calls += 3
        if nstep + 1 >= cap:
            cap *= 2
            ts2 = np.empty(cap)
            ts2[:nstep + 1] = ts[:nstep + 1]
            ts = ts2
            ys2 = np.empty((cap, n))
            ys2[:nstep + 1] = ys[:nstep + 1]
            ys = ys2
            Fs2 = np.empty((cap, 7, n))
            Fs2[:nstep] = Fs[:nstep]
            Fs = Fs2
            hs2 = np.empty(cap)
            hs2[:nstep] = hs[:nstep]
            hs = hs2
        F = Fs[nstep]
        hs[nstep] = h
        for j in range(n):
            dyj = ynew[j] - y[j]
            F[0, j] = dyj
            F[1, j] = h * K[0, j] - dyj
            F[2, j] = 2.0 * dyj - h * (fnew[j] + K[0, j])
            for i in range(4):
                acc = 0.0
                for r in range(16):
                    acc += D[i, r] * K[r, j]
                F[3 + i, j] = h * acc
        # events (solve_ivp: sign changes between the step's ends, roots on the dense output)
        _events(ynew, g_new, gas, comp, P, tank_a, real, n_lam, p_stop, has_stop)
        t_term = math.inf
        for e in range(ne):
            if (g[e] <= 0.0 and g_new[e] >= 0.0) or (g[e] >= 0.0 and g_new[e] <= 0.0):
                # Brent-like bracketing (Illinois) on the dense output to 4 eps
                a_, b_ = t, t_new
                ga, gb = g[e], g_new[e]
                side = 0
                for _ in range(200):
                    if b_ - a_ <= 4.0 * 2.220446049250313e-16 * (1.0 + abs(b_)):
                        break
                    if gb != ga:
                        c_ = b_ - gb * (b_ - a_) / (gb - ga)
                    else:
                        c_ = 0.5 * (a_ + b_)
                    if not (a_ < c_ < b_):
                        c_ = 0.5 * (a_ + b_)
                    _dense_at(y, F, (c_ - t) / h, tmp)
                    _events(tmp, g1, gas, comp, P, tank_a, real, n_lam, p_stop, has_stop)
                    gc = g1[e]
                    if gc == 0.0:
                        a_ = b_ = c_
                        break
                    if (gc > 0.0) == (ga > 0.0):
                        a_, ga = c_, gc
                        if side == -1:
                            gb *= 0.5
                        side = -1
                    else:
                        b_, gb = c_, gc
                        if side == 1:
                            ga *= 0.5
                        side = 1
                root = 0.5 * (a_ + b_) if a_ != b_ else a_
                if has_stop and e == ne - 1:
                    t_term = root
                if True:
                    if nev[e] >= tev.shape[1]:
                        tev2 = np.empty((ne, 2 * tev.shape[1]))
                        tev2[:, :tev.shape[1]] = tev
                        tev = tev2
                    tev[e, nev[e]] = root
                    nev[e] += 1
        if t_term < math.inf:
            # non-terminal events after the terminal one are dropped (solve_ivp)
            for e in range(ne - 1):
                while nev[e] > 0 and tev[e, nev[e] - 1] > t_term:
                    nev[e] -= 1
            _dense_at(y, F, (t_term - t) / h, tmp)
            nstep += 1
            ts[nstep] = t_term
            ys[nstep] = tmp
            status = 1
            break
        nstep += 1
        ts[nstep] = t_new
        ys[nstep] = ynew
        t = t_new
        for j in range(n):
            y[j] = ynew[j]
            f[j] = fnew[j]
        for e in range(ne):
            g[e] = g_new[e]
        if t >= t_max:
            status = 2
    # the last segment's interpolant covers [t_old, t_new] of the full step
    return ts[:nstep + 1].copy(), ys[:nstep + 1].copy(), Fs[:nstep].copy(), hs[:nstep].copy(), tev, nev, status, calls


# ----------------------------------------------------------------- Python side
class DenseSolution:
    """The run's piecewise 7th-order dense output, called like SciPy's ``OdeSolution``:
    ``sol(t)`` → state (n,) for a scalar t, (n, len(t)) for an array; a breakpoint takes the
    earlier segment, as SciPy's."""

    def __init__(self, t_old: np.ndarray, h: np.ndarray, y_old: np.ndarray, F: np.ndarray) -> None:
        self.t_old, self.h, self.y_old, self.F = t_old, h, y_old, F
        self.t_min = float(t_old[0]) if t_old.size else 0.0
        self.t_max = float(t_old[-1] + h[-1]) if t_old.size else 0.0

    def __call__(self, t: Any) -> np.ndarray:
        if isinstance(t, float | int):
            k = min(max(int(np.searchsorted(self.t_old, t, side="left")) - 1, 0), self.t_old.size - 1)
            x = (t - self.t_old[k]) / self.h[k]
            F = self.F[k]
            y = np.zeros(F.shape[1])
            for i in range(F.shape[0] - 1, -1, -1):
                y += F[i]
                y *= x if (F.shape[0] - 1 - i) % 2 == 0 else 1.0 - x
            return y + self.y_old[k]
        ta = np.asarray(t, dtype=float)
        tt = np.atleast_1d(ta)
        ks = np.clip(np.searchsorted(self.t_old, tt, side="left") - 1, 0, self.t_old.size - 1)
        x = (tt - self.t_old[ks]) / self.h[ks]
        F = self.F[ks]  # (m, 7, n)
        y = np.zeros((tt.size, self.y_old.shape[1]))
        for i in range(F.shape[1] - 1, -1, -1):
            y += F[:, i, :]
            y *= (x if (F.shape[1] - 1 - i) % 2 == 0 else 1.0 - x)[:, None]
        y += self.y_old[ks]
        return y[0] if ta.ndim == 0 else y.T


_TAB: tuple[np.ndarray, ...] | None = None


def replaced(model_name: str) -> str | None:
    """What was replaced since the kernel was compiled (a module attribute among the compiled
    laws, or the thermal model's rates), None if nothing: a patched law is only read by the
    Python path."""
    for mod, name, fn in _COMPILED:
        if getattr(mod, name, None) is not fn:
            return f"{mod.__name__}.{name} was replaced after the kernel was compiled"
    if thermal.get(model_name).rates is not (_rates_ad, _rates_ht)[THERMAL_IDS[model_name]]:
        return f"the {model_name} model's rates were replaced after the kernel was compiled"
    return None


def supports(net: Any, equilibrium: Any = False) -> str | None:
    """None if the compiled kernel covers the network, else the reason it does not."""
    if equilibrium:
        return "runs to equilibrium"
    if getattr(net, "wall", "lumped") == "1d":
        return "the 1-D wall"
    if len(net.tanks) != 1 or len(net.reservoirs) != 1 or len(net.links) != 1:
        return "networks other than one tank, one reservoir, one link"
    name = thermal.resolve(net.thermal)
    if name not in THERMAL_IDS:
        return f"the {name} model"
    why = replaced(name)
    if why is not None:
        return why
    g = net.gas
    if type(g) not in (IdealGas, FastGas):
        return f"the gas backend {type(g).__name__}"
    comp = net.links[0].component
    if type(comp) is Nozzle:
        return None
    if type(comp) is ISO6358:
        return "a cracking pressure" if comp.dp_crack else None
    return f"the component {type(comp).__name__}"


def run(net: Any, t_max: float, stop: Any, rtol: float, atol_scale: float, max_step: float,
        budget: int, model: Any = None) -> Any:
    """The compiled twin of :func:`airtank.sim.engine.run` for a network :func:`supports`
    covers; None when the run must go to the Python path (too stiff for DOP853 within
    ``budget`` right-hand sides, or a step size underflow)."""
    from .engine import Model, RawRun

    global _TAB
    if _TAB is None:
        _TAB = _tableau()
    model = Model(net) if model is None else model
    y0 = model.y0()
    tk = net.tanks[0]
    res = net.reservoirs[0]
    lk = net.links[0]
    g = net.gas
    tank_a = lk.a == 0
    wall = model.wall[0] or (1.0, 1.0, 0.0, 0.0, 1.0)
    P = np.zeros(_NPAR)
    P[_V], P[_RP], P[_RT], P[_RH], P[_RPV] = tk.V, res.p, res.T, model.res_h[0], model.res_pv[0]
    P[_RK], P[_RZ] = model.res_kz[0]
    P[_JET] = model.jet_d[0]
    P[_LN], P[_DV], P[_AI], P[_AO], P[_MC] = wall
    P[_HO], P[_TA], P[_NP] = net.h_out, net.T_amb, model.n_poly
    # the reference's error scales (engine.run)
    scale = np.ones_like(y0)
    scale[0] = max(y0[0], 1e-9)
    scale[1] = scale[2] = tk.T0
    m0 = max(y0[0], 1e-9)
    scale[3:6] = m0 * 3e5
    scale[6:8] = m0
    scale[8:10] = m0 * 1e5
    atol = np.maximum(scale * atol_scale, 1e-300)
    comp = lk.component
    n_lam = 1 if comp.r_lam < 1.0 else 0
    has_stop = stop is not None
    p_stop = float(stop.p) if has_stop else 0.0
    ts, ys, Fs, hs, tev, nev, status, calls = _integrate(
        y0, atol, max(rtol, 1e-12), float(t_max), float(max_step), g, comp, P, tank_a,
        THERMAL_IDS[thermal.resolve(net.thermal)], g.fluid, g.name != "ideal", n_lam, p_stop, has_stop,
        int(budget), *_TAB)
    if status < 0:
        return None
    ne = nev.size
    t_events = [tev[e, :nev[e]].copy() for e in range(ne)]
    if not has_stop:
        t_events = t_events[:ne]
    sol = DenseSolution(ts[:-1], hs, ys[:-1], Fs)
    msg = ("A termination event occurred." if status == 1 else "The solver successfully reached the end of the "
           "integration interval.")
    raw = RawRun(ts, ys.T.copy(), sol, t_events, status == 1, f"DOP853 (compiled, numba): {msg}", net, int(calls))
    has_wall = thermal.get(net.thermal).has_wall

    def T_of(t: Any, i: int = 0) -> Any:
        """Gas temperature [K] of the tank at t (the state: no fixed-T model is compiled)."""
        return sol(t)[1]

    def sample(ts_: np.ndarray) -> dict[str, np.ndarray]:
        """api._sample's table at the times ``ts_``, from the compiled states and flows."""
        Y = sol(ts_)
        p, q = _sample_flows(np.ascontiguousarray(Y), g, comp, P, tank_a, g.name != "ideal")
        out_of_tank = (q > 0.0) == tank_a
        aq = np.abs(q)
        T = Y[1][None, :].copy()
        return {"t": ts_, "p": p[None, :], "T": T, "Tw": Y[2][None, :].copy() if has_wall else T.copy(),
                "m": Y[0][None, :].copy(), "qin": np.where(out_of_tank | (q == 0.0), 0.0, aq)[None, :],
                "qout": np.where(out_of_tank & (q != 0.0), aq, 0.0)[None, :], "Y": Y}

    raw.T_of = T_of  # type: ignore[attr-defined]
    raw.sample = sample  # type: ignore[attr-defined]
    return raw
