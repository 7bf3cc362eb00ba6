"""Closed-form charge and discharge of a tank through an ISO 6358 (1989, m = ½) component.

Polytropic tank (p/ρⁿ = const, ideal gas; n = 1 isothermal, n = κ adiabatic discharge):

.. math::

    \\text{discharge: } \\frac{dp}{dt} = -\\frac{nRT}{V} C\\rho_N p\\sqrt{\\frac{T_N}{T}}
    \\varphi\\Bigl(\\frac{p_b}{p}\\Bigr), \\qquad T = T_0 (p/p_0)^{(n-1)/n}

    \\text{charge: } \\frac{dp}{dt} = \\frac{nRT}{V} C\\rho_N p_s\\sqrt{\\frac{T_N}{T_s}}
    \\varphi\\Bigl(\\frac{p}{p_s}\\Bigr)

(review eqs. 44–47, 53–55).  The adiabatic *charge* with the full energy balance has
dp/dt = κ R T_s q_in/V (the entering enthalpy, not a polytrope): ``model="adiabatic"``.

The time integrals are done exactly: choked phases in closed form (powers / logarithms),
the subsonic phase with the substitution r = b + (1 − b) sin θ, which turns
dr/φ(r) into (1 − b) dθ — f_C = π/2 for a full subsonic charge (review eq. 69, erratum 4)
and, for n = 1, f_D = ∫dθ/(b + (1 − b) sin θ) in closed form — and otherwise a smooth
integrand integrated by 4×16-point Gauss–Legendre (error < 1e-12).  The laminar band
(r > r_lam) is integrated in closed form (n = 1) or after a logarithmic substitution.
All functions are NumPy-vectorised over every argument.

>>> t = discharge_time(10e5, 2e5, 1e5, 0.05, 1e-8, 0.5, 293.15)
>>> round(float(t), 3)
80.701
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ..constants import R_AIR, RHO_ANR, T_ANR
from ..flow.iso6358 import R_LAM_DEFAULT

__all__ = [
    "charge_pressure", "charge_shape", "charge_time", "discharge_pressure", "discharge_shape",
    "discharge_time", "f_C", "f_D", "polytropic_index", "review_charge", "review_discharge",
]

# --- how the closed forms are evaluated fast ------------------------------------------
# Both reduce to a dimensionless integral times a time scale:
#   discharge:  k t = F_D(P_e, r_b, b, e, r_l),  P = p/p0, r_b = pb/p0, e = (n − 1)/(2n)
#   charge:     A t = F_C(x_0, x_e, b, e₂, r_l),  x = p/ps,  e₂ = (n − 1)/n (0: adiabatic)
# V, C, T0 (and Ts) enter only k or A (:func:`discharge_shape`, :func:`charge_shape`), so a
# sweep evaluates F once per distinct shape and scales.  Arrays are processed in blocks of
# ``_BLOCK`` elements so that the temporaries stay in cache; scalars use only ``math``.
# Where e = 0 every phase has an elementary closed form; otherwise the subsonic phase is
# a smooth integral done by 2×12-point Gauss–Legendre (after θ = θ* + eˢ for b < 0.3, which
# moves the integrand's real zero θ* = −asin(b/(1 − b)) away) and the laminar band by
# its logarithm plus a 4-point rule for a smooth remainder.

_BLOCK = 4096
_E_ZERO = 1e-12  # |e| below this: the isothermal / energy-balance closed form
_B_EXP = 0.3


def _nodes01(npts: int, panels: int) -> tuple[tuple[float, ...], tuple[float, ...]]:
    x, w = np.polynomial.legendre.leggauss(npts)
    xs: list[float] = []
    ws: list[float] = []
    for k in range(panels):
        xs += [float((k + 0.5 * (xi + 1.0)) / panels) for xi in x]
        ws += [float(0.5 * wi / panels) for wi in w]
    return tuple(xs), tuple(ws)


_SX, _SW = _nodes01(12, 2)  # error < 2e-11 for b ≥ 0.01, < 2e-13 for b ≥ 0.05
_LX, _LW = _nodes01(4, 1)


def _arr(*xs: Any) -> list[np.ndarray]:
    return [np.asarray(x, dtype=float) for x in xs]


def _is_scalar(*xs: Any) -> bool:
    return all(isinstance(x, float | int) for x in xs)


def _rl(b: Any, r_lam: float) -> Any:
    if r_lam >= 1.0:
        return np.ones_like(b) if isinstance(b, np.ndarray) else 1.0
    return np.maximum(r_lam, b + 1e-12) if isinstance(b, np.ndarray) else max(r_lam, b + 1e-12)


# ---------------------------------------------------------------- vector kernels (1-D)
def _athz(z: np.ndarray) -> np.ndarray:
    """atanh(√z)/√z for z < 1 (atan(√−z)/√−z for z < 0, series near 0)."""
    sq = np.sqrt(np.abs(z))
    with np.errstate(divide="ignore", invalid="ignore"):
        pos = np.arctanh(np.where(z > 0, sq, 0.0)) / sq
        neg = np.arctan(np.where(z < 0, sq, 0.0)) / sq
    ser = 1.0 + z * (1.0 / 3.0 + z * (0.2 + z * (1.0 / 7.0 + z / 9.0)))
    return np.where(np.abs(z) < 1e-3, ser, np.where(z > 0, pos, neg))


def _u(x: np.ndarray) -> np.ndarray:
    """tan(asin(x)/2) without trigonometry."""
    return x / (1.0 + np.sqrt(1.0 - x * x))


def _inv_sin_int(b: np.ndarray, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """∫ dθ/(b + (1 − b) sin θ) from asin x₁ to asin x₂ (0 ≤ x₁ ≤ x₂ ≤ 1), closed form.

    With u = tan(θ/2) the integral is 2∫du/(b u² + 2(1 − b)u + b) = 2g·atanh(y)/y with
    g = (u₂ − u₁)/(b D), D = u₁u₂ + (1 − b)(u₁ + u₂)/b + 1, y² = (1 − 2b) g²: one formula
    for every b (atan for b > ½, the series at b = ½)."""
    u1 = _u(x1)
    u2 = _u(x2)
    D = u1 * u2 + (1.0 - b) / b * (u1 + u2) + 1.0
    g = (u2 - u1) / (b * D)
    return 2.0 * g * _athz((1.0 - 2.0 * b) * g * g)


def _sin_pow_int(b: np.ndarray, a: np.ndarray, t1: np.ndarray, t2: np.ndarray) -> np.ndarray:
    """∫ (b + (1 − b) sin θ)^a dθ from t1 to t2 ⊂ [0, π/2] (Gauss–Legendre, see above)."""
    out = np.empty_like(t1)
    low = b < _B_EXP
    for sel in (low, ~low):
        if not sel.any():
            continue
        idx: Any = slice(None) if sel.all() else np.nonzero(sel)[0]
        bb, aa, lo, hi = b[idx], a[idx], t1[idx], t2[idx]
        cc = 1.0 - bb
        acc = np.zeros_like(bb)
        th = np.empty_like(bb)
        w = np.empty_like(bb)
        if sel is low:
            ts = -np.arcsin(bb / cc)
            lo = np.log(lo - ts)
            L = np.log(hi - ts) - lo
            es = np.empty_like(bb)
            for x, wt in zip(_SX, _SW, strict=True):
                np.multiply(L, x, out=es)
                es += lo
                np.exp(es, out=es)
                np.add(ts, es, out=th)
                np.sin(th, out=w)
                w *= cc
                w += bb
                np.power(w, aa, out=w)
                w *= es
                w *= wt
                acc += w
        else:
            L = hi - lo
            for x, wt in zip(_SX, _SW, strict=True):
                np.multiply(L, x, out=th)
                th += lo
                np.sin(th, out=w)
                w *= cc
                w += bb
                np.power(w, aa, out=w)
                w *= wt
                acc += w
        acc *= L
        out[idx] = acc
    return out


def _split(mask: np.ndarray, f_true: Callable[[Any], np.ndarray], f_false: Callable[[Any], np.ndarray],
           like: np.ndarray) -> np.ndarray:
    """Evaluate f_true on mask, f_false elsewhere (each given an index)."""
    if mask.all():
        return f_true(slice(None))
    if not mask.any():
        return f_false(slice(None))
    out = np.empty_like(like)
    i = np.nonzero(mask)[0]
    j = np.nonzero(~mask)[0]
    out[i] = f_true(i)
    out[j] = f_false(j)
    return out


def _dis_core(Pe: np.ndarray, rb: np.ndarray, de: np.ndarray, b: np.ndarray, e: np.ndarray,
              rl: np.ndarray) -> np.ndarray:
    """k·t of the discharge (dimensionless); de = Pe − rb computed without cancellation."""
    iso = np.abs(e) < _E_ZERO
    Pc = rb / b
    Pl = rb / rl
    # choked: ∫ P^(−1−e) dP from max(Pe, Pc) to 1
    lo = np.maximum(Pe, Pc)
    Lc = -np.log(lo)
    with np.errstate(divide="ignore", invalid="ignore"):
        ch = np.where(iso, Lc, np.expm1(e * Lc) / np.where(iso, 1.0, e))
    ch = np.where(lo < 1.0, ch, 0.0)
    # subsonic: r from rb/min(1, Pc) to rb/max(Pe, Pl)
    ps_hi = np.minimum(1.0, Pc)
    ps_lo = np.maximum(Pe, Pl)
    c = 1.0 - b
    xa = np.clip((rb / ps_hi - b) / c, 0.0, 1.0)
    xb = np.clip((rb / ps_lo - b) / c, 0.0, 1.0)
    xa = np.minimum(xa, xb)

    def sub_iso(i: Any) -> np.ndarray:
        return _inv_sin_int(b[i], xa[i], xb[i])

    def sub_poly(i: Any) -> np.ndarray:
        return rb[i] ** (-e[i]) * _sin_pow_int(b[i], e[i] - 1.0, np.arcsin(xa[i]), np.arcsin(xb[i]))

    sub = np.where(ps_hi > ps_lo, c * _split(iso, sub_iso, sub_poly, Pe), 0.0)
    # laminar band: dP/dt ∝ −P^e (P − rb); ∫ dP / (P^e (P − rb)) from Pe to min(1, Pl)
    pl_hi = np.minimum(1.0, Pl)
    act = pl_hi > Pe
    if not act.any():
        return ch + sub
    xl = (rl - b) / c
    phl = np.sqrt(np.maximum(1.0 - xl * xl, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        fac = np.where(act, (1.0 - rl) / np.where(phl > 0, phl, 1.0), 0.0)
        dhi = np.where(act, pl_hi - rb, rb)
        dlo = np.where(act, de, rb)
        lnr = np.log(dhi / dlo)

    def lam_poly(i: Any) -> np.ndarray:
        r, ee, d0, d1 = rb[i], e[i], dlo[i], dhi[i]
        acc = np.zeros_like(r)
        for x, wt in zip(_LX, _LW, strict=True):
            d = d0 + (d1 - d0) * x
            acc += wt * np.expm1(-ee * np.log1p(d / r)) / d
        return r ** (-ee) * (lnr[i] + (d1 - d0) * acc)

    lam = fac * _split(iso, lambda i: lnr[i], lam_poly, Pe)
    return ch + sub + np.where(act, lam, 0.0)


def _chg_core(x0: np.ndarray, xe: np.ndarray, y0: np.ndarray, ye: np.ndarray, b: np.ndarray,
              e2: np.ndarray, rl: np.ndarray) -> np.ndarray:
    """A·t of the charge (dimensionless); y = 1 − x computed without cancellation."""
    iso = np.abs(e2) < _E_ZERO
    # choked: ∫ x^(−e2) dx from x0 to min(xe, b)
    hi = np.minimum(xe, b)
    q = 1.0 - e2
    ch = np.where(hi > x0, (hi**q - x0**q) / q, 0.0)
    # subsonic: x from max(x0, b) to min(xe, rl)
    c = 1.0 - b
    lo2 = np.maximum(x0, b)
    hi2 = np.minimum(xe, rl)
    x1 = np.clip((lo2 - b) / c, 0.0, 1.0)
    x2 = np.clip((hi2 - b) / c, 0.0, 1.0)

    def sub_iso(i: Any) -> np.ndarray:
        a1, a2 = x1[i], x2[i]
        c1, c2 = np.sqrt(1.0 - a1 * a1), np.sqrt(1.0 - a2 * a2)
        return np.arctan2(a2 * c1 - a1 * c2, c1 * c2 + a1 * a2)

    def sub_poly(i: Any) -> np.ndarray:
        return _sin_pow_int(b[i], -e2[i], np.arcsin(x1[i]), np.arcsin(x2[i]))

    sub = np.where(hi2 > lo2, c * _split(iso, sub_iso, sub_poly, x0), 0.0)
    # laminar band: ∫ x^(−e2) dx/(1 − x) from max(x0, rl) to xe
    lo3 = np.maximum(x0, rl)
    act = xe > lo3
    if not act.any():
        return ch + sub
    xl = (rl - b) / c
    phl = np.sqrt(np.maximum(1.0 - xl * xl, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        fac = np.where(act, (1.0 - rl) / np.where(phl > 0, phl, 1.0), 0.0)
        yhi = np.where(act, np.where(x0 > rl, y0, 1.0 - rl), 0.5)
        ylo = np.where(act, ye, 0.5)
        lnr = np.log(yhi / ylo)

    def lam_poly(i: Any) -> np.ndarray:
        ee, y1, y2 = e2[i], yhi[i], ylo[i]
        acc = np.zeros_like(ee)
        for x, wt in zip(_LX, _LW, strict=True):
            y = y1 + (y2 - y1) * x
            acc += wt * np.expm1(-ee * np.log1p(-y)) / y
        return lnr[i] + (y1 - y2) * acc

    lam = fac * _split(iso, lambda i: lnr[i], lam_poly, x0)
    return ch + sub + np.where(act, lam, 0.0)


# ---------------------------------------------------------------- scalar kernels (math)
def _athz_s(z: float) -> float:
    if abs(z) < 1e-3:
        return 1.0 + z * (1.0 / 3.0 + z * (0.2 + z * (1.0 / 7.0 + z / 9.0)))
    s = math.sqrt(abs(z))
    return math.atanh(s) / s if z > 0 else math.atan(s) / s


def _inv_sin_int_s(b: float, x1: float, x2: float) -> float:
    u1 = x1 / (1.0 + math.sqrt(1.0 - x1 * x1))
    u2 = x2 / (1.0 + math.sqrt(1.0 - x2 * x2))
    D = u1 * u2 + (1.0 - b) / b * (u1 + u2) + 1.0
    g = (u2 - u1) / (b * D)
    return 2.0 * g * _athz_s((1.0 - 2.0 * b) * g * g)


def _sin_pow_int_s(b: float, a: float, t1: float, t2: float) -> float:
    c = 1.0 - b
    sin = math.sin
    acc = 0.0
    if b < _B_EXP:
        ts = -math.asin(b / c)
        lo = math.log(t1 - ts)
        L = math.log(t2 - ts) - lo
        exp = math.exp
        for x, wt in zip(_SX, _SW, strict=True):
            es = exp(lo + L * x)
            acc += wt * es * (b + c * sin(ts + es)) ** a
    else:
        L = t2 - t1
        for x, wt in zip(_SX, _SW, strict=True):
            acc += wt * (b + c * sin(t1 + L * x)) ** a
    return acc * L


def _clip01(x: float) -> float:
    return 0.0 if x < 0.0 else (1.0 if x > 1.0 else x)


def _dis_core_s(Pe: float, rb: float, de: float, b: float, e: float, rl: float) -> float:
    iso = abs(e) < _E_ZERO
    Pc, Pl = rb / b, rb / rl
    out = 0.0
    lo = max(Pe, Pc)
    if lo < 1.0:
        Lc = -math.log(lo)
        out += Lc if iso else math.expm1(e * Lc) / e
    ps_hi, ps_lo = min(1.0, Pc), max(Pe, Pl)
    c = 1.0 - b
    if ps_hi > ps_lo:
        xb = _clip01((rb / ps_lo - b) / c)
        xa = min(_clip01((rb / ps_hi - b) / c), xb)
        if iso:
            out += c * _inv_sin_int_s(b, xa, xb)
        else:
            out += c * rb ** (-e) * _sin_pow_int_s(b, e - 1.0, math.asin(xa), math.asin(xb))
    pl_hi = min(1.0, Pl)
    if pl_hi > Pe:
        xl = (rl - b) / c
        fac = (1.0 - rl) / math.sqrt(max(1.0 - xl * xl, 0.0))
        d1, d0 = pl_hi - rb, de
        lnr = math.log(d1 / d0)
        if iso:
            out += fac * lnr
        else:
            acc = 0.0
            for x, wt in zip(_LX, _LW, strict=True):
                d = d0 + (d1 - d0) * x
                acc += wt * math.expm1(-e * math.log1p(d / rb)) / d
            out += fac * rb ** (-e) * (lnr + (d1 - d0) * acc)
    return out


def _chg_core_s(x0: float, xe: float, y0: float, ye: float, b: float, e2: float, rl: float) -> float:
    iso = abs(e2) < _E_ZERO
    out = 0.0
    hi = min(xe, b)
    if hi > x0:
        q = 1.0 - e2
        out += (hi**q - x0**q) / q
    c = 1.0 - b
    lo2, hi2 = max(x0, b), min(xe, rl)
    if hi2 > lo2:
        x1, x2 = _clip01((lo2 - b) / c), _clip01((hi2 - b) / c)
        if iso:
            c1, c2 = math.sqrt(1.0 - x1 * x1), math.sqrt(1.0 - x2 * x2)
            out += c * math.atan2(x2 * c1 - x1 * c2, c1 * c2 + x1 * x2)
        else:
            out += c * _sin_pow_int_s(b, -e2, math.asin(x1), math.asin(x2))
    lo3 = max(x0, rl)
    if xe > lo3:
        xl = (rl - b) / c
        fac = (1.0 - rl) / math.sqrt(max(1.0 - xl * xl, 0.0))
        y1 = y0 if x0 > rl else 1.0 - rl
        lnr = math.log(y1 / ye)
        if iso:
            out += fac * lnr
        else:
            acc = 0.0
            for x, wt in zip(_LX, _LW, strict=True):
                y = y1 + (ye - y1) * x
                acc += wt * math.expm1(-e2 * math.log1p(-y)) / y
            out += fac * (lnr + (y1 - ye) * acc)
    return out


def _blocks(f: Callable[..., np.ndarray], shape: tuple[int, ...], *cols: np.ndarray) -> np.ndarray:
    """Apply a 1-D kernel block by block to flattened, broadcast columns."""
    size = int(np.prod(shape))
    flat = [np.ascontiguousarray(np.broadcast_to(c, shape)).reshape(-1) for c in cols]
    out = np.empty(size)
    for s in range(0, size, _BLOCK):
        sl = slice(s, min(s + _BLOCK, size))
        out[sl] = f(*(c[sl] for c in flat))
    return out.reshape(shape)


# ---------------------------------------------------------------- public functions
def f_C(b: Any, r1: Any = None, r2: Any = 1.0) -> Any:
    """Subsonic charge integral of review eq. (69) in closed form.

    f_C = arcsin x₂ − arcsin x₁ with x = (r − b)/(1 − b), r = p/p_in; the full subsonic
    charge (r₁ = b → r₂ = 1) gives π/2 whatever b is.

    >>> round(f_C(0.3), 12) == round(math.pi / 2, 12)
    True
    """
    b = np.asarray(b, dtype=float)
    r1 = b if r1 is None else np.asarray(r1, dtype=float)
    x1 = np.clip((r1 - b) / (1 - b), 0, 1)
    x2 = np.clip((np.asarray(r2, dtype=float) - b) / (1 - b), 0, 1)
    out = np.arcsin(x2) - np.arcsin(x1)
    return float(out) if np.ndim(out) == 0 else out


def f_D(b: Any, r1: Any = None, r2: Any = 1.0) -> Any:
    """Subsonic discharge integral of review eq. (84) (isothermal), in closed form.

    f_D = ∫ dθ/(b + (1 − b) sin θ) between θ(r₁) and θ(r₂), r = p_out/p, θ = asin x,
    x = (r − b)/(1 − b).  The full subsonic discharge (r from b to 1) takes τ (1 − b) f_D
    (review eq. 85).  One formula for every b (no special case at b = ½):

    .. math:: f_D = 2g\\,\\frac{\\operatorname{artanh} y}{y},\\quad
        g = \\frac{u_2 - u_1}{b\\,(u_1u_2 + (1-b)(u_1+u_2)/b + 1)},\\quad
        y^2 = (1 - 2b)\\,g^2,\\quad u = \\tan\\frac{\\theta}{2} = \\frac{x}{1 + \\sqrt{1 - x^2}}

    >>> from scipy.integrate import quad
    >>> ref = quad(lambda p: 1 / math.sqrt(p**2 * 0.7**2 - (1.0 - 0.3 * p)**2), 1.0, 1 / 0.3)[0]
    >>> bool(abs(f_D(0.3) - ref) < 1e-8)
    True
    >>> bool(abs(f_D(0.5) - 2.0) < 1e-15)   # ∫₀^{π/2} 2 dθ/(1 + sin θ) = 2
    True
    """
    b, r2a = _arr(b, r2)
    r1a = b if r1 is None else np.asarray(r1, dtype=float)
    x1 = np.clip((r1a - b) / (1 - b), 0, 1)
    x2 = np.clip((r2a - b) / (1 - b), 0, 1)
    bb, xx1, xx2 = np.broadcast_arrays(b, x1, x2)
    out = _inv_sin_int(bb.reshape(-1), xx1.reshape(-1), xx2.reshape(-1)).reshape(bb.shape)
    return float(out) if np.ndim(out) == 0 else out


def _check(kind: str, p0: Any, p_end: Any, p_other: Any, V: Any, C: Any, b: Any, T0: Any, n: Any,
           Ts: Any = 293.15) -> None:
    """InputError (never NaN) for inputs outside the closed forms' domain."""
    from ..errors import InputError

    def bad(x: Any) -> bool:
        return not bool(np.all(x)) if isinstance(x, np.ndarray) else not x

    if kind == "discharge" and bad((p_other < p_end) & (p_end <= p0) if isinstance(p0 + p_end + p_other, np.ndarray)
                                   else p_other < p_end <= p0):
        raise InputError("the discharge needs back pressure < p_end <= p0 [Pa abs] (the tank never falls to or "
                         "below the back pressure)", param="p_end")
    if kind == "charge" and bad((p0 <= p_end) & (p_end < p_other) if isinstance(p0 + p_end + p_other, np.ndarray)
                                else p0 <= p_end < p_other):
        raise InputError("the charge needs p0 <= p_end < supply pressure [Pa abs] (the tank never reaches the "
                         "supply pressure)", param="p_end")
    for name, x in (("V", V), ("C", C), ("T0", T0), ("Ts", Ts), ("pb" if kind == "discharge" else "p0",
                                                                  p_other if kind == "discharge" else p0)):
        if bad(np.asarray(x) > 0) if isinstance(x, np.ndarray) else not x > 0:
            raise InputError(f"{name} must be positive", param=name)
    if bad((np.asarray(b) > 0) & (np.asarray(b) < 1)) if isinstance(b, np.ndarray) else not 0 < b < 1:
        raise InputError("critical pressure ratio b must be in (0, 1)", param="b")
    if bad(np.asarray(n) >= 1.0) if isinstance(n, np.ndarray) else not n >= 1.0:
        raise InputError("polytropic index n must be at least 1", param="n")


def discharge_tau(V: Any, C: Any, T0: Any, *, R: float = R_AIR) -> Any:
    """Time scale [s] of the discharge: t = τ · :func:`discharge_shape`.

    .. math:: \\tau = \\frac{V}{R\\,C\\,\\rho_N\\sqrt{R_{air}/R}\\sqrt{T_N T_0}}
    """
    return V / (R * C * math.sqrt(R_AIR / R) * RHO_ANR * np.sqrt(T_ANR * np.asarray(T0, dtype=float)))


def discharge_shape(p0: Any, p_end: Any, pb: Any, b: Any, n: Any = 1.0, *,
                    r_lam: float = R_LAM_DEFAULT) -> Any:
    """Dimensionless discharge time t/τ (see :func:`discharge_tau`); depends on the
    pressures, b and n only, so a sweep over V, C, T0 needs it once per shape."""
    if _is_scalar(p0, p_end, pb, b, n):
        p0, p_end, pb, b, n = float(p0), float(p_end), float(pb), float(b), float(n)
        return _dis_core_s(p_end / p0, pb / p0, (p_end - pb) / p0, b, (n - 1.0) / (2.0 * n), _rl(b, r_lam)) / n
    p0, p_end, pb, b, n = _arr(p0, p_end, pb, b, n)
    shape = np.broadcast_shapes(p0.shape, p_end.shape, pb.shape, b.shape, n.shape)

    def kern(P0: np.ndarray, PE: np.ndarray, PB: np.ndarray, B: np.ndarray, N: np.ndarray) -> np.ndarray:
        return _dis_core(PE / P0, PB / P0, (PE - PB) / P0, B, (N - 1.0) / (2.0 * N), _rl(B, r_lam)) / N

    out = _blocks(kern, shape, p0, p_end, pb, b, n)
    return float(out) if out.ndim == 0 else out


def discharge_time(p0: Any, p_end: Any, pb: Any, V: Any, C: Any, b: Any, T0: Any, n: Any = 1.0,
                   *, R: float = R_AIR, r_lam: float = R_LAM_DEFAULT) -> Any:
    """Time [s] for a polytropic tank to fall from p0 to p_end [Pa abs] through an ISO 6358
    (m = ½) component to back pressure pb < p_end.

    Parameters
    ----------
    p0, p_end, pb : pressures [Pa abs], p0 ≥ p_end > pb
    V : tank volume [m³]
    C : sonic conductance [m³/(s·Pa)]
    b : critical pressure ratio (0, 1)
    T0 : initial gas temperature [K]
    n : polytropic index (1 isothermal, κ adiabatic)
    R : gas constant [J/(kg K)] (the flow scales with √(R_air/R))
    r_lam : start of the laminar band (1 to switch it off)

    Scalars take a pure-``math`` path (a few µs); arrays are evaluated in cache-sized
    blocks.  ``discharge_time == discharge_shape(...) * discharge_tau(...)``.

    >>> round(discharge_time(10e5, 2e5, 1e5, 0.05, 1e-8, 0.5, 293.15, 1.4), 3)
    64.809
    """
    if _is_scalar(p0, p_end, pb, V, C, b, T0, n):
        _check("discharge", p0, p_end, pb, V, C, b, T0, n)
        tau = float(V) / (R * float(C) * math.sqrt(R_AIR / R) * RHO_ANR * math.sqrt(T_ANR * float(T0)))
        return float(discharge_shape(p0, p_end, pb, b, n, r_lam=r_lam)) * tau
    p0, p_end, pb, V, C, b, T0, n = _arr(p0, p_end, pb, V, C, b, T0, n)
    _check("discharge", p0, p_end, pb, V, C, b, T0, n)
    out = discharge_shape(p0, p_end, pb, b, n, r_lam=r_lam) * discharge_tau(V, C, T0, R=R)
    return float(out) if np.ndim(out) == 0 else out


def _charge_model(model: str) -> bool:
    """True for the charge whose pressure follows dp/dt = n R T_s q_in/V (``"adiabatic"``, n = κ,
    and ``"control-volume"``, the control-volume polytrope of ``thermal="polytropic"``, any n);
    False for the tank on p/ρⁿ = const (``"polytropic"``: isothermal, the review's polytrope)."""
    if model not in ("polytropic", "adiabatic", "control-volume"):
        from ..errors import InputError

        raise InputError(f"unknown closed-form charge model {model!r}: use polytropic, adiabatic or "
                         "control-volume", param="model")
    return model != "polytropic"


def charge_tau(V: Any, C: Any, T0: Any, Ts: Any, *, model: str = "polytropic", R: float = R_AIR) -> Any:
    """Time scale [s] of the charge: t = τ · :func:`charge_shape`.

    .. math:: \\tau = \\frac{V}{R\\,T_x\\,C\\,\\rho_N\\sqrt{R_{air}/R}\\sqrt{T_N/T_s}},
        \\quad T_x = T_0 \\text{ (polytropic)},\\ T_s \\text{ (adiabatic)}
    """
    Ts = np.asarray(Ts, dtype=float)
    Tx = Ts if _charge_model(model) else np.asarray(T0, dtype=float)
    return V / (R * Tx * C * math.sqrt(R_AIR / R) * RHO_ANR * np.sqrt(T_ANR / Ts))


def charge_shape(p0: Any, p_end: Any, ps: Any, b: Any, n: Any = 1.0, *, model: str = "polytropic",
                 r_lam: float = R_LAM_DEFAULT) -> Any:
    """Dimensionless charge time t/τ (see :func:`charge_tau`): pressures, b, n only."""
    adi = _charge_model(model)
    if _is_scalar(p0, p_end, ps, b, n):
        p0, p_end, ps, b, n = float(p0), float(p_end), float(ps), float(b), float(n)
        e2 = 0.0 if adi else (n - 1.0) / n
        core = _chg_core_s(p0 / ps, p_end / ps, (ps - p0) / ps, (ps - p_end) / ps, b, e2, _rl(b, r_lam))
        return core / n * (p0 / ps) ** e2
    p0, p_end, ps, b, n = _arr(p0, p_end, ps, b, n)
    shape = np.broadcast_shapes(p0.shape, p_end.shape, ps.shape, b.shape, n.shape)

    def kern(P0: np.ndarray, PE: np.ndarray, PS: np.ndarray, B: np.ndarray, N: np.ndarray) -> np.ndarray:
        e2 = np.zeros_like(N) if adi else (N - 1.0) / N
        core = _chg_core(P0 / PS, PE / PS, (PS - P0) / PS, (PS - PE) / PS, B, e2, _rl(B, r_lam))
        return core / N * (P0 / PS) ** e2

    out = _blocks(kern, shape, p0, p_end, ps, b, n)
    return float(out) if out.ndim == 0 else out


def charge_time(p0: Any, p_end: Any, ps: Any, V: Any, C: Any, b: Any, T0: Any, Ts: Any,
                n: Any = 1.0, *, model: str = "polytropic", R: float = R_AIR,
                r_lam: float = R_LAM_DEFAULT) -> Any:
    """Time [s] to charge a tank from p0 to p_end < ps [Pa abs] from a supply at ps, Ts.

    ``model="polytropic"``: tank follows p/ρⁿ = const from (p0, T0) (n = 1 isothermal; the
    review's polytrope, ``thermal="polytropic-review"``).
    ``model="adiabatic"``: full energy balance, Q = 0 (dp/dt = κ R T_s q_in / V); ``n`` is
    then κ.  ``model="control-volume"``: the same law with the polytropic index n,
    dp/dt = n R T_s q_in/V (``thermal="polytropic"``).
    ``charge_time == charge_shape(...) * charge_tau(...)``.

    >>> round(charge_time(1e5, 6e5, 7e5, 0.05, 1e-8, 0.5, 293.15, 293.15, 1.4, model="adiabatic"), 3)
    27.039
    """
    if _is_scalar(p0, p_end, ps, V, C, b, T0, Ts, n):
        adi = _charge_model(model)
        _check("charge", p0, p_end, ps, V, C, b, T0, n, Ts)
        Tx = float(Ts) if adi else float(T0)
        tau = float(V) / (R * Tx * float(C) * math.sqrt(R_AIR / R) * RHO_ANR * math.sqrt(T_ANR / float(Ts)))
        return float(charge_shape(p0, p_end, ps, b, n, model=model, r_lam=r_lam)) * tau
    p0, p_end, ps, V, C, b, T0, Ts, n = _arr(p0, p_end, ps, V, C, b, T0, Ts, n)
    _check("charge", p0, p_end, ps, V, C, b, T0, n, Ts)
    out = charge_shape(p0, p_end, ps, b, n, model=model, r_lam=r_lam) * charge_tau(V, C, T0, Ts, model=model, R=R)
    return float(out) if np.ndim(out) == 0 else out


def discharge_pressure(t: Any, p0: float, pb: float, V: float, C: float, b: float, T0: float,
                       n: float = 1.0, *, R: float = R_AIR, r_lam: float = R_LAM_DEFAULT) -> Any:
    """Pressure p(t) [Pa abs] of the closed-form discharge (inverse of
    :func:`discharge_time` by vectorised bisection in log pressure, 60 halvings)."""
    t = np.asarray(t, dtype=float)
    lo = np.full(t.shape, math.log(pb) + 1e-13)  # strictly above pb (discharge_time refuses p_end <= pb)
    hi = np.full(t.shape, math.log(p0))
    for _ in range(64):
        mid = 0.5 * (lo + hi)
        tm = discharge_time(p0, np.exp(mid), pb, V, C, b, T0, n, R=R, r_lam=r_lam)
        later = tm > t  # at pressure mid the time is later than t → pressure is higher
        lo = np.where(later, mid, lo)
        hi = np.where(later, hi, mid)
    out = np.exp(0.5 * (lo + hi))
    return float(out) if out.ndim == 0 else out


def charge_pressure(t: Any, p0: float, ps: float, V: float, C: float, b: float, T0: float,
                    Ts: float, n: float = 1.0, *, model: str = "polytropic", R: float = R_AIR,
                    r_lam: float = R_LAM_DEFAULT) -> Any:
    """Pressure p(t) [Pa abs] of the closed-form charge (inverse of :func:`charge_time`)."""
    t = np.asarray(t, dtype=float)
    lo = np.full(t.shape, p0)
    hi = np.full(t.shape, ps * (1 - 1e-15))
    for _ in range(64):
        mid = 0.5 * (lo + hi)
        tm = charge_time(p0, mid, ps, V, C, b, T0, Ts, n, model=model, R=R, r_lam=r_lam)
        later = tm > t
        hi = np.where(later, mid, hi)
        lo = np.where(later, lo, mid)
    out = 0.5 * (lo + hi)
    return float(out) if out.ndim == 0 else out


# --- the review's time-constant method (eqs. 58–87), corrected ------------------------
def polytropic_index(p: Any, T: Any, p_ref: Any, T_ref: Any) -> Any:
    r"""Polytropic index n of one state (p, T) on a polytrope through (p_ref, T_ref)
    (review eqs. 56–57).

    .. math:: K = \frac{\ln(p_{ref}/p)}{\ln(T_{ref}/T)}, \qquad n = \frac{K}{K - 1}

    The review's eq. (56) (charge) takes the *inlet* state (p_in, T_in) as the reference,
    its eq. (57) (discharge) the tank's initial state (p_s, T_s): the formula is the same,
    only the reference differs.  airtank's reading (REFERENCE.md §7 item 2) takes the
    tank's initial state for both; give ``p_ref, T_ref = p_in, T_in`` for eq. (56)
    literally.  Pressures [Pa abs], temperatures [K]; refused (InputError) where the
    temperature or the pressure equals its reference (K undefined) or K = 1 (n infinite).

    >>> round(polytropic_index(1e5, 293.15 * 0.1 ** (0.4 / 1.4), 10e5, 293.15), 9)   # isentrope
    1.4
    """
    from ..errors import InputError

    pp, TT, pr, Tr = (np.asarray(x, dtype=float) for x in (p, T, p_ref, T_ref))
    for x, name in ((pp, "p"), (TT, "T"), (pr, "p_ref"), (Tr, "T_ref")):
        if not np.all(np.isfinite(x) & (x > 0)):
            raise InputError(f"{name} must be a positive absolute value", param=name)
    lp, lT = np.log(pr / pp), np.log(Tr / TT)
    if np.any(np.abs(lT) < 1e-12) or np.any(np.abs(lp) < 1e-12):
        raise InputError("the temperature or the pressure equals its reference: the slope K of eqs. "
                         "(56)–(57) is undefined there (take a state away from the reference)", param="T")
    K = lp / lT
    if np.any(np.abs(K - 1.0) < 1e-12):
        raise InputError("K = 1 (T proportional to p): the polytropic index is infinite", param="T")
    out = K / (K - 1.0)
    return float(out) if out.ndim == 0 else out


def review_charge(p_c0: float, p_in: float, V: float, C: float, b: float, T_in: float,
                  n: float = 1.0, *, R: float = R_AIR, T_c1: float | None = None,
                  T_c2: float | None = None, form: str = "corrected") -> dict[str, float]:
    """The review's charge times Δt_c1 (62), Δt_c2 (70) and t_c (72).

    Corrections (REFERENCE.md §7): f_C = π/2 in closed form (item 4); the undefined
    exponent ``a`` of eq. (61) is taken as (n − 1)/n so that the temperature *rises*
    while charging (item 2); τ is frozen at T_c1, T_c2 as in the review (item 8 — compare
    with :func:`charge_time`, which lets T follow the polytrope).

    ``form="literal"`` takes the temperatures from the review's charge polytrope through
    the *inlet* state as eq. (56) defines it, ln(p_in/p)/ln(T_in/T) = n/(n − 1), i.e.
    T = T_in (p/p_in)^((n − 1)/n): T_c1 = T_in b^((n − 1)/n) and T_c2 = T_in (the tank's own
    initial temperature plays no part, and the gas is *colder* than the supply while it
    charges: item 2 of the errata).  Eq. (54) prints the inverse ratio,
    T = T_in (p_in/p)^((n − 1)/n); its logarithm gives n/(2n − 1), not n, in eq. (56), so
    eqs. (54) and (56) contradict each other and the literal form follows eq. (56).
    It is offered to reproduce the paper; the default ``"corrected"`` is the polytrope of
    the gas in the tank.
    """
    if form not in ("corrected", "literal"):
        from ..errors import InputError

        raise InputError(f"form {form!r}: use 'corrected' (default) or 'literal' (review eq. 56 "
                         "as printed)", param="form")
    p_c1 = b * p_in
    a = (n - 1.0) / n
    if form == "literal":
        Tc1 = T_in * (p_c1 / p_in) ** a if T_c1 is None else T_c1
        Tc2 = T_in if T_c2 is None else T_c2
    else:
        Tc1 = T_in * (p_c1 / p_c0) ** a if T_c1 is None else T_c1
        Tc2 = Tc1 * (p_in / p_c1) ** a if T_c2 is None else T_c2
    q1 = C * RHO_ANR * math.sqrt(T_ANR / T_in)
    tau1 = V / (n * R * Tc1 * q1)
    tau2 = V / (n * R * Tc2 * q1)
    dt1 = tau1 / p_in * max(p_c1 - p_c0, 0.0)
    fC = float(f_C(b, max(p_c0 / p_in, b), 1.0))
    dt2 = tau2 * (1 - b) * fC
    return {"p_c1_Pa": p_c1, "tau_c1_s": tau1, "tau_c2_s": tau2, "dt_c1_s": dt1, "f_C": fC,
            "dt_c2_s": dt2, "t_c_s": dt1 + dt2, "T_c1_K": Tc1, "T_c2_K": Tc2}


def review_discharge(p_s: float, p_out: float, V: float, C: float, b: float, T_s: float,
                     n: float = 1.0, *, R: float = R_AIR, T_d1: float | None = None,
                     T_d2: float | None = None) -> dict[str, float]:
    """The review's discharge times Δt_d1 (77), Δt_d2 (85) and t_d (87), corrected.

    Corrections: the choked phase ends at p_d1 = p_out/b (the review writes
    (1 − b)·p_d0, item 3); f_D in closed form (item 4); τ frozen at T_d1, T_d2 taken on
    the polytrope T = T_s (p/p_s)^((n−1)/n) (item 8).
    """
    p_d1 = min(p_out / b, p_s)
    a = (n - 1.0) / n
    Td1 = T_s * (p_d1 / p_s) ** a if T_d1 is None else T_d1
    Td2 = Td1 * (p_out / p_d1) ** a if T_d2 is None else T_d2
    tau1 = V / (n * R * Td1 * C * RHO_ANR * math.sqrt(T_ANR / T_s))
    tau2 = V / (n * R * Td2 * C * RHO_ANR * math.sqrt(T_ANR / T_s))
    dt1 = tau1 * math.log(p_s / p_d1)
    fD = float(f_D(b, p_out / p_d1, 1.0))
    dt2 = tau2 * (1 - b) * fD
    return {"p_d1_Pa": p_d1, "tau_d1_s": tau1, "tau_d2_s": tau2, "dt_d1_s": dt1, "f_D": fD,
            "dt_d2_s": dt2, "t_d_s": dt1 + dt2, "T_d1_K": Td1, "T_d2_K": Td2}
