"""Load on the local web app (issue 15): ``airtank serve`` on loopback (uvicorn in this
process, the runs in its worker processes), N requests from C concurrent clients, a mix of
the endpoint classes with real runs; p50/p95 latency per class and the error count.

    .venv/bin/python benchmarks/bench_web_load.py                  # 1000 requests, concurrency 8, ~1 min
    .venv/bin/python benchmarks/bench_web_load.py --requests 2000 --workers 2 --json

Classes (share of the requests): ``page`` GET of an HTML page (10 %), ``cheap`` GET
/api/version and /api/calc (20 %), ``validate`` POST /api/validate (25 %), ``calc`` a
calculator (20 %), ``check`` POST /api/case/check of a brake case (5 %), ``run`` POST
/api/run of a 50 L isothermal discharge, in a worker (15 %), ``download`` GET of a kept
run's results.json / series.csv (5 %).  An error is any answer but 200 (a 429/503 from a
full queue counts as one), or a failed connection.  Wall-clock seconds (the machine is
shared); the request order is fixed by a seed.
"""

from __future__ import annotations

import argparse
import json
import random
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import httpx

from airtank.web._testing import serve

ROOT = Path(__file__).resolve().parents[1]
CASE = {"kind": "discharge", "model": {"gas": "ideal", "thermal": "isothermal"},
        "tank": {"volume": "50 L", "p0": "10 bar(a)"},
        "discharge": {"outlet": "C=1 dm3/(s*bar), b=0.5", "back": "1 bar(a)", "until": "2 bar(a)"}}
MIX = (("page", 10), ("cheap", 20), ("validate", 25), ("calc", 20), ("check", 5), ("run", 15), ("download", 5))


def _request(h: httpx.Client, kind: str, rng: random.Random, runs: list[str], brake: str) -> httpx.Response:
    if kind == "page":
        return h.get(rng.choice(["/", "/calc", "/fit", "/case", "/workflow/system"]))
    if kind == "cheap":
        return h.get(rng.choice(["/api/version", "/api/calc"]))
    if kind == "validate":
        case = json.loads(json.dumps(CASE))
        case["tank"]["volume"] = f"{rng.randint(5, 500)} L"
        return h.post("/api/validate", json=case)
    if kind == "calc":
        return h.post("/api/calc/size/general", json={"options": {"demand": f"{rng.randint(50, 500)} scf",
                                                                  "dp": "1 bar"}})
    if kind == "check":
        return h.post("/api/case/check", json={"toml": brake, "name": "brake-truck.toml"})
    if kind == "run":
        case = json.loads(json.dumps(CASE))
        case["tank"]["volume"] = f"{rng.randint(5, 500)} L"
        r = h.post("/api/run", json=case)
        if r.status_code == 200:
            runs.append(r.json()["run_id"])
        return r
    rid = runs[-1] if runs else "none"
    return h.get(f"/api/runs/{rid}/" + rng.choice(["results.json", "series.csv"]))


def bench(n: int = 1000, concurrency: int = 8, workers: int = 2, seed: int = 0) -> dict[str, Any]:
    rng = random.Random(seed)
    kinds = [k for k, w in MIX for _ in range(w)]
    plan = [rng.choice(kinds) for _ in range(n)]
    brake = (ROOT / "examples" / "brake-truck.toml").read_text(encoding="utf-8")
    lat: dict[str, list[float]] = {k: [] for k, _ in MIX}
    errors: list[str] = []
    runs: list[str] = []
    lock = threading.Lock()
    with serve(workers=workers) as url:
        url.app.state.pool.prestart()
        with httpx.Client(base_url=url, timeout=120) as warm:  # the workers and the pages ready
            assert warm.post("/api/run", json=CASE).status_code == 200
            runs.append(warm.post("/api/run", json=CASE).json()["run_id"])
        local = threading.local()

        def one(i: int) -> None:
            if not hasattr(local, "h"):
                local.h = httpx.Client(base_url=url, timeout=120)
            r_rng = random.Random(seed * 1_000_003 + i)
            kind = plan[i]
            t0 = time.perf_counter()
            try:
                r = _request(local.h, kind, r_rng, runs, brake)
                ok, why = r.status_code == 200, f"{kind}: {r.status_code} {r.text[:120]}"
            except httpx.HTTPError as exc:
                ok, why = False, f"{kind}: {type(exc).__name__}"
            dt = time.perf_counter() - t0
            with lock:
                lat[kind].append(dt)
                if not ok:
                    errors.append(why)

        t0 = time.perf_counter()
        with ThreadPoolExecutor(concurrency) as ex:
            list(ex.map(one, range(n)))
        wall = time.perf_counter() - t0

    def pct(v: list[float], q: float) -> float:
        s = sorted(v)
        return s[min(len(s) - 1, int(q * len(s)))] if s else float("nan")

    return {"requests": n, "concurrency": concurrency, "workers": workers, "wall_s": wall,
            "throughput_per_s": n / wall, "errors": len(errors), "first_errors": errors[:5],
            "classes": {k: {"n": len(v), "p50_ms": 1e3 * pct(v, 0.50), "p95_ms": 1e3 * pct(v, 0.95),
                            "max_ms": 1e3 * max(v, default=float("nan"))} for k, v in lat.items()}}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--requests", type=int, default=1000)
    ap.add_argument("--concurrency", type=int, default=8)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    out = bench(a.requests, a.concurrency, a.workers, a.seed)
    if a.json:
        print(json.dumps(out, indent=2))
        return
    print(f"{out['requests']} requests, concurrency {out['concurrency']}, {out['workers']} workers: "
          f"{out['wall_s']:.1f} s, {out['throughput_per_s']:.0f} requests/s, {out['errors']} errors")
    print("| class | requests | p50 [ms] | p95 [ms] | max [ms] |\n|---|---:|---:|---:|---:|")
    for k, c in out["classes"].items():
        print(f"| {k} | {c['n']} | {c['p50_ms']:.1f} | {c['p95_ms']:.1f} | {c['max_ms']:.0f} |")
    for e in out["first_errors"]:
        print("error:", e)


if __name__ == "__main__":
    main()
