"""Engineering calculators (issue 3): receiver sizing, energy indicators, leaks, cylinders.

Pure functions on SI floats or NumPy arrays (Pa absolute, m³, s, W, J).  Free-air volumes
and flows are volumes at the atmospheric pressure ``p_atm`` passed to each function (and
the ambient temperature), i.e. FAD-style; convert other reference states at the edges
with :mod:`airtank.units`.
"""
