"""The calculators of the web app (/calc, /api/calc/...) through the API client: the answer is
the CLI's --json answer for the same options, a refused value is a 422 naming the option, and
every calculator command of the CLI has a form."""

from __future__ import annotations

import contextlib
import io
import json

import pytest
from fastapi.testclient import TestClient

from airtank.cli.main import main
from airtank.web.app import create_app


@pytest.fixture(scope="module")
def client():
    return TestClient(create_app())


def cli_json(argv):
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main([*argv, "--json"]) == 0
    return json.loads(out.getvalue())


@pytest.mark.parametrize(("path", "options", "argv"), [
    ("size/general", {"demand": "150 ft^3 FAD", "dp": "1 bar"},
     ["size", "general", "--demand", "150 ft^3 FAD", "--dp", "1 bar"]),
    ("size/loadunload", {"capacity": "10 m3/min FAD", "demand": "6 m3/min FAD", "cycles": "30/h",
                         "p-max": "8 bar(g)", "p_min": "7 bar(g)"},
     ["size", "loadunload", "--capacity", "10 m3/min FAD", "--demand", "6 m3/min FAD", "--cycles", "30/h",
      "--p-max", "8 bar(g)", "--p-min", "7 bar(g)"]),
    ("leak/decay", {"volume": "2 m3", "p_start": "7 bar(g)", "p_end": "6 bar(g)", "duration": "5 min", "n": "1.2"},
     ["leak", "decay", "--volume", "2 m3", "--p-start", "7 bar(g)", "--p-end", "6 bar(g)", "--duration", "5 min",
      "--n", "1.2"]),
    ("energy/usable", {"volume": "50 L", "p_start": "300 bar(g)", "regulated": True, "p_end": "10 bar(g)"},
     ["energy", "usable", "--volume", "50 L", "--p-start", "300 bar(g)", "--regulated", "--p-end", "10 bar(g)"]),
    ("cylinder", {"bore": "50 mm", "rod": "20 mm", "stroke": "200 mm", "p_extend": "6 bar(g)", "rate": "10/min"},
     ["cylinder", "--bore", "50 mm", "--rod", "20 mm", "--stroke", "200 mm", "--p-extend", "6 bar(g)",
      "--rate", "10/min"]),
])
def test_calc_equals_the_cli_json(client, path, options, argv):
    r = client.post(f"/api/calc/{path}", json={"options": options})
    assert r.status_code == 200, r.text
    assert r.json()["result"] == cli_json(argv)
    assert r.json()["command"][0] == "airtank" and r.json()["command"][-1] == "--json"


def test_bare_bar_is_422_naming_the_option(client):
    r = client.post("/api/calc/size/usable", json={"options": {"volume": "1 m3", "p_start": "7 bar",
                                                                "p_end": "5 bar(g)"}})
    assert r.status_code == 422
    d = r.json()["detail"][0]
    assert d["param"] == "p_start" and d["option"] == "--p-start"
    assert d["msg"].startswith("--p-start:") and "7 bar(g)" in d["msg"] and "7 bar(a)" in d["msg"]


def test_click_errors_and_unknown_options_name_the_option(client):
    r = client.post("/api/calc/leak/decay", json={"options": {"n": "abc"}})
    assert r.status_code == 422 and r.json()["detail"][0]["param"] == "n"
    r = client.post("/api/calc/leak/decay", json={"options": {"bogus": "1 m"}})
    assert r.status_code == 422 and r.json()["detail"][0]["param"] == "bogus"
    assert "--volume" in r.json()["detail"][0]["msg"]
    r = client.post("/api/calc/size/general", json={"options": {"dp": "1 bar"}})   # two unknowns
    assert r.status_code == 422 and r.json()["detail"][0]["msg"]
    r = client.post("/api/calc/leak/orifice", json={"options": {"diameter": True}})
    assert r.status_code == 422 and r.json()["detail"][0]["param"] == "diameter"


def test_unknown_calculator_is_404(client):
    assert client.post("/api/calc/size/nope", json={}).status_code == 404
    assert client.post("/api/calc/nope", json={}).status_code == 404
    assert client.post("/api/calc/size", json={}).status_code == 404    # a group is not a command


def test_every_cli_calculator_has_a_form(client):
    cat = client.get("/api/calc").json()
    paths = {c["path"] for c in cat}
    assert {"size/general", "size/dedicated", "size/metered", "size/bridging", "size/cycle", "size/loadunload",
            "size/usable", "leak/decay", "leak/timing", "leak/two-interval", "leak/orifice", "leak/bag",
            "leak/cost", "energy/stored", "energy/usable", "energy/density", "indicators", "savings",
            "cylinder"} <= paths
    general = next(c for c in cat if c["path"] == "size/general")
    names = [o["name"] for o in general["options"]]
    assert names[:3] == ["demand", "dp", "volume"] and "as_json" not in names and "units" not in names
    assert general["options"][0]["example"] == "150 scf"
    decay = next(c for c in cat if c["path"] == "leak/decay")
    assert next(o for o in decay["options"] if o["name"] == "n")["default"] == "1.0"
    page = client.get("/calc").text
    for c in cat:
        assert f'id="calc-{c["id"]}"' in page
    assert 'name="p_start"' in page and "Lowest acceptable pressure" in page
    for href in ("/", "/calc", "/fit", "/case", "/workflow/system"):
        assert f'href="{href}"' in page


def test_the_clis_table_comes_along_in_si_or_imperial(client):
    r = client.post("/api/calc/size/general", json={"options": {"demand": "150 ft^3 FAD", "dp": "1 bar"}})
    assert "4.3038 m³ (4303.8 L)" in r.json()["text"]
    r = client.post("/api/calc/size/general", json={"options": {"demand": "150 ft^3 FAD", "dp": "1 bar"},
                                                     "units": "imperial"})
    assert "ft³" in r.json()["text"] and r.json()["result"]["V_m3"] == pytest.approx(4.3038, rel=1e-4)
