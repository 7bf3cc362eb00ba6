"""Take the screenshots in docs/screenshots/ with the browser tests' Playwright setup.

    .venv/bin/python docs/screenshots/take.py

Starts the web app on a free port, fills the form, runs a discharge and saves
``app.png`` (form, numbers and plot), ``app-validation.png`` (a bare '7 bar' refused) and
``fit.png`` (a tank log uploaded and fitted), ``calc.png`` (the receiver-sizing calculator) and
``workflow-system.png`` (the system example as a form, run, with its report);
runs ``examples/demo.toml`` into a temporary directory and saves ``report.png`` (the top
of the HTML report with its plot).  Needs Debian's /usr/bin/chromium.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]


def main() -> int:
    from airtank.cases import run_case
    from airtank.report import write_report
    from airtank.web._testing import CHROMIUM, chromium, serve

    if not Path(CHROMIUM).exists():
        print(f"{CHROMIUM} is not installed: apt-get install chromium", file=sys.stderr)
        return 2
    with serve() as url, chromium() as browser:
        page = browser.new_page(viewport={"width": 1280, "height": 900}, device_scale_factor=1)
        page.goto(url + "/")
        page.select_option("#f-kind", "discharge")
        page.fill("#f-title", "50 L receiver blown down through a 3 mm orifice")
        page.fill("#f-tank-volume", "50 L")
        page.fill("#f-tank-p0", "7 bar")
        page.wait_for_function("() => document.querySelector('[data-error=\"tank.p0\"]').textContent.length > 0")
        page.screenshot(path=str(HERE / "app-validation.png"), clip={"x": 0, "y": 0, "width": 1280, "height": 520})
        page.fill("#f-tank-p0", "7 bar(g)")
        page.fill("#f-outlet", "d=3 mm, cd=0.8")
        page.fill("#f-until", "0.5 bar(g)")
        page.fill("#f-ambient", "20 degC")
        page.select_option("#f-thermal", "heat-transfer")
        page.click("#run")
        page.wait_for_selector("#plot .main-svg", timeout=60000)
        page.wait_for_timeout(500)
        page.screenshot(path=str(HERE / "app.png"), full_page=True)

        fp = browser.new_page(viewport={"width": 1280, "height": 900}, device_scale_factor=1)
        fp.goto(url + "/fit")
        fp.set_input_files("#f-log", str(ROOT / "examples" / "logs" / "discharge_isothermal.csv"))
        fp.fill("#f-volume", "10 L")
        fp.click("#fit")
        fp.wait_for_selector("#plot .main-svg", timeout=60000)
        fp.wait_for_timeout(500)
        fp.screenshot(path=str(HERE / "fit.png"), full_page=True)

        cp = browser.new_page(viewport={"width": 1280, "height": 900}, device_scale_factor=1)
        cp.goto(url + "/calc")
        cp.fill('#calc-size-general input[name="demand"]', "150 ft^3 FAD")
        cp.fill('#calc-size-general input[name="dp"]', "1 bar")
        cp.click("#calc-size-general button.run")
        cp.wait_for_selector('#calc-size-general td[data-key="V_m3"]', state="attached", timeout=30000)
        cp.wait_for_function("() => document.querySelector('#calc-size-general .status').textContent === 'done'")
        cp.screenshot(path=str(HERE / "calc.png"), full_page=True)

        wp = browser.new_page(viewport={"width": 1280, "height": 900}, device_scale_factor=1)
        wp.goto(url + "/workflow/system")
        wp.wait_for_selector("#w-receiver-volume", timeout=30000)
        wp.click("#run")
        wp.wait_for_selector('#summary td[data-key="cycles_per_hour"]', timeout=60000)
        wp.frame_locator("#report").locator(".main-svg").first.wait_for(timeout=60000)
        wp.evaluate("() => window.scrollTo(0, 0)")
        wp.wait_for_timeout(500)
        wp.screenshot(path=str(HERE / "workflow-system.png"))
        wp.evaluate("() => document.getElementById('results').scrollIntoView()")
        wp.wait_for_timeout(300)
        wp.screenshot(path=str(HERE / "workflow-system-results.png"))

        with tempfile.TemporaryDirectory() as d:
            paths = write_report(run_case(ROOT / "examples" / "demo.toml"), d)
            rp = browser.new_page(viewport={"width": 1200, "height": 1500}, device_scale_factor=1)
            rp.goto(paths["report"].as_uri())
            rp.wait_for_selector("#plot-0 .main-svg", timeout=60000)
            rp.wait_for_timeout(500)
            rp.screenshot(path=str(HERE / "report.png"))
    for n in ("app.png", "app-validation.png", "fit.png", "calc.png", "workflow-system.png",
              "workflow-system-results.png", "report.png"):
        print(f"wrote {HERE / n}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
