"""Speed profiles: constant speed, or a time/speed table such as a drive cycle.

A table is read as straight lines between its points (constant acceleration in each
segment); with ``repeat`` it starts again at its end, so a run lasts until the air runs
out.  An optional grade column gives the road grade of each segment (rise/run).

>>> p = SpeedProfile.cycle([0, 10, 30, 40], [0, 5, 5, 0])
>>> p.state(5.0), p.state(45.0)      # (speed m/s, acceleration m/s², grade)
((2.5, 0.5, 0.0), (2.5, 0.5, 0.0))
>>> SpeedProfile.constant(4.0).state(1e6)
(4.0, 0.0, 0.0)
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError

__all__ = ["SpeedProfile"]


@dataclass(frozen=True)
class SpeedProfile:
    """Speed against time.

    Parameters
    ----------
    kind : "constant" or "cycle"
    t : times of the table points [s] (starting at 0, increasing)
    v : speeds [m/s] (≥ 0)
    grade : grade of each segment [-] (rise/run), one per point (the last is unused)
    repeat : run the table again and again
    name : label for output
    """

    kind: str
    t: tuple[float, ...]
    v: tuple[float, ...]
    grade: tuple[float, ...]
    repeat: bool = True
    name: str = ""

    @classmethod
    def constant(cls, speed: float, grade: float = 0.0) -> SpeedProfile:
        """Constant speed [m/s] on a constant grade [-]."""
        if not (isinstance(speed, int | float) and math.isfinite(speed) and speed > 0):
            raise InputError(f"speed must be positive, got {speed!r} m/s", param="speed")
        _grade_ok(grade)
        return cls("constant", (0.0,), (float(speed),), (float(grade),), True, "constant")

    @classmethod
    def cycle(cls, t: Sequence[float], v: Sequence[float], grade: Sequence[float] | float = 0.0,
              repeat: bool = True, name: str = "cycle") -> SpeedProfile:
        """A time/speed table [s, m/s]."""
        tt = np.asarray(t, dtype=float)
        vv = np.asarray(v, dtype=float)
        if tt.ndim != 1 or tt.size < 2 or tt.size != vv.size:
            raise InputError("a speed table needs at least two (time, speed) points", param="cycle")
        if not (np.all(np.isfinite(tt)) and np.all(np.isfinite(vv))):
            raise InputError("the speed table has non-finite entries", param="cycle")
        if tt[0] != 0.0 or np.any(np.diff(tt) <= 0):
            raise InputError(f"speed table times must start at 0 s and increase, got {tt.tolist()}",
                             param="cycle")
        if np.any(vv < 0):
            raise InputError("speed table speeds must not be negative (no reversing)", param="cycle")
        if not np.any(vv > 0):
            raise InputError("the speed table never moves (all speeds 0)", param="cycle")
        gg = np.broadcast_to(np.asarray(grade, dtype=float), tt.shape)
        for g in gg:
            _grade_ok(float(g))
        if repeat and vv[0] != vv[-1]:
            raise InputError(f"a repeating speed table must end at its starting speed ({vv[0]:g} m/s), "
                             f"it ends at {vv[-1]:g} m/s", param="cycle")
        return cls("cycle", tuple(tt.tolist()), tuple(vv.tolist()), tuple(gg.tolist()), bool(repeat), name)

    @property
    def period(self) -> float:
        return self.t[-1] if self.kind == "cycle" else math.inf

    def _local(self, t: float) -> tuple[int, float]:
        T = self.period
        if self.repeat:
            tl = t - math.floor(t / T) * T
        else:
            tl = min(t, T)
        k = int(np.searchsorted(self.t, tl, side="right") - 1)
        return min(max(k, 0), len(self.t) - 2), tl

    def state(self, t: float) -> tuple[float, float, float]:
        """(speed [m/s], acceleration [m/s²], grade [-]) at time t [s]."""
        if self.kind == "constant":
            return self.v[0], 0.0, self.grade[0]
        k, tl = self._local(t)
        a = (self.v[k + 1] - self.v[k]) / (self.t[k + 1] - self.t[k])
        return self.v[k] + a * (tl - self.t[k]), a, self.grade[k]

    def segments(self, t_max: float) -> Iterator[tuple[float, float]]:
        """Successive (start, end) times of constant-acceleration segments up to t_max."""
        if self.kind == "constant":
            yield 0.0, t_max
            return
        T = self.period
        c = 0
        while True:
            for k in range(len(self.t) - 1):
                a, b = c * T + self.t[k], c * T + self.t[k + 1]
                if a >= t_max:
                    return
                yield a, min(b, t_max)
            if not self.repeat:
                return
            c += 1

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {"kind": self.kind, "name": self.name}
        if self.kind == "constant":
            d.update({"speed_m_s": self.v[0], "grade": self.grade[0]})
        else:
            d.update({"t_s": list(self.t), "speed_m_s": list(self.v), "grade": list(self.grade),
                      "repeat": self.repeat, "period_s": self.period,
                      "mean_speed_m_s": float(np.trapezoid(self.v, self.t) / self.period)})
        return d


def _grade_ok(g: float) -> None:
    if not (math.isfinite(g) and -1.0 <= g <= 1.0):
        raise InputError(f"grade {g!r} is outside ±100 % (rise/run)", param="grade")
