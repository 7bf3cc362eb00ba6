"""The fast real-gas backend (``airtank.gas.fast``) against CoolProp HEOS, its own
thermodynamic consistency, its range, its selection, and the regeneration of its
coefficients.

Tolerance: issue 13 asks 0.05 % (5e-4 relative) against CoolProp HEOS for density,
internal energy, enthalpy and speed of sound over the stated range; the test holds every
engine-visible quantity (also p, c_v, c_p and (∂u/∂ρ)_T) to it, on grids that are not the
fitting grid and at random states.  The measured errors are 10–100× smaller (see
``verified`` in ``airtank/data/gas/fast_*.json`` and docs/_draft-gas.md).
"""

import math
import random
import subprocess
import sys
import threading

import pytest

from airtank.errors import InputError, ModelRangeError
from airtank.gas import _fit
from airtank.gas.fast import RANGES, FastGas, load_data
from airtank.gas.select import AUTO_TOLERANCE, backend_name, choose_model, get_gas, real_backend

CP = pytest.importorskip("CoolProp.CoolProp")

TOL = 5e-4
CASES = [(f, r) for f in ("air", "nitrogen") for r in RANGES]


def _states(g, n_T=47, n_p=47, n_random=400, seed=1):
    """(T, p) states over the whole fitted range: a 47 × 47 grid (not the 41 × 41 fitting
    grid, and including the range's edges) plus random states."""
    pts = []
    for i in range(n_T):
        T = g.T_min + (g.T_max - g.T_min) * i / (n_T - 1)
        for k in range(n_p):
            pts.append((T, max(1e3, g.p_limit(T) * k / (n_p - 1))))
    rnd = random.Random(seed)
    while len(pts) < n_T * n_p + n_random:
        T = rnd.uniform(g.T_min, g.T_max)
        pts.append((T, rnd.uniform(1e3, g.p_limit(T))))
    return pts


@pytest.fixture(scope="module")
def heos():
    return {f: CP.AbstractState("HEOS", name) for f, name in (("air", "Air"), ("nitrogen", "Nitrogen"))}


@pytest.mark.parametrize(("fluid", "rng"), CASES)
def test_agrees_with_coolprop_over_the_range(fluid, rng, heos):
    g = FastGas(fluid, rng)
    s = heos[fluid]
    worst = dict.fromkeys(("rho", "p", "u", "h", "cv", "cp", "w", "dudrho", "h_pT", "w_pT", "kappa"), 0.0)
    for T, p in _states(g):
        s.update(CP.PT_INPUTS, p, T)
        rho = s.rhomass()
        pp, u, h, cv, dudrho, cp = g.props_cp(rho, T)
        # (∂u/∂ρ)_T against a central difference of CoolProp's u; relative to R T/ρ, its
        # scale in the energy balance (the term (∂u/∂ρ)_T dρ/dt next to p/ρ² dρ/dt)
        dr = 1e-4 * rho
        s.update(CP.DmassT_INPUTS, rho + dr, T)
        u1 = s.umass()
        s.update(CP.DmassT_INPUTS, rho - dr, T)
        u0 = s.umass()
        s.update(CP.DmassT_INPUTS, rho, T)
        got = {"rho": (g.rho(p, T), rho), "p": (pp, p), "u": (u, s.umass()), "h": (h, s.hmass()),
               "cv": (cv, s.cvmass()), "cp": (cp, s.cpmass()), "w": (g.sound_speed_rhoT(rho, T), s.speed_sound()),
               "dudrho": (dudrho, (u1 - u0) / (2 * dr)), "h_pT": (g.h_pT(p, T), s.hmass()),
               "w_pT": (g.sound_speed(p, T), s.speed_sound()), "kappa": (g.kappa(p, T), s.cpmass() / s.cvmass())}
        for k, (a, b) in got.items():
            scale = g.R * T / rho if k == "dudrho" else abs(b)
            worst[k] = max(worst[k], abs(a - b) / scale)
    bad = {k: v for k, v in worst.items() if not v <= TOL}
    assert not bad, f"{fluid} {rng}: above {TOL:g}: {bad} (all: {worst})"


@pytest.mark.parametrize(("fluid", "rng"), CASES)
def test_inversions_round_trip(fluid, rng, heos):
    g = FastGas(fluid, rng)
    s = heos[fluid]
    for T, p in _states(g, 12, 12, 50, seed=2):
        s.update(CP.PT_INPUTS, p, T)
        rho, u = s.rhomass(), s.umass()
        assert g.T_from_rho_p(rho, p) == pytest.approx(T, rel=TOL)
        assert g.T_from_rho_u(rho, u) == pytest.approx(T, rel=TOL)
        assert g.u_pT(p, T) == pytest.approx(u, rel=TOL)
        # against itself: exact inverses to solver precision
        r = g.rho(p, T)
        assert g.pressure(r, T) == pytest.approx(p, rel=1e-12, abs=1e-9)
        assert g.T_from_rho_p(r, p) == pytest.approx(T, rel=1e-12)
        assert g.T_from_rho_u(r, g.u(r, T)) == pytest.approx(T, rel=1e-12)


# REFERENCE.md §3 (CoolProp HEOS, air at 293.15 K): Z to 4 digits, c_p/c_v to 3
@pytest.mark.parametrize(("bar", "Z", "rng"), [(1, 0.9996, "std"), (10, 0.9965, "std"), (1, 0.9996, "wide"),
                                               (10, 0.9965, "wide"), (50, 0.9879, "wide"), (100, 0.9881, "wide"),
                                               (200, 1.026, "wide"), (300, 1.104, "wide")])
def test_reference_Z(bar, Z, rng):
    g = FastGas("air", rng)
    digits = len(str(Z).split(".")[1])
    assert round(g.Z(g.rho(bar * 1e5, 293.15), 293.15), digits) == Z


@pytest.mark.parametrize(("bar", "k"), [(10, 1.42), (100, 1.58), (200, 1.71)])
def test_reference_kappa(bar, k, heos):
    # REFERENCE.md prints 1.71 at 200 bar where CoolProp gives 1.7048: held to ±0.006 as in
    # tests/test_gas.py, and to CoolProp itself to the tolerance
    g = FastGas("air", "wide")
    s = heos["air"]
    s.update(CP.PT_INPUTS, bar * 1e5, 293.15)
    assert g.kappa(bar * 1e5, 293.15) == pytest.approx(k, abs=6e-3)
    assert g.kappa(bar * 1e5, 293.15) == pytest.approx(s.cpmass() / s.cvmass(), rel=TOL)


def _cstep(f, x, h=1e-30):
    """Complex-step derivative f'(x) (exact to rounding: the backend is plain arithmetic)."""
    return f(complex(x, h)).imag / h


@pytest.mark.parametrize(("fluid", "rng"), CASES)
def test_one_potential(fluid, rng):
    """p and u come from one Helmholtz energy: h = u + p/ρ exactly, and the derivatives the
    engine uses equal the derivatives of p and u themselves (complex step, not the code's
    formulas): (∂u/∂ρ)_T = ∂u/∂ρ = (p − T(∂p/∂T)_ρ)/ρ², c_v = (∂u/∂T)_ρ,
    c_p = c_v + T(∂p/∂T)²/(ρ²(∂p/∂ρ)), w² = (∂p/∂ρ)_T c_p/c_v — to 1e-8 relative."""
    g = FastGas(fluid, rng)
    for T, p in _states(g, 9, 9, 30, seed=3):
        rho = g.rho(p, T)
        pp, u, h, cv, dudrho, cp = g.props_cp(rho, T)
        assert h == u + pp / rho
        assert g.props(rho, T) == (pp, u, h, cv, dudrho)
        dpdT = _cstep(lambda x, r=rho: g.pressure(r, x), T)
        dpdr = _cstep(lambda x, t=T: g.pressure(x, t), rho)
        scale = g.R * T / rho
        assert dudrho == pytest.approx((pp - T * dpdT) / rho**2, rel=1e-8, abs=1e-8 * scale)
        assert dudrho == pytest.approx(_cstep(lambda x, t=T: g.u(x, t), rho), rel=1e-8, abs=1e-8 * scale)
        assert cv == pytest.approx(_cstep(lambda x, r=rho: g.u(r, x), T), rel=1e-8)
        assert cp == pytest.approx(cv + T * dpdT**2 / (rho**2 * dpdr), rel=1e-8)
        assert g.sound_speed_rhoT(rho, T) == pytest.approx(math.sqrt(dpdr * cp / cv), rel=1e-8)
        assert g.u(rho, T) == pytest.approx(u, rel=1e-14)


def test_ideal_gas_limit():
    """At vanishing density p → ρRT with CoolProp's R, and the residual terms vanish."""
    for fluid in ("air", "nitrogen"):
        g = FastGas(fluid)
        Re = load_data(fluid)["R"]
        p, u, h, *_ = g.props_cp(1e-9, 300.0)
        assert p == pytest.approx(1e-9 * Re * 300.0, rel=1e-12)
        assert h - u == pytest.approx(Re * 300.0, rel=1e-9)


def test_range_check():
    g = FastGas("air", "std")
    g.check(40e5, 293.15)
    g.check(40e5, 200.0)
    g.check(1.5e5, 100.0)
    g.check(30e5, 170.0)
    assert g.p_limit(120.0) == pytest.approx(6e5)
    assert g.p_limit(185.0) == pytest.approx(35e5)
    for p, T, what in [(41e5, 293.15, "pressure 41 bar"), (2.1e5, 100.0, "pressure 2.1 bar"),
                       (35e5, 160.0, "pressure 35 bar"), (1e5, 99.0, "temperature 99 K"),
                       (1e5, 451.0, "temperature 451 K"), (0.5, 293.15, "pressure"),
                       (math.nan, 293.15, "pressure"), (1e5, math.nan, "temperature")]:
        with pytest.raises(ModelRangeError, match=what) as e:
            g.check(p, T, "p0")
        assert e.value.param == "p0"
        assert "get_gas('air', 'real')" in str(e.value)
        assert not g.in_range(p, T)
    w = FastGas("air", "wide")
    w.check(300e5, 293.15)
    with pytest.raises(ModelRangeError, match="300 bar"):
        w.check(300e5, 250.0)
    assert g.covers(12e5, 200.0, 300.0)
    assert g.covers(12e5, 150.0, 300.0)  # p_lim(150 K) = 19.3 bar
    assert not g.covers(12e5, 130.0, 300.0)  # corner (12 bar, 130 K) is above the limit line (10 bar)
    assert not g.covers(12e5, 200.0, 460.0)


def test_immutable_and_shareable():
    g = FastGas("air")
    with pytest.raises(AttributeError, match="immutable"):
        g.kz_cache = {}
    with pytest.raises(AttributeError, match="immutable"):
        g.R = 1.0
    with pytest.raises(AttributeError):
        del g.fluid
    assert g.name == "real" and g.fluid == "air" and g.R == pytest.approx(287.05)
    assert g.backend == "airtank fitted EOS (HEOS fit, 100–450 K, ≤ 40 bar)"
    # the same instance from many threads gives what one thread gives
    states = [(11.0 + i, 250.0 + i) for i in range(200)]
    ref = [g.props_cp(r, T) for r, T in states]
    out: list[list] = [[] for _ in range(4)]

    def work(k):
        out[k] = [g.props_cp(r, T) for r, T in states]

    th = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for t in th:
        t.start()
    for t in th:
        t.join()
    assert all(o == ref for o in out)
    import pickle

    assert pickle.loads(pickle.dumps(g)).props_cp(11.0, 293.15) == g.props_cp(11.0, 293.15)


def test_bad_input():
    with pytest.raises(InputError, match="unknown fitted range"):
        FastGas("air", "huge")
    with pytest.raises(InputError, match="unknown fluid"):
        FastGas("helium")
    g = FastGas("air")
    with pytest.raises(ModelRangeError, match="no gas density"):
        g.rho(1e5, -5.0)


def test_no_coolprop_and_no_numpy_import():
    code = ("import sys\n"
            "from airtank.gas import get_gas, real_backend\n"
            "g = real_backend('air', 12e5, 200.0, 300.0)\n"
            "n = get_gas('nitrogen', 'auto', p_max=30e5, T_min=250.0, T_max=300.0, fast=True)\n"
            "assert type(g).__name__ == type(n).__name__ == 'FastGas', (g, n)\n"
            "r = g.rho(12e5, 293.15); g.props_cp(r, 293.15); g.props(r, 293.15); g.h_pT(12e5, 293.15)\n"
            "g.kappa(12e5, 293.15); g.sound_speed(12e5, 293.15); g.T_from_rho_p(r, 12e5)\n"
            "g.T_from_rho_u(r, 3e5); g.Z(r, 293.15); g.check(12e5, 293.15); n.props_cp(30.0, 280.0)\n"
            "bad = [m for m in ('CoolProp', 'numpy', 'scipy') if m in sys.modules]\n"
            "assert not bad, bad\n"
            "print('ok')\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "ok"


def test_selection():
    from airtank.gas.real import RealGas

    assert real_backend("air", 12e5, 200.0, 300.0).range_name == "std"
    assert real_backend("nitrogen", 40e5, 200.0, 450.0).range_name == "std"
    assert real_backend("air", 100e5, 200.0, 350.0).range_name == "wide"
    assert real_backend("air", 250e5, 270.0, 320.0).range_name == "wide"
    # outside every fitted range: CoolProp, whatever the speed
    assert isinstance(real_backend("air", 500e5, 280.0, 300.0), RealGas)
    assert isinstance(real_backend("air", 12e5, 90.0, 300.0), RealGas)
    assert isinstance(real_backend("air", 12e5, 200.0, 520.0), RealGas)
    # the adiabat of a 40 bar → 1 bar blowdown: its rectangle reaches (40 bar, 100 K), its
    # path does not
    path = [(40e5, 293.15), (10e5, 195.0), (3e5, 138.0), (1e5, 100.0)]
    assert isinstance(real_backend("air", 40e5, 100.0, 293.15), RealGas)
    assert real_backend("air", points=path).range_name == "std"
    assert isinstance(real_backend("air", 40e5, 100.0, 293.15, points=path), RealGas)
    # the cached instances are shared
    assert real_backend("air", 12e5, 200.0, 300.0) is real_backend("air", 5e5, 250.0, 260.0)
    # unchanged for existing callers: "real" without an envelope is CoolProp, auto's criterion
    assert isinstance(get_gas("air", "real"), RealGas)
    assert isinstance(get_gas("air", "auto", p_max=30e5), RealGas)
    assert get_gas("air", "auto", p_max=30e5, fast=True).range_name == "std"
    assert get_gas("air", "auto", p_max=8e5, T_min=285.0, T_max=300.0, fast=True).name == "ideal"
    assert AUTO_TOLERANCE == 0.005
    assert choose_model("air", 8e5, 285.0, 300.0) == "ideal"
    assert choose_model("air", 30e5, 280.0, 300.0) == "real"
    with pytest.raises(InputError, match="envelope"):
        real_backend("air")
    with pytest.raises(InputError, match="together"):
        real_backend("air", 12e5)
    assert backend_name(get_gas("air", "ideal")) == "ideal gas"
    assert backend_name(get_gas("air", "real")) == "CoolProp HEOS"
    assert backend_name(real_backend("air", 12e5, 200.0, 300.0)).startswith("airtank fitted EOS")


def test_env_forces_coolprop(monkeypatch):
    from airtank.gas.real import RealGas

    monkeypatch.setenv("AIRTANK_REAL_GAS_BACKEND", "HEOS")
    assert isinstance(real_backend("air", 12e5, 200.0, 300.0), RealGas)


def test_shipped_file_records_its_verification():
    for fluid in ("air", "nitrogen"):
        d = load_data(fluid)
        assert d["source"].startswith("CoolProp")
        for entry in d["ranges"]:
            v = entry["verified"]["max_rel_error"]
            assert set(v) >= {"rho", "u", "h", "w", "cv", "cp", "p", "dudrho"}
            assert max(v.values()) <= TOL


@pytest.mark.slow
def test_regenerates():
    """The fitting script on a coarse grid (15 × 15 instead of 41 × 41) reproduces the
    shipped coefficients' predictions within the tolerance."""
    for fluid in ("air", "nitrogen"):
        data = _fit.fit_fluid(fluid, 15, 15, verify=False)
        for rng in RANGES:
            spec = _fit.SETS[rng]
            new = FastGas(fluid, rng, data=data)
            old = FastGas(fluid, rng)
            assert _fit.difference(new, old, _fit.grid(spec, 23, 23)) <= TOL


@pytest.mark.parametrize(("fluid", "rng", "p0", "p1"), [("air", "std", 40e5, 2e5), ("nitrogen", "std", 40e5, 2e5),
                                                       ("air", "wide", 200e5, 20e5)])
def test_energy_balance_follows_coolprops_isentrope(fluid, rng, p0, p1, heos):
    """The gas left in an adiabatic tank expands isentropically: du = (p/ρ²) dρ.  Integrated
    with the engine's quantities only — dT/dρ = (p/ρ² − (∂u/∂ρ)_T)/c_v from ``props_cp`` —
    from (p0, 293.15 K) it must land on CoolProp's isentrope (its entropy, which the fitted
    backend does not have) within the tolerance: p, u and their derivatives come from one
    potential, so the balance does not drift."""
    g = FastGas(fluid, rng)
    s = heos[fluid]
    s.update(CP.PT_INPUTS, p0, 293.15)
    s0 = s.smass()
    s.update(CP.PSmass_INPUTS, p1, s0)
    T_end, rho_end = s.T(), s.rhomass()
    rho, T = g.rho(p0, 293.15), 293.15

    def f(r, t):
        p, _u, _h, cv, dudrho, _cp = g.props_cp(r, t)
        return (p / r**2 - dudrho) / cv

    n = 400
    h = (rho_end - rho) / n
    for _ in range(n):  # RK4 in ρ
        k1 = f(rho, T)
        k2 = f(rho + h / 2, T + h / 2 * k1)
        k3 = f(rho + h / 2, T + h / 2 * k2)
        k4 = f(rho + h, T + h * k3)
        T += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        rho += h
    assert T == pytest.approx(T_end, rel=TOL)
    assert g.pressure(rho, T) == pytest.approx(p1, rel=TOL)


class _Writable:
    """Delegates to a backend but accepts attribute writes: today's engine stores
    ``gas.kz_cache`` in the backend (issue 12 item 5 removes that; then pass the backend
    itself)."""

    def __init__(self, g):
        self.__dict__["_g"] = g

    def __getattr__(self, k):
        return getattr(self._g, k)

    def __setattr__(self, k, v):
        self.__dict__[k] = v


def test_readme_discharge_same_as_coolprop():
    """The README's first case (50 L, 10 bar(g) → 2 bar(g) through C = 1.2 dm³/(s·bar),
    b = 0.45, heat transfer) with the fitted backend gives CoolProp's answer."""
    import airtank

    kw = {"until": "2 bar(g)", "outlet": "C=1.2 dm3/(s*bar), b=0.45", "volume": "50 L"}
    ref = airtank.discharge("10 bar(g)", gas="real", **kw)
    g = real_backend("air", points=[(11.2e5, 293.15), (3e5, 200.0)])
    assert g.range_name == "std"
    got = airtank.discharge("10 bar(g)", gas=_Writable(g), **kw)
    assert got.time_s == pytest.approx(ref.time_s, rel=1e-5)
    for k in ("T_K", "m_kg", "Tw_K"):
        assert got.final[k] == pytest.approx(ref.final[k], rel=1e-5)
    e, e_ref = got.energy[0], ref.energy[0]
    assert e["U_start_J"] == pytest.approx(e_ref["U_start_J"], rel=1e-5)  # same reference state
    assert abs(e["energy_balance_error_J"]) < 1e-6 * e["U_start_J"]
