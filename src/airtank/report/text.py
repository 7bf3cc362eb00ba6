"""Results as short text tables: the CLI's human output and the web app's text view.

:func:`calculator_rows` turns a calculator's result dict (:mod:`airtank.calc.solve`) into
``(label, text)`` rows in SI or imperial units, following the rows of its
:class:`~airtank.cases.calculators.Calculator`; :func:`table` lays rows out as a rich
table, :func:`table_text` as plain text (what ``airtank ...`` prints to a file or pipe).

>>> from airtank.cases.calculators import find
>>> calc = find("size general")
>>> data = {"V_m3": 4.3038, "dp_Pa": 1e5, "free_air_m3": 4.2475, "p_atm_Pa": 101325.0,
...         "free_air_reference": {"T_K": 293.15}}
>>> calculator_rows(calc, data)[0]
('volume', '4.3038 m³ (4303.8 L)')
>>> calculator_rows(calc, data, "imperial")[1]
('pressure drop', '14.504 psi')
"""

from __future__ import annotations

from typing import Any

__all__ = ["calculator_rows", "table", "table_text"]

_FT3 = 0.3048**3
_GAL = 3.785411784e-3
_PSI = 6894.757293168


def _refstr(p_atm: float, T: float) -> str:
    return f" at {p_atm / 1e3:.6g} kPa, {T - 273.15:.4g} °C"


def format_value(kind: str, v: float, units: str, p_atm: float | None, T: float | None) -> str:
    """One value of a calculator result as text; ``kind`` says what it is (``"V"`` volume,
    ``"free"`` free-air volume, ``"q"`` free-air flow, ``"p"`` pressure, ``"E"`` energy …)."""
    imp = units == "imperial"
    if kind == "V":
        return f"{v / _GAL:.5g} gal ({v / _FT3:.5g} ft³)" if imp else f"{v:.5g} m³ ({v * 1e3:.5g} L)"
    if kind in ("free", "q"):
        from airtank.constants import R_AIR, RHO_SCF

        assert p_atm is not None and T is not None, "a free-air row needs p_atm_Pa and the reference T in the result"
        to_std = p_atm / (R_AIR * T) / RHO_SCF / _FT3  # free-air m³ -> scf (14.7 psia, 68 °F)
        if kind == "free":
            return f"{v * to_std:.5g} scf" if imp else f"{v:.5g} m³ free air" + _refstr(p_atm, T)
        return f"{v * 60 * to_std:.5g} scfm" if imp else f"{v * 60:.5g} m³/min free air" + _refstr(p_atm, T)
    if kind == "p":
        from airtank.units import format_pressure

        assert p_atm is not None, "a pressure row needs p_atm_Pa in the result"
        return format_pressure(v, "psi" if imp else "bar", gauge=True, p_atm=p_atm) + " = " + \
            format_pressure(v, "psi" if imp else "bar", p_atm=p_atm)
    if kind == "dp":
        return f"{v / _PSI:.5g} psi" if imp else f"{v / 1e5:.5g} bar"
    if kind == "t":
        return f"{v:.5g} s ({v / 60:.4g} min)"
    if kind == "E":
        return f"{v / 3.6e6:.5g} kWh ({v / 1055.05585:.5g} Btu)" if imp else f"{v / 3.6e6:.5g} kWh ({v / 1e3:.5g} kJ)"
    if kind == "P":
        return f"{v / 745.699872:.5g} hp ({v / 1e3:.5g} kW)" if imp else f"{v / 1e3:.5g} kW"
    if kind == "m":
        return f"{v / 0.45359237:.5g} lb" if imp else f"{v:.5g} kg"
    if kind == "kg/m3":
        return format_value("m", v, units, p_atm, T) + " per m³"
    if kind == "kWh/m3":
        return f"{v / 3.6e6:.4g} kWh/m³"
    if kind == "Wh/kg":
        return f"{v / 3.6e3:.4g} Wh/kg"
    if kind == "%":
        return f"{100 * v:.4g} %"
    if kind == "rate":
        return f"{v * 3600:.5g} /h"
    if kind == "kWh":
        return f"{v:.6g} kWh/year"
    if kind == "co2":
        return f"{v / 0.45359237:.6g} lb CO₂/year" if imp else f"{v:.6g} kg CO₂/year"
    return f"{v:.6g}"


def calculator_rows(calc: Any, data: dict[str, Any], units: str = "si") -> list[tuple[str, str]]:
    """The human table of a calculator result: the rows of ``calc`` whose value is there."""
    p_atm = data.get("p_atm_Pa")
    ref = data.get("free_air_reference")
    T = ref.get("T_K") if isinstance(ref, dict) else data.get("T_K")
    cur = data.get("currency") or ""
    out: list[tuple[str, str]] = []
    for label, key, kind in calc.rows:
        v = data.get(key)
        if v is None:
            continue
        if kind == "comparison":  # {name: {E_J_per_kg, E_J_per_m3, source}}
            out += [(k, f"{c['E_J_per_kg'] / 3.6e3:.4g} Wh/kg, {c['E_J_per_m3'] / 3.6e6:.4g} kWh/m³  "
                        f"({c['source']})") for k, c in v.items()]
            continue
        label = label.format(currency=cur).strip()
        txt = v if isinstance(v, str) else format_value(kind, float(v), units, p_atm, T)
        if key == "cost_per_year" and cur and cur not in label:
            txt = f"{txt} {cur}"
        out.append((label, txt))
    out += [("assumed", a) for a in data.get("assumptions") or [] if isinstance(a, str)]
    return out


def table(title: str, rows: list[tuple[str, str]]) -> Any:
    """A two-column rich table of name/value."""
    from rich.markup import escape
    from rich.table import Table

    t = Table(title=title, show_header=False, box=None, pad_edge=False)
    t.add_column(style="bold")
    t.add_column()
    for k, v in rows:
        t.add_row(escape(str(k)), escape(str(v)))
    return t


def table_text(title: str, rows: list[tuple[str, str]]) -> str:
    """The table as plain text, as the CLI prints it when its output is not a terminal."""
    import io

    from rich.console import Console

    buf = io.StringIO()
    Console(file=buf).print(table(title, rows))
    return buf.getvalue()
