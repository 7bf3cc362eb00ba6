r"""What motor efficiency a vehicle's published range implies (issue 18 item 5, the HTB).

The review's HTB (section 8): two 9 L cylinders at 25 MPa, an air motor of 250 W, "travel
time 30 min, travel distance 7.5 km at maximum speed 15 km/h".  airtank's HTB example, with
an assumed data-sheet motor (6 L/s ANR at 250 W), reaches 1.9 km in 7.6 min.  Which motor
would give the review's figures?

The air the tanks can deliver through the regulator is the mass between the fill and the
regulator's stop pressure (isothermal tank at its fill temperature, the vehicle's default),

.. math:: \Delta m = V\,[\rho(p_0, T_0) - \rho(p_{stop}, T_0)]

and its energy at the motor, expanded adiabatically from the set pressure (eq. 99
corrected, :func:`~airtank.vehicle.motor.compressed_air_power` per kilogram),

.. math:: E_{air} = \Delta m\,\frac{\kappa}{\kappa-1}RT_a\bigl[1-(p_a/p_{set})^{(\kappa-1)/\kappa}\bigr]

The motor efficiency (eq. 101) that the published figures imply is the shaft energy they
need over the air's energy:

* **(a) the review's motor power for the review's time**: :math:`\eta = P_M t / E_{air}`
  (250 W for 30 min);
* **(b) the road load** of the vehicle at the published speed over the published
  distance: :math:`\eta = F_P(v)\,S/(\eta_t E_{air})` (eqs. 94–97 with the case's vehicle).

(a) is what the review's numbers say together (≈ 0.7, issue 18); (b) is what this vehicle
needs — far less, since on the level at 15 km/h the tricycle needs about 75 W, not 250 W.
Either way it is compared with what the catalogue motors reach (0.2–0.4 against this
reference, :mod:`airtank.vehicle.motor`).
"""

from __future__ import annotations

from typing import Any

from ..errors import InputError

__all__ = ["implied_motor_efficiency"]


def implied_motor_efficiency(case: Any, *, travel_time: float, distance: float,
                             motor_power: float | None = None) -> dict[str, Any]:
    """The motor efficiency a published travel time [s], distance [m] and (optionally) motor
    power [W] imply for the tanks, regulator, vehicle and transmission of ``case``
    (a :class:`~airtank.vehicle.case.VehicleCase`)."""
    from ..gas import get_gas
    from ..thermo.energy import tank_exergy
    from .motor import compressed_air_power

    for name, v in (("travel_time", travel_time), ("distance", distance)):
        if not (v > 0):
            raise InputError(f"{name.replace('_', ' ')} must be positive, got {v!r}", param=name)
    if motor_power is not None and not motor_power > 0:
        raise InputError(f"motor power must be positive, got {motor_power!r} W", param="motor_power")
    tk, reg = case.tank, case.regulator
    T0 = tk.T0 if tk.T0 is not None else case.T_amb
    g = get_gas("air", tk.gas, p_max=tk.p0, T_min=T0 - 60.0, T_max=T0 + 10.0)
    dm = tk.V * (g.rho(tk.p0, T0) - g.rho(reg.p_stop, T0))
    w = float(compressed_air_power(1.0, reg.set_pressure, case.T_amb, case.p_atm))
    E_air = dm * w
    X0 = float(tank_exergy(tk.V, tk.p0, T0, case.p_atm, "ideal" if g.name == "ideal" else "real"))
    v = distance / travel_time
    F = case.body.force(v, 0.0, float(max(case.profile.grade)))
    E_road = F * distance / case.transmission.efficiency
    out: dict[str, Any] = {
        "travel_time_s": travel_time, "distance_m": distance, "speed_m_s": v,
        "air_deliverable_kg": dm, "air_energy_per_kg_J_kg": w, "energy_air_at_motor_J": E_air,
        "energy_stored_J": X0, "road_force_N": F, "shaft_energy_road_load_J": E_road,
        "efficiency_road_load": E_road / E_air,
        "shaft_power_road_load_W": E_road / travel_time,
    }
    if motor_power is not None:
        out.update({"motor_power_W": motor_power, "shaft_energy_motor_power_J": motor_power * travel_time,
                    "efficiency_motor_power": motor_power * travel_time / E_air})
    return out
