"""Air treatment between the compressors and the receiver (issue 17): dryers and filters.

Each item is described by what an audit needs from it, with its costs kept apart from
the compressors':

* **pressure drop** ``dp = dp_rated (q / q_rated)^2`` (turbulent) at the delivered flow
  ``q`` of the compressors: the compressors discharge at the receiver pressure plus the
  drop, so their compression power rises by review eq. (93)'s polytropic power ratio
  between ``p + dp`` and ``p`` (:func:`airtank.calc.indicators.compression_power_ratio`);
  the controls still see the receiver pressure (the stated simplification: the penalty is
  evaluated on the simulated delivery and pressure samples, it does not move the switching
  points);
* **purge air** (desiccant dryers): a constant flow taken from the compressed air, a
  fraction of the dryer's rated flow -- a demand the compressors must deliver;
* **electrical power** (refrigeration, heaters, blowers): constant while the plant runs;
* **dew point**: the pressure dew point the dryer type reaches, a stated assumption (not
  modelled) with its ISO 8573-1 humidity class.

=================  =====================  ==================  =================
kind               default purge          dew point (class)   power
=================  =====================  ==================  =================
``refrigerated``   0                      +3 degC (class 4)   given (``power``)
``heatless``       15 % of rated flow     -40 degC (class 2)  0
``heated``         2 % (blower/heater)    -40 degC (class 2)  given (heater)
``hoc``            0 (heat of compression) -20 degC (class 3)  0
``filter``         0                      --                  0
=================  =====================  ==================  =================

The purge fractions are typical values of manufacturers' data and the DOE/CAGI sourcebook
(heatless desiccant 15-20 % purge); give the unit's own values.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

__all__ = ["KINDS", "Treatment", "treatment_figures"]

#: kind -> (default purge fraction of rated flow, pressure dew point, ISO 8573-1 class)
KINDS: dict[str, tuple[float, str, str]] = {
    "refrigerated": (0.0, "+3 degC", "class 4"),
    "heatless": (0.15, "-40 degC", "class 2"),
    "heated": (0.02, "-40 degC", "class 2"),
    "hoc": (0.0, "-20 degC", "class 3"),
    "filter": (0.0, "", ""),
}


@dataclass(frozen=True)
class Treatment:
    """One dryer or filter in SI (kg/s, Pa, W)."""

    name: str
    kind: str
    rated_flow: float
    pressure_drop: float
    purge_flow: float = 0.0
    power: float = 0.0
    dew_point: str = ""

    def drop(self, q: float) -> float:
        """Pressure drop at the delivered flow ``q`` [Pa]."""
        return self.pressure_drop * (q / self.rated_flow) ** 2


def treatment_figures(items: list[Treatment], machines: list[Any], duration: float, p_mean: float,
                      p_atm: float, rho_fad: float, kwh: float) -> dict[str, Any]:
    """Air, energy and pressure-drop penalty of the treatment over a run (SI, unit in the key).

    The penalty of a compressor is its loaded energy (total less unloaded power and
    blow-down) times ``ratio(p_mean + dp, p_mean) - 1`` (review eq. 93's power ratio), with
    ``dp`` the drop of all items at its mean loaded delivery plus the others' mean delivery:
    exact for one compressor of constant delivery, an estimate when several overlap.
    """
    from airtank.calc.indicators import compression_power_ratio

    m_kg = [m.m_kg for m in machines]
    pen_J = 0.0
    dp_max = 0.0
    for i, m in enumerate(machines):
        t_l = m.t_state[2]
        if t_l <= 0:
            continue
        q = m_kg[i] / t_l + sum(x for j, x in enumerate(m_kg) if j != i) / duration
        dp = sum(it.drop(q) for it in items)
        dp_max = max(dp_max, dp)
        r = float(compression_power_ratio(p_mean + dp, p_mean, p_atm))
        e_loaded = m.E_J - m.c.power_unloaded * m.t_state[3] - m.blow_extra_J
        pen_J += max(e_loaded, 0.0) * (r - 1.0)
    purge = sum(it.purge_flow for it in items) * duration
    power_J = sum(it.power for it in items) * duration
    return {
        "items": [{"name": it.name, "kind": it.kind, "rated_flow_kg_s": it.rated_flow,
                   "pressure_drop_rated_Pa": it.pressure_drop, "purge_kg_s": it.purge_flow,
                   "power_W": it.power, "dew_point": it.dew_point} for it in items],
        "purge_kg": purge, "purge_m3": purge / rho_fad,
        "electric_energy_kWh": power_J / kwh,
        "pressure_drop_energy_kWh": pen_J / kwh,
        "pressure_drop_max_Pa": dp_max,
        "model": "drop ~ flow^2 at the compressors' mean loaded delivery, penalty by eq. (93)'s power ratio; "
                 "purge as a constant demand; dew point stated, not modelled",
    }
