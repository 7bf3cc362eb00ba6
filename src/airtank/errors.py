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

    References
    ----------
    The error style of DESIGN.md (one line naming the parameter, the value and the fix).

    Examples
    --------
    >>> err = AirtankError("p0 must be positive", param="p0")
    >>> err.param, err.message
    ('p0', 'p0 must be positive')
    """

    def __init__(self, message: str, param: str | None = None) -> None:
        super().__init__(message)
        self.param = param

    @property
    def message(self) -> str:
        return str(self.args[0]) if self.args else ""


class InputError(AirtankError, ValueError):
    """A user-supplied value is missing, malformed, out of range or inconsistent.

    Also a ``ValueError``.  The CLI prints it as ``error: --PARAM: message`` and exits
    with code 2 (DESIGN.md, error style).

    Parameters
    ----------
    message : str
        What is wrong, with the value, the limit and the fix.
    param : str, optional
        Name of the parameter (API keyword / CLI option without dashes) at fault.

    Examples
    --------
    >>> from airtank.units import pressure
    >>> try:
    ...     pressure("7 bar", "p0")
    ... except InputError as exc:
    ...     print(exc.param)
    p0
    """


class ModelRangeError(AirtankError, ValueError):
    """A request lies outside the validity range of a model (e.g. a gas backend).

    Also a ``ValueError``; the message names the model and its range (DESIGN.md, error
    style).

    Parameters
    ----------
    message : str
        What is wrong, with the value, the limit and the fix.
    param : str, optional
        Name of the parameter (API keyword / CLI option without dashes) at fault.

    Examples
    --------
    >>> issubclass(ModelRangeError, ValueError)
    True
    """


class ConvergenceError(AirtankError, RuntimeError):
    """A numerical method did not converge.

    Also a ``RuntimeError``: not the user's fault, but the message says what to change
    (DESIGN.md, error style).

    Parameters
    ----------
    message : str
        What is wrong, with the value, the limit and the fix.
    param : str, optional
        Name of the parameter (API keyword / CLI option without dashes) at fault.

    Examples
    --------
    >>> str(ConvergenceError("the solver did not converge in 50 steps", param="tol"))
    'the solver did not converge in 50 steps'
    """
