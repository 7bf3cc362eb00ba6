"""Cold start of the CLI (issue 13 item 2): whole processes, CPU seconds, best of N.

    python benchmarks/bench_cold.py [-n RUNS] [--json]

Each command runs as a fresh interpreter process (``python -m airtank ...``, as the
``airtank`` console script does); its CPU time is the user + system time of the finished
child as the operating system accounts it (``resource.getrusage(RUSAGE_CHILDREN)``).  The
best of N runs is quoted (the machine is shared: the minimum is the run least disturbed),
with the median beside it.  The baseline ``python -c "import numpy, scipy.integrate"`` and
the bare interpreter ``python -c pass`` run in the same run, interleaved with the commands,
so that the ratios hold when the machine's speed drifts.

Targets (issue 13 item 2): the README's first discharge ``--json`` <= 0.6 s of CPU and
<= 2x the baseline; ``airtank --help`` and every command's ``--help`` <= 0.25 s.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PY = sys.executable

DISCHARGE = ["discharge", "--p0", "10 bar(g)", "--until", "2 bar(g)", "--outlet",
             "C=1.2 dm3/(s*bar), b=0.45", "--volume", "50 L", "--json"]


def _env() -> dict[str, str]:
    env = dict(os.environ)
    src = str(ROOT / "src")
    env["PYTHONPATH"] = src + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    env.pop("PYTHONPROFILEIMPORTTIME", None)
    return env


def cpu_of(cmd: list[str], env: dict[str, str]) -> float:
    """CPU seconds (user + system) of one finished child process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    r = subprocess.run(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, check=False)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed (exit {r.returncode}): {r.stderr.decode()[-500:]}")
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def command_names(env: dict[str, str]) -> list[str]:
    """Every command and sub-command of the CLI (``size general``), from the typer app itself
    (new commands are included)."""
    code = ("import typer; from airtank.cli.main import build_app\n"
            "def walk(c, path):\n"
            "    subs = getattr(c, 'commands', None) or {}\n"
            "    if path: print(' '.join(path))\n"
            "    for n in sorted(subs): walk(subs[n], [*path, n])\n"
            "walk(typer.main.get_group(build_app()), [])\n")
    out = subprocess.run([PY, "-c", code], env=env, capture_output=True, text=True, check=True).stdout
    return [c for c in out.splitlines() if c.strip()]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-n", type=int, default=7, help="runs of each command (best of N quoted)")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    ap.add_argument("--no-subcommands", action="store_true", help="skip the --help of every command")
    a = ap.parse_args(argv)
    env = _env()
    cmds: dict[str, list[str]] = {
        "python -c pass": [PY, "-c", "pass"],
        "import numpy, scipy.integrate (baseline)": [PY, "-c", "import numpy, scipy.integrate"],
        "airtank --help": [PY, "-m", "airtank", "--help"],
        "airtank discharge ... --json": [PY, "-m", "airtank", *DISCHARGE],
    }
    if not a.no_subcommands:
        for c in command_names(env):
            cmds[f"airtank {c} --help"] = [PY, "-m", "airtank", *c.split(), "--help"]
    for cmd in cmds.values():  # warm-up: the file cache and the .pyc files
        cpu_of(cmd, env)
    runs: dict[str, list[float]] = {k: [] for k in cmds}
    for _ in range(a.n):  # interleaved: every command once per round
        for k, cmd in cmds.items():
            runs[k].append(cpu_of(cmd, env))
    best = {k: min(v) for k, v in runs.items()}
    base = best["import numpy, scipy.integrate (baseline)"]
    dis = best["airtank discharge ... --json"]
    helps = {k: v for k, v in best.items() if k.endswith("--help")}
    worst_help = max(helps, key=lambda k: helps[k])
    checks = {
        "discharge_le_0.6_s": dis <= 0.6,
        "discharge_le_2x_baseline": dis <= 2.0 * base,
        "every_help_le_0.25_s": helps[worst_help] <= 0.25,
    }
    if a.json:
        print(json.dumps({"python": sys.version.split()[0], "runs": a.n,
                          "cpu_s": {k: {"best": min(v), "median": statistics.median(v)}
                                    for k, v in runs.items()},
                          "discharge_over_baseline": dis / base, "checks": checks}))
        return 0
    print(f"cold start, CPU s of whole processes (user + sys), best and median of {a.n}; "
          f"python {sys.version.split()[0]}")
    w = max(len(k) for k in cmds)
    for k, v in runs.items():
        print(f"  {k:<{w}}  best {min(v):6.3f}  median {statistics.median(v):6.3f}")
    print(f"discharge / baseline = {dis / base:.2f} (target <= 2); discharge {dis:.3f} s (target <= 0.6); "
          f"slowest --help: {worst_help} {helps[worst_help]:.3f} s (target <= 0.25)")
    print("targets: " + ", ".join(f"{k} {'met' if v else 'NOT met'}" for k, v in checks.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
