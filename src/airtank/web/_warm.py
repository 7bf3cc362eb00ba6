"""Imported by the fork server of the web app's workers (:mod:`airtank.web._pool`): one small
run, fit-free, so that the unit registry, the engine, the report and plotly are loaded once
and every worker forked from the server starts warm (a first run then takes its own time,
not a second of imports against the run's time limit)."""

from __future__ import annotations


def _warm() -> None:
    try:
        from ._jobs import run_engine

        run_engine({"kind": "discharge", "model": {"gas": "ideal", "thermal": "isothermal", "points": 20},
                    "tank": {"volume": "1 L", "p0": "2 bar(a)"},
                    "discharge": {"outlet": "C=0.1 dm3/(s*bar), b=0.5", "back": "1 bar(a)"}}, 10**8)
    except Exception:  # pragma: no cover - warming is an optimisation only
        pass


_warm()
