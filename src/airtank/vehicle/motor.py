r"""Air motor: linear torque–speed law, supply-pressure correction, air consumption,
compressed-air power and efficiency (review section 8.4, eqs. 98–103).

*Characteristic* (eqs. 102–103).  At a constant supply pressure p the shaft torque falls
linearly from the stall torque :math:`T_s(p)` to zero at the free speed :math:`n_0(p)`:

.. math:: T_M = T_s(p)\Bigl[1 - \frac{n_M}{n_0(p)}\Bigr], \qquad
          P_M = \frac{\pi}{30} T_M n_M, \qquad
          P_{max} = \frac{\pi}{30}\frac{T_s n_0}{4}\ \text{at}\ n_M = n_0/2

The characteristic is the measured shaft torque (a data sheet), so the mechanical and
filling efficiencies :math:`\eta_m\eta_n` of eq. (100) are already inside it; eq. (100)
with explicit efficiencies is :func:`shaft_power`.

*Pressure* (REFERENCE.md §6).  :math:`T_s(p) = T_{s,ref} f_T(p)`, :math:`n_0(p) = n_{0,ref}
f_n(p)`, consumption × :math:`f_q(p)`, factors relative to the reference pressure
(Atlas Copco: 6.3 bar(g)), interpolated linearly in gauge pressure.  Below the lowest
row (a throttled motor at light load) the torque is taken proportional to gauge pressure
(positive displacement: torque ∝ Δp), the free speed is held, and the consumption is the
one that keeps the efficiency of the lowest row (the table itself keeps the efficiency at
maximum power within 6 % from 3 to 7 bar(g)); above the highest row the last segment is
extrapolated by at most 1 bar.  Both are reported as assumptions.  The table's own power
column is not used: :math:`f_T f_n` reproduces it within 6 % (the table is not exactly
self-consistent, see the tests).

*Air consumption* (eq. 98).  From the displacement :math:`V_g`, filling coefficient δ
(0.45–0.7) and flow efficiency :math:`\eta_q` (0.85–0.95), as free air at :math:`p_N`:

.. math:: q_{vM} = \frac{1}{60}\frac{\delta}{\eta_q} V_g n_M \frac{p_M}{p_N}
          \quad\Leftrightarrow\quad \dot m = \frac{\delta}{\eta_q} V_g \frac{n_M}{60}\rho(p_M, T_M)

or from a data sheet: the consumption at maximum power at the reference pressure, scaled
with :math:`f_q(p)` and, like eq. (98), proportional to speed.

*Compressed-air power* (eq. 99) for adiabatic expansion from :math:`p_M` to
:math:`p_N`.  The review multiplies :math:`p_M` by the free-air flow of eq. (98), which
overstates the power by :math:`p_M/p_N`; the product :math:`p\,q_v` must be taken at
one state.  In mass-flow form (what this module uses):

.. math:: P_{CR} = \dot m\,\frac{\kappa}{\kappa-1} R T_M
          \Bigl[1 - \Bigl(\frac{p_N}{p_M}\Bigr)^{(\kappa-1)/\kappa}\Bigr]
          = \frac{\kappa}{\kappa-1} p_N q_{vN}[\dots]

*Efficiency* (eq. 101): :math:`\eta = P_M/P_{CR}`.  Real air motors reach 0.2–0.4 at
their best point against this reference; the review's 0.70–0.90 is not reached by the
catalogue motors used in the examples (see docs/seed-equations.md).

Units: torque [N·m], speed [rpm], pressure [Pa abs], flow [kg/s], power [W].

>>> m = AirMotor.from_power(max_power=250.0, stall_torque=17.2, consumption=7.7e-3)
>>> round(m.free_speed(m.p_ref), 1), round(m.max_power(m.p_ref), 6)
(555.2, 250.0)
>>> round(m.torque(m.free_speed(m.p_ref) / 2, m.p_ref), 2)   # half the stall torque
8.6
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..constants import KAPPA_AIR, P_ATM_DEFAULT, R_AIR, T_AMB_DEFAULT
from ..errors import InputError, ModelRangeError

if TYPE_CHECKING:
    from ..flow.protocol import KZ, BatchParams

__all__ = [
    "ATLAS_COPCO",
    "AirMotor",
    "CorrectionTable",
    "MotorDemand",
    "air_consumption",
    "compressed_air_power",
    "linear_power",
    "linear_torque",
    "motor_efficiency",
    "shaft_power",
]

BAR = 1e5


def _out(a: Any) -> Any:
    a = np.asarray(a, dtype=float)
    return float(a) if a.ndim == 0 else a


# --- the review's equations as functions --------------------------------------------
def air_consumption(Vg: Any, n: Any, p_M: Any, p_N: float = P_ATM_DEFAULT, delta: float = 0.6,
                    eta_q: float = 0.9) -> Any:
    r"""Free-air consumption of an air motor [m³/s at p_N], review eq. (98).

    .. math:: q_{vM} = \frac{1}{60}\frac{\delta}{\eta_q} V_g n_M \frac{p_M}{p_N}

    Parameters
    ----------
    Vg : displacement per revolution [m³]
    n : motor speed [rpm]
    p_M : operating pressure [Pa abs]
    p_N : atmospheric (free-air) pressure [Pa abs]
    delta : filling coefficient δ [-] (0.45–0.7)
    eta_q : flow efficiency η_q [-] (0.85–0.95)

    >>> round(air_consumption(100e-6, 600.0, 7.3e5, 1e5, 0.6, 0.9) * 1e3, 4)   # L/s
    4.8667
    """
    if not (0.0 < delta <= 1.0):
        raise InputError(f"filling coefficient δ = {delta!r} is outside (0, 1] (review: 0.45–0.7)",
                         param="filling")
    if not (0.0 < eta_q <= 1.0):
        raise InputError(f"flow efficiency η_q = {eta_q!r} is outside (0, 1] (review: 0.85–0.95)",
                         param="flow_efficiency")
    return _out(delta / eta_q * np.asarray(Vg, dtype=float) * np.asarray(n, dtype=float) / 60.0
                * np.asarray(p_M, dtype=float) / p_N)


def compressed_air_power(qm: Any, p_M: Any, T_M: float = T_AMB_DEFAULT, p_N: float = P_ATM_DEFAULT,
                         kappa: float = KAPPA_AIR, R: float = R_AIR) -> Any:
    r"""Power of compressed air expanded adiabatically from p_M to p_N [W], eq. (99) corrected.

    .. math:: P_{CR} = \dot m\,\frac{\kappa}{\kappa-1} R T_M
              \Bigl[1-\Bigl(\frac{p_N}{p_M}\Bigr)^{(\kappa-1)/\kappa}\Bigr]

    (the review's :math:`\frac{\kappa}{\kappa-1}p_M q_{vM}[\dots]` with :math:`q_{vM}`
    the volume flow *at* :math:`p_M`, not the free-air flow of eq. 98).

    >>> round(compressed_air_power(0.01, 7e5, 293.15, 1e5), 1)
    1256.1
    """
    pM = np.asarray(p_M, dtype=float)
    if np.any(pM <= p_N):
        raise InputError("the motor pressure must be above atmospheric pressure for the air to do work",
                         param="pressure")
    e = (kappa - 1.0) / kappa
    return _out(np.asarray(qm, dtype=float) * R * T_M / e * (1.0 - (p_N / pM) ** e))


def shaft_power(T: Any, n: Any, eta_m: float = 1.0, eta_n: float = 1.0) -> Any:
    r"""Mechanical shaft power [W], review eq. (100): :math:`\frac{\pi}{30}\eta_m\eta_n T_M n_M`.

    With a measured (data-sheet) torque the efficiencies are 1 — they are inside T_M.

    >>> round(shaft_power(10.0, 300.0), 4)
    314.1593
    """
    return _out(math.pi / 30.0 * eta_m * eta_n * np.asarray(T, dtype=float) * np.asarray(n, dtype=float))


def motor_efficiency(P_M: Any, P_CR: Any) -> Any:
    """Overall air-motor efficiency, review eq. (101): η = P_M/P_CR [-].

    >>> motor_efficiency(250.0, 1000.0)
    0.25
    """
    return _out(np.asarray(P_M, dtype=float) / np.asarray(P_CR, dtype=float))


def linear_torque(n: Any, T_s: float, n0: float) -> Any:
    r"""Linear torque–speed law, review eq. (102): :math:`T = T_s(1 - n/n_0)` [N·m].

    >>> linear_torque(150.0, 20.0, 600.0)
    15.0
    """
    return _out(T_s * (1.0 - np.asarray(n, dtype=float) / n0))


def linear_power(n: Any, T_s: float, n0: float) -> Any:
    r"""Shaft power on the linear law, review eq. (103): :math:`\frac{\pi}{30}T_s(1-n/n_0)n` [W];
    maximum :math:`\frac{\pi}{30}T_s n_0/4` at :math:`n = n_0/2`.

    >>> round(linear_power(300.0, 20.0, 600.0) / (math.pi / 30 * 20.0 * 600.0 / 4), 12)
    1.0
    """
    nn = np.asarray(n, dtype=float)
    return _out(math.pi / 30.0 * T_s * (1.0 - nn / n0) * nn)


# --- pressure correction -------------------------------------------------------------
@dataclass(frozen=True)
class CorrectionTable:
    """Correction factors of an air motor against supply gauge pressure.

    Parameters
    ----------
    p_gauge : gauge pressures of the rows [Pa], increasing
    speed, torque, air : factors for free speed, stall torque and air consumption [-]
    p_ref_gauge : the reference gauge pressure at which all factors are 1 [Pa]
    power : the table's power column, kept for reference (not used)
    name : where the table comes from
    """

    p_gauge: tuple[float, ...]
    speed: tuple[float, ...]
    torque: tuple[float, ...]
    air: tuple[float, ...]
    p_ref_gauge: float
    power: tuple[float, ...] = ()
    name: str = "table"

    def __post_init__(self) -> None:
        n = len(self.p_gauge)
        if n < 2 or not (len(self.speed) == len(self.torque) == len(self.air) == n):
            raise InputError("a motor correction table needs at least two rows, each with pressure, "
                             "speed, torque and air factors", param="correction")
        p = np.asarray(self.p_gauge)
        if np.any(np.diff(p) <= 0) or p[0] <= 0:
            raise InputError("motor correction table: gauge pressures must be positive and increasing",
                             param="correction")
        for col, vals in (("speed", self.speed), ("torque", self.torque), ("air", self.air)):
            v = np.asarray(vals)
            if np.any(v <= 0) or np.any(np.diff(v) < 0):
                raise InputError(f"motor correction table: the {col} factors must be positive and must "
                                 "not fall as the pressure rises", param="correction")
        if not (p[0] <= self.p_ref_gauge <= p[-1] + 1e-9):
            raise InputError(f"motor correction table: the reference pressure {self.p_ref_gauge / BAR:g} "
                             f"bar(g) is outside the table ({p[0] / BAR:g}–{p[-1] / BAR:g} bar(g))",
                             param="correction")

    @property
    def p_lo(self) -> float:
        return self.p_gauge[0]

    @property
    def p_hi(self) -> float:
        return self.p_gauge[-1]

    @property
    def p_max(self) -> float:
        """Highest gauge pressure the table is used at (1 bar beyond its last row) [Pa]."""
        return self.p_gauge[-1] + 1.0 * BAR

    def factors(self, pg: float, p_atm: float = P_ATM_DEFAULT) -> tuple[float, float, float]:
        r"""(speed, torque, air) factors at gauge pressure ``pg`` [Pa].

        Below the lowest row the torque factor falls in proportion to gauge pressure, the
        speed factor is held and the air factor keeps the efficiency (eq. 101) of the
        lowest row: :math:`f_q = f_{q,lo}\,(p_g/p_{lo})\,w(p_{lo})/w(p)`, with
        :math:`w(p) = 1 - (p_a/p)^{(\kappa-1)/\kappa}` the adiabatic work factor of eq. (99).
        """
        p = self.p_gauge
        if pg > self.p_max + 1e-6:
            raise ModelRangeError(
                f"motor supply {pg / BAR:.4g} bar(g) is above the correction table's range "
                f"(rows {p[0] / BAR:g}–{p[-1] / BAR:g} bar(g), used up to {self.p_max / BAR:g} bar(g)): "
                "lower the regulator set pressure or give the motor's own [[motor.correction]] rows",
                param="set_pressure")
        if pg <= 0.0:
            return (self.speed[0], 0.0, 0.0)
        if pg < p[0]:
            r = pg / p[0]
            e = (KAPPA_AIR - 1.0) / KAPPA_AIR
            w = 1.0 - (p_atm / (p_atm + pg)) ** e
            w_lo = 1.0 - (p_atm / (p_atm + p[0])) ** e
            return (self.speed[0], self.torque[0] * r, self.air[0] * r * w_lo / w)
        if pg <= p[-1]:
            k = min(bisect.bisect_right(p, pg) - 1, len(p) - 2)
        else:
            k = len(p) - 2
        w = (pg - p[k]) / (p[k + 1] - p[k])
        s, t, q = self.speed, self.torque, self.air
        return (s[k] + w * (s[k + 1] - s[k]), t[k] + w * (t[k + 1] - t[k]), q[k] + w * (q[k + 1] - q[k]))

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "p_ref_gauge_Pa": self.p_ref_gauge,
                "rows": [{"p_gauge_Pa": a, "speed": b, "torque": c, "air": d}
                         for a, b, c, d in zip(self.p_gauge, self.speed, self.torque, self.air, strict=True)]}


#: Atlas Copco correction factors relative to 6.3 bar(g) (REFERENCE.md §6), with the
#: reference row (6.3 bar(g), all 1) added.
ATLAS_COPCO = CorrectionTable(
    p_gauge=(3 * BAR, 4 * BAR, 5 * BAR, 6 * BAR, 6.3 * BAR, 7 * BAR),
    speed=(0.73, 0.85, 0.93, 0.99, 1.0, 1.01),
    torque=(0.48, 0.63, 0.79, 0.95, 1.0, 1.09),
    air=(0.44, 0.61, 0.77, 0.96, 1.0, 1.11),
    power=(0.33, 0.51, 0.71, 0.94, 1.0, 1.13),
    p_ref_gauge=6.3 * BAR,
    name="Atlas Copco, relative to 6.3 bar(g) (REFERENCE.md §6)",
)


# --- the motor -----------------------------------------------------------------------
@dataclass
class AirMotor:
    """An air motor given by its characteristic at a reference pressure.

    Parameters
    ----------
    stall_torque : stall torque T_s at the reference pressure [N·m]
    free_speed_ref : free speed n_0 at the reference pressure [rpm]
    consumption : mass flow at maximum power (n_0/2) at the reference pressure [kg/s]
        (data sheet); or None with ``displacement`` given (eq. 98)
    displacement : V_g [m³ per revolution] for eq. (98)
    filling, flow_efficiency : δ and η_q of eq. (98)
    table : pressure correction table (default :data:`ATLAS_COPCO`)
    p_atm : atmospheric pressure [Pa abs]; the table's gauge pressures refer to it
    """

    stall_torque: float
    free_speed_ref: float
    consumption: float | None = None
    displacement: float | None = None
    filling: float = 0.6
    flow_efficiency: float = 0.9
    table: CorrectionTable = ATLAS_COPCO
    p_atm: float = P_ATM_DEFAULT
    assumptions: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        if not (math.isfinite(self.stall_torque) and self.stall_torque > 0):
            raise InputError(f"motor stall torque must be positive, got {self.stall_torque!r} N*m",
                             param="stall_torque")
        if not (math.isfinite(self.free_speed_ref) and self.free_speed_ref > 0):
            raise InputError(f"motor free speed must be positive, got {self.free_speed_ref!r} rpm",
                             param="free_speed")
        if (self.consumption is None) == (self.displacement is None):
            raise InputError("give the motor's air consumption either from a data sheet (consumption at "
                             "maximum power) or from its displacement (eq. 98), not both or neither",
                             param="consumption")
        if self.consumption is not None and not (math.isfinite(self.consumption) and self.consumption > 0):
            raise InputError(f"motor air consumption must be positive, got {self.consumption!r} kg/s",
                             param="consumption")
        if self.displacement is not None:
            if not (math.isfinite(self.displacement) and self.displacement > 0):
                raise InputError(f"motor displacement must be positive, got {self.displacement!r} m3",
                                 param="displacement")
            air_consumption(self.displacement, 1.0, 2e5, 1e5, self.filling, self.flow_efficiency)
        # a motor cannot give more shaft power than the air's adiabatic expansion power
        p = self.p_ref
        qm = self.mass_flow(0.5 * self.free_speed(p), p)
        eta = self.max_power(p) / float(compressed_air_power(qm, p, T_AMB_DEFAULT, self.p_atm))
        if eta >= 1.0:
            raise InputError(
                f"the motor data give an efficiency of {eta:.2f} at maximum power (shaft power "
                f"{self.max_power(p):.4g} W from air whose adiabatic expansion power is "
                f"{self.max_power(p) / eta:.4g} W): raise the air consumption or lower torque/speed",
                param="consumption")
        # ... anywhere on its map (the efficiency is highest at low speed)
        worst, at = 0.0, p
        for pg in (*self.table.p_gauge, 0.5 * self.table.p_lo, self.table.p_max):
            pp = pg + self.p_atm
            n = 1e-3 * self.free_speed(pp)
            e = self.power(n, pp) / float(compressed_air_power(self.mass_flow(n, pp), pp, T_AMB_DEFAULT,
                                                               self.p_atm))
            if e > worst:
                worst, at = e, pp
        if worst >= 1.0:
            raise InputError(
                f"the motor data give an efficiency of {worst:.2f} at low speed and "
                f"{(at - self.p_atm) / 1e5:.3g} bar(g) (eq. 101; {eta:.2f} at maximum power): more shaft "
                "power than the air's adiabatic expansion power; raise the air consumption",
                param="consumption")

    def efficiency(self, n: float, p: float, T: float = T_AMB_DEFAULT) -> float:
        """Motor efficiency at speed n [rpm] and supply pressure p [Pa abs], eq. (101) [-]."""
        q = self.mass_flow(n, p, T)
        if q <= 0.0:
            return 0.0
        return self.power(n, p) / float(compressed_air_power(q, p, T, self.p_atm))

    @classmethod
    def from_power(cls, max_power: float, stall_torque: float | None = None,
                   free_speed: float | None = None, **kw: Any) -> AirMotor:
        """Build from the maximum power and one of stall torque [N·m] / free speed [rpm]:
        :math:`P_{max} = \\frac{\\pi}{30} T_s n_0/4` (eq. 103 at n_0/2)."""
        if not (isinstance(max_power, int | float) and math.isfinite(max_power) and max_power > 0):
            raise InputError(f"motor maximum power must be positive, got {max_power!r} W", param="max_power")
        if (stall_torque is None) == (free_speed is None):
            raise InputError("with max_power give exactly one of stall_torque and free_speed",
                             param="max_power")
        if stall_torque is not None:
            if not stall_torque > 0:
                raise InputError(f"motor stall torque must be positive, got {stall_torque!r} N*m",
                                 param="stall_torque")
            return cls(stall_torque, 120.0 * max_power / (math.pi * stall_torque), **kw)
        assert free_speed is not None
        if not free_speed > 0:
            raise InputError(f"motor free speed must be positive, got {free_speed!r} rpm", param="free_speed")
        return cls(120.0 * max_power / (math.pi * free_speed), free_speed, **kw)

    # -- characteristic ----------------------------------------------------------------
    @property
    def p_ref(self) -> float:
        """Reference pressure [Pa abs]."""
        return self.table.p_ref_gauge + self.p_atm

    @property
    def p_max(self) -> float:
        """Highest supply pressure the correction table is used at [Pa abs]."""
        return self.table.p_max + self.p_atm

    def _f(self, p: float) -> tuple[float, float, float]:
        return self.table.factors(p - self.p_atm, self.p_atm)

    def stall(self, p: float) -> float:
        """Stall torque at supply pressure p [N·m]."""
        return self.stall_torque * self._f(p)[1]

    def free_speed(self, p: float) -> float:
        """Free speed at supply pressure p [rpm]."""
        return self.free_speed_ref * self._f(p)[0]

    def torque(self, n: float, p: float) -> float:
        """Shaft torque at speed n [rpm] and supply pressure p [Pa abs], eq. (102) (≥ 0)."""
        fn, fT, _ = self._f(p)
        return max(0.0, self.stall_torque * fT * (1.0 - n / (self.free_speed_ref * fn)))

    def power(self, n: float, p: float) -> float:
        """Shaft power [W], eq. (103)."""
        return math.pi / 30.0 * self.torque(n, p) * n

    def max_power(self, p: float) -> float:
        """Maximum shaft power at supply pressure p [W] (at n_0/2)."""
        return math.pi / 30.0 * self.stall(p) * self.free_speed(p) / 4.0

    def mass_flow(self, n: float, p: float, T: float = T_AMB_DEFAULT, gas: Any = None) -> float:
        """Air consumption [kg/s] at speed n [rpm], supply pressure p [Pa abs], inlet T [K]."""
        if n <= 0.0 or p <= self.p_atm:
            return 0.0
        if self.displacement is not None:
            rho = p / (R_AIR * T) if gas is None else gas.rho(p, T)
            return self.filling / self.flow_efficiency * self.displacement * n / 60.0 * rho
        fn, _, fq = self._f(p)
        assert self.consumption is not None
        return self.consumption * fq * n / (0.5 * self.free_speed_ref * fn)

    def pressure_for(self, T: float, n: float, p_hi: float) -> float | None:
        """Supply pressure [Pa abs] at which the motor gives torque T [N·m] at speed n
        [rpm] (the throttled operating point), or None if even ``p_hi`` is not enough."""
        if T <= 0.0:
            return self.p_atm
        if self.torque(n, p_hi) < T:
            return None
        from scipy.optimize import brentq

        lo = self.p_atm * (1.0 + 1e-9)
        return float(brentq(lambda p: self.torque(n, p) - T, lo, p_hi, xtol=1e-3, rtol=1e-12))

    def demand(self, speed: float) -> MotorDemand:
        """The motor turning at ``speed`` [rpm] as a flow component (see :class:`MotorDemand`)."""
        return MotorDemand(self, speed)

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {
            "stall_torque_Nm": self.stall_torque, "free_speed_rpm": self.free_speed_ref,
            "max_power_W": self.max_power(self.p_ref), "p_ref_Pa": self.p_ref,
            "correction": self.table.name,
        }
        if self.consumption is not None:
            d["consumption_at_max_power_kg_s"] = self.consumption
        else:
            d.update({"displacement_m3": self.displacement, "filling": self.filling,
                      "flow_efficiency": self.flow_efficiency})
        return d


# --- the motor as a flow component ------------------------------------------------------
@dataclass(frozen=True)
class MotorDemand:
    r"""An air motor held at a fixed speed, as a flow component between its supply (side
    a) and its exhaust (side b): it draws its air consumption (eq. 98, or the data-sheet
    consumption scaled with :math:`f_q(p)`) at the supply pressure and temperature,

    .. math:: \dot m = \frac{\delta}{\eta_q} V_g \frac{n}{60}\,\rho(p_a, T_a)
              \quad (p_a > p_b,\ p_a > p_N)

    and nothing otherwise (a motor does not pump air back).  The consumption does not
    depend on the exhaust pressure — the motor's model refers to exhaust at its own
    ``p_atm`` — so there is no choked/subsonic switch: ``critical`` is 0 (no regime event)
    and ``regime`` says 'subsonic' while air flows.  It blows no jet into a tank
    (``jet_diameter`` 0) and the batch engine cannot run it (``batch_params`` None).

    Implements :class:`airtank.flow.protocol.FlowComponent`, so a tank can be discharged
    through a motor turning at constant speed with ``airtank.discharge(..., outlet=...)``.

    Parameters
    ----------
    motor : AirMotor
    speed : float — motor speed n [rpm], ≥ 0

    >>> m = AirMotor(17.2, 555.0, displacement=4.0e-4)      # η ≈ 0.3 at 100 rpm
    >>> q = m.demand(300.0).qm(7e5, 293.15, 1e5, 293.15)
    >>> round(q / (0.6 / 0.9 * 4.0e-4 * 300.0 / 60.0 * 7e5 / (287.05 * 293.15)), 12)
    1.0
    """

    motor: AirMotor
    speed: float
    kind: str = "air-motor"

    def __post_init__(self) -> None:
        if not (isinstance(self.speed, int | float) and math.isfinite(self.speed) and self.speed >= 0):
            raise InputError(f"motor speed must be a finite number >= 0 rpm, got {self.speed!r}", param="speed")

    def qm(self, pa: float, Ta: float, pb: float, Tb: float, gas: Any = None, kz: KZ | None = None) -> float:
        """Mass flow from the supply (a) through the motor [kg/s]; 0 when pa ≤ pb."""
        if pa <= pb:
            return 0.0
        return float(self.motor.mass_flow(self.speed, pa, Ta, gas))

    def qm_max(self, p1: float, T1: float, gas: Any = None) -> float:
        """Consumption at supply p1, T1 [kg/s] (it does not grow as the exhaust pressure falls)."""
        return float(self.motor.mass_flow(self.speed, p1, T1, gas))

    def critical(self, p1: float, T1: float, gas: Any = None) -> float:
        """0: the consumption never chokes (no regime event)."""
        return 0.0

    def regime(self, p1: float, p2: float) -> str:
        """'subsonic' while air flows, else 'none'."""
        if p1 <= p2 or p1 <= self.motor.p_atm or self.speed <= 0.0:
            return "none"
        return "subsonic"

    @property
    def r_lam(self) -> float:
        """1: no laminar band."""
        return 1.0

    @property
    def jet_diameter(self) -> float:
        """0 m: the motor exhausts to the atmosphere, it blows no jet into a tank."""
        return 0.0

    def batch_params(self) -> BatchParams | None:
        """None: the batch engine runs ISO 6358 components and nozzles only."""
        return None

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "speed_rpm": self.speed, "motor": self.motor.to_dict()}
