"""The calculators of the web app (``/calc``, ``/api/calc/...``), generated from the typer
commands of :mod:`airtank.cli._calc`: every command becomes a form (its options, help texts
and defaults) and runs in-process through :func:`airtank.cli.main.main` with ``--json``, so
the web answer is the CLI's answer, number for number.

>>> cat = catalogue()
>>> [c["path"] for c in cat][:2]
['size/general', 'size/dedicated']
>>> [o["name"] for o in find("size", "general")["options"]][:3]
['demand', 'dp', 'volume']
>>> run_calc("size", "general", {"demand": "150 scf", "dp": "1 bar"})["result"]["solved_for"]
'volume'
"""

from __future__ import annotations

import contextlib
import functools
import io
import json
import re
import threading
from typing import Any

from ..errors import InputError

__all__ = ["CalcError", "catalogue", "find", "run_calc"]

_HIDDEN = {"as_json", "units", "help"}  # --json is always on; --units only changes the human table
_LOCK = threading.Lock()  # stdout/stderr are redirected for the whole process while a command runs
_EXAMPLE = re.compile(r"e\.g\.\s*'([^']+)'")


class CalcError(InputError):
    """A calculator refused its input: ``param`` is the option's name (``p_start``)."""


def _doc_first(text: str | None) -> str:
    return (text or "").strip().split("\n\n")[0].replace("\n", " ").strip()


@functools.lru_cache(maxsize=1)
def catalogue() -> list[dict[str, Any]]:
    """Every calculator command with its options (name, flag, help, default, kind)."""
    import typer
    import typer.main

    from ..cli import _calc

    app = typer.Typer()
    _calc.register(app)
    root = typer.main.get_command(app)
    out: list[dict[str, Any]] = []
    for gname, grp in root.commands.items():  # type: ignore[attr-defined]
        subs = list(grp.commands.items()) if hasattr(grp, "commands") else [(None, grp)]
        for cname, cmd in subs:
            opts = []
            for p in cmd.params:
                if p.name in _HIDDEN or not getattr(p, "opts", None):
                    continue
                flag = next((o for o in p.opts if o.startswith("--")), p.opts[0])
                hlp = getattr(p, "help", "") or ""
                ex = _EXAMPLE.search(hlp)
                default = p.default if p.default is not None and not callable(p.default) else None
                is_flag = bool(getattr(p, "is_flag", False))
                opts.append({"name": p.name, "flag": flag, "help": hlp, "flag_option": is_flag,
                             "default": (bool(default) if is_flag else
                                         (None if default is None else str(default))),
                             "example": ex.group(1) if ex else None})
            path = f"{gname}/{cname}" if cname else gname
            out.append({"group": gname if cname else None, "command": cname or gname, "path": path,
                        "id": path.replace("/", "-"), "title": f"airtank {path.replace('/', ' ')}",
                        "help": _doc_first(cmd.help), "group_help": _doc_first(grp.help) if cname else "",
                        "options": opts})
    out.sort(key=lambda c: c["group"] is None)  # the groups first (size, leak, energy), then the single commands
    return out


def find(group: str | None, command: str) -> dict[str, Any] | None:
    """The catalogue entry of ``airtank GROUP COMMAND`` (``group=None`` for single commands)."""
    for c in catalogue():
        if c["group"] == group and c["command"] == command:
            return c
    return None


def _norm(name: str) -> str:
    return name.strip().lstrip("-").replace("-", "_")


_OPT_IN_MSG = re.compile(r"'(--[A-Za-z0-9][A-Za-z0-9-]*)'")


def _capture(argv: list[str]) -> tuple[int, str, str]:
    from ..cli.main import main

    out, err = io.StringIO(), io.StringIO()
    with _LOCK, contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main(argv)
        except Exception as exc:  # an unexpected failure of a calculator: a message, not a 500
            rc = -1
            err.write(f"error: the calculation failed ({type(exc).__name__}: {exc}); check the inputs\n")
    return rc, out.getvalue(), err.getvalue().strip()


def run_calc(group: str | None, command: str, options: dict[str, Any], units: str = "si") -> dict[str, Any]:
    """Run ``airtank [GROUP] COMMAND --opt=value ... --json`` in-process.

    Returns ``{"command": argv, "result": <the CLI's JSON>, "text": <the CLI's table in
    ``units`` (si or imperial)>, "warnings": stderr}``; raises :class:`CalcError` whose
    ``param`` is the option named by the CLI's ``error: --opt: ...`` line.
    """
    entry = find(group, command)
    if entry is None:
        raise CalcError(f"no calculator 'airtank {(group + ' ') if group else ''}{command}'", param="command")
    known = {o["name"]: o for o in entry["options"]}
    argv: list[str] = [entry["group"], command] if entry["group"] else [command]
    for key, value in options.items():
        name = _norm(str(key))
        opt = known.get(name)
        if opt is None:
            raise CalcError(f"{key}: unknown option of {entry['title']} (options: "
                            f"{', '.join(o['flag'] for o in entry['options'])})", param=str(key))
        if opt["flag_option"]:
            if value in (True, "true", "on", "1", "yes"):
                argv.append(opt["flag"])
            elif value not in (False, None, "", "false", "off", "0", "no"):
                raise CalcError(f"{opt['flag']}: is a switch: true or false, got {value!r}", param=name)
            continue
        if value is None or (isinstance(value, str) and not value.strip()):
            continue
        if isinstance(value, bool) or not isinstance(value, str | int | float):
            raise CalcError(f"{opt['flag']}: write the value as a string with its unit", param=name)
        argv.append(f"{opt['flag']}={str(value).strip()}")
    rc, stdout, text = _capture([*argv, "--json"])
    if rc != 0:
        line = next((ln for ln in text.splitlines() if ln.startswith("error:")), text or "error: failed")
        msg = line[len("error:"):].strip()
        m = re.match(r"(--[A-Za-z0-9][A-Za-z0-9-]*):\s*(.*)$", msg)
        param = "body"
        if m:
            param = _norm(m.group(1))
        else:
            m2 = _OPT_IN_MSG.search(msg)
            if m2:
                param = _norm(m2.group(1))
        if param != "body" and param not in known:
            param = "body"
        raise CalcError(msg, param=param)
    try:
        result = json.loads(stdout)
    except ValueError:
        raise CalcError("the calculator printed no JSON: " + (stdout[:200] or text), param="body") from None
    rc2, human, _ = _capture([*argv, f"--units={'imperial' if units == 'imperial' else 'si'}"])
    return {"command": ["airtank", *argv, "--json"], "result": result, "text": human if rc2 == 0 else "",
            "warnings": text}
