"""Two receivers joined by a pipe (issue 6): closed-form modes against solve_ivp, the
large-pipe limit (one receiver of V1 + V2), mass balance with switching, case files."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from airtank.constants import R_AIR
from airtank.errors import InputError
from airtank.system import Compressor, ConstantDemand, Plant, ScheduleDemand, parse_case, simulate
from airtank.system.compressors import LOADED
from airtank.system.engine import run
from airtank.system.network import Secondary, run_network

T = 293.15
RT = R_AIR * T


def test_against_solve_ivp_without_switching():
    # compressor always loaded, stepped demand at the secondary, leaks at both: the modal
    # closed form must match DOP853 at rtol 1e-11 to within 1e-3 Pa (rtol ~1e-9)
    from scipy.integrate import solve_ivp

    c = Compressor("A", fad=0.15, power_loaded=45e3, power_unloaded=12e3, load_pressure=7.5e5,
                   unload_pressure=50e5)
    plant = Plant(1.0, T, [c], ConstantDemand(0.01), leak_coefficient=1e-8, p0=8e5, initial_states=[LOADED])
    dem2 = ScheduleDemand(200.0, [0.0, 50.0, 120.0], [0.05, 0.2, 0.1])
    G = 0.1 / 2e4
    raw = run_network(plant, Secondary(2.0, G, dem2, 5e-9), 200.0, 1.0)

    def f(t, x):
        p1, p2 = x
        d2 = dem2.values_at(np.array([t]))[0]
        return [RT / 1.0 * (0.15 - 0.01 - 1e-8 * p1 - G * (p1 - p2)),
                RT / 2.0 * (G * (p1 - p2) - d2 - 5e-9 * p2)]

    sol = solve_ivp(f, (0, 200), [8e5, 8e5], rtol=1e-11, atol=1e-6, t_eval=np.arange(201.0),
                    max_step=0.05, method="DOP853")
    np.testing.assert_allclose(raw.samples["p_Pa"], sol.y[0], atol=1e-3)
    np.testing.assert_allclose(raw.samples["p2_Pa"], sol.y[1], atol=1e-3)
    assert raw.p2_min < raw.p_min  # the consumer side sits below the compressor side


def test_large_pipe_is_one_receiver_of_both_volumes():
    c = Compressor("A", fad=0.15, power_loaded=45e3, power_unloaded=12e3, load_pressure=7.5e5,
                   unload_pressure=8.5e5, blowdown_time=20.0)
    pl = Plant(1.0, T, [c], ConstantDemand(0.0), p0=8.5e5)
    net = run_network(pl, Secondary(2.0, 1e-2, ConstantDemand(0.075)), 3600.0, 60.0)
    one = run(Plant(3.0, T, [c], ConstantDemand(0.075), p0=8.5e5), 3600.0, 60.0)
    assert net.machines[0].loads == one.machines[0].loads
    # pipe time constant V/(R T G) ~ 1 ms: cycle times agree to ~1e-4
    np.testing.assert_allclose(net.machines[0].load_times, one.machines[0].load_times, rtol=1e-4)
    assert net.machines[0].E_J == pytest.approx(one.machines[0].E_J, rel=1e-4)


def test_mass_balance_with_switching():
    a = Compressor("A", fad=0.12, power_loaded=40e3, power_unloaded=10e3, load_pressure=7.4e5,
                   unload_pressure=8.4e5, run_on_time=120.0, blowdown_time=30.0)
    b = Compressor("B", fad=0.08, power_loaded=30e3, power_unloaded=8e3, load_pressure=7.2e5,
                   unload_pressure=8.2e5, run_on_time=60.0)
    pl = Plant(1.5, T, [a, b], ConstantDemand(0.02), leak_coefficient=1e-8, p0=8.3e5, min_pressure=7.3e5)
    sec = Secondary(1.0, 0.12 / 3e4, ScheduleDemand(1800.0, [0.0, 600.0, 1200.0], [0.05, 0.15, 0.09]), 4e-9)
    r = run_network(pl, sec, 5400.0, 10.0)
    delivered = sum(m.m_kg for m in r.machines)
    dm = (1.5 * (r.p_end - 8.3e5) + 1.0 * (r.p2_end - 8.3e5)) / RT
    assert delivered - r.leak_kg - r.demand_kg - dm == pytest.approx(0.0, abs=1e-9 * delivered)
    assert sum(m.loads for m in r.machines) > 10 and r.below_s > 0


BASE = {
    "receiver": {"volume": "1.5 m3"},
    "compressor": [{"name": "A", "fad": "7.5 m3/min FAD", "power_loaded": "45 kW",
                    "power_unloaded": "12 kW", "load_pressure": "6.5 bar(g)",
                    "unload_pressure": "7.5 bar(g)"}],
    "secondary": {"volume": "1 m3", "pressure_drop": "0.3 bar", "design_flow": "6 m3/min FAD"},
    "demand": [{"flow": "4 m3/min FAD", "at": "secondary"}, {"flow": "0.5 m3/min FAD"}],
    "network": {"min_pressure": "6 bar(g)"},
    "simulation": {"duration": "2 h"},
}


def test_case_with_secondary_receiver():
    d = simulate(copy.deepcopy(BASE)).to_dict()
    s = d["secondary"]
    assert s["receiver_volume_m3"] == 1.0 and s["p_min_Pa"] < d["p_min_Pa"]
    assert d["p_enduse_min_Pa"] == s["p_min_Pa"]
    assert abs(d["mass_balance_error_kg"]) < 1e-9 * d["delivered_kg"]
    # steady pipe flow 4 m3/min over G = 6 m3/min / 0.3 bar: the secondary sits 0.2 bar lower
    assert s["p_mean_Pa"] == pytest.approx(d["p_mean_Pa"] - 0.2e5, abs=0.02e5)


def test_case_secondary_errors():
    bad = copy.deepcopy(BASE)
    del bad["secondary"]
    with pytest.raises(InputError, match="no \\[secondary\\] receiver"):
        parse_case(bad)
    bad = copy.deepcopy(BASE)
    bad["secondary"]["pressure_drop"] = "0.3 bar(g)"
    with pytest.raises(InputError, match=r"secondary\.pressure_drop"):
        parse_case(bad)
    bad = copy.deepcopy(BASE)
    bad["network"]["pipe_pressure_drop"] = "0.2 bar"
    with pytest.raises(InputError, match="described there"):
        parse_case(bad)


def test_two_receiver_example_through_the_cli(capsys):
    import json
    from pathlib import Path

    from airtank.cli.main import main

    ex = Path(__file__).resolve().parents[1] / "examples" / "system-two-receivers.toml"
    assert main(["system", str(ex), "--duration", "8 h", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["secondary"]["p_min_Pa"] < d["p_min_Pa"] and d["energy_kWh"] > 0
    assert main(["system", str(ex), "--duration", "1 h"]) == 0
    assert "p min (secondary receiver)" in capsys.readouterr().out
