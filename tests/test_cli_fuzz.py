"""Property tests of the inputs (issue 16 item 8).

CLI: for every command, one option of its documented example (or one it does not use) is
given a random bad string; the command must exit 2 with exactly one stderr line
``error: ...`` (or 0 if the string happens to be valid), never a traceback.  The
examples are bounded (a few per command, seconds per command) and derandomised, so that CI
sees the same cases each run.

API: the engine and the calculators over the review's range (tanks of 1 L to 10 m³, 1.5 to
300 bar(a), orifices of 0.5 to 20 mm, every thermal model) give no NaN or inf in any result;
an input the models refuse is an :class:`~airtank.errors.AirtankError`, nothing else.
"""

from __future__ import annotations

import contextlib
import io
import math
import os
import shlex
import tempfile
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from airtank.cli.clidoc import EXAMPLES, NOT_RUN, commands
from airtank.cli.main import main
from airtank.errors import AirtankError

ROOT = Path(__file__).resolve().parent.parent
#: commands whose example runs for a long time (a whole plant, a sweep, a report): fewer cases
SLOW = {"system", "sweep", "run", "vehicle", "caes", "recovery", "brake", "fit heat", "fit flow"}
#: options that take free text or an output path (any string is valid there)
FREE = {"title", "out", "csv", "plot", "chart", "series_csv", "output", "sheet"}

BAD = st.one_of(
    st.sampled_from(["", " ", "nan", "inf", "-inf", "-1", "0", "1e999", "1,5", "1,000 L", "7 bar", "bar(g)",
                     "7 bar(x)", "1e308 bar(a)", "-7 bar(a)", "1 K", "d=3 mm,, cd=0.8", "||", ";;", "abc",
                     "10 parsecs", "0x1F", "1e-400", "--", "7 bar(g) 8", "nozzle", "C=", "..", "1..2:0",
                     "lhs:0", "monte-carlo:-1", "é", "\x00", "🙂", "[1, 2]", "{}", "'", '"']),
    st.text(alphabet=st.characters(codec="utf-8", exclude_categories=("Cs",)), min_size=1, max_size=12),
)


def _value_options(cmd: Any) -> list[tuple[str, str]]:
    """(name, first flag) of the options that take a value (not flags, not free text)."""
    out = []
    for p in cmd.params:
        if p.param_type_name != "option" or p.is_flag or p.name in FREE or not p.opts:
            continue
        if p.name in ("help",):
            continue
        out.append((p.name, max(p.opts, key=len)))
    return out


def _replace(args: list[str], flag: str, value: str) -> list[str]:
    args = list(args)
    if flag in args:
        i = args.index(flag)
        if i + 1 < len(args):
            args[i + 1] = value
            return args
    return [*args, flag, value]


def _call(args: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    old = Path.cwd()
    with tempfile.TemporaryDirectory() as tmp:
        os.chdir(tmp)
        try:
            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                rc = main(args)
        finally:
            os.chdir(old)
    return rc, out.getvalue(), err.getvalue()


CASES = [(path, cmd) for path, cmd in commands() if path not in NOT_RUN and path in EXAMPLES]


def test_every_command_is_fuzzed():
    assert {p for p, _ in commands()} - {p for p, _ in CASES} <= NOT_RUN


@pytest.mark.parametrize(("path", "cmd"), CASES, ids=[p for p, _ in CASES])
def test_cli_bad_strings_give_one_error_line(path, cmd):
    base = [str(ROOT / a) if a.startswith("examples/") else a for a in shlex.split(EXAMPLES[path])[1:]]
    opts = _value_options(cmd)
    if not opts:
        pytest.skip(f"{path} has no value options")

    @settings(max_examples=3 if path in SLOW else 8, deadline=None, derandomize=True, database=None,
              suppress_health_check=[HealthCheck.too_slow])
    @given(opt=st.sampled_from(opts), bad=BAD)
    def prop(opt: tuple[str, str], bad: str) -> None:
        args = _replace(base, opt[1], bad)
        rc, _, err = _call(args)
        assert "Traceback" not in err, (args, err)
        assert rc in (0, 2), (args, rc, err)
        if rc == 2:
            lines = err.strip().splitlines()
            assert len(lines) == 1 and lines[0].startswith("error: "), (args, err)

    prop()


# ------------------------------------------------------------------ the Python API --
def _finite(x: Any, where: str = "") -> None:
    if isinstance(x, dict):
        for k, v in x.items():
            _finite(v, f"{where}.{k}")
    elif isinstance(x, list | tuple):
        for i, v in enumerate(x):
            _finite(v, f"{where}[{i}]")
    elif isinstance(x, float):
        assert math.isfinite(x), f"{where} = {x}"
    elif hasattr(x, "dtype"):
        import numpy as np

        assert np.all(np.isfinite(np.asarray(x, dtype=float))), where


@settings(max_examples=12, deadline=None, derandomize=True, database=None)
@given(p0=st.floats(1.5, 300.0), frac=st.floats(0.05, 0.95), V=st.floats(1e-3, 10.0), d=st.floats(0.5, 20.0),
       thermal=st.sampled_from(["isothermal", "adiabatic", "heat-transfer", "polytropic"]))
def test_api_discharge_finite(p0, frac, V, d, thermal):
    import airtank

    until = 1.01325 + frac * (p0 - 1.01325)
    try:
        r = airtank.discharge(p0=f"{p0} bar(a)", until=f"{until} bar(a)", outlet=f"d={d} mm, cd=0.8",
                              volume=f"{V} m3", thermal=thermal, n=1.3 if thermal == "polytropic" else None,
                              gas="ideal", t_max="1 d", points=20)
    except AirtankError:
        return
    _finite(r.to_dict())


@settings(max_examples=12, deadline=None, derandomize=True, database=None)
@given(p0=st.floats(1.0, 20.0), dp=st.floats(0.5, 30.0), frac=st.floats(0.05, 0.95), V=st.floats(1e-3, 10.0),
       C=st.floats(0.1, 50.0), thermal=st.sampled_from(["isothermal", "adiabatic", "heat-transfer"]))
def test_api_charge_finite(p0, dp, frac, V, C, thermal):
    import airtank

    supply = p0 + dp
    until = p0 + frac * dp
    try:
        r = airtank.charge(p0=f"{p0 + 0.01325} bar(a)", until=f"{until + 0.01325} bar(a)",
                           supply=f"{supply + 0.01325} bar(a)", inlet=f"C={C} dm3/(s*bar), b=0.4",
                           volume=f"{V} m3", thermal=thermal, gas="ideal", t_max="1 d", points=20)
    except AirtankError:
        return
    _finite(r.to_dict())


@settings(max_examples=40, deadline=None, derandomize=True, database=None)
@given(p=st.floats(1.02, 1000.0), pe=st.floats(0.0, 1.0), V=st.floats(1e-3, 100.0), d=st.floats(0.1, 50.0),
       P=st.floats(0.1, 1000.0), q=st.floats(0.01, 100.0), T=st.floats(-40.0, 80.0))
def test_api_calculators_finite(p, pe, V, d, P, q, T):
    from airtank.calc import solve

    pa = 1.01325
    p_end = pa + pe * (p - pa) * 0.999 + 1e-3
    calls = [
        lambda: solve.energy_stored(volume=f"{V} m3", pressure=f"{p} bar(a)", temperature=f"{T} degC"),
        lambda: solve.energy_usable(volume=f"{V} m3", p_start=f"{p} bar(a)", p_end=f"{p_end} bar(a)",
                                    process="adiabatic"),
        lambda: solve.energy_density(pressure=f"{p} bar(a)"),
        lambda: solve.leak_orifice(diameter=f"{d} mm", pressure=f"{p} bar(a)", cd=0.61, hours="8760 h",
                                   rate="0.15 EUR/kWh"),
        lambda: solve.indicators(power=f"{P} kW", flow=f"{q} m3/min FAD", pressure=f"{min(p, 40)} bar(a)"),
        lambda: solve.size_usable(volume=f"{V} m3", p_start=f"{p} bar(a)", p_end=f"{p_end} bar(a)"),
        lambda: solve.leak_decay(volume=f"{V} m3", p_start=f"{p} bar(a)", p_end=f"{p_end} bar(a)",
                                 duration="60 s"),
    ]
    for c in calls:
        try:
            data = c()
        except AirtankError:
            continue
        _finite(data)
