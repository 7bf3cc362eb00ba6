"""The plant report's summary for a manager (issue 19 item 7): the finding first, then the
numbers in the units people use -- bar(g), m³/min FAD, kWh, cost, CO₂, cycles/h -- with
the SI table (and results.json) below it.

Every number is a conversion of the system result's own summary (``SystemResult.to_dict()``):
gauge pressure = absolute - the site's atmospheric pressure (``[site]
atmospheric_pressure``, the shared ``p_atm`` default otherwise); m³ FAD per minute =
the delivered m³ FAD / duration x 60; the FAD volume of a kilogram is the result's own
``delivered_m3 / delivered_kg`` (free air at the site's pressure and ambient temperature).
"""

from __future__ import annotations

from typing import Any

__all__ = ["plant_summary"]


def _g(v: float, digits: int = 4) -> str:
    return f"{v:.{digits}g}"


def _big(v: float, digits: int = 5) -> str:
    """``350,640`` rather than ``3.5064e+05``: large totals (kWh, kg) as a reader writes them."""
    return f"{v:,.0f}" if abs(v) >= 10 ** (digits - 1) else _g(v, digits)


def _duration(s: float) -> str:
    if s >= 2 * 86400:
        return f"{_g(s / 86400, 3)} days ({_g(s / 3600, 4)} h)"
    if s >= 2 * 3600:
        return f"{_g(s / 3600, 3)} h"
    if s >= 120:
        return f"{_g(s / 60, 3)} min"
    return f"{_g(s, 3)} s"


def plant_summary(case_result: Any) -> dict[str, Any]:
    """``{"findings": [...], "rows": [(quantity, value), ...], "compressors": {...}}`` of a
    system case result, in bar(g), m³/min FAD, kWh, currency, kg CO₂ and cycles/h."""
    from .. import params

    d = case_result.result.to_dict()
    site = case_result.case.data.get("site") or {}
    pa = float(params.parse("p_atm", site.get("atmospheric_pressure"), param="site.atmospheric_pressure"))

    def barg(p: float) -> str:
        return f"{(p - pa) / 1e5:.3f} bar(g)"

    dur = float(d["duration_s"])
    v_per_kg = d["delivered_m3"] / d["delivered_kg"] if d.get("delivered_kg") else None

    def m3min(m3: float) -> str:
        return f"{_g(m3 / dur * 60.0)} m³/min FAD"

    findings: list[str] = []
    below = float(d.get("time_below_min_s") or 0.0)
    if below > 0:
        findings.append(f"End-use pressure below the minimum {barg(d['min_pressure_Pa'])} for "
                        f"{_duration(below)} ({_g(100 * below / dur, 2)} % of the time); lowest "
                        f"{barg(d['p_enduse_min_Pa'])}.")
    else:
        findings.append(f"End-use pressure stayed at or above the minimum {barg(d['min_pressure_Pa'])} "
                        f"(lowest {barg(d['p_enduse_min_Pa'])}).")
    if d.get("demand_exceeds_capacity"):
        findings.append("Demand exceeds the compressors' capacity.")
    if float(d.get("starved_time_s") or 0.0) > 0:
        findings.append(f"Demand not served for {_duration(float(d['starved_time_s']))} "
                        f"({_g(float(d['unserved_kg']))} kg of air).")
    if d.get("leak_fraction"):
        findings.append(f"Leaks take {_g(100 * d['leak_fraction'], 3)} % of the air delivered "
                        f"({m3min(d['leak_m3'])}).")
    # the system's own warnings, less the one the first finding already states in full
    findings += [str(w) for w in d.get("warnings", []) if not (below > 0 and "below the minimum" in str(w))]

    cur = d.get("currency") or ""
    rows: list[tuple[str, str]] = [
        ("period simulated", _duration(dur)),
        ("receiver pressure min / mean / max",
         f"{barg(d['p_min_Pa'])} / {barg(d['p_mean_Pa'])} / {barg(d['p_max_Pa'])}"),
        ("end-use pressure: lowest / required minimum", f"{barg(d['p_enduse_min_Pa'])} / {barg(d['min_pressure_Pa'])}"),
        ("air delivered (mean)", m3min(d["delivered_m3"])),
        ("air demand (mean, without leaks)", m3min(d["demand_m3"])),
        ("leaks (mean)", m3min(d["leak_m3"]) + (f" ({_g(100 * d['leak_fraction'], 3)} %)"
                                                   if d.get("leak_fraction") is not None else "")),
    ]
    if v_per_kg is not None:
        rows.append(("compressor capacity", f"{_g(d['capacity_kg_s'] * v_per_kg * 60.0)} m³/min FAD"))
    rows += [
        ("electrical energy", f"{_big(d['energy_kWh'])} kWh (mean power {_g(d['mean_power_kW'])} kW)"),
        ("specific energy", f"{_g(d['spc_kWh_per_m3'])} kWh/m³ FAD"),
        ("energy cost", f"{d['cost']:,.2f} {cur}".strip() + f" (at {_g(d['energy_price_per_kWh'])} {cur}/kWh)"),
        ("CO₂", (f"{_g(d['co2_kg'] / 1e3)} t" if d["co2_kg"] >= 1e3 else f"{_g(d['co2_kg'])} kg")
         + f" (at {_g(d['co2_intensity_kg_per_kWh'])} kg/kWh)"),
        ("load cycles / starts", f"{_g(d['cycles_per_hour'], 3)} cycles/h, {_g(d['starts_per_hour'], 3)} starts/h"),
        ("load factor", f"{_g(100 * d['load_factor'], 3)} %"),
    ]
    comp_cols = ["compressor", "control", "loaded [%]", "cycles/h", "starts/h", "energy [kWh]",
                 "mean power [kW]", "delivered [m³/min FAD]", f"cost [{cur}]" if cur else "cost"]
    comp_rows = []
    for c in d.get("compressors", []):
        comp_rows.append([c.get("name"), c.get("control"), _g(100 * c.get("load_factor", 0.0), 3),
                          _g(c.get("cycles_per_hour", 0.0), 3), _g(c.get("starts_per_hour", 0.0), 3),
                          _big(c.get("energy_kWh", 0.0)), _g(c.get("mean_power_kW", 0.0), 4),
                          _g(c.get("delivered_m3", 0.0) / dur * 60.0, 4), f"{c.get('cost', 0.0):,.2f}"])
    return {"findings": findings, "rows": rows, "p_atm_Pa": pa,
            "compressors": {"cols": comp_cols, "rows": comp_rows}}
