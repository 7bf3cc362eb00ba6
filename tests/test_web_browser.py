"""The web app in a real headless Chromium (Debian's /usr/bin/chromium through Playwright):
fill the form, run a discharge, see the plot and the numbers, see the validation message of
a bare '7 bar', download the CSV, load a case file."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import pytest

from airtank import discharge
from airtank.web._testing import CHROMIUM, chromium, serve

pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(not Path(CHROMIUM).exists(),
                       reason=f"{CHROMIUM} is not installed (apt-get install chromium; .ci/run does it)"),
]

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def app_url():
    with serve() as url:
        yield url


@pytest.fixture(scope="module")
def browser():
    with chromium() as b:
        yield b


@pytest.fixture(scope="module")
def context(browser):
    ctx = browser.new_context(viewport={"width": 1280, "height": 900}, accept_downloads=True)
    ctx.csp_violations = []  # the app's Content-Security-Policy is on: nothing it serves may break it
    ctx.on("console", lambda m: ctx.csp_violations.append(m.text)
           if "Content Security Policy" in m.text or "Refused to" in m.text else None)
    yield ctx          # one context: plotly.js is loaded once and cached
    ctx.close()


@pytest.fixture(autouse=True)
def _no_csp_violation(request):
    yield
    if "context" in request.fixturenames:
        ctx = request.getfixturevalue("context")
        v, ctx.csp_violations[:] = list(ctx.csp_violations), []
        assert not v, v


@pytest.fixture
def page(context, app_url):
    pg = context.new_page()
    errors: list[str] = []
    outside: list[str] = []
    pg.on("pageerror", lambda e: errors.append(str(e)))

    def only_local(route):
        if route.request.url.startswith(app_url):
            route.continue_()
        else:
            outside.append(route.request.url)
            route.abort()

    pg.route("**/*", only_local)
    pg.goto(app_url + "/")
    yield pg
    assert not errors, errors
    assert not outside, outside          # offline: nothing but the app itself
    pg.close()


def fill_discharge(pg):
    pg.select_option("#f-kind", "discharge")
    pg.fill("#f-tank-volume", "50 L")
    pg.fill("#f-tank-p0", "10 bar(a)")
    pg.fill("#f-outlet", "C=1 dm3/(s*bar), b=0.5")
    pg.fill("#f-back", "1 bar(a)")
    pg.fill("#f-until", "2 bar(a)")
    pg.select_option("#f-thermal", "isothermal")
    pg.select_option("#f-gas", "ideal")


def test_run_a_discharge_and_see_plot_and_numbers(page):
    fill_discharge(page)
    page.click("#run")
    page.wait_for_selector("#plot .main-svg", timeout=30000)
    direct = discharge(p0="10 bar(a)", until="2 bar(a)", back="1 bar(a)", outlet="C=1 dm3/(s*bar), b=0.5",
                       volume="50 L", thermal="isothermal", gas="ideal")
    assert page.text_content("#r-time") == f"{direct.time_s:.5g} s"      # 80.701 s
    assert page.text_content("#r-p").startswith("2 bar(a)")
    assert "choked" in page.text_content("#r-phases")
    assert page.text_content("#r-model") == "isothermal, ideal gas (air)"
    # the plot shows the pressure falling from 10 to 2 bar(a)
    y = page.evaluate("() => { const g = document.getElementById('plot'); "
                      "const y = Array.from(g._fullData[0].y); return [y[0], y[y.length - 1], g.data.length]; }")
    assert y[0] == pytest.approx(10.0) and y[1] == pytest.approx(2.0) and y[2] >= 3
    assert page.locator("#plot .scatterlayer .trace").count() >= 3
    assert page.text_content('[data-error="tank.p0"]') == ""


def test_bare_bar_is_refused_next_to_the_field(page):
    fill_discharge(page)
    page.fill("#f-tank-p0", "7 bar")
    err = page.locator('[data-error="tank.p0"]')
    err.wait_for(state="visible", timeout=10000)
    page.wait_for_function("() => document.querySelector('[data-error=\"tank.p0\"]').textContent.length > 0")
    msg = err.text_content()
    assert "does not say gauge or absolute" in msg and "7 bar(g)" in msg and "7 bar(a)" in msg
    assert page.get_attribute("#f-tank-p0", "aria-invalid") == "true"
    # pressing Run anyway: the server refuses it with the same field named, nothing runs
    page.click("#run")
    page.wait_for_function("() => document.getElementById('status').textContent.startsWith('not run')")
    assert page.is_hidden("#results")
    assert "does not say gauge or absolute" in page.text_content('[data-error="tank.p0"]')
    # fixing it clears the message
    page.fill("#f-tank-p0", "7 bar(g)")
    page.wait_for_function("() => document.querySelector('[data-error=\"tank.p0\"]').textContent === ''")


def test_relational_error_from_the_engine_is_shown_at_its_field(page):
    fill_discharge(page)
    page.fill("#f-back", "12 bar(a)")     # a valid pressure, but above p0: the engine refuses it
    page.click("#run")
    page.wait_for_function("() => document.getElementById('status').textContent.startsWith('not run')")
    assert "not below the tank pressure" in page.text_content('[data-error="@.back"]')


def test_download_csv_after_a_run(page):
    fill_discharge(page)
    page.click("#run")
    page.wait_for_selector("#plot .main-svg", timeout=30000)
    with page.expect_download() as dl:
        page.click("#dl-csv")
    path = dl.value.path()
    rows = list(csv.DictReader(io.StringIO(Path(path).read_text())))
    assert float(rows[0]["p_Pa"]) == pytest.approx(10e5) and float(rows[-1]["p_Pa"]) == pytest.approx(2e5)
    assert dl.value.suggested_filename == "series.csv"


def test_load_a_case_file_fills_the_form(page, tmp_path):
    src = (ROOT / "examples" / "case-charge.toml")
    page.set_input_files("#load-case", str(src))
    page.wait_for_function("() => document.getElementById('status').textContent.startsWith('loaded')")
    assert page.input_value("#f-kind") == "charge"
    assert page.input_value("#f-supply") == "10 bar(g)"
    assert page.input_value("#f-inlet") == "d=6 mm, cd=0.8"
    assert page.input_value("#f-thermal") == "adiabatic"
    assert page.is_hidden("#f-outlet")
    page.click("#run")
    page.wait_for_selector("#plot .main-svg", timeout=30000)
    assert page.text_content("#r-p").endswith("= 9 bar(g)")


def test_loading_a_sequence_says_the_form_holds_one_scenario(page):
    page.set_input_files("#load-case", str(ROOT / "examples" / "demo.toml"))
    page.wait_for_function("() => document.getElementById('status').textContent.startsWith('cannot load')")
    assert "sequence of steps" in page.text_content("#general-error")


def test_upload_a_log_and_see_the_fit(context, app_url):
    pg = context.new_page()
    errors: list[str] = []
    pg.on("pageerror", lambda e: errors.append(str(e)))
    pg.goto(app_url + "/fit")
    pg.set_input_files("#f-log", str(ROOT / "examples" / "logs" / "discharge_isothermal.csv"))
    pg.fill("#f-volume", "10 L")
    pg.click("#fit")
    pg.wait_for_selector("#plot .main-svg", timeout=30000)
    c = pg.text_content("#r-C")
    assert c.startswith("1.2 dm³/(s·bar)") or c.startswith("1.20"), c   # the log was made with C = 1.2
    assert pg.locator("#plot .scatterlayer .trace").count() >= 2        # data, fit (and residuals)
    # a bare pressure is refused next to its field
    pg.fill("#f-back", "1 bar")
    pg.click("#fit")
    pg.wait_for_function("() => document.querySelector('[data-error=\"back\"]').textContent.length > 0")
    assert "gauge or absolute" in pg.text_content('[data-error="back"]')
    assert not errors, errors
    pg.close()


def test_run_a_case_file_and_see_its_report(context, app_url):
    pg = context.new_page()
    pg.goto(app_url + "/case")
    pg.set_input_files("#f-case", str(ROOT / "examples" / "case-charge-discharge.toml"))
    pg.click("#run-case")
    pg.wait_for_function("() => document.getElementById('status').textContent.startsWith('done')",
                         timeout=60000)
    assert "(charge-discharge)" in pg.text_content("#case-title")
    frame = pg.frame_locator("#report")
    frame.locator("#plot-0 .main-svg").first.wait_for(timeout=30000)
    assert "Energy and mass balance" in frame.locator("#energy").text_content()
    assert pg.get_attribute("#dl-csv", "href").endswith("/series.csv")
    pg.close()


def test_save_the_form_as_a_case_file(page, tmp_path):
    import tomllib

    fill_discharge(page)
    with page.expect_download() as dl:
        page.click("#save-case")
    case = tomllib.loads(Path(dl.value.path()).read_text())
    assert case["kind"] == "discharge"
    assert case["tank"] == {"volume": "50 L", "p0": "10 bar(a)"}
    assert case["discharge"]["outlet"] == "C=1 dm3/(s*bar), b=0.5"
    # the saved file is a valid case: airtank check accepts it
    from airtank.cli.main import main

    p = tmp_path / "saved.toml"
    p.write_text(Path(dl.value.path()).read_text())
    assert main(["check", str(p)]) == 0


@pytest.mark.parametrize("kind", ["charge", "charge-discharge", "transfer"])
def test_every_scenario_runs_from_its_starting_values(page, kind):
    page.select_option("#f-gas", "ideal")
    page.select_option("#f-kind", kind)
    page.click("#run")
    page.wait_for_selector("#plot .main-svg", timeout=30000)
    assert page.text_content("#general-error") == ""
    assert page.text_content("#r-time").endswith(" s")


def test_calculator_page_sizes_a_receiver(context, app_url):
    pg = context.new_page()
    errors: list[str] = []
    pg.on("pageerror", lambda e: errors.append(str(e)))
    pg.goto(app_url + "/calc")
    pg.select_option("#calc-select", "size-general")
    form = pg.locator("#calc-size-general")
    form.locator('input[name="demand"]').fill("150 ft^3 FAD")
    form.locator('input[name="dp"]').fill("1 bar")
    form.locator("button.run").click()
    cell = form.locator('td[data-key="V_m3"]')
    cell.wait_for(state="attached", timeout=10000)
    assert float(cell.text_content()) == pytest.approx(4.3038, rel=1e-4)    # V = D·p_a/Δp
    assert "4.3038 m³ (4303.8 L)" in form.locator("pre.human").text_content()   # the CLI's own table
    form.locator("select.units").select_option("imperial")
    pg.wait_for_function("() => document.querySelector('#calc-size-general pre.human').textContent"
                         ".includes('ft³')")
    # a bare pressure in another calculator is refused next to its field
    pg.select_option("#calc-select", "size-usable")
    form = pg.locator("#calc-size-usable")
    form.locator('input[name="volume"]').fill("1 m3")
    form.locator('input[name="p_end"]').fill("5 bar(g)")
    form.locator('input[name="p_start"]').fill("7 bar")
    form.locator("button.run").click()
    pg.wait_for_function("() => document.querySelector('#calc-size-usable [data-error=\"p_start\"]')"
                         ".textContent.length > 0")
    assert "gauge or absolute" in form.locator('[data-error="p_start"]').text_content()
    assert not errors, errors
    pg.close()


def test_system_workflow_page_runs_the_example(context, app_url):
    pg = context.new_page()
    errors: list[str] = []
    pg.on("pageerror", lambda e: errors.append(str(e)))
    pg.goto(app_url + "/workflow/system")
    vol = pg.locator("#w-receiver-volume")
    vol.wait_for(timeout=10000)
    assert vol.input_value() == "2 m3"                        # the form is the example case file
    assert pg.input_value("#w-compressor-0-fad") == "6.5 m3/min FAD"
    # live validation: a volume in bar is refused next to its field
    vol.fill("2 bar")
    pg.wait_for_function("() => document.querySelector('[data-error=\"receiver.volume\"]').textContent.length > 0")
    assert "wrong dimension" in pg.text_content('[data-error="receiver.volume"]')
    vol.fill("2 m3")
    pg.wait_for_function("() => document.querySelector('[data-error=\"receiver.volume\"]').textContent === ''")
    pg.click("#run")
    cell = pg.locator('#summary td[data-key="cycles_per_hour"]')
    cell.wait_for(timeout=60000)
    from airtank.cases import load_case, run_case

    direct = run_case(load_case(ROOT / "examples" / "system-plant.toml")).to_dict(series=False)["result"]
    assert float(cell.text_content()) == pytest.approx(direct["cycles_per_hour"], rel=1e-5)
    assert pg.get_attribute("#dl-json", "href").endswith("/results.json")
    assert pg.get_attribute("#dl-report", "href").endswith("/report.html")
    assert not errors, errors
    pg.close()


def test_api_docs_load_offline_from_the_package(context, app_url):
    """/docs is Swagger UI from the package: no request leaves the app, nothing breaks the CSP, and
    "try it out" reaches the API (the page's token goes with it)."""
    pg = context.new_page()
    outside, errors = [], []
    pg.on("pageerror", lambda e: errors.append(str(e)))

    def only_local(route):
        if route.request.url.startswith(app_url):
            route.continue_()
        else:
            outside.append(route.request.url)
            route.abort()

    pg.route("**/*", only_local)
    pg.goto(app_url + "/docs")
    pg.wait_for_selector(".swagger-ui .opblock", timeout=30000)
    assert pg.locator(".opblock-summary-path", has_text="/api/validate").count() >= 1
    assert pg.locator(".opblock-summary-path", has_text="/api/fit/flow").count() == 1
    # try GET /api/version from the page
    op = pg.locator(".opblock-get", has=pg.locator(".opblock-summary-path", has_text="/api/version")).first
    op.locator(".opblock-summary").click()
    op.locator("button.try-out__btn").click()
    op.locator("button.execute").click()
    status = op.locator(".live-responses-table tbody .response-col_status").first
    status.wait_for(timeout=20000)
    assert status.text_content().strip().startswith("200")
    assert not outside, outside
    assert not errors, errors
    pg.close()
