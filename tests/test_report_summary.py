"""The plant report a manager can read (issue 19 item 7): a summary in bar(g), m³/min FAD,
kWh, cost, CO₂ and cycles/h that leads with the finding; plots decimated to a min/max
envelope so that a long run's report stays small and every extreme is still drawn."""

from __future__ import annotations

import html
import re
from pathlib import Path

import numpy as np
import pytest

from airtank.cases import available_kinds, run_case
from airtank.report import render_html
from airtank.report.figures import MAX_BINS, envelope, figures_for
from airtank.report.summary import plant_summary

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

pytestmark = pytest.mark.skipif("system" not in available_kinds(), reason="airtank.system is not installed")


@pytest.fixture(scope="module")
def week():
    return run_case(EXAMPLES / "system-plant.toml")  # 7 days, 10 s output step


def test_envelope_keeps_every_extreme():
    rng = np.random.default_rng(1)
    t = np.arange(200_001, dtype=float)
    y = rng.normal(size=t.size)
    y[123_457] = -9.0  # one dip, as a pressure dip below the minimum
    xt, yt = envelope(t, y, bins=500)
    assert len(yt) <= 1000
    assert yt.min() == -9.0 and yt.max() == y.max()
    assert np.all(np.diff(xt) >= 0)  # still in time order
    # each bin's extremes are the samples' own: every kept point is a sample
    assert np.array_equal(y[xt.astype(int)], yt)
    short = np.arange(10.0)
    assert np.array_equal(envelope(short, short)[1], short)


def test_week_summary_in_manager_units(week):
    d = week.result.to_dict()
    s = plant_summary(week)
    rows = dict(s["rows"])
    # the example's site is 1.01325 bar(a): gauge = absolute - 101325 Pa (hand conversion)
    assert s["p_atm_Pa"] == 101325.0
    assert rows["end-use pressure: lowest / required minimum"] == (
        f"{(d['p_enduse_min_Pa'] - 101325) / 1e5:.3f} bar(g) / {(d['min_pressure_Pa'] - 101325) / 1e5:.3f} bar(g)")
    assert rows["end-use pressure: lowest / required minimum"].endswith("/ 6.000 bar(g)")  # case: "6 bar(g)"
    # m³/min FAD = m³ over the week / (7 x 24 x 60 min)
    assert rows["air delivered (mean)"] == f"{d['delivered_m3'] / (7 * 24 * 60):.4g} m³/min FAD"
    assert rows["period simulated"].startswith("7 days")
    assert f"{d['energy_kWh']:.5g} kWh" in rows["electrical energy"]
    assert "EUR" in rows["energy cost"] and rows["CO₂"].endswith("kg/kWh)")
    assert "cycles/h" in rows["load cycles / starts"]
    # the finding: the end-use pressure dipped below 6 bar(g) (the example's known dip)
    assert d["time_below_min_s"] > 0
    assert s["findings"][0].startswith("End-use pressure below the minimum 6.000 bar(g) for")
    assert sum("below the minimum" in f for f in s["findings"]) == 1  # not repeated from warnings
    names = [r[0] for r in s["compressors"]["rows"]]
    assert names == [c["name"] for c in d["compressors"]]


def test_week_report_leads_with_summary_and_stays_small(week):
    text = render_html(week)
    body = text[text.index("<body>"):]
    assert body.index('id="summary"') < body.index('id="results"')
    assert "bar(g)" in html.unescape(body[body.index('id="summary"'):body.index('id="results"')])
    # plotly.js (~4.7 MB) aside, the figures of a week (60 481 samples x 4 traces) are small
    plots = len(text) - len(text[text.index("<script>"):text.index("</script>")])
    assert plots < 1_500_000, f"{plots / 1e6:.1f} MB without plotly.js"
    figs = dict(figures_for(week))
    for tr in figs["Receiver pressure and compressor power"].data:
        assert len(tr.y) <= 2 * MAX_BINS
    # the decimated end-use trace still shows the lowest and highest sample of the week
    enduse = next(tr for tr in figs["Receiver pressure and compressor power"].data if tr.name == "end use")
    pe = np.asarray(week.result.result.series["p_enduse_Pa"]) / 1e5
    assert min(enduse.y) == pe.min() and max(enduse.y) == pe.max()
    d = week.result.to_dict()
    # a week has the hourly profile: energy per hour summed over the week = the week's kWh
    hourly = figs["Hourly energy and end-use pressure"]
    e = sum(float(np.sum(tr.y)) for tr in hourly.data if tr.type == "bar")
    assert e == pytest.approx(d["energy_kWh"], rel=2e-3)
    assert re.search(r"Hourly energy", text)
