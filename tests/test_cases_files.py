"""Case files: schema errors name the key and the line; engine cases run the engine's
workflows unchanged; sequences chain the state; ``airtank check`` / ``airtank run``."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from airtank import charge, discharge
from airtank.cases import KINDS, available_kinds, load_case, parse_case, run_case
from airtank.cli.main import main
from airtank.errors import InputError

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"

BASE = """kind = "discharge"
title = "t"

[model]
gas = "ideal"
thermal = "isothermal"

[tank]
volume = "50 L"
p0 = "10 bar(a)"

[discharge]
outlet = "C=1 dm3/(s*bar), b=0.5"
back = "1 bar(a)"
until = "2 bar(a)"
"""


def write(tmp_path: Path, text: str, name: str = "case.toml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


# ------------------------------------------------------------------ errors -----
@pytest.mark.parametrize(("old", "new", "param", "line", "match"), [
    ('p0 = "10 bar(a)"', 'p0 = "7 bar"', "tank.p0", 10, r"does not say gauge or absolute: write '7 bar\(g\)'"),
    ('volume = "50 L"', 'volume = 50', "tank.volume", 9, r"string with its unit, e.g. \"50 L\""),
    ('volume = "50 L"', 'volume = "50"', "tank.volume", 9, r"has no unit"),
    ('volume = "50 L"', 'volum = "50 L"', "tank.volum", 9, r"unknown key"),
    ('back = "1 bar(a)"', 'back = "1 bar(a)"\ninlet = "d=2 mm, cd=0.8"', "discharge.inlet", 15,
     r"a discharge step does not use 'inlet'"),
    ('outlet = "C=1 dm3/(s*bar), b=0.5"', 'outlet = "d=3 mm"', "discharge.outlet", 13, r"discharge coefficient"),
    ('outlet = "C=1 dm3/(s*bar), b=0.5"\n', '', "discharge.outlet", 12, r"needs outlet"),
    ('thermal = "isothermal"', 'thermal = "polytropic"', "model.n", 4, r"needs the polytropic index"),
    ('thermal = "isothermal"', 'thermal = "isotherm"', "model.thermal", 6, r"not allowed"),
    ('kind = "discharge"', 'kind = "dischrge"', "kind", 1, r"unknown kind 'dischrge'"),
    ('until = "2 bar(a)"', 'until = "0.5 bar(a)"', "discharge.until", 15, r"is not between the back pressure"),
])
def test_errors_name_key_and_line(tmp_path, old, new, param, line, match):
    assert old in BASE
    p = write(tmp_path, BASE.replace(old, new))
    with pytest.raises(InputError, match=match) as ei:
        case = load_case(p)
        run_case(case)   # relational errors (until outside the range) come from the engine
    assert ei.value.param == param
    assert ei.value.message.startswith(f"{p}:{line}: "), ei.value.message


def test_toml_syntax_error_names_the_line(tmp_path):
    p = write(tmp_path, BASE.replace('volume = "50 L"', "volume = 50 L"))
    with pytest.raises(InputError, match=r"not valid TOML: .*line 9"):
        load_case(p)


def test_missing_file_and_kind(tmp_path):
    with pytest.raises(InputError, match="not found"):
        load_case(tmp_path / "nope.toml")
    with pytest.raises(InputError, match="say what the case runs") as ei:
        parse_case({"tank": {"volume": "1 L"}})
    assert ei.value.param == "kind"


def test_kind_of_an_area_that_is_not_installed_is_a_clear_error():
    # every non-engine kind either runs or says which package it needs
    for kind, pkg in KINDS.items():
        if kind in available_kinds():
            continue
        with pytest.raises(InputError, match=rf"{pkg}") as ei:
            parse_case({"kind": kind})
        assert ei.value.param == "kind"
        assert "discharge" in ei.value.message   # lists what is available


def test_wrong_scenario_table_and_sequence_rules():
    base = {"kind": "discharge", "tank": {"volume": "50 L", "p0": "7 bar(g)"}}
    with pytest.raises(InputError, match=r"parameters go in \[discharge\]") as ei:
        parse_case({**base, "charge": {"supply": "8 bar(g)", "inlet": "d=3 mm, cd=0.8"}})
    assert ei.value.param == "charge"
    with pytest.raises(InputError, match=r"needs a \[discharge\] table"):
        parse_case(base)
    with pytest.raises(InputError, match=r"need kind = \"sequence\""):
        parse_case({**base, "step": [{"scenario": "discharge", "outlet": "d=3 mm, cd=0.8"}]})
    with pytest.raises(InputError, match="at least one") as ei:
        parse_case({**base, "kind": "sequence", "step": []})
    assert ei.value.param == "step"
    with pytest.raises(InputError, match="volume") as ei:
        parse_case({"kind": "discharge", "tank": {"p0": "7 bar(g)"}, "discharge": {"outlet": "d=3 mm, cd=0.8"}})
    assert ei.value.param == "tank.volume"
    with pytest.raises(InputError, match="receiving tank") as ei:
        parse_case({"kind": "transfer", "tank": {"volume": "5 L", "p0": "7 bar(g)"},
                    "transfer": {"component": "d=3 mm, cd=0.8"}})
    assert ei.value.param == "tank2"


def test_step_errors_name_the_step(tmp_path):
    text = (EXAMPLES / "demo.toml").read_text().replace('outlet = "d=3 mm, cd=0.8"', 'outlet = "d=3 mm, cd=8"')
    p = write(tmp_path, text)
    with pytest.raises(InputError) as ei:
        load_case(p)
    assert ei.value.param == "step[1].outlet"
    line = text.splitlines().index('outlet = "d=3 mm, cd=8"            # sharp-edged orifice') + 1
    assert ei.value.message.startswith(f"{p}:{line}: ")


def test_atmospheric_pressure_must_be_absolute_and_plausible():
    case = {"kind": "discharge", "tank": {"volume": "50 L", "p0": "7 bar(g)"},
            "discharge": {"outlet": "d=3 mm, cd=0.8"}}
    with pytest.raises(InputError, match="atmospheric") as ei:
        parse_case({**case, "site": {"atmospheric_pressure": "3 bar(a)"}})
    assert ei.value.param == "site.atmospheric_pressure"
    # the shared rule (airtank.params): absolute by definition, so a bare unit is absolute
    # and a gauge value is refused
    with pytest.raises(InputError, match="absolute by definition") as ei:
        parse_case({**case, "site": {"atmospheric_pressure": "1 bar(g)"}})
    assert ei.value.param == "site.atmospheric_pressure"
    assert parse_case({**case, "site": {"atmospheric_pressure": "1 bar"}}).plan.steps[0].kwargs["p_atm"] == 1e5


# ------------------------------------------------------------------- values -----
def test_discharge_case_equals_the_engine_and_the_closed_form():
    from airtank.sim.closed import discharge_time

    res = run_case(EXAMPLES / "case-discharge.toml")
    st = res.result.steps[0].result
    direct = discharge(p0="10 bar(a)", until="2 bar(a)", back="1 bar(a)", outlet="C=1 dm3/(s*bar), b=0.5",
                       volume="50 L", thermal="isothermal", gas="ideal", T0="20 degC")
    assert st.time_s == direct.time_s           # same workflow, same arguments: identical
    # isothermal closed form (review eq. for the choked+subsonic discharge), rtol of the solver
    t_cf = discharge_time(10e5, 2e5, 1e5, 0.05, 1e-8, 0.5, 293.15, 1.0)
    assert st.time_s == pytest.approx(float(t_cf), rel=1e-6)


def test_sequence_chains_pressure_temperature_and_mass():
    res = run_case(EXAMPLES / "demo.toml")
    fill, blow = res.result.steps
    assert fill.scenario == "charge" and blow.scenario == "discharge"
    f = fill.result
    b = blow.result
    # the blow-down starts exactly where the fill ended
    assert b.p[0, 0] == pytest.approx(f.final["p_Pa"], rel=1e-12)
    assert b.T[0, 0] == pytest.approx(f.final["T_K"], rel=1e-12)
    assert b.m[0, 0] == pytest.approx(f.final["m_kg"], rel=1e-9)
    assert blow.t_offset == pytest.approx(f.time_s)
    # the ambient stays the site's 20 degC (not the warm gas of the fill)
    assert b.inputs["ambient_K"] == pytest.approx(293.15)
    # targets: 7 bar(g) then 0.5 bar(g) at 1.01325 bar(a)
    assert f.final["p_Pa"] == pytest.approx(801325.0, rel=1e-9)
    assert b.final["p_Pa"] == pytest.approx(151325.0, rel=1e-9)
    # the fill heats the gas, the blow-down cools it below ambient
    assert f.final["T_K"] > 293.15 > b.final["T_K"]
    # the same as calling the engine step by step
    direct = charge(p0="0 bar(g)", until="7 bar(g)", supply="8 bar(g)", T_supply="20 degC",
                    inlet="C=1.2 dm3/(s*bar), b=0.45",
                    vessel="D=0.28 m, L=0.81 m, wall=3 mm, orientation=horizontal, material=steel",
                    thermal="heat-transfer", T0="20 degC", ambient="20 degC", p_atm=101325.0, h_out=5.0)
    assert f.time_s == pytest.approx(direct.time_s, rel=1e-12)
    d = res.to_dict()
    assert d["result"]["total_time_s"] == pytest.approx(f.time_s + b.time_s)
    assert any("previous step" in a for a in d["assumptions"])


def test_restating_p0_in_a_step_restarts_it():
    case = {"kind": "sequence", "model": {"gas": "ideal", "thermal": "isothermal"},
            "tank": {"volume": "10 L", "p0": "5 bar(a)"},
            "step": [{"scenario": "discharge", "outlet": "d=2 mm, cd=0.8", "until": "3 bar(a)"},
                     {"scenario": "discharge", "outlet": "d=2 mm, cd=0.8", "until": "3 bar(a)", "p0": "5 bar(a)"}]}
    res = run_case(parse_case(case))
    a, b = (s.result for s in res.result.steps)
    assert b.time_s == pytest.approx(a.time_s, rel=1e-9)   # identical runs
    assert not parse_case(case).plan.steps[1].chained


MINE = sorted([EXAMPLES / "demo.toml", *EXAMPLES.glob("case-*.toml")])
OTHERS = sorted(set(EXAMPLES.glob("*.toml")) - set(MINE))
#: one small example of each other area, run end to end through the case layer
RUN_ONE = ["system-vsd-csv.toml", "vehicle-htb.toml", "caes-harvesting.toml", "recovery-fig11.toml",
           "brake-truck.toml", "sweep-discharge-mc.toml"]


def _finite(x):
    if isinstance(x, dict):
        return all(_finite(v) for v in x.values())
    if isinstance(x, list):
        return all(_finite(v) for v in x)
    return not (isinstance(x, float) and not math.isfinite(x))


def _kind_available(path):
    from airtank.cases._toml import read_toml

    data, _ = read_toml(path)
    kind = data.get("kind") or next((k for k in KINDS if isinstance(data.get(k), dict)),
                                    "system" if "compressor" in data else None)
    return kind in available_kinds()


@pytest.mark.parametrize("path", MINE + [EXAMPLES / n for n in RUN_ONE if (EXAMPLES / n).exists()],
                         ids=lambda p: p.name)
def test_examples_check_and_run(path, tmp_path, capsys):
    if not _kind_available(path):
        pytest.skip(f"the package for {path.name} is not installed")
    assert main(["check", str(path)]) == 0
    out = capsys.readouterr().out
    assert "valid" in out
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--no-report"]) == 0
    d = json.loads((tmp_path / "out" / "results.json").read_text())
    assert d["kind"] == load_case(path).kind
    assert d["airtank_version"]
    assert _finite(d)


@pytest.mark.parametrize("path", OTHERS, ids=lambda p: p.name)
def test_every_other_example_checks(path, capsys):
    if not _kind_available(path):
        pytest.skip(f"the package for {path.name} is not installed")
    assert main(["check", str(path), "--json"]) == 0, capsys.readouterr().err
    d = json.loads(capsys.readouterr().out)
    assert d["valid"] is True and d["kind"] in KINDS


# ---------------------------------------------------------------------- CLI -----
def test_cli_check_json_lists_steps_and_defaults(capsys):
    assert main(["check", str(EXAMPLES / "demo.toml"), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["valid"] is True and d["kind"] == "sequence"
    assert [s["function"] for s in d["steps"]] == ["airtank.charge", "airtank.discharge"]
    assert d["steps"][1]["arguments"]["p0"] == "(end of the previous step)"
    assert any("gas model: auto" in a for a in d["steps"][0]["defaults"])


def test_cli_check_error_is_one_line_exit_2(tmp_path, capsys):
    p = write(tmp_path, BASE.replace('p0 = "10 bar(a)"', 'p0 = "7 bar"'))
    assert main(["check", str(p)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert err.startswith(f"error: {p}:10: tank.p0 '7 bar' does not say gauge or absolute")


def test_cli_run_writes_report_json_and_csv(tmp_path, capsys):
    out = tmp_path / "demo-out"
    assert main(["run", str(EXAMPLES / "case-transfer.toml"), "--out", str(out)]) == 0
    assert (out / "report.html").stat().st_size > 1_000_000     # plotly.js inlined
    d = json.loads((out / "results.json").read_text())
    st = d["result"]["steps"][0]
    assert st["scenario"] == "transfer" and st["thermal"] == "polytropic"
    header = (out / "series.csv").read_text().splitlines()[0].split(",")
    assert header[:3] == ["step", "t_s", "t_step_s"] and "p_Pa" in header
    text = capsys.readouterr().out
    assert "wrote report" in text


def test_cli_run_out_must_be_a_directory(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["run", str(EXAMPLES / "case-discharge.toml"), "--out", str(f)]) == 2
    assert "not a directory" in capsys.readouterr().err


def test_area_cases_give_the_areas_own_results():
    """The case layer adds nothing to the areas' numbers: same result as calling them."""
    if "caes" in available_kinds():
        from airtank.apps.caes import caes_case

        p = EXAMPLES / "caes-harvesting.toml"
        assert run_case(p).result.to_dict() == caes_case(p).to_dict()
    if "sweep" in available_kinds():
        import tomllib

        from airtank.sweep import build_sweep, evaluate, normalise_case

        p = EXAMPLES / "sweep-discharge-mc.toml"
        got = run_case(p).result
        data = tomllib.loads(p.read_text())
        ref = evaluate(build_sweep(normalise_case(data, "case"), None, None, None, None))
        assert list(got.columns["time_s"]) == list(ref["time_s"])
        d = got.to_dict()
        assert d["n_cases"] == len(ref["time_s"]) and d["statistics"]["time_s"]["max"] == max(ref["time_s"])


def test_sweep_too_big_for_a_report_is_refused():
    if "sweep" not in available_kinds():
        pytest.skip("airtank.sweep is not installed")
    case = {"scenario": "discharge", "p0": "10 bar(a)", "until": "2 bar(a)", "back": "1 bar(a)",
            "outlet": "C=1 dm3/(s*bar), b=0.5", "volume": "50 L", "thermal": "isothermal", "gas": "ideal",
            "sweep": {"vary": ["volume=1..100 L:1000", "p0=5..10 bar(a):1000"]}}
    with pytest.raises(InputError, match="more than a report holds") as ei:
        parse_case(case)
    assert ei.value.param == "sweep"
