"""Standard drive cycles shipped as data, for :class:`~airtank.vehicle.profile.SpeedProfile`.

``ECE-15`` — the elementary urban driving cycle (UDC) of the European type-approval test,
UN ECE Regulation No. 83 (and R101), Annex 4a, Appendix 1, Table 1: 195 s, 15 operations
(idle, accelerations, steady speeds, decelerations, gear changes), top speed 50 km/h,
which the regulation states as "theoretical distance covered per cycle: 1.013 km", "average
speed during test: 19 km/h" (4 cycles: 4.052 km).  The table below is the regulation's
sequence of operations (time in s, speed in km/h) with the gear changes at constant speed;
straight lines between its points give 1.0183 km (0.5 % more than the stated 1.013 km, which
we cannot resolve from the operation table alone; the tests check 1 %) and 18.8 km/h.

A case file takes it as ``[profile] standard = "ECE-15"`` (repeating unless ``repeat =
false``).

>>> p = standard_cycle("ece-15")
>>> p.period, max(p.v) * 3.6
(195.0, 50.0)
"""

from __future__ import annotations

from typing import Any

from ..errors import InputError
from .profile import SpeedProfile

__all__ = ["CYCLES", "standard_cycle"]

#: (time [s], speed [km/h]) of UN ECE R83 Annex 4a Appendix 1 Table 1 (the urban cycle)
ECE15: tuple[tuple[float, float], ...] = (
    (0, 0), (11, 0),                 # 1 idle 11 s
    (15, 15),                        # 2 accelerate 0 -> 15 km/h, 4 s
    (23, 15),                        # 3 steady 15 km/h, 8 s
    (25, 10), (28, 0),               # 4-5 decelerate (15 -> 10 in 2 s, clutch out 10 -> 0 in 3 s)
    (49, 0),                         # 6 idle 21 s
    (54, 15), (56, 15), (61, 32),    # 7-9 accelerate 0 -> 15 (5 s), gear change 2 s, 15 -> 32 (5 s)
    (85, 32),                        # 10 steady 32 km/h, 24 s
    (93, 10), (96, 0),               # 11-12 decelerate 32 -> 10 (8 s), 10 -> 0 (3 s)
    (117, 0),                        # 13 idle 21 s
    (122, 15), (124, 15), (133, 35), (135, 35), (143, 50),   # 14-18 accelerate through the gears
    (155, 50),                       # 19 steady 50 km/h, 12 s
    (163, 35),                       # 20 decelerate 50 -> 35, 8 s
    (176, 35),                       # 21 steady 35 km/h, 13 s
    (178, 35), (185, 10), (188, 0),  # 22-24 gear change, decelerate 35 -> 10 (7 s), 10 -> 0 (3 s)
    (195, 0),                        # 25 idle 7 s
)

#: name -> (table, source)
CYCLES: dict[str, tuple[tuple[tuple[float, float], ...], str]] = {
    "ece-15": (ECE15, "UN ECE Regulation No. 83, Annex 4a, Appendix 1, Table 1 (elementary urban cycle)"),
}


def standard_cycle(name: str, repeat: bool = True, grade: float = 0.0) -> SpeedProfile:
    """The standard cycle ``name`` (any case; "ECE-15", "ECE15", "UDC") as a speed profile."""
    key = str(name).strip().lower().replace("_", "-")
    key = {"ece15": "ece-15", "udc": "ece-15", "ece-r15": "ece-15"}.get(key, key)
    if key not in CYCLES:
        raise InputError(f"unknown standard cycle {name!r}: use one of {', '.join(c.upper() for c in CYCLES)}",
                         param="standard")
    table, _ = CYCLES[key]
    return SpeedProfile.cycle([t for t, _ in table], [v / 3.6 for _, v in table], grade, repeat,
                              key.upper())


def source(name: str) -> str:
    """Where the table of a standard cycle comes from."""
    key = str(name).strip().lower()
    return CYCLES[key][1] if key in CYCLES else ""


def describe() -> dict[str, Any]:
    return {k: {"source": v[1], "period_s": v[0][-1][0]} for k, v in CYCLES.items()}
