"""Issue 16: every input checked like the engine's.

One test per reproduction of the issue (in its order): a bad input exits 2 with one
``error:`` line naming the option, a valid one gives the correct result.
"""

from __future__ import annotations

import json
import math

import pytest

from airtank.cli.main import main
from airtank.errors import InputError

EX = "examples"


def run(capsys, *args: str) -> tuple[int, str, str]:
    rc = main(list(args))
    cap = capsys.readouterr()
    return rc, cap.out, cap.err


def one_error(capsys, *args: str) -> str:
    """Run a command that must fail: exit 2 and exactly one stderr line ``error: ...``."""
    rc, _, err = run(capsys, *args)
    lines = err.strip().splitlines()
    assert rc == 2, err
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    return lines[0]


DIS = ("discharge", "--outlet", "d=3 mm, cd=0.8", "--until", "1 bar(g)", "--gas", "ideal",
       "--thermal", "isothermal")


# --------------------------------------------------------------- misread numbers --
@pytest.mark.parametrize(("opt", "value", "fix"), [
    ("--volume", "1,000 L", "write 1000 L; the decimal mark is '.'"),
    ("--p0", "7,5 bar(g)", "write 7.5 bar(g); the decimal mark is '.'"),
    ("--volume", "1,000,000 L", "write 1000000 L;"),
])
def test_comma_in_number_is_an_error(capsys, opt, value, fix):
    args = {"--volume": "50 L", "--p0": "7 bar(g)"}
    args[opt] = value
    line = one_error(capsys, *DIS, *[x for kv in args.items() for x in kv])
    assert line.startswith(f"error: {opt}: ") and fix in line


def test_comma_in_money_is_an_error():
    from airtank.apps._common import money

    with pytest.raises(InputError, match="decimal mark"):
        money("23,780 USD", "cost")
    with pytest.raises(InputError, match="cannot read the cost"):
        money("1e5e5 USD", "cost")


# ------------------------------------------------------------- the atmosphere (issue 12) --
@pytest.mark.parametrize("p_atm", ["1 bar(g)", "-1 bar(g)"])
def test_gauge_p_atm_refused_everywhere(capsys, p_atm):
    line = one_error(capsys, "flow", "--component", "C=2 dm3/(s*bar), b=0.3", "--p1", "0.4 MPa(g)",
                     "--p2", "0.3 MPa(g)", "--p-atm", p_atm)
    assert "absolute by definition" in line
    line = one_error(capsys, "size", "usable", "--volume", "500 L", "--p-start", "8 bar(g)",
                     "--p-end", "6 bar(g)", "--p-atm", p_atm)
    assert "absolute by definition" in line


def test_bare_kpa_p_atm_accepted(capsys):
    rc, _, err = run(capsys, "flow", "--component", "C=2 dm3/(s*bar), b=0.3", "--p1", "0.4 MPa(g)",
                       "--p2", "0.3 MPa(g)", "--p-atm", "101.325 kPa", "--json")
    assert rc == 0, err
    rc, _out, err = run(capsys, "size", "usable", "--volume", "500 L", "--p-start", "8 bar(g)",
                       "--p-end", "6 bar(g)", "--p-atm", "101.325 kPa")
    assert rc == 0, err


# ------------------------------------------------------------------- lenient specs --
@pytest.mark.parametrize("spec", ["d=3 mm, cd=0.8 || cv=0.5", ";;d=3 mm, cd=0.8;;", "d=3 mm,, cd=0.8",
                                  "d=3 mm, cd=0.8,", "d=3 mm, cd=", "d=3 mm, cd=0.8 |", "; d=3 mm, cd=0.8"])
def test_strict_spec(capsys, spec):
    line = one_error(capsys, *DIS, "--p0", "7 bar(g)", "--volume", "50 L", "--outlet", spec)
    assert line.startswith("error: --outlet: ")


def test_nozzle_default_cd_is_an_assumption(capsys):
    rc, out, err = run(capsys, *DIS, "--p0", "7 bar(g)", "--volume", "50 L", "--outlet", "nozzle, d=3 mm",
                       "--json")
    assert rc == 0, err
    assert any("cd = 0.84 assumed" in a for a in json.loads(out)["assumptions"])
    rc, out, err = run(capsys, *DIS, "--p0", "7 bar(g)", "--volume", "50 L", "--outlet",
                       "nozzle, d=3 mm, cd=0.84", "--json")
    assert not any("cd = 0.84 assumed" in a for a in json.loads(out)["assumptions"])


# --------------------------------------------- model range outside the engine --
@pytest.mark.parametrize(("args", "opt"), [
    (("energy", "stored", "--volume", "50 L", "--pressure", "5000 bar(g)"), "--pressure"),
    (("leak", "orifice", "--diameter", "1 mm", "--pressure", "1e9 bar(g)", "--cd", "0.61"), "--pressure"),
    (("energy", "density", "--pressure", "1e9 bar(g)"), "--pressure"),
    (("energy", "usable", "--volume", "50 L", "--p-start", "1e6 bar(g)", "--p-end", "1 bar(g)"), "--p-start"),
    (("caes", "--case", f"{EX}/caes-harvesting.toml", "--p-max", "1e5 bar(g)"), "--p-max"),
])
def test_gas_model_range_applies_to_calculators_and_apps(capsys, args, opt):
    # the gas backends' range (airtank.gas.base.range_check): 1 Pa to 1000 bar(a)
    line = one_error(capsys, *args)
    assert line.startswith(f"error: {opt}: ") and "gas model's range" in line and "1000 bar(a)" in line


def test_caes_z_from_the_real_gas_eos(capsys):
    # at 900 bar(g), 20 °C CoolProp gives Z = 1.797 for air (the truncated virial form gave
    # 0.666 here and -36 at 1e5 bar); the note must carry the EOS value, to 1e-3
    rc, out, err = run(capsys, "caes", "--case", f"{EX}/caes-harvesting.toml", "--p-max", "900 bar(g)", "--json")
    assert rc == 0, err
    note = next(a for a in json.loads(out)["assumptions"] if "Z ≈" in a)
    z = float(note.split("Z ≈ ")[1].split(",")[0])
    assert z == pytest.approx(1.797, abs=2e-3)


def test_efficiency_above_100_percent_is_an_error(capsys):
    line = one_error(capsys, "indicators", "--power", "1 kW", "--flow", "7.5 m3/min FAD", "--pressure", "7 bar(g)")
    assert line.startswith("error: --power: ") and "2619 % > 100 %" in line
    # the docs' case (45 kW, 26.2 kW isothermal) is physical: 58 %
    rc, out, _err = run(capsys, "indicators", "--power", "45 kW", "--flow", "7.5 m3/min FAD", "--pressure",
                       "7 bar(g)", "--json")
    assert rc == 0 and json.loads(out)["isothermal_efficiency"] == pytest.approx(0.582, abs=1e-3)


def test_calculator_result_bounds():
    from airtank.cases.calculators import _bounds, find

    calc = find("energy stored")
    assert calc is not None
    with pytest.raises(InputError, match="negative energy E_J = -1 J, which is not physical: check --volume"):
        _bounds({"E_J": -1.0}, "energy stored", [calc.options[0]])
    with pytest.raises(InputError, match="x = nan"):
        _bounds({"a": {"x": math.nan}}, "energy stored", [])
    _bounds({"E_J": 0.0, "comparison": {"E_J": -1}}, "energy stored", [])


def test_calculator_unknown_option_suggests():
    from airtank.cases.calculators import find

    calc = find("size general")
    assert calc is not None
    with pytest.raises(InputError, match="did you mean 'dp'"):
        calc.bind({"dpp": "1 bar"})


# ------------------------------------------------- check says what run says --
FIT_CASE = 'kind = "fit"\n[fit]\ncommand = "flow"\nlog = "LOG"\nvolum = "10 L"\n'
CALC_CASE = 'kind = "calc"\n[[calc]]\ncommand = "size general"\ndemand = "10 m3 FAD"\ndpp = "1 bar"\n'
SWEEP_CASE = ('scenario = "charge"\np0 = "0 bar(g)"\nuntil = "7 bar(g)"\nsupply = "8 bar(g)"\n'
              'inlet = "C=1.2 dm3/(s*bar), b=0.45"\n{volume} = "50 L"\nthermal = "adiabatic"\ngas = "ideal"\n'
              '[sweep]\n{vary} = ["volume=10..20 L:3"]\n')


@pytest.mark.parametrize(("text", "where", "near"), [
    (FIT_CASE, "case.toml:5: fit.volum", "did you mean 'volume'?"),
    (CALC_CASE, "calc.dpp", "did you mean 'dp'?"),
    (SWEEP_CASE.format(volume="volume", vary="varyy"), "case.toml:10: sweep.varyy", "did you mean 'vary'?"),
    (SWEEP_CASE.format(volume="volum", vary="vary"), "case.toml:6: volum", "did you mean 'volume'?"),
])
def test_check_refuses_unknown_keys_like_run(capsys, tmp_path, text, where, near):
    from pathlib import Path

    log = Path(EX).resolve() / "logs" / "discharge_isothermal.csv"
    case = tmp_path / "case.toml"
    case.write_text(text.replace("LOG", str(log)), encoding="utf-8")
    for cmd in (("check", str(case)), ("run", str(case), "--out", str(tmp_path / "o"))):
        line = one_error(capsys, *cmd)
        assert where in line and near in line, line
    if "scenario" in text:
        line = one_error(capsys, "sweep", str(case), "--out", str(tmp_path / "x.csv"))
        assert near in line and "case.toml:" in line


def test_system_on_another_kind_of_case(capsys):
    line = one_error(capsys, "system", f"{EX}/demo.toml")
    assert line == ("error: examples/demo.toml is a sequence case, not a plant (kind = \"system\"): "
                    "run it with airtank run examples/demo.toml --out DIR")


@pytest.mark.parametrize(("args", "opt", "what"), [
    (("--duration", "100000 d"), "--duration", "longer than the limit of 3660 d"),
    (("--duration", "365 d", "--output-step", "1 ms", "--csv", "x.csv"), "--output-step", "3.15e+10 samples"),
])
def test_system_work_bounded_up_front(capsys, tmp_path, monkeypatch, args, opt, what):
    from pathlib import Path

    case = str(Path(EX).resolve() / "system-plant.toml")
    monkeypatch.chdir(tmp_path)
    line = one_error(capsys, "system", case, *args)
    assert line.startswith(f"error: {opt}: ") and what in line
    assert not (tmp_path / "x.csv").exists()


def test_vehicle_case_without_a_table(capsys, tmp_path):
    case = tmp_path / "v.toml"
    case.write_text('kind = "vehicle"\n', encoding="utf-8")
    line = one_error(capsys, "vehicle", str(case))
    assert "the case has no [vehicle] table" in line and "examples/vehicle-htb.toml" in line


# ------------------------------------------------------- sweeps bounded up front --
SWEEP_BASE = ('scenario = "charge"\np0 = "0 bar(g)"\nuntil = "7 bar(g)"\nsupply = "8 bar(g)"\n'
              'inlet = "C=1.2 dm3/(s*bar), b=0.45"\nvolume = "50 L"\nthermal = "adiabatic"\ngas = "ideal"\n')


@pytest.fixture
def sweep_case(tmp_path):
    p = tmp_path / "c.toml"
    p.write_text(SWEEP_BASE, encoding="utf-8")
    return p


def test_sweep_refuses_1e10_cases_before_writing(capsys, tmp_path, sweep_case):
    import time

    t0 = time.perf_counter()
    line = one_error(capsys, "sweep", str(sweep_case), "--vary", "volume=10..1000 L:100000", "--vary",
                     "p0=5..10 bar(g):100000", "--out", str(tmp_path / "x.csv"))
    assert time.perf_counter() - t0 < 5.0  # refused up front, not after writing
    assert "10,000,000,000 cases" in line and "--max-cases" in line and "Dask" in line
    assert "TB" in line  # the estimated output size
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml"]


def test_sweep_axis_too_long_is_refused_without_memory_error(capsys, tmp_path, sweep_case):
    line = one_error(capsys, "sweep", str(sweep_case), "--vary", "volume=10..1000 L:100000000", "--vary",
                     "p0=5..10 bar(g):100000000", "--out", str(tmp_path / "x.csv"))
    assert "more than 10,000,000 points on one axis" in line


def test_sweep_max_cases_and_disk_space(capsys, tmp_path, sweep_case, monkeypatch):
    from collections import namedtuple

    import airtank.sweep.run as run_mod

    args = ("sweep", str(sweep_case), "--vary", "volume=10..1000 L:20", "--out", str(tmp_path / "x.csv"))
    line = one_error(capsys, *args, "--max-cases", "10")
    assert line.startswith("error: --max-cases: the sweep has 20 cases") and "--max-cases 20" in line
    usage = namedtuple("usage", "total used free")
    monkeypatch.setattr(run_mod.shutil, "disk_usage", lambda d: usage(10**6, 10**6 - 100, 100))
    line = one_error(capsys, *args)
    assert line.startswith("error: --out: the sweep's output is estimated at") and "100 B free" in line
    monkeypatch.undo()
    rc, out, err = run(capsys, *args, "--max-cases", "20")
    assert rc == 0, err
    assert "1/1 done, up to" in out and "cases each" in out  # was "1/1 of 262,144"


def test_estimate_matches_a_written_csv(tmp_path, sweep_case):
    # the estimate is an upper bound within a factor 2 of a real CSV (12.3 B/value measured)
    from airtank.sweep import build_sweep, load_case, run_sweep
    from airtank.sweep.run import estimate_bytes

    sw = build_sweep(load_case(sweep_case), ["volume=10..1000 L:500"], None, None, None)
    run_sweep(sw, tmp_path / "x.csv", progress=False)
    size = (tmp_path / "x.csv").stat().st_size
    assert size <= estimate_bytes(sw, csv=True) <= 2 * size


# ------------------------------------------------ names, noise and stop messages --
@pytest.mark.parametrize(("p0", "what"), [("1e308 bar(a)", "overflows in Pa"), ("1e400 bar(a)", "overflows"),
                                          ("1e300 bar(a)", "gas model's range")])
def test_huge_pressure_one_line_no_numpy_warning(capsys, p0, what):
    line = one_error(capsys, *DIS, "--volume", "50 L", "--p0", p0)  # one_error: one stderr line only
    assert line.startswith("error: --p0: ") and what in line


def test_numpy_runtime_warnings_do_not_reach_stderr(capsys, monkeypatch):
    import warnings

    import airtank.cli.main as m

    def noisy(argv):
        import numpy as np

        with np.errstate(over="warn"):
            np.exp(np.array([1e5]))
        warnings.warn("a user-facing warning", UserWarning, stacklevel=1)
        return 0

    monkeypatch.setattr(m, "_main", noisy)
    with warnings.catch_warnings():
        warnings.simplefilter("default")
        assert m.main([]) == 0
    err = capsys.readouterr().err
    assert "RuntimeWarning" not in err and "overflow" not in err
    assert "a user-facing warning" in err


def test_t0_out_of_range_names_t0(capsys):
    line = one_error(capsys, *DIS, "--volume", "50 L", "--p0", "7 bar(g)", "--T0", "20 K")
    assert line.startswith("error: --T0: ")


def test_ctrl_c_no_traceback(capsys, monkeypatch):
    import airtank.cli.main as m

    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(m, "build_app", lambda *a, **k: interrupted)
    assert m._main(["discharge"]) == 130
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: interrupted")




def test_cracking_pressure_above_tank_pressure_says_so(capsys):
    line = one_error(capsys, *DIS, "--volume", "50 L", "--p0", "7 bar(g)", "--outlet",
                     "C=1 dm3/(s*bar), b=0.3, dpc=10 bar")
    assert "cracking pressure" in line and "e+32" not in line


def test_t_max_with_until_returns_not_reached(capsys):
    rc, out, err = run(capsys, *DIS, "--volume", "50 L", "--p0", "7 bar(g)", "--t-max", "1 ms", "--json")
    assert rc == 0, err
    assert json.loads(out)["reached"] is False


def test_condensation_does_not_blame_t0_when_not_given(capsys):
    # a fast adiabatic blowdown from 300 bar(g) cools the gas to its dew point
    line = one_error(capsys, "discharge", "--p0", "300 bar(g)", "--outlet", "d=10 mm, cd=0.8", "--volume", "1 L",
                     "--thermal", "adiabatic", "--gas", "real")
    assert "condensing" in line and not line.startswith("error: --T0:")


# ------------------------------------------------------------ human output fixes --
def test_system_pressures_say_receiver_or_end_use(capsys):
    rc, out, err = run(capsys, "system", f"{EX}/system-plant.toml", "--duration", "1 d")
    assert rc == 0, err
    assert "p min (receiver)" in out and "p min (end use)" in out and "time below min (end use)" in out


def test_transfer_shows_tank_2(capsys):
    rc, out, err = run(capsys, "transfer", "--p0", "12 bar(g)", "--p0-2", "1 bar(g)", "--component",
                       "C=0.8 dm3/(s*bar), b=0.3", "--volume", "10 L", "--volume-2", "40 L", "--thermal",
                       "isothermal", "--gas", "ideal")
    assert rc == 0, err
    # isothermal equalisation: (12.01325·10 + 2.01325·40)/50 = 4.21325 bar(a) in both tanks
    assert "final pressure (tank 2)     4.21325 bar(a)" in out and "final mass (tank 2)" in out
    assert "pressures equalised" in out


def test_fit_leak_without_rate_has_no_cost(capsys):
    rc, out, err = run(capsys, "fit", "leak", f"{EX}/logs/leak.csv", "--volume", "500 L")
    assert rc == 0, err
    assert "0 per year" not in out and "give --rate" in out
    rc, out, err = run(capsys, "fit", "leak", f"{EX}/logs/leak.csv", "--volume", "500 L", "--rate", "0.2")
    assert rc == 0 and "per year" in out


def test_caes_explains_its_references(capsys):
    rc, out, err = run(capsys, "caes", "--case", f"{EX}/caes-harvesting.toml")
    assert rc == 0, err
    assert "note: references: two reference cases" in out and "can exceed the latter" in out
