"""Validation of the engine against measured charge and discharge data.

The datasets ship with the package (``airtank/data/validation/<name>/``: a
``conditions.toml`` with the test conditions and one CSV per measured signal, see the
README there for the citations).  For each dataset and each thermal model this module
runs the public workflow (:func:`airtank.discharge` or :func:`airtank.charge`) with the
dataset's conditions -- the ``nozzle, d=..., cd=...`` component and the ``vessel=``
geometry, no per-case tuning -- and returns the error over the measured points:

* pressure: relative error :math:`e_k = (p_{model}(t_k) - p_k)/p_k`, RMS and max |e|;
* gas temperature: :math:`T_{model}(t_k) - T_k` [K], RMS and max |.|, pooled over every
  gas thermocouple of the dataset (the model gas is well mixed), and per thermocouple;
* wall temperature (heat-transfer model only, the others have no wall): same, against
  every wall thermocouple.

Run ``python -m airtank.sim.validation`` to print the table of docs/validation.md
(``--json`` for the numbers).

>>> sorted(datasets())
['haque1992-n2-blowdown-I1', 'thorncroft2007-air-fill-vacuum']
>>> load("thorncroft2007-air-fill-vacuum").scenario
'charge'
"""

from __future__ import annotations

import math
import sys
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError, ModelRangeError
from .thermal import get as _thermal_get
from .thermal import names as _thermal_names

__all__ = ["MODELS", "POLYTROPIC_N", "Dataset", "datasets", "errors", "load", "main", "simulate",
           "validate"]

#: polytropic index used for the "polytropic" row: a fixed, stated value (not fitted to
#: the data) between the review's measured 1.03-1.13 for slow discharges and κ = 1.4.
POLYTROPIC_N = 1.2

#: thermal models validated, in table order
MODELS = tuple(m for m in _thermal_names("engine") if not _thermal_get(m).review_form)


@dataclass
class Series:
    """One measured signal: times [s] and values (Pa abs or K)."""

    name: str
    kind: str  # "pressure" | "gas" | "wall"
    t: np.ndarray
    y: np.ndarray


@dataclass
class Dataset:
    """A measured run: its conditions (SI, from ``conditions.toml``) and signals."""

    name: str
    path: Path
    conditions: dict[str, Any]
    series: list[Series] = field(default_factory=list)

    @property
    def scenario(self) -> str:
        return "charge" if "supply_pressure_Pa_abs" in self.conditions else "discharge"

    @property
    def t_end(self) -> float:
        return float(max(s.t.max() for s in self.series))

    def of_kind(self, kind: str) -> list[Series]:
        return [s for s in self.series if s.kind == kind]


def _root() -> Path:
    return Path(str(resources.files("airtank") / "data" / "validation"))


def datasets() -> list[str]:
    """Names of the datasets shipped with the package."""
    return sorted(p.name for p in _root().iterdir() if (p / "conditions.toml").is_file())


def _kind(stem: str) -> str:
    if stem.startswith("pressure"):
        return "pressure"
    if stem.startswith("temperature_gas"):
        return "gas"
    if stem.startswith("temperature_wall"):
        return "wall"
    raise InputError(f"validation file {stem!r}: expected pressure*, temperature_gas* or temperature_wall*",
                     param="dataset")


def load(dataset: str | Path) -> Dataset:
    """Load a dataset by name (shipped with the package) or by directory path."""
    p = Path(dataset)
    if not (p / "conditions.toml").is_file():
        p = _root() / str(dataset)
    if not (p / "conditions.toml").is_file():
        raise InputError(f"no validation dataset {str(dataset)!r}: use one of {', '.join(datasets())} "
                         "or a directory with conditions.toml", param="dataset")
    with open(p / "conditions.toml", "rb") as fh:
        cond = tomllib.load(fh)
    ds = Dataset(p.name, p, cond)
    for f in sorted(p.glob("*.csv")):
        with open(f) as fh:
            header = fh.readline().strip().split(",")
        a = np.loadtxt(f, delimiter=",", skiprows=1, ndmin=2)
        unit = header[1]
        y = a[:, 1] * (1e5 if unit.endswith("bar_abs") else 1.0)
        if not (unit.endswith("bar_abs") or unit.endswith("_K")):
            raise InputError(f"{f.name}: unknown unit in column {unit!r} (bar_abs or K)", param="dataset")
        ds.series.append(Series(f.stem, _kind(f.stem), a[:, 0], y))
    return ds


def _common_kwargs(ds: Dataset, thermal: str, n: float | None) -> dict[str, Any]:
    c = ds.conditions
    vessel = (f"D={c['inner_diameter_m']} m, L={c['inner_length_m']} m, wall={c['wall_thickness_m']} m, "
              f"orientation={c['orientation']}, material={c['wall_material']}")
    comp = f"nozzle, d={c['orifice_diameter_m']} m, cd={c['orifice_discharge_coefficient']}"
    fluid = c["gas"]
    p_max = max(c["initial_pressure_Pa_abs"], c.get("supply_pressure_Pa_abs", 0.0))
    # real gas at high pressure (150 bar N2); the 1-bar fill is ideal to < 0.1 % in density
    gas = "real" if p_max > 20e5 else "ideal"
    # a gas sensor where the dataset states one (its time constant or thermocouple bead); none
    # of the shipped datasets does, so their gas temperature is compared as the model's gas
    sensor = {k: c[key] for k, key in (("sensor_tau", "gas_sensor_tau_s"), ("sensor_d", "gas_thermocouple_bead_m"))
              if key in c}
    return {**sensor, "p0": c["initial_pressure_Pa_abs"], "vessel": vessel, "thermal": thermal,
            "n": n, "T0": c["initial_temperature_K"], "ambient": c["ambient_temperature_K"],
            "gas": gas, "fluid": fluid, "h_out": c.get("outer_heat_transfer_W_m2K", 5.0),
            "_component": comp}


def _call(ds: Dataset, kw: dict[str, Any], **extra: Any) -> Any:
    from . import api

    kw = dict(kw)
    comp = kw.pop("_component")
    c = ds.conditions
    if ds.scenario == "charge":
        return api.charge(supply=c["supply_pressure_Pa_abs"], T_supply=c["supply_temperature_K"],
                          inlet=comp, **kw, **extra)
    return api.discharge(back=c["back_pressure_Pa_abs"], outlet=comp, **kw, **extra)


def _run_to(ds: Dataset, kw: dict[str, Any], t_end: float) -> Any:
    """Run the workflow over [0, t_end] (or to equilibrium, if the run gets there first).

    The direct call is ``t_max=t_end`` without a stop pressure; the engine ends it early
    only at equilibrium (the remaining measured points are then compared with the final,
    equilibrium state).  Guard: engine versions before adaa5d6 fired the equilibrium event
    at t ≈ 0; if the run ends early away from equilibrium, stop instead at a pressure
    within 1e-6 of the boundary pressure.
    """
    c = ds.conditions
    p_bound = c["supply_pressure_Pa_abs"] if ds.scenario == "charge" else c["back_pressure_Pa_abs"]
    r = _call(ds, kw, t_max=t_end)
    if r.time_s >= t_end * (1.0 - 1e-9) or abs(r.final["p_Pa"] - p_bound) <= 1e-5 * p_bound:
        return r
    until = p_bound * (1.0 - 1e-6) if ds.scenario == "charge" else p_bound * (1.0 + 1e-6)
    return _call(ds, kw, until=until)


def simulate(dataset: str | Path | Dataset, thermal: str | None = None, n: float | None = None
             ) -> tuple[Any, str]:
    """Run the engine on a dataset's conditions with a thermal model (None: the engine's
    default, :data:`airtank.sim.thermal.DEFAULTS`).

    Returns (TankResult, note).  When the model leaves the gas backend's range before the
    end of the measurements (the adiabatic blowdown of nitrogen from 150 bar reaches the
    saturation line), the run is repeated to the lowest stop pressure it reaches (found
    by bisection in log p) and the note says so; errors then cover only that interval.
    """
    ds = dataset if isinstance(dataset, Dataset) else load(dataset)
    if thermal is None:
        from .thermal import DEFAULTS

        thermal = DEFAULTS["engine"]
    if _thermal_get(thermal).needs_n and n is None:
        n = POLYTROPIC_N
    kw = _common_kwargs(ds, thermal, n)
    try:
        return _run_to(ds, kw, ds.t_end), ""
    except ModelRangeError as exc:
        first = str(exc).split(":")[0]
    c = ds.conditions
    p0 = c["initial_pressure_Pa_abs"]
    pb = c.get("back_pressure_Pa_abs", c.get("supply_pressure_Pa_abs"))
    ok, bad = p0, pb  # bisection in log p between a reachable and an unreachable stop
    best = None
    for _ in range(8):
        mid = math.sqrt(ok * bad)
        try:
            best = _call(ds, kw, until=mid)
            ok = mid
        except ModelRangeError:
            bad = mid
    if best is None:
        raise ModelRangeError(f"{ds.name}, {thermal}: {first} from the start")
    note = (f"{first}: the model leaves the gas range below {ok / 1e5:.3g} bar(a) "
            f"(t = {best.time_s:.3g} s); errors over t <= {best.time_s:.3g} s only")
    return best, note


def _interp(r: Any, attr: str, t: np.ndarray) -> np.ndarray:
    return np.interp(t, r.t, getattr(r, attr)[0])


def errors(ds: Dataset, r: Any, note: str = "") -> dict[str, Any]:
    """Error metrics of a run against the dataset's measured points (see module doc)."""
    t_cov = float(r.t[-1])
    full = not note

    def covered(s: Series) -> np.ndarray:
        return np.ones(s.t.size, bool) if full else s.t <= t_cov

    out: dict[str, Any] = {"dataset": ds.name, "thermal": r.thermal, "gas": r.gas["model"], "note": note,
                           "t_covered_s": t_cov}
    if getattr(r, "wall", None):
        out["wall"] = r.wall["model"]
    ps = ds.of_kind("pressure")[0]
    k = covered(ps)
    e = (_interp(r, "p", ps.t[k]) - ps.y[k]) / ps.y[k]
    out["p_rel_rms"] = float(np.sqrt(np.mean(e**2)))
    out["p_rel_max"] = float(np.max(np.abs(e)))
    out["p_points"] = int(k.sum())
    # relative to the span of the measured pressure: robust to points near zero
    span = float(ps.y.max() - ps.y.min())
    out["p_span_rms"] = float(np.sqrt(np.mean((e * ps.y[k] / span) ** 2)))
    # the gas thermocouples against the sensed temperature when the run has a sensor model
    gas_attr = "T_sensed" if getattr(r, "T_sensed", None) is not None else "T"
    for kind, attr in (("gas", gas_attr), ("wall", "Tw")):
        sers = ds.of_kind(kind)
        if not sers or (kind == "wall" and not _thermal_get(r.thermal).has_wall):
            continue
        allerr = []
        for s in sers:
            k = covered(s)
            # the wall series on the outer surface against the model's outer surface (the
            # 1-D wall; the lumped wall has one temperature for both)
            a = "Tw_outer" if (kind == "wall" and "outer" in s.name and getattr(r, "Tw_outer", None) is not None) \
                else attr
            d = _interp(r, a, s.t[k]) - s.y[k]
            allerr.append(d)
            out[f"{s.name}_rms_K"] = float(np.sqrt(np.mean(d**2)))
            out[f"{s.name}_max_K"] = float(np.max(np.abs(d)))
        d = np.concatenate(allerr)
        out[f"T_{kind}_rms_K"] = float(np.sqrt(np.mean(d**2)))
        out[f"T_{kind}_max_K"] = float(np.max(np.abs(d)))
    return out


def validate(names: list[str] | None = None, models: tuple[str, ...] = MODELS) -> list[dict[str, Any]]:
    """Error metrics of every model against every dataset (one dict per pair)."""
    rows = []
    for name in names or datasets():
        ds = load(name)
        for th in models:
            r, note = simulate(ds, th)
            row = errors(ds, r, note)
            if th == "polytropic":
                row["n"] = POLYTROPIC_N
            rows.append(row)
    return rows


#: sensor time constants of the sensitivity study of :func:`sensor_study` [s]
SENSOR_TAUS = (0.0, 0.5, 1.0, 2.0, 3.0, 5.0, 10.0)


def sensor_study(name: str = "thorncroft2007-air-fill-vacuum", taus: tuple[float, ...] = SENSOR_TAUS
                 ) -> list[dict[str, float]]:
    """Gas-temperature RMS [K] of the heat-transfer run of a dataset read through a
    first-order sensor of each time constant in ``taus`` (the source gives no sensor
    data: this shows how much of the error a lagging thermocouple can explain; the
    validation table itself uses no sensor)."""
    from ..thermo.heat import sensor_response

    ds = load(name)
    r, note = simulate(ds, "heat-transfer")
    out = []
    for tau in taus:
        r.T_sensed = np.array([sensor_response(r.t, r.T[0], tau)])
        e = errors(ds, r, note)
        out.append({"tau_s": tau, "T_gas_rms_K": e["T_gas_rms_K"], "T_gas_max_K": e["T_gas_max_K"]})
    r.T_sensed = None
    return out


def _fmt(v: Any, spec: str) -> str:
    return "—" if v is None else format(v, spec)


def table(rows: list[dict[str, Any]]) -> str:
    """Markdown table of :func:`validate` rows."""
    head = ("| dataset | model | gas | p RMS [%] | p max [%] | p RMS [% span] | T gas RMS [K] | "
            "T gas max [K] | T wall RMS [K] | T wall max [K] |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in rows:
        model = (r["thermal"] + (f" (n = {r['n']:g})" if "n" in r else "")
                 + (" (1-D wall)" if r.get("wall") == "1d" else "") + (" *" if r["note"] else ""))
        lines.append(
            f"| {r['dataset']} | {model} | {r['gas']} | {_fmt(100 * r['p_rel_rms'], '.1f')} | "
            f"{_fmt(100 * r['p_rel_max'], '.1f')} | {_fmt(100 * r['p_span_rms'], '.1f')} | "
            f"{_fmt(r.get('T_gas_rms_K'), '.1f')} | {_fmt(r.get('T_gas_max_K'), '.1f')} | "
            f"{_fmt(r.get('T_wall_rms_K'), '.1f')} | {_fmt(r.get('T_wall_max_K'), '.1f')} |")
    notes = [f"* {r['dataset']}, {r['thermal']}: {r['note']}" for r in rows if r["note"]]
    return "\n".join(lines + (["", *notes] if notes else []))


def main(argv: list[str] | None = None) -> int:
    """``python -m airtank.sim.validation [--json]``: print the validation table."""
    args = sys.argv[1:] if argv is None else argv
    rows = validate()
    if "--json" in args:
        import json

        print(json.dumps(rows, indent=1))
    else:
        print(table(rows))
        print()
        for r in rows:
            per = ", ".join(f"{k[:-6]} {v:.1f} K" for k, v in r.items()
                            if k.endswith("_rms_K") and not k.startswith("T_"))
            print(f"{r['dataset']:32s} {r['thermal']:14s} RMS per thermocouple: {per}")
        print()
        print("Thorncroft fill, heat-transfer, read through a first-order sensor of time constant tau:")
        for x in sensor_study():
            print(f"  tau = {x['tau_s']:4g} s: gas T RMS {x['T_gas_rms_K']:.1f} K, max {x['T_gas_max_K']:.1f} K")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
