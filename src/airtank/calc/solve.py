"""The calculators (issue 3) as functions: quantities in, one result dict out.

Each calculator takes its inputs by keyword as text with units (``demand="150 scf"``,
``p_start="7 bar(g)"``; ``None`` = not given) and returns the dict that ``airtank ...
--json`` prints: SI values with the unit in the key, plus what was solved for.  A sizing
calculator solves for the one quantity left out (``size general``: give two of
``volume``, ``dp``, ``demand``).  Free-air volumes and flows must name their reference
state (``Nm3``, ``scfm``, ``L/min ANR``, ``m3/min FAD``); results are free air at ``p_atm``
and ``temperature`` (``free_air_reference``).  A refused input raises
:class:`~airtank.errors.InputError` whose ``param`` is the keyword.

The CLI commands (``airtank size general ...``), the web app's calculator forms and
``kind = "calc"`` case files call these functions; their options, help texts and human
tables are described in :mod:`airtank.cases.calculators`.

>>> r = size_general(demand="10 m3 FAD", dp="1 bar")
>>> r["solved_for"], round(r["V_m3"], 4)
('volume', 10.1325)
>>> round(size_general(volume="10.1325 m3", dp="1 bar")["free_air_m3"], 6)
10.0
>>> size_general(dp="1 bar")
Traceback (most recent call last):
...
airtank.errors.InputError: give all but one of --volume, --dp, --demand (the missing one is solved for); missing --volume, --demand
"""

from __future__ import annotations

import math
from typing import Any

from airtank import params
from airtank.constants import KAPPA_AIR, R_AIR, RHO_NORMAL, RHO_SCF
from airtank.thermo import energy as en

from . import cylinders as cy
from . import indicators as ind
from . import leaks, sizing
from ._inputs import (
    above_atm,
    abs_pressure,
    add_cost,
    air_temperature,
    annual_hours,
    atm_pressure,
    choice,
    co2_intensity,
    cycle_rate,
    duration_of,
    electricity_price,
    free_air_reference,
    free_flow,
    free_volume,
    need,
    power_of,
    pressure_drop,
    quantity_of,
    refuse,
    solve_one,
    specific_power,
    volume_of,
)

__all__ = ["air_power", "cylinder", "energy_density", "energy_stored", "energy_usable", "humidity", "indicators", "inlet_savings", "leak_bag", "leak_cost", "leak_decay", "leak_orifice", "leak_timing", "leak_two_interval", "mass_balance", "savings", "size_bridging", "size_cycle", "size_dedicated", "size_general", "size_loadunload", "size_metered", "size_usable"]

_FT3 = 0.3048**3  #: [m³] (the CLI's scfm figure of the orifice estimate)


def size_general(
    *, demand: str | None = None, dp: str | None = None, volume: str | None = None,
    p_atm: str | None = None, temperature: str | None = None,
) -> dict[str, Any]:
    """General method: V = D·p_a/Δp (solve for V, Δp or D)."""
    pa, T = atm_pressure(p_atm), air_temperature(temperature)
    unknown = solve_one({"volume": volume, "dp": dp, "demand": demand})
    if unknown == "volume":
        D, d = free_volume(demand, "demand", pa, T), pressure_drop(dp)
        V = sizing.general_volume(D, d, pa)
    elif unknown == "dp":
        V, D = volume_of(volume), free_volume(demand, "demand", pa, T)
        d = sizing.general_dp(V, D, pa)
    else:
        V, d = volume_of(volume), pressure_drop(dp)
        D = sizing.general_free_air(V, d, pa)
    data = {"method": "general", "solved_for": unknown, "V_m3": V, "dp_Pa": d, "free_air_m3": D,
            "p_atm_Pa": pa, "free_air_reference": free_air_reference(pa, T)}
    return data


def size_dedicated(
    *, duration: str | None = None, flow: str | None = None, p_start: str | None = None,
    p_end: str | None = None, volume: str | None = None, p_atm: str | None = None,
    temperature: str | None = None,
) -> dict[str, Any]:
    """Dedicated storage: V = t·Q·p_a/(p_i − p_f) (solve for V, t or p_f)."""
    pa, T = atm_pressure(p_atm), air_temperature(temperature)
    q = free_flow(flow, "flow", pa, T)
    p1 = abs_pressure(p_start, "p_start", pa)
    unknown = solve_one({"volume": volume, "duration": duration, "p_end": p_end})
    if unknown == "volume":
        t, p2 = quantity_of(duration, "duration", "s", "2 min", nonnegative=True), abs_pressure(p_end, "p_end", pa)
        V = sizing.dedicated_volume(t, q, p1, p2, pa)
    elif unknown == "duration":
        V, p2 = volume_of(volume), abs_pressure(p_end, "p_end", pa)
        t = sizing.dedicated_duration(V, q, p1, p2, pa)
    else:
        V, t = volume_of(volume), quantity_of(duration, "duration", "s", "2 min", nonnegative=True)
        p2 = sizing.dedicated_pressure_end(V, t, q, p1, pa)
    data = {"method": "dedicated", "solved_for": unknown, "V_m3": V, "t_s": t, "q_free_m3_s": q,
            "p_start_Pa": p1, "p_end_Pa": p2, "free_air_m3": q * t, "p_atm_Pa": pa,
            "free_air_reference": free_air_reference(pa, T)}
    return data


def size_metered(
    *, duration: str | None = None, flow: str | None = None, metered_flow: str | None = None,
    p_start: str | None = None, p_end: str | None = None, volume: str | None = None,
    p_atm: str | None = None, temperature: str | None = None,
) -> dict[str, Any]:
    """Metered storage: V = t·(Q − q_m)·p_a/(p_i − p_f) (solve for V, t or p_f)."""
    pa, T = atm_pressure(p_atm), air_temperature(temperature)
    q = free_flow(flow, "flow", pa, T)
    qm = free_flow(metered_flow, "metered_flow", pa, T)
    net = sizing.metered_net_flow(q, qm)
    p1 = abs_pressure(p_start, "p_start", pa)
    unknown = solve_one({"volume": volume, "duration": duration, "p_end": p_end})
    if unknown == "volume":
        t, p2 = quantity_of(duration, "duration", "s", "2 min", nonnegative=True), abs_pressure(p_end, "p_end", pa)
        V = sizing.metered_volume(t, q, qm, p1, p2, pa)
    elif unknown == "duration":
        V, p2 = volume_of(volume), abs_pressure(p_end, "p_end", pa)
        t = sizing.dedicated_duration(V, net, p1, p2, pa)
    else:
        V, t = volume_of(volume), quantity_of(duration, "duration", "s", "2 min", nonnegative=True)
        p2 = sizing.dedicated_pressure_end(V, t, net, p1, pa)
    data = {"method": "metered", "solved_for": unknown, "V_m3": V, "t_s": t, "q_free_m3_s": q,
            "q_metered_free_m3_s": qm, "p_start_Pa": p1, "p_end_Pa": p2, "free_air_m3": net * t,
            "p_atm_Pa": pa, "free_air_reference": free_air_reference(pa, T)}
    return data


def size_bridging(
    *, distance: str | None = None, velocity: str | None = None, flow: str | None = None,
    dp: str | None = None, volume: str | None = None, p_atm: str | None = None,
    temperature: str | None = None,
) -> dict[str, Any]:
    """Bridging a compressor's reaction delay: V = (L/v)·Q·p_a/Δp (solve for V or Δp)."""
    pa, T = atm_pressure(p_atm), air_temperature(temperature)
    L = quantity_of(distance, "distance", "m", "100 m", nonnegative=True)
    v = quantity_of(velocity, "velocity", "m/s", "10 m/s", positive=True)
    q = free_flow(flow, "flow", pa, T)
    unknown = solve_one({"volume": volume, "dp": dp})
    if unknown == "volume":
        d = pressure_drop(dp)
        V = sizing.bridging_volume(L, v, q, d, pa)
    else:
        V = volume_of(volume)
        d = sizing.general_dp(V, q * L / v, pa)
    data = {"method": "bridging", "solved_for": unknown, "V_m3": V, "t_s": L / v, "q_free_m3_s": q,
            "dp_Pa": d, "free_air_m3": q * L / v, "p_atm_Pa": pa, "free_air_reference": free_air_reference(pa, T)}
    return data


def size_cycle(
    *, capacity: str | None = None, dp: str | None = None, load_time: str | None = None,
    unload_time: str | None = None, volume: str | None = None, demand: str | None = None,
    p_atm: str | None = None, temperature: str | None = None,
) -> dict[str, Any]:
    """Compressor cycle: receiver and demand from load/unload times, or the cycle of a receiver."""
    pa, T = atm_pressure(p_atm), air_temperature(temperature)
    qc, d = free_flow(capacity, "capacity", pa, T), pressure_drop(dp)
    if volume is not None or demand is not None:
        if load_time is not None or unload_time is not None:
            raise refuse("give either --load-time/--unload-time (to find the receiver) or "
                         "--volume/--demand (to predict the cycle), not both", "volume")
        V, qd = volume_of(volume), free_flow(demand, "demand", pa, T)
        tl, tu = sizing.cycle_times(V, qc, qd, d, pa)
        solved = "cycle"
    else:
        tl, tu = duration_of(load_time, "load_time"), duration_of(unload_time, "unload_time")
        V, qd = sizing.cycle_receiver(qc, tl, tu, d, pa)
        solved = "volume"
    data = {"method": "cycle", "solved_for": solved, "V_m3": V, "q_free_m3_s": qd, "q_capacity_free_m3_s": qc,
            "t_load_s": tl, "t_unload_s": tu, "t_s": tl + tu, "cycles_per_h": 3600.0 / (tl + tu),
            "load_fraction": tl / (tl + tu), "dp_Pa": d, "p_atm_Pa": pa, "free_air_reference": free_air_reference(pa, T)}
    return data


def size_loadunload(
    *, capacity: str | None = None, demand: str | None = None, cycles: str | None = None,
    p_max: str | None = None, p_min: str | None = None, volume: str | None = None,
    p_atm: str | None = None, temperature: str | None = None,
) -> dict[str, Any]:
    """Review eq. (1): V = p_a·q_c·(σ − σ²)/(f_c·(p_max − p_min)), σ = q_r/q_c."""
    pa, T = atm_pressure(p_atm), air_temperature(temperature)
    qc, qr = free_flow(capacity, "capacity", pa, T), free_flow(demand, "demand", pa, T)
    p1, p2 = abs_pressure(p_max, "p_max", pa, "8 bar(g)"), abs_pressure(p_min, "p_min", pa)
    unknown = solve_one({"volume": volume, "cycles": cycles})
    if unknown == "volume":
        f = cycle_rate(cycles, "cycles")
        V = sizing.loadunload_volume(qc, qr, f, p1, p2, pa)
    else:
        V = volume_of(volume)
        f = sizing.loadunload_cycles(V, qc, qr, p1, p2, pa)
    tl, tu = sizing.cycle_times(V, qc, qr, p1 - p2, pa)
    data = {"method": "loadunload", "solved_for": unknown, "V_m3": V, "cycles_per_h": f * 3600.0,
            "sigma": qr / qc, "q_free_m3_s": qr, "q_capacity_free_m3_s": qc, "t_load_s": tl,
            "t_unload_s": tu, "p_max_Pa": p1, "p_min_Pa": p2, "p_atm_Pa": pa, "free_air_reference": free_air_reference(pa, T)}
    return data


def size_usable(
    *, volume: str | None = None, p_start: str | None = None, p_end: str | None = None,
    p_atm: str | None = None, temperature: str | None = None,
) -> dict[str, Any]:
    """Usable capacity: free air released between two pressures, D = V·(p1 − p2)/p_a."""
    pa, T = atm_pressure(p_atm), air_temperature(temperature)
    V, p1, p2 = volume_of(volume), abs_pressure(p_start, "p_start", pa), abs_pressure(p_end, "p_end", pa, "5 bar(g)")
    D = sizing.usable_free_air(V, p1, p2, pa)
    data = {"V_m3": V, "free_air_m3": D, "m_kg": D * pa / (R_AIR * T), "p_start_Pa": p1, "p_end_Pa": p2,
            "E_J": en.usable_energy(V, p1, p2, pa, "isothermal", T), "p_atm_Pa": pa,
            "free_air_reference": free_air_reference(pa, T)}
    return data


def leak_decay(
    *, volume: str | None = None, p_start: str | None = None, p_end: str | None = None,
    duration: str | None = None, n: float = 1.0, factor: float = 1.0, spc: str | None = None,
    hours: str | None = None, rate: str | None = None, ei: str | None = None,
    p_atm: str | None = None, temperature: str | None = None,
) -> dict[str, Any]:
    """Pressure-decay test (review eqs. 18, 25): q_L = k·V·(p1 − p2)/(n·p_a·t)."""
    pa, T = atm_pressure(p_atm), air_temperature(temperature)
    V, t = volume_of(volume), duration_of(duration, "duration")
    p1, p2 = abs_pressure(p_start, "p_start", pa), abs_pressure(p_end, "p_end", pa, "5 bar(g)")
    q = leaks.decay_leak(V, p1, p2, t, pa, n, factor)
    data = {"method": "decay", "q_free_m3_s": q, "V_m3": V, "t_s": t, "p_start_Pa": p1, "p_end_Pa": p2,
            "n": n, "factor": factor, "p_atm_Pa": pa, "free_air_reference": free_air_reference(pa, T)}
    add_cost(data, data["q_free_m3_s"], spc, hours, rate, ei, pa, T)
    return data


def leak_timing(
    *, load_time: str | None = None, unload_time: str | None = None, capacity: str | None = None,
    spc: str | None = None, hours: str | None = None, rate: str | None = None,
    ei: str | None = None, p_atm: str | None = None, temperature: str | None = None,
) -> dict[str, Any]:
    """Load/unload timing test with no demand: leakage = T/(T + t)."""
    pa, T = atm_pressure(p_atm), air_temperature(temperature)
    tl = duration_of(load_time, "load_time")
    tu = quantity_of(need(unload_time, "unload_time", "60 s"), "unload_time", "s", "60 s", nonnegative=True)
    qc = None if capacity is None else free_flow(capacity, "capacity", pa, T)
    share, q = leaks.timing_leak(tl, tu, qc)
    data = {"method": "timing", "leak_fraction": share, "q_free_m3_s": q, "t_load_s": tl, "t_unload_s": tu,
            "p_atm_Pa": pa, "free_air_reference": free_air_reference(pa, T)}
    add_cost(data, data["q_free_m3_s"], spc, hours, rate, ei, pa, T)
    return data


def leak_two_interval(
    *, reference_flow: str | None = None, p_start1: str | None = None, p_end1: str | None = None,
    duration1: str | None = None, p_start2: str | None = None, p_end2: str | None = None,
    duration2: str | None = None, method: str = "log", volume: str | None = None, n: float = 1.0,
    spc: str | None = None, hours: str | None = None, rate: str | None = None,
    ei: str | None = None, p_atm: str | None = None, temperature: str | None = None,
) -> dict[str, Any]:
    """The review's two-interval leak measurement (eqs. 28-32 log, 33-35 linear)."""
    pa, T = atm_pressure(p_atm), air_temperature(temperature)
    choice(method, ("log", "linear"), "method")
    q_ref = free_flow(reference_flow, "reference_flow", pa, T)
    a = (abs_pressure(p_start1, "p_start1", pa), abs_pressure(p_end1, "p_end1", pa), duration_of(duration1, "duration1"))
    b = (abs_pressure(p_start2, "p_start2", pa), abs_pressure(p_end2, "p_end2", pa), duration_of(duration2, "duration2"))
    for k, (lo, nm) in enumerate(((a[1], "p_end1"), (b[1], "p_end2"))):
        if lo < pa:
            raise refuse(f"the end pressure of interval {k + 1}, {lo / 1e5:.6g} bar(a), is below the "
                         f"atmospheric pressure {pa / 1e5:.6g} bar(a): a leak cannot empty the volume "
                         "below it; check gauge/absolute", nm)
    fn = leaks.two_interval_log if method == "log" else leaks.two_interval_linear
    q = fn(q_ref, *a, *b)
    data = {"method": f"two-interval-{method}", "q_free_m3_s": q, "q_reference_free_m3_s": q_ref,
            "p_atm_Pa": pa, "free_air_reference": free_air_reference(pa, T)}
    if volume is not None:
        # eq. (30): volume flow at the tank pressure; as free air at the start of interval 1
        qv = leaks.log_decay_flow(volume_of(volume), a[0], a[1], a[2], n)
        data.update({"q_eq30_m3_s": qv, "q_eq30_free_m3_s": qv * a[0] / pa})
    add_cost(data, data["q_free_m3_s"], spc, hours, rate, ei, pa, T)
    return data


def leak_orifice(
    *, diameter: str | None = None, pressure: str | None = None, cd: float = 1.0, count: int = 1,
    spc: str | None = None, hours: str | None = None, rate: str | None = None,
    ei: str | None = None, p_atm: str | None = None, temperature: str | None = None,
) -> dict[str, Any]:
    """Orifice estimate: isentropic nozzle flow × C_d (choked or subsonic)."""
    pa, T = atm_pressure(p_atm), air_temperature(temperature)
    d = quantity_of(diameter, "diameter", "m", "3 mm", positive=True)
    p = abs_pressure(pressure, "pressure", pa, "100 psig")
    if count < 1:
        raise refuse(f"--count must be at least 1, got {count}", "count")
    qm = count * leaks.orifice_leak(d, p, cd, T, pa)
    data = {"method": "orifice", "qm_kg_s": qm, "q_free_m3_s": qm * R_AIR * T / pa,
            "scfm": qm / RHO_SCF / _FT3 * 60.0, "q_normal_m3_s": qm / RHO_NORMAL,
            "diameter_m": d, "p_Pa": p, "cd": cd, "count": count, "T_K": T, "p_atm_Pa": pa,
            "free_air_reference": free_air_reference(pa, T)}
    add_cost(data, data["q_free_m3_s"], spc, hours, rate, ei, pa, T)
    return data


def leak_bag(
    *, fill_time: str | None = None, volume: str | None = None, diameter: str | None = None,
    height: str | None = None, count: int = 1, spc: str | None = None, hours: str | None = None,
    rate: str | None = None, ei: str | None = None, p_atm: str | None = None,
    temperature: str | None = None,
) -> dict[str, Any]:
    """Bag test: leak flow = bag volume / fill time (free air at the site)."""
    pa, T = atm_pressure(p_atm), air_temperature(temperature)
    if volume is not None:
        if diameter is not None or height is not None:
            raise refuse("give either --volume or --diameter and --height, not both", "volume")
        Vb = volume_of(volume)
    else:
        dd = quantity_of(diameter, "diameter", "m", "10 in", positive=True)
        hh = quantity_of(height, "height", "m", "20 in", positive=True)
        Vb = math.pi / 4 * dd * dd * hh
    if count < 1:
        raise refuse(f"--count must be at least 1, got {count}", "count")
    q = leaks.bag_leak(Vb, duration_of(fill_time, "fill_time"), count)
    data = {"method": "bag", "q_free_m3_s": q, "V_m3": Vb, "count": count, "p_atm_Pa": pa,
            "free_air_reference": free_air_reference(pa, T)}
    add_cost(data, data["q_free_m3_s"], spc, hours, rate, ei, pa, T)
    return data


def leak_cost(
    *, flow: str | None = None, spc: str | None = None, hours: str | None = None,
    rate: str | None = None, ei: str | None = None, p_atm: str | None = None,
    temperature: str | None = None,
) -> dict[str, Any]:
    """Leak power, annual energy, cost and CO2 (review eqs. 19-22, CO2 tied to the leak flow)."""
    pa, T = atm_pressure(p_atm), air_temperature(temperature)
    q = free_flow(flow, "flow", pa, T)
    s = specific_power(spc, pa, T)
    price, cur = electricity_price(rate)
    r = leaks.leak_cost(q, s, annual_hours(hours), price, co2_intensity(ei))
    data = {"q_free_m3_s": q, "spc_J_per_m3": s, **r, "currency": cur, "p_atm_Pa": pa,
            "free_air_reference": free_air_reference(pa, T)}
    return data


def energy_stored(
    *, volume: str | None = None, pressure: str | None = None, gas: str = "ideal",
    p_atm: str | None = None, temperature: str | None = None,
) -> dict[str, Any]:
    """Energy in a charged tank: exergy (E_J) and the review's gas-volume figures (eqs. 88, 90)."""
    pa, T = atm_pressure(p_atm), air_temperature(temperature)
    choice(gas, ("ideal", "real"), "gas")
    V, p = volume_of(volume), abs_pressure(pressure, "pressure", pa)
    above_atm(p, pa, "pressure", "tank pressure", "300 bar(g)")
    X = en.tank_exergy(V, p, T, pa, gas)
    ad = en.usable_energy(V, p, pa, pa, "adiabatic", T, "ideal") if gas == "ideal" else None
    data = {"V_m3": V, "p_Pa": p, "T_K": T, "gas": gas, "E_J": X,
            "E_isothermal_discharge_J": X, "E_adiabatic_discharge_J": ad,
            "E_gas_volume_adiabatic_expansion_J": en.expansion_work(V, p, pa, "adiabatic"),
            "E_gas_volume_adiabatic_compression_J": en.compression_work(V, pa, p, "adiabatic"),
            "E_charge_isothermal_J": en.charge_work(V, pa, p, pa, "isothermal"),
            "E_charge_adiabatic_J": en.charge_work(V, pa, p, pa, "adiabatic"),
            "m_kg": p * V / (R_AIR * T), "p_atm_Pa": pa,
            "note": ("E_J is the exergy of the tank contents (most work from discharging it to "
                     "p_atm at ambient temperature); the gas-volume figures are the review's eqs. "
                     "(90)·V and (88) with V the tank volume")}
    if gas == "real":
        data["m_kg"] = _real_mass(V, p, T)
        data["E_charge_isothermal_J"] = X - float(en.tank_exergy(V, pa, T, pa, "real"))
        data["E_charge_adiabatic_J"] = None
    return data


def energy_usable(
    *, volume: str | None = None, p_start: str | None = None, p_end: str | None = None,
    process: str = "isothermal", regulated: bool = False, gas: str = "ideal",
    p_atm: str | None = None, temperature: str | None = None,
) -> dict[str, Any]:
    """Usable energy of a tank whose pressure falls from --p-start to --p-end."""
    pa, T = atm_pressure(p_atm), air_temperature(temperature)
    choice(process, ("isothermal", "adiabatic"), "process")
    choice(gas, ("ideal", "real"), "gas")
    V, p1 = volume_of(volume), abs_pressure(p_start, "p_start", pa)
    above_atm(p1, pa, "p_start", "start pressure", "300 bar(g)")
    p2 = pa if p_end is None else abs_pressure(p_end, "p_end", pa, "6 bar(g)")
    if regulated:
        if process != "isothermal" or gas != "ideal":
            raise refuse("--regulated is computed for an isothermal ideal-gas tank only", "regulated")
        E = en.regulated_energy(V, p1, p2, pa)
    else:
        E = en.usable_energy(V, p1, p2, pa, process, T, gas)
    data = {"V_m3": V, "p_start_Pa": p1, "p_end_Pa": p2, "process": process, "gas": gas,
            "regulated": regulated, "E_J": E, "E_J_per_m3": E / V,
            "free_air_m3": _delivered_mass(V, p1, p2, T, pa, process, gas) * R_AIR * T / pa,
            "p_atm_Pa": pa, "free_air_reference": free_air_reference(pa, T)}
    return data


def energy_density(
    *, pressure: str | None = None, p_end: str | None = None, process: str = "isothermal",
    material: str = "steel", stress: str | None = None, material_density: str | None = None,
    aspect: float = 3.0, gas: str = "ideal", form: str = "tank", p_atm: str | None = None,
    temperature: str | None = None,
) -> dict[str, Any]:
    """Energy density per volume and per tank mass, compared with batteries and fuels."""
    pa, T = atm_pressure(p_atm), air_temperature(temperature)
    choice(process, ("isothermal", "adiabatic"), "process")
    choice(gas, ("ideal", "real"), "gas")
    choice(form, ("tank", "review"), "form")
    if form == "review":
        return _density_review(pressure, p_end, process, gas, pa, T)
    p = abs_pressure(pressure, "pressure", pa, "300 bar(g)")
    above_atm(p, pa, "pressure", "charged pressure", "300 bar(g)")
    pe = None if p_end is None else abs_pressure(p_end, "p_end", pa, "6 bar(g)")
    sig = None if stress is None else quantity_of(stress, "stress", "Pa", "300 MPa", positive=True)
    rho = None if material_density is None else quantity_of(material_density, "material_density", "kg/m^3", "1600 kg/m3", positive=True)
    r = en.energy_density(p, pe, pa, process, T, gas, material, aspect, rho, sig)
    data = {"p_Pa": p, "p_end_Pa": pa if pe is None else pe, "process": process, "gas": gas,
            "material": material if sig is None and rho is None else "custom", **r,
            "comparison": {k: {"E_J_per_kg": v[0], "E_J_per_m3": v[1], "source": v[2]}
                           for k, v in en.COMPARISON.items()},
            "material_source": (en.MATERIALS.get(material, (0, 0, "user input"))[2] if sig is None and rho is None
                                else f"allowable stress: {'user input' if sig is not None else material}, "
                                     f"density: {'user input' if rho is not None else material}")}
    return data


def _density_review(pressure: str | None, p_end: str | None, process: str, gas: str, pa: float,
                    T: float) -> dict[str, Any]:
    """Review eqs. (90)-(92) literally: the adiabatic expansion work of a gas volume per m³."""
    if process != "isothermal" or gas != "ideal":
        raise refuse("--form review is the review's eq. (90) (adiabatic expansion of a gas volume, ideal gas, "
                     "kappa = 1.4): drop --process and --gas", "form")
    p = abs_pressure(pressure, "pressure", pa, "300 bar(g)")
    above_atm(p, pa, "pressure", "charged pressure", "300 bar(g)")
    E90 = float(en.expansion_work(1.0, p, pa, "adiabatic"))
    data: dict[str, Any] = {"p_Pa": p, "form": "review", "E_J_per_m3": E90, "E_eq90_J_per_m3": E90,
                            "E_tank_exergy_J_per_m3": float(en.tank_exergy(1.0, p, T, pa, "ideal")),
                            "E_tank_adiabatic_J_per_m3": float(en.usable_energy(1.0, p, pa, pa, "adiabatic", T, "ideal")),
                            "p_atm_Pa": pa,
                            "note": "E_J_per_m3 is the review's eq. (90): the adiabatic expansion work of a gas "
                                    "volume at p, as if all of it left at p; a tank whose pressure falls delivers "
                                    "E_tank_exergy_J_per_m3 (isothermal) or E_tank_adiabatic_J_per_m3 "
                                    "(REFERENCE.md §7 item 7)"}
    if p_end is not None:
        po = abs_pressure(p_end, "p_end", pa, "6 bar(g)")
        E91 = float(en.expansion_work(1.0, po, pa, "adiabatic")) if po > pa else 0.0
        data.update({"p_end_Pa": po, "E_eq91_J_per_m3": E91, "E_eq92_J_per_m3": E90 - E91,
                     "E_J_per_m3": E90 - E91})
    return data


def indicators(
    *, power: str | None = None, flow: str | None = None, pressure: str | None = None,
    hours: str | None = None, rate: str | None = None, ei: str | None = None,
    load_fraction: float | None = None, unloaded_power: float = 0.3, p_atm: str | None = None,
    temperature: str | None = None,
) -> dict[str, Any]:
    """Energy indicators: SPC (eq. 8), isothermal air power (7), annual energy, cost, CO2 (10-12)."""
    pa, T = atm_pressure(p_atm), air_temperature(temperature)
    P = power_of(power)
    q = free_flow(flow, "flow", pa, T)
    qm = q * pa / (R_AIR * T)
    spc = ind.specific_power(P, q)
    spc_n = P / (qm / RHO_NORMAL)
    data: dict[str, Any] = {"P_W": P, "q_free_m3_s": q, "qm_kg_s": qm, "spc_J_per_m3": spc,
                            "spc_kWh_per_m3": spc / 3.6e6, "spc_kWh_per_Nm3": spc_n / 3.6e6,
                            "spc_kW_per_scfm": ind.spc_kw_per_scfm(spc_n),
                            "cer_kg_per_m3": ind.co2_emission_ratio(spc, co2_intensity(ei)),
                            "p_atm_Pa": pa, "free_air_reference": free_air_reference(pa, T)}
    if pressure is not None:
        p = abs_pressure(pressure, "pressure", pa)
        above_atm(p, pa, "pressure", "discharge pressure", "7 bar(g)")
        Piso = ind.isothermal_air_power(q, p, pa)
        if Piso > P:  # a physical bound: no compressor beats the isothermal (reversible) work
            raise refuse(f"the isothermal air power of {flow} compressed to {pressure} is {Piso / 1e3:.4g} kW, "
                         f"more than the input power {P / 1e3:.4g} kW (isothermal efficiency "
                         f"{100 * Piso / P:.0f} % > 100 %): check --power (the compressor's input power), "
                         "--flow and --pressure", "power")
        data.update({"p_Pa": p, "P_isothermal_W": Piso, "isothermal_efficiency": Piso / P if P > 0 else None,
                     "P_adiabatic_W": ind.adiabatic_air_power(q, p, pa)})
    if hours is None:
        for name, v in (("rate", rate), ("load_fraction", load_fraction)):
            if v is not None:
                raise refuse(f"--{name.replace('_', '-')} needs --hours (operating hours per year) to give a "
                             "yearly energy and cost", "hours")
    if hours is not None:
        H = annual_hours(hours)
        price, cur = electricity_price(rate)
        if load_fraction is not None:
            oc = ind.operating_cost(P, H, price, load_fraction, unloaded_power)
            E = oc["energy_kWh_per_year"]
            data.update({k: v for k, v in oc.items() if k not in ("energy_kWh_per_year", "cost_per_year")})
        else:
            E = ind.annual_energy(P, H)
        data.update({"hours_per_year": H, "energy_kWh_per_year": E, "cost_per_year": ind.annual_cost(E, price),
                     "co2_kg_per_year": ind.annual_co2(E, co2_intensity(ei)), "currency": cur})
    return data


def savings(
    *, power: str | None = None, p_old: str | None = None, p_new: str | None = None,
    hours: str | None = None, rate: str | None = None, ei: str | None = None, n: float = 1.4,
    p_atm: str | None = None, temperature: str | None = None,
) -> dict[str, Any]:
    """Savings from a lower discharge pressure (polytropic power ratio; review ERR eq. 93)."""
    pa = atm_pressure(p_atm)
    air_temperature(temperature)  # not used here, but refused when malformed (as by every calculator)
    P = power_of(power)
    p0, p1 = abs_pressure(p_old, "p_old", pa), abs_pressure(p_new, "p_new", pa, "6 bar(g)")
    if p1 >= p0:
        raise refuse("--p-new is not below --p-old: a pressure reduction saves energy only when the new "
                     "pressure is lower", "p_new")
    price, cur = electricity_price(rate)
    r = ind.pressure_reduction_savings(P, p1, p0, annual_hours(need(hours, "hours", "8760 h")), price, pa, n, co2_intensity(ei))
    data = {**r, "P_old_W": P, "p_old_Pa": p0, "p_new_Pa": p1, "n": n, "currency": cur,
            "err": ind.energy_reduction_rate(p1, p0, pa) if n == 1.4 else r["fraction_saved"], "p_atm_Pa": pa}
    return data


def cylinder(
    *, bore: str | None = None, rod: str | None = None, stroke: str | None = None,
    p_extend: str | None = None, p_retract: str | None = None, rate: str | None = None,
    single_acting: bool = False, dead_volume: str | None = None, spc: str | None = None,
    hours: str | None = None, rate_price: str | None = None, ei: str | None = None,
    p_atm: str | None = None, temperature: str | None = None,
) -> dict[str, Any]:
    """Cylinder air consumption (review eq. 36, cycles multiply) and energy (eqs. 37-38)."""
    pa, T = atm_pressure(p_atm), air_temperature(temperature)
    D = quantity_of(bore, "bore", "m", "50 mm", positive=True)
    d = quantity_of(need(rod, "rod", "20 mm"), "rod", "m", "20 mm", nonnegative=True)
    s = quantity_of(stroke, "stroke", "m", "200 mm", positive=True)
    pe = abs_pressure(p_extend, "p_extend", pa, "6 bar(g)")
    pr = None if p_retract is None else abs_pressure(p_retract, "p_retract", pa, "3 bar(g)")
    if single_acting and pr is not None:
        raise refuse("--p-retract has no meaning with --single-acting (a spring retracts the piston): "
                     "drop one of them", "p_retract")
    n = None if rate is None else cycle_rate(rate, "rate", "10/min")
    V0 = 0.0 if dead_volume is None else quantity_of(dead_volume, "dead_volume", "m^3", "5 cm3", nonnegative=True)
    air = cy.cylinder_air(D, d, s, pe, pr, n, pa, not single_acting, V0)
    en = cy.cylinder_energy(D, d, s, pe, pr, n, pa, not single_acting, V0)
    data: dict[str, Any] = {**air, **en, "p_extend_Pa": pe, "p_retract_Pa": pe if pr is None else pr,
                            "double_acting": not single_acting, "p_atm_Pa": pa,
                            "free_air_reference": free_air_reference(pa, T)}
    if pr is not None and not single_acting:
        a, e = cy.retract_reduction(pr, pe, pa)
        data.update({"retract_air_saving": a, "retract_energy_saving": e})
    cost: dict[str, Any] = {}
    add_cost(cost, data.get("q_free_m3_s"), spc, hours, rate_price, ei, pa, T, need="rate")
    if "P_W" in cost:  # keep P_W for the air power drawn from the receiver (eq. 37 × rate)
        cost["P_compressor_W"] = cost.pop("P_W")
    data.update(cost)
    return data


def _delivered_mass(V: float, p1: float, p2: float, T: float, pa: float, process: str, gas: str) -> float:
    """Air mass [kg] leaving a rigid tank while its pressure falls from p1 to p2: at constant
    temperature, or along the isentrope from (p1, T) for an adiabatic tank."""
    if gas == "ideal":
        m1 = p1 * V / (R_AIR * T)
        return m1 * (1.0 - (p2 / p1 if process == "isothermal" else (p2 / p1) ** (1.0 / KAPPA_AIR)))
    from .._extras import require

    CP = require("CoolProp.CoolProp", extra="real", what="gas='real'", param="gas")

    st = CP.AbstractState("HEOS", "Air")
    st.update(CP.PT_INPUTS, p1, T)
    rho1, s1 = st.rhomass(), st.smass()
    if process == "isothermal":
        st.update(CP.PT_INPUTS, p2, T)
    else:
        st.update(CP.PSmass_INPUTS, p2, s1)
    return float((rho1 - st.rhomass()) * V)


def _real_mass(V: float, p: float, T: float) -> float:
    from .._extras import require

    CP = require("CoolProp.CoolProp", extra="real", what="gas='real'", param="gas")

    st = CP.AbstractState("HEOS", "Air")
    st.update(CP.PT_INPUTS, p, T)
    return float(st.rhomass() * V)


def mass_balance(
    *, volume: str | None = None, p_start: str | None = None, t_start: str | None = None,
    p_end: str | None = None, t_end: str | None = None, p_atm: str | None = None,
    temperature: str | None = None,
) -> dict[str, Any]:
    """Review eq. (6): mass change of a tank between two states, dm = V/R (p2/T2 - p1/T1)."""
    pa, T = atm_pressure(p_atm), air_temperature(temperature)
    V = volume_of(volume)
    p1, p2 = abs_pressure(p_start, "p_start", pa), abs_pressure(p_end, "p_end", pa, "6 bar(g)")
    T1 = T if t_start is None else float(params.parse("ambient", t_start, param="t_start"))
    T2 = T1 if t_end is None else float(params.parse("ambient", t_end, param="t_end"))
    dm = float(sizing.mass_change(V, p1, T1, p2, T2))
    return {"V_m3": V, "p_start_Pa": p1, "T_start_K": T1, "p_end_Pa": p2, "T_end_K": T2, "dm_kg": dm,
            "m_start_kg": p1 * V / (R_AIR * T1), "m_end_kg": p2 * V / (R_AIR * T2),
            "free_air_m3": dm * R_AIR * T / pa, "p_atm_Pa": pa, "free_air_reference": free_air_reference(pa, T)}


def air_power(
    *, flow: str | None = None, pressure: str | None = None, form: str = "free-air",
    p_atm: str | None = None, temperature: str | None = None,
) -> dict[str, Any]:
    """Review eq. (7): isothermal power of a flow of compressed air, P = q p ln(p/p_a)."""
    pa, T = atm_pressure(p_atm), air_temperature(temperature)
    choice(form, ("free-air", "review"), "form")
    p = abs_pressure(pressure, "pressure", pa)
    above_atm(p, pa, "pressure", "line pressure", "7 bar(g)")
    if form == "review":
        q_line = quantity_of(flow, "flow", "m^3/s", "1 m3/min", nonnegative=True)
        q = q_line * p / pa
        P = float(ind.isothermal_air_power_review(q_line, p, pa))
    else:
        q = free_flow(flow, "flow", pa, T)
        q_line = q * pa / p
        P = float(ind.isothermal_air_power(q, p, pa))
    return {"form": form, "P_isothermal_W": P, "P_adiabatic_W": float(ind.adiabatic_air_power(q, p, pa)),
            "q_free_m3_s": q, "q_line_m3_s": q_line, "qm_kg_s": q * pa / (R_AIR * T), "p_Pa": p,
            "p_atm_Pa": pa, "free_air_reference": free_air_reference(pa, T),
            "note": ("--flow read as the volume flow at the line pressure (the review's q_r)" if form == "review"
                     else "--flow read as free air (its reference state named); the review's eq. (7) takes the "
                          "flow at line pressure: --form review")}


def inlet_savings(
    *, power: str | None = None, t_old: str | None = None, t_new: str | None = None,
    hours: str | None = None, rate: str | None = None, ei: str | None = None,
    p_atm: str | None = None, temperature: str | None = None,
) -> dict[str, Any]:
    """Savings from a cooler compressor intake for the same delivered air (P proportional to T_in)."""
    pa = atm_pressure(p_atm)
    air_temperature(temperature)  # refused when malformed, as by every calculator
    P = power_of(power)
    T0 = float(params.parse("ambient", need(t_old, "t_old", "35 degC"), param="t_old"))
    T1 = float(params.parse("ambient", need(t_new, "t_new", "25 degC"), param="t_new"))
    if T1 >= T0:
        raise refuse("--t-new is not below --t-old: a cooler intake saves energy only when it is cooler", "t_new")
    f = float(ind.inlet_temperature_savings(T0, T1))
    rel_T = (T0 - T1) / T0
    data: dict[str, Any] = {"P_old_W": P, "P_W": P * (1 - f), "P_saved_W": P * f, "fraction_saved": f,
                            "T_old_K": T0, "T_new_K": T1, "temperature_reduction_fraction": rel_T,
                            "saving_per_K": 1.0 / T0, "review_rule_fraction": 3.0 * rel_T, "p_atm_Pa": pa,
                            "note": "compression work at a given pressure ratio is proportional to the absolute "
                                    "intake temperature: a 1 % lower T saves 1 % (about 1 % per 3 K); "
                                    "review_rule_fraction is the review's §1 '1 % lower inlet temperature "
                                    "saves 3 %' for comparison"}
    if hours is not None:
        price, cur = electricity_price(rate)
        E = float(ind.annual_energy(P * f, annual_hours(hours)))
        data.update({"hours_per_year": annual_hours(hours), "energy_kWh_per_year": E,
                     "cost_per_year": float(ind.annual_cost(E, price)),
                     "co2_kg_per_year": float(ind.annual_co2(E, co2_intensity(ei))), "currency": cur})
    else:
        for name, v in (("rate", rate), ("ei", ei)):
            if v is not None:
                raise refuse(f"--{name} needs --hours (operating hours per year)", "hours")
    return data


def humidity(
    *, flow: str | None = None, pressure: str | None = None, rh: float | None = None,
    dew_point: str | None = None, t_receiver: str | None = None, dryer: str = "none",
    pdp: str | None = None, cop: float = 3.0, precooler: float = 0.5, purge: float | None = None,
    spc: str | None = None, hours: str | None = None, p_atm: str | None = None,
    temperature: str | None = None,
) -> dict[str, Any]:
    """Water and condensate of compressed air in the receiver, and the energy of drying it."""
    from . import humidity as hu

    pa, T = atm_pressure(p_atm), air_temperature(temperature)
    q = free_flow(flow, "flow", pa, T)
    p = abs_pressure(pressure, "pressure", pa)
    above_atm(p, pa, "pressure", "receiver pressure", "7 bar(g)")
    if (rh is None) == (dew_point is None):
        raise refuse("give the intake humidity as --rh (relative humidity 0-1, e.g. 0.7) or as --dew-point "
                     "(atmospheric dew point, e.g. '14 degC'), one of them", "rh")
    if rh is not None:
        if not (math.isfinite(rh) and 0.0 <= rh <= 1.0):
            raise refuse(f"relative humidity must lie between 0 and 1 (write 0.7 for 70 %), got {rh:g}", "rh")
        pv = rh * float(hu.p_sat(T))
    else:
        Td = float(params.parse("ambient", dew_point, param="dew_point"))
        if Td > T + 1e-9:
            raise refuse(f"the dew point {Td - 273.15:.4g} °C is above the air temperature {T - 273.15:.4g} °C",
                         "dew_point")
        pv = float(hu.p_sat(Td))
    Tr = T if t_receiver is None else float(params.parse("ambient", t_receiver, param="t_receiver"))
    c = hu.condensate(q, pa, T, pv, p, Tr)
    data: dict[str, Any] = {"q_free_m3_s": q, "p_Pa": p, "T_intake_K": T, "T_receiver_K": Tr, "rh_intake": pv / float(hu.p_sat(T)),
                            "p_v_intake_Pa": pv, "dew_point_intake_K": float(hu.dew_point(pv)) if pv > 0 else None,
                            **c, "condensate_kg_per_h": c["condensate_kg_s"] * 3600.0,
                            "water_in_kg_per_h": c["water_in_kg_s"] * 3600.0,
                            "condensate_g_per_m3": 1e3 * c["condensate_kg_s"] / q if q > 0 else 0.0,
                            "condensate_kg_per_m3": c["condensate_kg_s"] / q if q > 0 else 0.0,
                            "dryer": dryer, "p_atm_Pa": pa, "free_air_reference": free_air_reference(pa, T),
                            "saturation": "IAPWS 1992 (Wagner & Pruss) over water, IAPWS 2011 over ice; "
                                          "ideal mixture, enhancement factor neglected (water content at 8 bar(a) "
                                          "2-4 % low)"}
    if dryer == "none":
        for name, v in (("pdp", pdp), ("purge", purge)):
            if v is not None:
                raise refuse(f"--{name} needs --dryer (refrigerated, desiccant-heatless or desiccant-heated)", name)
        if hours is not None:
            raise refuse("--hours needs --dryer (the yearly drying energy)", "hours")
        return data
    choice(dryer, ("none", *hu.DRYERS), "dryer")
    Tp = hu.DRYERS[dryer] if pdp is None else float(params.parse("ambient", pdp, param="pdp"))
    s_kg = None
    if dryer != "refrigerated":
        s = specific_power(spc, pa, T) if spc is not None else _spc_review_free(pa, T)
        s_kg = s * R_AIR * T / pa
    elif spc is not None:
        raise refuse("--spc is used by desiccant dryers (their purge air); a refrigerated dryer's energy "
                     "is its refrigeration power (--cop)", "spc")
    d = hu.drying_energy(dryer, c["qm_dry_kg_s"], min(c["x_in"], c["x_sat"]),
                         Tr, p, Tp, cop=cop, precooler=precooler, purge=purge, spc_per_kg=s_kg)
    data.update({"pressure_dew_point_K": Tp, "dryer_P_W": d["P_W"], "dryer_Q_W": d["Q_W"],
                 "dryer_water_kg_s": d["water_removed_kg_s"], "dryer_water_kg_per_h": 3600.0 * d["water_removed_kg_s"],
                 "x_dry": d["x_out"], "purge_fraction": d["purge_fraction"],
                 "drying_J_per_m3": d["P_W"] / q if q > 0 else 0.0,
                 "drying_kWh_per_m3": d["P_W"] / q / 3.6e6 if q > 0 else 0.0,
                 "cop": cop if dryer == "refrigerated" else None,
                 "precooler": precooler if dryer == "refrigerated" else None})
    if hours is not None:
        data["energy_kWh_per_year"] = float(ind.annual_energy(d["P_W"], annual_hours(hours)))
    return data


def _spc_review_free(pa: float, T: float) -> float:
    """The review's SPC 0.10 kWh/Nm³ as J per free-air m³ at (pa, T)."""
    return float(ind.SPC_REVIEW / RHO_NORMAL * pa / (R_AIR * T))

# the answers come back as airtank._display.CalcResult: the same dict, shown as a table in notebooks
from .._display import returns_result as _returns_result  # noqa: E402

for _name in __all__:
    globals()[_name] = _returns_result(globals()[_name])
