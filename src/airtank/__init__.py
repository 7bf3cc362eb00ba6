"""airtank -- compressed-air receiver tanks and the pneumatic systems around them.

The public surface is ``airtank.__all__``; names are imported lazily so that
``import airtank`` stays fast (no SciPy, CoolProp or plotly until they are needed).

>>> import airtank
>>> "discharge" in airtank.__all__
True
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

# name -> module that defines it.  Each area keeps its own block.
_EXPORTS: dict[str, str] = {
    # --- foundation ---
    "AirtankError": "airtank.errors",
    "InputError": "airtank.errors",
    "ModelRangeError": "airtank.errors",
    "ConvergenceError": "airtank.errors",
    # --- flow components (issue 2) ---
    "ISO6358": "airtank.flow.components",
    "Orifice": "airtank.flow.components",
    "Nozzle": "airtank.flow.components",
    "Series": "airtank.flow.network",
    "Parallel": "airtank.flow.network",
    "component": "airtank.flow.spec",
    # --- gas (issue 2) ---
    "get_gas": "airtank.gas",
    # --- engine (issue 2) ---
    "Tank": "airtank.sim.tank",
    "Vessel": "airtank.sim.tank",
    "discharge": "airtank.sim.api",
    "charge": "airtank.sim.api",
    "charge_discharge": "airtank.sim.api",
    "tank_to_tank": "airtank.sim.api",
    "flow": "airtank.sim.api",
    "TankResult": "airtank.sim.result",
    # --- calculators (issue 3) ---
    # --- measurement (issue 4) ---
    # --- vehicle (issue 5) ---
    # --- system simulation (issue 6) ---
    # --- applications (issue 7) ---
    # --- sweeps (issue 8) ---
    # --- cases / report / web (issue 9) ---
}

__all__ = [*sorted(_EXPORTS), "__version__"]


def __getattr__(name: str) -> Any:
    try:
        mod = _EXPORTS[name]
    except KeyError:
        raise AttributeError(f"module 'airtank' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(mod), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
