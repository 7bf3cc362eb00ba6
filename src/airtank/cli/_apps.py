"""CLI of the review's applications (issue 7): ``brake``, ``recovery``, ``caes``.

Each command runs from options, from a TOML case file (``--case examples/brake-truck.toml``)
or from both (options override the case).  ``--json`` prints the result's ``to_dict()``
(SI, unit in the key).  Physics is imported inside the commands.
"""

from __future__ import annotations

from typing import Any

import typer

from airtank import params
from airtank.cli._common import emit_json, emit_table

_JSON = typer.Option(False, "--json", help="Print one JSON object (SI units, unit in the key).")
_CASE = typer.Option(None, "--case", help="TOML case file ([brake], [recovery] or [caes] table).")
_PATM = typer.Option(None, "--p-atm", help=params.get("p_atm").help)
_AMB = typer.Option(None, "--ambient", help="Ambient temperature, e.g. '20 degC' (default).")


def _kw(**opts: Any) -> dict[str, Any]:
    return {k: v for k, v in opts.items() if v is not None}


def _circuit(text: str) -> dict[str, Any]:
    from airtank.errors import InputError

    out: dict[str, Any] = {}
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        if "=" not in part:
            raise InputError(f"cannot read {part!r} in --circuit {text!r}: write key=value pairs, e.g. "
                             "'name=primary, reservoir=30 L, chambers=2 x 1.2 L'", param="circuit")
        k, v = (x.strip() for x in part.split("=", 1))
        if "=" in v:
            raise InputError(f"--circuit {text!r}: separate the key=value pairs with commas, e.g. "
                             "'name=primary, reservoir=30 L, chambers=2 x 1.2 L'", param="circuit")
        if k == "service":
            out[k] = v.lower() in ("1", "true", "yes")
        else:
            out[k] = v
    return out


def _notes(r: Any) -> None:
    """The assumptions (and limits such as a cycle rate that cannot be kept) below the table."""
    for a in getattr(r, "assumptions", None) or []:
        typer.echo(f"note: {a}")


def _bar_g(p: float, patm: float) -> str:
    return f"{(p - patm) / 1e5:.3f} bar(g)"


def register(app: typer.Typer) -> None:
    @app.command("brake")
    def brake_cmd(
        case: str = _CASE,
        circuit: list[str] = typer.Option(None, "--circuit", help="A circuit: 'name=primary, reservoir=30 L, "
                                          "chambers=2 x 1.2 L[, vehicle=trailer][, service=false]'; repeat."),
        supply: str = typer.Option(None, "--supply", help="Supply (wet) reservoir volume, e.g. '40 L'."),
        cut_out: str = typer.Option(None, "--cut-out", help="Governor cut-out pressure, e.g. '8.1 bar(g)'."),
        cut_in: str = typer.Option(None, "--cut-in", help="Governor cut-in pressure."),
        fad: str = typer.Option(None, "--fad", help="Compressor delivery, e.g. '350 L/min ANR' (a curve: case file)."),
        applications: int = typer.Option(None, "--applications", help="Number of full applications (default 8)."),
        p_start: str = typer.Option(None, "--p-start", help="Start pressure of the applications (default cut-out)."),
        p_secondary: str = typer.Option(None, "--p-secondary", help="Pressure for the secondary braking "
                                        "performance (ECE R13 check)."),
        brake_valve: str = typer.Option(None, "--brake-valve", help="Brake valve SPEC, e.g. 'C=2 dm3/(s*bar), b=0.3'."),
        feed_valve: str = typer.Option(None, "--feed-valve", help="Protection valve SPEC (a check valve)."),
        thermal: str = typer.Option(None, "--thermal", help="isothermal (default) | adiabatic | heat-transfer."),
        rewarm: bool = typer.Option(None, "--rewarm/--no-rewarm", help="Reservoirs back to ambient between applications."),
        application_time: str = typer.Option(None, "--application-time", help="Duration of each application "
                                             "(default: to equalisation; 5 s with heat transfer)."),
        charge_from: str = typer.Option(None, "--charge-from", help="Charging from (default 0 bar(g))."),
        charge_to: str = typer.Option(None, "--charge-to", help="Charging to (default cut-out)."),
        leak: str = typer.Option(None, "--leak", help="Leak as a component SPEC, e.g. 'd=0.3 mm, cd=0.6'."),
        leak_flow: str = typer.Option(None, "--leak-flow", help="Leak flow at cut-out, e.g. '2 L/min ANR'."),
        leak_time: str = typer.Option(None, "--leak-time", help="Leak-down test duration (default 5 min)."),
        leak_limit: str = typer.Option(None, "--leak-limit", help="Allowed drop (default 0.2 bar)."),
        ambient: str = _AMB,
        p_atm: str = _PATM,
        json_out: bool = _JSON,
    ) -> None:
        """Air-brake reservoirs: N applications, charging time, idle leak-down, FMVSS 121 / ECE R13 checks."""
        from airtank.apps.brake import brake, brake_case
        from airtank.errors import InputError

        comp = {"fad": fad} if fad is not None else None
        kw = _kw(circuits=[_circuit(t) for t in circuit] if circuit else None, supply=supply, cut_out=cut_out,
                 cut_in=cut_in, compressor=comp, applications=applications, p_start=p_start,
                 p_secondary=p_secondary, brake_valve=brake_valve, feed_valve=feed_valve, thermal=thermal,
                 rewarm=rewarm, application_time=application_time, charge_from=charge_from, charge_to=charge_to, leak=leak, leak_flow=leak_flow,
                 leak_time=leak_time, leak_limit=leak_limit, ambient=ambient, p_atm=p_atm)
        if case is not None:
            r = brake_case(case, **kw)
        else:
            if "circuits" not in kw:
                raise InputError("give --case FILE or at least one --circuit 'name=..., reservoir=..., "
                                 "chambers=...'", param="circuit")
            r = brake(**kw)
        if json_out:
            emit_json(r.to_dict())
            return
        patm = r.inputs["p_atm_Pa"]
        rows: list[tuple[str, str]] = []
        for ch in r.checks:
            verdict = "n/a" if ch["pass"] is None else ("PASS" if ch["pass"] else "FAIL")
            if ch["value"] is None:
                val = ch["note"]
            elif ch["unit"] == "Pa" and "leak" in ch["name"]:
                val = f"{ch['value'] / 1e5:.3f} bar (limit {ch['limit'] / 1e5:.3f} bar)"
            elif ch["unit"] == "Pa":
                val = f"{_bar_g(ch['value'], patm)} (limit {_bar_g(ch['limit'], patm)})"
            else:
                val = f"{ch['value']:.4g} {ch['unit']} (limit {ch['limit']:.4g})"
            rows.append((f"{verdict:4s} {ch['name']} [{ch['standard']}]", val))
        for cr in r.applications["circuits"]:
            ps = cr["p_Pa"]
            rows.append((f"{cr['name']} after 1/8 applications",
                         f"{_bar_g(ps[1], patm)} / {_bar_g(ps[8], patm)}"))
        rows.append(("first application: chambers at 90 %", f"{r.applications['t90_s'][0]:.3g} s"))
        if "charge" in r.charging:
            chg = r.charging["charge"]
            rows.append(("charging time", f"{chg['time_s']:.1f} s ({_bar_g(chg['p_from_Pa'], patm)} → "
                                          f"{_bar_g(chg['p_to_Pa'], patm)})"))
        emit_table(r.title or "airtank brake", rows)
        _notes(r)

    @app.command("recovery")
    def recovery_cmd(
        case: str = _CASE,
        bore: str = typer.Option(None, "--bore", help="Cylinder bore, e.g. '50 mm'."),
        rod: str = typer.Option(None, "--rod", help="Rod diameter, e.g. '20 mm'."),
        stroke: str = typer.Option(None, "--stroke", help="Stroke, e.g. '200 mm'."),
        p_extend: str = typer.Option(None, "--p-extend", help="Extend supply pressure, e.g. '6 bar(g)'."),
        p_retract: str = typer.Option(None, "--p-retract", help="Pressure the retract stroke needs (default p-extend)."),
        rate: str = typer.Option(None, "--rate", help="Cycle rate, e.g. '12/min'."),
        tank: str = typer.Option(None, "--tank", help="Recovery tank volume, e.g. '5 L' (0 = none)."),
        mode: str = typer.Option(None, "--mode", help="retract (default) | booster | collect."),
        booster_ratio: float = typer.Option(None, "--booster-ratio", help="Booster pressure ratio (≥ 1)."),
        booster_efficiency: float = typer.Option(None, "--booster-efficiency", help="Booster exergy efficiency (default 1)."),
        valve: str = typer.Option(None, "--valve", help="Valve SPEC between cylinder and tank."),
        dead_volume: str = typer.Option(None, "--dead-volume", help="Dead volume per chamber, e.g. '20 cm3'."),
        cycles: int = typer.Option(None, "--cycles", help="Number of cycles (default: until steady)."),
        thermal: str = typer.Option(None, "--thermal", help="isothermal (default) | adiabatic."),
        hours: str = typer.Option(None, "--hours", help="Operating hours per year, e.g. '4000 h'."),
        spc: str = typer.Option(None, "--spc", help="Specific energy of compressed air, e.g. '0.10 kWh/Nm3'."),
        price: str = typer.Option(None, "--price", help="Electricity price, e.g. '0.15 EUR/kWh'."),
        ambient: str = _AMB,
        p_atm: str = _PATM,
        json_out: bool = _JSON,
    ) -> None:
        """Exhaust-air recovery: tank pressure over cycles, air, energy and cost saved, cycle-time penalty."""
        from airtank.apps.recovery import recovery, recovery_case

        kw = _kw(bore=bore, rod=rod, stroke=stroke, p_extend=p_extend, p_retract=p_retract, rate=rate, tank=tank,
                 mode=mode, booster_ratio=booster_ratio, booster_efficiency=booster_efficiency, valve=valve,
                 dead_volume=dead_volume, cycles=cycles, thermal=thermal, hours=hours, spc=spc, price=price,
                 ambient=ambient, p_atm=p_atm)
        r = recovery_case(case, **kw) if case is not None else recovery(**kw)
        if json_out:
            emit_json(r.to_dict())
            return
        pc, py, tm = r.per_cycle, r.per_year, r.timing
        patm = r.inputs["p_atm_Pa"]
        rows = [("mode", r.mode),
                ("cycles run", f"{r.cycles['n']} ({'steady' if pc['steady'] else 'not settled'})"),
                ("tank pressure", _bar_g(pc["p_tank_Pa"], patm)),
                ("air saved per cycle", f"{pc['m_saved_kg'] * 1e3:.4g} g = {100 * pc['saved_fraction']:.1f} %"),
                ("exhaust into the tank", f"{100 * pc['recovered_fraction_of_exhaust']:.1f} %"),
                ("exhaust reused (saved)", f"{100 * pc['saved_fraction_of_exhaust']:.1f} %"),
                ("cycle-time penalty", f"{tm['penalty_s'] * 1e3:.1f} ms"),
                ("saved per year", f"{py['free_air_saved_normal_m3']:.4g} Nm3, {py['E_saved_kWh']:.4g} kWh"
                                   + (f", {py['cost_saved']:.4g} {py['currency']}" if py["currency"] else ""))]
        emit_table(r.title or "airtank recovery", rows)
        _notes(r)

    @app.command("caes")
    def caes_cmd(
        case: str = _CASE,
        volume: str = typer.Option(None, "--volume", help="Tank volume, e.g. '50 L'."),
        p_max: str = typer.Option(None, "--p-max", help="Charge to, e.g. '10 bar(g)'."),
        p_min: str = typer.Option(None, "--p-min", help="Discharge to, e.g. '2 bar(g)'."),
        compressor: str = typer.Option(None, "--compressor", help="isothermal | adiabatic (default) | staged."),
        stages: int = typer.Option(None, "--stages", help="Number of stages (staged compressor)."),
        compressor_efficiency: float = typer.Option(None, "--compressor-efficiency", help="vs the ideal process."),
        motor_efficiency: float = typer.Option(None, "--motor-efficiency", help="Compressor motor efficiency."),
        flow: str = typer.Option(None, "--flow", help="Compressor delivery, e.g. '200 L/min ANR'."),
        t_supply: str = typer.Option(None, "--t-supply", "--T-supply", help="Temperature of the air entering the tank."),
        thermal: str = typer.Option(None, "--thermal", help="Tank model charging/holding: heat-transfer (default) | "
                                    "isothermal | adiabatic."),
        thermal_discharge: str = typer.Option(None, "--thermal-discharge", help="Tank model discharging."),
        hold: str = typer.Option(None, "--hold", help="Storage time, e.g. '2 h'."),
        leak: str = typer.Option(None, "--leak", help="Leak SPEC during the hold."),
        expander: str = typer.Option(None, "--expander", help="Air motor inlet SPEC, e.g. 'C=0.5 dm3/(s*bar), b=0.3'."),
        expander_process: str = typer.Option(None, "--expander-process", help="adiabatic (default) | isothermal."),
        expander_efficiency: float = typer.Option(None, "--expander-efficiency", help="vs the ideal expansion."),
        generator_efficiency: float = typer.Option(None, "--generator-efficiency", help="Generator efficiency."),
        material: str = typer.Option(None, "--material", help="Tank material: steel | stainless | aluminium."),
        plant: str = typer.Option(None, "--plant", help="tank (small CAES, default) | cavern (large CAES: "
                                  "its parameters in the case file, e.g. examples/caes-huntorf.toml)."),
        mode: str = typer.Option(None, "--mode", help="Cavern plant: diabatic (fuel) | adiabatic (thermal store)."),
        charge_flow: str = typer.Option(None, "--charge-flow", help="Cavern: compressor mass flow, e.g. '108 kg/s'."),
        discharge_flow: str = typer.Option(None, "--discharge-flow", help="Cavern: turbine mass flow, e.g. '417 kg/s'."),
        p_turbine: str = typer.Option(None, "--p-turbine", help="Cavern: throttled turbine inlet, e.g. '46 bar(a)'."),
        p_lp: str = typer.Option(None, "--p-lp", help="Cavern: LP (reheat) turbine inlet, e.g. '11 bar(a)'."),
        t_hp: str = typer.Option(None, "--t-hp", "--T-hp", help="Cavern, diabatic: HP combustor outlet, e.g. '550 degC'."),
        t_lp: str = typer.Option(None, "--t-lp", "--T-lp", help="Cavern, diabatic: LP combustor outlet, e.g. '825 degC'."),
        recuperator: float = typer.Option(None, "--recuperator", help="Cavern, diabatic: recuperator effectiveness."),
        store_efficiency: float = typer.Option(None, "--store-efficiency", help="Cavern, adiabatic: thermal store."),
        turbine_efficiency: float = typer.Option(None, "--turbine-efficiency", help="Cavern: isentropic, per stage."),
        ambient: str = _AMB,
        p_atm: str = _PATM,
        json_out: bool = _JSON,
    ) -> None:
        """Small-scale CAES: charge, hold, discharge; round-trip efficiency, energy density, power."""
        from airtank.apps.caes import caes_case, run_table

        kw = _kw(volume=volume, p_max=p_max, p_min=p_min, compressor=compressor, stages=stages,
                 compressor_efficiency=compressor_efficiency, motor_efficiency=motor_efficiency, flow=flow,
                 T_supply=t_supply, thermal=thermal, thermal_discharge=thermal_discharge, hold=hold, leak=leak,
                 expander=expander, expander_process=expander_process, expander_efficiency=expander_efficiency,
                 generator_efficiency=generator_efficiency, material=material, plant=plant, mode=mode,
                 charge_flow=charge_flow, discharge_flow=discharge_flow, p_turbine=p_turbine, p_lp=p_lp,
                 T_hp=t_hp, T_lp=t_lp, recuperator=recuperator, store_efficiency=store_efficiency,
                 turbine_efficiency=turbine_efficiency, ambient=ambient, p_atm=p_atm)
        r = caes_case(case, **kw) if case is not None else run_table(kw, "the options")
        if json_out:
            emit_json(r.to_dict())
            return
        from airtank.apps.caes import CavernResult

        if isinstance(r, CavernResult):  # a cavern plant (issue 18)
            e, d, ch = r.efficiency, r.discharge, r.charge
            crow = [("round-trip efficiency", f"{100 * e['round_trip']:.1f} % ({e['basis'].split(':')[0]})"),
                    ("electricity in / out", f"{ch['E_in_J'] / 3.6e9:.5g} MWh / {d['E_out_J'] / 3.6e9:.5g} MWh "
                                             f"({e['electricity_in_per_out']:.3f} kWh per kWh out)"),
                    ("fuel heat", f"{d['Q_fuel_J'] / 3.6e9:.5g} MWh ({e['fuel_per_out']:.3f} kWh per kWh out, "
                                  f"heat rate {e['heat_rate_kJ_per_kWh']:.0f} kJ/kWh)"),
                    ("power in / out", f"{ch['P_in_mean_W'] / 1e6:.4g} MW / {d['P_out_mean_W'] / 1e6:.4g} MW"),
                    ("charge / discharge time", f"{ch['time_s'] / 3600:.4g} h / {d['time_s'] / 3600:.4g} h"),
                    ("air cycled", f"{d['m_out_kg'] / 1e6:.4g} kt"),
                    ("energy density", f"{r.density['E_kWh_per_m3']:.4g} kWh/m3 of cavern")]
            emit_table(r.title or "airtank caes (cavern)", crow)
            _notes(r)
            return
        d, ch = r.discharge, r.charge
        rows = [("round-trip efficiency", f"{100 * r.round_trip_efficiency:.1f} % (ideal references: adiabatic "
                                          f"{100 * r.limits['adiabatic']:.1f} %, isothermal 100 %)"),
                ("energy in / out", f"{ch['E_in_J'] / 1e3:.4g} kJ / {d['E_out_J'] / 1e3:.4g} kJ"),
                ("charge / discharge time", f"{ch['time_s']:.4g} s / {d['time_s']:.4g} s"),
                ("power mean / max", f"{d['P_mean_W']:.4g} W / {d['P_max_W']:.4g} W"),
                ("energy density", f"{r.density['E_kWh_per_m3']:.4g} kWh/m3, {r.density['E_Wh_per_kg']:.4g} Wh/kg")]
        if r.economics and "cost_per_kWh" in r.economics:
            rows.append(("cost per kWh", f"{r.economics['cost_per_kWh']:.4g} {r.economics['currency']}"))
        if r.round_trip_efficiency > r.limits["adiabatic"]:
            rows.insert(1, ("", "above the adiabatic reference: this machine (staged or cooled compression, "
                                "a tank warmed by its walls) keeps heat the reference loses"))
        emit_table(r.title or "airtank caes", rows)
        if r.limits.get("note"):
            typer.echo(f"note: references: {r.limits['note']}")
        _notes(r)
