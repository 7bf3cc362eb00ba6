"""Regression tests of the CLI review (calculators, fit, vehicle, system, applications):
every user error is one line ``error: --option: message`` with exit code 2, and no
physically impossible input passes silently.  All cases are fast (< 2 s each)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from airtank.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
EX = ROOT / "examples"
LOGS = EX / "logs"


def _error(capsys, *args: str) -> str:
    code = main(list(args))
    _out, err = capsys.readouterr()
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    assert re.match(r"^error: --[A-Za-z0-9_.\[\]-]+: ", lines[0]), lines[0]
    return lines[0]


def _json(capsys, *args: str) -> dict:
    code = main([*args, "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    return json.loads(out)


def _mutate(tmp_path: Path, example: str, old: str, new: str) -> str:
    text = (EX / example).read_text()
    assert old in text
    f = tmp_path / example
    f.write_text(text.replace(old, new, 1))
    return str(f)


# ------------------------------------------------------------------ fit (measure) ---
def test_fit_receiving_kappa_zero_is_refused(capsys):
    line = _error(capsys, "fit", "receiving", str(LOGS / "valve_signal.csv"), "--volume", "50 L", "--kappa", "0")
    assert line.startswith("error: --kappa:")


def test_fit_text_in_time_column_names_the_bad_cell(tmp_path, capsys):
    f = tmp_path / "bad.csv"
    f.write_text("t [s],p [bar(g)]\n0,6\nabc,5.9\n0.2,5.8\n")
    line = _error(capsys, "fit", "flow", str(f), "--volume", "10 L")
    assert "--time-col" in line and "'abc'" in line and "row 2" in line


def test_fit_log_is_a_directory(capsys):
    assert _error(capsys, "fit", "flow", str(LOGS), "--volume", "10 L").startswith("error: --log:")


def test_fit_plot_to_missing_directory_names_the_option(tmp_path, capsys):
    line = _error(capsys, "fit", "jis", str(LOGS / "jis.csv"), "--volume", "10 L",
                  "--plot", str(tmp_path / "no" / "such" / "fit.html"))
    assert line.startswith("error: --plot:")


def test_fit_leak_intensity_error_names_intensity(capsys):
    line = _error(capsys, "fit", "leak", str(LOGS / "leak.csv"), "--volume", "500 L", "--intensity", "-1")
    assert line.startswith("error: --intensity:")


# ---------------------------------------------------------------------- system ----
def test_system_gauge_atmospheric_pressure_is_refused(tmp_path, capsys):
    f = _mutate(tmp_path, "system-plant.toml", 'atmospheric_pressure = "1.01325 bar(a)"',
                'atmospheric_pressure = "1.01325 bar(g)"')
    assert "absolute by definition" in _error(capsys, "system", f)


def test_system_fad_error_is_not_prefixed_twice(tmp_path, capsys):
    f = _mutate(tmp_path, "system-plant.toml", 'fad = "6.5 m3/min FAD"', 'fad = "6.5 m3/min"')
    line = _error(capsys, "system", f)
    assert line.count("compressor[0]") == 2  # option and message, once each


def test_system_output_step_too_fine_is_refused_before_running(capsys):
    line = _error(capsys, "system", str(EX / "system-plant.toml"), "--output-step", "1 ms")
    assert line.startswith("error: --output-step:")


def test_system_tiny_receiver_in_study_is_refused(capsys):
    line = _error(capsys, "system", str(EX / "system-plant.toml"), "--duration", "1 h", "--volumes", "1 L")
    assert line.startswith("error: --volumes:")


def test_system_csv_to_missing_directory(tmp_path, capsys):
    line = _error(capsys, "system", str(EX / "system-plant.toml"), "--duration", "1 h",
                  "--csv", str(tmp_path / "no" / "x.csv"))
    assert line.startswith("error: --csv:")


# --------------------------------------------------------------------- vehicle ----
def test_vehicle_plot_to_missing_directory(tmp_path, capsys):
    line = _error(capsys, "vehicle", str(EX / "vehicle-airpod.toml"), "--plot", str(tmp_path / "no" / "x.html"))
    assert line.startswith("error: --plot:")


# ------------------------------------------------------------------ calculators ---
@pytest.mark.parametrize("args, option", [
    (["size", "dedicated", "--duration", "2 min", "--flow", "100 scfm", "--p-start", "7 bar(g)",
      "--p-end", "0.5 bar(a)"], "--p-end"),
    (["size", "metered", "--volume", "1 m3", "--flow", "100 scfm", "--metered-flow", "1 scfm",
      "--p-start", "7 bar(g)", "--p-end", "0.5 bar(a)"], "--p-end"),
    (["leak", "decay", "--volume", "2 m3", "--p-start", "7 bar(g)", "--p-end", "0.5 bar(a)",
      "--duration", "5 min"], "--p-end"),
    (["leak", "two-interval", "--reference-flow", "50 L/min ANR", "--p-start1", "0.9 bar(a)",
      "--p-end1", "0.8 bar(a)", "--duration1", "60 s", "--p-start2", "0.8 bar(a)", "--p-end2",
      "0.6 bar(a)", "--duration2", "60 s"], "--p-end1"),
    (["indicators", "--power", "75 kW", "--flow", "12 Nm3/min", "--pressure", "0.5 bar(a)"], "--pressure"),
    (["energy", "stored", "--volume", "50 L", "--pressure", "0 bar(g)"], "--pressure"),
    (["energy", "usable", "--volume", "50 L", "--p-start", "0.5 bar(a)"], "--p-start"),
    (["energy", "density", "--pressure", "0.5 bar(a)"], "--pressure"),
])
def test_pressures_below_atmospheric_are_refused_by_their_option(capsys, args, option):
    assert _error(capsys, *args).startswith(f"error: {option}: ")


def test_energy_real_gas_temperature_range_names_the_temperature(capsys):
    line = _error(capsys, "energy", "stored", "--volume", "50 L", "--pressure", "300 bar(g)", "--gas", "real",
                  "--temperature", "-250 degC")
    assert line.startswith("error: --temperature:") and "23.15 K" in line


# ----------------------------------------------------------------- applications ---
@pytest.mark.parametrize("old, new, option", [
    ('charge_to = "6.5 bar(g)"', 'charge_to = "9.5 bar(g)"', "--charge-to"),
    ('p_secondary = "4.5 bar(g)"', 'p_secondary = "9.5 bar(g)"', "--p-secondary"),
])
def test_brake_pressures_above_cut_out_are_refused(tmp_path, capsys, old, new, option):
    f = _mutate(tmp_path, "brake-truck.toml", old, new)
    assert _error(capsys, "brake", "--case", f).startswith(f"error: {option}: ")


def test_brake_start_above_cut_out_is_refused(capsys):
    line = _error(capsys, "brake", "--circuit", "name=p, reservoir=30 L, chambers=2 x 1.2 L", "--cut-out",
                  "8 bar(g)", "--cut-in", "7 bar(g)", "--fad", "350 L/min ANR", "--p-start", "9 bar(g)")
    assert line.startswith("error: --p-start:")


@pytest.mark.parametrize("old, new, option", [
    ('spc = "0.10 kWh/Nm3"', 'spc = "0.10 kWh/m3"', "--spc"),
    ('hours = "4000 h"', 'hours = "40000 h"', "--hours"),
])
def test_recovery_spc_needs_normal_m3_and_hours_a_year(tmp_path, capsys, old, new, option):
    f = _mutate(tmp_path, "recovery-retract.toml", old, new)
    assert _error(capsys, "recovery", "--case", f).startswith(f"error: {option}: ")


def test_caes_supply_temperature_error_names_an_existing_option(capsys):
    line = _error(capsys, "caes", "--volume", "50 L", "--p-max", "10 bar(g)", "--t-supply", "-300 degC")
    assert line.startswith("error: --T-supply:")  # an alias of --t-supply
    assert main(["caes", "--volume", "50 L", "--p-max", "10 bar(g)", "--T-supply", "30 degC", "--json"]) == 0
    capsys.readouterr()


def test_recovery_human_output_shows_the_cycle_rate_warning(tmp_path, capsys):
    f = _mutate(tmp_path, "recovery-retract.toml", 'rate = "6/min"', 'rate = "6000/min"')
    assert main(["recovery", "--case", f]) == 0
    out, _ = capsys.readouterr()
    assert "note: the cycle-time penalty" in out


# --------------------------------------------------------------------- vehicle ----
def test_vehicle_regulator_errors_name_the_regulator_table(tmp_path, capsys):
    f = _mutate(tmp_path, "vehicle-htb.toml", 'capacity = "C=2 dm3/(s*bar), b=0.3"', 'capacity = "C=2 dm3/(s*bar), b=1.3"')
    code = main(["vehicle", f])
    err = capsys.readouterr().err.strip()
    assert code == 2 and len(err.splitlines()) == 1 and ": regulator.capacity: " in err


def test_vehicle_case_is_a_directory(tmp_path, capsys):
    assert _error(capsys, "vehicle", str(tmp_path)).startswith("error: --case:")


def test_vehicle_points_error_names_the_case_key(tmp_path, capsys):
    f = _mutate(tmp_path, "vehicle-htb.toml", "points = 300", "points = 1")
    code = main(["vehicle", f])
    err = capsys.readouterr().err.strip()
    # the table's rule and message (airtank.params), after the case key
    from airtank import params
    from airtank.errors import InputError

    with pytest.raises(InputError) as want:
        params.parse("points", 1)
    assert code == 2 and err == f"error: {f}: simulation.points: {want.value.message}"
    assert want.value.message == "number of output samples (points) = 1 is outside 2–100000: give e.g. 400"


def test_energy_usable_adiabatic_free_air_follows_the_isentrope(capsys):
    # m2/m1 = (p2/p1)^(1/kappa) for an adiabatic tank: 50 L, 31.01325 -> 11.01325 bar(a), 20 degC
    d = _json(capsys, "energy", "usable", "--volume", "50 L", "--p-start", "30 bar(g)", "--p-end", "10 bar(g)",
              "--process", "adiabatic")
    m1 = 31.01325e5 * 0.05 / (287.05 * 293.15)
    free = m1 * (1 - (11.01325 / 31.01325) ** (1 / 1.4)) * 287.05 * 293.15 / 101325.0
    assert d["free_air_m3"] == pytest.approx(free, rel=1e-3)  # rtol: R_AIR/kappa constants of the project


def test_fit_flow_negative_bootstrap_is_refused(capsys):
    line = _error(capsys, "fit", "flow", str(LOGS / "discharge_isothermal.csv"), "--volume", "10 L", "--bootstrap", "-3")
    assert line.startswith("error: --bootstrap:")


def test_fit_leak_two_interval_without_a_measurable_reference_warns(capsys):
    # leak.csv has no reference flow: the two "intervals" decay at the same rate
    d = _json(capsys, "fit", "leak", str(LOGS / "leak.csv"), "--volume", "500 L", "--two-interval",
              "--reference-flow", "46 L/min ANR", "--interval1", "0..200", "--interval2", "300..500", "--no-series")
    assert any("not measurably faster" in w for w in d["warnings"])


@pytest.mark.parametrize("value, text", [("1 bar(g)", "absolute by definition"), ("14.7 psig", "absolute by definition"),
                                         ("5 bar(a)", "outside 50–120 kPa")])
def test_fit_p_atm_gauge_or_absurd_is_refused(capsys, value, text):
    line = _error(capsys, "fit", "jis", str(LOGS / "jis.csv"), "--volume", "10 L", "--p-atm", value)
    assert line.startswith("error: --p-atm:") and text in line


def test_calc_cost_row_shows_the_currency(capsys):
    assert main(["leak", "orifice", "--diameter", "3 mm", "--pressure", "100 psig", "--hours", "8760 h",
                 "--rate", "0.1 USD/kWh"]) == 0
    out, _ = capsys.readouterr()
    assert re.search(r"cost per year\s+[0-9.]+ USD", out)


@pytest.mark.parametrize("args, expected", [
    (["indicators", "--power", "75 kW", "--flow", "100"], "error: --flow: free-air flow '100' has no unit"),
    (["size", "general", "--demand", "150", "--dp", "1 bar"], "error: --demand: free-air volume '150' has no unit"),
    (["size", "general", "--demand", "150 scf", "--dp", "1 bar", "--units", "foo"],
     "error: --units: 'foo' is not one of si, imperial"),
    (["size", "general", "--demand", "150 scf"], "missing --volume, --dp"),
])
def test_calc_messages_name_units_and_options(capsys, args, expected):
    assert expected in _error(capsys, *args)


def test_brake_unknown_circuit_key_names_the_circuit(capsys):
    line = _error(capsys, "brake", "--circuit", "name=p, reservoir=30 L, chambers=2 x 1.2 L, foo=3",
                  "--cut-out", "8 bar(g)", "--fad", "350 L/min ANR")
    assert line.startswith("error: --circuits[0]: unknown key(s) foo")


def test_application_case_quantities_need_their_unit(tmp_path, capsys):
    # a bare 6 was read as 6 cycles per second (60 times the case's 6/min)
    f = _mutate(tmp_path, "recovery-retract.toml", 'rate = "6/min"', "rate = 6")
    assert "has no unit" in _error(capsys, "recovery", "--case", f)


def test_vehicle_speed_and_cycle_together_is_a_case_key_error(tmp_path, capsys):
    f = _mutate(tmp_path, "vehicle-airpod.toml", "repeat = true", 'repeat = true\nspeed = "10 km/h"')
    code = main(["vehicle", f])
    err = capsys.readouterr().err.strip()
    assert code == 2 and err.startswith(f"error: {f}: profile: give either speed")


def test_system_without_series_output_samples_coarsely(capsys):
    # figures do not depend on the sampling; without --csv/--plot the CLI keeps at most ~2000 samples
    d = _json(capsys, "system", str(EX / "system-plant.toml"), "--duration", "2 d", "--volumes", "2 m3", "--no-progress")
    assert d["output_step_s"] == pytest.approx(2 * 86400 / 2000)
    d10 = _json(capsys, "system", str(EX / "system-plant.toml"), "--duration", "2 d", "--volumes", "2 m3",
                "--no-progress", "--output-step", "10 s")
    assert d10["energy_kWh"] == d["energy_kWh"] and d10["p_min_Pa"] == d["p_min_Pa"]


@pytest.mark.parametrize("args, option", [
    (["indicators", "--power", "75 kW", "--flow", "12 Nm3/min", "--rate", "0.15 EUR/kWh"], "--hours"),
    (["cylinder", "--bore", "50 mm", "--rod", "20 mm", "--stroke", "200 mm", "--p-extend", "6 bar(g)",
      "--single-acting", "--p-retract", "3 bar(g)"], "--p-retract"),
])
def test_calc_options_that_would_be_ignored_are_refused(capsys, args, option):
    assert _error(capsys, *args).startswith(f"error: {option}: ")


def test_fit_polytropic_with_t_column_refuses_unused_options(capsys):
    line = _error(capsys, "fit", "polytropic", str(LOGS / "polytropic.csv"), "--T0", "0 K")
    assert line.startswith("error: --T0:")


@pytest.mark.parametrize("value, text", [("1 bar(g)", "absolute by definition"), ("5 bar(a)", "outside 50–120 kPa")])
def test_vehicle_site_pressure_gauge_or_absurd_is_refused(tmp_path, capsys, value, text):
    f = _mutate(tmp_path, "vehicle-airpod.toml", "[site]\n", f'[site]\natmospheric_pressure = "{value}"\n')
    code = main(["vehicle", f])
    err = capsys.readouterr().err.strip()
    assert code == 2 and ": site.atmospheric_pressure: " in err and text in err


def test_vehicle_site_pressure_in_psia_is_read(tmp_path, capsys):
    f = _mutate(tmp_path, "vehicle-airpod.toml", "[site]\n", '[site]\natmospheric_pressure = "14.696 psia"\n')
    d = _json(capsys, "vehicle", f)
    assert d["parameters"]["p_atm_Pa"] == pytest.approx(101325.0, rel=1e-4)


def test_energy_density_reports_a_custom_material_density(capsys):
    d = _json(capsys, "energy", "density", "--pressure", "300 bar(g)", "--material-density", "1600 kg/m3")
    assert d["material"] == "custom" and "density: user input" in d["material_source"]


def test_local_poly_batched_equals_the_per_point_fit():
    # the batched normal equations (a 60 000-sample log fitted 2.6x faster) against lstsq per point
    import numpy as np

    from airtank.measure.signal import local_poly

    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.5, 1.5, 400)) * 0.01
    t[200:] += 1.0  # a gap: windows of different sizes
    y = 6e5 * np.exp(-t / 2) + rng.normal(0, 300, t.size)
    f = local_poly(t, y, window=0.2, order=2)
    h = 0.1
    for i in (0, 57, 199, 200, 399):
        sel = np.abs(t - t[i]) <= h
        x = (t[sel] - t[i]) / h
        X = np.vander(x, 3, increasing=True)
        c = np.linalg.lstsq(X, y[sel], rcond=None)[0]
        r = y[sel] - X @ c
        cov = (r @ r) / (sel.sum() - 3) * np.linalg.inv(X.T @ X)
        assert f.y[i] == pytest.approx(c[0], rel=1e-12)  # rtol: normal equations on x in [-1, 1]
        assert f.dy[i] == pytest.approx(c[1] / h, rel=1e-9)
        assert f.se_dy[i] == pytest.approx(np.sqrt(cov[1, 1]) / h, rel=1e-9)


# ------------------------------------------- found here, fixed in units.py ---
def test_units_mass_flow_without_unit_message():
    from airtank.errors import InputError
    from airtank.units import mass_flow

    with pytest.raises(InputError) as ei:
        mass_flow("100", "flow")
    assert "'100  ANR'" not in ei.value.message and "'100 N'" not in ei.value.message
