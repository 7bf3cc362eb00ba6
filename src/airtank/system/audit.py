r"""Audit of a compressed-air plant from logged data (issue 17 item 8).

What an auditor records is a week of receiver pressure and each compressor's power (or
its load/unload signal) from data loggers.  :func:`audit_log` reads such a log
(:func:`airtank.measure.log.read_log`, CSV or Excel, units in the headers) and
identifies, with the receiver-plus-pipework volume ``V`` and each compressor's rated
free-air delivery (FAD) given by the user:

1. **Each compressor's state** per sample -- off, running unloaded, loaded -- from its
   power (thresholds from the power histogram: the unloaded and loaded power levels are
   the medians of the two clusters of the running samples; a sample is *loaded* above
   ``P_u + 0.9 (P_l - P_u)`` or four robust standard deviations below the loaded level,
   whichever is lower, so that the blow-down ramp after unloading counts as unloaded;
   *off* below half the unloaded level) or from a load signal (loaded above the middle
   of its range).  A sample stands for the time half-way to its neighbours.  From the
   states: loads (cycles), starts, loaded/unloaded/off time, load factor (loaded time /
   logged time), the cut-in and cut-out pressures (median over the load and unload
   events of the corner of the pressure trace, where the lines through the samples
   before and after the event meet), the run-on timer (median unloaded time before a
   stop), energy (power integrated; from the rated powers for a load signal) and the
   specific power (loaded power per m³/min FAD, and energy per m³ FAD delivered).
2. **The air consumed** (demand + leaks) per clock hour from the receiver's mass balance
   (isothermal receiver, the model of :mod:`airtank.system.engine`)

   .. math:: \int_a^b (d + L)\,dt = \sum_i \dot m_{FAD,i}\, t_{loaded,i}(a,b)
             - \frac{V}{R T}\,\bigl(p(b) - p(a)\bigr)

   which needs no derivative of the noisy pressure.
3. **The leak** from the non-production hours (consumption below ``idle_below``, by default
   the hours whose consumption lies in the lowest fifth of the range between the 5th and
   the 95th percentile of the hourly consumption): the pressure-decay test (review eq. 30,
   :func:`airtank.calc.leaks.log_decay_flow`, on every interval in which no compressor is
   loaded: a least-squares line through ``ln p`` gives its ends) with the leak taken as a
   choked orifice, ``q_L = k_L p``, ``k_L = V\,\ln(p_u/p_d)/(R T t)``; the tests are
   combined by their mean, with a Student-t 95 % interval from their scatter.  The
   load/unload time test (:func:`airtank.calc.leaks.timing_leak`, US DOE *Improving
   Compressed Air System Performance*, "Leak load estimation") is reported beside it as
   a check; it does not use ``V``, so when the two disagree the volume implied by the
   time test is reported.
4. **The production demand** per hour, consumption minus ``k_L`` times the hour's mean
   pressure, and its profile by hour of the week (mean over the weeks of the log), by
   weekday and by hour of day.
5. **The plant case** (:meth:`AuditResult.to_case`): a ``[[compressor]]`` per machine
   (identified band, control, run-on timer, measured powers), the receiver, a weekly
   demand schedule of 168 hourly steps and ``[leaks] flow`` at the mean idle pressure,
   which :func:`airtank.system.simulate` runs as it is -- a what-if study starts from the
   measured plant.

Fixed-speed compressors (load/unload, start/stop) deliver their rated FAD when loaded;
modulating and variable-speed machines are outside this audit (their delivery at part
load is not known from a power log without their part-load curve).

>>> import io
>>> rows = ["t [s],p [bar(g)],C1 load"] + [f"{10 * k},{7 - 0.0002 * k:.5f},0" for k in range(2000)]
>>> r = audit_log(io.StringIO("\n".join(rows)), volume="10 m3", compressors=["C1: fad=10 m3/min FAD, power=55 kW"])
>>> round(r.leak["q_m3_min"], 4)   # a decay of 2 Pa/s in 10 m3: 10 x 2 / 101325 x 60 m3/min FAD
0.0118
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from airtank import units
from airtank.constants import KWH, R_AIR, T_AMB_DEFAULT
from airtank.errors import InputError

__all__ = ["AuditResult", "CompressorLog", "audit_log", "parse_compressor"]

WEEKDAYS = ("Mon", "Tue", "Wed", "Thu", "Fri", "Sat", "Sun")
_WEEK = 7 * 86400.0
_KEYS = ("fad", "power", "unloaded", "column", "loaded_above", "off_below")


@dataclass(frozen=True)
class CompressorLog:
    """One compressor of the audit: its rated data (SI) and the log column of its signal.

    Attributes
    ----------
    name : label (and, by default, the start of its log column's header)
    fad : rated free-air delivery when loaded [kg/s]
    power_loaded, power_unloaded : rated powers [W] (optional with a power column: the
        measured levels are used; needed for the energy with a load-signal column)
    column : log column (header without its unit); default the one named after ``name``
    loaded_above, off_below : power thresholds [W] overriding the histogram's
    """

    name: str
    fad: float
    power_loaded: float | None = None
    power_unloaded: float | None = None
    column: str | None = None
    loaded_above: float | None = None
    off_below: float | None = None


def parse_compressor(spec: Any, *, p_atm: float = 101325.0, T_amb: float = T_AMB_DEFAULT,
                     param: str = "compressor") -> CompressorLog:
    """A compressor of the audit from ``"NAME: fad=10 m3/min FAD, power=55 kW, ..."`` or a
    dict with the keys ``name``, ``fad``, ``power``, ``unloaded``, ``column``,
    ``loaded_above``, ``off_below`` (quantities as text with units, or SI numbers).

    >>> c = parse_compressor("C1: fad=10 m3/min FAD, power=55 kW, column=C1 power")
    >>> round(c.fad, 4), c.power_loaded, c.column
    (0.2007, 55000.0, 'C1 power')
    """
    if isinstance(spec, CompressorLog):
        return spec
    if isinstance(spec, str):
        m = re.match(r"^\s*([^:=,]+?)\s*:(.*)$", spec)
        if not m:
            raise InputError(f"{param} {spec!r}: write 'NAME: fad=10 m3/min FAD, power=55 kW' (name, colon, "
                             "key=value pairs)", param=param)
        d: dict[str, Any] = {"name": m.group(1)}
        for part in m.group(2).split(","):
            if not part.strip():
                continue
            if "=" not in part:
                raise InputError(f"{param} {spec!r}: {part.strip()!r} is not key=value", param=param)
            k, v = part.split("=", 1)
            d[k.strip().lower()] = v.strip()
    elif isinstance(spec, dict):
        d = dict(spec)
    else:
        raise InputError(f"{param}: give a text 'NAME: fad=..., power=...' or a dict, got "
                         f"{type(spec).__name__}", param=param)
    name = str(d.pop("name", "") or "").strip()
    if not name:
        raise InputError(f"{param}: the compressor needs a name", param=param)
    unknown = sorted(set(d) - set(_KEYS))
    if unknown:
        raise InputError(f"{param} {name!r}: unknown key(s) {', '.join(unknown)} (known: {', '.join(_KEYS)})",
                         param=param)
    if d.get("fad") is None:
        raise InputError(f"{param} {name!r}: give its rated delivery, e.g. fad=10 m3/min FAD", param=param)
    fad = units.mass_flow(d["fad"], param, p_atm=p_atm, T_amb=T_amb, what=f"fad of {name!r}")
    if not fad > 0:
        raise InputError(f"{param} {name!r}: fad must be positive", param=param)

    def W(key: str) -> float | None:
        v = d.get(key)
        return None if v is None else units.quantity(v, "W", param, what=f"{key} of {name!r}", nonnegative=True)

    pl, pu = W("power"), W("unloaded")
    if pl is not None and pl <= 0:
        raise InputError(f"{param} {name!r}: power must be positive", param=param)
    if pl is not None and pu is not None and pu >= pl:
        raise InputError(f"{param} {name!r}: unloaded power {pu / 1e3:g} kW must be below the loaded power "
                         f"{pl / 1e3:g} kW", param=param)
    col = d.get("column")
    return CompressorLog(name=name, fad=fad, power_loaded=pl, power_unloaded=pu,
                         column=None if col is None else str(col).strip(),
                         loaded_above=W("loaded_above"), off_below=W("off_below"))


@dataclass
class AuditResult:
    """Result of :func:`audit_log`: the plant figures, each compressor, the leak, the
    demand profile, and the plant case built from them (:meth:`to_case`)."""

    summary: dict[str, Any]
    compressors: list[dict[str, Any]]
    leak: dict[str, Any]
    demand: dict[str, Any]
    hours: dict[str, Any] = field(repr=False)
    warnings: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    _case: dict[str, Any] = field(default_factory=dict, repr=False)

    def __getitem__(self, key: str) -> Any:
        return self.summary[key]

    def to_dict(self, hours: bool = False) -> dict[str, Any]:
        out = dict(self.summary)
        out["compressors"] = [dict(c) for c in self.compressors]
        out["leak"] = dict(self.leak)
        out["demand"] = dict(self.demand)
        if hours:
            out["hours"] = {k: list(v) for k, v in self.hours.items()}
        out["warnings"] = list(self.warnings)
        out["notes"] = list(self.notes)
        return out

    def to_case(self) -> dict[str, Any]:
        """The measured plant as a system case (the dict of a TOML file): ``simulate`` and
        ``parse_case`` take it as it is, ``airtank audit --case-out`` writes it."""
        import copy

        return copy.deepcopy(self._case)


# --- helpers on the sampled states ------------------------------------------------

def _edges(t: np.ndarray) -> np.ndarray:
    """Cell edges: each sample stands for the time half-way to its neighbours."""
    e = np.empty(t.size + 1)
    e[0], e[-1] = t[0], t[-1]
    e[1:-1] = 0.5 * (t[:-1] + t[1:])
    return e


def _cumulative(e: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Integral of the cell values up to each edge."""
    return np.concatenate(([0.0], np.cumsum(values * np.diff(e))))


def _corner(t: np.ndarray, p: np.ndarray, k: int, lo: int, hi: int, kind: str) -> float:
    """Pressure at the corner of the trace at an event between samples k-1 and k: where the
    lines through (up to three) samples on each side meet; the extreme sample if they do not
    meet between the two samples."""
    a = np.arange(max(lo, k - 3), k)
    b = np.arange(k, min(hi, k + 3))
    extreme = float(min(p[k - 1], p[k]) if kind == "min" else max(p[k - 1], p[k]))
    if a.size < 2 or b.size < 2:
        return extreme
    m1, c1 = np.polyfit(t[a], p[a], 1)
    m2, c2 = np.polyfit(t[b], p[b], 1)
    if m1 == m2:
        return extreme
    tc = (c2 - c1) / (m1 - m2)
    if not t[k - 1] <= tc <= t[k]:
        return extreme
    return float(m1 * tc + c1)


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """[i, j) index ranges where mask is True."""
    if mask.size == 0:
        return []
    d = np.diff(np.concatenate(([0], mask.astype(np.int8), [0])))
    return list(zip(np.flatnonzero(d == 1).tolist(), np.flatnonzero(d == -1).tolist(), strict=True))


def _levels(P: np.ndarray, c: CompressorLog) -> tuple[float, float, float, float, list[str]]:
    """(off_below, loaded_above, unloaded level, loaded level) [W] of a power channel."""
    notes: list[str] = []
    top = float(np.percentile(P, 99.5))
    if not top > 0:
        raise InputError(f"compressor {c.name!r}: its power column never shows a positive power", param="compressor")
    off = c.off_below
    if off is None:
        off = 0.5 * c.power_unloaded if c.power_unloaded else 0.05 * top
    run = P[P >= off]
    if run.size < 2:
        return off, math.inf, 0.0, top, [f"{c.name}: never running in the log"]
    lo, hi = float(run.min()), float(run.max())
    thr = 0.5 * (lo + hi)
    for _ in range(50):  # two-means (Otsu-like) split of the running samples
        a, b = run[run < thr], run[run >= thr]
        if a.size == 0 or b.size == 0:
            break
        new = 0.5 * (float(np.median(a)) + float(np.median(b)))
        if abs(new - thr) < 1e-9 * max(hi, 1.0):
            break
        thr = new
    a, b = run[run < thr], run[run >= thr]
    p_l = float(np.median(b)) if b.size else hi
    p_u = float(np.median(a)) if a.size else (c.power_unloaded or 0.0)
    if a.size < 0.01 * run.size or p_l - p_u < 0.1 * p_l:
        # one level only: the machine never unloads in the log (or never loads)
        ref = c.power_loaded
        if ref is not None and abs(float(np.median(run)) - ref) > 0.5 * ref:
            p_u, p_l = float(np.median(run)), ref
            notes.append(f"{c.name}: the running power stays near {p_u / 1e3:.3g} kW, far below the rated "
                         f"{ref / 1e3:.3g} kW: taken as running unloaded")
            return off, 0.5 * (p_u + p_l), p_u, p_l, notes
        p_l = float(np.median(run))
        p_u = c.power_unloaded if c.power_unloaded is not None else 0.0
        notes.append(f"{c.name}: one power level only ({p_l / 1e3:.3g} kW): loaded whenever running")
        return off, off, p_u, p_l, notes
    if c.loaded_above is not None:
        return off, c.loaded_above, p_u, p_l, notes
    mad = 1.4826 * float(np.median(np.abs(b - p_l)))
    loaded_above = max(p_u + 0.5 * (p_l - p_u), min(p_u + 0.9 * (p_l - p_u), p_l - 4.0 * mad))
    return off, loaded_above, p_u, p_l, notes


def _blowdown(t: np.ndarray, e: np.ndarray, st: np.ndarray, P: np.ndarray, p_u: float,
              p_l: float) -> tuple[float, np.ndarray, np.ndarray]:
    """Unload instants from the blow-down ramp of the power (an oil-injected screw's power
    falls from the loaded to the unloaded level over its sump blow-down time ``t_b``).

    ``t_b`` is the time spent between 10 % and 90 % of the way down, per unload, over 0.8;
    a sample on the ramp at the fraction ``x`` of the way down then dates its unload at
    ``t - x t_b``.  Returns ``t_b`` [s] and, per unload event, the midpoint time [s] at
    which the states put it and the loaded time to add there [s] (negative: the
    midpoint rule had counted part of the ramp as loaded)."""
    dP = p_l - p_u
    k_unl = np.flatnonzero((st[1:] != 2) & (st[:-1] == 2)) + 1
    if k_unl.size == 0 or not dP > 0:
        return 0.0, np.empty(0), np.empty(0)
    x = (p_l - P) / dP  # fraction of the way down the ramp
    w = np.diff(e)
    on_ramp = (st > 0) & (x > 0.1) & (x < 0.9)
    t_b = float(np.sum(w[on_ramp])) / (0.8 * k_unl.size)
    dt = float(np.median(np.diff(t)))
    if t_b < 0.25 * dt:
        return 0.0, np.empty(0), np.empty(0)
    at, dl = [], []
    for k in k_unl.tolist():
        m = float(e[k])
        if st[k] == 0:
            continue  # a stop: the power falls at once
        if 0.05 < x[k] < 0.95:
            u = t[k] - t_b * x[k]
        elif x[k - 1] > 0.05:
            u = t[k - 1] - t_b * x[k - 1]
        else:  # the ramp is over at sample k: the unload lies in (t[k-1], t[k] - t_b)
            u = 0.5 * (t[k - 1] + max(t[k] - t_b, t[k - 1]))
        u = min(max(u, t[k - 1] - t_b), t[k])
        at.append(m)
        dl.append(u - m)
    return t_b, np.asarray(at), np.asarray(dl)


def _find_column(log: Any, c: CompressorLog) -> str:
    names = [n for n in log.units]
    if c.column is not None:
        if c.column in names:
            return c.column
        raise InputError(f"compressor {c.name!r}: no column {c.column!r} in the log (compressor columns: "
                         f"{', '.join(names) or 'none'})", param="compressor")
    key = c.name.lower()
    hits = [n for n in names if n.lower() == key or re.match(re.escape(key) + r"[\s_\-.:]", n.lower())]
    if len(hits) == 1:
        return hits[0]
    if not hits:
        raise InputError(f"compressor {c.name!r}: no log column is named after it (columns: "
                         f"{', '.join(names) or 'none'}): name it '{c.name} power [kW]' or '{c.name} load', "
                         "or give column=...", param="compressor")
    raise InputError(f"compressor {c.name!r}: several columns match ({', '.join(hits)}): give column=...",
                     param="compressor")


def _start_offset(log: Any, start: Any) -> tuple[float, str, list[str]]:
    """Seconds from Monday 00:00 of the first week to the first sample, and the start."""
    import datetime as dt

    notes: list[str] = []
    if start is not None:
        try:
            s = dt.datetime.fromisoformat(str(start).strip())
        except ValueError:
            raise InputError(f"start {start!r}: write the clock time of the first row as "
                             "'2024-05-06 00:00' (ISO 8601)", param="start") from None
    elif log.start is not None:
        s = dt.datetime.fromisoformat(log.start)
    else:
        notes.append("the log's time is in seconds and no --start was given: its first row is taken as "
                     "Monday 00:00")
        return 0.0, "Monday 00:00 (assumed)", notes
    monday = (s - dt.timedelta(days=s.weekday())).replace(hour=0, minute=0, second=0, microsecond=0)
    off = (s.replace(tzinfo=None) - monday.replace(tzinfo=None)).total_seconds()
    return off, s.isoformat(), notes


def audit_log(log_or_path: Any, *, volume: Any, compressors: list[Any], temperature: Any = None,
              ambient: Any = None, p_atm: Any = None, start: Any = None, idle_below: Any = None,
              energy_price: Any = None, sheet: Any = None, title: str | None = None) -> AuditResult:
    """Audit a compressed-air plant from a logged week (see the module docstring).

    Parameters
    ----------
    log_or_path : CSV/Excel path, text stream, bytes, a pandas DataFrame, or a read
        :class:`airtank.measure.log.Log` (read with ``others=True``).  Columns: time
        (seconds or clock times), receiver pressure with gauge/absolute in the header
        (``p [bar(g)]``), and per compressor a power column (``C1 power [kW]``), its motor
        current (``C1 current [A]``: give the rated powers) or a load signal (``C1 load``,
        loaded when high).
    volume : receiver plus pipework volume [m³] or text (``"10 m3"``)
    compressors : list of ``"NAME: fad=..., power=..."`` texts, dicts or
        :class:`CompressorLog` (see :func:`parse_compressor`)
    temperature : air temperature in the receiver [K] or text (default: the log's T
        column, else the ambient temperature)
    ambient : intake temperature, the FAD reference [K] or text (default 20 °C)
    p_atm : atmospheric pressure [Pa abs] or text (default 1.01325 bar(a))
    start : clock time of the first row (ISO 8601) when the time column is in seconds
    idle_below : hours whose air consumption is below this flow (text ``"2 m3/min FAD"`` or
        kg/s) are the non-production hours of the leak test (default: automatic)
    energy_price : per kWh, text ``"0.15 EUR/kWh"`` (written into the case)
    sheet : Excel sheet
    title : title of the case

    Returns
    -------
    AuditResult
    """
    from airtank import params
    from airtank.calc.leaks import log_decay_flow, timing_leak
    from airtank.measure.log import Log, read_log

    pa = float(params.parse("p_atm", p_atm, param="p_atm")) if p_atm is not None else 101325.0
    T_amb = float(params.parse("ambient", ambient, param="ambient")) if ambient is not None else T_AMB_DEFAULT
    V = units.quantity(volume, "m^3", "volume", what="receiver plus pipework volume", positive=True)
    if not compressors:
        raise InputError("give at least one compressor, e.g. --compressor 'C1: fad=10 m3/min FAD, power=55 kW'",
                         param="compressor")
    specs = [parse_compressor(c, p_atm=pa, T_amb=T_amb) for c in compressors]
    names = [c.name for c in specs]
    if len(set(names)) != len(names):
        raise InputError(f"compressor names must differ: {', '.join(names)}", param="compressor")

    if start is not None:
        _start_offset(None, start)  # a wrong --start is refused before the log is read
    if isinstance(log_or_path, Log):
        log = log_or_path
    else:
        src = log_or_path
        if hasattr(src, "to_csv") and hasattr(src, "columns"):  # a DataFrame: through the one reader
            import io

            src = io.StringIO(src.to_csv(index=False))
        log = read_log(src, p_atm=pa, sheet=sheet, others=True)
    t, p = log.t, log.p
    if t.size < 10:
        raise InputError(f"the log has only {t.size} pressure samples: an audit needs a record of days",
                         param="log")
    warnings: list[str] = []
    notes: list[str] = list(log.notes)
    if temperature is not None:
        T = float(params.parse("T0", temperature, param="temperature"))
    elif log.has("T"):
        T = float(np.mean(log.channel("T")[1]))
        notes.append(f"receiver temperature: mean of the logged T, {T - 273.15:.1f} °C")
    else:
        T = T_amb
        notes.append(f"receiver temperature not logged: the intake temperature {T - 273.15:.1f} °C "
                     "(isothermal receiver)")
    rho_fad = pa / (R_AIR * T_amb)
    to_m3min = 60.0 / rho_fad
    C = V / (R_AIR * T)  # kg per Pa
    e = _edges(t)
    dur = float(t[-1] - t[0])
    if dur < 3600.0:
        raise InputError(f"the log covers {dur:.0f} s: an audit needs at least hours, better a week",
                         param="log")

    # --- each compressor's state ---------------------------------------------------
    states: list[np.ndarray] = []
    comps: list[dict[str, Any]] = []
    case_comps: list[dict[str, Any]] = []
    power_cells: list[np.ndarray] = []
    corrections: list[tuple[np.ndarray, np.ndarray]] = []
    for c in specs:
        col = _find_column(log, c)
        tc, vals = log.channel(col)
        unit = log.units.get(col, "")
        vals_t = np.interp(t, tc, vals) if tc.size != t.size or not np.array_equal(tc, t) else vals
        if tc.size < 0.5 * t.size:
            raise InputError(f"compressor {c.name!r}: column {col!r} has values in only {tc.size} of {t.size} rows",
                             param="compressor")
        is_power = is_current = False
        f = 1.0
        if unit:
            try:
                f = units.quantity(f"1 {unit}", "W", "compressor", what=f"unit of column {col!r}")
                is_power = True
            except InputError:
                try:
                    f = units.quantity(f"1 {unit}", "A", "compressor", what=f"unit of column {col!r}")
                    is_current = True
                except InputError:
                    f = 1.0
        st = np.ones(t.size, dtype=np.int8)
        if is_power or is_current:
            P = vals_t * f  # W, or A for a current
            if is_current:
                if c.power_loaded is None:
                    raise InputError(f"compressor {c.name!r}: its column {col!r} is a motor current: give its "
                                     "rated power, e.g. power=55 kW (and unloaded=15 kW)", param="compressor")
                if c.loaded_above is not None or c.off_below is not None:
                    raise InputError(f"compressor {c.name!r}: loaded_above/off_below are powers; with a current "
                                     "column the thresholds come from its histogram", param="compressor")
                lv = _levels(P, CompressorLog(c.name, c.fad))
            else:
                lv = _levels(P, c)
            off, loaded_above, p_u, p_l, nts = lv
            notes.extend(nts)
            st[P < off] = 0
            st[P >= loaded_above] = 2
            st[(P >= off) & (P < loaded_above)] = 1
            t_b, c_at, c_dl = _blowdown(t, e, st, P, p_u, p_l)
            if is_current:
                # power from the current: the rated loaded and unloaded powers at the two current
                # levels, linear in between (the blow-down ramp), 0 when off
                assert c.power_loaded is not None
                w_l = c.power_loaded
                w_u = c.power_unloaded if c.power_unloaded is not None else 0.25 * w_l
                if c.power_unloaded is None:
                    notes.append(f"{c.name}: unloaded power not given: 25 % of the loaded power")
                notes.append(f"{c.name}: motor current logged: power taken linear in the current between the "
                             f"rated {w_u / 1e3:.4g} kW unloaded ({p_u:.4g} A) and {w_l / 1e3:.4g} kW loaded "
                             f"({p_l:.4g} A)")
                frac = np.clip((P - p_u) / (p_l - p_u), 0.0, 1.0) if p_l > p_u else (st == 2).astype(float)
                P = np.where(st == 0, 0.0, w_u + frac * (w_l - w_u))
                p_u, p_l = w_u, w_l
            energy_J = float(np.sum(P * np.diff(e)))
            P_cells = P
            src_kind = "current" if is_current else "power"
            mid_band = (st > 0) & (P > p_u + 0.1 * (p_l - p_u)) & (P < p_l - 0.1 * (p_l - p_u))
            w_run = float(np.sum(np.diff(e)[st > 0]))
            share = float(np.sum(np.diff(e)[mid_band])) / w_run if w_run > 0 else 0.0
            if t_b > 180.0 or share > 0.25:
                warnings.append(f"{c.name}: its power lies between its unloaded and loaded levels for "
                                f"{share:.0%} of its running time (blow-down {t_b:.0f} s if that were a ramp): "
                                "a modulating or variable-speed machine? The audit takes it as fixed-speed "
                                "(rated FAD when loaded)")
        else:
            lo_v, hi_v = float(np.min(vals_t)), float(np.max(vals_t))
            if not hi_v > lo_v:
                notes.append(f"{c.name}: the load signal {col!r} is constant: "
                             + ("loaded throughout" if hi_v > 0 else "never loaded"))
            mid = 0.5 * (lo_v + hi_v) if hi_v > lo_v else 0.5
            st[:] = np.where(vals_t > mid, 2, 1)
            if c.power_loaded is None:
                raise InputError(f"compressor {c.name!r}: its column {col!r} is a load signal (no power unit): "
                                 "give its rated power, e.g. power=55 kW (and unloaded=15 kW)", param="compressor")
            p_l = c.power_loaded
            p_u = c.power_unloaded if c.power_unloaded is not None else 0.25 * p_l
            if c.power_unloaded is None:
                notes.append(f"{c.name}: unloaded power not given: 25 % of the loaded power")
            notes.append(f"{c.name}: load signal only: running unloaded whenever not loaded (off is not "
                         "seen), energy from the rated powers")
            P_cells = np.where(st == 2, p_l, p_u)
            energy_J = float(np.sum(P_cells * np.diff(e)))
            src_kind = "load signal"
            t_b, c_at, c_dl = 0.0, np.empty(0), np.empty(0)
        states.append(st)
        corrections.append((c_at, np.cumsum(c_dl)))
        power_cells.append(P_cells)
        w = np.diff(e)
        t_load = float(np.sum(w[st == 2])) + float(np.sum(c_dl))
        t_unl = float(np.sum(w[st == 1]))
        t_off = float(np.sum(w[st == 0]))
        k_load = np.flatnonzero((st[1:] == 2) & (st[:-1] != 2)) + 1
        k_unl = np.flatnonzero((st[1:] != 2) & (st[:-1] == 2)) + 1
        k_start = np.flatnonzero((st[1:] > 0) & (st[:-1] == 0)) + 1
        # corners of the pressure trace at the events: the cut-in and cut-out pressures
        cuts_in = [_corner(t, p, int(k), 0, t.size, "min") for k in k_load]
        cuts_out = [_corner(t, p, int(k), 0, t.size, "max") for k in k_unl]
        # how the machine leaves the loaded state: to unloaded, or straight to off
        to_off = int(np.sum(st[k_unl] == 0)) if k_unl.size else 0
        runs_unl = [(i, j) for i, j in _runs(st == 1) if i > 0 and j < t.size]
        ends_off = [e[j] - e[i] for i, j in runs_unl if st[j] == 0 and st[i - 1] == 2]
        hours = dur / 3600.0
        delivered_kg = c.fad * t_load
        v_fad = delivered_kg / rho_fad
        e_kwh = energy_J / KWH
        fad_m3min = c.fad * to_m3min
        row: dict[str, Any] = {
            "name": c.name, "column": col, "signal": src_kind,
            "fad_kg_s": c.fad, "fad_m3_min": fad_m3min,
            "loads": int(k_load.size), "starts": int(k_start.size),
            "cycles_per_hour": k_load.size / hours, "starts_per_hour": k_start.size / hours,
            "load_factor": t_load / dur,
            "loaded_time_s": t_load, "unloaded_time_s": t_unl, "off_time_s": t_off,
            "energy_kWh": e_kwh, "mean_power_kW": energy_J / dur / 1e3,
            "power_loaded_kW": p_l / 1e3, "power_unloaded_kW": p_u / 1e3,
            "specific_power_kW_per_m3_min": p_l / 1e3 / fad_m3min,
            "delivered_m3": v_fad,
            "spc_kWh_per_m3": e_kwh / v_fad if v_fad > 0 else None,
            "load_pressure_Pa": float(np.median(cuts_in)) if cuts_in else None,
            "unload_pressure_Pa": float(np.median(cuts_out)) if cuts_out else None,
        }
        if src_kind == "power":
            row["thresholds_kW"] = {"off_below": off / 1e3, "loaded_above": loaded_above / 1e3}
        elif src_kind == "current":
            row["thresholds_A"] = {"off_below": off, "loaded_above": loaded_above}
        row["blowdown_time_s"] = t_b
        control = "load_unload"
        run_on: float | None = None  # None: never stops
        if k_unl.size and to_off >= 0.8 * k_unl.size:
            control, run_on = "start_stop", 0.0
        elif len(ends_off) >= 2:
            run_on = float(np.median(ends_off))
        elif t_off > 0.01 * dur and ends_off:
            run_on = float(ends_off[0])
        row["control"] = control
        row["run_on_time_s"] = run_on
        comps.append(row)
        cc: dict[str, Any] = {"name": c.name, "control": control, "fad": f"{fad_m3min:.6g} m3/min FAD",
                              "power_loaded": f"{p_l / 1e3:.5g} kW", "power_unloaded": f"{p_u / 1e3:.5g} kW"}
        if row["load_pressure_Pa"] is None or row["unload_pressure_Pa"] is None or \
                row["unload_pressure_Pa"] <= row["load_pressure_Pa"]:
            warnings.append(f"{c.name}: no load and unload events in the log, so no pressure band: the case "
                            "takes the band of the log's pressure range (edit it)")
            lo_p, hi_p = float(np.percentile(p, 5)), float(np.percentile(p, 95))
            if hi_p - lo_p < 0.2e5:
                hi_p = lo_p + 0.5e5
            row["load_pressure_Pa"] = row["load_pressure_Pa"] or lo_p
            row["unload_pressure_Pa"] = max(row["unload_pressure_Pa"] or hi_p, row["load_pressure_Pa"] + 0.2e5)
        cc["load_pressure"] = f"{(row['load_pressure_Pa'] - pa) / 1e5:.4f} bar(g)"
        cc["unload_pressure"] = f"{(row['unload_pressure_Pa'] - pa) / 1e5:.4f} bar(g)"
        if control == "load_unload":
            cc["run_on_time"] = "inf" if run_on is None else f"{run_on:.0f} s"
        if t_b > 0:
            cc["blowdown_time"] = f"{t_b:.0f} s"
        case_comps.append(cc)

    # --- hourly air balance -----------------------------------------------------------
    off0, start_text, nts = _start_offset(log, start)
    notes.extend(nts)
    ta = t[0] + off0  # time of week of the first sample (may exceed a week: any Monday)
    h0 = math.floor(ta / 3600.0)
    h1 = math.ceil((t[-1] + off0) / 3600.0)
    edges_h = np.clip(np.arange(h0, h1 + 1) * 3600.0 - off0, t[0], t[-1])
    cov = np.diff(edges_h)
    loaded_cum = [_cumulative(e, (st == 2).astype(float)) for st in states]

    def loaded_until(i: int, x: np.ndarray) -> np.ndarray:
        """Loaded time of machine i from the start of the log to the times x [s]."""
        at, cum = corrections[i]
        j = np.searchsorted(at, x, side="right")
        return np.interp(x, e, loaded_cum[i]) + np.where(j > 0, cum[np.maximum(j - 1, 0)] if cum.size else 0.0,
                                                         0.0)

    dm_del = np.zeros(cov.size)
    for i, c in enumerate(specs):
        dm_del += c.fad * np.diff(loaded_until(i, edges_h))
    p_edges = np.interp(edges_h, t, p)
    cons = dm_del - C * np.diff(p_edges)  # kg of air consumed in each hour (demand + leaks)
    pint = np.concatenate(([0.0], np.cumsum(0.5 * (p[1:] + p[:-1]) * np.diff(t))))
    p_int_h = np.diff(np.interp(edges_h, t, pint))
    keep = cov >= 600.0  # hours covered for at least 10 min
    how = (np.arange(h0, h1) % 168)[keep]
    cov, cons, p_int_h, dm_del = cov[keep], cons[keep], p_int_h[keep], dm_del[keep]
    c_rate = cons / cov  # kg/s
    p_mean_h = p_int_h / cov
    if cov.size < 3:
        raise InputError("the log covers fewer than three clock hours: an audit needs days", param="log")

    # --- non-production hours and the leak ---------------------------------------------
    if idle_below is not None:
        thr = units.mass_flow(idle_below, "idle_below", p_atm=pa, T_amb=T_amb, what="idle_below")
        idle_rule = f"hours whose consumption is below {thr * to_m3min:.4g} m3/min FAD (given)"
    else:
        lo_c, hi_c = float(np.percentile(c_rate, 5)), float(np.percentile(c_rate, 95))
        thr = lo_c + 0.2 * (hi_c - lo_c)
        idle_rule = (f"hours whose consumption is in the lowest fifth of the hourly range "
                     f"({lo_c * to_m3min:.4g}–{hi_c * to_m3min:.4g} m3/min FAD): below {thr * to_m3min:.4g}")
        if hi_c < 1.5 * max(lo_c, 1e-12):
            warnings.append("the hourly consumption hardly varies (no distinct non-production hours): the leak "
                            "test takes the lowest hours, which may include production demand; give idle_below")
    idle = c_rate <= thr
    if not idle.any():
        raise InputError(f"no hour of the log has a consumption below {thr * to_m3min:.4g} m3/min FAD: no "
                         "non-production period for the leak test (raise idle_below)", param="idle_below")
    idle_edges = np.clip(np.arange(h0, h1 + 1) * 3600.0 - off0, t[0], t[-1])
    idx_h = np.flatnonzero(keep)[idle]
    in_idle = np.zeros(t.size, dtype=bool)
    for j in idx_h:
        in_idle |= (t >= idle_edges[j]) & (t <= idle_edges[j + 1])
    none_loaded = np.all(np.stack(states) != 2, axis=0)
    tests: list[dict[str, Any]] = []
    for i, j in _runs(none_loaded & in_idle):
        i += 1  # the sample after the unload may still carry its transient
        if j - i < 5:
            continue
        tt, pp = t[i:j], p[i:j]
        if float(np.min(pp)) < pa / 0.528:
            continue  # no longer a choked leak
        slope, icpt = np.polyfit(tt - tt[0], np.log(pp), 1)
        span = float(tt[-1] - tt[0])
        pu, pd = math.exp(icpt), math.exp(icpt + slope * span)
        if not pd < pu:
            continue
        qv = float(log_decay_flow(V, pu, pd, span, 1.0))  # eq. (30): volume flow at the tank pressure
        tests.append({"t_start_s": float(tt[0]), "t_end_s": float(tt[-1]), "p_start_Pa": pu, "p_end_Pa": pd,
                      "k_kg_s_Pa": qv / (R_AIR * T)})
    p_idle = float(np.sum(p_int_h[idle]) / np.sum(cov[idle]))
    idle_s = float(np.sum(cov[idle]))
    # load/unload time test: each machine's loaded share of the idle time times its FAD
    q_timing = 0.0
    for i, c in enumerate(specs):
        tl = float(np.sum(np.diff(loaded_until(i, idle_edges))[np.flatnonzero(keep)[idle]]))
        if tl > 0:
            q_timing += float(timing_leak(tl, max(idle_s - tl, 0.0), c.fad)[1])
    dp_idle = float(np.sum((C * (p_edges[1:] - p_edges[:-1]))[keep][idle]))
    q_timing -= dp_idle / idle_s  # the change of the stored air over the idle hours
    k_timing = q_timing / p_idle
    leak: dict[str, Any] = {"idle_rule": idle_rule, "idle_hours": int(idle.sum()), "p_ref_Pa": p_idle,
                            "n_tests": len(tests)}
    if tests:
        from scipy import stats

        ks = np.array([x["k_kg_s_Pa"] for x in tests])
        k_L = float(np.mean(ks))
        ci: list[float] | None = None
        if ks.size > 1:
            half = float(stats.t.ppf(0.975, ks.size - 1) * np.std(ks, ddof=1) / math.sqrt(ks.size))
            ci = [max(k_L - half, 0.0), k_L + half]
        else:
            warnings.append("only one pressure-decay test in the non-production hours: no scatter, so no "
                            "interval for the leak (log longer, or more idle time)")
        leak["method"] = ("pressure decay (review eq. 30, choked leak q = k p) over the intervals with no "
                          "compressor loaded in the non-production hours")
        leak["k_kg_s_Pa"] = k_L
        leak["k_kg_s_Pa_ci"] = ci
        leak["decay_scatter"] = float(np.std(ks, ddof=1) / k_L) if ks.size > 1 and k_L > 0 else None
    else:
        k_L = max(k_timing, 0.0)
        leak["method"] = ("load/unload time test (no interval without a loaded compressor in the "
                          "non-production hours for a decay test)")
        leak["k_kg_s_Pa"] = k_L
        leak["k_kg_s_Pa_ci"] = None
        warnings.append("no pressure-decay interval in the non-production hours: the leak comes from the "
                        "load/unload time test")
    leak["qm_kg_s"] = k_L * p_idle
    leak["q_m3_min"] = k_L * p_idle * to_m3min
    leak["q_m3_min_ci"] = (None if leak["k_kg_s_Pa_ci"] is None else
                           [x * p_idle * to_m3min for x in leak["k_kg_s_Pa_ci"]])
    leak["timing_test_m3_min"] = q_timing * to_m3min
    leak["tests"] = tests
    if tests and k_timing > 0:
        ratio = k_L / k_timing
        leak["volume_implied_by_timing_m3"] = V / ratio
        lo_k, hi_k = leak["k_kg_s_Pa_ci"] or (k_L, k_L)
        if not (lo_k * 0.9 <= k_timing <= hi_k * 1.1):
            warnings.append(f"the pressure-decay leak ({leak['q_m3_min']:.4g} m3/min FAD) and the load/unload time "
                            f"test ({q_timing * to_m3min:.4g} m3/min FAD) disagree by {ratio - 1:+.0%}: the decay "
                            f"test scales with the volume, which the time test puts at {V / ratio:.4g} m3 "
                            f"(given {V:.4g} m3); or a rated FAD is off, or production runs in the idle hours")

    # --- production demand and its weekly profile ----------------------------------------
    d_rate = c_rate - k_L * p_mean_h
    neg = d_rate < 0
    if np.any(d_rate < -0.1 * max(k_L * p_idle, 1e-12)):
        warnings.append(f"{int(np.sum(neg))} hour(s) consume less than the leak alone (down to "
                        f"{float(d_rate.min()) * to_m3min:.3g} m3/min FAD): the demand there is taken as 0")
    d_rate = np.maximum(d_rate, 0.0)
    week = np.full(168, np.nan)
    for h in range(168):
        sel = how == h
        if sel.any():
            week[h] = float(np.sum(d_rate[sel] * cov[sel]) / np.sum(cov[sel]))
    missing = np.flatnonzero(~np.isfinite(week))
    if missing.size:
        hod = np.array([np.nanmean(week[h % 24::24]) if np.isfinite(week[h % 24::24]).any() else np.nan
                        for h in range(24)])
        for hm in missing.tolist():
            week[hm] = hod[hm % 24] if np.isfinite(hod[hm % 24]) else float(np.nanmean(week))
        warnings.append(f"the log does not cover {missing.size} hour(s) of the week: the case takes the mean of "
                        "the same hour on the logged days there")
    grid = week.reshape(7, 24) * to_m3min
    mean_d = float(np.sum(d_rate * cov) / np.sum(cov))
    mean_c = float(np.sum(c_rate * cov) / np.sum(cov))
    demand = {
        "mean_m3_min": mean_d * to_m3min,
        "mean_kg_s": mean_d,
        "peak_hour_m3_min": float(np.max(d_rate)) * to_m3min,
        "by_hour_of_week_m3_min": (week * to_m3min).tolist(),
        "by_weekday_m3_min": {WEEKDAYS[i]: float(grid[i].mean()) for i in range(7)},
        "by_hour_of_day_m3_min": grid.mean(axis=0).tolist(),
        "weekday_hour_m3_min": {WEEKDAYS[i]: grid[i].tolist() for i in range(7)},
        "method": "mass balance of the receiver per clock hour minus the leak at the hour's mean pressure",
    }
    energy = sum(r["energy_kWh"] for r in comps)
    delivered = sum(r["delivered_m3"] for r in comps)
    summary = {
        "source": log.source, "start": start_text, "duration_s": dur,
        "receiver_volume_m3": V, "T_K": T, "ambient_K": T_amb, "p_atm_Pa": pa,
        "p_min_Pa": float(p.min()), "p_mean_Pa": float(pint[-1] / dur), "p_max_Pa": float(p.max()),
        "energy_kWh": energy, "mean_power_kW": energy * KWH / dur / 1e3,
        "delivered_m3": delivered,
        "spc_kWh_per_m3": energy / delivered if delivered > 0 else None,
        "spc_reference": "m3 of free air delivered (FAD, rated delivery x loaded time) at the site's "
                         "atmospheric pressure and intake temperature",
        "mean_consumption_m3_min": mean_c * to_m3min,
        "mean_demand_m3_min": mean_d * to_m3min,
        "leak_m3_min": leak["q_m3_min"],
        "leak_fraction": (k_L * float(np.sum(p_mean_h * cov)) / float(np.sum(cons)))
        if float(np.sum(cons)) > 0 else 0.0,
        "cycles_per_hour": sum(r["loads"] for r in comps) / (dur / 3600.0),
        "load_factor": sum(r["fad_kg_s"] * r["loaded_time_s"] for r in comps)
        / (sum(r["fad_kg_s"] for r in comps) * dur),
    }
    hours_out = {"hour_of_week": how.tolist(), "covered_s": cov.tolist(),
                 "consumption_m3_min": (c_rate * to_m3min).tolist(), "demand_m3_min": (d_rate * to_m3min).tolist(),
                 "p_mean_Pa": p_mean_h.tolist(), "idle": idle.tolist()}

    # --- the plant case -------------------------------------------------------------------
    sched = [[f"{h} h", f"{week[h] * to_m3min:.4g} m3/min FAD"] for h in range(168)]
    case: dict[str, Any] = {
        "title": title or f"Audited plant from {log.source}",
        "site": {"atmospheric_pressure": f"{pa / 1e5:.6g} bar(a)", "ambient_temperature": f"{T_amb - 273.15:.4g} degC"},
        "receiver": {"volume": f"{V:.6g} m3", "temperature": f"{T - 273.15:.4g} degC"},
        "compressor": case_comps,
        "demand": [{"name": "audited demand (hour of the week, 0 h = Monday 00:00)", "period": "168 h", "schedule": sched}],
        "leaks": {"flow": f"{leak['q_m3_min']:.5g} m3/min FAD",
                  "reference_pressure": f"{(p_idle - pa) / 1e5:.4f} bar(g)"},
        "simulation": {"duration": "7 d", "output_step": "10 s"},
    }
    if energy_price is not None:
        case["economics"] = {"energy_price": str(energy_price)}
    res = AuditResult(summary=summary, compressors=comps, leak=leak, demand=demand, hours=hours_out,
                      warnings=warnings, notes=notes, _case=case)
    return res
