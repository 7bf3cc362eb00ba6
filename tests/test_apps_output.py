"""Result objects of the applications: to_dict is JSON-clean, to_csv and figure carry the same
numbers (issue 7)."""

from __future__ import annotations

import csv
import json

import pytest

from airtank.apps.brake import brake
from airtank.apps.caes import caes
from airtank.apps.recovery import recovery
from airtank.cli._common import to_jsonable
from airtank.errors import InputError


@pytest.fixture(scope="module")
def results():
    b = brake(circuits=[{"name": "s", "reservoir": "40 L", "chambers": "2 L", "p_secondary": "5 bar(g)"}],
              cut_out="8 bar(g)", applications=3)
    r = recovery(bore="32 mm", rod="12 mm", stroke="100 mm", p_extend="6 bar(g)", rate="10/min",
                 tank="0.5 L", mode="collect", cycles=4)
    e = caes(volume="50 L", p_max="10 bar(g)", p_min="2 bar(g)", thermal="isothermal", points=50)
    return {"brake": b, "recovery": r, "caes": e}


def test_to_dict_is_json(results):
    for res in results.values():
        text = json.dumps(to_jsonable(res.to_dict()))
        assert "NaN" not in text and "Infinity" not in text


def test_csv_matches_dict(results, tmp_path):
    b, r, e = results["brake"], results["recovery"], results["caes"]
    b.to_csv(tmp_path / "b.csv")
    rows = list(csv.DictReader(open(tmp_path / "b.csv")))
    assert len(rows) == b.applications["n"] + 1
    assert float(rows[-1]["p_Pa_s"]) == pytest.approx(b.applications["circuits"][0]["p_Pa"][-1], rel=1e-9)
    r.to_csv(tmp_path / "r.csv")
    rows = list(csv.DictReader(open(tmp_path / "r.csv")))
    assert [float(x["p_tank_Pa"]) for x in rows] == pytest.approx(r.cycles["p_tank_Pa"], rel=1e-9)
    e.to_csv(tmp_path / "e.csv")
    rows = list(csv.DictReader(open(tmp_path / "e.csv")))
    assert len(rows) == 50 and float(rows[0]["P_W"]) == pytest.approx(e.series["P_W"][0], rel=1e-9)


def test_figures_and_plots(results, tmp_path):
    b = results["brake"]
    fig = b.figure()
    assert len(fig.data) == 2                       # engine and closed form
    assert list(fig.data[0].y) == pytest.approx(
        [(p - 101325) / 1e5 for p in b.applications["circuits"][0]["p_Pa"]], rel=1e-12)
    for name, res in results.items():
        res.plot(tmp_path / f"{name}.html")
        assert (tmp_path / f"{name}.html").stat().st_size > 1000
    with pytest.raises(InputError, match=r"must end in \.html") as ei:
        b.plot(tmp_path / "b.png")
    assert ei.value.param == "plot"
