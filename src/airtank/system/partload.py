"""Part-load laws of compressor controls: the one definition the simulation and the
compressor calculator (:mod:`airtank.system.calculator`) share.

Every control is described by two curves in the compressor's own data (no hidden
efficiency model):

* delivery vs receiver pressure, piecewise linear (``Compressor.flow_curve``), and
* power vs delivery, piecewise linear (``Compressor.power_points``),

plus, for the controls that unload, the unloaded power and the sump blow-down time.
Where a data sheet does not give the part-load points, the defaults below are used.  They
are *typical* values of the part-load figures in the US DOE / Compressed Air Challenge
sourcebook "Improving Compressed Air System Performance" (3rd ed., 2016, the fact sheet on
compressor controls and its part-load power figure for lubricant-injected rotary screw
compressors), which are also the default curves of the DOE's AIRMaster+/MEASUR
compressed-air assessment: read from those figures, not from a given machine, so they
carry an uncertainty of about +-5 points of full-load power.  Give the machine's CAGI data
sheet points (``power_curve``, ``min_flow``, ``power_at_min_flow``) when you have them.

=========================  =============================================  ==============
control                    default part-load curve (C = flow / rated)     turndown
=========================  =============================================  ==============
``start_stop``             P = C P_fl on average (motor off between runs)  0
``load_unload``            loaded P_fl, unloaded P_nl (default 25 % of     0
                           P_fl; sourcebook: 15-35 %); the average
                           depends on the storage through the cycle and
                           the blow-down (see :func:`blowdown_energy`)
``modulation``             P/P_fl = 0.70 + 0.30 C down to C = 0.40,        0.40
``modulation_unload``      then load/unload (the sourcebook's inlet
                           modulation line, 70 % power at no flow)
``variable_displacement``  P/P_fl = 0.25 + 0.75 C down to C = 0.50         0.50
                           (62.5 % power at half capacity: turn, spiral or
                           poppet valves), then load/unload
``vsd``                    from the data sheet (``min_flow``,              data sheet
                           ``power_at_min_flow``, ``power_curve``)
``centrifugal``            inlet guide vanes: P/P_fl = 0.50 + 0.50 C down  0.70 (surge)
                           to the surge line at C = 0.70 (85 % power);
                           below it the blow-off valve vents the excess at
                           constant power; unloads at the cut-out
=========================  =============================================  ==============

>>> round(partload_defaults("modulation_unload", 100.0)[1], 6)   # power at the 40 % unload point
82.0
>>> blowdown_energy(10.0, 5.0, 20.0), blowdown_energy(10.0, 40.0, 20.0)  # J: ramp 10 W -> 0 over 20 s
(43.75, 100.0)
"""

from __future__ import annotations

__all__ = ["PARTLOAD", "blowdown_energy", "partload_defaults"]

#: control -> (turndown flow fraction, power fraction at no flow of the straight part-load
#: line, power fraction at full flow) -- the lines of the table in the module docstring
PARTLOAD: dict[str, tuple[float, float]] = {
    "modulation": (0.40, 0.70),
    "modulation_unload": (0.40, 0.70),
    "variable_displacement": (0.50, 0.25),
    "centrifugal": (0.70, 0.50),
}


def partload_defaults(control: str, power_loaded: float) -> tuple[float, float]:
    """(turndown flow fraction, power at the turndown point [W]) of a control's default
    part-load line ``P = P_fl (a + (1 - a) C)`` (see the table above)."""
    c_min, a = PARTLOAD[control]
    return c_min, power_loaded * (a + (1.0 - a) * c_min)


def blowdown_energy(dP: float, tau: float, tb: float) -> float:
    """Energy above the unloaded power spent while the sump blows down [J].

    After unloading the power falls linearly from the loaded value to the unloaded one
    over the blow-down time ``tb``; ``dP`` is that difference [W], ``tau`` the time spent
    unloaded [s] (reloading interrupts the ramp).  ``dP (tau - tau^2 / (2 tb))`` while
    ``tau < tb``, else ``dP tb / 2``.
    """
    if tb <= 0.0 or dP <= 0.0:
        return 0.0
    if tau < tb:
        return dP * (tau - tau * tau / (2.0 * tb))
    return dP * tb / 2.0
