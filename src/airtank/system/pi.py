"""Event-analytic integration of a receiver fed by a VSD with a PI pressure controller.

The VSD's speed fraction is ``u = K_p (p_set - p) + x_i`` with the integrator
``dx_i/dt = K_i (p_set - p)`` (``K_p = 1 / proportional_band``, ``K_i = K_p / integral_time``),
limited to ``[u_min, 1]`` (turndown, full speed); it delivers ``F u`` (``F`` the free-air
delivery at full speed as a mass flow).  With the other machines' delivery
``Q_0 + Q_1 p``, the demand ``d`` constant over a demand step and the leak ``k_L p`` the
state ``x = (p, x_i)`` obeys a linear system with constant coefficients,

.. math:: \\dot x = A x + b(d), \\quad
          A = \\begin{pmatrix} c (Q_1 - k_L - F K_p) & c F \\\\ -K_i & 0 \\end{pmatrix}, \\quad
          b = \\begin{pmatrix} c (Q_0 + F K_p p_{set} - d) \\\\ K_i p_{set} \\end{pmatrix},

``c = R T / V``, whose exact solution over a step of length ``h`` is
``x(h) = Φ(h) x_0 + Γ(h) b`` with ``Φ = e^{Ah}``, ``Γ = ∫_0^h e^{As} ds``, and whose
integral (energy, leak and delivered mass) is ``∫x = Γ x_0 + Λ b``, ``Λ = ∫_0^h Γ``: the
three blocks of one matrix exponential (Van Loan).  No time stepping: the steps are the
demand's own (split only so that no oscillation of the loop fits in one step, which keeps
the sign tests of the events safe, and at the output samples).

Saturation uses the tracking (back-calculation) anti-windup that is the limit of clamping
the integrator: at full or minimum speed ``u`` stays at the limit with
``x_i = u_lim - K_p (p_set - p)``, and the controller leaves the limit when its free
output would move back inside, ``d u / dt = K_i (p_set - p) - K_p dp/dt`` changing sign --
a linear function of ``p`` again.  Every event (speed at a limit or at a breakpoint of the
power curve, leaving a limit, a pressure threshold of any machine) is a sign change of a
linear function of the state within a step, located by Brent's method on the closed form.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np

from .compressors import Machine

__all__ = ["PIPath"]

_FULL, _MOD, _MIN = 0, 1, 2


def _mm(X: tuple[float, float, float, float], Y: tuple[float, float, float, float]
        ) -> tuple[float, float, float, float]:
    return (X[0] * Y[0] + X[1] * Y[2], X[0] * Y[1] + X[1] * Y[3],
            X[2] * Y[0] + X[3] * Y[2], X[2] * Y[1] + X[3] * Y[3])


def _blocks(A: Any, h: float) -> tuple[float, ...]:
    """(Φ, Γ, Λ) = (e^{Ah}, ∫_0^h e^{As} ds, ∫_0^h ∫_0^s e^{Ar} dr ds) of a 2x2 ``A``,
    flattened row by row (12 numbers).

    The state is balanced first (``x' = diag(1, d) x``: pressure in Pa and the integrator
    in fractions of speed differ by ten orders of magnitude); then Taylor series of the
    three functions on ``h / 2^n`` (``|A| h / 2^n <= 1/4``, 14 terms: truncation below
    1e-18) and ``n`` doublings ``Φ(2t) = Φ(t)^2``, ``Γ(2t) = (I + Φ(t)) Γ(t)``,
    ``Λ(2t) = (I + Φ(t)) Λ(t) + t Γ(t)``: Van Loan's block exponential without a general
    matrix exponential (SciPy's costs a millisecond on this nilpotent-structured matrix).
    """
    a00, a01, a10, a11 = float(A[0, 0]), float(A[0, 1]), float(A[1, 0]), float(A[1, 1])
    if a01 != 0.0 and a10 != 0.0:
        d = math.sqrt(abs(a01 / a10))
    elif a10 != 0.0 and a00 != 0.0:
        d = abs(a00 / a10)
    else:
        d = 1.0
    B = (a00, a01 / d, a10 * d, a11)
    nrm = max(abs(B[0]) + abs(B[1]), abs(B[2]) + abs(B[3])) * h
    n = max(0, math.ceil(math.log2(nrm / 0.25))) if nrm > 0.25 else 0
    t = h / (1 << n)
    Bt = (B[0] * t, B[1] * t, B[2] * t, B[3] * t)
    term = (1.0, 0.0, 0.0, 1.0)
    P = list(term)
    G = [t, 0.0, 0.0, t]
    L = [0.5 * t * t, 0.0, 0.0, 0.5 * t * t]
    fact = 1.0
    for k in range(1, 15):
        term = _mm(term, Bt)
        fact *= k
        cP, cG, cL = 1.0 / fact, t / (fact * (k + 1)), t * t / (fact * (k + 1) * (k + 2))
        for i in range(4):
            P[i] += term[i] * cP
            G[i] += term[i] * cG
            L[i] += term[i] * cL
    Pt, Gt, Lt = tuple(P), tuple(G), tuple(L)
    for _ in range(n):
        IP = (1.0 + Pt[0], Pt[1], Pt[2], 1.0 + Pt[3])
        Ln = _mm(IP, Lt)  # type: ignore[arg-type]
        Lt = (Ln[0] + t * Gt[0], Ln[1] + t * Gt[1], Ln[2] + t * Gt[2], Ln[3] + t * Gt[3])
        Gt = _mm(IP, Gt)  # type: ignore[arg-type]
        Pt = _mm(Pt, Pt)  # type: ignore[arg-type]
        t *= 2.0

    def back(X: tuple[float, ...]) -> tuple[float, float, float, float]:  # D^-1 X D
        return (X[0], X[1] * d, X[2] / d, X[3])

    return back(Pt) + back(Gt) + back(Lt)


_ZERO_BLK = (1.0, 0.0, 0.0, 1.0) + (0.0,) * 8


def _prop(blk: tuple[float, ...], x0: float, x1: float, b0: float, b1: float) -> tuple[float, float]:
    """x(h) = Φ x + Γ b."""
    return (blk[0] * x0 + blk[1] * x1 + blk[4] * b0 + blk[5] * b1,
            blk[2] * x0 + blk[3] * x1 + blk[6] * b0 + blk[7] * b1)


def _root(A: Any, x0: float, x1: float, b0: float, b1: float, e0: float, e1: float, off: float,
          h: float, g0: float, gh: float) -> float:
    """Time in (0, h] where e.x(s) + off = 0, given g(0) = g0 > 0 > g(h) = gh (Illinois)."""
    a, b, fa, fb = 0.0, h, g0, gh
    side = 0
    for _ in range(100):
        s = (a * fb - b * fa) / (fb - fa)
        y0, y1 = _prop(_blocks(A, s), x0, x1, b0, b1) if s > 0 else (x0, x1)
        fs = e0 * y0 + e1 * y1 + off
        if fs > 0.0:
            a, fa = s, fs
            if side == -1:
                fb *= 0.5
            side = -1
        else:
            b, fb = s, fs
            if side == 1:
                fa *= 0.5
            side = 1
        if b - a <= 1e-13 * max(h, 1.0) or fs == 0.0:
            break
    return b


class PIPath:
    """The loaded PI machine's chunk integrator (one per run)."""

    def __init__(self, m: Machine, cst: float, kL: float) -> None:
        c = m.c
        assert c.setpoint is not None and c.proportional_band is not None
        assert c.integral_time is not None and c.min_flow is not None
        self.m = m
        self.F = c.fad
        self.Kp = 1.0 / c.proportional_band
        self.Ki = self.Kp / c.integral_time
        self.sp = c.setpoint
        self.umin = c.min_flow / c.fad
        self.ub = [q / c.fad for q, _ in c.power_points]  # speed fractions of the power curve
        self.wb = [w for _, w in c.power_points]
        self.cst, self.kL = cst, kL
        self._cache: dict[tuple[int, float], tuple[float, ...]] = {}
        self._key: tuple[float, float] | None = None

    # -- power curve in u --------------------------------------------------------------
    def piece(self, u: float, du: float) -> int:
        """Power-curve piece of speed ``u``; on a breakpoint (within 1e-9) the one ``u``
        moves into (``du`` its rate)."""
        ub = self.ub
        for j in range(len(ub) - 2):
            if u < ub[j + 1] - 1e-9 or (abs(u - ub[j + 1]) <= 1e-9 and du < 0):
                return j
        return len(ub) - 2

    def power(self, u: float) -> float:
        j = self.piece(u, 0.0)
        ua, ubb, wa, wb = self.ub[j], self.ub[j + 1], self.wb[j], self.wb[j + 1]
        return wa + (wb - wa) * (u - ua) / (ubb - ua)

    # -- the linear system of a mode ---------------------------------------------------
    def system(self, mode: int, Q0: float, Q1: float) -> tuple[Any, tuple[float, float], tuple[float, float]]:
        """A and b = b_const + b_d d (as (b0 const, b0 per d), (b1 const, b1 per d))."""
        c, F, Kp, Ki, sp = self.cst, self.F, self.Kp, self.Ki, self.sp
        g = Q1 - self.kL
        if mode == _MOD:
            A = np.array([[c * (g - F * Kp), c * F], [-Ki, 0.0]])
            return A, (c * (Q0 + F * Kp * sp), -c), (Ki * sp, 0.0)
        us = 1.0 if mode == _FULL else self.umin
        A = np.array([[c * g, 0.0], [Kp * c * g, 0.0]])
        return A, (c * (Q0 + F * us), -c), (Kp * c * (Q0 + F * us), -Kp * c)

    def du_free(self, p: float, xi: float, d: float, Q0: float, Q1: float) -> float:
        """Free derivative of the controller output, K_i e - K_p dp/dt, at the current speed."""
        u = self.Kp * (self.sp - p) + xi
        u = min(max(u, self.umin), 1.0)
        pdot = self.cst * (Q0 + self.F * u + (Q1 - self.kL) * p - d)
        return self.Ki * (self.sp - p) - self.Kp * pdot

    def chunk(self, t: float, p: float, t_end: float, lo: float, hi: float, Q0: float, Q1: float,
              demand: Any, out_step: float, j_next: int,
              p_req: float, dpc: float) -> dict[str, Any]:
        """Integrate from (t, p) to ``t_end`` or the first event; returns the accumulators."""
        m, Kp, sp, umin = self.m, self.Kp, self.sp, self.umin
        if self._key != (Q0, Q1):
            self._cache.clear()
            self._key = (Q0, Q1)
        grid, _dv, _ = demand.chunk(t, t_end)
        # split at output samples and so that no loop oscillation fits in a step
        ts = np.arange(j_next, math.floor(t_end / out_step) + 1, dtype=float) * out_step
        ts = ts[(ts > t) & (ts < t_end)]
        A_mod, _, _ = self.system(_MOD, Q0, Q1)
        lam = np.abs(np.linalg.eigvals(A_mod)).max()
        hmax = 0.25 / lam if lam > 0 else math.inf
        pts = np.union1d(grid, ts)
        h_all = np.diff(pts)
        if np.isfinite(hmax) and np.any(h_all > hmax):
            extra = [np.linspace(a, b, math.ceil((b - a) / hmax) + 1)[1:-1]
                     for a, b in itertools.pairwise(pts) if b - a > hmax]
            pts = np.union1d(pts, np.concatenate(extra))
        starts = pts[:-1]
        H = np.diff(pts)
        D = demand.values_at(starts + 0.5 * H) if starts.size else np.empty(0)
        xi = m.xi
        d0 = float(D[0]) if D.size else 0.0
        # mode at the start (consistent with the direction the output moves)
        mode = m.seg
        u = Kp * (sp - p) + xi
        du = self.du_free(p, xi, d0, Q0, Q1)
        # |du| within round-off of zero: keep the mode the last event chose (it knows the
        # direction), otherwise the chunks would flip between two modes at one instant
        tol = 1e-9 * (self.Ki * abs(sp - p) + Kp * self.cst * (abs(Q0) + self.F + abs(d0)
                                                               + abs(Q1 - self.kL) * p))
        if mode == _MOD:
            if u >= 1.0 - 1e-12 and du > tol:
                mode = _FULL
            elif u <= umin + 1e-12 and du < -tol:
                mode = _MIN
        elif (mode == _FULL and du < -tol) or (mode == _MIN and du > tol):
            mode = _MOD
        if mode == _FULL:
            u = 1.0
        elif mode == _MIN:
            u = umin
        else:
            u = min(max(u, umin), 1.0)
        xi = u - Kp * (sp - p)
        j = self.piece(u, du)
        A, (bc0, bd0), (bc1, bd1) = self.system(mode, Q0, Q1)
        x = np.array([p, xi])
        # events: list of (coefficient vector c, constant c0, constant per d, kind); g >= 0 holds
        ev: list[tuple[Any, float, float, str]] = []
        if hi < math.inf:
            ev.append((np.array([-1.0, 0.0]), hi, 0.0, "p_hi"))
        if lo > -math.inf:
            ev.append((np.array([1.0, 0.0]), -lo, 0.0, "p_lo"))
        cs, F, Ki, g = self.cst, self.F, self.Ki, Q1 - self.kL
        if mode == _MOD:
            ua, ubb = self.ub[j], self.ub[j + 1]
            ev.append((np.array([Kp, -1.0]), ubb - Kp * sp, 0.0, "u_hi"))   # ub - u
            ev.append((np.array([-Kp, 1.0]), Kp * sp - ua, 0.0, "u_lo"))    # u - ua
        else:
            us = 1.0 if mode == _FULL else umin
            # du_free = Ki (sp - p) - Kp cs (Q0 + F us + g p - d)
            cvec = np.array([-Ki - Kp * cs * g, 0.0])
            c0 = Ki * sp - Kp * cs * (Q0 + F * us)
            sgn = 1.0 if mode == _FULL else -1.0   # full: stay while du >= 0; min: while du <= 0
            ev.append((sgn * cvec, sgn * c0, sgn * Kp * cs, "leave"))
        Ip = Ixi = Dm = below = 0.0
        p_lo_c = p_hi_c = p
        eu_min = math.inf
        samp_t: list[float] = []
        samp_x: list[tuple[float, float, float]] = []
        kind = ""
        n = H.size
        tk = t
        evs = [(float(cv[0]), float(cv[1]), c0, cd, name) for cv, c0, cd, name in ev]
        x0, x1_ = float(x[0]), float(x[1])
        starts_l, H_l, D_l = starts.tolist(), H.tolist(), D.tolist()
        cache = self._cache
        for k in range(n):
            tk = starts_l[k]
            h = H_l[k]
            d = D_l[k]
            if j_next * out_step <= tk + 1e-9 * max(1.0, tk) and tk < t_end:
                samp_t.append(tk)
                samp_x.append((x0, x1_, d))
                j_next += 1
            blk_ = cache.get((mode, h))
            if blk_ is None:
                blk_ = _blocks(A, h)
                if len(cache) > 64:
                    cache.clear()
                cache[(mode, h)] = blk_
            blk = blk_
            b0, b1 = bc0 + bd0 * d, bc1 + bd1 * d
            y0, y1 = _prop(blk, x0, x1_, b0, b1)
            hit, tau = "", h
            for e0, e1, c0, cd, name in evs:
                off = c0 + cd * d
                g1 = e0 * y0 + e1 * y1 + off
                if g1 < 0.0:
                    g0 = e0 * x0 + e1 * x1_ + off
                    if g1 >= g0:
                        continue  # starts on the boundary and moves inside
                    s_ = 0.0 if g0 <= 0.0 else _root(A, x0, x1_, b0, b1, e0, e1, off, h, g0, g1)
                    if not hit or s_ < tau:
                        hit, tau = name, s_
            if hit:
                h = tau
                blk = _blocks(A, tau) if tau > 0.0 else _ZERO_BLK
                y0, y1 = _prop(blk, x0, x1_, b0, b1)
            if h > 0:
                G, L = blk[4:8], blk[8:12]
                Ip += G[0] * x0 + G[1] * x1_ + L[0] * b0 + L[1] * b1
                Ixi += G[2] * x0 + G[3] * x1_ + L[2] * b0 + L[3] * b1
            Dm += d * h
            pa, pb = x0, y0
            if pb < p_lo_c:
                p_lo_c = pb
            if pb > p_hi_c:
                p_hi_c = pb
            if dpc > 0.0:
                eu_min = min(eu_min, pb - dpc * d * d)
            if p_req > 0.0 and h > 0:
                if pa < p_req and pb < p_req:
                    below += h
                elif (pa < p_req) != (pb < p_req):
                    f = (p_req - pa) / (pb - pa)
                    below += h * (f if pa < p_req else 1.0 - f)
            x0, x1_ = y0, y1
            tk += h
            if hit:
                kind = hit
                break
        xe = (x0, x1_)
        if not kind:
            tk = float(pts[-1]) if n else t_end
        return self._finish(t, tk, xe, mode, j, kind, Ip, Ixi, Dm, below, p_lo_c, p_hi_c, eu_min,
                            samp_t, samp_x, j_next, Q0, Q1)

    def _finish(self, t: float, t_new: float, x: Any, mode: int, j: int, kind: str, Ip: float,
                Ixi: float, Dm: float, below: float, p_lo_c: float, p_hi_c: float, eu_min: float,
                samp_t: list[float], samp_x: list[tuple[float, float, float]], j_next: int,
                Q0: float, Q1: float) -> dict[str, Any]:
        m, Kp, sp = self.m, self.Kp, self.sp
        T = t_new - t
        if mode == _MOD:
            Iu = Kp * sp * T - Kp * Ip + Ixi
            ua, ubb, wa, wb = self.ub[j], self.ub[j + 1], self.wb[j], self.wb[j + 1]
            s = (wb - wa) / (ubb - ua)
            E = (wa - s * ua) * T + s * Iu
        else:
            us = 1.0 if mode == _FULL else self.umin
            Iu = us * T
            E = self.power(us) * T
        p, xi = float(x[0]), float(x[1])
        new_mode = mode
        if kind == "u_hi":
            new_mode = _FULL if j + 2 >= len(self.ub) else _MOD
        elif kind == "u_lo":
            new_mode = _MIN if j == 0 else _MOD
        elif kind == "leave":
            new_mode = _MOD
        u = 1.0 if new_mode == _FULL else self.umin if new_mode == _MIN else Kp * (sp - p) + xi
        u = min(max(u, self.umin), 1.0)
        m.seg = new_mode
        m.xi = u - Kp * (sp - p) if new_mode != _MOD else xi
        m.pi_u = u
        m.pi_w = self.power(u)
        return {"t_new": t_new, "p_new": p, "event": bool(kind), "kind": kind, "Ip": Ip, "E": E,
                "m_kg": self.F * Iu, "Dm": Dm, "below": below, "p_lo": p_lo_c, "p_hi": p_hi_c,
                "eu_min": eu_min, "samp_t": samp_t, "samp_x": samp_x, "j_next": j_next, "mode": mode}

    def sample_rows(self, rows: list[tuple[float, float, float]], mode: int
                    ) -> tuple[list[float], list[float], list[float]]:
        """(p, flow, power) of the PI machine at recorded samples (p, x_i, d)."""
        Kp, sp = self.Kp, self.sp
        ps, qs, ws = [], [], []
        for p, xi, _ in rows:
            u = 1.0 if mode == _FULL else self.umin if mode == _MIN else Kp * (sp - p) + xi
            u = min(max(u, self.umin), 1.0)
            ps.append(p)
            qs.append(self.F * u)
            ws.append(self.power(u))
        return ps, qs, ws

