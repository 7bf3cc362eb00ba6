r"""The air-powered vehicle end to end: tank → regulator → (buffer) → valve → air motor →
transmission → wheel → road (review section 8, eqs. 94–103, Figs. 15, 16 and 23).

The vehicle follows a prescribed speed profile.  At each instant the road load gives the
wheel torque and speed (eqs. 94–96), the transmission the motor torque and speed
(eq. 97), and the proportional valve throttles the motor's supply so that the motor's
linear characteristic (eq. 102, corrected for pressure) gives exactly that torque — the
operating point where motor and load meet.  The motor's air consumption at that point
(eq. 98 or data sheet) drains the high-pressure tank.

Supply chain:

* **high-pressure tank(s)** — ``count`` equal tanks in parallel, one lumped gas node
  with the mass and energy balance of the engine (:mod:`airtank.sim.engine`):
  :math:`\dot m = -\dot m_M`, :math:`m c_v \dot T = -\dot m_M (h - u) + m
  (\partial u/\partial\rho)_T \dot m_M/V + \dot Q`, real gas through
  ``gas.props(rho, T)`` (CoolProp up to 500 bar and beyond), thermal model isothermal,
  adiabatic or heat-transfer (:func:`airtank.thermo.heat.h_inner`, wall node);
* **pressure regulator** — holds its set pressure while the tank pressure is at least
  ``set + min_drop`` and, if it has a flow capacity (an ISO 6358 component), while that
  capacity from the tank pressure to the set pressure covers the demand;
* **buffer tank** (optional, isothermal at ambient temperature) — held at the set
  pressure by the regulator; when the demand exceeds the regulator's capacity the buffer
  supplies the difference and is refilled at full capacity afterwards;
* **proportional + directional valve** — an ISO 6358 component (or series); fully open
  it limits the motor inlet pressure to where its flow equals the motor's consumption.

The air reaches the motor at ambient temperature (lines and regulator body exchange
heat; the tank itself follows its thermal model) — reported as an assumption.

The run ends when the tank can no longer hold the regulator's set pressure, when the
motor can no longer follow the profile (buffer drained), when a non-repeating profile
ends, or at ``t_max``.  A profile that the motor cannot follow even with full supply
pressure (too steep a grade, a speed beyond the free speed) is refused up front with an
:class:`~airtank.errors.InputError`.

Energy bookkeeping: *stored* = exergy of the full tank at ambient temperature
(:func:`airtank.thermo.energy.tank_exergy`, real gas when the run is real); *used* = the
exergy of the air that left (start minus end contents, each taken at ambient
temperature); *air at the motor* = ∫P_CR dt (eq. 99 corrected); shaft, wheel.
Tank-to-wheel efficiency = wheel energy / used energy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from airtank._display import Display

from ..constants import KAPPA_AIR, P_ATM_DEFAULT, R_AIR, T_AMB_DEFAULT
from ..errors import InputError, ModelRangeError
from ..sim import thermal as _thermal
from ..sim.tank import Vessel, vessel_for_volume
from .heater import Heater
from .motor import AirMotor, compressed_air_power
from .profile import SpeedProfile
from .traction import tractive_force
from .transmission import Transmission

__all__ = ["BufferTank", "HighPressureTank", "Regen", "Regulator", "VehicleBody", "VehicleResult",
           "ebike_comparison", "max_speed", "range_vs_speed", "simulate", "simulate_vehicle"]

#: the vehicle tank's thermal models, from the registry (:mod:`airtank.sim.thermal`)
THERMAL = _thermal.names("vehicle")


@dataclass(frozen=True)
class VehicleBody:
    """Road-load data of the vehicle (section 8.1).

    Parameters
    ----------
    mass : total mass with rider and load [kg]
    wheel_diameter : diameter of the driven wheel [m]
    rolling : rolling resistance coefficient c [-]
    cda : drag area C_d·A [m²]
    rho_air : air density [kg/m³]
    k_m : rotating-mass factor (≥ 1) for acceleration
    wind : wind speed along the road, positive from behind [m/s]
    """

    mass: float
    wheel_diameter: float
    rolling: float = 0.01
    cda: float = 0.0
    rho_air: float = 1.2
    k_m: float = 1.0
    wind: float = 0.0

    def __post_init__(self) -> None:
        for name, v, lim in (("mass", self.mass, "kg"), ("wheel_diameter", self.wheel_diameter, "m")):
            if not (math.isfinite(v) and v > 0):
                raise InputError(f"{name.replace('_', ' ')} must be positive, got {v!r} {lim}", param=name)
        if not (0.0 <= self.rolling < 1.0):
            raise InputError(f"rolling resistance coefficient {self.rolling!r} is outside [0, 1)",
                             param="rolling_coefficient")
        if not (self.cda >= 0.0 and math.isfinite(self.cda)):
            raise InputError(f"drag area must not be negative, got {self.cda!r} m2", param="drag_area")
        if not (self.k_m >= 1.0):
            raise InputError(f"rotating-mass factor {self.k_m!r} must be at least 1", param="rotating_mass_factor")
        if not (self.rho_air > 0):
            raise InputError(f"air density must be positive, got {self.rho_air!r}", param="air_density")

    def force(self, v: float, a: float, grade: float) -> float:
        return float(tractive_force(v, self.mass, self.rolling, a=a, grade=grade, cda=self.cda,
                                    rho_air=self.rho_air, wind=self.wind, k_m=self.k_m))

    def to_dict(self) -> dict[str, Any]:
        return {"mass_kg": self.mass, "wheel_diameter_m": self.wheel_diameter, "rolling": self.rolling,
                "cda_m2": self.cda, "rho_air_kg_m3": self.rho_air, "k_m": self.k_m, "wind_m_s": self.wind}


@dataclass
class HighPressureTank:
    """``count`` equal high-pressure tanks in parallel.

    Parameters
    ----------
    volume : inner volume of one tank [m³]
    p0 : initial pressure [Pa abs]
    T0 : initial gas temperature [K] (default: ambient)
    count : number of tanks
    vessel : geometry/material of one tank (needed for heat transfer; default from volume)
    thermal : "isothermal", "adiabatic" or "heat-transfer"
    gas : "real", "ideal" or "auto"
    h_out : outer heat-transfer coefficient [W/(m² K)]
    """

    volume: float
    p0: float
    T0: float | None = None
    count: int = 1
    vessel: Vessel | None = None
    thermal: str = _thermal.DEFAULTS["vehicle"]
    gas: str = "real"
    h_out: float = 5.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.volume) and self.volume > 0):
            raise InputError(f"tank volume must be positive, got {self.volume!r} m3", param="volume")
        if not (isinstance(self.count, int) and self.count >= 1):
            raise InputError(f"tank count must be a whole number ≥ 1, got {self.count!r}", param="count")
        self.thermal = _thermal.resolve(self.thermal, context="vehicle")
        if not (math.isfinite(self.p0) and self.p0 > 0):
            raise InputError(f"tank pressure must be positive, got {self.p0!r} Pa", param="pressure")

    @property
    def V(self) -> float:
        return self.volume * self.count


@dataclass(frozen=True)
class Regulator:
    """Pressure regulator.

    Parameters
    ----------
    set_pressure : outlet set pressure [Pa abs]
    min_drop : smallest tank-minus-set pressure at which it still regulates [Pa]
    capacity : flow component (ISO 6358) of the fully open regulator, or None (unlimited)
    """

    set_pressure: float
    min_drop: float = 0.0
    capacity: Any = None

    def __post_init__(self) -> None:
        if not (math.isfinite(self.set_pressure) and self.set_pressure > 0):
            raise InputError(f"regulator set pressure must be positive, got {self.set_pressure!r} Pa",
                             param="set_pressure")
        if not (math.isfinite(self.min_drop) and self.min_drop >= 0):
            raise InputError(f"regulator minimum drop must not be negative, got {self.min_drop!r} Pa",
                             param="min_drop")

    @property
    def p_stop(self) -> float:
        """Tank pressure below which the set pressure is lost [Pa abs]."""
        return self.set_pressure + self.min_drop


@dataclass(frozen=True)
class BufferTank:
    """Low-pressure buffer between regulator and motor (isothermal at ambient)."""

    volume: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.volume) and self.volume > 0):
            raise InputError(f"buffer volume must be positive, got {self.volume!r} m3", param="buffer")


@dataclass(frozen=True)
class Regen:
    r"""Regenerative braking of a pneumatic hybrid (review Fig. 18, section 4): while the
    vehicle brakes, the engine runs as a compressor and pumps atmospheric air into the tank.

    The braking power reaching the engine shaft through the transmission,
    :math:`P_b = -F_P v\,\eta_t` (F_P < 0), compresses air from :math:`p_a, T_a` to the
    tank pressure p with the ideal work per kilogram of
    :func:`airtank.thermo.energy.compression_work` (review eq. 88; adiabatic or isothermal)
    divided by the compression efficiency :math:`\eta_c`:

    .. math:: \dot m_{in} = \frac{\eta_c \min(P_b, P_{max})}{w(p_a \to p)}

    The air enters the tank after an aftercooler at ambient temperature (assumption).  A
    piston engine (:class:`~airtank.vehicle.piston.PistonMotor`) takes in at most its swept
    volume of free air per revolution, :math:`\dot m \le V_{sw}\,\rho_a\,n/60` (volumetric
    efficiency 1, an upper bound): at low speed that, not the braking power, limits the flow.
    Above ``p_max`` (a relief valve) the friction brakes take the rest: the flow is ramped
    to zero over the last 1 % below ``p_max``.  The energy recovered into the tank is the
    flow exergy of the air put in, :math:`\int \dot m_{in} R T_a \ln(p/p_a)\,dt` (for an
    isothermal ideal-gas tank exactly its exergy gain, :func:`airtank.thermo.energy.tank_exergy`).

    Parameters
    ----------
    efficiency : compression efficiency η_c (0, 1] against the ideal ``process``
    p_max : highest tank pressure the compressor fills to [Pa abs]
    max_power : highest shaft power the engine takes as a compressor [W] (None: unlimited)
    process : "adiabatic" or "isothermal" ideal compression
    """

    efficiency: float
    p_max: float
    max_power: float | None = None
    process: str = "adiabatic"

    def __post_init__(self) -> None:
        if not (math.isfinite(self.efficiency) and 0.0 < self.efficiency <= 1.0):
            raise InputError(f"compression efficiency {self.efficiency!r} is outside (0, 1]", param="efficiency")
        if not (math.isfinite(self.p_max) and self.p_max > 0):
            raise InputError(f"regeneration maximum pressure must be positive, got {self.p_max!r} Pa",
                             param="max_pressure")
        if self.max_power is not None and not (math.isfinite(self.max_power) and self.max_power > 0):
            raise InputError(f"compressor maximum power must be positive, got {self.max_power!r} W",
                             param="max_power")
        if self.process not in ("adiabatic", "isothermal"):
            raise InputError(f"compression process {self.process!r}: use adiabatic or isothermal", param="process")

    def work_per_kg(self, p: float, T: float, p_atm: float) -> float:
        """Shaft work to compress 1 kg of air from p_atm, T to p [J/kg] (eq. 88 / η_c)."""
        from ..thermo.energy import compression_work

        if p <= p_atm:
            return 0.0
        return float(compression_work(R_AIR * T / p_atm, p_atm, p, self.process)) / self.efficiency

    def to_dict(self) -> dict[str, Any]:
        return {"efficiency": self.efficiency, "p_max_Pa": self.p_max, "max_power_W": self.max_power,
                "process": self.process}


# --- state vector -------------------------------------------------------------------
(IM, IT, ITW, IMB, IX, IEW, IES, IEC, IMO, IHO, IQ, IMM,
 IEP, IQH, IMI, IER, IEB, IEK) = range(18)
NSTATE = 18


@dataclass
class _Op:
    v: float
    a: float
    grade: float
    F: float
    n_M: float
    T_req: float
    p_in: float
    qm: float
    P_wheel: float
    P_shaft: float
    P_air: float
    margin: float  # available minus required motor torque [N·m]
    p_in_max: float
    P_pedal: float = 0.0  # rider's power at the wheel [W]
    P_brake: float = 0.0  # braking power at the engine shaft [W] (regen)
    Q_heat: float = 0.0  # heater power into the air [W]


class _Model:
    def __init__(self, body: VehicleBody, motor: Any, trans: Transmission, tank: HighPressureTank,
                 reg: Regulator, profile: SpeedProfile, valve: Any, buffer: BufferTank | None,
                 T_amb: float, p_atm: float, pedal: float = 0.0, heater: Heater | None = None,
                 regen: Regen | None = None) -> None:
        from ..gas import get_gas

        self.body, self.motor, self.trans, self.tank = body, motor, trans, tank
        self.reg, self.profile, self.buffer = reg, profile, buffer
        self.T_amb, self.p_atm = T_amb, p_atm
        self.pedal, self.heater, self.regen = pedal, heater, regen
        self.T0 = tank.T0 if tank.T0 is not None else T_amb
        p_hi = max(tank.p0, regen.p_max) if regen is not None else tank.p0
        self.gas = get_gas("air", tank.gas, p_max=p_hi, T_min=min(self.T0, T_amb) - 60.0,
                           T_max=max(self.T0, T_amb) + 10.0)
        self.gas.check(tank.p0, self.T0, "pressure")
        self.assumptions: list[str] = ["air reaches the motor at ambient temperature (regulator and "
                                       "lines exchange heat)" if heater is None else
                                       "air leaves the regulator's lines at ambient temperature, then the heater"]
        self.assumptions += list(getattr(motor, "assumptions", []) or [])
        #: motor inlet temperature [K] (after the heater)
        self.T_m = heater.outlet(T_amb) if heater is not None else T_amb
        if heater is not None:
            self.assumptions.append(
                f"heater ({heater.source}, effectiveness {heater.effectiveness:g}): air at the motor "
                f"{self.T_m - 273.15:.4g} °C; the motor fills the same volumes, so it takes "
                f"{T_amb / self.T_m:.4g} of the air mass for the same torque (ideal gas, ρ ∝ 1/T); heat "
                "with the ideal-gas c_p")
        if regen is not None:
            self.assumptions.append(
                f"regenerative braking: the engine compresses air ({regen.process}, efficiency "
                f"{regen.efficiency:g}) into the tank up to {(regen.p_max - p_atm) / 1e5:.4g} bar(g); "
                "the air enters after an aftercooler at ambient temperature")
        self.valve = valve
        if valve is not None and hasattr(valve, "equivalent") and not hasattr(valve, "C"):
            self.valve = valve.equivalent()
            self.assumptions.append(
                f"valves in series replaced by their fitted ISO 6358 equivalent C = "
                f"{self.valve.C / 1e-8:.4g} dm3/(s*bar), b = {self.valve.b:.3g} (flow.network.Series.equivalent)")
        self.vessel: Vessel | None = tank.vessel
        self.tm = _thermal.get(tank.thermal)
        if self.tm.needs_vessel and self.vessel is None:
            self.vessel = vessel_for_volume(tank.volume)
            self.assumptions += self.vessel.assumed
        self.Vb = buffer.volume if buffer is not None else 0.0
        self.mb_full = self.gas.rho(reg.set_pressure, T_amb) * self.Vb if buffer is not None else 0.0
        self.calls = 0
        self._cache: dict[tuple[float, float, float, float], _Op] = {}
        self.m_ref = self.gas.rho(tank.p0, self.T0) * tank.V

    # -- pieces ---------------------------------------------------------------------
    def tank_p(self, m: float, T: float) -> float:
        return float(self.gas.pressure(m / self.tank.V, T))

    def buffer_p(self, mb: float) -> float:
        if self.buffer is None:
            return self.reg.set_pressure
        return float(self.gas.pressure(max(mb, 1e-12) / self.Vb, self.T_amb))

    def capacity(self, p_t: float, T_t: float, p_out: float) -> float:
        """Regulator flow from the tank to p_out, fully open [kg/s] (inf if unlimited)."""
        if p_t <= self.reg.p_stop * (1.0 - 1e-12) and p_out >= self.reg.set_pressure:
            return 0.0
        if self.reg.capacity is None:
            return math.inf
        return max(0.0, float(self.reg.capacity.qm(p_t, T_t, p_out, self.T_amb, self.gas)))

    def p_in_max(self, p_s: float, n: float) -> float:
        """Highest motor inlet pressure with the valve fully open [Pa abs]."""
        if self.valve is None or n <= 0.0:
            return p_s
        from scipy.optimize import brentq

        T, g, va = self.T_amb, self.gas, self.valve

        def f(p: float) -> float:
            return float(va.qm(p_s, T, p, T, g)) - self.motor_qm(n, p)

        lo = self.p_atm * (1.0 + 1e-9)
        if f(lo) <= 0.0:
            return lo
        return float(brentq(f, lo, p_s, xtol=1e-3, rtol=1e-12))

    def motor_qm(self, n: float, p: float) -> float:
        """Motor air consumption at speed n, inlet p and the inlet temperature T_m [kg/s]:
        positive displacement, so the mass at T_m is that at ambient times ρ(T_m)/ρ(T_a)
        (ideal gas: T_a/T_m)."""
        q = float(self.motor.mass_flow(n, p, self.T_amb, self.gas))
        return q if self.T_m == self.T_amb else q * self.T_amb / self.T_m

    def op(self, t: float, p_s: float) -> _Op:
        v, a, grade = self.profile.state(t)
        key = (v, a, grade, p_s)
        hit = self._cache.get(key)
        if hit is not None:
            return hit
        o = self._op(v, a, grade, p_s)
        if len(self._cache) > 64:
            self._cache.clear()
        self._cache[key] = o
        return o

    def _op(self, v: float, a: float, grade: float, p_s: float) -> _Op:
        body, tr, mo = self.body, self.trans, self.motor
        F = body.force(v, a, grade) if v > 0 or a > 0 else 0.0
        P_ped = min(self.pedal, F * v) if (self.pedal > 0.0 and v > 0.0 and F > 0.0) else 0.0
        P_brk = -F * v * tr.efficiency if (self.regen is not None and v > 0.0 and F < 0.0) else 0.0
        F_m = F - P_ped / v if P_ped > 0.0 else F   # the rider shares the load (human + air)
        T_P = F_m * body.wheel_diameter / 2.0
        n_M = float(tr.motor_speed(60.0 * v / (math.pi * body.wheel_diameter)))
        T_req = float(tr.motor_torque(T_P))
        pmax = self.p_in_max(p_s, n_M)
        avail = mo.torque(n_M, pmax)
        margin = avail - T_req
        if T_req <= 0.0:
            return _Op(v, a, grade, F, n_M, 0.0, self.p_atm, 0.0, max(F * v - P_ped, 0.0), 0.0, 0.0, margin, pmax,
                       P_ped, P_brk)
        if margin < 0.0:
            p_in = pmax
            T_use = avail
        else:
            p = mo.pressure_for(T_req, n_M, pmax)
            assert p is not None
            p_in, T_use = p, T_req
        qm = self.motor_qm(n_M, p_in)
        P_shaft = math.pi / 30.0 * T_use * n_M
        P_air = float(compressed_air_power(qm, p_in, self.T_m, self.p_atm)) if qm > 0 else 0.0
        Q_h = qm * KAPPA_AIR * R_AIR / (KAPPA_AIR - 1.0) * (self.T_m - self.T_amb)
        return _Op(v, a, grade, F, n_M, T_req, p_in, qm, float(tr.wheel_power(P_shaft)), P_shaft,
                   P_air, margin, pmax, P_ped, P_brk, Q_h)

    # -- right-hand side ------------------------------------------------------------
    def rhs(self, t: float, y: np.ndarray, mode: str) -> np.ndarray:
        self.calls += 1
        tk, g = self.tank, self.gas
        m, T, Tw, mb = y[IM], y[IT], y[ITW], y[IMB]
        tm = self.tm
        if tm.fixed_T:
            T = tm.imposed_T(g, m / tk.V, self.T0, tk.p0, self.m_ref / tk.V, None)
        if not T > 1.0:
            raise ModelRangeError(f"tank state left the physical range (m = {m:g} kg, T = {T:g} K)")
        # a trial stage of the integrator beyond the stop event may overshoot the mass: keep the
        # property call valid (the event ends the run before such states are accepted)
        m = max(m, 1e-9 * self.m_ref)
        rho = m / tk.V
        p, u, h, cv, dudrho, cp = g.props_cp(rho, T)
        p_s = self.reg.set_pressure if mode == "hold" else self.buffer_p(mb)
        o = self.op(t, p_s)
        dy = np.zeros(NSTATE)
        if mode == "hold":
            q_reg = o.qm
            dmb = 0.0
        else:  # buffer below set: the regulator is fully open
            q_reg = min(self.capacity(p, T, p_s), 1e3)
            dmb = q_reg - o.qm
        # regenerative braking: the engine as a compressor into the tank
        q_in = P_rg = 0.0
        h_in = 0.0
        if self.regen is not None and o.P_brake > 0.0 and p < self.regen.p_max:
            rg = self.regen
            P_rg = o.P_brake if rg.max_power is None else min(o.P_brake, rg.max_power)
            P_rg *= min(1.0, (rg.p_max - p) / (0.01 * rg.p_max))
            w = rg.work_per_kg(max(p, self.p_atm * 1.0001), self.T_amb, self.p_atm)
            q_in = P_rg / w
            Vsw = getattr(self.motor, "swept_volume", None)
            if Vsw is not None:   # a piston engine cannot take in more than its swept volume of free air
                q_cap = Vsw * self.p_atm / (R_AIR * self.T_amb) * o.n_M / 60.0
                if q_in > q_cap:
                    q_in, P_rg = q_cap, q_cap * w
            h_in = g.h_pT(p, self.T_amb)
        dy[IM] = -q_reg + q_in
        dy[IMB] = dmb
        # the count tanks in parallel are one gas node: their wall areas and masses add
        wall = None
        if tm.has_wall:
            ves = self.vessel
            assert ves is not None
            c = tk.count
            wall = (ves.L_char, ves.D, ves.A_inner * c, ves.A_outer * c, ves.wall_mass * c * ves.wall_cp)
        dT, dTw, Q = tm.rates(m, tk.V, T, Tw, rho, u, cv, dudrho, cp, q_in - q_reg, q_in * h_in - q_reg * h, q_in,
                              q_reg, q_in * self.T_amb, 0.0,
                              0.0, wall, tk.h_out, self.T_amb, g.fluid)
        dy[IT] = dT
        dy[ITW] = dTw
        dy[IX] = o.v
        dy[IEW] = o.P_wheel
        dy[IES] = o.P_shaft
        dy[IEC] = o.P_air
        dy[IMO] = q_reg
        dy[IHO] = q_reg * h - q_in * h_in   # net enthalpy out of the tank
        dy[IQ] = Q
        dy[IMM] = o.qm
        dy[IEP] = o.P_pedal
        dy[IQH] = o.Q_heat
        dy[IMI] = q_in
        dy[IER] = q_in * R_AIR * self.T_amb * math.log(max(p, self.p_atm) / self.p_atm)
        dy[IEB] = o.P_brake / self.trans.efficiency if o.P_brake > 0 else 0.0
        dy[IEK] = P_rg
        return dy


# --- results ------------------------------------------------------------------------
@dataclass
class VehicleResult(Display):
    """Result of :func:`simulate`; ``to_dict()`` is what ``airtank vehicle --json`` prints."""

    t: np.ndarray
    p_tank: np.ndarray
    T_tank: np.ndarray
    speed: np.ndarray
    distance: np.ndarray
    p_motor: np.ndarray
    p_buffer: np.ndarray
    qm: np.ndarray
    P_wheel: np.ndarray
    P_shaft: np.ndarray
    P_air: np.ndarray
    motor_speed: np.ndarray
    motor_torque: np.ndarray
    soc: np.ndarray
    summary: dict[str, Any]
    parameters: dict[str, Any]
    assumptions: list[str] = field(default_factory=list)
    ebike: dict[str, Any] | None = None
    extra: dict[str, Any] = field(default_factory=dict)  #: further series (pedal, regen)

    def __getattr__(self, name: str) -> Any:
        s = self.__dict__.get("summary", {})
        if name in s:
            return s[name]
        raise AttributeError(name)

    def series(self) -> dict[str, list[float]]:
        d = {"t_s": self.t, "p_tank_Pa": self.p_tank, "T_tank_K": self.T_tank, "speed_m_s": self.speed,
             "distance_m": self.distance, "p_motor_Pa": self.p_motor, "qm_kg_s": self.qm,
             "P_wheel_W": self.P_wheel, "P_shaft_W": self.P_shaft, "P_air_W": self.P_air,
             "motor_speed_rpm": self.motor_speed, "motor_torque_Nm": self.motor_torque, "soc": self.soc}
        if self.parameters.get("buffer") is not None:
            d["p_buffer_Pa"] = self.p_buffer
        d.update(self.extra)
        return {k: [float(x) for x in np.asarray(v)] for k, v in d.items()}

    def to_dict(self) -> dict[str, Any]:
        d = dict(self.summary)
        d["series"] = self.series()
        if self.ebike is not None:
            d["ebike"] = self.ebike
        d["parameters"] = self.parameters
        d["assumptions"] = list(self.assumptions)
        return d

    def to_csv(self, path: Any) -> None:
        import csv

        s = self.series()
        keys = list(s)
        with open(path, "w", newline="") as fh:
            w = csv.writer(fh)
            w.writerow(keys)
            for i in range(len(s["t_s"])):
                w.writerow([f"{s[k][i]:.10g}" for k in keys])

    def figure(self) -> Any:
        import plotly.graph_objects as go
        from plotly.subplots import make_subplots

        fig = make_subplots(rows=3, cols=1, shared_xaxes=True,
                            subplot_titles=("tank pressure [bar(a)]", "speed [km/h]", "power [W]"))
        t = self.t / 60.0
        fig.add_trace(go.Scatter(x=t, y=self.p_tank / 1e5, name="tank"), row=1, col=1)
        fig.add_trace(go.Scatter(x=t, y=self.p_motor / 1e5, name="motor inlet"), row=1, col=1)
        fig.add_trace(go.Scatter(x=t, y=self.speed * 3.6, name="speed"), row=2, col=1)
        for arr, nm in ((self.P_air, "air at motor"), (self.P_shaft, "shaft"), (self.P_wheel, "wheel")):
            fig.add_trace(go.Scatter(x=t, y=arr, name=nm), row=3, col=1)
        fig.update_xaxes(title_text="time [min]", row=3, col=1)
        fig.update_layout(title=f"airtank vehicle: {self.summary['range_m'] / 1e3:.3g} km in "
                                f"{self.summary['travel_time_s'] / 60:.3g} min ({self.summary['stop_reason']})")
        return fig

    def plot(self, path: Any) -> None:
        self.figure().write_html(str(path), include_plotlyjs="cdn")


STOP_TEXT = {
    "tank_below_set_pressure": "the tank pressure fell to the regulator set pressure plus its minimum drop",
    "regulator_capacity": "the regulator, fully open, could no longer pass the motor's flow at its set pressure",
    "motor_limit": "the motor could no longer follow the speed profile (its supply pressure fell)",
    "profile_end": "the speed profile ended",
    "t_max": "the time limit t_max was reached",
}


def _check_feasible(md: _Model) -> None:
    """Refuse a profile the motor cannot follow even at the full set pressure."""
    prof, mo = md.profile, md.motor
    times = [0.0] if prof.kind == "constant" else list(prof.t)
    p_set = md.reg.set_pressure
    eps = 1e-9 * max(prof.period if prof.kind == "cycle" else 1.0, 1.0)
    for i, t in enumerate(times):
        # both sides of each breakpoint: the end of one segment and the start of the next
        sides = [t] if prof.kind == "constant" else (
            ([t - eps] if i > 0 else []) + ([t + eps] if i < len(times) - 1 else []))
        for tt in sides:
            o = md.op(tt, p_set)
            if o.T_req <= 0.0 or o.margin >= -1e-9 * max(1.0, o.T_req):
                continue
            v_kmh = o.v * 3.6
            n0 = mo.free_speed(o.p_in_max)
            at = "" if prof.kind == "constant" else f" at t = {t:g} s of the speed table"
            if o.n_M >= n0:
                vmax = max_speed(md.body, mo, md.trans, p_set, grade=o.grade, valve=md.valve,
                                 p_atm=md.p_atm, T_amb=md.T_amb)
                raise InputError(
                    f"speed {v_kmh:.4g} km/h{at} needs the motor at {o.n_M:.4g} rpm, beyond its free "
                    f"speed {n0:.4g} rpm at {(o.p_in_max - md.p_atm) / 1e5:.4g} bar(g): the highest "
                    f"steady speed on this grade is {vmax * 3.6:.4g} km/h; lower the speed or change the "
                    "transmission ratio", param="speed")
            param = "grade" if o.grade > 0 and o.a <= 0 else ("cycle" if o.a > 0 else "speed")
            acc = f" with acceleration {o.a:.3g} m/s²" if o.a > 0 else ""
            raise InputError(
                f"{v_kmh:.4g} km/h on a {o.grade * 100:.3g} % grade{at}{acc} "
                f"needs {o.T_req:.4g} N*m from the motor at {o.n_M:.4g} rpm; it gives at most "
                f"{o.T_req + o.margin:.4g} N*m there at {(o.p_in_max - md.p_atm) / 1e5:.4g} bar(g): lower "
                "the grade, the speed or the acceleration, or raise the set pressure or the ratio",
                param=param)


def simulate(body: VehicleBody, motor: Any, transmission: Transmission, tank: HighPressureTank,
             regulator: Regulator, profile: SpeedProfile, *, valve: Any = None,
             buffer: BufferTank | None = None, T_amb: float = T_AMB_DEFAULT,
             p_atm: float = P_ATM_DEFAULT, t_max: float = 86400.0, points: int = 400,
             rtol: float = 1e-8, pedal: float = 0.0, heater: Heater | None = None,
             regen: Regen | None = None) -> VehicleResult:
    """Run the vehicle on its profile until the air runs out (see the module docstring).

    ``motor`` is an :class:`~airtank.vehicle.motor.AirMotor` or a piston drive
    (:class:`~airtank.vehicle.piston.PistonMotor`: the cylinder–crank of Fig. 14, the
    converted engine of Fig. 17).  ``pedal``: the rider's power at the wheel [W] (the HTB's
    combined foot-and-air mode: the rider gives up to this power, the motor the rest);
    ``heater``: a :class:`~airtank.vehicle.heater.Heater` before the motor; ``regen``:
    regenerative braking into the tank (:class:`Regen`, the pneumatic hybrid of Fig. 18).

    Returns a :class:`VehicleResult` with travel time, range, energies, efficiency and
    the time series.

    >>> from airtank.vehicle import AirMotor, Transmission
    >>> r = simulate(VehicleBody(120.0, 0.508, 0.01, 0.6), AirMotor.from_power(250.0, 17.2,
    ...              consumption=7.7e-3), Transmission(3.0, 0.97),
    ...              HighPressureTank(9e-3, 251e5, count=2, gas="ideal"),
    ...              Regulator(7.3e5, 1e5), SpeedProfile.constant(15 / 3.6), points=50)
    >>> r.stop_reason, round(r.range_m / (r.travel_time_s * 15 / 3.6), 9)
    ('tank_below_set_pressure', 1.0)
    """
    from scipy.integrate import solve_ivp

    if regulator.set_pressure <= p_atm:
        raise InputError(f"regulator set pressure {regulator.set_pressure / 1e5:.4g} bar(a) must be above "
                         "atmospheric pressure", param="set_pressure")
    if regulator.set_pressure > motor.p_max * (1 + 1e-12):
        raise InputError(
            f"regulator set pressure {(regulator.set_pressure - p_atm) / 1e5:.4g} bar(g) is above the "
            f"motor's correction table (up to {(motor.p_max - p_atm) / 1e5:.4g} bar(g)): lower it or give "
            "the motor's own correction rows", param="set_pressure")
    if tank.p0 <= regulator.p_stop:
        raise InputError(
            f"tank pressure {(tank.p0 - p_atm) / 1e5:.4g} bar(g) is not above the regulator set pressure "
            f"plus its minimum drop ({(regulator.p_stop - p_atm) / 1e5:.4g} bar(g)): nothing to drive on",
            param="pressure")
    if not (isinstance(points, int) and points >= 2):
        raise InputError(f"points must be an integer ≥ 2, got {points!r}", param="points")
    if abs(motor.p_atm - p_atm) > 1e-6:
        raise InputError("the motor's atmospheric pressure differs from the run's", param="p_atm")
    if not (math.isfinite(pedal) and pedal >= 0.0):
        raise InputError(f"pedal power must not be negative, got {pedal!r} W", param="pedal")
    md = _Model(body, motor, transmission, tank, regulator, profile, valve, buffer, T_amb, p_atm,
                pedal, heater, regen)
    if regen is not None and regen.p_max <= tank.p0 * (1 - 1e-12):
        raise InputError(f"regeneration maximum pressure {(regen.p_max - p_atm) / 1e5:.4g} bar(g) is below the "
                         f"tank's initial {(tank.p0 - p_atm) / 1e5:.4g} bar(g)", param="max_pressure")
    _check_feasible(md)
    tbl = getattr(motor, "table", None)
    if tbl is not None and (regulator.set_pressure - p_atm < tbl.p_lo or regulator.set_pressure - p_atm > tbl.p_hi):
        md.assumptions.append("the set pressure is outside the rows of the motor correction table: "
                              "factors extrapolated (see airtank.vehicle.motor)")
    g = md.gas
    y = np.zeros(NSTATE)
    rho0 = g.rho(tank.p0, md.T0)
    y[IM], y[IT], y[ITW], y[IMB] = rho0 * tank.V, md.T0, T_amb, md.mb_full
    m0 = y[IM]
    _, u0, *_ = g.props(rho0, md.T0)
    U0 = m0 * u0
    m_stop_iso = g.rho(regulator.p_stop, md.T0) * tank.V

    def p_of(yy: np.ndarray) -> float:
        T = md.T0 if md.tm.fixed_T else yy[IT]
        return md.tank_p(yy[IM], T)

    def ev_tank(t: float, yy: np.ndarray, mode: str) -> float:
        return p_of(yy) - regulator.p_stop

    def ev_cap(t: float, yy: np.ndarray, mode: str) -> float:  # hold mode: capacity vs demand
        T = md.T0 if md.tm.fixed_T else yy[IT]
        p = md.tank_p(yy[IM], T)
        q = md.op(t, regulator.set_pressure).qm
        cap = md.capacity(p, T, regulator.set_pressure)
        return 1.0 if math.isinf(cap) else (cap - q) / max(q, 1e-6)

    def ev_full(t: float, yy: np.ndarray, mode: str) -> float:  # refill mode: buffer back at set
        return yy[IMB] - md.mb_full

    def ev_margin(t: float, yy: np.ndarray, mode: str) -> float:
        o = md.op(t, regulator.set_pressure if mode == "hold" else md.buffer_p(yy[IMB]))
        return o.margin if o.T_req > 0 else 1.0

    # a step size that cannot jump past the end of the air (the rhs is smooth at constant speed)
    times = [0.0] if profile.kind == "constant" else list(profile.t[:-1])
    q_peak = max([md.op(t + 1e-9, regulator.set_pressure).qm for t in times] + [1e-12])
    max_step = max(min((m0 - m_stop_iso) / 40.0, 0.5 * m_stop_iso) / q_peak, 1e-3)
    pieces: list[tuple[float, float, Any, str]] = []
    stop = "t_max"
    mode = "hold"
    t_now = 0.0
    seg_iter = profile.segments(t_max)
    seg = next(seg_iter, None)
    while seg is not None:
        a, b = max(seg[0], t_now), seg[1]
        if b - a <= 1e-12:
            seg = next(seg_iter, None)
            continue
        # conditions at the start of a segment (demand jumps at segment boundaries)
        if ev_tank(a, y, mode) <= 0:
            stop = "tank_below_set_pressure"
            break
        if mode == "hold" and ev_cap(a + 1e-12, y, mode) < 0:
            if buffer is None:
                stop = "regulator_capacity"
                break
            mode = "refill"
        evs: list[Any] = [ev_tank, ev_margin]
        if mode == "hold":
            evs.append(ev_cap)
        else:
            evs.append(ev_full)
        for e in evs:
            e.terminal = True  # type: ignore[attr-defined]
        ev_cap.direction = -1  # type: ignore[attr-defined]
        ev_full.direction = 1  # type: ignore[attr-defined]
        ev_margin.direction = -1  # type: ignore[attr-defined]
        ev_tank.direction = -1  # type: ignore[attr-defined]
        atol = np.full(NSTATE, 1e-9)
        atol[IM], atol[IMO], atol[IMM] = m0 * 1e-12, m0 * 1e-12, m0 * 1e-12
        atol[IMB] = max(md.mb_full, 1e-9) * 1e-12
        atol[IT] = atol[ITW] = 1e-9
        atol[IEW] = atol[IES] = atol[IEC] = atol[IHO] = atol[IQ] = 1e-6
        atol[IEP] = atol[IQH] = atol[IER] = atol[IEB] = atol[IEK] = 1e-6
        atol[IMI] = m0 * 1e-12
        try:
            sol = solve_ivp(md.rhs, (a, b), y, method="DOP853", rtol=rtol, atol=atol, dense_output=True,
                            events=evs, args=(mode,), max_step=max_step)
        except ValueError as exc:
            raise ModelRangeError(f"gas state left the backend's range during the run: {exc}") from None
        if sol.status < 0:
            from ..errors import ConvergenceError

            raise ConvergenceError(f"the vehicle integration failed: {sol.message}")
        t_end = float(sol.t[-1])
        if t_end > a:
            pieces.append((a, t_end, sol.sol, mode))
        y = sol.y[:, -1].copy()
        t_now = t_end
        if sol.status == 1:
            fired = [i for i, te in enumerate(sol.t_events) if len(te)]
            e = evs[fired[0]]
            if e is ev_tank:
                stop = "tank_below_set_pressure"
                break
            if e is ev_cap:
                if buffer is None:
                    stop = "regulator_capacity"
                    break
                mode = "refill"
                continue
            if e is ev_full:
                y[IMB] = md.mb_full
                mode = "hold"
                continue
            if e is ev_margin:
                stop = "motor_limit"
                break
        seg = next(seg_iter, None)
    else:
        stop = "profile_end" if profile.kind == "cycle" and not profile.repeat else "t_max"
    if not pieces:
        raise InputError("the run ended before it started: check the tank and regulator pressures",
                         param="pressure")
    return _result(md, pieces, y, stop, m0, U0, m_stop_iso, points)


def _exergy(md: _Model, m: Any) -> Any:
    """Exergy of mass m [kg] (scalar or array) in the tank, taken at ambient temperature [J]
    (:func:`airtank.thermo.energy.tank_exergy`, isothermal reference)."""
    from ..thermo.energy import tank_exergy

    mm = np.atleast_1d(np.asarray(m, dtype=float))
    p = np.array([md.gas.pressure(x / md.tank.V, md.T_amb) if x > 0 else md.p_atm for x in mm])
    p = np.maximum(p, md.p_atm)
    X = np.asarray(tank_exergy(md.tank.V, p, md.T_amb, md.p_atm, "ideal" if md.gas.name == "ideal" else "real"),
                   dtype=float)
    return float(X.ravel()[0]) if np.ndim(m) == 0 else X


def _result(md: _Model, pieces: list[tuple[float, float, Any, str]], y_end: np.ndarray, stop: str,
            m0: float, U0_tank: float, m_stop_iso: float, points: int) -> VehicleResult:
    t_end = pieces[-1][1]
    ts = np.linspace(0.0, t_end, points)
    Y = np.empty((NSTATE, points))
    k = 0
    for i, t in enumerate(ts):
        while k < len(pieces) - 1 and t > pieces[k][1]:
            k += 1
        a, b, sol, _ = pieces[k]
        Y[:, i] = sol(min(max(t, a), b))
    Y[:, -1] = y_end
    tk = md.tank
    iso = md.tm.fixed_T
    T_t = np.full(points, md.T0) if iso else Y[IT]
    p_t = np.array([md.tank_p(Y[IM, i], T_t[i]) for i in range(points)])
    p_b = np.array([md.buffer_p(Y[IMB, i]) for i in range(points)])
    modes = []
    for t in ts:
        mm = "hold"
        for a, b, _, md_ in pieces:
            if a <= t <= b:
                mm = md_
                break
        modes.append(mm)
    ops = [md.op(float(t), md.reg.set_pressure if mm == "hold" else float(pb))
           for t, mm, pb in zip(ts, modes, p_b, strict=True)]
    speed = np.array([o.v for o in ops])
    # energy
    X0 = _exergy(md, m0)
    m_end = float(y_end[IM])
    X_end = _exergy(md, m_end)
    X_soc = np.asarray(_exergy(md, Y[IM]))
    soc = np.clip((X_soc - X_end) / max(X0 - X_end, 1e-30), 0.0, 1.0)
    E_used = X0 - X_end
    E_wheel, E_shaft, E_air = float(y_end[IEW]), float(y_end[IES]), float(y_end[IEC])
    dist = float(y_end[IX])
    air_used = m0 - m_end
    g = md.gas
    rho_e = m_end / tk.V
    T_e = md.T0 if iso else float(y_end[IT])
    p_e, u_e, *_ = g.props(rho_e, T_e)
    mb_e = float(y_end[IMB])
    # conservation of the tank: U0 - U_end + Q_in = H_out (enthalpy carried out by the air)
    H_out, Q_in, m_out = float(y_end[IHO]), float(y_end[IQ]), float(y_end[IMO])
    m_in = float(y_end[IMI])
    tank_energy_residual = U0_tank - m_end * u_e + Q_in - H_out
    if float(np.min(T_t)) < 150.0:
        md.assumptions.append(
            f"the tank gas falls to {float(np.min(T_t)):.0f} K ({tk.thermal}), near where air condenses "
            "(about 80-100 K at these pressures): the result is a lower bound; a heat-transfer run "
            "with the vessel's wall is more realistic")
    summary: dict[str, Any] = {
        "travel_time_s": t_end,
        "range_m": dist,
        "average_speed_m_s": dist / t_end if t_end > 0 else 0.0,
        "stop_reason": stop,
        "stop_text": STOP_TEXT[stop],
        "energy_stored_J": X0,
        "energy_used_J": E_used,
        "energy_usable_J": X0 - _exergy(md, m_stop_iso),
        "energy_air_at_motor_J": E_air,
        "energy_shaft_J": E_shaft,
        "energy_wheel_J": E_wheel,
        "energy_lost_before_motor_J": E_used - E_air,
        "efficiency": E_wheel / E_used if E_used > 0 else 0.0,
        "efficiency_motor": E_shaft / E_air if E_air > 0 else 0.0,
        "efficiency_stored": E_wheel / X0 if X0 > 0 else 0.0,
        "air_used_kg": float(air_used),
        "air_start_kg": float(m0),
        "air_end_kg": m_end,
        "p_tank_start_Pa": float(p_t[0]),
        "p_tank_end_Pa": float(p_e),
        "T_tank_end_K": T_e,
        "set_pressure_Pa": md.reg.set_pressure,
        "p_stop_Pa": md.reg.p_stop,
        "mean_P_wheel_W": E_wheel / t_end if t_end > 0 else 0.0,
        "max_speed_m_s": max_speed(md.body, md.motor, md.trans, md.reg.set_pressure,
                                   grade=float(np.max(md.profile.grade)), valve=md.valve,
                                   p_atm=md.p_atm, T_amb=md.T_amb),
        "gas": md.gas.name,
        "thermal": tk.thermal,
        "air_to_motor_kg": float(y_end[IMM]),
        "motor_kind": getattr(md.motor, "kind", "air-motor") if not isinstance(md.motor, AirMotor) else "air-motor",
        "conservation": {"tank_mass_residual_kg": m0 - m_end - m_out + m_in,
                         "buffer_mass_residual_kg": (mb_e - md.mb_full) - (m_out - float(y_end[IMM])),
                         "tank_energy_residual_J": tank_energy_residual,
                         "rhs_calls": md.calls},
    }
    extra: dict[str, Any] = {}
    if md.pedal > 0.0:
        E_ped = float(y_end[IEP])
        summary["pedal"] = {"pedal_power_W": md.pedal, "energy_pedal_J": E_ped,
                            "pedal_share": E_ped / (E_wheel + E_ped) if E_wheel + E_ped > 0 else 0.0}
        extra["P_pedal_W"] = np.array([o.P_pedal for o in ops])
    if md.heater is not None:
        Qh = float(y_end[IQH])
        summary["heater"] = {**md.heater.to_dict(), "T_motor_K": md.T_m, "heat_J": Qh,
                             "fuel_J": Qh * md.heater.fuel_factor(),
                             "mass_factor": md.T_amb / md.T_m}
    if md.regen is not None:
        E_b, E_k, E_r = float(y_end[IEB]), float(y_end[IEK]), float(y_end[IER])
        summary["regen"] = {**md.regen.to_dict(), "energy_braking_J": E_b, "energy_to_compressor_J": E_k,
                            "energy_recovered_J": E_r, "air_recovered_kg": m_in,
                            "recovery_efficiency": E_r / E_b if E_b > 0 else 0.0,
                            "energy_recovered_share_of_used": E_r / (E_used + E_r) if E_used + E_r > 0 else 0.0}
        extra["P_brake_W"] = np.array([o.P_brake for o in ops])
        extra["E_recovered_J"] = Y[IER].copy()
        extra["E_stored_J"] = np.asarray(X_soc, dtype=float)
    params = {"vehicle": md.body.to_dict(), "motor": md.motor.to_dict(), "transmission": md.trans.to_dict(),
              "tank": {"volume_m3": tk.volume, "count": tk.count, "V_total_m3": tk.V, "p0_Pa": tk.p0,
                       "T0_K": md.T0, "thermal": tk.thermal, "gas": md.gas.name,
                       "vessel": md.vessel.to_dict() if md.vessel is not None else None},
              "regulator": {"set_pressure_Pa": md.reg.set_pressure, "min_drop_Pa": md.reg.min_drop,
                            "capacity": md.reg.capacity.to_dict() if md.reg.capacity is not None else None},
              "buffer": {"volume_m3": md.Vb} if md.buffer is not None else None,
              "valve": md.valve.to_dict() if md.valve is not None and hasattr(md.valve, "to_dict") else None,
              "profile": md.profile.to_dict(), "T_amb_K": md.T_amb, "p_atm_Pa": md.p_atm,
              "pedal_W": md.pedal, "heater": md.heater.to_dict() if md.heater is not None else None,
              "regen": md.regen.to_dict() if md.regen is not None else None}
    return VehicleResult(
        t=ts, p_tank=p_t, T_tank=np.asarray(T_t, dtype=float), speed=speed, distance=Y[IX].copy(),
        p_motor=np.array([o.p_in if o.qm > 0 else md.p_atm for o in ops]), p_buffer=p_b,
        qm=np.array([o.qm for o in ops]), P_wheel=np.array([o.P_wheel for o in ops]),
        P_shaft=np.array([o.P_shaft for o in ops]), P_air=np.array([o.P_air for o in ops]),
        motor_speed=np.array([o.n_M for o in ops]),
        motor_torque=np.array([min(o.T_req, o.T_req + o.margin) if o.T_req > 0 else 0.0 for o in ops]),
        soc=soc, summary=summary, parameters=params, assumptions=list(dict.fromkeys(md.assumptions)), extra=extra)


def max_speed(body: VehicleBody, motor: AirMotor, transmission: Transmission, p_supply: float, *,
              grade: float = 0.0, valve: Any = None, p_atm: float = P_ATM_DEFAULT,
              T_amb: float = T_AMB_DEFAULT) -> float:
    """Highest steady speed [m/s] at supply pressure p_supply [Pa abs] on a grade: the
    operating point where the motor's torque (eq. 102, valve fully open) meets the road
    load (eqs. 94–97).  0 if the motor cannot even start the vehicle on the grade."""
    from scipy.optimize import brentq

    prof = SpeedProfile.constant(1.0, grade)
    md = _Model(body, motor, transmission, HighPressureTank(1.0, p_supply * 2, gas="ideal"),
                Regulator(p_supply), prof, valve, None, T_amb, p_atm)

    def margin(v: float) -> float:
        F = body.force(v, 0.0, grade)
        n = float(transmission.motor_speed(60.0 * v / (math.pi * body.wheel_diameter)))
        return motor.torque(n, md.p_in_max(p_supply, n)) - float(
            transmission.motor_torque(F * body.wheel_diameter / 2.0))

    n0 = motor.free_speed(p_supply)
    v_free = n0 / transmission.ratio * math.pi * body.wheel_diameter / 60.0
    lo = 1e-9 * v_free
    if margin(lo) <= 0:
        return 0.0
    if margin(v_free) >= 0:   # no load at the free speed (no rolling resistance, drag or grade)
        return float(v_free)
    return float(brentq(margin, lo, v_free, xtol=1e-9, rtol=1e-12))


def ebike_comparison(body: VehicleBody, speed: float, battery_J: float, efficiency: float,
                     grade: float = 0.0) -> dict[str, Any]:
    r"""An electric-assist vehicle with the same road load at constant speed:
    travel time = battery energy × drivetrain efficiency / wheel power, range = speed × time.

    .. math:: t = \frac{E_{batt}\,\eta_e}{F_P v}, \qquad S = v t

    >>> d = ebike_comparison(VehicleBody(120.0, 0.508, 0.01, 0.6), 25 / 3.6, 500 * 3600.0, 0.8)
    >>> round(d["range_m"] / 1e3, 1)
    49.4
    """
    if not (math.isfinite(battery_J) and battery_J > 0):
        raise InputError(f"battery energy must be positive, got {battery_J!r} J", param="battery")
    if not (0.0 < efficiency <= 1.0):
        raise InputError(f"e-bike drivetrain efficiency {efficiency!r} is outside (0, 1]", param="efficiency")
    if not (math.isfinite(speed) and speed > 0):
        raise InputError(f"e-bike speed must be positive, got {speed!r} m/s", param="speed")
    F = body.force(speed, 0.0, grade)
    P = F * speed
    t = battery_J * efficiency / P
    return {"speed_m_s": speed, "battery_J": battery_J, "efficiency": efficiency, "P_wheel_W": P,
            "P_battery_W": P / efficiency, "travel_time_s": t, "range_m": speed * t}


def range_vs_speed(speeds: Any, body: VehicleBody, motor: AirMotor, transmission: Transmission,
                   tank: HighPressureTank, regulator: Regulator, *, grade: float = 0.0, **kw: Any
                   ) -> list[dict[str, Any]]:
    """Range and travel time at each constant speed [m/s]; a speed the motor cannot hold
    gives an entry with ``error`` instead of numbers."""
    out: list[dict[str, Any]] = []
    for v in np.atleast_1d(np.asarray(speeds, dtype=float)):
        try:
            r = simulate(body, motor, transmission, tank, regulator, SpeedProfile.constant(float(v), grade),
                         points=2, **kw)
        except InputError as exc:
            out.append({"speed_m_s": float(v), "error": exc.message})
            continue
        out.append({"speed_m_s": float(v), "range_m": r.summary["range_m"],
                    "travel_time_s": r.summary["travel_time_s"], "efficiency": r.summary["efficiency"],
                    "air_used_kg": r.summary["air_used_kg"], "stop_reason": r.summary["stop_reason"]})
    return out


#: public alias (``airtank.simulate_vehicle``)
simulate_vehicle = simulate
