"""Compiled batch kernel (issue 13): :func:`airtank.sim.batch._integrate`'s algorithm for one
case at a time, compiled by Numba, looped over the cases.

Same functions as the NumPy batch (registered by :mod:`airtank.sim._compiled`): the
thermal models' ``rates``, :func:`~airtank.sim.physics.jet_momentum`, :func:`~airtank.sim.physics.jet_stirred_nusselt`, the ISO 6358 law
(:func:`~airtank.flow.iso6358.signed_mass_flow_scalar`, the scalar twin of
:func:`~airtank.flow.iso6358.mass_flow`) and the nozzle formula
(:func:`~airtank.flow.components.nozzle_mass_flow` with the laminar band of
:class:`~airtank.flow.components.Nozzle`).  Same algorithm, step for step: the batch's
initial step, DOP853 with its per-case controller, the retaken step at the choked/subsonic
kink, the stop and the end of the choked phase located on the crossing step's dense output
(Illinois) and polished by one exact step and a Newton correction, T_min/T_max by golden
section on the dense output of a step where dT/dt changes sign.

Coverage: the ideal gas, ``adiabatic`` and ``heat-transfer``.  A case whose gas gets colder
than :data:`airtank.gas.select.COLD_CHECK_K` (the dew-line check needs CoolProp) is handed
back (status 5) and the NumPy batch runs it.
"""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np

from ..constants import R_AIR
from ..flow.components import critical_ratio, nozzle_mass_flow
from ..flow.iso6358 import signed_mass_flow_scalar
from ..gas.select import COLD_CHECK_K
from . import _compiled, physics

_rates_ad, _rates_ht = _compiled._rates_ad, _compiled._rates_ht
_NS, _ND = 8, 3
# per-case parameter columns
(_V, _P0, _T0, _UNTIL, _OTHER, _TSUP, _C, _B, _M, _NOZ, _A, _LC, _DJ, _AI, _AO, _MC, _HO, _TAMB, _TW0, _DIN,
 _PCH, _TMAX, _TAU) = range(23)
_NPAR = 23


@numba.njit(cache=True, error_model="numpy")
def _flow(Q: Any, p1: float, T1: float, p2: float, R: float, kappa: float, r_lam: float) -> float:
    """Flow p1 → p2 [kg/s] (0 if p1 ≤ p2): ISO 6358 or the nozzle (batch._Batch.flow)."""
    if Q[_NOZ] > 0.5:
        if not p1 > p2:
            return 0.0
        r = p2 / p1
        if r_lam < 1.0 and r > r_lam:
            return nozzle_mass_flow(Q[_A], p1, T1, r_lam * p1, kappa, R, 1.0) * (1.0 - r) / (1.0 - r_lam)
        return nozzle_mass_flow(Q[_A], p1, T1, p2, kappa, R, 1.0)
    q = signed_mass_flow_scalar(Q[_C], Q[_B], Q[_M], p1, T1, p2, T1, math.sqrt(R_AIR / R), 0.0, r_lam, True)
    return q if q > 0.0 else 0.0


@numba.njit(cache=True, error_model="numpy")
def _rhs(y: Any, dy: Any, Q: Any, charge: bool, model: int, R: float, cv: float, cp: float, kappa: float,
         r_lam: float, fluid: Any) -> None:
    m, T, Tw = y[0], y[1], y[2]
    V = Q[_V]
    rho = m / V
    p = rho * R * T
    for k in range(_NS):
        dy[k] = 0.0
    nu_jet = 0.0
    if not charge:
        q = _flow(Q, p, T, Q[_OTHER], R, kappa, r_lam)
        qin, qout, qTin = 0.0, q, 0.0
        dm = -q
        dH = -q * (cp * T)
        dy[4] = -dH
        dy[7] = q
    else:
        Ts = Q[_TSUP]
        q = _flow(Q, Q[_OTHER], Ts, p, R, kappa, r_lam)
        qin, qout, qTin = q, 0.0, q * Ts
        dm = q
        dH = q * (cp * Ts)
        dy[3] = dH
        dy[6] = q
        if model == 1:
            J = physics.jet_momentum(q, R * Ts, kappa, Q[_OTHER], p, Q[_DIN])
            nu_jet = physics.jet_stirred_nusselt(J, rho, T, cp, fluid)
    dy[0] = dm
    wall = (Q[_LC], Q[_DJ], Q[_AI], Q[_AO], Q[_MC])
    if model == 0:
        dT, dTw, Qh = _rates_ad(m, V, T, Tw, rho, cv * T, cv, 0.0, cp, dm, dH, qin, qout, qTin, 0.0, nu_jet, wall,
                                Q[_HO], Q[_TAMB], fluid, 1.0)
    else:
        dT, dTw, Qh = _rates_ht(m, V, T, Tw, rho, cv * T, cv, 0.0, cp, dm, dH, qin, qout, qTin, 0.0, nu_jet, wall,
                                Q[_HO], Q[_TAMB], fluid, 1.0)
    dy[1] = dT
    dy[2] = dTw
    dy[5] = Qh


@numba.njit(cache=True, error_model="numpy")
def _step(y: Any, f0: Any, h: float, K: Any, ynew: Any, tmp: Any, atol: Any, rtol: float, Q: Any, charge: bool,
          model: int, R: float, cv: float, cp: float, kappa: float, r_lam: float, fluid: Any, A: Any, B: Any,
          E3: Any, E5: Any) -> float:
    """One DOP853 step of size h (batch._RK.step): ynew, K[0..12], the error norm."""
    ns = B.size
    for j in range(_NS):
        K[0, j] = f0[j]
    for s in range(1, ns):
        for j in range(_NS):
            tmp[j] = 0.0
        for j in range(_ND):
            acc = 0.0
            for r in range(s):
                acc += A[s, r] * K[r, j]
            tmp[j] = y[j] + acc * h
        _rhs(tmp, K[s], Q, charge, model, R, cv, cp, kappa, r_lam, fluid)
    for j in range(_NS):
        acc = 0.0
        for r in range(ns):
            acc += B[r] * K[r, j]
        ynew[j] = y[j] + acc * h
    _rhs(ynew, K[ns], Q, charge, model, R, cv, cp, kappa, r_lam, fluid)
    n5 = 0.0
    n3 = 0.0
    finite = True
    for j in range(_NS):
        if not math.isfinite(ynew[j]):
            finite = False
        sc = atol[j] + max(abs(y[j]), abs(ynew[j])) * rtol
        a5 = 0.0
        a3 = 0.0
        for r in range(ns + 1):
            a5 += E5[r] * K[r, j]
            a3 += E3[r] * K[r, j]
        n5 += (a5 / sc) ** 2
        n3 += (a3 / sc) ** 2
    den = n5 + 0.01 * n3
    err = abs(h) * n5 / math.sqrt(den * _NS) if den > 0 else 0.0
    if not (math.isfinite(err) and finite):
        err = math.inf
    return err


@numba.njit(cache=True, error_model="numpy")
def _dense(y: Any, ynew: Any, K: Any, h: float, F: Any, tmp: Any, Q: Any, charge: bool, model: int, R: float,
           cv: float, cp: float, kappa: float, r_lam: float, fluid: Any, AX: Any, D: Any) -> None:
    """Coefficients F (7, 8) of the step's 7th-order continuous extension (batch._RK.dense);
    fills K[13..15]."""
    for s in range(13, 16):
        for j in range(_NS):
            acc = 0.0
            for r in range(s):
                acc += AX[s - 13, r] * K[r, j]
            tmp[j] = y[j] + acc * h
        _rhs(tmp, K[s], Q, charge, model, R, cv, cp, kappa, r_lam, fluid)
    for j in range(_NS):
        dyj = ynew[j] - y[j]
        F[0, j] = dyj
        F[1, j] = h * K[0, j] - dyj
        F[2, j] = 2.0 * dyj - h * (K[12, j] + K[0, j])
        for i in range(4):
            acc = 0.0
            for r in range(16):
                acc += D[i, r] * K[r, j]
            F[3 + i, j] = h * acc


@numba.njit(cache=True, error_model="numpy")
def _at(y: Any, F: Any, x: float, j: int) -> float:
    """Row j of the state at the fraction x of the step (batch._RK.at)."""
    out = 0.0
    for i in range(7):
        out += F[6 - i, j]
        out *= x if i % 2 == 0 else 1.0 - x
    return out + y[j]


@numba.njit(cache=True, error_model="numpy")
def _p_at(y: Any, F: Any, x: float, V: float, R: float) -> float:
    return _at(y, F, x, 0) / V * R * _at(y, F, x, 1)


@numba.njit(cache=True, error_model="numpy")
def _dense_root(y: Any, ynew: Any, F: Any, V: float, R: float, target: float, sgn: float) -> float:
    """Root x ∈ (0, 1] of sgn (p − target) on the dense output (batch._dense_root)."""
    a = 0.0
    b = 1.0
    ga = sgn * (y[0] / V * R * y[1] - target)
    gb = sgn * (ynew[0] / V * R * ynew[1] - target)
    gbt = gb
    side = 0.0
    tol = 1e-14 * abs(target)
    for _ in range(100):
        if abs(gbt) <= tol or b - a <= 1e-15:
            break
        x = b - gb * (b - a) / (gb - ga) if gb != ga else math.nan
        if not (math.isfinite(x) and a < x < b):
            x = 0.5 * (a + b)
        gx = sgn * (_p_at(y, F, x, V, R) - target)
        if gx > 0.0:
            ga = gx
            if side == 1.0:
                gb = 0.5 * gb
            a = x
            side = 1.0
        else:
            gb = gx
            gbt = gx
            if side == -1.0:
                ga = 0.5 * ga
            b = x
            side = -1.0
    return b


@numba.njit(cache=True, error_model="numpy")
def _extrema(y: Any, F: Any, T0: float, T1: float, f0: float, f1: float, xhi: float) -> tuple[float, float]:
    """(min, max) of T over [0, xhi] of the step (batch._step_extrema; F computed)."""
    lo, hi = min(T0, T1), max(T0, T1)
    sign = 1.0 if f0 < 0.0 else -1.0
    a, b = 0.0, xhi
    r = 0.5 * (math.sqrt(5.0) - 1.0)
    c, d = b - r * (b - a), a + r * (b - a)
    gc, gd = sign * _at(y, F, c, 1), sign * _at(y, F, d, 1)
    for _ in range(60):
        if gc < gd:
            b = d
        else:
            a = c
        c, d = b - r * (b - a), a + r * (b - a)
        gc, gd = sign * _at(y, F, c, 1), sign * _at(y, F, d, 1)
    ext = sign * min(gc, gd)
    return min(lo, ext), max(hi, ext)


@numba.njit(cache=True, error_model="numpy")
def _cases(Qs: Any, charge: bool, model: int, R: float, cv: float, cp: float, kappa: float, r_lam: float,
           fluid: Any, rtol: float, max_steps: int, A: Any, B: Any, E3: Any, E5: Any, AX: Any, D: Any) -> Any:
    N = Qs.shape[0]
    out_t = np.zeros(N)
    out_tch = np.zeros(N)
    out_Tmin = np.zeros(N)
    out_Tmax = np.zeros(N)
    out_y = np.zeros((N, _NS))
    out_st = np.zeros(N, dtype=np.int8)
    out_steps = np.zeros(N, dtype=np.int64)
    sgn = -1.0 if charge else 1.0
    K = np.empty((16, _NS))
    F = np.empty((7, _NS))
    y = np.empty(_NS)
    f = np.empty(_NS)
    yn = np.empty(_NS)
    fn = np.empty(_NS)
    tmp = np.empty(_NS)
    atol = np.empty(_NS)
    ones = np.ones(_NS)
    ys = np.empty(_NS)
    Ks = np.empty((16, _NS))
    y1 = np.empty(_NS)
    f1 = np.empty(_NS)
    for c in range(N):
        Q = Qs[c]
        V, tau, tmax, p_ch, until = Q[_V], Q[_TAU], Q[_TMAX], Q[_PCH], Q[_UNTIL]
        m0 = Q[_P0] / (R * Q[_T0]) * V
        for j in range(_NS):
            y[j] = 0.0
        y[0], y[1], y[2] = m0, Q[_T0], (Q[_TW0] if model == 1 else Q[_TAMB])
        mref = max(m0, 1e-9)
        sc = (mref, Q[_T0], Q[_T0], mref * 3e5, mref * 3e5, mref * 3e5, mref, mref)
        for j in range(_NS):
            atol[j] = max(sc[j] * 1e-12, 1e-300)
        _rhs(y, f, Q, charge, model, R, cv, cp, kappa, r_lam, fluid)
        # initial step (batch._integrate)
        d0 = 0.0
        d1 = 0.0
        for j in range(_NS):
            s0 = atol[j] + abs(y[j]) * rtol
            d0 += (y[j] / s0) ** 2
            d1 += (f[j] / s0) ** 2
        d0 = math.sqrt(d0 / _NS)
        d1 = math.sqrt(d1 / _NS)
        h0 = 1e-6 * tau if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / max(d1, 1e-300)
        h0 = min(h0, 0.01 * tau)
        for j in range(_NS):
            y1[j] = y[j] + h0 * f[j]
        _rhs(y1, f1, Q, charge, model, R, cv, cp, kappa, r_lam, fluid)
        d2 = 0.0
        for j in range(_NS):
            s0 = atol[j] + abs(y[j]) * rtol
            d2 += ((f1[j] - f[j]) / s0) ** 2
        d2 = math.sqrt(d2 / _NS) / h0
        dmx = max(d1, d2)
        h1 = max(1e-6 * tau, h0 * 1e-3) if dmx <= 1e-15 else (0.01 / max(dmx, 1e-300)) ** (1.0 / 8.0)
        h = min(100.0 * h0, h1)
        p_init = y[0] / V * R * y[1]
        tch = math.nan if sgn * (p_init - p_ch) >= 0.0 else 0.0
        Tmin = Tmax = Q[_T0]
        t = 0.0
        rejected = False
        kinked = False
        p_old = p_init
        nsteps = 0
        status = 0
        while status == 0:
            h = min(h, tmax - t)
            err = _step(y, f, h, K, yn, tmp, atol, rtol, Q, charge, model, R, cv, cp, kappa, r_lam, fluid,
                        A, B, E3, E5)
            for j in range(_NS):
                fn[j] = K[12, j]
            acc = err < 1.0
            fac = 10.0 if err == 0.0 else 0.9 * err ** (-1.0 / 8.0)
            fac_acc = min(10.0, fac)
            if rejected:
                fac_acc = min(1.0, fac_acc)
            fac_rej = max(0.2, fac) if math.isfinite(err) else 0.2
            h_next = h * (fac_acc if acc else fac_rej)
            rejected = not acc
            p_new = yn[0] / V * R * yn[1]
            if acc and not kinked and sgn * (p_new - p_ch) < 0.0 and sgn * (p_old - p_ch) > 0.0:
                _dense(y, yn, K, h, F, tmp, Q, charge, model, R, cv, cp, kappa, r_lam, fluid, AX, D)
                x = _dense_root(y, yn, F, V, R, p_ch, sgn)
                acc = False
                rejected = False
                h_next = h * min(1.0, x * (1.0 + 1e-9) + 1e-12)
                kinked = True
            if acc:
                nsteps += 1
            if acc and tch == 0.0 and sgn * (p_new - p_ch) >= 0.0:
                tch = math.nan
            stop = acc and sgn * (p_new - until) <= 0.0
            if acc and math.isnan(tch) and sgn * (p_new - p_ch) < 0.0:
                # the end of the choked phase (batch._locate on p_ch)
                _dense(y, yn, K, h, F, tmp, Q, charge, model, R, cv, cp, kappa, r_lam, fluid, AX, D)
                bx = _dense_root(y, yn, F, V, R, p_ch, sgn)
                s = bx * h
                _step(y, K[0].copy(), s, Ks, ys, tmp, ones, rtol, Q, charge, model, R, cv, cp, kappa, r_lam,
                      fluid, A, B, E3, E5)
                g = ys[0] / V * R * ys[1] - p_ch
                eps = 1e-6 * s
                dp = ((ys[0] + eps * Ks[12, 0]) / V * R * (ys[1] + eps * Ks[12, 1]) - ys[0] / V * R * ys[1]) / eps
                ds = -g / dp if (dp != 0.0 and math.isfinite(g / dp)) else 0.0
                ds = min(max(ds, -s), h - s)
                tch = t + (s + ds) / h * h
            cont = acc and not stop
            if cont:
                Tn, Tn1 = y[1], yn[1]
                if Tn1 < COLD_CHECK_K:
                    status = 5
                    break
                if f[1] * fn[1] < 0.0:
                    _dense(y, yn, K, h, F, tmp, Q, charge, model, R, cv, cp, kappa, r_lam, fluid, AX, D)
                    lo, hi = _extrema(y, F, Tn, Tn1, f[1], fn[1], 1.0)
                else:
                    lo, hi = min(Tn, Tn1), max(Tn, Tn1)
                Tmin = min(Tmin, lo)
                Tmax = max(Tmax, hi)
            if stop:
                _dense(y, yn, K, h, F, tmp, Q, charge, model, R, cv, cp, kappa, r_lam, fluid, AX, D)
                bx = _dense_root(y, yn, F, V, R, until, sgn)
                s = bx * h
                _step(y, K[0].copy(), s, Ks, ys, tmp, ones, rtol, Q, charge, model, R, cv, cp, kappa, r_lam,
                      fluid, A, B, E3, E5)
                g = ys[0] / V * R * ys[1] - until
                eps = 1e-6 * s
                dp = ((ys[0] + eps * Ks[12, 0]) / V * R * (ys[1] + eps * Ks[12, 1]) - ys[0] / V * R * ys[1]) / eps
                ds = -g / dp if (dp != 0.0 and math.isfinite(g / dp)) else 0.0
                ds = min(max(ds, -s), h - s)
                x = (s + ds) / h
                for j in range(_NS):
                    ys[j] = ys[j] + Ks[12, j] * ds
                out_t[c] = t + x * h
                for j in range(_NS):
                    out_y[c, j] = ys[j]
                if ys[1] < COLD_CHECK_K:
                    status = 5
                    break
                _rhs(ys, tmp, Q, charge, model, R, cv, cp, kappa, r_lam, fluid)
                if K[0, 1] * tmp[1] < 0.0:
                    lo, hi = _extrema(y, F, y[1], ys[1], K[0, 1], tmp[1], x)
                else:
                    lo, hi = min(y[1], ys[1]), max(y[1], ys[1])
                Tmin = min(Tmin, lo)
                Tmax = max(Tmax, hi)
                status = 1
                break
            if cont:
                t = t + h
                p_old = p_new
                for j in range(_NS):
                    y[j] = yn[j]
                    f[j] = fn[j]
            h = h_next
            if cont and t >= tmax * (1.0 - 1e-15):
                status = 2
            elif (not acc and (h_next < 1e-14 * max(t, tau) or not math.isfinite(h_next))) or nsteps >= max_steps:
                status = 3
            if status >= 2:
                out_t[c] = t
                for j in range(_NS):
                    out_y[c, j] = y[j]
        if math.isnan(tch) or tch > out_t[c]:
            tch = out_t[c]
        out_st[c] = status
        out_tch[c] = tch
        out_Tmin[c] = Tmin
        out_Tmax[c] = Tmax
        out_steps[c] = nsteps
    return out_t, out_y, out_st, out_tch, out_Tmin, out_Tmax, out_steps


def supports(P: dict[str, Any]) -> bool:
    """True if the compiled batch covers the prepared batch ``P`` (batch._prepare)."""
    meta = P["_meta"]
    return (meta["thermal"] in _compiled.THERMAL_IDS and type(meta["gas"]).__name__ == "IdealGas"
            and _compiled.replaced(meta["thermal"]) is None)


def integrate(P: dict[str, Any], rtol: float, max_steps: int, tau: np.ndarray, t_max: np.ndarray,
              p_ch: np.ndarray) -> dict[str, np.ndarray]:
    """The columns of batch._integrate's result for every case; status 5: run it in NumPy."""
    meta = P["_meta"]
    g = meta["gas"]
    N = P["p0"].size
    charge = meta["scenario"] == "charge"
    Qs = np.zeros((N, _NPAR))
    cols = {_V: "V", _P0: "p0", _T0: "T0", _UNTIL: "until", _C: "C", _B: "b", _M: "m", _A: "A",
            _LC: "Lc", _DJ: "Dj", _AI: "Ai", _AO: "Ao", _MC: "mc", _HO: "h_out", _TAMB: "ambient", _TW0: "T_wall0"}
    for k, name in cols.items():
        if name in P:  # (no wall data without a wall model)
            Qs[:, k] = P[name]
    if "mc" not in P:
        Qs[:, _MC] = 1.0
    Qs[:, _NOZ] = np.asarray(P["nozzle"], dtype=float)
    Qs[:, _OTHER] = P["supply"] if charge else P["back"]
    if charge:
        Qs[:, _TSUP] = P["T_supply"]
        Qs[:, _DIN] = P["d_in"]
    Qs[:, _PCH], Qs[:, _TMAX], Qs[:, _TAU] = p_ch, t_max, tau
    if _compiled._TAB is None:
        _compiled._TAB = _compiled._tableau()
    A, B, E3, E5, AX, D = _compiled._TAB
    kappa = g.kappa(1e5, 293.15)
    t, y, st, tch, Tmin, Tmax, steps = _cases(np.ascontiguousarray(Qs), charge, _compiled.THERMAL_IDS[meta["thermal"]],
                                               g.R, g.cv, g.cp, kappa, meta["r_lam"], g.fluid, rtol, max_steps,
                                               A, B, E3, E5, AX, D)
    return {"t": t, "yend": y.T.copy(), "status": st, "tch": tch, "Tmin": Tmin, "Tmax": Tmax, "steps": steps,
            "tau": tau, "critical": np.asarray(critical_ratio())}
