"""Reading measurement logs (CSV, Excel) into SI arrays.

A log is a table with a time column, a pressure column and optionally temperature(s), a
control-signal column ``u`` (review eqs. 13–17: q = f(u)), a second pressure (the
upstream/supply or expansion tank, ``p1``/``p_supply``) and a marker column
(``mark``/``interval``/``valve``: the second interval of a two-interval leak test).

Units and gauge/absolute come from the headers — ``t [s]``, ``p [bar(g)]``,
``p (psia)``, ``T [°C]``, ``time_s``, ``pressure_bar_abs``, ``temperature_K`` — or from
options (``p_unit="bar(g)"``).  A pressure column whose unit does not say gauge or
absolute is refused (DESIGN.md), naming the column and showing both spellings.  Cells
that cannot be read are reported with the column and the row (1-based data row and the
file line); empty cells are gaps of that channel only (no value is invented for them);
times must increase strictly.  Clock-time stamps (``2024-05-01 10:00:00.250``) are
accepted and counted in seconds from the first row.

>>> import io
>>> log = read_log(io.StringIO("t [s],p [bar(g)],T [°C]\\n0,6,20\\n0.5,5.5,\\n1.0,5.1,18\\n"))
>>> log.p.tolist()
[701325.0, 651325.0, 611325.0]
>>> log.channel("T")[0].tolist()     # the empty cell is a gap, not an interpolated value
[0.0, 1.0]
"""

from __future__ import annotations

import io
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..constants import P_ATM_DEFAULT
from ..errors import InputError
from ..units import pressure, quantity, temperature

__all__ = ["Log", "read_log"]

_ROLE_WORDS: dict[str, tuple[str, ...]] = {
    "t": ("t", "time", "zeit", "timestamp", "times", "elapsed", "sec"),
    "p": ("p", "pressure", "p_tank", "ptank", "tank_pressure", "p2", "p_receiver", "druck"),
    "T": ("t_gas", "temperature", "temp", "tgas", "gas_temperature", "t_tank", "theta"),
    "p1": ("p1", "p_supply", "psupply", "supply", "p_up", "p_upstream", "p_source", "p_expansion"),
    "u": ("u", "signal", "control", "voltage", "command", "setpoint", "u_v", "input"),
    "mark": ("mark", "marker", "interval", "valve", "phase", "state", "ref", "reference"),
}


@dataclass
class Log:
    """A measurement record in SI units.

    Made by :func:`read_log`.

    Parameters
    ----------
    t : numpy.ndarray
        Times of the pressure samples [s] (strictly increasing).
    p : numpy.ndarray
        Tank pressure [Pa abs].
    channels : dict
        Every recognised channel as ``name -> (t [s], values)`` with its own gaps
        removed (``"p"``, ``"T"`` [K], ``"p1"`` [Pa abs], ``"u"`` [as logged], ``"mark"``,
        further temperatures ``"T2"``...).
    columns : dict
        The original header of each channel.
    source : str
        File name or ``"<memory>"``.
    notes : list of str
        What the reader did (gaps, units taken from options).
    p_atm : float
        Atmospheric pressure used for gauge values [Pa abs].
    units : dict
        Unit written in the header of each ``others`` channel (``"kW"``, ``""``).
    start : str, optional
        Clock time of the first row (ISO 8601) when the time column holds clock times.

    References
    ----------
    The log format of docs/cli.md (``airtank fit``) and the units layer of DESIGN.md
    (gauge or absolute explicit).

    Examples
    --------
    >>> import io
    >>> log = read_log(io.StringIO("t [s],p [bar(g)],T [degC]\\n0,7,20\\n1,6.9,19.8\\n2,6.8,19.6\\n"))
    >>> log.p.tolist(), log.T.round(2).tolist(), log.columns["p"]
    ([801325.0, 791325.0, 781325.0], [293.15, 292.95, 292.75], 'p [bar(g)]')
    """

    t: np.ndarray
    p: np.ndarray
    channels: dict[str, tuple[np.ndarray, np.ndarray]]
    columns: dict[str, str]
    source: str = "<memory>"
    notes: list[str] = field(default_factory=list)
    p_atm: float = P_ATM_DEFAULT
    #: unit written in the header of each ``others`` channel (``"kW"``, ``""``)
    units: dict[str, str] = field(default_factory=dict)
    #: clock time of the first row (ISO 8601) when the time column holds clock times
    start: str | None = None

    def has(self, name: str) -> bool:
        return name in self.channels

    def channel(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        """(t [s], values) of one channel, its missing cells left out."""
        if name not in self.channels:
            raise InputError(f"the log {self.source} has no {name!r} column (found: "
                             f"{', '.join(self.columns.values())})", param=_PARAM.get(name, name))
        return self.channels[name]

    @property
    def T(self) -> np.ndarray | None:
        """Gas temperature [K] at the pressure sample times, or None when a sample has no
        temperature (use :meth:`joint` for the rows that have both)."""
        if "T" not in self.channels:
            return None
        tT, T = self.channels["T"]
        if tT.size == self.t.size and np.array_equal(tT, self.t):
            return T
        return None

    def joint(self, *names: str) -> tuple[np.ndarray, ...]:
        """(t, values...) on the rows where every named channel has a value."""
        ts = [self.channel(n) for n in names]
        common = ts[0][0]
        for t, _ in ts[1:]:
            common = np.intersect1d(common, t)
        out = [common]
        for t, v in ts:
            idx = np.searchsorted(t, common)
            out.append(v[idx])
        return tuple(out)

    def window(self, t_start: float | None = None, t_end: float | None = None) -> Log:
        """A copy restricted to t_start ≤ t ≤ t_end (times kept as logged)."""
        lo = -math.inf if t_start is None else t_start
        hi = math.inf if t_end is None else t_end
        ch = {}
        for k, (t, v) in self.channels.items():
            sel = (t >= lo) & (t <= hi)
            ch[k] = (t[sel], v[sel])
        tp, pp = ch["p"]
        if tp.size < 3:
            raise InputError(f"only {tp.size} pressure samples between {lo:g} s and {hi:g} s: "
                             "widen the time window", param="t_start")
        return Log(tp, pp, ch, dict(self.columns), self.source, list(self.notes), self.p_atm, dict(self.units),
                   self.start)


_PARAM = {"t": "time_col", "p": "p_col", "T": "T_col", "p1": "p1_col", "u": "u_col", "mark": "mark_col"}


def _split_header(h: str) -> tuple[str, str]:
    """``'p [bar(g)]'`` → ('p', 'bar(g)'); ``'time_s'`` → ('time_s', '') (the underscore
    form is resolved per role by :func:`_underscore_unit`)."""
    s = h.strip()
    if "[" in s and s.endswith("]"):
        i = s.index("[")
        return s[:i].strip(), s[i + 1:-1].strip()
    m = re.match(r"^(.*?)\s*\((.*)\)\s*$", s)
    if m and m.group(1):
        return m.group(1).strip(), m.group(2).strip()
    m = re.match(r"^(.*?)\s*/\s*(\S+)$", s)  # "t / s"
    if m and m.group(1):
        return m.group(1).strip(), m.group(2).strip()
    return s, ""


_UNDERSCORE_UNITS = {
    "t": {"s": "s", "ms": "ms", "min": "min", "h": "h", "sec": "s"},
    "p": {"pa": "Pa(a)", "pa_abs": "Pa(a)", "pa_a": "Pa(a)", "pa_g": "Pa(g)", "kpa": "kPa", "kpa_abs": "kPa(a)",
          "kpa_a": "kPa(a)", "kpa_g": "kPa(g)", "kpag": "kPa(g)", "kpaa": "kPa(a)", "bar": "bar",
          "bar_abs": "bar(a)", "bar_a": "bar(a)", "bara": "bar(a)", "bar_g": "bar(g)", "barg": "bar(g)",
          "bar_gauge": "bar(g)", "mpa": "MPa", "mpa_abs": "MPa(a)", "mpa_a": "MPa(a)", "mpa_g": "MPa(g)",
          "mpag": "MPa(g)", "psi": "psi", "psia": "psia", "psig": "psig", "mbar": "mbar",
          "mbar_abs": "mbar(a)", "mbar_g": "mbar(g)"},
    "T": {"k": "K", "c": "degC", "degc": "degC", "f": "degF", "degf": "degF"},
}


def _underscore_unit(name: str, role: str) -> tuple[str, str]:
    table = _UNDERSCORE_UNITS.get("p" if role == "p1" else role, {})
    low = name.lower()
    parts = low.split("_")
    for k in range(1, len(parts)):
        tail = "_".join(parts[k:])
        if tail in table:
            return name[: len("_".join(parts[:k]))], table[tail]
    return name, ""


_TEMP_UNITS = ("k", "°c", "degc", "c", "°f", "degf", "f", "℃")
_TIME_UNITS = ("s", "ms", "min", "h", "sec")


def _role_of(name: str, unit: str) -> str | None:
    """Role of a column from its name (and unit): t, p, T, p1, u, mark or None.

    >>> [_role_of(n, u) for n, u in [("Time", ""), ("t", "s"), ("T", "°C"), ("t", "K"), ("T_gas", ""),
    ...                              ("Temp", ""), ("P", "bar(g)"), ("p_supply", ""), ("u", "V"), ("mark", "")]]
    ['t', 't', 'T', 'T', 'T', 'T', 'p', 'p1', 'u', 'mark']
    """
    raw = name.strip()
    n = raw.lower().replace(" ", "_").replace("-", "_")
    un = unit.strip().lower()
    if n in _ROLE_WORDS["t"] or n.startswith(("time", "timestamp", "zeit")):
        if n == "t" and un in _TEMP_UNITS:
            return "T"
        if raw == "T" and un not in _TIME_UNITS:
            return "T"
        return "t"
    if re.match(r"^T(\d+|_\w+|gas|tank)?$", raw) or n.startswith(("temp", "tgas")) or n in _ROLE_WORDS["T"]:
        return "T"
    for role in ("p1", "p", "u", "mark"):
        if n in _ROLE_WORDS[role]:
            return role
    base = n.split("_")[0]
    if base in ("pressure", "druck"):
        return "p"
    return None


def _read_table(src: Any, sheet: Any) -> tuple[list[str], list[list[str]], str, int, str | None]:
    """Return (headers, rows of strings, source name, line offset of the first data row)."""

    name = "<memory>"
    if isinstance(src, str | Path):
        path = Path(src)
        name = str(path)
        if not path.exists():
            raise InputError(f"log file {name!r} does not exist", param="log")
        if path.is_dir():
            raise InputError(f"log {name!r} is a directory: give a CSV or Excel file", param="log")
        if path.suffix.lower() in (".xlsx", ".xlsm", ".xls", ".ods"):
            return _excel_table(path, sheet, name)
        text = path.read_text(encoding="utf-8-sig", errors="replace")
    elif isinstance(src, bytes | bytearray | memoryview) or hasattr(src, "read"):
        raw = src.read() if hasattr(src, "read") else bytes(src)
        if isinstance(raw, bytes | bytearray):  # the bytes of a file (an upload): a workbook or text
            if bytes(raw[:4]) in (b"PK\x03\x04", b"\xd0\xcf\x11\xe0"):  # zip (.xlsx, .ods) or OLE (.xls)
                return _excel_table(io.BytesIO(bytes(raw)), sheet, "the workbook")
            try:
                text = bytes(raw).decode("utf-8-sig")
            except UnicodeDecodeError:
                raise InputError("the log is neither UTF-8 text (CSV) nor an Excel workbook (.xlsx)",
                                 param="log") from None
        else:
            text = raw
    else:
        raise InputError(f"cannot read a log from {type(src).__name__}: give a file name", param="log")
    lines = [ln for ln in text.splitlines()]
    # skip leading comment lines (# ...), keep the count for the line numbers
    skip = 0
    while skip < len(lines) and (not lines[skip].strip() or lines[skip].lstrip().startswith("#")):
        skip += 1
    if skip >= len(lines):
        raise InputError(f"the log {name} is empty", param="log")
    head = lines[skip]
    sep = max((";", "\t", ","), key=head.count) if any(c in head for c in ";\t,") else None
    import csv

    reader = csv.reader(io.StringIO("\n".join(lines[skip:])), delimiter=sep or ",")
    table = list(reader)
    headers = [h.strip() for h in table[0]]
    rows = [r for r in table[1:]]
    return headers, rows, name, skip + 2, sep


def _excel_table(src: Any, sheet: Any, name: str) -> tuple[list[str], list[list[str]], str, int, str | None]:
    """The first (or ``sheet``) sheet of a workbook (a path or a binary stream) as header and rows."""
    import pandas as pd

    from .._extras import require

    require("openpyxl", extra="excel", what=f"reading the Excel workbook {name}", param="log")
    try:
        df = pd.read_excel(src, sheet_name=0 if sheet is None else sheet, dtype=object, header=0)
    except ValueError as exc:
        raise InputError(f"cannot read sheet {sheet!r} of {name}: {exc}", param="sheet") from None
    except Exception as exc:  # a damaged workbook: openpyxl / zipfile errors
        raise InputError(f"cannot read {name} as an Excel workbook ({type(exc).__name__})", param="log") from None
    headers = [str(c) for c in df.columns]
    rows = [["" if (v is None or (isinstance(v, float) and math.isnan(v))) else str(v) for v in r]
            for r in df.itertuples(index=False)]
    return headers, rows, name, 2, None


def _parse_float(cell: str, decimal_comma: bool) -> float:
    c = cell.strip()
    if decimal_comma:
        c = c.replace(",", ".")
    return float(c)


def _pressure_converter(unit: str, col: str, role: str, p_atm: float) -> tuple[float, float]:
    """(factor, offset) so that p_abs = factor·value + offset, via airtank.units."""
    try:
        p1 = pressure(f"1 {unit}", _PARAM[role], p_atm=p_atm)
        p2 = pressure(f"2 {unit}", _PARAM[role], p_atm=p_atm)
    except InputError as exc:
        if "gauge or absolute" in exc.message:
            raise InputError(
                f"pressure column {col!r} has unit {unit!r}, which does not say gauge or absolute: "
                f"rename the header to '{col.split('[')[0].strip()} [{unit}(g)]' or "
                f"'[{unit}(a)]', or give --p-unit '{unit}(g)' / '{unit}(a)'", param="p_unit") from None
        raise InputError(f"pressure column {col!r}: {exc.message}", param="p_unit") from None
    return p2 - p1, 2 * p1 - p2


def read_log(
    src: Any,
    *,
    time_col: str | None = None,
    p_col: str | None = None,
    T_col: str | None = None,
    p1_col: str | None = None,
    u_col: str | None = None,
    mark_col: str | None = None,
    t_unit: str | None = None,
    p_unit: str | None = None,
    T_unit: str | None = None,
    p_atm: float = P_ATM_DEFAULT,
    sheet: Any = None,
    others: bool = False,
) -> Log:
    """Read a CSV (``,``/``;``/tab separated, ``#`` comments above the header) or Excel log.

    Parameters
    ----------
    src : path (``.csv``, ``.txt``, ``.xlsx``), a text stream, or the bytes of a file (an upload:
        an Excel workbook is recognised by its signature, else UTF-8 text)
    time_col, p_col, T_col, p1_col, u_col, mark_col : header of each column when the
        automatic recognition (``t``/``time``, ``p``/``pressure``, ``T``/``temperature``,
        ``p1``/``p_supply``, ``u``/``signal``, ``mark``/``interval``) is not enough
    t_unit, p_unit, T_unit : units when the headers carry none (``"s"``, ``"bar(g)"``,
        ``"degC"``); an option overrides the header
    p_atm : atmospheric pressure for gauge values [Pa abs]
    sheet : Excel sheet name or index
    others : also read every column without a role (e.g. ``C1 power [kW]``, ``C2 load``) as a
        numeric channel named by its header without the unit, its values as logged and
        the header's unit in ``Log.units`` (the compressor channels of a plant audit)

    Returns
    -------
    Log
        The record in SI units.

    References
    ----------
    The log format of docs/cli.md (``airtank fit``); units: DESIGN.md (gauge or absolute
    explicit, e.g. ``p [bar(g)]``).

    Examples
    --------
    >>> import io
    >>> log = read_log(io.StringIO("time [min];pressure [bar(a)]\\n0;8\\n0.5;7.5\\n1;7\\n"))
    >>> log.t.tolist(), log.p.tolist()
    ([0.0, 30.0, 60.0], [800000.0, 750000.0, 700000.0])
    """
    headers, rows, name, line0, sep = _read_table(src, sheet)
    if not rows:
        raise InputError(f"the log {name} has a header but no data rows", param="log")
    # a second header row of units ("t,p" then "s,bar(g)"): fold it into the headers
    if len(rows) > 1 and _is_unit_row(rows[0]) and not _is_unit_row(rows[1]):
        headers = [f"{h} [{u.strip()}]" if u.strip() and "[" not in h else h
                   for h, u in zip(headers, list(rows[0]) + [""] * (len(headers) - len(rows[0])), strict=False)]
        rows = rows[1:]
        line0 += 1
    explicit = {"t": time_col, "p": p_col, "T": T_col, "p1": p1_col, "u": u_col, "mark": mark_col}
    roles: dict[str, int] = {}
    extra_T: list[int] = []
    extra_X: list[int] = []
    for erole, col in explicit.items():
        if col is None:
            continue
        matches = [i for i, h in enumerate(headers) if h == col or _split_header(h)[0] == col]
        if not matches:
            raise InputError(f"no column {col!r} in {name} (columns: {', '.join(headers)})", param=_PARAM[erole])
        roles[erole] = matches[0]
    for i, h in enumerate(headers):
        if i in roles.values():
            continue
        nm, un = _split_header(h)
        role: str | None = _role_of(nm, un)
        if role is None and not un:
            for rr in ("t", "p", "T", "p1"):
                nm2, un2 = _underscore_unit(nm, rr)
                if un2 and _role_of(nm2, un2) == rr:
                    role = rr
                    break
        if role is None:
            if others:
                extra_X.append(i)
            continue
        if role in roles:
            if role == "T":
                extra_T.append(i)
            continue
        roles[role] = i
    if "t" not in roles:
        raise InputError(f"no time column in {name} (columns: {', '.join(headers)}): name it 't [s]' "
                         "or give --time-col", param="time_col")
    if "p" not in roles:
        raise InputError(f"no pressure column in {name} (columns: {', '.join(headers)}): name it "
                         "'p [bar(g)]' or give --p-col", param="p_col")
    # decimal comma: ';' or tab separated files with '1,5' style numbers
    decimal_comma = sep in (";", "\t") and any(re.match(r"^\s*[-+]?\d+,\d+\s*$", c) for r in rows[:20] for c in r)
    notes: list[str] = []
    units: dict[str, str] = {}
    columns: dict[str, str] = {}
    opts = {"t": t_unit, "p": p_unit, "T": T_unit, "p1": p_unit}
    all_roles = list(roles.items()) + [(f"T{k + 2}", i) for k, i in enumerate(extra_T)]
    for role, i in all_roles:
        nm, un = _split_header(headers[i])
        base_role = "T" if role.startswith("T") else role
        if not un:
            _, un = _underscore_unit(nm, base_role)
        if opts.get(base_role) is not None:
            un = str(opts[base_role])
            notes.append(f"unit of column {headers[i]!r} taken from the option: {un}")
        units[role] = un
        columns[role] = headers[i]
    other_units: dict[str, str] = {}
    for i in extra_X:
        nm, un = _split_header(headers[i])
        if not nm or nm in {r for r, _ in all_roles} or nm in other_units:
            raise InputError(f"column {headers[i]!r}: its name {nm!r} is empty or given twice: name each column "
                             "once", param="log")
        other_units[nm] = un
        columns[nm] = headers[i]
        all_roles.append((nm, i))
    # time
    channels: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    it = roles["t"]
    tcol = headers[it]
    tvals = np.empty(len(rows))
    stamps = False
    start: str | None = None
    for k, r in enumerate(rows):
        cell = r[it].strip() if it < len(r) else ""
        if not cell:
            raise InputError(f"column {tcol!r}, row {k + 1} (line {k + line0}): the time is missing", param="time_col")
        try:
            tvals[k] = _parse_float(cell, decimal_comma)
        except ValueError:
            if k > 0:  # the rows before are numbers: this cell is a typo, not a clock time
                raise InputError(f"column {tcol!r}, row {k + 1} (line {k + line0}): cannot read {cell!r} "
                                 "as a number (time in seconds)", param="time_col") from None
            stamps = True
            break
    if stamps:
        import warnings

        import pandas as pd

        try:
            with warnings.catch_warnings():  # pandas warns about its format inference on stderr
                warnings.simplefilter("ignore")
                ts = pd.to_datetime([r[it].strip() for r in rows], errors="raise")
        except (ValueError, TypeError):
            bad = next(k for k, r in enumerate(rows) if not _is_time(r[it]))
            raise InputError(f"column {tcol!r}, row {bad + 1} (line {bad + line0}): cannot read "
                             f"{rows[bad][it]!r} as a time (seconds or a date-time)", param="time_col") from None
        tvals = (ts - ts[0]).total_seconds().to_numpy(dtype=float)
        start = ts[0].isoformat()
        notes.append(f"column {tcol!r} holds clock times: counted in seconds from the first row")
    else:
        tu = units.get("t") or ""
        if not tu:
            notes.append(f"time column {tcol!r} has no unit: seconds assumed")
            tu = "s"
        tvals = tvals * quantity(f"1 {tu}", "s", "t_unit", what=f"time column {tcol!r}")
    if not np.all(np.isfinite(tvals)):
        k = int(np.flatnonzero(~np.isfinite(tvals))[0])
        raise InputError(f"column {tcol!r}, row {k + 1} (line {k + line0}): time is not finite", param="time_col")
    d = np.diff(tvals)
    if np.any(d <= 0):
        k = int(np.flatnonzero(d <= 0)[0]) + 1
        raise InputError(f"column {tcol!r}, row {k + 1} (line {k + line0}): time {tvals[k]:g} s is not after "
                         f"{tvals[k - 1]:g} s in the row before: sort the log and remove duplicate rows",
                         param="time_col")
    for role, i in all_roles:
        if role == "t":
            continue
        col = headers[i]
        base_role = role if role in other_units else "T" if role.startswith("T") else role
        vals = np.full(len(rows), np.nan)
        for k, r in enumerate(rows):
            cell = r[i].strip() if i < len(r) else ""
            if not cell or cell.lower() in ("nan", "na", "n/a", "-", "--"):
                continue
            try:
                vals[k] = _parse_float(cell, decimal_comma)
            except ValueError:
                raise InputError(f"column {col!r}, row {k + 1} (line {k + line0}): cannot read {cell!r} as a number",
                                 param=_PARAM.get(base_role, "log")) from None
            if not math.isfinite(vals[k]):
                raise InputError(f"column {col!r}, row {k + 1} (line {k + line0}): {cell!r} is not a finite number",
                                 param=_PARAM.get(base_role, "log"))
        ok = np.isfinite(vals)
        if not np.all(ok):
            notes.append(f"column {col!r}: {int(np.sum(~ok))} empty cell(s) left out (gaps, not filled in)")
        un = units.get(role, "")
        if role in other_units:
            pass  # as logged; the unit is in Log.units
        elif base_role in ("p", "p1"):
            if not un:
                raise InputError(f"pressure column {col!r} has no unit: write the header as "
                                 f"'{col} [bar(g)]' or '{col} [bar(a)]', or give --p-unit", param="p_unit")
            f, off = _pressure_converter(un, col, base_role, p_atm)
            vals = f * vals + off
            badp = np.flatnonzero(ok & (vals <= 0))
            if badp.size:
                k = int(badp[0])
                raise InputError(f"column {col!r}, row {k + 1} (line {k + line0}): {rows[k][i].strip()} {un} is not "
                                 "a positive absolute pressure: check gauge/absolute", param="p_unit")
        elif base_role == "T":
            if not un:
                raise InputError(f"temperature column {col!r} has no unit: write '{col} [°C]' or "
                                 f"'{col} [K]', or give --T-unit", param="T_unit")
            a = temperature(f"1 {un}", "T_unit")
            b = temperature(f"2 {un}", "T_unit")
            vals = (b - a) * vals + (2 * a - b)
            badT = np.flatnonzero(ok & (vals <= 0))
            if badT.size:
                k = int(badT[0])
                raise InputError(f"column {col!r}, row {k + 1} (line {k + line0}): {rows[k][i].strip()} {un} is at "
                                 "or below absolute zero", param="T_unit")
        channels[role] = (tvals[ok], vals[ok])
    tp, pp = channels["p"]
    if tp.size < 3:
        raise InputError(f"the log {name} has only {tp.size} pressure values: a fit needs more", param="log")
    return Log(tp, pp, channels, columns, name, notes, p_atm, other_units, start)


def _is_unit_row(row: list[str]) -> bool:
    """True for a row of unit names (no cell reads as a number)."""
    cells = [c.strip() for c in row if c.strip()]
    if not cells:
        return False
    for c in cells:
        try:
            float(c.replace(",", "."))
            return False
        except ValueError:
            pass
        if re.match(r"^\d{4}-\d\d-\d\d", c):
            return False
    return all(len(c) <= 12 for c in cells)


def _is_time(cell: str) -> bool:
    import warnings

    import pandas as pd

    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            pd.to_datetime(cell.strip())
        return True
    except (ValueError, TypeError):
        return False
