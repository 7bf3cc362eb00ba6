"""The compiled kernel (issue 13, airtank.sim._compiled) against the reference Python path.

The compiled loop replicates SciPy's DOP853 (initial step, error norm, controller, dense
output, events) on the same functions, so the two paths take the same steps: their traces
must agree to rounding.  Tolerance 1e-6 relative (the issue's "same traces to 1e-6"); in
practice they agree to ~1e-11, the rounding of a few hundred steps.  The reference is the
engine's own default (rtol 1e-10), not a tighter one, because the steps are the same.

Compile time: the first run of a (gas, component) pair compiles for 10–25 s; Numba's cache
makes every later process load it in ~1 s.  Two pairs are compiled here (fitted EOS +
nozzle, ideal gas + ISO 6358), once per module.
"""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest

from airtank.errors import InputError
from airtank.flow.components import ISO6358, Nozzle, Orifice
from airtank.gas import get_gas
from airtank.gas.fast import FastGas
from airtank.sim import engine_choice
from airtank.sim.engine import Link, Network, Reservoir, Stop, TankNode, run
from airtank.sim.tank import Vessel

numba = pytest.importorskip("numba")

VES = Vessel(0.3, 0.05 / (math.pi * 0.3**2 / 4.0), 0.005, "horizontal", "steel")


def _blowdown(gas, thermal):
    # the benchmark case (benchmarks/bench_engine.py): 50 L, 10 bar(a) -> 1.5 bar(a), 3 mm nozzle
    return Network([TankNode(VES.V, 10e5, 293.15, VES, Tw0=293.15)], [Reservoir(101325.0, 293.15)],
                   [Link(0, 1, Nozzle(0.003, 0.84))], gas, thermal, None, 293.15, 5.0), Stop(0, 1.5e5)


def _charge(gas, thermal):
    # a heat-transfer charge through an orifice (inlet jet, choked then subsonic)
    return Network([TankNode(VES.V, 1.2e5, 293.15, VES, Tw0=293.15)], [Reservoir(8e5, 300.0)],
                   [Link(1, 0, Orifice(0.002, 0.8))], gas, thermal, None, 293.15, 5.0), Stop(0, 6e5)


CASES = {
    "blowdown-fast-ht": lambda: _blowdown(FastGas("air"), "heat-transfer"),
    "blowdown-fast-ad": lambda: _blowdown(FastGas("air"), "adiabatic"),
    "charge-ideal-ht": lambda: _charge(get_gas("air", "ideal"), "heat-transfer"),
    "charge-ideal-ad": lambda: _charge(get_gas("air", "ideal"), "adiabatic"),
}


@pytest.fixture(scope="module")
def runs():
    out = {}
    for name, make in CASES.items():
        net, stop = make()
        out[name] = (run(net, 1e4, stop, engine="compiled"), run(net, 1e4, stop, engine="python"))
    return out


@pytest.mark.parametrize("name", list(CASES))
def test_compiled_traces_equal_the_reference(runs, name):
    c, p = runs[name]
    assert c.status.startswith("DOP853 (compiled")
    assert not p.status.startswith("DOP853 (compiled")
    assert c.stopped and p.stopped
    assert abs(c.t[-1] / p.t[-1] - 1.0) < 1e-6
    ts = np.linspace(0.0, p.t[-1], 301)
    a, b = c.sol(ts), p.sol(ts)
    for k in range(3):  # m, T, Tw
        assert np.max(np.abs(a[k] - b[k]) / np.abs(b[k])) < 1e-6
    # the cumulative balances (H_in, H_out, Q, m_in, m_out) on their own scale
    for k in range(3, 8):
        assert np.max(np.abs(a[k] - b[k])) <= 1e-6 * max(np.max(np.abs(b[k])), 1e-12)
    # the same events (choked/subsonic switch, laminar band, stop) at the same times
    assert [len(e) for e in c.t_events] == [len(e) for e in p.t_events]
    for ec, ep in zip(c.t_events, p.t_events, strict=True):
        assert np.allclose(ec, ep, rtol=1e-6, atol=0.0)
    # and the same steps (the loop is SciPy's DOP853, step for step)
    assert c.rhs_calls == p.rhs_calls and len(c.t) == len(p.t)


def test_whole_discharge_through_the_api_equals_the_reference(runs, monkeypatch):
    import airtank

    kw = dict(p0=10e5, until=1.5e5, back=101325.0, outlet="nozzle, d=3 mm, cd=0.84",
              vessel=f"D=0.3 m, L={VES.L} m, wall=0.005 m, orientation=horizontal, material=steel",
              thermal="heat-transfer", T0=293.15, ambient=293.15, gas=FastGas("air"), h_out=5.0)
    monkeypatch.setenv("AIRTANK_ENGINE", "compiled")
    rc = airtank.discharge(**kw)
    monkeypatch.setenv("AIRTANK_ENGINE", "python")
    rp = airtank.discharge(**kw)
    assert abs(rc.time_s / rp.time_s - 1.0) < 1e-6
    assert abs(rc.T[0].min() / rp.T[0].min() - 1.0) < 1e-6
    assert [ph["regime"] for ph in rc.phases] == [ph["regime"] for ph in rp.phases]


def test_models_outside_the_coverage_run_the_python_path():
    net, stop = _blowdown(get_gas("air", "ideal"), "isothermal")
    r = run(net, 1e4, stop, engine="compiled")
    assert not r.status.startswith("DOP853 (compiled") and r.stopped
    net2 = Network([TankNode(0.05, 10e5, 293.15)], [Reservoir(1e5, 293.15)],
                   [Link(0, 1, ISO6358(1e-8, 0.4, dp_crack=1e4))], get_gas("air", "ideal"), "adiabatic")
    from airtank.sim import _compiled

    assert "cracking" in _compiled.supports(net2)
    assert "equilibrium" in _compiled.supports(net, equilibrium=True)


def test_engine_choice_policy(monkeypatch):
    net, _stop = _blowdown(FastGas("air"), "adiabatic")
    monkeypatch.delenv("AIRTANK_ENGINE", raising=False)
    assert engine_choice.choose(net, engine="python") is False
    assert engine_choice.choose(net, engine="compiled") is True
    assert engine_choice.choose(net) is False  # auto: the Python path for a single run
    monkeypatch.setenv("AIRTANK_ENGINE", "compiled")
    assert engine_choice.choose(net) is True
    with pytest.raises(InputError, match="unknown engine"):
        engine_choice.resolve("fortran")
    monkeypatch.setenv("AIRTANK_ENGINE", "python")
    assert engine_choice.choose(net) is False


def test_without_numba_the_python_path_runs(monkeypatch):
    # a process without numba: the Python path runs, "compiled" says what to install
    net, stop = _blowdown(get_gas("air", "ideal"), "adiabatic")
    monkeypatch.delenv("AIRTANK_ENGINE", raising=False)
    monkeypatch.delitem(sys.modules, "numba")
    monkeypatch.setattr(engine_choice, "numba_available", lambda: False)
    assert engine_choice.choose(net) is False
    with pytest.raises(InputError, match=r"pip install 'airtank\[fast\]'"):
        engine_choice.choose(net, engine="compiled")
    r = run(net, 1e4, stop)
    assert r.stopped and not r.status.startswith("DOP853 (compiled")


def test_a_replaced_law_runs_the_python_path(monkeypatch):
    # the kernel compiles the functions themselves; a law replaced at run time (a patch, a
    # diagnostic) is only read by the Python path, so the run goes there
    from airtank.sim import _compiled, physics

    net, stop = _blowdown(FastGas("air"), "heat-transfer")
    assert _compiled.supports(net) is None
    monkeypatch.setattr(physics, "h_inner_jets", lambda *a: 0.0)
    assert "h_inner_jets" in _compiled.supports(net)
    r = run(net, 1e4, stop, engine="compiled")
    assert not r.status.startswith("DOP853 (compiled")


def test_dense_solution_scalar_and_array_calls_agree(runs):
    c, _p = runs["blowdown-fast-ht"]
    ts = np.array([0.0, 1.234, 40.0, c.t[5], c.t[-1]])
    Y = c.sol(ts)
    for k, t in enumerate(ts):
        assert np.array_equal(c.sol(float(t)), Y[:, k])


# -- the compiled batch (sim._compiled_batch) against the NumPy batch -----------------------
def _batch_cases(n=60, seed=3):
    rng = np.random.default_rng(seed)
    p0 = np.exp(rng.uniform(np.log(2e5), np.log(40e5), n))
    return dict(p0=p0, V=np.exp(rng.uniform(np.log(5e-3), np.log(5.0), n)),
                d=np.exp(rng.uniform(np.log(3e-3), np.log(0.1), n)), cd=rng.uniform(0.6, 0.9, n),
                T0=rng.uniform(263.0, 313.0, n), nozzle=rng.uniform(size=n) < 0.3, u=rng.uniform(0.05, 0.9, n))


@pytest.mark.parametrize("scenario", ["discharge", "charge"])
@pytest.mark.parametrize("thermal", ["heat-transfer", "adiabatic"])
def test_compiled_batch_equals_the_numpy_batch(scenario, thermal):
    # random cases over the review's ranges (orifices and nozzles; discharges reach T_min < 140 K,
    # whose dew-line check the compiled batch hands back to NumPy): the same algorithm on the
    # same functions, so the columns agree to rounding; 1e-6 asserted (measured ~1e-11)
    from airtank.sim.batch import batch_charge, batch_discharge

    c = _batch_cases()
    kw = dict(V=c["V"], d=c["d"], cd=c["cd"], nozzle=c["nozzle"], T0=c["T0"], ambient=c["T0"], thermal=thermal)
    if scenario == "discharge":
        until = 101325.0 + (c["p0"] - 101325.0) * c["u"]
        args = (c["p0"], until, 101325.0)
        fn = batch_discharge
    else:
        p0 = np.full(c["p0"].size, 1.2e5)
        args = (p0, p0 + (c["p0"] - p0) * c["u"], c["p0"])
        fn = batch_charge
        kw["p0"] = None
        del kw["p0"]
    a = fn(*args, **kw, engine="compiled")
    b = fn(*args, **kw, engine="python")
    assert list(a["status"]) == list(b["status"]) and (a["steps"] == b["steps"]).all()
    for col in ("time_s", "p_end_Pa", "T_end_K", "Tw_end_K", "T_min_K", "T_max_K", "t_choked_end_s", "m_end_kg"):
        x, y = a[col].to_numpy(float), b[col].to_numpy(float)
        assert np.allclose(x, y, rtol=1e-6, atol=0.0), col
    assert np.allclose(a["Q_J"], b["Q_J"], rtol=1e-6, atol=1e-6 * np.abs(b["Q_J"]).max())


def test_compiled_batch_needs_numba_and_covers_the_ideal_gas_only(monkeypatch):
    from airtank.sim.batch import batch_discharge

    monkeypatch.setattr(engine_choice, "numba_available", lambda: False)
    with pytest.raises(InputError, match="needs Numba"):
        batch_discharge(10e5, 2e5, 1e5, V=0.05, C=1e-8, b=0.5, engine="compiled")
    monkeypatch.undo()
    # isothermal is not compiled: the NumPy batch runs it, same closed-form answer
    df = batch_discharge([10e5, 8e5], 2e5, 1e5, V=0.05, C=1e-8, b=0.5, thermal="isothermal", engine="compiled")
    assert [round(t, 3) for t in df["time_s"]] == [80.701, 69.512]
