"""Compressor calculator (issue 17): part-load power <-> flow of one compressor and its
control, as the DOE's MEASUR/AIRMaster+ calculators answer it.

It uses the simulation's own laws -- the :class:`~airtank.system.compressors.Compressor`
built from the same keys as a plant case's ``[[compressor]]`` (delivery vs pressure and
power vs delivery, :mod:`airtank.system.partload` defaults, the blow-down law) -- and
answers for a steady demand ``D`` on a receiver of volume ``V`` (isothermal at ``T``):

* a modulating control whose delivery meets ``D`` inside its band settles at the pressure
  ``p*`` with ``q(p*) = D``: ``P = P(p*)`` (a PI vsd: ``P = P(q = D)`` at its setpoint);
* otherwise the machine cycles between cut-in ``p_l`` and cut-out ``p_u``; the loaded
  phase lasts ``t_L = ∫ dp / (c (q(p) - D))`` (``c = R T / V``; closed form per affine
  segment: ``Δp / (c (q0 - D))`` or ``ln(...) / (c q1)``), the unloaded one
  ``t_U = (p_u - p_l) / (c D)``; the energy of a cycle is ``∫ P(p(t)) dt`` loaded plus the
  unloaded power over ``min(t_U, run_on_time)`` plus the blow-down energy
  (:func:`~airtank.system.partload.blowdown_energy`) -- review eq. (1) generalised, and the
  reason the DOE/CAGI load/unload curves depend on the storage (gallons per cfm): a small
  receiver reloads before the sump has blown down.

Timers the closed form does not model (minimum load time, run-up time, a start limit) and
a PI vsd below its turndown are answered by the event simulation itself over whole
cycles (``method`` says which).

>>> from airtank.system import Compressor
>>> c = Compressor("A", fad=0.2, power_loaded=60e3, power_unloaded=15e3, load_pressure=7e5,
...                unload_pressure=8e5)
>>> r = part_load(c, flow=0.1, volume=3.0, temperature=293.15)
>>> round(r["power_W"]), r["mode"]        # no blow-down: 0.5 x 60 + 0.5 x 15 kW
(37500, 'cycling')
"""

from __future__ import annotations

import math
from typing import Any

from airtank.constants import R_AIR
from airtank.errors import InputError

from .compressors import LOADED, Compressor
from .partload import blowdown_energy

__all__ = ["flow_at_power", "part_load", "part_load_table"]


def _seg_integrals(q0: float, q1: float, w0: float, w1: float, D: float, pa: float, pb: float,
                   cst: float) -> tuple[float, float]:
    """(time, energy) to raise the pressure from pa to pb with delivery q0 + q1 p against D."""
    a = q0 - D
    if q1 == 0.0:
        t = (pb - pa) / (cst * a)
        ip = (pb * pb - pa * pa) / (2.0 * cst * a)
    else:
        fa, fb = a + q1 * pa, a + q1 * pb
        t = math.log(fb / fa) / (cst * q1)
        ip = ((pb - pa) / q1 - a / (q1 * q1) * math.log(fb / fa)) / cst
    return t, w0 * t + w1 * ip


def _needs_engine(c: Compressor) -> bool:
    return c.min_load_time > 0 or c.start_time > 0 or math.isfinite(c.max_starts_per_hour)


def part_load(c: Compressor, *, flow: float, volume: float | None, temperature: float,
              R: float = R_AIR) -> dict[str, Any]:
    """Steady part-load operation of compressor ``c`` at the demand ``flow`` [kg/s].

    ``volume`` [m³] is the receiver (and pipe) volume the machine cycles on; it is needed
    when the machine cycles and the result depends on it (blow-down, run-on timer).
    Returns SI figures with the unit in the key (``power_W``, ``cycle_s`` ...).
    """
    if not (math.isfinite(flow) and flow >= 0):
        raise InputError(f"flow must be a finite non-negative mass flow, got {flow!r} kg/s", param="flow")
    F = c.fad
    out: dict[str, Any] = {"control": c.control, "flow_kg_s": flow, "load_fraction": flow / F,
                           "receiver_volume_m3": volume, "cycle_s": None, "loaded_time_fraction": None,
                           "p_steady_Pa": None, "method": "closed-form steady state"}
    stops = c.run_on_time <= 0 or c.control == "start_stop"
    if flow >= F:
        if flow > F * (1 + 1e-12):
            raise InputError(f"flow {flow:g} kg/s exceeds the compressor's capacity {F:g} kg/s", param="flow")
        out.update(power_W=c.power_loaded, mode="full load", loaded_time_fraction=1.0)
        return out
    if flow == 0.0:
        idle = 0.0 if (stops or math.isfinite(c.run_on_time)) else c.power_unloaded
        out.update(power_W=idle, mode="idle", loaded_time_fraction=0.0)
        return out
    if c.pi:
        assert c.min_flow is not None
        if flow >= c.min_flow:
            out.update(power_W=c.power_of_flow(flow), mode="modulating", p_steady_Pa=c.setpoint,
                       loaded_time_fraction=1.0)
            return out
    else:
        # a modulating segment that meets the demand below cut-out
        bps = c.breakpoints
        for k, (q0, q1, w0, w1) in enumerate(c.segments):
            if q1 == 0.0:
                continue
            ps = (flow - q0) / q1
            lo_b = bps[k - 1] if k > 0 else -math.inf
            hi_b = bps[k] if k < len(bps) else math.inf
            if lo_b <= ps <= hi_b and ps < c.unload_pressure:
                out.update(power_W=w0 + w1 * ps, mode="modulating", p_steady_Pa=ps, loaded_time_fraction=1.0)
                return out
    # cycling between cut-in and cut-out
    need_v = c.blowdown_time > 0 or math.isfinite(c.run_on_time) or c.pi or _needs_engine(c)
    if volume is None:
        if need_v:
            raise InputError("receiver_volume: at this flow the compressor loads and unloads, and its "
                             "mean power depends on the storage (blow-down, run-on timer): give the "
                             "receiver volume, e.g. \"3 m3\"", param="receiver_volume")
        volume = 1.0  # the result does not depend on it
    if not (math.isfinite(volume) and volume > 0):
        raise InputError(f"receiver_volume must be positive, got {volume!r} m3", param="receiver_volume")
    if c.pi or _needs_engine(c):
        return _by_engine(c, flow, volume, temperature, R, out)
    cst = R * temperature / volume
    p_l, p_u = c.load_pressure, c.unload_pressure
    bps = (-math.inf, *c.breakpoints, math.inf)
    t_L = E_L = 0.0
    for k, (q0, q1, w0, w1) in enumerate(c.segments):
        pa, pb = max(bps[k], p_l), min(bps[k + 1], p_u)
        if pb <= pa:
            continue
        t, e = _seg_integrals(q0, q1, w0, w1, flow, pa, pb, cst)
        t_L += t
        E_L += e
    t_U = (p_u - p_l) / (cst * flow)
    w_unload = c.power_at(p_u)
    if stops:
        E_U = 0.0
    else:
        tau = min(t_U, c.run_on_time)
        E_U = c.power_unloaded * tau + blowdown_energy(w_unload - c.power_unloaded, tau, c.blowdown_time)
    cyc = t_L + t_U
    out.update(power_W=(E_L + E_U) / cyc, mode="cycling", cycle_s=cyc, loaded_time_fraction=t_L / cyc,
               receiver_volume_m3=volume if need_v else out["receiver_volume_m3"])
    return out


def _by_engine(c: Compressor, flow: float, volume: float, T: float, R: float,
               out: dict[str, Any]) -> dict[str, Any]:
    """Mean power over whole simulated cycles (the event engine, constant demand)."""
    from .demand import ConstantDemand
    from .engine import Plant, run

    def plant() -> Plant:
        return Plant(volume, T, [c], ConstantDemand(flow), p0=c.unload_pressure, R=R,
                     initial_states=[0])

    cst = R * T / volume
    t_fill = (c.unload_pressure - c.load_pressure) / cst
    if flow < 1e-6 * c.fad:
        raise InputError(f"flow {flow:g} kg/s is too small to simulate load cycles (one would last "
                         f"{t_fill / flow:.3g} s)", param="flow")
    guess = t_fill / max(c.fad - flow, 1e-12 * c.fad) + t_fill / flow + c.start_time + c.min_load_time
    dur = 14.0 * guess + 3600.0 / min(c.max_starts_per_hour, 1e9) * 12
    for _ in range(6):
        lt = run(plant(), dur, dur / 4).machines[0].load_times
        if len(lt) >= 8:
            break
        dur *= 4.0
    if len(lt) < 8:
        raise InputError(f"flow {flow:g} kg/s: the compressor does not settle into a load cycle within "
                         f"{dur:.4g} s", param="flow")
    ta, tb = lt[3], lt[-1]
    ea = run(plant(), ta, ta).machines[0]
    eb = run(plant(), tb, tb).machines[0]
    n = len(lt) - 1 - 3
    out.update(power_W=(eb.E_J - ea.E_J) / (tb - ta), mode="cycling", cycle_s=(tb - ta) / n,
               loaded_time_fraction=(eb.t_state[LOADED] - ea.t_state[LOADED]) / (tb - ta),
               method="event simulation over whole cycles")
    return out


def part_load_table(c: Compressor, fractions: list[float], *, volume: float | None,
                    temperature: float, R: float = R_AIR) -> list[dict[str, Any]]:
    """:func:`part_load` at each load fraction (flow / FAD)."""
    return [part_load(c, flow=f * c.fad, volume=volume, temperature=temperature, R=R) for f in fractions]


def flow_at_power(c: Compressor, power: float, *, volume: float | None, temperature: float,
                  R: float = R_AIR) -> dict[str, Any]:
    """The steady demand [kg/s] at which the compressor draws ``power`` [W] (bisection of the
    part-load curve, which rises with the flow)."""
    def P(q: float) -> float:
        return float(part_load(c, flow=q, volume=volume, temperature=temperature, R=R)["power_W"])

    lo, hi = 0.0, c.fad
    p_lo, p_hi = P(lo), P(hi)
    if not p_lo <= power <= p_hi:
        raise InputError(f"power {power / 1e3:.6g} kW is outside this compressor's part-load range "
                         f"{p_lo / 1e3:.6g} to {p_hi / 1e3:.6g} kW", param="power")
    # Illinois regula falsi on P(q) - power (a few evaluations: each may be a simulation)
    fa, fb = p_lo - power, p_hi - power
    side = 0
    for _ in range(100):
        if fb == fa:
            break
        mid = (lo * fb - hi * fa) / (fb - fa)
        fm = P(mid) - power
        if abs(fm) <= 1e-9 * c.power_loaded:
            lo = hi = mid
            break
        if fm < 0:
            lo, fa = mid, fm
            if side == -1:
                fb *= 0.5
            side = -1
        else:
            hi, fb = mid, fm
            if side == 1:
                fa *= 0.5
            side = 1
        if hi - lo <= 1e-9 * c.fad:
            break
    q = 0.5 * (lo + hi)
    r = part_load(c, flow=q, volume=volume, temperature=temperature, R=R)
    r["power_requested_W"] = power
    return r


#: CAGI data-sheet names accepted in a sheet's [compressor] table, and the case key each means
CAGI_ALIASES = {
    "rated_capacity": "fad",                    # rated capacity at full-load operating pressure
    "package_input_power": "power_loaded",      # total package input power at rated capacity
    "no_load_power": "power_unloaded",          # total package input power at zero flow
    "full_load_operating_pressure": "load_pressure",
    "maximum_full_flow_pressure": "unload_pressure",
}


def load_sheet(path: Any) -> dict[str, Any]:
    """Read a compressor data sheet (TOML): a ``[compressor]`` table with the keys of a plant
    case's ``[[compressor]]`` (or the CAGI names of :data:`CAGI_ALIASES`; ``points`` = the
    data sheet's [["flow", "power"], ...] table, lowest flow first = the turndown point), an
    optional ``receiver_volume`` and ``[site]``."""
    import tomllib
    from pathlib import Path

    p = Path(path)
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except OSError as exc:
        raise InputError(f"cannot read the data sheet {str(p)!r}: {exc.strerror or exc}", param="sheet") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"data sheet {str(p)!r} is not valid TOML: {exc}", param="sheet") from None
    extra = set(data) - {"compressor", "receiver_volume", "site", "title"}
    if extra:
        raise InputError(f"data sheet: unknown key(s) {', '.join(sorted(extra))} (expected [compressor], "
                         "receiver_volume, [site])", param="sheet")
    if not isinstance(data.get("compressor"), dict):
        raise InputError("data sheet: a [compressor] table is needed", param="sheet")
    return data


def build(spec: dict[str, Any]) -> tuple[Compressor, float | None, dict[str, float]]:
    """The compressor, the receiver volume [m³] (or None) and the site (``p_atm_Pa``,
    ``T_amb_K``) of a spec ``{"compressor": {...}, "receiver_volume": ..., "site": {...}}``,
    validated by the plant case reader (same keys, units and messages)."""
    from .case import parse_case

    comp = dict(spec.get("compressor") or {})
    for alias, key in CAGI_ALIASES.items():
        if alias in comp:
            if key in comp:
                raise InputError(f"compressor.{alias}: give either {alias} or {key}", param=f"compressor.{alias}")
            comp[key] = comp.pop(alias)
    pts = comp.pop("points", None)
    if pts is not None:
        if not (isinstance(pts, list) and len(pts) >= 2 and all(isinstance(r, list) and len(r) == 2 for r in pts)):
            raise InputError("compressor.points: write the data sheet's [[\"flow\", \"power\"], ...] with at "
                             "least two rows, lowest flow first", param="compressor.points")
        comp.setdefault("min_flow", pts[0][0])
        comp.setdefault("power_at_min_flow", pts[0][1])
        if len(pts) > 2:
            comp.setdefault("power_curve", pts[1:-1])
    comp.setdefault("name", "compressor")
    vol = spec.get("receiver_volume")
    case = {"site": spec.get("site") or {}, "receiver": {"volume": vol if vol is not None else "1 m3"},
            "compressor": [comp], "demand": [{"flow": "0 m3/min FAD"}]}
    try:
        sc = parse_case(case)
    except InputError as exc:
        msg = exc.message.replace("compressor[0].", "compressor.").replace("receiver.volume", "receiver_volume")
        param = (exc.param or "").replace("compressor.0.", "compressor.").replace("receiver.volume", "receiver_volume")
        raise InputError(msg, param=param or None) from None
    V = sc.plant.volume if vol is not None else None
    return sc.plant.compressors[0], V, {"p_atm_Pa": sc.plant.p_atm, "T_amb_K": sc.t_amb,
                                        "T_receiver_K": sc.plant.temperature}


def calculate(spec: dict[str, Any], *, flow: str | None = None, load: str | None = None,
              power: str | None = None, fractions: list[float] | None = None) -> dict[str, Any]:
    """The ``airtank compressor`` answer: one operating point (``flow`` as a free-air flow,
    ``load`` as a fraction "60 %", or ``power`` "40 kW") or, with none, the part-load table
    at ``fractions`` (default 0, 10, ..., 100 % of the rated capacity)."""
    from airtank import units

    c, V, site = build(spec)
    p_atm, T_amb, T = site["p_atm_Pa"], site["T_amb_K"], site["T_receiver_K"]
    rho = p_atm / (R_AIR * T_amb)
    given = [k for k, v in (("flow", flow), ("load", load), ("power", power)) if v is not None]
    if len(given) > 1:
        raise InputError(f"give one of --flow, --load, --power (got {', '.join('--' + g for g in given)})",
                         param=given[1])

    def row(r: dict[str, Any]) -> dict[str, Any]:
        q = r["flow_kg_s"]
        out = {"control": r["control"], "load_fraction": r["load_fraction"], "flow_kg_s": q,
               "flow_m3_min_FAD": q / rho * 60.0, "power_kW": r["power_W"] / 1e3,
               "power_fraction": r["power_W"] / c.power_loaded,
               "specific_power_kW_per_m3_min": (r["power_W"] / 1e3) / (q / rho * 60.0) if q > 0 else None,
               "mode": r["mode"], "cycle_s": r["cycle_s"], "loaded_time_fraction": r["loaded_time_fraction"],
               "p_steady_Pa": r["p_steady_Pa"], "method": r["method"]}
        if "power_requested_W" in r:
            out["power_requested_kW"] = r["power_requested_W"] / 1e3
        return out

    head = {"compressor": c.name, "control": c.control, "fad_kg_s": c.fad, "fad_m3_min_FAD": c.fad / rho * 60,
            "power_loaded_kW": c.power_loaded / 1e3, "power_unloaded_kW": c.power_unloaded / 1e3,
            "load_pressure_Pa": c.load_pressure, "unload_pressure_Pa": c.unload_pressure,
            "receiver_volume_m3": V, "blowdown_time_s": c.blowdown_time,
            "run_on_time_s": c.run_on_time if math.isfinite(c.run_on_time) else None,
            "power_points_kW": [[q / rho * 60, w / 1e3] for q, w in c.power_points],
            "flow_reference": "m3/min of free air at the site's atmospheric pressure and ambient temperature",
            "model": "steady demand on an isothermal receiver; the simulation's own part-load laws"}
    if flow is not None:
        q = units.mass_flow(flow, "flow", p_atm=p_atm, T_amb=T_amb, what="flow")
        head["point"] = row(part_load(c, flow=q, volume=V, temperature=T))
    elif load is not None:
        import re

        mm = re.match(r"^\s*([0-9.]+(?:[eE][-+]?[0-9]+)?)\s*(%?)\s*$", load)
        f = float(mm.group(1)) / (100.0 if mm.group(2) else 1.0) if mm else math.nan
        if not (0.0 <= f <= 1.0):
            raise InputError(f"load: {load!r} must be a fraction of the rated capacity, 0 to 100 %", param="load")
        head["point"] = row(part_load(c, flow=f * c.fad, volume=V, temperature=T))
    elif power is not None:
        w = units.quantity(power, "W", "power", what="power", nonnegative=True)
        head["point"] = row(flow_at_power(c, w, volume=V, temperature=T))
    else:
        fr = fractions if fractions is not None else [i / 10 for i in range(11)]
        head["table"] = [row(r) for r in part_load_table(c, fr, volume=V, temperature=T)]
    return head
