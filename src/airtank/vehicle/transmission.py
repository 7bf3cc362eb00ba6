r"""Chain or gear transmission between the air motor and the driven wheel (review eq. 97).

.. math:: i = \frac{n_M}{n_P} = \frac{T_P}{T_M}\Big|_{\eta = 1}, \qquad
          n_M = i\,n_P, \qquad T_M = \frac{T_P}{i\,\eta_t}, \qquad P_P = \eta_t P_M

The review writes the torque ratio for a lossless chain; with the chain efficiency
:math:`\eta_t` (0.97–0.99 for a roller chain, section 8.3) the motor must supply
:math:`T_P/(i\eta_t)` so that wheel power = motor shaft power × :math:`\eta_t`.

>>> t = Transmission(57 / 19, 0.97)          # the HTB chain, i = 3
>>> round(t.motor_speed(100.0), 6), round(t.motor_torque(30.0), 4)
(300.0, 10.3093)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError

__all__ = ["Transmission"]


@dataclass(frozen=True)
class Transmission:
    """Fixed-ratio transmission.

    Parameters
    ----------
    ratio : speed ratio i = n_M/n_P [-] (> 0; 3 for the HTB's 57/19 sprockets)
    efficiency : transmission efficiency η_t [-] in (0, 1]
    """

    ratio: float
    efficiency: float = 0.97

    def __post_init__(self) -> None:
        if not (math.isfinite(self.ratio) and self.ratio > 0):
            raise InputError(f"transmission ratio {self.ratio!r} must be positive (i = n_motor/n_wheel, "
                             "e.g. 57/19 = 3)", param="ratio")
        if not (math.isfinite(self.efficiency) and 0.0 < self.efficiency <= 1.0):
            raise InputError(f"transmission efficiency {self.efficiency!r} is outside (0, 1]: a chain "
                             "is 0.97–0.99", param="efficiency")

    def motor_speed(self, n_wheel: Any) -> Any:
        """Motor speed [rpm] for a wheel speed [rpm]: n_M = i·n_P."""
        r = np.asarray(n_wheel, dtype=float) * self.ratio
        return float(r) if r.ndim == 0 else r

    def motor_torque(self, T_wheel: Any) -> Any:
        """Motor torque [N·m] for a wheel torque [N·m]: T_M = T_P/(i·η_t) when driving
        (T_P > 0); a negative wheel torque (braking) is not taken by the motor (0)."""
        T = np.asarray(T_wheel, dtype=float)
        r = np.where(T > 0, T / (self.ratio * self.efficiency), 0.0)
        return float(r) if r.ndim == 0 else r

    def wheel_power(self, P_motor: Any) -> Any:
        """Wheel power [W] from motor shaft power [W]: η_t·P_M."""
        r = np.asarray(P_motor, dtype=float) * self.efficiency
        return float(r) if r.ndim == 0 else r

    def to_dict(self) -> dict[str, Any]:
        return {"ratio": self.ratio, "efficiency": self.efficiency}
