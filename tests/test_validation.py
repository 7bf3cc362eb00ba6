"""Validation of the engine against the measured datasets (docs/validation.md).

The documented errors of the heat-transfer model are locked: the test fails if any of
them grows beyond the value in docs/validation.md plus a small margin (0.5 percentage
point for pressure, 0.5 K for temperature: above the run-to-run noise of an rtol 1e-10
integration, far below any physics change).  Improving the model passes; then update
docs/validation.md and the numbers here.
"""

from __future__ import annotations

import numpy as np
import pytest

from airtank.errors import InputError
from airtank.sim import validation as v

#: documented values (docs/validation.md, heat-transfer rows)
DOCUMENTED = {
    "haque1992-n2-blowdown-I1": {"p_rel_rms": 0.242, "p_rel_max": 0.363, "p_span_rms": 0.021,
                                 "T_gas_rms_K": 11.5, "T_gas_max_K": 19.3, "T_wall_rms_K": 2.8,
                                 "T_wall_max_K": 4.9},
    "thorncroft2007-air-fill-vacuum": {"p_rel_rms": 0.662, "p_rel_max": 2.474, "p_span_rms": 0.021,
                                       "T_gas_rms_K": 10.0, "T_gas_max_K": 25.2},
}
MARGIN_P, MARGIN_T = 0.005, 0.5


@pytest.fixture(scope="module")
def rows() -> dict[tuple[str, str], dict]:
    return {(r["dataset"], r["thermal"]): r for r in v.validate()}


def test_datasets_ship_with_the_package():
    # found through importlib.resources, not through the repository's data/ directory
    assert v.datasets() == sorted(DOCUMENTED)
    ds = v.load("haque1992-n2-blowdown-I1")
    assert ds.scenario == "discharge"
    assert {s.kind for s in ds.series} == {"pressure", "gas", "wall"}
    assert ds.of_kind("pressure")[0].y[0] == pytest.approx(150.02e5)  # bar → Pa
    assert (ds.path.parent / "README.md").read_text().count("Haque") >= 1


def test_unknown_dataset_is_refused():
    with pytest.raises(InputError, match="no validation dataset 'nope'"):
        v.load("nope")


def test_metrics_by_construction():
    # a fake run 10 % above every measured pressure and 5 K above every gas temperature
    ds = v.load("thorncroft2007-air-fill-vacuum")
    ps, tg = ds.of_kind("pressure")[0], ds.of_kind("gas")[0]
    t = np.union1d(ps.t, tg.t)

    class Fake:
        thermal, gas = "adiabatic", {"model": "ideal"}

    f = Fake()
    f.t = t
    f.p = (np.interp(t, ps.t, ps.y) * 1.1)[None, :]
    f.T = (np.interp(t, tg.t, tg.y) + 5.0)[None, :]
    e = v.errors(ds, f)
    assert e["p_rel_rms"] == pytest.approx(0.1, rel=1e-9)
    assert e["p_rel_max"] == pytest.approx(0.1, rel=1e-9)
    assert e["T_gas_rms_K"] == pytest.approx(5.0, rel=1e-9)
    assert "T_wall_rms_K" not in e


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(DOCUMENTED))
def test_heat_transfer_errors_do_not_grow(rows, name):
    r = rows[(name, "heat-transfer")]
    assert r["note"] == ""  # the run covers every measured point
    for key, doc in DOCUMENTED[name].items():
        margin = MARGIN_T if key.endswith("_K") else MARGIN_P
        assert r[key] <= doc + margin, f"{name}: {key} = {r[key]:.4g} > documented {doc} + {margin}"


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(DOCUMENTED))
def test_heat_transfer_beats_isothermal_and_adiabatic_on_temperature(rows, name):
    ht = rows[(name, "heat-transfer")]["T_gas_rms_K"]
    for other in ("isothermal", "adiabatic", "polytropic"):
        assert ht < rows[(name, other)]["T_gas_rms_K"], other


@pytest.mark.slow
def test_heat_transfer_within_the_validation_bar(rows):
    # the bar set for the heat-transfer model (docs/validation.md): gas-temperature RMS < 15 K
    for name in DOCUMENTED:
        assert rows[(name, "heat-transfer")]["T_gas_rms_K"] < 15.0, name


def test_natural_convection_law():
    # Churchill-Chu: conduction limit 0.825², Ra^(1/3) turbulent asymptote
    from airtank.thermo.heat import nu_natural

    assert nu_natural(0.0, 0.71) == pytest.approx(0.825**2, rel=1e-12)
    r = nu_natural(1e18, 0.71) / nu_natural(1e15, 0.71)
    assert r == pytest.approx(10.0, rel=0.02)  # the 0.825 term fades as Ra^(-1/6)


@pytest.mark.slow
def test_real_gas_used_at_150_bar(rows):
    assert rows[("haque1992-n2-blowdown-I1", "heat-transfer")]["gas"] == "real"
    # the adiabatic 150-bar blowdown reaches the N2 saturation line: covered only in part
    ad = rows[("haque1992-n2-blowdown-I1", "adiabatic")]
    assert ad["note"] and 0 < ad["p_points"] < 21


#: issue 14, item 7: the targets with the shipped data and the defaults.  Met and locked:
#: the pressures (Thorncroft within 3 % of its span, Haque within 2.5 %).  Not met (the
#: evidence is in docs/validation.md, "Issue 14 targets"): Thorncroft gas T RMS ≤ 5 K
#: (10.0 K; 4.3-5.2 K through a thermocouple of τ = 1-10 s, which the source does not
#: give), Haque gas T ≤ 10 K (11.5 K) and wall ≤ 2 K (2.8 K) — locked at their documented
#: values above instead.
TARGETS_MET = {("thorncroft2007-air-fill-vacuum", "p_span_rms"): 0.03,
               ("haque1992-n2-blowdown-I1", "p_span_rms"): 0.025}


@pytest.mark.slow
def test_issue14_targets_that_are_met_stay_met(rows):
    for (name, key), bar in TARGETS_MET.items():
        assert rows[(name, "heat-transfer")][key] <= bar, (name, key)


@pytest.mark.slow
def test_haque_uses_the_1d_wall_and_its_outer_surface(rows):
    # the 25 mm wall: the lumped run's conduction drop (≈ 1.9 K) exceeds the 1 K limit, so
    # the run has the 1-D wall; its outer surface (compared with the outer series) is
    # warmer than the inner one, as measured (4-5 K at 30-50 s)
    r = rows[("haque1992-n2-blowdown-I1", "heat-transfer")]
    assert r["temperature_wall_outer_rms_K"] < r["temperature_wall_inner_rms_K"]
    assert r["T_wall_rms_K"] < 3.2  # the lumped wall's 3.2 K before the 1-D wall
