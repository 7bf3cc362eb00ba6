"""Issue 19, items 1 and 2, from an installed wheel: the examples travel with the package, and a
core-only install runs a discharge and names the extra that ``serve`` needs.

The wheel is built the way a release is (``python -m build``: the sdist first, then the wheel
from the sdist, so both must carry ``examples/``) from a copy of the sources, and installed
into a fresh virtual environment in a temporary directory outside the repository; every
command runs there, with no ``PYTHONPATH``, so the repository cannot provide anything.

* ``test_wheel_*``: the wheel with ``--no-deps``; its dependencies are those of the test
  environment, seen through a ``.pth`` line (a plain path: the test environment's editable
  install of airtank is a ``.pth`` file there, which a plain path does not run).  The
  test asserts that ``airtank`` is imported from the fresh environment.  Honest about what
  matters here (the wheel's files: examples, templates, static files) and fast (no
  download, no compile).
* ``test_core_only_install_*``: the wheel installed by pip *with* its declared core
  dependencies and no extra, nothing borrowed: what ``pip install airtank`` gives.  pip's
  cache makes the reinstall of NumPy/SciPy/pandas quick after the first time.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import textwrap
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TIMES: dict[str, float] = {}


def _env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    env["COLUMNS"] = "200"
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    return env


def _run(cmd: list[str], cwd: Path, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    return subprocess.run(cmd, cwd=cwd, env=_env(), capture_output=True, text=True, timeout=timeout)


def _ok(proc: subprocess.CompletedProcess[str]) -> str:
    assert proc.returncode == 0, f"{proc.args}\n{proc.stdout[-2000:]}\n{proc.stderr[-3000:]}"
    return proc.stdout


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """sdist → wheel, built from a copy of the sources (the build writes egg-info next to them)."""
    t0 = time.perf_counter()
    src = tmp_path_factory.mktemp("src")
    for name in ("pyproject.toml", "setup.py", "MANIFEST.in", "README.md", "LICENSE"):
        shutil.copy2(ROOT / name, src / name)
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info")
    shutil.copytree(ROOT / "src", src / "src", ignore=ignore)
    shutil.copytree(ROOT / "examples", src / "examples", ignore=ignore)
    dist = tmp_path_factory.mktemp("dist")
    # --no-isolation: the build backend of the test environment (setuptools >= 77, in the test
    # extra), so the build downloads nothing
    _ok(_run([sys.executable, "-m", "build", "--no-isolation", "--outdir", str(dist), str(src)], src))
    sdist = next(dist.glob("airtank-*.tar.gz"))
    import tarfile

    with tarfile.open(sdist) as tf:
        names = tf.getnames()
    assert any(n.endswith("/examples/demo.toml") for n in names)
    assert any(n.endswith("/examples/logs/discharge_isothermal.csv") for n in names)
    TIMES["build"] = time.perf_counter() - t0
    return next(dist.glob("airtank-*.whl"))


def _venv(where: Path) -> Path:
    _ok(_run([sys.executable, "-m", "venv", "--without-pip", str(where)], where.parent))
    return where / "bin" / "python"


def _pip(py: Path, *args: str) -> str:
    return _ok(_run([sys.executable, "-m", "pip", "--python", str(py), *args], py.parent, timeout=900))


@pytest.fixture(scope="module")
def borrowed(tmp_path_factory, wheel) -> Path:
    """A fresh venv with the wheel (no deps) and the test environment's packages as a path."""
    t0 = time.perf_counter()
    home = tmp_path_factory.mktemp("home")
    py = _venv(home / "venv")
    _pip(py, "install", "--no-deps", "--no-index", "-q", str(wheel))
    site = Path(_ok(_run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], home))
                .strip())
    (site / "zz_test_env_deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    TIMES["venv"] = time.perf_counter() - t0
    return py


def test_wheel_carries_the_examples_and_runs_the_demo(borrowed):
    t0 = time.perf_counter()
    home = borrowed.parents[2]
    where = _ok(_run([str(borrowed), "-c", "import airtank, sys; print(airtank.__file__); "
                      "print(any('wt-' in p or p.endswith('/src') for p in sys.path))"], home)).split()
    assert where[0].startswith(str(home / "venv")) and where[1] == "False"  # the wheel's airtank, no repo
    airtank = str(borrowed.parent / "airtank")
    listing = _ok(_run([airtank, "examples"], home))
    assert "demo.toml" in listing and "case-fit-flow.toml" in listing
    assert len(listing.strip().splitlines()) == len(list((ROOT / "examples").glob("*.toml")))
    _ok(_run([airtank, "examples", "copy", "ex"], home))
    assert (home / "ex" / "logs" / "discharge_isothermal.csv").is_file()
    assert (home / "ex" / "system-demand-day.csv").is_file()
    _ok(_run([airtank, "run", "ex/demo.toml", "--out", "out"], home))
    res = json.loads((home / "out" / "results.json").read_text())
    assert res and (home / "out" / "report.html").stat().st_size > 100_000  # plotly.js inside
    # a case that reads a side file runs from the copy
    fit = json.loads(_ok(_run([airtank, "run", "ex/case-fit-flow.toml", "--out", "fit", "--json"], home)))
    assert fit
    TIMES["cli"] = time.perf_counter() - t0


def test_wheel_web_app_offers_its_examples(borrowed):
    home = borrowed.parents[2]
    script = textwrap.dedent("""
        import json
        from fastapi.testclient import TestClient
        from airtank.web.app import create_app
        app = create_app(workers=1)
        try:
            c = TestClient(app)
            out = {}
            for kind in ("system", "vehicle", "brake", "recovery", "caes", "sweep"):
                r = c.get(f"/api/workflow/{kind}")
                out[kind] = [r.status_code, r.json().get("examples"), len(r.json().get("toml", ""))]
            r = c.get("/")
            out["index"] = r.status_code
            r = c.post("/api/case/check", json={"toml": c.get("/api/workflow/brake").json()["toml"],
                                                "name": "brake-truck.toml"})
            out["check"] = r.status_code
        finally:
            app.state.pool.close()
        print(json.dumps(out))
    """)
    out = json.loads(_ok(_run([str(borrowed), "-c", script], home)).strip().splitlines()[-1])
    for kind in ("system", "vehicle", "brake", "recovery", "caes", "sweep"):
        status, examples, toml_len = out[kind]
        assert status == 200 and examples and toml_len > 50, (kind, out[kind])
    assert out["index"] == 200 and out["check"] == 200


@pytest.mark.slow
def test_core_only_install_runs_a_discharge_and_names_the_extra_for_serve(tmp_path, wheel):
    """``pip install airtank`` (the core): pip installs the declared dependencies and nothing
    of the extras; a discharge runs, ``serve`` says which extra to install."""
    t0 = time.perf_counter()
    py = _venv(tmp_path / "venv")
    _pip(py, "install", "-q", "--no-compile", str(wheel))
    freeze = _pip(py, "freeze").lower()
    for extra_pkg in ("plotly", "fastapi", "uvicorn", "coolprop", "pyarrow", "dask", "openpyxl", "jinja2"):
        assert extra_pkg not in freeze, extra_pkg
    airtank = str(py.parent / "airtank")
    out = json.loads(_ok(_run([airtank, "discharge", "--p0", "10 bar(g)", "--until", "2 bar(g)", "--outlet",
                               "C=1.2 dm3/(s*bar), b=0.45", "--volume", "50 L", "--thermal", "isothermal",
                               "--json"], tmp_path)))
    # isothermal ideal-gas blow-down through an ISO 6358 valve: the closed form of
    # airtank.sim.closed is tested to 1e-6 elsewhere; here: it ran and reached the target
    assert out["reached"] and 1.0 < out["time_s"] < 100.0
    proc = _run([airtank, "serve", "--port", "0"], tmp_path, timeout=60)
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert "pip install 'airtank[web]'" in proc.stderr
    proc = _run([airtank, "examples", "copy", "ex"], tmp_path)
    _ok(proc)
    proc = _run([airtank, "run", "ex/demo.toml", "--out", "out"], tmp_path)
    assert proc.returncode == 2 and "pip install 'airtank[report]'" in proc.stderr, proc.stderr
    TIMES["core"] = time.perf_counter() - t0
    print("packaging test times [s]:", {k: round(v, 1) for k, v in TIMES.items()})
