"""The HTML report: self-contained, states inputs/defaults/model, numbers equal results.json,
plots render offline in a real Chromium with the choked/subsonic switch marked."""

from __future__ import annotations

import csv
import html
import io
import itertools
import json
import re
from pathlib import Path

import pytest

from airtank import __version__
from airtank.cases import available_kinds, run_case
from airtank.report import render_html, series_csv, write_report
from airtank.web._testing import CHROMIUM, chromium

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo-out")
    res = run_case(EXAMPLES / "demo.toml")
    paths = write_report(res, out)
    return res, paths


def test_report_files(demo):
    _, paths = demo
    assert set(paths) == {"report", "results", "series"}
    for p in paths.values():
        assert p.exists() and p.stat().st_size > 0


def test_report_is_self_contained(demo):
    _, paths = demo
    text = paths["report"].read_text()
    # no external script, stylesheet or image: everything inline
    assert not re.search(r"<(script|link|img)[^>]+(src|href)\s*=\s*[\"']?(https?:)?//", text)
    assert not re.search(r"<script[^>]+src=", text)
    from plotly.offline import get_plotlyjs

    assert get_plotlyjs()[:2000] in text          # plotly.js inlined
    assert 'id="plot-0"' in text and "Plotly.newPlot" in text


def test_report_states_inputs_defaults_model_and_version(demo):
    res, paths = demo
    text = html.unescape(paths["report"].read_text())
    case_text = (EXAMPLES / "demo.toml").read_text()
    assert case_text.strip() in text                    # the case as written
    for st in res.result.steps:
        for a in st.result.assumptions:                 # every default the engine filled in
            assert a in text
        for k in st.arguments:                          # every argument passed to the engine
            assert f"<tr><td><code>{k}</code></td>" in text
    plain = re.sub(r"<[^>]+>", "", text)
    assert f"airtank {__version__}" in plain
    assert "thermal model heat-transfer" in plain
    gas = res.result.steps[0].result.gas["backend"]
    assert f"gas {gas} (air)" in plain
    for section in ("results", "plots", "phases", "energy", "assumptions", "inputs"):
        assert f'<section id="{section}">' in text


def test_report_numbers_equal_results_json(demo):
    res, paths = demo
    d = json.loads(paths["results"].read_text())
    text = html.unescape(paths["report"].read_text())
    steps = d["result"]["steps"]
    assert [s["name"] for s in steps] == ["fill", "blow-down"]
    for s in steps:
        assert f"{s['time_s']:.5g} s" in text
        assert f"{s['final']['p_Pa'] / 1e5:.5g} bar(a)" in text
        for ph in s["phases"]:
            assert f"{ph['t_end_s'] + s['t_offset_s']:.5g}" in text
    # the JSON is the to_dict of the run, SI with units in the keys
    assert steps[0]["final"]["p_Pa"] == pytest.approx(res.result.steps[0].result.final["p_Pa"], rel=0)
    assert d["result"]["total_time_s"] == pytest.approx(steps[0]["time_s"] + steps[1]["time_s"], rel=1e-12)
    assert d["airtank_version"] == __version__
    # energy balance residual reported per step and small against the energies involved
    for s in steps:
        e = s["energy"]
        scale = abs(e["U_start_J"]) + abs(e["H_in_J"]) + abs(e["H_out_J"]) + abs(e["Q_J"])
        assert abs(e["energy_balance_error_J"]) < 1e-6 * scale


def test_series_csv_puts_all_steps_on_one_time_axis(demo):
    res, paths = demo
    rows = list(csv.DictReader(io.StringIO(paths["series"].read_text())))
    n = sum(s.result.t.size for s in res.result.steps)
    assert len(rows) == n
    t = [float(r["t_s"]) for r in rows]
    assert all(b >= a for a, b in itertools.pairwise(t))
    first_blow = next(r for r in rows if r["step"] == "blow-down")
    assert float(first_blow["t_s"]) == pytest.approx(res.result.steps[0].result.time_s, rel=1e-9)
    assert float(rows[-1]["p_Pa"]) == pytest.approx(151325.0, rel=1e-8)


def test_system_report_has_tables_and_plot(tmp_path):
    if "system" not in available_kinds():
        pytest.skip("airtank.system is not installed")
    res = run_case(EXAMPLES / "system-vsd-csv.toml")
    text = render_html(res)
    assert 'id="plot-0"' in text
    d = res.to_dict()["result"]
    assert "compressors" in d
    assert "<h3>compressors</h3>" in text
    assert series_csv(res).splitlines()[0].startswith("time_s,")


@pytest.mark.browser
def test_report_renders_offline_in_chromium(demo):
    if not Path(CHROMIUM).exists():
        pytest.skip(f"{CHROMIUM} is not installed (apt-get install chromium)")
    _, paths = demo
    requests: list[str] = []
    with chromium() as browser:
        page = browser.new_page(viewport={"width": 1200, "height": 900})

        def block(route):
            requests.append(route.request.url)
            if route.request.url.startswith("file://"):
                route.continue_()
            else:
                route.abort()

        page.route("**/*", block)
        page.goto(paths["report"].as_uri())
        page.wait_for_selector("#plot-0 .main-svg", timeout=20000)
        info = page.evaluate("""() => {
            const g = document.getElementById('plot-0');
            return {traces: g.data.length, shapes: (g.layout.shapes || []).length,
                    notes: (g.layout.annotations || []).map(a => a.text),
                    lines: document.querySelectorAll('#plot-0 .scatterlayer .trace').length};
        }""")
    assert all(u.startswith("file://") for u in requests), requests
    assert info["traces"] >= 6 and info["lines"] == info["traces"]
    assert info["shapes"] > 0                                 # choked phases shaded, step boundary
    assert any("choked→subsonic" in n for n in info["notes"])  # the switch is marked

