"""Running sweeps (issue 8): resumable Parquet output, local processes, Dask, the CLI."""

from __future__ import annotations

import json

import numpy as np
import pyarrow.parquet as pq
import pytest

from airtank.cli.main import main
from airtank.errors import InputError
from airtank.sweep import read_table, run_sweep, sweep_case

CASE = {"scenario": "charge", "p0": "0 bar(g)", "until": "6 bar(g)", "supply": "7 bar(g)",
        "inlet": "C=1.2 dm3/(s*bar), b=0.45", "volume": "50 L", "thermal": "adiabatic", "gas": "ideal"}
VARY = ["volume=5 L..5 m3:30:log", "inlet.C=0.5..20 dm3/(s*bar):20:log"]


def _sw(**kw):
    return sweep_case(CASE, vary=VARY, **kw)


def test_interrupted_sweep_resumes_without_duplicates_or_gaps(tmp_path):
    out = tmp_path / "r.parquet"
    sw = _sw()
    s1 = run_sweep(sw, out, chunk=70, progress=False, max_chunks=3)  # "interrupted" after 3 chunks
    assert not s1["complete"] and s1["chunks"]["done"] == 3
    # a chunk that was being written when the process died: left as a temporary file
    (out / ".part-000005.parquet.tmp").write_bytes(b"garbage")
    s2 = run_sweep(sw, out, chunk=70, progress=False)
    assert s2["complete"] and s2["chunks"]["skipped"] == 3 and s2["chunks"]["computed"] == 6
    assert not list(out.glob("*.tmp"))
    tab = read_table(out)
    assert tab.column("case").to_pylist() == list(range(600))
    ref = run_sweep(sw, tmp_path / "ref.parquet", progress=False)
    np.testing.assert_array_equal(read_table(tmp_path / "ref.parquet").column("time_s").to_numpy(),
                                  tab.column("time_s").to_numpy())
    assert ref["counts"] == {"cases": 600, "ok": 600, "failed": 0, "closed_form": 600, "engine": 0}
    # a rerun of a finished sweep computes nothing
    s3 = run_sweep(sw, out, chunk=70, progress=False)
    assert s3["chunks"]["computed"] == 0 and s3["outputs"]["time_s"] == s2["outputs"]["time_s"]


def test_resume_refuses_another_sweep_or_chunk(tmp_path):
    out = tmp_path / "r.parquet"
    run_sweep(_sw(), out, chunk=100, progress=False, max_chunks=1)
    other = sweep_case(CASE, vary=["volume=5 L..5 m3:31:log"])
    with pytest.raises(InputError, match="holds a different sweep") as e:
        run_sweep(other, out, progress=False)
    assert e.value.param == "out"
    with pytest.raises(InputError, match="same chunk size"):
        run_sweep(_sw(), out, chunk=50, progress=False)
    s = run_sweep(other, out, progress=False, overwrite=True)
    assert s["complete"] and s["counts"]["cases"] == 31
    foreign = tmp_path / "foreign.parquet"
    foreign.mkdir()
    (foreign / "x.txt").write_text("keep me")
    for ow in (False, True):  # never resumed into, never deleted
        with pytest.raises(InputError, match="not a sweep output"):
            run_sweep(other, foreign, progress=False, overwrite=ow)
    assert (foreign / "x.txt").read_text() == "keep me"


def test_summary_statistics_and_csv(tmp_path):
    s = run_sweep(_sw(), tmp_path / "r.csv", progress=False)
    import pandas as pd

    df = pd.read_csv(tmp_path / "r.csv")
    assert len(df) == 600 and list(df["case"]) == list(range(600))
    st = s["outputs"]["time_s"]
    assert st["min"] == pytest.approx(df["time_s"].min(), rel=1e-12)
    assert st["p50"] == pytest.approx(df["time_s"].median(), rel=1e-12)
    assert st["max"] == pytest.approx(df["time_s"].max(), rel=1e-12)
    assert s["timing"]["cases_per_s"] > 0
    with pytest.raises(InputError, match=r"\.parquet"):
        run_sweep(_sw(), tmp_path / "r.xlsx", progress=False)


def test_progress_bar_on_stderr(tmp_path, capsys):
    run_sweep(_sw(), tmp_path / "r.parquet", chunk=200, progress=True)
    err = capsys.readouterr().err
    assert "600/600" in err and "sweep" in err


def test_local_processes_give_the_same_table(tmp_path):
    case = {**CASE, "thermal": "heat-transfer", "until": "3 bar(g)", "inlet": "d=2 mm, cd=0.8"}
    sw = sweep_case(case, vary=["volume=10,20 L", "T_supply=20,40 degC"])
    run_sweep(sw, tmp_path / "a.parquet", chunk=1, progress=False)
    s = run_sweep(sw, tmp_path / "b.parquet", chunk=1, workers=2, progress=False)
    assert s["backend"] == "processes x2" and s["counts"]["engine"] == 4
    a = read_table(tmp_path / "a.parquet")
    b = read_table(tmp_path / "b.parquet")
    assert a.equals(b)
    t = a.column("time_s").to_numpy()
    assert t[1] > t[0] * 0.5 and t[2] > t[0]  # bigger tank: longer (hot supply: a little shorter)


def test_dask_local_cluster_gives_the_same_table(tmp_path):
    distributed = pytest.importorskip("distributed")
    sw = sweep_case(CASE, vary=VARY, sample="monte-carlo:3", dist=["inlet.b=uniform(0.3, 0.5)"])
    run_sweep(sw, tmp_path / "local.parquet", chunk=500, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False, protocol="tcp",
                                  dashboard_address=None) as cluster:
        addr = cluster.scheduler_address  # tcp://127.0.0.1:PORT
        s = run_sweep(sw, tmp_path / "dask.parquet", chunk=500, progress=False,
                      scheduler="dask://" + addr.removeprefix("tcp://"))
    assert s["backend"].startswith("dask dask://") and s["complete"]
    assert read_table(tmp_path / "local.parquet").equals(read_table(tmp_path / "dask.parquet"))
    with pytest.raises(InputError, match="use dask://HOST:PORT") as e:
        run_sweep(sw, tmp_path / "x.parquet", scheduler="http://nowhere", progress=False)
    assert e.value.param == "scheduler"


def _case_file(tmp_path, extra=""):
    p = tmp_path / "case.toml"
    p.write_text('scenario = "discharge"\np0 = "10 bar(g)"\nuntil = "1 bar(g)"\n'
                 'outlet = "C=2 dm3/(s*bar), b=0.3"\nvolume = "50 L"\nthermal = "isothermal"\n'
                 'gas = "ideal"\n' + extra)
    return p


def test_cli_sweep_json_and_chart(tmp_path, capsys):
    case = _case_file(tmp_path)
    out = tmp_path / "o.parquet"
    chart = tmp_path / "c.html"
    rc = main(["sweep", str(case), "--vary", "volume=10..1000 L:12:log", "--vary", "outlet.C=1..4 dm3/(s*bar):5",
               "--out", str(out), "--chart", str(chart), "--no-progress", "--json"])
    assert rc == 0
    d = json.loads(capsys.readouterr().out)
    assert d["counts"]["cases"] == 60 and d["counts"]["closed_form"] == 60
    assert set(d["outputs"]["time_s"]) >= {"min", "p5", "p50", "p95", "max"}
    assert d["timing"]["cases_per_s"] > 0
    assert chart.read_text().count("contour") > 0
    t = pq.read_table(out).to_pandas()
    assert {"volume_m3", "outlet_C_m3_s_Pa", "time_s", "error", "closed_form"} <= set(t.columns)
    rc = main(["sweep", str(case), "--vary", "volume=10..1000 L:12:log", "--vary", "outlet.C=1..4 dm3/(s*bar):5",
               "--out", str(out), "--no-progress"])
    assert rc == 0 and "(1 resumed, 0 computed)" in capsys.readouterr().out


def test_cli_sweep_case_table_and_monte_carlo(tmp_path, capsys):
    case = _case_file(tmp_path, '[sweep]\nsample = "monte-carlo:200"\ndist = ["outlet.b=uniform(0.25, 0.35)"]\n'
                      'seed = 3\n')
    rc = main(["sweep", str(case), "--out", str(tmp_path / "mc.parquet"), "--no-progress", "--json",
               "--chart", str(tmp_path / "h.html")])
    assert rc == 0
    d = json.loads(capsys.readouterr().out)
    assert d["sweep"]["sample"] == {"method": "monte-carlo", "n": 200, "seed": 3}
    lo, hi = d["outputs"]["time_s"]["min"], d["outputs"]["time_s"]["max"]
    assert 0 < lo < hi < 1.2 * lo  # b from 0.25 to 0.35 changes the time by a few per cent


@pytest.mark.parametrize(("args", "opt"), [
    (["--vary", "volume=10..20 L"], "--vary"),
    (["--vary", "volume=1,2 L", "--workers", "0"], "--workers"),
    (["--sample", "monte-carlo:x"], "--sample"),
    (["--vary", "volume=1,2 L", "--scheduler", "ftp://x"], "--scheduler"),
])
def test_cli_bad_input_one_line_exit_2(tmp_path, capsys, args, opt):
    case = _case_file(tmp_path)
    rc = main(["sweep", str(case), "--out", str(tmp_path / "o.parquet"), "--no-progress", *args])
    err = capsys.readouterr().err
    assert rc == 2
    assert err.startswith(f"error: {opt}: ") and err.count("\n") == 1


def test_cli_missing_case_file(tmp_path, capsys):
    rc = main(["sweep", str(tmp_path / "nope.toml"), "--out", str(tmp_path / "o.parquet")])
    assert rc == 2 and "does not exist" in capsys.readouterr().err


@pytest.mark.parametrize("name", ["sweep-charge-grid.toml", "sweep-discharge-mc.toml", "sweep-discharge-heat.toml"])
def test_examples_load_and_run(name):
    from pathlib import Path

    from airtank.sweep import build_sweep, evaluate, load_case

    path = Path(__file__).resolve().parents[1] / "examples" / name
    sw = build_sweep(load_case(path))
    cols = evaluate(sw, 0, 2)
    assert all(e is None for e in cols["error"]) and np.isfinite(cols["time_s"]).all()
    assert cols["closed_form"].all() == ("heat" not in name)


def test_summary_counts_failed_cases_apart(tmp_path):
    sw = sweep_case(CASE, vary=["until=3..9 bar(g):4"])  # the last two are above the supply
    s = run_sweep(sw, tmp_path / "r.parquet", progress=False)
    assert s["counts"] == {"cases": 4, "ok": 2, "failed": 2, "closed_form": 2, "engine": 0}
    assert s["first_error"]["case"] == 2 and "never reaches it" in s["first_error"]["error"]
    t = read_table(tmp_path / "r.parquet")
    assert t.column("time_s").null_count == 2  # nulls, not NaN
