"""The web app's JSON API through its client: runs equal the engine, bad input is 422 with
the case key, downloads, case files in and out, limits."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from airtank import discharge
from airtank.web.app import MAX_BODY, create_app

ROOT = Path(__file__).resolve().parents[1]

CASE = {"kind": "discharge", "model": {"gas": "ideal", "thermal": "isothermal"},
        "tank": {"volume": "50 L", "p0": "10 bar(a)"},
        "discharge": {"outlet": "C=1 dm3/(s*bar), b=0.5", "back": "1 bar(a)", "until": "2 bar(a)"}}


@pytest.fixture(scope="module")
def client():
    app = create_app()
    return TestClient(app, headers={"X-Airtank-Token": app.state.token})  # as the fit page sends it


@pytest.fixture(scope="module")
def ran(client):
    r = client.post("/api/run", json=CASE)
    assert r.status_code == 200, r.text
    return r.json()


def test_page_and_assets_are_local(client):
    r = client.get("/")
    assert r.status_code == 200 and "text/html" in r.headers["content-type"]
    page = r.text
    assert 'id="case-form"' in page
    import re

    srcs = re.findall(r'(?:src|href)="([^"]+)"', page)
    assert srcs and all(s.startswith("/") for s in srcs), srcs   # nothing from a CDN
    for s in srcs:
        if s.startswith("/static/") or s.startswith("/vendor/"):
            assert client.get(s).status_code == 200, s
    js = client.get("/vendor/plotly.min.js")
    import plotly

    assert js.content == (Path(plotly.__file__).parent / "package_data" / "plotly.min.js").read_bytes()
    assert "javascript" in js.headers["content-type"]


def test_run_equals_the_engine(ran):
    direct = discharge(p0="10 bar(a)", until="2 bar(a)", back="1 bar(a)", outlet="C=1 dm3/(s*bar), b=0.5",
                       volume="50 L", thermal="isothermal", gas="ideal",
                       points=400)   # the case schema's model.points default (the engine's is 250)
    st = ran["result"]["steps"][0]
    assert st["time_s"] == direct.time_s
    assert st["series"]["p_Pa"] == direct.to_dict()["series"]["p_Pa"]
    assert st["phases"] == direct.to_dict()["phases"] and st["phases"][0]["regime"] == "choked"
    fig = ran["figure"]
    assert fig["data"] and fig["layout"]
    y = fig["data"][0]["y"]
    if isinstance(y, dict):            # plotly >= 6 sends typed arrays (base64), Plotly.js reads them
        import base64

        import numpy as np

        y = np.frombuffer(base64.b64decode(y["bdata"]), dtype=y["dtype"])
    assert y[0] == pytest.approx(10.0) and y[-1] == pytest.approx(2.0)   # bar(a) on the plot


def test_downloads(client, ran):
    links = ran["links"]
    j = client.get(links["json"])
    assert j.status_code == 200 and j.json()["result"]["steps"][0]["time_s"] == ran["result"]["steps"][0]["time_s"]
    c = client.get(links["csv"])
    assert c.status_code == 200 and c.headers["content-type"].startswith("text/csv")
    lines = c.text.splitlines()
    assert lines[0].startswith("step,t_s,") and len(lines) == len(ran["result"]["steps"][0]["series"]["t_s"]) + 1
    h = client.get(links["report"])
    assert h.status_code == 200 and 'id="plot-0"' in h.text and "<script src" not in h.text
    t = client.get(links["toml"])
    assert tomllib.loads(t.text)["tank"] == CASE["tank"]
    assert client.get("/api/runs/nope/results.json").status_code == 404
    assert client.get("/api/runs/nope/report.html").json()["detail"][0]["param"] == "run_id"


@pytest.mark.parametrize(("patch", "param", "match"), [
    ({"tank": {"volume": "50 L", "p0": "7 bar"}}, "tank.p0", "does not say gauge or absolute"),
    ({"tank": {"volume": 50, "p0": "7 bar(g)"}}, "tank.volume", "string with its unit"),
    ({"tank": {"volume": "50 L", "p0": "7 bar(g)", "colour": "red"}}, "tank.colour", "unknown key"),
    ({"discharge": {"outlet": "d=3 mm, cd=0.8", "back": "12 bar(a)"}}, "discharge.back", "not below the tank pressure"),
    ({"discharge": {"outlet": "q=3"}}, "discharge.outlet", "unknown key 'q'"),
    ({"model": {"points": 10**6}}, "model.points", "less than or equal to 5000"),
    ({"kind": "vehicle"}, "kind", ""),
])
def test_bad_input_is_422_with_the_key(client, patch, param, match):
    r = client.post("/api/run", json={**CASE, **patch})
    assert r.status_code == 422, r.text
    d = r.json()["detail"][0]
    assert d["param"] == param
    assert match in d["msg"]


def test_malformed_json_and_body_limit(client):
    r = client.post("/api/run", content=b"{not json", headers={"content-type": "application/json"})
    assert r.status_code == 422 and r.json()["detail"][0]["param"] == "body"
    big = json.dumps({**CASE, "title": "x" * (MAX_BODY + 10)})
    r = client.post("/api/run", content=big, headers={"content-type": "application/json"})
    assert r.status_code == 413


def test_validate_lists_every_bad_field(client):
    bad = {**CASE, "tank": {"volume": "50", "p0": "7 bar", "T0": "20"},
           "discharge": {"outlet": "d=3 mm", "until": "2 bar(a)"}}
    r = client.post("/api/validate", json=bad)
    assert r.status_code == 200
    d = r.json()
    assert d["valid"] is False
    assert {e["param"] for e in d["errors"]} == {"tank.volume", "tank.p0", "tank.T0", "discharge.outlet"}
    ok = client.post("/api/validate", json=CASE).json()
    assert ok["valid"] and ok["plan"]["steps"][0]["function"] == "airtank.discharge"


def test_case_toml_round_trip_and_load(client):
    t = client.post("/api/case/toml", json=CASE)
    assert t.status_code == 200
    assert tomllib.loads(t.text) == CASE
    back = client.post("/api/case/parse", json={"toml": t.text})
    assert back.status_code == 200 and back.json()["case"] == CASE
    demo = client.post("/api/case/parse", json={"toml": (ROOT / "examples" / "demo.toml").read_text()})
    assert demo.json()["case"]["kind"] == "sequence"
    bad = client.post("/api/case/parse", json={"toml": 'kind = "discharge"\n[tank]\nvolume = "5 L"\np0 = "7 bar"\n'})
    assert bad.status_code == 422 and bad.json()["detail"][0]["param"] == "tank.p0"
    assert "case.toml:4:" in bad.json()["detail"][0]["msg"]
    sysc = client.post("/api/case/parse", json={"toml": (ROOT / "examples" / "system-plant.toml").read_text()})
    assert sysc.status_code == 422 and sysc.json()["detail"][0]["param"] == "kind"


def test_sequence_runs_through_the_api(client):
    from airtank.cases._toml import parse_toml

    demo = parse_toml((ROOT / "examples" / "demo.toml").read_text())
    demo["model"]["gas"] = "ideal"
    r = client.post("/api/run", json=demo)
    assert r.status_code == 200, r.text
    steps = r.json()["result"]["steps"]
    assert [s["name"] for s in steps] == ["fill", "blow-down"]
    assert steps[1]["series"]["p_Pa"][0] == pytest.approx(steps[0]["final"]["p_Pa"], rel=1e-12)


def test_openapi_schema_documents_the_api(client):
    spec = client.get("/openapi.json").json()
    for path in ("/api/run", "/api/validate", "/api/case/toml", "/api/case/parse", "/api/version"):
        assert path in spec["paths"]
    body = spec["paths"]["/api/run"]["post"]["requestBody"]["content"]["application/json"]["schema"]
    assert body["$ref"].endswith("/EngineCaseIn")
    assert "422" in spec["paths"]["/api/run"]["post"]["responses"]
    assert client.get("/api/version").json()["kinds"][:5] == ["discharge", "charge", "charge-discharge",
                                                              "transfer", "sequence"]


def test_airtank_serve_starts_the_app_on_loopback():
    import subprocess
    import sys
    import time

    import httpx

    from airtank.web._testing import free_port

    port = free_port()
    proc = subprocess.Popen([sys.executable, "-m", "airtank", "serve", "--port", str(port)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        t0 = time.monotonic()
        while True:
            try:
                r = httpx.get(f"http://127.0.0.1:{port}/api/version", timeout=1.0)
                break
            except httpx.TransportError:
                assert proc.poll() is None, proc.stdout.read() if proc.stdout else ""
                assert time.monotonic() - t0 < 30, "airtank serve did not start"
                time.sleep(0.2)
        assert r.status_code == 200 and "discharge" in r.json()["kinds"]
        assert httpx.get(f"http://127.0.0.1:{port}/").status_code == 200
    finally:
        proc.terminate()
        proc.wait(10)


def test_serve_refuses_a_bad_port(capsys):
    from airtank.cli.main import main

    assert main(["serve", "--port", "70000"]) == 2
    err = capsys.readouterr().err
    assert "--port" in err and "65535" in err and err.count("\n") == 1


def test_fit_a_log_upload_equals_the_measure_workflow(client):
    import io
    import json as _json

    from airtank.measure.flow import fit_flow
    from airtank.measure.log import read_log

    path = ROOT / "examples" / "logs" / "discharge_isothermal.csv"
    r = client.post("/api/fit/flow", files={"log": ("d.csv", path.read_bytes(), "text/csv")},
                    data={"volume": "10 L"})
    assert r.status_code == 200, r.text
    got = r.json()["result"]
    ref = fit_flow(read_log(io.StringIO(path.read_text())), "10 L").to_dict(series=False)
    assert got["C_m3_s_Pa"] == ref["C_m3_s_Pa"] and got["b"] == ref["b"]
    truth = _json.loads((ROOT / "examples" / "logs" / "truth.json").read_text())["discharge_isothermal"]
    lo, hi = got["C_m3_s_Pa_ci"]
    assert lo < truth["C_m3_s_Pa"] < hi                    # the log was made with C = 1.2 dm3/(s bar)
    assert r.json()["figure"]["data"]


@pytest.mark.parametrize(("files", "data", "param"), [
    ({"log": ("x.csv", b"\xff\xfe\x00garbage", "text/csv")}, {"volume": "10 L"}, "log"),
    ({"log": ("x.csv", b"t,p\n0,1\n1,2\n", "text/csv")}, {"volume": "10 L"}, "log"),
    (None, {"volume": "10 L", "back": "7 bar"}, "back"),
    (None, {"volume": "10"}, "volume"),
    (None, {"volume": "10 L", "thermal": "cold"}, "thermal"),
])
def test_fit_bad_input_is_422_with_the_field(client, files, data, param):
    path = ROOT / "examples" / "logs" / "discharge_isothermal.csv"
    files = files or {"log": ("d.csv", path.read_bytes(), "text/csv")}
    r = client.post("/api/fit/flow", files=files, data=data)
    assert r.status_code == 422, r.text
    assert r.json()["detail"][0]["param"] == param


def test_fit_upload_size_limit(client):
    from airtank.web.app import MAX_UPLOAD

    big = b"t [s],p [bar(g)]\n" + b"0,1\n" * (MAX_UPLOAD // 4 + 10)
    r = client.post("/api/fit/flow", files={"log": ("big.csv", big, "text/csv")}, data={"volume": "10 L"})
    assert r.status_code == 413


def test_run_any_case_file_through_the_api(client):
    from airtank.cases import run_case

    src = (ROOT / "examples" / "case-transfer.toml").read_text()
    r = client.post("/api/case/run", json={"toml": src, "name": "case-transfer.toml"})
    assert r.status_code == 200, r.text
    d = r.json()
    assert d["kind"] == "transfer"
    got = client.get(d["links"]["json"]).json()["result"]["steps"][0]["time_s"]
    assert got == run_case(ROOT / "examples" / "case-transfer.toml").result.steps[0].result.time_s
    rep = client.get(d["links"]["report"] + "?inline=true")
    assert rep.headers["content-disposition"].startswith("inline") and 'id="plot-0"' in rep.text
    assert client.get(d["links"]["toml"]).text == src            # the file as written
    bad = client.post("/api/case/run", json={"toml": src.replace('"10 L"', '"10"'), "name": "t.toml"})
    assert bad.status_code == 422
    assert bad.json()["detail"][0]["param"] == "tank.volume" and "t.toml:" in bad.json()["detail"][0]["msg"]


def test_web_refuses_long_runs_before_starting_them(client):
    sweep = (ROOT / "examples" / "sweep-charge-grid.toml").read_text()     # 40 000 cases
    r = client.post("/api/case/run", json={"toml": sweep})
    assert r.status_code == 422 and r.json()["detail"][0]["param"] == "sweep"
    year = (ROOT / "examples" / "system-plant.toml").read_text()
    import re

    year = re.sub(r'duration = "[^"]*"', 'duration = "2 a"', year)
    year = re.sub(r'output_step = "[^"]*"', 'output_step = "1 s"', year)
    r = client.post("/api/case/run", json={"toml": year})
    assert r.status_code == 422 and r.json()["detail"][0]["param"] == "simulation.duration", r.text
