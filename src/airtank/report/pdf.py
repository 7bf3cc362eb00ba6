"""The PDF report (issue 19 item 5): ``airtank run CASE --out DIR --pdf``.

``report.pdf`` is ``report.html`` printed by a headless Chromium through Playwright
(``page.pdf()``): the same page, laid out by the report's ``@media print`` rules (A4,
tables that fit the page width, a page break before each section, folded details open,
no interactive controls).  Plotly draws the plots in the page, so they are in the PDF as
vector graphics at the page width.

Chromium: ``$AIRTANK_CHROMIUM`` if set, else the system's ``chromium`` (Debian:
``apt-get install chromium``), else the browser Playwright downloads
(``python -m playwright install chromium``).  Playwright itself is on PyPI
(``pip install 'airtank[pdf]'``).  Either missing gives one clear
:class:`~airtank.errors.InputError` naming what to install.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path
from typing import Any

__all__ = ["A4_CONTENT_WIDTH_PX", "chromium_executable", "html_to_pdf", "write_pdf_report"]

#: A4 (210 mm) minus two 12 mm margins at CSS 96 px/in: the width the plots are laid out at.
A4_CONTENT_WIDTH_PX = round((210 - 2 * 12) / 25.4 * 96)
_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run"]
_INSTALL = ("install Playwright (pip install 'airtank[pdf]', or pip install playwright) and a Chromium: "
            "apt-get install chromium (Debian/Ubuntu) or python -m playwright install chromium")


def chromium_executable() -> str | None:
    """The Chromium to print with: ``$AIRTANK_CHROMIUM``, the system's ``chromium``, or None
    (then Playwright's own downloaded browser is used, if any).

    Returns
    -------
    str or None
        The executable's path, as in docs/architecture.md (report/pdf.py).

    >>> chromium_executable() is None or isinstance(chromium_executable(), str)
    True
    """
    env = os.environ.get("AIRTANK_CHROMIUM")
    if env:
        return env
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        p = shutil.which(name)
        if p:
            return p
    return None


def html_to_pdf(html_path: str | Path, pdf_path: str | Path, *, timeout_s: float = 60.0) -> Path:
    """Print the report page ``html_path`` to ``pdf_path`` (A4, print CSS, plots drawn first).

    The page is opened offline (any request that is not a local file is refused), every
    plotly plot is waited for, ``<details>`` are opened, then Chromium prints it.

    Raises
    ------
    InputError
        Playwright or Chromium is missing (the message says what to install), or the page
        did not render within ``timeout_s`` [s].
    """
    from ..errors import InputError

    src = Path(html_path).resolve()
    dst = Path(pdf_path)
    if not src.is_file():
        raise InputError(f"report page {str(src)!r} does not exist", param="html_path")
    try:
        from playwright.sync_api import Error as PlaywrightError
        from playwright.sync_api import sync_playwright
    except ImportError:
        raise InputError(f"--pdf needs Playwright and a Chromium: {_INSTALL}", param="pdf") from None
    exe = chromium_executable()
    if exe is not None and not Path(exe).exists():
        raise InputError(f"--pdf: Chromium {exe!r} ($AIRTANK_CHROMIUM) does not exist; {_INSTALL}", param="pdf")
    ms = timeout_s * 1e3
    with sync_playwright() as pw:
        try:
            browser = pw.chromium.launch(executable_path=exe, args=_ARGS, headless=True)
        except PlaywrightError as exc:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise InputError(f"--pdf could not start Chromium ({first}); {_INSTALL}", param="pdf") from None
        try:
            page = browser.new_page(viewport={"width": A4_CONTENT_WIDTH_PX, "height": 1100})
            page.route("**/*", _offline)
            page.emulate_media(media="print")
            page.goto(src.as_uri(), wait_until="load", timeout=ms)
            n = page.evaluate("document.querySelectorAll('.plot .plotly-graph-div').length")
            try:
                page.wait_for_function(
                    f"document.querySelectorAll('.plot .plotly-graph-div .main-svg').length >= {n}",
                    timeout=ms)
            except PlaywrightError:
                raise InputError(f"--pdf: the plots of {src.name} did not render in {timeout_s:g} s",
                                 param="pdf") from None
            page.evaluate("document.querySelectorAll('details').forEach(d => d.open = true)")
            dst.parent.mkdir(parents=True, exist_ok=True)
            page.pdf(path=str(dst), format="A4", print_background=True, prefer_css_page_size=True,
                     margin={"top": "12mm", "bottom": "14mm", "left": "12mm", "right": "12mm"},
                     display_header_footer=True, header_template="<span></span>",
                     footer_template='<div style="font-size:8px;width:100%;text-align:center;color:#777">'
                                     '<span class="title"></span> · page <span class="pageNumber"></span>'
                                     ' of <span class="totalPages"></span></div>')
        finally:
            browser.close()
    return dst


def _offline(route: Any) -> None:
    if route.request.url.startswith(("file://", "data:")):
        route.continue_()
    else:
        route.abort()


def write_pdf_report(case_result: Any, out: str | Path) -> dict[str, Path]:
    """Write the report files (:func:`~airtank.report.write_report`) and ``report.pdf`` beside them."""
    from . import write_report

    paths = write_report(case_result, out)
    paths["pdf"] = html_to_pdf(paths["report"], Path(out) / "report.pdf")
    return paths
