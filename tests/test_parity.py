"""Parity of the engine paths (issue 12, item 7): the same case computed by every path
that can compute it gives the same answer.

Paths:

* the single run — :func:`airtank.charge`, :func:`airtank.discharge`,
  :func:`airtank.charge_discharge`, :func:`airtank.tank_to_tank` (``sim/engine.py``);
* the batched engine — :func:`airtank.sim.batch.batch_charge` / ``batch_discharge``
  (``sim/batch.py``, ideal gas, one tank, one component);
* the sweep — :func:`airtank.sweep.evaluate`, which routes a block of cases to a closed
  form (``sim/closed.py``), to the batched engine (sub-blocks of at least
  ``sweep.batch._MIN_BATCH`` cases) or to the single run;
* the vehicle — :func:`airtank.vehicle.simulate` (``vehicle/model.py``, its own copy of the
  tank's energy balance today).

Matrix: thermal model (isothermal, adiabatic, polytropic n = 1.2, heat-transfer) ×
scenario (charge, discharge) × orientation of the vessel (horizontal, vertical) ×
component (ISO 6358 with m = 0.5 and m = 0.7, orifice ``d=10 mm, cd=0.8``, isentropic
nozzle) × path.  The scenarios cover both flow regimes: every component is choked at the
start and subsonic at the end.  Compared: the time, the final p, T, T_w and mass, the
extremes T_min/T_max of the gas temperature, and where both paths report them the end of
the choked phase and the heat Q into the gas.

Tolerance 1e-6 relative (:data:`REL`): every path integrates at rtol 1e-10 (the single
run with SciPy's DOP853, the batch with its own NumPy DOP853 and the same error scales)
and locates the stop pressure and the choked/subsonic switch as events to the
integrator's own accuracy, so two correct paths agree to ~1e-9 (measured 1e-13–4e-9,
closed forms exact); 1e-6 leaves three decades for the accumulated global error and is
still four decades below a physics difference such as the 10 % of the inlet-jet length
(issue 12).  A difference of the model between two paths, however small its coefficient,
shows up far above it.

Scenarios with no second engine path (charge-discharge, tank-to-tank) are compared with
the single-tank scenario they tend to in a stated limit, to a tolerance derived from how
far from the limit the case is:

* a transfer into a tank ``RATIO`` times larger = a discharge to a back pressure (the large
  tank's pressure rises by ε = (V₁/V₂)·(m₁,0 − m₁)/m₂,0 relative);
* a transfer out of a tank ``RATIO`` times larger = a charge from a supply at its pressure
  (it falls by ε = (V₂/V₁)·(p₂ − p₂,0)/p₁);
* a charge-discharge through an outlet of conductance ``C_TINY`` = a charge; one through an
  inlet of ``C_TINY`` = a discharge (the closed-off port passes ε = C_TINY/C of the flow;
  the closed-off inlet also keeps an inlet jet, whose Woodfield term h_jet ∝ Re^0.67 with
  Re ∝ q/d ∝ C^(1/2) falls only as C^(1/3): ε_jet = (C_TINY/C)^(1/3) relative to the
  full jet, hence the very small C_TINY — with 1e-16 m³/(s·Pa) the leak still adds
  0.4 W/(m² K) to h_i and moves the discharge's temperature by 0.5 %).

The results move by at most ``K_LIMIT``·ε relative: the choked flow is proportional to the
upstream pressure (sensitivity 1) and the subsonic flow of these cases (pressure ratio
≤ 0.95 at the stop) at most a few times more sensitive; the tolerance is REL + K_LIMIT·ε.

The vehicle: at constant speed on the flat with the regulator holding its set pressure, the
motor draws a constant mass flow, so the vehicle's high-pressure tank is a discharge through
a component of constant mass flow until the tank reaches the regulator's set pressure plus
its minimum drop — run by :func:`airtank.discharge` with a user component (an object with
``qm``, ``b`` and ``to_dict``, which the API accepts today).

Known drifts are NOT marked xfail: these tests fail until the paths share one kernel.
Fast subset for every run: ``pytest tests/test_parity.py -k smoke`` (< 5 s).
"""

from __future__ import annotations

import math
import os
from functools import cache
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

import airtank
from airtank.constants import P_ATM_DEFAULT
from airtank.errors import AirtankError
from airtank.flow.components import ISO6358, Nozzle, orifice_C
from airtank.sim.batch import batch_charge, batch_discharge
from airtank.sim.tank import Vessel
from airtank.sweep import evaluate, sweep_case
from airtank.sweep.batch import _MIN_BATCH
from airtank.vehicle import (
    AirMotor,
    HighPressureTank,
    Regulator,
    SpeedProfile,
    Transmission,
    VehicleBody,
    simulate,
)

#: relative tolerance of every parity check (see the module docstring)
REL = 1e-6
#: size ratio of the large tank in the transfer pairs, and the conductance [m³/(s·Pa)] of
#: the closed-off port in the charge-discharge pairs (1e-22 dm³/(s·bar))
RATIO = 1e8
C_TINY = 1e-30
#: sensitivity bound of the results to the departure ε from the limit (module docstring)
K_LIMIT = 10.0

THERMALS: dict[str, float | None] = {"isothermal": None, "adiabatic": None, "polytropic": 1.2,
                                     "heat-transfer": None}
COMPONENTS = {
    "iso-m0.5": "C=2 dm3/(s*bar), b=0.3",
    "iso-m0.7": "C=2 dm3/(s*bar), b=0.3, m=0.7",
    "orifice": "d=10 mm, cd=0.8",
    "nozzle": "nozzle, d=10 mm, cd=0.8",
}
#: an 85 L receiver, 4 times as tall as wide when vertical: the natural-convection length
#: (L_char) and the inlet-jet length (Woodfield's D) differ by 4 in the vertical vessel only
VESSELS = {o: Vessel(0.3, 1.2, 0.005, o) for o in ("horizontal", "vertical")}
#: charge 1 → 6 bar(a) from 8 bar(a); discharge 8 → 1.5 bar(a) to 1 bar(a): every component
#: is choked at first and subsonic at the end (b = 0.3 switches at 2.4 / 3.33 bar(a), the
#: orifice's 0.528 and the nozzle's 0.528 at 4.2 / 1.89 bar(a))
SCENARIOS: dict[str, dict[str, float]] = {
    "charge": {"p0": 1e5, "until": 6e5, "supply": 8e5},
    "discharge": {"p0": 8e5, "until": 1.5e5, "back": 1e5},
}
PORT = {"charge": "inlet", "discharge": "outlet"}
#: the quantities compared, and the abbreviations used in the failure messages
QUANTITIES = ("time_s", "p_end_Pa", "T_end_K", "m_end_kg", "Tw_end_K", "T_min_K", "T_max_K",
              "t_choked_end_s", "Q_J")
SWEEP_OUTPUTS = ("time_s", "p_end_Pa", "T_end_K", "m_end_kg", "T_min_K", "T_max_K")

CASES = [(s, t, o, c) for s in SCENARIOS for t in THERMALS for o in VESSELS for c in COMPONENTS]


def _id(case: tuple[str, ...]) -> str:
    return "-".join(case)


# ------------------------------------------------------------------ comparing results
def _state(r: Any, tank: int = 0, port: str | None = None) -> dict[str, float]:
    """The compared quantities of tank ``tank`` of a single-run result (TankResult): final
    state, extremes of T over the run's samples, end of the choked phase of ``port``."""
    choked = [ph for ph in r.phases if ph["regime"] == "choked" and (port is None or ph["port"] == port)]
    return {"time_s": float(r.time_s), "p_end_Pa": float(r.p[tank, -1]), "T_end_K": float(r.T[tank, -1]),
            "m_end_kg": float(r.m[tank, -1]), "Tw_end_K": float(r.Tw[tank, -1]),
            "T_min_K": float(np.min(r.T[tank])), "T_max_K": float(np.max(r.T[tank])),
            "t_choked_end_s": float(choked[0]["t_end_s"]) if choked else 0.0,
            "Q_J": float(r.energy[tank]["Q_J"]), "_U0": abs(float(r.energy[tank]["U_start_J"]))}


def _row(df: Any, i: int) -> dict[str, float]:
    row = df.iloc[i]
    assert row["status"] == "reached", f"the batch did not reach the target: status {row['status']}"
    return {k: float(row[k]) for k in QUANTITIES}


def _mismatches(ref: dict[str, float], got: dict[str, float], keys: tuple[str, ...],
                rel: float) -> list[str]:
    """Lines ``quantity: reference vs other (rel ±x)`` for every quantity beyond ``rel``.
    Quantities that can be zero get an absolute floor: the choked-phase end 1e-9 of the
    run's time, the heat 1e-9 of the gas's initial internal energy."""
    floors = {"t_choked_end_s": 1e-9 * ref["time_s"], "Q_J": 1e-9 * ref.get("_U0", 0.0)}
    out = []
    for k in keys:
        a, b = ref[k], got[k]
        if not abs(b - a) <= rel * abs(a) + floors.get(k, 0.0):
            out.append(f"{k}: {a:.12g} vs {b:.12g} (rel {(b - a) / a if a else math.inf:+.2e})")
    return out


def _assert_same(what: str, ref: dict[str, float], got: dict[str, float], keys: tuple[str, ...] = QUANTITIES,
                 rel: float = REL) -> None:
    bad = _mismatches(ref, got, keys, rel)
    if bad:
        pytest.fail(f"{what} differ beyond {rel:.3g} relative:\n  " + "\n  ".join(bad), pytrace=False)


# ------------------------------------------------------------------ the three paths
def _api_kwargs(scenario: str, thermal: str, comp: str) -> dict[str, Any]:
    kw: dict[str, Any] = dict(SCENARIOS[scenario], thermal=thermal, n=THERMALS[thermal], gas="ideal")
    kw[PORT[scenario]] = comp
    return kw


@cache
def _single(scenario: str, thermal: str, orientation: str, comp: str) -> dict[str, float]:
    fn = airtank.charge if scenario == "charge" else airtank.discharge
    return _state(fn(**_api_kwargs(scenario, thermal, COMPONENTS[comp]), vessel=VESSELS[orientation]))


@cache
def _batch(scenario: str, thermal: str) -> tuple[list[tuple[str, str]], Any]:
    """One batch call for every orientation × component of a scenario and thermal model
    (the batch steps every case with its own step size: a case's result does not depend on
    its companions, see test_batch_case_alone_equals_in_a_mixed_batch)."""
    keys = [(o, c) for o in VESSELS for c in COMPONENTS]
    sc = SCENARIOS[scenario]
    kw: dict[str, Any] = {"vessel": [VESSELS[o] for o, _ in keys], "thermal": thermal, "n": THERMALS[thermal],
                          PORT[scenario]: [COMPONENTS[c] for _, c in keys]}
    if scenario == "charge":
        df = batch_charge(sc["p0"], sc["until"], sc["supply"], **kw)
    else:
        df = batch_discharge(sc["p0"], sc["until"], sc["back"], **kw)
    return keys, df


def _batch_row(scenario: str, thermal: str, orientation: str, comp: str) -> dict[str, float]:
    keys, df = _batch(scenario, thermal)
    return _row(df, keys.index((orientation, comp)))


def _sweep_outputs(case: dict[str, Any], route: str) -> dict[str, float]:
    """Case 0 of a sweep of ``_MIN_BATCH`` copies of ``case`` (an h_out axis of equal
    values): a real sweep of that many cases takes the batched route (or the closed form,
    which does not depend on the count).  Fails if the sweep took another route."""
    sw = sweep_case(case, vary=["h_out=" + ",".join(["5"] * _MIN_BATCH)])
    cols = evaluate(sw)
    assert cols["error"][0] is None, cols["error"][0]
    flag = "closed_form" if route == "closed form" else "batched"
    if not bool(np.all(cols[flag])):
        pytest.fail(f"the sweep did not take the {route} route for this case (closed_form "
                    f"{cols['closed_form'].tolist()}, batched {cols['batched'].tolist()})")
    out = {k: float(cols[k][0]) for k in SWEEP_OUTPUTS}
    assert all(float(cols[k][i]) == out[k] for k in SWEEP_OUTPUTS for i in range(_MIN_BATCH))
    return out


def _sweep_case(scenario: str, thermal: str, comp: str, **tank: Any) -> dict[str, Any]:
    case: dict[str, Any] = {"scenario": scenario, **_api_kwargs(scenario, thermal, COMPONENTS[comp]), **tank}
    if case["n"] is None:
        del case["n"]
    return case


# ------------------------------------------------------------------ the matrix
@pytest.mark.parametrize("case", CASES, ids=_id)
def test_single_run_equals_batch(case):
    """airtank.charge/discharge vs sim.batch, case by case (ideal gas)."""
    _assert_same(f"single run vs batch [{_id(case)}]", _single(*case), _batch_row(*case))


@pytest.mark.parametrize("case", CASES, ids=_id)
def test_single_run_equals_sweep_batched(case):
    """airtank.charge/discharge vs airtank.sweep.evaluate on the batched route (a vessel
    geometry: the sweep has no closed form for it)."""
    scenario, thermal, orientation, comp = case
    ves = VESSELS[orientation]
    spec = f"D={ves.D} m, L={ves.L} m, wall={ves.wall} m, orientation={orientation}"
    got = _sweep_outputs(_sweep_case(scenario, thermal, comp, vessel=spec), "batched")
    _assert_same(f"single run vs sweep.evaluate (batched) [{_id(case)}]", _single(*case), got, SWEEP_OUTPUTS)


CLOSED = [(s, t, c) for s in SCENARIOS for t in ("isothermal", "adiabatic", "polytropic")
          for c in ("iso-m0.5", "orifice")]


@pytest.mark.parametrize("case", CLOSED, ids=_id)
def test_single_run_equals_sweep_closed_form(case):
    """airtank.charge/discharge vs airtank.sweep.evaluate on the closed-form route (a tank
    given by volume, ISO 6358 with m = 0.5 or an orifice, no heat transfer)."""
    scenario, thermal, comp = case
    V = VESSELS["horizontal"].V
    fn = airtank.charge if scenario == "charge" else airtank.discharge
    ref = _state(fn(**_api_kwargs(scenario, thermal, COMPONENTS[comp]), volume=V))
    got = _sweep_outputs(_sweep_case(scenario, thermal, comp, volume=V), "closed form")
    _assert_same(f"single run vs sweep.evaluate (closed form) [{_id(case)}]", ref, got, SWEEP_OUTPUTS)


def test_batch_case_alone_equals_in_a_mixed_batch():
    """A case's batched result does not depend on the other cases of its batch (a sweep
    splits its cases into blocks that depend on the chunk size): the vertical
    heat-transfer charge through the nozzle alone and among the 8 cases of _batch."""
    keys, df = _batch("charge", "heat-transfer")
    i = keys.index(("vertical", "nozzle"))
    sc = SCENARIOS["charge"]
    alone = batch_charge(sc["p0"], sc["until"], sc["supply"], vessel=VESSELS["vertical"],
                         inlet=COMPONENTS["nozzle"], thermal="heat-transfer")
    # 1e-9: the integration's noise floor — the vectorised sums over the batch axis may round
    # differently for another batch width (measured 2e-11 on T_max, 0 elsewhere)
    _assert_same("batch alone vs in a mixed batch", _row(df, i), _row(alone, 0), rel=1e-9)


@pytest.mark.parametrize("kind", ["iso6358", "nozzle"])
def test_batch_honours_the_components_laminar_band(kind):
    """A component object carries its laminar band r_lam (ISO6358 and Nozzle take it as a
    parameter): the batch must flow it as the single run does.  A discharge to 1.005 bar(a)
    against 1 bar(a) ends at r = 0.995, inside a band that starts at 0.99."""
    comp: Any = ISO6358(2e-8, 0.3, 0.5, r_lam=0.99) if kind == "iso6358" else Nozzle(5e-3, 0.8, r_lam=0.99)
    kw: dict[str, Any] = {"thermal": "adiabatic"}
    ref = _state(airtank.discharge(p0=8e5, until=1.005e5, back=1e5, outlet=comp, volume=0.05, gas="ideal", **kw))
    got = _row(batch_discharge(8e5, 1.005e5, 1e5, outlet=comp, V=0.05, **kw), 0)
    _assert_same(f"single run vs batch, r_lam = 0.99 [{kind}]", ref, got)


@pytest.mark.parametrize(("scenario", "thermal"), [("discharge", "polytropic"), ("discharge", "polytropic-review"),
                                                   ("charge", "polytropic"), ("charge", "polytropic-review")])
def test_polytropic_heat_equals_the_closed_form(scenario, thermal):
    """The heat into the gas of a polytropic run (ideal gas) has a closed form, so each path
    can be checked, not only against the other: with T = T₀(ρ/ρ₀)^(n−1), m = ρV and the
    inflow at the supply's enthalpy c_p T_s,

    .. math:: Q = \\int (m c_v\\,dT + c_v T\\,dm - h_{flow}\\,dm)

    gives Q = V (c_v(n−1) − R) T₀ (ρ₁ⁿ − ρ₀ⁿ)/(n ρ₀^(n−1)) for a discharge (h_flow = c_p T)
    and Q = V c_v T₀ (ρ₁ⁿ − ρ₀ⁿ)/ρ₀^(n−1) − c_p T_s V (ρ₁ − ρ₀) for a charge of the review's
    polytrope (``polytropic-review``).  n = 1.395 near κ makes Q a small difference of large
    terms (a test of the derivative dT/dρ).  The control-volume polytrope (``polytropic``)
    is the review's in a discharge; in a charge p − p₀ = n R T_s Δm/V, so with U = c_v pV/R
    its heat is Q = ΔU − c_p T_s Δm = c_v (n − κ) T_s Δm."""
    from airtank.gas import get_gas

    g = get_gas("air", "ideal")
    R, cv, cp = g.R, g.cv, g.cp
    n, V, T0 = 1.395, 1.0, 293.15
    comp = "C=180 dm3/(s*bar), b=0.34, m=0.3"
    kw: dict[str, Any] = {"thermal": thermal, "n": n}
    if scenario == "discharge":
        p0, pu, other = 119e5, 59.5e5, 26.9e5
        r = airtank.discharge(p0=p0, until=pu, back=other, outlet=comp, volume=V, gas="ideal", **kw)
        df = batch_discharge(p0, pu, other, outlet=comp, V=V, **kw)
    else:
        p0, pu, other = 20e5, 59.5e5, 119e5
        r = airtank.charge(p0=p0, until=pu, supply=other, inlet=comp, volume=V, gas="ideal", **kw)
        df = batch_charge(p0, pu, other, inlet=comp, V=V, **kw)
    rho0 = p0 / (R * T0)
    rho1 = rho0 * (pu / p0) ** (1.0 / n)
    I_n = T0 / rho0 ** (n - 1.0) * (rho1**n - rho0**n) / n  # ∫ T dρ
    if scenario == "discharge":
        Q = V * (cv * (n - 1.0) - R) * I_n
    elif thermal == "polytropic-review":
        Q = V * cv * n * I_n - cp * T0 * V * (rho1 - rho0)
    else:  # T_s = T0 here
        Q = cv * (n - cp / cv) * T0 * V * (pu - p0) / (n * R * T0)
    bad = [f"{path}: Q_J {q:.12g} vs closed form {Q:.12g} (rel {q / Q - 1:+.2e})"
           for path, q in (("single run", r.energy[0]["Q_J"]), ("batch", float(df["Q_J"].iloc[0])))
           if not abs(q - Q) <= REL * abs(Q)]
    if bad:
        pytest.fail("polytropic heat differs from the closed form beyond 1e-6:\n  " + "\n  ".join(bad),
                    pytrace=False)


# ------------------------------------------------------------------ the scenarios without a batch path
#: thermal model × orientation pairs for the single-run-only scenarios: the orientation
#: enters the physics only through the heat-transfer model
THERMAL_ORIENT = [("isothermal", "horizontal"), ("adiabatic", "horizontal"), ("polytropic", "horizontal"),
                  ("heat-transfer", "horizontal"), ("heat-transfer", "vertical")]
#: the two flow laws (ISO 6358 with m != 0.5 — m = 0.5 and the orifice are the same code with
#: other numbers — and the isentropic nozzle)
PAIR_COMPONENTS = ("iso-m0.7", "nozzle")
#: (the single run's polytropic charges take ~1 s each — sim/engine.py differentiates T(ρ)
#: numerically, and the noise of that derivative in the heat rate keeps DOP853's steps
#: small: the polytropic pairs take one component, to keep this file within its minute)
PAIRS = [(t, o, c) for t, o in THERMAL_ORIENT for c in PAIR_COMPONENTS if t != "polytropic" or c == "iso-m0.7"]


def _limit_tol(eps: float) -> float:
    return REL + K_LIMIT * eps


@pytest.mark.parametrize("case", PAIRS, ids=_id)
def test_transfer_into_a_huge_tank_equals_discharge(case):
    """tank_to_tank into a tank RATIO times larger = discharge to its pressure (tank 1)."""
    thermal, orientation, comp = case
    sc = SCENARIOS["discharge"]
    ves = VESSELS[orientation]
    common = dict(thermal=thermal, n=THERMALS[thermal], gas="ideal", until=sc["until"])
    tr = airtank.tank_to_tank(p0=sc["p0"], p0_2=sc["back"], component=COMPONENTS[comp], vessel=ves,
                              volume_2=RATIO * ves.V, **common)
    ref = _state(airtank.discharge(p0=sc["p0"], back=sc["back"], outlet=COMPONENTS[comp], vessel=ves, **common))
    eps = (sc["p0"] - sc["until"]) / sc["back"] / RATIO
    _assert_same(f"transfer into a {RATIO:g}x tank vs discharge [{_id(case)}]", ref, _state(tr, 0),
                 rel=_limit_tol(eps))


@pytest.mark.parametrize("case", PAIRS, ids=_id)
def test_transfer_from_a_huge_tank_equals_charge(case):
    """tank_to_tank out of a tank RATIO times larger = charge from a supply at its pressure
    (tank 2).  The transfer stops on tank 1's pressure only, so it runs for the charge's time
    (t_max) and its end state must be the charge's (p = until: the time is compared through
    the pressure it reaches)."""
    thermal, orientation, comp = case
    sc = SCENARIOS["charge"]
    ves = VESSELS[orientation]
    common = dict(thermal=thermal, n=THERMALS[thermal], gas="ideal")
    ref = _state(airtank.charge(p0=sc["p0"], supply=sc["supply"], until=sc["until"], inlet=COMPONENTS[comp],
                                vessel=ves, **common))
    tr = airtank.tank_to_tank(p0=sc["supply"], p0_2=sc["p0"], component=COMPONENTS[comp], volume=RATIO * ves.V,
                              vessel_2=ves, t_max=ref["time_s"], **common)
    got = _state(tr, 1)
    assert got["time_s"] == ref["time_s"]
    eps = (sc["until"] - sc["p0"]) / sc["supply"] / RATIO
    _assert_same(f"transfer from a {RATIO:g}x tank vs charge [{_id(case)}]", ref, got, rel=_limit_tol(eps))


@pytest.mark.parametrize("case", PAIRS, ids=_id)
def test_charge_discharge_with_a_closed_outlet_equals_charge(case):
    """charge_discharge through an outlet of C_TINY = charge (the inlet's choked phase)."""
    thermal, orientation, comp = case
    sc = SCENARIOS["charge"]
    common = dict(thermal=thermal, n=THERMALS[thermal], gas="ideal", vessel=VESSELS[orientation],
                  p0=sc["p0"], supply=sc["supply"], until=sc["until"])
    ref = _state(airtank.charge(inlet=COMPONENTS[comp], **common))
    cd = airtank.charge_discharge(back=1e5, inlet=COMPONENTS[comp], outlet=f"C={C_TINY} m^3/(s*Pa), b=0.5",
                                  **common)
    C = orifice_C(0.01, 0.8) if comp == "nozzle" else 2e-8
    _assert_same(f"charge-discharge (closed outlet) vs charge [{_id(case)}]", ref, _state(cd, 0, "inlet"),
                 rel=_limit_tol(C_TINY / C))


@pytest.mark.parametrize("case", PAIRS, ids=_id)
def test_charge_discharge_with_a_closed_inlet_equals_discharge(case):
    """charge_discharge through an inlet of C_TINY (supply at p0) = discharge."""
    thermal, orientation, comp = case
    sc = SCENARIOS["discharge"]
    common = dict(thermal=thermal, n=THERMALS[thermal], gas="ideal", vessel=VESSELS[orientation],
                  p0=sc["p0"], back=sc["back"], until=sc["until"])
    ref = _state(airtank.discharge(outlet=COMPONENTS[comp], **common))
    cd = airtank.charge_discharge(supply=sc["p0"], inlet=f"C={C_TINY} m^3/(s*Pa), b=0.5",
                                  outlet=COMPONENTS[comp], **common)
    C = orifice_C(0.01, 0.8) if comp == "nozzle" else 2e-8
    # the inlet jet of the closed-off inlet: h_jet ∝ Re^0.67 with Re ∝ q/d ∝ C^(1/2), i.e.
    # h_jet ∝ C^(1/3) — it vanishes much more slowly than the flow (module docstring)
    eps = C_TINY / C + (C_TINY / C) ** (1.0 / 3.0)
    _assert_same(f"charge-discharge (closed inlet) vs discharge [{_id(case)}]", ref, _state(cd, 0, "outlet"),
                 rel=_limit_tol(eps))


# ------------------------------------------------------------------ the vehicle
class ConstantFlow:
    """A user's flow component: a constant mass flow [kg/s] from the higher to the lower
    pressure (what the vehicle's motor draws at constant speed), never choked (b = 0)."""

    b = 0.0

    def __init__(self, qm: float) -> None:
        self.q = qm

    def qm(self, pa: float, Ta: float, pb: float, Tb: float, gas: Any = None) -> float:
        return self.q if pa > pb else (-self.q if pb > pa else 0.0)

    def to_dict(self) -> dict[str, Any]:
        return {"kind": "constant-flow", "qm_kg_s": self.q}


@pytest.mark.parametrize("gas", ["ideal", "real"])
@pytest.mark.parametrize("thermal", ["isothermal", "adiabatic", "heat-transfer"])
def test_vehicle_tank_equals_constant_flow_discharge(thermal, gas):
    """The vehicle (its own energy balance of the high-pressure tank, real gas at 200 bar
    included) vs airtank.discharge through a ConstantFlow of the motor's mass flow, to the
    regulator's set pressure plus minimum drop.  The vehicle has no polytropic model."""
    V, p0, T = 9e-3, 200e5, 293.15
    reg = Regulator(7.3e5, 1e5)
    r = simulate(
        VehicleBody(120.0, 0.508, 0.01, 0.6), AirMotor.from_power(250.0, 17.2, consumption=7.7e-3),
        Transmission(3.0, 0.97), HighPressureTank(V, p0, thermal=thermal, gas=gas), reg,
        SpeedProfile.constant(15 / 3.6), points=60, rtol=1e-10, T_amb=T)
    assert r.summary["stop_reason"] == "tank_below_set_pressure"
    q = float(r.qm[0])
    assert q > 0 and np.all(r.qm == q), "the motor's flow is not constant: not the comparison intended"
    ref = _state(airtank.discharge(p0=p0, until=reg.p_stop, back=P_ATM_DEFAULT,
                                   outlet=ConstantFlow(q), volume=V, thermal=thermal, gas=gas, T0=T, ambient=T))
    s = r.summary
    # the vehicle reports T over 60 samples: a monotone T here (constant outflow), so its
    # extremes are the start and end values, as the single run's
    got = {"time_s": s["travel_time_s"], "p_end_Pa": s["p_tank_end_Pa"], "T_end_K": s["T_tank_end_K"],
           "m_end_kg": s["air_end_kg"], "T_min_K": float(np.min(r.T_tank)), "T_max_K": float(np.max(r.T_tank))}
    _assert_same(f"vehicle vs constant-flow discharge [{thermal}-{gas}]", ref, got, tuple(got))


# ------------------------------------------------------------------ the issue's own case
@pytest.mark.parametrize("scenario", ["charge", "discharge"])
def test_issue12_sweep_equals_cli(scenario, capsys):
    """Issue 12, 'Done when': airtank.sweep.evaluate and `airtank charge` (and a discharge of
    the same vessel) agree to 1e-5 — a vertical vessel, the orifice d=10 mm, cd=0.8, the
    heat-transfer model, a sweep of _MIN_BATCH (8) stop pressures: the batched route."""
    import json

    from airtank.cli.main import main

    vessel = "D=0.3 m, L=1.2 m, wall=5 mm, orientation=vertical"
    if scenario == "charge":
        case = {"scenario": "charge", "p0": "0 bar(g)", "supply": "7 bar(g)", "inlet": "d=10 mm, cd=0.8"}
        vary = f"until=1..6 bar(g):{_MIN_BATCH}"
    else:
        case = {"scenario": "discharge", "p0": "7 bar(g)", "back": "0 bar(g)", "outlet": "d=10 mm, cd=0.8"}
        vary = f"until=6..0.5 bar(g):{_MIN_BATCH}"
    # gas ideal: with gas auto the sweep sends these 8 bar cases to the single run (its
    # virial check says real gas), so there would be only one path to compare
    case.update(vessel=vessel, thermal="heat-transfer", gas="ideal")
    cols = evaluate(sweep_case(case, vary=[vary]))
    assert bool(np.all(cols["batched"]))
    bad = []
    for i in (0, _MIN_BATCH // 2, _MIN_BATCH - 1):  # the CLI at three of the sweep's cases
        pu = cols["until_Pa"][i]
        args = [scenario, "--until", f"{float(pu)!r} Pa(a)", "--vessel", vessel, "--thermal", "heat-transfer",
                "--gas", "ideal", "--json"]
        for k, v in case.items():
            if k not in ("scenario", "vessel", "thermal", "gas"):
                args += [f"--{k.replace('_', '-')}", v]
        assert main(args) == 0
        d = json.loads(capsys.readouterr().out)
        ref = {"time_s": d["time_s"], "p_end_Pa": d["final"]["p_Pa"], "T_end_K": d["final"]["T_K"],
               "m_end_kg": d["final"]["m_kg"], "T_min_K": d["T_min_K"], "T_max_K": d["T_max_K"]}
        got = {k: float(cols[k][i]) for k in SWEEP_OUTPUTS}
        bad += [f"until {pu / 1e5:.4g} bar(a): {m}" for m in _mismatches(ref, got, SWEEP_OUTPUTS, 1e-5)]
    if bad:
        pytest.fail("airtank CLI vs sweep.evaluate differ beyond 1e-5:\n  " + "\n  ".join(bad), pytrace=False)


# ------------------------------------------------------------------ smoke (every run)
SMOKE = [("charge", "heat-transfer", "vertical", "orifice"), ("charge", "heat-transfer", "horizontal", "orifice"),
         ("discharge", "heat-transfer", "vertical", "iso-m0.7"), ("charge", "adiabatic", "horizontal", "nozzle")]


def test_parity_smoke():
    """A few cases through the single run and the batch (< 5 s): the vertical heat-transfer
    charge of issue 12, its horizontal twin, a vertical heat-transfer discharge and an
    adiabatic nozzle charge; every mismatch of every case in one message."""
    bad = []
    for case in SMOKE:
        scenario, thermal, orientation, comp = case
        sc = SCENARIOS[scenario]
        kw: dict[str, Any] = {"vessel": VESSELS[orientation], "thermal": thermal, PORT[scenario]: COMPONENTS[comp]}
        if scenario == "charge":
            df = batch_charge(sc["p0"], sc["until"], sc["supply"], **kw)
        else:
            df = batch_discharge(sc["p0"], sc["until"], sc["back"], **kw)
        bad += [f"{_id(case)}: {m}" for m in _mismatches(_single(*case), _row(df, 0), QUANTITIES, REL)]
    if bad:
        pytest.fail("single run vs batch differ beyond 1e-6:\n  " + "\n  ".join(bad), pytrace=False)


# ------------------------------------------------------------------ property tests
#: deterministic examples by default (the list of failing cases must not change from run to
#: run while the kernel lands); AIRTANK_PARITY_EXPLORE=N draws N fresh examples per test
_EXPLORE = int(os.environ.get("AIRTANK_PARITY_EXPLORE", "0") or 0)


def _logu(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(math.log(lo), math.log(hi)).map(math.exp)


@st.composite
def _random_case(draw: Any, scenario: str, thermal: str) -> dict[str, Any]:
    """A case over the review's ranges: tanks 5 L–5 m³ (aspect L/D 1–6, wall 3–15 mm, either
    orientation), pressures 2–500 bar(a), valves 3–100 mm (ISO 6358 of an orifice's C with
    any b and m, orifice, nozzle), gas and ambient 263–313 K.  Stop pressures keep an
    adiabatic discharge above 150 K (below 140 K the single run checks for condensation
    on its samples and the batch on its steps: a refusal, not a result, to compare)."""
    V = draw(_logu(5e-3, 5.0))
    aspect = draw(st.floats(1.0, 6.0))
    D = (4.0 * V / (math.pi * aspect)) ** (1.0 / 3.0)
    ves = Vessel(D, aspect * D, draw(st.floats(3e-3, 15e-3)), draw(st.sampled_from(["horizontal", "vertical"])))
    hi = draw(_logu(2e5, 500e5))
    if scenario == "discharge":
        until = hi * draw(st.floats(0.15, 0.9))
        p = {"p0": hi, "until": until, "other": until * draw(st.floats(0.05, 0.9))}
    else:
        p0 = hi * draw(st.floats(0.02, 0.8))
        p = {"p0": p0, "until": p0 + (hi - p0) * draw(st.floats(0.1, 0.9)), "other": hi}
    kind = draw(st.sampled_from(["iso-m0.5", "iso-m", "orifice", "nozzle"]))
    d, cd = draw(_logu(3e-3, 0.1)), draw(st.floats(0.6, 0.9))
    if kind == "nozzle":
        comp: Any = Nozzle(d, cd)
    elif kind == "orifice":
        comp = ISO6358(orifice_C(d, cd), 0.528, 0.5, kind="orifice", source={"d_m": d, "cd": cd})
    else:
        m = 0.5 if kind == "iso-m0.5" else draw(st.sampled_from([0.3, 0.4, 0.6, 0.7, 0.9]))
        comp = ISO6358(orifice_C(d, cd), draw(st.floats(0.1, 0.7)), m)
    return {"vessel": ves, "component": comp, "kind": kind, **p,
            "n": draw(st.floats(1.05, 1.4)) if thermal == "polytropic" else None,
            "T0": draw(st.floats(263.0, 313.0)), "ambient": draw(st.floats(263.0, 313.0)),
            "h_out": draw(st.floats(1.0, 20.0)) if thermal == "heat-transfer" else 5.0}


@pytest.mark.slow
@pytest.mark.parametrize("thermal", list(THERMALS))
@pytest.mark.parametrize("scenario", list(SCENARIOS))
@settings(max_examples=_EXPLORE or 3, deadline=None, derandomize=not _EXPLORE, database=None,
          suppress_health_check=[HealthCheck.too_slow],
          phases=[Phase.explicit, Phase.generate])  # no shrinking: each example runs two engines
@given(data=st.data())
def test_random_single_run_equals_batch(scenario, thermal, data):
    """Single run (gas="ideal") vs batch over the review's ranges, 3 examples per scenario ×
    thermal model (24 in all); orientation, component, sizes, pressures and temperatures drawn."""
    c = data.draw(_random_case(scenario, thermal), label="case")
    kw = {"thermal": thermal, "n": c["n"], "T0": c["T0"], "ambient": c["ambient"], "h_out": c["h_out"]}
    where = (f"{scenario} {thermal} {c['vessel'].orientation} {c['kind']} V={c['vessel'].V:.4g} m3 "
             f"p0={c['p0']:.6g} until={c['until']:.6g} other={c['other']:.6g} Pa, {c['component'].to_dict()}")
    try:
        if scenario == "charge":
            r = airtank.charge(p0=c["p0"], until=c["until"], supply=c["other"], inlet=c["component"],
                               vessel=c["vessel"], gas="ideal", **kw)
        else:
            r = airtank.discharge(p0=c["p0"], until=c["until"], back=c["other"], outlet=c["component"],
                                  vessel=c["vessel"], gas="ideal", **kw)
    except AirtankError as exc:
        r, err = None, exc
    if scenario == "charge":
        df = batch_charge(c["p0"], c["until"], c["other"], inlet=c["component"], vessel=c["vessel"], **kw)
    else:
        df = batch_discharge(c["p0"], c["until"], c["other"], outlet=c["component"], vessel=c["vessel"], **kw)
    status = df["status"].iloc[0]
    if r is None:
        assert status != "reached", f"the single run refuses ({err}), the batch gives a result: {where}"
        return
    assert status == "reached", f"the batch ends '{status}', the single run reaches the target: {where}"
    _assert_same(f"single run vs batch [{where}]", _state(r), _row(df, 0))
