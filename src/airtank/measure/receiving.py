r"""Flow through a valve from the pressure rise in a receiving tank (review eqs. 13–17)
and the flow–control-signal characteristic q = f(u).

Air from an expansion tank (or supply) at p₁, ϑ₁ = R T₁/p₁ flows through the valve
into a closed receiving tank i of volume V_i.  The review takes the compression in the
receiving tank as adiabatic from the upstream state (eq. 14, ϑ_i = ϑ₁ (p₁/p_i)^{1/κ})
and obtains (eqs. 13, 15, 16, 17)

.. math::

    q_{mi} = \frac{1}{\vartheta_1}\,\frac{\dot p_i V_i}{\kappa\, p_i^{(\kappa-1)/\kappa}\, p_1^{1/\kappa}},
    \qquad q_{vi} = \vartheta_1 q_{mi}

(``method="review"``).  The energy balance of an adiabatic receiving tank filled with
air of upstream temperature T₁ gives instead (d(mu)/dt = h₁ q_m)

.. math::

    q_{mi} = \frac{\dot p_i V_i}{\kappa R T_1}

(``method="energy"``, the default).  The two differ by the factor
(p₁/p_i)^{(κ−1)/κ} ≥ 1: eq. (16) uses the isentropic temperature of the gas expanded
from p₁ to p_i where the entering *enthalpy* sets the temperature — eq. (16) therefore
overstates the flow when p_i ≪ p₁ (documented in docs/seed-equations.md).  For an
isothermal receiving tank (``method="isothermal"``) q_m = ṗ_i V_i/(R T_i).

With a control-signal column u the samples are grouped by signal level (steps of a
stepped test; samples whose derivative window crosses a step are left out) and each
level gets its mean flow with a t-interval: the static characteristic q = f(u).

>>> import numpy as np
>>> from airtank.measure.log import Log
>>> t = np.linspace(0, 2, 41); p = 1e5 + 1e5 * t             # 1 bar/s into 10 L
>>> r = receiving_flow(Log(t, p, {"p": (t, p)}, {"p": "p"}), 0.01, p1=6e5, T1=293.15)
>>> round(float(r.series["flow"]["qm_kg_s"][20]) * 1e3, 4)    # 1e5*0.01/(1.4*287.05*293.15) kg/s, in g/s
8.4884
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..constants import KAPPA_AIR, R_AIR, RHO_ANR, T_AMB_DEFAULT
from ..errors import InputError
from ..units import pressure, quantity, temperature
from .log import Log
from .result import FitResult, Panel
from .signal import default_window, local_poly

__all__ = ["receiving_flow"]


def receiving_flow(log: Log, volume: Any, *, p1: Any = None, T1: Any = None, kappa: float = KAPPA_AIR,
                   method: str = "energy", window: Any = None, level: float = 0.95,
                   max_levels: int = 40) -> FitResult:
    """Instantaneous mass and volume flow into a receiving tank from its pressure rise.

    Parameters
    ----------
    log : Log
        Record with the receiving-tank pressure ``p`` (and optionally ``p1``, the
        expansion/supply pressure, and ``u``, the control signal).
    volume : float or str
        Receiving tank volume V_i [m³], or text with a unit.
    p1 : float or str, optional
        Upstream pressure [Pa abs] when the log has no ``p1`` column.
    T1 : float or str, optional
        Upstream gas temperature [K] (default 293.15 K).
    kappa : float
        Adiabatic index [-].
    method : {"energy", "review", "isothermal"}
        Adiabatic tank by the energy balance, the review's eq. (16), or isothermal tank.
    window : float or str, optional
        Derivative window [s] (default 15 sample spacings).
    level : float
        Confidence level of the intervals [-].
    max_levels : int
        Most signal levels of the characteristic ``u`` → q.

    Returns
    -------
    FitResult
        Series ``flow`` (time_s, qm_kg_s, qm_se_kg_s, qv1_m3_s (eq. 17, at the upstream
        state), q_anr_m3_s) and, with a ``u`` column, ``characteristic`` (u, qm_kg_s,
        qm_kg_s_ci_low/high, q_anr_m3_s, p_mean_Pa, samples).

    References
    ----------
    The receiving-tank method of the review, eqs. (13)–(17).

    Examples
    --------
    A pressure rising at 10 kPa/s in 10 L at 293.15 K (isothermal): q_m = V ṗ/(R T):

    >>> import io
    >>> import numpy as np
    >>> from airtank.measure.log import read_log
    >>> t = np.arange(0.0, 30.0, 0.5)
    >>> rows = "\\n".join(f"{a:g},{1e5 + 1e4 * a:.1f}" for a in t)
    >>> log = read_log(io.StringIO("t [s],p [Pa(a)]\\n" + rows))
    >>> r = receiving_flow(log, 0.01, p1=8e5, T1=293.15, method="isothermal")
    >>> round(float(np.median(r.series["flow"]["qm_kg_s"])) * 1e3, 4), round(0.01 * 1e4 / (287.05 * 293.15) * 1e3, 4)
    (1.1884, 1.1884)
    """
    V = quantity(volume, "m^3", "volume", what="receiving tank volume", positive=True)
    meth = str(method).lower()
    if meth not in ("energy", "review", "isothermal"):
        raise InputError(f"unknown method {method!r}: use energy, review (eq. 16) or isothermal", param="method")
    try:
        kappa = float(kappa)
    except (TypeError, ValueError):
        raise InputError(f"adiabatic index kappa must be a number, got {kappa!r}", param="kappa") from None
    if not (1.0 < kappa <= 1.7):
        raise InputError(f"adiabatic index kappa = {kappa:g} is outside (1, 1.7]: air is 1.4", param="kappa")
    assumptions: list[str] = []
    T1v = temperature(T1, "T1") if T1 is not None else T_AMB_DEFAULT
    if T1 is None:
        assumptions.append("upstream temperature not given: 293.15 K")
    t, p = log.t, log.p
    if log.has("p1"):
        tp1, pp1 = log.channel("p1")
        P1 = np.interp(t, tp1, pp1)
        inside = (t >= tp1[0]) & (t <= tp1[-1])
        t, p, P1 = t[inside], p[inside], P1[inside]
    elif p1 is not None:
        P1 = np.full_like(p, pressure(p1, "p1", p_atm=log.p_atm))
    else:
        raise InputError("the upstream pressure is needed: a 'p1' column in the log or --p1 '6 bar(g)'", param="p1")
    if np.any(P1 <= p):
        k = int(np.flatnonzero(P1 <= p)[0])
        raise InputError(f"at t = {t[k]:g} s the upstream pressure {P1[k] / 1e5:.5g} bar(a) is not above the "
                         f"receiving-tank pressure {p[k] / 1e5:.5g} bar(a): no flow into the tank", param="p1")
    win = quantity(window, "s", "window", positive=True, default_unit="s") if window is not None else default_window(t)
    lf = local_poly(t, p, window=win)
    theta1 = R_AIR * T1v / P1  # specific volume upstream [m3/kg]
    if meth == "review":
        fac = V / (theta1 * kappa * p ** ((kappa - 1) / kappa) * P1 ** (1 / kappa))
    elif meth == "energy":
        fac = np.full_like(p, V / (kappa * R_AIR * T1v))
    else:
        if log.has("T"):
            tT, TT = log.channel("T")
            Ti = np.interp(t, tT, TT)
        else:
            Ti = np.full_like(p, T1v)
        fac = V / (R_AIR * Ti)
    if not lf.valid.any():
        raise InputError(f"no sample has enough neighbours within the derivative window ({win:g} s) for a "
                         "flow value: give a wider --window or a longer log", param="window")
    qm = fac * lf.dy
    qse = fac * lf.se_dy
    ok = lf.valid
    series: dict[str, dict[str, np.ndarray]] = {
        "flow": {"time_s": t[ok], "qm_kg_s": qm[ok], "qm_se_kg_s": qse[ok], "qv1_m3_s": (theta1 * qm)[ok],
                 "q_anr_m3_s": qm[ok] / RHO_ANR, "p_Pa": p[ok], "p1_Pa": P1[ok]}}
    values: dict[str, Any] = {"method": {"energy": "energy balance of an adiabatic receiving tank",
                                         "review": "review eq. (16)", "isothermal": "isothermal receiving tank"}[meth],
                              "V_m3": V, "T1_K": T1v, "kappa": kappa, "window_s": win,
                              "qm_mean_kg_s": float(np.mean(qm[ok])) if ok.any() else 0.0}
    panels = [Panel("receiving tank pressure", "t [s]", "p [bar(a)]", [("p_i", t, p / 1e5, "markers"),
                                                                        ("p_1", t, P1 / 1e5, "lines")]),
              Panel("mass flow from the pressure rise", "t [s]", "q_m [g/s]",
                    [("q_m", t[ok], qm[ok] * 1e3, "markers")])]
    warnings: list[str] = []
    if log.has("u"):
        tu, uu = log.channel("u")
        u = np.interp(t, tu, uu)
        levels = np.unique(np.round(u, 6))
        if levels.size > max_levels:
            edges = np.linspace(u.min(), u.max(), max_levels + 1)
            lab = np.clip(np.digitize(u, edges) - 1, 0, max_levels - 1)
            levels = 0.5 * (edges[:-1] + edges[1:])
            warnings.append(f"the signal takes more than {max_levels} values: grouped into {max_levels} bins")
        else:
            lab = np.searchsorted(levels, np.round(u, 6))
        # exclude samples whose derivative window crosses a change of the signal
        h = 0.5 * win
        lo = np.searchsorted(t, t - h)
        hi = np.searchsorted(t, t + h, side="right") - 1
        steady = lab[lo] == lab[hi]
        rows: dict[str, list[float]] = {k: [] for k in ("u", "qm_kg_s", "qm_kg_s_ci_low", "qm_kg_s_ci_high",
                                                         "q_anr_m3_s", "p_mean_Pa", "samples")}
        from .fitting import linear_ci

        for j, lev in enumerate(levels):
            sel = steady & (lab == j)
            if sel.sum() < 5:
                continue
            # mean flow of the level: the slope of a straight line through its pressures
            # (t-interval, AR(1)-inflated), times the mean factor of the method
            lin = linear_ci(t[sel], p[sel], level)
            f_mean = float(np.mean(fac[sel]))
            mean = f_mean * lin["slope"]
            lo_, hi_ = (f_mean * c for c in lin["slope_ci"])
            rows["u"].append(float(lev))
            rows["qm_kg_s"].append(mean)
            rows["qm_kg_s_ci_low"].append(lo_)
            rows["qm_kg_s_ci_high"].append(hi_)
            rows["q_anr_m3_s"].append(mean / RHO_ANR)
            rows["p_mean_Pa"].append(float(np.mean(p[sel])))
            rows["samples"].append(float(sel.sum()))
        if not rows["u"]:
            raise InputError("no signal level holds enough steady samples for a flow value: log each level "
                             "longer than the derivative window", param="u_col")
        series["characteristic"] = {k: np.array(v) for k, v in rows.items()}
        values["levels"] = len(rows["u"])
        values["ci_method"] = (f"t-interval ({level:.0%}, AR(1)-inflated) of the slope of p over each signal "
                               "level, samples within half a derivative window of a step left out")
        panels.append(Panel("static characteristic q = f(u)", "u", "q [L/min ANR]",
                            [("q(u)", np.array(rows["u"]), np.array(rows["q_anr_m3_s"]) * 6e4, "markers+lines")]))
    return FitResult("receiving", values, series, warnings, assumptions + list(log.notes), panels)
