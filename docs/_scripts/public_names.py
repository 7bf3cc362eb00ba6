"""The public names of airtank, for the API reference and the docstring checker.

A public name is one in ``airtank.__all__`` or in the ``__all__`` of a module whose path has
no part starting with ``_``.  Each name is attributed to the module that defines it (a
function's or class's ``__module__``; for a constant, the module that lists it), so that a
re-exported name is documented once.  Used by ``docs/_scripts/hooks.py`` (the site) and
``tests/test_docstrings.py`` (coverage ratchet).
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
from dataclasses import dataclass
from typing import Any

# subpackage -> page title of its API reference page; modules directly under airtank go to
# "foundation".
PAGES: dict[str, str] = {
    "foundation": "Foundation: errors, units, parameters, constants",
    "gas": "Gas models (airtank.gas)",
    "flow": "Flow components (airtank.flow)",
    "thermo": "Thermodynamics (airtank.thermo)",
    "calc": "Calculators (airtank.calc)",
    "sim": "Tank engine (airtank.sim)",
    "measure": "Measurement analysis (airtank.measure)",
    "system": "System simulation (airtank.system)",
    "vehicle": "Vehicles (airtank.vehicle)",
    "apps": "Applications: brake, recovery, CAES (airtank.apps)",
    "sweep": "Sweeps (airtank.sweep)",
    "cases": "Case files (airtank.cases)",
    "report": "Reports (airtank.report)",
    "web": "Web app (airtank.web)",
    "cli": "Command line internals (airtank.cli)",
}


@dataclass(frozen=True)
class PublicName:
    name: str  # the name as exported
    module: str  # the module that defines it
    obj: Any

    @property
    def qualname(self) -> str:
        return f"{self.module}.{self.name}"

    @property
    def page(self) -> str:
        parts = self.module.split(".")
        return parts[1] if len(parts) >= 2 and parts[1] in PAGES else "foundation"


def _public_modules() -> list[str]:
    import airtank

    mods = ["airtank"]
    for info in pkgutil.walk_packages(airtank.__path__, "airtank."):
        if not any(p.startswith("_") for p in info.name.split(".")[1:]):
            mods.append(info.name)
    return sorted(mods)


def _defining_module(obj: Any, listed_in: str) -> str:
    if (inspect.isfunction(obj) or inspect.isclass(obj)) and getattr(obj, "__module__", "").startswith("airtank"):
        return str(obj.__module__)
    return listed_in


def public_names() -> list[PublicName]:
    """Every public name once, sorted by defining module then name."""
    import airtank

    seen: dict[str, PublicName] = {}
    for modname in _public_modules():
        if modname.startswith("airtank.web._") or modname.endswith("__main__"):
            continue
        try:
            mod = importlib.import_module(modname)
        except ImportError:  # an optional extra that is not installed
            continue
        names = getattr(mod, "__all__", None)
        if names is None:
            continue
        for name in names:
            if name == "__version__":
                continue
            obj = getattr(mod, name)
            if modname == "airtank":
                home = _defining_module(obj, airtank._EXPORTS[name])
            else:
                home = _defining_module(obj, modname)
            pn = PublicName(name, home, obj)
            seen.setdefault(pn.qualname, pn)
    return sorted(seen.values(), key=lambda p: (p.module, p.name))
