r"""Flow characteristics of a component from a tank charge or discharge record.

The whole pressure curve is fitted with the engine's tank model (ISO 6358-2 tank
methods; review section 3 and eqs. 41–47).  The tank obeys dp/dt = ∓g(p): for the
isothermal, adiabatic and polytropic tank g depends on p only,

.. math::

    g_\text{disch}(p) = \frac{n R T(p)}{V}\, q_m(p, p_b, T(p)),\qquad
    g_\text{charge}(p) = \frac{k R T_k}{V}\, q_m(p_s, p, T_s)

(T(p) = T₀(p/p₀)^{(n−1)/n}; n = 1 isothermal, κ adiabatic discharge; the adiabatic
*charge* has k = κ, T_k = T_s from the energy balance, the polytropic one k = n,
T_k = T(p)), with q_m the ISO 6358-1:2013 characteristic (C, b, m) of
:func:`airtank.flow.iso6358.mass_flow`.  The time is then an exact quadrature
t(p) = ∫dp/g(p), done on a logarithmic grid of |p − p_∞| (4000 nodes, relative error
< 1e-6 against the engine) — one fit takes milliseconds.  With
``thermal="measured"`` the logged gas temperature is used: the mass m = pV/(RT) is
fitted by m₀ − ∫q_m(p̃, T̃) dt along the smoothed measured p̃, T̃.  With
``thermal="heat-transfer"`` every evaluation is an engine run
(:mod:`airtank.sim.engine`, wall and natural convection), slower but complete.

The parameters are C (always), b (unless given), m (when asked: ``fit_m=True``) and the
pressure at the first fitted sample (a nuisance parameter: the valve opens between two
samples).  Confidence intervals: :func:`airtank.measure.fitting.least_squares_ci`.

>>> import numpy as np
>>> from airtank.sim.closed import discharge_time
>>> t = np.linspace(0, 60, 121)
>>> p = tank_pressure(t, 8e5, V=0.05, C=1e-8, b=0.4, m=0.5, p_ref=1e5, T0=293.15)
>>> round(float(discharge_time(8e5, float(p[-1]), 1e5, 0.05, 1e-8, 0.4, 293.15)), 3)
60.0
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from ..constants import KAPPA_AIR, R_AIR, RHO_ANR, T_AMB_DEFAULT, T_ANR
from ..errors import InputError
from ..flow.iso6358 import R_LAM_DEFAULT, mass_flow, phi
from ..sim.thermal import check_n as _check_n
from ..sim.thermal import get as _thermal_get
from ..sim.thermal import names as _thermal_names
from ..units import pressure, quantity, temperature
from .fitting import least_squares_ci
from .log import Log
from .result import FitResult, Panel
from .signal import local_poly, noise_sigma

__all__ = ["fit_flow", "jis_effective_area", "tank_pressure"]

#: the fits' thermal models: the registry's (context "fit") and the log's measured temperature
THERMAL_FIT = (*_thermal_names("fit"), "measured")
_NGRID = 4000


def tank_pressure(t: Any, p0: float, *, V: float, C: float, b: float, m: float = 0.5,
                  p_ref: float, T0: float = T_AMB_DEFAULT, scenario: str = "discharge",
                  thermal: str = "isothermal", n: float | None = None, Ts: float | None = None,
                  R: float = R_AIR, kappa: float = KAPPA_AIR, r_lam: float = R_LAM_DEFAULT) -> np.ndarray:
    """Tank pressure [Pa abs] at times t [s] after the start of a charge or discharge.

    Parameters
    ----------
    t : times since the start [s]
    p0 : initial tank pressure [Pa abs]
    V : tank volume [m³]
    C, b, m : ISO 6358 sonic conductance [m³/(s·Pa)], critical ratio, subsonic index
    p_ref : back pressure (discharge) or supply pressure (charge) [Pa abs]
    T0 : initial gas temperature [K]; Ts : supply temperature [K] (charge, default T0)
    scenario : "discharge" or "charge"
    thermal : "isothermal" | "adiabatic" | "polytropic" (needs n)
    """
    t = np.asarray(t, dtype=float)
    Ts = T0 if Ts is None else Ts
    from ..sim import thermal as _th

    tm = _th.get(_thermal_name(thermal))
    if not tm.closed_form:
        raise InputError(f"thermal model {thermal!r} has no quadrature form", param="thermal")
    if tm.needs_n and n is None:
        raise InputError(f"thermal '{tm.name}' needs the polytropic index n", param="n")
    nn = float(tm.polytropic_index(kappa, n))
    e = (nn - 1.0) / nn
    span = abs(p0 - p_ref)
    s = np.linspace(0.0, 30.0, _NGRID)  # e-folds of |p - p_ref|
    w = span * np.exp(-s)
    if scenario == "discharge":
        p = p_ref + w
        T = T0 * (p / p0) ** e
        g = nn * R * T / V * mass_flow(C, b, m, p, p_ref, T, R=R, r_lam=r_lam)
    elif scenario == "charge":
        p = p_ref - w
        qin = mass_flow(C, b, m, p_ref, p, Ts, R=R, r_lam=r_lam)
        if not tm.fixed_T:  # adiabatic, control-volume polytrope: dp/dt = n R T_s q_in/V
            g = nn * R * Ts / V * qin
        else:  # isothermal, the review's polytrope: the tank follows p/rho^n
            g = nn * R * T0 * (p / p0) ** e / V * qin
    else:
        raise InputError(f"scenario {scenario!r}: use discharge or charge", param="scenario")
    # dt = |dp|/g = w ds / g
    f = w / np.maximum(g, 1e-300)
    tg = np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(s))])
    ok = np.isfinite(tg)
    return np.interp(t, tg[ok], p[ok])


def _onset(t: np.ndarray, p: np.ndarray, direction: float) -> int:
    """Index of the last sample before the pressure starts to move (valve opening); 0
    when it moves from the first samples on."""
    sig = noise_sigma(p)
    base = float(p[0])
    thr = max(6.0 * sig, 2e-4 * base)
    moved = np.flatnonzero(direction * (p - base) > thr)
    if moved.size == 0 or moved[0] <= 3:
        return 0
    return int(moved[0]) - 1


def _closing(t: np.ndarray, p: np.ndarray, direction: float, i0: int) -> int:
    """End index (exclusive) of the flow: where the smoothed pressure turns back by more
    than the noise (the valve closed and the gas temperature recovers); else the end."""
    pts = 15  # the smoothing window (samples): the kink is blurred over half of it
    lf = local_poly(t, p)
    ps = np.where(lf.valid, lf.y, p)
    k = int(np.argmax(ps[i0:]) if direction > 0 else np.argmin(ps[i0:])) + i0
    back = direction * (ps[k] - ps[-1])
    thr = 6.0 * noise_sigma(p) + 1e-3 * float(abs(ps[k]))
    if k < t.size - 5 and back > thr:
        return max(k + 1 - pts // 2, i0 + 8)
    return t.size


def _thermal_name(thermal: Any) -> str:
    """The fit's thermal model: one of the registry's (:mod:`airtank.sim.thermal`, context
    "fit", default isothermal) or ``measured`` (the log's own temperature column)."""
    from ..sim import thermal as _th

    if thermal is not None and str(thermal).strip().lower() in ("measured-t", "temperature"):
        return "measured"
    return _th.resolve(thermal, context="fit", extra=("measured",))


def _p_opt(v: Any, param: str, p_atm: float) -> float | None:
    return None if v is None else pressure(v, param, p_atm=p_atm)


def fit_flow(log: Log, volume: Any, *, back: Any = None, supply: Any = None, T_supply: Any = None,
             thermal: Any = "isothermal", n: Any = None, b: Any = None, m: Any = None,
             fit_m: bool = False, T0: Any = None, vessel: Any = None, t_start: Any = None,
             t_end: Any = None, level: float = 0.95, bootstrap: int = 0, fluid: str = "air",
             h_out: float = 5.0, gas: str = "ideal",
             progress: Callable[[float], None] | None = None) -> FitResult:
    """Identify C, b (and m) of a component from a tank discharge or charge record.

    Parameters
    ----------
    log : the record (:func:`airtank.measure.log.read_log`)
    volume : tank volume [m³] or text (``"10 L"``)
    back : back pressure of a discharge [Pa abs] (default the atmosphere of the log)
    supply : supply pressure of a charge [Pa abs] (given → charge)
    T_supply : supply temperature (charge) [K] (default the initial gas temperature)
    thermal : isothermal | adiabatic | polytropic (needs n) | measured (uses the T
        column) | heat-transfer (engine, needs the vessel or assumes one)
    n : polytropic index for thermal="polytropic"
    b, m : fix b and/or m instead of fitting them (m = 0.5 fixed unless ``fit_m``)
    fit_m : also fit the subsonic index m of ISO 6358-1:2013
    T0 : initial gas temperature [K] (default: the first logged T, else 293.15 K)
    t_start, t_end : part of the log to fit [s] (default: from the valve opening on)
    level : confidence level of the intervals
    bootstrap : number of block-bootstrap refits instead of the Jacobian interval
    gas : "ideal" or "real" (CoolProp HEOS; with thermal "measured" or "heat-transfer")
    progress : called with the completed fraction (0..1) of the bootstrap refits (the CLI's
        progress bar; default: that of an enclosing :func:`airtank.measure.fitting.reporting`)

    Returns
    -------
    FitResult with ``C_m3_s_Pa``, ``C_m3_s_Pa_ci``, ``C_dm3_s_bar``, ``S_mm2`` (JIS,
    = 5 C [dm³/(s·bar)]), ``b``, ``b_ci``, ``m``, ``m_ci``, ``p0_Pa``, ``rmse_Pa``,
    ``ci_method``; series ``residuals`` (time_s, p_Pa, p_fit_Pa, residual_Pa) and
    ``flow`` (time_s, qm_kg_s, qm_se_kg_s, r, q_ratio, q_ratio_model).
    """
    from ..gas import get_gas

    p_atm = log.p_atm
    th = _thermal_name(thermal)
    assumptions: list[str] = []
    warnings: list[str] = []
    V = quantity(volume, "m^3", "volume", what="tank volume", positive=True)
    if isinstance(bootstrap, bool) or not isinstance(bootstrap, int) or not (bootstrap == 0 or 10 <= bootstrap <= 10_000):
        raise InputError(f"bootstrap = {bootstrap!r}: give 0 (Jacobian interval) or a number of refits 10–10000, "
                         "e.g. 200", param="bootstrap")
    gmodel = str(gas).lower().strip()
    if gmodel not in ("ideal", "real"):
        raise InputError(f"unknown gas model {gas!r}: use ideal or real (CoolProp)", param="gas")
    if gmodel == "real" and th not in ("measured", "heat-transfer"):
        raise InputError(f"the '{th}' tank model is an ideal-gas quadrature: with --gas real use --thermal "
                         "measured or heat-transfer", param="gas")
    gas_ = get_gas(fluid, gmodel)
    R = float(gas_.R)
    kappa = KAPPA_AIR
    lg = log.window(_t_opt(t_start, "t_start"), _t_opt(t_end, "t_end"))
    t_all, p_all = lg.t, lg.p
    pb = _p_opt(back, "back", p_atm)
    ps = _p_opt(supply, "supply", p_atm)
    if pb is not None and ps is not None:
        raise InputError("give --back (discharge) or --supply (charge), not both", param="supply")
    if abs(float(p_all[-1] - p_all[0])) < 6 * noise_sigma(p_all) + 1e-4 * float(p_all[0]):
        raise InputError(f"the pressure does not change over the record ({p_all[0] / 1e5:.5g} → "
                         f"{p_all[-1] / 1e5:.5g} bar(a)): there is no charge or discharge to fit", param="log")
    falling = p_all[-1] < p_all[0]
    if ps is not None:
        scenario = "charge"
        if falling:
            raise InputError("with --supply the record should be a charge, but the pressure falls from "
                             f"{p_all[0] / 1e5:.4g} to {p_all[-1] / 1e5:.4g} bar(a): use --back for a discharge",
                             param="supply")
        if ps < np.max(p_all) - 6 * noise_sigma(p_all) - 1e-3 * ps:
            raise InputError(f"supply pressure {ps / 1e5:.5g} bar(a) is not above the highest logged tank pressure "
                             f"{np.max(p_all) / 1e5:.5g} bar(a): check gauge/absolute", param="supply")
        p_ref = ps
    else:
        scenario = "discharge"
        if not falling:
            raise InputError("the pressure rises over the record: a charge needs the supply pressure, "
                             "e.g. --supply '7 bar(g)'", param="supply")
        if pb is None:
            pb = p_atm
            assumptions.append(f"back pressure not given: the atmosphere, {p_atm:g} Pa")
        if pb > np.min(p_all) + 6 * noise_sigma(p_all) + 1e-3 * pb:
            raise InputError(f"back pressure {pb / 1e5:.5g} bar(a) is not below the lowest logged tank pressure "
                             f"{np.min(p_all) / 1e5:.5g} bar(a): check gauge/absolute", param="back")
        p_ref = pb
    direction = 1.0 if scenario == "charge" else -1.0
    if t_start is None:
        i0 = _onset(t_all, p_all, direction)
        if i0 > 0:
            assumptions.append(f"fit starts at the valve opening detected at t = {t_all[i0]:g} s")
    else:
        i0 = 0
    i1 = t_all.size
    if t_end is None:
        i1 = _closing(t_all, p_all, direction, i0)
        if i1 < t_all.size:
            assumptions.append(f"fit ends where the valve closed (the pressure turns back) at t = {t_all[i1 - 1]:g} s")
    t = t_all[i0:i1] - t_all[i0]
    p = p_all[i0:i1]
    t_off = float(t_all[i0])
    t_last = float(t_all[i1 - 1])
    if t.size < 8:
        raise InputError(f"only {t.size} samples after the valve opening: a fit needs at least 8", param="log")
    # temperatures
    has_T = log.has("T")
    if T0 is not None:
        T0v = temperature(T0, "T0")
    elif has_T:
        tT, TT = log.channel("T")
        before = np.flatnonzero(tT <= t_off + 1e-12)
        if before.size >= 3:   # samples before the valve opened: their median
            T0v = float(np.median(TT[before[-5:]]))
        else:                  # the gas starts to cool/heat at once: the sample at the start
            T0v = float(TT[int(np.argmin(np.abs(tT - t_off)))])
        assumptions.append(f"initial gas temperature from the log: {T0v:.2f} K (give --T0 to override)")
    else:
        T0v = T_AMB_DEFAULT
        assumptions.append("initial gas temperature not given: 293.15 K")
    Ts = temperature(T_supply, "T_supply") if T_supply is not None else T0v
    nn = None
    needs_n = th != "measured" and _thermal_get(th).needs_n
    if needs_n:
        if n is None:
            raise InputError(f"thermal '{th}' needs --n (e.g. 1.2); or use 'measured' with a T column",
                             param="n")
        nn = _check_n(n)
    elif n is not None:
        raise InputError("--n is only used with --thermal polytropic", param="n")
    if th == "measured" and not has_T:
        raise InputError("thermal 'measured' needs a temperature column (e.g. 'T [°C]') in the log",
                         param="thermal")
    b_fix = None if b is None else float(b)
    m_fix = None if m is None else float(m)
    if b_fix is not None and not 0 < b_fix < 1:
        raise InputError(f"b = {b_fix:g} is outside (0, 1)", param="b")
    if m_fix is not None and not 0 < m_fix <= 2:
        raise InputError(f"m = {m_fix:g} is outside (0, 2]", param="m")
    if not fit_m and m_fix is None:
        m_fix = 0.5
    names = ["C"]
    if b_fix is None:
        names.append("b")
    if m_fix is None:
        names.append("m")
    names.append("p0")

    # initial C from the start of the curve (choked-like rate)
    lf = local_poly(t, p)
    k0 = int(np.argmax(lf.valid))
    rate = abs(lf.dy[k0]) if lf.valid.any() else abs(p[-1] - p[0]) / max(t[-1], 1e-9)
    if scenario == "discharge":
        C0 = rate * V / (R * T0v) / (RHO_ANR * p[0] * math.sqrt(T_ANR / T0v))
    else:
        C0 = rate * V / (R * T0v) / (RHO_ANR * ps * math.sqrt(T_ANR / Ts))  # type: ignore[operator]
    C0 = float(np.clip(C0, 1e-14, 1e-3))

    def unpack(x: np.ndarray) -> tuple[float, float, float, float]:
        d = dict(zip(names, x, strict=True))
        return d["C"], d.get("b", b_fix), d.get("m", m_fix), d["p0"]  # type: ignore[return-value]

    if th != "measured" and _thermal_get(th).closed_form:
        def model(x: np.ndarray) -> np.ndarray:
            C, bb, mm, p0 = unpack(x)
            return tank_pressure(t, p0, V=V, C=C, b=bb, m=mm, p_ref=p_ref, T0=T0v, scenario=scenario,
                                 thermal=th, n=nn, Ts=Ts, R=R, kappa=kappa)
        tt, pp = t, p

        def resid(x: np.ndarray) -> np.ndarray:
            return model(x) - pp
    elif th == "measured":
        tj, pj, Tj = log.joint("p", "T")
        sel = (tj >= t_off) & (tj <= t_last)
        tt, pp, Tm = tj[sel] - t_off, pj[sel], Tj[sel]
        if tt.size < 8:
            raise InputError("fewer than 8 rows have both pressure and temperature", param="log")
        lpv, ltv = local_poly(tt, pp), local_poly(tt, Tm)
        ps_ = np.where(lpv.valid, lpv.y, pp)
        Ts_ = np.where(ltv.valid, ltv.y, Tm)
        rho_meas = np.array([gas_.rho(float(a), float(b_)) for a, b_ in zip(pp, Tm, strict=True)])

        def model(x: np.ndarray) -> np.ndarray:
            C, bb, mm, p0 = unpack(x)
            if scenario == "discharge":
                q = -mass_flow(C, bb, mm, ps_, p_ref, Ts_, R=R)
            else:
                q = mass_flow(C, bb, mm, p_ref, ps_, Ts, R=R)
            mint = np.concatenate([[0.0], np.cumsum(0.5 * (q[1:] + q[:-1]) * np.diff(tt))])
            m0 = V * gas_.rho(float(p0), float(Tm[0]))
            # the model's mass as a pressure: p_i · m/m_meas,i (= m R T_i/V for the ideal gas)
            return (m0 + mint) / (rho_meas * V) * pp

        def resid(x: np.ndarray) -> np.ndarray:
            return model(x) - pp
    else:  # heat-transfer: the engine
        from ..flow.components import ISO6358
        from ..sim.engine import Link, Network, Reservoir, TankNode, run
        from ..sim.tank import parse_vessel, vessel_for_volume

        if vessel is not None:
            ves = parse_vessel(vessel)
            if abs(ves.V - V) > 0.02 * V:
                raise InputError(f"vessel volume {ves.V:g} m3 differs from --volume {V:g} m3 by more than 2 %",
                                 param="vessel")
        else:
            ves = vessel_for_volume(V)
            assumptions.extend(ves.assumed)
        T_amb = T0v
        tt, pp = t, p

        def model(x: np.ndarray) -> np.ndarray:
            C, bb, mm, p0 = unpack(x)
            comp = ISO6358(float(C), float(bb), float(mm))
            if scenario == "discharge":
                net = Network([TankNode(V, p0, T0v, ves, "tank")], [Reservoir(p_ref, T_amb, "back")],
                              [Link(0, 1, comp, "outlet")], gas_, "heat-transfer", None, T_amb, h_out)
            else:
                net = Network([TankNode(V, p0, T0v, ves, "tank")], [Reservoir(p_ref, Ts, "supply")],
                              [Link(1, 0, comp, "inlet")], gas_, "heat-transfer", None, T_amb, h_out)
            raw = run(net, float(tt[-1]) * 1.0001 + 1e-9, None, rtol=1e-7)
            Y = raw.sol(tt)
            if gmodel == "ideal":
                return Y[0] * R * Y[1] / V
            return np.array([gas_.pressure(float(mk) / V, float(Tk)) for mk, Tk in zip(Y[0], Y[1], strict=True)])

        def resid(x: np.ndarray) -> np.ndarray:
            return model(x) - pp

    x0: list[float] = [C0]
    lo: list[float] = [C0 * 1e-3]
    hi: list[float] = [C0 * 1e3]
    logs = [True]
    if "b" in names:
        x0.append(0.4)
        lo.append(0.02)
        hi.append(0.98)
        logs.append(False)
    if "m" in names:
        x0.append(0.5)
        lo.append(0.1)
        hi.append(2.0)
        logs.append(False)
    x0.append(float(pp[0]))
    span = float(np.max(pp) - np.min(pp))
    lo.append(float(pp[0]) - 0.5 * span)
    hi.append(float(pp[0]) + 0.5 * span)
    logs.append(False)
    if th != "heat-transfer" and "b" in names:
        # robust start: a few b values, keep the best
        best = None
        for bs in (0.2, 0.4, 0.6):
            x0[1] = bs
            try:
                r0 = least_squares_ci(resid, x0, names=names, lower=lo, upper=hi, log=logs, level=level)
            except Exception:
                continue
            if best is None or r0.rmse < best.rmse:
                best = r0
        assert best is not None
        x0 = [best.x[k] for k in names]
    fit = least_squares_ci(resid, x0, names=names, lower=lo, upper=hi, log=logs, level=level,
                           bootstrap=bootstrap, progress=progress)
    C, bb, mm, p0f = unpack(np.array([fit.x[k] for k in names]))
    warnings.extend(fit.warnings)
    pfit = model(np.array([fit.x[k] for k in names]))
    # identifiability of b: the record must reach the subsonic regime
    if scenario == "discharge":
        r_data = p_ref / pp
    else:
        r_data = pp / p_ref
    r_max = float(np.max(r_data))
    choked_only = "b" in names and r_max <= fit.x["b"] * 1.02
    if "b" in names and not choked_only and th != "heat-transfer" and r_max < 0.97:
        # profile check: does a model that is choked over the whole record (any b > r_max)
        # fit as well?  Then the data cannot bound b from above (the Jacobian interval,
        # being local, would not show it).
        from scipy import stats

        xb = [fit.x[k] for k in names]
        jb = names.index("b")
        others = [k for k in names if k != "b"]
        b_ch = min(r_max + 0.01, 0.98)

        def resid_ch(z: np.ndarray) -> np.ndarray:
            full = list(z)
            full.insert(jb, b_ch)
            return resid(np.array(full))

        fch = least_squares_ci(resid_ch, [xb[names.index(k)] for k in others], names=others,
                               lower=[lo[names.index(k)] for k in others], upper=[hi[names.index(k)] for k in others],
                               log=[logs[names.index(k)] for k in others], level=level)
        n_ = pp.size
        ssr_best = fit.rmse**2 * n_
        ssr_ch = fch.rmse**2 * n_
        s2 = ssr_best / max(n_ - len(names), 1) * (1 + fit.rho1) / (1 - fit.rho1)
        if ssr_ch - ssr_best < float(stats.chi2.ppf(level, 1)) * s2:
            choked_only = True
    if choked_only:
        warnings.append(f"the record hardly leaves the choked regime (largest pressure ratio {r_max:.3f}): "
                        f"a model choked throughout fits as well, so b is not identified; only "
                        f"b ≥ {min(fit.ci['b'][0], r_max):.3f} is consistent with the data")
        fit.identified["b"] = False
        fit.ci["b"] = (min(r_max, fit.ci["b"][0]), 0.98)
        warnings[:] = [w for w in warnings if not w.startswith("the data cannot identify b")
                       and "collinear" not in w]
    if float(np.max(pp)) > 5e6 and gmodel == "ideal":
        warnings.append(f"the record reaches {np.max(pp) / 1e5:.4g} bar(a): the fit uses the ideal gas, whose density "
                        "is off by |1 − Z| there (Z of air 0.988 at 100 bar, 1.10 at 300 bar, 1.32 at 500 bar, "
                        "REFERENCE.md §3); C is biased by about as much")
    noise = noise_sigma(pp)
    if noise > 0 and pp.size >= 30 and fit.rmse > 3.0 * noise:
        warnings.append(f"the residuals ({fit.rmse:.3g} Pa rms) are {fit.rmse / noise:.1f} times the noise of the "
                        f"log ({noise:.3g} Pa): the '{th}' model does not describe this record"
                        + (" — try --thermal measured (T column) or heat-transfer" if th != "measured" else ""))
    # instantaneous mass flow from the record and the flow-rate characteristic
    if th == "measured":
        tq, pq, Tq = tt, pp, Tm
        rho = rho_meas if gmodel == "real" else pq / (R * Tq)
        lr = local_poly(tq, rho)
        qm = direction * V * lr.dy
        qse = V * lr.se_dy
        Tup = Tq if scenario == "discharge" else np.full_like(Tq, Ts)
        ok = lr.valid
    else:
        tq, pq = tt, pp
        lp = local_poly(tq, pq)
        tm = _thermal_get(th)
        ne = float(tm.polytropic_index(kappa, nn)) if tm.closed_form else 1.0
        e = (ne - 1.0) / ne
        Tq = T0v * (pq / p0f) ** e
        if scenario == "charge" and tm.closed_form and not tm.fixed_T:  # dp/dt = n R T_s q_in/V
            qm = lp.dy * V / (ne * R * Ts)
            qse = lp.se_dy * V / (ne * R * Ts)
        else:
            qm = direction * lp.dy * V / (ne * R * Tq)
            qse = lp.se_dy * V / (ne * R * Tq)
        Tup = Tq if scenario == "discharge" else np.full_like(Tq, Ts)
        ok = lp.valid
    pup = pq if scenario == "discharge" else np.full_like(pq, p_ref)
    r_q = (p_ref / pq) if scenario == "discharge" else (pq / p_ref)
    qch = C * RHO_ANR * pup * np.sqrt(T_ANR / Tup) * math.sqrt(R_AIR / R)
    q_ratio = qm / qch
    values: dict[str, Any] = {
        "scenario": scenario,
        "thermal": th,
        "gas": gmodel,
        "C_m3_s_Pa": C,
        "C_m3_s_Pa_ci": list(fit.ci["C"]),
        "C_dm3_s_bar": C / 1e-8,
        "C_dm3_s_bar_ci": [c / 1e-8 for c in fit.ci["C"]],
        "S_mm2": 5.0 * C / 1e-8,
        "b": bb,
        "b_ci": list(fit.ci["b"]) if "b" in names else [bb, bb],
        "b_fixed": "b" not in names,
        "m": mm,
        "m_ci": list(fit.ci["m"]) if "m" in names else [mm, mm],
        "m_fixed": "m" not in names,
        "p0_Pa": p0f,
        "p0_Pa_ci": list(fit.ci["p0"]),
        "p_ref_Pa": p_ref,
        "V_m3": V,
        "T0_K": T0v,
        "t_start_s": t_off,
        "identified": fit.identified,
        "rmse_Pa": fit.rmse,
        "noise_Pa": noise_sigma(pp),
        "n_points": int(tt.size),
        "ci_method": fit.method,
        "ci_level": level,
    }
    if nn is not None:
        values["n"] = nn
    series = {
        "residuals": {"time_s": tt + t_off, "p_Pa": pp, "p_fit_Pa": pfit, "residual_Pa": pp - pfit},
        "flow": {"time_s": tq[ok] + t_off, "qm_kg_s": qm[ok], "qm_se_kg_s": qse[ok], "r": r_q[ok],
                 "q_ratio": q_ratio[ok], "q_ratio_model": np.asarray(phi(r_q[ok], bb, mm))},
    }
    panels = [
        Panel("pressure: data and fit", "t [s]", "p [bar(a)]",
              [("data", tt + t_off, pp / 1e5, "markers"), ("fit", tt + t_off, pfit / 1e5, "lines")]),
        Panel("residuals", "t [s]", "p − fit [Pa]", [("residual", tt + t_off, pp - pfit, "markers")]),
        Panel("flow-rate characteristic q/q*(r)", "r = p2/p1", "q_m / q_m,choked",
              [("from the record", r_q[ok], q_ratio[ok], "markers"),
               ("fitted ISO 6358", np.sort(r_q[ok]), np.asarray(phi(np.sort(r_q[ok]), bb, mm)), "lines")]),
    ]
    return FitResult("flow", values, series, warnings, assumptions + list(log.notes), panels)


def _t_opt(v: Any, param: str) -> float | None:
    return None if v is None else quantity(v, "s", param, what=param.replace("_", " "), default_unit="s")


def jis_effective_area(log: Log, volume: Any, *, p_start: Any = None, p_end: Any = "0.25 MPa(g)",
                       T0: Any = None) -> FitResult:
    r"""JIS B 8390 discharge test: effective area S [mm²] from the time to vent a tank.

    .. math::

        S = 12.1\,\frac{V}{t}\,\log_{10}\!\frac{P_s + 0.1}{P + 0.1}\,\sqrt{\frac{293}{T}}

    (REFERENCE.md §2; V in dm³, t in s, P gauge in MPa, T the initial temperature [K]),
    and C = S/5 dm³/(s·bar).  t is read from the log between the first sample at or
    below ``p_start`` (default: the first sample) and the crossing of ``p_end``
    (interpolated between the two samples around it); the interval comes from the
    pressure noise (±2σ on both pressures) and half a sample spacing at each end.
    The standard's formula is the choked isothermal-like discharge law with its own
    constant: on an exactly isothermal choked discharge it gives 5 C × 12.1/11.50
    (the isothermal constant is 5·ln10·p_N/(R ρ_N √(T_N·293)) = 11.50), about 5 % high —
    reported as ``S_isothermal_mm2`` for comparison.
    """
    V = quantity(volume, "m^3", "volume", what="tank volume", positive=True)
    p_atm = log.p_atm
    t, p = log.t, log.p
    if p[-1] >= p[0]:
        raise InputError("the JIS B 8390 test is a discharge: the logged pressure does not fall", param="log")
    Ps = float(p[0]) if p_start is None else pressure(p_start, "p_start", p_atm=p_atm)
    Pe = pressure(p_end, "p_end", p_atm=p_atm)
    if not Pe < Ps:
        raise InputError(f"p_end {Pe / 1e6 - p_atm / 1e6:.4g} MPa(g) is not below p_start "
                         f"{Ps / 1e6 - p_atm / 1e6:.4g} MPa(g)", param="p_end")
    if Pe < np.min(p):
        raise InputError(f"the log never falls to p_end = {(Pe - p_atm) / 1e6:.4g} MPa(g) (lowest "
                         f"{(np.min(p) - p_atm) / 1e6:.4g} MPa(g)): give a higher --p-end", param="p_end")
    i_s = int(np.flatnonzero(p <= Ps)[0]) if np.any(p <= Ps) else 0
    Ps_v = float(p[i_s])
    ts = float(t[i_s])
    k = int(np.flatnonzero((p[:-1] > Pe) & (p[1:] <= Pe))[0])
    te = float(t[k] + (Pe - p[k]) * (t[k + 1] - t[k]) / (p[k + 1] - p[k]))
    dt = te - ts
    if T0 is not None:
        T = temperature(T0, "T0")
    elif log.has("T"):
        tT, TT = log.channel("T")
        T = float(np.interp(ts, tT, TT))
    else:
        T = T_AMB_DEFAULT
    Vd = V * 1e3
    Psg = (Ps_v - p_atm) / 1e6
    Peg = (Pe - p_atm) / 1e6

    def S_of(Psg_: float, Peg_: float, dt_: float) -> float:
        return 12.1 * Vd / dt_ * math.log10((Psg_ + 0.1) / (Peg_ + 0.1)) * math.sqrt(293.0 / T)

    S = S_of(Psg, Peg, dt)
    sig = noise_sigma(p) / 1e6
    dts = float(np.median(np.diff(t)))
    corners = [S_of(Psg + a * 2 * sig, Peg + c * 2 * sig, dt + d * dts) for a in (-1, 1) for c in (-1, 1)
               for d in (-0.5, 0.5)]
    K_iso = 5.0 * math.log(10.0) * 1e5 / (R_AIR * RHO_ANR * math.sqrt(T_ANR * 293.0)) * 1e-3 * 1e3
    values = {
        "S_mm2": S, "S_mm2_ci": [min(corners), max(corners)],
        "C_dm3_s_bar": S / 5.0, "C_m3_s_Pa": S / 5.0 * 1e-8,
        "C_m3_s_Pa_ci": [min(corners) / 5e8, max(corners) / 5e8],
        "t_discharge_s": dt, "p_start_Pa": Ps_v, "p_end_Pa": Pe, "T_K": T, "V_m3": V,
        "S_isothermal_mm2": S * K_iso / 12.1,
        "ci_method": "interval arithmetic: ±2σ pressure noise at both ends, ±½ sample spacing in time",
    }
    panels = [Panel("JIS B 8390 discharge", "t [s]", "p [MPa(g)]",
                    [("log", t, (p - p_atm) / 1e6, "markers"),
                     ("start / end", np.array([ts, te]), np.array([Psg, Peg]), "markers")])]
    return FitResult("jis", values, {}, [], list(log.notes) + ([] if (T0 is not None or log.has("T"))
                                                                  else ["initial temperature not given: 293.15 K"]),
                     panels)

