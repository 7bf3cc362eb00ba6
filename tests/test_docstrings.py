"""Docstring coverage of the public names, held by a ratchet.

docs/_scripts/docstrings.py checks each public function and class for the numpydoc sections
(parameters, units in brackets, returns, the review's equation or the source, an example that
runs as a doctest; the examples themselves run in ``make test`` through ``--doctest-modules``).
tests/docstring_baseline.txt lists the names still lacking sections, and it may only shrink:
a new public name comes with a complete docstring, a name may not lose a section, and an entry
that is no longer needed must be removed (``python docs/_scripts/docstrings.py --update``
rewrites the file after a merge; review its diff: lines may only go away or lose words).
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _checker():
    spec = importlib.util.spec_from_file_location("_airtank_docstrings", ROOT / "docs" / "_scripts" / "docstrings.py")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod
    spec.loader.exec_module(mod)
    return mod


@pytest.fixture(scope="module")
def checked():
    mod = _checker()
    cov, constants = mod.coverage()
    print("\n" + mod.report(cov, constants))
    return mod, cov


def test_no_docstring_regresses(checked):
    mod, cov = checked
    base = mod.read_baseline()
    worse = {name: sorted(set(m) - base.get(name, set())) for name, m in cov.items()}
    worse = {k: v for k, v in worse.items() if v}
    assert not worse, (
        "public names whose docstrings lack numpydoc sections not in tests/docstring_baseline.txt "
        f"(write them; see docs/_scripts/docstrings.py for what each check wants): {worse}")


def test_baseline_only_shrinks(checked):
    mod, cov = checked
    stale = {name: sorted(lack - set(cov.get(name, ())))  # a name that is gone: all stale
             for name, lack in mod.read_baseline().items()}
    stale = {k: v for k, v in stale.items() if v}
    assert not stale, (
        "tests/docstring_baseline.txt lists sections that are now written (or names that are gone): "
        f"remove them (python docs/_scripts/docstrings.py --update): {stale}")


def test_checker_reads_numpydoc():
    """The checker against docstrings written for the purpose (not the project's own)."""
    mod = _checker()

    def good(p: float, n: int = 1) -> float:
        """Pressure ratio, review eq. (5).

        Parameters
        ----------
        p : float
            Pressure [Pa].
        n : int
            Count.

        Returns
        -------
        float
            The ratio [-].

        Examples
        --------
        >>> 1
        1
        """
        return p

    def bad(p: float, q: float) -> float:
        """Something.

        Parameters
        ----------
        p : float
            Pressure, no unit.
        """
        return p

    assert mod.missing(good) == []
    assert mod.missing(bad) == ["parameters", "units", "returns", "reference", "example"]
