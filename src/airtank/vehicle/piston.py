r"""Piston drives: the pneumatic cylinder with a crank (the air bike, review Fig. 14) and the
converted piston engine with valve timing (review Fig. 17), issue 18.

Both are one machine: a cylinder of bore D, stroke s (crank radius r = s/2), rod diameter d,
dead volume V₀ per chamber, driving a crank through a connecting rod of length l.  Each working
chamber runs the ideal indicator cycle (quasi-static, no throttling in the ports):

1. **admission** at the supply pressure :math:`p_s` from the dead volume :math:`V_0` to the
   cut-off volume :math:`V_1 = V_0 + \varphi V_s` (φ the inlet cut-off as a fraction of the
   stroke, :math:`V_s = A s` the swept volume);
2. **expansion** :math:`pV^n = \text{const}` from :math:`V_1` to :math:`V_2 = V_0 + V_s`
   (n from the thermal registry, :mod:`airtank.sim.thermal`: ``isothermal`` n = 1,
   ``adiabatic`` n = κ, ``polytropic`` n given), :math:`p_2 = p_s (V_1/V_2)^n`;
3. **blow-down** at the end of the stroke and **exhaust** at the back pressure :math:`p_b`
   over the whole return stroke (no recompression: the exhaust valve closes at the dead
   centre and the dead volume keeps air at :math:`p_b`).

The work of one chamber per cycle (the area of the indicator diagram):

.. math:: W = p_s\varphi V_s + \frac{p_s V_1 - p_2 V_2}{n - 1} - p_b V_s
          \quad\bigl(n = 1:\ p_s V_1 \ln\tfrac{V_2}{V_1}\ \text{for the middle term}\bigr)

With full admission (φ = 1, the air bike's cylinder without expansion) it is
:math:`(p_s - p_b)V_s`: a double-acting cylinder gives per revolution
:math:`(p_s - p_b)(A_e + A_r)s`, and its mean torque over one stroke (half a turn) is
:math:`(p_s - p_b)A s/\pi`.

*Air per cycle* is the law of :func:`airtank.calc.cylinders.cylinder_air` (review eq. 36,
each chamber filled at the supply pressure up to the cut-off, the dead volume included),
less the air the dead volume still holds at the back pressure: free air per chamber

.. math:: V_{free} = \frac{(\varphi A s + V_0)\,p_s - V_0\,p_b}{p_a}, \qquad
          m = \frac{p_a V_{free}}{R T_{in}}

(ideal gas at the inlet temperature :math:`T_{in}`: a hotter inlet fills the same volumes
with less air — the route to range of the review's §7.4, :class:`~airtank.vehicle.heater.Heater`).

*Efficiency* (eq. 101) against the compressed-air power of the air taken (eq. 99 corrected,
:func:`airtank.vehicle.motor.compressed_air_power`): :math:`\eta = W / (m\,w_{ad})`, with
:math:`w_{ad} = \frac{\kappa}{\kappa-1}RT_{in}[1-(p_a/p_s)^{(\kappa-1)/\kappa}]`.  With
V₀ = 0, adiabatic expansion and the cut-off that expands exactly to the back pressure
(:math:`\varphi = (p_b/p_s)^{1/\kappa}`) the cycle is the ideal expander: η = 1.

*Torque against crank angle* θ (θ = 0 at the head-end dead centre): the piston is at
:math:`x(\theta) = r(1-\cos\theta) + l\bigl(1 - \sqrt{1-(r/l)^2\sin^2\theta}\bigr)` from it;
by virtual work the crank torque is :math:`F(\theta)\,dx/d\theta` with the net piston force
:math:`F = p_{head}A_e - p_{rod}A_r - p_a(A_e - A_r)` (a single-acting cylinder: its rod
side is open to the atmosphere).  Its mean over a revolution is :math:`\sum W/2\pi`.

*Speed* (an assumption, stated in the results): the ideal cycle's work per cycle does not
depend on speed; the losses of a real machine (port throttling, leakage, friction) grow with
it.  The mean shaft torque is taken to fall linearly from the indicated torque at standstill
to zero at a free speed :math:`n_0` (input), the law the review uses for air motors
(eq. 102), times a mechanical efficiency.  The air per cycle is held (a full cylinder each
cycle), so the efficiency falls with speed as it does for the vane motor.

With the interface of :class:`~airtank.vehicle.motor.AirMotor` (``torque``, ``mass_flow``,
``pressure_for``, ``free_speed``) a piston drive runs in the vehicle simulation
(:func:`airtank.vehicle.simulate`) in place of an air motor.

Units: lengths [m], volumes [m³], pressures [Pa abs], torque [N·m], speed [rpm], mass [kg].

>>> c = PistonMotor(bore=0.05, stroke=0.1, free_speed_ref=300.0, p_atm=1e5)
>>> A = math.pi / 4 * 0.05**2
>>> round(c.work_per_rev(7e5) / (6e5 * 2 * A * 0.1), 12)    # double-acting, full admission
1.0
>>> round(c.free_air_per_rev(7e5) / (2 * A * 0.1 * 7), 12)   # swept volume x pressure ratio
1.0
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..constants import KAPPA_AIR, P_ATM_DEFAULT, R_AIR, T_AMB_DEFAULT
from ..errors import InputError

__all__ = ["PistonMotor", "crank_kinematics"]


def crank_kinematics(theta: Any, stroke: float, rod_length: float | None = None) -> tuple[Any, Any]:
    r"""Slider-crank: piston distance from the head-end dead centre x(θ) [m] and dx/dθ [m/rad].

    ``rod_length`` None is the infinitely long rod (the Scotch yoke, x = r(1 − cos θ)).

    >>> x, dx = crank_kinematics(math.pi, 0.1, 0.25)
    >>> round(x, 12), round(abs(dx), 12)
    (0.1, 0.0)
    """
    th = np.asarray(theta, dtype=float)
    r = stroke / 2.0
    if rod_length is None:
        x = r * (1.0 - np.cos(th))
        dx = r * np.sin(th)
    else:
        lam = r / rod_length
        root = np.sqrt(1.0 - (lam * np.sin(th)) ** 2)
        x = r * (1.0 - np.cos(th)) + rod_length * (1.0 - root)
        dx = r * np.sin(th) * (1.0 + lam * np.cos(th) / root)
    if th.ndim == 0:
        return float(x), float(dx)
    return x, dx


def _expansion_index(expansion: str, n: float | None) -> tuple[str, float]:
    from ..sim import thermal as _thermal

    name = _thermal.resolve(expansion, context="engine", param="expansion")
    cls = _thermal.get(name)
    if not cls.closed_form or cls.review_form:
        raise InputError(f"expansion {expansion!r}: the cylinder's expansion needs a polytrope: use "
                         "isothermal, adiabatic or polytropic (with n)", param="expansion")
    if cls.needs_n:
        if n is None:
            raise InputError("expansion 'polytropic' needs the polytropic index n (1 ≤ n ≤ 2)", param="n")
        n = _thermal.check_n(n)
    return name, float(cls.polytropic_index(KAPPA_AIR, n))


@dataclass
class PistonMotor:
    """A pneumatic cylinder (or converted engine) driving a crank.

    Parameters
    ----------
    bore, stroke : piston diameter and stroke [m]
    rod : piston-rod diameter [m] (double-acting: the rod side's area is smaller)
    free_speed_ref : crank speed at which the mean shaft torque falls to zero [rpm] (assumption,
        see the module docstring)
    dead_volume : dead volume of each chamber (clearance, ports, tubing) [m³]
    double_acting : both sides of the piston work (the air bike's cylinder); False: only the
        head end (the converted engine, rod side vented)
    cylinders : number of cylinders on the crankshaft
    cutoff : inlet cut-off as a fraction of the stroke (1 = full admission)
    expansion : thermal model of the expansion after cut-off (registry name)
    n : polytropic index (expansion "polytropic")
    connecting_rod : connecting-rod length [m] (None: infinitely long)
    mechanical_efficiency : crank/bearing efficiency multiplying the torque [-]
    max_pressure : highest supply pressure the machine takes [Pa abs]
    p_back : exhaust back pressure [Pa abs] (default p_atm)
    p_atm : atmospheric pressure [Pa abs]
    kind : "cylinder-crank" or "piston-engine" (label)
    name : label
    """

    bore: float
    stroke: float
    free_speed_ref: float
    rod: float = 0.0
    dead_volume: float = 0.0
    double_acting: bool = True
    cylinders: int = 1
    cutoff: float = 1.0
    expansion: str = "adiabatic"
    n: float | None = None
    connecting_rod: float | None = None
    mechanical_efficiency: float = 1.0
    max_pressure: float = 11e5
    p_back: float | None = None
    p_atm: float = P_ATM_DEFAULT
    kind: str = "cylinder-crank"
    name: str = ""
    assumptions: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        for key, v, unit in (("bore", self.bore, "m"), ("stroke", self.stroke, "m"),
                             ("free_speed", self.free_speed_ref, "rpm")):
            if not (isinstance(v, int | float) and math.isfinite(v) and v > 0):
                raise InputError(f"{key.replace('_', ' ')} must be positive, got {v!r} {unit}", param=key)
        if not (math.isfinite(self.rod) and 0.0 <= self.rod < self.bore):
            raise InputError(f"rod diameter {self.rod!r} m must be at least 0 and smaller than the bore "
                             f"{self.bore:g} m", param="rod")
        if not (math.isfinite(self.dead_volume) and self.dead_volume >= 0):
            raise InputError(f"dead volume must not be negative, got {self.dead_volume!r} m3", param="dead_volume")
        if not (isinstance(self.cylinders, int) and self.cylinders >= 1):
            raise InputError(f"cylinders must be a whole number ≥ 1, got {self.cylinders!r}", param="cylinders")
        if not (math.isfinite(self.cutoff) and 0.0 < self.cutoff <= 1.0):
            raise InputError(f"inlet cut-off {self.cutoff!r} is outside (0, 1] (fraction of the stroke)",
                             param="cutoff")
        if not (math.isfinite(self.mechanical_efficiency) and 0.0 < self.mechanical_efficiency <= 1.0):
            raise InputError(f"mechanical efficiency {self.mechanical_efficiency!r} is outside (0, 1]",
                             param="mechanical_efficiency")
        if self.connecting_rod is not None and not (math.isfinite(self.connecting_rod)
                                                    and self.connecting_rod > self.stroke / 2.0):
            raise InputError(f"connecting rod {self.connecting_rod!r} m must be longer than the crank radius "
                             f"{self.stroke / 2:g} m", param="connecting_rod")
        if self.p_back is None:
            self.p_back = self.p_atm
        if not (math.isfinite(self.p_back) and self.p_back >= self.p_atm * (1 - 1e-12)):
            raise InputError(f"exhaust back pressure {self.p_back!r} Pa must not be below atmospheric",
                             param="p_back")
        if not (math.isfinite(self.max_pressure) and self.max_pressure > self.p_back):
            raise InputError(f"maximum supply pressure {self.max_pressure!r} Pa must be above the back "
                             "pressure", param="max_pressure")
        self.expansion, self.n_exp = _expansion_index(self.expansion, self.n)
        if self.cutoff < 1.0 and self.p_pos_work() >= self.max_pressure:
            raise InputError(f"with cut-off {self.cutoff:g} the cycle does no work below the maximum "
                             f"supply pressure {(self.max_pressure - self.p_atm) / 1e5:.4g} bar(g): raise "
                             "the cut-off", param="cutoff")
        self.assumptions = list(dict.fromkeys([
            *self.assumptions,
            f"{self.kind}: ideal indicator cycle (admission at supply pressure to {self.cutoff:g} of the "
            f"stroke, {self.expansion} expansion n = {self.n_exp:.4g}, exhaust at "
            f"{self.p_back / 1e5:.4g} bar(a), no recompression); mean torque falls linearly to 0 at "
            f"{self.free_speed_ref:g} rpm (assumed losses growing with speed)"]))

    # -- geometry ------------------------------------------------------------------------
    @property
    def area_head(self) -> float:
        return math.pi / 4.0 * self.bore**2

    @property
    def area_rod(self) -> float:
        return self.area_head - math.pi / 4.0 * self.rod**2

    def _chambers(self) -> list[float]:
        """Piston areas of the working chambers of one cylinder [m²]."""
        return [self.area_head, self.area_rod] if self.double_acting else [self.area_head]

    @property
    def swept_volume(self) -> float:
        """Swept volume of all working chambers per revolution [m³]."""
        return self.cylinders * self.stroke * sum(self._chambers())

    # -- the indicator cycle -------------------------------------------------------------
    def _K(self, A: float) -> float:
        """W = p_s·K − p_b·V_s for one chamber of piston area A: K [m³]."""
        Vs = A * self.stroke
        V0 = self.dead_volume
        V1, V2 = V0 + self.cutoff * Vs, V0 + Vs
        n = self.n_exp
        if abs(n - 1.0) < 1e-12:
            mid = V1 * math.log(V2 / V1)
        else:
            mid = (V1 - V1**n * V2 ** (1.0 - n)) / (n - 1.0)
        return self.cutoff * Vs + mid

    def p_pos_work(self) -> float:
        """Supply pressure at which the cycle's work is zero [Pa abs] (p_b at full admission)."""
        A = self.area_head
        assert self.p_back is not None
        return self.p_back * A * self.stroke / self._K(A)

    def chamber_work(self, p_s: float, A: float | None = None) -> float:
        """Indicated work of one chamber per cycle [J] (the formula of the module docstring)."""
        A = self.area_head if A is None else A
        assert self.p_back is not None
        return p_s * self._K(A) - self.p_back * A * self.stroke

    def work_per_rev(self, p_s: float) -> float:
        """Indicated work of the machine per crank revolution at supply pressure p_s [J]."""
        return self.cylinders * sum(self.chamber_work(p_s, A) for A in self._chambers())

    def free_air_per_rev(self, p_s: float) -> float:
        """Free air taken per revolution [m³ at p_atm] (calc.cylinders law, residual removed)."""
        from ..calc.cylinders import cylinder_air

        assert self.p_back is not None
        if p_s <= self.p_atm:
            return 0.0
        r = cylinder_air(self.bore, self.rod, self.cutoff * self.stroke, p_s, p_s, p_atm=self.p_atm,
                         double_acting=self.double_acting, dead_volume=self.dead_volume)
        residual = len(self._chambers()) * self.dead_volume * self.p_back / self.p_atm
        return self.cylinders * max(float(r["free_air_m3"]) - residual, 0.0)

    def air_per_rev(self, p_s: float, T: float = T_AMB_DEFAULT) -> float:
        """Air mass taken per revolution at supply p_s and inlet temperature T [kg]."""
        return self.free_air_per_rev(p_s) * self.p_atm / (R_AIR * T)

    def indicated_efficiency(self, p_s: float, T: float = T_AMB_DEFAULT) -> float:
        """Indicated work / compressed-air energy of the air taken (eq. 101 with eq. 99) [-]."""
        from .motor import compressed_air_power

        m = self.air_per_rev(p_s, T)
        if m <= 0.0 or p_s <= self.p_atm:
            return 0.0
        return max(self.work_per_rev(p_s), 0.0) / float(compressed_air_power(m, p_s, T, self.p_atm))

    def cycle(self, p_s: float, points: int = 361) -> dict[str, Any]:
        """Torque against crank angle over one revolution at supply p_s and zero speed:
        ``angle_deg``, ``x_m`` (cylinder 1), ``p_head_Pa``, ``p_rod_Pa``, ``force_N``,
        ``torque_Nm`` (all cylinders, equally phased over the revolution) and their means."""
        th = np.linspace(0.0, 2.0 * math.pi, points)
        tq = np.zeros_like(th)
        first: dict[str, Any] = {}
        for k in range(self.cylinders):
            ph = th + 2.0 * math.pi * k / self.cylinders
            x, dx = crank_kinematics(ph, self.stroke, self.connecting_rod)
            x = np.asarray(x)
            back = np.mod(ph, 2.0 * math.pi) > math.pi  # return stroke of the head end
            ph_ = self._chamber_p(p_s, self.area_head, x, back)
            if self.double_acting:
                pr = self._chamber_p(p_s, self.area_rod, self.stroke - x, ~back)
            else:
                pr = np.full_like(x, self.p_atm)
            F = ph_ * self.area_head - pr * self.area_rod - self.p_atm * (self.area_head - self.area_rod)
            tq += F * np.asarray(dx)
            if k == 0:
                first = {"x_m": x, "p_head_Pa": ph_, "p_rod_Pa": pr, "force_N": F}
        tq *= self.mechanical_efficiency
        mean = float(np.trapezoid(tq, th) / (2.0 * math.pi))
        return {"angle_deg": np.degrees(th).tolist(), **{k: np.asarray(v).tolist() for k, v in first.items()},
                "torque_Nm": tq.tolist(), "mean_torque_Nm": mean, "peak_torque_Nm": float(np.max(tq)),
                "min_torque_Nm": float(np.min(tq)), "work_per_rev_J": self.work_per_rev(p_s),
                "supply_Pa": p_s}

    def _chamber_p(self, p_s: float, A: float, x: np.ndarray, back: np.ndarray) -> np.ndarray:
        """Chamber pressure at piston travel x [m] from the chamber's own dead centre, on its
        working stroke (back False) or its exhaust stroke (back True)."""
        V0, s = self.dead_volume, self.stroke
        V = V0 + A * np.clip(x, 0.0, s)
        V1 = V0 + self.cutoff * A * s
        p = np.where(V <= V1, p_s, p_s * (V1 / np.maximum(V, V1)) ** self.n_exp)
        assert self.p_back is not None
        return np.where(back, self.p_back, p)

    # -- the AirMotor interface (the vehicle simulation) -----------------------------------
    @property
    def table(self) -> None:
        """No pressure-correction table: the cycle gives the pressure dependence."""
        return None

    @property
    def p_ref(self) -> float:
        return self.max_pressure

    @property
    def p_max(self) -> float:
        return self.max_pressure

    def stall(self, p: float) -> float:
        """Mean shaft torque at standstill at supply p [N·m] (indicated work / 2π × η_m)."""
        return max(self.work_per_rev(p), 0.0) * self.mechanical_efficiency / (2.0 * math.pi)

    def free_speed(self, p: float) -> float:
        """Free speed [rpm] (the same at every supply pressure: an input)."""
        return self.free_speed_ref

    def torque(self, n: float, p: float) -> float:
        return max(0.0, self.stall(p) * (1.0 - n / self.free_speed_ref))

    def power(self, n: float, p: float) -> float:
        return math.pi / 30.0 * self.torque(n, p) * n

    def max_power(self, p: float) -> float:
        return math.pi / 30.0 * self.stall(p) * self.free_speed_ref / 4.0

    def mass_flow(self, n: float, p: float, T: float = T_AMB_DEFAULT, gas: Any = None) -> float:
        """Air consumption at crank speed n [rpm], supply p [Pa abs], inlet T [K] [kg/s]."""
        if n <= 0.0 or p <= self.p_atm:
            return 0.0
        return self.air_per_rev(p, T) * n / 60.0

    def pressure_for(self, T: float, n: float, p_hi: float) -> float | None:
        """Supply pressure [Pa abs] giving mean torque T at speed n (closed form: the work is
        linear in p_s), or None if ``p_hi`` is not enough."""
        if T <= 0.0:
            return self.p_atm
        if self.torque(n, p_hi) < T:
            return None
        f = 1.0 - n / self.free_speed_ref
        W = T * 2.0 * math.pi / (self.mechanical_efficiency * f)   # work per rev needed
        assert self.p_back is not None
        K = self.cylinders * sum(self._K(A) for A in self._chambers())
        return min((W + self.p_back * self.swept_volume) / K, p_hi)

    def efficiency(self, n: float, p: float, T: float = T_AMB_DEFAULT) -> float:
        from .motor import compressed_air_power

        q = self.mass_flow(n, p, T)
        if q <= 0.0:
            return 0.0
        return self.power(n, p) / float(compressed_air_power(q, p, T, self.p_atm))

    def to_dict(self) -> dict[str, Any]:
        return {"kind": self.kind, "name": self.name, "bore_m": self.bore, "stroke_m": self.stroke,
                "rod_m": self.rod, "dead_volume_m3": self.dead_volume, "double_acting": self.double_acting,
                "cylinders": self.cylinders, "cutoff": self.cutoff, "expansion": self.expansion,
                "n_expansion": self.n_exp, "connecting_rod_m": self.connecting_rod,
                "mechanical_efficiency": self.mechanical_efficiency, "free_speed_rpm": self.free_speed_ref,
                "max_pressure_Pa": self.max_pressure, "p_back_Pa": self.p_back,
                "swept_volume_m3": self.swept_volume,
                "stall_torque_at_max_pressure_Nm": self.stall(self.max_pressure),
                "max_power_W": self.max_power(self.max_pressure),
                "indicated_efficiency_at_max_pressure": self.indicated_efficiency(self.max_pressure)}
