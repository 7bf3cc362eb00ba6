"""Sweeps route ideal-gas single-tank cases without a closed form (heat transfer, nozzles,
m ≠ ½, vessels) to the batched engine: same table as the single-run engine, per case."""

from __future__ import annotations

import re

import numpy as np
import pytest

from airtank.sweep import evaluate, run_sweep, sweep_case
from airtank.sweep.batch import is_batchable, is_closed_form
from airtank.sweep.run import default_chunk

DIS = {"scenario": "discharge", "p0": "10 bar(a)", "until": "2 bar(a)", "back": "1 bar(a)",
       "outlet": "d=5 mm, cd=0.8", "volume": "50 L", "gas": "ideal"}
CHG = {"scenario": "charge", "p0": "1 bar(a)", "until": "7 bar(a)", "supply": "8 bar(a)",
       "inlet": "C=1 dm3/(s*bar), b=0.3, m=0.6", "vessel": "D=0.3 m, L=0.7 m", "thermal": "heat-transfer"}

OUT = ("time_s", "p_end_Pa", "T_end_K", "m_end_kg", "T_min_K", "T_max_K")


def _strip(e):
    return None if e is None else re.sub(r"^--\w+: ", "", e)


def _same_as_engine(sw, rel=1e-6, monkeypatch=None, batched=True):
    calls = []
    if monkeypatch is not None:
        from airtank.sim import batch as sb

        for name in ("batch_discharge", "batch_charge"):
            fn = getattr(sb, name)
            monkeypatch.setattr(sb, name, lambda *a, _fn=fn, **k: calls.append(1) or _fn(*a, **k))
    a = evaluate(sw)
    if monkeypatch is not None:
        assert bool(calls) == batched
    b = evaluate(sw, engine_only=True)
    for k in OUT:
        x, y = np.asarray(a[k]), np.asarray(b[k])
        np.testing.assert_array_equal(np.isfinite(x), np.isfinite(y))
        ok = np.isfinite(x)
        # 1e-6: the criterion for time and state; T_min/T_max: the engine takes them
        # over its 400 samples, the batch over every step's interpolant (measured 2e-6)
        np.testing.assert_allclose(x[ok], y[ok], rtol=1e-5 if k in ("T_min_K", "T_max_K") else rel)
    assert [_strip(e) for e in a["error"]] == [_strip(e) for e in b["error"]]
    return a


@pytest.mark.slow
def test_heat_transfer_grid_equals_engine_loop(monkeypatch):
    sw = sweep_case(DIS, vary=["volume=10..1000 L:4", "outlet.d=3..30 mm:3", "thermal=heat-transfer,adiabatic"])
    assert is_batchable(sw, "heat-transfer", "ideal") and not is_closed_form(sw, "heat-transfer", "ideal")
    a = _same_as_engine(sw, monkeypatch=monkeypatch)
    assert a["closed_form"].tolist() == [False, True] * 12  # the thermal axis varies fastest
    assert a["batched"].tolist() == [True, False] * 12


@pytest.mark.slow
def test_nozzle_with_invalid_corners_and_auto_gas():
    # until outside (back, p0) in two corners: rows with the API's message, no numbers
    sw = sweep_case({**DIS, "outlet": "nozzle, d=5 mm, cd=0.8", "gas": "auto"},
                    vary=["volume=10..1000 L:3", "outlet.cd=0.6,0.9", "until=0.5..9 bar(a):4"])
    a = _same_as_engine(sw)
    assert sum(e is not None for e in a["error"]) == 6
    # 40 bar(a): auto chooses the real gas for these: the engine runs them
    hp = sweep_case({**DIS, "p0": "40 bar(a)", "gas": "auto", "thermal": "heat-transfer"},
                    vary=["volume=10..1000 L:3", "until=2,30 bar(a)", "outlet.cd=0.6,0.9"])
    with pytest.MonkeyPatch.context() as mp:
        _same_as_engine(hp, monkeypatch=mp, batched=False)


@pytest.mark.slow
def test_charge_vessel_subsonic_index_and_h_out(monkeypatch):
    sw = sweep_case(CHG, vary=["inlet.b=0.2,0.5", "T0=10..30 degC:2", "h_out=0,5,50"])
    _same_as_engine(sw, monkeypatch=monkeypatch)


def test_polytropic_m_not_half_and_too_short_t_max(monkeypatch):
    sw = sweep_case({**DIS, "outlet": "C=1 dm3/(s*bar), b=0.4, m=0.7", "thermal": "polytropic", "n": "1.2"},
                    vary=["volume=10..100 L:4", "t_max=1,1000 s"])
    assert not is_closed_form(sw, "polytropic", "ideal")
    a = _same_as_engine(sw, monkeypatch=monkeypatch)
    errs = [e for e in a["error"] if e is not None]
    assert len(errs) == 4 and all("did not reach until = 2 bar(a) within t_max = 1 s" in e for e in errs)


def test_condensing_cases_get_the_engine_message():
    sw = sweep_case({**DIS, "p0": "40 bar(a)", "until": "1.5 bar(a)", "thermal": "adiabatic", "ambient": "20 degC",
                     "outlet": "nozzle, d=5 mm, cd=0.8"}, vary=["T0=200..290 K:8"])
    a = _same_as_engine(sw)
    assert "liquid or condensing" in a["error"][0] and a["error"][-1] is None


def test_small_blocks_stay_with_the_engine_and_chunks_grow():
    sw = sweep_case({**DIS, "thermal": "heat-transfer"}, vary=["volume=10..100 L:2"])
    b = evaluate(sw, engine_only=True)
    a = evaluate(sw)
    assert a["time_s"].tolist() == b["time_s"].tolist()  # 2 cases: single runs
    big = sweep_case({**DIS, "thermal": "heat-transfer"}, vary=["volume=10..100 L:100", "p0=5..10 bar(a):100"])
    assert default_chunk(big) == 5000
    rt = sweep_case({**DIS, "thermal": "heat-transfer"}, vary=["rtol=1e-8,1e-10"])
    assert rt.axes[0].values.tolist() == [1e-8, 1e-10]  # exponent form is a number, not "1 e-10"
    assert not is_batchable(rt, "heat-transfer", "ideal")
    real = sweep_case({**DIS, "thermal": "heat-transfer", "gas": "real"})
    assert not is_batchable(real, "heat-transfer", "real")
    net = sweep_case({**DIS, "outlet": "d=3 mm; d=4 mm"})
    assert not is_batchable(net, "heat-transfer", "ideal")


def test_run_sweep_end_to_end(tmp_path):
    sw = sweep_case({**DIS, "thermal": "heat-transfer"}, vary=["volume=10..1000 L:8", "outlet.d=3..30 mm:4"])
    summ = run_sweep(sw, tmp_path / "ht.parquet", progress=False)
    assert summ["counts"]["cases"] == 32 and summ["counts"]["failed"] == 0
    import pyarrow.parquet as pq

    tab = pq.read_table(tmp_path / "ht.parquet").to_pandas()
    assert np.isfinite(tab["time_s"]).all() and tab["batched"].all()
    b = evaluate(sw, engine_only=True)
    np.testing.assert_allclose(tab.sort_values("case")["time_s"].to_numpy(), b["time_s"], rtol=1e-6)
