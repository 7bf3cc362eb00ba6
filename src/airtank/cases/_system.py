"""Adapter of ``kind = "system"`` cases to :mod:`airtank.system` (its own TOML schema).

The system package validates its keys (``receiver``, ``[[compressor]]``, ``[[demand]]``,
``simulation`` ...); this module only removes ``kind`` and wraps the result for the report.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from airtank._display import Display

from ..errors import InputError

__all__ = ["SystemOutcome", "SystemPlan"]


def _mod(name: str) -> Any:
    try:
        return importlib.import_module(name)
    except ModuleNotFoundError as exc:
        if exc.name and name.startswith(exc.name):
            raise InputError("kind: 'system' cases need the airtank.system package, which is not "
                             "installed in this version of airtank", param="kind") from None
        raise


@dataclass
class SystemPlan:
    title: str
    case: Any  #: airtank.system.case.SystemCase

    @classmethod
    def build(cls, data: dict[str, Any], base_dir: Path | None) -> SystemPlan:
        body = {k: v for k, v in data.items() if k != "kind"}
        sc = _mod("airtank.system.case").parse_case(body, base_dir=base_dir)
        return cls(title=sc.title, case=sc)

    def describe(self) -> dict[str, Any]:
        c = self.case
        pl = c.plant
        return {"runs": "airtank.system.simulate",
                "receiver_volume_m3": pl.volume, "duration_s": c.duration,
                "compressors": [{"name": k.name, "control": k.control, "fad_kg_s": k.fad,
                                 "load_pressure_Pa": k.load_pressure, "unload_pressure_Pa": k.unload_pressure}
                                for k in pl.compressors],
                "study_receiver_volumes_m3": list(c.study_volumes)}

    def run(self) -> SystemOutcome:
        res = _mod("airtank.system.workflow").simulate(self.case)
        return SystemOutcome(res)


@dataclass
class SystemOutcome(Display):
    result: Any  #: airtank.system.workflow.SystemResult

    def to_dict(self, series: bool = True) -> dict[str, Any]:
        return self.result.to_dict()

    def to_csv(self, path: str | Path) -> None:
        self.result.to_csv(path)
