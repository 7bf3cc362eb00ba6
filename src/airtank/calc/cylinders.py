r"""Air consumption and energy of pneumatic cylinders: review eqs. (36)–(38).

Lengths [m], pressures [Pa abs], free-air volumes [m³ at ``p_atm``], energies [J],
cycle rates [1/s].  Each stroke fills its chamber (piston area × stroke, plus an
optional dead volume of ports and tubing) with air at the supply pressure of that
direction; the air is exhausted at the end of the return stroke.

The review's eq. (36) divides by the number of cycles ``n``; consumption per unit time
multiplies by the cycle rate (REFERENCE.md §7 item 1).  Corrected:

.. math:: q_{vc} = \frac{n\, s}{p_a} (A_e p_e + A_r p_r)

Review figure 7 ("7 → 3 bar retract pressure: 58 % less air, 72 % less energy") is
reproduced with the retract pressures read as *absolute* (as eq. 38 says), p_a = 1 bar
and κ = 1.4, for the retract chamber alone (Fig. 7 plots the retract side):

>>> air, energy = retract_reduction(3e5, 7e5, p_atm=1e5)
>>> round(100 * air, 1), round(100 * energy, 1)
(57.1, 72.9)

The review's 58 % and 72 % are these two bars read off the chart to the nearest
integer (42 % and 28 % remain); reading 3 and 7 bar as gauge gives 50 % and 63.5 %,
far from both figures.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from airtank._check import arr, out, pa_check
from airtank.constants import KAPPA_AIR, P_ATM_DEFAULT
from airtank.errors import InputError

__all__ = [
    "cylinder_air",
    "cylinder_energy",
    "energy_consumption_rate",
    "expansion_energy",
    "retract_reduction",
]


def _areas(bore: Any, rod: Any) -> tuple[np.ndarray, np.ndarray]:
    D = arr(bore, "bore", what="bore", unit="m", positive=True)
    d = arr(rod, "rod", what="rod diameter", unit="m", nonnegative=True)
    if np.any(d >= D):
        raise InputError("rod diameter is not smaller than the bore: check --rod and --bore",
                         param="rod")
    Ae = math.pi / 4 * D * D
    return Ae, Ae - math.pi / 4 * d * d


def _supply(p: Any, name: str, pa: np.ndarray) -> np.ndarray:
    pp = arr(p, name, what=f"{name.replace('_', ' ')} pressure", unit="Pa abs", positive=True)
    if np.any(pp < pa):
        raise InputError(f"{name.replace('_', ' ')} pressure is below atmospheric pressure; "
                         "give it as gauge, e.g. '6 bar(g)'", param=name)
    return pp


def cylinder_air(bore: Any, rod: Any, stroke: Any, p_extend: Any, p_retract: Any = None,
                 rate: Any = None, p_atm: Any = P_ATM_DEFAULT, double_acting: bool = True,
                 dead_volume: Any = 0.0) -> dict[str, Any]:
    r"""Free-air consumption of a cylinder, review eq. (36) with the cycles multiplying.

    .. math:: V_{cycle} = \frac{(A_e s + V_0)\, p_e + (A_r s + V_0)\, p_r}{p_a},
              \qquad q = n\, V_{cycle}

    Parameters
    ----------
    bore, rod, stroke : piston diameter, rod diameter and stroke [m]
    p_extend : supply pressure of the extend stroke [Pa abs]
    p_retract : supply pressure of the retract stroke [Pa abs] (default p_extend);
        ignored for a single-acting (spring-return) cylinder
    rate : cycles per second [1/s], optional
    p_atm : atmospheric pressure [Pa abs]
    double_acting : False for a single-acting cylinder (extend stroke only)
    dead_volume : dead volume of each chamber incl. tubing [m³]

    Returns
    -------
    dict with ``free_air_m3`` (per cycle), ``free_air_extend_m3``,
    ``free_air_retract_m3`` and, with ``rate``, ``q_free_m3_s``.

    >>> r = cylinder_air(0.05, 0.02, 0.1, 7e5, 7e5, rate=1.0, p_atm=1e5)
    >>> round(r["free_air_m3"] * 1e3, 4)   # litres per cycle
    2.529
    """
    pa = pa_check(p_atm)
    Ae, Ar = _areas(bore, rod)
    s = arr(stroke, "stroke", what="stroke", unit="m", positive=True)
    V0 = arr(dead_volume, "dead_volume", what="dead volume", unit="m³", nonnegative=True)
    pe = _supply(p_extend, "p_extend", pa)
    ext = (Ae * s + V0) * pe / pa
    if double_acting:
        pr = pe if p_retract is None else _supply(p_retract, "p_retract", pa)
        ret = (Ar * s + V0) * pr / pa
    else:
        ret = np.zeros_like(ext)
    res: dict[str, Any] = {
        "free_air_m3": out(ext + ret),
        "free_air_extend_m3": out(ext),
        "free_air_retract_m3": out(ret),
    }
    if rate is not None:
        n = arr(rate, "rate", what="cycle rate", unit="1/s", nonnegative=True)
        res["q_free_m3_s"] = out(n * (ext + ret))
    return res


def expansion_energy(V: Any, p: Any, p_atm: Any = P_ATM_DEFAULT, kappa: float = KAPPA_AIR) -> Any:
    r"""Review eq. (37): adiabatic expansion work of a gas volume ``V`` at ``p`` to ``p_a`` [J].

    .. math:: E = \frac{\kappa}{\kappa-1} p V \left[1 - (p_a/p)^{(\kappa-1)/\kappa}\right]

    (the technical work of the air that fills ``V`` at ``p`` when it flows through an
    ideal adiabatic expander; the same as :func:`airtank.thermo.energy.expansion_work`).

    Parameters
    ----------
    V : float or array_like
        Volume of the gas [m³].
    p : float or array_like
        Its pressure [Pa abs].
    p_atm : float or array_like
        Pressure it expands to [Pa abs].
    kappa : float
        Ratio of specific heats [-] (1.4 for air).

    Returns
    -------
    float or numpy.ndarray
        Expansion work [J].

    Examples
    --------
    >>> round(expansion_energy(1e-3, 1e5, p_atm=1e5), 12)
    0.0
    """
    from airtank.thermo.energy import expansion_work

    return expansion_work(V, p, p_atm, process="adiabatic", kappa=kappa)


def cylinder_energy(bore: Any, rod: Any, stroke: Any, p_extend: Any, p_retract: Any = None,
                    rate: Any = None, p_atm: Any = P_ATM_DEFAULT, double_acting: bool = True,
                    dead_volume: Any = 0.0, kappa: float = KAPPA_AIR) -> dict[str, Any]:
    """Energy of the compressed air a cylinder takes per cycle (eq. 37 applied to each chamber).

    Parameters
    ----------
    bore, rod, stroke : float or array_like
        Piston diameter, rod diameter and stroke [m].
    p_extend : float or array_like
        Supply pressure of the extend stroke [Pa abs].
    p_retract : float or array_like, optional
        Supply pressure of the retract stroke [Pa abs] (default ``p_extend``).
    rate : float or array_like, optional
        Cycles per second [1/s].
    p_atm : float or array_like
        Atmospheric pressure [Pa abs].
    double_acting : bool
        False for a single-acting (spring-return) cylinder: extend stroke only.
    dead_volume : float or array_like
        Dead volume of each chamber incl. tubing [m³].
    kappa : float
        Ratio of specific heats [-] (1.4 for air).

    Returns
    -------
    dict
        ``E_J`` per cycle [J] (with ``E_extend_J`` and ``E_retract_J``) and, with
        ``rate``, the power ``P_W`` drawn from the receiver [W].

    Examples
    --------
    >>> r = cylinder_energy(0.05, 0.0, 0.1, 7e5, 7e5, p_atm=1e5)
    >>> round(r["E_extend_J"], 3) == round(expansion_energy(math.pi / 4 * 0.05**2 * 0.1, 7e5, 1e5), 3)
    True
    """
    pa = pa_check(p_atm)
    Ae, Ar = _areas(bore, rod)
    s = arr(stroke, "stroke", what="stroke", unit="m", positive=True)
    V0 = arr(dead_volume, "dead_volume", what="dead volume", unit="m³", nonnegative=True)
    pe = _supply(p_extend, "p_extend", pa)
    Ee = np.asarray(expansion_energy(Ae * s + V0, pe, pa, kappa))
    if double_acting:
        pr = pe if p_retract is None else _supply(p_retract, "p_retract", pa)
        Er = np.asarray(expansion_energy(Ar * s + V0, pr, pa, kappa))
    else:
        Er = np.zeros_like(Ee)
    res: dict[str, Any] = {"E_J": out(Ee + Er), "E_extend_J": out(Ee), "E_retract_J": out(Er)}
    if rate is not None:
        n = arr(rate, "rate", what="cycle rate", unit="1/s", nonnegative=True)
        res["P_W"] = out(n * (Ee + Er))
    return res


def energy_consumption_rate(p_r: Any, p_ref: Any = 7e5, p_atm: Any = P_ATM_DEFAULT,
                            kappa: float = KAPPA_AIR) -> Any:
    r"""Review eq. (38): ECR, the energy at retract pressure p_r relative to p_ref [0..1].

    .. math:: ECR = \frac{p_r [1 - (p_a/p_r)^{(\kappa-1)/\kappa}]}
                        {p_{r7} [1 - (p_a/p_{r7})^{(\kappa-1)/\kappa}]}

    (the review multiplies by 100 %; here it is a fraction).

    Parameters
    ----------
    p_r : float or array_like
        Retract supply pressure [Pa abs].
    p_ref : float or array_like
        Reference pressure p_r7 [Pa abs] (the review's 7 bar).
    p_atm : float or array_like
        Atmospheric pressure [Pa abs].
    kappa : float
        Ratio of specific heats [-] (1.4 for air).

    Returns
    -------
    float or numpy.ndarray
        Energy consumption rate ECR [-], a fraction.

    Examples
    --------
    >>> round(energy_consumption_rate(7e5), 12)
    1.0
    """
    pa = pa_check(p_atm)
    pr = _supply(p_r, "p_retract", pa)
    p7 = _supply(p_ref, "p_ref", pa)
    e = (kappa - 1.0) / kappa
    num = pr * (1 - (pa / pr) ** e)
    den = p7 * (1 - (pa / p7) ** e)
    if np.any(den <= 0):
        raise InputError("reference pressure must be above atmospheric pressure", param="p_ref")
    return out(num / den)


def retract_reduction(p_new: Any, p_old: Any, p_atm: Any = P_ATM_DEFAULT,
                      kappa: float = KAPPA_AIR) -> tuple[Any, Any]:
    """Fractional reduction of retract-side air (eq. 36) and energy (eq. 38), p_old → p_new.

    Parameters
    ----------
    p_new, p_old : float or array_like
        New and old retract supply pressures [Pa abs].
    p_atm : float or array_like
        Atmospheric pressure [Pa abs].
    kappa : float
        Ratio of specific heats [-] (1.4 for air).

    Returns
    -------
    air : float or numpy.ndarray
        Fractional reduction of the retract-side free air [-] (review eq. 36).
    energy : float or numpy.ndarray
        Fractional reduction of its energy [-] (review eq. 38).

    Examples
    --------
    >>> a, e = retract_reduction(6e5, 7e5, p_atm=1e5)
    >>> round(a, 4), round(e, 4)
    (0.1429, 0.1948)
    """
    pa = pa_check(p_atm)
    pn = _supply(p_new, "p_retract", pa)
    po = _supply(p_old, "p_ref", pa)
    return out(1 - pn / po), out(1 - np.asarray(energy_consumption_rate(pn, po, pa, kappa)))
