"""Compressed-air system simulation (issue 6): compressors and controls, receiver,
demand and leaks over hours to a year, with the audit figures (kWh, SPC, cost, CO₂).

Public functions: :func:`simulate`, :func:`volume_study`, :func:`load_case`,
:func:`parse_case`, the review's eq. (1) closed forms :func:`cycle_frequency_eq1`,
:func:`receiver_volume_eq1`, :func:`load_unload_times`, and the fixed-step reference
:func:`simulate_fixed_step` used to check the event-analytic engine.
"""

from __future__ import annotations

from .case import SystemCase, load_case, parse_case
from .compressors import Compressor
from .cycles import cycle_frequency_eq1, load_unload_times, receiver_volume_eq1
from .demand import (
    ConstantDemand,
    ScheduleDemand,
    SeriesDemand,
    TotalDemand,
    choked_leak_coefficient,
)
from .engine import Plant
from .reference import simulate_fixed_step
from .workflow import SystemResult, simulate, volume_study

__all__ = [
    "Compressor",
    "ConstantDemand",
    "Plant",
    "ScheduleDemand",
    "SeriesDemand",
    "SystemCase",
    "SystemResult",
    "TotalDemand",
    "choked_leak_coefficient",
    "cycle_frequency_eq1",
    "load_case",
    "load_unload_times",
    "parse_case",
    "receiver_volume_eq1",
    "simulate",
    "simulate_fixed_step",
    "volume_study",
]
