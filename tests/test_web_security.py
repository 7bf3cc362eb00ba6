"""Issue 15: every reproduction of the attack on ``airtank serve`` fails safely — 4xx, no file
read or written, no markup reflected — and the browser-facing headers are on every response."""

from __future__ import annotations

import io
import json
import socket
import threading
import time
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from airtank.web._guard import MAX_DEPTH, check_data, check_depth, host_ok
from airtank.web.app import MAX_BODY, create_app

ROOT = Path(__file__).resolve().parents[1]
LOG = ROOT / "examples" / "logs" / "discharge_isothermal.csv"

ENGINE = {"kind": "discharge", "model": {"gas": "ideal", "thermal": "isothermal"},
          "tank": {"volume": "50 L", "p0": "10 bar(a)"},
          "discharge": {"outlet": "C=1 dm3/(s*bar), b=0.5", "back": "1 bar(a)", "until": "2 bar(a)"}}
TOML = ('kind = "discharge"\n[model]\ngas = "ideal"\nthermal = "isothermal"\n[tank]\nvolume = "50 L"\n'
        'p0 = "10 bar(a)"\n[discharge]\noutlet = "C=1 dm3/(s*bar), b=0.5"\nback = "1 bar(a)"\nuntil = "2 bar(a)"\n')
PORT = 8765


@pytest.fixture(scope="module")
def client():
    return TestClient(create_app(), raise_server_exceptions=False)


@pytest.fixture(scope="module")
def served():
    """The app as ``airtank serve`` builds it (a port: Host checked with it, uploads need the token)."""
    app = create_app(port=PORT)
    return TestClient(app, base_url=f"http://127.0.0.1:{PORT}", raise_server_exceptions=False)


def _patch(case: dict, table: str, key: str, value: str) -> dict:
    out = json.loads(json.dumps(case))
    out.setdefault(table, {})[key] = value
    return out


# --- no 5xx: unbalanced brackets, deep nesting, long strings, .xlsx -----------------

BRACKETS = [("tank", "volume", "10 ("), ("tank", "volume", "10 l/(s"), ("discharge", "t_max", "10 ("),
            ("model", "h_out", "10 W/(m2*K"), ("discharge", "outlet", "d=3 mm, cd=(0.8")]


@pytest.mark.parametrize("table,key,value", BRACKETS)
@pytest.mark.parametrize("endpoint", ["/api/validate", "/api/run", "/api/case/toml"])
def test_an_unbalanced_bracket_is_a_422_naming_the_key(client, endpoint, table, key, value):
    if table == "model" and key == "h_out":
        case = _patch(_patch(ENGINE, "model", "thermal", "heat-transfer"), "model", "h_out", value)
    else:
        case = _patch(ENGINE, table, key, value)
    r = client.post(endpoint, json=case)
    assert r.status_code == 422, r.text
    d = r.json()["detail"][0]
    assert d["param"] == f"{table}.{key}" and "unbalanced" in d["msg"]


@pytest.mark.parametrize("endpoint", ["/api/case/run", "/api/case/check"])
@pytest.mark.parametrize("line", ['volume = "10 ("', 'volume = "10 l/(s"'])
def test_an_unbalanced_bracket_in_a_case_file_is_a_422(client, endpoint, line):
    r = client.post(endpoint, json={"toml": TOML.replace('volume = "50 L"', line)})
    assert r.status_code == 422 and r.json()["detail"][0]["param"] == "tank.volume", r.text


def test_an_unbalanced_bracket_in_a_system_duration_is_a_422(client):
    text = (ROOT / "examples" / "system-plant.toml").read_text(encoding="utf-8")
    assert 'duration = "7 d"' in text
    text = text.replace('duration = "7 d"', 'duration = "1 (d"')
    r = client.post("/api/case/check", json={"toml": text})
    assert r.status_code == 422 and r.json()["detail"][0]["param"] == "simulation.duration", r.text


def test_an_unbalanced_bracket_in_the_fit_form_and_a_calculator_is_a_422(client):
    r = client.post("/api/fit/flow", files={"log": ("d.csv", LOG.read_bytes(), "text/csv")},
                    data={"volume": "10 (", "back": "1 bar(a)"})
    assert r.status_code == 422 and r.json()["detail"][0]["param"] == "volume", r.text
    r = client.post("/api/calc/size/general", json={"options": {"demand": "150 (scf", "dp": "1 bar"}})
    assert r.status_code == 422 and r.json()["detail"][0]["param"] == "demand", r.text


@pytest.mark.parametrize("depth", [400, 1000])
def test_deeply_nested_documents_are_a_422_not_a_recursion_error(client, depth):
    r = client.post("/api/validate", content=b"[" * depth + b"]" * depth,
                    headers={"content-type": "application/json"})
    assert r.status_code == 422, r.text
    deep = '{"kind": "discharge", ' + '"a": {' * depth + "}" * depth + "}"
    r = client.post("/api/case/toml", content=deep, headers={"content-type": "application/json"})
    assert r.status_code == 422, r.text
    for toml in ("x = " + "[" * depth + "]" * depth, "x = " + "{a = " * depth + "1" + "}" * depth,
                 "kind = 'discharge'\n" + ".".join(["a"] * depth) + " = 1\n"):
        for ep in ("/api/case/check", "/api/case/run", "/api/case/parse", "/api/workflow/form"):
            r = client.post(ep, json={"toml": toml})
            assert r.status_code == 422, (ep, r.text)
    r = client.post("/api/workflow/toml", json={"fields": [{"path": ["x"], "type": "toml",
                                                             "value": "x = " + "[" * depth + "]" * depth}]})
    assert r.status_code == 422, r.text


def test_the_bounds_before_parsing():
    assert check_depth(b'{"a": "[[[[[[", "b": [[[]]]}') == 4
    with pytest.raises(Exception, match="nested more than"):
        check_data(json.loads("[" * (MAX_DEPTH + 2) + "]" * (MAX_DEPTH + 2)))
    with pytest.raises(Exception, match="longer than"):
        check_data({"tank": {"volume": "1" * 20_000}})
    check_data({"title": "a title (with an open bracket", "tank": {"volume": "(10) L"}})  # free text is text


def test_a_long_value_is_a_422(client):
    r = client.post("/api/validate", json=_patch(ENGINE, "tank", "volume", "5" * 50_000 + " L"))
    assert r.status_code == 422 and r.json()["detail"][0]["param"] == "tank.volume", r.text


def test_an_xlsx_log_fits_as_on_the_cli(client):
    openpyxl = pytest.importorskip("openpyxl")
    import csv

    rows = list(csv.reader(io.StringIO(LOG.read_text(encoding="utf-8"))))
    rows = [r for r in rows if r and not r[0].startswith("#")]
    wb = openpyxl.Workbook()
    ws = wb.active
    ws.append(rows[0])
    for r in rows[1:]:
        ws.append([float(x) for x in r])
    buf = io.BytesIO()
    wb.save(buf)
    form = {"volume": "10 L"}
    a = client.post("/api/fit/flow", files={"log": ("log.xlsx", buf.getvalue())}, data=form)
    b = client.post("/api/fit/flow", files={"log": ("log.csv", LOG.read_bytes(), "text/csv")}, data=form)
    assert a.status_code == 200 and b.status_code == 200, a.text
    # the same record in two formats: the same fit (to the CSV's decimals)
    assert a.json()["result"]["C_dm3_s_bar"] == pytest.approx(b.json()["result"]["C_dm3_s_bar"], rel=1e-9)
    bad = client.post("/api/fit/flow", files={"log": ("log.xlsx", b"PK\x03\x04 not a workbook")}, data=form)
    assert bad.status_code == 422 and bad.json()["detail"][0]["param"] == "log", bad.text
    bin_ = client.post("/api/fit/flow", files={"log": ("log.csv", b"\xff\xfe\x00binary")}, data=form)
    assert bin_.status_code == 422, bin_.text


def test_the_connection_is_kept_after_a_refusal(served):
    for _ in range(3):  # 4xx, never a 500 that drops the kept-alive connection
        assert served.post("/api/validate", json=_patch(ENGINE, "tank", "volume", "10 (")).status_code == 422
    assert served.get("/api/version").status_code == 200


# --- browser-facing hardening --------------------------------------------------------

def test_markup_in_a_path_is_escaped(client):
    r = client.get("/workflow/<svg onload=alert(1)>")
    assert r.status_code == 404
    assert "<svg" not in r.text and "&lt;svg onload=alert(1)&gt;" in r.text


@pytest.mark.parametrize("path", ["/", "/calc", "/fit", "/case", "/workflow/system", "/api/version",
                                  "/openapi.json", "/workflow/nothing"])
def test_every_response_carries_the_security_headers(client, path):
    r = client.get(path)
    csp = dict(([*d.split(" ", 1), ""])[:2] for d in r.headers["content-security-policy"].split("; "))
    assert csp["script-src"] == "'self'" and csp["default-src"] == "'self'"  # no inline script, no eval
    assert "unsafe-inline" not in csp["style-src"] and "unsafe-inline" not in csp["style-src-elem"]
    assert csp["frame-ancestors"] == "'none'" and csp["object-src"] == "'none'"
    assert r.headers["x-content-type-options"] == "nosniff"
    assert r.headers["x-frame-options"] == "DENY"
    assert r.headers["referrer-policy"] == "no-referrer"


@pytest.mark.parametrize("host", ["evil.example", f"evil.example:{PORT}", "127.0.0.1.nip.io", "127.0.0.1:1",
                                  "", "[::1", "localhost:abc"])
def test_a_foreign_host_is_refused(served, host):
    r = served.get("/api/version", headers={"host": host})
    assert r.status_code == 421, (host, r.status_code)
    r = served.post("/api/validate", json=ENGINE, headers={"host": host})
    assert r.status_code == 421


@pytest.mark.parametrize("host", [f"127.0.0.1:{PORT}", f"localhost:{PORT}", f"[::1]:{PORT}"])
def test_this_machine_is_accepted(served, host):
    assert served.get("/api/version", headers={"host": host}).status_code == 200
    assert host_ok(host, PORT) and not host_ok(host, PORT + 1)


def test_a_cross_site_form_cannot_post(served):
    files = {"log": ("d.csv", LOG.read_bytes(), "text/csv")}
    # a form on another page: multipart without the token (the browser cannot add it)
    r = served.post("/api/fit/flow", files=files, data={"volume": "10 L"})
    assert r.status_code == 403 and r.json()["detail"][0]["param"] == "content-type"
    r = served.post("/api/validate", content=json.dumps(ENGINE), headers={"content-type": "text/plain"})
    assert r.status_code == 403
    r = served.post("/api/validate", content="a=1", headers={"content-type": "application/x-www-form-urlencoded"})
    assert r.status_code == 403
    # from another origin, even JSON (a CORS preflight would be refused anyway)
    for h in ({"origin": "http://evil.example"}, {"origin": "null"}, {"sec-fetch-site": "cross-site"}):
        r = served.post("/api/validate", json=ENGINE, headers=h)
        assert r.status_code == 403, h
    # the app's own page: the token from its <meta>, or JSON from its origin
    page = served.get("/fit").text
    token = page.split('name="airtank-token" content="', 1)[1].split('"', 1)[0]
    r = served.post("/api/fit/flow", files=files, data={"volume": "10 L"}, headers={"x-airtank-token": token})
    assert r.status_code == 200, r.text
    r = served.post("/api/validate", json=ENGINE, headers={"origin": f"http://127.0.0.1:{PORT}"})
    assert r.status_code == 200


def test_the_body_limit_counts_the_bytes_of_a_chunked_body(served):
    sent = 0

    def chunks():
        nonlocal sent
        for _ in range(30 * 1024):  # 30 MB in 1 kB chunks, no Content-Length
            sent += 1024
            yield b" " * 1024

    r = served.post("/api/validate", content=chunks(), headers={"content-type": "application/json"})
    assert r.status_code == 413  # (the test client buffers the body: the socket test below counts the bytes)
    r = served.post("/api/validate", content=b" " * 10, headers={"content-type": "application/json",
                                                                   "content-length": str(10 * MAX_BODY)})
    assert r.status_code == 413


def test_chunked_body_over_a_real_socket_is_cut_at_the_limit():
    """On uvicorn: a chunked body past the limit gets 413 while the client is still sending."""
    from airtank.web._testing import serve

    with serve() as url:
        host, port = url.split("//")[1].split(":")
        s = socket.create_connection((host, int(port)), timeout=10)
        s.sendall(f"POST /api/validate HTTP/1.1\r\nHost: {host}:{port}\r\nContent-Type: application/json\r\n"
                  "Transfer-Encoding: chunked\r\n\r\n".encode())
        chunk = b"%x\r\n%s\r\n" % (65536, b" " * 65536)
        got = b""
        stop = threading.Event()

        def read():
            nonlocal got
            try:
                got = s.recv(4096)
            except OSError:
                pass
            stop.set()

        threading.Thread(target=read, daemon=True).start()
        n = 0
        t0 = time.monotonic()
        try:
            while not stop.is_set() and n < 500 and time.monotonic() - t0 < 20:  # up to 32 MB
                s.sendall(chunk)
                n += 1
        except OSError:
            pass
        stop.wait(10)
        s.close()
        assert got.startswith(b"HTTP/1.1 413"), got[:100]
        assert n < 250  # refused before the 30 MB were sent (what is in flight: the socket buffers)


# --- no server-side paths, no command-line text from a request ------------------------

FIT_CASE = 'kind = "fit"\n[fit]\ncommand = "flow"\nlog = "{log}"\nvolume = "10 L"\n'


@pytest.fixture
def secret(tmp_path, monkeypatch):
    """A file on the server the request names: it must be neither opened nor looked up."""
    p = tmp_path / "secret.csv"
    p.write_text("t [s],p [bar(a)]\nSECRET-CONTENT,1\n", encoding="utf-8")
    touched: list[str] = []
    import builtins
    import pathlib

    real_open, real_stat = builtins.open, pathlib.Path.stat

    def spy_open(file, *a, **k):
        if "secret" in str(file) or str(file).endswith("passwd"):
            touched.append(str(file))
        return real_open(file, *a, **k)

    def spy_stat(self, *a, **k):
        if "secret" in str(self) or str(self).endswith("passwd"):
            touched.append(str(self))
        return real_stat(self, *a, **k)

    monkeypatch.setattr(builtins, "open", spy_open)
    monkeypatch.setattr(pathlib.Path, "stat", spy_stat)  # exists(), is_file(), read_text() go through it
    return p, touched


@pytest.mark.parametrize("endpoint", ["/api/case/check", "/api/case/run"])
def test_a_fit_log_path_is_not_read(client, secret, endpoint):
    p, touched = secret
    answers = []
    for log in (str(p), "/etc/passwd", "../" * 8 + "etc/passwd", str(p.parent / "missing.csv"), "secret.csv"):
        r = client.post(endpoint, json={"toml": FIT_CASE.format(log=log), "name": "c.toml"})
        assert r.status_code == 422, r.text
        d = r.json()["detail"][0]
        assert d["param"] == "fit.log" and "not one of the files sent with the case" in d["msg"]
        assert "SECRET" not in r.text and "root:" not in r.text
        answers.append(d["msg"].replace(repr(log[:100]), "LOG"))
    assert len(set(answers)) == 1  # an existing and a missing path get the same answer
    assert touched == []
    p.exists()
    assert touched  # (the spy sees a look-up)


def test_a_system_demand_csv_path_is_not_read(client, secret):
    p, touched = secret
    text = (ROOT / "examples" / "system-vsd-csv.toml").read_text(encoding="utf-8")
    assert 'csv = "system-demand-day.csv"' in text
    for path in (str(p), "/etc/passwd", "system-demand-day.csv", "../examples/system-demand-day.csv"):
        bad = text.replace('csv = "system-demand-day.csv"', f"csv = {json.dumps(path)}")
        r = client.post("/api/case/check", json={"toml": bad})
        assert r.status_code == 422 and r.json()["detail"][0]["param"] == "demand[0].csv", r.text
        assert "SECRET" not in r.text
    assert touched == []


def test_side_files_come_with_the_case(client):
    from airtank.cases import load_case, run_case

    # a fit case and its log, sent together: the same numbers as the case file run on the CLI
    r = client.post("/api/case/run", json={"toml": FIT_CASE.format(log="run.csv"),
                                           "files": {"run.csv": LOG.read_text(encoding="utf-8")}})
    assert r.status_code == 200, r.text
    ref = run_case(load_case(ROOT / "examples" / "case-fit-flow.toml")).to_dict()["result"]["fit flow"]
    assert r.json()["summary"]["fit flow.C_dm3_s_bar"] == pytest.approx(ref["C_dm3_s_bar"], rel=1e-12)
    # a system case and its demand profile
    text = (ROOT / "examples" / "system-vsd-csv.toml").read_text(encoding="utf-8")
    csv_text = (ROOT / "examples" / "system-demand-day.csv").read_text(encoding="utf-8")
    r = client.post("/api/case/check", json={"toml": text, "files": {"system-demand-day.csv": csv_text}})
    assert r.status_code == 200 and r.json()["kind"] == "system", r.text
    # an .xlsx log as base64
    import base64

    openpyxl = pytest.importorskip("openpyxl")
    wb = openpyxl.Workbook()
    ws = wb.active
    rows = [ln.split(",") for ln in LOG.read_text(encoding="utf-8").splitlines() if ln and not ln.startswith("#")]
    ws.append(rows[0])
    for row in rows[1:]:
        ws.append([float(x) for x in row])
    buf = io.BytesIO()
    wb.save(buf)
    r = client.post("/api/case/run", json={"toml": FIT_CASE.format(log="run.xlsx"),
                                           "files": {"run.xlsx": "base64:" + base64.b64encode(buf.getvalue()).decode()}})
    assert r.status_code == 200, r.text
    assert r.json()["summary"]["fit flow.C_dm3_s_bar"] == pytest.approx(ref["C_dm3_s_bar"], rel=1e-9)
    # names only: no path, no bad base64
    r = client.post("/api/case/check", json={"toml": FIT_CASE.format(log="run.csv"), "files": {"../run.csv": "x"}})
    assert r.status_code == 422
    r = client.post("/api/case/check", json={"toml": FIT_CASE.format(log="run.xlsx"), "files": {"run.xlsx": "base64:%%"}})
    assert r.status_code == 422 and r.json()["detail"][0]["param"] == "files.run.xlsx"


@pytest.mark.parametrize("command", ["flow --plot {out}", "flow --json --plot={out}", "flow; touch {out}"])
def test_a_fit_command_is_not_a_command_line(client, tmp_path, command):
    out = tmp_path / "out.html"
    text = FIT_CASE.format(log="run.csv").replace('command = "flow"', f"command = {json.dumps(command.format(out=out))}")
    for ep in ("/api/case/check", "/api/case/run"):
        r = client.post(ep, json={"toml": text, "files": {"run.csv": LOG.read_text(encoding="utf-8")}})
        assert r.status_code == 422 and r.json()["detail"][0]["param"] == "fit.command", r.text
    # an option that would write a file is not an option of the case either
    text = FIT_CASE.format(log="run.csv") + f"plot = {json.dumps(str(out))}\n"
    r = client.post("/api/case/run", json={"toml": text, "files": {"run.csv": LOG.read_text(encoding="utf-8")}})
    assert r.status_code == 422 and r.json()["detail"][0]["param"] == "fit.plot", r.text
    assert not out.exists()


def test_a_calc_command_takes_no_extra_arguments(client, tmp_path):
    out = tmp_path / "x.json"
    for cmd in (f"size general --out {out}", "size general --demand 1", "size"):
        text = f'kind = "calc"\n[calc]\ncommand = {json.dumps(cmd)}\ndemand = "10 m3 FAD"\ndp = "1 bar"\n'
        r = client.post("/api/case/run", json={"toml": text})
        assert r.status_code == 422 and r.json()["detail"][0]["param"] == "calc.command", r.text
    text = 'kind = "calc"\n[calc]\ncommand = "size general"\ndemand = "10 m3 FAD"\ndp = "1 bar"\nout = "x"\n'
    r = client.post("/api/case/run", json={"toml": text})
    assert r.status_code == 422 and r.json()["detail"][0]["param"] == "calc.out", r.text
    assert not out.exists()


def test_the_case_name_is_not_a_path_to_read(client, tmp_path, monkeypatch):
    """An app case (brake) sent as text runs that text, not a file of the same name on the server."""
    text = (ROOT / "examples" / "brake-truck.toml").read_text(encoding="utf-8")
    other = (ROOT / "examples" / "brake-trailer.toml").read_text(encoding="utf-8")
    (tmp_path / "case.toml").write_text(other, encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    r = client.post("/api/case/check", json={"toml": text, "name": "case.toml"})
    assert r.status_code == 200, r.text
    from airtank.cases import loads_case

    assert r.json()["title"] == loads_case(text).title != loads_case(other).title
