r"""Exhaust-air recovery (review section 4, Figs. 6, 9–12; refs. [27], [31]–[34]).

A double-acting cylinder (bore, rod, stroke, cycle rate) extends at ``p_extend`` and
retracts at ``p_retract``.  At the start of the retract stroke its cap-side chamber,
full of air at ``p_extend``, is first connected to a recovery tank through ``valve``
(the engine's tank-to-tank transfer, stopped at ``equalisation`` of the way to the
equalised pressure) and only then vented.  Three uses of the recovered air:

``mode = "retract"``
    the rod-side chamber is filled from the recovery tank (up to ``p_retract``; the
    supply tops it up if the tank is too low) — the review's Fig. 6 concept, ref. [31];
``mode = "booster"``
    a pressure booster of ratio ``booster_ratio`` ≥ 1 returns the tank air to the supply
    line at ``p_extend`` once ``ratio × p_tank ≥ p_extend`` (EARS, ref. [32]); the
    delivered mass follows an exergy balance with ``booster_efficiency`` (1 = ideal):
    :math:`m_{out} R T \ln(p_{out}/p_a) = η_b [X(p_t) − X(p_{out}/β)]`,
    X the tank's isothermal exergy (:func:`airtank.thermo.energy.usable_energy`);
``mode = "collect"``
    the tank only collects: its pressure over the cycles is the review's Fig. 11 shape
    (ref. [33]: 4.36 bar after 5 cycles).

Per cycle the result gives the supply air with and without recovery, the air saved and
its share, the recovered share of the exhaust, the cycle-time penalty (recovery transfer
plus the slower fill from the tank, minus the normal fill from the supply), and per year
(``hours``) the saved free air, energy (``spc`` kWh/Nm³, the review's 0.10 by default) and
cost (``price``).  With ``tank = 0`` nothing is recovered and the savings are exactly 0.

Isothermal, one cycle, full equalisation: the tank pressure after recovery is
:math:`p' = (p_e V_{cap} + p_t V_t)/(V_{cap} + V_t)` — for rigid adiabatic volumes of
ideal gas the same pressure follows from energy conservation.

>>> r = recovery(bore="32 mm", rod="12 mm", stroke="100 mm", p_extend="6 bar(g)", rate="10/min",
...              tank="0.5 L", mode="collect", cycles=3)
>>> [round(p / 1e5, 3) for p in r.cycles["p_tank_Pa"]]
[1.836, 2.546, 3.159]
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any

from airtank._display import Display
from airtank.constants import HOUR, P_NORMAL, R_AIR, RHO_NORMAL
from airtank.errors import InputError

from . import _common as c

__all__ = ["RecoveryResult", "recovery", "recovery_case"]

_MODES = ("retract", "booster", "collect")


@dataclass
class RecoveryResult(Display):
    """Result of :func:`recovery`; ``to_dict()`` is what ``airtank recovery --json`` prints."""

    title: str
    mode: str
    cycles: dict[str, Any]
    per_cycle: dict[str, Any]
    per_year: dict[str, Any]
    timing: dict[str, Any]
    balances: dict[str, float]
    assumptions: list[str]
    inputs: dict[str, Any]
    reference: dict[str, Any] = field(default_factory=dict)

    def to_csv(self, path: Any) -> None:
        """One row per cycle: tank pressure and temperature, recovered, supplied and saved air."""
        cols: dict[str, list[Any]] = {"cycle": list(range(1, self.cycles["n"] + 1))}
        cols.update({k: list(v) for k, v in self.cycles.items() if isinstance(v, list)})
        c.write_csv(path, cols)

    def figure(self) -> Any:
        """Plotly figure: tank pressure per cycle (the review's Fig. 11 shape) and air saved."""
        from plotly.subplots import make_subplots

        patm = self.inputs["p_atm_Pa"]
        n = list(range(1, self.cycles["n"] + 1))
        fig = make_subplots(rows=2, cols=1, shared_xaxes=True, subplot_titles=(
            "recovery tank pressure [bar(g)]", "air saved per cycle [g]"))
        fig.add_bar(x=n, y=[(p - patm) / 1e5 for p in self.cycles["p_tank_after_recovery_Pa"]],
                    name="after recovery", row=1, col=1)
        fig.add_scatter(x=n, y=[(p - patm) / 1e5 for p in self.cycles["p_tank_Pa"]], name="end of cycle",
                        mode="lines+markers", row=1, col=1)
        fig.add_scatter(x=n, y=[m * 1e3 for m in self.cycles["m_saved_kg"]], name="saved", row=2, col=1)
        fig.update_xaxes(title_text="cycle", row=2, col=1)
        fig.update_layout(title=self.title or f"exhaust-air recovery ({self.mode})", template="plotly_white")
        return fig

    def plot(self, path: Any) -> None:
        c.write_plot(self.figure(), path)

    def to_dict(self) -> dict[str, Any]:
        return {"title": self.title, "mode": self.mode, "per_cycle": self.per_cycle,
                "per_year": self.per_year, "timing": self.timing, "cycles": self.cycles,
                "balances": self.balances, "assumptions": self.assumptions, "inputs": self.inputs,
                "reference": self.reference}


def _spc(value: Any) -> float:
    """Specific energy of compressed air: '0.10 kWh/Nm3' → J per kg."""
    if isinstance(value, int | float):
        x = float(value)  # kWh/Nm³
    else:
        m = re.match(r"^\s*([0-9.eE+-]+)\s*kWh\s*/\s*Nm(3|\^3|³)\s*$", str(value))
        if not m:
            raise InputError(f"cannot read spc {value!r}: write it per normal m³ (the reference state of the "
                             "saved air), e.g. '0.10 kWh/Nm3'", param="spc")
        x = float(m.group(1))
    if not (math.isfinite(x) and 0 < x < 10):
        raise InputError(f"spc {value!r} is outside 0–10 kWh/Nm3 (typical 0.09–0.15)", param="spc")
    return x * 3.6e6 / RHO_NORMAL


def _transfer(V1: float, p1: float, T1: float, V2: float, p2: float, T2: float, comp: Any, thermal: str,
              T_amb: float, eq: float) -> tuple[c.TankState, c.TankState, float, dict[str, float]]:
    """Tank 1 → tank 2 until ``eq`` of the way to the equalised pressure (ideal gas)."""
    p_eq = (p1 * V1 + p2 * V2) / (V1 + V2) if thermal == "adiabatic" else \
        (p1 * V1 / T1 + p2 * V2 / T2) / (V1 / T1 + V2 / T2)
    p_stop = p_eq + (1.0 - eq) * (p1 - p_eq)
    g = c.ideal_air()
    tau = g.rho(p1, T1) * min(V1, V2) / max(comp.qm(p1, T1, 0.0, T2, g), 1e-30)
    raw, model, st, t_end = c.run_network([(V1, p1, T1, "from"), (V2, p2, T2, "to")], [],
                                          [(0, 1, comp, "valve")], thermal, T_amb, stop=(0, p_stop),
                                          t_max=1e4 * tau + 1.0, rtol=1e-9)
    if not raw.stopped:  # pragma: no cover - the transfer always approaches p_eq
        raise InputError("the transfer did not reach the requested equalisation", param="equalisation")
    b = c.balances(model, raw)
    U = sum(s.m * g.props(s.m / V, s.T)[1] for s, V in zip(st, (V1, V2), strict=True))
    err = {"mass": abs(b[0]["mass_error_kg"]) + abs(b[1]["mass_error_kg"]),
           "mass_total": abs(st[0].m + st[1].m - g.rho(p1, T1) * V1 - g.rho(p2, T2) * V2),
           "energy_rel": max(abs(x["energy_error_J"]) for x in b) / U}
    return st[0], st[1], t_end, err


def _fill_from(p_src: float, T_src: float, V: float, p_atm: float, p_to: float, comp: Any, thermal: str,
               T_amb: float) -> tuple[c.TankState, float]:
    """Fill a chamber (p_atm) from a fixed-pressure source to ``p_to`` (< p_src)."""
    g = c.ideal_air()
    tau = g.rho(p_to, T_amb) * V / max(comp.qm(p_src, T_src, 0.0, T_amb, g), 1e-30)
    _raw, _m, st, t_end = c.run_network([(V, p_atm, T_amb, "chamber")], [(p_src, T_src, "source")],
                                       [(1, 0, comp, "valve")], thermal, T_amb, stop=(0, p_to),
                                       t_max=1e4 * tau + 1.0, rtol=1e-9)
    return st[0], t_end


def recovery(bore: Any = None, rod: Any = None, stroke: Any = None, p_extend: Any = None, rate: Any = None, *,
             p_retract: Any = None, tank: Any = "5 L", mode: str = "retract", booster_ratio: Any = None,
             booster_efficiency: Any = 1.0, valve: Any = "C=1 dm3/(s*bar), b=0.3", dead_volume: Any = 0.0,
             cycles: int | None = None, max_cycles: int = 200, p_tank0: Any = None, thermal: Any = "isothermal",
             equalisation: Any = 0.99, hours: Any = "4000 h", spc: Any = 0.10, price: Any = None,
             ambient: Any = None, p_atm: Any = None, title: str = "", reference: Any = None) -> RecoveryResult:
    """Exhaust-air recovery from a cylinder into a recovery tank, over cycles and per year.

    Parameters
    ----------
    bore, rod, stroke : cylinder dimensions [m] or text ('32 mm')
    p_extend : supply pressure of the extend stroke [Pa abs] or '6 bar(g)'
    rate : cycle rate [1/s] or '10/min'
    p_retract : pressure the retract stroke needs [Pa abs] (default p_extend)
    tank : recovery tank volume [m³] or '5 L'; 0 = no recovery
    mode : 'retract' | 'booster' | 'collect'
    booster_ratio, booster_efficiency : booster pressure ratio (≥ 1) and exergy efficiency
    valve : component SPEC of the valve between the cylinder and the tank (and the supply)
    dead_volume : dead volume of each chamber with its tubing [m³]
    cycles : number of cycles to run (default: until steady, at most ``max_cycles``)
    p_tank0 : initial tank pressure (default atmospheric)
    thermal : 'isothermal' | 'adiabatic' for the chambers and the tank during the transfers
    equalisation : fraction of the way to the equalised pressure at which a transfer stops
    hours : operating hours per year; spc : kWh/Nm³ of compressed air; price : '0.15 EUR/kWh'
    """
    assumptions: list[str] = []
    patm = c.p_atm_of(p_atm)
    T = c.temp(ambient, "ambient")
    if ambient is None:
        assumptions.append("ambient not given: 20 °C")
    thermal_ = c.thermal_model(thermal)
    if thermal_ == "heat-transfer":
        raise InputError("recovery uses 'isothermal' or 'adiabatic' transfers (a cycle lasts seconds)",
                         param="thermal")
    D = c.length(bore, "bore")
    d = c.length(0.0 if rod is None else rod, "rod", allow_zero=True)
    if d >= D:
        raise InputError(f"rod diameter {d * 1e3:g} mm is not smaller than the bore {D * 1e3:g} mm", param="rod")
    s = c.length(stroke, "stroke")
    V0 = c.volume(dead_volume, "dead_volume", allow_zero=True)
    pe = c.p_abs(p_extend, "p_extend", patm)
    pr = pe if p_retract is None else c.p_abs(p_retract, "p_retract", patm)
    for nm, p in (("p_extend", pe), ("p_retract", pr)):
        if not p > patm * 1.01:
            raise InputError(f"{nm} {p / 1e5:.4g} bar(a) must be above atmospheric pressure", param=nm)
    if pr > pe:
        raise InputError(f"p_retract {pr / 1e5:.4g} bar(a) is above p_extend {pe / 1e5:.4g} bar(a): recovered "
                         "exhaust can never reach it; lower p_retract or use mode='booster'", param="p_retract")
    n_rate = c.rate(rate)
    Vt = c.volume(tank, "tank", allow_zero=True)
    if mode not in _MODES:
        raise InputError(f"mode {mode!r}: use {', '.join(_MODES)}", param="mode")
    beta = None
    eta_b = 1.0
    if mode == "booster":
        if booster_ratio is None:
            raise InputError("mode 'booster' needs booster_ratio (output/input pressure, e.g. 2)",
                             param="booster_ratio")
        try:
            beta = float(booster_ratio)
        except (TypeError, ValueError):
            raise InputError(f"booster_ratio {booster_ratio!r} is not a number", param="booster_ratio") from None
        if not (math.isfinite(beta) and beta >= 1.0):
            raise InputError(f"booster_ratio {beta:g} is below 1: a booster raises the pressure "
                             "(output/input ≥ 1, e.g. 2 or 5)", param="booster_ratio")
        eta_b = c.fraction(booster_efficiency, "booster_efficiency")
        if eta_b == 1.0:
            assumptions.append("booster_efficiency 1: ideal booster, an upper bound of the returned air")
    elif booster_ratio is not None:
        raise InputError(f"booster_ratio is used only with mode='booster' (mode is {mode!r})",
                         param="booster_ratio")
    eq = c.fraction(equalisation, "equalisation", lo=0.5, hi=0.999999)
    comp = c.component(valve, "valve")
    pt0 = patm if p_tank0 is None else c.p_abs(p_tank0, "p_tank0", patm)
    if pt0 >= pe:
        raise InputError(f"p_tank0 {pt0 / 1e5:.4g} bar(a) is not below p_extend: the exhaust cannot flow in",
                         param="p_tank0")
    if cycles is not None and (not isinstance(cycles, int) or isinstance(cycles, bool) or not 1 <= cycles <= 5000):
        raise InputError(f"cycles must be a whole number 1–5000, got {cycles!r}", param="cycles")
    if not isinstance(max_cycles, int) or not 1 <= max_cycles <= 5000:
        raise InputError(f"max_cycles must be a whole number 1–5000, got {max_cycles!r}", param="max_cycles")
    hrs = c.duration(hours, "hours") / HOUR
    if hrs > 8784.0 * (1 + 1e-12):
        raise InputError(f"hours {hrs:.6g} h is more than a year (8784 h in a leap year): give the operating "
                         "hours per year, e.g. '4000 h'", param="hours")
    e_spc = _spc(spc)
    pr_val, currency = c.price(price)

    Ae = math.pi / 4 * D * D
    Ar = Ae - math.pi / 4 * d * d
    Vcap, Vrod = Ae * s + V0, Ar * s + V0
    m_atm_cap = patm * Vcap / (R_AIR * T)  # stays in the chamber when it is vented
    m_e = pe * Vcap / (R_AIR * T) - m_atm_cap  # air the supply gives the cap side = its exhaust
    # normal retract fill from the supply (regulated at p_retract) to the same fraction
    p_fill = patm + eq * (pr - patm)
    st_std, t_fill_std = _fill_from(pr * (1 + 1e-9), T, Vrod, patm, p_fill, comp, thermal_, T)
    m_r_std = st_std.m - patm * Vrod / (R_AIR * T)  # air the supply gives the rod chamber
    m_std = m_e + m_r_std

    pt, Tt = pt0, T
    mt = pt * Vt / (R_AIR * Tt) if Vt > 0 else 0.0
    mt0 = mt
    hist: dict[str, list[float]] = {k: [] for k in ("p_tank_after_recovery_Pa", "p_tank_Pa", "T_tank_K",
                                                    "m_recovered_kg", "m_supply_kg", "m_saved_kg",
                                                    "t_recovery_s", "t_fill_s")}
    sum_supply = sum_vent = sum_return = 0.0
    max_mass = max_energy = 0.0
    n_max = cycles if cycles is not None else max_cycles
    steady = False
    for k in range(n_max):
        m_rec = 0.0
        t_rec = 0.0
        m_cap_res = m_e  # vented above atmospheric
        if Vt > 0 and pe - pt > 1e-9 * pe:
            cap, tk, t_rec, err = _transfer(Vcap, pe, T, Vt, pt, Tt, comp, thermal_, T, eq)
            m_rec = tk.m - mt
            m_cap_res = cap.m - m_atm_cap
            pt, Tt, mt = tk.p, tk.T, tk.m
            max_mass = max(max_mass, err["mass_total"] / m_e)
            max_energy = max(max_energy, err["energy_rel"])
        hist["p_tank_after_recovery_Pa"].append(pt)
        m_from_tank = 0.0
        m_topup = m_r_std
        t_fill = t_fill_std
        m_return = 0.0
        m_booster_vent = 0.0
        if mode == "retract" and Vt > 0 and pt > patm * (1 + 1e-6):
            p_eq2 = (pt * Vt + patm * Vrod) / (Vt + Vrod) if thermal_ == "adiabatic" else \
                (pt * Vt / Tt + patm * Vrod / T) / (Vt / Tt + Vrod / T)
            if p_eq2 > p_fill * (1 + 1e-6):
                # fill the rod chamber from the tank to the regulated retract pressure
                ch, tk, t_fill, err = _fill_tank_to(Vt, pt, Tt, Vrod, patm, T, p_fill, comp, thermal_, T)
            else:
                tk, ch, t_fill, err = _transfer(Vt, pt, Tt, Vrod, patm, T, comp, thermal_, T, eq)
                _topst, t_top = _fill_from(pr * (1 + 1e-9), T, Vrod, ch.p, max(p_fill, ch.p * (1 + 1e-9)),
                                           comp, thermal_, T) if ch.p < p_fill else (ch, 0.0)
                t_fill += t_top
            m_from_tank = mt - tk.m
            pt, Tt, mt = tk.p, tk.T, tk.m
            m_topup = max(m_r_std - m_from_tank, 0.0)
            max_mass = max(max_mass, err["mass_total"] / m_e)
            max_energy = max(max_energy, err["energy_rel"])
        elif mode == "booster" and Vt > 0:
            assert beta is not None
            p_low = max(pe / beta, patm)
            if pt > p_low * (1 + 1e-9):
                from airtank.thermo.energy import usable_energy

                p_iso = mt * R_AIR * T / Vt  # the booster works on the tank air at ambient temperature
                X = float(usable_energy(Vt, max(p_iso, p_low), p_low, patm, "isothermal", T))
                m_drawn = mt - p_low * Vt / (R_AIR * T)
                m_return = min(eta_b * X / (R_AIR * T * math.log(pe / patm)), m_drawn)
                m_booster_vent = m_drawn - m_return
                mt -= m_drawn
                pt, Tt = p_low, T
        m_supply = m_e + m_topup
        m_saved = m_std - m_supply + m_return
        vented = m_cap_res + (m_from_tank + m_topup) + m_booster_vent
        sum_supply += m_supply
        sum_vent += vented
        sum_return += m_return
        hist["p_tank_Pa"].append(pt)
        hist["T_tank_K"].append(Tt)
        hist["m_recovered_kg"].append(m_rec)
        hist["m_supply_kg"].append(m_supply)
        hist["m_saved_kg"].append(m_saved)
        hist["t_recovery_s"].append(t_rec)
        hist["t_fill_s"].append(t_fill)
        if cycles is None and k >= 2:
            dpk = abs(hist["p_tank_Pa"][-1] - hist["p_tank_Pa"][-2])
            if dpk <= 1e-6 * pt or Vt == 0:
                steady = True
                break
        if Vt == 0 and cycles is None:
            steady = True
            break
    n_done = len(hist["p_tank_Pa"])
    ph = hist["p_tank_Pa"]
    steady = Vt == 0 or (n_done >= 2 and abs(ph[-1] - ph[-2]) <= 1e-6 * ph[-1])
    if cycles is None and not steady:
        assumptions.append(f"the tank pressure had not settled after {n_done} cycles (max_cycles): the "
                           "per-cycle figures are those of the last cycle")
    mass_err = sum_supply - sum_vent - (mt - mt0) - sum_return
    last = {k: v[-1] for k, v in hist.items()}
    saved = last["m_saved_kg"]
    penalty = last["t_recovery_s"] + last["t_fill_s"] - t_fill_std
    period = 1.0 / n_rate
    if penalty > 0.5 * period:
        assumptions.append(f"the cycle-time penalty {penalty:.3g} s exceeds half the cycle period "
                           f"{period:.3g} s: the cycle rate may not be kept")
    from airtank.thermo.energy import compression_work

    def ideal_work(m: float) -> float:
        return float(compression_work(m * R_AIR * T / patm, patm, pe, "isothermal")) if m > 0 else 0.0

    per_cycle = {
        "V_cap_m3": Vcap, "V_rod_m3": Vrod,
        "m_standard_kg": m_std, "m_supply_kg": last["m_supply_kg"], "m_saved_kg": saved,
        "saved_fraction": saved / m_std,
        "m_exhaust_cap_kg": m_e, "m_recovered_kg": last["m_recovered_kg"],
        "recovered_fraction_of_exhaust": last["m_recovered_kg"] / m_e,
        "saved_fraction_of_exhaust": saved / m_e,
        "free_air_saved_normal_m3": saved / RHO_NORMAL,
        "E_saved_spc_J": saved * e_spc, "E_saved_isothermal_ideal_J": ideal_work(saved),
        "p_tank_Pa": last["p_tank_Pa"], "p_tank_after_recovery_Pa": last["p_tank_after_recovery_Pa"],
        "steady": steady,
    }
    n_year = n_rate * hrs * HOUR
    e_year = saved * e_spc * n_year / 3.6e6
    per_year = {"cycles": n_year, "hours_h": hrs, "m_saved_kg": saved * n_year,
                "free_air_saved_normal_m3": saved * n_year / RHO_NORMAL, "E_saved_kWh": e_year,
                "spc_kWh_per_Nm3": e_spc * RHO_NORMAL / 3.6e6, "cost_saved": e_year * pr_val,
                "currency": currency}
    timing = {"t_recovery_s": last["t_recovery_s"], "t_fill_with_recovery_s": last["t_fill_s"],
              "t_fill_standard_s": t_fill_std, "penalty_s": penalty, "cycle_period_s": period,
              "penalty_fraction_of_period": penalty / period}
    balances = {"mass_balance_error_kg": mass_err, "mass_balance_rel_error": abs(mass_err) / max(sum_supply, 1e-30),
                "transfer_mass_rel_error": max_mass, "transfer_energy_rel_error": max_energy}
    assumptions.append("sequential model: the cap chamber first discharges into the tank, then the rod "
                       "chamber fills; chambers start at atmospheric pressure and ambient temperature")
    if mode == "retract":
        assumptions.append("the rod chamber takes air from the tank up to p_retract (regulated); the supply "
                           "tops up what the tank cannot give")
    inputs = {"bore_m": D, "rod_m": d, "stroke_m": s, "dead_volume_m3": V0, "p_extend_Pa": pe,
              "p_retract_Pa": pr, "rate_1_s": n_rate, "V_tank_m3": Vt, "mode": mode, "booster_ratio": beta,
              "booster_efficiency": eta_b if mode == "booster" else None, "valve": comp.to_dict(),
              "thermal": thermal_, "equalisation": eq, "p_tank0_Pa": pt0, "p_atm_Pa": patm, "ambient_K": T,
              "normal_state": {"p_Pa": P_NORMAL, "T_K": 273.15}}
    hist_out: dict[str, Any] = {"n": n_done, **hist}
    return RecoveryResult(title=title or "", mode=mode, cycles=hist_out, per_cycle=per_cycle, per_year=per_year,
                          timing=timing, balances=balances, assumptions=assumptions, inputs=inputs,
                          reference=dict(reference or {}))


def _fill_tank_to(Vt: float, pt: float, Tt: float, Vc: float, p_atm: float, T: float, p_to: float, comp: Any,
                  thermal: str, T_amb: float) -> tuple[c.TankState, c.TankState, float, dict[str, float]]:
    """Tank (pt) → chamber (p_atm) until the chamber reaches p_to (the regulated pressure)."""
    g = c.ideal_air()
    tau = g.rho(pt, Tt) * Vc / max(comp.qm(pt, Tt, 0.0, T, g), 1e-30)
    raw, model, st, t_end = c.run_network([(Vt, pt, Tt, "tank"), (Vc, p_atm, T, "chamber")], [],
                                          [(0, 1, comp, "valve")], thermal, T_amb, stop=(1, p_to),
                                          t_max=1e4 * tau + 1.0, rtol=1e-9)
    if not raw.stopped:  # pragma: no cover - guarded by pt > p_to
        raise InputError("the rod chamber did not reach p_retract from the tank", param="p_retract")
    b = c.balances(model, raw)
    U = sum(s.m * g.props(s.m / V, s.T)[1] for s, V in zip(st, (Vt, Vc), strict=True))
    err = {"mass": abs(b[0]["mass_error_kg"]) + abs(b[1]["mass_error_kg"]),
           "mass_total": abs(st[0].m + st[1].m - g.rho(pt, Tt) * Vt - g.rho(p_atm, T) * Vc),
           "energy_rel": max(abs(x["energy_error_J"]) for x in b) / U}
    return st[1], st[0], t_end, err


_RECOVERY_KEYS = {"bore", "rod", "stroke", "p_extend", "rate", "p_retract", "tank", "mode", "booster_ratio",
                  "booster_efficiency", "valve", "dead_volume", "cycles", "max_cycles", "p_tank0", "thermal",
                  "equalisation", "hours", "spc", "price", "ambient", "p_atm", "title", "reference"}


def recovery_case(path: Any, **overrides: Any) -> RecoveryResult:
    """Run :func:`recovery` from the ``[recovery]`` table of a TOML case file."""
    kw = c.load_case(path, "recovery")
    c.check_keys(kw, _RECOVERY_KEYS, f"[recovery] of {path}")
    kw.update({k: v for k, v in overrides.items() if v is not None})
    return recovery(**kw)
