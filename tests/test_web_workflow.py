"""The workflow pages of the web app (/workflow/KIND) through the API client: the form made
from each example case file assembles back into the same case, checks and runs through the
case API like the file itself; bad values are 422 naming the key; limits hold."""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from airtank.cases import load_case, run_case
from airtank.web._workflow import DEFAULT_EXAMPLE, WORKFLOW_KINDS
from airtank.web.app import create_app

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def client():
    return TestClient(create_app())


def fields_of(form):
    return [{"path": f["path"], "type": f["type"], "value": f["value"]} for s in form for f in s["fields"]]


@pytest.mark.parametrize("kind", WORKFLOW_KINDS)
def test_form_of_the_example_is_the_case(client, kind):
    r = client.get(f"/api/workflow/{kind}")
    assert r.status_code == 200, r.text
    j = r.json()
    assert j["example"] == DEFAULT_EXAMPLE[kind] and j["examples"][0] == j["example"]
    keys = [f["key"] for s in j["form"] for f in s["fields"]]
    assert keys and all(isinstance(f["value"], str | bool) for s in j["form"] for f in s["fields"])
    r = client.post("/api/workflow/toml", json={"fields": fields_of(j["form"])})
    assert r.status_code == 200, r.text
    original = tomllib.loads((ROOT / "examples" / j["example"]).read_text())
    assert tomllib.loads(r.json()["toml"]) == original        # lossless: form -> TOML -> same case
    assert client.get(f"/workflow/{kind}").status_code == 200


@pytest.mark.parametrize("kind", ["system", "brake", "recovery", "caes", "sweep"])
def test_assembled_case_checks_and_runs_like_the_file(client, kind):
    j = client.get(f"/api/workflow/{kind}").json()
    text = client.post("/api/workflow/toml", json={"fields": fields_of(j["form"])}).json()["toml"]
    r = client.post("/api/case/check", json={"toml": text, "name": j["example"]})
    assert r.status_code == 200 and r.json()["valid"] and r.json()["kind"] == kind
    r = client.post("/api/case/run", json={"toml": text, "name": j["example"]})
    assert r.status_code == 200, r.text
    body = r.json()
    assert body["kind"] == kind and body["summary"]
    for link in ("json", "report", "toml"):
        assert client.get(body["links"][link]).status_code == 200
    if kind == "system":
        direct = run_case(load_case(ROOT / "examples" / j["example"])).to_dict(series=False)["result"]
        assert body["summary"]["cycles_per_hour"] == pytest.approx(direct["cycles_per_hour"], rel=1e-12)


def test_a_bad_value_is_422_naming_the_key(client):
    j = client.get("/api/workflow/system").json()
    fields = fields_of(j["form"])
    for f in fields:
        if f["path"] == ["receiver", "volume"]:
            f["value"] = "2 bar"
    text = client.post("/api/workflow/toml", json={"fields": fields}).json()["toml"]
    r = client.post("/api/case/check", json={"toml": text})
    assert r.status_code == 422
    d = r.json()["detail"][0]
    assert d["param"] == "receiver.volume" and "wrong dimension" in d["msg"]
    # a workflow that names keys inside its table: the page matches the end of the key
    j = client.get("/api/workflow/brake").json()
    fields = fields_of(j["form"])
    for f in fields:
        if f["path"] == ["brake", "circuits", 1, "reservoir"]:
            f["value"] = "30"
    text = client.post("/api/workflow/toml", json={"fields": fields}).json()["toml"]
    r = client.post("/api/case/check", json={"toml": text})
    assert r.status_code == 422 and r.json()["detail"][0]["param"] == "circuits[1].reservoir"


def test_fields_that_cannot_be_read_name_their_key(client):
    r = client.post("/api/workflow/toml", json={"fields": [{"path": ["demand", 0, "schedule"], "type": "array",
                                                             "value": '[["0 h", '}]})
    assert r.status_code == 422 and r.json()["detail"][0]["param"] == "demand[0].schedule"
    r = client.post("/api/workflow/toml", json={"fields": [{"path": ["a", "b"], "type": "str", "value": "x"},
                                                             {"path": ["a", "b", "c"], "type": "str", "value": "y"}]})
    assert r.status_code == 422 and r.json()["detail"][0]["param"] == "a.b.c"
    r = client.post("/api/workflow/toml", json={"fields": [{"path": ["x"], "type": "toml", "value": "[y"}]})
    assert r.status_code == 422 and r.json()["detail"][0]["param"] == "x"


def test_repeated_groups_add_and_remove(client):
    j = client.get("/api/workflow/brake").json()
    fields = [f for f in fields_of(j["form"]) if f["path"][:3] != ["brake", "circuits", 1]]   # removed
    fields = [{**f, "path": [*f["path"][:2], 1, *f["path"][3:]]} if f["path"][:3] == ["brake", "circuits", 2]
              else f for f in fields]
    fields.append({"path": ["brake", "circuits", 2, "name"], "type": "str", "value": "trailer"})   # added
    fields.append({"path": ["brake", "circuits", 2, "reservoir"], "type": "str", "value": "40 L"})
    case = client.post("/api/workflow/toml", json={"fields": fields}).json()["case"]
    assert [c["name"] for c in case["brake"]["circuits"]] == ["primary (rear)", "parking", "trailer"]
    assert case["brake"]["circuits"][1]["service"] is False


def test_load_a_case_file_into_the_form(client):
    text = (ROOT / "examples" / "vehicle-airpod.toml").read_text()
    r = client.post("/api/workflow/form", json={"toml": text, "name": "vehicle-airpod.toml"})
    assert r.status_code == 200 and r.json()["kind"] == "vehicle"
    keys = {f["key"]: f for s in r.json()["form"] for f in s["fields"]}
    assert keys["tank.pressure"]["value"] == "350 bar(g)" and keys["vehicle.rolling_coefficient"]["type"] == "float"
    assert keys["profile.cycle"]["type"] == "array"
    r = client.post("/api/workflow/form", json={"toml": "kind = brake"})
    assert r.status_code == 422 and "not valid TOML" in r.json()["detail"][0]["msg"]


def test_unknown_workflow_and_example(client):
    assert client.get("/api/workflow/nope").status_code == 404
    assert client.get("/workflow/nope").status_code == 404
    r = client.get("/api/workflow/system?example=brake-truck.toml")
    assert r.status_code == 422 and r.json()["detail"][0]["param"] == "example"
    r = client.get("/api/workflow/system?example=system-two-receivers.toml")
    assert r.status_code == 200 and r.json()["example"] == "system-two-receivers.toml"


def test_the_web_limits_hold_for_workflow_cases(client):
    text = (ROOT / "examples" / "sweep-charge-grid.toml").read_text()      # 40,000 cases
    r = client.post("/api/case/check", json={"toml": text})
    assert r.status_code == 422 and r.json()["detail"][0]["param"] == "sweep"
    assert "airtank sweep" in r.json()["detail"][0]["msg"]


def test_every_page_links_to_every_page_and_the_api_is_in_the_schema(client):
    pages = ["/", "/calc", "/fit", "/case", *[f"/workflow/{k}" for k in WORKFLOW_KINDS]]
    for p in pages:
        html = client.get(p).text
        for q in pages:
            assert f'href="{q}"' in html, (p, q)
    paths = client.get("/openapi.json").json()["paths"]
    for p in ("/api/calc", "/api/calc/{group}/{command}", "/api/calc/{command}", "/api/workflow/{kind}",
              "/api/workflow/form", "/api/workflow/toml", "/api/case/check", "/api/case/run"):
        assert p in paths, p
    assert client.get("/api/version").json()["pages"]["system"] == "/workflow/system"
