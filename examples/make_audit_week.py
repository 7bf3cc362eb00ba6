"""Write examples/audit-week.csv: a data logger's week of the plant examples/audit-plant.toml.

The plant is simulated with the project's plant model (``airtank.system.simulate``, the
event-analytic isothermal receiver) and recorded as a logger would record it: the
instantaneous receiver pressure and each compressor's electrical power every
``interval`` seconds, with sensor noise (normal, ``p_noise`` and ``P_noise``) and the
logger's quantisation (``p_quantum``, ``P_quantum``).  The noise is drawn from a fixed seed
so the file is reproducible::

    python examples/make_audit_week.py            # writes examples/audit-week.csv

The tests (tests/test_system_audit.py) call :func:`logger_record` with other seeds,
intervals and start days.
"""

from __future__ import annotations

import datetime as dt
import io
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
PLANT = HERE / "audit-plant.toml"


def logger_record(case: str | Path = PLANT, *, interval: float = 30.0, days: float = 7.0, skip_days: float = 0.0,
                  seed: int = 17, start: str | None = None, p_noise: float = 0.003, p_quantum: float = 0.01,
                  P_noise: float = 0.3, P_quantum: float = 0.1) -> str:
    """CSV text of a logged record of the plant ``case``.

    Parameters
    ----------
    interval : logger interval [s]
    days, skip_days : length of the record [d], after ``skip_days`` of the simulation (the
        simulation starts on Monday 00:00 of its schedule, so ``skip_days = 2`` starts the
        record on a Wednesday)
    seed : seed of the noise
    start : clock time of the simulation's t = 0 (ISO); given, the time column holds clock
        times (``2026-03-02 00:00:00``), else seconds from the first row
    p_noise, p_quantum : pressure noise (standard deviation) and resolution [bar]
    P_noise, P_quantum : power noise (standard deviation) and resolution [kW]
    """
    from airtank.system import load_case, simulate

    sc = load_case(case)
    res = simulate(sc, duration=f"{(days + skip_days) * 86400.0} s", output_step=f"{interval} s", study=False)
    s = res.series
    t = s["time_s"]
    sel = t >= skip_days * 86400.0 - 1e-9
    t = t[sel]
    rng = np.random.default_rng(seed)
    p_atm = sc.plant.p_atm
    p_g = (s["p_Pa"][sel] - p_atm) / 1e5 + rng.normal(0.0, p_noise, t.size)
    p_g = np.round(p_g / p_quantum) * p_quantum
    cols = {}
    for c, w in zip(res.compressors, s["P_W"], strict=True):
        kw = w[sel] / 1e3 + rng.normal(0.0, P_noise, t.size)
        cols[c["name"]] = np.maximum(np.round(kw / P_quantum) * P_quantum, 0.0)
    out = io.StringIO()
    pdig = max(0, -int(np.floor(np.log10(p_quantum) + 1e-9)))
    Pdig = max(0, -int(np.floor(np.log10(P_quantum) + 1e-9)))
    head = ["time" if start else "t [s]", "p [bar(g)]"] + [f"{n} power [kW]" for n in cols]
    out.write(",".join(head) + "\n")
    t0 = dt.datetime.fromisoformat(start) if start else None
    for k in range(t.size):
        if t0 is not None:
            tc = (t0 + dt.timedelta(seconds=float(t[k]))).strftime("%Y-%m-%d %H:%M:%S")
        else:
            tc = f"{t[k] - t[0]:.0f}"
        row = [tc, f"{p_g[k]:.{pdig}f}"] + [f"{cols[n][k]:.{Pdig}f}" for n in cols]
        out.write(",".join(row) + "\n")
    return out.getvalue()


if __name__ == "__main__":
    text = logger_record()
    (HERE / "audit-week.csv").write_text(
        "# A logged week of examples/audit-plant.toml (written by examples/make_audit_week.py):\n"
        "# receiver pressure and compressor power every 30 s from Monday 2026-03-02 00:00,\n"
        "# sensor noise and logger quantisation (0.01 bar, 0.1 kW)\n" + text, encoding="utf-8")
