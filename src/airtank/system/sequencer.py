"""Master sequencer of a compressed-air plant (issue 17): a shared target band.

All machines of the sequence share one pressure band ``[p_lo, p_hi]`` and are called in
order (the first is the base -- lead -- machine, the last called is the trim machine):

* at or below ``p_lo`` the *next* machine in the order (the first that is not running
  loaded) loads -- the first one at once, any further one only once ``start_delay`` has
  passed since the sequencer's last change, so that a machine is added only when those
  already loaded cannot hold the band;
* at or above ``p_hi`` the *last* loaded machine in the order unloads (once
  ``stop_delay`` has passed since the last change); the others keep running loaded --
  both delays are positive, so one machine changes at a time;
* with ``rotation_period`` the order rotates by one machine every period (lead rotation,
  to even out running hours).

Each machine keeps its own control (unloaded run-on timer, blow-down, start limits): the
sequencer only gates its load and unload decisions.  The case's cascade sequencer
(``mode = "cascade"``, staggered bands) needs none of this: it only sets the bands.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .compressors import Machine

__all__ = ["SequencerSpec", "SharedBand"]

_LOADED, _STARTING = 2, 1


@dataclass(frozen=True)
class SequencerSpec:
    """A shared-band sequencer in SI: the machine names in order, delays [s], rotation [s]."""

    order: tuple[str, ...]
    start_delay: float = 10.0
    stop_delay: float = 10.0
    rotation_period: float = math.inf

    def __post_init__(self) -> None:
        from airtank.errors import InputError

        for key in ("start_delay", "stop_delay"):
            v = getattr(self, key)
            if not (v > 0 and math.isfinite(v)):
                raise InputError(f"sequencer.{key} must be positive and finite (the sequencer changes one "
                                 f"machine at a time), got {v!r} s", param=f"sequencer.{key}")
        if not self.rotation_period > 0:
            raise InputError("sequencer.rotation_period must be positive", param="sequencer.rotation_period")


class SharedBand:
    """Run-time state of the sequencer (the machines in their base order)."""

    def __init__(self, machines: list[Machine], spec: SequencerSpec) -> None:
        self.base = machines
        self.spec = spec
        self.t_change = -math.inf
        for m in machines:
            m.seq = self

    def order(self, t: float) -> list[Machine]:
        rp = self.spec.rotation_period
        if not math.isfinite(rp):
            return self.base
        k = int(t // rp) % len(self.base)
        return self.base[k:] + self.base[:k]

    @staticmethod
    def _called(m: Machine) -> bool:
        return m.state in (_LOADED, _STARTING)

    def may_load(self, m: Machine, t: float) -> bool:
        order = self.order(t)
        nxt = next((x for x in order if not self._called(x)), None)
        if nxt is not m:
            return False
        if not any(self._called(x) for x in order):
            return True
        return t >= self.t_change + self.spec.start_delay

    def may_unload(self, m: Machine, t: float) -> bool:
        last = next((x for x in reversed(self.order(t)) if self._called(x)), None)
        return last is m and t >= self.t_change + self.spec.stop_delay

    def next_time(self, t: float) -> float:
        """Next time at which a permission can change without a pressure event [s]."""
        out = math.inf
        for d in (self.spec.start_delay, self.spec.stop_delay):
            tc = self.t_change + d
            if tc > t:
                out = min(out, tc)
        rp = self.spec.rotation_period
        if math.isfinite(rp):
            out = min(out, (math.floor(t / rp) + 1) * rp)
        return out

    def changed(self, t: float) -> None:
        self.t_change = t
