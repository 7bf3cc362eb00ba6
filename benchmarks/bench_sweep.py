"""Speed of sweeps (issue 8): closed-form batches and the sweep machinery against a
scalar loop measured in the same run, and the engine fan-out over processes.

    .venv/bin/python benchmarks/bench_sweep.py            # about a minute
    .venv/bin/python benchmarks/bench_sweep.py --quick    # smaller batches
    .venv/bin/python benchmarks/bench_sweep.py --json

Every figure is the best of ``--repeat`` runs, in CPU seconds of this process (the
machine is shared; wall seconds are printed too).  Baseline: the same closed form called
case by case in a Python loop (its pure-``math`` scalar path, a few µs per call).
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from airtank.sim import closed
from airtank.sweep import evaluate, run_sweep, sweep_case

T = 293.15


def best(fn: Callable[[], Any], repeat: int) -> tuple[float, float]:
    """(best CPU seconds, best wall seconds) of ``repeat`` runs after one warm-up."""
    fn()
    cpu, wall = [], []
    for _ in range(repeat):
        c0, w0 = time.process_time(), time.perf_counter()
        fn()
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - w0)
    return min(cpu), min(wall)


def random_cases(n: int, seed: int = 0) -> dict[str, np.ndarray]:
    """The review's design space: 5 L–5 m³, 2–500 bar(a), valves 0.3–30 dm³/(s·bar)."""
    rng = np.random.default_rng(seed)
    p0 = np.exp(rng.uniform(np.log(2e5), np.log(500e5), n))
    pb = np.full(n, 1e5)
    pe = pb + (p0 - pb) * rng.uniform(0.05, 0.9, n)
    return {"p0": p0, "pe": pe, "pb": pb, "V": np.exp(rng.uniform(np.log(5e-3), np.log(5.0), n)),
            "C": np.exp(rng.uniform(np.log(3e-9), np.log(3e-7), n)), "b": rng.uniform(0.1, 0.7, n),
            "T0": rng.uniform(260.0, 330.0, n), "n": rng.uniform(1.05, 1.4, n)}


MODELS = {
    "isothermal discharge": ("d", 1.0, "polytropic"),
    "adiabatic discharge (n = κ)": ("d", 1.4, "polytropic"),
    "polytropic discharge (n random)": ("d", None, "polytropic"),
    "adiabatic charge (energy balance)": ("c", 1.4, "adiabatic"),
}


def _call(kind: str, c: dict[str, Any], n: Any, model: str) -> Any:
    if kind == "d":
        return closed.discharge_time(c["p0"], c["pe"], c["pb"], c["V"], c["C"], c["b"], c["T0"], n)
    # charge from pb to pe < p0 (the supply)
    return closed.charge_time(c["pb"], c["pe"], c["p0"], c["V"], c["C"], c["b"], c["T0"], T, n, model=model)


def bench_closed(n_batch: int, n_loop: int, repeat: int) -> list[dict[str, Any]]:
    rows = []
    cases = random_cases(n_batch)
    small = {k: v[:n_loop] for k, v in cases.items()}
    scal = [{k: float(v[i]) for k, v in small.items()} for i in range(n_loop)]
    for name, (kind, nfix, model) in MODELS.items():
        nv = cases["n"] if nfix is None else nfix

        def loop(kind: str = kind, nfix: float | None = nfix, model: str = model) -> None:
            for c in scal:
                _call(kind, c, c["n"] if nfix is None else nfix, model)

        def batch(kind: str = kind, nv: Any = nv, model: str = model) -> None:
            _call(kind, cases, nv, model)

        lc, _ = best(loop, repeat)
        bc, bw = best(batch, repeat)
        # same numbers on both paths
        ref = np.array([_call(kind, c, c["n"] if nfix is None else nfix, model) for c in scal[:200]])
        got = _call(kind, cases, nv, model)[:200]
        rows.append({"model": name, "scalar_us": lc / n_loop * 1e6, "batch_n": n_batch, "batch_cpu_s": bc,
                     "batch_wall_s": bw, "batch_cases_per_s": n_batch / bc,
                     "ratio_vs_scalar_loop": (lc / n_loop) / (bc / n_batch),
                     "max_rel_diff": float(np.max(np.abs(got / ref - 1)))})
    return rows


GRID_CASE = {"scenario": "charge", "p0": "0 bar(g)", "until": "7 bar(g)", "supply": "8 bar(g)",
             "inlet": "C=1.2 dm3/(s*bar), b=0.45", "volume": "50 L", "thermal": "adiabatic", "gas": "ideal"}


def bench_sweeps(n_side: int, n_mc: int, repeat: int, tmp: str) -> dict[str, Any]:
    out: dict[str, Any] = {}
    # grid: tank volume x valve C x b (the selection chart), closed form
    sw = sweep_case(GRID_CASE, vary=[f"volume=5 L..5 m3:{n_side}:log", f"inlet.C=0.3..30 dm3/(s*bar):{n_side}:log",
                                     "inlet.b=0.3,0.45,0.6"])
    N = sw.n_cases
    ch = 1 << 17

    def grid() -> None:
        for s in range(0, N, ch):
            evaluate(sw, s, min(N, s + ch))

    gc, gw = best(grid, repeat)
    # baseline: the scalar closed form for each case in a loop (sampled, extrapolated)
    cols = evaluate(sw, 0, 3000)
    Vs, Cs, bs = cols["volume_m3"], cols["inlet_C_m3_s_Pa"], cols["inlet_b"]

    def grid_loop() -> None:
        for i in range(3000):
            closed.charge_time(101325.0, 801325.0, 901325.0, float(Vs[i]), float(Cs[i]), float(bs[i]), T, T, 1.4,
                               model="adiabatic")

    lc, _ = best(grid_loop, repeat)
    out["grid"] = {"cases": N, "cpu_s": gc, "wall_s": gw, "cases_per_s": N / gc,
                   "scalar_loop_cases_per_s": 3000 / lc, "ratio_vs_scalar_loop": (N / gc) / (3000 / lc)}
    # Monte-Carlo: every parameter drawn per case (no grid structure to exploit)
    mc = sweep_case({**GRID_CASE, "thermal": "polytropic", "n": 1.3}, sample=f"monte-carlo:{n_mc}",
                    dist=["volume=loguniform(5, 5000) L", "inlet.C=loguniform(0.3, 30) dm3/(s*bar)",
                          "inlet.b=uniform(0.2, 0.6)", "n=uniform(1.1, 1.4)", "p0=uniform(0, 2) bar(g)"])

    def mcrun() -> None:
        for s in range(0, n_mc, ch):
            evaluate(mc, s, min(n_mc, s + ch))

    mcc, mcw = best(mcrun, repeat)
    out["monte_carlo"] = {"cases": n_mc, "cpu_s": mcc, "wall_s": mcw, "cases_per_s": n_mc / mcc}
    # end to end: the grid written to Parquet (fresh output each time)
    k = [0]

    def full() -> None:
        k[0] += 1
        run_sweep(sw, os.path.join(tmp, f"grid{k[0]}.parquet"), progress=False)

    fc, fw = best(full, max(1, repeat - 1))
    out["grid_to_parquet"] = {"cases": N, "cpu_s": fc, "wall_s": fw, "cases_per_s": N / fc}
    return out


def bench_engine(repeat: int, tmp: str) -> dict[str, Any]:
    """Heat-transfer discharges (no closed form): loop of single runs vs the sweep fan-out."""
    case = {"scenario": "discharge", "p0": "10 bar(a)", "until": "2 bar(a)", "outlet": "d=3 mm, cd=0.84",
            "volume": "50 L", "thermal": "heat-transfer", "gas": "ideal"}
    sw = sweep_case(case, vary=["volume=20..200 L:4:log", "outlet.d=2..5 mm:2"])
    import airtank
    from airtank.sweep.batch import case_kwargs

    kws = [case_kwargs(sw, i) for i in range(sw.n_cases)]
    airtank.discharge(**kws[0])  # warm-up (imports, first-call set-up) outside the timings
    run_sweep(sw, os.path.join(tmp, "ht0.parquet"), chunk=1, progress=False, max_chunks=1)
    w0 = time.perf_counter()
    for kw in kws:
        airtank.discharge(**kw)
    loop_w = time.perf_counter() - w0
    w0 = time.perf_counter()
    run_sweep(sw, os.path.join(tmp, "ht1.parquet"), chunk=1, progress=False)
    one_w = time.perf_counter() - w0
    w0 = time.perf_counter()
    run_sweep(sw, os.path.join(tmp, "ht2.parquet"), chunk=1, workers=2, progress=False)
    two_w = time.perf_counter() - w0
    return {"cases": sw.n_cases, "loop_wall_s": loop_w, "sweep_1_wall_s": one_w, "sweep_2proc_wall_s": two_w,
            "ratio_1_vs_loop": loop_w / one_w, "ratio_2proc_vs_loop": loop_w / two_w}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    nb = 200_000 if a.quick else 1_000_000
    side = 300 if a.quick else 1000  # grid of side² × 3 cases (3·10⁶)
    with tempfile.TemporaryDirectory(prefix="airtank-bench-sweep-") as tmp:
        res = {"closed": bench_closed(nb, 5000, a.repeat), "sweeps": bench_sweeps(side, nb, a.repeat, tmp),
               "engine": bench_engine(1, tmp), "load_average": os.getloadavg()}
    if a.json:
        print(json.dumps(res))
        return
    print("closed forms: scalar path per call, batch of", nb, "(CPU s), ratio vs the scalar loop")
    for r in res["closed"]:
        print(f"  {r['model']:36s} scalar {r['scalar_us']:6.2f} µs   batch {r['batch_cpu_s']:6.3f} s "
              f"({r['batch_cases_per_s'] / 1e6:5.1f} M/s, wall {r['batch_wall_s']:.3f} s)   "
              f"×{r['ratio_vs_scalar_loop']:5.0f}   max |rel diff| {r['max_rel_diff']:.1e}")
    g, m, f = res["sweeps"]["grid"], res["sweeps"]["monte_carlo"], res["sweeps"]["grid_to_parquet"]
    print(f"sweep grid (V × C × b, adiabatic charge) {g['cases']:,} cases: {g['cpu_s']:.3f} s CPU, "
          f"{g['cases_per_s'] / 1e6:.1f} M cases/s, ×{g['ratio_vs_scalar_loop']:.0f} vs the scalar loop "
          f"({g['scalar_loop_cases_per_s']:,.0f}/s)")
    print(f"sweep Monte-Carlo (5 params drawn, polytropic) {m['cases']:,} cases: {m['cpu_s']:.3f} s CPU, "
          f"{m['cases_per_s'] / 1e6:.2f} M cases/s")
    print(f"grid written to Parquet (+ summary) {f['cases']:,} cases: {f['cpu_s']:.2f} s CPU, wall {f['wall_s']:.2f} s, "
          f"{f['cases_per_s'] / 1e6:.2f} M cases/s")
    e = res["engine"]
    print(f"heat-transfer engine, {e['cases']} cases: loop {e['loop_wall_s']:.2f} s, sweep in-process "
          f"×{e['ratio_1_vs_loop']:.2f}, 2 processes ×{e['ratio_2proc_vs_loop']:.2f} (wall)")
    print(f"load average {res['load_average']}")


if __name__ == "__main__":
    main()
