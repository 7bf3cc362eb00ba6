r"""An air heater / heat exchanger before the motor (review §7.4: "it can improve the
efficiency of the compressed air motor by installing an air heater"), issue 18 item 4.

The air leaves the regulator and its lines at the ambient temperature :math:`T_a` (the
vehicle model's assumption) and passes a heat exchanger of effectiveness ε against a heat
source at :math:`T_h`:

.. math:: T_M = T_a + \varepsilon\,(T_h - T_a), \qquad
          \dot Q = \dot m\,[h(p_M, T_M) - h(p_M, T_a)]

* ``exhaust``: waste heat (an engine's exhaust, a battery or electronics cooler) at
  :math:`T_h`; the heat is free.
* ``fuel``: a burner whose hot gas is at :math:`T_h`; the fuel energy is
  :math:`\dot Q/\eta_b` (burner efficiency).
* ``ambient``: :math:`T_h = T_a`: against air that already is at ambient it gains nothing
  (in this model the regulator's lines already bring the air to ambient — an ambient
  exchanger is what that assumption stands for); it is refused with that explanation.

A positive-displacement motor (vane or piston) fills the same volumes at the same pressure
whatever the temperature, so it gives the same torque from less air: the mass flow falls as
:math:`\rho(p_M, T_M) \propto 1/T_M` (ideal gas) and, at constant speed and torque, the
range rises by :math:`T_M/T_a` — what :func:`airtank.vehicle.simulate` shows with a heater.

>>> h = Heater("exhaust", 0.8, 393.15)
>>> round(h.outlet(293.15), 2)
373.15
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from ..errors import InputError

__all__ = ["SOURCES", "Heater"]

SOURCES = ("exhaust", "fuel", "ambient")


@dataclass(frozen=True)
class Heater:
    """Heat exchanger before the motor.

    Parameters
    ----------
    source : "exhaust" or "fuel" ("ambient" is refused, see the module docstring)
    effectiveness : ε in (0, 1]
    T_hot : temperature of the heat source [K]
    burner_efficiency : fuel source only, heat to the air / fuel energy (0, 1]
    """

    source: str
    effectiveness: float
    T_hot: float
    burner_efficiency: float = 1.0

    def __post_init__(self) -> None:
        if self.source not in SOURCES:
            raise InputError(f"heater source {self.source!r}: use one of {', '.join(SOURCES)}", param="source")
        if self.source == "ambient":
            raise InputError("heater source 'ambient': the model already takes the air at the motor at ambient "
                             "temperature (the regulator's lines act as an ambient heat exchanger), so an "
                             "ambient heater gains nothing here; give an 'exhaust' or 'fuel' source with its "
                             "temperature", param="source")
        if not (math.isfinite(self.effectiveness) and 0.0 < self.effectiveness <= 1.0):
            raise InputError(f"heater effectiveness {self.effectiveness!r} is outside (0, 1]",
                             param="effectiveness")
        if not (math.isfinite(self.T_hot) and self.T_hot > 0):
            raise InputError(f"heat-source temperature must be positive, got {self.T_hot!r} K", param="temperature")
        if not (math.isfinite(self.burner_efficiency) and 0.0 < self.burner_efficiency <= 1.0):
            raise InputError(f"burner efficiency {self.burner_efficiency!r} is outside (0, 1]",
                             param="burner_efficiency")

    def outlet(self, T_in: float) -> float:
        """Air temperature leaving the exchanger [K] for air entering at T_in [K]."""
        if self.T_hot <= T_in:
            raise InputError(f"the heat source at {self.T_hot - 273.15:.4g} °C is not above the air's "
                             f"{T_in - 273.15:.4g} °C: it would cool the air", param="temperature")
        return T_in + self.effectiveness * (self.T_hot - T_in)

    def fuel_factor(self) -> float:
        """Fuel energy per unit of heat given to the air (0 for free waste heat)."""
        return 1.0 / self.burner_efficiency if self.source == "fuel" else 0.0

    def to_dict(self) -> dict[str, Any]:
        return {"source": self.source, "effectiveness": self.effectiveness, "T_hot_K": self.T_hot,
                "burner_efficiency": self.burner_efficiency}
