"""CLI of the measurement analysis (issue 4): ``airtank fit flow|jis|receiving|polytropic|heat|leak LOG``.

Each command reads a CSV or Excel log (units and gauge/absolute from headers such as
``t [s]``, ``p [bar(g)]``, ``T [°C]``, or from ``--p-unit`` etc.), fits, and prints a
short table — or with ``--json`` one JSON object in SI with ``_ci`` intervals
(``C_m3_s_Pa``, ``C_m3_s_Pa_ci``, ``b``, ``b_ci``, ``n``, ``q_free_m3_s``, …), the
residuals and the warnings.  ``--plot FILE.html`` draws data, fit and residuals.
The reading and fitting are :mod:`airtank.measure.fits` (imported inside the commands);
this module adds the options' help and the human tables.
"""

from __future__ import annotations

from typing import Any

import typer

from airtank import params
from airtank.cli._common import emit_json, emit_table, progress_bar

_JSON = typer.Option(False, "--json", help="Print one JSON object (SI units, unit in the key, _ci = [low, high]).")
_PLOT = typer.Option(None, "--plot", help="Write data, fit and residuals to this .html file.")
_SERIES = typer.Option(True, "--series/--no-series", help="Include the time series (residuals, flows) in --json.")
_P_ATM = typer.Option(None, "--p-atm", help=params.get("p_atm").help)


def _shared(name: str, value: Any) -> Any:
    """An option that is a shared parameter (``--p-atm``, ``--T0``, ``--T-supply``,
    ``--fluid``) checked by its rule in :func:`airtank.params.parse` (p_atm absolute by
    definition and 50–120 kPa, temperatures 70–1500 K), so that the fits refuse what every
    command refuses, with the same message; the value goes on to
    :mod:`airtank.measure.fits` as given."""
    if value is not None:
        params.parse(name, value)
    return value


def _write_output(write: Any, path: Any, param: str) -> None:
    """Run ``write(path)``; an unwritable path is a user error naming the option."""
    try:
        write(path)
    except OSError as exc:
        from airtank.errors import InputError

        raise InputError(f"cannot write {str(path)!r}: {exc.strerror or exc}; give a file in an existing, "
                         "writable directory", param=param) from None


def _fmt_ci(v: Any, ci: Any, scale: float = 1.0, unit: str = "", digits: int = 5) -> str:
    s = f"{v * scale:.{digits}g}"
    if ci is not None:
        s += f"  [{ci[0] * scale:.{digits}g}, {ci[1] * scale:.{digits}g}]"
    return f"{s} {unit}".rstrip()


def _finish(res: Any, json_out: bool, plot: str | None, series: bool, title: str,
            rows: list[tuple[str, str]]) -> None:
    if plot:
        _write_output(res.plot, plot, "plot")
    if json_out:
        emit_json(res.to_dict(series=series))
        return
    emit_table(title, rows)
    for w in res.warnings:
        typer.echo(f"warning: {w}")
    for a in res.assumptions:
        typer.echo(f"note: {a}")


def register(app: typer.Typer) -> None:
    fit = typer.Typer(help="Identify parameters from logged tank records (C, b, m; JIS S; "
                           "flow from a receiving tank and q = f(u); polytropic index; heat "
                           "transfer; leaks), each with a confidence interval.",
                      no_args_is_help=True)
    app.add_typer(fit, name="fit")

    @fit.command("flow")
    def flow_cmd(
        log: str = typer.Argument(..., help="CSV or Excel log with time and tank pressure (and T)."),
        volume: str = typer.Option(None, "--volume", help="Tank volume, e.g. '10 L'."),
        back: str = typer.Option(None, "--back", help="Back pressure of a discharge (default: the atmosphere)."),
        supply: str = typer.Option(None, "--supply", help="Supply pressure of a charge, e.g. '7 bar(g)'."),
        T_supply: str = typer.Option(None, "--T-supply", help="Supply temperature (charge), e.g. '20 degC'."),
        thermal: str = typer.Option("isothermal", "--thermal",
                                    help="isothermal | adiabatic | polytropic | measured (T column) | heat-transfer."),
        n: float = typer.Option(None, "--n", help="Polytropic index for --thermal polytropic."),
        b: float = typer.Option(None, "--b", help="Fix the critical pressure ratio instead of fitting it."),
        m: float = typer.Option(None, "--m", help="Fix the subsonic index m (default 0.5 unless --fit-m)."),
        fit_m: bool = typer.Option(False, "--fit-m", help="Also fit m (ISO 6358-1:2013)."),
        T0: str = typer.Option(None, "--T0", help="Initial gas temperature (default: logged T or 20 °C)."),
        vessel: str = typer.Option(None, "--vessel", help="Vessel geometry for heat-transfer: 'D=0.2 m, L=0.5 m, wall=5 mm'."),
        t_start: str = typer.Option(None, "--t-start", help="Fit from this time [s] (default: the valve opening)."),
        t_end: str = typer.Option(None, "--t-end", help="Fit up to this time [s]."),
        bootstrap: int = typer.Option(0, "--bootstrap", help="Block-bootstrap refits for the intervals (0: Jacobian)."),
        fluid: str = typer.Option("air", "--fluid", help="air or nitrogen."),
        gas: str = typer.Option("ideal", "--gas", help="ideal, or real (CoolProp; with --thermal measured/heat-transfer)."),
        time_col: str = typer.Option(None, "--time-col"), p_col: str = typer.Option(None, "--p-col"),
        T_col: str = typer.Option(None, "--T-col"), t_unit: str = typer.Option(None, "--t-unit"),
        p_unit: str = typer.Option(None, "--p-unit", help="Pressure unit when the header has none, e.g. 'bar(g)'."),
        T_unit: str = typer.Option(None, "--T-unit"), p_atm: str = _P_ATM,
        sheet: str = typer.Option(None, "--sheet", help="Excel sheet (name or index)."),
        json_out: bool = _JSON, plot: str = _PLOT, series: bool = _SERIES,
    ) -> None:
        """C, b (and m) of a component from a tank discharge or charge record (ISO 6358-2 tank method)."""
        from airtank.measure import fits
        from airtank.measure.fitting import reporting

        with progress_bar(bootstrap > 0, "bootstrap refits", as_json=json_out) as bar, reporting(bar):
            r = fits.flow(log, volume=volume, back=back, supply=supply, T_supply=_shared("T_supply", T_supply), thermal=thermal, n=n, b=b,
                          m=m, fit_m=fit_m, T0=_shared("T0", T0), vessel=vessel, t_start=t_start, t_end=t_end,
                          bootstrap=bootstrap, fluid=_shared("fluid", fluid), gas=gas, time_col=time_col, p_col=p_col,
                          T_col=T_col, t_unit=t_unit, p_unit=p_unit, T_unit=T_unit, p_atm=_shared("p_atm", p_atm),
                          sheet=sheet)
        v = r.values
        rows = [("C", _fmt_ci(v["C_m3_s_Pa"], v["C_m3_s_Pa_ci"], 1e8, "dm³/(s·bar)")),
                ("b", _fmt_ci(v["b"], None if v["b_fixed"] else v["b_ci"]) + (" (fixed)" if v["b_fixed"] else "")),
                ("m", _fmt_ci(v["m"], None if v["m_fixed"] else v["m_ci"]) + (" (fixed)" if v["m_fixed"] else "")),
                ("S (JIS)", f"{v['S_mm2']:.4g} mm²"), ("scenario", f"{v['scenario']}, {v['thermal']}"),
                ("rms residual", f"{v['rmse_Pa']:.4g} Pa (noise {v['noise_Pa']:.3g} Pa)"),
                ("interval", v["ci_method"])]
        _finish(r, json_out, plot, series, "flow characteristics (95 % intervals)", rows)

    @fit.command("jis")
    def jis_cmd(
        log: str = typer.Argument(..., help="CSV or Excel log of a discharge."),
        volume: str = typer.Option(None, "--volume", help="Tank volume, e.g. '10 L'."),
        p_start: str = typer.Option(None, "--p-start", help="Start pressure (default: first sample)."),
        p_end: str = typer.Option("0.25 MPa(g)", "--p-end", help="End pressure of the timed discharge."),
        T0: str = typer.Option(None, "--T0", help="Initial temperature (default: logged or 20 °C)."),
        time_col: str = typer.Option(None, "--time-col"), p_col: str = typer.Option(None, "--p-col"),
        T_col: str = typer.Option(None, "--T-col"), t_unit: str = typer.Option(None, "--t-unit"),
        p_unit: str = typer.Option(None, "--p-unit"), T_unit: str = typer.Option(None, "--T-unit"),
        p_atm: str = _P_ATM, sheet: str = typer.Option(None, "--sheet"),
        json_out: bool = _JSON, plot: str = _PLOT, series: bool = _SERIES,
    ) -> None:
        """Effective area S of the JIS B 8390 discharge test."""
        from airtank.measure import fits

        r = fits.jis(log, volume=volume, p_start=p_start, p_end=p_end, T0=_shared("T0", T0), time_col=time_col, p_col=p_col,
                     T_col=T_col, t_unit=t_unit, p_unit=p_unit, T_unit=T_unit, p_atm=_shared("p_atm", p_atm), sheet=sheet)
        v = r.values
        rows = [("S", _fmt_ci(v["S_mm2"], v["S_mm2_ci"], 1, "mm²")),
                ("C = S/5", f"{v['C_dm3_s_bar']:.4g} dm³/(s·bar)"),
                ("discharge time", f"{v['t_discharge_s']:.4g} s")]
        _finish(r, json_out, plot, series, "JIS B 8390 effective area", rows)

    @fit.command("receiving")
    def receiving_cmd(
        log: str = typer.Argument(..., help="Log of the receiving-tank pressure (p1 and u columns optional)."),
        volume: str = typer.Option(None, "--volume", help="Receiving tank volume, e.g. '5 L'."),
        p1: str = typer.Option(None, "--p1", help="Upstream (expansion tank) pressure if not a column."),
        T1: str = typer.Option(None, "--T1", help="Upstream temperature (default 20 °C)."),
        method: str = typer.Option("energy", "--method", help="energy | review (eq. 16) | isothermal."),
        window: str = typer.Option(None, "--window", help="Derivative window [s]."),
        kappa: float = typer.Option(1.4, "--kappa"),
        time_col: str = typer.Option(None, "--time-col"), p_col: str = typer.Option(None, "--p-col"),
        p1_col: str = typer.Option(None, "--p1-col"), u_col: str = typer.Option(None, "--u-col"),
        t_unit: str = typer.Option(None, "--t-unit"), p_unit: str = typer.Option(None, "--p-unit"),
        p_atm: str = _P_ATM, sheet: str = typer.Option(None, "--sheet"),
        json_out: bool = _JSON, plot: str = _PLOT, series: bool = _SERIES,
    ) -> None:
        """Flow through a valve from the pressure rise of a receiving tank (review eqs. 13–17), q = f(u)."""
        from airtank.measure import fits

        r = fits.receiving(log, volume=volume, p1=p1, T1=T1, method=method, window=window, kappa=kappa,
                           time_col=time_col, p_col=p_col, p1_col=p1_col, u_col=u_col, t_unit=t_unit,
                           p_unit=p_unit, p_atm=_shared("p_atm", p_atm), sheet=sheet)
        rows = [("method", r.values["method"]), ("mean flow", f"{r.values['qm_mean_kg_s'] * 1e3:.4g} g/s")]
        if "characteristic" in r.series:
            ch = r.series["characteristic"]
            for u, q, lo, hi in zip(ch["u"], ch["qm_kg_s"], ch["qm_kg_s_ci_low"], ch["qm_kg_s_ci_high"], strict=True):
                rows.append((f"u = {u:g}", f"{q * 1e3:.4g} g/s  [{lo * 1e3:.4g}, {hi * 1e3:.4g}]"))
        _finish(r, json_out, plot, series, "flow into the receiving tank", rows)

    @fit.command("polytropic")
    def polytropic_cmd(
        log: str = typer.Argument(..., help="Log with p and T (or p alone with --volume and --component)."),
        volume: str = typer.Option(None, "--volume", help="Tank volume (p-only method)."),
        component: str = typer.Option(None, "--component", help="Known component SPEC (p-only method)."),
        back: str = typer.Option(None, "--back"), supply: str = typer.Option(None, "--supply"),
        T0: str = typer.Option(None, "--T0"),
        t_start: str = typer.Option(None, "--t-start"), t_end: str = typer.Option(None, "--t-end"),
        time_col: str = typer.Option(None, "--time-col"), p_col: str = typer.Option(None, "--p-col"),
        T_col: str = typer.Option(None, "--T-col"), t_unit: str = typer.Option(None, "--t-unit"),
        p_unit: str = typer.Option(None, "--p-unit"), T_unit: str = typer.Option(None, "--T-unit"),
        p_atm: str = _P_ATM, sheet: str = typer.Option(None, "--sheet"),
        json_out: bool = _JSON, plot: str = _PLOT, series: bool = _SERIES,
    ) -> None:
        """Polytropic index n (review eqs. 56–57: slope and instantaneous)."""
        from airtank.measure import fits

        r = fits.polytropic(log, volume=volume, component=component, back=back, supply=supply, T0=_shared("T0", T0),
                            t_start=t_start, t_end=t_end, time_col=time_col, p_col=p_col, T_col=T_col,
                            t_unit=t_unit, p_unit=p_unit, T_unit=T_unit, p_atm=_shared("p_atm", p_atm), sheet=sheet)
        v = r.values
        rows = [("n", _fmt_ci(v["n"], v["n_ci"], 1, "", 5)), ("K = n/(n−1)", f"{v['K']:.4g}"),
                ("method", v["method"]), ("interval", v["ci_method"])]
        _finish(r, json_out, plot, series, "polytropic index (95 % interval)", rows)

    @fit.command("heat")
    def heat_cmd(
        log: str = typer.Argument(..., help="Log through the temperature recovery after the valve closed."),
        volume: str = typer.Option(None, "--volume", help="Tank volume, e.g. '50 L'."),
        vessel: str = typer.Option(None, "--vessel", help="Geometry 'D=0.3 m, L=0.7 m, wall=5 mm' (area, wall)."),
        T_wall: str = typer.Option(None, "--T-wall", help="Wall/ambient temperature (default: fitted or 20 °C)."),
        law: str = typer.Option("natural", "--law", help="natural (h ∝ ΔT^β) or exponential (constant h)."),
        sensor_lag: bool = typer.Option(True, "--sensor-lag/--no-sensor-lag", help="Fit the T-sensor lag."),
        sensor_tau: str = typer.Option(None, "--sensor-tau", help="Known T-sensor time constant, e.g. '2 s' "
                                       "(the lag is then not fitted)."),
        t_start: str = typer.Option(None, "--t-start"), t_end: str = typer.Option(None, "--t-end"),
        time_col: str = typer.Option(None, "--time-col"), p_col: str = typer.Option(None, "--p-col"),
        T_col: str = typer.Option(None, "--T-col"), t_unit: str = typer.Option(None, "--t-unit"),
        p_unit: str = typer.Option(None, "--p-unit"), T_unit: str = typer.Option(None, "--T-unit"),
        p_atm: str = _P_ATM, sheet: str = typer.Option(None, "--sheet"),
        json_out: bool = _JSON, plot: str = _PLOT, series: bool = _SERIES,
    ) -> None:
        """Thermal time constant and inner heat-transfer coefficient from the recovery of a closed tank."""
        from airtank.measure import fits

        r = fits.heat(log, volume=volume, vessel=vessel, T_wall=T_wall, law=law, sensor_lag=sensor_lag,
                      t_start=t_start, t_end=t_end, time_col=time_col, p_col=p_col, T_col=T_col, t_unit=t_unit,
                      p_unit=p_unit, T_unit=T_unit, p_atm=_shared("p_atm", p_atm), sheet=sheet, sensor_tau=sensor_tau)
        v = r.values
        rows = [("τ (pressure)", _fmt_ci(v["tau_s"], v["tau_s_ci"], 1, "s", 4)),
                ("h inner", _fmt_ci(v["h_W_m2K"], v["h_W_m2K_ci"], 1, "W/(m² K)", 4))]
        if "tau_T_s" in v:
            rows.append(("τ (temperature)", _fmt_ci(v["tau_T_s"], v["tau_T_s_ci"], 1, "s", 4)))
        if "sensor_lag_s" in v:
            rows.append(("sensor lag", _fmt_ci(v["sensor_lag_s"], v["sensor_lag_s_ci"], 1, "s", 3)))
        _finish(r, json_out, plot, series, "heat transfer (95 % intervals)", rows)

    @fit.command("leak")
    def leak_cmd(
        log: str = typer.Argument(..., help="Pressure-decay log (consumers off)."),
        volume: str = typer.Option(None, "--volume", help="Volume under test (receiver + piping), e.g. '2 m3'."),
        n: float = typer.Option(1.0, "--n", help="Polytropic index of the test (1 slow … 1.4 fast)."),
        T: str = typer.Option(None, "--T", help="Gas temperature (default: logged or 20 °C)."),
        two_interval: bool = typer.Option(False, "--two-interval", help="Two-interval method (eqs. 28–35): "
                                          "intervals from the mark column or --interval1/--interval2."),
        reference_flow: str = typer.Option(None, "--reference-flow", help="Known flow of interval 2, e.g. '50 L/min ANR'."),
        interval1: str = typer.Option(None, "--interval1", help="Time range 'a..b' [s] of the leak-only interval."),
        interval2: str = typer.Option(None, "--interval2", help="Time range 'a..b' [s] with the reference flow."),
        split: bool = typer.Option(True, "--split/--no-split", help="Split a long record into decay intervals."),
        spc: str = typer.Option("0.1 kWh/Nm3", "--spc", help="Specific power per normal m³."),
        hours: float = typer.Option(8760.0, "--hours", help="Pressurised hours per year."),
        rate: float = typer.Option(None, "--rate", help="Electricity price per kWh (no cost without it)."),
        intensity: float = typer.Option(0.2958, "--intensity", help="kg CO₂ per kWh."),
        time_col: str = typer.Option(None, "--time-col"), p_col: str = typer.Option(None, "--p-col"),
        T_col: str = typer.Option(None, "--T-col"), mark_col: str = typer.Option(None, "--mark-col"),
        t_unit: str = typer.Option(None, "--t-unit"), p_unit: str = typer.Option(None, "--p-unit"),
        T_unit: str = typer.Option(None, "--T-unit"), p_atm: str = _P_ATM,
        sheet: str = typer.Option(None, "--sheet"),
        json_out: bool = _JSON, plot: str = _PLOT, series: bool = _SERIES,
    ) -> None:
        """Leak flow from a pressure-decay record (eqs. 18, 25–35), its power, energy, cost and CO₂."""
        from airtank.measure import fits

        r = fits.leak(log, volume=volume, n=n, T=T, two_interval=two_interval, reference_flow=reference_flow,
                      interval1=interval1, interval2=interval2, split=split, spc=spc, hours=hours,
                      rate=0.0 if rate is None else rate,
                      intensity=intensity, time_col=time_col, p_col=p_col, T_col=T_col, mark_col=mark_col,
                      t_unit=t_unit, p_unit=p_unit, T_unit=T_unit, p_atm=_shared("p_atm", p_atm), sheet=sheet)
        v = r.values
        rows = [("leak (free air)", _fmt_ci(v["q_free_m3_s"], v["q_free_m3_s_ci"], 60e3, "L/min", 4)),
                ("leak (mass)", _fmt_ci(v["qm_kg_s"], v["qm_kg_s_ci"], 1e3, "g/s", 4)),
                ("method", v["method"]), ("power", f"{v['P_W']:.4g} W"),
                ("energy", f"{v['energy_kWh_per_year']:.4g} kWh/year"),
                ("cost", f"{v['cost_per_year']:.4g} per year" if rate is not None
                 else "not computed: give --rate (the electricity price per kWh)"),
                ("CO₂", f"{v['co2_kg_per_year']:.4g} kg/year")]
        if "q_free_eq32_m3_s" in v:
            rows.append(("eq. 32 / eq. 35 (endpoints)",
                         f"{v['q_free_eq32_m3_s'] * 60e3:.4g} / {v['q_free_eq35_m3_s'] * 60e3:.4g} L/min"))
        else:
            rows.append(("eq. 18 (linear)", _fmt_ci(v["q_free_eq18_m3_s"], v["q_free_eq18_m3_s_ci"], 60e3, "L/min", 4)))
        _finish(r, json_out, plot, series, "leak (95 % intervals)", rows)
