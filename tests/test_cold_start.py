"""Cold start (issue 13 item 2): what ``airtank --help``, every command's ``--help`` and a
default discharge import, and the NumPy-only DOP853 that lets a discharge skip SciPy.

The times themselves are measured by ``benchmarks/bench_cold.py`` (whole processes, best
of N, against ``import numpy, scipy.integrate`` in the same run); a test on a shared
machine cannot assert CPU seconds without being flaky, so this file asserts what makes the
times: the modules that are not imported.  Each heavy package costs 0.1-2 s of CPU to
import (CoolProp 2-9 s, SciPy's integrate 0.7 s, pint 0.5 s, pandas, plotly, FastAPI,
numba, dask).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from airtank.sim import _ode

#: never imported by a --help nor by a default discharge
HEAVY = ("CoolProp", "plotly", "pandas", "fastapi", "numba", "dask", "scipy", "pint", "pydantic")
#: further never imported by a --help (the help needs no numbers)
HELP_HEAVY = (*HEAVY, "numpy")

DISCHARGE = ["discharge", "--p0", "10 bar(g)", "--until", "2 bar(g)", "--outlet", "C=1.2 dm3/(s*bar), b=0.45",
             "--volume", "50 L", "--json"]


def _run(code: str) -> str:
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr[-2000:]
    return r.stdout


def _command_paths() -> list[list[str]]:
    """Every command and sub-command of the full app (typer introspection: commands added
    by any topic are included without listing them here)."""
    import typer

    from airtank.cli.main import build_app

    out: list[list[str]] = []

    def walk(cmd: object, path: list[str]) -> None:
        subs = getattr(cmd, "commands", None)
        if path:
            out.append(path)
        for name, sub in sorted((subs or {}).items()):
            walk(sub, [*path, name])

    walk(typer.main.get_group(build_app()), [])
    return out


def test_every_help_imports_nothing_heavy():
    paths = _command_paths()
    assert len(paths) > 30 and ["discharge"] in paths and ["size", "general"] in paths
    code = ("import contextlib, io, json, sys\n"
            "from airtank.cli.main import main\n"
            f"heavy = {HELP_HEAVY!r}\n"
            "bad = {}\n"
            f"for path in [[]] + {paths!r}:\n"
            "    with contextlib.redirect_stdout(io.StringIO()) as out:\n"
            "        rc = main([*path, '--help'])\n"
            "    assert rc == 0 and 'Usage:' in out.getvalue(), (path, rc)\n"
            "    new = [m for m in heavy if m in sys.modules and m not in bad.values()]\n"
            "    if new:\n"
            "        bad[' '.join(path) or '(root)'] = new\n"
            "print(json.dumps(bad))\n")
    bad = json.loads(_run(code).strip().splitlines()[-1])
    assert bad == {}, f"--help imports heavy modules (first command that did: modules): {bad}"


def test_default_discharge_imports_nothing_heavy():
    code = ("import contextlib, io, json, sys\n"
            "from airtank.cli.main import main\n"
            "with contextlib.redirect_stdout(io.StringIO()) as out:\n"
            f"    rc = main({DISCHARGE!r})\n"
            "d = json.loads(out.getvalue())\n"
            f"print(json.dumps([rc, d['final']['p_Pa'], d['gas'], [m for m in {HEAVY!r} if m in sys.modules]]))\n")
    rc, p_end, gas, bad = json.loads(_run(code).strip().splitlines()[-1])
    assert rc == 0 and bad == [], f"a default discharge imports {bad}"
    # the run is the real one: real-gas air without CoolProp (issue 13 item 1), stopped at
    # the asked 2 bar(g) = 301325 Pa (the stop event is located to ~1e-15 in time)
    assert gas["model"] == "real" and "coolprop" not in gas["backend"].lower()
    assert p_end == pytest.approx(301325.0, rel=1e-9)


def test_every_command_has_its_topic():
    """``airtank CMD`` imports only CMD's topic: every command of the full app is listed in
    ``cli.main._COMMANDS`` (add one line ``"CMD": "_topic"`` for a new command), and the
    app built for it alone has it."""
    import importlib

    import typer

    from airtank.cli import main as cli_main

    for name in cli_main._TOPICS:
        try:
            mod = importlib.import_module(f"airtank.cli.{name}")
        except ModuleNotFoundError:
            continue
        app = typer.Typer()
        mod.register(app)
        names = [c.name or c.callback.__name__.replace("_", "-") for c in app.registered_commands]
        names += [g.name for g in app.registered_groups]
        for cmd in names:
            assert cli_main._COMMANDS.get(cmd) == name, (
                f"command {cmd!r} of airtank.cli.{name}: add \"{cmd}\": \"{name}\" to airtank.cli.main._COMMANDS")
            group = typer.main.get_group(cli_main.build_app(cmd))
            assert cmd in group.commands


def test_unknown_command_still_gets_typers_message(capsys):
    from airtank.cli.main import main

    assert main(["dischrage"]) == 2
    assert "discharge" in capsys.readouterr().err  # the suggestion needs every topic


# --- the NumPy-only DOP853 against SciPy's, and against closed forms ---------------------

def _oscillator(t: float, y: np.ndarray) -> np.ndarray:
    # a damped pendulum-like system with a clock; events where y0 crosses 0 and 0.5
    return np.array([y[1], -y[0] - 0.1 * y[1] * abs(y[1]), 1.0])


def _ev_zero(t: float, y: np.ndarray) -> float:
    return float(y[0])


def _ev_half(t: float, y: np.ndarray) -> float:
    return float(y[0] - 0.5)


_ev_half.terminal = True  # type: ignore[attr-defined]
_ev_half.direction = -1  # type: ignore[attr-defined]


@pytest.mark.parametrize("events", [None, [_ev_zero], [_ev_zero, _ev_half]])
def test_dop853_port_equals_scipy(events):
    # the port is SciPy's algorithm line by line: same steps, states, events and dense output
    # (1e-12 relative: the same floating-point operations in the same order give equal bits;
    # the margin allows a different BLAS summation order in np.dot)
    from scipy.integrate import solve_ivp

    atol = np.array([1e-12, 1e-12, 1e-9])
    kw = {"rtol": 1e-10, "atol": atol, "events": events, "max_step": 2.0}
    a = solve_ivp(_oscillator, (0.0, 30.0), [1.0, 0.0, 0.0], method="DOP853", dense_output=True, **kw)
    b = _ode.solve_ivp(_oscillator, (0.0, 30.0), [1.0, 0.0, 0.0], **kw)
    assert (a.status, a.nfev, a.t.size) == (b.status, b.nfev, b.t.size)
    np.testing.assert_allclose(b.t, a.t, rtol=1e-12, atol=0)
    np.testing.assert_allclose(b.y, a.y, rtol=1e-12, atol=1e-15)
    for ta, tb in zip(a.t_events or [], b.t_events, strict=True):
        np.testing.assert_allclose(tb, ta, rtol=1e-12, atol=0)
    ts = np.linspace(0.0, float(a.t[-1]), 501)
    np.testing.assert_allclose(b.sol(ts), a.sol(ts), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(b.sol(1.234), a.sol(1.234), rtol=1e-12, atol=1e-15)


def test_dop853_port_against_closed_forms():
    # y' = -y: exp(-t) to the tolerance asked (rtol 1e-10 gives a global error ~1e-10)
    r = _ode.solve_ivp(lambda t, y: -y, (0.0, 5.0), [1.0], rtol=1e-10, atol=1e-14)
    assert r.status == 0 and r.y[0, -1] == pytest.approx(math.exp(-5.0), rel=1e-8)
    assert float(r.sol(2.5)[0]) == pytest.approx(math.exp(-2.5), rel=1e-8)  # dense output
    # harmonic oscillator: y0 = cos t crosses zero at pi/2 + k pi; stop at the second one
    def ev(t: float, y: np.ndarray) -> float:
        return float(y[0])

    ev.direction = 1  # type: ignore[attr-defined]
    ev.terminal = True  # type: ignore[attr-defined]
    r = _ode.solve_ivp(lambda t, y: np.array([y[1], -y[0]]), (0.0, 10.0), [1.0, 0.0], rtol=1e-11,
                       atol=1e-13, events=[ev])
    assert r.status == 1 and r.t_events[0][0] == pytest.approx(1.5 * math.pi, rel=1e-9)
    assert r.t[-1] == r.t_events[0][0]


def test_root_and_minimiser_equal_scipy():
    from scipy.optimize import brentq, minimize_scalar

    eps = float(np.finfo(float).eps)
    for f, a, b in ((lambda x: math.cos(x) - x, 0.0, 1.0), (lambda x: x**3 - 2 * x - 5, 2.0, 3.0),
                    (lambda x: math.exp(x) - 10.0, 0.0, 5.0)):
        assert _ode.brentq(f, a, b, xtol=4 * eps, rtol=4 * eps) == brentq(f, a, b, xtol=4 * eps, rtol=4 * eps)
    assert _ode.brentq(lambda x: x * x - 2.0, 0.0, 2.0) == pytest.approx(math.sqrt(2.0), rel=1e-12)
    for g, lo, hi in ((lambda x: (x - 0.37) ** 2 + math.sin(5 * x), 0.0, 2.0), (lambda x: -x * math.exp(-x), 0, 4)):
        ref = minimize_scalar(g, bounds=(lo, hi), method="bounded", options={"xatol": 1e-10}).x
        assert _ode.minimize_bounded(g, (lo, hi), xatol=1e-10) == pytest.approx(ref, rel=1e-12)
    # x e^-x has its maximum at x = 1 (closed form)
    assert _ode.minimize_bounded(lambda x: -x * math.exp(-x), (0.0, 4.0), xatol=1e-12) == pytest.approx(1.0, abs=1e-7)
    with pytest.raises(ValueError, match="different signs"):
        _ode.brentq(lambda x: x * x + 1.0, -1.0, 1.0)
