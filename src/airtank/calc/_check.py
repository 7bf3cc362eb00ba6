"""Argument checks shared by the calculators (private)."""

from __future__ import annotations

from typing import Any

import numpy as np

from airtank.errors import InputError

ArrayLike = Any


def arr(x: ArrayLike, name: str, *, what: str | None = None, unit: str = "",
        positive: bool = False, nonnegative: bool = False) -> np.ndarray:
    """Return ``x`` as a float array after checking finiteness and sign."""
    what = what or name
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{what} must be a number [{unit}], got {x!r}", param=name) from None
    if not np.all(np.isfinite(a)):
        raise InputError(f"{what} must be finite, got {x!r}", param=name)
    if positive and np.any(a <= 0):
        raise InputError(f"{what} must be positive, got {_show(a)} {unit}".rstrip(), param=name)
    if nonnegative and np.any(a < 0):
        raise InputError(f"{what} must not be negative, got {_show(a)} {unit}".rstrip(), param=name)
    return a


def _show(a: np.ndarray) -> str:
    bad = a.ravel()
    return f"{bad[0]:g}" if bad.size == 1 else np.array2string(bad, precision=6)


def out(a: np.ndarray) -> Any:
    """Return a Python float for 0-d results, else the array."""
    a = np.asarray(a, dtype=float)
    if not np.all(np.isfinite(a)):
        raise InputError("the inputs give a non-finite result; check them for extreme values")
    return float(a) if a.ndim == 0 else a


def below(lower: np.ndarray, upper: np.ndarray, lname: str, uname: str, *, param: str,
          hint: str) -> None:
    """Require ``lower < upper`` elementwise (pressures in Pa absolute)."""
    bad = np.broadcast_to(lower >= upper, np.broadcast(lower, upper).shape)
    if np.any(bad):
        lo = float(np.broadcast_to(lower, bad.shape)[bad][0])
        up = float(np.broadcast_to(upper, bad.shape)[bad][0])
        raise InputError(f"{lname} {lo / 1e5:.6g} bar(a) must be below {uname} {up / 1e5:.6g} bar(a): "
                         f"{hint}", param=param)


def pa_check(p_atm: ArrayLike) -> np.ndarray:
    """Atmospheric pressure: positive [Pa abs]."""
    return arr(p_atm, "p_atm", what="atmospheric pressure", unit="Pa", positive=True)
