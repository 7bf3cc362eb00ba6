"""The web app's worker processes: runs and fits execute here, so that a timeout stops the work.

A :class:`Pool` of ``size`` processes (``airtank serve --workers``), each running jobs of
:mod:`airtank.web._jobs` one at a time.  :meth:`Pool.submit` waits for a free worker in a
bounded queue — more than ``queue`` requests waiting: :class:`Busy` (429); no worker free
within ``wait_s``: :class:`Busy` (503) — then gives the job ``timeout_s``: past it the worker is
killed (the work really stops, its memory is returned) and replaced, and :class:`RunTimeout`
(504) is raised.  The processes start from a fork server that has imported airtank once, so a
new worker is ready in well under a second.  The event loop never blocks: the request waits in
a thread, and the app's other endpoints (validation, calculators, pages) never wait for a
worker.
"""

from __future__ import annotations

import asyncio
import contextlib
import multiprocessing as mp
import os
import threading
from typing import Any

from ..errors import AirtankError, InputError

__all__ = ["Busy", "Pool", "RunTimeout"]


class Busy(Exception):
    """No worker for this request: ``status`` 429 (the queue is full) or 503 (waited too long)."""

    def __init__(self, status: int, message: str) -> None:
        super().__init__(message)
        self.status, self.message = status, message


class RunTimeout(Exception):
    """The job ran past its time limit; its worker was killed."""


class WorkerFailed(Exception):
    """The worker died (killed from outside, out of memory) or the job raised an unexpected error."""


def _serve(conn: Any) -> None:  # the worker process
    from . import _jobs

    conn.send(("ready", os.getpid()))
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            return
        if msg is None:
            return
        name, args = msg
        try:
            out: tuple[Any, ...] = ("ok", _jobs.JOBS[name](*args))
        except AirtankError as exc:
            out = ("input", exc.message, exc.param)
        except MemoryError:
            out = ("error", "the run needed more memory than this machine has")
        except Exception as exc:  # a bug: said in words, the request gets a 422 naming it
            out = ("error", f"{type(exc).__name__}: {str(exc)[:300]}")
        try:
            conn.send(out)
        except Exception as exc:  # an answer that cannot be sent (pickling)
            conn.send(("error", f"the result could not be returned ({type(exc).__name__})"))


#: imported once by the fork server, so that a new worker (after a timeout) starts ready
PRELOAD = ("airtank.web._jobs", "airtank.web._warm", "airtank.cases", "airtank.cases.engine", "airtank.sim.engine", "airtank.report",
           "airtank.report.figures", "plotly.graph_objects", "plotly.io", "plotly.offline", "numpy", "scipy.integrate",
           "scipy.optimize", "pandas")


def _context() -> Any:
    if "forkserver" in mp.get_all_start_methods():
        ctx = mp.get_context("forkserver")
        with contextlib.suppress(Exception):
            ctx.set_forkserver_preload(list(PRELOAD))
        return ctx
    return mp.get_context("spawn")


START_TIMEOUT_S = 120.0  #: the first start also launches the fork server, which imports and warms airtank


class _Worker:
    def __init__(self, ctx: Any) -> None:
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=_serve, args=(child,), daemon=True, name="airtank-web-worker")
        self.proc.start()
        child.close()
        # the worker's own start (the fork server's first launch, the import of __main__) is not the job's time
        if not self.conn.poll(START_TIMEOUT_S):
            self.kill()
            raise WorkerFailed(f"a worker process did not start within {START_TIMEOUT_S:g} s")
        try:
            self.conn.recv()
        except (EOFError, OSError):
            self.kill()
            raise WorkerFailed("a worker process stopped while starting") from None

    @property
    def pid(self) -> int | None:
        return self.proc.pid

    def call(self, name: str, args: tuple[Any, ...], timeout_s: float) -> tuple[Any, ...]:
        self.conn.send((name, args))
        if not self.conn.poll(timeout_s):
            raise RunTimeout
        try:
            return tuple(self.conn.recv())
        except (EOFError, OSError):
            raise WorkerFailed("the worker process stopped (out of memory, or killed)") from None

    def kill(self) -> None:
        with contextlib.suppress(Exception):
            self.proc.kill()
        self.proc.join(5)
        with contextlib.suppress(Exception):
            self.conn.close()

    def stop(self) -> None:
        with contextlib.suppress(Exception):
            self.conn.send(None)
        self.proc.join(2)
        if self.proc.is_alive():
            self.kill()


class Pool:
    """``size`` worker processes, a queue of at most ``queue`` waiting requests, each waiting at
    most ``wait_s`` seconds; a job gets ``timeout_s`` seconds."""

    def __init__(self, size: int, *, queue: int, wait_s: float, timeout_s: float) -> None:
        if size < 1:
            raise InputError(f"workers: {size} is too few: at least 1", param="workers")
        self.size, self.queue, self.wait_s, self.timeout_s = size, queue, wait_s, timeout_s
        self._ctx: Any = None
        self._idle: list[_Worker] = []
        self._all: list[_Worker] = []
        self._lock = threading.Lock()
        self._sem: asyncio.Semaphore | None = None
        self._waiting = 0
        self.killed: list[int] = []  #: pids of the workers killed at a timeout

    def pids(self) -> list[int]:
        """The pids of the live workers."""
        with self._lock:
            return [w.pid for w in self._all if w.pid is not None and w.proc.is_alive()]

    @property
    def waiting(self) -> int:
        return self._waiting

    def _take(self) -> _Worker:
        with self._lock:
            if self._idle:
                return self._idle.pop()
            if self._ctx is None:
                self._ctx = _context()
            w = _Worker(self._ctx)
            self._all.append(w)
            return w

    def _give(self, w: _Worker) -> None:
        with self._lock:
            surplus = len(self._all) > self.size  # (a request and the prestart both started one)
            if surplus:
                self._all.remove(w)
            else:
                self._idle.append(w)
        if surplus:
            w.stop()

    def _drop(self, w: _Worker) -> None:
        w.kill()
        with self._lock:
            if w in self._all:
                self._all.remove(w)
        if w.pid is not None:
            self.killed.append(w.pid)

    def _run(self, name: str, args: tuple[Any, ...], timeout_s: float) -> tuple[Any, ...]:
        w = self._take()
        try:
            out = w.call(name, args, timeout_s)
        except (RunTimeout, WorkerFailed, OSError):
            self._drop(w)
            raise
        self._give(w)
        return out

    async def submit(self, name: str, *args: Any, timeout_s: float | None = None) -> Any:
        """Run job ``name`` of :mod:`airtank.web._jobs` on ``args`` in a worker."""
        if self._sem is None:
            self._sem = asyncio.Semaphore(self.size)
        if self._waiting >= self.queue + self.size:
            raise Busy(429, f"the web app is busy: {self._waiting} runs are running or waiting (at most "
                            f"{self.size} run at a time and {self.queue} wait); try again shortly, or start "
                            "it with more --workers")
        self._waiting += 1
        try:
            try:
                await asyncio.wait_for(self._sem.acquire(), self.wait_s)
            except TimeoutError:
                raise Busy(503, f"no worker became free within {self.wait_s:g} s (at most {self.size} runs at a "
                                "time); try again shortly, or start the app with more --workers") from None
            try:
                loop = asyncio.get_running_loop()
                out = await loop.run_in_executor(None, self._run, name, args, timeout_s or self.timeout_s)
            finally:
                self._sem.release()
        finally:
            self._waiting -= 1
        if out[0] == "ok":
            return out[1]
        if out[0] == "input":
            raise InputError(out[1], param=out[2])
        raise WorkerFailed(out[1])

    def prestart(self) -> None:
        """Start the workers now (in the background), so that the first run does not wait for them."""
        def go() -> None:
            ws = []
            with contextlib.suppress(Exception):
                for _ in range(self.size):
                    ws.append(self._take())
            for w in ws:
                self._give(w)

        threading.Thread(target=go, daemon=True, name="airtank-web-prestart").start()

    def close(self) -> None:
        with self._lock:
            ws, self._all, self._idle = list(self._all), [], []
        for w in ws:
            w.stop()


def default_workers() -> int:
    """1 on a one-core machine, else 2: runs are CPU-bound and the server needs a core too."""
    return 1 if (os.cpu_count() or 1) < 2 else 2
