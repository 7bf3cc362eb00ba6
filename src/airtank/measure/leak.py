r"""Leaks from pressure-decay logs (review eqs. 18, 25–35) and their cost (eqs. 19–22).

With the consumers shut off the tank (volume V, polytropic index n of the test, gas
temperature T) loses mass through the leaks only: q_m = −V/(nRT)·dp/dt (eq. 25).  A
leak through holes at line pressure (p above ≈ 1.9 bar(a)) is choked, q_m ∝ p, so the
pressure decays exponentially,

.. math::

    p(t) = p_0\, e^{-t/\tau},\qquad q_m(p) = \frac{V p}{n R T \tau},\qquad
    \frac{V\ln(p_u/p_d)}{n\,t_L} = \frac{V}{n\tau}\ \text{(eq. 30)}

which is fitted to each decay interval (τ with its interval); the straight line of
eq. (18), q_L = V Δp/(n p_a t) = V|dp/dt|/(n p_a), is fitted too
(:func:`airtank.calc.leaks.decay_leak` on the fitted line).  Free-air flows are at the
log's atmospheric pressure and the gas temperature; normal flows (Nm³) at DIN 1343.

Two intervals (eqs. 28–35): interval 1 leaks only, interval 2 leaks plus a known
reference flow q_ref (a calibrated orifice or a metered branch).  With the fitted decay
rates k_i = 1/τ_i, q_L = q_ref·k₁/(k₂ − k₁) (eq. 32 with ln(p_u/p_d)/t = k); V and n
cancel.  The literal endpoint forms of eqs. (32) and (35)
(:func:`airtank.calc.leaks.two_interval_log`, :func:`~airtank.calc.leaks.two_interval_linear`)
are reported beside it.  The second interval is marked by a ``mark`` column (non-zero
while the reference flow is open) or given as times.

A long record (a compressor that reloads now and then) is split automatically into its
decay intervals (where the smoothed pressure is not rising significantly); each is
fitted and the leak rate constants are combined by inverse-variance weighting.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..constants import KWH, RHO_NORMAL, T_AMB_DEFAULT, YEAR_HOURS
from ..errors import InputError
from ..units import mass_flow, quantity, temperature
from .fitting import least_squares_ci, linear_ci
from .log import Log
from .result import FitResult, Panel
from .signal import local_poly

__all__ = ["decay_intervals", "fit_leak"]


def decay_intervals(t: np.ndarray, p: np.ndarray, min_samples: int = 10, trim: int = 2) -> list[tuple[int, int]]:
    """Index ranges [i, j) of the decay intervals of a record: maximal runs where the
    smoothed pressure does not rise significantly, at least ``min_samples`` long, with
    ``trim`` samples cut at each end (valve and compressor transients).

    Parameters
    ----------
    t : numpy.ndarray
        Sample times [s].
    p : numpy.ndarray
        Tank pressure [Pa abs].
    min_samples : int
        Shortest interval kept [samples].
    trim : int
        Samples cut at each end of an interval.

    Returns
    -------
    list of (int, int)
        Index ranges [i, j) of the intervals.

    References
    ----------
    The intervals of the review's pressure-decay (eq. 18) and two-interval methods
    (eqs. 28–35).

    Examples
    --------
    >>> t = np.arange(60.0)
    >>> p = np.where(t < 30, 8e5 - 1e3 * t, 8e5 - 1e3 * (t - 30))   # decay, reload, decay
    >>> p[30:33] = [7.8e5, 7.9e5, 8e5]
    >>> [(int(a), int(b)) for a, b in decay_intervals(t, np.asarray(p, float))]
    [(2, 26), (35, 58)]
    """
    lf = local_poly(t, p, window=max(5, min(15, t.size // 10)) * float(np.median(np.diff(t))))
    rising = lf.valid & (lf.dy > 0) & (lf.dy > 3 * lf.se_dy)
    # also a sample-to-sample jump far above the noise marks a reload
    out: list[tuple[int, int]] = []
    i = 0
    n = t.size
    while i < n:
        if rising[i]:
            i += 1
            continue
        j = i
        while j < n and not rising[j]:
            j += 1
        a, b = i + trim, j - trim
        if b - a >= min_samples:
            out.append((a, b))
        i = j
    return out


def _spc(spc: Any) -> float:
    if isinstance(spc, int | float):
        return quantity(spc, "J/m^3", "spc", what="specific power", positive=True)
    s = str(spc).replace("Nm3", "m^3").replace("Nm^3", "m^3")
    return quantity(s, "J/m^3", "spc", what="specific power (per normal m³)", positive=True)


def _fit_decay(t: np.ndarray, p: np.ndarray, level: float) -> dict[str, Any]:
    tt = t - t[0]
    lin = linear_ci(tt, p, level)
    k0 = max(-lin["slope"] / max(float(np.mean(p)), 1.0), 1e-12)
    f = least_squares_ci(lambda x: x[0] * np.exp(-tt / x[1]) - p, [float(p[0]), 1.0 / k0], names=["p0", "tau"],
                         lower=[0.5 * float(p.min()), 1e-3 * (tt[-1] + 1e-9)], upper=[2.0 * float(p.max()), 1e9],
                         log=[False, True], level=level)
    return {"t0": float(t[0]), "t1": float(t[-1]), "exp": f, "lin": lin, "tt": tt, "p": p,
            "fit": f.x["p0"] * np.exp(-tt / f.x["tau"])}


def fit_leak(log: Log, volume: Any, *, n: float = 1.0, T: Any = None, reference_flow: Any = None,
             interval1: Any = None, interval2: Any = None, split: bool = True, min_samples: int = 10,
             spc: Any = "0.1 kWh/Nm3", hours: float = YEAR_HOURS, rate: float = 0.0,
             intensity: float = 0.2958, level: float = 0.95) -> FitResult:
    """Leak flow from a pressure-decay record, single or two-interval, with its cost.

    Parameters
    ----------
    log : Log
        The record (:func:`airtank.measure.log.read_log`).
    volume : float or str
        Volume under test (receiver and piping) [m³], or text with a unit (``"500 L"``).
    n : float
        Polytropic index of the gas during the test [-] (1 slow/isothermal … 1.4 fast).
    T : float or str, optional
        Gas temperature [K] (default: mean of the T column, else 293.15 K).
    reference_flow : float or str, optional
        The known extra flow of the second interval [kg/s], or text (``"50 L/min ANR"``);
        needed for the two-interval method.
    interval1, interval2 : str, optional
        ``"t_a..t_b"`` time ranges [s] of the intervals (default: the ``mark`` column, or
        the automatic split).
    split : bool
        Split a long record into its decay intervals (else: one interval, the whole log).
    min_samples : int
        Shortest decay interval kept [samples].
    spc : float or str
        Specific power of the compressed air [J/Nm³] or text (default 0.1 kWh/Nm³, the
        review's value).
    hours : float
        Hours per year the system is pressurised [h/year].
    rate : float
        Electricity price [currency/kWh].
    intensity : float
        CO₂ intensity [kg/kWh].
    level : float
        Confidence level of the intervals [-].

    Returns
    -------
    FitResult
        ``qm_kg_s``, ``qm_kg_s_ci``, ``q_free_m3_s``, ``q_free_m3_s_ci``,
        ``q_normal_m3_s``, ``tau_s``, ``tau_s_ci``, ``q_free_eq18_m3_s`` (…``_ci``), the
        cost keys of :func:`airtank.calc.leaks.leak_cost` and ``intervals``; for two
        intervals ``method = "two-interval"`` and ``q_free_eq32_m3_s``, ``q_free_eq35_m3_s``.

    References
    ----------
    The review's eqs. (18), (25) (pressure decay), (19)–(22) (cost) and (28)–(35)
    (two-interval methods).

    Examples
    --------
    A choked leak empties the tank exponentially, p = p₀ exp(−t/τ); the fit recovers τ:

    >>> import io
    >>> from airtank.measure.log import read_log
    >>> t = np.arange(0.0, 200.0)
    >>> rows = "\\n".join(f"{a:g},{8e5 * np.exp(-a / 1000.0):.1f}" for a in t)
    >>> log = read_log(io.StringIO("t [s],p [Pa(a)]\\n" + rows))
    >>> round(fit_leak(log, 0.1, T=293.15)["tau_s"])
    1000
    """
    from scipy import stats

    from ..calc.leaks import decay_leak, leak_cost, two_interval_linear, two_interval_log
    from ..constants import R_AIR

    V = quantity(volume, "m^3", "volume", what="volume under test", positive=True)
    if not 1.0 <= float(n) <= 1.4:
        raise InputError(f"polytropic index n = {n:g} must lie between 1 (isothermal) and 1.4 (adiabatic)", param="n")
    assumptions: list[str] = []
    warnings: list[str] = []
    if T is not None:
        Tg = temperature(T, "T")
    elif log.has("T"):
        Tg = float(np.mean(log.channel("T")[1]))
        assumptions.append(f"gas temperature: mean of the logged T, {Tg:.2f} K")
    else:
        Tg = T_AMB_DEFAULT
        assumptions.append("gas temperature not given: 293.15 K")
    p_atm = log.p_atm
    R = R_AIR
    rho_free = p_atm / (R * Tg)
    t, p = log.t, log.p
    def rng(text: Any, param: str) -> tuple[float, float]:
        try:
            a, b = (float(quantity(x.strip(), "s", param, default_unit="s")) for x in str(text).split(".."))
        except ValueError:
            raise InputError(f"{param} {text!r}: write the time range as 'start..end' in seconds, e.g. '10..70'",
                             param=param) from None
        if not b > a:
            raise InputError(f"{param} {text!r}: the end must be after the start", param=param)
        return a, b

    def idx(a: float, b: float, param: str) -> tuple[int, int]:
        sel = np.flatnonzero((t >= a) & (t <= b))
        if sel.size < 5:
            raise InputError(f"{param}: only {sel.size} samples between {a:g} s and {b:g} s", param=param)
        return int(sel[0]), int(sel[-1]) + 1

    two = False
    ranges: list[tuple[int, int]]
    if interval2 is not None or (log.has("mark") and interval1 is None and reference_flow is not None):
        two = True
        if interval2 is not None:
            if interval1 is None:
                raise InputError("the two-interval method needs --interval1 too (the leak-only interval)",
                                 param="interval1")
            ranges = [idx(*rng(interval1, "interval1"), "interval1"), idx(*rng(interval2, "interval2"), "interval2")]
        else:
            tm, mk = log.channel("mark")
            on = np.interp(t, tm, mk) > 0.5
            segs = []
            i = 0
            while i < t.size:
                j = i
                while j < t.size and on[j] == on[i]:
                    j += 1
                segs.append((i, j, bool(on[i])))
                i = j
            off_s = [(a + 2, b - 2) for a, b, o in segs if not o and b - a - 4 >= 5]
            on_s = [(a + 2, b - 2) for a, b, o in segs if o and b - a - 4 >= 5]
            if not off_s or not on_s:
                raise InputError("the mark column does not hold both a leak-only interval (mark = 0) and a "
                                 "reference interval (mark = 1) of at least 9 samples", param="mark_col")
            ranges = [off_s[0], on_s[0]]
            assumptions.append(f"intervals from the mark column: {t[ranges[0][0]]:g}–{t[ranges[0][1] - 1]:g} s "
                               f"(leak only), {t[ranges[1][0]]:g}–{t[ranges[1][1] - 1]:g} s (with reference flow)")
        if reference_flow is None:
            raise InputError("the two-interval method needs the reference flow of the second interval, "
                             "e.g. --reference-flow '50 L/min ANR'", param="reference_flow")
    elif interval1 is not None:
        ranges = [idx(*rng(interval1, "interval1"), "interval1")]
    elif split:
        ranges = decay_intervals(t, p, min_samples)
        if not ranges:
            raise InputError(f"no decay interval of at least {min_samples} samples in the log: the pressure never "
                             "falls for long (is the compressor running?)", param="log")
        if len(ranges) > 1:
            assumptions.append(f"record split into {len(ranges)} decay intervals")
    else:
        ranges = [(0, t.size)]
    fits = [_fit_decay(t[a:b], p[a:b], level) for a, b in ranges]
    from .signal import noise_sigma

    for f in fits:
        drop = float(f["p"][0] - f["p"][-1])
        if drop < 0 and -drop >= 3 * noise_sigma(f["p"]):
            warnings.append(f"interval {f['t0']:g}–{f['t1']:g} s: the pressure rises by {-drop:.3g} Pa: this is no "
                            "decay (is a compressor or a supply still feeding the volume?); no leak measurable there")
        elif drop < 3 * noise_sigma(f["p"]) + 1e-9 * float(f["p"][0]):
            warnings.append(f"interval {f['t0']:g}–{f['t1']:g} s: the pressure falls by {max(drop, 0.0):.3g} Pa, not "
                            "more than the noise: no leak measurable there (the interval gives an upper bound)")
        if float(np.min(f["p"])) < p_atm / 0.528:
            warnings.append(f"interval {f['t0']:g}–{f['t1']:g} s goes below {p_atm / 0.528 / 1e5:.3g} bar(a): "
                            "the leak is no longer choked there and the exponential law overstates the decay")
        warnings.extend(f["exp"].warnings)

    def q_of(tau: float, p_: float) -> float:
        return V * p_ / (n * R * Tg * tau)

    per: list[dict[str, Any]] = []
    for f in fits:
        e, lin = f["exp"], f["lin"]
        p0 = e.x["p0"]
        tau = e.x["tau"]
        lo, hi = e.ci["tau"]
        p_end = float(p0 * math.exp(-f["tt"][-1] / tau))
        dur = float(f["tt"][-1])
        line0, line1 = lin["intercept"], lin["intercept"] + lin["slope"] * dur
        q18 = float(decay_leak(V, line0, line1, dur, p_atm, n)) if line1 < line0 else 0.0
        s_lo, s_hi = lin["slope_ci"]
        per.append({
            "t_start_s": f["t0"], "t_end_s": f["t1"], "p_start_Pa": p0, "p_end_Pa": p_end,
            "tau_s": tau, "tau_s_ci": [lo, hi],
            "qm_kg_s": q_of(tau, p0), "qm_kg_s_ci": [q_of(hi, p0), q_of(lo, p0)],
            "q_free_m3_s": q_of(tau, p0) / rho_free, "q_free_m3_s_ci": [q_of(hi, p0) / rho_free, q_of(lo, p0) / rho_free],
            "q_free_eq18_m3_s": q18,
            "q_free_eq18_m3_s_ci": sorted([max(-s_hi, 0.0) * V / (n * p_atm), max(-s_lo, 0.0) * V / (n * p_atm)]),
            "rmse_Pa": e.rmse,
        })
    values: dict[str, Any] = {"V_m3": V, "n": float(n), "T_K": Tg, "p_atm_Pa": p_atm, "intervals": per,
                              "ci_method": fits[0]["exp"].method, "ci_level": level}
    if two:
        if reference_flow is None:  # pragma: no cover - checked above
            raise InputError("missing reference flow", param="reference_flow")
        qref = mass_flow(reference_flow, "reference_flow", p_atm=p_atm, T_amb=Tg)
        if not qref > 0:
            raise InputError("the reference flow must be positive", param="reference_flow")
        k = [1.0 / f["exp"].x["tau"] for f in fits]
        # standard errors of k from the (log) tau intervals
        sek = [0.5 * (1 / f["exp"].ci["tau"][0] - 1 / f["exp"].ci["tau"][1]) / 1.96 for f in fits]
        if not k[1] > k[0]:
            raise InputError("the pressure does not fall faster with the reference flow open (interval 2) than "
                             "without it (interval 1): check the intervals or the mark column", param="interval2")
        z = float(stats.norm.ppf(0.5 + level / 2))
        if k[1] - k[0] < z * math.hypot(sek[0], sek[1]):
            warnings.append(f"the decay with the reference flow open is not measurably faster than without it "
                            f"(decay rates {k[1]:.4g} and {k[0]:.4g} 1/s, difference inside the {level:.0%} noise "
                            "band): the leak is not identified — use a larger reference flow or longer intervals")
        qL = qref * k[0] / (k[1] - k[0])
        d1 = qref * k[1] / (k[1] - k[0]) ** 2
        d2 = -qref * k[0] / (k[1] - k[0]) ** 2
        se = math.hypot(d1 * sek[0], d2 * sek[1])
        ends = []
        for f in fits:
            lfp = local_poly(f["tt"], f["p"])
            ends.append((float(lfp.y[0]), float(lfp.y[-1]), float(f["tt"][-1])))
        q32 = float(two_interval_log(qref, ends[0][0], ends[0][1], ends[0][2], ends[1][0], ends[1][1], ends[1][2]))
        q35 = float(two_interval_linear(qref, ends[0][0], ends[0][1], ends[0][2], ends[1][0], ends[1][1],
                                        ends[1][2]))
        qm = qL
        qm_ci = [max(qL - z * se, 0.0), qL + z * se]
        values.update({
            "method": "two-interval (review eqs. 28–32), decay rates fitted over each interval",
            "reference_flow_kg_s": qref,
            "q_free_eq32_m3_s": q32 / rho_free, "q_free_eq35_m3_s": q35 / rho_free,
            "qm_eq32_kg_s": q32, "qm_eq35_kg_s": q35,
            "ci_method": f"delta method on the fitted decay rates ({level:.0%}, normal)",
        })
        values["tau_s"] = per[0]["tau_s"]
        values["tau_s_ci"] = per[0]["tau_s_ci"]
    else:
        ks = np.array([1.0 / f["exp"].x["tau"] for f in fits])
        w = np.array([1.0 / max((0.5 * (1 / f["exp"].ci["tau"][0] - 1 / f["exp"].ci["tau"][1])) ** 2, 1e-300)
                      for f in fits])
        kbar = float(np.sum(w * ks) / np.sum(w))
        halfk = float(1.0 / math.sqrt(np.sum(w)))
        if len(fits) > 1:
            chi = float(np.sum(w * (ks - kbar) ** 2) / (len(fits) - 1))
            halfk *= math.sqrt(max(chi, 1.0))  # scatter between intervals beyond their own intervals
        p_ref = float(np.mean([pp["p_start_Pa"] for pp in per]))
        tau = 1.0 / kbar
        qm = q_of(tau, p_ref)
        qm_ci = [q_of(1.0 / max(kbar - halfk, 1e-300), p_ref) if kbar - halfk > 0 else 0.0,
                 q_of(1.0 / (kbar + halfk), p_ref)]
        qm_ci = sorted(qm_ci)
        values.update({
            "method": "pressure decay, exponential (choked leak, eqs. 25–30)" + (
                f", {len(fits)} intervals combined" if len(fits) > 1 else ""),
            "tau_s": tau, "tau_s_ci": sorted([1.0 / (kbar + halfk), 1.0 / max(kbar - halfk, 1e-300)]),
            "p_ref_Pa": p_ref,
            "q_free_eq18_m3_s": float(np.mean([pp["q_free_eq18_m3_s"] for pp in per])),
            "q_free_eq18_m3_s_ci": [float(np.mean([pp["q_free_eq18_m3_s_ci"][0] for pp in per])),
                                    float(np.mean([pp["q_free_eq18_m3_s_ci"][1] for pp in per]))],
        })
    values["qm_kg_s"] = qm
    values["qm_kg_s_ci"] = qm_ci
    values["q_free_m3_s"] = qm / rho_free
    values["q_free_m3_s_ci"] = [c / rho_free for c in qm_ci]
    values["q_normal_m3_s"] = qm / RHO_NORMAL
    values["q_normal_m3_s_ci"] = [c / RHO_NORMAL for c in qm_ci]
    s_J = _spc(spc)
    try:
        cost = leak_cost(qm / RHO_NORMAL, s_J, hours, rate, intensity)
    except InputError as exc:  # the calculators name it 'ei'; here the keyword is 'intensity'
        if exc.param != "ei":
            raise
        raise InputError(exc.message, param="intensity") from None
    values.update({k: float(v) for k, v in cost.items()})
    values["spc_J_per_Nm3"] = s_J
    values["spc_kWh_per_Nm3"] = s_J / KWH
    values["hours_per_year"] = float(hours)
    series = {"residuals": {"time_s": np.concatenate([f["tt"] + f["t0"] for f in fits]),
                            "p_Pa": np.concatenate([f["p"] for f in fits]),
                            "p_fit_Pa": np.concatenate([f["fit"] for f in fits]),
                            "residual_Pa": np.concatenate([f["p"] - f["fit"] for f in fits])}}
    panels = [Panel("pressure decay", "t [s]", "p [bar(a)]",
                    [("log", t, p / 1e5, "markers")] + [(f"fit {i + 1}", f["tt"] + f["t0"], f["fit"] / 1e5, "lines")
                                                        for i, f in enumerate(fits)]),
              Panel("residuals", "t [s]", "p − fit [Pa]",
                    [(f"interval {i + 1}", f["tt"] + f["t0"], f["p"] - f["fit"], "markers")
                     for i, f in enumerate(fits)])]
    return FitResult("leak", values, series, warnings, assumptions + list(log.notes), panels)
