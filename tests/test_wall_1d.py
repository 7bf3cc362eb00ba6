"""The 1-D wall and the gas-temperature sensor (issue 14, items 2 and 6)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import airtank
from airtank.errors import InputError
from airtank.sim import physics
from airtank.sim.tank import Vessel, wall_nodes
from airtank.thermo import heat


def test_slab_conduction_matches_the_series_solution():
    # a slab (uniform area) insulated on the gas side (Q = 0), cooled by h_o on the outer
    # side, from a uniform temperature: Incropera eq. 5.39-5.42, θ/θ_i = Σ C_n e^{−ζ_n² Fo}
    # cos(ζ_n x/L), ζ tan ζ = Bi, x measured from the insulated face.  20 nodes: the finite
    # volumes are second order, ~1e-3 of θ_i here; tolerance 5e-3 θ_i
    L, k, rho_c, h, A = 0.025, 45.0, 7800.0 * 500.0, 1800.0, 1.0  # Bi = h L/k = 1
    n = 21
    dx = L / (n - 1)
    C = np.full(n, rho_c * A * dx)
    C[0] = C[-1] = rho_c * A * dx / 2
    G = np.full(n - 1, k * A / dx)
    Ti, Ta = 350.0, 300.0
    t_end = 60.0
    sol = solve_ivp(lambda t, y: physics.wall_conduction_rates(y, 0.0, h, A, Ta, C, G), (0, t_end), np.full(n, Ti),
                    method="LSODA", rtol=1e-9, atol=1e-9)
    Bi = h * L / k
    zetas = [brentq(lambda z: z * math.tan(z) - Bi, (j) * math.pi + 1e-9, (j + 0.5) * math.pi - 1e-9)
             for j in range(8)]
    Fo = k / rho_c * t_end / L**2
    for x_star, node in ((0.0, 0), (1.0, n - 1)):  # insulated face = inner surface, outer surface
        theta = sum(4 * math.sin(z) / (2 * z + math.sin(2 * z)) * math.exp(-z * z * Fo) * math.cos(z * x_star)
                    for z in zetas)
        assert (sol.y[node, -1] - Ta) / (Ti - Ta) == pytest.approx(theta, abs=5e-3)


def test_wall_nodes_add_up_to_the_lumped_wall():
    v = Vessel(0.273, 1.524, 0.025, "vertical")
    C, G = wall_nodes(v)
    assert sum(C) == pytest.approx(v.wall_mass * v.wall_cp, rel=1e-12)
    # conductance between the surfaces in series: t/(k A_mean) for the linear area (± 1 %)
    R = sum(1.0 / g for g in G)
    assert R == pytest.approx(v.wall / (45.0 * 0.5 * (v.A_inner + v.A_outer)), rel=1e-2)


def test_thin_wall_limit_equals_the_lumped_wall():
    # a 2 mm aluminium wall: Bi ~ 1e-4, the 1-D wall is isothermal through its thickness and
    # must give the lumped wall's run (tolerance 0.02 K: the conduction drop q t/k here)
    kw = dict(inlet="d=6 mm, cd=0.8", vessel="D=0.3 m, L=0.9 m, wall=2 mm, material=aluminium", gas="ideal")
    a = airtank.charge("0 bar(g)", "6 bar(g)", "8 bar(g)", wall="lumped", **kw)
    b = airtank.charge("0 bar(g)", "6 bar(g)", "8 bar(g)", wall="1d", **kw)
    assert a.wall["model"] == "lumped" and b.wall["model"] == "1d"
    assert b.time_s == pytest.approx(a.time_s, rel=1e-4)
    assert abs(b.T[0].max() - a.T[0].max()) < 0.02
    for t in (1.0, 3.0, a.time_s):
        assert abs(np.interp(t, b.t, b.Tw[0]) - np.interp(t, a.t, a.Tw[0])) < 0.02
        assert abs(np.interp(t, b.t, b.Tw_outer[0]) - np.interp(t, b.t, b.Tw[0])) < 0.02
    # auto keeps the lumped wall here
    c = airtank.charge("0 bar(g)", "6 bar(g)", "8 bar(g)", **kw)
    assert c.wall["model"] == "lumped" and c.wall["conduction_drop_lumped_K"] < 1.0


def test_thick_wall_is_chosen_automatically_and_reported():
    r = airtank.discharge("150 bar(a)", "20 bar(a)", outlet="nozzle, d=6.35 mm, cd=0.8", fluid="nitrogen",
                          vessel="D=0.273 m, L=1.524 m, wall=25 mm, orientation=vertical", gas="ideal")
    assert r.wall["model"] == "1d" and r.wall["conduction_drop_lumped_K"] > 1.0
    assert any(a.startswith("wall: 1-D radial conduction") for a in r.assumptions)
    d = r.to_dict()
    # the gas cools the inner surface first: inner below outer, both in the JSON with units
    assert d["final"]["Tw_inner_K"] < d["final"]["Tw_outer_K"]
    assert len(d["series"]["Tw_outer_K"]) == len(d["series"]["t_s"])
    with pytest.raises(InputError, match="wall model"):
        airtank.discharge("150 bar(a)", "20 bar(a)", outlet="nozzle, d=6.35 mm, cd=0.8", volume="50 L", wall="2d")
    with pytest.raises(InputError, match="wall is only used"):
        airtank.discharge("10 bar(a)", "2 bar(a)", outlet="d=2 mm, cd=0.8", volume="50 L", thermal="adiabatic",
                          wall="1d")


def test_sensor_step_and_ramp_responses():
    t = np.linspace(0.0, 20.0, 401)
    step = np.where(t > 0, 310.0, 300.0)
    step[0] = 300.0
    # a step at t = 0+ (the first interval ramps over 0.05 s): 1 − e^{−t/τ} after it
    s = heat.sensor_response(t, step, 2.0)
    k = t > 1.0
    assert np.allclose(s[k], 310.0 - 10.0 * np.exp(-(t[k] - 0.025) / 2.0), atol=2e-3)
    ramp = 300.0 + 0.5 * t
    s = heat.sensor_response(t, ramp, 3.0)
    assert s[-1] == pytest.approx(ramp[-1] - 0.5 * 3.0 * (1 - math.exp(-20.0 / 3.0)), abs=1e-9)
    assert np.all(heat.sensor_response(t, ramp, 0.0) == ramp)


def test_bead_time_constant_by_hand():
    # τ = ρ c d²/(12 k): 0.25 mm bead in air at 300 K (k = 0.0261 W/(m K))
    k = heat.conductivity(300.0)
    assert k == pytest.approx(0.0261, abs=3e-4)
    assert heat.bead_time_constant(0.25e-3, 300.0) == pytest.approx(8700 * 450 * 0.25e-3**2 / (12 * k), rel=1e-12)


def test_sensor_in_the_result():
    kw = dict(inlet="d=4 mm, cd=0.8", volume="20 L", gas="ideal")
    r = airtank.charge("0 bar(g)", "6 bar(g)", "8 bar(g)", sensor_tau="2 s", **kw)
    assert r.sensor == {"model": "first-order", "tau_s": 2.0}
    # the sensor lags the heating gas: below the gas at its peak, reads the start value first
    k = int(np.argmax(r.T[0]))
    assert r.T_sensed[0, k] < r.T[0, k] and r.T_sensed[0, 0] == r.T[0, 0]
    d = r.to_dict()
    assert "T_sensed_K" in d["final"] and len(d["series"]["T_sensed_K"]) == len(d["series"]["t_s"])
    b = airtank.charge("0 bar(g)", "6 bar(g)", "8 bar(g)", sensor_d="0.5 mm", **kw)
    assert 2.5 < b.sensor["tau_s_min"] < b.sensor["tau_s_max"] < 4.0
    with pytest.raises(InputError, match="not both"):
        airtank.charge("0 bar(g)", "6 bar(g)", "8 bar(g)", sensor_tau=1, sensor_d="1 mm", **kw)
    with pytest.raises(InputError, match="sensor time constant"):
        airtank.charge("0 bar(g)", "6 bar(g)", "8 bar(g)", sensor_tau="-1 s", **kw)
