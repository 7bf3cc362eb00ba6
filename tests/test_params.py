"""The shared parameter table (airtank.params): every entry, its range at both ends, and
the same input accepted or refused with the same message through the API, the CLI
(flow, an engine run, a calculator) and a case file (``airtank check``)."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest

import airtank
from airtank import params
from airtank.cli.main import build_app, main
from airtank.errors import InputError
from airtank.sim import thermal

ROOT = Path(__file__).resolve().parents[1]
REQUIRED = ("p_atm", "T0", "ambient", "T_supply", "n", "h_out", "gas", "fluid", "t_max", "rtol", "points")


# ------------------------------------------------------------------- the table -----
def test_the_table_has_the_shared_parameters_and_each_entry_is_complete():
    assert set(REQUIRED) <= set(params.names())
    for name, p in params.TABLE.items():
        assert p.name == name
        assert p.flag == "--" + name.replace("_", "-")
        assert p.help.endswith(".") and "\n" not in p.help and len(p.help) < 160, name
        assert p.example and p.what and p.kind
        assert (p.range is None) == (p.kind == "choice"), name
        assert p.describe().startswith(p.help)


@pytest.mark.parametrize("name", list(params.TABLE))
def test_every_entry_parses_its_own_example(name):
    p = params.get(name)
    v = params.parse(name, p.example, p_atm=1e5)
    if p.kind == "choice":
        assert v in p.choices.values()
    else:
        assert isinstance(v, int | float) and math.isfinite(v) and p.range is not None and p.range.contains(v)
    if isinstance(p.default, int | float):          # the default is inside the range too
        assert p.range is not None and p.range.contains(float(p.default))


def test_values_of_the_examples():
    assert params.parse("p_atm", "101.325 kPa") == 101325.0
    assert params.parse("T0", "20 degC") == pytest.approx(293.15, abs=1e-12)
    assert params.parse("h_out", "5 W/(m^2*K)") == params.parse("h_out", "5") == params.parse("h_out", 5) == 5.0
    assert params.parse("t_max", "10 min") == 600.0
    assert params.parse("points", "400") == 400 and isinstance(params.parse("points", 400.0), int)
    assert params.parse("p0", "7 bar(g)", p_atm=95e3) == 795e3


def test_none_gives_the_default_and_notes_it():
    notes: list[str] = []
    assert params.parse("p_atm", None, assumptions=notes) == 101325.0
    assert params.parse("gas", None, assumptions=notes) == "auto"
    assert params.parse("fluid", None, assumptions=notes) == "air"
    assert params.parse("h_out", None) == 5.0 and params.parse("rtol", None) == 1e-10
    assert params.parse("points", None) == 250
    assert notes == ["p_atm not given: 101.325 kPa (the standard atmosphere)", "gas not given: auto",
                     "fluid not given: air"]
    for derived in ("T0", "ambient", "T_supply", "n", "t_max", "until"):
        assert params.parse(derived, None, assumptions=notes) is None
    assert len(notes) == 3


def test_the_api_defaults_are_the_table_defaults():
    import inspect

    from airtank.sim import api

    for fn in (api.discharge, api.charge, api.charge_discharge, api.tank_to_tank):
        sig = inspect.signature(fn)
        for name in ("gas", "fluid", "h_out", "rtol", "points"):
            assert sig.parameters[name].default == params.get(name).default, (fn.__name__, name)


# -------------------------------------------------------------- ranges at their ends -----
def _ends(p: params.Param) -> list[tuple[float, bool]]:
    """(SI value, accepted?) at and just beyond each finite end of the range."""
    r = p.range
    assert r is not None
    out = []
    for end, is_open, outward in ((r.lo, r.lo_open, -1.0), (r.hi, r.hi_open, 1.0)):
        if end is None:
            continue
        step = max(abs(end) * 1e-9, 1e-300) if p.kind != "integer" else 1.0
        out += [(end, not is_open), (end + outward * step, False)]
        if is_open:
            out.append((end - outward * step, True))
    return out


_RANGED = [n for n, p in params.TABLE.items() if p.range is not None]


@pytest.mark.parametrize("name", _RANGED)
def test_ranges_at_their_ends(name):
    p = params.get(name)
    for x, ok in _ends(p):
        v = int(x) if p.kind == "integer" else x
        if ok:
            assert params.parse(name, v) == pytest.approx(x, rel=1e-15)
        else:
            with pytest.raises(InputError) as ei:
                params.parse(name, v)
            assert ei.value.param == name


def test_range_texts():
    assert str(params.get("n").range) == "[1, 2]"
    assert str(params.get("p_atm").range) == "[50000, 120000]"
    assert params.get("p_atm").range.interval(1e3) == "[50, 120]"
    assert str(params.get("t_max").range) == "(0, ∞)"
    assert params.get("t_max").range.words("s") == "must be positive"
    assert params.Range(0.0, 1.0, lo_open=True).words() == "is outside (0, 1]"
    assert params.Range(None, 3.0, hi_open=True).words("K") == "must be below 3 K"


def test_text_at_the_ends_of_p_atm_and_n():
    assert params.parse("p_atm", "50 kPa") == 50e3 and params.parse("p_atm", "120 kPa(a)") == 120e3
    for bad in ("49.99 kPa", "120.01 kPa", "0.49 bar(a)"):
        with pytest.raises(InputError, match=r"outside 50–120 kPa \(sea level to about 5500 m\): give the site's"):
            params.parse("p_atm", bad)
    assert params.parse("n", "1") == 1.0 and params.parse("n", 2) == 2.0
    with pytest.raises(InputError, match=r"^polytropic index n = 0.5 is outside 1–2 \(1 isothermal"):
        params.parse("n", 0.5)         # the single-run engine used to allow [0.5, 2]


# ------------------------------------------------------------------------ the rules -----
@pytest.mark.parametrize("text, pa", [
    ("101.325 kPa", 101325.0), ("1.01325 bar(a)", 101325.0), ("14.7 psia", 14.7 * 6894.757293168),
    ("1 atm", 101325.0), ("1013.25 hPa", 101325.0), ("1 bar", 1e5), ("0.1 MPa(a)", 1e5), (95000, 95000.0),
    ("  101.325 kPa ", 101325.0),
])
def test_p_atm_takes_an_absolute_marker_or_a_bare_pressure_unit(text, pa):
    assert params.parse("p_atm", text) == pytest.approx(pa, rel=1e-15)


@pytest.mark.parametrize("text, match", [
    ("1 bar(g)", "is absolute by definition"), ("-1 bar(g)", "is absolute by definition"),
    ("14.7 psig", "is absolute by definition"), ("0 kPa(g)", "is absolute by definition"),
    ("101325", "has no unit"), ("5 bar(a)", "outside 50–120 kPa"), ("1 kg", "wrong dimension"),
    ("nan kPa", "cannot read"), (True, "with its unit"),
])
def test_p_atm_refusals(text, match):
    with pytest.raises(InputError, match=match) as ei:
        params.parse("p_atm", text)
    assert ei.value.param == "p_atm"


def test_errors_carry_the_name_or_the_given_key():
    with pytest.raises(InputError) as ei:
        params.parse("p_atm", "1 bar(g)", param="site.atmospheric_pressure")
    assert ei.value.param == "site.atmospheric_pressure"
    with pytest.raises(InputError) as ei:
        params.parse("T_supply", "20")
    assert ei.value.param == "T_supply"


@pytest.mark.parametrize("name, value, match", [
    ("gas", "vdw", "unknown gas model 'vdw': use auto, ideal or real"),
    ("fluid", "helium", "unknown fluid 'helium': use air or nitrogen"),
    ("fluid", 3, "unknown fluid 3"),
    ("n", "x", "polytropic index n must be a number"),
    ("n", float("inf"), "finite"),
    ("n", True, "must be a number"),
    ("points", 2.5, "whole number"),
    ("h_out", "nan", "finite"),
    ("h_out", "1e12", r"outside 0–100000 W/\(m2 K\)"),
    ("T0", "20 K", r"initial gas temperature '20 K' is outside 70–1500 K \(the gas models' range\)"),
    ("ambient", "1600 K", "outside 70–1500 K"),
    ("t_max", "5", "has no unit"),
    ("t_max", "0 s", "must be positive"),
    ("p0", "7 bar", "does not say gauge or absolute"),
])
def test_refusals_name_quantity_value_and_limit(name, value, match):
    with pytest.raises(InputError, match=match) as ei:
        params.parse(name, value)
    assert ei.value.param == name


def test_choices_any_case_and_the_spellings_of_the_gas_backends():
    from airtank.gas.base import FLUIDS, check_fluid

    assert params.parse("gas", " IDEAL ") == "ideal" and params.parse("fluid", "N2") == "nitrogen"
    assert set(params.FLUIDS.values()) == set(FLUIDS)
    for spelling, canonical in params.FLUIDS.items():
        assert check_fluid(spelling) == canonical == params.parse("fluid", spelling.upper())


def test_temperature_range_is_the_gas_models_range():
    from airtank.gas import base

    assert (params.T_GAS_MIN, params.T_GAS_MAX) == (base.T_MIN, base.T_MAX)
    for name in ("T0", "ambient", "T_supply"):
        assert params.get(name).range == params.Range(base.T_MIN, base.T_MAX)


def test_params_imports_nothing_heavy():
    code = ("import sys, airtank.params; heavy = [m for m in ('numpy', 'scipy', 'pint', 'pydantic', 'typer', "
            "'CoolProp', 'airtank.gas', 'airtank.sim') if m in sys.modules]; print(heavy)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


# ------------------------------------------------- the same input, every interface -----
C = "d=3 mm, cd=0.8"


def _err(capsys, *argv: str) -> tuple[int, str]:
    code = main(list(argv))
    return code, capsys.readouterr().err.strip()


def _via_api(value):
    airtank.discharge("7 bar(g)", None, None, C, "10 L", thermal="isothermal", gas="ideal", p_atm=value,
                      t_max="1 s")


def _via_flow(capsys, value):
    return _err(capsys, "flow", "-c", C, "--p1", "6 bar(g)", "--p2", "0 bar(g)", "--p-atm", value, "--json")


def _via_discharge(capsys, value):
    return _err(capsys, "discharge", "--p0", "7 bar(g)", "--outlet", C, "--volume", "10 L", "--thermal",
                "isothermal", "--gas", "ideal", "--t-max", "1 s", "--p-atm", value, "--json")


def _via_calc(capsys, value):
    return _err(capsys, "size", "general", "--demand", "150 scf", "--dp", "1 bar", "--p-atm", value, "--json")


def _via_case(capsys, tmp_path, value):
    f = tmp_path / "case.toml"
    f.write_text((ROOT / "examples" / "case-discharge.toml").read_text()
                 + f'\n[site]\natmospheric_pressure = "{value}"\n')
    return _err(capsys, "check", str(f))


BAD = ["1 bar(g)", "-1 bar(g)", "14.7 psig", "5 bar(a)", "40 kPa", "101325"]
GOOD = ["101.325 kPa", "1.01325 bar(a)", "14.7 psia"]


def _message(value: str) -> str:
    with pytest.raises(InputError) as ei:
        params.parse("p_atm", value)
    return ei.value.message


@pytest.mark.parametrize("value", BAD)
def test_bad_p_atm_refused_alike_by_flow_and_the_engine_commands(capsys, value):
    msg = _message(value)
    for via in (_via_flow, _via_discharge):
        code, err = via(capsys, value)
        assert (code, err) == (2, f"error: --p-atm: {msg}")


@pytest.mark.parametrize("value", BAD)
def test_bad_p_atm_refused_alike_by_a_case_file(capsys, tmp_path, value):
    code, err = _via_case(capsys, tmp_path, value)
    assert code == 2 and err.endswith(f": site.atmospheric_pressure: {_message(value)}"), err


@pytest.mark.parametrize("value", BAD)
def test_bad_p_atm_refused_alike_by_a_calculator(capsys, value):
    assert _via_calc(capsys, value) == (2, f"error: --p-atm: {_message(value)}")


@pytest.mark.parametrize("value", BAD)
def test_bad_p_atm_refused_alike_by_the_api(value):
    with pytest.raises(InputError) as ei:
        _via_api(value)
    assert (ei.value.param, ei.value.message) == ("p_atm", _message(value))


@pytest.mark.parametrize("value", GOOD)
def test_good_p_atm_accepted_by_flow_the_engine_commands_and_a_calculator(capsys, value):
    import json

    pa = params.parse("p_atm", value)
    for via in (_via_flow, _via_discharge, _via_calc):
        code, err = via(capsys, value)
        assert code == 0 and not err, (via.__name__, err)
    assert main(["flow", "-c", C, "--p1", "2 bar(a)", "--p2", "0 bar(g)", "--p-atm", value, "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["r"] == pytest.approx(pa / 2e5, rel=1e-12)


@pytest.mark.parametrize("value", GOOD)
def test_good_p_atm_accepted_by_the_api(value):
    _via_api(value)


@pytest.mark.parametrize("value", GOOD)
def test_good_p_atm_accepted_by_a_case_file(capsys, tmp_path, value):
    code, err = _via_case(capsys, tmp_path, value)
    assert code == 0, err


def test_engine_p_atm_converts_the_gauge_pressures(capsys):
    import json

    assert main(["discharge", "--p0", "7 bar(g)", "--outlet", C, "--volume", "10 L", "--thermal", "isothermal",
                 "--gas", "ideal", "--t-max", "1 ms", "--p-atm", "95 kPa", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["inputs"]["p0_Pa"] == 795e3 and d["inputs"]["back_Pa"] == 95e3


@pytest.mark.parametrize("option, value, name", [
    ("--n", "0.5", "n"), ("--T0", "20 K", "T0"), ("--ambient", "2000 K", "ambient"), ("--h-out", "1e12", "h_out"),
    ("--h-out", "nan", "h_out"), ("--gas", "vdw", "gas"), ("--fluid", "helium", "fluid"), ("--t-max", "5", "t_max"),
    ("--rtol", "0.1", "rtol"), ("--points", "1", "points"),
])
def test_engine_options_refuse_with_the_table_message(capsys, option, value, name):
    code, err = _err(capsys, "discharge", "--p0", "7 bar(g)", "--outlet", C, "--volume", "10 L", "--thermal",
                     "polytropic" if name == "n" else "heat-transfer", option, value)
    assert code == 2
    with pytest.raises(InputError) as ei:
        params.parse(name, value)
    assert err == f"error: {option}: {ei.value.message}"


# --------------------------------------------------------------------- CLI help -----
_ENGINE_COMMANDS = ("discharge", "charge", "both", "transfer", "flow")


def _options(command: str) -> dict[str, str]:
    import typer

    cmd = typer.main.get_command(build_app())
    for word in command.split():  # "size general": the group, then its command
        cmd = cmd.commands[word]  # type: ignore[attr-defined]
    return {o: (p.help or "") for p in cmd.params for o in getattr(p, "opts", [])}


@pytest.mark.parametrize("command", _ENGINE_COMMANDS)
def test_cli_help_of_each_shared_option_is_the_table_help(command):
    opts = _options(command)
    shared = [p for p in params.TABLE.values() if p.flag in opts and p.kind not in ("pressure",)]
    assert len(shared) >= 3
    for p in shared:
        assert opts[p.flag] == p.help, (command, p.flag)
    assert "--p-atm" in opts
    if command != "flow":
        assert {"--n", "--T0", "--ambient", "--gas", "--fluid", "--h-out", "--rtol", "--points"} <= set(opts)
        assert opts["--thermal"] == f"Thermal model: {thermal.describe('engine')}."


def test_calculators_help_of_p_atm_is_the_table_help():
    assert _options("size general")["--p-atm"] == params.get("p_atm").help


def _via_fit(capsys, value):
    return _err(capsys, "fit", "jis", str(ROOT / "examples" / "logs" / "jis.csv"), "--volume", "10 L",
                "--p-atm", value, "--json")


@pytest.mark.parametrize("value", BAD)
def test_bad_p_atm_refused_alike_by_the_fits(capsys, value):
    assert _via_fit(capsys, value) == (2, f"error: --p-atm: {_message(value)}")


@pytest.mark.parametrize("value", GOOD)
def test_good_p_atm_accepted_by_the_fits(capsys, value):
    code, err = _via_fit(capsys, value)
    assert code == 0, err


@pytest.mark.parametrize("command", ["size general", "leak decay", "fit jis", "fit flow", "fit leak", "brake",
                                     "recovery", "caes"])
def test_help_of_p_atm_is_the_table_help_everywhere(command):
    assert _options(command)["--p-atm"] == params.get("p_atm").help


def _vehicle_case(section: str, key: str, value):
    import copy
    import tomllib

    d = copy.deepcopy(tomllib.loads((ROOT / "examples" / "vehicle-airpod.toml").read_text()))
    d.setdefault(section, {})[key] = value
    return d


@pytest.mark.parametrize("section, key, value, name", [
    ("site", "atmospheric_pressure", "1 bar(g)", "p_atm"), ("site", "ambient_temperature", "2000 K", "ambient"),
    ("tank", "temperature", "20 K", "T0"), ("tank", "outer_heat_transfer", "1e6 W/(m^2*K)", "h_out"),
    ("tank", "gas", "vdw", "gas"), ("simulation", "t_max", "-1 s", "t_max"), ("simulation", "points", 1, "points"),
])
def test_vehicle_case_refuses_with_the_table_message(section, key, value, name):
    from airtank.vehicle.case import parse_case

    with pytest.raises(InputError) as want:
        params.parse(name, value)
    with pytest.raises(InputError) as ei:
        parse_case(_vehicle_case(section, key, value))
    assert ei.value.param == f"{section}.{key}"
    assert ei.value.message == f"{section}.{key}: {want.value.message}"


def test_vehicle_case_reads_the_shared_parameters_by_the_table():
    from airtank.vehicle.case import parse_case

    c = parse_case(_vehicle_case("site", "atmospheric_pressure", "101.325 kPa"))
    assert c.p_atm == 101325.0
    c = parse_case(_vehicle_case("tank", "gas", "IDEAL"))
    assert c.tank.gas == "ideal"


@pytest.mark.parametrize("option, value, name", [("--ambient", "2000 K", "ambient"), ("--ambient", "20", "ambient")])
def test_apps_options_refuse_with_the_table_message(capsys, option, value, name):
    with pytest.raises(InputError) as want:
        params.parse(name, value)
    code, err = _err(capsys, "brake", "--case", str(ROOT / "examples" / "brake-truck.toml"), option, value)
    assert (code, err) == (2, f"error: {option}: {want.value.message}")


# ------------------------------------------------------------ case schema and apps -----
def _case(**model):
    return {"kind": "discharge", "tank": {"volume": "50 L", "p0": "7 bar(g)"}, "discharge": {"outlet": C},
            "model": model}


def test_case_schema_reads_the_table_and_the_registry():
    from airtank.cases import parse_case
    from airtank.cases.schema import ModelIn, SiteIn

    m = ModelIn.model_validate({"gas": "IDEAL", "fluid": "n2", "thermal": "ht"})
    assert (m.gas, m.fluid, m.thermal) == ("ideal", "nitrogen", "heat-transfer")
    assert ModelIn.model_fields["n"].description == params.get("n").help
    assert SiteIn.model_fields["atmospheric_pressure"].description == params.get("p_atm").help
    enum = ModelIn.model_json_schema()["properties"]["thermal"]["anyOf"][0].get("enum") or \
        ModelIn.model_json_schema()["properties"]["thermal"].get("enum")
    assert tuple(enum) == thermal.names("engine")
    for bad, name, value in ((dict(n=0.5, thermal="polytropic"), "n", 0.5), (dict(points=1), "points", 1),
                             (dict(gas="vdw"), "gas", "vdw"), (dict(fluid="helium"), "fluid", "helium")):
        with pytest.raises(InputError) as ei:
            parse_case(_case(**bad))
        with pytest.raises(InputError) as ref:
            params.parse(name, value)
        assert ei.value.param == f"model.{name}" and ei.value.message.endswith(ref.value.message)
    with pytest.raises(InputError, match="'warm' is not allowed: 'isothermal', 'adiabatic', 'polytropic', "
                                         "'polytropic-review' or 'heat-transfer'"):
        parse_case(_case(thermal="warm"))


def test_apps_thermal_and_p_atm_follow_the_registry_and_the_table():
    from airtank.apps import _common

    assert _common.thermal_model(None) == thermal.DEFAULTS["apps"]
    assert _common.thermal_model("HT") == "heat-transfer"
    with pytest.raises(InputError, match="unknown thermal model 'polytropic'"):
        _common.thermal_model("polytropic")           # not offered to the applications' receivers
    assert _common.p_atm_of(None) == 101325.0 and _common.p_atm_of("14.7 psia") == params.parse("p_atm", "14.7 psia")
    for bad in BAD:
        with pytest.raises(InputError) as ei:
            _common.p_atm_of(bad)
        assert (ei.value.param, ei.value.message) == ("p_atm", _message(bad))


def test_sweep_and_vehicle_p_atm_follow_the_table():
    from airtank.sweep.spec import Sweep, to_si
    from airtank.vehicle.case import parse_case as vehicle_case

    assert Sweep("discharge", {"p_atm": "101.325 kPa"}).p_atm == 101325.0
    assert to_si("p_atm", 95000) == 95000.0
    with pytest.raises(InputError) as ei:
        Sweep("discharge", {"p_atm": "1 bar(g)"}).p_atm  # noqa: B018
    assert ei.value.message == _message("1 bar(g)")
    import tomllib

    data = tomllib.loads((ROOT / "examples" / "vehicle-airpod.toml").read_text())
    data.setdefault("site", {})["atmospheric_pressure"] = "1 bar(g)"
    with pytest.raises(InputError) as ei:
        vehicle_case(data)
    assert ei.value.param == "site.atmospheric_pressure"
    assert ei.value.message == f"site.atmospheric_pressure: {_message('1 bar(g)')}"
    data["site"]["atmospheric_pressure"] = "101.325 kPa"
    assert vehicle_case(data) is not None


def test_web_form_takes_the_thermal_choices_and_the_rules_from_the_registry_and_the_table():
    import io
    import re

    from fastapi.testclient import TestClient

    from airtank.web.app import create_app

    c = TestClient(create_app())
    page = c.get("/").text
    sel = page[page.index('<select id="f-thermal"'):]
    sel = sel[:sel.index("</select>")]
    assert tuple(re.findall(r'value="([^"]+)"', sel)) == (
        thermal.DEFAULTS["engine"], *[n for n in thermal.names("engine") if n != thermal.DEFAULTS["engine"]])
    fit = c.get("/fit").text
    sel = fit[fit.index('<select id="f-thermal"'):]
    assert re.findall(r'value="([^"]+)"', sel[:sel.index("</select>")])[0] == thermal.DEFAULTS["fit"]
    case = {"kind": "discharge", "tank": {"volume": "50 L", "p0": "7 bar(g)"}, "discharge": {"outlet": C}}
    for patch, key, name, value in ((("site", {"atmospheric_pressure": "1 bar(g)"}), "site.atmospheric_pressure",
                                     "p_atm", "1 bar(g)"),
                                    (("model", {"n": 0.5, "thermal": "polytropic"}), "model.n", "n", 0.5)):
        r = c.post("/api/validate", json={**case, patch[0]: patch[1]})
        d = r.json()["detail"][0]
        with pytest.raises(InputError) as ref:
            params.parse(name, value)
        assert r.status_code == 422 and d["param"] == key and d["msg"] == f"{key}: {ref.value.message}"
    log = io.BytesIO(b"t [s],p [bar(a)]\n0,5\n1,4\n2,3\n")
    r = c.post("/api/fit/flow", files={"log": ("l.csv", log)}, data={"volume": "10 L", "thermal": "polytropic",
                                                                      "n": "2.5"})
    with pytest.raises(InputError) as ref:
        params.parse("n", 2.5)
    assert r.status_code == 422 and r.json()["detail"][0] == {"loc": ["body", "n"], "param": "n",
                                                               "msg": ref.value.message, "type": "input_error"}
