"""Make the example logs of examples/logs/ reproducibly: the airtank engine with known
parameters, then what a real data logger adds — a first-order sensor lag, white noise,
jittered (irregular) sample times, dropped samples and a gap, a flat segment before the
valve opens, rounding to the logger's resolution.

    python examples/logs/make_logs.py          # writes the CSV files and truth.json here

Each ``make_*`` function returns ``(columns, truth)``: ``columns`` maps the CSV header
(with its unit, e.g. ``"p [bar(g)]"``) to an array, ``truth`` holds the parameters the
engine was run with.  The tests call these functions directly (same seeds, same data).
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from airtank.constants import P_ATM_DEFAULT, R_AIR, RHO_ANR, T_ANR
from airtank.flow.components import ISO6358, Orifice
from airtank.gas import get_gas
from airtank.sim.engine import Link, Model, Network, Reservoir, TankNode, run
from airtank.sim.tank import Vessel

HERE = Path(__file__).resolve().parent
PATM = P_ATM_DEFAULT
GAS = get_gas("air", "ideal")


# ------------------------------------------------------------------ logger effects ----
def lagged(t: np.ndarray, y: np.ndarray, tau: float) -> np.ndarray:
    """First-order sensor y_s' = (y − y_s)/tau on a fine time base (exact for a
    piecewise-linear input)."""
    if tau <= 0:
        return y.copy()
    out = np.empty_like(y)
    out[0] = y[0]
    for k in range(1, t.size):
        h = t[k] - t[k - 1]
        a = math.exp(-h / tau)
        # exact response to a linear ramp between the two samples
        slope = (y[k] - y[k - 1]) / h
        out[k] = y[k] - slope * tau + (out[k - 1] - y[k - 1] + slope * tau) * a
    return out


def sample_times(t_end: float, dt: float, rng: np.random.Generator, *, jitter: float = 0.3,
                 drop: float = 0.02, gap: tuple[float, float] | None = None) -> np.ndarray:
    """Irregular sample times: nominal dt with ±jitter·dt/2, ``drop`` of them lost, and a gap."""
    n = int(t_end / dt) + 1
    t = np.arange(n) * dt + rng.uniform(-0.5, 0.5, n) * jitter * dt
    t[0] = 0.0
    t = t[(t >= 0) & (t <= t_end)]
    keep = rng.uniform(size=t.size) > drop
    keep[0] = keep[-1] = True
    t = t[keep]
    if gap is not None:
        t = t[(t < gap[0]) | (t > gap[1])]
    return np.sort(t)


def _dense(raw: Any, V: float, t: np.ndarray, isothermal_T: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    Y = raw.sol(np.clip(t, raw.t[0], raw.t[-1]))
    T = Y[1] if isothermal_T is None else np.full(t.size, isothermal_T)
    return Y[0] * R_AIR * T / V, T


# ------------------------------------------------------------------ the logs ----------
def make_discharge_isothermal(seed: int = 1) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """10 L isothermal tank (copper-wool filled, ISO 6358-2) vented from 6 bar(g) through a
    valve C = 1.2 dm³/(s·bar), b = 0.35; 0.5 s before the valve opens; 50 Hz logger,
    σ = 3 mbar, 5 ms transducer lag, a 0.4 s gap."""
    rng = np.random.default_rng(seed)
    V, C, b, T0 = 0.010, 1.2e-8, 0.35, 293.15
    p0 = 6e5 + PATM
    t_open, t_end = 0.5, 12.0
    net = Network([TankNode(V, p0, T0, None, "tank")], [Reservoir(PATM, T0, "atm")],
                  [Link(0, 1, ISO6358(C, b), "valve")], GAS, "isothermal")
    raw = run(net, t_end - t_open + 1.0, None, rtol=1e-10)
    tf = np.linspace(0.0, t_end, 60001)
    pf = np.where(tf < t_open, p0, _dense(raw, V, np.maximum(tf - t_open, 0.0), T0)[0])
    ps = lagged(tf, pf, 0.005)
    ts = sample_times(t_end, 0.02, rng, gap=(4.0, 4.4))
    p = np.interp(ts, tf, ps) + rng.normal(0, 300.0, ts.size)
    cols = {"t [s]": np.round(ts, 4), "p [bar(g)]": np.round((p - PATM) / 1e5, 5)}
    truth = {"V_m3": V, "C_m3_s_Pa": C, "b": b, "m": 0.5, "T0_K": T0, "p0_Pa": p0, "t_open_s": t_open,
             "back_Pa": PATM, "noise_Pa": 300.0, "thermal": "isothermal"}
    return cols, truth


def make_charge_m(seed: int = 2) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """20 L isothermal tank charged from the atmosphere by a 6 bar(g) supply through a
    component with C = 0.8 dm³/(s·bar), b = 0.3, m = 0.65 (ISO 6358-1:2013); time in ms,
    pressure in psig."""
    rng = np.random.default_rng(seed)
    V, C, b, m, T0 = 0.020, 0.8e-8, 0.3, 0.65, 293.15
    ps = 6e5 + PATM
    t_end = 40.0
    net = Network([TankNode(V, PATM, T0, None, "tank")], [Reservoir(ps, T0, "supply")],
                  [Link(1, 0, ISO6358(C, b, m), "valve")], GAS, "isothermal")
    raw = run(net, t_end + 1.0, None, rtol=1e-10)
    tf = np.linspace(0.0, t_end, 40001)
    pf = _dense(raw, V, tf, T0)[0]
    psn = lagged(tf, pf, 0.005)
    ts = sample_times(t_end, 0.05, rng)
    p = np.interp(ts, tf, psn) + rng.normal(0, 400.0, ts.size)
    from airtank.constants import PSI

    cols = {"time [ms]": np.round(ts * 1000, 1), "p (psig)": np.round((p - PATM) / PSI, 4)}
    truth = {"V_m3": V, "C_m3_s_Pa": C, "b": b, "m": m, "T0_K": T0, "supply_Pa": ps, "noise_Pa": 400.0,
             "thermal": "isothermal"}
    return cols, truth


def make_discharge_heat(seed: int = 3) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """50 L steel vessel (D 0.3 m) vented from 8 bar(g) through C = 2 dm³/(s·bar), b = 0.4
    with the engine's heat-transfer model; gas temperature by a fine-wire thermocouple
    (lag 0.05 s, σ = 0.15 K)."""
    rng = np.random.default_rng(seed)
    ves = Vessel(0.3, 0.7074, 0.004)
    V, C, b, T0 = ves.V, 2e-8, 0.4, 293.15
    p0 = 8e5 + PATM
    t_end = 60.0
    net = Network([TankNode(V, p0, T0, ves, "tank")], [Reservoir(PATM, T0, "atm")],
                  [Link(0, 1, ISO6358(C, b), "valve")], GAS, "heat-transfer", None, T0, 5.0)
    raw = run(net, t_end + 1.0, None, rtol=1e-9)
    tf = np.linspace(0.0, t_end, 60001)
    pf, Tf = _dense(raw, V, tf)
    ts = sample_times(t_end, 0.1, rng)
    p = np.interp(ts, tf, lagged(tf, pf, 0.005)) + rng.normal(0, 500.0, ts.size)
    T = np.interp(ts, tf, lagged(tf, Tf, 0.05)) + rng.normal(0, 0.15, ts.size)
    cols = {"t [s]": np.round(ts, 4), "p [bar(g)]": np.round((p - PATM) / 1e5, 5), "T [°C]": np.round(T - 273.15, 3)}
    truth = {"V_m3": V, "vessel": "D=0.3 m, L=0.7074 m, wall=4 mm", "C_m3_s_Pa": C, "b": b, "m": 0.5,
             "T0_K": T0, "p0_Pa": p0, "thermal": "heat-transfer"}
    return cols, truth


def make_polytropic(seed: int = 4) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """5 L tank vented from 10 bar(g) through d = 2 mm, cd = 0.8 with the engine's
    polytropic model n = 1.25; p and T logged at 20 Hz (T: σ = 0.2 K, no lag)."""
    rng = np.random.default_rng(seed)
    V, n, T0 = 0.005, 1.25, 293.15
    comp = Orifice(0.002, 0.8)
    p0 = 10e5 + PATM
    t_end = 12.0
    net = Network([TankNode(V, p0, T0, None, "tank")], [Reservoir(PATM, T0, "atm")],
                  [Link(0, 1, comp, "valve")], GAS, "polytropic", n)
    raw = run(net, t_end + 1.0, None, rtol=1e-10)
    model = Model(net)
    ts = sample_times(t_end, 0.05, rng, jitter=0.1, drop=0.0)
    Y = raw.sol(ts)
    p = np.array([model.tank_state(Y[:, k], 0)[0] for k in range(ts.size)])
    T = np.array([model.tank_state(Y[:, k], 0)[1] for k in range(ts.size)])
    p = p + rng.normal(0, 500.0, ts.size)
    T = T + rng.normal(0, 0.2, ts.size)
    cols = {"t [s]": np.round(ts, 4), "p [bar(a)]": np.round(p / 1e5, 5), "T [K]": np.round(T, 3)}
    truth = {"V_m3": V, "n": n, "component": "d=2 mm, cd=0.8", "C_m3_s_Pa": comp.C, "b": comp.b, "T0_K": T0,
             "p0_Pa": p0}
    return cols, truth


def make_recovery(seed: int = 5) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """50 L vessel vented from 8 to 3 bar(a) (heat-transfer engine), valve closed, then
    300 s of temperature recovery; 2 Hz logger, thermocouple lag 2 s."""
    from scipy.integrate import solve_ivp

    from airtank.sim.engine import Stop
    from airtank.thermo.heat import h_inner

    rng = np.random.default_rng(seed)
    ves = Vessel(0.3, 0.7074, 0.004)
    V, T0 = ves.V, 293.15
    p0 = 8e5
    net = Network([TankNode(V, p0, T0, ves, "tank")], [Reservoir(PATM, T0, "atm")],
                  [Link(0, 1, ISO6358(2e-8, 0.4), "valve")], GAS, "heat-transfer", None, T0, 5.0)
    raw = run(net, 100.0, Stop(0, 3e5), rtol=1e-9)
    t_close = float(raw.t[-1])
    y_close = raw.y[:, -1].copy()
    rest = Network([TankNode(V, 3e5, float(y_close[1]), ves, "tank")], [], [], GAS, "heat-transfer", None, T0, 5.0)
    mod = Model(rest)
    y0 = mod.y0()
    y0[:3] = y_close[:3]
    sol = solve_ivp(mod.rhs, (0.0, 300.0), y0, method="LSODA", rtol=1e-9, atol=1e-12, dense_output=True)
    t_end = t_close + 300.0
    tf = np.linspace(0.0, t_end, 60001)
    p_f = np.empty_like(tf)
    T_f = np.empty_like(tf)
    a = tf <= t_close
    Ya = raw.sol(tf[a])
    p_f[a], T_f[a] = Ya[0] * R_AIR * Ya[1] / V, Ya[1]
    Yb = sol.sol(tf[~a] - t_close)
    p_f[~a], T_f[~a] = Yb[0] * R_AIR * Yb[1] / V, Yb[1]
    ts = sample_times(t_end, 0.5, rng, jitter=0.2, drop=0.01)
    p = np.interp(ts, tf, p_f) + rng.normal(0, 150.0, ts.size)
    T = np.interp(ts, tf, lagged(tf, T_f, 2.0)) + rng.normal(0, 0.1, ts.size)
    rho = y_close[0] / V
    h0 = h_inner(float(y_close[1]), float(y_close[2]), rho, GAS.cp, ves.L_char)
    cols = {"t [s]": np.round(ts, 3), "p [bar(a)]": np.round(p / 1e5, 5), "T [°C]": np.round(T - 273.15, 3)}
    truth = {"V_m3": V, "vessel": "D=0.3 m, L=0.7074 m, wall=4 mm", "t_close_s": t_close,
             "T_close_K": float(y_close[1]), "Tw_close_K": float(y_close[2]), "h_start_W_m2K": h0,
             "sensor_lag_s": 2.0}
    return cols, truth


def make_leak(seed: int = 6) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """500 L receiver and piping at 7 bar(g), consumers off, a leak like a 1.5 mm hole
    (cd 0.65) for 10 min; 1 Hz logger, σ = 5 mbar; underscore-style headers."""
    rng = np.random.default_rng(seed)
    V, T0 = 0.5, 293.15
    comp = Orifice(0.0015, 0.65)
    p0 = 7e5 + PATM
    net = Network([TankNode(V, p0, T0, None, "tank")], [Reservoir(PATM, T0, "atm")],
                  [Link(0, 1, comp, "leak")], GAS, "isothermal")
    raw = run(net, 700.0, None, rtol=1e-10)
    ts = sample_times(600.0, 1.0, rng, jitter=0.0, drop=0.0)
    p = _dense(raw, V, ts, T0)[0] + rng.normal(0, 500.0, ts.size)
    qm0 = comp.qm(p0, T0, PATM, T0)
    cols = {"time_s": ts, "pressure_bar_g": np.round((p - PATM) / 1e5, 4)}
    tau = V / (R_AIR * T0 * comp.C * RHO_ANR * math.sqrt(T_ANR / T0))   # choked: p = p0 exp(-t/tau)
    truth = {"V_m3": V, "qm_start_kg_s": qm0, "p0_Pa": p0, "T_K": T0, "leak": "d=1.5 mm, cd=0.65", "tau_s": tau}
    return cols, truth


def make_leak_two_interval(seed: int = 7) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """300 L at 6 bar(g): 5 min leak only (mark 0), then 3 min with a calibrated orifice
    (d 1 mm, cd 0.7) opened in parallel (mark 1).  The reference flow is stated at
    6 bar(g), 20 °C; the true leak at the same pressure is in truth.json."""
    rng = np.random.default_rng(seed)
    V, T0 = 0.3, 293.15
    leak, ref = Orifice(0.0012, 0.65), Orifice(0.001, 0.7)
    p0 = 6e5 + PATM
    net1 = Network([TankNode(V, p0, T0, None, "tank")], [Reservoir(PATM, T0, "atm")],
                   [Link(0, 1, leak, "leak")], GAS, "isothermal")
    raw1 = run(net1, 310.0, None, rtol=1e-10)
    t1 = sample_times(300.0, 1.0, rng, jitter=0.0, drop=0.0)
    pA = _dense(raw1, V, t1, T0)[0]
    net2 = Network([TankNode(V, float(pA[-1]), T0, None, "tank")], [Reservoir(PATM, T0, "atm")],
                   [Link(0, 1, leak, "leak"), Link(0, 1, ref, "ref")], GAS, "isothermal")
    raw2 = run(net2, 190.0, None, rtol=1e-10)
    t2 = sample_times(180.0, 1.0, rng, jitter=0.0, drop=0.0)[1:]
    pB = _dense(raw2, V, t2, T0)[0]
    ts = np.concatenate([t1, t2 + 300.0])
    p = np.concatenate([pA, pB]) + rng.normal(0, 300.0, ts.size)
    mark = np.concatenate([np.zeros(t1.size), np.ones(t2.size)])
    q_ref = ref.qm(p0, T0, PATM, T0)
    q_leak = leak.qm(p0, T0, PATM, T0)
    cols = {"t [s]": ts, "p [bar(g)]": np.round((p - PATM) / 1e5, 5), "mark": mark}
    truth = {"V_m3": V, "reference_flow_kg_s": q_ref, "reference_flow_L_min_ANR": q_ref / RHO_ANR * 6e4,
             "qm_leak_kg_s": q_leak, "p_ref_Pa": p0}
    return cols, truth


def make_leak_long(seed: int = 8) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """A weekend record of a 1 m³ receiver: the compressor reloads from 6 to 7 bar(g) in
    20 s whenever the leaks (d 2 mm, cd 0.65) have drawn it down; 0.5 Hz, σ = 5 mbar."""
    rng = np.random.default_rng(seed)
    V, T0 = 1.0, 293.15
    leak = Orifice(0.002, 0.65)
    hi, lo = 7e5 + PATM, 6e5 + PATM
    t_all, p_all = [0.0], [hi]
    t = 0.0
    for _cycle in range(3):
        net = Network([TankNode(V, hi, T0, None, "tank")], [Reservoir(PATM, T0, "atm")],
                      [Link(0, 1, leak, "leak")], GAS, "isothermal")
        from airtank.sim.engine import Stop

        raw = run(net, 5000.0, Stop(0, lo), rtol=1e-10)
        td = float(raw.t[-1])
        tt = np.arange(2.0, td, 2.0)
        t_all += list(t + tt)
        p_all += list(_dense(raw, V, tt, T0)[0])
        t += td
        tr = np.arange(2.0, 20.0, 2.0)
        t_all += list(t + tr)
        p_all += list(lo + (hi - lo) * tr / 20.0)
        t += 20.0
    ts = np.array(t_all)
    p = np.array(p_all) + rng.normal(0, 500.0, ts.size)
    cols = {"t [s]": ts, "p [bar(g)]": np.round((p - PATM) / 1e5, 4)}
    truth = {"V_m3": V, "leak": "d=2 mm, cd=0.65", "tau_s": V / (R_AIR * T0 * leak.C * RHO_ANR
                                                                     * math.sqrt(T_ANR / T0)),
             "cycles": 3}
    return cols, truth


def make_valve_signal(seed: int = 9) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """Static characteristic of a proportional valve (review Fig. 3): expansion side at
    6 bar(g), 50 L adiabatic receiving tank from 1 bar(a); u steps 2, 4, 6, 8, 10 V for
    2 s each; C(u) = 0.05·u dm³/(s·bar), b = 0.3 (choked throughout); 100 Hz."""
    rng = np.random.default_rng(seed)
    V, T1, b = 0.05, 293.15, 0.3
    p1 = 6e5 + PATM
    levels = [2.0, 4.0, 6.0, 8.0, 10.0]
    dur = 2.0
    y_state = None
    tf_all, pf_all, uf_all = [], [], []
    p_now, T_now = 1e5, T1
    for k, u in enumerate(levels):
        C = 0.05e-8 * u
        net = Network([TankNode(V, p_now, T_now, None, "tank")], [Reservoir(p1, T1, "supply")],
                      [Link(1, 0, ISO6358(C, b), "valve")], GAS, "adiabatic")
        raw = run(net, dur * 1.001, None, rtol=1e-10)
        tf = np.linspace(0.0, dur, 2001)[:-1] if k < len(levels) - 1 else np.linspace(0.0, dur, 2001)
        Y = raw.sol(tf)
        tf_all.append(tf + k * dur)
        pf_all.append(Y[0] * R_AIR * Y[1] / V)
        uf_all.append(np.full(tf.size, u))
        y_state = raw.sol(dur)
        p_now, T_now = float(y_state[0] * R_AIR * y_state[1] / V), float(y_state[1])
    tf = np.concatenate(tf_all)
    pf = np.concatenate(pf_all)
    uf = np.concatenate(uf_all)
    ts = sample_times(float(tf[-1]), 0.01, rng, jitter=0.0, drop=0.0)
    p = np.interp(ts, tf, lagged(tf, pf, 0.002)) + rng.normal(0, 100.0, ts.size)
    u = uf[np.searchsorted(tf, ts, side="right") - 1]
    p1n = p1 + rng.normal(0, 300.0, ts.size)
    q_true = [0.05e-8 * u_ * RHO_ANR * p1 for u_ in levels]
    cols = {"t [s]": np.round(ts, 4), "p [bar(a)]": np.round(p / 1e5, 6), "p1 [bar(a)]": np.round(p1n / 1e5, 5),
            "u [V]": u}
    truth = {"V_m3": V, "T1_K": T1, "u_V": levels, "qm_kg_s": q_true, "b": b}
    return cols, truth


def make_jis(seed: int = 10) -> tuple[dict[str, np.ndarray], dict[str, Any]]:
    """JIS B 8390 discharge: 10 L isothermal tank from 0.7 MPa(g) to below 0.25 MPa(g)
    through C = 1.5 dm³/(s·bar), b = 0.35 (choked throughout); 100 Hz, σ = 1 kPa."""
    rng = np.random.default_rng(seed)
    V, C, b, T0 = 0.010, 1.5e-8, 0.35, 293.15
    p0 = 7e5 + PATM
    net = Network([TankNode(V, p0, T0, None, "tank")], [Reservoir(PATM, T0, "atm")],
                  [Link(0, 1, ISO6358(C, b), "valve")], GAS, "isothermal")
    raw = run(net, 12.0, None, rtol=1e-10)
    ts = sample_times(10.0, 0.01, rng, jitter=0.0, drop=0.0)
    p = _dense(raw, V, ts, T0)[0] + rng.normal(0, 1000.0, ts.size)
    cols = {"t [s]": ts, "p [MPa(g)]": np.round((p - PATM) / 1e6, 6)}
    truth = {"V_m3": V, "C_m3_s_Pa": C, "b": b, "S_mm2": 5 * C / 1e-8, "T0_K": T0}
    return cols, truth


LOGS = {
    "discharge_isothermal": make_discharge_isothermal,
    "charge_m": make_charge_m,
    "discharge_heat": make_discharge_heat,
    "polytropic": make_polytropic,
    "recovery": make_recovery,
    "leak": make_leak,
    "leak_two_interval": make_leak_two_interval,
    "leak_long": make_leak_long,
    "valve_signal": make_valve_signal,
    "jis": make_jis,
}


def write_csv(path: Path, cols: dict[str, np.ndarray], comment: str = "") -> None:
    names = list(cols)
    arr = [np.asarray(cols[k]) for k in names]
    with open(path, "w", encoding="utf-8") as f:
        for line in comment.strip().splitlines():
            f.write(f"# {line.strip()}\n")
        f.write(",".join(names) + "\n")
        for i in range(arr[0].size):
            f.write(",".join(f"{a[i]:.10g}" for a in arr) + "\n")


def main() -> None:
    truth_all: dict[str, Any] = {}
    for name, fn in LOGS.items():
        cols, truth = fn()
        doc = (fn.__doc__ or "").strip()
        write_csv(HERE / f"{name}.csv", cols, f"airtank example log (examples/logs/make_logs.py)\n{doc}")
        truth_all[name] = truth
    (HERE / "truth.json").write_text(json.dumps(truth_all, indent=1) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
