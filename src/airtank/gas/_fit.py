"""Generate the fast real-gas backend's coefficients from CoolProp HEOS.

Run ``python -m airtank.gas._fit`` to rewrite ``airtank/data/gas/fast_<fluid>.json``, or
``python -m airtank.gas._fit --check`` to refit in memory and compare with the shipped
files (exit status 1 if a prediction differs by more than the tolerance).

Method (see :mod:`airtank.gas.fast` for the form):

* ideal part: c_p⁰/R = Σ_{i=0..7} a_i θ^i (θ = T/T_r) and the constant H₀, by weighted
  linear least squares on CoolProp's c_p⁰ = R(1 − τ²α⁰_ττ) and u⁰ = RTτα⁰_τ (relative
  errors) on a line of temperatures spanning the range;
* residual part: αʳ = Σ n_dj δ^d τ^j, by weighted linear least squares on CoolProp's own
  derivatives of αʳ at every state of a (T, p) grid, each equation scaled to the relative
  error of what it controls: δαʳ_δ (Z, density), ταʳ_τ (u), τ²αʳ_ττ (c_v), δ²αʳ_δδ
  ((∂p/∂ρ)_T) and δταʳ_δτ ((∂p/∂T)_ρ, (∂u/∂ρ)_T) — c_p and the speed of sound follow;
* verification: every property of the fitted backend (its own scalar code) against
  CoolProp on a grid with the fitting grid's points and all midpoints; the largest
  relative errors are stored in the file (``verified``).

NumPy and CoolProp are imported inside the functions (the backend itself needs neither).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

from .base import FLUIDS, check_fluid

#: the fitted ranges: temperature bounds [K]; the upper pressure limit p_lim(T), piecewise
#: linear through the knots (T [K], p [bar abs]), kept clear of the vapour dome (air's dew
#: point is 92 K at 3 bar, 108 K at 10 bar, 128 K at 30 bar; nitrogen's 4 K lower) and of the
#: critical region; the terms: row d = 1..D of αʳ has J[d-1] powers τ^t_min … τ^(t_min+J-1).
#: The term counts were chosen by measurement (largest error on the verification grid vs
#: speed); the knees at low temperature cover an adiabatic blowdown from the top pressure.
SETS: dict[str, dict[str, Any]] = {
    "std": {"T_min": 100.0, "T_max": 450.0,
            "knots": [(100.0, 2.0), (120.0, 6.0), (140.0, 14.0), (170.0, 30.0), (200.0, 40.0),
                      (450.0, 40.0)],
            "J": [9, 8, 6, 4], "t_min": -1},
    "wide": {"T_min": 100.0, "T_max": 500.0,
             "knots": [(100.0, 2.0), (120.0, 6.0), (140.0, 14.0), (170.0, 30.0), (200.0, 100.0),
                       (240.0, 200.0), (280.0, 300.0), (500.0, 300.0)],
             "J": [11, 10, 9, 8, 7, 6, 5, 4], "t_min": -1},
}
IDEAL_DEGREE = 7
#: grid of the shipped fit (temperatures × pressures per temperature)
N_T, N_P = 41, 41
#: lowest pressure of the grids [Pa]
P_LOW = 1e3
#: agreement the shipped fit must hold against CoolProp (issue 13: 0.05 %)
TOLERANCE = 5e-4


def _plim(knots: list[tuple[float, float]], T: float) -> float:
    import numpy as np

    kn = np.asarray(knots, float)
    return float(np.interp(T, kn[:, 0], kn[:, 1] * 1e5))


def _state(fluid: str) -> Any:
    import CoolProp.CoolProp as CP

    return CP, CP.AbstractState("HEOS", FLUIDS[check_fluid(fluid)][0])


def grid(spec: dict[str, Any], n_T: int, n_p: int) -> list[tuple[float, float]]:
    """(T [K], p [Pa]) points: n_T temperatures, n_p pressures from P_LOW to p_lim(T)."""
    import numpy as np

    pts = []
    for T in np.linspace(spec["T_min"], spec["T_max"], n_T):
        for p in np.linspace(P_LOW, _plim(spec["knots"], float(T)), n_p):
            pts.append((float(T), float(p)))
    return pts


def _lstsq(A: Any, b: Any) -> Any:
    import numpy as np

    sc = np.abs(A).max(axis=0)
    sc[sc == 0.0] = 1.0
    x, *_ = np.linalg.lstsq(A / sc, b, rcond=None)
    return x / sc


def fit_ideal(fluid: str, T_min: float, T_max: float, n: int = 201) -> dict[str, Any]:
    """Fit c_p⁰/R = Σ a_i θ^i and H₀ to CoolProp's ideal-gas part over [T_min, T_max]."""
    import numpy as np

    CP, s = _state(fluid)
    M = s.molar_mass()
    R = s.gas_constant() / M
    Tr = s.T_reducing()
    T = np.linspace(T_min, T_max, n)
    cp0, u0 = [], []
    for x in T:
        s.update(CP.DmassT_INPUTS, 1.0, float(x))
        cp0.append(1.0 - s.tau() ** 2 * s.d2alpha0_dTau2())
        u0.append(R * x * s.tau() * s.dalpha0_dTau())
    cp0a, u0a = np.array(cp0), np.array(u0)
    th = T / Tr
    k = range(IDEAL_DEGREE + 1)
    A1 = np.array([th**i for i in k] + [0.0 * th]).T / cp0a[:, None]
    # u0 = R (Tr Σ a_i θ^{i+1}/(i+1) − T) + H0
    A2 = np.array([R * Tr * th ** (i + 1) / (i + 1) for i in k] + [np.ones_like(th)]).T / u0a[:, None]
    b2 = (u0a + R * T) / u0a
    x = _lstsq(np.vstack([A1, A2]), np.concatenate([np.ones_like(th), b2]))
    return {"a": [float(v) for v in x[:-1]], "H0": float(x[-1]), "T_fit": [T_min, T_max]}


def _widths(spec: dict[str, Any]) -> list[int]:
    """Number of τ terms of each row d = 1..D (``"J"``, or D rows of t_min..t_max)."""
    if "J" in spec:
        return [int(w) for w in spec["J"]]
    return [int(spec["t_max"]) - int(spec["t_min"]) + 1] * int(spec["D"])


def fit_residual(fluid: str, spec: dict[str, Any], n_T: int = N_T, n_p: int = N_P) -> list[list[float]]:
    """Fit n_dj of αʳ = Σ n_dj δ^d τ^j on the (T, p) grid of ``spec``; rows d = 1..D."""
    import numpy as np

    CP, s = _state(fluid)
    gas_phases = {CP.iphase_gas, CP.iphase_supercritical_gas, CP.iphase_supercritical}
    rows = []
    for T, p in grid(spec, n_T, n_p):
        s.update(CP.PT_INPUTS, p, T)
        if s.phase() not in gas_phases:
            raise ValueError(f"fit range {spec} includes a non-gas state {p / 1e5:g} bar, {T:g} K")
        rows.append((s.delta(), s.tau(), s.dalphar_dDelta(), s.d2alphar_dDelta2(), s.dalphar_dTau(),
                     s.d2alphar_dTau2(), s.d2alphar_dDelta_dTau(), s.umass(), s.cvmass(), T))
    G = np.array(rows)
    d, t, ad, add, at, att, adt, u, cv, T = G.T
    R = s.gas_constant() / s.molar_mass()
    j0 = int(spec["t_min"])
    widths = _widths(spec)
    terms = [(i + 1, j0 + k) for i, w in enumerate(widths) for k in range(w)]
    mono = np.array([d**i * t**j for i, j in terms]).T
    di = np.array([i for i, _ in terms], float)
    tj = np.array([j for _, j in terms], float)
    z = 1.0 + d * ad
    dpdr = 1.0 + 2.0 * d * ad + d**2 * add
    dpdT = 1.0 + d * ad - d * t * adt
    eqs = [
        (mono * di, d * ad, 1.0 / z),                                 # Z − 1 → density
        (mono * tj, t * at, R * T / np.abs(u)),                       # u_r/(RT) → u
        (mono * tj * (tj - 1.0), t**2 * att, R / cv),                 # c_v,r/R → c_v
        (mono * di * (di - 1.0), d**2 * add, 1.0 / dpdr),             # (∂p/∂ρ)_T
        (mono * di * tj, d * t * adt, 1.0 / np.minimum(dpdT, 1.0)),   # (∂p/∂T)_ρ, (∂u/∂ρ)_T
    ]
    A = np.vstack([m * w[:, None] for m, _, w in eqs])
    b = np.concatenate([y * w for _, y, w in eqs])
    n = _lstsq(A, b)
    out, k = [], 0
    for w in widths:
        out.append([float(v) for v in n[k:k + w]])
        k += w
    return out


def fit_fluid(fluid: str, n_T: int = N_T, n_p: int = N_P, verify: bool = True) -> dict[str, Any]:
    """The complete fit of ``fluid`` (the content of ``fast_<fluid>.json``)."""
    import CoolProp

    f = check_fluid(fluid)
    _, s = _state(f)
    M = s.molar_mass()
    T_lo = min(v["T_min"] for v in SETS.values())
    T_hi = max(v["T_max"] for v in SETS.values())
    data: dict[str, Any] = {
        "fluid": f,
        "coolprop_fluid": FLUIDS[f][0],
        "source": f"CoolProp {CoolProp.__version__} HEOS",
        "generator": f"python -m airtank.gas._fit (grid {n_T} x {n_p})",
        "form": "alpha = ln(delta) + ideal(tau) + sum_d sum_j n[d-1][j-t_min] delta^d tau^j; "
                "cp0/R = sum_i a_i (T/T_r)^i; h0 = R T_r sum_i a_i (T/T_r)^(i+1)/(i+1) + H0",
        "R": s.gas_constant() / M,
        "T_r": s.T_reducing(),
        "rho_r": s.rhomolar_reducing() * M,
        "ideal": fit_ideal(f, T_lo, T_hi),
        "ranges": [],
    }
    for name, spec in SETS.items():
        entry = {"name": name, "T_min": spec["T_min"], "T_max": spec["T_max"],
                 "knots": [[T, p * 1e5] for T, p in spec["knots"]],
                 "t_min": spec["t_min"], "n": fit_residual(f, spec, n_T, n_p)}
        data["ranges"].append(entry)
    if verify:
        for entry in data["ranges"]:
            entry["verified"] = verify_fit(data, entry["name"], 2 * n_T - 1, 2 * n_p - 1)
    return data


def compare(fluid: str, gas: Any, pts: list[tuple[float, float]]) -> dict[str, Any]:
    """Largest relative differences of ``gas`` from CoolProp HEOS at (T, p) points:
    ρ(p, T), p(ρ, T), u, h, c_v, c_p, w, (∂u/∂ρ)_T (the last relative to R T/ρ, its scale
    in the energy balance, because it crosses zero near the Boyle temperature)."""
    CP, s = _state(fluid)
    keys = ("rho", "p", "u", "h", "cv", "cp", "w", "dudrho")
    worst = dict.fromkeys(keys, 0.0)
    where: dict[str, list[float]] = {k: [0.0, 0.0] for k in keys}
    for T, p in pts:
        s.update(CP.PT_INPUTS, p, T)
        rho = s.rhomass()
        ref = {"rho": rho, "p": p, "u": s.umass(), "h": s.hmass(), "cv": s.cvmass(), "cp": s.cpmass(),
               "w": s.speed_sound(), "dudrho": s.first_partial_deriv(CP.iUmass, CP.iDmass, CP.iT)}
        pp, u, h, cv, dudrho, cp = gas.props_cp(rho, T)
        got = {"rho": gas.rho(p, T), "p": pp, "u": u, "h": h, "cv": cv, "cp": cp,
               "w": gas.sound_speed_rhoT(rho, T), "dudrho": dudrho}
        for k in keys:
            scale = gas.R * T / rho if k == "dudrho" else abs(ref[k])
            e = abs(got[k] - ref[k]) / scale
            if not math.isfinite(e) or e > worst[k]:
                worst[k] = e if math.isfinite(e) else math.inf
                where[k] = [T, p]
    return {"max_rel_error": worst, "at_T_p": where, "points": len(pts)}


def difference(a: Any, b: Any, pts: list[tuple[float, float]]) -> float:
    """Largest relative difference between two backends' ρ(p, T), p, u, h, c_v, (∂u/∂ρ)_T
    (relative to RT/ρ), c_p and w at (T, p) points (b is the reference)."""
    worst = 0.0
    for T, p in pts:
        rho = b.rho(p, T)
        ra = (a.rho(p, T), *a.props_cp(rho, T), a.sound_speed_rhoT(rho, T))
        rb = (rho, *b.props_cp(rho, T), b.sound_speed_rhoT(rho, T))
        scales = [abs(x) for x in rb]
        scales[5] = b.R * T / rho
        worst = max(worst, *(abs(x - y) / sc for x, y, sc in zip(ra, rb, scales, strict=True)))
    return worst


def verify_fit(data: dict[str, Any], range_name: str, n_T: int, n_p: int) -> dict[str, Any]:
    """:func:`compare` of the fitted backend with CoolProp on the range's grid (n_T × n_p)."""
    from .fast import FastGas

    spec = SETS[range_name]
    g = FastGas(data["fluid"], range_name, data=data)
    out = compare(data["fluid"], g, grid(spec, n_T, n_p))
    out["grid"] = [n_T, n_p]
    return out


def write(data: dict[str, Any], path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    from .fast import FastGas, data_path

    ap = argparse.ArgumentParser(prog="python -m airtank.gas._fit", description=__doc__.split("\n\n")[0])
    ap.add_argument("--fluid", nargs="*", default=list(FLUIDS), help="fluids to fit (default: all)")
    ap.add_argument("--n-T", type=int, default=N_T, help="temperatures of the fitting grid")
    ap.add_argument("--n-p", type=int, default=N_P, help="pressures per temperature")
    ap.add_argument("--out", type=Path, default=None, help="output directory (default: the package data)")
    ap.add_argument("--check", action="store_true",
                    help="refit in memory and compare with the shipped coefficients instead of writing")
    a = ap.parse_args(argv)
    status = 0
    for fluid in a.fluid:
        f = check_fluid(fluid)
        data = fit_fluid(f, a.n_T, a.n_p, verify=not a.check)
        if a.check:
            for spec_name, spec in SETS.items():
                new = FastGas(f, spec_name, data=data)
                old = FastGas(f, spec_name)
                worst = difference(new, old, grid(spec, 2 * a.n_T - 1, 2 * a.n_p - 1))
                ok = worst <= TOLERANCE
                status |= not ok
                print(f"{f} {spec_name}: refit vs shipped, largest relative difference {worst:.2e} "
                      f"({'ok' if ok else 'FAIL'}, tolerance {TOLERANCE:g})")
            continue
        path = (a.out / f"fast_{f}.json") if a.out else data_path(f)
        write(data, path)
        for entry in data["ranges"]:
            v = entry["verified"]["max_rel_error"]
            bad = [k for k, e in v.items() if e > TOLERANCE]
            status |= bool(bad)
            print(f"{f} {entry['name']}: " + ", ".join(f"{k} {e:.1e}" for k, e in v.items())
                  + (f"  ABOVE {TOLERANCE:g}: {bad}" if bad else ""))
        print(f"wrote {path}")
    return status


if __name__ == "__main__":
    sys.exit(main())
