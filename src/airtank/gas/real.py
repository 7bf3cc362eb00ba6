"""Real-gas backend: CoolProp's Helmholtz equations of state (HEOS) for air and nitrogen.

CoolProp is imported lazily (≈2 s).  Properties come from the low-level
``AbstractState`` (≈1–4 µs a call) rather than ``PropsSI`` (≈55 µs).  Air is CoolProp's
pseudo-pure fluid (Lemmon et al. 2000); nitrogen is Span et al. (2000).
"""

from __future__ import annotations

import threading
from functools import lru_cache
from typing import Any

from ..errors import ModelRangeError
from .base import FLUIDS, check_fluid, range_check


@lru_cache(maxsize=1)
def _cp() -> Any:
    from .._extras import require

    return require("CoolProp.CoolProp", extra="real", param="gas",
                   what="the CoolProp real-gas backend (used outside the fitted EOS's range: air and "
                        "nitrogen to 300 bar(a); other states and AIRTANK_REAL_GAS_BACKEND)")


def _tables_dir() -> str:
    """Cache directory for CoolProp's bicubic tables (must end with '/')."""
    import os

    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    d = os.path.join(base, "airtank", "coolprop") + "/"
    os.makedirs(d, exist_ok=True)
    return d


class RealGas:
    """Real gas through CoolProp ``AbstractState``.

    ``backend="HEOS"`` (default) evaluates the Helmholtz equation of state (≈1–4 µs a
    call); ``"BICUBIC&HEOS"`` uses CoolProp's bicubic tables (≈0.3 µs, relative error
    ≈2e-5; built once, ≈4 s, cached in ``~/.cache/airtank/coolprop/``).  Select it with the
    environment variable ``AIRTANK_REAL_GAS_BACKEND=BICUBIC&HEOS``.

    >>> g = RealGas("air")
    >>> round(g.Z(g.rho(100e5, 293.15), 293.15), 4)  # REFERENCE.md §3: 0.9881
    0.9881
    """

    name = "real"

    def __init__(self, fluid: str = "air", backend: str = "HEOS") -> None:
        self.fluid = check_fluid(fluid)
        name, self.R, *_ = FLUIDS[self.fluid]
        CP = _cp()
        self._CP = CP
        self.backend = self.backend_name = backend
        if backend.startswith(("BICUBIC", "TTSE")):
            CP.set_config_string(CP.ALTERNATIVE_TABLES_DIRECTORY, _tables_dir())
        self._name = name
        # CoolProp's AbstractState is scratch space written by every update: one per thread,
        # so that the backend object itself is never written during a run and runs can go
        # in parallel (a shared state gave threads each other's properties)
        self._local = threading.local()
        self._state()
        self._DT = CP.DmassT_INPUTS
        self._PT = CP.PT_INPUTS
        self._DP = CP.DmassP_INPUTS
        self._iU, self._iD, self._iT = CP.iUmass, CP.iDmass, CP.iT

    def _state(self) -> Any:
        s = getattr(self._local, "state", None)
        if s is None:
            s = self._local.state = self._CP.AbstractState(self.backend_name, self._name)
        return s

    def _update(self, inputs: int, a: float, b: float) -> Any:
        s = getattr(self._local, "state", None) or self._state()
        try:
            s.update(inputs, a, b)
        except ValueError as exc:
            raise ModelRangeError(f"real-gas ({self.fluid}) state outside CoolProp's range: {exc}") from None
        return s

    def rho(self, p: float, T: float) -> float:
        return float(self._update(self._PT, p, T).rhomass())

    def pressure(self, rho: float, T: float) -> float:
        return float(self._update(self._DT, rho, T).p())

    def props(self, rho: float, T: float) -> tuple[float, float, float, float, float]:
        s = self._update(self._DT, rho, T)
        return (s.p(), s.umass(), s.hmass(), s.cvmass(),
                s.first_partial_deriv(self._iU, self._iD, self._iT))

    def props_cp(self, rho: float, T: float) -> tuple[float, float, float, float, float, float]:
        s = self._update(self._DT, rho, T)
        return (s.p(), s.umass(), s.hmass(), s.cvmass(),
                s.first_partial_deriv(self._iU, self._iD, self._iT), s.cpmass())

    def h_pT(self, p: float, T: float) -> float:
        return float(self._update(self._PT, p, T).hmass())

    def u_pT(self, p: float, T: float) -> float:
        return float(self._update(self._PT, p, T).umass())

    def kappa(self, p: float, T: float) -> float:
        s = self._update(self._PT, p, T)
        return float(s.cpmass() / s.cvmass())

    def Z(self, rho: float, T: float) -> float:
        p = self.pressure(rho, T)
        return p / (rho * self.R * T)

    def T_from_rho_p(self, rho: float, p: float) -> float:
        return float(self._update(self._DP, rho, p).T())

    def T_from_rho_u(self, rho: float, u: float) -> float:
        return float(self._update(self._CP.DmassUmass_INPUTS, rho, u).T())

    def sound_speed(self, p: float, T: float) -> float:
        return float(self._update(self._PT, p, T).speed_sound())

    def check(self, p: float, T: float, param: str | None = None) -> None:
        range_check(p, T, param, "real")

    def __repr__(self) -> str:
        return f"RealGas({self.fluid!r})"
