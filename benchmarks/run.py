"""Run every ``benchmarks/bench_*.py`` in turn, each in its own interpreter process.

    python benchmarks/run.py [-k NAME] [extra args passed to each benchmark, e.g. --json]

Uses the interpreter that runs this script (``.venv-bench/bin/python`` for the HydDown
peer comparison, ``.venv/bin/python`` without it).  Exit code: the number of benchmarks
that failed (a benchmark prints ratios; it fails only if it crashes).
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else list(argv)
    only = None
    if "-k" in args:
        i = args.index("-k")
        only = args[i + 1]
        del args[i:i + 2]
    here = Path(__file__).resolve().parent
    benches = sorted(p for p in here.glob("bench_*.py") if only is None or only in p.stem)
    if not benches:
        print(f"no benchmarks/bench_*.py{f' matching {only!r}' if only else ''}")
        return 1
    failed = 0
    for p in benches:
        print(f"=== {p.name} ({sys.executable})", flush=True)
        t = time.perf_counter()
        rc = subprocess.call([sys.executable, str(p), *args], cwd=here.parent)
        print(f"=== {p.name}: {'ok' if rc == 0 else f'FAILED (exit {rc})'} in {time.perf_counter() - t:.1f} s\n",
              flush=True)
        failed += rc != 0
    return failed


if __name__ == "__main__":
    raise SystemExit(main())
