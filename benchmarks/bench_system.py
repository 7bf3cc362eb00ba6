"""Speed of the system simulation (issues 6, 13): event-to-event analytic vs its baselines.

1. One load/unload screw compressor (7.5 m³/min FAD, 45/12 kW, 6.5-7.5 bar(g), run-on
   timer 10 min, blow-down 40 s), one isothermal receiver, leaks of about 10 %, and a
   demand given every second for a year (31.5 million values: a two-shift weekly profile
   plus noise).  The event-analytic engine runs the whole year (the CPU time counted
   includes generating the demand); the plain fixed-step reference
   (:func:`airtank.system.simulate_fixed_step`, Heun, controls checked every step) runs the
   first ``--ref-days`` days at the same 1 s resolution (and a finer step for accuracy),
   and the ratio is taken per simulated time in the same run.
2. ``examples/system-plant.toml`` (two machines in cascade, a weekly schedule): the year
   with cycle and period skipping against the same engine event by event
   (``skip_cycles=False``, the engine before issue 13) in the same run, and the whole
   command ``airtank system examples/system-plant.toml --duration "365 d" --json``
   (with its 4-volume study) as a process, CPU time best of ``--repeat``.

    .venv/bin/python benchmarks/bench_system.py            # a year (about a minute in all)
    .venv/bin/python benchmarks/bench_system.py --days 7   # quick
    .venv/bin/python benchmarks/bench_system.py --eq1      # review eq. (1) comparison table
    .venv/bin/python benchmarks/bench_system.py --pi --days 1   # PI VSD trim (issue 17)
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from airtank.constants import R_AIR
from airtank.system import Compressor, Plant, SeriesDemand, simulate_fixed_step
from airtank.system.engine import run

T = 293.15
P_ATM = 101325.0
RHO = P_ATM / (R_AIR * T)


def demand_series(days: int, seed: int = 1) -> SeriesDemand:
    """Mon-Fri 6-22 h 4.5 m³/min FAD, else 1 m³/min, +-25 % (1 sigma) noise every second."""
    n = days * 86400
    hour = np.arange(168)
    week = np.where((hour < 120) & (hour % 24 >= 6) & (hour % 24 < 22), 4.5, 1.0)  # m³/min FAD
    shift = np.resize(np.repeat(week, 3600), n)
    q = np.random.default_rng(seed).standard_normal(n)
    q *= 0.25
    q += 1.0
    q *= shift
    np.abs(q, out=q)
    q /= 60.0
    q *= RHO
    return SeriesDemand.regular(1.0, q, repeat=True)


def plant(demand: SeriesDemand, V: float) -> Plant:
    c = Compressor("screw", fad=7.5 / 60 * RHO, power_loaded=45e3, power_unloaded=12e3,
                   load_pressure=6.5e5 + P_ATM, unload_pressure=7.5e5 + P_ATM,
                   run_on_time=600.0, blowdown_time=40.0)
    leak = 0.3 / 60 * RHO / (7e5 + P_ATM)  # 0.3 m³/min FAD at 7 bar(g)
    return Plant(V, T, [c], demand, leak_coefficient=leak, p0=7.5e5 + P_ATM,
                 p_atm=P_ATM, min_pressure=6.3e5 + P_ATM)


def timed(fn: Callable[[], Any]) -> tuple[Any, float, float]:
    """Run fn; return (result, CPU seconds of this process, wall seconds).

    The machine is shared: CPU time is the robust figure, wall time is printed too."""
    c0, w0 = time.process_time(), time.perf_counter()
    out = fn()
    return out, time.process_time() - c0, time.perf_counter() - w0


def eq1_table() -> None:
    """Simulated load/unload cycle rate against the review's eq. (1), as a markdown table."""
    from airtank.system import ConstantDemand, cycle_frequency_eq1

    q_c = 7.5 / 60  # m³/s FAD
    dp = 1e5
    lo, hi = 6.5e5 + P_ATM, 7.5e5 + P_ATM
    rng = np.random.default_rng(5)

    def comp(**kw: Any) -> Compressor:
        return Compressor("c", fad=q_c * RHO, power_loaded=45e3, power_unloaded=12e3,
                          load_pressure=lo, unload_pressure=hi, **kw)

    print("| V [m³] | σ | eq. (1) [1/h] | ideal | 10 % leak | noisy 1 s demand | min load 60 s | receiver 40 °C |")
    print("|---|---|---|---|---|---|---|---|")
    for V in (0.5, 2.0, 8.0):
        for sig in (0.1, 0.3, 0.5, 0.7, 0.9):
            f1 = cycle_frequency_eq1(V, q_c, sig, dp, P_ATM) * 3600
            qr = sig * q_c * RHO
            dur = max(40 / f1, 2.0) * 3600

            def rate(pl: Plant, dur: float = dur) -> float:
                r = run(pl, dur, dur / 10)
                lt = np.asarray(r.machines[0].load_times)
                return 3600.0 / float(np.mean(np.diff(lt[1:]))) if lt.size > 3 else 0.0

            ideal = rate(Plant(V, T, [comp()], ConstantDemand(qr), p0=hi))
            # leak: 10 % of the demand at mid band, demand reduced so the total stays sigma q_c
            p_mid = 0.5 * (lo + hi)
            kL = 0.1 * qr / p_mid
            leak = rate(Plant(V, T, [comp()], ConstantDemand(0.9 * qr), leak_coefficient=kL, p0=hi))
            n = int(dur) + 1
            noisy = SeriesDemand(np.arange(n, dtype=float), np.abs(qr * (1 + 0.5 * rng.standard_normal(n))))
            r_noisy = run(Plant(V, T, [comp()], noisy, p0=hi), float(n - 1), 600.0)
            noisy_rate = r_noisy.machines[0].loads / (n - 1) * 3600
            minload = rate(Plant(V, T, [comp(min_load_time=60.0)], ConstantDemand(qr), p0=hi))
            warm = rate(Plant(V, 313.15, [comp()], ConstantDemand(qr), p0=hi))
            cells = [f"{x / f1:.3f}" for x in (ideal, leak, noisy_rate, minload, warm)]
            print(f"| {V:g} | {sig:g} | {f1:.2f} | " + " | ".join(cells) + " |")
    print("(columns after eq. (1): simulated rate / eq. (1) rate)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--days", type=int, default=365)
    ap.add_argument("--ref-days", type=float, default=1.0)
    ap.add_argument("--volume", type=float, default=3.0, help="receiver volume [m³]")
    ap.add_argument("--eq1", action="store_true", help="print the eq. (1) comparison table and exit")
    ap.add_argument("--pi", action="store_true", help="the PI-VSD plant (issue 17) on the 1 s demand and exit")
    ap.add_argument("--repeat", type=int, default=3, help="runs of the CLI process (best CPU time)")
    a = ap.parse_args()
    if a.eq1:
        eq1_table()
        return
    if a.pi:
        pi_plant(a.days, a.ref_days, a.volume)
        return

    dur = a.days * 86400.0
    c0 = time.process_time()
    dem, t_gen, _ = timed(lambda: demand_series(a.days))
    pl = plant(dem, a.volume)
    raw, t_ev, w_ev = timed(lambda: run(pl, dur, max(1.0, dur / 1e5)))
    t_total = time.process_time() - c0
    m = raw.machines[0]
    print(f"demand series: {dem.times.size:,} steps of 1 s ({t_gen:.2f} s CPU to generate)")
    print(f"event-analytic, {a.days} d: {t_ev:.2f} s CPU ({w_ev:.2f} s wall), {raw.n_events:,} events "
          f"({t_ev / raw.n_events * 1e6:.1f} us each), {m.loads / (dur / 3600):.1f} cycles/h, "
          f"{m.E_J / 3.6e6:,.0f} kWh; with the demand generation {t_total:.2f} s CPU")

    ref_dur = a.ref_days * 86400.0
    raw_s, t_ev_s, _ = timed(lambda: run(pl, ref_dur, 60.0))
    ref, t_ref, _ = timed(lambda: simulate_fixed_step(pl, ref_dur, 1.0))
    e_ev = sum(x.E_J for x in raw_s.machines) / 3.6e6
    print(f"same {a.ref_days:g} d (CPU): event-analytic {t_ev_s:.3f} s, fixed-step dt = 1 s {t_ref:.2f} s "
          f"-> ratio fixed-step / event-analytic = {t_ref / t_ev_s:.1f}")
    per_s_ref = t_ref / ref_dur
    print(f"fixed-step for the {a.days} d extrapolated: {per_s_ref * dur:.0f} s "
          f"-> ratio {per_s_ref * dur / t_ev:.1f} (year run vs extrapolated reference)")
    print(f"accuracy over {a.ref_days:g} d: energy {e_ev:.3f} kWh (event) vs {ref['energy_kWh']:.3f} kWh "
          f"(dt = 1 s, rel. diff {ref['energy_kWh'] / e_ev - 1:+.1e}); loads {raw_s.machines[0].loads} vs "
          f"{ref['loads'][0]}")
    short = min(ref_dur, 3600.0)
    raw_h = run(pl, short, 60.0)
    ref_f, t_f, _ = timed(lambda: simulate_fixed_step(pl, short, 0.01))
    e_h = sum(x.E_J for x in raw_h.machines) / 3.6e6
    print(f"fine reference dt = 0.01 s over {short / 3600:g} h ({t_f:.1f} s CPU): energy rel. diff "
          f"{ref_f['energy_kWh'] / e_h - 1:+.1e}, loads {raw_h.machines[0].loads} vs {ref_f['loads'][0]}")
    per_s_fine = t_f / short
    print(f"fixed-step at the accuracy of dt = 0.01 s for the {a.days} d extrapolated: "
          f"{per_s_fine * dur:,.0f} s CPU -> ratio {per_s_fine * dur / t_ev:,.0f}")
    example_plant(a.days, a.repeat)


def pi_plant(days: int, ref_days: float, V: float) -> None:
    """Load/unload base + PI VSD trim (issue 17) on the 1 s demand: the 2-state closed-form
    path against the fixed-step reference (its own PI code) in the same run."""
    dem = demand_series(days)
    base = plant(dem, V)
    vsd = Compressor("vsd", fad=4.0 / 60 * RHO, power_loaded=25e3, power_unloaded=0.0,
                     load_pressure=6.7e5 + P_ATM, unload_pressure=7.4e5 + P_ATM, control="vsd",
                     min_flow=1.0 / 60 * RHO, power_at_min_flow=8e3, setpoint=6.9e5 + P_ATM,
                     run_on_time=60.0)
    pl = Plant(V, T, [*base.compressors, vsd], dem, leak_coefficient=base.leak_coefficient,
               p0=base.p0, p_atm=P_ATM, min_pressure=base.min_pressure)
    dur = days * 86400.0
    raw, t_ev, _ = timed(lambda: run(pl, dur, max(1.0, dur / 1e5)))
    print(f"PI-VSD plant, {days} d at 1 s: {t_ev:.2f} s CPU, {raw.n_events:,} events, "
          f"{sum(m.E_J for m in raw.machines) / 3.6e6:,.1f} kWh")
    rd = ref_days * 86400.0
    raw_s, t_s, _ = timed(lambda: run(pl, rd, 60.0))
    ref, t_ref, _ = timed(lambda: simulate_fixed_step(pl, rd, 1.0))
    e = sum(m.E_J for m in raw_s.machines) / 3.6e6
    print(f"same {ref_days:g} d (CPU): closed form {t_s:.2f} s, fixed-step dt = 1 s {t_ref:.2f} s "
          f"-> ratio {t_ref / t_s:.1f}; energy {e:.3f} vs {ref['energy_kWh']:.3f} kWh "
          f"(rel. diff {ref['energy_kWh'] / e - 1:+.1e}), loads {[m.loads for m in raw_s.machines]} vs {ref['loads']}")


def example_plant(days: int, repeat: int) -> None:
    """The example plant: skipping vs event by event in the same run, and the CLI command."""
    import json
    import os
    import resource
    import subprocess
    import sys
    from pathlib import Path

    from airtank.system import load_case, simulate

    root = Path(__file__).resolve().parents[1]
    ex = root / "examples" / "system-plant.toml"
    pl = load_case(ex).plant
    dur = days * 86400.0
    base, t_base, _ = timed(lambda: run(pl, dur, dur / 1000.0, skip_cycles=False))
    new, t_new, _ = timed(lambda: run(pl, dur, dur / 1000.0))
    e0 = sum(x.E_J for x in base.machines)
    e1 = sum(x.E_J for x in new.machines)
    same = [(x.loads, x.starts) for x in base.machines] == [(x.loads, x.starts) for x in new.machines]
    print(f"example plant, {days} d, engine only: event by event {t_base:.2f} s CPU, with cycle and period "
          f"skipping {t_new:.3f} s -> ratio {t_base / t_new:.0f}; {base.n_events:,} events; energy rel. diff "
          f"{e1 / e0 - 1:+.1e}, loads and starts {'identical' if same else 'DIFFERENT'}")
    res, t_pl, _ = timed(lambda: simulate(ex, duration=f"{days} d", study=False))
    print(f"example plant through simulate() (no study): {t_pl:.3f} s CPU, {res['energy_kWh']:,.0f} kWh, "
          f"SPC {res['spc_kWh_per_m3']:.4f} kWh/m3")
    env = dict(os.environ)
    env["PYTHONPATH"] = str(root / "src") + os.pathsep + env.get("PYTHONPATH", "")
    cmd = [sys.executable, "-m", "airtank", "system", str(ex), "--duration", f"{days} d", "--json"]
    cpu = []
    out = ""
    for _ in range(repeat):
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        out = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True).stdout
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu.append(r1.ru_utime - r0.ru_utime + r1.ru_stime - r0.ru_stime)
    d = json.loads(out)
    print(f"process `airtank system examples/system-plant.toml --duration \"{days} d\" --json` "
          f"(main run + {len(d.get('volume_study', []))}-volume study): CPU best {min(cpu):.2f} s, "
          f"all {', '.join(f'{c:.2f}' for c in cpu)} s; {d['n_events']:,} events, {d['energy_kWh']:,.0f} kWh")

if __name__ == "__main__":
    main()
