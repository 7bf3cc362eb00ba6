"""Pneumatic propulsion: the air-motor vehicle (issue 5; review sections 4 and 8,
eqs. 94–103).

Modules: :mod:`~airtank.vehicle.traction` (eqs. 94–96), :mod:`~airtank.vehicle.transmission`
(eq. 97), :mod:`~airtank.vehicle.motor` (eqs. 98–103), :mod:`~airtank.vehicle.profile`
(speed profiles; :mod:`~airtank.vehicle.cycles` standard drive cycles),
:mod:`~airtank.vehicle.piston` (cylinder–crank drive and converted piston engine, Figs. 14
and 17), :mod:`~airtank.vehicle.heater` (air heater before the motor, §7.4),
:mod:`~airtank.vehicle.model` (tank → regulator → valve → motor →
wheel simulation), :mod:`~airtank.vehicle.case` (TOML case files).
"""

from __future__ import annotations

from .heater import Heater
from .model import (
                    BufferTank,
                    HighPressureTank,
                    Regen,
                    Regulator,
                    VehicleBody,
                    VehicleResult,
                    ebike_comparison,
                    max_speed,
                    range_vs_speed,
                    simulate,
)
from .motor import ATLAS_COPCO, AirMotor, CorrectionTable
from .piston import PistonMotor
from .profile import SpeedProfile
from .transmission import Transmission

__all__ = ["ATLAS_COPCO", "AirMotor", "BufferTank", "CorrectionTable", "Heater", "HighPressureTank",
           "PistonMotor", "Regen", "Regulator",
           "SpeedProfile", "Transmission", "VehicleBody", "VehicleResult", "ebike_comparison",
           "max_speed", "range_vs_speed", "simulate"]
