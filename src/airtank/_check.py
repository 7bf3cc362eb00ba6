"""Argument checks of array-capable functions (private, foundation).

Used by the calculators (:mod:`airtank.calc`) and the energy balances
(:mod:`airtank.thermo.energy`): a value is turned into a float array, checked finite and
of the right sign, and an out-of-place value is refused with an
:class:`~airtank.errors.InputError` that names the quantity.  This module is foundation:
it imports :mod:`airtank.errors` and, when a check runs, NumPy (and
:mod:`airtank.params` for the rule of the atmospheric pressure).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from airtank.errors import InputError

if TYPE_CHECKING:
    import numpy as np

ArrayLike = Any


def arr(x: ArrayLike, name: str, *, what: str | None = None, unit: str = "",
        positive: bool = False, nonnegative: bool = False) -> np.ndarray:
    """Return ``x`` as a float array after checking finiteness and sign.

    >>> float(arr("2.5", "d"))
    2.5
    >>> arr(-1.0, "d", what="diameter", unit="m", positive=True)
    Traceback (most recent call last):
    ...
    airtank.errors.InputError: diameter must be positive, got -1 m
    """
    import numpy as np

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
    import numpy as np

    bad = a.ravel()
    return f"{bad[0]:g}" if bad.size == 1 else np.array2string(bad, precision=6)


def out(a: np.ndarray) -> Any:
    """Return a Python float for 0-d results, else the array."""
    import numpy as np

    a = np.asarray(a, dtype=float)
    if not np.all(np.isfinite(a)):
        raise InputError("the inputs give a non-finite result; check them for extreme values")
    return float(a) if a.ndim == 0 else a


def below(lower: np.ndarray, upper: np.ndarray, lname: str, uname: str, *, param: str,
          hint: str) -> None:
    """Require ``lower < upper`` elementwise (pressures in Pa absolute)."""
    import numpy as np

    bad = np.broadcast_to(lower >= upper, np.broadcast(lower, upper).shape)
    if np.any(bad):
        lo = float(np.broadcast_to(lower, bad.shape)[bad][0])
        up = float(np.broadcast_to(upper, bad.shape)[bad][0])
        raise InputError(f"{lname} {lo / 1e5:.6g} bar(a) must be below {uname} {up / 1e5:.6g} bar(a): "
                         f"{hint}", param=param)


def pa_check(p_atm: ArrayLike) -> np.ndarray:
    """Atmospheric pressure [Pa abs] by the shared rule of :mod:`airtank.params`: every
    element in 50–120 kPa, refused with the table's message.

    >>> float(pa_check(101325.0))
    101325.0
    >>> pa_check([101325.0, 40e3])
    Traceback (most recent call last):
    ...
    airtank.errors.InputError: atmospheric pressure = 40 kPa is outside 50–120 kPa (sea level to about 5500 m): give the site's barometric pressure, e.g. '101.325 kPa'
    """
    import numpy as np

    from airtank import params

    a = arr(p_atm, "p_atm", what="atmospheric pressure", unit="Pa", positive=True)
    rng = params.get("p_atm").range
    assert rng is not None and rng.lo is not None and rng.hi is not None
    bad = (a < rng.lo) | (a > rng.hi)
    if np.any(bad):
        params.parse("p_atm", float(a[bad].ravel()[0]) if a.ndim else float(a))
    return a

