"""Issue 15, deliverable 5: every example the web app offers runs within its limits — each
workflow example case (``/api/workflow/{kind}``) runs through ``/api/case/run``, and every
calculator of the catalogue (``/api/calc``) runs with its example values alone."""

from __future__ import annotations

import pytest
from fastapi.testclient import TestClient

from airtank.web._workflow import WORKFLOW_KINDS, examples_for
from airtank.web.app import create_app

OFFERED = [(k, name) for k in WORKFLOW_KINDS for name in examples_for(k)]


@pytest.fixture(scope="module")
def client():
    app = create_app(workers=2)
    yield TestClient(app)
    app.state.pool.close()


def test_every_workflow_offers_an_example(client):
    for kind in WORKFLOW_KINDS:
        r = client.get(f"/api/workflow/{kind}")
        assert r.status_code == 200 and r.json()["examples"], kind
        assert set(r.json()["examples"]) == set(examples_for(kind))
    assert "sweep-charge-grid.toml" not in examples_for("sweep")  # 40 000 cases: more than the app runs


@pytest.mark.parametrize("kind,name", OFFERED)
def test_every_offered_example_runs_within_the_limits(client, kind, name):
    r = client.get(f"/api/workflow/{kind}", params={"example": name})
    assert r.status_code == 200, r.text
    text = r.json()["toml"]
    assert client.post("/api/case/check", json={"toml": text, "name": name}).status_code == 200
    r = client.post("/api/case/run", json={"toml": text, "name": name})
    assert r.status_code == 200, r.text
    assert r.json()["kind"] == kind and r.json()["links"]["report"]


def _calcs():
    from airtank.web._calc import catalogue

    return [c["path"] for c in catalogue()]


@pytest.mark.parametrize("path", _calcs())
def test_every_calculator_runs_with_its_example_values(client, path):
    entry = next(c for c in client.get("/api/calc").json() if c["path"] == path)
    example = {o["name"]: o["example"] for o in entry["options"] if o["example"] is not None}
    assert example and example == entry["example"]
    r = client.post(f"/api/calc/{path}", json={"options": example})
    assert r.status_code == 200, r.text
    assert r.json()["result"] and r.json()["text"]
