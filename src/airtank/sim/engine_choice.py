"""Which integration runs a single-run network: the compiled kernel or the Python path.

The policy (issue 13), in one place:

* ``engine="python"``: SciPy ``solve_ivp`` on :meth:`airtank.sim.engine.Model.rhs`, the
  reference;
* ``engine="compiled"``: the Numba kernel (:mod:`airtank.sim._compiled`) where it covers the
  network (:func:`airtank.sim._compiled.supports`), else the reference; InputError if Numba is
  not installed (``pip install 'airtank[fast]'``);
* ``engine="auto"`` (the default): the Python path for a single run.  The compiled kernel
  has a fixed cost per process (Numba's import and the loading of its cached code, ≈ 1.2 s
  of CPU) that one 20 ms integration never pays back, and a run's result must not depend on
  what else the process imported (the two paths agree to ~1e-11, not bit for bit).  A
  long-lived process that runs many single runs (a server, a sweep, a benchmark) asks for
  ``compiled``.

``$AIRTANK_ENGINE`` (python | compiled | auto) sets the default of a process.  This module
imports nothing heavy.
"""

from __future__ import annotations

import os
import sys
from typing import Any

from ..errors import InputError

ENGINES = ("auto", "python", "compiled")


def resolve(engine: str | None) -> str:
    """The engine choice of ``engine`` (None: ``$AIRTANK_ENGINE`` or "auto"); InputError
    naming the choices for anything else."""
    e = engine if engine is not None else os.environ.get("AIRTANK_ENGINE", "auto")
    e = str(e).strip().lower()
    if e not in ENGINES:
        raise InputError(f"unknown engine {engine!r}: use {', '.join(ENGINES)}", param="engine")
    return e


def numba_available() -> bool:
    """True if Numba can be imported (without importing it)."""
    if "numba" in sys.modules:
        return True
    import importlib.util

    return importlib.util.find_spec("numba") is not None


def choose(net: Any, equilibrium: Any = False, engine: str | None = None) -> bool:
    """True if the compiled kernel runs ``net``."""
    e = resolve(engine)
    if e in ("python", "auto"):
        return False
    if e == "compiled" and not numba_available():
        raise InputError("engine 'compiled' needs Numba: pip install 'airtank[fast]' (or use engine 'python')",
                         param="engine")
    from . import _compiled

    return _compiled.supports(net, equilibrium) is None


def choose_batch(engine: str | None = None) -> str:
    """"compiled" or "python" for a batch (:mod:`airtank.sim.batch`): the compiled kernel when
    asked for ("compiled", or ``$AIRTANK_ENGINE=compiled``; InputError without Numba),
    else the NumPy batch — "auto" too, for the reasons of a single run (a fixed cost per
    process, and results that do not depend on what else was imported)."""
    e = resolve(engine)
    if e != "compiled":
        return "python"
    if not numba_available():
        raise InputError("engine 'compiled' needs Numba: pip install 'airtank[fast]' (or use engine 'python')",
                         param="engine")
    return "compiled"
