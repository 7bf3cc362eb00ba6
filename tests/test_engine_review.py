"""Engine review findings (issue 2): adversarial inputs and physical checks.

Each ``test_defect_*`` locks one defect found in review (it fails until fixed); the
``test_ok_*`` tests are regression checks of behaviour that was found correct.
Rule under test for every user error (issue 2 item 9, DESIGN.md): ONE line
``error: --option: message`` on stderr, exit code 2, never a traceback, never NaN.
"""

from __future__ import annotations

import atexit
import json
import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from airtank.cli.main import main
from airtank.errors import AirtankError, InputError
from airtank.sim import closed
from airtank.sim.api import charge, charge_discharge, discharge, flow_rate, tank_to_tank
from airtank.units import mass_flow, pressure

C1 = "C=1 dm3/(s*bar), b=0.5"
AIRTANK = [sys.executable, "-m", "airtank"]


# Two checks need a subprocess with a deadline (a hang cannot be interrupted in-process).
# They are started by an autouse module fixture (only when a test of this module runs), so
# they run alongside the other tests; they start only if their test is selected, and the
# fixture's finaliser (plus atexit) kills any child still running, so none outlives the session.
# The limit is on the child's CPU time (RLIMIT_CPU: the kernel stops it with SIGXCPU), not
# on wall time, so a loaded machine does not fail the check; the wall deadline only catches
# a child that sleeps.  Interpreter start and imports are included (about 1-2 s of CPU).
_BG_LIMIT = 8.0
_BG_WALL = 120.0
_BG_ARGS = {
    "h_out_nan": ["discharge", "--p0", "10 bar(a)", "--until", "2 bar(a)", "--outlet", C1,
                  "--volume", "50 L", "--gas", "ideal", "--h-out", "nan"],
    "ht_transfer": ["transfer", "--p0", "10 bar(a)", "--p0-2", "1 bar(a)", "--component", C1,
                    "--volume", "50 L", "--volume-2", "20 L", "--thermal", "heat-transfer", "--gas", "ideal",
                    "--json"],
}
_BG_TEST = {"h_out_nan": "test_defect_h_out_nan_hangs",
            "ht_transfer": "test_defect_heat_transfer_equilibrium_run_is_slow"}
_BG: dict[str, tuple[float, subprocess.Popen]] = {}


def _cpu_limit() -> None:
    import resource
    resource.setrlimit(resource.RLIMIT_CPU, (int(_BG_LIMIT), int(_BG_LIMIT) + 2))


def _kill(proc: subprocess.Popen) -> None:
    """Kill a child started here (and its own process group) by its id."""
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, 9)
        except (ProcessLookupError, PermissionError):
            proc.kill()
    proc.communicate()


@pytest.fixture(scope="module", autouse=True)
def _background_runs(request):
    wanted = {it.name for it in request.session.items}
    for name, args in _BG_ARGS.items():
        if _BG_TEST[name] in wanted:
            _BG[name] = (time.perf_counter(), subprocess.Popen([*AIRTANK, *args], stdout=subprocess.DEVNULL,
                                                               stderr=subprocess.PIPE, text=True,
                                                               start_new_session=True,
                                                               preexec_fn=_cpu_limit))
    atexit.register(lambda: [_kill(p) for _, p in list(_BG.values())])
    yield
    for _, proc in _BG.values():
        _kill(proc)
    _BG.clear()


def _finish_bg(name: str) -> tuple[int | None, str]:
    t0, proc = _BG[name]
    try:
        _, err = proc.communicate(timeout=max(0.1, t0 + _BG_WALL - time.perf_counter()))
    except subprocess.TimeoutExpired:
        _kill(proc)
        return None, ""
    if proc.returncode in (-signal.SIGXCPU, -signal.SIGKILL):  # the CPU limit stopped it
        return None, err
    return proc.returncode, err


def cli(args, capsys):
    """Run the CLI in-process; a traceback (uncaught exception) is reported as rc None."""
    try:
        rc = main(list(args))
    except BaseException as exc:  # a traceback is exactly the defect
        out = capsys.readouterr()
        return None, out.out, f"{type(exc).__name__}: {exc}"
    out = capsys.readouterr()
    return rc, out.out, out.err


def assert_user_error(rc, err, option):
    assert rc == 2, f"expected exit 2 with one error line, got rc={rc}, stderr={err!r}"
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert lines[0].startswith(f"error: {option}: "), lines[0]


# ------------------------------------------------------------------------------------
# defects
# ------------------------------------------------------------------------------------

def test_defect_series_with_check_valve_lets_reverse_flow_through():
    # A series chain that contains a check valve (reverse=False) must block reverse flow,
    # exactly as a single check valve does.  Observed: -0.01436 kg/s flows 2 -> 1.
    # Cause: network.Series.qm handles pa < pb by calling Series(elements[::-1]).qm(pb, .., pa)
    # i.e. *forward* through the reversed list, so the check valve never sees a reverse flow.
    d = flow_rate("C=2 dm3/(s*bar), b=0.3; C=2 dm3/(s*bar), b=0.3, check", "1 bar(a)", "8 bar(a)")
    assert d["qm_kg_s"] == 0.0


def test_defect_check_valve_reverse_reports_choked_regime():
    # A closed check valve passes nothing, so the regime must be "none" (no flow), not
    # "choked".  Cause: ISO6358.regime(p1, p2) ignores `reverse`; flow_rate passes (hi, lo).
    d = flow_rate("C=1 dm3/(s*bar), b=0.5, check", "1 bar(a)", "8 bar(a)")
    assert d["qm_kg_s"] == 0.0
    assert d["regime"] in ("none", "no-flow")


def test_defect_both_outlet_cracking_pressure_traceback(capsys):
    # An outlet whose cracking pressure (10 bar) exceeds the supply never opens: the steady
    # state is p = supply (or a clear error).  Observed: ValueError traceback from brentq
    # ("f(a) and f(b) must have different signs") in api.charge_discharge, whose bracket
    # [pb, ps] is not checked for a sign change.
    rc, out, err = cli(["both", "--p0", "1 bar(a)", "--supply", "8 bar(a)", "--inlet", C1,
                        "--outlet", C1 + ", dpc=10 bar", "--volume", "50 L", "--thermal", "isothermal",
                        "--gas", "ideal", "--json"], capsys)
    assert rc in (0, 2), f"traceback: {err}"
    if rc == 0:
        d = json.loads(out)
        assert d["steady_state"]["p_Pa"] == pytest.approx(8e5, rel=1e-6)
    else:
        assert_user_error(rc, err, "--outlet")


def test_defect_h_out_nan_hangs():
    # --h-out nan must be refused at once ("error: --h-out: ..."), exit 2.  Observed: the run
    # never ends (NaN wall temperature inside solve_ivp; even with --t-max '1 ms').  Cause:
    # h_out is not validated in sim.api (discharge/charge/...) before engine.Model.rhs.
    rc, err = _finish_bg("h_out_nan")
    assert rc is not None, f"airtank discharge --h-out nan did not finish within {_BG_LIMIT:g} s of CPU (hangs)"
    assert rc == 2 and err.startswith("error: --h-out: "), err


def test_defect_negative_h_out_accepted():
    # A heat-transfer coefficient must be >= 0 W/(m2 K); -5 makes heat flow from cold to hot.
    # Observed: accepted silently.  Cause: no check of h_out in sim.api.
    with pytest.raises(InputError) as ei:
        discharge("10 bar(a)", "2 bar(a)", None, C1, "50 L", thermal="heat-transfer", gas="ideal", h_out=-5.0)
    assert ei.value.param == "h_out"


def test_defect_csv_unwritable_path_does_not_name_option(capsys):
    # Expected: "error: --csv: cannot write ... (No such file or directory)".  Observed:
    # "error: No such file or directory: /nonexistent/..." — the option is not named.
    # Cause: cli/_engine._outputs lets OSError reach the generic handler in cli/main.main.
    rc, _, err = cli(["discharge", "--p0", "10 bar(a)", "--until", "2 bar(a)", "--outlet", C1, "--volume", "50 L",
                      "--thermal", "isothermal", "--gas", "ideal", "--csv", "/nonexistent/dir/x.csv"], capsys)
    assert_user_error(rc, err, "--csv")


def test_defect_empty_spec_group_names_wrong_option(capsys):
    # "--outlet ';|'" (separators only) must be reported against --outlet.  Observed:
    # "error: --components: a parallel group needs at least one component" — there is no
    # --components option.  Cause: flow/network Series/Parallel.__post_init__ use
    # param="components" and flow/spec.component does not re-label it.
    rc, _, err = cli(["discharge", "--p0", "10 bar(a)", "--until", "2 bar(a)", "--outlet", ";|",
                      "--volume", "5 L", "--gas", "ideal"], capsys)
    assert_user_error(rc, err, "--outlet")


def test_defect_volume_2_message_uses_underscore_option_names(capsys):
    # The message must spell the real options (--volume-2 / --vessel-2).  Observed:
    # "... --volume_2 (e.g. '50 L') or --vessel_2 ...".  Cause: api._tank_geometry formats
    # its pv/pg names verbatim.
    rc, _, err = cli(["transfer", "--p0", "10 bar(a)", "--p0-2", "1 bar(a)", "--component", C1,
                      "--volume", "50 L", "--gas", "ideal"], capsys)
    assert_user_error(rc, err, "--volume-2")
    assert "volume_2" not in err and "vessel_2" not in err


def test_defect_kgf_cm2_gauge_pressure_not_parsed():
    # units._PRESSURE_UNITS lists kgf/cm^2 and _ureg defines kgf_cm2, but "7 kgf/cm2(g)"
    # fails with "unknown unit 'kgf_cm2'": _normalise_unit's dm3->dm^3 regex rewrites the
    # "cm2" inside "kgf_cm2" to "kgf_cm^2".  Expected 7 * 98066.5 Pa + 101325 Pa.
    assert pressure("7 kgf/cm2(g)") == pytest.approx(7 * 98066.5 + 101325.0, rel=1e-9)


def test_defect_conflicting_reference_states_mixed_silently():
    # REFERENCE.md §1: "never mix them silently".  "100 scfm ANR" names two reference
    # states; observed: silently taken as scfm (0.05684 kg/s).  Expected: InputError.
    # Cause: units._split_reference lets the scf match overwrite the ANR tag.
    with pytest.raises(InputError):
        mass_flow("100 scfm ANR", "q")


def test_defect_nozzle_silently_ignores_b():
    # "nozzle, d=3 mm, cd=0.8, b=0.4": the nozzle has its own critical ratio, so b= must
    # be refused (or used), not silently dropped (convert prints b = 0.5283).
    # Cause: flow/spec._single returns Nozzle(d, cd) without looking at b/m/dpc.
    from airtank.flow.spec import component

    try:
        c = component("nozzle, d=3 mm, cd=0.8, b=0.4")
    except InputError:
        return
    assert c.b == pytest.approx(0.4)


def test_defect_auto_gas_ignores_temperature_drop_of_the_run():
    # Issue 2 item 3: auto uses real gas where the ideal gas is off by > 0.5 % in density
    # *over the run*.  Adiabatic 10 -> 2 bar(a) from 20 °C cools to ~185 K, where the ideal
    # gas is off by 0.62 % (CoolProp Z = 0.9938 at 7.1 bar(a), 241 K), yet auto chose ideal and
    # states "below 0.5 % up to 10 bar(a)".  Cause: api._select_gas / gas.select.choose_model
    # see only T0/ambient, not the temperatures the run reaches.
    r = discharge("10 bar(a)", "2 bar(a)", None, "d=3 mm, cd=0.84", "50 L", thermal="adiabatic", gas="auto")
    assert r.gas["model"] == "real"


def test_defect_real_gas_enters_two_phase_silently():
    # Adiabatic real-gas discharge 200 -> 2 bar(a) from -50 °C crosses the dew line at
    # ~27 bar(a), 127 K; the run goes on through the two-phase region (to 2 bar(a) it ends
    # pinned at the saturation temperature 86.44 K with an energy-balance error of -4e5 J;
    # to 20 bar(a), tested here for speed, -4.9e4 J of U0 = 3.8e6 J).
    # Expected: a clear ModelRangeError (condensation) — or, if it returns, a conserved
    # energy.  Cause: no phase check in gas/real.RealGas nor engine.Model.rhs.
    try:
        r = discharge("200 bar(a)", "20 bar(a)", None, "d=3 mm, cd=0.84", "50 L", thermal="adiabatic",
                      gas="real", T0="-50 degC")
    except AirtankError:
        return
    e = r.energy[0]
    assert abs(e["energy_balance_error_J"]) < 1e-6 * abs(e["U_start_J"])


def test_defect_real_gas_liquid_initial_state_accepted():
    # 10 bar(a) at 100 K is liquid air (saturation ~118 K at 10 bar); the "gas" engine must
    # refuse it (ModelRangeError naming --p0/--T0).  Observed: runs for 4669 s of "discharge".
    # Cause: range_check only checks 70 K <= T <= 1500 K, not the phase.
    with pytest.raises(AirtankError):
        discharge("10 bar(a)", "5 bar(a)", None, "d=3 mm, cd=0.84", "50 L", thermal="isothermal",
                  gas="real", T0="100 K")


def test_defect_heat_transfer_equilibrium_run_is_slow():
    # Ideal-gas runs should take well under 1 s.  Observed: `transfer` with heat-transfer to
    # equalisation 16 s CPU, `charge` heat-transfer to equilibrium 8.8 s, `discharge` 5.7 s
    # (1 L: runs to t_max = 1000 tau with 14 000 output points, 5.5 s): the equilibrium
    # event (engine.run(equilibrium=True)) waits for the wall's thermal time constant (hours
    # of simulated time) at rtol 1e-10.  Limit: _BG_LIMIT s of CPU, interpreter start included.
    rc, err = _finish_bg("ht_transfer")
    assert rc is not None, f"ideal-gas heat-transfer transfer to equalisation took more than {_BG_LIMIT:g} s of CPU"
    assert rc == 0, err


# ------------------------------------------------------------------------------------
# regression checks (found correct)
# ------------------------------------------------------------------------------------

BAD = [
    (["--p0", "10 bar"], "--p0"),
    (["--p0", "10 psi"], "--p0"),
    (["--p0", "nan bar(a)"], "--p0"),
    (["--p0", "inf bar(a)"], "--p0"),
    (["--p0", ""], "--p0"),
    (["--p0", "-2 bar(g)"], "--p0"),
    (["--until", "10 bar(a)"], "--until"),
    (["--until", "0.5 bar(a)"], "--until"),
    (["--back", "12 bar(a)"], "--back"),
    (["--back", "10 bar(a)"], "--back"),
    (["--volume", "-5 L"], "--volume"),
    (["--volume", "5 kg"], "--volume"),
    (["--volume", ""], "--volume"),
    (["--outlet", "C=1 dm3/(s*bar), b=1"], "--outlet"),
    (["--outlet", "C=1 dm3/(s*bar), b=0"], "--outlet"),
    (["--outlet", "C=1 dm3/(s*bar), b=nan"], "--outlet"),
    (["--outlet", "C=1, b=0.5"], "--outlet"),
    (["--outlet", "d=3 mm, cd=0.8, q=1"], "--outlet"),
    (["--outlet", "d=3 mm, cd=1.2"], "--outlet"),
    (["--outlet", "cv=inf"], "--outlet"),
    (["--outlet", "C=1 dm3/(s*bar), b=0.5, m=3"], "--outlet"),
    (["--thermal", "polytropic"], "--n"),
    (["--thermal", "polytropic", "--n", "0.9"], "--n"),
    (["--thermal", "polytropic", "--n", "nan"], "--n"),
    (["--thermal", "bogus"], "--thermal"),
    (["--gas", "bogus"], "--gas"),
    (["--fluid", "helium"], "--fluid"),
    (["--T0", "20"], "--T0"),
    (["--T0", "-300 degC"], "--T0"),
    (["--p0", "1001 bar(a)", "--until", "50 bar(a)", "--gas", "ideal"], "--p0"),
    (["--plot", "/tmp/airtank-review.txt"], "--plot"),
]


@pytest.mark.parametrize("override,option", BAD, ids=[f"{o}:{v[1] if len(v) > 1 else ''}" for v, o in BAD])
def test_ok_bad_input_one_line_exit_2(override, option, capsys):
    base = {"--p0": "10 bar(a)", "--until": "2 bar(a)", "--outlet": C1, "--volume": "50 L",
            "--thermal": "isothermal", "--gas": "ideal"}
    extra = []
    it = iter(override)
    for k in it:
        v = next(it)
        if k in base:
            base[k] = v
        else:
            extra += [k, v]
    args = ["discharge"] + [x for kv in base.items() for x in kv] + extra
    rc, _, err = cli(args, capsys)
    assert_user_error(rc, err, option)


def test_ok_vessel_typos_refused(capsys):
    for geom in ("D=0.2 m, L=0.5 m, wal=5 mm", "D=0.2 m, L=0.5 m, material=wood", "D=0.2 m",
                 "D=0.2, L=0.5 m", "D=0.2 m, L=0.5 m, orientation=diagonal"):
        rc, _, err = cli(["discharge", "--p0", "10 bar(a)", "--until", "2 bar(a)", "--outlet", C1,
                          "--vessel", geom, "--gas", "ideal"], capsys)
        assert_user_error(rc, err, "--vessel")


@pytest.mark.parametrize("text,pa", [
    ("7 bar(g)", 801325.0), ("8 bar(a)", 8e5), ("8 bara", 8e5), ("7 barg", 801325.0),
    ("100 psig", 100 * 6894.757293168 + 101325), ("114.7 psia", 114.7 * 6894.757293168),
    ("0.7 MPa(g)", 801325.0), ("0.8 MPa(a)", 8e5), ("-0.5 bar(g)", 51325.0), ("100 kPaa", 1e5),
])
def test_ok_pressure_spellings(text, pa):
    assert pressure(text) == pytest.approx(pa, rel=1e-12)


def test_ok_free_air_conversions():
    rho_scf = 14.7 * 6894.757293168 / (287.05 * 293.15)
    assert mass_flow("100 scfm") == pytest.approx(100 * 0.3048**3 / 60 * rho_scf, rel=1e-12)
    assert mass_flow("1 Nm3/h") == pytest.approx(101325 / (287.05 * 273.15) / 3600, rel=1e-6)
    assert mass_flow("600 L/min ANR") == pytest.approx(0.01185, rel=1e-12)
    with pytest.raises(InputError):
        mass_flow("1 m3/min")


def test_ok_cv_kv_marked_approximate(capsys):
    for spec in ("cv=1", "kv=1"):
        rc, out, _ = cli(["convert", "-c", spec, "--json"], capsys)
        d = json.loads(out)
        assert rc == 0 and "approximate" in d["note"] and "approximate" in d["component"]["note"]


def test_ok_closed_forms_and_conservation():
    for th, n in (("isothermal", 1.0), ("adiabatic", 1.4), ("polytropic", 1.2)):
        r = discharge("10 bar(a)", "1.5 bar(a)", "1 bar(a)", C1, "50 L", thermal=th,
                      n=n if th == "polytropic" else None, gas="ideal")
        tc = float(closed.discharge_time(10e5, 1.5e5, 1e5, 0.05, 1e-8, 0.5, 293.15, n))
        assert r.time_s == pytest.approx(tc, rel=1e-6)
        assert np.all(np.diff(r.p[0]) <= 0)
        e = r.energy[0]
        assert abs(e["mass_balance_error_kg"]) < 1e-12
        assert abs(e["energy_balance_error_J"]) < 1e-7 * abs(e["U_start_J"])  # polytropic Q uses a finite difference
        # choked ends where p_out/p = b, i.e. at 2 bar(a)
        ph = r.phases[0]
        assert ph["regime"] == "choked"
        assert r.pressure_at(ph["t_end_s"]) == pytest.approx(2e5, rel=1e-5)


def test_ok_heat_transfer_between_isothermal_and_adiabatic():
    t = {th: discharge("10 bar(a)", "1.5 bar(a)", "1 bar(a)", C1, "50 L", thermal=th, gas="ideal").time_s
         for th in ("isothermal", "adiabatic", "heat-transfer")}
    assert t["adiabatic"] < t["heat-transfer"] < t["isothermal"]
    c = {th: charge("1 bar(a)", "7 bar(a)", "8 bar(a)", inlet=C1, volume="50 L", thermal=th, gas="ideal").time_s
         for th in ("isothermal", "adiabatic", "heat-transfer")}
    assert c["adiabatic"] < c["heat-transfer"] < c["isothermal"]


def test_ok_adiabatic_charge_from_vacuum_below_kappa_Ts():
    r = charge("1 Pa(a)", "7 bar(a)", "8 bar(a)", inlet=C1, volume="50 L", thermal="adiabatic", gas="ideal")
    assert r.T.max() < 1.4 * 293.15
    assert np.all(np.diff(r.p[0]) >= 0)


def test_ok_tank_to_tank_equalisation():
    for th in ("isothermal", "adiabatic"):
        r = tank_to_tank("10 bar(a)", "1 bar(a)", C1, volume="50 L", volume_2="20 L", thermal=th, gas="ideal")
        # ideal gas, equal T0: sum p V is conserved both isothermally and adiabatically
        assert r.p[0, -1] == pytest.approx((10 * 50 + 20) / 70 * 1e5, rel=1e-6)
        assert r.p[1, -1] == pytest.approx(r.p[0, -1], rel=1e-6)
        assert abs(r.m[:, 0].sum() - r.m[:, -1].sum()) < 1e-12


def test_ok_both_reverse_flow_and_steady_state():
    r = charge_discharge("1 bar(a)", "8 bar(a)", "3 bar(a)", C1, C1, "50 L", thermal="isothermal", gas="ideal")
    # at t = 0 the back pressure 3 bar(a) > tank 1 bar(a): air flows in through the outlet too
    assert r.qm_in[0, 0] == pytest.approx(1e-8 * 1.185 * (8e5 + 3e5), rel=1e-9)
    # steady state: 8 sqrt(1 - ((p/8 - .5)/.5)^2) = p with p/8 > .5, 3/p < .5 -> p = 6.4 bar(a)
    assert r.extra["steady_state"]["p_Pa"] == pytest.approx(6.4e5, rel=1e-8)
    assert r.final["p_Pa"] == pytest.approx(6.4e5, rel=1e-6)


def test_ok_nozzle_against_isentropic_formula():
    k, R, T, A = 1.4, 287.05, 293.15, math.pi * 0.003**2 / 4
    for p2, r_ in ((6e5, 0.75), (1e5, (2 / 2.4) ** 3.5)):
        q = A * 8e5 * math.sqrt(2 * k / ((k - 1) * R * T) * (r_ ** (2 / k) - r_ ** ((k + 1) / k)))
        assert flow_rate("nozzle, d=3 mm, cd=1", "8 bar(a)", p2)["qm_kg_s"] == pytest.approx(q, rel=1e-9)


def test_ok_json_is_strict(capsys):
    rc, out, _ = cli(["discharge", "--p0", "10 bar(a)", "--until", "2 bar(a)", "--outlet", C1, "--volume", "1 L",
                      "--gas", "ideal", "--json"], capsys)
    assert rc == 0
    json.loads(out, parse_constant=lambda c: pytest.fail(f"non-finite {c} in JSON"))


def test_ok_isothermal_discharge_fast():
    discharge("10 bar(a)", "2 bar(a)", "1 bar(a)", C1, "50 L", thermal="isothermal", gas="ideal")
    t = time.perf_counter()
    discharge("10 bar(a)", "2 bar(a)", "1 bar(a)", C1, "50 L", thermal="isothermal", gas="ideal")
    assert time.perf_counter() - t < 0.1 * (3 if os.environ.get("CI") else 1) + 0.2
