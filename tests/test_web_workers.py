"""Issue 15, deliverable 4: runs execute in worker processes; a timed-out run is really stopped
(its worker is gone and the next run starts alone); a bounded queue answers 429/503; cheap
endpoints never wait behind a run; concurrent runs are correct; kept runs are bounded in bytes."""

from __future__ import annotations

import os
import re
import threading
import time
from pathlib import Path

import httpx
from fastapi.testclient import TestClient

from airtank.web import app as webapp
from airtank.web._testing import serve
from airtank.web.app import create_app

ROOT = Path(__file__).resolve().parents[1]
CASE = {"kind": "discharge", "model": {"gas": "ideal", "thermal": "isothermal"},
        "tank": {"volume": "50 L", "p0": "10 bar(a)"},
        "discharge": {"outlet": "C=1 dm3/(s*bar), b=0.5", "back": "1 bar(a)", "until": "2 bar(a)"}}


def _long_system(days: float) -> str:
    text = (ROOT / "examples" / "system-plant.toml").read_text(encoding="utf-8")
    return re.sub(r'duration = "[^"]*"', f'duration = "{days} d"', text)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:  # a zombie is gone too
        with open(f"/proc/{pid}/status", encoding="ascii") as fh:
            return "zombie" not in fh.read().lower()
    except OSError:
        return False


def test_a_timed_out_run_is_stopped_and_the_next_starts_alone():
    app = create_app(workers=1, timeout_s=4.0)
    c = TestClient(app)
    try:
        assert c.post("/api/run", json=CASE).status_code == 200
        (pid,) = app.state.pool.pids()
        t0 = time.monotonic()
        r = c.post("/api/case/run", json={"toml": _long_system(200)})   # minutes of work
        took = time.monotonic() - t0
        assert r.status_code == 504, r.text
        d = r.json()["detail"][0]
        assert "did not finish within the web app's limit of 4 s and was stopped" in d["msg"]
        assert "airtank run" in d["msg"] and "--timeout" in d["msg"]
        assert took < 12
        assert not _alive(pid) and pid in app.state.pool.killed      # the work is really stopped
        t0 = time.monotonic()
        r = c.post("/api/run", json=CASE)                              # and the next run starts alone
        assert r.status_code == 200 and time.monotonic() - t0 < 10
        pids = app.state.pool.pids()
        assert len(pids) == 1 and pids[0] != pid
    finally:
        app.state.pool.close()


def test_cheap_endpoints_do_not_wait_behind_a_run_and_a_full_queue_is_429_or_503():
    with serve(workers=1, timeout_s=30.0) as url:
        slow: dict = {}

        def long_run():
            with httpx.Client(base_url=url, timeout=60) as h:
                slow["r"] = h.post("/api/case/run", json={"toml": _long_system(20)})

        th = threading.Thread(target=long_run)
        th.start()
        try:
            time.sleep(1.5)  # the run holds the only worker
            with httpx.Client(base_url=url, timeout=60) as h:
                for path, body in (("/api/validate", CASE), ("/api/calc/size/general",
                                                              {"options": {"demand": "150 scf", "dp": "1 bar"}})):
                    t0 = time.monotonic()
                    r = h.post(path, json=body)
                    assert r.status_code == 200 and time.monotonic() - t0 < 3, (path, r.text)
                t0 = time.monotonic()
                assert h.get("/api/version").status_code == 200 and time.monotonic() - t0 < 1
                # a second run waits for the worker: past the wait limit, 503 with Retry-After
                app_pool = url.app.state.pool
                assert app_pool.waiting == 1
                app_pool.wait_s, app_pool.queue = 0.5, 1
                r = h.post("/api/run", json=CASE)
                assert r.status_code == 503 and r.headers["retry-after"] == "5", r.text
                assert "no worker became free" in r.json()["detail"][0]["msg"]
                app_pool.queue = 0  # no room to wait at all: 429
                r = h.post("/api/run", json=CASE)
                assert r.status_code == 429 and "busy" in r.json()["detail"][0]["msg"], r.text
        finally:
            th.join(90)
        assert slow["r"].status_code in (200, 504)


def test_two_runs_at_once_give_the_answers_of_one_after_the_other():
    other = {**CASE, "tank": {"volume": "20 L", "p0": "8 bar(a)"}, "model": {"gas": "real", "thermal": "adiabatic"}}
    app = create_app(workers=2)
    c = TestClient(app)
    try:
        seq = [c.post("/api/run", json=x).json()["result"] for x in (CASE, other)]
    finally:
        app.state.pool.close()
    with serve(workers=2) as url:
        out: dict = {}

        def go(i, case):
            with httpx.Client(base_url=url, timeout=120) as h:
                out[i] = h.post("/api/run", json=case).json()["result"]

        ths = [threading.Thread(target=go, args=(i, x)) for i, x in enumerate((CASE, other))]
        for t in ths:
            t.start()
        for t in ths:
            t.join(120)
    assert out[0] == seq[0] and out[1] == seq[1]


def test_kept_runs_are_bounded_in_bytes(monkeypatch):
    from plotly.offline import get_plotlyjs

    app = create_app(workers=1)
    c = TestClient(app)
    try:
        r = c.post("/api/run", json=CASE).json()
        files = app.state.runs.get(r["run_id"])
        head, tail = files["report.html"]
        assert len(head) + len(tail) < 300_000  # kept without its copy of plotly.js (4.6 MB)
        rep = c.get(r["links"]["report"])
        assert rep.status_code == 200 and get_plotlyjs() in rep.text and "</html>" in rep.text  # self-contained
        assert rep.headers["content-security-policy"].startswith("default-src 'none'")
        assert "sandbox" in rep.headers["content-security-policy"]
        csv = c.get(r["links"]["csv"], headers={"accept-encoding": "identity"})
        assert csv.status_code == 200 and "t_s" in csv.text.splitlines()[0]
        # the store: the oldest go first, by count and by bytes
        store = webapp._Store()
        monkeypatch.setattr(webapp, "KEEP_BYTES", 10_000)
        for _ in range(50):
            store.add({"files": {"results.json": b"x" * 3_000}})
        assert store.bytes() <= 10_000 and len(store) == 3
        monkeypatch.setattr(webapp, "KEEP_BYTES", 10**12)
        for _ in range(50):
            store.add({"files": {"results.json": b"x"}})
        assert len(store) == webapp.KEEP_RUNS
        # a run whose files pass the per-run limit keeps its results only, and says so
        monkeypatch.setattr(webapp, "MAX_RUN_BYTES", 20_000)
        from airtank.web import _jobs

        kept = _jobs.run_engine(CASE, 20_000)
        assert "report.html" not in kept["files"] and any("not kept" in n for n in kept["notes"])
    finally:
        app.state.pool.close()


def test_serve_help_states_what_it_does_and_the_limits():
    import subprocess
    import sys

    from airtank.cli._web import HELP
    from airtank.web import _pool

    text = " ".join(HELP.split())
    assert "does not open a browser unless --open" in text
    for fact in (f"request bodies {webapp.MAX_BODY // 1000} kB", f"{webapp.MAX_UPLOAD // 1_000_000} MB)",
                 f"at most {webapp.QUEUE_MAX} runs wait", f"at most {webapp.QUEUE_WAIT_S:g} s (then 503)",
                 f"sweeps up to {webapp.MAX_WEB_SWEEP} cases", f"the last {webapp.KEEP_RUNS} runs",
                 f"at most {webapp.KEEP_BYTES // 1_000_000} MB compressed together",
                 f"{webapp.MAX_RUN_BYTES // 1_000_000} MB each"):
        assert fact in text, fact
    assert _pool.default_workers() in (1, 2)
    code = ("import sys; from airtank.cli.main import main\n"
            "try:\n    main(['serve', '--help'])\nexcept SystemExit:\n    pass\n"
            "assert 'fastapi' not in sys.modules and 'uvicorn' not in sys.modules, 'heavy import'")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120,
                       env={**os.environ, "COLUMNS": "200"})
    assert r.returncode == 0, r.stderr
    for opt in ("--workers", "--timeout", "--open"):
        assert opt in r.stdout
