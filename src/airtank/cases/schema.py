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

from typing import Annotated, Any, ClassVar, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    StringConstraints,
    ValidationInfo,
    field_validator,
)
from pydantic_core import PydanticCustomError, PydanticKnownError

from .. import params
from ..errors import InputError
from ..sim import thermal as _thermal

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

#: most output samples per step of a case (a bound on the work of a case run and of the
#: web app, narrower than the API's [2, 100000])
MAX_CASE_POINTS = 5000


def _d(name: str) -> str:
    """The description of a case key: the help text of the shared parameter."""
    return params.get(name).help


def _bounds(name: str) -> dict[str, Any]:
    """The range of a shared parameter as JSON-schema bounds (for the web app's OpenAPI)."""
    r = params.get(name).range
    out: dict[str, Any] = {}
    if r is not None and r.lo is not None:
        out["exclusiveMinimum" if r.lo_open else "minimum"] = r.lo
    if r is not None and r.hi is not None:
        out["exclusiveMaximum" if r.hi_open else "maximum"] = r.hi
    return out


def _refuse(exc: InputError) -> PydanticCustomError:
    # the table's message, as is (cases.engine reports it with the key and the line)
    return PydanticCustomError("airtank_input", "{message}", {"message": exc.message})


class _M(BaseModel):
    """A table of a case file.  The keys named in ``_PARAMS`` are shared parameters checked
    here by :func:`airtank.params.parse` (the same rule and message as the API and the CLI):
    the words and numbers of ``[model]`` and the site's atmospheric pressure, which the case
    reads first because it converts every gauge pressure.  The other quantities (``T0``,
    ``t_max``, ``h_out``...) are parsed by :mod:`airtank.cases.engine` field by field, so
    that the web form lists every bad field at once."""

    model_config = ConfigDict(extra="forbid", strict=True)
    #: field → shared parameter (airtank.params.TABLE)
    _PARAMS: ClassVar[dict[str, str]] = {}
    #: shared parameters whose value is replaced by the canonical one (words, numbers);
    #: quantities keep the text as written (parsed again with the site's p_atm)
    _CANONICAL: ClassVar[frozenset[str]] = frozenset({"gas", "fluid", "n", "points", "wall"})

    @field_validator("*")
    @classmethod
    def _by_table(cls, v: Any, info: ValidationInfo) -> Any:
        name = cls._PARAMS.get(info.field_name or "")
        if name is None or v is None:
            return v
        try:
            out = params.parse(name, v)
        except InputError as exc:
            raise _refuse(exc) from None
        return out if name in cls._CANONICAL else v


class SiteIn(_M):
    """``[site]``: the surroundings.

    The help text and range of each key come from the parameter table :mod:`airtank.params`
    (one definition; DESIGN.md, case files).

    Examples
    --------
    >>> SiteIn(atmospheric_pressure="1.01325 bar(a)").atmospheric_pressure
    '1.01325 bar(a)'
    """

    _PARAMS = {"atmospheric_pressure": "p_atm"}
    atmospheric_pressure: Q | None = Field(default=None, description=_d("p_atm"))
    ambient: Q | None = Field(default=None, description=_d("ambient"))


class ModelIn(_M):
    """``[model]``: thermal model and gas backend.

    The help text and range of each key come from the parameter table :mod:`airtank.params`
    (one definition; DESIGN.md, case files).

    Examples
    --------
    >>> m = ModelIn(thermal="isothermal")
    >>> m.thermal, m.gas, m.points
    ('isothermal', 'auto', 400)
    """

    _PARAMS = {"n": "n", "gas": "gas", "fluid": "fluid", "h_out": "h_out", "points": "points", "wall": "wall"}
    thermal: str | None = Field(default=None, description="Thermal model: " + _thermal.describe("engine"),
                                json_schema_extra={"enum": list(_thermal.names("engine"))})
    n: float | None = Field(default=None, description=_d("n"), json_schema_extra=_bounds("n"))
    gas: str = Field(default=params.get("gas").default, description=_d("gas"),
                     json_schema_extra={"enum": list(params.GASES)})
    fluid: str = Field(default=params.get("fluid").default, description=_d("fluid"),
                       json_schema_extra={"enum": ["air", "nitrogen"]})
    h_out: Q | None = Field(default=None, description=_d("h_out"))
    wall: str | None = Field(default=None, description=_d("wall"), json_schema_extra={"enum": ["auto", "lumped", "1d"]})
    sensor_tau: Q | None = Field(default=None, description=_d("sensor_tau"))
    sensor_d: Q | None = Field(default=None, description=_d("sensor_d"))
    points: int = Field(default=400, le=MAX_CASE_POINTS,
                        description=f"{_d('points')[:-1]}; 400 in a case, at most {MAX_CASE_POINTS}.")

    @field_validator("thermal")
    @classmethod
    def _thermal_name(cls, v: str | None) -> str | None:
        if v is None:
            return None
        try:
            return _thermal.resolve(v, context="engine")
        except InputError:
            names = [repr(n) for n in _thermal.names("engine")]
            raise PydanticKnownError("literal_error",
                                     {"expected": ", ".join(names[:-1]) + " or " + names[-1]}) from None


class TankIn(_M):
    """``[tank]`` (and ``[tank2]`` for a transfer): size and initial state.

    The help text and range of each key come from the parameter table :mod:`airtank.params`
    (one definition; DESIGN.md, case files).

    Examples
    --------
    >>> TankIn(volume="50 L", p0="8 bar(g)").p0
    '8 bar(g)'
    """

    volume: Q | None = Field(default=None, description="e.g. '50 L'")
    vessel: Spec | None = Field(default=None, description="'D=0.3 m, L=0.7 m, wall=5 mm[, orientation=vertical]'")
    p0: Q | None = Field(default=None, description=_d("p0"))
    T0: Q | None = Field(default=None, description=_d("T0"))
    T_wall0: Q | None = Field(default=None, description=_d("T_wall0"))


class ScenarioIn(_M):
    """``[discharge]``, ``[charge]``, ``[charge-discharge]`` or ``[transfer]``.

    The help text and range of each key come from the parameter table :mod:`airtank.params`
    (one definition; DESIGN.md, case files).

    Examples
    --------
    >>> ScenarioIn(outlet="d=3 mm, cd=0.8", until="1 bar(g)").until
    '1 bar(g)'
    """

    p0: Q | None = Field(default=None, description=_d("p0"))
    T0: Q | None = Field(default=None, description=_d("T0"))
    outlet: Spec | None = Field(default=None, description="outlet component SPEC, e.g. 'd=3 mm, cd=0.8'")
    inlet: Spec | None = Field(default=None, description="inlet component SPEC, e.g. 'C=1.2 dm3/(s*bar), b=0.45'")
    component: Spec | None = Field(default=None, description="transfer component SPEC")
    supply: Q | None = Field(default=None, description=_d("supply"))
    back: Q | None = Field(default=None, description=_d("back"))
    T_supply: Q | None = Field(default=None, description=_d("T_supply"))
    until: Q | None = Field(default=None, description=_d("until"))
    t_max: Q | None = Field(default=None, description=_d("t_max"))
    duration: Q | None = Field(default=None, description="charge-discharge: run time")


class StepIn(ScenarioIn):
    """One ``[[step]]`` of a sequence.

    The help text and range of each key come from the parameter table :mod:`airtank.params`
    (one definition; DESIGN.md, case files).

    Examples
    --------
    >>> StepIn(scenario="discharge", outlet="d=3 mm, cd=0.8", duration="10 s").scenario
    'discharge'
    """

    scenario: Scenario
    name: Annotated[str, StringConstraints(max_length=80)] | None = None


class EngineCaseIn(_M):
    """A whole engine case file.

    The help text and range of each key come from the parameter table :mod:`airtank.params`
    (one definition; DESIGN.md, case files).

    Examples
    --------
    >>> c = EngineCaseIn(kind="discharge", tank={"volume": "50 L", "p0": "7 bar(g)"},
    ...                  discharge={"outlet": "d=3 mm, cd=0.8"})
    >>> c.kind, c.tank.volume
    ('discharge', '50 L')
    """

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
