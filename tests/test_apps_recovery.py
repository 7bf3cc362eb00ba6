"""Exhaust-air recovery (issue 7) against independent isothermal algebra.

Transfers stop on a terminal event (rtol 1e-9): pressures agree with the algebra to about
1e-9; we assert 1e-7.  Bookkeeping identities (mass balance, per-year arithmetic) hold to
round-off: 1e-9.
"""

from __future__ import annotations

import itertools
import math

import pytest

from airtank.apps.recovery import recovery
from airtank.constants import R_AIR, RHO_NORMAL
from airtank.errors import InputError

PA = 101325.0
T = 293.15
CYL = {"bore": "32 mm", "rod": "12 mm", "stroke": "100 mm", "p_extend": "6 bar(g)", "rate": "10/min"}
VCAP = math.pi / 4 * 0.032**2 * 0.1
VROD = VCAP - math.pi / 4 * 0.012**2 * 0.1


def test_collect_matches_isothermal_recursion_fig11_shape():
    r = recovery(**CYL, tank="0.5 L", mode="collect", cycles=6)
    pe, Vt, eq = 6e5 + PA, 0.5e-3, 0.99
    pt = PA
    got = r.cycles["p_tank_Pa"]
    for k in range(6):
        peq = (pe * VCAP + pt * Vt) / (VCAP + Vt)
        pc = peq + (1 - eq) * (pe - peq)          # the transfer stops at 99 % of the way
        pt = pt + (pe - pc) * VCAP / Vt
        assert got[k] == pytest.approx(pt, rel=1e-7)
    # Fig. 11 shape: rising, with shrinking steps, below the supply pressure
    steps = [b - a for a, b in itertools.pairwise(got)]
    assert all(s > 0 for s in steps)
    assert all(b < a for a, b in itertools.pairwise(steps))
    assert got[-1] < pe
    assert r.per_cycle["m_saved_kg"] == 0.0   # collecting only saves nothing yet


def test_no_tank_no_savings_and_standard_consumption():
    r = recovery(**CYL, tank=0, p_retract="3 bar(g)")
    pc, py = r.per_cycle, r.per_year
    assert pc["m_saved_kg"] == 0.0 and pc["saved_fraction"] == 0.0
    assert py["E_saved_kWh"] == 0.0 and py["cost_saved"] == 0.0
    assert r.timing["penalty_s"] == 0.0
    # supply air per cycle: each chamber from atmospheric to its pressure (the retract fill
    # stops at 99 % of the way, like every transfer)
    p_fill = PA + 0.99 * 3e5
    m = (6e5 * VCAP + (p_fill - PA) * VROD) / (R_AIR * T)
    assert pc["m_standard_kg"] == pytest.approx(m, rel=1e-7)


def test_retract_reuse_saves_air_and_balances_close():
    r = recovery(**CYL, tank="0.5 L", p_retract="3 bar(g)", price="0.2 EUR/kWh")
    pc = r.per_cycle
    assert pc["steady"]
    m_retract = pc["m_standard_kg"] - pc["m_exhaust_cap_kg"]
    assert 0 < pc["m_saved_kg"] <= m_retract * (1 + 1e-9)   # at most the whole retract stroke
    assert pc["m_recovered_kg"] < pc["m_exhaust_cap_kg"]
    # steady state: what enters the tank per cycle leaves it for the rod chamber
    assert pc["m_recovered_kg"] == pytest.approx(pc["m_saved_kg"], rel=1e-5)
    b = r.balances
    assert b["mass_balance_rel_error"] < 1e-12
    assert b["transfer_mass_rel_error"] < 1e-12
    assert b["transfer_energy_rel_error"] < 1e-9
    assert 0 < r.timing["penalty_s"] < r.timing["cycle_period_s"]


def test_adiabatic_transfers_close_energy_balance():
    r = recovery(**CYL, tank="0.5 L", p_retract="3 bar(g)", thermal="adiabatic", max_cycles=20)
    assert r.balances["transfer_energy_rel_error"] < 1e-8
    assert r.balances["mass_balance_rel_error"] < 1e-12
    assert max(r.cycles["T_tank_K"]) > T      # the tank takes in warmer-than-tank exhaust


def test_bigger_tank_saves_more_until_the_retract_stroke_is_covered():
    small = recovery(**CYL, tank="0.2 L", p_retract="3 bar(g)")
    big = recovery(**CYL, tank="0.5 L", p_retract="3 bar(g)")
    m_retract = big.per_cycle["m_standard_kg"] - big.per_cycle["m_exhaust_cap_kg"]
    assert big.per_cycle["m_saved_kg"] == pytest.approx(m_retract, rel=1e-9)   # saturated
    assert 0 < small.per_cycle["m_saved_kg"] < 0.95 * m_retract


def test_per_year_arithmetic():
    r = recovery(**CYL, tank="0.5 L", p_retract="3 bar(g)", hours="2000 h", spc="0.12 kWh/Nm3",
                 price="0.25 EUR/kWh")
    m = r.per_cycle["m_saved_kg"]
    n = 10 / 60 * 2000 * 3600
    assert r.per_year["cycles"] == pytest.approx(n, rel=1e-12)
    e = m * n / RHO_NORMAL * 0.12
    assert r.per_year["E_saved_kWh"] == pytest.approx(e, rel=1e-9)
    assert r.per_year["cost_saved"] == pytest.approx(0.25 * e, rel=1e-9)
    assert r.per_year["currency"] == "EUR"
    # ideal (isothermal) compression work of the saved air is below the spc figure
    assert 0 < r.per_cycle["E_saved_isothermal_ideal_J"] < r.per_cycle["E_saved_spc_J"]


def test_booster_exergy_balance():
    r = recovery(**CYL, tank="0.5 L", mode="booster", booster_ratio=5, booster_efficiency=0.6)
    pe = 6e5 + PA
    p_low = pe / 5
    p_hi = r.per_cycle["p_tank_after_recovery_Pa"]
    assert r.per_cycle["p_tank_Pa"] == pytest.approx(p_low, rel=1e-12)

    def f(p):
        return p * math.log(p / PA) - p

    X = 0.5e-3 * (f(p_hi) - f(p_low))
    m_ret = 0.6 * X / (R_AIR * T * math.log(pe / PA))
    assert r.per_cycle["m_saved_kg"] == pytest.approx(m_ret, rel=1e-9)
    drawn = (p_hi - p_low) * 0.5e-3 / (R_AIR * T)
    assert m_ret < drawn
    assert r.balances["mass_balance_rel_error"] < 1e-12


def test_booster_ratio_one_below_tank_returns_nothing():
    # ratio 1: the tank would have to reach the supply pressure, which the exhaust never does
    r = recovery(**CYL, tank="0.5 L", mode="booster", booster_ratio=1.0, max_cycles=30)
    assert r.per_cycle["m_saved_kg"] == 0.0


@pytest.mark.parametrize(("kw", "param", "match"), [
    ({"mode": "booster", "booster_ratio": 0.8}, "booster_ratio", "below 1"),
    ({"mode": "booster"}, "booster_ratio", "needs booster_ratio"),
    ({"booster_ratio": 2}, "booster_ratio", "only with mode='booster'"),
    ({"mode": "reuse"}, "mode", "use retract"),
    ({"rod": "40 mm"}, "rod", "not smaller than the bore"),
    ({"p_retract": "7 bar(g)"}, "p_retract", "above p_extend"),
    ({"p_extend": "6 bar"}, "p_extend", "gauge or absolute"),
    ({"tank": "-1 L"}, "tank", "negative"),
    ({"rate": "0/min"}, "rate", "positive"),
    ({"thermal": "heat-transfer"}, "thermal", "isothermal"),
    ({"equalisation": 1.5}, "equalisation", "outside"),
    ({"spc": "0.1 kWh/m3 FAD"}, "spc", "kWh/Nm3"),
    ({"price": "cheap"}, "price", "EUR/kWh"),
])
def test_bad_input(kw, param, match):
    args = dict(CYL, tank="0.5 L", cycles=1)
    args.update(kw)
    with pytest.raises(InputError, match=match) as ei:
        recovery(**args)
    assert ei.value.param == param
