"""The fits of a log file, by the names the CLI and case files use: ``flow``, ``jis``,
``receiving``, ``polytropic``, ``heat``, ``leak``.

Each function reads the log (CSV or Excel; columns, units and gauge/absolute from the
headers or from the ``*_col`` / ``*_unit`` keywords, ``p_atm`` as text), checks the options
that belong together and runs the fit of its module (:func:`~airtank.measure.flow.fit_flow`,
:func:`~airtank.measure.flow.jis_effective_area`,
:func:`~airtank.measure.receiving.receiving_flow`,
:func:`~airtank.measure.thermo.fit_polytropic`, :func:`~airtank.measure.thermo.fit_heat`,
:func:`~airtank.measure.leak.fit_leak`); it returns that fit's result (``values``,
``warnings``, ``assumptions``, ``to_dict(series=...)``, ``plot(path)``).  ``airtank fit
...`` and ``kind = "fit"`` cases call them.

>>> from pathlib import Path
>>> logs = Path(__file__).resolve().parents[3] / "examples" / "logs"
>>> r = FITS["flow"](str(logs / "discharge_isothermal.csv"), volume="10 L")
>>> sorted(k for k in r.values if k in ("C_m3_s_Pa", "b"))
['C_m3_s_Pa', 'b']
>>> flow(str(logs / "discharge_isothermal.csv"))
Traceback (most recent call last):
...
airtank.errors.InputError: the tank volume is needed, e.g. --volume '10 L'
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ..errors import InputError

__all__ = ["FITS", "flow", "heat", "jis", "leak", "polytropic", "read", "receiving"]


def read(path: Any, *, time_col: str | None = None, p_col: str | None = None, T_col: str | None = None,
         p1_col: str | None = None, u_col: str | None = None, mark_col: str | None = None,
         t_unit: str | None = None, p_unit: str | None = None, T_unit: str | None = None,
         p_atm: str | None = None, sheet: str | None = None) -> Any:
    """Read a log; ``p_atm`` is the site's barometric pressure as text (absolute, 50–120 kPa),
    ``sheet`` an Excel sheet name or index."""
    from .. import params
    from .log import read_log

    pa = float(params.parse("p_atm", p_atm))
    sh: Any = sheet
    if sheet is not None and sheet.isdigit():
        sh = int(sheet)
    return read_log(path, time_col=time_col, p_col=p_col, T_col=T_col, p1_col=p1_col, u_col=u_col,
                    mark_col=mark_col, t_unit=t_unit, p_unit=p_unit, T_unit=T_unit, p_atm=pa, sheet=sh)


def flow(log: Any, *, volume: str | None = None, back: str | None = None, supply: str | None = None,
         T_supply: str | None = None, thermal: str = "isothermal", n: float | None = None,
         b: float | None = None, m: float | None = None, fit_m: bool = False, T0: str | None = None,
         vessel: str | None = None, t_start: str | None = None, t_end: str | None = None,
         bootstrap: int = 0, fluid: str = "air", gas: str = "ideal",
         time_col: str | None = None, p_col: str | None = None, T_col: str | None = None,
         t_unit: str | None = None, p_unit: str | None = None, T_unit: str | None = None,
         p_atm: str | None = None, sheet: str | None = None) -> Any:
    """C, b (and m) of a component from a tank discharge or charge record (ISO 6358-2 tank method)."""
    from .flow import fit_flow

    if volume is None:
        raise InputError("the tank volume is needed, e.g. --volume '10 L'", param="volume")
    lg = read(log, time_col=time_col, p_col=p_col, T_col=T_col, t_unit=t_unit, p_unit=p_unit,
              T_unit=T_unit, p_atm=p_atm, sheet=sheet)
    return fit_flow(lg, volume, back=back, supply=supply, T_supply=T_supply, thermal=thermal, n=n, b=b, m=m,
                    fit_m=fit_m, T0=T0, vessel=vessel, t_start=t_start, t_end=t_end, bootstrap=bootstrap,
                    fluid=fluid, gas=gas)


def jis(log: Any, *, volume: str | None = None, p_start: str | None = None, p_end: str = "0.25 MPa(g)",
        T0: str | None = None, time_col: str | None = None, p_col: str | None = None,
        T_col: str | None = None, t_unit: str | None = None, p_unit: str | None = None,
        T_unit: str | None = None, p_atm: str | None = None, sheet: str | None = None) -> Any:
    """Effective area S of the JIS B 8390 discharge test."""
    from .flow import jis_effective_area

    if volume is None:
        raise InputError("the tank volume is needed, e.g. --volume '10 L'", param="volume")
    lg = read(log, time_col=time_col, p_col=p_col, T_col=T_col, t_unit=t_unit, p_unit=p_unit,
              T_unit=T_unit, p_atm=p_atm, sheet=sheet)
    return jis_effective_area(lg, volume, p_start=p_start, p_end=p_end, T0=T0)


def receiving(log: Any, *, volume: str | None = None, p1: str | None = None, T1: str | None = None,
              method: str = "energy", window: str | None = None, kappa: float = 1.4,
              time_col: str | None = None, p_col: str | None = None, p1_col: str | None = None,
              u_col: str | None = None, t_unit: str | None = None, p_unit: str | None = None,
              p_atm: str | None = None, sheet: str | None = None) -> Any:
    """Flow through a valve from the pressure rise of a receiving tank (review eqs. 13–17), q = f(u)."""
    from .receiving import receiving_flow

    if volume is None:
        raise InputError("the receiving tank volume is needed, e.g. --volume '5 L'", param="volume")
    lg = read(log, time_col=time_col, p_col=p_col, p1_col=p1_col, u_col=u_col, t_unit=t_unit,
              p_unit=p_unit, p_atm=p_atm, sheet=sheet)
    return receiving_flow(lg, volume, p1=p1, T1=T1, kappa=kappa, method=method, window=window)


def polytropic(log: Any, *, volume: str | None = None, component: str | None = None,
               back: str | None = None, supply: str | None = None, T0: str | None = None,
               t_start: str | None = None, t_end: str | None = None,
               time_col: str | None = None, p_col: str | None = None, T_col: str | None = None,
               t_unit: str | None = None, p_unit: str | None = None, T_unit: str | None = None,
               p_atm: str | None = None, sheet: str | None = None) -> Any:
    """Polytropic index n (review eqs. 56–57: slope and instantaneous)."""
    from .thermo import fit_polytropic

    lg = read(log, time_col=time_col, p_col=p_col, T_col=T_col, t_unit=t_unit, p_unit=p_unit,
              T_unit=T_unit, p_atm=p_atm, sheet=sheet)
    return fit_polytropic(lg, volume=volume, component=component, back=back, supply=supply, T0=T0,
                          t_start=t_start, t_end=t_end)


def heat(log: Any, *, volume: str | None = None, vessel: str | None = None, T_wall: str | None = None,
         law: str = "natural", sensor_lag: bool = True, t_start: str | None = None,
         t_end: str | None = None, time_col: str | None = None, p_col: str | None = None,
         T_col: str | None = None, t_unit: str | None = None, p_unit: str | None = None,
         T_unit: str | None = None, p_atm: str | None = None, sheet: str | None = None,
         sensor_tau: str | None = None) -> Any:
    """Thermal time constant and inner heat-transfer coefficient from the recovery of a closed tank."""
    from .thermo import fit_heat

    lg = read(log, time_col=time_col, p_col=p_col, T_col=T_col, t_unit=t_unit, p_unit=p_unit,
              T_unit=T_unit, p_atm=p_atm, sheet=sheet)
    return fit_heat(lg, volume, vessel=vessel, T_wall=T_wall, law=law, sensor_lag=sensor_lag,
                    t_start=t_start, t_end=t_end, sensor_tau=sensor_tau)


def leak(log: Any, *, volume: str | None = None, n: float = 1.0, T: str | None = None,
         two_interval: bool = False, reference_flow: str | None = None, interval1: str | None = None,
         interval2: str | None = None, split: bool = True, spc: str = "0.1 kWh/Nm3",
         hours: float = 8760.0, rate: float = 0.0, intensity: float = 0.2958,
         time_col: str | None = None, p_col: str | None = None, T_col: str | None = None,
         mark_col: str | None = None, t_unit: str | None = None, p_unit: str | None = None,
         T_unit: str | None = None, p_atm: str | None = None, sheet: str | None = None) -> Any:
    """Leak flow from a pressure-decay record (eqs. 18, 25–35), its power, energy, cost and CO₂."""
    from .leak import fit_leak

    if volume is None:
        raise InputError("the volume under test (receiver and piping) is needed, e.g. --volume '2 m3'", param="volume")
    if two_interval and reference_flow is None:
        raise InputError("--two-interval needs --reference-flow, e.g. '50 L/min ANR'", param="reference_flow")
    if (interval1 is not None or interval2 is not None) and not two_interval and interval2 is not None:
        raise InputError("--interval2 belongs to the two-interval method: add --two-interval", param="interval2")
    lg = read(log, time_col=time_col, p_col=p_col, T_col=T_col, mark_col=mark_col, t_unit=t_unit,
              p_unit=p_unit, T_unit=T_unit, p_atm=p_atm, sheet=sheet)
    if two_interval and interval2 is None and not lg.has("mark"):
        raise InputError("--two-interval needs a mark column (0 leak only, 1 with the reference flow) or "
                         "--interval1/--interval2", param="interval2")
    return fit_leak(lg, volume, n=n, T=T, reference_flow=reference_flow if two_interval else None,
                    interval1=interval1, interval2=interval2 if two_interval else None, split=split, spc=spc,
                    hours=hours, rate=rate, intensity=intensity)


#: the fits by the name of their command (``airtank fit NAME LOG``, ``command = "NAME"`` in a fit case)
FITS: dict[str, Callable[..., Any]] = {"flow": flow, "jis": jis, "receiving": receiving,
                                       "polytropic": polytropic, "heat": heat, "leak": leak}
