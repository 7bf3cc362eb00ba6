"""Error hierarchy of airtank.

Every error a user can cause is an :class:`InputError` (also a ``ValueError``); a request
outside the validity range of a model is a :class:`ModelRangeError`; a numerical method
that fails is a :class:`ConvergenceError` (also a ``RuntimeError``).  Each carries the
name of the offending parameter (``param``) so that the CLI can print
``error: --p0: ...`` and the web app can point at the field.

>>> try:
...     raise InputError("volume must be positive, got -1 m3", param="volume")
... except ValueError as exc:
...     print(exc.param, "|", exc)
volume | volume must be positive, got -1 m3
"""

from __future__ import annotations

__all__ = ["AirtankError", "ConvergenceError", "InputError", "ModelRangeError"]


class AirtankError(Exception):
    """Base class of all airtank errors.

    Parameters
    ----------
    message : str
        What is wrong, with the value, the limit and the fix.
    param : str, optional
        Name of the parameter (API keyword / CLI option without dashes) at fault.
    """

    def __init__(self, message: str, param: str | None = None) -> None:
        super().__init__(message)
        self.param = param

    @property
    def message(self) -> str:
        return str(self.args[0]) if self.args else ""


class InputError(AirtankError, ValueError):
    """A user-supplied value is missing, malformed, out of range or inconsistent."""


class ModelRangeError(AirtankError, ValueError):
    """A request lies outside the validity range of a model (e.g. a gas backend)."""


class ConvergenceError(AirtankError, RuntimeError):
    """A numerical method did not converge."""
