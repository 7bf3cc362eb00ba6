"""Isentropic expansion of a real gas: the throat state and mass flux of a nozzle.

From the upstream (stagnation) state (p₁, T₁) the gas expands along its isentrope s = s₁
to the throat pressure p.  The energy equation gives the flow speed and the mass flux

.. math:: v^2 = 2\\,(h_1 - h(p, s_1)),\\qquad G(p) = \\rho(p, s_1)\\sqrt{2\\,(h_1 - h(p, s_1))}

G has its maximum where v equals the local speed of sound w (dG/dp = 0 ⇔ v² = w², since
dh = dp/ρ on the isentrope): the nozzle is choked at that critical pressure p* and
carries G(p*) for every downstream pressure p₂ ≤ p*, G(p₂) above it.  For a calorically
perfect gas this is the textbook formula (:func:`airtank.flow.components.nozzle_mass_flow`,
review eqs. 51–52), its low-pressure limit.

Numerics (any backend with ``props_cp(rho, T)``; no entropy function is needed).  The
isentrope is integrated in x = ln ρ, y = ln T,

.. math:: \\frac{dy}{dx}\\Big|_s = \\Gamma = \\frac{(\\partial p/\\partial T)_\\rho}{\\rho\\,c_v},
          \\qquad (\\partial p/\\partial T)_\\rho = \\frac{p - \\rho^2 (\\partial u/\\partial\\rho)_T}{T},

(Γ the Grüneisen parameter, κ − 1 for a perfect gas, so y is nearly linear in x); h, p
and ρ at a point come from the backend itself (h is a state function: only T(ρ) on the
isentrope is integrated).  The speed of sound follows from the same call,
w² = (∂p/∂ρ)_T c_p/c_v with (∂p/∂ρ)_T = T (∂p/∂T)²_ρ / (ρ² (c_p − c_v)).  The throat is
found by Newton's method in x, warm-started from the perfect-gas ratios with the upstream
isentropic exponent n = ρw²/p and safeguarded by bisection:

* subsonic, p(x) = p₂: exact slope d ln p/dx = ρw²/p;
* choked, F(x) = 2(h₁ − h) − w² = 0: slope −w²(2 + d ln w²/dx), the last term as the
  secant of ln w² between the last two points (exact for a perfect gas).

The first leg from the upstream state to the guess is one classical Runge–Kutta step
(:data:`STEPS`, :data:`STEP`), each Newton correction a Heun step from the previous point,
and the last correction (|Δx| < 1e-5) a second-order Taylor step: 7–13 ``props_cp`` calls
in all, ≈ 40–70 µs a call with CoolProp HEOS or the fitted EOS.  Against CoolProp's own
(p, s) flash (tests/test_nozzle_real.py) the choked flux agrees to ≤ 8e-6, the subsonic
flux to ≤ 2e-6 and the critical ratio to ≤ 3e-6 from 50 to 500 bar, 250–350 K (air,
nitrogen; ≤ 2e-7 up to 5 bar).  G is continuous at p* to that integration error (the
subsonic branch reaches p₂ by its own first leg).  Where the isentrope of an equilibrium
backend enters the vapour dome (a tank below ≈ 130 K) F jumps at the dew line and the
bisection returns the jump.

>>> from airtank.gas import IdealGas
>>> g = IdealGas("air")
>>> t = critical_state(g, 8e5, 293.15)
>>> round(t.p / 8e5, 6), round(t.G, 3)        # (2/2.4)^3.5 and p1 Ψmax √(2/(R T1))
(0.528282, 1888.368)
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

from ..errors import ConvergenceError, InputError

__all__ = ["STEP", "STEPS", "Throat", "critical_state", "expand", "isentropic_flux"]

#: Runge–Kutta steps of the first leg from the upstream state [-] and the longest step in
#: ln ρ [-] (the expansion to the critical state is Δ ln ρ = −0.46 … −0.30: one step)
STEPS = 1
STEP = 0.6

#: a leg of the isentrope up to this long in ln ρ is integrated by Heun's method [-]
_SHORT = 0.05
#: Newton stops when the correction in ln ρ is below this; the last correction is applied
#: by a Taylor step (:func:`_nudge`) [-]
_ACCEPT = 1e-5
_MAX_IT = 80


def _fail(code: int, a: float = 0.0, b: float = 0.0, c: float = 0.0) -> None:
    """Raise this module's errors: code 0/1 a bad upstream pressure/temperature ``a``, 2/3 a
    throat/downstream pressure ``a`` outside (0, p1 = ``b``], 4 no critical state and 5 no
    state at pressure ``c`` from the upstream state (``a`` [Pa], ``b`` [K]).  One function, so
    that the expansion itself is plain arithmetic that compiles (:mod:`airtank.sim._compiled`
    gives compiled callers this function with fixed messages)."""
    if code == 0:
        raise InputError(f"upstream pressure must be positive, got {a:g} Pa", param="p1")
    if code == 1:
        raise InputError(f"upstream temperature must be positive, got {a:g} K", param="T1")
    if code == 2:
        raise InputError(f"throat pressure {a:g} Pa is outside (0, p1 = {b:g} Pa]", param="p")
    if code == 3:
        raise InputError(f"downstream pressure {a:g} Pa is outside [0, p1 = {b:g} Pa]", param="p2")
    if code == 4:
        raise ConvergenceError(f"critical (sonic) state of the isentropic expansion from {a / 1e5:.6g} bar(a), "
                               f"{b:.6g} K not found")
    raise ConvergenceError(f"isentropic expansion from {a / 1e5:.6g} bar(a), {b:.6g} K to "
                           f"{c / 1e5:.6g} bar(a) did not converge")


class Throat(NamedTuple):
    """A state on the isentrope of an upstream state (SI).

    Attributes
    ----------
    p : float — pressure [Pa abs]
    T : float — temperature [K]
    rho : float — density [kg/m³]
    h : float — specific enthalpy [J/kg] (the backend's reference state)
    w : float — speed of sound [m/s]
    v : float — flow speed √(2(h₁ − h)) [m/s]
    G : float — mass flux ρ v [kg/(m² s)]
    choked : bool — the flow is sonic here (the critical state)
    """

    p: float
    T: float
    rho: float
    h: float
    w: float
    v: float
    G: float
    choked: bool


def _local(gas: Any, rho: float, T: float) -> tuple[float, float, float, float]:
    """(p [Pa], h [J/kg], Γ = (∂ln T/∂ln ρ)_s [-], w² [m²/s²]) from one ``props_cp`` call."""
    p, _u, h, cv, dudrho, cp = gas.props_cp(rho, T)
    dpdT = (p - rho * rho * dudrho) / T
    gam = dpdT / (rho * cv)
    w2 = T * dpdT * dpdT * cp / (rho * rho * cv * (cp - cv))
    return p, h, gam, w2


def _gamma(gas: Any, x: float, y: float) -> float:
    rho, T = math.exp(x), math.exp(y)
    p, _u, _h, cv, dudrho, _cp = gas.props_cp(rho, T)
    return (p - rho * rho * dudrho) / (rho * T * cv)


class _Point(NamedTuple):
    x: float  # ln ρ
    y: float  # ln T
    p: float
    h: float
    gam: float
    w2: float


def _march(gas: Any, a: _Point, x_new: float, first: bool = False) -> _Point:
    """Integrate the isentrope from ``a`` to ln ρ = x_new.

    The first leg from the upstream state (``first``) takes the classical Runge–Kutta
    method in :data:`STEPS` equal steps (more if it is longer than STEPS·:data:`STEP`), so
    that its truncation error varies smoothly with the upstream state (the engine's
    integrator sees a smooth flow); a Newton correction up to :data:`_SHORT` long takes
    Heun's method (local error ≈ Δx³ y‴/12 < 1e-9 in ln T), a longer one Runge–Kutta.
    """
    dx_all = x_new - a.x
    x, y, k1 = a.x, a.y, a.gam
    if not first and abs(dx_all) <= _SHORT:
        k2 = _gamma(gas, x_new, y + dx_all * k1)
        y += 0.5 * dx_all * (k1 + k2)
    else:
        n = max(STEPS if first else 1, math.ceil(abs(dx_all) / STEP))
        dx = dx_all / n
        for i in range(n):
            k2 = _gamma(gas, x + 0.5 * dx, y + 0.5 * dx * k1)
            k3 = _gamma(gas, x + 0.5 * dx, y + 0.5 * dx * k2)
            k4 = _gamma(gas, x + dx, y + dx * k3)
            y += dx * (k1 + 2.0 * (k2 + k3) + k4) / 6.0
            x = a.x + (i + 1) * dx
            if i < n - 1:
                k1 = _gamma(gas, x, y)
    p, h, gam, w2 = _local(gas, math.exp(x_new), math.exp(y))
    return _Point(x_new, y, p, h, gam, w2)


def _nudge(a: _Point, dx: float, slope_w: float) -> _Point:
    """``a`` moved by a last Newton correction |dx| < :data:`_ACCEPT` along the isentrope by
    Taylor series: h by w² dx + ½ (dw²/dx) dx² (dh = dp/ρ = w² d ln ρ; error O(dx³)),
    w² by its slope ``slope_w`` = d ln w²/dx, ln T by Γ dx, p by ρw² dx (first order)."""
    rho = math.exp(a.x)
    return _Point(a.x + dx, a.y + a.gam * dx, a.p * math.exp(rho * a.w2 / a.p * dx),
                  a.h + a.w2 * dx * (1.0 + 0.5 * slope_w * dx), a.gam, a.w2 * math.exp(slope_w * dx))


def _start(gas: Any, p1: float, T1: float, rho1: float | None) -> _Point:
    if not (math.isfinite(p1) and p1 > 0.0):
        _fail(0, p1)
    if not (math.isfinite(T1) and T1 > 0.0):
        _fail(1, T1)
    r1 = gas.rho(p1, T1) if rho1 is None else float(rho1)
    p, h, gam, w2 = _local(gas, r1, T1)
    return _Point(math.log(r1), math.log(T1), p, h, gam, w2)


def _exponent(s1: _Point) -> float:
    """Isentropic exponent n = ρw²/p = (∂ln p/∂ln ρ)_s of a point [-] (κ for a perfect gas)."""
    return math.exp(s1.x) * s1.w2 / s1.p


def _throat(a: _Point, h1: float, choked: bool) -> Throat:
    v = math.sqrt(max(2.0 * (h1 - a.h), 0.0))
    rho = math.exp(a.x)
    return Throat(a.p, math.exp(a.y), rho, a.h, math.sqrt(a.w2), v, rho * v, choked)


def _critical(gas: Any, s1: _Point, a: _Point | None = None) -> _Point:
    """Newton on F = 2(h₁ − h) − w² from ``a`` (default: the perfect-gas guess with the
    upstream isentropic exponent, ρ*/ρ₁ = (2/(n+1))^(1/(n−1))), safeguarded by bisection
    in the bracket [x(F > 0), x₁ (F = −w₁² < 0)].

    F is smooth in the gas phase; it jumps where the isentrope crosses the dew line of an
    equilibrium backend (CoolProp inside the vapour dome, a tank below ≈ 130 K): there the
    bisection finds the jump, the largest G."""
    if a is None:
        n = _exponent(s1)
        a = _march(gas, s1, s1.x + math.log(2.0 / (n + 1.0)) / (n - 1.0), True)
    prev = s1
    hi = s1.x  # F < 0 (subsonic) at and above hi
    lo = -math.inf  # F > 0 (supersonic) at and below lo
    for _ in range(_MAX_IT):
        F = 2.0 * (s1.h - a.h) - a.w2
        if F < 0.0:
            hi = min(hi, a.x)
        else:
            lo = max(lo, a.x)
        slope_w = math.log(a.w2 / prev.w2) / (a.x - prev.x) if a.x != prev.x else 2.0 * a.gam
        dx = F / (a.w2 * (2.0 + slope_w))
        x_new = a.x + dx
        if not (math.isfinite(x_new) and (lo < x_new < hi or (dx == 0.0))):
            # Newton left the bracket: bisect (a lower bound 0.5 in ln ρ below if none yet)
            x_new = 0.5 * (hi + lo) if math.isfinite(lo) else min(a.x, hi) - 0.5
            dx = x_new - a.x
        elif abs(dx) < _ACCEPT:
            return _nudge(a, dx, slope_w)
        if hi - lo < _ACCEPT:
            return a
        prev, a = a, _march(gas, a, x_new)
    _fail(4, s1.p, math.exp(s1.y))
    return a


def _at_pressure(gas: Any, s1: _Point, p: float, a: _Point | None = None) -> _Point:
    """Newton on ln p(x) = ln p along the isentrope (exact slope ρw²/p) from ``a`` (default:
    the guess ln(ρ/ρ₁) = ln(p/p₁)/n), safeguarded by bisection (p rises with x)."""
    if a is None:
        a = _march(gas, s1, s1.x + math.log(p / s1.p) / _exponent(s1), True)
    lp = math.log(p)
    prev = s1
    hi, lo = s1.x, -math.inf
    for _ in range(_MAX_IT):
        f = lp - math.log(a.p)
        if f < 0.0:
            hi = min(hi, a.x)
        else:
            lo = max(lo, a.x)
        n = _exponent(a)
        dx = f / n
        x_new = a.x + dx
        if not (math.isfinite(x_new) and (lo < x_new < hi or dx == 0.0)):
            x_new = 0.5 * (hi + lo) if math.isfinite(lo) else min(a.x, hi) - 0.5
            dx = x_new - a.x
        elif abs(dx) < _ACCEPT:
            # second order: ln p = ln p(a) + n dx + ½ n' dx², n' the secant of the exponent
            slope_w, dn = 2.0 * a.gam, 0.0
            if a.x != prev.x:
                slope_w = math.log(a.w2 / prev.w2) / (a.x - prev.x)
                dn = (n - _exponent(prev)) / (a.x - prev.x)
            b = _nudge(a, dx - 0.5 * dn * dx * dx / n, slope_w)
            return _Point(b.x, b.y, p, b.h, b.gam, b.w2)
        if hi - lo < _ACCEPT:
            return a
        prev, a = a, _march(gas, a, x_new)
    _fail(5, s1.p, math.exp(s1.y), p)
    return a


def critical_state(gas: Any, p1: float, T1: float, rho1: float | None = None) -> Throat:
    """The sonic (choked) throat state of the isentropic expansion from (p₁, T₁).

    Parameters
    ----------
    gas : gas backend of :mod:`airtank.gas` (``props_cp`` and ``rho`` are used; never written)
    p1 : float — upstream (stagnation) pressure [Pa abs]
    T1 : float — upstream temperature [K]
    rho1 : float, optional — upstream density [kg/m³] if known (saves a (p, T) flash)

    Returns
    -------
    Throat
        ``p/p1`` is the critical pressure ratio, ``G`` the largest mass flux [kg/(m² s)].
    """
    s1 = _start(gas, p1, T1, rho1)
    return _throat(_critical(gas, s1), s1.h, True)


def expand(gas: Any, p1: float, T1: float, p: float, rho1: float | None = None) -> Throat:
    """The state on the isentrope of (p₁, T₁) at pressure p [Pa abs] (0 < p ≤ p₁), with the
    flow speed and mass flux there (supersonic below the critical pressure; ``choked`` is
    False: this is not a nozzle's answer below p*, see :func:`isentropic_flux`)."""
    s1 = _start(gas, p1, T1, rho1)
    if not (0.0 < p <= p1):
        _fail(2, p, p1)
    return _throat(_at_pressure(gas, s1, p), s1.h, False)


def isentropic_flux(gas: Any, p1: float, T1: float, p2: float, rho1: float | None = None) -> Throat:
    """Throat state and mass flux of an isentropic nozzle from (p₁, T₁) to back pressure p₂.

    Subsonic (throat at p₂) while p₂ is above the critical pressure, choked (the sonic
    state of :func:`critical_state`) at and below it; G is continuous and has zero slope
    at the critical ratio.

    Parameters
    ----------
    gas : gas backend (``props_cp``, ``rho``)
    p1 : float — upstream pressure [Pa abs]
    T1 : float — upstream temperature [K]
    p2 : float — downstream pressure [Pa abs], 0 ≤ p₂ ≤ p₁ (0: choked)
    rho1 : float, optional — upstream density [kg/m³]

    Returns
    -------
    Throat
        ``G`` [kg/(m² s)]; the nozzle's mass flow is C_d·A·G.

    >>> from airtank.gas import IdealGas
    >>> t = isentropic_flux(IdealGas("air"), 2e5, 293.15, 1.5e5)
    >>> t.choked, round(t.G, 3)
    (False, 417.227)
    """
    s1 = _start(gas, p1, T1, rho1)
    if not (0.0 <= p2 <= p1):
        _fail(3, p2, p1)
    if p2 == p1:
        return _throat(s1, s1.h, False)
    n = _exponent(s1)
    if p2 < 0.9 * (2.0 / (n + 1.0)) ** (n / (n - 1.0)) * p1:
        # below the estimate with the upstream exponent (which lies below the true critical
        # ratio from 1 to 500 bar): most likely choked; subsonic after all if p* < p2
        c = _critical(gas, s1)
        if c.p >= p2:
            return _throat(c, s1.h, True)
        return _throat(_at_pressure(gas, s1, p2, c), s1.h, False)
    a = _at_pressure(gas, s1, p2)
    if 2.0 * (s1.h - a.h) <= a.w2:  # subsonic at p2
        return _throat(a, s1.h, False)
    # supersonic at p2: choked; the critical state from the same guess as above (not from
    # this point), so that G does not depend on which branch found it
    return _throat(_critical(gas, s1), s1.h, True)
