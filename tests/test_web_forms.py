"""The workflow forms (issue 19 item 6): labels, help with units and dropdowns come from the
case schemas (:mod:`airtank.web._labels`), every schema key has a help text (the web-side table
cannot go stale), the schema's other keys are empty optional fields that change nothing until
filled, and in a real Chromium the system form shows folding sections, dropdowns and help (a
screenshot is kept for a person to look at)."""

from __future__ import annotations

import os
import tomllib
import typing
from pathlib import Path

import pytest

from airtank.web._labels import HELP, describe, schema_keys
from airtank.web._testing import CHROMIUM
from airtank.web._workflow import WORKFLOW_KINDS, assemble, example_text, form_from_case

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize("kind", WORKFLOW_KINDS)
def test_every_schema_key_has_a_label_and_help(kind):
    keys = schema_keys(kind)
    assert len(keys) > 15
    missing = [k for k in keys if not describe(kind, k.split("."))["help"]]
    assert not missing, f"{kind}: keys without help: {missing}"
    for k in keys:
        label = describe(kind, k.split("."))["label"]
        assert label and "_" not in label, (k, label)          # a person's words, not the raw key


def test_the_help_table_names_only_keys_of_the_schemas():
    for kind, key in HELP:  # a key, or an array of tables the form may show as TOML text
        keys = schema_keys(kind)
        assert key in keys or any(k.startswith(key + ".") for k in keys), (kind, key)


def test_enumerations_are_the_schema_literals():
    from airtank.system.case import CompressorIn, DemandIn

    control = describe("system", ["compressor", 0, "control"])
    assert control["choices"] == list(typing.get_args(CompressorIn.model_fields["control"].annotation))
    assert describe("system", ["demand", 0, "at"])["choices"] == ["primary", "secondary"]
    assert "secondary" in typing.get_args(DemandIn.model_fields["at"].annotation)
    # the engine's thermal models from the registry, the applications' documented alternatives
    from airtank.sim import thermal

    assert describe("sweep", ["thermal"])["choices"] == list(thermal.names("engine"))
    assert describe("vehicle", ["tank", "thermal"])["choices"] == list(thermal.names("vehicle"))
    assert describe("recovery", ["recovery", "mode"])["choices"] == ["retract", "booster", "collect"]
    assert describe("caes", ["caes", "plant"])["choices"] == ["tank", "cavern"]


def _fields(form):
    return [{"path": f["path"], "type": f["type"], "value": f["value"]} for s in form for f in s["fields"]]


def test_system_form_fields_carry_labels_help_and_dropdowns():
    _, text = example_text("system", None)
    form = form_from_case(tomllib.loads(text), "system")
    by_key = {f["key"]: f for s in form for f in s["fields"]}
    c = by_key["compressor[0].control"]
    assert c["label"] == "Control" and c["choices"][:4] == ["load_unload", "start_stop", "modulation", "vsd"]
    assert "kW" in by_key["compressor[0].power_loaded"]["help"]
    assert by_key["compressor[0].fad"]["label"] == "FAD"
    # an optional key the example leaves out: empty, folded, and left out of the case
    opt = by_key["compressor[0].initial_state"]
    assert opt["optional"] and opt["value"] == "" and "off" in opt["choices"]
    assert assemble(_fields(form)) == tomllib.loads(text)


def test_optional_fields_once_filled_go_into_the_case():
    from airtank.cases import parse_case

    _, text = example_text("system", None)
    form = form_from_case(tomllib.loads(text), "system")
    fields = _fields(form)
    for f in fields:
        if f["path"] == ["compressor", 0, "initial_state"]:
            f["value"] = "off"
        if f["path"] == ["demand", 0, "repeat"]:
            assert f["type"] == "bool?"
            f["value"] = "false"
    case = assemble(fields)
    assert case["compressor"][0]["initial_state"] == "off" and case["demand"][0]["repeat"] is False
    parse_case(case)                                          # still a valid system case


browser = pytest.mark.skipif(not Path(CHROMIUM).exists(), reason=f"{CHROMIUM} is not installed")


@pytest.fixture(scope="module")
def served():
    from airtank.web._testing import chromium, serve

    with serve() as url, chromium() as b:
        yield url, b


@browser
@pytest.mark.browser
@pytest.mark.parametrize("kind", [k for k in WORKFLOW_KINDS if k != "system"])
def test_every_workflow_form_shows_labels_and_checks(served, kind, tmp_path):
    url, b = served
    shot = Path(os.environ.get("AIRTANK_SCREENSHOTS", tmp_path)) / f"workflow-{kind}-form.png"
    pg = b.new_page(viewport={"width": 1280, "height": 900})
    errors: list[str] = []
    pg.on("pageerror", lambda e: errors.append(str(e)))
    pg.goto(url + f"/workflow/{kind}")
    pg.wait_for_function("() => document.getElementById('status').textContent.startsWith('valid')", timeout=20000)
    labels = pg.locator("#sections .field > label").all_text_contents()
    assert labels and not [t for t in labels if "_" in t and "(TOML)" not in t]
    assert pg.locator("#sections .field .help").count() >= len(labels) - 2
    pg.screenshot(path=str(shot), full_page=True)
    assert not errors, errors
    pg.close()


@browser
@pytest.mark.browser
def test_system_form_in_the_browser(served, tmp_path):
    url, b = served
    shot = Path(os.environ.get("AIRTANK_SCREENSHOTS", tmp_path)) / "workflow-system-form.png"
    if True:
        pg = b.new_page(viewport={"width": 1280, "height": 900})
        errors: list[str] = []
        pg.on("pageerror", lambda e: errors.append(str(e)))
        pg.goto(url + "/workflow/system")
        sel = pg.locator("select#w-compressor-0-control")
        sel.wait_for(timeout=10000)
        assert sel.input_value() == "load_unload"
        assert pg.locator("select#w-compressor-0-control option").all_text_contents()[:4] == [
            "load_unload", "start_stop", "modulation", "vsd"]
        assert pg.text_content("label[for=w-compressor-0-power_unloaded]") == "Power unloaded"
        assert "kW" in pg.text_content("#w-compressor-0-power_unloaded-help")
        # sections fold; optional keys are folded under "more keys"
        assert pg.is_visible("#w-receiver-volume")
        pg.click("fieldset.section:has(#w-receiver-volume) > details > summary")
        assert not pg.is_visible("#w-receiver-volume")
        pg.click("fieldset.section:has(#w-receiver-volume) > details > summary")
        assert pg.is_visible("#w-receiver-volume")
        assert not pg.is_visible("#w-compressor-0-initial_state")
        # a second compressor: the clone keeps the dropdown, renumbered
        pg.click("button[data-add-group=compressor]")
        n = pg.locator("fieldset[data-group=compressor]").count()
        assert pg.locator(f"select#w-compressor-{n - 1}-control").count() == 1
        pg.locator("fieldset[data-group=compressor]").last.locator(".remove").click()
        pg.wait_for_function("() => document.getElementById('status').textContent.startsWith('valid')",
                             timeout=20000)
        # the demand schedule is a table with a live plot; the form still sends it as TOML
        rows = pg.locator("#w-demand-0-schedule").locator("xpath=..").locator("tr[data-row]")
        n_rows = rows.count()
        assert n_rows > 3 and pg.is_hidden("#w-demand-0-schedule")
        assert pg.locator(".table-editor th").first.text_content() == "start time"
        curve = pg.get_attribute(".table-editor svg path.curve", "d")
        assert curve.startswith("M ") and curve.count(" H ") >= n_rows
        assert "168" in pg.locator(".table-editor svg text").all_text_contents()  # to the period's end
        pg.fill("#w-demand-0-period", "200 h")
        assert "200" in pg.locator(".table-editor svg text").all_text_contents()
        pg.fill("#w-demand-0-period", "168 h")
        cell = rows.nth(1).locator("input").nth(1)
        cell.fill("9.5 m3/min FAD")
        assert '"9.5 m3/min FAD"' in pg.input_value("#w-demand-0-schedule")
        assert pg.get_attribute(".table-editor svg path.curve", "d") != curve      # the plot follows
        rows.nth(0).locator("button.row-add").click()
        assert rows.count() == n_rows + 1
        rows.nth(1).locator("button.row-remove").click()
        cell.fill("7.5 m3/min FAD")
        case = tomllib.loads((ROOT / "examples" / "system-plant.toml").read_text())
        assert tomllib.loads("x = " + pg.input_value("#w-demand-0-schedule"))["x"] == case["demand"][0]["schedule"]
        pg.wait_for_function("() => document.getElementById('status').textContent.startsWith('valid')",
                             timeout=20000)
        pg.screenshot(path=str(shot), full_page=True)
        assert shot.stat().st_size > 10000
        assert not errors, errors


def test_sweep_form_offers_only_the_keys_of_its_scenario():
    from airtank.sweep.spec import SWEEP_KEYS
    from airtank.web._labels import sweep_scenario_keys

    _, text = example_text("sweep", None)
    data = tomllib.loads(text)
    form = form_from_case(data, "sweep")
    allowed = set(sweep_scenario_keys(data["scenario"])) | {"scenario"} | {f"sweep.{k}" for k in SWEEP_KEYS}
    keys = [f["key"] for s in form for f in s["fields"]]
    assert set(keys) <= allowed and "back" in keys and "supply" not in keys   # discharge: no supply
    assert describe("sweep", ["n"])["help"].startswith("Polytropic index")    # params.TABLE's text
