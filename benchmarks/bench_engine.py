"""Engine benchmark (issue 2, item 10): airtank vs HydDown 0.50 on the same discharge.

Case: 50 L steel receiver, inner diameter 0.3 m, 5 mm wall, length from the volume,
horizontal, air at 10 bar(a) and 20 °C discharged to 1 atm through a 3 mm orifice
(C_d 0.84), still air outside (5 W/(m² K)), run until 1.5 bar(a).

Both codes run a real-gas (CoolProp HEOS air) mass and energy balance with a lumped wall:

* ``heat-transfer``: airtank's natural convection inside (Churchill–Chu, Ra^(1/3) asymptote,
  dilute transport properties) vs HydDown's "energybalance" / "specified_h" with
  ``h_inner: calc`` (Geankoplis free convection, 0.13 Ra^(1/3) for Ra > 1e9, CoolProp
  transport properties).  The correlations differ, so the traces differ a little.
* ``adiabatic``: the same physics in both (HydDown ``h_inner: 0``): the traces must
  agree to the accuracy of HydDown's explicit step.

HydDown is a benchmark-only dependency (its own venv, see benchmarks/README.md); without
it the peer comparison is skipped.  Timings: best of several runs after a warm-up (the
CoolProp import and table set-up are excluded for both codes), in CPU seconds of this
process (the machine is shared).  airtank also runs the same
case on its fitted real-gas EOS (:mod:`airtank.gas.fast`, what ``gas="auto"`` uses where it
covers the run's states) against its own CoolProp run.

    python benchmarks/bench_engine.py [--json]
"""

from __future__ import annotations

import json
import math
import platform
import sys
import time
from typing import Any

import numpy as np

D, WALL, V = 0.3, 0.005, 0.050
L = V / (math.pi * D**2 / 4.0)
P0, PB, P_END, T0, H_OUT = 10.0e5, 101325.0, 1.5e5, 293.15, 5.0
ORIFICE_D, CD = 0.003, 0.84
HD_STEP = 0.05


def _engine(engine: str) -> None:
    """Select the single-run engine of this process (airtank.sim.engine_choice)."""
    import os

    os.environ["AIRTANK_ENGINE"] = engine


def run_airtank(thermal: str, rtol: float = 1e-10, gas: Any = "real") -> Any:
    """``airtank.discharge`` of the case; ``gas="real"`` is CoolProp HEOS, or a backend object
    (e.g. the fitted EOS, :class:`airtank.gas.fast.FastGas`)."""
    import airtank

    return airtank.discharge(
        p0=P0, until=P_END, back=PB, outlet=f"nozzle, d={ORIFICE_D} m, cd={CD}",
        vessel=f"D={D} m, L={L} m, wall={WALL} m, orientation=horizontal, material=steel",
        thermal=thermal, T0=T0, ambient=T0, gas=gas, fluid="air", h_out=H_OUT, rtol=rtol)


def run_engine_only(thermal: str, rtol: float = 1e-10, gas: Any = "real") -> Any:
    """The integration alone (airtank.sim.engine.run, no result sampling/phases/energy)."""
    from airtank.flow.spec import component
    from airtank.gas import get_gas
    from airtank.sim.engine import Link, Network, Reservoir, Stop, TankNode, run
    from airtank.sim.tank import Vessel

    ves = Vessel(D, L, WALL, "horizontal", "steel")
    net = Network([TankNode(ves.V, P0, T0, ves)], [Reservoir(PB, T0)],
                  [Link(0, 1, component(f"nozzle, d={ORIFICE_D} m, cd={CD}"))],
                  get_gas("air", "real") if isinstance(gas, str) else gas,
                  thermal, None, T0, H_OUT)
    return run(net, 1e4, Stop(0, P_END), rtol=rtol)


def geankoplis_h_inner_jets(T: float, Tw: float, rho: float, cp: float, Lc: float, fluid: str = "air",
                            nu_jet: float = 0.0, D: float = 1.0) -> float:
    """HydDown 0.50's free-convection law (Geankoplis Table 4.7-1, piecewise in Ra) on
    airtank's dilute transport properties, with the signature of the kernel's
    ``airtank.sim.physics.h_inner_jets``: patched into the engine for the "same
    correlation" comparison only (a discharge has no inlet jet, nu_jet = 0)."""
    from airtank.constants import G0
    from airtank.thermo.heat import conductivity, viscosity

    Tm = 0.5 * (T + Tw)
    mu, k = viscosity(Tm, fluid), conductivity(Tm, fluid)
    Ra = G0 * abs(Tw - T) / Tm * Lc**3 * rho * rho * cp / (mu * k)
    Nu = 0.13 * Ra**0.333 if Ra >= 1e9 else (0.59 * Ra**0.25 if Ra > 1e4 else 1.36 * Ra**0.20)
    return Nu * k / Lc + nu_jet * k / D


def hyddown_input(end_time: float, h_inner: Any) -> dict[str, Any]:
    return {
        "vessel": {"length": L, "diameter": D, "thickness": WALL, "heat_capacity": 500.0,
                   "density": 7800.0, "orientation": "horizontal"},
        "initial": {"temperature": T0, "pressure": P0, "fluid": "air"},
        "calculation": {"type": "energybalance", "time_step": HD_STEP, "end_time": end_time},
        "valve": {"flow": "discharge", "type": "orifice", "diameter": ORIFICE_D,
                  "discharge_coef": CD, "back_pressure": PB},
        "heat_transfer": {"type": "specified_h", "temp_ambient": T0, "h_outer": H_OUT,
                          "h_inner": h_inner},
    }


def run_hyddown(end_time: float, h_inner: Any) -> Any:
    from hyddown import HydDown

    hd = HydDown(hyddown_input(end_time, h_inner))
    hd.run()
    return hd


def best_time(f: Any, repeat: int) -> tuple[float, Any]:
    """Best CPU seconds of this process (``time.process_time``) over ``repeat`` calls of
    ``f`` and its last result.  CPU, not wall time: the machine is shared, and both codes
    run in this process, so the ratio is not skewed by other jobs' load."""
    best, out = math.inf, None
    for _ in range(repeat):
        t = time.process_time()
        out = f()
        best = min(best, time.process_time() - t)
    return best, out


def compare(r: Any, hd: Any) -> dict[str, float]:
    """Max relative pressure and max temperature difference over the common time span."""
    t_hd = np.asarray(hd.time_array)
    k = t_hd <= r.time_s
    p_at = np.interp(t_hd[k], r.t, r.p[0])
    T_at = np.interp(t_hd[k], r.t, r.T[0])
    Tw_at = np.interp(t_hd[k], r.t, r.Tw[0])
    p_hd = np.asarray(hd.P)[k]
    return {
        "p_max_rel_diff": float(np.max(np.abs(p_at - p_hd) / p_hd)),
        "T_max_diff_K": float(np.max(np.abs(T_at - np.asarray(hd.T_fluid)[k]))),
        "Tw_max_diff_K": float(np.max(np.abs(Tw_at - np.asarray(hd.T_vessel)[k]))),
        "T_min_airtank_K": float(r.T[0].min()),
        "T_min_hyddown_K": float(np.min(np.asarray(hd.T_fluid)[k])),
        # time to P_END: HydDown's trace interpolated (its pressure falls monotonically)
        "t_end_airtank_s": float(r.time_s),
        "t_end_hyddown_s": float(np.interp(-P_END, -np.asarray(hd.P), t_hd)),
    }


def fitted_eos(thermal: str, r_ref: Any, t_ref: float) -> dict[str, Any]:
    """The same discharge on the fitted real-gas EOS (``std`` range, no CoolProp), timed
    like the CoolProp run and compared with it (``r_ref``, ``t_ref``)."""
    from airtank.gas.fast import FastGas

    g = FastGas("air", "std")
    run_airtank(thermal, gas=g)  # warm-up
    t, r = best_time(lambda: run_airtank(thermal, gas=g), 5)
    p_ref = np.interp(r.t, r_ref.t, r_ref.p[0])
    T_ref = np.interp(r.t, r_ref.t, r_ref.T[0])
    return {"backend": g.backend, "airtank_s": t, "ratio_coolprop_over_fitted": t_ref / t,
            "time_rel_diff": (r.time_s - r_ref.time_s) / r_ref.time_s,
            "p_max_rel_diff": float(np.max(np.abs(r.p[0] - p_ref) / p_ref)),
            "T_max_diff_K": float(np.max(np.abs(r.T[0] - T_ref)))}


def bench_compiled(res: dict[str, Any]) -> dict[str, Any] | None:
    """The same runs on the compiled kernel (airtank.sim._compiled, issue 13) with the fitted
    EOS (what ``gas="auto"`` picks for this case; the kernel does not call CoolProp), against
    the reference Python path on the same backend: time, and the largest difference of the
    traces (which must be rounding: the compiled loop takes the same steps)."""
    try:
        import numba  # noqa: F401
    except ImportError:
        print("  numba not installed: skipping the compiled kernel")
        return None
    from airtank.gas.fast import FastGas

    g = FastGas("air", "std")
    t = time.process_time()
    from airtank.sim import _compiled  # noqa: F401

    _engine("compiled")
    run_engine_only("heat-transfer", gas=g)
    run_engine_only("adiabatic", gas=g)
    first = time.process_time() - t
    print(f"  compiled kernel: import + first runs (load from Numba's cache, or compile) {first:.2f} s CPU")
    out: dict[str, Any] = {"first_runs_s": first}
    for thermal in ("heat-transfer", "adiabatic"):
        _engine("compiled")
        t_c, rc = best_time(lambda thermal=thermal: run_airtank(thermal, gas=g), 20)
        t_e, raw = best_time(lambda thermal=thermal: run_engine_only(thermal, gas=g), 50)
        _engine("python")
        t_p, rp = best_time(lambda thermal=thermal: run_airtank(thermal, gas=g), 5)
        t_pe, rawp = best_time(lambda thermal=thermal: run_engine_only(thermal, gas=g), 5)
        assert raw.status.startswith("DOP853 (compiled") and not rawp.status.startswith("DOP853 (compiled")
        ts = np.linspace(0.0, rawp.t[-1], 401)
        a, b = raw.sol(ts), rawp.sol(ts)
        diff = float(max(np.max(np.abs(a[k] - b[k]) / np.abs(b[k])) for k in range(3)))
        out[thermal] = {"airtank_s": t_c, "engine_run_only_s": t_e, "python_airtank_s": t_p,
                        "python_engine_run_only_s": t_pe, "rhs_calls": raw.rhs_calls,
                        "trace_max_rel_diff": diff, "time_rel_diff": rc.time_s / rp.time_s - 1.0}
        print(f"  compiled {thermal:13s}: airtank.discharge {t_c * 1e3:7.2f} ms CPU (Python path {t_p * 1e3:.1f} ms, "
              f"{t_p / t_c:.0f}x), integration alone {t_e * 1e3:.3f} ms ({t_pe / t_e:.0f}x; {raw.rhs_calls} rhs calls); "
              f"traces vs the Python path: max rel. diff {diff:.1e}, time to 1.5 bar(a) {rc.time_s / rp.time_s - 1.0:+.1e}")
    _engine("python")
    return out


def bench_closed_form() -> dict[str, float]:
    from airtank.flow.components import Orifice
    from airtank.sim.closed import discharge_time

    o = Orifice(ORIFICE_D, CD)
    C, b = o.C, o.b
    args = (P0, P_END, PB, V, C, b, T0, 1.0)
    discharge_time(*args)
    n = 20000
    best = math.inf
    for _ in range(5):
        t = time.process_time()
        for _ in range(n):
            discharge_time(*args)
        best = min(best, (time.process_time() - t) / n)
    N = 1_000_000
    rng = np.random.default_rng(1)
    p0 = rng.uniform(5e5, 50e5, N)
    pe = PB + (p0 - PB) * rng.uniform(0.05, 0.9, N)
    pb = np.full(N, PB)
    Vs = rng.uniform(0.005, 5.0, N)
    Cs = rng.uniform(1e-9, 1e-7, N)
    bs = rng.uniform(0.2, 0.6, N)
    Ts = rng.uniform(250.0, 330.0, N)
    ns = rng.uniform(1.0, 1.4, N)
    discharge_time(p0[:1000], pe[:1000], pb[:1000], Vs[:1000], Cs[:1000], bs[:1000], Ts[:1000], ns[:1000])
    tb, out = best_time(lambda: discharge_time(p0, pe, pb, Vs, Cs, bs, Ts, ns), 3)
    assert np.all(np.isfinite(out))
    return {"single_us": best * 1e6, "batch_1e6_s": tb, "single_value_s": float(discharge_time(*args))}


def main(argv: list[str] | None = None) -> dict[str, Any]:
    argv = sys.argv[1:] if argv is None else argv
    out: dict[str, Any] = {"machine": f"{platform.processor() or platform.machine()}, "
                                      f"{platform.system()} {platform.release()}, Python {platform.python_version()}",
                           "case": {"V_m3": V, "D_m": D, "L_m": L, "wall_m": WALL, "p0_Pa": P0,
                                    "until_Pa": P_END, "back_Pa": PB, "orifice_d_m": ORIFICE_D, "cd": CD}}
    print(f"Engine benchmark: 50 L steel tank D = {D} m, L = {L:.4f} m, wall {WALL * 1e3:g} mm, "
          f"10 bar(a) -> {P_END / 1e5:g} bar(a) through a {ORIFICE_D * 1e3:g} mm orifice (Cd {CD}), real-gas air")
    print(f"machine: {out['machine']}")
    _engine("python")  # the reference path first (and for the rows of issue 2)
    run_airtank("heat-transfer")  # warm-up: CoolProp import and state set-up
    res = {}
    for thermal in ("heat-transfer", "adiabatic"):
        t_at, r = best_time(lambda thermal=thermal: run_airtank(thermal), 5)
        t_at6, _ = best_time(lambda thermal=thermal: run_airtank(thermal, rtol=1e-6), 5)
        t_run, raw = best_time(lambda thermal=thermal: run_engine_only(thermal), 5)
        assert raw.stopped and abs(raw.t[-1] - r.time_s) < 1e-6 * r.time_s
        res[thermal] = (t_at, r)
        out[thermal] = {"airtank_s": t_at, "airtank_rtol1e-6_s": t_at6, "engine_run_only_s": t_run,
                        "rhs_calls": raw.rhs_calls, "time_to_until_s": r.time_s}
        print(f"  airtank {thermal:13s}: {t_at * 1e3:8.1f} ms CPU (rtol 1e-10), {t_at6 * 1e3:8.1f} ms (rtol 1e-6), "
              f"integration alone {t_run * 1e3:.1f} ms ({raw.rhs_calls} rhs calls); "
              f"1.5 bar(a) at t = {r.time_s:.3f} s, T_min {r.T[0].min():.2f} K")
        fe = fitted_eos(thermal, r, t_at)
        out[thermal]["fitted_eos"] = fe
        print(f"      on the fitted EOS ({fe['backend']}): {fe['airtank_s'] * 1e3:8.1f} ms = "
              f"{fe['ratio_coolprop_over_fitted']:.2f}x the CoolProp run's speed; time to 1.5 bar(a) "
              f"{fe['time_rel_diff']:+.1e} rel., max |dp|/p {fe['p_max_rel_diff']:.1e}, max |dT| {fe['T_max_diff_K']:.1e} K")
    comp = bench_compiled(res)
    out["compiled"] = comp
    try:
        import hyddown  # noqa: F401
    except ImportError:
        print("HydDown not installed: skipping the peer comparison")
        out["hyddown"] = None
    else:
        import airtank.sim.physics as physics

        hd_ht: Any = None
        # the heat-transfer model computes h_i through the kernel's physics.h_inner_jets
        orig = physics.h_inner_jets
        physics.h_inner_jets = geankoplis_h_inner_jets  # type: ignore[assignment]
        try:
            r_gk = run_airtank("heat-transfer")
        finally:
            physics.h_inner_jets = orig  # type: ignore[assignment]
        # a patch the kernel no longer reads would silently repeat the heat-transfer row
        assert abs(r_gk.time_s - res["heat-transfer"][1].time_s) > 1e-4 * r_gk.time_s, "patch not applied"
        res["heat-transfer, HydDown's correlation"] = (math.nan, r_gk)
        for thermal, h_inner in (("heat-transfer", "calc"), ("adiabatic", 0.0),
                                 ("heat-transfer, HydDown's correlation", "calc")):
            t_at, r = res[thermal]
            if math.isnan(t_at):  # same HydDown run as the heat-transfer row
                hd = hd_ht
                cmp_ = compare(r, hd)
                out[thermal] = cmp_
                print(f"  airtank with HydDown's free-convection law (diagnostic): max |dp|/p = "
                      f"{100 * cmp_['p_max_rel_diff']:.2f} %, max |dT| gas = {cmp_['T_max_diff_K']:.2f} K, "
                      f"wall = {cmp_['Tw_max_diff_K']:.2f} K; T_min {cmp_['T_min_airtank_K']:.2f} K vs "
                      f"{cmp_['T_min_hyddown_K']:.2f} K")
                continue
            end = math.ceil(r.time_s / HD_STEP) * HD_STEP + HD_STEP
            t_hd, hd = best_time(lambda end=end, h_inner=h_inner: run_hyddown(end, h_inner), 2)
            if thermal == "heat-transfer":
                hd_ht = hd
            cmp_ = compare(r, hd)
            if thermal != "heat-transfer":
                del cmp_["Tw_max_diff_K"]  # airtank has no wall state without heat transfer
            wall = f", wall = {cmp_['Tw_max_diff_K']:.2f} K" if "Tw_max_diff_K" in cmp_ else ""
            out[thermal].update({"hyddown_s": t_hd, "speed_ratio": t_hd / t_at, **cmp_})
            print(f"  HydDown {thermal:13s}: {t_hd * 1e3:8.1f} ms CPU at its {HD_STEP} s step "
                  f"-> airtank is {t_hd / t_at:.0f}x faster (integration alone: "
                  f"{t_hd / out[thermal]['engine_run_only_s']:.0f}x)")
            if comp is not None:
                c = comp[thermal]
                c.update({"speed_ratio": t_hd / c["airtank_s"], "engine_only_ratio": t_hd / c["engine_run_only_s"]})
                print(f"      compiled kernel (numba, fitted EOS): airtank.discharge {t_hd / c['airtank_s']:.0f}x "
                      f"faster than HydDown, the integration alone {t_hd / c['engine_run_only_s']:.0f}x")
            print(f"      traces: max |dp|/p = {100 * cmp_['p_max_rel_diff']:.2f} %, max |dT| gas = "
                  f"{cmp_['T_max_diff_K']:.2f} K{wall}; T_min airtank "
                  f"{cmp_['T_min_airtank_K']:.2f} K vs HydDown {cmp_['T_min_hyddown_K']:.2f} K; "
                  f"t(1.5 bar) {cmp_['t_end_airtank_s']:.2f} s vs {cmp_['t_end_hyddown_s']:.2f} s")
    cf = bench_closed_form()
    out["closed_form"] = cf
    print(f"  closed form discharge_time (isothermal, same tank and orifice as ISO 6358): "
          f"{cf['single_us']:.1f} us per call ({cf['single_value_s']:.3f} s); "
          f"batch of 10^6 random cases: {cf['batch_1e6_s']:.3f} s")
    if "--json" in argv:
        print(json.dumps(out, indent=1, default=str))
    return out


if __name__ == "__main__":
    main()
