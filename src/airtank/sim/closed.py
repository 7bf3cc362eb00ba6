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
from typing import Any

import numpy as np

from ..constants import R_AIR, RHO_ANR, T_ANR
from ..flow.iso6358 import R_LAM_DEFAULT

_X, _W = np.polynomial.legendre.leggauss(16)


def _gl(f: Any, a: Any, b: Any, panels: int = 4) -> Any:
    """Composite Gauss–Legendre ∫_a^b f(x) dx, vectorised over a, b."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    total = np.zeros(np.broadcast(a, b).shape)
    h = (b - a) / panels
    for k in range(panels):
        lo = a + k * h
        mid = lo + 0.5 * h
        xs = mid[..., None] + 0.5 * h[..., None] * _X
        total = total + 0.5 * h * np.sum(_W * f(xs), axis=-1)
    return total


def _arr(*xs: Any) -> list[np.ndarray]:
    return [np.asarray(x, dtype=float) for x in xs]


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


def _F_sin(theta: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Antiderivative of 1/(b + c sin θ), c = 1 − b, on [0, π/2] (b ≠ 1/2)."""
    c = 1.0 - b
    u = np.tan(theta / 2.0)
    d2 = c * c - b * b
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.sqrt(np.abs(d2))
        log_form = np.log(np.abs((b * u + c - s) / (b * u + c + s))) / np.where(s > 0, s, 1.0)
        atan_form = 2.0 / np.where(s > 0, s, 1.0) * np.arctan((b * u + c) / np.where(s > 0, s, 1.0))
    return np.where(d2 > 0, log_form, atan_form)


def f_D(b: Any, r1: Any = None, r2: Any = 1.0) -> Any:
    """Subsonic discharge integral of review eq. (84) (isothermal), in closed form.

    f_D = ∫ dθ/(b + (1 − b) sin θ) between θ(r₁) and θ(r₂), r = p_out/p.  The full
    subsonic discharge (r from b to 1) takes τ (1 − b) f_D (review eq. 85).

    >>> from scipy.integrate import quad
    >>> ref = quad(lambda p: 1 / math.sqrt(p**2 * 0.7**2 - (1.0 - 0.3 * p)**2), 1.0, 1 / 0.3)[0]
    >>> bool(abs(f_D(0.3) - ref) < 1e-8)
    True
    """
    b = np.asarray(b, dtype=float)
    r1 = b if r1 is None else np.asarray(r1, dtype=float)
    t1 = np.arcsin(np.clip((r1 - b) / (1 - b), 0, 1))
    t2 = np.arcsin(np.clip((np.asarray(r2, dtype=float) - b) / (1 - b), 0, 1))
    near = np.abs(b - 0.5) < 1e-6
    exact = _F_sin(t2, b) - _F_sin(t1, b)
    gl = _gl(lambda th: 1.0 / (b[..., None] + (1 - b[..., None]) * np.sin(th)), t1, t2) if np.any(near) else exact
    out = np.where(near, gl, exact)
    return float(out) if np.ndim(out) == 0 else out


def _phi_l(b: np.ndarray, r_lam: float) -> np.ndarray:
    xl = (r_lam - b) / (1 - b)
    return np.sqrt(np.maximum(1 - xl * xl, 0.0))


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
    """
    p0, p_end, pb, V, C, b, T0, n = _arr(p0, p_end, pb, V, C, b, T0, n)
    kR = math.sqrt(R_AIR / R)
    e = (n - 1.0) / (2.0 * n)
    k = n * R * C * kR * RHO_ANR * np.sqrt(T_ANR * T0) / V  # [1/s]
    Pa, Pe, rb = 1.0, p_end / p0, pb / p0  # dimensionless pressures
    rl = np.maximum(r_lam, b + 1e-12) if r_lam < 1 else np.ones_like(b)
    Pc = rb / b  # end of choked phase
    Pl = rb / rl  # start of laminar band
    # choked: ∫ P^(-1-e) dP from max(Pe,Pc) to Pa (if Pa > Pc)
    hi = np.full_like(Pe, Pa)
    lo = np.maximum(Pe, Pc)
    with np.errstate(divide="ignore", invalid="ignore"):
        ch_pow = np.where(e > 1e-12, (lo ** (-e) - hi ** (-e)) / np.where(e > 1e-12, e, 1.0), np.log(hi / lo))
    t_ch = np.where(hi > lo, ch_pow, 0.0) / k
    # subsonic: r from r_a = rb/min(Pa, Pc) to r_b = rb/max(Pe, Pl)
    Ps_hi = np.minimum(Pa, Pc)
    Ps_lo = np.maximum(Pe, Pl)
    ra = rb / Ps_hi
    rbb = rb / np.where(Ps_lo > 0, Ps_lo, 1.0)
    th_a = np.arcsin(np.clip((ra - b) / (1 - b), 0, 1))
    th_b = np.arcsin(np.clip((rbb - b) / (1 - b), 0, 1))
    ee = e[..., None] if np.ndim(e) else e
    bb = b[..., None] if np.ndim(b) else b
    sub_int = np.where(
        np.abs(e) < 1e-12,
        f_D(b + 0.0 * ra, np.minimum(ra, rbb), rbb),
        _gl(lambda th: (bb + (1 - bb) * np.sin(th)) ** (ee - 1.0), th_a, th_b),
    )
    t_sub = np.where(Ps_hi > Ps_lo, rb ** (-e) * (1 - b) * sub_int / k, 0.0)
    # laminar band: dP/dt = -(k φl/(1-rl)) P^e (P - rb)
    Pl_hi = np.minimum(Pa, Pl)
    with np.errstate(divide="ignore", invalid="ignore"):
        kl = k * _phi_l(b, rl) / (1 - rl)
    with np.errstate(divide="ignore", invalid="ignore"):
        s_hi = np.log(np.maximum(Pl_hi - rb, 1e-300))
        s_lo = np.log(np.maximum(Pe - rb, 1e-300))
        lam_exact = (s_hi - s_lo) / kl
        rbv = rb[..., None] if np.ndim(rb) else rb
        lam_gl = _gl(lambda s: (rbv + np.exp(s)) ** (-ee), s_lo, s_hi) / kl
    t_lam = np.where(Pl_hi > Pe, np.where(np.abs(e) < 1e-12, lam_exact, lam_gl), 0.0)
    out = t_ch + t_sub + t_lam
    return float(out) if np.ndim(out) == 0 else out


def charge_time(p0: Any, p_end: Any, ps: Any, V: Any, C: Any, b: Any, T0: Any, Ts: Any,
                n: Any = 1.0, *, model: str = "polytropic", R: float = R_AIR,
                r_lam: float = R_LAM_DEFAULT) -> Any:
    """Time [s] to charge a tank from p0 to p_end < ps [Pa abs] from a supply at ps, Ts.

    ``model="polytropic"``: tank follows p/ρⁿ = const from (p0, T0) (n = 1 isothermal).
    ``model="adiabatic"``: full energy balance, Q = 0 (dp/dt = κ R T_s q_in / V); ``n`` is
    then κ.
    """
    p0, p_end, ps, V, C, b, T0, Ts, n = _arr(p0, p_end, ps, V, C, b, T0, Ts, n)
    kR = math.sqrt(R_AIR / R)
    qfac = C * kR * RHO_ANR * ps * np.sqrt(T_ANR / Ts)  # choked inflow [kg/s]
    if model == "adiabatic":
        e2 = np.zeros_like(n)
        kc = n * R * Ts * qfac / V  # dp/dt choked [Pa/s]
    else:
        e2 = (n - 1.0) / n  # T = T0 (p/p0)^e2
        kc = n * R * T0 * qfac / V
    # dx/dt = (kc/ps) (x ps/p0)^e2 φ(x), x = p/ps
    x0, xe = p0 / ps, p_end / ps
    rl = np.maximum(r_lam, b + 1e-12) if r_lam < 1 else np.ones_like(b)
    A = kc / ps * (ps / p0) ** e2  # dx/dt = A x^e2 φ
    # choked x in [x0, min(xe, b)]: ∫ x^-e2 dx = x^(1-e2)/(1-e2)
    lo, hi = x0, np.minimum(xe, b)
    t_ch = np.where(hi > lo, (hi ** (1 - e2) - lo ** (1 - e2)) / (1 - e2) / A, 0.0)
    # subsonic x in [max(x0,b), min(xe, rl)]
    lo2, hi2 = np.maximum(x0, b), np.minimum(xe, rl)
    th1 = np.arcsin(np.clip((lo2 - b) / (1 - b), 0, 1))
    th2 = np.arcsin(np.clip((hi2 - b) / (1 - b), 0, 1))
    ee = e2[..., None] if np.ndim(e2) else e2
    bb = b[..., None] if np.ndim(b) else b
    sub = np.where(np.abs(e2) < 1e-12, th2 - th1,
                   _gl(lambda th: (bb + (1 - bb) * np.sin(th)) ** (-ee), th1, th2))
    t_sub = np.where(hi2 > lo2, (1 - b) * sub / A, 0.0)
    # laminar x in [max(x0, rl), xe]: dx/dt = A φl x^e2 (1-x)/(1-rl); s = -ln(1-x)
    lo3 = np.maximum(x0, rl)
    with np.errstate(divide="ignore", invalid="ignore"):
        Al = A * _phi_l(b, rl) / (1 - rl)
    s1 = -np.log(np.maximum(1 - lo3, 1e-300))
    s2 = -np.log(np.maximum(1 - xe, 1e-300))
    lam_exact = (s2 - s1) / Al
    lam_gl = _gl(lambda s: (1 - np.exp(-s)) ** (-ee), s1, s2) / Al
    t_lam = np.where(xe > lo3, np.where(np.abs(e2) < 1e-12, lam_exact, lam_gl), 0.0)
    out = t_ch + t_sub + t_lam
    return float(out) if np.ndim(out) == 0 else out


def discharge_pressure(t: Any, p0: float, pb: float, V: float, C: float, b: float, T0: float,
                       n: float = 1.0, *, R: float = R_AIR, r_lam: float = R_LAM_DEFAULT) -> Any:
    """Pressure p(t) [Pa abs] of the closed-form discharge (inverse of
    :func:`discharge_time` by vectorised bisection in log pressure, 60 halvings)."""
    t = np.asarray(t, dtype=float)
    lo = np.full(t.shape, math.log(pb * (1 + 1e-15)))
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
def review_charge(p_c0: float, p_in: float, V: float, C: float, b: float, T_in: float,
                  n: float = 1.0, *, R: float = R_AIR, T_c1: float | None = None,
                  T_c2: float | None = None) -> dict[str, float]:
    """The review's charge times Δt_c1 (62), Δt_c2 (70) and t_c (72).

    Corrections (REFERENCE.md §7): f_C = π/2 in closed form (item 4); the undefined
    exponent ``a`` of eq. (61) is taken as (n − 1)/n so that the temperature *rises*
    while charging (item 2); τ is frozen at T_c1, T_c2 as in the review (item 8 — compare
    with :func:`charge_time`, which lets T follow the polytrope).
    """
    p_c1 = b * p_in
    a = (n - 1.0) / n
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
