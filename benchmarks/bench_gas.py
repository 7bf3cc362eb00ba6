"""The fast real-gas backend (issue 13, item 1) against CoolProp's ``AbstractState("HEOS")``
in the same run: µs per call of what the engine calls, the cost of getting a backend in a
fresh process (import + construction), and the largest errors against CoolProp.

    .venv/bin/python benchmarks/bench_gas.py               # ~1 min (43 s at load 2 on 2 cores)
    .venv/bin/python benchmarks/bench_gas.py --json
    .venv/bin/python benchmarks/bench_gas.py --quick       # fewer repeats, no accuracy grid

Per-call times are CPU time of this process (``time.process_time``, the machine is
shared), best of several repeats of 20 000 calls at an 11 bar(a) state of air; the ratio
is CoolProp's time over the fitted backend's (> 1: the fitted one is faster).  Start-up is
the CPU time of whole child processes (best of several), minus a bare ``python -c pass``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
import timeit
from typing import Any

STATE = (11.0, 293.15)  # ρ [kg/m³], T [K]: air at ≈ 9.3 bar(a)
P, T = 11e5, 293.15


def per_call(fn: Any, number: int, repeat: int) -> float:
    """Best CPU µs per call of ``fn()``."""
    t = timeit.Timer(fn, timer=time.process_time).repeat(number=number, repeat=repeat)
    return min(t) / number * 1e6


def calls(g: Any) -> dict[str, Any]:
    rho, TT = STATE
    u = g.props_cp(rho, TT)[1]
    return {
        "props_cp(rho, T)": lambda: g.props_cp(rho, TT),
        "pressure(rho, T)": lambda: g.pressure(rho, TT),
        "rho(p, T)": lambda: g.rho(P, T),
        "T_from_rho_p(rho, p)": lambda: g.T_from_rho_p(rho, P),
        "T_from_rho_u(rho, u)": lambda: g.T_from_rho_u(rho, u),
        "h_pT(p, T)": lambda: g.h_pT(P, T),
        "kappa(p, T)": lambda: g.kappa(P, T),
        "sound_speed(p, T)": lambda: g.sound_speed(P, T),
    }


def child_cpu(code: str, best_of: int) -> float:
    """Best CPU seconds (user + sys) of ``python -c code`` in a fresh process."""
    env = dict(os.environ)
    best = float("inf")
    for _ in range(best_of):
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        subprocess.run([sys.executable, "-c", code], check=True, env=env, stdout=subprocess.DEVNULL)
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        best = min(best, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime))
    return best


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--json", action="store_true", help="print one JSON document")
    ap.add_argument("--quick", action="store_true", help="fewer repeats, no accuracy grid")
    a = ap.parse_args(argv)
    number, repeat, best_of = (5000, 3, 2) if a.quick else (20000, 7, 5)

    import CoolProp

    from airtank.gas.fast import RANGES, FastGas
    from airtank.gas.real import RealGas

    out: dict[str, Any] = {"python": sys.version.split()[0], "coolprop": CoolProp.__version__,
                           "state": {"rho_kg_m3": STATE[0], "T_K": STATE[1], "p_Pa": P},
                           "per_call_us": {}, "startup_cpu_s": {}, "accuracy": {}}
    ref = RealGas("air", "HEOS")
    ref_calls = calls(ref)
    t_ref = {k: per_call(f, number, repeat) for k, f in ref_calls.items()}
    out["per_call_us"]["CoolProp HEOS"] = t_ref
    for r in RANGES:
        g = FastGas("air", r)
        out["per_call_us"][f"fitted {r}"] = {k: per_call(f, number, repeat) for k, f in calls(g).items()}
        out.setdefault("backends", {})[f"fitted {r}"] = g.backend

    base = child_cpu("pass", best_of)
    start = {
        "python -c pass": base,
        "CoolProp HEOS backend": child_cpu("from airtank.gas.real import RealGas; RealGas('air')", best_of),
        "fitted EOS backend": child_cpu("from airtank.gas.fast import FastGas; FastGas('air')", best_of),
        "import airtank.gas": child_cpu("import airtank.gas", best_of),
    }
    out["startup_cpu_s"] = start

    if not a.quick:
        from airtank.gas import _fit

        for f in ("air", "nitrogen"):
            for r in RANGES:
                res = _fit.compare(f, FastGas(f, r), _fit.grid(_fit.SETS[r], 81, 81))
                out["accuracy"][f"{f} {r}"] = res["max_rel_error"]

    if a.json:
        print(json.dumps(out, indent=1))
        return 0
    print(f"Python {out['python']}, CoolProp {out['coolprop']}; air at ρ = {STATE[0]} kg/m³, T = {STATE[1]} K "
          f"(p = {P / 1e5:g} bar(a) for the (p, T) calls); CPU µs per call, best of {repeat} × {number}")
    names = list(out["per_call_us"])
    for k, v in out["backends"].items():
        print(f"  {k}: {v}")
    print(f"{'call':24s}" + "".join(f"{n:>15s}" for n in names) + "   CoolProp/" + ", ".join(names[1:]))
    for k in ref_calls:
        row = [out["per_call_us"][n][k] for n in names]
        ratios = "  ".join(f"{row[0] / x:5.2f}" for x in row[1:])
        print(f"{k:24s}" + "".join(f"{x:15.2f}" for x in row) + f"   {ratios}")
    print(f"\nstart-up, CPU s of a fresh process (best of {best_of}), minus `python -c pass` ({base:.3f} s):")
    for k, v in start.items():
        if k != "python -c pass":
            print(f"  {k:28s} {v - base:7.3f} s")
    print(f"  ratio CoolProp / fitted: {(start['CoolProp HEOS backend'] - base) / max(start['fitted EOS backend'] - base, 1e-9):.0f}×")
    if out["accuracy"]:
        print("\nlargest relative error against CoolProp HEOS on the 81 × 81 verification grid of each range "
              "((∂u/∂ρ)_T relative to RT/ρ):")
        for k, v in out["accuracy"].items():
            print(f"  {k:15s} " + ", ".join(f"{q} {e:.1e}" for q, e in v.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
