"""The calculators of the web app (``/calc``, ``/api/calc/...``), made from
:data:`airtank.cases.calculators.CALCULATORS`, the table the CLI's calculator commands are
made from: every calculator becomes a form (its options, help texts and defaults) and runs
its function of :mod:`airtank.calc.solve`, so the web answer is the CLI's ``--json``
answer, number for number, and the text is the CLI's table.

>>> cat = catalogue()
>>> [c["path"] for c in cat][:2]
['size/general', 'size/dedicated']
>>> [o["name"] for o in find("size", "general")["options"]][:3]
['demand', 'dp', 'volume']
>>> run_calc("size", "general", {"demand": "150 scf", "dp": "1 bar"})["result"]["solved_for"]
'volume'
"""

from __future__ import annotations

import functools
import re
from typing import Any

from ..errors import AirtankError, InputError

__all__ = ["EXAMPLES", "CalcError", "catalogue", "find", "run_calc"]

_EXAMPLE = re.compile(r"e\.g\.\s*'([^']+)'")
_OPT_IN_MSG = re.compile(r"'(--[A-Za-z0-9][A-Za-z0-9-]*)'")


#: a complete example of every calculator: the values a form can run with as they are (the help
#: texts' "e.g." values name one option each and may leave a required one out); each is run by
#: tests/test_web_calc.py
EXAMPLES: dict[str, dict[str, str]] = {
    "size/general": {"demand": "150 scf", "dp": "1 bar"},
    "size/dedicated": {"flow": "100 scfm", "duration": "2 min", "p_start": "7 bar(g)", "p_end": "5.5 bar(g)"},
    "size/metered": {"flow": "100 scfm", "metered_flow": "40 scfm", "duration": "2 min", "p_start": "7 bar(g)",
                     "p_end": "5.5 bar(g)"},
    "size/bridging": {"flow": "100 scfm", "distance": "250 ft", "velocity": "25 ft/s", "dp": "1 bar"},
    "size/cycle": {"capacity": "100 scfm", "dp": "1 bar", "load_time": "10 min", "unload_time": "10 min"},
    "size/loadunload": {"capacity": "100 scfm", "demand": "60 scfm", "cycles": "30/h", "p_max": "8 bar(g)",
                        "p_min": "7 bar(g)"},
    "size/usable": {"volume": "1000 gal", "p_start": "110 psig", "p_end": "90 psig"},
    "leak/decay": {"volume": "500 L", "p_start": "7 bar(g)", "p_end": "5 bar(g)", "duration": "5 min",
                   "spc": "0.2 kW/scfm", "hours": "8760 h", "rate": "0.15 EUR/kWh", "ei": "0.2958 kg/kWh"},
    "leak/timing": {"capacity": "100 scfm", "load_time": "20 s", "unload_time": "60 s", "spc": "0.2 kW/scfm",
                    "hours": "8760 h", "rate": "0.15 EUR/kWh", "ei": "0.2958 kg/kWh"},
    "leak/two-interval": {"reference_flow": "100 scfm", "volume": "500 L", "p_start1": "7 bar(g)",
                          "p_end1": "6 bar(g)", "duration1": "60 s", "p_start2": "7 bar(g)", "p_end2": "6 bar(g)",
                          "duration2": "30 s"},
    "leak/orifice": {"diameter": "3 mm", "pressure": "100 psig", "spc": "0.2 kW/scfm", "hours": "8760 h",
                     "rate": "0.15 EUR/kWh", "ei": "0.2958 kg/kWh"},
    "leak/bag": {"diameter": "10 in", "height": "20 in", "fill_time": "12 s", "spc": "0.2 kW/scfm",
                 "hours": "8760 h", "rate": "0.15 EUR/kWh", "ei": "0.2958 kg/kWh"},
    "leak/cost": {"flow": "20 scfm", "spc": "0.1 kWh/Nm3", "hours": "8760 h", "rate": "0.15 EUR/kWh",
                  "ei": "0.2958 kg/kWh"},
    "energy/stored": {"volume": "500 L", "pressure": "300 bar(g)"},
    "energy/usable": {"volume": "500 L", "p_start": "7 bar(g)"},
    "energy/density": {"pressure": "300 bar(g)", "stress": "300 MPa", "material_density": "1600 kg/m3"},
    "indicators": {"power": "75 kW", "flow": "12 Nm3/min", "pressure": "7 bar(g)", "hours": "6000 h",
                   "rate": "0.15 EUR/kWh", "ei": "0.667 kg/kWh"},
    "savings": {"power": "90 kW", "p_old": "7 bar(g)", "p_new": "6 bar(g)", "hours": "8760 h",
                "rate": "0.15 EUR/kWh", "ei": "0.2958 kg/kWh"},
    "cylinder": {"bore": "50 mm", "rod": "20 mm", "stroke": "200 mm", "p_extend": "6 bar(g)", "rate": "10/min",
                 "dead_volume": "5 cm3", "spc": "0.2 kW/scfm", "hours": "8760 h", "rate_price": "0.15 EUR/kWh",
                 "ei": "0.2958 kg/kWh"},
    # issue 18 (review2)
    "mass-balance": {"volume": "1 m3", "p_start": "0 bar(g)", "p_end": "7 bar(g)", "t_end": "60 degC"},
    "air-power": {"flow": "600 L/min ANR", "pressure": "6 bar(g)"},
    "inlet-savings": {"power": "90 kW", "t_old": "35 degC", "t_new": "25 degC", "hours": "6000 h",
                      "rate": "0.15 EUR/kWh"},
    "humidity": {"flow": "10 m3/min FAD", "pressure": "7 bar(g)", "rh": "0.7", "t_receiver": "35 degC",
                 "dryer": "refrigerated"},
}


class CalcError(InputError):
    """A calculator refused its input: ``param`` is the option's name (``p_start``)."""


def _doc_first(text: str | None) -> str:
    return (text or "").strip().split("\n\n")[0].replace("\n", " ").strip()


@functools.lru_cache(maxsize=1)
def catalogue() -> list[dict[str, Any]]:
    """Every calculator command with its options (name, flag, help, default, kind)."""
    from ..cases.calculators import CALCULATORS, GROUPS

    out: list[dict[str, Any]] = []
    for calc in CALCULATORS:
        opts = []
        example = EXAMPLES.get(calc.path.replace(" ", "/"), {})
        for o in calc.options:
            ex = _EXAMPLE.search(o.help)
            if example:  # the placeholder of a field: its value in the complete example, else none
                ex = None
                shown = example.get(o.name)
            is_flag = o.type is bool
            opts.append({"name": o.name, "flag": o.cli_flag, "help": o.help, "flag_option": is_flag,
                         "default": (bool(o.default) if is_flag else (None if o.default is None else str(o.default))),
                         "example": (shown if example else (ex.group(1) if ex else None))})
        path = calc.path.replace(" ", "/")
        out.append({"group": calc.group, "command": calc.command, "path": path, "id": path.replace("/", "-"),
                    "title": f"airtank {calc.path}", "help": _doc_first(calc.help),
                    "group_help": _doc_first(GROUPS[calc.group]) if calc.group else "", "options": opts,
                    "example": dict(example)})
    out.sort(key=lambda c: c["group"] is None)  # the groups first (size, leak, energy), then the single commands
    return out


def find(group: str | None, command: str) -> dict[str, Any] | None:
    """The catalogue entry of ``airtank GROUP COMMAND`` (``group=None`` for single commands)."""
    for c in catalogue():
        if c["group"] == group and c["command"] == command:
            return c
    return None


def _refused(calc: Any, exc: AirtankError) -> CalcError:
    """A calculator's error as the CLI words it (``--p-start: ...``), naming the option."""
    opt = calc.option(exc.param) if exc.param else None
    if opt is not None:
        return CalcError(f"{opt.cli_flag}: {exc.message}", param=opt.name)
    if exc.param:  # not an option of this calculator: said as the CLI says it, on the request
        return CalcError(f"--{exc.param.replace('_', '-')}: {exc.message}", param="body")
    m = _OPT_IN_MSG.search(exc.message)  # an error that names the option in its text only
    name = m.group(1)[2:].replace("-", "_") if m else ""
    return CalcError(exc.message, param=name if calc.option(name) is not None else "body")


def run_calc(group: str | None, command: str, options: dict[str, Any], units: str = "si") -> dict[str, Any]:
    """Run the calculator ``[GROUP] COMMAND`` on ``options`` (by name; text with units, switches
    true/false).

    Returns ``{"command": <the same as an airtank command line>, "result": <its --json
    object>, "text": <its table in ``units`` (si or imperial)>, "warnings": ""}``; raises
    :class:`CalcError` whose ``param`` is the option refused.
    """
    from .._json import to_jsonable
    from ..cases.calculators import find as find_calc
    from ..report.text import calculator_rows, table_text

    calc = find_calc(f"{group} {command}" if group else command)
    if calc is None:
        raise CalcError(f"no calculator 'airtank {(group + ' ') if group else ''}{command}'", param="command")
    try:
        kw = calc.bind(options)
    except InputError as exc:
        if calc.option(exc.param or "") is None:  # an unknown option
            raise CalcError(f"{exc.param}: {exc.message}", param=str(exc.param)) from None
        raise _refused(calc, exc) from None
    try:
        data = calc.run(**kw)
        result = to_jsonable(data)
    except AirtankError as exc:
        raise _refused(calc, exc) from None
    except Exception as exc:  # an unexpected failure of a calculator: a message, not a 500
        raise CalcError(f"the calculation failed ({type(exc).__name__}: {exc}); check the inputs",
                        param="body") from None
    text = table_text(calc.title, calculator_rows(calc, data, "imperial" if units == "imperial" else "si"))
    return {"command": ["airtank", *calc.argv(kw), "--json"], "result": result, "text": text, "warnings": ""}
