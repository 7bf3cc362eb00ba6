"""Gas backends: ideal-gas identities, real gas against REFERENCE.md §3, auto choice, range."""

import pytest

from airtank.errors import InputError, ModelRangeError
from airtank.gas import choose_model, get_gas, virial_Z


def test_ideal_identities():
    g = get_gas("air", "ideal")
    p, u, h, _cv, _dudrho = g.props(1.2, 290.0)
    assert h - u == pytest.approx(p / 1.2, rel=1e-14)
    assert g.cp - g.cv == pytest.approx(287.05)
    assert g.T_from_rho_p(1.2, p) == pytest.approx(290.0)
    n2 = get_gas("nitrogen", "ideal")
    assert n2.R == pytest.approx(296.80, rel=1e-4)


@pytest.mark.parametrize(("bar", "Z"), [(1, 0.9996), (10, 0.9965), (50, 0.9879), (100, 0.9881),
                                        (200, 1.026), (300, 1.104), (500, 1.318)])
def test_real_air_Z_reference(bar, Z):
    g = get_gas("air", "real")
    rho = g.rho(bar * 1e5, 293.15)
    assert g.Z(rho, 293.15) == pytest.approx(Z, abs=6e-4)  # REFERENCE.md quotes 4 digits


@pytest.mark.parametrize(("bar", "k"), [(10, 1.42), (100, 1.58), (200, 1.71)])
def test_real_air_kappa_reference(bar, k):
    g = get_gas("air", "real")
    assert g.kappa(bar * 1e5, 293.15) == pytest.approx(k, abs=6e-3)


def test_real_gas_energy_derivative_consistent():
    g = get_gas("air", "real")
    rho, T = 100.0, 290.0
    d = 1e-4 * rho
    u1 = g.props(rho + d, T)[1]
    u0 = g.props(rho - d, T)[1]
    assert g.props(rho, T)[4] == pytest.approx((u1 - u0) / (2 * d), rel=1e-5)
    p, u, h, _cv, _ = g.props(rho, T)
    assert h - u == pytest.approx(p / rho, rel=1e-9)


def test_auto_choice():
    assert choose_model("air", 8e5, 285.0, 300.0) == "ideal"
    assert choose_model("air", 30e5, 280.0, 300.0) == "real"
    # the virial estimate agrees with CoolProp where it decides (10 bar)
    g = get_gas("air", "real")
    assert virial_Z("air", 10e5, 293.15) == pytest.approx(g.Z(g.rho(10e5, 293.15), 293.15), abs=5e-4)


def test_errors():
    with pytest.raises(InputError, match="unknown fluid"):
        get_gas("helium")
    with pytest.raises(InputError, match="unknown gas model"):
        get_gas("air", "vdw")
    g = get_gas("air", "ideal")
    with pytest.raises(ModelRangeError, match="outside the ideal gas model's range"):
        g.check(2e8, 293.15, "p0")
    with pytest.raises(ModelRangeError, match="temperature"):
        g.check(1e5, 20.0, "T0")
