"""Pydantic schema of the engine case files (and of the web app's JSON API).

Every quantity is a string with its unit (``"50 L"``, ``"3 mm"``, ``"20 degC"``); every
pressure says gauge or absolute (``"7 bar(g)"``, ``"8 bar(a)"``, ``"100 psig"``).
Unknown keys are refused, so a typo does not pass silently.

An engine case is one scenario (``kind = "discharge"`` with a ``[discharge]`` table, and
likewise ``charge``, ``charge-discharge``, ``transfer``) or a ``kind = "sequence"`` of
``[[step]]`` tables run one after the other on the same tank, each step starting from the
state (pressure, temperature) where the previous one ended.

>>> c = EngineCaseIn.model_validate({"kind": "discharge", "tank": {"volume": "50 L", "p0": "7 bar(g)"},
...                                  "discharge": {"outlet": "d=3 mm, cd=0.8"}})
>>> c.discharge.outlet, c.model.thermal
('d=3 mm, cd=0.8', None)
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, StringConstraints

__all__ = [
    "ENGINE_KINDS",
    "SCENARIO_FIELDS",
    "EngineCaseIn",
    "ModelIn",
    "ScenarioIn",
    "SiteIn",
    "StepIn",
    "TankIn",
]

#: a quantity written with its unit
Q = Annotated[str, StringConstraints(min_length=1, max_length=200)]
Spec = Annotated[str, StringConstraints(min_length=1, max_length=400)]
Text = Annotated[str, StringConstraints(max_length=2000)]

Scenario = Literal["discharge", "charge", "charge-discharge", "transfer"]
ENGINE_KINDS = ("discharge", "charge", "charge-discharge", "transfer", "sequence")

#: the keys each scenario takes (besides p0/T0 overrides); required ones first in REQUIRED
SCENARIO_FIELDS: dict[str, tuple[str, ...]] = {
    "discharge": ("outlet", "back", "until", "t_max"),
    "charge": ("supply", "inlet", "T_supply", "until", "t_max"),
    "charge-discharge": ("supply", "inlet", "outlet", "back", "T_supply", "until", "duration"),
    "transfer": ("component", "until", "t_max"),
}
REQUIRED: dict[str, tuple[str, ...]] = {
    "discharge": ("outlet",),
    "charge": ("supply", "inlet"),
    "charge-discharge": ("supply", "inlet", "outlet"),
    "transfer": ("component",),
}


class _M(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)


class SiteIn(_M):
    """``[site]``: the surroundings."""

    atmospheric_pressure: Q | None = Field(default=None, description="absolute, e.g. '1.01325 bar(a)' or '14.7 psia'")
    ambient: Q | None = Field(default=None, description="ambient temperature, e.g. '20 degC'")


class ModelIn(_M):
    """``[model]``: thermal model and gas backend."""

    thermal: Literal["isothermal", "adiabatic", "polytropic", "heat-transfer"] | None = None
    n: float | None = Field(default=None, ge=1.0, le=2.0, description="polytropic index (polytropic only)")
    gas: Literal["auto", "ideal", "real"] = "auto"
    fluid: Literal["air", "nitrogen"] = "air"
    h_out: Q | None = Field(default=None, description="outer heat-transfer coefficient, e.g. '5 W/(m^2*K)'")
    points: int = Field(default=400, ge=20, le=5000, description="number of output samples per step")


class TankIn(_M):
    """``[tank]`` (and ``[tank2]`` for a transfer): size and initial state."""

    volume: Q | None = Field(default=None, description="e.g. '50 L'")
    vessel: Spec | None = Field(default=None, description="'D=0.3 m, L=0.7 m, wall=5 mm[, orientation=vertical]'")
    p0: Q | None = Field(default=None, description="initial pressure, e.g. '0 bar(g)'")
    T0: Q | None = Field(default=None, description="initial gas temperature, e.g. '20 degC'")


class ScenarioIn(_M):
    """``[discharge]``, ``[charge]``, ``[charge-discharge]`` or ``[transfer]``."""

    p0: Q | None = None
    T0: Q | None = None
    outlet: Spec | None = Field(default=None, description="outlet component SPEC, e.g. 'd=3 mm, cd=0.8'")
    inlet: Spec | None = Field(default=None, description="inlet component SPEC, e.g. 'C=1.2 dm3/(s*bar), b=0.45'")
    component: Spec | None = Field(default=None, description="transfer component SPEC")
    supply: Q | None = Field(default=None, description="supply pressure, e.g. '8 bar(g)'")
    back: Q | None = Field(default=None, description="back pressure (default: the atmosphere)")
    T_supply: Q | None = None
    until: Q | None = Field(default=None, description="stop pressure")
    t_max: Q | None = Field(default=None, description="longest simulated time, e.g. '10 min'")
    duration: Q | None = Field(default=None, description="charge-discharge: run time")


class StepIn(ScenarioIn):
    """One ``[[step]]`` of a sequence."""

    scenario: Scenario
    name: Annotated[str, StringConstraints(max_length=80)] | None = None


class EngineCaseIn(_M):
    """A whole engine case file."""

    kind: Literal["discharge", "charge", "charge-discharge", "transfer", "sequence"]
    title: Text | None = None
    description: Text | None = None
    site: SiteIn = Field(default_factory=SiteIn)
    model: ModelIn = Field(default_factory=ModelIn)
    tank: TankIn
    tank2: TankIn | None = None
    discharge: ScenarioIn | None = None
    charge: ScenarioIn | None = None
    charge_discharge: ScenarioIn | None = Field(default=None, alias="charge-discharge")
    transfer: ScenarioIn | None = None
    step: Annotated[list[StepIn], Field(max_length=20)] | None = None

    model_config = ConfigDict(extra="forbid", strict=True, populate_by_name=False)
