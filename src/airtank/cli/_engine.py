"""CLI of the valve–tank–valve engine: discharge, charge, both, transfer, flow, convert."""

from __future__ import annotations

from typing import Any

import typer

from airtank import params as _params
from airtank.sim import thermal as _thermal

from ._common import emit_json, emit_table

_SPEC = ("Component SPEC, e.g. 'C=1.2 dm3/(s*bar), b=0.45[, m=0.5]', 'd=3 mm, cd=0.8', "
         "'nozzle, d=3 mm, cd=0.84', 'S=5 mm2', 'cv=0.6', 'kv=0.5'; ';' = series, '|' = parallel.")
_GEOM = "Vessel 'D=0.2 m, L=0.515 m[, wall=8 mm][, orientation=vertical][, material=steel]'."


def _opt(name: str, default: Any = None) -> Any:
    """The CLI option of a shared parameter: flag and help from :data:`airtank.params.TABLE`
    (values are read by :func:`airtank.params.parse`, the default applied there)."""
    p = _params.get(name)
    return typer.Option(default, p.flag, help=p.help)


def _shared(**given: Any) -> dict[str, Any]:
    """The shared parameters of a command parsed by the table (SI values, defaults applied)."""
    return {k: _params.parse(k, v) for k, v in given.items()}


# options shared by the run commands (one definition: same name, default and help everywhere;
# the thermal models and their default come from the registry airtank.sim.thermal)
_THERMAL = typer.Option(None, "--thermal", help=f"Thermal model: {_thermal.describe('engine')}.")
_N = _opt("n")
_T0 = _opt("T0")
_AMBIENT = _opt("ambient")
_T_SUPPLY = _opt("T_supply")
_GAS = _opt("gas", _params.get("gas").default)
_FLUID = _opt("fluid", _params.get("fluid").default)
_H_OUT = _opt("h_out")
_T_WALL0 = _opt("T_wall0")
_WALL = _opt("wall")
_SENSOR_TAU = _opt("sensor_tau")
_SENSOR_D = _opt("sensor_d")
_T_MAX = _opt("t_max")
_P_ATM = _opt("p_atm")
_RTOL = _opt("rtol")
_POINTS = _opt("points")
_JSON = typer.Option(False, "--json", help="Print one JSON object (SI units).")
_CSV = typer.Option(None, "--csv", help="Write the time series as CSV.")
_PLOT = typer.Option(None, "--plot", help="Write a plot (.html).")


def _outputs(res: Any, json_: bool, csv: str | None, plot: str | None, title: str, p_atm: float) -> None:
    if csv:
        res.to_csv(csv)
    if plot:
        res.plot(plot)
    if json_:
        emit_json(res.to_dict())
        return
    d = res.to_dict(series=False)
    rows = [
        ("time", f"{d['time_s']:.6g} s" + ("" if d["reached"] else " (end of run, target not set)")),
        ("final pressure", f"{d['final']['p_Pa'] / 1e5:.6g} bar(a)  ({(d['final']['p_Pa'] - p_atm) / 1e5:.6g} bar(g))"),
        ("final temperature", f"{d['final']['T_K']:.5g} K  ({d['final']['T_K'] - 273.15:.4g} °C)"),
        ("T min / max", f"{d['T_min_K']:.5g} K / {d['T_max_K']:.5g} K"),
        ("final mass", f"{d['final']['m_kg']:.6g} kg"),
        ("gas", f"{d['gas']['model']} ({d['gas']['fluid']}, {d['gas']['backend']})"),
        ("thermal model", d["thermal"]),
    ]
    if d.get("wall"):
        w = d["wall"]
        if w["nodes"] > 1:
            rows.append(("wall", f"1-D ({w['nodes']} nodes): final inner surface {d['final']['Tw_inner_K']:.5g} K, "
                                 f"outer {d['final']['Tw_outer_K']:.5g} K"))
        else:
            rows.append(("wall", f"lumped: final {d['final']['Tw_K']:.5g} K"))
    if d.get("sensor"):
        rows.append(("sensed temperature", f"{d['final']['T_sensed_K']:.5g} K at the end ({d['sensor']['model']})"))
    tanks = d.get("tanks") or []
    if len(tanks) > 1:  # tank-to-tank: the rows above are tank 1's; every other tank too
        rows[1:5] = [(f"{k} (tank 1)", v) for k, v in rows[1:5]]
        if not d["reached"] and d.get("equalisation_isothermal_p_Pa") is not None:
            rows[0] = ("time", f"{d['time_s']:.6g} s (pressures equalised)")
        for i, tk in enumerate(tanks[1:], start=2):
            f = tk["final"]
            rows.append((f"final pressure (tank {i})",
                         f"{f['p_Pa'] / 1e5:.6g} bar(a)  ({(f['p_Pa'] - p_atm) / 1e5:.6g} bar(g))"))
            rows.append((f"final temperature (tank {i})", f"{f['T_K']:.5g} K  ({f['T_K'] - 273.15:.4g} °C)"))
            rows.append((f"T min / max (tank {i})", f"{tk['T_min_K']:.5g} K / {tk['T_max_K']:.5g} K"))
            rows.append((f"final mass (tank {i})", f"{f['m_kg']:.6g} kg"))
    for ph in d["phases"]:
        rows.append((f"{ph['port']} {ph['regime']}", f"{ph['t_start_s']:.5g} – {ph['t_end_s']:.5g} s"))
    if "steady_state" in d:
        rows.append(("steady state", f"{d['steady_state']['p_Pa'] / 1e5:.6g} bar(a), "
                                     f"{d['steady_state']['qm_kg_s'] * 1e3:.5g} g/s"))
    if isinstance(d["energy"], dict):
        rows.append(("heat exchanged", f"{d['energy']['Q_J'] / 1e3:.5g} kJ (into the gas)"))
    else:
        for i, e in enumerate(d["energy"], start=1):
            rows.append((f"heat exchanged (tank {i})", f"{e['Q_J'] / 1e3:.5g} kJ (into the gas)"))
    for a in d["assumptions"]:
        rows.append(("assumed", a))
    emit_table(title, rows)


def register(app: typer.Typer) -> None:
    @app.command("discharge")
    def discharge_cmd(
        p0: str = typer.Option(..., "--p0", help="Initial tank pressure, e.g. '10 bar(g)'."),
        until: str = typer.Option(None, "--until", help="Stop pressure (above --back)."),
        back: str = typer.Option(None, "--back", help="Back pressure (default: atmosphere)."),
        outlet: str = typer.Option(..., "--outlet", help=_SPEC),
        volume: str = typer.Option(None, "--volume", help="Tank volume, e.g. '50 L'."),
        vessel: str = typer.Option(None, "--vessel", help=_GEOM),
        thermal: str = _THERMAL,
        n: str = _N,
        T0: str = _T0,
        ambient: str = _AMBIENT,
        gas: str = _GAS,
        fluid: str = _FLUID,
        t_max: str = _T_MAX,
        h_out: str = _H_OUT,
        T_wall0: str = _T_WALL0,
        wall: str = _WALL,
        sensor_tau: str = _SENSOR_TAU,
        sensor_d: str = _SENSOR_D,
        p_atm: str = _P_ATM,
        rtol: str = _RTOL,
        points: str = _POINTS,
        json_: bool = _JSON,
        csv: str = _CSV,
        plot: str = _PLOT,
    ) -> None:
        """Discharge a tank through an outlet component (review §5.2)."""
        from airtank.sim.api import discharge

        kw = _shared(n=n, T0=T0, ambient=ambient, gas=gas, fluid=fluid, t_max=t_max, h_out=h_out,
                     T_wall0=T_wall0, wall=wall, sensor_tau=sensor_tau, sensor_d=sensor_d, p_atm=p_atm, rtol=rtol, points=points)
        res = discharge(p0=p0, until=until, back=back, outlet=outlet, volume=volume, vessel=vessel,
                        thermal=thermal, **kw)
        _outputs(res, json_, csv, plot, "airtank discharge", kw["p_atm"])

    @app.command("charge")
    def charge_cmd(
        p0: str = typer.Option(..., "--p0", help="Initial tank pressure, e.g. '0 bar(g)'."),
        until: str = typer.Option(None, "--until", help="Stop pressure (below --supply)."),
        supply: str = typer.Option(..., "--supply", help="Supply pressure, e.g. '8 bar(g)'."),
        T_supply: str = _T_SUPPLY,
        inlet: str = typer.Option(..., "--inlet", help=_SPEC),
        volume: str = typer.Option(None, "--volume", help="Tank volume, e.g. '50 L'."),
        vessel: str = typer.Option(None, "--vessel", help=_GEOM),
        thermal: str = _THERMAL,
        n: str = _N,
        T0: str = _T0,
        ambient: str = _AMBIENT,
        gas: str = _GAS,
        fluid: str = _FLUID,
        t_max: str = _T_MAX,
        h_out: str = _H_OUT,
        T_wall0: str = _T_WALL0,
        wall: str = _WALL,
        sensor_tau: str = _SENSOR_TAU,
        sensor_d: str = _SENSOR_D,
        p_atm: str = _P_ATM,
        rtol: str = _RTOL,
        points: str = _POINTS,
        json_: bool = _JSON,
        csv: str = _CSV,
        plot: str = _PLOT,
    ) -> None:
        """Charge a tank from a supply through an inlet component (review §5.1)."""
        from airtank.sim.api import charge

        kw = _shared(T_supply=T_supply, n=n, T0=T0, ambient=ambient, gas=gas, fluid=fluid, t_max=t_max,
                     h_out=h_out, T_wall0=T_wall0, wall=wall, sensor_tau=sensor_tau, sensor_d=sensor_d, p_atm=p_atm, rtol=rtol, points=points)
        res = charge(p0=p0, until=until, supply=supply, inlet=inlet, volume=volume, vessel=vessel,
                     thermal=thermal, **kw)
        _outputs(res, json_, csv, plot, "airtank charge", kw["p_atm"])

    @app.command("both")
    def both_cmd(
        p0: str = typer.Option(..., "--p0", help="Initial tank pressure."),
        supply: str = typer.Option(..., "--supply", help="Supply pressure."),
        inlet: str = typer.Option(..., "--inlet", help=_SPEC),
        outlet: str = typer.Option(..., "--outlet", help=_SPEC),
        back: str = typer.Option(None, "--back", help="Back pressure (default: atmosphere)."),
        until: str = typer.Option(None, "--until", help="Stop pressure (between p0 and the steady state)."),
        duration: str = typer.Option(None, "--duration", help="Simulated time (default: to steady state)."),
        T_supply: str = _T_SUPPLY,
        volume: str = typer.Option(None, "--volume", help="Tank volume."),
        vessel: str = typer.Option(None, "--vessel", help=_GEOM),
        thermal: str = _THERMAL,
        n: str = _N,
        T0: str = _T0,
        ambient: str = _AMBIENT,
        gas: str = _GAS,
        fluid: str = _FLUID,
        h_out: str = _H_OUT,
        T_wall0: str = _T_WALL0,
        wall: str = _WALL,
        sensor_tau: str = _SENSOR_TAU,
        sensor_d: str = _SENSOR_D,
        p_atm: str = _P_ATM,
        rtol: str = _RTOL,
        points: str = _POINTS,
        json_: bool = _JSON,
        csv: str = _CSV,
        plot: str = _PLOT,
    ) -> None:
        """Charge and discharge at once (supply → inlet → tank → outlet), with the steady state."""
        from airtank.sim.api import charge_discharge

        kw = _shared(T_supply=T_supply, n=n, T0=T0, ambient=ambient, gas=gas, fluid=fluid, h_out=h_out,
                     T_wall0=T_wall0, wall=wall, sensor_tau=sensor_tau, sensor_d=sensor_d, p_atm=p_atm, rtol=rtol, points=points)
        res = charge_discharge(p0=p0, supply=supply, back=back, inlet=inlet, outlet=outlet, volume=volume,
                               vessel=vessel, until=until, duration=duration, thermal=thermal, **kw)
        _outputs(res, json_, csv, plot, "airtank both", kw["p_atm"])

    @app.command("transfer")
    def transfer_cmd(
        p0: str = typer.Option(..., "--p0", help="Initial pressure of tank 1 (upstream)."),
        p0_2: str = typer.Option(..., "--p0-2", help="Initial pressure of tank 2."),
        component: str = typer.Option(..., "--component", help=_SPEC),
        volume: str = typer.Option(None, "--volume", help="Volume of tank 1."),
        volume_2: str = typer.Option(None, "--volume-2", help="Volume of tank 2."),
        vessel: str = typer.Option(None, "--vessel", help=_GEOM + " (tank 1)"),
        vessel_2: str = typer.Option(None, "--vessel-2", help="Vessel of tank 2."),
        until: str = typer.Option(None, "--until", help="Stop when tank 1 reaches this pressure."),
        thermal: str = _THERMAL,
        n: str = _N,
        T0: str = _T0,
        T0_2: str = typer.Option(None, "--T0-2", help="Initial temperature of tank 2 (default: as tank 1)."),
        ambient: str = _AMBIENT,
        gas: str = _GAS,
        fluid: str = _FLUID,
        t_max: str = _T_MAX,
        h_out: str = _H_OUT,
        T_wall0: str = _T_WALL0,
        wall: str = _WALL,
        sensor_tau: str = _SENSOR_TAU,
        sensor_d: str = _SENSOR_D,
        p_atm: str = _P_ATM,
        rtol: str = _RTOL,
        points: str = _POINTS,
        json_: bool = _JSON,
        csv: str = _CSV,
        plot: str = _PLOT,
    ) -> None:
        """Tank-to-tank transfer through a component, until a pressure or equalisation."""
        from airtank.sim.api import tank_to_tank

        kw = _shared(n=n, T0=T0, ambient=ambient, gas=gas, fluid=fluid, t_max=t_max, h_out=h_out,
                     T_wall0=T_wall0, wall=wall, sensor_tau=sensor_tau, sensor_d=sensor_d, p_atm=p_atm, rtol=rtol, points=points)
        T0_2v = None if T0_2 is None else _params.parse("T0", T0_2, param="T0_2")
        res = tank_to_tank(p0=p0, p0_2=p0_2, component=component, volume=volume, volume_2=volume_2,
                           vessel=vessel, vessel_2=vessel_2, until=until, thermal=thermal, T0_2=T0_2v, **kw)
        _outputs(res, json_, csv, plot, "airtank transfer", kw["p_atm"])

    @app.command("flow")
    def flow_cmd(
        component: str = typer.Option(..., "--component", "-c", help=_SPEC),
        p1: str = typer.Option(..., "--p1", help="Upstream pressure, e.g. '6 bar(g)'."),
        p2: str = typer.Option(..., "--p2", help="Downstream pressure."),
        T1: str = typer.Option(None, "--T1", help="Upstream temperature (default 20 °C)."),
        fluid: str = _FLUID,
        gas: str = _opt("gas", "ideal"),
        p_atm: str = _P_ATM,
        json_: bool = _JSON,
    ) -> None:
        """Mass flow through a component at given pressures (ISO 6358), with its regime."""
        from airtank.sim.api import flow_rate

        kw = _shared(fluid=fluid, gas=gas, p_atm=p_atm)
        d = flow_rate(component, p1, p2, T1, **kw)
        if json_:
            emit_json(d)
            return
        rows = [("mass flow", f"{d['qm_kg_s'] * 1e3:.6g} g/s ({d['direction']})"),
                ("volume flow", f"{d['q_anr_m3_s'] * 6e4:.6g} L/min (ANR), {d['q_normal_m3_s'] * 3600:.5g} Nm3/h, "
                                f"{d['q_scfm']:.5g} scfm"),
                ("regime", f"{d['regime']} (p2/p1 = {d['r']:.4g})")]
        rows += [("assumed", a) for a in d["assumptions"]]
        emit_table("airtank flow", rows)

    @app.command("convert")
    def convert_cmd(
        component: str = typer.Option(..., "--component", "-c", help=_SPEC),
        json_: bool = typer.Option(False, "--json", help="Print one JSON object."),
    ) -> None:
        """Equivalent ISO 6358 C, b (and S, Cv, Kv) of a component or a network."""
        from airtank.constants import DM3_S_BAR
        from airtank.flow.spec import component as parse

        comp = parse(component, "component")
        eq = comp.equivalent() if hasattr(comp, "equivalent") else comp
        if not hasattr(eq, "C"):  # nozzle
            from airtank.flow.components import ISO6358, orifice_C

            eq = ISO6358(orifice_C(comp.d, comp.cd), comp.b, note="nozzle as orifice, C = A cd K")
        C = float(eq.C)
        given = {k: float(v) for k, v in getattr(comp, "source", {}).items() if k in ("cv", "kv")}
        d = flow_factors(C / DM3_S_BAR, given)
        d = {"C_m3_s_Pa": C, "C_dm3_s_bar": C / DM3_S_BAR, "b": float(eq.b), "m": float(eq.m),
             "S_m2": 5.0 * C / DM3_S_BAR * 1e-6, **d, "component": comp.to_dict()}
        if json_:
            emit_json(d)
            return
        rows = [("C", f"{d['C_dm3_s_bar']:.5g} dm3/(s*bar)"), ("b", f"{d['b']:.4g}"),
                ("S", f"{d['S_m2'] * 1e6:.5g} mm2"), ("Cv", f"{d['cv']:.4g}"), ("Kv", f"{d['kv']:.4g}"),
                ("Cv, Kv from", d["cv_kv_basis"])]
        if not given:
            rows.append(("air-flow equivalents", f"Cv ≈ {d['cv_approx']:.4g} (C ≈ 4.0 Cv), "
                                                 f"Kv ≈ {d['kv_approx']:.4g} (C ≈ 4.78 Kv)"))
        rows.append(("note", d["note"]))
        emit_table("airtank convert", rows)


def flow_factors(C_dm3_s_bar: float, given: dict[str, float]) -> dict[str, Any]:
    """Cv and Kv of a component of sonic conductance C [dm³/(s·bar)].

    Cv and Kv are water-flow coefficients: one gives the other by the exact unit conversion
    Cv = 1.156·Kv (:data:`airtank.constants.CV_PER_KV`).  ``given`` holds the one the
    component was specified with (``{"kv": 1.0}``), which is then exact, and the other is its
    conversion; otherwise both come from C through the air-flow approximation C ≈ 4.0·Cv
    (REFERENCE.md §2).  ``cv_approx``/``kv_approx`` are the approximate air-flow equivalents
    of C, C/4.0 and C/4.78 (MathWorks' gas-orifice conversions; they are not consistent with
    each other: 4.78/4.0 = 1.195, not 1.156).

    >>> d = flow_factors(4.78, {"kv": 1.0})
    >>> round(d["kv"], 6), round(d["cv"], 6)
    (1.0, 1.156099)
    """
    from airtank.constants import CV_PER_KV

    out: dict[str, Any] = {"cv_approx": C_dm3_s_bar / 4.0, "kv_approx": C_dm3_s_bar / 4.78}
    if "cv" in given:
        cv, kv = given["cv"], given["cv"] / CV_PER_KV
        basis = f"Cv = {cv:g} as given; Kv = Cv/{CV_PER_KV:.5g} (exact unit conversion)"
    elif "kv" in given:
        kv, cv = given["kv"], given["kv"] * CV_PER_KV
        basis = f"Kv = {kv:g} as given; Cv = {CV_PER_KV:.5g}·Kv (exact unit conversion)"
    else:
        cv = C_dm3_s_bar / 4.0
        kv = cv / CV_PER_KV
        basis = f"C by the air-flow approximation C ≈ 4.0 Cv; Kv = Cv/{CV_PER_KV:.5g} (exact unit conversion)"
    out.update(cv=cv, kv=kv, cv_kv_basis=basis,
               note="Cv and Kv are water-flow coefficients: Cv = 1.156 Kv is exact; C from Cv or Kv (and "
                    "Cv, Kv from C) are approximate air-flow equivalences (C ≈ 4.0 Cv, C ≈ 4.78 Kv dm3/(s*bar), "
                    "b = 0.3): measure C and b (airtank fit flow) where it matters")
    return out
