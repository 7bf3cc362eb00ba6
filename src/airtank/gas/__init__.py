"""Gas property backends behind one interface: ideal gas and real gas (CoolProp).

``get_gas(fluid, model)`` returns an object with the methods the engine needs, all in SI
on (density [kg/m³], temperature [K]) or (pressure [Pa abs], temperature [K]):

* ``rho(p, T)``, ``pressure(rho, T)``, ``Z(rho, T)``
* ``props(rho, T)`` → ``(p, u, h, cv, dudrho_T)`` for the energy balance
* ``h_pT(p, T)``, ``kappa(p, T)``, ``T_from_rho_p(rho, p)``
* ``check(p, T, param)`` raises :class:`~airtank.errors.ModelRangeError` outside range

``model="auto"`` picks the real-gas backend where the ideal-gas density would be off by
more than 0.5 % anywhere in the run's pressure/temperature envelope (estimated with a
second-virial correlation so that CoolProp is imported only when needed).

The real gas comes in two backends: CoolProp HEOS (:mod:`airtank.gas.real`, any state of
the gas phase, ≈ 2–9 s to import) and a Helmholtz energy fitted to it
(:mod:`airtank.gas.fast`, air and nitrogen, 100–450 K up to 40 bar(a) and 100–500 K up to
300 bar(a) with a cold-side limit line, within 0.01 % of CoolProp, no import cost).
``real_backend(fluid, p_max, T_min, T_max, points=...)`` returns the fitted one where the
run's envelope lies in its range and CoolProp otherwise; ``get_gas(..., fast=True)`` does
the same after the ideal/real choice.  ``get_gas(fluid, "real")`` is CoolProp.

>>> g = get_gas("air", "ideal")
>>> round(g.rho(1e5, 293.15), 4)
1.1884
>>> choose_model("air", p_max=8e5, T_min=285.0, T_max=300.0)
'ideal'
>>> choose_model("air", p_max=200e5, T_min=280.0, T_max=300.0)
'real'
"""

from __future__ import annotations

from .base import FLUIDS, P_MAX, P_MIN, T_MAX, T_MIN, GasModel, IdealGas
from .select import (
           backend_name,
           check_gas_phase,
           choose_model,
           choose_model_path,
           dew_temperature,
           get_gas,
           real_backend,
           virial_Z,
)

__all__ = ["FLUIDS", "P_MAX", "P_MIN", "T_MAX", "T_MIN", "GasModel", "IdealGas",
           "backend_name", "check_gas_phase", "choose_model", "choose_model_path", "dew_temperature",
           "get_gas", "real_backend", "virial_Z"]
