"""The PDF report (issue 19 item 5): ``airtank run CASE --out DIR --pdf`` writes report.pdf
beside report.html.  The PDF is read back with pypdfium2 (an independent PDF engine, not the
Chromium that wrote it): A4 pages, the summary numbers as text, and the plot page rendered to
an image that is not blank and carries the plot's line colours."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from airtank.cases import run_case
from airtank.errors import InputError
from airtank.report.pdf import chromium_executable, html_to_pdf, write_pdf_report

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"

pdfium = pytest.importorskip("pypdfium2")
pytest.importorskip("playwright")
_EXE = chromium_executable()
pytestmark = [pytest.mark.browser,
              pytest.mark.skipif(_EXE is None or not Path(_EXE).exists(),
                                 reason="no Chromium (apt-get install chromium; .ci/run does it)")]

A4_PT = (595.28, 841.89)  # 210 x 297 mm in PDF points (1/72 in)


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    out = tmp_path_factory.mktemp("pdf-out")
    res = run_case(EXAMPLES / "demo.toml")
    paths = write_pdf_report(res, out)
    return res, paths


def _text(doc) -> str:
    return "\n".join(doc[i].get_textpage().get_text_range() for i in range(len(doc)))


def test_pdf_beside_html_a4_pages(demo):
    _, paths = demo
    assert paths["pdf"] == paths["report"].parent / "report.pdf"
    assert paths["pdf"].read_bytes()[:5] == b"%PDF-"
    doc = pdfium.PdfDocument(paths["pdf"])
    # the demo: summary, plots, phases + energy, assumptions, inputs (2 steps) -> a handful of pages
    assert 4 <= len(doc) <= 12
    for i in range(len(doc)):
        w, h = doc[i].get_size()
        assert w == pytest.approx(A4_PT[0], abs=1.0) and h == pytest.approx(A4_PT[1], abs=1.0)


def test_pdf_text_has_the_summary(demo):
    res, paths = demo
    text = _text(pdfium.PdfDocument(paths["pdf"]))
    flat = " ".join(text.split())
    assert "Results" in flat and "Energy and mass balance" in flat and "Case as written" in flat
    for st in res.result.steps:
        r = st.result
        assert st.name in flat
        assert f"{r.time_s:.5g} s" in flat  # time to target, as the summary table prints it
        assert f"{r.p[0][-1] / 1e5:.5g} bar(a)" in flat  # final pressure
    # plotly's axis titles are text in the PDF: the plots are vector graphics, not bitmaps
    assert "pressure [bar(a)]" in flat and "mass flow [g/s]" in flat
    # print CSS: the interactive hint is replaced, the modebar is hidden
    assert "The interactive plots are in report.html" in flat
    assert "zoom, hover" not in flat


def test_pdf_plot_page_renders(demo, tmp_path):
    _, paths = demo
    doc = pdfium.PdfDocument(paths["pdf"])
    pages = [i for i in range(len(doc)) if "pressure [bar(a)]" in doc[i].get_textpage().get_text_range()]
    assert pages, "no page carries the pressure plot"
    img = doc[pages[0]].render(scale=1.5).to_pil().convert("RGB")
    img.save(tmp_path / "plot-page.png")  # kept for a look when the test fails
    a = np.asarray(img).astype(int)
    ink = np.any(a < 235, axis=2).mean()
    assert ink > 0.03, f"the plot page is nearly blank ({ink:.1%} inked)"
    # the engine figure's step colours (figures.py: #1f77b4 fill, #d62728 blow-down) are drawn
    for rgb in ((0x1F, 0x77, 0xB4), (0xD6, 0x27, 0x28)):
        near = np.all(np.abs(a - np.array(rgb)) < 30, axis=2).sum()
        assert near > 200, f"colour {rgb} of a plotted line is missing ({near} px)"


def test_missing_chromium_is_one_clear_error(demo, tmp_path, monkeypatch):
    _, paths = demo
    monkeypatch.setenv("AIRTANK_CHROMIUM", str(tmp_path / "no-such-chromium"))
    with pytest.raises(InputError, match="apt-get install chromium") as ei:
        html_to_pdf(paths["report"], tmp_path / "x.pdf")
    assert ei.value.param == "pdf"
    assert not (tmp_path / "x.pdf").exists()


def test_missing_playwright_names_the_package(demo, tmp_path, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "playwright.sync_api", None)  # import raises ImportError
    with pytest.raises(InputError, match=r"pip install playwright") as ei:
        html_to_pdf(demo[1]["report"], tmp_path / "x.pdf")
    assert "apt-get install chromium" in ei.value.message and ei.value.param == "pdf"


def test_cli_pdf(tmp_path, capsys):
    import json

    from airtank.cli.main import main

    out = tmp_path / "out"
    case = str(EXAMPLES / "case-discharge.toml")
    assert main(["run", case, "--out", str(out), "--pdf", "--json"]) == 0
    files = json.loads(capsys.readouterr().out)["files"]
    assert Path(files["pdf"]) == out / "report.pdf"
    assert (out / "report.pdf").read_bytes()[:5] == b"%PDF-"
    assert (out / "report.html").exists()
    assert main(["run", case, "--out", str(out), "--pdf", "--no-report"]) == 2
    err = capsys.readouterr().err
    assert "--no-report" in err and len(err.strip().splitlines()) == 1
