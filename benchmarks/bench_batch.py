"""Throughput of the batched engine (issue 8): ``airtank.sim.batch.batch_discharge`` on
N heat-transfer discharges against ``airtank.discharge`` called in a loop on a sample of
the same cases, measured in the same run (target: ≥ 20× the loop's cases per second), and
the same batch on the compiled kernel (``engine="compiled"``, issue 13: ≥ 10 000
heat-transfer discharges per second on one core) when Numba is installed.

    .venv/bin/python benchmarks/bench_batch.py              # N = 1000 and 10000, ~1 min
    .venv/bin/python benchmarks/bench_batch.py --n 2000 --sample 20 --json
    .venv/bin/python benchmarks/bench_batch.py --n 1000 --charge --sweep 12   # + charges, a 1728-case sweep

CPU seconds of this process (``time.process_time``; the machine is shared), wall seconds
are printed too.  Cases: the review's ranges for the ideal gas — tank 5 L–5 m³ (default
vessel), p0 2–40 bar(a), orifice 3–100 mm (C_d 0.6–0.9) to 1 atm, until between, T0 and
ambient 263–313 K.  The loop's results are compared with the batch's (time to target
and final state, relative).
"""

from __future__ import annotations

import argparse
import json
import time
from typing import Any

import numpy as np

import airtank
from airtank.sim.batch import batch_charge, batch_discharge


def cases(n: int, seed: int = 0) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    p0 = np.exp(rng.uniform(np.log(2e5), np.log(40e5), n))
    back = np.full(n, 101325.0)
    until = back + (p0 - back) * rng.uniform(0.05, 0.9, n)
    return {"p0": p0, "until": until, "back": back, "V": np.exp(rng.uniform(np.log(5e-3), np.log(5.0), n)),
            "d": np.exp(rng.uniform(np.log(3e-3), np.log(0.1), n)), "cd": rng.uniform(0.6, 0.9, n),
            "T0": rng.uniform(263.0, 313.0, n)}


def timed(fn: Any) -> tuple[Any, float, float]:
    c0, w0 = time.process_time(), time.perf_counter()
    out = fn()
    return out, time.process_time() - c0, time.perf_counter() - w0


def loop(c: dict[str, np.ndarray], idx: np.ndarray, scenario: str) -> list[Any]:
    out = []
    for i in idx.tolist():
        comp = f"d={float(c['d'][i])!r} m, cd={float(c['cd'][i])!r}"
        if scenario == "discharge":
            r = airtank.discharge(float(c["p0"][i]), float(c["until"][i]), float(c["back"][i]), comp, volume=float(c["V"][i]),
                                  thermal="heat-transfer", T0=float(c["T0"][i]), gas="ideal")
        else:
            r = airtank.charge(float(c["p0"][i]), float(c["until"][i]), float(c["supply"][i]), inlet=comp, volume=float(c["V"][i]),
                               thermal="heat-transfer", T0=float(c["T0"][i]), gas="ideal")
        out.append(r)
    return out


def run(n: int, sample: int, scenario: str = "discharge") -> dict[str, Any]:
    c = cases(n)
    if scenario == "charge":
        c["supply"], c["p0"] = c["p0"], np.full(n, 101325.0)
        c["until"] = c["p0"] + (c["supply"] - c["p0"]) * np.random.default_rng(1).uniform(0.05, 0.9, n)
    # warm-up outside the timing: imports of pandas and SciPy's tableau, and the dew-line
    # table (CoolProp, imported once per process when a state gets colder than 140 K — the
    # single-run engine pays the same import for the same cases)
    from airtank.sim.batch import _condensing

    batch_discharge(10e5, 5e5, 1e5, V=0.05, C=1e-8, b=0.5)
    _condensing("air", np.array([1e5]), np.array([100.0]))
    if scenario == "discharge":
        df, cpu_b, wall_b = timed(lambda: batch_discharge(c["p0"], c["until"], c["back"], V=c["V"], d=c["d"],
                                                          cd=c["cd"], T0=c["T0"], thermal="heat-transfer"))
    else:
        df, cpu_b, wall_b = timed(lambda: batch_charge(c["p0"], c["until"], c["supply"], V=c["V"], d=c["d"],
                                                       cd=c["cd"], T0=c["T0"], thermal="heat-transfer"))
    comp = compiled(c, scenario, df)
    idx = np.linspace(0, n - 1, sample).astype(int)
    loop(c, idx[:1], scenario)  # warm-up (imports)
    res, cpu_l, wall_l = timed(lambda: loop(c, idx, scenario))
    dt = max(abs(df["time_s"][i] / r.time_s - 1.0) for i, r in zip(idx, res, strict=True))
    dT = max(abs(df["T_end_K"][i] / r.final["T_K"] - 1.0) for i, r in zip(idx, res, strict=True))
    dTw = max(abs(df["Tw_end_K"][i] / r.final["Tw_K"] - 1.0) for i, r in zip(idx, res, strict=True))
    per_b, per_l = cpu_b / n, cpu_l / sample
    return {"scenario": scenario, "n": n, "batch_cpu_s": cpu_b, "batch_wall_s": wall_b,
            "batch_cases_per_s": n / cpu_b, "loop_sample": sample, "loop_cpu_s": cpu_l, "loop_wall_s": wall_l,
            "loop_cases_per_s": sample / cpu_l, "ratio": per_l / per_b, "max_rel_dt": dt, "max_rel_dT": dT,
            "max_rel_dTw": dTw, "all_reached": bool(df["reached"].all()), "steps_median": float(df["steps"].median()),
            "steps_max": int(df["steps"].max()), **comp}


def compiled(c: dict[str, np.ndarray], scenario: str, ref: Any) -> dict[str, Any]:
    """The same batch on the compiled kernel (``engine="compiled"``, issue 13), timed after a
    warm-up (Numba's import and its cached code), and compared with the NumPy batch ``ref``."""
    try:
        import numba  # noqa: F401
    except ImportError:
        return {}
    fn, other = (batch_discharge, "back") if scenario == "discharge" else (batch_charge, "supply")
    kw = dict(V=c["V"], d=c["d"], cd=c["cd"], T0=c["T0"], thermal="heat-transfer", engine="compiled")
    t0 = time.process_time()
    fn(c["p0"][:8], c["until"][:8], c[other][:8], **{k: (v[:8] if isinstance(v, np.ndarray) else v)
                                                      for k, v in kw.items()})
    first = time.process_time() - t0
    df, cpu, wall = timed(lambda: fn(c["p0"], c["until"], c[other], **kw))
    diff = {col: float(np.nanmax(np.abs(df[col].to_numpy(float) / ref[col].to_numpy(float) - 1.0)))
            for col in ("time_s", "T_end_K", "Tw_end_K", "T_min_K")}
    return {"compiled_first_call_s": first, "compiled_cpu_s": cpu, "compiled_wall_s": wall,
            "compiled_cases_per_s": c["p0"].size / cpu, "compiled_max_rel_diff_vs_numpy": diff}


def sweep_run(n_side: int, sample: int) -> dict[str, Any]:
    """``airtank.sweep.evaluate`` of a heat-transfer grid (V × d × p0, n_side³ cases) through
    the batched engine against the sweep's single-run path (``engine_only``) on a sample."""
    from airtank.sweep import evaluate, sweep_case

    case = {"scenario": "discharge", "p0": "10 bar(a)", "until": "1.5 bar(a)", "back": "1 bar(a)",
            "outlet": "d=5 mm, cd=0.8", "volume": "50 L", "gas": "ideal", "thermal": "heat-transfer"}
    sw = sweep_case(case, vary=[f"volume=5..5000 L:{n_side}:log", f"outlet.d=3..100 mm:{n_side}:log",
                                f"p0=2..40 bar(a):{n_side}:log"])
    evaluate(sw, 0, 16)  # warm-up
    cols, cpu_b, wall_b = timed(lambda: evaluate(sw))
    step = max(1, sw.n_cases // sample)
    picks = list(range(0, sw.n_cases, step))[:sample]
    ref, cpu_l, wall_l = timed(lambda: [evaluate(sw, i, i + 1, engine_only=True) for i in picks])
    dt = max(abs(cols["time_s"][i] / r["time_s"][0] - 1.0) for i, r in zip(picks, ref, strict=True))
    per_b, per_l = cpu_b / sw.n_cases, cpu_l / len(picks)
    return {"scenario": "sweep evaluate", "n": sw.n_cases, "batch_cpu_s": cpu_b, "batch_wall_s": wall_b,
            "batch_cases_per_s": sw.n_cases / cpu_b, "loop_sample": len(picks), "loop_cpu_s": cpu_l,
            "loop_wall_s": wall_l, "loop_cases_per_s": len(picks) / cpu_l, "ratio": per_l / per_b,
            "max_rel_dt": dt, "max_rel_dT": float("nan"), "max_rel_dTw": float("nan"), "all_reached": True,
            "steps_median": float("nan"), "steps_max": 0}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, nargs="*", default=[1000, 10000])
    ap.add_argument("--sample", type=int, default=20)
    ap.add_argument("--charge", action="store_true", help="also time heat-transfer charges")
    ap.add_argument("--sweep", type=int, default=0, help="also time an airtank.sweep grid of SWEEP^3 cases")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    rows = [run(n, a.sample) for n in a.n]
    if a.charge:
        rows += [run(n, a.sample, "charge") for n in a.n]
    if a.sweep:
        rows.append(sweep_run(a.sweep, a.sample))
    if a.json:
        print(json.dumps(rows, indent=1))
        return
    for r in rows:
        print(f"{r['scenario']:9s} N={r['n']:6d}: batch {r['batch_cpu_s']:.2f} s CPU ({r['batch_wall_s']:.2f} s wall) "
              f"= {r['batch_cases_per_s']:.0f} cases/s | loop of {r['loop_sample']}: {r['loop_cpu_s']:.2f} s CPU "
              f"= {r['loop_cases_per_s']:.1f} cases/s | ratio x{r['ratio']:.1f} | max rel diff time "
              f"{r['max_rel_dt']:.1e}, T {r['max_rel_dT']:.1e}, Tw {r['max_rel_dTw']:.1e} | steps median "
              f"{r['steps_median']:.0f}, max {r['steps_max']}")
        if "compiled_cpu_s" in r:
            d = r["compiled_max_rel_diff_vs_numpy"]
            print(f"          compiled kernel: {r['compiled_cpu_s']:.3f} s CPU = {r['compiled_cases_per_s']:.0f} cases/s "
                  f"(x{r['batch_cpu_s'] / r['compiled_cpu_s']:.1f} the NumPy batch, x"
                  f"{r['compiled_cases_per_s'] / r['loop_cases_per_s']:.0f} the loop); vs NumPy: time "
                  f"{d['time_s']:.1e}, T_end {d['T_end_K']:.1e}, Tw_end {d['Tw_end_K']:.1e}, T_min {d['T_min_K']:.1e} "
                  f"(first call, Numba import + cache load: {r['compiled_first_call_s']:.2f} s)")


if __name__ == "__main__":
    main()
