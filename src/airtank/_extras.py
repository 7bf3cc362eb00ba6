"""Optional dependencies ("extras"): one helper that imports an optional package or says,
in one line, which extra to install.

``pip install airtank`` is the light core (the engine, the calculators, the fits, the CLI:
NumPy, SciPy, pint, pydantic, typer, rich, pandas).  The rest comes with extras, declared in
``pyproject.toml`` and named in :data:`EXTRAS`:

========  =========================================  ==========================================
extra     packages                                   for
========  =========================================  ==========================================
report    plotly, Jinja2                             HTML reports, ``plot()``, notebook display
web       FastAPI, uvicorn, python-multipart (+report) ``airtank serve``
sweep     Dask distributed, pyarrow, tqdm            ``airtank sweep``, sweep cases
real      CoolProp                                   real gas outside the fitted EOS's range
excel     openpyxl                                   logs given as Excel workbooks
all       all of the above
========  =========================================  ==========================================

Every import site of an optional package goes through :func:`require`, which returns the
module or raises :class:`MissingExtra` (an :class:`~airtank.errors.AirtankError`, so the
CLI prints it as its one ``error:`` line; also an ``ImportError``, so code that falls back
on a missing package keeps working):

>>> require("math", extra="report").sqrt(4.0)
2.0
>>> try:
...     require("airtank_no_such_package.sub", extra="web", what="the web app")
... except MissingExtra as exc:
...     print(exc)
the web app needs the optional package 'airtank_no_such_package', which is not installed: pip install 'airtank[web]'
"""

from __future__ import annotations

import importlib
from types import ModuleType

from .errors import AirtankError

__all__ = ["EXTRAS", "MissingExtra", "extra_for", "missing_message", "require"]

#: top-level import name → the extra that installs it
EXTRAS: dict[str, str] = {
    "plotly": "report", "jinja2": "report",
    "fastapi": "web", "uvicorn": "web", "multipart": "web", "python_multipart": "web", "starlette": "web",
    "dask": "sweep", "distributed": "sweep", "pyarrow": "sweep", "tqdm": "sweep",
    "CoolProp": "real",
    "openpyxl": "excel",
    "numba": "fast",
    "playwright": "pdf",
}


class MissingExtra(AirtankError, ImportError):
    """An optional package is not installed; the message names the extra that installs it."""


def extra_for(module: str) -> str | None:
    """The extra that installs ``module`` (a dotted import name), or None if it is not optional.

    >>> extra_for("plotly.subplots"), extra_for("numpy")
    ('report', None)
    """
    return EXTRAS.get(module.split(".")[0])


def missing_message(package: str, extra: str | None = None, what: str | None = None) -> str:
    """The one line that says which package is missing and which extra installs it."""
    top = package.split(".")[0]
    extra = extra or extra_for(top) or "all"
    return (f"{what or 'this'} needs the optional package {top!r}, which is not installed: "
            f"pip install 'airtank[{extra}]'")


def require(module: str, extra: str, what: str | None = None, param: str | None = None) -> ModuleType:
    """Import ``module`` (e.g. ``"plotly.subplots"``) or raise :class:`MissingExtra`.

    Parameters
    ----------
    module : str
        Dotted module name to import.
    extra : str
        The extra of airtank that installs it (``report``, ``web``, ``sweep``, ``real``,
        ``excel``, ``fast``).
    what : str, optional
        What needs it, for the message (``"the web app"``, ``"gas='real'"``).
    param : str, optional
        The parameter at fault, as :class:`~airtank.errors.AirtankError` carries it.

    Returns
    -------
    module
        The imported module.
    """
    try:
        return importlib.import_module(module)
    except ModuleNotFoundError as exc:
        missing = exc.name or module
        # only the optional package itself (or one of its parents) missing is "the extra is
        # not installed"; a package that is installed but fails inside is a real error
        if not (module == missing or module.startswith(missing + ".")):
            raise
        raise MissingExtra(missing_message(missing, extra, what), param=param) from None
