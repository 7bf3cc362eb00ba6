"""The flow-component protocol: built-ins implement it, user components are completed by
``as_component``, the jet-diameter rule and the batch parameters, the nozzle's κ/Z
argument, and a user component end to end against closed forms."""

import inspect
import math

import numpy as np
import pytest

import airtank
from airtank.errors import InputError
from airtank.flow import components as components_mod
from airtank.flow import iso6358 as iso6358_mod
from airtank.flow import network as network_mod
from airtank.flow import protocol as protocol_mod
from airtank.flow import spec as spec_mod
from airtank.flow.components import ISO6358, Nozzle, Orifice
from airtank.flow.network import Parallel, Series
from airtank.flow.protocol import (
    BatchParams,
    ComponentAdapter,
    FlowComponent,
    as_component,
    implements,
    jet_diameter,
    require_batch_params,
)
from airtank.flow.spec import component, register_builder, unregister_builder
from airtank.vehicle.motor import AirMotor, MotorDemand

T20 = 293.15
R_AIR = 287.05  # J/(kg K), dry air (the ideal-gas backend's value)

# K = Ψ_max √(2 R_N T_N)/p_N of review eq. (50), by hand: κ = 1.4, R_N = 288 J/(kg K),
# T_N = 293.15 K, p_N = 1e5 Pa (ISO 6358 / ISO 8778 reference atmosphere)
PSI_MAX = (2.0 / 2.4) ** (1.0 / 0.4) * math.sqrt(1.4 / 2.4)
K_ORIFICE = PSI_MAX * math.sqrt(2.0 * 288.0 * 293.15) / 1e5


def d_from_C(C):
    """The old ``sim.api._d_eff`` rule for a component given by C: √(4C/(πK))."""
    return math.sqrt(4.0 * C / (math.pi * K_ORIFICE))


def builtins():
    motor = AirMotor(17.2, 555.0, displacement=4e-4)
    return {
        "iso6358": ISO6358(2e-8, 0.3),
        "check-valve": ISO6358(2e-8, 0.3, dp_crack=2e4, reverse=False),
        "orifice": Orifice(3e-3, 0.8),
        "nozzle": Nozzle(3e-3, 0.84),
        "series": Series([ISO6358(2e-8, 0.3), ISO6358(2e-8, 0.3)]),
        "parallel": Parallel([ISO6358(1e-8, 0.3), Nozzle(2e-3, 0.8)]),
        "spec-S": component("S=5 mm2"),
        "spec-cv": component("cv=0.6"),
        "spec-net": component("C=1 dm3/(s*bar), b=0.3 | d=2 mm, cd=0.8; nozzle, d=3 mm, cd=0.8"),
        "motor": motor.demand(300.0),
    }


# ------------------------------------------------------------------ the protocol --
@pytest.mark.parametrize("name", list(builtins()))
def test_builtin_components_implement_the_protocol(name):
    c = builtins()[name]
    assert isinstance(c, FlowComponent)
    assert implements(c)
    assert as_component(c) is c  # no adapter around a full component
    q = c.qm(6e5, T20, 2e5, T20, None, kz=((1.4, 1.0), (1.4, 1.0)))
    assert isinstance(q, float) and q > 0
    assert c.qm(2e5, T20, 6e5, T20) <= 0.0  # reverse (or blocked)
    assert c.qm_max(6e5, T20) >= q * (1 - 1e-12)
    assert 0.0 <= c.critical(6e5, T20) < 1.0
    assert c.regime(6e5, 2e5) in ("choked", "subsonic", "laminar")
    assert c.regime(2e5, 2e5) == "none"
    assert 0.0 < c.r_lam <= 1.0
    assert c.jet_diameter >= 0.0
    bp = c.batch_params()
    assert bp is None or isinstance(bp, BatchParams)
    d = c.to_dict()
    assert isinstance(d, dict) and d["kind"]


def test_plain_user_class_is_not_a_full_component():
    class Leak:
        def qm(self, pa, Ta, pb, Tb, gas=None):
            return 1e-9 * (pa - pb)

        def to_dict(self):
            return {"kind": "leak"}

    assert not isinstance(Leak(), FlowComponent)
    assert not implements(Leak())
    a = as_component(Leak(), "outlet")
    assert isinstance(a, ComponentAdapter) and isinstance(a, FlowComponent) and implements(a)
    assert as_component(a) is a


def test_full_protocol_but_qm_without_kz_is_wrapped():
    class Old(ISO6358):
        def qm(self, pa, Ta, pb, Tb, gas=None):  # the pre-protocol signature
            return super().qm(pa, Ta, pb, Tb, gas)

    o = Old(2e-8, 0.3)
    assert not implements(o)
    a = as_component(o)
    assert isinstance(a, ComponentAdapter)
    # the engine may pass kz; the adapter drops it for this qm
    assert a.qm(5e5, T20, 4e5, T20, None, kz=((1.4, 1.0), (1.4, 1.0))) == o.qm(5e5, T20, 4e5, T20)
    # every member the object has is used, not a default
    assert a.critical(5e5, T20) == 0.3 and a.r_lam == o.r_lam and a.jet_diameter == o.jet_diameter
    assert a.regime(5e5, 1e5) == "choked" and a.batch_params() == o.batch_params()


# ------------------------------------------------------------- adapter defaults --
class Leak:
    """A laminar leak of constant conductance: q = k (pa − pb) [kg/s], k [kg/(s·Pa)]."""

    def __init__(self, k):
        self.k = k

    def qm(self, pa, Ta, pb, Tb, gas=None):
        return self.k * (pa - pb)

    def to_dict(self):
        return {"kind": "leak", "k_kg_s_Pa": self.k}


def test_adapter_defaults():
    a = as_component(Leak(2e-9), "outlet")
    assert a.qm(5e5, T20, 1e5, T20) == pytest.approx(8e-4, rel=1e-15)
    assert a.qm_max(5e5, T20) == pytest.approx(1e-3, rel=1e-15)  # qm(p1, T1, 0, T1)
    assert a.critical(5e5, T20) == 0.528
    assert a.regime(5e5, 2e5) == "choked"  # r = 0.4 ≤ 0.528
    assert a.regime(5e5, 4e5) == "subsonic"
    assert a.regime(4e5, 5e5) == "none"
    assert a.r_lam == 1.0
    assert a.jet_diameter == 0.0
    assert a.batch_params() is None
    assert a.to_dict() == {"kind": "leak", "k_kg_s_Pa": 2e-9}
    assert "jet_diameter" in a.note and "0.528" in a.note
    assert a.k == 2e-9  # other attributes are read from the wrapped object


def test_adapter_uses_b_and_r_lam_and_forwards_kz():
    seen = {}

    class Valve:
        b = 0.2
        r_lam = 0.99
        note = "my valve"

        def qm(self, pa, Ta, pb, Tb, gas=None, kz=None):
            seen["kz"] = kz
            return 1e-3

        def to_dict(self):
            return {"kind": "valve"}

    a = as_component(Valve())
    a.qm(5e5, T20, 1e5, T20, None, kz=((1.3, 0.9), (1.4, 1.0)))
    assert seen["kz"] == ((1.3, 0.9), (1.4, 1.0))
    assert a.critical(5e5, T20) == 0.2
    assert a.regime(5e5, 0.9e5) == "choked"
    assert a.regime(5e5, 4e5) == "subsonic"
    assert a.regime(5e5, 4.99e5) == "laminar"  # r = 0.998 > r_lam
    assert a.note.startswith("my valve; ")  # own note first, then the defaults used
    assert "critical" not in a.note  # it gave b


def test_adapter_qm_without_gas_argument():
    class Bare:
        def qm(self, pa, Ta, pb, Tb):
            return 1e-9 * (pa - pb)

        def to_dict(self):
            return {"kind": "bare"}

    assert as_component(Bare()).qm(3e5, T20, 1e5, T20, object()) == pytest.approx(2e-4)


@pytest.mark.parametrize(
    ("obj", "match"),
    [
        (object(), "has no method qm"),
        (type("NotCallable", (), {"qm": 3.0, "to_dict": lambda self: {}})(), "not callable"),
        (type("NoDict", (), {"qm": lambda self, pa, Ta, pb, Tb, gas=None: 0.0})(), "has no method to_dict"),
    ],
)
def test_as_component_errors(obj, match):
    with pytest.raises(InputError, match=match) as ei:
        as_component(obj, "inlet")
    assert ei.value.param == "inlet"
    assert "inlet" in str(ei.value)


def test_spec_parser_wraps_user_objects():
    c = component(Leak(1e-9), "outlet")
    assert isinstance(c, ComponentAdapter)
    with pytest.raises(InputError, match="to_dict") as ei:
        component(type("Q", (), {"qm": lambda self, *a: 0.0})(), "outlet")
    assert ei.value.param == "outlet"


def test_networks_wrap_user_elements():
    s = Series([Leak(1e-9), Leak(1e-9)])
    assert all(isinstance(e, ComponentAdapter) for e in s.elements)
    # two equal linear leaks in series: half the conductance
    assert s.qm(5e5, T20, 1e5, T20) == pytest.approx(0.5e-9 * 4e5, rel=1e-9)
    p = Parallel([Leak(1e-9), ISO6358(1e-8, 0.3)])
    assert p.qm(5e5, T20, 1e5, T20) == pytest.approx(4e-4 + ISO6358(1e-8, 0.3).qm(5e5, T20, 1e5, T20), rel=1e-15)
    assert p.to_dict()["elements"][0] == {"kind": "leak", "k_kg_s_Pa": 1e-9}


# ---------------------------------------------------------------- jet diameter --
def test_jet_diameter_nozzle_is_d_sqrt_cd():
    assert Nozzle(3e-3, 0.84).jet_diameter == pytest.approx(3e-3 * math.sqrt(0.84), rel=1e-15)


def test_jet_diameter_orifice_is_d_sqrt_cd():
    # C = (π d²/4) cd K (review eq. 48), so √(4C/(πK)) = d √cd
    assert Orifice(4e-3, 0.81).jet_diameter == pytest.approx(4e-3 * 0.9, rel=1e-12)


def test_jet_diameter_iso6358_from_C():
    assert ISO6358(2e-8, 0.3).jet_diameter == pytest.approx(d_from_C(2e-8), rel=1e-12)
    # ≈ 3.6 mm: the orifice with 2 dm³/(s·bar)
    assert ISO6358(2e-8, 0.3).jet_diameter == pytest.approx(3.578e-3, rel=1e-3)


def test_jet_diameter_series_from_the_equivalent_C():
    # two equal elements: the first subsonic, the second choked, q = C p_i = C p1 φ(x),
    # x = p_i/p1 solves x = φ(x) → equivalent C = C x
    from scipy.optimize import brentq

    b = 0.3
    x = brentq(lambda x: x - math.sqrt(1 - ((x - b) / (1 - b)) ** 2), b, 1, xtol=1e-15)
    s = Series([ISO6358(2e-8, b), ISO6358(2e-8, b)])
    assert s.jet_diameter == pytest.approx(d_from_C(2e-8 * x), rel=1e-8)  # series solved to 1e-12
    # the old rule took the fitted equivalent's C: the same number
    assert s.jet_diameter == pytest.approx(d_from_C(s.equivalent().C), rel=1e-14)


def test_jet_diameter_parallel_from_the_summed_C():
    p = Parallel([ISO6358(1e-8, 0.3), ISO6358(2e-8, 0.5)])
    assert p.jet_diameter == pytest.approx(d_from_C(3e-8), rel=1e-9)


def test_jet_diameter_rule_on_arrays_equals_the_components():
    comps = [Nozzle(3e-3, 0.84), Orifice(4e-3, 0.81), ISO6358(2e-8, 0.3), Nozzle(1e-2, 0.6)]
    bps = [c.batch_params() for c in comps]
    d = jet_diameter(np.array([b.C for b in bps]), np.array([b.nozzle for b in bps]),
                     np.array([b.d for b in bps]), np.array([b.cd for b in bps]))
    np.testing.assert_allclose(d, [3e-3 * math.sqrt(0.84), 4e-3 * 0.9, d_from_C(2e-8), 1e-2 * math.sqrt(0.6)],
                               rtol=1e-12)
    assert list(d) == [c.jet_diameter for c in comps]  # one rule: the same floats


# -------------------------------------------------------------- batch parameters --
RATIOS = (0.1, 0.45, 0.7, 0.95, 0.9995)  # choked, subsonic ×3, laminar band


@pytest.mark.parametrize(
    "c",
    [ISO6358(2e-8, 0.3), ISO6358(1.5e-8, 0.42, 0.7, r_lam=0.99), ISO6358(1e-8, 0.3, reverse=False),
     Orifice(3e-3, 0.8), Nozzle(3e-3, 0.84), Nozzle(2e-3, 0.6, reverse=False),
     component("S=5 mm2"), component("kv=0.5, b=0.25")],
    ids=repr,
)
def test_batch_params_round_trip(c):
    bp = c.batch_params()
    rebuilt = bp.component()
    for r in RATIOS:
        for p1 in (3e5, 9e5):
            assert rebuilt.qm(p1, T20, r * p1, T20) == c.qm(p1, T20, r * p1, T20)
            assert rebuilt.qm(r * p1, T20, p1, 310.0) == c.qm(r * p1, T20, p1, 310.0)  # reverse
    assert bp.jet_diameter == pytest.approx(c.jet_diameter, rel=1e-15)


def test_batch_params_values():
    # what sim.batch._component_arrays returned: (C, b, m, nozzle, d, cd)
    bp = ISO6358(2e-8, 0.3, 0.6).batch_params()
    assert (bp.C, bp.b, bp.m, bp.nozzle, bp.d, bp.cd) == (2e-8, 0.3, 0.6, False, 0.0, 0.0)
    bp = Nozzle(3e-3, 0.84).batch_params()
    assert (bp.C, bp.m, bp.nozzle, bp.d, bp.cd) == (0.0, 0.5, True, 3e-3, 0.84)
    assert bp.b == pytest.approx((2 / 2.4) ** 3.5, rel=1e-15)  # critical ratio of air, eq. 52
    assert bp.to_dict()["C_m3_s_Pa"] == 0.0


def test_batch_params_none_where_the_batch_engine_cannot_run():
    assert ISO6358(2e-8, 0.3, dp_crack=1e4).batch_params() is None
    assert component("C=1 dm3/(s*bar), b=0.3, dpc=0.2 bar, check").batch_params() is None
    assert Series([ISO6358(2e-8, 0.3), ISO6358(2e-8, 0.3)]).batch_params() is None
    assert Parallel([ISO6358(2e-8, 0.3)]).batch_params() is None
    assert AirMotor(17.2, 555.0, displacement=4e-4).demand(100.0).batch_params() is None


def test_require_batch_params_accepts_specs_and_says_why_not():
    assert require_batch_params("nozzle, d=3 mm, cd=0.8", "inlet") == Nozzle(3e-3, 0.8).batch_params()
    assert require_batch_params(ISO6358(2e-8, 0.3), "inlet").C == 2e-8
    # the messages of sim.batch._component_arrays, word for word
    with pytest.raises(InputError) as ei:
        require_batch_params(ISO6358(1e-8, 0.5, dp_crack=1e4), "outlet")
    assert ei.value.message == ("outlet: the batch engine has no cracking pressure (dp_crack = 10000 Pa): "
                                "use airtank.discharge/charge for check valves")
    assert ei.value.param == "outlet"
    with pytest.raises(InputError) as ei:
        require_batch_params(Leak(1e-9), "inlet")
    assert ei.value.message == ("inlet: Leak is not supported by the batch engine (one ISO 6358 component, "
                                "orifice or nozzle): use airtank.discharge/charge for networks")
    with pytest.raises(InputError, match="Parallel is not supported by the batch engine"):
        require_batch_params("C=1 dm3/(s*bar), b=0.3 | d=2 mm, cd=0.8", "inlet")


# -------------------------------------------------------------------- nozzle κ, Z --
def nozzle_by_hand(A, p1, T1, p2, kappa, Z, R):
    """Isentropic nozzle, choked below (2/(κ+1))^(κ/(κ−1)) (review eqs. 51–52)."""
    r = max(p2 / p1, (2 / (kappa + 1)) ** (kappa / (kappa - 1)))
    f = r ** (2 / kappa) - r ** ((kappa + 1) / kappa)
    return A * p1 * math.sqrt(2 * kappa / ((kappa - 1) * Z * R * T1) * f)


def test_nozzle_with_kz_is_the_formula_with_those_kappa_and_Z():
    n = Nozzle(3e-3, 0.84, r_lam=1.0)
    A = math.pi * 9e-6 / 4 * 0.84
    kz = ((1.45, 0.97), (1.38, 1.02))
    for p2 in (1e5, 4e5, 5.6e5):  # choked (both κ), subsonic
        q = n.qm(6e5, 300.0, p2, 290.0, None, kz=kz)
        assert q == pytest.approx(nozzle_by_hand(A, 6e5, 300.0, p2, 1.45, 0.97, R_AIR), rel=1e-13)
        # reverse flow: side b is upstream, its κ and Z are used
        q = n.qm(p2, 290.0, 6e5, 300.0, None, kz=kz)
        assert q == pytest.approx(-nozzle_by_hand(A, 6e5, 300.0, p2, 1.38, 1.02, R_AIR), rel=1e-13)


def test_nozzle_without_kz_is_unchanged():
    n = Nozzle(3e-3, 0.84, r_lam=1.0)
    A = math.pi * 9e-6 / 4 * 0.84
    for p2 in (1e5, 5e5):
        assert n.qm(6e5, 300.0, p2, 300.0) == pytest.approx(nozzle_by_hand(A, 6e5, 300.0, p2, 1.4, 1.0, R_AIR),
                                                            rel=1e-13)
    from airtank.gas import get_gas

    g = get_gas("nitrogen", "ideal")
    assert n.qm(6e5, 300.0, 1e5, 300.0, g) == pytest.approx(
        nozzle_by_hand(A, 6e5, 300.0, 1e5, g.kappa(6e5, 300.0), 1.0, g.R), rel=1e-13)


class _PoisonedGas:
    """The fitted real-gas EOS behind a wrapper with a wrong ``kz_cache`` (must not be read)."""

    name, fluid, R = "real", "air", R_AIR

    def __init__(self):
        from airtank.gas.fast import FastGas

        self._g = FastGas("air")
        self.kz_cache = {(8e5, 250.0): (9.0, 9.0)}

    def kappa(self, p, T):
        return self._g.kappa(p, T)

    def rho(self, p, T):
        return self._g.rho(p, T)

    def props_cp(self, rho, T):
        return self._g.props_cp(rho, T)


def test_nozzle_reads_the_gas_not_a_cache():
    # a real-gas backend: since issue 14 the nozzle expands the gas along its isentrope
    # (airtank.flow.isentropic) instead of the perfect-gas formula with κ = 1.39, Z = 0.95
    from airtank.flow.isentropic import critical_state, isentropic_flux

    n = Nozzle(3e-3, 0.84, r_lam=1.0)
    A = math.pi * 9e-6 / 4 * 0.84
    g = _PoisonedGas()
    q = n.qm(8e5, 250.0, 1e5, 250.0, g)
    assert q == pytest.approx(A * isentropic_flux(g._g, 8e5, 250.0, 1e5).G, rel=1e-13)
    assert n.critical(8e5, 250.0, g) == pytest.approx(critical_state(g._g, 8e5, 250.0).p / 8e5, rel=1e-13)


@pytest.mark.parametrize("mod", [components_mod, iso6358_mod, network_mod, protocol_mod, spec_mod])
def test_flow_package_never_reads_kz_cache(mod):
    assert "kz_cache" not in inspect.getsource(mod)


# ---------------------------------------------------------- the SPEC registry --
def test_registered_builder_makes_a_component_through_the_parser():
    def leak(f):
        k = f.quantity("k", "kg/(s*Pa)", "leak conductance k")
        return Leak(k)

    register_builder("leak", leak, keys=("k",))
    try:
        c = component("leak, k=2e-9 kg/(s*Pa)", "outlet")
        assert isinstance(c, ComponentAdapter) and c.k == 2e-9
        assert component("LEAK, K=2e-9 kg/(s*Pa)").k == 2e-9  # any letter case
        s = component("leak, k=2e-9 kg/(s*Pa); C=1 dm3/(s*bar), b=0.3")
        assert isinstance(s, Series) and isinstance(s.elements[0], ComponentAdapter)
        with pytest.raises(InputError, match=r"use C, b, m, dpc, check, d, cd, S, cv, kv, nozzle, k, leak$"):
            component("leak, q=1")
        with pytest.raises(InputError, match="leak conductance k") as ei:
            component("leak, k=-1 kg/(s*Pa)", "outlet")
        assert ei.value.param == "outlet"
        # the built-in kinds are unchanged
        assert component("C=1 dm3/(s*bar), b=0.3").C == pytest.approx(1e-8)
    finally:
        unregister_builder("leak")
    with pytest.raises(InputError, match=r"unknown key 'leak' .*: use C, b, m, dpc, check, d, cd, S, cv, kv, nozzle$"):
        component("leak, k=2e-9")


def test_registered_predicate_builder():
    def wants(kv):
        return "cv" in kv and "b" not in kv and "m" in kv

    def cv_m(f):
        return ISO6358(4e-8 * f.number("cv"), 0.35, f.m, note="cv with m: b = 0.35 (house rule)")

    register_builder(wants, cv_m)
    try:
        assert component("cv=1, m=0.6").b == 0.35
        assert component("cv=1").b == 0.3  # the built-in builder when the predicate says no
    finally:
        unregister_builder(wants)
    assert component("cv=1, m=0.6").b == 0.3
    with pytest.raises(KeyError):
        unregister_builder(wants)


@pytest.mark.parametrize(
    ("spec", "message"),
    [  # messages of the if-chain parser, kept word for word by the registry
        ("nozzle", "component 'nozzle' must give exactly one of C=, d=, S=, cv=, kv= (got none)"),
        ("nozzle, C=1 dm3/(s*bar), b=0.3", "a nozzle needs d= and cd=, got 'nozzle, C=1 dm3/(s*bar), b=0.3'"),
        ("nozzle, d=3 mm, b=0.5", "a nozzle takes its critical ratio from κ of the gas: remove b= from "
         "'nozzle, d=3 mm, b=0.5' (or drop 'nozzle' to use an ISO 6358 orifice with that b)"),
        ("C=1 dm3/(s*bar), b=0.3, b=0.4", "key 'b' given twice in component 'C=1 dm3/(s*bar), b=0.3, b=0.4'"),
        ("C=1 dm3/(s*bar), d=3 mm, b=x", "b='x' in component 'C=1 dm3/(s*bar), d=3 mm, b=x' is not a number"),
        ("kv=0", "kv must be positive, got 0"),
        ("d=3 mm, cd=0", "component 'd=3 mm, cd=0': discharge coefficient cd = 0 is outside (0, 1]"),
        ("check", "component 'check' must give exactly one of C=, d=, S=, cv=, kv= (got none)"),
        (";", "component SPEC ';' has no component, e.g. 'C=1.2 dm3/(s*bar), b=0.45'"),
    ],
)
def test_spec_messages_unchanged(spec, message):
    with pytest.raises(InputError) as ei:
        component(spec, "inlet")
    assert ei.value.message == message
    assert ei.value.param == "inlet"


# ------------------------------------------- a user component end to end (engine) --
# Tolerance 1e-6 relative: the engine integrates with rtol 1e-10 and samples its dense
# output; the closed forms are exact for these linear, isothermal models.
V = 0.05  # m³
K_LEAK = 2e-9  # kg/(s·Pa): 8 bar(a) → about 1.4 g/s at the start


def test_user_leak_discharge_matches_the_closed_form():
    # isothermal: V/(R T) dp/dt = −k (p − p_b)  →  p(t) = p_b + (p0 − p_b) exp(−k R T t / V)
    p0, pb, pu = 8e5, 1e5, 3e5
    res = airtank.discharge(p0, until=pu, back=pb, outlet=Leak(K_LEAK), volume=V, thermal="isothermal",
                            gas="ideal", T0=T20, ambient=T20)
    lam = K_LEAK * R_AIR * T20 / V
    assert res.time_s == pytest.approx(math.log((p0 - pb) / (pu - pb)) / lam, rel=1e-6)
    closed = pb + (p0 - pb) * np.exp(-lam * res.t)
    np.testing.assert_allclose(res.p[0], closed, rtol=1e-6)
    assert res.inputs["outlet"] == {"kind": "leak", "k_kg_s_Pa": K_LEAK}


def test_user_leak_charge_matches_the_closed_form():
    # isothermal: p(t) = p_s − (p_s − p0) exp(−k R T t / V)
    p0, ps, pu = 1e5, 8e5, 6e5
    res = airtank.charge(p0, until=pu, supply=ps, inlet=Leak(K_LEAK), volume=V, thermal="isothermal",
                         gas="ideal", T0=T20, ambient=T20)
    lam = K_LEAK * R_AIR * T20 / V
    assert res.time_s == pytest.approx(math.log((ps - p0) / (ps - pu)) / lam, rel=1e-6)
    np.testing.assert_allclose(res.p[0], ps - (ps - p0) * np.exp(-lam * res.t), rtol=1e-6)


def test_user_leak_as_a_registered_spec_with_heat_transfer():
    register_builder("leak", lambda f: Leak(f.quantity("k", "kg/(s*Pa)", "leak conductance k")), keys=("k",))
    try:
        res = airtank.charge("0 bar(g)", until="5 bar(g)", supply="7 bar(g)", inlet="leak, k=2e-9 kg/(s*Pa)",
                             volume="50 L", gas="ideal")
    finally:
        unregister_builder("leak")
    assert res.reached and res.thermal == "heat-transfer"
    assert any("jet_diameter" in a for a in res.assumptions)  # no inlet-jet term, said so


def test_motor_at_fixed_speed_discharges_a_tank_exponentially():
    # displacement motor (eq. 98): q = δ/η_q V_g n/60 ρ, isothermal: p(t) = p0 exp(−a t / V),
    # a = δ/η_q V_g n/60 [m³/s] (free of the exhaust pressure above p_atm)
    motor = AirMotor(17.2, 555.0, displacement=4e-4)
    n = 120.0
    a = 0.6 / 0.9 * 4e-4 * n / 60.0
    p0, pu = 8e5, 3e5
    res = airtank.discharge(p0, until=pu, outlet=MotorDemand(motor, n), volume=V, thermal="isothermal",
                            gas="ideal", T0=T20, ambient=T20)
    assert res.time_s == pytest.approx(V / a * math.log(p0 / pu), rel=1e-6)
    np.testing.assert_allclose(res.p[0], p0 * np.exp(-a * res.t / V), rtol=1e-6)
    assert res.inputs["outlet"]["kind"] == "air-motor" and res.inputs["outlet"]["speed_rpm"] == n


def test_motor_demand_members():
    m = AirMotor(17.2, 555.0, displacement=4e-4, p_atm=1e5)
    d = m.demand(200.0)
    assert d.qm(0.9e5, T20, 0.8e5, T20) == 0.0  # below the motor's p_atm: no consumption
    assert d.qm(3e5, T20, 5e5, T20) == 0.0  # no reverse flow
    assert d.qm(5e5, T20, 1e5, T20) == d.qm(5e5, T20, 4e5, T20) == d.qm_max(5e5, T20)
    assert d.regime(5e5, 1e5) == "subsonic" and d.regime(1e5, 1e5) == "none"
    assert m.demand(0.0).regime(5e5, 1e5) == "none"
    with pytest.raises(InputError, match="motor speed") as ei:
        m.demand(-1.0)
    assert ei.value.param == "speed"

