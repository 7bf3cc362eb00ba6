"""CLI of the calculators (issue 3) through airtank.cli.main.main: JSON keys, metric vs
imperial inputs (1e-9), solving for each unknown, and one-line errors with exit code 2."""

from __future__ import annotations

import json

import pytest

from airtank.cli.main import main
from airtank.constants import CUBIC_FOOT, PSI

GAL = 3.785411784e-3


def run_json(capsys, *args):
    rc = main([*args, "--json"])
    out, err = capsys.readouterr()
    assert rc == 0, err
    return json.loads(out)


def run_err(capsys, *args):
    rc = main(list(args))
    _, err = capsys.readouterr()
    assert rc == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    assert "Traceback" not in err and "nan" not in err.lower()
    return lines[0]


# --- size ---------------------------------------------------------------------------
def test_size_general_us_example(capsys):
    d = run_json(capsys, "size", "general", "--demand", "150 scf", "--dp", "3 psi", "--p-atm", "14.7 psia",
                 "--temperature", "68 degF")
    # DOE/MEASUR: 150·14.7/3 ft³ × 7.48 gal/ft³ = 5497.8 gal (rounded 7.48 -> 1e-4)
    assert d["V_m3"] / GAL == pytest.approx(5497.8, rel=1e-4)
    assert d["free_air_reference"]["p_Pa"] == pytest.approx(14.7 * PSI)
    assert d["free_air_m3"] / CUBIC_FOOT == pytest.approx(150, rel=1e-12)


def test_size_general_metric_equals_imperial(capsys):
    a = run_json(capsys, "size", "general", "--demand", "4.247527 m3 FAD", "--dp", "0.2068427 bar")
    b = run_json(capsys, "size", "general", "--demand", f"{4.247527 / CUBIC_FOOT!r} ft3 FAD",
                 "--dp", f"{0.2068427e5 / PSI!r} psi")
    assert a["V_m3"] == pytest.approx(b["V_m3"], rel=1e-9)


def test_size_general_solves_each_unknown(capsys):
    V = run_json(capsys, "size", "general", "--demand", "10 Nm3", "--dp", "1 bar")["V_m3"]
    dp = run_json(capsys, "size", "general", "--demand", "10 Nm3", "--volume", f"{V!r} m3")["dp_Pa"]
    D = run_json(capsys, "size", "general", "--dp", "1 bar", "--volume", f"{V!r} m3")["free_air_m3"]
    assert dp == pytest.approx(1e5, rel=1e-9)
    D0 = run_json(capsys, "size", "general", "--demand", "10 Nm3", "--dp", "1 bar")["free_air_m3"]
    assert D == pytest.approx(D0, rel=1e-9)


def test_size_dedicated_roundtrip_and_units(capsys):
    a = run_json(capsys, "size", "dedicated", "--duration", "2 min", "--flow", "100 scfm",
                 "--p-start", "7 bar(g)", "--p-end", "5.5 bar(g)")
    for k in ("V_m3", "t_s", "q_free_m3_s", "free_air_m3", "free_air_reference"):
        assert k in a
    t = run_json(capsys, "size", "dedicated", "--volume", f"{a['V_m3']!r} m3", "--flow", "100 scfm",
                 "--p-start", "7 bar(g)", "--p-end", "5.5 bar(g)")["t_s"]
    assert t == pytest.approx(120.0, rel=1e-9)
    pe = run_json(capsys, "size", "dedicated", "--volume", f"{a['V_m3'] / GAL!r} gal", "--flow", "100 scfm",
                  "--p-start", "7 bar(g)", "--duration", "120 s")["p_end_Pa"]
    assert pe == pytest.approx(5.5e5 + 101325, rel=1e-9)
    # the same flow in other reference states, by mass: 100 scfm = 0.0568 kg/s
    b = run_json(capsys, "size", "dedicated", "--duration", "120 s", "--flow", "0.0568 kg/s",
                 "--p-start", "801325 Pa(a)", "--p-end", "651325 Pa(a)")
    assert b["V_m3"] == pytest.approx(a["V_m3"], rel=2e-3)


def test_size_metered_bridging_cycle_loadunload_usable(capsys):
    m = run_json(capsys, "size", "metered", "--duration", "2 min", "--flow", "300 scfm", "--metered-flow",
                 "100 scfm", "--p-start", "110 psig", "--p-end", "90 psig")
    d = run_json(capsys, "size", "dedicated", "--duration", "2 min", "--flow", "200 scfm",
                 "--p-start", "110 psig", "--p-end", "90 psig")
    assert m["V_m3"] == pytest.approx(d["V_m3"], rel=1e-9)
    b = run_json(capsys, "size", "bridging", "--distance", "250 ft", "--velocity", "25 ft/s", "--flow", "100 scfm",
                 "--dp", "5 psi")
    assert b["t_s"] == pytest.approx(10.0)
    c = run_json(capsys, "size", "cycle", "--capacity", "500 scfm", "--dp", "10 psi", "--load-time", "40 s",
                 "--unload-time", "80 s")
    c2 = run_json(capsys, "size", "cycle", "--capacity", "500 scfm", "--dp", "10 psi", "--volume",
                  f"{c['V_m3']!r} m3", "--demand", f"{c['q_free_m3_s']!r} m3/s FAD")
    assert (c2["t_load_s"], c2["t_unload_s"]) == pytest.approx((40.0, 80.0), rel=1e-9)
    lu = run_json(capsys, "size", "loadunload", "--capacity", "10 m3/min FAD", "--demand", "5 m3/min FAD",
                  "--cycles", "30/h", "--p-max", "8 bar(g)", "--p-min", "7 bar(g)")
    # eq. (1) in the review's units: 60·101.325·10·0.25/(30·100) m³
    assert lu["V_m3"] == pytest.approx(60 * 101.325 * 10 * 0.25 / (30 * 100), rel=1e-9)
    f = run_json(capsys, "size", "loadunload", "--capacity", "10 m3/min FAD", "--demand", "5 m3/min FAD",
                 "--volume", f"{lu['V_m3']!r} m3", "--p-max", "8 bar(g)", "--p-min", "7 bar(g)")
    assert f["cycles_per_h"] == pytest.approx(30.0, rel=1e-9)
    u = run_json(capsys, "size", "usable", "--volume", "1000 gal", "--p-start", "110 psig", "--p-end", "90 psig",
                 "--p-atm", "14.7 psia")
    assert u["free_air_m3"] / CUBIC_FOOT == pytest.approx(1000 / 7.48 * 20 / 14.7, rel=1e-4)


@pytest.mark.parametrize("args, match", [
    (("size", "dedicated", "--duration", "2 min", "--flow", "100 scfm", "--p-start", "5 bar(g)",
      "--p-end", "7 bar(g)"), r"--p-end: the end pressure \S+ bar\(a\) must be below"),
    (("size", "dedicated", "--duration", "-2 min", "--flow", "100 scfm", "--p-start", "7 bar(g)",
      "--p-end", "5 bar(g)"), "--duration:"),
    (("size", "dedicated", "--duration", "2 min", "--flow", "1 m3/min", "--p-start", "7 bar(g)",
      "--p-end", "5 bar(g)"), "--flow: .*reference state"),
    (("size", "general", "--demand", "10 m3", "--dp", "1 bar"), "--demand: .*reference state"),
    (("size", "general", "--demand", "10 Nm3", "--dp", "1 bar(g)"), "--dp:"),
    (("size", "usable", "--volume", "1 m3", "--p-start", "7 bar", "--p-end", "5 bar(g)"), "gauge or absolute"),
    (("size", "general", "--demand", "10 Nm3"), "give all but one"),
    (("size", "loadunload", "--capacity", "5 m3/min FAD", "--demand", "6 m3/min FAD", "--cycles", "30/h",
      "--p-max", "8 bar(g)", "--p-min", "7 bar(g)"), "--demand: .*never unloads"),
    (("size", "usable", "--volume", "1 m3", "--p-start", "7 bar(g)", "--p-end", "5 bar(g)", "--units", "furlong"),
     "--units"),
])
def test_size_errors(capsys, args, match):
    import re

    assert re.search(match, run_err(capsys, *args))


# --- indicators / savings -----------------------------------------------------------
def test_indicators_json(capsys):
    d = run_json(capsys, "indicators", "--power", "75 kW", "--flow", "12 Nm3/min", "--pressure", "7 bar(g)",
                 "--hours", "6000 h", "--rate", "0.15 EUR/kWh", "--ei", "0.667 kg/kWh")
    assert d["spc_kWh_per_Nm3"] == pytest.approx(75 / 720, rel=1e-9)
    assert d["energy_kWh_per_year"] == pytest.approx(450000.0)
    assert d["cost_per_year"] == pytest.approx(67500.0)
    assert d["co2_kg_per_year"] == pytest.approx(450000 * 0.667)
    assert 0 < d["isothermal_efficiency"] < 1
    lu = run_json(capsys, "indicators", "--power", "100 kW", "--flow", "600 scfm", "--hours", "8000 h",
                  "--rate", "0.1", "--load-fraction", "0.6", "--unloaded-power", "0.3")
    assert lu["energy_kWh_per_year"] == pytest.approx(100 * 8000 * (0.6 + 0.4 * 0.3))


def test_savings_json(capsys):
    d = run_json(capsys, "savings", "--power", "90 kW", "--p-old", "8 bar(a)", "--p-new", "7 bar(a)",
                 "--hours", "8000 h", "--rate", "0.15 EUR/kWh", "--p-atm", "1 bar(a)")
    assert d["fraction_saved"] == pytest.approx(0.0836, abs=5e-4)  # review eq. 93: ~8 % per bar
    assert d["energy_kWh_per_year"] == pytest.approx(90 * 8000 * d["fraction_saved"], rel=1e-9)
    assert d["co2_kg_per_year"] > 0 and d["cost_per_year"] > 0
    assert "--p-new" in run_err(capsys, "savings", "--power", "90 kW", "--p-old", "6 bar(g)", "--p-new", "7 bar(g)",
                                "--hours", "8000 h")


# --- leaks --------------------------------------------------------------------------
def test_leak_orifice_published(capsys):
    d = run_json(capsys, "leak", "orifice", "--diameter", "0.25 in", "--pressure", "100 psig", "--p-atm", "14.7 psia")
    assert d["scfm"] == pytest.approx(104, rel=0.02)  # REFERENCE §4
    assert d["qm_kg_s"] > 0 and "q_free_m3_s" in d
    m = run_json(capsys, "leak", "orifice", "--diameter", "6.35 mm", "--pressure", f"{100 * PSI / 1e5!r} bar(g)",
                 "--p-atm", f"{14.7 * PSI / 1e3!r} kPa")
    assert m["qm_kg_s"] == pytest.approx(d["qm_kg_s"], rel=1e-9)


def test_leak_decay_timing_two_interval_bag_cost(capsys):
    d = run_json(capsys, "leak", "decay", "--volume", "500 L", "--p-start", "7 bar(g)", "--p-end", "5 bar(g)",
                 "--duration", "3 min", "--factor", "1.25")
    assert d["q_free_m3_s"] == pytest.approx(1.25 * 0.5 * 2e5 / (101325 * 180), rel=1e-12)
    di = run_json(capsys, "leak", "decay", "--volume", f"{0.5 / CUBIC_FOOT!r} ft3", "--p-start",
                  f"{7e5 / PSI!r} psig", "--p-end", f"{5e5 / PSI!r} psig", "--duration", "0.05 h", "--factor", "1.25")
    assert di["q_free_m3_s"] == pytest.approx(d["q_free_m3_s"], rel=1e-9)
    t = run_json(capsys, "leak", "timing", "--load-time", "20 s", "--unload-time", "60 s", "--capacity", "10 m3/min FAD")
    assert t["leak_fraction"] == pytest.approx(0.25) and t["q_free_m3_s"] == pytest.approx(2.5 / 60)
    tw = run_json(capsys, "leak", "two-interval", "--reference-flow", "100 L/min ANR", "--p-start1", "6 bar(g)",
                  "--p-end1", "5.8 bar(g)", "--duration1", "60 s", "--p-start2", "6 bar(g)", "--p-end2", "5.6 bar(g)",
                  "--duration2", "60 s", "--method", "linear")
    assert tw["q_free_m3_s"] == pytest.approx(tw["q_reference_free_m3_s"], rel=1e-9)  # Δp2 = 2Δp1
    b = run_json(capsys, "leak", "bag", "--diameter", "10 in", "--height", "20 in", "--fill-time", "12 s")
    assert b["q_free_m3_s"] * 60 / CUBIC_FOOT == pytest.approx(3.14159265 / 4 * 2000 / 1728 * 5, rel=1e-8)
    c = run_json(capsys, "leak", "cost", "--flow", "10 Nm3/h", "--spc", "0.1 kWh/Nm3", "--hours", "8760 h",
                 "--rate", "0.2 EUR/kWh", "--ei", "0.667 kg/kWh")
    assert c["P_W"] == pytest.approx(1000.0, rel=1e-9)
    assert c["energy_kWh_per_year"] == pytest.approx(8760.0, rel=1e-9)
    assert c["cost_per_year"] == pytest.approx(1752.0, rel=1e-9)
    assert c["co2_kg_per_year"] == pytest.approx(8760 * 0.667, rel=1e-9)
    c2 = run_json(capsys, "leak", "cost", "--flow", "20 Nm3/h", "--spc", "0.1 kWh/Nm3", "--hours", "8760 h")
    assert c2["co2_kg_per_year"] == pytest.approx(20 * 0.1 * 8760 * 0.2958, rel=1e-9)
    k = run_json(capsys, "leak", "cost", "--flow", "20 scfm", "--spc", "0.2 kW/scfm", "--hours", "1000 h")
    assert k["P_W"] == pytest.approx(4000.0, rel=1e-9)


@pytest.mark.parametrize("args, match", [
    (("leak", "decay", "--volume", "500 L", "--p-start", "5 bar(g)", "--p-end", "7 bar(g)", "--duration", "3 min"),
     "--p-end:"),
    (("leak", "decay", "--volume", "500 L", "--p-start", "7 bar(g)", "--p-end", "5 bar(g)", "--duration", "-3 min"),
     "--duration:"),
    (("leak", "orifice", "--diameter", "3 mm", "--pressure", "7 bar(g)", "--cd", "1.3"), "--cd:"),
    (("leak", "orifice", "--diameter", "3 mm"), "missing --pressure"),
    (("leak", "cost", "--flow", "20 cfm", "--spc", "0.2 kW/scfm", "--hours", "1000 h"), "--flow: .*reference"),
    (("leak", "two-interval", "--reference-flow", "100 L/min ANR", "--p-start1", "6 bar(g)", "--p-end1",
      "5.8 bar(g)", "--duration1", "60 s", "--p-start2", "6 bar(g)", "--p-end2", "5.6 bar(g)", "--duration2",
      "60 s", "--method", "cubic"), "--method"),
])
def test_leak_errors(capsys, args, match):
    import re

    assert re.search(match, run_err(capsys, *args))


# --- cylinder / energy --------------------------------------------------------------
def test_cylinder_review_figure7(capsys):
    d = run_json(capsys, "cylinder", "--bore", "50 mm", "--rod", "20 mm", "--stroke", "200 mm",
                 "--p-extend", "7 bar(a)", "--p-retract", "3 bar(a)", "--rate", "10/min", "--p-atm", "1 bar(a)")
    assert 100 * d["retract_air_saving"] == pytest.approx(58, abs=1)
    assert 100 * d["retract_energy_saving"] == pytest.approx(72, abs=1)
    assert d["q_free_m3_s"] == pytest.approx(d["free_air_m3"] * 10 / 60, rel=1e-12)
    i = run_json(capsys, "cylinder", "--bore", f"{50 / 25.4!r} in", "--rod", f"{20 / 25.4!r} in", "--stroke",
                 f"{200 / 25.4!r} in", "--p-extend", f"{7e5 / PSI!r} psia", "--p-retract", f"{3e5 / PSI!r} psia",
                 "--rate", "600/h", "--p-atm", f"{1e5 / PSI!r} psia")
    assert i["E_J"] == pytest.approx(d["E_J"], rel=1e-9)
    assert "--rod" in run_err(capsys, "cylinder", "--bore", "20 mm", "--rod", "25 mm", "--stroke", "100 mm",
                              "--p-extend", "6 bar(g)")


def test_energy_commands(capsys):
    s = run_json(capsys, "energy", "stored", "--volume", "1 m3", "--pressure", "8 bar(a)", "--p-atm", "1 bar(a)")
    assert s["E_J"] == pytest.approx(1e5 * (8 * 2.0794415416798357 - 7), rel=1e-12)
    assert s["E_gas_volume_adiabatic_expansion_J"] > s["E_J"] > s["E_adiabatic_discharge_J"]
    u = run_json(capsys, "energy", "usable", "--volume", "1000 L", "--p-start", "8 bar(a)", "--p-end", "6 bar(a)",
                 "--p-atm", "1 bar(a)", "--process", "adiabatic")
    ui = run_json(capsys, "energy", "usable", "--volume", f"{1 / CUBIC_FOOT!r} ft3", "--p-start",
                  f"{8e5 / PSI!r} psia", "--p-end", f"{6e5 / PSI!r} psia", "--p-atm", f"{1e5 / PSI!r} psia",
                  "--process", "adiabatic")
    assert ui["E_J"] == pytest.approx(u["E_J"], rel=1e-9)
    r = run_json(capsys, "energy", "usable", "--volume", "1 m3", "--p-start", "8 bar(a)", "--p-end", "6 bar(a)",
                 "--p-atm", "1 bar(a)", "--regulated")
    assert r["E_J"] == pytest.approx(2e5 * 1.791759469228055, rel=1e-12)
    dn = run_json(capsys, "energy", "density", "--pressure", "300 bar(g)")
    assert dn["E_J_per_kg"] < dn["comparison"]["lead-acid battery"]["E_J_per_kg"]
    assert all("source" in v for v in dn["comparison"].values())
    assert "--p-end" in run_err(capsys, "energy", "usable", "--volume", "1 m3", "--p-start", "6 bar(a)",
                                "--p-end", "8 bar(a)")
    assert "--gas" in run_err(capsys, "energy", "stored", "--volume", "1 m3", "--pressure", "8 bar(a)",
                              "--gas", "vdw")


@pytest.mark.parametrize("units", ["si", "imperial"])
def test_human_tables_print(capsys, units):
    cmds = [
        ["size", "general", "--demand", "150 scf", "--dp", "3 psi"],
        ["size", "loadunload", "--capacity", "10 m3/min FAD", "--demand", "4 m3/min FAD", "--cycles", "20/h",
         "--p-max", "8 bar(g)", "--p-min", "7 bar(g)"],
        ["leak", "orifice", "--diameter", "3 mm", "--pressure", "7 bar(g)", "--cd", "0.61"],
        ["indicators", "--power", "75 kW", "--flow", "12 Nm3/min", "--pressure", "7 bar(g)", "--hours", "6000 h"],
        ["cylinder", "--bore", "50 mm", "--rod", "20 mm", "--stroke", "200 mm", "--p-extend", "6 bar(g)"],
        ["energy", "density", "--pressure", "200 bar(g)"],
    ]
    for c in cmds:
        assert main([*c, "--units", units]) == 0
        out = capsys.readouterr().out
        assert out.strip() and "nan" not in out.lower()


def test_metered_and_bridging_solve_for_other_unknowns(capsys):
    base = ("--flow", "300 scfm", "--metered-flow", "100 scfm", "--p-start", "110 psig", "--p-end", "90 psig")
    V = run_json(capsys, "size", "metered", "--duration", "2 min", *base)["V_m3"]
    t = run_json(capsys, "size", "metered", "--volume", f"{V!r} m3", *base)["t_s"]
    assert t == pytest.approx(120.0, rel=1e-9)
    b = run_json(capsys, "size", "bridging", "--distance", "250 ft", "--velocity", "25 ft/s", "--flow", "100 scfm",
                 "--dp", "5 psi")
    d = run_json(capsys, "size", "bridging", "--distance", "250 ft", "--velocity", "25 ft/s", "--flow", "100 scfm",
                 "--volume", f"{b['V_m3']!r} m3")
    assert d["dp_Pa"] == pytest.approx(5 * PSI, rel=1e-9)


def test_leak_tests_with_cost_options(capsys):
    o = run_json(capsys, "leak", "orifice", "--diameter", "0.125 in", "--pressure", "100 psig", "--hours", "8760 h",
                 "--spc", "0.2 kW/scfm", "--rate", "0.1 USD/kWh", "--ei", "0.4 kg/kWh")
    assert o["P_W"] == pytest.approx(0.2e3 * o["scfm"], rel=2e-3)  # scfm vs free air at 101.325 kPa
    assert o["energy_kWh_per_year"] == pytest.approx(o["P_W"] / 1e3 * 8760, rel=1e-9)
    assert o["co2_kg_per_year"] == pytest.approx(0.4 * o["energy_kWh_per_year"], rel=1e-9)
    d = run_json(capsys, "leak", "decay", "--volume", "500 L", "--p-start", "7 bar(g)", "--p-end", "5 bar(g)",
                 "--duration", "3 min", "--hours", "8760")
    assert d["spc_assumed"] is True and d["P_W"] > 0  # review's 0.10 kWh/Nm³
    assert "--hours" in run_err(capsys, "leak", "decay", "--volume", "500 L", "--p-start", "7 bar(g)", "--p-end",
                                "5 bar(g)", "--duration", "3 min", "--rate", "0.1")
    assert "--capacity" in run_err(capsys, "leak", "timing", "--load-time", "20 s", "--unload-time", "60 s",
                                   "--hours", "8760")


def test_cylinder_cost_keeps_air_power(capsys):
    c = run_json(capsys, "cylinder", "--bore", "50 mm", "--rod", "20 mm", "--stroke", "200 mm", "--p-extend",
                 "6 bar(g)", "--rate", "10/min", "--hours", "4000", "--price", "0.2 EUR/kWh")
    assert c["P_W"] == pytest.approx(c["E_J"] * 10 / 60, rel=1e-12)
    assert c["P_compressor_W"] > c["P_W"]  # the review's SPC is above the ideal expansion energy
    assert c["cost_per_year"] == pytest.approx(0.2 * c["energy_kWh_per_year"], rel=1e-12)


def test_measur_style_us_cases(capsys):
    # US DOE MEASUR receiver formulas (cfm as free air at 14.7 psia, 7.48 gal/ft³ -> 1e-4):
    us = ("--p-atm", "14.7 psia", "--temperature", "68 degF")
    d = run_json(capsys, "size", "dedicated", "--duration", "0.5 min", "--flow", "100 cfm FAD",
                 "--p-start", "110 psig", "--p-end", "100 psig", *us)
    assert d["V_m3"] / GAL == pytest.approx(0.5 * 100 * 14.7 / 10 * 7.48, rel=1e-4)  # 549.78 gal
    m = run_json(capsys, "size", "metered", "--duration", "0.5 min", "--flow", "900 cfm FAD", "--metered-flow",
                 "45 cfm FAD", "--p-start", "100 psig", "--p-end", "70 psig", *us)
    assert m["V_m3"] / GAL == pytest.approx(0.5 * 855 * 14.7 / 30 * 7.48, rel=1e-4)  # 1566.87 gal
    b = run_json(capsys, "size", "bridging", "--distance", "1000 ft", "--velocity", "250 ft/s", "--flow",
                 "600 cfm FAD", "--dp", "2 psi", *us)
    assert b["V_m3"] / GAL == pytest.approx(4 * 600 / 60 * 14.7 / 2 * 7.48, rel=1e-4)
    u = run_json(capsys, "size", "usable", "--volume", "660 gal", "--p-start", "110 psig", "--p-end", "100 psig", *us)
    assert u["free_air_m3"] / CUBIC_FOOT == pytest.approx(660 / 7.48 * 10 / 14.7, rel=1e-4)
    lk = run_json(capsys, "leak", "decay", "--volume", "100 ft3", "--p-start", "100 psig", "--p-end", "50 psig",
                  "--duration", "5 min", "--factor", "1.25", *us)
    assert lk["q_free_m3_s"] * 60 / CUBIC_FOOT == pytest.approx(100 * 50 / (5 * 14.7) * 1.25, rel=1e-9)


def test_help_does_not_import_calculators(capsys):
    # other areas' imports are theirs to test; this one checks that _calc imports lazily
    import subprocess
    import sys

    code = ("import sys; from airtank.cli.main import main; main(['size', '--help']); "
            "print([m for m in ('airtank.calc', 'airtank.thermo.energy') if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip().splitlines()[-1] == "[]"


def test_two_interval_eq30_and_real_gas_free_air(capsys):
    import math

    tw = run_json(capsys, "leak", "two-interval", "--reference-flow", "100 L/min ANR", "--p-start1", "6 bar(g)",
                  "--p-end1", "5.8 bar(g)", "--duration1", "60 s", "--p-start2", "6 bar(g)", "--p-end2", "5.6 bar(g)",
                  "--duration2", "60 s", "--volume", "100 L")
    assert tw["q_eq30_m3_s"] == pytest.approx(0.1 * math.log(701325 / 681325) / 60, rel=1e-12)
    u = run_json(capsys, "energy", "usable", "--volume", "50 L", "--p-start", "300 bar(g)", "--p-end", "20 bar(g)",
                 "--gas", "real")
    i = run_json(capsys, "energy", "usable", "--volume", "50 L", "--p-start", "300 bar(g)", "--p-end", "20 bar(g)")
    assert u["free_air_m3"] < i["free_air_m3"] and u["E_J"] < i["E_J"]  # Z > 1 at 300 bar
