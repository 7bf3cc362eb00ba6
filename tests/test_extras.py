"""Issue 19, item 2: a core-only install (no extra) runs the engine, the calculators and the
fits, and every command that needs an extra says in ONE line which extra to install.

The core-only install is simulated in a subprocess: a meta-path finder refuses to import
every optional package (what ``pip install airtank`` without extras leaves out), so the
installed copies in the test environment cannot hide a missing ``require``.  The real
fresh-venv test is in ``tests/test_packaging.py``.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from airtank._extras import EXTRAS, MissingExtra, extra_for, missing_message, require
from airtank.errors import AirtankError

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"

#: a core-only install: each optional package is "not installed" (a None in sys.modules makes
#: ``import x`` raise ModuleNotFoundError(name="x") and ``importlib.util.find_spec("x")``
#: return None, as for a package that is absent)
BLOCK = textwrap.dedent(f"""
    import sys
    for name in {sorted(set(EXTRAS))!r}:
        sys.modules[name] = None
    from airtank.cli.main import main
    sys.exit(main(sys.argv[1:]))
""")


def core_only(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ, PYTHONPATH=str(SRC), COLUMNS="200")
    return subprocess.run([sys.executable, "-c", BLOCK, *args], capture_output=True, text=True, env=env,
                          cwd=cwd, timeout=120)


def one_error_line(proc: subprocess.CompletedProcess[str], extra: str) -> str:
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr  # one line, not a traceback
    assert lines[0].startswith("error: ") and f"pip install 'airtank[{extra}]'" in lines[0], lines[0]
    return lines[0]


def test_require_names_the_extra_and_is_an_airtank_error():
    assert require("json", extra="report").dumps([1]) == "[1]"
    with pytest.raises(MissingExtra, match=r"pip install 'airtank\[sweep\]'") as exc:
        require("airtank_not_a_package.parquet", extra="sweep", what="a sweep", param="out")
    assert isinstance(exc.value, AirtankError) and isinstance(exc.value, ImportError)
    assert exc.value.param == "out"
    assert extra_for("CoolProp.CoolProp") == "real" and extra_for("pyarrow.compute") == "sweep"
    assert "'airtank[web]'" in missing_message("fastapi")


def test_require_does_not_hide_a_broken_installed_package(tmp_path, monkeypatch):
    """A package that is installed but fails to import (one of ITS dependencies missing) is
    not "the extra is not installed": the real error goes through."""
    (tmp_path / "airtank_broken_pkg.py").write_text("import airtank_missing_dependency_xyz\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(ModuleNotFoundError) as exc:
        require("airtank_broken_pkg", extra="report")
    assert not isinstance(exc.value, MissingExtra)


def test_core_only_runs_a_discharge_and_names_the_extra_for_serve():
    # a discharge that needs the real gas (200 bar: the ideal gas is 8 % off in density):
    # gas = "auto" takes the fitted EOS inside its range (air to 300 bar(a)), no CoolProp
    proc = core_only("discharge", "--p0", "200 bar(g)", "--until", "20 bar(g)", "--outlet", "d=1 mm, cd=0.8",
                     "--volume", "5 L", "--json")
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out["reached"] and out["time_s"] > 0
    assert out["gas"]["model"] == "real" and "fitted" in out["gas"]["backend"]
    line = one_error_line(core_only("serve", "--port", "0"), "web")
    assert "uvicorn" in line or "fastapi" in line


def test_core_only_calculator_and_fit_run(tmp_path):
    proc = core_only("size", "general", "--demand", "10 m3 FAD", "--dp", "1 bar", "--json")
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)
    proc = core_only("fit", "flow", str(ROOT / "examples/logs/discharge_isothermal.csv"), "--volume", "10 L",
                     "--json")
    assert proc.returncode == 0, proc.stderr
    # the synthetic log was made with C = 1.2 dm3/(s*bar) (examples/logs/truth.json); 1 %
    # is the fit's own tolerance in tests of the fits
    assert json.loads(proc.stdout)["C_m3_s_Pa"] == pytest.approx(1.2e-8, rel=0.01)


def test_core_only_names_the_extra_of_each_optional_feature(tmp_path):
    # the HTML report: plotly/Jinja2
    one_error_line(core_only("run", str(ROOT / "examples/demo.toml"), "--out", str(tmp_path / "o")), "report")
    # a sweep writes Parquet through pyarrow
    one_error_line(core_only("sweep", str(ROOT / "examples/sweep-discharge-heat.toml"), "--out",
                             str(tmp_path / "s.parquet")), "sweep")
    # a state outside the fitted EOS's range (air at 600 bar) falls back to CoolProp, and
    # gas = "real" asks for CoolProp itself
    for gas in ("auto", "real"):
        one_error_line(core_only("discharge", "--p0", "600 bar(g)", "--until", "300 bar(g)", "--outlet",
                                 "d=1 mm, cd=0.8", "--volume", "5 L", "--gas", gas), "real")
