r"""Thermodynamics from tank records: the polytropic index and the heat transfer.

Polytropic index (review eqs. 53–57).  A polytrope through the initial tank state,
T = T₀ (p/p₀)^{(n−1)/n}, gives

.. math::

    \ln T = \ln T_0 + a \ln(p/p_0),\qquad a = \frac{n-1}{n} = \frac{1}{K},
    \qquad n = \frac{K}{K-1} = \frac{1}{1-a}

*slope method*: a straight line through (ln p, ln T) over the record (eqs. 56–57's K is
the inverse of its slope) with its t-interval, mapped to n (monotone); *instantaneous*
(the secant of eq. 57 from the initial state, ``n_secant``, and the local slope
d ln T / d ln p, ``n_local``) where the temperature has moved enough above its noise.
Erratum (REFERENCE.md §7 item 2): eq. (54) writes the charging polytrope through the
supply state T_in (p_in/p)^((n−1)/n), which would make the gas cool while it is
compressed; airtank uses the polytrope through the initial tank state for charge and
discharge alike (eq. 55/57's form), so n > 1 means heating on charge and cooling on
discharge.  From the pressure alone n is fitted with the engine's polytropic tank model
through a known component (:func:`airtank.measure.flow.tank_pressure`).

Heat transfer.  After the valve closes the mass is fixed and the gas relaxes to the wall:
m c_v dT/dt = h A (T_w − T).  With the wall's heat capacity m_w c_w the gas–wall
difference decays with the time constant

.. math::

    \frac{1}{\tau} = h A \Bigl(\frac{1}{m c_v} + \frac{1}{m_w c_w}\Bigr)

and, the mass being fixed, the pressure follows the gas temperature (p ∝ T for the
ideal gas): p(t) = p_∞ + Δp e^{−t/τ}.  The pressure transducer is fast, so τ is taken
from p; a logged temperature is fitted too, with the first-order sensor lag τ_s of the
thermocouple as a parameter.  h follows from τ, the gas mass and the inner area.

>>> import numpy as np
>>> t = np.linspace(0.0, 10.0, 50)
>>> p = 5e5 * np.exp(-0.1 * t)
>>> T = 293.15 * (p / 5e5) ** (0.2 / 1.2)             # n = 1.2
>>> from airtank.measure.log import Log
>>> r = fit_polytropic(Log(t, p, {"p": (t, p), "T": (t, T)}, {"p": "p", "T": "T"}))
>>> round(r["n"], 9)
1.2
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..constants import KAPPA_AIR, T_AMB_DEFAULT
from ..errors import InputError
from ..units import pressure, quantity, temperature
from .fitting import least_squares_ci, linear_ci
from .log import Log
from .result import FitResult, Panel
from .signal import local_poly, noise_sigma

__all__ = ["fit_heat", "fit_polytropic", "recovery_start"]


def _tw(log: Log, t_start: Any, t_end: Any) -> Log:
    from .flow import _t_opt

    return log.window(_t_opt(t_start, "t_start"), _t_opt(t_end, "t_end"))


def fit_polytropic(log: Log, *, volume: Any = None, component: Any = None, back: Any = None,
                   supply: Any = None, T0: Any = None, t_start: Any = None, t_end: Any = None,
                   level: float = 0.95, fluid: str = "air") -> FitResult:
    """Polytropic index n of a charge or discharge.

    With a temperature column: slope method and instantaneous values (eqs. 56–57).
    Without one: fit n to the pressure curve with the polytropic tank model, which
    needs ``volume``, ``component`` (SPEC or object with C, b, m) and ``back`` or
    ``supply``.

    Returns a FitResult with ``n``, ``n_ci``, ``K``, ``K_ci`` (= n/(n−1), the review's
    K_in/K_out), ``method``; series ``instantaneous`` (time_s, n_secant, n_local).
    """
    lg = _tw(log, t_start, t_end)
    if not lg.has("T"):
        return _polytropic_from_p(lg, volume, component, back, supply, T0, level, fluid)
    for name, v in (("volume", volume), ("component", component), ("back", back), ("supply", supply), ("T0", T0)):
        if v is not None:  # the T-column method uses none of them: do not let a typo pass silently
            raise InputError(f"{name} is used by the pressure-only method; this log has a temperature column, "
                             "so n comes from ln T against ln p: drop it", param=name)
    t, p, T = lg.joint("p", "T")
    if t.size < 5:
        raise InputError("fewer than 5 rows have both pressure and temperature", param="log")
    x = np.log(p / p[0])
    y = np.log(T / T[0])
    if np.ptp(x) < 1e-3:
        raise InputError("the pressure hardly changes over the record (less than 0.1 %): no polytropic index "
                         "can be read from it", param="log")
    d = linear_ci(x, y, level)
    a = d["slope"]
    a_lo, a_hi = d["slope_ci"]
    warnings: list[str] = []
    if not a < 1:
        raise InputError(f"the temperature rises faster than the pressure (slope d lnT/d lnp = {a:.3g} ≥ 1): "
                         "not a polytrope; check the columns", param="log")

    def n_of(av: float) -> float:
        return 1.0 / (1.0 - av)

    n = n_of(a)
    n_ci = [n_of(a_lo), n_of(min(a_hi, 0.999999))]
    if a_hi >= 1:
        warnings.append("the upper end of the n interval is unbounded (slope interval reaches 1)")
    K = 1.0 / a if a != 0 else math.inf
    K_ci = sorted([1.0 / a_hi if a_hi != 0 else 1e300, 1.0 / a_lo if a_lo != 0 else 1e300])
    if a_lo <= 0 <= a_hi:
        warnings.append("the data cannot tell the process from isothermal (n = 1 inside the interval): "
                        "K = n/(n−1) is unbounded")
        K = K if math.isfinite(K) else 1e300
        K_ci = [-1e300, 1e300] if a_lo < 0 else K_ci
    # instantaneous
    lp, lT = local_poly(t, p), local_poly(t, T)
    ok = lp.valid & lT.valid
    lnp = np.log(np.where(ok, lp.y, p) / p[0])
    lnT = np.log(np.where(ok, lT.y, T) / T[0])
    sigT = max(noise_sigma(T) / float(np.mean(T)), 1e-6)
    sec_ok = ok & (np.abs(lnT) > 5 * sigT) & (np.abs(lnp) > 1e-4)
    with np.errstate(divide="ignore", invalid="ignore"):
        Ksec = lnp / lnT
        n_sec = Ksec / (Ksec - 1.0)
        slope_loc = (lT.dy / lT.y) / (lp.dy / lp.y)
        n_loc = 1.0 / (1.0 - slope_loc)
    loc_ok = ok & (np.abs(lp.dy) > 3 * lp.se_dy) & np.isfinite(n_loc) & (np.abs(slope_loc) < 0.99)
    sec_ok &= np.isfinite(n_sec)
    scenario = "charge" if p[-1] > p[0] else "discharge"
    values = {"n": n, "n_ci": n_ci, "K": K, "K_ci": K_ci, "slope_dlnT_dlnp": a, "slope_ci": [a_lo, a_hi],
              "scenario": scenario, "method": "slope of ln T against ln p (review eqs. 56–57)",
              "ci_method": f"t-interval of the regression slope ({d['dof']} dof, AR(1)-inflated), {level:.0%}",
              "n_points": int(t.size), "T0_K": float(T[0]), "p0_Pa": float(p[0])}
    # where n is undefined (the first sample: ln p/p0 = ln T/T0 = 0; noise-level changes) the
    # series holds None (null in JSON), never a number
    series = {"instantaneous": {"time_s": t, "n_secant": _undefined_as_none(n_sec, sec_ok), "secant_valid": sec_ok,
                                "n_local": _undefined_as_none(n_loc, loc_ok), "local_valid": loc_ok}}
    xs = np.linspace(x.min(), x.max(), 50)
    panels = [Panel("ln T against ln p", "ln(p/p0)", "ln(T/T0)",
                    [("data", x, y, "markers"), ("fit", xs, d["intercept"] + a * xs, "lines")]),
              Panel("residuals", "ln(p/p0)", "ln T − fit", [("residual", x, d["residuals"], "markers")]),
              Panel("instantaneous n", "t [s]", "n", [("secant (eq. 57)", t[sec_ok], n_sec[sec_ok], "markers"),
                                                      ("local slope", t[loc_ok], n_loc[loc_ok], "markers")])]
    return FitResult("polytropic", values, series, warnings, list(lg.notes), panels)


def _undefined_as_none(x: np.ndarray, ok: np.ndarray) -> np.ndarray:
    """``x`` where ``ok``, None elsewhere (an object array: JSON null, no number printed)."""
    out = np.asarray(x, dtype=float).astype(object)
    out[~np.asarray(ok, dtype=bool)] = None
    return out


def _polytropic_from_p(lg: Log, volume: Any, component: Any, back: Any, supply: Any, T0: Any,
                       level: float, fluid: str) -> FitResult:
    from ..flow.spec import component as parse_component
    from ..gas import get_gas
    from .flow import tank_pressure

    if volume is None or component is None:
        raise InputError("the log has no temperature column: n from the pressure alone needs the tank "
                         "--volume and the --component (e.g. 'C=1 dm3/(s*bar), b=0.4')", param="component")
    V = quantity(volume, "m^3", "volume", what="tank volume", positive=True)
    comp = parse_component(component, "component")
    C = float(getattr(comp, "C", math.nan))
    if not math.isfinite(C):
        eq = comp.equivalent()
        C, b, m = float(eq.C), float(eq.b), 0.5
    else:
        b, m = float(comp.b), float(getattr(comp, "m", 0.5))
    R = float(get_gas(fluid, "ideal").R)
    p_atm = lg.p_atm
    t, p = lg.t - lg.t[0], lg.p
    if supply is not None:
        scen, p_ref = "charge", pressure(supply, "supply", p_atm=p_atm)
    else:
        scen = "discharge"
        p_ref = p_atm if back is None else pressure(back, "back", p_atm=p_atm)
    T0v = temperature(T0, "T0") if T0 is not None else T_AMB_DEFAULT
    assumptions = [] if T0 is not None else ["initial gas temperature not given: 293.15 K"]

    def resid(x: np.ndarray) -> np.ndarray:
        return tank_pressure(t, x[1], V=V, C=C, b=b, m=m, p_ref=p_ref, T0=T0v, scenario=scen,
                             thermal="polytropic", n=x[0], R=R) - p

    span = float(np.ptp(p))
    best = None
    for n0 in (1.05, 1.2, 1.35):
        f = least_squares_ci(resid, [n0, float(p[0])], names=["n", "p0"], lower=[1.0, p[0] - 0.5 * span],
                             upper=[1.8, p[0] + 0.5 * span], level=level)
        if best is None or f.rmse < best.rmse:
            best = f
    assert best is not None
    n = best.x["n"]
    K = n / (n - 1) if n > 1 else 1e300
    fit_p = resid(np.array([n, best.x["p0"]])) + p
    values = {"n": n, "n_ci": list(best.ci["n"]), "K": K,
              "K_ci": sorted([c / (c - 1) if c > 1 else 1e300 for c in best.ci["n"]]),
              "scenario": scen, "method": "fit of the polytropic tank model to the pressure (known component)",
              "ci_method": best.method, "rmse_Pa": best.rmse, "p0_Pa": best.x["p0"], "n_points": int(t.size),
              "C_m3_s_Pa": C, "b": b, "m": m}
    series = {"residuals": {"time_s": lg.t, "p_Pa": p, "p_fit_Pa": fit_p, "residual_Pa": p - fit_p}}
    panels = [Panel("pressure: data and polytropic fit", "t [s]", "p [bar(a)]",
                    [("data", lg.t, p / 1e5, "markers"), ("fit", lg.t, fit_p / 1e5, "lines")]),
              Panel("residuals", "t [s]", "p − fit [Pa]", [("residual", lg.t, p - fit_p, "markers")])]
    return FitResult("polytropic", values, series, list(best.warnings), assumptions + list(lg.notes), panels)


def recovery_start(t: np.ndarray, p: np.ndarray) -> int:
    """Index where the valve closed: the interior extremum of the smoothed pressure
    (minimum after a discharge, maximum after a charge); 0 when the record is already a
    pure recovery."""
    lf = local_poly(t, p)
    ps = np.where(lf.valid, lf.y, p)
    n = ps.size
    cands = [int(np.argmin(ps)), int(np.argmax(ps))]
    inner = [i for i in cands if 2 < i < n - 8]
    if not inner:
        return 0
    return max(inner)


def fit_heat(log: Log, volume: Any = None, *, vessel: Any = None, T_wall: Any = None,
             t_start: Any = None, t_end: Any = None, sensor_lag: bool = True, law: str = "natural",
             level: float = 0.95, fluid: str = "air", sensor_tau: Any = None) -> FitResult:
    """Thermal time constant τ and inner heat-transfer coefficient h from the recovery of
    a closed tank after a charge or discharge.

    Parameters
    ----------
    log : record; the part after the valve closed is used (detected, or ``t_start``)
    volume : tank volume [m³] (or ``vessel`` geometry SPEC — gives area and wall mass)
    T_wall : wall/ambient temperature the gas relaxes to [K] (default: fitted from T,
        else 293.15 K) — needed for the gas mass when the log has no temperature
    sensor_lag : fit the first-order lag of the temperature sensor
    sensor_tau : the sensor's known time constant [s] or text (a thermocouple's data sheet):
        the lag is then this, not fitted (:func:`airtank.thermo.heat.sensor_response`, the
        engine's sensor model)

    Returns
    -------
    FitResult with ``tau_s``, ``tau_s_ci`` (from the pressure), ``tau_T_s``,
    ``tau_T_s_ci`` and ``sensor_lag_s`` (from the temperature, if logged), ``h_W_m2K``,
    ``h_W_m2K_ci``, ``A_inner_m2``, ``m_kg``.
    """
    from ..gas import get_gas
    from ..sim.tank import parse_vessel, vessel_for_volume

    assumptions: list[str] = []
    warnings: list[str] = []
    if vessel is not None:
        ves = parse_vessel(vessel)
        assumptions.extend(ves.assumed)
        V = ves.V if volume is None else quantity(volume, "m^3", "volume", what="tank volume", positive=True)
    elif volume is not None:
        V = quantity(volume, "m^3", "volume", what="tank volume", positive=True)
        ves = vessel_for_volume(V)
        assumptions.extend(ves.assumed)
    else:
        raise InputError("fit heat needs the tank --volume (or --vessel 'D=..., L=..., wall=...')", param="volume")
    g = get_gas(fluid, "ideal")
    R = float(g.R)
    cv = R / (KAPPA_AIR - 1.0)
    from .. import params as _params

    tau_known = None if sensor_tau is None else float(_params.parse("sensor_tau", sensor_tau))
    if tau_known is not None:
        if not sensor_lag:
            raise InputError("sensor_tau gives the sensor's lag: it needs sensor_lag (drop --no-sensor-lag)",
                             param="sensor_tau")
        assumptions.append(f"temperature sensor: first-order lag of the known tau = {tau_known:g} s (not fitted)")
    lg = _tw(log, t_start, t_end)
    i0 = recovery_start(lg.t, lg.p) if t_start is None else 0
    if i0 > 0:
        assumptions.append(f"recovery taken from the valve closing detected at t = {lg.t[i0]:g} s")
        i0 += 1
    ts0 = float(lg.t[i0])
    t = lg.t[i0:] - ts0
    p = lg.p[i0:]
    if t.size < 8:
        raise InputError(f"only {t.size} samples after the valve closed: a fit needs at least 8", param="log")
    if abs(p[-1] - p[0]) < 6 * noise_sigma(p) + 1e-6 * p[0]:
        raise InputError("the pressure does not change after the valve closed: there is no temperature "
                         "recovery to fit (was the record taken after equilibrium?)", param="log")

    law_ = str(law).lower()
    if law_ not in ("natural", "exponential"):
        raise InputError(f"unknown recovery law {law!r}: use natural (h ∝ ΔT^β) or exponential (constant h)",
                         param="law")

    rel = abs(float(p[-1] - p[0])) / float(min(p[0], p[-1]))
    if rel > 0.5:
        raise InputError(f"after t = {ts0:g} s the pressure changes by {100 * rel:.0f} %: more than a temperature "
                         "recovery of a closed tank can cause (Δp/p = ΔT/T); the valve seems to be open — give "
                         "--t-start at the valve closing", param="t_start")

    def shape(tt: np.ndarray, tau: float, beta: float) -> np.ndarray:
        """Δ(t)/Δ0: exponential (β = 0) or (1 + β t/τ)^(-1/β) for h ∝ ΔT^β."""
        if beta < 1e-6:
            return np.exp(-tt / tau)
        return (1.0 + beta * tt / tau) ** (-1.0 / beta)

    span = float(t[-1])
    dp = float(p[0] - p[-1])
    names = ["p_inf", "dp", "tau"] + (["beta"] if law_ == "natural" else [])

    def model_p(x: np.ndarray) -> np.ndarray:
        return x[0] + x[1] * shape(t, x[2], x[3] if law_ == "natural" else 0.0)

    lo_ = [p.min() - abs(dp), -4 * abs(dp), span / 1e4] + ([0.0] if law_ == "natural" else [])
    hi_ = [p.max() + abs(dp), 4 * abs(dp), 50 * span] + ([1.5] if law_ == "natural" else [])
    fp = None
    for beta0 in ((0.05, 0.35, 0.8) if law_ == "natural" else (0.0,)):
        x0 = [float(p[-1]), dp, span / 6] + ([beta0] if law_ == "natural" else [])
        f_ = least_squares_ci(lambda x: model_p(x) - p, x0, names=names, lower=lo_, upper=hi_,
                              log=[False, False, True, False][: len(names)], level=level)
        if fp is None or f_.rmse < fp.rmse:
            fp = f_
    assert fp is not None
    beta = fp.x.get("beta", 0.0)
    warnings.extend(fp.warnings)
    if fp.x["tau"] > span:
        warnings.append(f"the record ({span:g} s) is shorter than the fitted time constant ({fp.x['tau']:g} s): "
                        "the interval relies on the assumed shape of the recovery")
    values: dict[str, Any] = {"tau_s": fp.x["tau"], "tau_s_ci": list(fp.ci["tau"]), "p_inf_Pa": fp.x["p_inf"],
                              "p_inf_Pa_ci": list(fp.ci["p_inf"]), "t_start_s": ts0, "law": law_,
                              "ci_method": fp.method, "rmse_Pa": fp.rmse}
    if law_ == "natural":
        values["beta"] = beta
        values["beta_ci"] = list(fp.ci["beta"])
    series: dict[str, dict[str, np.ndarray]] = {}
    pfit = model_p(np.array([fp.x[k] for k in names]))
    series["residuals"] = {"time_s": t + ts0, "p_Pa": p, "p_fit_Pa": pfit, "residual_Pa": p - pfit}
    panels = [Panel("pressure recovery", "t [s]", "p [bar(a)]",
                    [("data", t + ts0, p / 1e5, "markers"), ("fit", t + ts0, pfit / 1e5, "lines")]),
              Panel("residuals", "t [s]", "p − fit [Pa]", [("residual", t + ts0, p - pfit, "markers")])]
    Tinf: float = T_AMB_DEFAULT
    if lg.has("T"):
        tT, TT = lg.channel("T")
        sel = tT >= ts0
        tT, TT = tT[sel] - ts0, TT[sel]
        if tT.size >= 8:
            dT = float(TT[0] - TT[-1])
            tf = np.linspace(0.0, float(tT[-1]), 4001)
            hstep = tf[1] - tf[0]

            def model_T(x: np.ndarray) -> np.ndarray:
                Tinf_, dT_, tau_ = x[0], x[1], x[2]
                gas_T = Tinf_ + dT_ * shape(tf, tau_, beta)
                if not sensor_lag:
                    return np.interp(tT, tf, gas_T)
                if tau_known is not None:  # the known lag: the engine's sensor model
                    from ..thermo.heat import sensor_response

                    return np.interp(tT, tf, sensor_response(tf, gas_T, tau_known, T_s0=float(x[3])))
                lag_, y0_ = x[3], x[4]
                a_ = np.exp(-hstep / lag_)
                # first-order sensor, y' = (T - y)/lag, on the fine grid (step << lag)
                from scipy.signal import lfilter

                y = lfilter([1.0 - a_], [1.0, -a_], gas_T[1:], zi=[a_ * y0_])[0]
                return np.interp(tT, tf, np.concatenate([[y0_], y]))

            fit_lag = sensor_lag and tau_known is None
            Tn = ["T_inf", "dT", "tau"] + (["lag", "y0"] if fit_lag else ["y0"] if sensor_lag else [])
            fT = None
            for frac in ((0.02, 0.2) if fit_lag else (0.0,)):
                x0 = [float(TT[-1]), dT * 1.2, fp.x["tau"]] + ([max(frac * fp.x["tau"], 2 * hstep)] if fit_lag
                                                                else []) + ([float(TT[0])] if sensor_lag else [])
                f_ = least_squares_ci(lambda x: model_T(x) - TT, x0, names=Tn,
                                      lower=[TT.min() - abs(dT), -5 * abs(dT) - 1, span / 1e4]
                                      + ([hstep / 10] if fit_lag else []) + ([TT.min() - abs(dT)] if sensor_lag else []),
                                      upper=[TT.max() + abs(dT), 5 * abs(dT) + 1, 50 * span]
                                      + ([span] if fit_lag else []) + ([TT.max() + abs(dT)] if sensor_lag else []),
                                      log=([False, False, True, True, False] if fit_lag
                                           else [False, False, True, False])[: len(Tn)], level=level)
                if fT is None or f_.rmse < fT.rmse:
                    fT = f_
            assert fT is not None
            Tfit = model_T(np.array([fT.x[k] for k in Tn]))
            if fit_lag:
                values["sensor_lag_s"] = fT.x["lag"]
                values["sensor_lag_s_ci"] = list(fT.ci["lag"])
            elif tau_known is not None:
                values["sensor_lag_s"] = tau_known
                values["sensor_lag_s_ci"] = [tau_known, tau_known]
            warnings.extend(f"temperature fit: {w}" for w in fT.warnings)
            values["tau_T_s"] = fT.x["tau"]
            values["tau_T_s_ci"] = list(fT.ci["tau"])
            values["T_inf_K"] = fT.x["T_inf"]
            values["T_inf_K_ci"] = list(fT.ci["T_inf"])
            Tinf = fT.x["T_inf"]
            series["temperature"] = {"time_s": tT + ts0, "T_K": TT, "T_fit_K": Tfit}
            panels.append(Panel("temperature recovery (sensor)", "t [s]", "T [K]",
                                [("data", tT + ts0, TT, "markers"), ("fit", tT + ts0, Tfit, "lines")]))
            lo, hi = fp.ci["tau"]
            loT, hiT = fT.ci["tau"]
            if (hiT < lo or loT > hi) and abs(fT.x["tau"] - fp.x["tau"]) > 0.1 * fp.x["tau"]:
                warnings.append("the time constants from the pressure and from the temperature disagree: "
                                "check the sensor lag or the start of the recovery")
    if not lg.has("T") or "T_inf_K" not in values:
        Tinf = temperature(T_wall, "T_wall") if T_wall is not None else T_AMB_DEFAULT
        if T_wall is None:
            assumptions.append("final gas (wall) temperature not given: 293.15 K (for the gas mass)")
    elif T_wall is not None:
        Tinf = temperature(T_wall, "T_wall")
    m = fp.x["p_inf"] * V / (R * Tinf)
    A = ves.A_inner
    Cw = ves.wall_mass * ves.wall_cp
    G = 1.0 / (m * cv) + 1.0 / Cw

    def h_of(tau: float) -> float:
        return 1.0 / (tau * A * G)

    values.update({"h_W_m2K": h_of(fp.x["tau"]), "dT_start_K": abs(fp.x["dp"]) / fp.x["p_inf"] * Tinf,
                   "h_W_m2K_ci": sorted([h_of(fp.ci["tau"][1]), h_of(fp.ci["tau"][0])]),
                   "A_inner_m2": A, "m_kg": m, "wall_heat_capacity_J_K": Cw, "V_m3": V,
                   "T_inf_used_K": Tinf,
                   "h_method": "1/τ = h A (1/(m c_v) + 1/(m_w c_w)), τ from the pressure recovery; "
                   + ("h at the start of the recovery (ΔT = dT_start_K), h ∝ ΔT^β after it" if law_ == "natural"
                      else "constant h")})
    return FitResult("heat", values, series, warnings, assumptions + list(lg.notes), panels)
