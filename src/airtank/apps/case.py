"""Case-file entry points of the applications for :mod:`airtank.cases` (``kind = "brake"``,
``"recovery"`` or ``"caes"``): ``run_case(data)`` runs the one ``[brake]``, ``[recovery]``
or ``[caes]`` table of a case dict with the workflow's keywords; ``check_case(data)``
checks the keys without running.

>>> check_case({"kind": "caes", "caes": {"volume": "50 L", "p_max": "10 bar(g)"}})["kind"]
'caes'
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from airtank.errors import InputError

from . import _common as c

__all__ = ["check_case", "run_case"]


def _keys(kind: str) -> set[str]:
    if kind == "brake":
        from .brake import _BRAKE_KEYS as keys
    elif kind == "recovery":
        from .recovery import _RECOVERY_KEYS as keys
    else:
        from .caes import _CAES_KEYS, _CAVERN_KEYS

        keys = _CAES_KEYS | _CAVERN_KEYS  # [caes] plant = "tank" (default) | "cavern"
    return keys


def check_case(data: dict[str, Any], base_dir: Path | None = None) -> dict[str, Any]:
    """Validate the structure of an application case (keys; values are checked when it runs)."""
    kind = c.case_kind(data)
    kw = c.case_table(data, kind)
    for k in kw:
        if k not in _keys(kind):
            raise InputError(f"unknown key {k!r} in [{kind}]: use {', '.join(sorted(_keys(kind)))}",
                               param=f"{kind}.{k}")
    return {"kind": kind, "keys": sorted(kw), "runs": f"airtank.apps.{kind}.{kind}"}


def run_case(data: dict[str, Any], base_dir: Path | None = None) -> Any:
    """Run an application case dict; returns the workflow's result (with ``to_dict()``)."""
    check_case(data)
    kind = c.case_kind(data)
    kw = c.case_table(data, kind)
    if kind == "brake":
        from .brake import brake

        return brake(**kw)
    if kind == "recovery":
        from .recovery import recovery

        return recovery(**kw)
    from .caes import run_table

    return run_table(kw)
