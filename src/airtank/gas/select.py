"""Choosing a gas backend (``ideal``, ``real`` or ``auto``)."""

from __future__ import annotations

from functools import lru_cache
from typing import Any

from ..constants import R_UNIVERSAL
from ..errors import InputError
from .base import FLUIDS, IdealGas, check_fluid

#: relative density error of the ideal gas above which ``auto`` uses the real gas
AUTO_TOLERANCE = 0.005

_M = {"air": 0.0289647, "nitrogen": 0.0280134}


def virial_Z(fluid: str, p: float, T: float) -> float:
    """Compressibility from the second virial coefficient (Pitzer–Tsonopoulos).

    Z = 1 + B p/(R_u T), B·p_c/(R_u T_c) = B0 + ω B1, B0 = 0.083 − 0.422/T_r^1.6,
    B1 = 0.139 − 0.172/T_r^4.2.  Good to a few 0.1 % of Z below ≈ 50 bar near ambient —
    enough to decide whether the ideal gas is within 0.5 %.

    Parameters
    ----------
    fluid : {"air", "nitrogen"}
        The gas.
    p : float
        Pressure [Pa abs].
    T : float
        Temperature [K].

    Returns
    -------
    float
        Compressibility factor Z [-].

    References
    ----------
    Tsonopoulos, C. (1974), An empirical correlation of second virial coefficients,
    AIChE J. 20(2), 263–272 (the Pitzer–Curl form for simple fluids).

    Examples
    --------
    >>> round(virial_Z("air", 10e5, 293.15), 4)   # CoolProp: 0.9965
    0.9963
    """
    _, _, _, Tc, pc, w = FLUIDS[check_fluid(fluid)]
    Tr = T / Tc
    B = R_UNIVERSAL * Tc / pc * ((0.083 - 0.422 / Tr**1.6) + w * (0.139 - 0.172 / Tr**4.2))
    return 1.0 + B * p / (R_UNIVERSAL * T)


def choose_model(fluid: str, p_max: float, T_min: float, T_max: float) -> str:
    """Return ``"ideal"`` if the ideal-gas density is within 0.5 % over the envelope.

    Z from :func:`virial_Z` at ``p_max`` and three temperatures of the envelope; the
    tolerance is ``AUTO_TOLERANCE`` (0.5 %, docs/architecture.md, gas models).

    Parameters
    ----------
    fluid : {"air", "nitrogen"}
        The gas.
    p_max : float
        Highest pressure of the run [Pa abs].
    T_min, T_max : float
        Temperature envelope [K].

    Returns
    -------
    str
        ``"ideal"`` or ``"real"``.

    Examples
    --------
    >>> choose_model("air", 2e5, 280.0, 320.0), choose_model("air", 200e5, 250.0, 320.0)
    ('ideal', 'real')
    """
    worst = 0.0
    for T in (T_min, 0.5 * (T_min + T_max), T_max):
        worst = max(worst, abs(virial_Z(fluid, p_max, T) - 1.0))
    return "real" if worst > AUTO_TOLERANCE else "ideal"


def choose_model_path(fluid: str, points: list[tuple[float, float]]) -> tuple[str, float]:
    """``("ideal" | "real", worst |Z − 1|)`` over (p [Pa], T [K]) points of a run's path.

    As :func:`choose_model` (Z from :func:`virial_Z`, docs/architecture.md, gas models), for
    the states a run passes through.

    Parameters
    ----------
    fluid : {"air", "nitrogen"}
        The gas.
    points : list of (float, float)
        States (p [Pa abs], T [K]).

    Returns
    -------
    model : str
        ``"ideal"`` or ``"real"``.
    worst : float
        The largest |Z − 1| over the points [-].

    Examples
    --------
    >>> model, worst = choose_model_path("air", [(10e5, 293.15), (300e5, 293.15)])
    >>> model, round(worst, 3)
    ('real', 0.111)
    """
    worst = max(abs(virial_Z(fluid, p, T) - 1.0) for p, T in points)
    return ("real" if worst > AUTO_TOLERANCE else "ideal"), worst


def dew_temperature(fluid: str, p: float) -> float | None:
    """Dew-point temperature [K] of air / nitrogen at p [Pa abs] (None above the critical
    pressure).  Uses CoolProp (imported only when a state is cold enough to need it).

    Parameters
    ----------
    fluid : {"air", "nitrogen"}
        The gas.
    p : float
        Pressure [Pa abs].

    Returns
    -------
    float or None
        Dew-point temperature [K]; None at or above the critical pressure.

    References
    ----------
    The saturation line of CoolProp's HEOS (Lemmon et al. 2000 for air, Span et al. 2000
    for nitrogen).

    Examples
    --------
    >>> round(dew_temperature("air", 10e5), 1), dew_temperature("air", 50e5)
    (108.1, None)
    """
    from .base import FLUIDS

    name, _R, _k, _Tc, pc, _w = FLUIDS[check_fluid(fluid)]
    if p >= pc:
        return None
    return _dew_T(name, float(p))


@lru_cache(maxsize=4)
def _saturation_state(name: str) -> Any:
    from .._extras import require

    CP = require("CoolProp.CoolProp", extra="real", what=f"the dew point of {name} (states below 140 K)")

    return CP.AbstractState("HEOS", name), CP.PQ_INPUTS


@lru_cache(maxsize=4096)
def _dew_T(name: str, p: float) -> float:
    st, PQ = _saturation_state(name)
    st.update(PQ, p, 1.0)
    return float(st.T())


#: below this temperature a state is checked against the dew line [K]
COLD_CHECK_K = 140.0


def check_gas_phase(fluid: str, p: float, T: float, param: str | None = None, when: str = "") -> None:
    """Raise ModelRangeError if (p, T) is liquid or two-phase (the engine models a gas).

    States colder than ``COLD_CHECK_K`` are compared with :func:`dew_temperature`
    (CoolProp HEOS saturation line).

    Parameters
    ----------
    fluid : {"air", "nitrogen"}
        The gas.
    p : float
        Pressure [Pa abs].
    T : float
        Temperature [K].
    param : str, optional
        Parameter named in the error.
    when : str
        Context added to the message (e.g. ``" at the end of the discharge"``).

    Raises
    ------
    ModelRangeError
        If the state is liquid or condensing.

    References
    ----------
    The dew line of CoolProp's HEOS (see :func:`dew_temperature`).

    Examples
    --------
    >>> check_gas_phase("air", 10e5, 293.15)   # fine
    >>> check_gas_phase("air", 10e5, 100.0)
    Traceback (most recent call last):
    ...
    airtank.errors.ModelRangeError: air at 10 bar(a) and 100 K is liquid or condensing (dew point 108.1 K): the gas models do not cover it
    """
    if T >= COLD_CHECK_K:
        return
    from ..errors import ModelRangeError
    from .base import FLUIDS

    Tc, _pc = FLUIDS[check_fluid(fluid)][3:5]
    Td = dew_temperature(fluid, p)
    limit = Td if Td is not None else Tc
    if T <= limit:
        what = f"dew point {limit:.4g} K" if Td is not None else f"below the critical temperature {Tc:.4g} K"
        raise ModelRangeError(f"{fluid} at {p / 1e5:.4g} bar(a) and {T:.4g} K {when}is liquid or condensing "
                              f"({what}): the gas models do not cover it", param=param)


_CACHE: dict[tuple[str, str], Any] = {}


def _fast(fluid: str, range_name: str) -> Any:
    key = (fluid, "fast-" + range_name)
    if key not in _CACHE:
        from .fast import FastGas

        _CACHE[key] = FastGas(fluid, range_name)
    return _CACHE[key]


def _coolprop(fluid: str) -> Any:
    key = (fluid, "real")
    if key not in _CACHE:
        import os

        from .real import RealGas

        _CACHE[key] = RealGas(fluid, os.environ.get("AIRTANK_REAL_GAS_BACKEND", "HEOS"))
    return _CACHE[key]


def real_backend(fluid: str = "air", p_max: float | None = None, T_min: float | None = None,
                 T_max: float | None = None, *, points: list[tuple[float, float]] | None = None) -> Any:
    """The real-gas backend for a run: the fitted EOS where it is accurate, CoolProp elsewhere.

    Returns the fast backend (:class:`airtank.gas.fast.FastGas`, no CoolProp import) when the
    whole envelope lies inside one of its fitted ranges (tried narrowest first), and
    CoolProp's HEOS (:class:`airtank.gas.real.RealGas`) otherwise — the choice is made by the
    range where the fit holds 0.05 % against CoolProp, never by speed alone.  With the
    environment variable ``AIRTANK_REAL_GAS_BACKEND`` set (a CoolProp backend such as
    ``HEOS`` or ``BICUBIC&HEOS``) CoolProp is always used.

    Parameters
    ----------
    fluid : {"air", "nitrogen"}
        The gas.
    p_max : float, optional
        Highest pressure of the run [Pa abs]; with ``T_min``, ``T_max`` the rectangle
        p ≤ p_max, T_min ≤ T ≤ T_max must lie in the range.
    T_min, T_max : float, optional
        Temperature envelope [K].
    points : list of (p [Pa abs], T [K]), optional
        States of the run's path (e.g. the adiabat of ``sim.api._path``): each must lie in
        the range.  Give the rectangle, the points, or both (then both must hold).

    Returns
    -------
    GasModel
        :class:`airtank.gas.fast.FastGas` or :class:`airtank.gas.real.RealGas`.

    References
    ----------
    CoolProp's HEOS (Lemmon et al. 2000 for air), which the fitted EOS reproduces within
    0.05 % in its ranges (:mod:`airtank.gas.fast`); why a real gas: REFERENCE.md §3.

    Examples
    --------
    >>> real_backend("air", 12e5, 200.0, 300.0).backend
    'airtank fitted EOS (HEOS fit, 100–450 K, ≤ 40 bar)'
    >>> real_backend("air", points=[(200e5, 293.15), (10e5, 150.0)]).range_name
    'wide'
    """
    import os

    f = check_fluid(fluid)
    rect = p_max is not None or T_min is not None or T_max is not None
    if rect and (p_max is None or T_min is None or T_max is None):
        raise InputError("real_backend needs p_max, T_min and T_max together (or points=)", param="gas")
    if not rect and not points:
        raise InputError("real_backend needs the run's envelope: p_max, T_min, T_max or points=", param="gas")
    if os.environ.get("AIRTANK_REAL_GAS_BACKEND"):
        return _coolprop(f)
    from .fast import RANGES

    for r in RANGES:
        g = _fast(f, r)
        if rect and not g.covers(float(p_max), float(T_min), float(T_max)):  # type: ignore[arg-type]
            continue
        if points and not all(g.in_range(float(p), float(T)) for p, T in points):
            continue
        return g
    return _coolprop(f)


def backend_name(gas: Any) -> str:
    """What to print in ``assumptions``: ``"ideal gas"``, ``"CoolProp HEOS"`` or the fitted
    EOS's name with its range.

    Parameters
    ----------
    gas : GasModel
        A backend from :func:`get_gas` or :func:`real_backend`.

    Returns
    -------
    str
        The backend's name (the ``assumptions`` convention of DESIGN.md).

    Examples
    --------
    >>> backend_name(get_gas("air", "ideal"))
    'ideal gas'
    """
    if gas.name == "ideal":
        return "ideal gas"
    b = str(getattr(gas, "backend", "HEOS"))
    return b if b.startswith("airtank") else f"CoolProp {b}"


def get_gas(fluid: str = "air", model: str = "ideal", *, p_max: float | None = None,
            T_min: float = 250.0, T_max: float = 320.0, fast: bool = False,
            points: list[tuple[float, float]] | None = None) -> Any:
    """Return a gas backend.

    Parameters
    ----------
    fluid : {"air", "nitrogen"}
        The gas.
    model : {"ideal", "real", "auto"}
        ``auto`` chooses with :func:`choose_model` (or :func:`choose_model_path` with
        ``points``).
    p_max : float, optional
        Highest pressure of the run [Pa abs] (needed by ``auto``).
    T_min, T_max : float
        Temperature envelope [K].
    fast : bool
        If the model is (or ``auto`` chooses) ``real``: return :func:`real_backend` for the
        envelope (``p_max``, ``T_min``, ``T_max`` and/or ``points``), i.e. the fitted EOS
        where it is accurate.  Default False: CoolProp, as before.
    points : list of (float, float), optional
        States of the run's path (p [Pa abs], T [K]).

    Returns
    -------
    GasModel
        :class:`airtank.gas.base.IdealGas`, :class:`airtank.gas.real.RealGas` (CoolProp
        HEOS) or :class:`airtank.gas.fast.FastGas`.

    References
    ----------
    The gas models and the automatic choice: docs/architecture.md and REFERENCE.md §3.

    Examples
    --------
    >>> g = get_gas("air")
    >>> type(g).__name__, g.R
    ('IdealGas', 287.05)
    >>> type(get_gas("air", "auto", p_max=300e5)).__name__
    'RealGas'
    """
    f = check_fluid(fluid)
    m = str(model).lower().strip()
    if m not in ("ideal", "real", "auto"):
        raise InputError(f"unknown gas model {model!r}: use auto, ideal or real", param="gas")
    if m == "auto":
        if p_max is None:
            raise InputError("gas='auto' needs the run's maximum pressure", param="gas")
        m = choose_model(f, p_max, T_min, T_max)
    if m == "ideal":
        key = (f, m)
        if key not in _CACHE:
            _CACHE[key] = IdealGas(f)
        return _CACHE[key]
    if fast:
        if p_max is None:
            return real_backend(f, points=points)
        return real_backend(f, p_max, T_min, T_max, points=points)
    return _coolprop(f)
