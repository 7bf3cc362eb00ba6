"""The one physics kernel (sim.physics) and the thermal-model registry (sim.thermal).

Values are checked against closed forms (the ideal-gas energy balance at the start of an
adiabatic charge, the lumped wall's exponential, the polytrope), every path against every
other (single run, batch, sweep), a plug-in thermal model through every path, and runs in
threads against the same runs in sequence.
"""

from __future__ import annotations

import math
import threading

import numpy as np
import pytest

import airtank
from airtank.errors import InputError
from airtank.sim import physics, thermal
from airtank.sim.batch import batch_charge, batch_discharge

CV, R = 717.625, 287.05  # ideal air (kappa 1.4) as airtank.gas.IdealGas("air")
CP = CV + R


def test_adiabatic_charge_start_rate_closed_form():
    # m cv dT/dt = q (cp T_in − cv T) for the ideal gas: dT/dt = q (κ T_in − T)/m
    m, V, T, Tin, q = 0.5, 0.05, 280.0, 310.0, 0.02
    got = physics.gas_temperature_rate(m, V, CV * T, CV, 0.0, q, q * CP * Tin, 0.0)
    assert got == pytest.approx(q * (1.4 * Tin - T) / m, rel=1e-12)


def test_heat_for_temperature_rate_inverts_the_balance():
    rng = np.random.default_rng(1)
    m, V, u, dudrho, dm, dH, dT = (rng.uniform(0.1, 2.0, 50) for _ in range(7))
    Q = physics.heat_for_temperature_rate(m, V, u, CV, dudrho, dm, dH, dT)
    assert physics.gas_temperature_rate(m, V, u, CV, dudrho, dm, dH, Q) == pytest.approx(dT, rel=1e-10)


def test_polytrope_temperature_and_rate():
    p0, rho0, n = 8e5, 8e5 / (R * 293.15), 1.3
    rho = 0.6 * rho0
    T = physics.polytropic_temperature(p0, rho0, rho, n, R)
    assert T == pytest.approx(293.15 * 0.6 ** (n - 1.0), rel=1e-13)  # T ∝ ρ^(n−1)
    eps = 1e-6 * rho
    fd = (physics.polytropic_temperature(p0, rho0, rho + eps, n, R) - T) / eps
    assert physics.polytropic_temperature_rate(n, T, rho, 1.0) == pytest.approx(fd, rel=1e-5)


def test_wall_alone_relaxes_exponentially_to_ambient():
    # no gas heat: m c dTw/dt = h_o A_o (T_amb − Tw) → time constant m c/(h_o A_o)
    from scipy.integrate import solve_ivp

    mc, h, A, Ta = 2e4, 8.0, 1.5, 293.15
    sol = solve_ivp(lambda t, y: [physics.wall_temperature_rate(0.0, h, A, Ta, y[0], mc)], (0, 3000.0), [350.0],
                    rtol=1e-10, atol=1e-10)
    assert sol.y[0, -1] == pytest.approx(Ta + (350.0 - Ta) * math.exp(-3000.0 * h * A / mc), rel=1e-8)


def test_kernel_scalar_and_array_give_the_same_numbers():
    Ts, Tw, rho, L, q, d, D = 281.0, 295.0, 9.0, 0.7, 0.03, 4e-3, 0.3
    nu = physics.jet_nusselt(q, d, Ts)
    h1 = physics.h_inner_jets(Ts, Tw, rho, CP, L, "air", nu, D)
    arr = physics.h_inner_jets(np.full(3, Ts), np.full(3, Tw), rho, CP, L, "air", np.full(3, nu), D)
    assert np.all(arr == h1)


# -- registry ------------------------------------------------------------------------------
def test_registry_names_aliases_defaults():
    assert thermal.names("engine") == ("isothermal", "adiabatic", "polytropic", "polytropic-review", "heat-transfer")
    assert "polytropic" not in thermal.names("vehicle")
    for alias in ("HT", "heat_transfer", "heat", " Heat-Transfer "):
        assert thermal.resolve(alias) == "heat-transfer"
    assert {c: thermal.resolve(None, context=c) for c in thermal.CONTEXTS} == thermal.DEFAULTS
    notes: list[str] = []
    thermal.resolve(None, assumptions=notes)
    assert notes and notes[0].startswith("thermal model not given: heat-transfer")
    with pytest.raises(InputError, match="unknown thermal model 'polytropic': use isothermal, adiabatic, "
                                         "heat-transfer"):
        thermal.resolve("polytropic", context="vehicle")


@pytest.mark.parametrize("n, ok", [(1.0, True), (2.0, True), (0.99, False), (2.01, False), ("x", False)])
def test_polytropic_index_range_is_one_rule(n, ok):
    def through_api() -> object:
        return airtank.discharge("8 bar(a)", "3 bar(a)", "1 bar(a)", "C=1 dm3/(s*bar), b=0.4", volume="10 L",
                                 thermal="polytropic", n=n, gas="ideal")

    def through_batch() -> object:
        return batch_discharge(8e5, 3e5, 1e5, V=0.01, C=1e-8, b=0.4, thermal="polytropic", n=n)

    for path in ((through_api,) if isinstance(n, str) else (through_api, through_batch)):
        if ok:
            path()
        else:
            with pytest.raises(InputError, match="polytropic index n"):
                path()


class _AdiabaticCopy(thermal.Adiabatic):
    """A plug-in model: the adiabatic one under another name (the registry is all it needs)."""

    name = "test-adiabatic-copy"
    aliases = ()
    summary = "a copy of adiabatic, registered by a test"


@pytest.fixture
def plugin():
    thermal.register(_AdiabaticCopy)
    yield _AdiabaticCopy.name
    thermal.unregister(_AdiabaticCopy.name)


def test_a_new_thermal_model_is_one_class(plugin):
    kw = dict(outlet="d=3 mm, cd=0.8", volume="20 L", gas="ideal")
    a = airtank.discharge("9 bar(a)", "2 bar(a)", "1 bar(a)", thermal=plugin, **kw)
    b = airtank.discharge("9 bar(a)", "2 bar(a)", "1 bar(a)", thermal="adiabatic", **kw)
    assert a.time_s == b.time_s and a.to_dict()["final"] == b.to_dict()["final"]
    df = batch_charge(1e5, 5e5, 8e5, V=0.02, d=3e-3, cd=0.8, thermal=plugin)
    ref = batch_charge(1e5, 5e5, 8e5, V=0.02, d=3e-3, cd=0.8, thermal="adiabatic")
    assert df["time_s"][0] == ref["time_s"][0]
    assert plugin in thermal.names("engine") and plugin in thermal.names("vehicle")
    thermal.unregister(plugin)
    with pytest.raises(InputError, match="unknown thermal model"):
        airtank.discharge("9 bar(a)", "2 bar(a)", "1 bar(a)", thermal=plugin, **kw)
    thermal.register(_AdiabaticCopy)


# -- paths agree -----------------------------------------------------------------------------
def test_issue_case_vertical_vessel_sweep_equals_single_run():
    # the reproduction of the kernel issue: 4.62 s through the sweep, 5.12 s through a run
    from airtank.sweep import evaluate, sweep_case

    case = {"scenario": "charge", "p0": "0 bar(g)", "until": "6 bar(g)", "supply": "8 bar(g)",
            "inlet": "d=10 mm, cd=0.8", "vessel": "D=0.3 m, L=0.7 m, wall=5 mm, orientation=vertical",
            "thermal": "heat-transfer", "gas": "ideal"}
    r = airtank.charge(**{k: v for k, v in case.items() if k != "scenario"})
    cols = evaluate(sweep_case(case, vary=["supply=8..9 bar(g):2"]))
    assert float(cols["time_s"][0]) == pytest.approx(r.time_s, rel=1e-5)
    d = dict(case)
    d["scenario"] = "discharge"
    d.pop("supply"), d.pop("inlet")
    d.update(p0="10 bar(g)", until="2 bar(g)", outlet="d=10 mm, cd=0.8")
    r = airtank.discharge(**{k: v for k, v in d.items() if k != "scenario"})
    cols = evaluate(sweep_case(d, vary=["p0=10..11 bar(g):2"]))
    assert float(cols["time_s"][0]) == pytest.approx(r.time_s, rel=1e-5)


# -- immutable backends: runs in threads ------------------------------------------------------
def test_runs_in_threads_equal_runs_in_sequence():
    cases = [
        lambda: airtank.discharge("150 bar(a)", "40 bar(a)", "1 bar(a)", "nozzle, d=1 mm, cd=0.84", volume="10 L",
                                  thermal="heat-transfer", gas="real"),
        lambda: airtank.charge("1 bar(a)", "6 bar(a)", "8 bar(a)", inlet="nozzle, d=3 mm", volume="20 L",
                               thermal="adiabatic", gas="real"),
        lambda: airtank.discharge("9 bar(a)", "2 bar(a)", "1 bar(a)", "C=1 dm3/(s*bar), b=0.3", volume="20 L",
                                  thermal="heat-transfer", gas="ideal"),
    ]
    seq = [f().to_dict() for f in cases]
    out: dict[int, object] = {}

    def work(i: int) -> None:
        for _ in range(2):
            out[i] = cases[i % len(cases)]().to_dict()

    threads = [threading.Thread(target=work, args=(i,)) for i in range(6)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for i, d in out.items():
        ref = seq[i % len(cases)]
        assert d["time_s"] == ref["time_s"] and d["final"] == ref["final"]


# -- the control-volume polytrope (issue 14 item 5) --------------------------------------------
_CHG = dict(p0="0 bar(g)", until="7 bar(g)", supply="8 bar(g)", inlet="d=4 mm, cd=0.8", volume="50 L",
            gas="ideal", T0="20 degC", ambient="20 degC")


@pytest.mark.parametrize("n", [1.0, 1.1, 1.2, 1.3, 1.39, 1.4])
def test_polytropic_charge_between_isothermal_and_adiabatic(n):
    # dp/dt = n R T_s q/V integrates to m = p0 V/(R T0) + (p − p0) V/(n R T_s): T = p V/(R m)
    r = airtank.charge(thermal="polytropic", n=n, **_CHG)
    p0, p1, V, T0 = 101325.0, 801325.0, 0.05, 293.15
    m1 = p0 * V / (R * T0) + (p1 - p0) * V / (n * R * T0)
    assert r.final["m_kg"] == pytest.approx(m1, rel=1e-8)
    assert r.final["T_K"] == pytest.approx(p1 * V / (R * m1), rel=1e-8)
    assert 293.15 - 1e-9 <= r.final["T_K"] <= airtank.charge(thermal="adiabatic", **_CHG).final["T_K"] + 1e-9


def test_polytropic_limits_are_the_adiabatic_and_isothermal_tanks():
    a = airtank.charge(thermal="adiabatic", **_CHG)
    k = airtank.charge(thermal="polytropic", n=1.4, **_CHG)
    assert k.time_s == pytest.approx(a.time_s, rel=1e-9) and k.final["T_K"] == pytest.approx(a.final["T_K"], rel=1e-9)
    i = airtank.charge(thermal="isothermal", **_CHG)
    one = airtank.charge(thermal="polytropic", n=1.0, **_CHG)
    assert one.time_s == pytest.approx(i.time_s, rel=1e-9)
    # and a discharge of either form follows p/rho^n: T = T0 (p/p0)^((n-1)/n)
    for th in ("polytropic", "polytropic-review"):
        d = airtank.discharge("10 bar(a)", "3 bar(a)", "1 bar(a)", outlet="d=3 mm, cd=0.8", volume="50 L",
                              thermal=th, n=1.25, gas="ideal", T0=293.15)
        assert d.final["T_K"] == pytest.approx(293.15 * 0.3 ** (0.25 / 1.25), rel=1e-9)


def test_review_polytrope_charge_is_hotter_than_adiabatic():
    # the review's form keeps T = T0 (p/p0)^((n-1)/n) in the tank also while charging
    r = airtank.charge(thermal="polytropic-review", n=1.2, **_CHG)
    assert r.final["T_K"] == pytest.approx(293.15 * (801325.0 / 101325.0) ** (0.2 / 1.2), rel=1e-9)
    assert r.final["T_K"] > airtank.charge(thermal="adiabatic", **_CHG).final["T_K"]


def test_the_architecture_page_example_of_a_new_thermal_model_runs():
    # docs/architecture.md shows how to add a thermal model: its code block runs as written, and
    # the model it registers works in a single run and a batch, which agree
    import re
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "docs" / "architecture.md").read_text()
    block = next(b for b in re.findall(r"```python\n(.*?)```", text, re.S) if "@thermal.register" in b)
    ns: dict = {}
    exec(compile(block, "docs/architecture.md", "exec"), ns)  # the page's own example
    try:
        r = airtank.discharge("10 bar(g)", "2 bar(g)", outlet="d=3 mm, cd=0.8", volume="50 L",
                              thermal="constant-h", gas="ideal")
        d = batch_discharge(11.01325e5, 3.01325e5, V=0.05, d=3e-3, cd=0.8, thermal="constant-h")
        assert d["time_s"][0] == pytest.approx(r.time_s, rel=1e-8)
        # a fixed 10 W/(m2 K) lies between the adiabatic and the isothermal tank
        kw = dict(outlet="d=3 mm, cd=0.8", volume="50 L", gas="ideal")
        ta = airtank.discharge("10 bar(g)", "2 bar(g)", thermal="adiabatic", **kw).time_s
        ti = airtank.discharge("10 bar(g)", "2 bar(g)", thermal="isothermal", **kw).time_s
        assert ta < r.time_s < ti
    finally:
        thermal.unregister("constant-h")
