"""Air-brake reservoirs (issue 7) against closed forms and the regulations' arithmetic.

Tolerances: the applications run the engine to equalisation (terminal event when the
relative mass rate × t < 1e-9), so pressures agree with the closed forms to ~1e-9
relative; we assert 1e-7.  Charging and leak-down stop on events (rtol 1e-9): 1e-7.
"""

from __future__ import annotations

import math

import pytest

from airtank.apps.brake import brake
from airtank.constants import KAPPA_AIR, PSI, R_AIR, RHO_ANR, T_ANR
from airtank.errors import InputError

PA = 101325.0
T = 293.15


def one(V="40 L", Vc="4 x 0.75 L", n=8, **kw):
    return brake(circuits=[{"name": "service", "reservoir": V, "chambers": Vc}], cut_out="8 bar(g)",
                 applications=n, **kw)


def gauge(ps):
    return [p - PA for p in ps]


@pytest.mark.parametrize("valve", ["C=2 dm3/(s*bar), b=0.3", "d=4 mm, cd=0.8"])
def test_isothermal_law_gauge(valve):
    # p_N(g) = p_0(g) * (Vr/(Vr+Vc))^N: exact for chambers exhausted to the atmosphere
    r = one(brake_valve=valve)
    ps = gauge(r.applications["circuits"][0]["p_Pa"])
    ratio = 40.0 / 43.0
    for N, p in enumerate(ps):
        assert p == pytest.approx(8e5 * ratio**N, rel=1e-7)
    assert r.applications["mass_balance_rel_error"] < 1e-10


def test_absolute_form_is_not_the_law():
    # the same law in absolute pressure would be wrong by more than 5 % after 8 applications
    ps = one().applications["circuits"][0]["p_Pa"]
    assert abs(ps[8] / (ps[0] * (40 / 43) ** 8) - 1) > 0.05


def test_adiabatic_without_rewarm_same_pressures_colder_reservoir():
    # rigid adiabatic tanks of ideal gas conserve sum(pV)/(kappa-1): same pressures
    r = one(thermal="adiabatic")
    c = r.applications["circuits"][0]
    for N, p in enumerate(gauge(c["p_Pa"])):
        assert p == pytest.approx(8e5 * (40 / 43) ** N, rel=1e-7)
    # the reservoir gas expands isentropically: T_N = T0 (p_N/p0)^((k-1)/k)
    e = (KAPPA_AIR - 1) / KAPPA_AIR
    assert c["T_K"][8] == pytest.approx(T * (c["p_Pa"][8] / c["p_Pa"][0]) ** e, rel=1e-6)
    assert c["T_K"][8] < T - 30
    assert r.applications["energy_balance_rel_error"] < 1e-8


def test_adiabatic_application_isothermal_recovery():
    # each application adiabatic, reservoir back to ambient at constant mass:
    # p_{k+1} = p_k^((k-1)/k) * p_eq^(1/k), p_eq = (Vr p_k + Vc p_a)/(Vr + Vc)
    r = one(thermal="adiabatic", rewarm=True)
    ps = r.applications["circuits"][0]["p_Pa"]
    p = ps[0]
    Vr, Vc = 40.0, 3.0
    for N in range(1, 9):
        peq = (Vr * p + Vc * PA) / (Vr + Vc)
        p = p ** ((KAPPA_AIR - 1) / KAPPA_AIR) * peq ** (1 / KAPPA_AIR)
        assert ps[N] == pytest.approx(p, rel=1e-7)
    # the reported closed form is this recursion too
    assert r.applications["circuits"][0]["p_closed_form_Pa"] == pytest.approx(ps, rel=1e-7)
    # less air is used per application than isothermally (the chamber air is hot)
    assert ps[8] - PA > 8e5 * (40 / 43) ** 8 * 1.05


def test_heat_transfer_applications_between_the_limits():
    # 5 s applications with wall heat transfer: the reservoir gas takes heat from its wall, so it
    # lies above the isentrope through its start state (and below ambient)
    ht = one(thermal="heat-transfer", n=3)
    c = ht.applications["circuits"][0]
    e = (KAPPA_AIR - 1) / KAPPA_AIR
    for k in range(1, 4):
        assert T * (c["p_Pa"][k] / c["p_Pa"][0]) ** e < c["T_K"][k] < T
    assert ht.applications["application_time_s"] == 5.0
    assert ht.applications["circuits"][0]["p_closed_form_Pa"] is None
    assert ht.applications["mass_balance_rel_error"] < 1e-10
    assert ht.applications["energy_balance_rel_error"] < 1e-8


def test_t90_of_a_chamber_fed_by_a_large_reservoir():
    # a 1 m3 reservoir hardly drops (0.2 %): the chamber fills like a tank from a constant supply,
    # sim.closed.charge_time (isothermal); 0.5 % covers the reservoir's drop and the sampling
    from airtank.sim.closed import charge_time

    r = brake(circuits=[{"name": "s", "reservoir": "1 m3", "chambers": "2 L"}], cut_out="8 bar(g)",
              applications=1)
    p_end = r.applications["circuits"][0]["p_Pa"][1]
    t = charge_time(PA, PA + 0.9 * (p_end - PA), p_end, 2e-3, 2e-8, 0.3, T, T, 1.0)
    assert r.applications["t90_s"][0] == pytest.approx(t, rel=5e-3)


def test_short_applications_leave_more_air():
    full = one(n=1)
    short = one(n=1, application_time="0.1 s")
    assert short.applications["circuits"][0]["p_Pa"][1] > full.applications["circuits"][0]["p_Pa"][1]


def test_supply_and_identical_circuits_share_through_check_valves():
    r = brake(circuits=[{"name": "primary", "reservoir": "30 L", "chambers": "2 x 1 L"},
                        {"name": "secondary", "reservoir": "30 L", "chambers": "2 x 1 L"}],
              supply="40 L", cut_out="8 bar(g)")
    ratio = 100.0 / 104.0
    for cr in r.applications["circuits"]:
        for N, p in enumerate(gauge(cr["p_Pa"])):
            assert p == pytest.approx(8e5 * ratio**N, rel=1e-6)
    for N, p in enumerate(gauge(r.applications["supply"]["p_Pa"])):
        assert p == pytest.approx(8e5 * ratio**N, rel=1e-6)


def test_unequal_circuits_conserve_mass_and_stay_between_bounds():
    # circuit A (20 L, 4 L chambers) draws the supply down; B (20 L, 0.5 L) hardly: the check
    # valves make the split depend on the dynamics, but isothermal mass is conserved exactly
    r = brake(circuits=[{"name": "A", "reservoir": "20 L", "chambers": "4 L"},
                        {"name": "B", "reservoir": "20 L", "chambers": "0.5 L"}],
              supply="20 L", cut_out="8 bar(g)", applications=1)
    a, b = (c["p_Pa"][1] for c in r.applications["circuits"])
    s = r.applications["supply"]["p_Pa"][1]
    p0 = 8e5 + PA
    # chambers end at their reservoir's pressure; sum of p V over all volumes is conserved
    assert 20 * s + 24 * a + 20.5 * b == pytest.approx(60 * p0 + 4.5 * PA, rel=1e-9)
    ag, bg = a - PA, b - PA
    assert 8e5 * 20 / 24 < ag < 8e5 * 40 / 44       # fed, but at most as much as A alone with the supply
    assert 8e5 * 20 / 20.5 < bg < 8e5               # its reservoir dipped while its chambers filled
    #                                                 and the supply topped it up through the check valve
    assert r.applications["circuits"][0]["p_closed_form_Pa"] is None


def test_fmvss_volume_rule_and_build_up_time():
    # ratio exactly 12; constant FAD chosen so that 85 -> 100 psi takes 20 s (isothermal)
    V, Vc = 0.048, 0.004
    dm = 15 * PSI * V / (R_AIR * T)
    q = dm / 20.0
    r = brake(circuits=[{"name": "s", "reservoir": V, "chambers": Vc}], cut_out="125 psig",
              compressor={"fad": q})
    ch = {c["name"]: c for c in r.checks}
    assert ch["reservoir volume"]["value"] == pytest.approx(12.0, rel=1e-12)
    assert ch["reservoir volume"]["pass"] is True
    fm = r.charging["fmvss_85_100_psi"]
    assert fm["time_s"] == pytest.approx(20.0, rel=1e-7)
    assert fm["allowed_s"] == pytest.approx(25.0, rel=1e-12)
    b = ch["compressor build-up 85→100 psi"]
    assert b["pass"] is True and b["margin"] == pytest.approx(5.0, rel=1e-6)
    slow = brake(circuits=[{"name": "s", "reservoir": V, "chambers": Vc}], cut_out="125 psig",
                 compressor={"fad": q * 0.7})
    b2 = {c["name"]: c for c in slow.checks}["compressor build-up 85→100 psi"]
    assert b2["pass"] is False and b2["value"] == pytest.approx(20 / 0.7, rel=1e-7)


def test_larger_reservoirs_allow_longer_build_up():
    r = brake(circuits=[{"name": "s", "reservoir": "60 L", "chambers": "2 L"}], cut_out="8 bar(g)",
              compressor={"fad": "300 L/min ANR"})
    assert r.charging["fmvss_85_100_psi"]["allowed_s"] == pytest.approx(25 * 60 / 24, rel=1e-12)


def test_delivery_curve_charging_time():
    # q falls linearly with p: t = V/(R T) * ln(q1/q2) / (-slope), independent of the engine
    r = brake(circuits=[{"name": "s", "reservoir": "50 L", "chambers": "2 L"}], cut_out="10 bar(g)",
              compressor={"delivery": [["0 bar(g)", "400 L/min ANR"], ["10 bar(g)", "300 L/min ANR"]]})
    q1, q2 = 400e-3 / 60 * RHO_ANR, 300e-3 / 60 * RHO_ANR
    slope = (q2 - q1) / 10e5
    t = 0.05 / (R_AIR * T) * math.log(q2 / q1) / slope
    chg = r.charging["charge"]
    assert chg["time_s"] == pytest.approx(t, rel=1e-7)
    assert chg["time_isothermal_closed_form_s"] == pytest.approx(t, rel=1e-12)


def test_leak_down_choked_closed_form():
    # choked leak through C: dp/dt = -C rho0 sqrt(T0/T) R T p / V -> exponential decay
    C = 0.05e-8
    r = brake(circuits=[{"name": "s", "reservoir": "40 L", "chambers": "2 L"}], cut_out="8 bar(g)",
              leak=f"C={C / 1e-8} dm3/(s*bar), b=0.528")
    tau = 0.04 / (C * RHO_ANR * math.sqrt(T_ANR / T) * R_AIR * T)
    p0 = 8e5 + PA
    assert r.leak["dp_Pa"] == pytest.approx(p0 * (1 - math.exp(-300 / tau)), rel=1e-7)


@pytest.mark.parametrize(("drop", "ok"), [(0.19e5, True), (0.21e5, False)])
def test_leak_down_pass_fail(drop, ok):
    # leak_flow q at cut-out (choked) gives an exponential with tau = p0 V / (q R T)
    p0, V, t = 8e5 + PA, 0.04, 300.0
    tau = -t / math.log(1 - drop / p0)
    q = p0 * V / (tau * R_AIR * T)
    r = brake(circuits=[{"name": "s", "reservoir": V, "chambers": "2 L"}], cut_out=p0, leak_flow=q)
    ch = {c["name"]: c for c in r.checks}["idle leak-down"]
    assert ch["value"] == pytest.approx(drop, rel=1e-6)
    assert ch["pass"] is ok
    assert ch["margin"] == pytest.approx(0.2e5 - drop, rel=1e-4)


def test_ece_r13_after_8_applications():
    p8 = PA + 8e5 * (40 / 43) ** 8
    good = one(p_secondary=p8 - 1e4)  # SI floats are Pa absolute
    bad = one(p_secondary=p8 + 1e4)
    g = {c["name"]: c for c in good.checks}["8 applications (service)"]
    b = {c["name"]: c for c in bad.checks}["8 applications (service)"]
    assert g["pass"] is True and g["margin"] == pytest.approx(1e4, rel=1e-4)
    assert b["pass"] is False and b["margin"] == pytest.approx(-1e4, rel=1e-4)


def test_unevaluated_checks_say_why():
    r = one()
    notes = {c["name"]: c for c in r.checks}
    assert notes["8 applications (service)"]["pass"] is None
    assert "p_secondary" in notes["8 applications (service)"]["note"]
    assert "leak" in notes["idle leak-down"]["note"]
    assert r.passed is False or all(c["pass"] in (True, None) for c in r.checks)


def test_trailer_reservoir_rule():
    r = brake(circuits=[{"name": "tractor", "reservoir": "60 L", "chambers": "4 x 1 L"},
                        {"name": "trailer", "reservoir": "60 L", "chambers": "6 x 1.2 L", "vehicle": "trailer"}],
              cut_out="8 bar(g)", applications=1)
    ch = {c["name"]: c for c in r.checks}
    assert ch["reservoir volume"]["value"] == pytest.approx(15.0)
    assert ch["trailer reservoir volume (trailer)"]["value"] == pytest.approx(60 / 7.2)
    assert ch["trailer reservoir volume (trailer)"]["pass"] is True


def test_parking_circuit_loses_nothing():
    r = brake(circuits=[{"name": "service", "reservoir": "40 L", "chambers": "2 L"},
                        {"name": "parking", "reservoir": "20 L", "service": False}],
              cut_out="8 bar(g)", applications=3)
    park = r.applications["circuits"][1]["p_Pa"]
    assert park == pytest.approx([8e5 + PA] * len(park), rel=1e-12)


@pytest.mark.parametrize(("kw", "param", "match"), [
    ({"circuits": [{"name": "s", "reservoir": "3 L", "chambers": "2 x 2 L"}]}, "circuits[0].chambers",
     "not smaller than its reservoir"),
    ({"circuits": [{"name": "s", "reservoir": "30 L", "service": True}]}, "circuits[0].chambers",
     "no brake chambers"),
    # the circuit (like its other keys' errors), not "--colour", which is no option
    ({"circuits": [{"name": "s", "reservoir": "30 L", "chambers": "1 L", "colour": "red"}]}, "circuits[0]",
     "unknown key"),
    ({"circuits": [{"name": "s", "reservoir": "30 L", "chambers": "1 L", "vehicle": "bike"}]},
     "circuits[0].vehicle", "use truck"),
    ({"circuits": []}, "circuits", "at least one circuit"),
    ({"cut_out": None}, "cut_out", "cut-out"),
    ({"cut_out": "8 bar"}, "cut_out", "gauge or absolute"),
    ({"cut_in": "9 bar(g)"}, "cut_in", "below cut-out"),
    ({"applications": 0}, "applications", "1–100"),
    ({"leak": "d=0.3 mm, cd=0.6", "leak_flow": "1 L/min ANR"}, "leak", "not both"),
    ({"compressor": {"fad": "300 L/min"}}, "compressor.fad", "reference state"),
    ({"compressor": {"fad": "300 L/min ANR", "delivery": []}}, "compressor", "either fad"),
])
def test_bad_input(kw, param, match):
    base = {"circuits": [{"name": "s", "reservoir": "40 L", "chambers": "2 L"}], "cut_out": "8 bar(g)",
            "applications": 1}
    base.update(kw)
    with pytest.raises(InputError, match=match) as ei:
        brake(**base)
    assert ei.value.param == param
