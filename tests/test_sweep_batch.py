"""Sweep batches (issue 8): the closed-form batch equals the single-run engine, grids,
sampling, index boxes and per-case errors."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import airtank
from airtank.errors import InputError
from airtank.sim import closed
from airtank.sweep import evaluate, parse_dist, parse_sample, parse_vary, sweep_case
from airtank.sweep.batch import boxes, case_kwargs

DIS = {"scenario": "discharge", "p0": "10 bar(a)", "until": "1.5 bar(a)", "back": "1 bar(a)",
       "outlet": "C=1 dm3/(s*bar), b=0.4", "volume": "50 L", "gas": "ideal"}
CHG = {"scenario": "charge", "p0": "1 bar(a)", "until": "7.9 bar(a)", "supply": "8 bar(a)",
       "inlet": "C=1 dm3/(s*bar), b=0.4", "volume": "50 L", "gas": "ideal"}


@pytest.mark.parametrize(("base", "thermal", "n"), [
    (DIS, "isothermal", None), (DIS, "adiabatic", None), (DIS, "polytropic", 1.25),
    (CHG, "isothermal", None), (CHG, "adiabatic", None), (CHG, "polytropic", 1.25),
])
def test_closed_batch_equals_engine_loop(base, thermal, n):
    case = {**base, "thermal": thermal, **({"n": n} if n else {})}
    port = "outlet" if base is DIS else "inlet"
    vary = ["volume=10..100 L:2", f"{port}.b=0.2,0.6"] if n is None else ["volume=10..100 L:2"]
    sw = sweep_case(case, vary=vary)
    batch = evaluate(sw)
    assert batch["closed_form"].all()
    for i in range(sw.n_cases):
        fn = airtank.discharge if base is DIS else airtank.charge
        r = fn(**case_kwargs(sw, i)).to_dict(series=False)
        # 1e-6: the engine (DOP853, rtol 1e-10, laminar band as events) agrees with the
        # closed forms to ~2e-7 (issue 2's criterion); states to 1e-8
        assert batch["time_s"][i] == pytest.approx(r["time_s"], rel=1e-6)
        assert batch["T_end_K"][i] == pytest.approx(r["final"]["T_K"], rel=1e-8)
        assert batch["m_end_kg"][i] == pytest.approx(r["final"]["m_kg"], rel=1e-8)
        assert batch["T_max_K"][i] == pytest.approx(r["T_max_K"], rel=1e-8)
        assert batch["T_min_K"][i] == pytest.approx(r["T_min_K"], rel=1e-8)


@settings(max_examples=8, deadline=None)
@given(p0=st.floats(3.0, 40.0), frac=st.floats(0.05, 0.8), V=st.floats(0.005, 2.0),
       C=st.floats(0.2, 20.0), b=st.floats(0.1, 0.7), thermal=st.sampled_from(["isothermal", "adiabatic"]))
def test_random_discharge_batch_equals_single_run(p0, frac, V, C, b, thermal):
    until = 1.0 + (p0 - 1.0) * frac
    case = {**DIS, "p0": f"{p0!r} bar(a)", "until": f"{until!r} bar(a)", "volume": f"{V!r} m3",
            "outlet": f"C={C!r} dm3/(s*bar), b={b!r}", "thermal": thermal}
    sw = sweep_case(case, vary=[f"volume={V!r},{2 * V!r} m3"])
    batch = evaluate(sw)
    r = airtank.discharge(**case_kwargs(sw, 1))
    assert batch["time_s"][1] == pytest.approx(r.time_s, rel=1e-6)
    assert batch["time_s"][1] == pytest.approx(2 * batch["time_s"][0], rel=1e-12)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(0.01, 0.99), min_size=3, max_size=3), st.floats(1.0, 1.4),
       st.integers(1, 5), st.integers(1, 5))
def test_random_grid_batch_equals_scalar_loop(bs, n, nv, nc):
    case = {**CHG, "thermal": "polytropic", "n": n}
    sw = sweep_case(case, vary=[f"volume=5 L..5 m3:{nv}:log", f"inlet.C=0.3..30 dm3/(s*bar):{nc}:log",
                                "inlet.b=" + ",".join(repr(b) for b in bs)])
    batch = evaluate(sw)
    for i in range(sw.n_cases):
        kw = case_kwargs(sw, i)
        comp = airtank.component(kw["inlet"], "inlet")
        # the control-volume polytrope: dp/dt = n R T_s q_in/V
        ref = closed.charge_time(1e5, 7.9e5, 8e5, kw["volume"], comp.C, comp.b, 293.15, 293.15, n,
                                 model="control-volume")
        assert batch["time_s"][i] == pytest.approx(ref, rel=1e-12)


@given(st.lists(st.integers(1, 5), min_size=1, max_size=4), st.data())
def test_boxes_cover_the_range_in_order(dims, data):
    dims = tuple(dims)
    total = int(np.prod(dims))
    a = data.draw(st.integers(0, total))
    b = data.draw(st.integers(a, total))
    seen = []
    strides = [int(np.prod(dims[k + 1:])) for k in range(len(dims))]
    for prefix, j, lo, hi in boxes(a, b, dims):
        base = sum(p * strides[k] for k, p in enumerate(prefix))
        for x in range(lo, hi):
            for rest in range(strides[j]):
                seen.append(base + x * strides[j] + rest)
    assert seen == list(range(a, b))


def test_grid_order_and_columns():
    sw = sweep_case({**DIS, "thermal": "isothermal"}, vary=["p0=6..10 bar(a):3", "volume=10,20 L"])
    cols = evaluate(sw)
    assert cols["case"].tolist() == list(range(6))
    np.testing.assert_allclose(cols["p0_Pa"], np.repeat([6e5, 8e5, 10e5], 2))
    np.testing.assert_allclose(cols["volume_m3"], np.tile([0.01, 0.02], 3))
    np.testing.assert_allclose(cols["time_s"][1::2] / cols["time_s"][::2], 2.0, rtol=1e-13)


def test_invalid_corners_are_rows_with_errors_not_nan_results():
    # until = 8 bar(a) is above p0 = 6 bar(a) in part of the grid
    sw = sweep_case({**DIS, "thermal": "isothermal", "until": "8 bar(a)"}, vary=["p0=6..12 bar(a):4"])
    cols = evaluate(sw)
    err = cols["error"]
    assert err[0].startswith("until 8 bar(a) is not between the back pressure 1 and p0 6 bar(a)")
    assert err[1].startswith("until 8 bar(a) is not between")  # p0 = 8: not strictly above
    assert err[2] is None and err[3] is None
    assert np.isnan(cols["time_s"][:2]).all() and np.isfinite(cols["time_s"][2:]).all()


def test_words_axis_mixes_closed_form_and_engine():
    sw = sweep_case({**DIS, "volume": "20 L", "outlet": "d=3 mm, cd=0.84"},
                    vary=["thermal=isothermal,heat-transfer"])
    cols = evaluate(sw)
    assert cols["closed_form"].tolist() == [True, False]
    assert cols["thermal"] == ["isothermal", "heat-transfer"]
    r = airtank.discharge(**case_kwargs(sw, 1))
    assert cols["time_s"][1] == r.time_s  # the engine case is the single run itself
    assert cols["time_s"][1] > cols["time_s"][0] * 0.5


@pytest.mark.slow  # the CoolProp import alone takes 2–10 s on the shared machine
def test_gas_auto_sends_high_pressure_cases_to_the_real_gas_engine():
    pytest.importorskip("CoolProp")
    case = {**DIS, "gas": "auto", "thermal": "isothermal", "p0": "5 bar(a)", "until": "4 bar(a)",
            "volume": "5 L", "outlet": "C=5 dm3/(s*bar), b=0.4"}
    sw = sweep_case(case, vary=["p0=5,40 bar(a)"])  # ideal within 0.5 % at 5 bar, not at 40
    cols = evaluate(sw)
    assert cols["closed_form"].tolist() == [True, False]
    assert np.isfinite(cols["time_s"]).all()


def test_orifice_diameter_axis_scales_C():
    sw = sweep_case({**DIS, "thermal": "isothermal", "outlet": "d=2 mm, cd=0.8"}, vary=["outlet.d=2,4 mm"])
    cols = evaluate(sw)
    # C ∝ d²: four times the conductance, a quarter of the time
    assert cols["time_s"][1] == pytest.approx(cols["time_s"][0] / 4, rel=1e-12)
    assert "d=0.004 m" in case_kwargs(sw, 1)["outlet"]


def test_monte_carlo_reproducible_and_chunk_independent():
    case = {**DIS, "thermal": "polytropic", "n": 1.3}
    kw = {"vary": ["volume=20,50 L"], "sample": "monte-carlo:300",
          "dist": ["outlet.b=normal(0.4, 0.02)", "n=triangular(1.2, 1.3, 1.4)"], "seed": 4}
    a = evaluate(sweep_case(case, **kw))
    sw = sweep_case(case, **kw)
    parts = [evaluate(sw, s, min(s + 77, sw.n_cases)) for s in range(0, sw.n_cases, 77)]
    np.testing.assert_array_equal(a["time_s"], np.concatenate([p["time_s"] for p in parts]))
    # common random numbers: each grid point sees the same draws
    np.testing.assert_array_equal(a["outlet_b"][:300], a["outlet_b"][300:])
    b = a["outlet_b"][:300]
    assert abs(b.mean() - 0.4) < 4 * 0.02 / np.sqrt(300)  # 4 sigma of the mean
    other = evaluate(sweep_case(case, **{**kw, "seed": 5}))
    assert not np.array_equal(other["outlet_b"], a["outlet_b"])


def test_latin_hypercube_strata():
    sw = sweep_case({**DIS, "thermal": "isothermal"}, sample="lhs:50", dist=["volume=uniform(10, 60) L"])
    v = np.sort(evaluate(sw)["volume_m3"])
    k = np.floor((v - 0.010) / 0.001).astype(int)  # one draw in each of the 50 strata
    assert k.tolist() == list(range(50))


def test_parse_vary_forms():
    assert parse_vary("volume=10..1000 L:3:log").values.tolist() == pytest.approx([0.01, 0.1, 1.0], rel=1e-12)
    assert parse_vary("T0=20..40 degC:3").values.tolist() == pytest.approx([293.15, 303.15, 313.15])
    assert parse_vary("outlet.C=1,2 dm3/(s*bar)").values.tolist() == pytest.approx([1e-8, 2e-8])
    assert parse_vary("thermal=Isothermal,adiabatic").values == ["isothermal", "adiabatic"]
    assert parse_vary("p0=5 bar(g)..700 kPa(g):2").values.tolist() == pytest.approx([601325.0, 801325.0])
    d = parse_dist("p0=normal(7, 0.1) bar(g)")
    assert d.args == pytest.approx((801325.0, 1e4))
    assert parse_sample("mc:10") == ("monte-carlo", 10)


@pytest.mark.parametrize(("text", "match"), [
    ("volume", "write NAME=START"),
    ("volume=10..20 L", "START..STOP:N"),
    ("volume=10..20 L:x", "not a whole number"),
    ("volume=0..20 L:3:log", "positive bounds"),
    ("colour=1,2", "cannot vary 'colour'"),
    ("outlet.q=1,2", "component keys"),
    ("p0=5..10 bar:3", "gauge"),
    ("thermal=a..b:2", "takes a list"),
])
def test_bad_vary_is_an_input_error(text, match):
    with pytest.raises(InputError, match=match) as e:
        parse_vary(text)
    assert e.value.param == "vary"


@pytest.mark.parametrize(("text", "match"), [
    ("outlet.b=normal(0.4)", "takes 2 arguments"),
    ("outlet.b=gamma(1, 2)", "unknown distribution"),
    ("n=uniform(2, 1)", "LO < HI"),
    ("thermal=uniform(1, 2)", "only numeric"),
    ("volume 10 L", "write NAME=KIND"),
])
def test_bad_dist_is_an_input_error(text, match):
    with pytest.raises(InputError, match=match):
        parse_dist(text)


def test_bad_sweeps_are_input_errors():
    with pytest.raises(InputError, match="needs --sample"):
        sweep_case(DIS, dist=["outlet.b=uniform(0.3, 0.5)"])
    with pytest.raises(InputError, match="needs at least one --dist"):
        sweep_case(DIS, sample="monte-carlo:5")
    with pytest.raises(InputError, match="varied or sampled twice"):
        sweep_case(DIS, vary=["volume=1,2 L", "volume=3,4 L"])
    with pytest.raises(InputError, match="scenario"):
        sweep_case({"p0": "1 bar(a)"})
    with pytest.raises(InputError, match="unknown key 'colour'"):
        sweep_case({**DIS, "colour": "red"})
    with pytest.raises(InputError, match="has no d="):
        evaluate(sweep_case({**DIS, "thermal": "isothermal"}, vary=["outlet.d=2,3 mm"]))
