"""airtank -- compressed-air receiver tanks and the pneumatic systems around them.

The public surface is ``airtank.__all__``; names are imported lazily so that
``import airtank`` stays fast (no SciPy, CoolProp or plotly until they are needed).

>>> import airtank
>>> "discharge" in airtank.__all__
True
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

# name -> module that defines it.  Each area keeps its own block.
_EXPORTS: dict[str, str] = {
    # --- foundation ---
    "AirtankError": "airtank.errors",
    "InputError": "airtank.errors",
    "ModelRangeError": "airtank.errors",
    "ConvergenceError": "airtank.errors",
    # --- flow components (issue 2) ---
    "ISO6358": "airtank.flow.components",
    "Orifice": "airtank.flow.components",
    "Nozzle": "airtank.flow.components",
    "Series": "airtank.flow.network",
    "Parallel": "airtank.flow.network",
    "component": "airtank.flow.spec",
    # --- gas (issue 2) ---
    "get_gas": "airtank.gas",
    # --- engine (issue 2) ---
    "TankNode": "airtank.sim.engine",
    "Reservoir": "airtank.sim.engine",
    "Link": "airtank.sim.engine",
    "Network": "airtank.sim.engine",
    "Vessel": "airtank.sim.tank",
    "discharge": "airtank.sim.api",
    "charge": "airtank.sim.api",
    "charge_discharge": "airtank.sim.api",
    "tank_to_tank": "airtank.sim.api",
    "flow_rate": "airtank.sim.api",
    "TankResult": "airtank.sim.result",
    "discharge_time": "airtank.sim.closed",
    "charge_time": "airtank.sim.closed",
    "discharge_pressure": "airtank.sim.closed",
    "charge_pressure": "airtank.sim.closed",
    "review_charge": "airtank.sim.closed",
    "review_discharge": "airtank.sim.closed",
    # --- calculators (issue 3) ---
    "general_volume": "airtank.calc.sizing",
    "dedicated_volume": "airtank.calc.sizing",
    "metered_volume": "airtank.calc.sizing",
    "bridging_volume": "airtank.calc.sizing",
    "loadunload_volume": "airtank.calc.sizing",
    "loadunload_cycles": "airtank.calc.sizing",
    "cycle_times": "airtank.calc.sizing",
    "cycle_receiver": "airtank.calc.sizing",
    "usable_free_air": "airtank.calc.sizing",
    "isothermal_air_power": "airtank.calc.indicators",
    "specific_power": "airtank.calc.indicators",
    "fad_from_normal": "airtank.calc.indicators",
    "annual_energy": "airtank.calc.indicators",
    "annual_cost": "airtank.calc.indicators",
    "annual_co2": "airtank.calc.indicators",
    "co2_emission_ratio": "airtank.calc.indicators",
    "operating_cost": "airtank.calc.indicators",
    "compression_power_ratio": "airtank.calc.indicators",
    "energy_reduction_rate": "airtank.calc.indicators",
    "pressure_reduction_savings": "airtank.calc.indicators",
    "decay_leak": "airtank.calc.leaks",
    "timing_leak": "airtank.calc.leaks",
    "two_interval_log": "airtank.calc.leaks",
    "two_interval_linear": "airtank.calc.leaks",
    "orifice_leak": "airtank.calc.leaks",
    "nozzle_mass_flow": "airtank.calc.leaks",
    "bag_leak": "airtank.calc.leaks",
    "leak_cost": "airtank.calc.leaks",
    "cylinder_air": "airtank.calc.cylinders",
    "cylinder_energy": "airtank.calc.cylinders",
    "energy_consumption_rate": "airtank.calc.cylinders",
    "retract_reduction": "airtank.calc.cylinders",
    "compression_work": "airtank.thermo.energy",
    "expansion_work": "airtank.thermo.energy",
    "tank_exergy": "airtank.thermo.energy",
    "usable_energy": "airtank.thermo.energy",
    "regulated_energy": "airtank.thermo.energy",
    "charge_work": "airtank.thermo.energy",
    "tank_mass": "airtank.thermo.energy",
    "energy_density": "airtank.thermo.energy",
    # --- measurement (issue 4) ---
    "read_log": "airtank.measure.log",
    "Log": "airtank.measure.log",
    "fit_flow": "airtank.measure.flow",
    "jis_effective_area": "airtank.measure.flow",
    "receiving_flow": "airtank.measure.receiving",
    "fit_polytropic": "airtank.measure.thermo",
    "fit_heat": "airtank.measure.thermo",
    "fit_leak": "airtank.measure.leak",
    "FitResult": "airtank.measure.result",
    # --- vehicle (issue 5) ---
    "AirMotor": "airtank.vehicle.motor",
    "CorrectionTable": "airtank.vehicle.motor",
    "Transmission": "airtank.vehicle.transmission",
    "SpeedProfile": "airtank.vehicle.profile",
    "VehicleBody": "airtank.vehicle.model",
    "HighPressureTank": "airtank.vehicle.model",
    "Regulator": "airtank.vehicle.model",
    "BufferTank": "airtank.vehicle.model",
    "VehicleResult": "airtank.vehicle.model",
    "simulate_vehicle": "airtank.vehicle.model",
    "range_vs_speed": "airtank.vehicle.model",
    "ebike_comparison": "airtank.vehicle.model",
    "VehicleCase": "airtank.vehicle.case",
    "run_vehicle": "airtank.vehicle.case",
    # --- system simulation (issue 6) ---
    "simulate_system": "airtank.system.workflow",
    "volume_study": "airtank.system.workflow",
    "SystemResult": "airtank.system.workflow",
    "SystemCase": "airtank.system.case",
    "Compressor": "airtank.system.compressors",
    "Plant": "airtank.system.engine",
    # --- applications (issue 7) ---
    "brake": "airtank.apps.brake",
    "BrakeResult": "airtank.apps.brake",
    "recovery": "airtank.apps.recovery",
    "RecoveryResult": "airtank.apps.recovery",
    "caes": "airtank.apps.caes",
    "CaesResult": "airtank.apps.caes",
    # --- sweeps (issue 8) ---
    "Sweep": "airtank.sweep.spec",
    "sweep_case": "airtank.sweep",
    "run_sweep": "airtank.sweep.run",
    "batch_discharge": "airtank.sim.batch",
    "batch_charge": "airtank.sim.batch",
    # --- cases / report / web (issue 9) ---
    "Case": "airtank.cases",
    "CaseResult": "airtank.cases",
    "load_case": "airtank.cases",
    "parse_case": "airtank.cases",
    "run_case": "airtank.cases",
    "write_report": "airtank.report",
    "create_app": "airtank.web.app",
    # --- issue 18 (review2): large CAES, humidity, the review's printed forms ---
    "cavern": "airtank.apps.caes",
    "CavernResult": "airtank.apps.caes",
    "condensate": "airtank.calc.humidity",
    "drying_energy": "airtank.calc.humidity",
    "p_sat": "airtank.calc.humidity",
    "mass_change": "airtank.calc.sizing",
    "inlet_temperature_savings": "airtank.calc.indicators",
    "polytropic_index": "airtank.sim.closed",
}

__all__ = [*sorted(_EXPORTS), "__version__"]


def __getattr__(name: str) -> Any:
    try:
        mod = _EXPORTS[name]
    except KeyError:
        raise AttributeError(f"module 'airtank' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(mod), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
