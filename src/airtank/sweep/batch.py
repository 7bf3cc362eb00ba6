"""Evaluate a block of sweep cases: closed forms as one NumPy batch, ideal-gas runs
without one through the batched engine, the rest through the engine one case at a time.

A block of cases is *closed-form* when the engine itself would solve an ideal-gas
isothermal, adiabatic or polytropic charge or discharge through one ISO 6358 (m = ½, no
cracking pressure) component to a target pressure: :mod:`airtank.sim.closed` then gives
the same time as :func:`airtank.discharge` / :func:`airtank.charge` (agreement 1e-9,
the engine's tolerance), for the whole block in one call.  The closed form is split into
a dimensionless shape (pressures, b, n) and a time scale (V, C, T):
the shape is evaluated once per distinct grid combination of the parameters it depends
on and gathered, so grid sweeps cost a few array operations per case.

Ideal-gas single-tank charges and discharges without a closed form (heat transfer,
nozzles, m ≠ ½, a vessel geometry, ...) run in the batched engine
(:mod:`airtank.sim.batch`): one vectorised integration per sub-block of ≥ 8 cases, with
the engine's equations and its results to 1e-6 (measured ~1e-8).  Cases that ``gas="auto"``
would give the real gas, that the batch refuses or that fail in it go to the engine one
at a time, which then gives its own result or message.

Every case gives a row: the swept parameters (SI, unit in the column name), the outputs
``time_s, p_end_Pa, T_end_K, m_end_kg, T_min_K, T_max_K``, ``closed_form``, ``batched`` and
``error`` (the one-line message when the case is invalid, e.g. ``until`` above ``p0`` in
one corner of the grid; its outputs are then null — never NaN).
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Callable
from typing import Any

import numpy as np

from ..constants import T_AMB_DEFAULT
from ..errors import AirtankError, InputError
from .spec import Sweep, column_name, to_si

__all__ = ["OUTPUTS", "boxes", "case_kwargs", "evaluate_block", "is_batchable", "is_closed_form", "run_case",
           "word_values"]

OUTPUTS = ("time_s", "p_end_Pa", "T_end_K", "m_end_kg", "T_min_K", "T_max_K")
def _thermal_name(t: str | None) -> str:
    from ..sim import thermal

    return thermal.resolve(t, context="engine")


def _port(scenario: str) -> str | None:
    return {"discharge": "outlet", "charge": "inlet"}.get(scenario)


def is_closed_form(sw: Sweep, thermal: str | None, gas: str | None) -> bool:
    """Whether cases with this thermal model and gas choice have a closed form."""
    port = _port(sw.scenario)
    from ..sim import thermal as _th

    if port is None or not _th.get(_thermal_name(thermal)).closed_form:
        return False
    if gas not in (None, "auto", "ideal"):
        return False
    if sw.params.get("until") is None and "until" not in {a.name for a in sw.axes} | {d.name for d in sw.dists}:
        return False
    if sw.params.get("vessel") is not None or sw.params.get("t_max") is not None:
        return False
    try:
        comp = _base_component(sw, port)
    except AirtankError:
        return False
    from ..flow.components import ISO6358

    varied = {a.name for a in sw.axes} | {d.name for d in sw.dists}
    if f"{port}.m" in varied:
        return False
    return isinstance(comp, ISO6358) and comp.m == 0.5 and comp.dp_crack == 0.0


def is_batchable(sw: Sweep, thermal: str | None, gas: str | None) -> bool:
    """Whether cases with this thermal model and gas choice can run in the batched engine
    (:mod:`airtank.sim.batch`): an ideal-gas (or ``auto``) single-tank charge or discharge
    to a target pressure through one ISO 6358 component (no cracking pressure), orifice or
    nozzle, any thermal model."""
    port = _port(sw.scenario)
    if port is None or gas not in (None, "auto", "ideal"):
        return False
    from ..sim import thermal as _th

    if _thermal_name(thermal) not in _th.names("engine"):
        return False
    varied = {a.name for a in sw.axes} | {d.name for d in sw.dists}
    if sw.params.get("until") is None and "until" not in varied:
        return False
    if "rtol" in varied:
        return False
    try:
        comp = _base_component(sw, port)
    except AirtankError:
        return False
    from ..flow.components import ISO6358, Nozzle

    if isinstance(comp, Nozzle):
        return not ({f"{port}.{k}" for k in ("C", "b", "m", "S", "cv", "kv")} & varied)
    return isinstance(comp, ISO6358) and comp.dp_crack == 0.0 and comp.reverse


def _base_component(sw: Sweep, port: str) -> Any:
    from ..flow.spec import component

    spec = sw.params.get(port)
    if spec is None:
        raise InputError(f"the {sw.scenario} needs an {port} component: e.g. {port} = 'C=1.2 dm3/(s*bar), b=0.45'",
                         param=port)
    return component(spec, port)


def _spec_pairs(spec: str) -> list[tuple[str, str]]:
    out = []
    for part in spec.split(","):
        part = part.strip()
        if part:
            k, _, v = part.partition("=")
            out.append((k.strip(), v.strip()))
    return out


def _spec_with(spec: str, key: str, value: float) -> str:
    """The SPEC with ``key`` set to an SI value (inserted if absent)."""
    unit = {"C": " m^3/(s*Pa)", "d": " m", "S": " m^2"}.get(key, "")
    pairs = _spec_pairs(spec)
    text = f"{value!r}{unit}"
    for i, (k, _) in enumerate(pairs):
        if k.lower() == key.lower():
            pairs[i] = (k, text)
            break
    else:
        pairs.append((key, text))
    return ", ".join(f"{k}={v}" if v else k for k, v in pairs)


def _const(sw: Sweep, name: str, p_atm: float) -> float | None:
    v = sw.params.get(name)
    return None if v is None else to_si(name, v, p_atm=p_atm, param=name)



# ------------------------------------------------------------------------ index boxes
def boxes(a: int, b: int, dims: tuple[int, ...]) -> list[tuple[tuple[int, ...], int, int, int]]:
    """Split the flat (C-order) case range [a, b) of an index space ``dims`` into boxes
    ``(prefix, j, lo, hi)``: axes < j fixed at ``prefix``, axis j in [lo, hi), later axes
    whole.  The boxes follow each other in case order.

    >>> boxes(3, 11, (3, 4))
    [((0,), 1, 3, 4), ((), 0, 1, 2), ((2,), 1, 0, 3)]
    """
    K = len(dims)
    strides = [int(np.prod(dims[k + 1:], dtype=np.int64)) for k in range(K)]
    out: list[tuple[tuple[int, ...], int, int, int]] = []

    def rec(a: int, b: int, j: int, prefix: tuple[int, ...]) -> None:
        if a >= b:
            return
        if j == K - 1:
            out.append((prefix, j, a, b))
            return
        st = strides[j]
        ia, ra = divmod(a, st)
        ib, rb = divmod(b, st)
        if ia == ib:
            rec(ra, rb, j + 1, (*prefix, ia))
            return
        if ra:
            rec(ra, st, j + 1, (*prefix, ia))
            ia += 1
        if ib > ia:
            out.append((prefix, j, ia, ib))
        if rb:
            rec(0, rb, j + 1, (*prefix, ib))

    rec(a, b, 0, ())
    return out


class _Box:
    """One box of cases: every parameter as an array that broadcasts to the box shape,
    with size-1 dimensions along the axes it does not depend on."""

    def __init__(self, sw: Sweep, prefix: tuple[int, ...], j: int, lo: int, hi: int) -> None:
        self.sw, self.prefix, self.j, self.lo, self.hi = sw, prefix, j, lo, hi
        dims = sw.dims
        K = len(dims)
        self.shape = (hi - lo, *dims[j + 1:])
        strides = [int(np.prod(dims[k + 1:], dtype=np.int64)) for k in range(K)]
        self.offset = sum(p * strides[k] for k, p in enumerate(prefix)) + lo * strides[j]
        self.size = int(np.prod(self.shape, dtype=np.int64))
        self.vals: dict[str, Any] = {}
        for m, ax in enumerate(sw.axes):
            self.vals[ax.name] = self._along(m, ax.values)
        if sw.dists:
            m = K - 1
            s0, s1 = (lo, hi) if j == m else (0, dims[m])
            for name, v in sw.draws(s0, s1).items():
                self.vals[name] = self._shape_at(m, v)

    def _shape_at(self, m: int, v: np.ndarray) -> np.ndarray:
        shp = [1] * len(self.shape)
        shp[m - self.j] = -1
        return v.reshape(shp)

    def _along(self, m: int, values: Any) -> Any:
        arr = values if isinstance(values, np.ndarray) else np.array(values, dtype=object)
        if m < self.j:
            return arr[self.prefix[m]]
        if m == self.j:
            return self._shape_at(m, arr[self.lo:self.hi])
        return self._shape_at(m, arr)

    def varied(self, name: str) -> bool:
        return name in self.vals

    def cases(self) -> np.ndarray:
        return np.arange(self.offset, self.offset + self.size, dtype=np.int64).reshape(self.shape)


def _sub(v: Any, sl: tuple[slice, ...]) -> Any:
    """Slice a broadcastable array to a sub-box (dimensions of size 1 stay whole)."""
    if not isinstance(v, np.ndarray) or v.ndim == 0:
        return v
    return v[tuple(s if v.shape[d] != 1 else slice(None) for d, s in enumerate(sl))]


# ------------------------------------------------------------------------ closed form
class _Closed:
    """Closed-form evaluation of a (sub-)box: every intermediate keeps the broadcast shape
    of the parameters it depends on, so the shape part costs once per distinct pressure /
    b / n combination and only the final products are per case."""

    def __init__(self, sw: Sweep, thermal: str, fluid: str | None) -> None:
        from ..gas import get_gas

        self.sw, self.thermal = sw, thermal
        self.scen = sw.scenario
        port = _port(self.scen)
        assert port is not None
        self.port = port
        self.pa = sw.p_atm
        fl = "air" if fluid is None else fluid
        self.fluid = "nitrogen" if fl == "n2" else fl
        g = get_gas(self.fluid, "ideal")
        self.R = float(g.R)
        self.kappa = float(g.kappa(1e5, 293.15))
        self.comp = _base_component(sw, port)
        self.keys = {k.lower() for k, _ in _spec_pairs(str(sw.params[port]))}
        self.consts: dict[str, float | None] = {
            nm: _const(sw, nm, self.pa)
            for nm in ("p0", "until", "back", "supply", "T0", "ambient", "T_supply", "volume")}
        n = sw.params.get("n")
        self.consts["n"] = None if n is None else to_si("n", n)

    def _get(self, vals: dict[str, Any], name: str, default: float | None = None) -> Any:
        if name in vals:
            return np.asarray(vals[name], dtype=float)
        c = self.consts.get(name)
        c = default if c is None else c
        if c is None:
            raise InputError(f"the {self.scen} needs {name}: add {name} = ... to the case or --vary it",
                             param=name)
        return np.float64(c)

    def inputs(self, vals: dict[str, Any]) -> dict[str, Any]:
        """The closed form's SI inputs (broadcastable arrays) from the box's parameters."""
        port = self.port
        has = {nm: nm in vals or self.consts.get(nm) is not None for nm in ("T0", "ambient", "T_supply")}
        if has["T0"]:
            T0 = self._get(vals, "T0")
        elif has["ambient"]:
            T0 = self._get(vals, "ambient")
        else:
            T0 = np.float64(T_AMB_DEFAULT)
        amb = self._get(vals, "ambient") if has["ambient"] else T0
        from ..flow.components import Nozzle

        if isinstance(self.comp, Nozzle):
            return self._nozzle_inputs(vals, T0, amb, has)
        Cb = float(self.comp.C)
        C: Any = np.float64(Cb)
        src = getattr(self.comp, "source", {}) or {}
        for key in ("C", "d", "cd", "S", "cv", "kv"):
            nm = f"{port}.{key}"
            if nm not in vals:
                continue
            if key.lower() not in self.keys and not (key == "cd" and "d" in self.keys):
                raise InputError(f"cannot vary {nm}: the {port} SPEC {self.sw.params[port]!r} has no {key}=",
                                 param="vary")
            v = np.asarray(vals[nm], dtype=float)
            if key == "C":
                C = v * (C / Cb)
            elif key == "d":
                C = C * (v / src["d_m"]) ** 2
            elif key == "cd":
                C = C * (v / src["cd"])
            else:
                C = C * (v / src.get(f"{key}_m2" if key == "S" else key, 1.0))
        b = self._get(vals, f"{port}.b", float(self.comp.b))
        d = {"C": C, "b": b, "m": self._get(vals, f"{port}.m", float(self.comp.m))}
        return self._common(vals, d, T0, amb, has)

    def _nozzle_inputs(self, vals: dict[str, Any], T0: Any, amb: Any, has: dict[str, bool]) -> dict[str, Any]:
        from ..flow.components import critical_ratio, orifice_C

        port = self.port
        d_ = self._get(vals, f"{port}.d", float(self.comp.d))
        cd = self._get(vals, f"{port}.cd", float(self.comp.cd))
        d = {"d": d_, "cd": cd, "nozzle": True, "C": orifice_C(d_, cd),  # C: for the range checks only
             "b": np.float64(critical_ratio(self.kappa)), "m": np.float64(0.5)}
        return self._common(vals, d, T0, amb, has)

    def _common(self, vals: dict[str, Any], d: dict[str, Any], T0: Any, amb: Any,
                has: dict[str, bool]) -> dict[str, Any]:
        from ..sim import thermal as _th

        sc = self.scen
        tm = _th.get(self.thermal)
        n: Any = np.float64(1.0)  # not used without a closed form (heat-transfer)
        if tm.needs_n:
            if "n" not in vals and self.consts["n"] is None:
                raise InputError(f"thermal model '{tm.name}' needs the polytropic index: add n = 1.3 to the case",
                                 param="n")
            n = self._get(vals, "n")
        if tm.closed_form:  # the closed forms' exponent: 1 isothermal, κ adiabatic, n polytropic
            n = tm.polytropic_index(self.kappa, n)
            n = np.float64(n) if np.ndim(n) == 0 else n
        if "volume" in vals or self.consts["volume"] is not None or self.sw.params.get("vessel") is None:
            V = self._get(vals, "volume")
        else:
            from ..sim.tank import parse_vessel

            V = np.float64(parse_vessel(self.sw.params["vessel"]).V)
        d.update({"V": V, "n": n, "T0": T0, "ambient": amb,
                  "p0": self._get(vals, "p0"), "until": self._get(vals, "until")})
        if sc == "discharge":
            d["back"] = self._get(vals, "back", self.pa)
        else:
            d["supply"] = self._get(vals, "supply")
            d["T_supply"] = self._get(vals, "T_supply") if has["T_supply"] else amb
        return d

    def checks(self) -> list[tuple[tuple[str, ...], Callable[..., Any], Callable[..., str]]]:
        """(inputs, valid(...), message(...)) — the API's validations, in its words."""
        from ..gas.base import P_MAX, P_MIN, T_MAX, T_MIN
        from ..sim.thermal import Polytropic

        _N_RANGE = Polytropic.N_RANGE

        def rng_p(nm: str) -> tuple[tuple[str, ...], Callable[..., Any], Callable[..., str]]:
            return ((nm,), lambda p: (p >= P_MIN) & (p <= P_MAX),
                    lambda p: f"{nm} {p / 1e5:.6g} bar(a) is outside the ideal gas model's range "
                              f"{P_MIN / 1e5:g}–{P_MAX / 1e5:g} bar(a)")

        def rng_T(nm: str) -> tuple[tuple[str, ...], Callable[..., Any], Callable[..., str]]:
            return ((nm,), lambda T: (T >= T_MIN) & (T <= T_MAX),
                    lambda T: f"{nm} {T:.6g} K is outside the ideal gas model's range {T_MIN:g}–{T_MAX:g} K")

        out: list[tuple[tuple[str, ...], Callable[..., Any], Callable[..., str]]] = [
            (("V",), lambda V: np.isfinite(V) & (V > 0), lambda V: f"tank volume must be positive, got {V:g} m3"),
            (("C",), lambda C: np.isfinite(C) & (C > 0),
             lambda C: f"sonic conductance C must be positive, got {C:g} m3/(s*Pa)"),
            (("b",), lambda b: (b > 0) & (b < 1), lambda b: f"critical pressure ratio b = {b:g} is outside (0, 1)"),
            (("n",), lambda n: (n >= _N_RANGE[0]) & (n <= _N_RANGE[1]),
             lambda n: f"polytropic index n = {n:g} is outside [{_N_RANGE[0]:g}, {_N_RANGE[1]:g}] (1 isothermal, "
                       "1.4 adiabatic air)"),
            rng_T("T0"), rng_T("ambient"), rng_p("p0"), rng_p("until"),
        ]
        if self.scen == "discharge":
            out += [rng_p("back"),
                    (("back", "p0"), lambda pb, p0: pb < p0,
                     lambda pb, p0: f"back pressure {pb / 1e5:.6g} bar(a) is not below the tank pressure p0 "
                                    f"{p0 / 1e5:.6g} bar(a): nothing would flow out"),
                    (("back", "until", "p0"), lambda pb, pu, p0: (pb < pu) & (pu < p0),
                     lambda pb, pu, p0: f"until {pu / 1e5:.6g} bar(a) is not between the back pressure "
                                        f"{pb / 1e5:.6g} and p0 {p0 / 1e5:.6g} bar(a): the discharge never reaches it")]
        else:
            out += [rng_p("supply"), rng_T("T_supply"),
                    (("supply", "p0"), lambda ps, p0: ps > p0,
                     lambda ps, p0: f"supply pressure {ps / 1e5:.6g} bar(a) is not above the tank pressure p0 "
                                    f"{p0 / 1e5:.6g} bar(a): nothing would flow in"),
                    (("p0", "until", "supply"), lambda p0, pu, ps: (p0 < pu) & (pu < ps),
                     lambda p0, pu, ps: f"until {pu / 1e5:.6g} bar(a) is not between p0 {p0 / 1e5:.6g} and the "
                                        f"supply {ps / 1e5:.6g} bar(a): the charge never reaches it")]
        return out

    def real_gas(self, d: dict[str, Any], gas_word: str | None) -> Any:
        """Mask of the cases for which ``gas="auto"`` would choose the real gas (they go to the engine)."""
        from ..gas.select import AUTO_TOLERANCE, virial_Z

        if gas_word not in (None, "auto"):
            return np.False_
        sc = self.scen
        p_other = d["back"] if sc == "discharge" else d["supply"]
        with np.errstate(all="ignore"):
            pmax = np.maximum(np.maximum(d["p0"], p_other), d["until"])
            Ts_all = [d["T0"], d["ambient"]] + ([] if sc == "discharge" else [d["T_supply"]])
            tlo = 0.9 * functools.reduce(np.minimum, Ts_all)
            thi = 1.2 * functools.reduce(np.maximum, Ts_all)
            worst: Any = 0.0
            for T in (tlo, 0.5 * (tlo + thi), thi):
                worst = np.maximum(worst, np.abs(virial_Z(self.fluid, pmax, T) - 1.0))
        return worst > AUTO_TOLERANCE

    def evaluate(self, d: dict[str, Any], gas_word: str | None, dest: dict[str, np.ndarray]) -> tuple[Any, Any, list[Any]]:
        """Write the outputs into ``dest`` (views of the sub-box); return the valid mask,
        the to-engine mask and the failed checks."""
        from ..sim import closed

        failed = []
        ok: Any = np.True_
        with np.errstate(all="ignore"):
            for names, valid, msg in self.checks():
                good = valid(*(d[nm] for nm in names))
                if not np.all(good):
                    failed.append((names, good, msg))
                ok = ok & good
            sc = self.scen
            p_other = d["back"] if sc == "discharge" else d["supply"]
            to_engine = self.real_gas(d, gas_word)
            # shape part: pressures, b, n only — evaluated on their own broadcast shape
            p0, pu, b, n = d["p0"], d["until"], d["b"], d["n"]
            if sc == "discharge":
                good = (p_other < pu) & (pu < p0) & (p_other > 0) & (b > 0) & (b < 1) & (n >= 1)
            else:
                good = (p0 < pu) & (pu < p_other) & (p0 > 0) & (b > 0) & (b < 1) & (n >= 1)
            fix = not np.all(good)
            if fix:  # harmless values where invalid (masked out afterwards)
                shp = np.broadcast_shapes(*(np.shape(x) for x in (p0, pu, p_other, b, n)))
                good = np.broadcast_to(good, shp)
                if sc == "discharge":
                    p0, pu, p_other = (np.where(good, x, y) for x, y in ((p0, 2e5), (pu, 1.5e5), (p_other, 1e5)))
                else:
                    p0, pu, p_other = (np.where(good, x, y) for x, y in ((p0, 1e5), (pu, 2e5), (p_other, 3e5)))
                b, n = np.where(good, b, 0.5), np.where(good, n, 1.0)
            rlam = float(self.comp.r_lam)
            from ..sim import thermal as _th

            # a charge whose temperature comes from the balance (adiabatic, control-volume
            # polytropic) has dp/dt = n R T_s q_in/V: the closed forms' "adiabatic" charge with
            # the model's index; a fixed-T model (isothermal, the review's polytrope) follows
            # p/rho^n in the tank: their "polytropic" charge
            adi = sc == "charge" and not _th.get(self.thermal).fixed_T
            model = "control-volume" if adi else "polytropic"
            if sc == "discharge":
                shape = closed.discharge_shape(p0, pu, p_other, b, n, r_lam=rlam)
                tau = closed.discharge_tau(d["V"], d["C"], d["T0"], R=self.R)
            else:
                shape = closed.charge_shape(p0, pu, p_other, b, n, model=model, r_lam=rlam)
                tau = closed.charge_tau(d["V"], d["C"], d["T0"], d["T_supply"], model=model, R=self.R)
            V, R, T0, pu = d["V"], self.R, d["T0"], d["until"]
            # per-case products, written straight into the output views
            np.multiply(shape, tau, out=dest["time_s"])
            np.copyto(dest["p_end_Pa"], pu)
            T_end, m_end = dest["T_end_K"], dest["m_end_kg"]
            if adi:
                # m = p0 V/(R T0) + (p − p0) V/(n R Ts) (n = κ adiabatic);  T = p V/(R m)
                k = (d["p0"] / (R * T0) + (pu - d["p0"]) / (d["n"] * R * d["T_supply"]))
                np.multiply(V, k, out=m_end)
                np.divide(pu / (R * k), 1.0, out=T_end)
            else:
                tr = T0 if self.thermal == "isothermal" else T0 * (pu / d["p0"]) ** ((d["n"] - 1.0) / d["n"])
                np.copyto(T_end, tr)
                np.multiply(V, pu / (R * tr), out=m_end)
            np.minimum(T0, T_end, out=dest["T_min_K"])
            np.maximum(T0, T_end, out=dest["T_max_K"])
        return ok, to_engine, failed


# ------------------------------------------------------------------------ engine
def case_kwargs(sw: Sweep, case: int) -> dict[str, Any]:
    """API keyword arguments of one case (SI floats for the swept parameters)."""
    idx = np.unravel_index(case, sw.dims)
    kw: dict[str, Any] = dict(sw.params)
    vals: dict[str, Any] = {ax.name: ax.values[int(idx[k])] for k, ax in enumerate(sw.axes)}
    if sw.dists:
        s = int(idx[-1])
        vals.update({nm: v[0] for nm, v in sw.draws(s, s + 1).items()})
    ports: dict[str, str] = {}
    for name, v in vals.items():
        if "." in name:
            port, key = name.split(".", 1)
            ports[port] = _spec_with(ports.get(port, str(sw.params[port])), key, float(v))
        else:
            kw[name] = v if isinstance(v, str) else float(v)
    kw.update(ports)
    return kw


def run_case(sw: Sweep, case: int) -> tuple[tuple[float, ...] | None, str | None]:
    """One case through the engine API: (outputs, None) or (None, error message)."""
    from ..sim import api

    fn = getattr(api, sw.scenario)
    try:
        r = fn(**case_kwargs(sw, case))
    except AirtankError as exc:
        return None, (f"--{exc.param}: " if exc.param else "") + exc.message
    d = r.to_dict(series=False)
    if d["inputs"].get("until_Pa") is not None and not d["reached"]:
        # a target not reached within the case's t_max: a run's result (reached = false), a
        # sweep's missing value, with the message the batched path gives
        return None, (f"--until: the tank did not reach until = {d['inputs']['until_Pa'] / 1e5:.6g} bar(a) "
                      f"within t_max = {float(r.time_s):g} s")
    fin = d["final"]
    return (float(r.time_s), fin["p_Pa"], fin["T_K"], fin["m_kg"], d["T_min_K"], d["T_max_K"]), None


# ------------------------------------------------------------------------ a block of cases
_MAX_MESSAGES = 1000
#: fewest cases of a sub-block worth one batched integration (below, the single runs are as
#: fast: measured break-even ≈ 8 heat-transfer discharges, benchmarks/bench_batch.py)
_MIN_BATCH = 8


def evaluate_block(sw: Sweep, start: int, stop: int, *, engine_only: bool = False) -> dict[str, Any]:
    """Evaluate cases ``start..stop-1``; returns columns (NumPy arrays, lists for words).

    ``engine_only`` forces the engine for every case (the single-run path, for checks).
    """
    n = stop - start
    out = {name: np.empty(n) for name in OUTPUTS}
    err: list[str | None] = [None] * n
    closed_mask = np.zeros(n, dtype=bool)
    batched_mask = np.zeros(n, dtype=bool)
    names = [a.name for a in sw.axes] + [d.name for d in sw.dists]
    params: dict[str, Any] = {}
    for nm in names:
        words = any(a.name == nm and not a.numeric for a in sw.axes)
        params[nm] = np.empty(n, dtype=object if words else float)
    engine_rows: list[np.ndarray] = []
    n_msg = [0]
    word_axes = [k for k, a in enumerate(sw.axes) if a.name in _WORDS]
    for prefix, j, lo, hi in boxes(start, stop, sw.dims):
        bx = _Box(sw, prefix, j, lo, hi)
        o0 = bx.offset - start
        flat = slice(o0, o0 + bx.size)
        for nm in names:
            params[nm][flat].reshape(bx.shape)[...] = bx.vals[nm]
        box_out = {name: out[name][flat].reshape(bx.shape) for name in OUTPUTS}
        box_closed = closed_mask[flat].reshape(bx.shape)
        box_batched = batched_mask[flat].reshape(bx.shape)
        # sub-boxes in which the words (thermal, gas, fluid) are fixed
        split = [k for k in word_axes if k >= j]
        ranges = [range(lo, hi) if k == j else range(len(sw.axes[k])) for k in split]
        for combo in itertools.product(*ranges):
            sl = [slice(None)] * len(bx.shape)
            for k, i in zip(split, combo, strict=True):
                pos = k - j
                ii = i - lo if k == j else i
                sl[pos] = slice(ii, ii + 1)
            slt = tuple(sl)
            vals = {nm: _sub(v, slt) for nm, v in bx.vals.items()}
            w: dict[str, str | None] = {}
            for nm, default in (("thermal", None), ("gas", "auto"), ("fluid", "air")):
                if nm in vals:
                    w[nm] = str(np.asarray(vals[nm]).reshape(-1)[0])
                else:
                    v = sw.params.get(nm, default)
                    w[nm] = None if v is None else str(v).strip().lower()
            sub_cases = bx.cases()[slt]
            thermal = _thermal_name(w["thermal"])
            if engine_only or not is_closed_form(sw, thermal, w["gas"]):
                if not engine_only and sub_cases.size >= _MIN_BATCH and is_batchable(sw, thermal, w["gas"]):
                    to_eng_b, done_b = _batched(sw, thermal, w, vals, sub_cases,
                                                {name: box_out[name][slt] for name in OUTPUTS}, err, start, n_msg)
                    box_batched[slt] = done_b
                    if to_eng_b.any():
                        engine_rows.append(sub_cases[to_eng_b])
                    continue
                engine_rows.append(sub_cases.reshape(-1))
                continue
            cf = _closed_for(sw, thermal, w["fluid"])
            d = cf.inputs(vals)
            shp = sub_cases.shape
            ok, to_eng, failed = cf.evaluate(d, w["gas"], {name: box_out[name][slt] for name in OUTPUTS})
            okb = np.broadcast_to(ok, shp)
            teb = np.broadcast_to(to_eng, shp) & okb
            box_closed[slt] = okb & ~teb
            if not okb.all():
                for name in OUTPUTS:
                    box_out[name][slt][~okb] = np.nan
                bad_left = ~okb
                for cnames, good, msg in failed:
                    hit = bad_left & ~np.broadcast_to(good, shp)
                    if not hit.any():
                        continue
                    bad_left = bad_left & ~hit
                    cases_hit = sub_cases[hit]
                    args = [np.broadcast_to(d[c], shp)[hit] for c in cnames]
                    for r, case in enumerate(cases_hit.tolist()):
                        if n_msg[0] < _MAX_MESSAGES:
                            err[case - start] = msg(*(float(a[r]) for a in args))
                            n_msg[0] += 1
                        else:
                            err[case - start] = f"invalid case ({_MAX_MESSAGES} messages shown in this chunk)"
            if teb.any():
                engine_rows.append(sub_cases[teb])
    if engine_rows:
        for case in np.concatenate(engine_rows).tolist():
            res, msg = run_case(sw, int(case))
            i = case - start
            if res is None:
                err[i] = msg
                for name in OUTPUTS:
                    out[name][i] = np.nan
            else:
                for name, v in zip(OUTPUTS, res, strict=True):
                    out[name][i] = v
    cols: dict[str, Any] = {"case": np.arange(start, stop, dtype=np.int64)}
    for nm, v in params.items():
        cols[column_name(nm)] = v if v.dtype != object else [str(x) for x in v]
    cols.update(out)
    cols["closed_form"] = closed_mask
    cols["batched"] = batched_mask
    cols["error"] = err
    return cols


_WORDS = ("thermal", "gas", "fluid")


def _messages(failed: list[Any], bad: np.ndarray, d: dict[str, Any], sub_cases: np.ndarray, err: list[str | None],
              start: int, n_msg: list[int]) -> None:
    """Write the first failing check's message of every bad case into ``err``."""
    shp = sub_cases.shape
    bad_left = bad.copy()
    for cnames, good, msg in failed:
        hit = bad_left & ~np.broadcast_to(good, shp)
        if not hit.any():
            continue
        bad_left &= ~hit
        args = [np.broadcast_to(d[c], shp)[hit] for c in cnames]
        for r, case in enumerate(sub_cases[hit].tolist()):
            if n_msg[0] < _MAX_MESSAGES:
                err[case - start] = msg(*(float(a[r]) for a in args))
                n_msg[0] += 1
            else:
                err[case - start] = f"invalid case ({_MAX_MESSAGES} messages shown in this chunk)"


def _batched(sw: Sweep, thermal: str, w: dict[str, str | None], vals: dict[str, Any], sub_cases: np.ndarray,
             dest: dict[str, np.ndarray], err: list[str | None], start: int,
             n_msg: list[int]) -> tuple[np.ndarray, np.ndarray]:
    """Run a sub-box through the batched engine (:mod:`airtank.sim.batch`): outputs into
    ``dest``, messages of invalid cases into ``err``; returns the mask of the cases the
    single-run engine must take (real gas chosen by ``auto``, failed integrations, inputs
    the batch refuses) and the mask of the cases the batch gave results for."""
    from ..sim.batch import batch_charge, batch_discharge

    shp = sub_cases.shape
    to_engine = np.zeros(shp, dtype=bool)
    if sw.params.get("vessel") is not None and ("volume" in vals or sw.params.get("volume") is not None):
        to_engine[...] = True  # both: the API's own message
        return to_engine, ~to_engine
    try:
        cf = _closed_for(sw, thermal, w["fluid"])
        d = cf.inputs(vals)
    except AirtankError:
        to_engine[...] = True
        return to_engine, ~to_engine
    ok: Any = np.True_
    failed = []
    with np.errstate(all="ignore"):
        for names, valid, msg in cf.checks():
            good = valid(*(d[nm] for nm in names))
            if not np.all(good):
                failed.append((names, good, msg))
            ok = ok & good
    okb = np.broadcast_to(ok, shp)
    real = np.broadcast_to(cf.real_gas(d, w["gas"]), shp)
    if not okb.all():
        for name in OUTPUTS:
            dest[name][~okb] = np.nan
        _messages(failed, ~okb, d, sub_cases, err, start, n_msg)
    run = okb & ~real
    to_engine |= okb & real
    if not run.any():
        return to_engine, np.zeros(shp, dtype=bool)

    def pick(name: str, default: Any = None) -> Any:
        if name in vals:
            return np.broadcast_to(np.asarray(vals[name], dtype=float), shp)[run]
        v = sw.params.get(name)
        return default if v is None else to_si(name, v, p_atm=cf.pa, param=name)

    def arr(x: Any) -> np.ndarray:
        return np.broadcast_to(np.asarray(x, dtype=float), shp)[run]

    kw: dict[str, Any] = {"T0": arr(d["T0"]), "ambient": arr(d["ambient"]), "thermal": thermal,
                          "fluid": cf.fluid, "h_out": pick("h_out", 5.0), "t_max": pick("t_max")}
    if sw.params.get("rtol") is not None:
        kw["rtol"] = float(to_si("rtol", sw.params["rtol"]))
    if thermal == "polytropic":
        kw["n"] = arr(d["n"])
    if "volume" in vals or cf.consts["volume"] is not None or sw.params.get("vessel") is None:
        kw["V"] = arr(d["V"])
    else:
        kw["vessel"] = sw.params["vessel"]
    if d.get("nozzle"):
        kw.update(d=arr(d["d"]), cd=arr(d["cd"]), nozzle=True)
    else:
        kw.update(C=arr(d["C"]), b=arr(d["b"]), m=arr(d["m"]))
    try:
        if sw.scenario == "discharge":
            df = batch_discharge(arr(d["p0"]), arr(d["until"]), arr(d["back"]), **kw)
        else:
            df = batch_charge(arr(d["p0"]), arr(d["until"]), arr(d["supply"]), T_supply=arr(d["T_supply"]), **kw)
    except AirtankError:
        # an input the checks above do not cover: the engine gives each case its own message
        to_engine |= run
        return to_engine, np.zeros(shp, dtype=bool)
    cols = {"time_s": "time_s", "p_end_Pa": "p_end_Pa", "T_end_K": "T_end_K", "m_end_kg": "m_end_kg",
            "T_min_K": "T_min_K", "T_max_K": "T_max_K"}
    status = df["status"].to_numpy()
    reached = status == "reached"
    for out_name, col in cols.items():
        v = df[col].to_numpy()
        dest[out_name][run] = np.where(reached, v, np.nan)
    # cases that did not reach the target within t_max: the API's message; failures: the engine
    run_cases = sub_cases[run]
    pu_run = arr(d["until"])
    t_run = df["time_s"].to_numpy()
    for k in np.flatnonzero(status == "t_max").tolist():  # the batch stopped at t_max
        err[int(run_cases[k]) - start] = (f"--until: the tank did not reach until = {pu_run[k] / 1e5:.6g} bar(a) "
                                          f"within t_max = {t_run[k]:g} s")
    fail = ~reached & (status != "t_max")  # failed, condensing: the engine's own message
    if fail.any():
        idx = np.flatnonzero(run)
        flat = to_engine.reshape(-1)
        flat[idx[fail]] = True
        to_engine = flat.reshape(shp)
    return to_engine, run & ~to_engine


def _closed_for(sw: Sweep, thermal: str, fluid: str | None) -> _Closed:
    cache = sw.__dict__.setdefault("_closed_cache", {})
    key = (thermal, fluid)
    if key not in cache:
        cache[key] = _Closed(sw, thermal, fluid)
    c: _Closed = cache[key]
    return c


def word_values(sw: Sweep, name: str, default: str | None) -> list[str | None]:
    """The values a word parameter (thermal, gas, fluid) takes in the sweep."""
    for ax in sw.axes:
        if ax.name == name:
            return list(ax.values)
    v = sw.params.get(name, default)
    return [None if v is None else str(v).strip().lower()]
