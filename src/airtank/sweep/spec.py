"""What a sweep is: an engine case, grid axes (``--vary``) and sampled parameters.

A *case* is a TOML file (see :func:`load_case`) with ``scenario`` and the keyword
parameters of the engine API (:func:`airtank.discharge`, :func:`airtank.charge`, ...) as
strings with units.  A sweep varies some of them:

* ``NAME=START..STOP:N`` — N values linearly spaced in SI (``p0=5..10 bar(g):6``; a unit
  written only on STOP applies to START too); ``NAME=START..STOP:N:log`` — log spaced;
* ``NAME=A,B,C`` — a list (numbers with units, or words for ``thermal``, ``gas``, ``fluid``);
* component keys with a dot: ``outlet.C=1..3 dm3/(s*bar):5``, ``inlet.b=0.3,0.5``,
  ``outlet.d=2..6 mm:5``, ``outlet.cd=0.6..0.9:4``.

Several ``--vary`` make a grid (the first one varies slowest).  Sampling draws
``N`` sets of the ``--dist`` parameters (``monte-carlo:N`` independent draws, ``lhs:N``
a Latin hypercube) from ``normal(MU, SIGMA)``, ``uniform(LO, HI)``,
``loguniform(LO, HI)``, ``triangular(LO, MODE, HI)`` or ``lognormal(MEDIAN, S)`` (S the
standard deviation of ln x), numbers in the unit written after the parenthesis.  Every
grid point gets the same N draws (common random numbers, so designs compare without
sampling noise); case i is grid point i // N, draw i % N.

>>> ax = parse_vary("volume=10..1000 L:3:log")
>>> ax.name, [round(float(v), 6) for v in ax.values]
('volume', [0.01, 0.1, 1.0])
>>> parse_vary("p0=5..7 bar(g):3").values.tolist()
[601325.0, 701325.0, 801325.0]
>>> d = parse_dist("outlet.b=normal(0.45, 0.02)")
>>> d.kind, d.args
('normal', (0.45, 0.02))
"""

from __future__ import annotations

import hashlib
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..constants import P_ATM_DEFAULT
from ..errors import InputError

__all__ = ["Axis", "Dist", "Sweep", "load_case", "parse_dist", "parse_sample", "parse_vary"]

SCENARIOS = {
    "discharge": "discharge",
    "charge": "charge",
    "charge-discharge": "charge_discharge",
    "both": "charge_discharge",
    "transfer": "tank_to_tank",
    "tank-to-tank": "tank_to_tank",
}

_PRESSURE = {"p0", "p0_2", "until", "back", "supply", "p_atm"}
_TEMPERATURE = {"T0", "T0_2", "ambient", "T_supply"}
_UNITS = {"volume": "m^3", "volume_2": "m^3", "t_max": "s", "duration": "s"}
_PLAIN = {"n", "h_out", "rtol"}
_WORDS = {"thermal", "gas", "fluid"}
_PORTS = {"outlet", "inlet", "component"}
_PORT_KEYS = {"C": "m^3/(s*Pa)", "d": "m", "S": "m^2", "b": None, "cd": None, "m": None, "cv": None,
              "kv": None}
# SI unit suffix of the table column for a parameter
_SUFFIX = {"m^3": "m3", "s": "s", "m^3/(s*Pa)": "m3_s_Pa", "m": "m", "m^2": "m2"}

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


def column_name(name: str) -> str:
    """Column of the result table for a swept parameter (SI unit in the name).

    >>> column_name("p0"), column_name("outlet.C"), column_name("T0"), column_name("n")
    ('p0_Pa', 'outlet_C_m3_s_Pa', 'T0_K', 'n')
    """
    base = name.replace(".", "_")
    if name in _PRESSURE:
        return base + "_Pa"
    if name in _TEMPERATURE:
        return base + "_K"
    if name in _UNITS:
        return base + "_" + _SUFFIX[_UNITS[name]]
    if "." in name:
        unit = _PORT_KEYS.get(name.split(".", 1)[1])
        return base + ("_" + _SUFFIX[unit] if unit else "")
    return base


def _kind(name: str) -> str:
    if name == "p_atm":
        raise InputError("p_atm cannot be varied (gauge pressures of the case are converted with it): "
                         "give it in the case", param="vary")
    if name in _PRESSURE:
        return "pressure"
    if name in _TEMPERATURE:
        return "temperature"
    if name in _UNITS or name in _PLAIN:
        return "number"
    if name in _WORDS:
        return "word"
    if "." in name:
        port, key = name.split(".", 1)
        if port in _PORTS and key in _PORT_KEYS:
            return "number"
        raise InputError(f"cannot vary {name!r}: component keys are {', '.join(_PORT_KEYS)} of "
                         f"{', '.join(sorted(_PORTS))} (e.g. outlet.C)", param="vary")
    known = sorted((_PRESSURE - {"p_atm"}) | _TEMPERATURE | set(_UNITS) | _PLAIN | _WORDS)
    raise InputError(f"cannot vary {name!r}: use one of {', '.join(known)} or a component key such as "
                     "outlet.C, outlet.b, inlet.d", param="vary")


def to_si(name: str, text: Any, *, p_atm: float = P_ATM_DEFAULT, param: str = "vary") -> float:
    """One value of parameter ``name`` in SI (Pa abs, K, m³, m³/(s·Pa), m, s)."""
    from ..units import pressure, quantity, temperature

    if name == "p_atm":  # absolute by definition: the shared rule (airtank.params)
        from .. import params

        return float(params.parse("p_atm", text.strip() if isinstance(text, str) else text, param=param))
    if isinstance(text, int | float) and not isinstance(text, bool):
        return float(text)
    s = str(text).strip()
    kind = _kind(name)
    if kind == "pressure":
        return pressure(s, param, p_atm=p_atm, what=name)
    if kind == "temperature":
        return temperature(s, param, what=name)
    unit = _UNITS.get(name) or (_PORT_KEYS.get(name.split(".", 1)[1]) if "." in name else None)
    if unit:
        return quantity(s, unit, param, what=name)
    try:
        return float(s)
    except ValueError:
        raise InputError(f"{name}: {s!r} is not a number", param=param) from None


@dataclass
class Axis:
    """One grid axis: a parameter name and its values (SI floats, or words)."""

    name: str
    values: Any  # np.ndarray of float, or list[str] for words
    spec: str = ""

    @property
    def numeric(self) -> bool:
        return isinstance(self.values, np.ndarray)

    def __len__(self) -> int:
        return len(self.values)


#: most points of one grid axis (its values are one float array in memory: 80 MB)
MAX_AXIS_POINTS = 10_000_000


def _split_range(body: str, name: str) -> tuple[str, str, int, bool]:
    lo, rest = body.split("..", 1)
    parts = rest.split(":")
    if len(parts) < 2 or len(parts) > 3:
        raise InputError(f"--vary {name}={body}: write START..STOP:N[:log] (e.g. volume=10..100 L:10)",
                         param="vary")
    hi, nstr = parts[0], parts[1]
    spacing = parts[2].strip().lower() if len(parts) == 3 else "lin"
    if spacing not in ("lin", "linear", "log"):
        raise InputError(f"--vary {name}: spacing {spacing!r} is not 'lin' or 'log'", param="vary")
    try:
        n = int(nstr)
    except ValueError:
        raise InputError(f"--vary {name}: N = {nstr!r} is not a whole number", param="vary") from None
    if n < 1:
        raise InputError(f"--vary {name}: N = {n} must be at least 1", param="vary")
    if n > MAX_AXIS_POINTS:
        raise InputError(f"--vary {name}: N = {n:,} is more than {MAX_AXIS_POINTS:,} points on one axis (the "
                         "axis values are held in memory): use fewer points, or sample the range "
                         "(--dist, --sample monte-carlo:N)", param="vary")
    lo, hi = lo.strip(), hi.strip()
    if re.fullmatch(_NUMBER, lo) and not re.fullmatch(_NUMBER, hi):
        m = re.match(rf"\s*({_NUMBER})\s*([^\d.\s].*)$", hi)
        if m and m.group(2):
            lo = f"{lo} {m.group(2)}"
    return lo, hi, n, spacing == "log"


def parse_vary(text: str, *, p_atm: float = P_ATM_DEFAULT) -> Axis:
    """Parse one ``--vary`` (see the module docstring) into an :class:`Axis`."""
    if "=" not in text:
        raise InputError(f"--vary {text!r}: write NAME=START..STOP:N or NAME=A,B,C", param="vary")
    name, body = (s.strip() for s in text.split("=", 1))
    kind = _kind(name)
    if ".." in body:
        if kind == "word":
            raise InputError(f"--vary {name}: a word parameter takes a list (e.g. {name}=a,b)", param="vary")
        lo_t, hi_t, n, log = _split_range(body, name)
        lo, hi = to_si(name, lo_t, p_atm=p_atm), to_si(name, hi_t, p_atm=p_atm)
        if log:
            if not (lo > 0 and hi > 0):
                raise InputError(f"--vary {name}: log spacing needs positive bounds (got {lo:g}, {hi:g} SI)",
                                 param="vary")
            vals = np.geomspace(lo, hi, n)
        else:
            vals = np.linspace(lo, hi, n)
        return Axis(name, vals, text)
    items = [s.strip() for s in body.split(",") if s.strip()]
    if not items:
        raise InputError(f"--vary {name}: no values", param="vary")
    if kind == "word":
        return Axis(name, [s.lower() for s in items], text)
    # a unit written only on the last item applies to bare numbers before it
    m = re.match(rf"\s*({_NUMBER})\s*([^\d.\s].*)$", items[-1])
    # (a bare number in exponent form, 1e-10, has no unit: the regex would read "e-10" as one)
    unit = m.group(2) if m and not re.fullmatch(_NUMBER, items[-1]) else ""
    xs = [to_si(name, f"{s} {unit}" if unit and re.fullmatch(_NUMBER, s) else s, p_atm=p_atm) for s in items]
    return Axis(name, np.array(xs, dtype=float), text)


_DISTS = {"normal": 2, "uniform": 2, "loguniform": 2, "triangular": 3, "lognormal": 2}


@dataclass
class Dist:
    """A sampled parameter: distribution ``kind`` with ``args`` in SI."""

    name: str
    kind: str
    args: tuple[float, ...]
    spec: str = ""

    def ppf(self, u: np.ndarray) -> np.ndarray:
        """Inverse CDF: uniform numbers u ∈ (0, 1) → values [SI]."""
        a = self.args
        if self.kind == "uniform":
            return a[0] + (a[1] - a[0]) * u
        if self.kind == "loguniform":
            return np.exp(math.log(a[0]) + (math.log(a[1]) - math.log(a[0])) * u)
        if self.kind == "triangular":
            lo, mode, hi = a
            fc = (mode - lo) / (hi - lo)
            left = lo + np.sqrt(u * (hi - lo) * (mode - lo))
            right = hi - np.sqrt((1 - u) * (hi - lo) * (hi - mode))
            return np.where(u < fc, left, right)
        from scipy.special import ndtri

        if self.kind == "normal":
            return a[0] + a[1] * ndtri(u)
        return a[0] * np.exp(a[1] * ndtri(u))  # lognormal(median, s)


def parse_dist(text: str, *, p_atm: float = P_ATM_DEFAULT) -> Dist:
    """Parse ``NAME=KIND(A, B[, C]) [UNIT]`` into a :class:`Dist` (arguments in SI)."""
    m = re.fullmatch(r"\s*([\w.]+)\s*=\s*(\w+)\s*\(([^)]*)\)\s*(.*)", text)
    if not m:
        raise InputError(f"--dist {text!r}: write NAME=KIND(A, B) [UNIT], e.g. outlet.b=normal(0.45, 0.02) "
                         f"or volume=uniform(40, 60) L", param="dist")
    name, kind, args_t, unit = m.group(1), m.group(2).lower(), m.group(3), m.group(4).strip()
    if _kind(name) == "word":
        raise InputError(f"--dist {name}: only numeric parameters can be sampled", param="dist")
    if kind not in _DISTS:
        raise InputError(f"--dist {name}: unknown distribution {kind!r}: use {', '.join(_DISTS)}", param="dist")
    try:
        raw = [float(x) for x in args_t.split(",")]
    except ValueError:
        raise InputError(f"--dist {text!r}: the arguments must be numbers", param="dist") from None
    if len(raw) != _DISTS[kind]:
        raise InputError(f"--dist {name}: {kind} takes {_DISTS[kind]} arguments, got {len(raw)}", param="dist")

    def si(x: float) -> float:
        return to_si(name, f"{x!r} {unit}" if unit else x, p_atm=p_atm, param="dist")

    if kind == "normal":
        mu = si(raw[0])
        # a spread converts like a difference (bar(g), degC have offsets)
        sig = si(raw[0] + raw[1]) - mu if _kind(name) in ("pressure", "temperature") else si(raw[1])
        if not sig > 0:
            raise InputError(f"--dist {name}: sigma must be positive", param="dist")
        args: tuple[float, ...] = (mu, sig)
    elif kind == "lognormal":
        med = si(raw[0])
        if not (med > 0 and raw[1] > 0):
            raise InputError(f"--dist {name}: lognormal needs a positive median and s", param="dist")
        args = (med, raw[1])
    else:
        args = tuple(si(x) for x in raw)
        if kind == "triangular" and not (args[0] <= args[1] <= args[2] and args[0] < args[2]):
            raise InputError(f"--dist {name}: triangular needs LO <= MODE <= HI, LO < HI", param="dist")
        if kind in ("uniform", "loguniform") and not args[0] < args[1]:
            raise InputError(f"--dist {name}: {kind} needs LO < HI", param="dist")
        if kind == "loguniform" and not args[0] > 0:
            raise InputError(f"--dist {name}: loguniform needs positive bounds", param="dist")
    return Dist(name, kind, args, text)


def parse_sample(text: str | None) -> tuple[str, int]:
    """``monte-carlo:N`` or ``lhs:N`` → (method, N); None → ("none", 1).

    >>> parse_sample("monte-carlo:1000"), parse_sample("lhs:64")
    (('monte-carlo', 1000), ('lhs', 64))
    """
    if text is None:
        return "none", 1
    m = re.fullmatch(r"\s*(monte-carlo|mc|lhs)\s*:\s*(\d+)\s*", str(text).lower())
    if not m:
        raise InputError(f"--sample {text!r}: write monte-carlo:N or lhs:N", param="sample")
    n = int(m.group(2))
    if n < 1:
        raise InputError("--sample: N must be at least 1", param="sample")
    method = "monte-carlo" if m.group(1) in ("mc", "monte-carlo") else "lhs"
    if method == "lhs" and n > 2_000_000:
        raise InputError(f"--sample lhs:{n}: a Latin hypercube is built whole; use at most 2000000 "
                         "or monte-carlo", param="sample")
    return method, n


def load_case(path: str | Path) -> dict[str, Any]:
    """Read an engine case from TOML: ``scenario`` plus API keyword parameters.

    An optional ``[sweep]`` table may hold ``vary = [...]``, ``sample = "monte-carlo:N"``,
    ``dist = [...]`` and ``seed``.  (A small loader, to be replaced by ``airtank.cases``.)
    """
    import tomllib

    p = Path(path)
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(f"case file {str(p)!r} does not exist", param="case") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"case file {str(p)!r} is not valid TOML: {exc}", param="case") from None
    return normalise_case(data, str(p))


#: the keys of a case's [sweep] table (as the CLI options --vary, --dist, --sample, --seed)
SWEEP_KEYS = ("vary", "dist", "sample", "seed")


def _nearest(key: str, valid: Any) -> str:
    """``" (did you mean 'vary'?)"`` for the closest valid key (difflib), else ''."""
    import difflib

    near = difflib.get_close_matches(str(key), [str(v) for v in valid], n=1)
    return f" (did you mean {near[0]!r}?)" if near else ""


def normalise_case(data: dict[str, Any], where: str = "case") -> dict[str, Any]:
    """Check the scenario and the keys against the API signature; return a plain dict.

    An unknown key (of the case or of its ``[sweep]`` table) is refused with the nearest
    valid key; the error's ``param`` is the key's path (``"sweep.varyy"``), by which the
    case layer and the CLI find its line.
    """
    import inspect

    def at(*key: str) -> str:
        # the case layer (where == "case") adds file and line; the CLI adds the line
        return ".".join(key) if where == "case" else where

    from ..sim import api

    case = dict(data)
    sweep = case.pop("sweep", {}) or {}
    scen = str(case.pop("scenario", "")).strip().lower()
    if scen not in SCENARIOS:
        raise InputError(f"{where}: scenario {scen or '(missing)'!r} is not one of {', '.join(SCENARIOS)}",
                         param="case")
    fn = getattr(api, SCENARIOS[scen])
    allowed = [k for k in inspect.signature(fn).parameters if k not in ("points",)]
    for k in case:
        if k not in allowed:
            raise InputError(f"{at(k)}: unknown key {k!r} for scenario {scen}{_nearest(k, allowed)}: use "
                             f"{', '.join(allowed)}", param=k)
    if not isinstance(sweep, dict):
        raise InputError(f"{where}: [sweep] must be a table", param="case")
    for k in sweep:
        if k not in SWEEP_KEYS:
            raise InputError(f"{at('sweep', k)}: unknown key {k!r} in [sweep]{_nearest(k, SWEEP_KEYS)}: use "
                             f"{', '.join(SWEEP_KEYS)}", param=f"sweep.{k}")
    return {"scenario": SCENARIOS[scen], "params": case, "sweep": sweep}


_BLOCK_DRAWS = 65536  # Monte-Carlo draws come in blocks seeded by (seed, block): chunk-independent


@dataclass
class Sweep:
    """A case, its grid axes and its sampled parameters; case i ↔ (grid point, draw)."""

    scenario: str
    params: dict[str, Any]
    axes: list[Axis] = field(default_factory=list)
    dists: list[Dist] = field(default_factory=list)
    method: str = "none"
    samples: int = 1
    seed: int = 0
    _lhs: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        names = [a.name for a in self.axes] + [d.name for d in self.dists]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise InputError(f"parameter {sorted(dup)[0]!r} is varied or sampled twice", param="vary")
        if self.dists and self.method == "none":
            raise InputError("--dist needs --sample monte-carlo:N (or lhs:N)", param="sample")
        if self.method != "none" and not self.dists:
            raise InputError("--sample needs at least one --dist NAME=KIND(...)", param="dist")
        for nm in names:
            if "." in nm:
                port = nm.split(".", 1)[0]
                spec = self.params.get(port)
                if not isinstance(spec, str):
                    raise InputError(f"cannot vary {nm!r}: the case has no {port} SPEC string", param="vary")
                if ";" in spec or "|" in spec:
                    raise InputError(f"cannot vary {nm!r}: {port} is a series/parallel network", param="vary")
        if self.method == "lhs" and self._lhs is None:
            from scipy.stats import qmc

            self._lhs = qmc.LatinHypercube(d=len(self.dists), seed=self.seed).random(self.samples)

    @property
    def dims(self) -> tuple[int, ...]:
        """Sizes of the index space: the grid axes, then the draws."""
        return (*(len(a) for a in self.axes), self.samples)

    @property
    def n_cases(self) -> int:
        return math.prod(int(d) for d in self.dims)  # exact (an int64 product overflows past 9.2e18)

    @property
    def p_atm(self) -> float:
        from .. import params

        return float(params.parse("p_atm", self.params.get("p_atm")))

    def uniforms(self, s0: int, s1: int) -> np.ndarray:
        """Uniform numbers (draws s0..s1-1, one column per dist), reproducible per draw."""
        k = len(self.dists)
        if self.method == "lhs":
            assert self._lhs is not None
            return self._lhs[s0:s1]
        out = np.empty((s1 - s0, k))
        b0, b1 = s0 // _BLOCK_DRAWS, (s1 - 1) // _BLOCK_DRAWS
        for blk in range(b0, b1 + 1):
            u = np.random.default_rng([self.seed, blk]).random((_BLOCK_DRAWS, k))
            lo, hi = max(s0, blk * _BLOCK_DRAWS), min(s1, (blk + 1) * _BLOCK_DRAWS)
            out[lo - s0:hi - s0] = u[lo - blk * _BLOCK_DRAWS:hi - blk * _BLOCK_DRAWS]
        return out

    def draws(self, s0: int, s1: int) -> dict[str, np.ndarray]:
        """Sampled values [SI] of draws s0..s1-1."""
        if not self.dists:
            return {}
        u = self.uniforms(s0, s1)
        return {d.name: d.ppf(u[:, j]) for j, d in enumerate(self.dists)}

    def fingerprint(self) -> str:
        """Hash of everything that determines the table (for safe resumption)."""
        blob = json.dumps({
            "scenario": self.scenario, "params": {k: str(v) for k, v in sorted(self.params.items())},
            "axes": [[a.name, a.values.tolist() if a.numeric else list(a.values)] for a in self.axes],
            "dists": [[d.name, d.kind, list(d.args)] for d in self.dists],
            "method": self.method, "samples": self.samples, "seed": self.seed,
        }, sort_keys=True)
        return hashlib.sha256(blob.encode()).hexdigest()[:16]

    def describe(self) -> dict[str, Any]:
        return {
            "scenario": self.scenario,
            "axes": [{"name": a.name, "n": len(a), "column": column_name(a.name)} for a in self.axes],
            "dists": [{"name": d.name, "kind": d.kind, "args_SI": list(d.args)} for d in self.dists],
            "sample": {"method": self.method, "n": self.samples, "seed": self.seed},
            "n_cases": self.n_cases,
        }


def build_sweep(case: dict[str, Any], vary: list[str] | None = None, sample: str | None = None,
                dists: list[str] | None = None, seed: int | None = None) -> Sweep:
    """A :class:`Sweep` from a normalised case (:func:`load_case`) and CLI options; CLI
    options are added to the case's ``[sweep]`` table (``--sample``/``--seed`` replace it)."""
    sw = case.get("sweep", {})
    params = dict(case["params"])
    tmp = Sweep(case["scenario"], params)
    pa = tmp.p_atm
    vary_all = [*list(sw.get("vary", []) or []), *(vary or [])]
    dist_all = [*list(sw.get("dist", []) or []), *(dists or [])]
    axes = [parse_vary(v, p_atm=pa) for v in vary_all]
    dd = [parse_dist(d, p_atm=pa) for d in dist_all]
    method, n = parse_sample(sample if sample is not None else sw.get("sample"))
    sd = seed if seed is not None else int(sw.get("seed", 0))
    return Sweep(case["scenario"], params, axes, dd, method, n, sd)
