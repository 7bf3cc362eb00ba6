"""DOP853 with events and dense output, Brent's root finder and bounded minimiser, in
NumPy only: what a single engine run needs, without importing SciPy (issue 13, cold start).

``import scipy.integrate`` costs 0.6–0.9 s of CPU on the project's machine (it imports
``scipy.optimize``, ``scipy.sparse``, ``scipy.special`` and ``scipy.linalg``) where a
discharge integrates in about 15 ms; ``airtank discharge`` must start in well under a second.
The algorithms are SciPy's, ported line by line so that a run gives the same steps, the
same event times and the same extrema as ``scipy.integrate.solve_ivp(method="DOP853")``,
``scipy.optimize.brentq`` and ``scipy.optimize.minimize_scalar(method="bounded")``
(tested against them to 1e-12 relative in ``tests/test_cold_start.py``):

* :func:`solve_ivp` — ``scipy.integrate._ivp.rk.DOP853`` (Hairer's DOP853: the 8th-order
  Dormand–Prince pair with the 5th/3rd-order error estimate and the 7th-order dense
  output), ``select_initial_step`` and the event location of ``scipy.integrate.solve_ivp``;
  only ``method="DOP853"`` with ``dense_output=True`` (the engine's default path); the
  stiff fallbacks (LSODA, Radau) stay with SciPy.
* :func:`brentq` — SciPy's ``brentq.c`` (Brent 1973, with SciPy's extrapolation step).
* :func:`minimize_bounded` — SciPy's ``_minimize_scalar_bounded`` (Brent's fminbound).

SciPy is BSD 3-Clause licensed (the notice is in :mod:`airtank.sim._dop853_coefficients`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import _dop853_coefficients as _c

__all__ = ["OdeResult", "OdeSolution", "brentq", "minimize_bounded", "solve_ivp", "solver_for"]

EPS = float(np.finfo(float).eps)
SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0

_NS = _c.N_STAGES
_A = _c.A[:_NS, :_NS]
_B = _c.B
_C = _c.C[:_NS]
_E3 = _c.E3
_E5 = _c.E5
_D = _c.D
_A_EXTRA = _c.A[_NS + 1:]
_C_EXTRA = _c.C[_NS + 1:]


def _norm(x: np.ndarray) -> float:
    return float(np.linalg.norm(x) / x.size ** 0.5)


class _Dense:
    """The 7th-order interpolant of one step (SciPy's ``Dop853DenseOutput``)."""

    __slots__ = ("F", "h", "t", "t_old", "y_old")

    def __init__(self, t_old: float, t: float, y_old: np.ndarray, F: np.ndarray) -> None:
        self.t_old, self.t, self.h, self.y_old, self.F = t_old, t, t - t_old, y_old, F

    def __call__(self, t: Any) -> np.ndarray:
        t = np.asarray(t)
        x = (t - self.t_old) / self.h
        if t.ndim == 0:
            y = np.zeros_like(self.y_old)
        else:
            x = x[:, None]
            y = np.zeros((len(x), len(self.y_old)), dtype=self.y_old.dtype)
        for i, f in enumerate(reversed(self.F)):
            y += f
            if i % 2 == 0:
                y *= x
            else:
                y *= 1 - x
        y += self.y_old
        return y.T


class _Constant:
    __slots__ = ("t", "t_old", "value")

    def __init__(self, t_old: float, t: float, value: np.ndarray) -> None:
        self.t_old, self.t, self.value = t_old, t, value

    def __call__(self, t: Any) -> np.ndarray:
        t = np.asarray(t)
        if t.ndim == 0:
            return self.value.copy()
        return np.repeat(self.value[:, None], t.shape[0], axis=1)


class OdeSolution:
    """The continuous solution: the step interpolants, picked by time (SciPy's
    ``OdeSolution`` for an ascending integration, ``alt_segment=False``)."""

    def __init__(self, ts: Sequence[float], interpolants: list[Any]) -> None:
        self.ts = np.asarray(ts, dtype=float)
        self.interpolants = interpolants
        self.n_segments = len(interpolants)
        self.t_min, self.t_max = float(self.ts[0]), float(self.ts[-1])

    def __call__(self, t: Any) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        if t.ndim == 0:
            ind = int(np.searchsorted(self.ts, t, side="left"))
            return self.interpolants[min(max(ind - 1, 0), self.n_segments - 1)](t)
        order = np.argsort(t, kind="stable")
        reverse = np.empty_like(order)
        reverse[order] = np.arange(order.shape[0])
        t_sorted = t[order]
        segments = np.searchsorted(self.ts, t_sorted, side="left") - 1
        np.clip(segments, 0, self.n_segments - 1, out=segments)
        ys = []
        start = 0
        bounds = np.flatnonzero(np.diff(segments)) + 1
        for end in [*bounds.tolist(), segments.size]:
            ys.append(self.interpolants[int(segments[start])](t_sorted[start:end]))
            start = end
        return np.hstack(ys)[:, reverse]


@dataclass
class OdeResult:
    """What :func:`solve_ivp` returns (the fields of SciPy's ``OdeResult`` the engine reads)."""

    t: np.ndarray
    y: np.ndarray
    sol: OdeSolution | None
    t_events: list[np.ndarray]
    y_events: list[np.ndarray]
    status: int
    message: str
    nfev: int = 0
    success: bool = field(init=False)

    def __post_init__(self) -> None:
        self.success = self.status >= 0


def brentq(f: Callable[[float], float], a: float, b: float, *, xtol: float = 2e-12,
           rtol: float = 4 * EPS, maxiter: int = 100) -> float:
    """A root of ``f`` in ``[a, b]`` (``f(a)``, ``f(b)`` of opposite signs) by Brent's method,
    as ``scipy.optimize.brentq``.

    >>> round(brentq(lambda x: x * x - 2.0, 0.0, 2.0), 12)
    1.414213562373
    """
    xpre, xcur = float(a), float(b)
    xblk = fblk = spre = scur = 0.0
    fpre, fcur = float(f(xpre)), float(f(xcur))
    if fpre == 0.0:
        return xpre
    if fcur == 0.0:
        return xcur
    if math.copysign(1.0, fpre) == math.copysign(1.0, fcur):
        raise ValueError("f(a) and f(b) must have different signs")
    for _ in range(maxiter):
        if fpre != 0.0 and fcur != 0.0 and math.copysign(1.0, fpre) != math.copysign(1.0, fcur):
            xblk, fblk = xpre, fpre
            spre = scur = xcur - xpre
        if abs(fblk) < abs(fcur):
            xpre, xcur, xblk = xcur, xblk, xcur
            fpre, fcur, fblk = fcur, fblk, fcur
        delta = (xtol + rtol * abs(xcur)) / 2.0
        sbis = (xblk - xcur) / 2.0
        if fcur == 0.0 or abs(sbis) < delta:
            return xcur
        if abs(spre) > delta and abs(fcur) < abs(fpre):
            if xpre == xblk:  # interpolate
                stry = -fcur * (xcur - xpre) / (fcur - fpre)
            else:  # extrapolate
                dpre = (fpre - fcur) / (xpre - xcur)
                dblk = (fblk - fcur) / (xblk - xcur)
                stry = -fcur * (fblk * dblk - fpre * dpre) / (dblk * dpre * (fblk - fpre))
            if 2.0 * abs(stry) < min(abs(spre), 3.0 * abs(sbis) - delta):  # good short step
                spre, scur = scur, stry
            else:
                spre = scur = sbis
        else:
            spre = scur = sbis
        xpre, fpre = xcur, fcur
        xcur += scur if abs(scur) > delta else (delta if sbis > 0 else -delta)
        fcur = float(f(xcur))
    raise RuntimeError("brentq: no convergence in the iteration limit")


def minimize_bounded(func: Callable[[float], float], bounds: tuple[float, float], *,
                     xatol: float = 1e-5, maxiter: int = 500) -> float:
    """The minimiser of ``func`` on ``bounds`` by Brent's bounded method (golden section with
    parabolic steps), as ``scipy.optimize.minimize_scalar(method="bounded")``; returns x.

    >>> round(minimize_bounded(lambda x: (x - 0.3) ** 2, (0.0, 1.0), xatol=1e-10), 8)
    0.3
    """
    x1, x2 = float(bounds[0]), float(bounds[1])
    if not (math.isfinite(x1) and math.isfinite(x2)) or x1 > x2:
        raise ValueError("bounds must be finite and ordered")
    sqrt_eps = math.sqrt(2.2e-16)
    golden_mean = 0.5 * (3.0 - math.sqrt(5.0))
    a, b = x1, x2
    fulc = a + golden_mean * (b - a)
    nfc = xf = fulc
    rat = e = 0.0
    x = xf
    fx = float(func(x))
    num = 1
    ffulc = fnfc = fx
    xm = 0.5 * (a + b)
    tol1 = sqrt_eps * abs(xf) + xatol / 3.0
    tol2 = 2.0 * tol1
    while abs(xf - xm) > (tol2 - 0.5 * (b - a)):
        golden = True
        if abs(e) > tol1:  # parabolic fit
            golden = False
            r = (xf - nfc) * (fx - ffulc)
            q = (xf - fulc) * (fx - fnfc)
            p = (xf - fulc) * q - (xf - nfc) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            q = abs(q)
            r = e
            e = rat
            if abs(p) < abs(0.5 * q * r) and p > q * (a - xf) and p < q * (b - xf):
                rat = (p + 0.0) / q
                x = xf + rat
                if (x - a) < tol2 or (b - x) < tol2:
                    si = float(np.sign(xm - xf)) + ((xm - xf) == 0)
                    rat = tol1 * si
            else:
                golden = True
        if golden:
            e = (a - xf) if xf >= xm else (b - xf)
            rat = golden_mean * e
        si = float(np.sign(rat)) + (rat == 0)
        x = xf + si * max(abs(rat), tol1)
        fu = float(func(x))
        num += 1
        if fu <= fx:
            if x >= xf:
                a = xf
            else:
                b = xf
            fulc, ffulc = nfc, fnfc
            nfc, fnfc = xf, fx
            xf, fx = x, fu
        else:
            if x < xf:
                a = x
            else:
                b = x
            if fu <= fnfc or nfc == xf:
                fulc, ffulc = nfc, fnfc
                nfc, fnfc = x, fu
            elif fu <= ffulc or fulc == xf or fulc == nfc:
                fulc, ffulc = x, fu
        xm = 0.5 * (a + b)
        tol1 = sqrt_eps * abs(xf) + xatol / 3.0
        tol2 = 2.0 * tol1
        if num >= maxiter:
            break
    return xf


def _rk_step(fun: Callable[[float, np.ndarray], np.ndarray], t: float, y: np.ndarray, f: np.ndarray,
             h: float, K: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    K[0] = f
    for s in range(1, _NS):
        dy = np.dot(K[:s].T, _A[s, :s]) * h
        K[s] = fun(t + _C[s] * h, y + dy)
    y_new = y + h * np.dot(K[:_NS].T, _B)
    f_new = fun(t + h, y_new)
    K[_NS] = f_new
    return y_new, f_new


def _error_norm(K: np.ndarray, h: float, scale: np.ndarray) -> float:
    err5 = np.dot(K.T, _E5) / scale
    err3 = np.dot(K.T, _E3) / scale
    e5 = float(np.linalg.norm(err5)) ** 2
    e3 = float(np.linalg.norm(err3)) ** 2
    if e5 == 0 and e3 == 0:
        return 0.0
    return abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * len(scale))


def _initial_step(fun: Callable[[float, np.ndarray], np.ndarray], t0: float, y0: np.ndarray, t_bound: float,
                  max_step: float, f0: np.ndarray, rtol: float, atol: np.ndarray) -> float:
    if y0.size == 0:
        return math.inf
    interval = abs(t_bound - t0)
    if interval == 0.0:
        return 0.0
    scale = atol + np.abs(y0) * rtol
    d0, d1 = _norm(y0 / scale), _norm(f0 / scale)
    h0 = 1e-6 if d0 < 1e-5 or d1 < 1e-5 else 0.01 * d0 / d1
    h0 = min(h0, interval)
    f1 = fun(t0 + h0, y0 + h0 * f0)
    d2 = _norm((f1 - f0) / scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1 / 8)  # error estimator of order 7
    return min(100 * h0, h1, interval, max_step)


def _event_root(event: Callable[..., float], interp: Any, t_old: float, t: float) -> float:
    def g(tt: float) -> float:
        return float(event(tt, interp(tt)))

    return brentq(g, t_old, t, xtol=4 * EPS, rtol=4 * EPS)


def solver_for(method: str) -> Callable[..., Any]:
    """The ``solve_ivp`` for a method: this module's for DOP853 (no SciPy import), SciPy's
    for the others (LSODA, Radau, BDF ...)."""
    if method == "DOP853":
        return solve_ivp
    from scipy.integrate import solve_ivp as scipy_solve_ivp

    return scipy_solve_ivp


def solve_ivp(fun: Callable[[float, np.ndarray], Any], t_span: tuple[float, float], y0: Any, *,
              rtol: float = 1e-3, atol: Any = 1e-6, max_step: float = math.inf,
              events: Sequence[Callable[..., float]] | None = None, method: str = "DOP853",
              dense_output: bool = True) -> OdeResult:
    """Integrate ``dy/dt = fun(t, y)`` over ``t_span`` (forwards) with DOP853, as
    ``scipy.integrate.solve_ivp(fun, t_span, y0, method="DOP853", dense_output=True, ...)``.

    ``events`` are functions ``g(t, y)`` with SciPy's optional attributes ``terminal``
    (stop at the first root) and ``direction``; their roots are located on the dense output
    by :func:`brentq`.  Exceptions raised by ``fun`` propagate.

    >>> r = solve_ivp(lambda t, y: -y, (0.0, 1.0), [1.0], rtol=1e-10, atol=1e-12)
    >>> bool(abs(r.y[0, -1] - math.exp(-1.0)) < 1e-9)
    True
    """
    if method != "DOP853" or not dense_output:
        raise ValueError("airtank.sim._ode.solve_ivp implements DOP853 with dense output only")
    t0, tf = float(t_span[0]), float(t_span[1])
    if not tf > t0:
        raise ValueError("t_span must be increasing")
    y = np.array(y0, dtype=float)
    n = y.size
    nfev = 0

    def f_(t: float, yy: np.ndarray) -> np.ndarray:
        nonlocal nfev
        nfev += 1
        return np.asarray(fun(t, yy), dtype=float)

    if rtol < 100 * EPS:
        rtol = 100 * EPS
    atol_a = np.asarray(atol, dtype=float)
    if atol_a.ndim > 0 and atol_a.shape != (n,):
        raise ValueError("atol has the wrong shape")
    if max_step <= 0:
        raise ValueError("max_step must be positive")
    t = t0
    f = f_(t, y)
    h_abs = _initial_step(f_, t, y, tf, max_step, f, rtol, atol_a)
    K_ext = np.empty((_c.N_STAGES_EXTENDED, n))
    K = K_ext[:_NS + 1]
    exponent = -1.0 / 8.0

    ev = list(events or [])
    terminal = [bool(getattr(e, "terminal", False)) for e in ev]
    direction = np.array([float(getattr(e, "direction", 0.0)) for e in ev])
    g = [e(t, y) for e in ev]
    t_events: list[list[float]] = [[] for _ in ev]
    y_events: list[list[np.ndarray]] = [[] for _ in ev]
    ts, ys, interpolants = [t], [y], []
    status: int | None = None
    message = "The solver successfully reached the end of the integration interval."
    while status is None:
        t_old, y_old = t, y
        if t == tf:  # (SciPy's corner case of no integration)
            status = 0
            interp: Any = _Constant(t_old, t, y)
        else:
            min_step = 10 * abs(np.nextafter(t, math.inf) - t)
            h_abs_ = max_step if h_abs > max_step else (min_step if h_abs < min_step else h_abs)
            rejected = False
            while True:
                if h_abs_ < min_step:
                    status = -1
                    message = "Required step size is less than spacing between numbers."
                    break
                t_new = t + h_abs_
                if t_new - tf > 0:
                    t_new = tf
                h = t_new - t
                h_abs_ = abs(h)
                y_new, f_new = _rk_step(f_, t, y, f, h, K)
                scale = atol_a + np.maximum(np.abs(y), np.abs(y_new)) * rtol
                err = _error_norm(K, h, scale)
                if err < 1:
                    factor = MAX_FACTOR if err == 0 else min(MAX_FACTOR, SAFETY * err ** exponent)
                    if rejected:
                        factor = min(1.0, factor)
                    h_abs_ *= factor
                    break
                h_abs_ *= max(MIN_FACTOR, SAFETY * err ** exponent)
                rejected = True
            if status == -1:
                break
            h_abs = h_abs_
            t, y, f = t_new, y_new, f_new
            if t - tf >= 0:
                status = 0
            # the dense output of the step (SciPy's DOP853._dense_output_impl)
            for s, (a, c) in enumerate(zip(_A_EXTRA, _C_EXTRA, strict=True), start=_NS + 1):
                dy = np.dot(K_ext[:s].T, a[:s]) * h
                K_ext[s] = f_(t_old + c * h, y_old + dy)
            F = np.empty((_c.INTERPOLATOR_POWER, n))
            f_old = K_ext[0]
            delta_y = y - y_old
            F[0] = delta_y
            F[1] = h * f_old - delta_y
            F[2] = 2 * delta_y - h * (f + f_old)
            F[3:] = h * np.dot(_D, K_ext)
            interp = _Dense(t_old, t, y_old, F)
        interpolants.append(interp)
        if ev:
            g_new = [e(t, y) for e in ev]
            ga, gb = np.asarray(g), np.asarray(g_new)
            up = (ga <= 0) & (gb >= 0)
            down = (ga >= 0) & (gb <= 0)
            active = np.nonzero((up & (direction > 0)) | (down & (direction < 0))
                                | ((up | down) & (direction == 0)))[0]
            if active.size:
                roots = np.asarray([_event_root(ev[k], interp, t_old, t) for k in active])
                if any(terminal[k] and not t_events[k] for k in active):
                    order = np.argsort(roots)
                    active, roots = active[order], roots[order]
                    first = next(i for i, k in enumerate(active) if terminal[k] and not t_events[k])
                    active, roots = active[:first + 1], roots[:first + 1]
                    for k, te in zip(active, roots, strict=True):
                        t_events[k].append(float(te))
                        y_events[k].append(interp(te))
                    status = 1
                    message = "A termination event occurred."
                    t = float(roots[-1])
                    y = interp(t)
                else:
                    for k, te in zip(active, roots, strict=True):
                        t_events[k].append(float(te))
                        y_events[k].append(interp(te))
            g = g_new
        if len(ts) > 1 and ts[-1] == t:
            interpolants.pop()
        else:
            ts.append(t)
            ys.append(y)
    sol = OdeSolution(ts, interpolants) if interpolants else OdeSolution([t0, t0], [_Constant(t0, t0, ys[0])])
    return OdeResult(t=np.array(ts), y=np.vstack(ys).T, sol=sol,
                     t_events=[np.asarray(x) for x in t_events], y_events=[np.asarray(x) for x in y_events],
                     status=int(status), message=message, nfev=nfev)
