"""The HTML report in a real headless browser: no network request, no console error, drawn figures.

Needs Debian's ``chromium`` and Playwright for Python (driven with ``executable_path``, so no
browser download); skipped where either is missing. Run as a script it takes the README's
screenshots of a report, from the top of a section down: ``python -m tests.reports.test_browser
case/report.html docs/safety_case.png '#gsn'`` (and ``docs/safety_case_figures.png '#graph'``).
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path
from typing import Any

import pytest

from reports.evidence import Evidence
from reports.render import render

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def _open(driver: Any, page_file: Path, requests: list[str], errors: list[str]) -> tuple[Any, Any]:
    assert CHROMIUM is not None
    browser = driver.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
    page = browser.new_page(viewport={"width": 1280, "height": 1000})
    page.on("request", lambda request: requests.append(request.url))
    page.on("console", lambda message: errors.append(message.text) if message.type == "error" else None)
    page.on("pageerror", lambda error: errors.append(str(error)))
    page.goto(page_file.as_uri())
    page.wait_for_load_state("load")
    return browser, page


@pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not installed")
def test_report_opens_offline_and_draws_the_figures(tmp_path: Path, failing: Evidence) -> None:
    sync_api = pytest.importorskip("playwright.sync_api")
    page_file = render(failing, tmp_path / "out")["report.html"]
    requests: list[str] = []
    errors: list[str] = []
    with sync_api.sync_playwright() as driver:
        browser, page = _open(driver, page_file, requests, errors)
        try:
            assert page.locator("#gsn svg").count() == 1
            shot = page.locator("#gsn svg").screenshot(path=str(tmp_path / "diagram.png"))
            graph = page.locator("#graph-figure svg").screenshot()
            colours = page.evaluate(
                "() => [...document.querySelectorAll('.gsn-node > :first-of-type')]"
                ".map(e => getComputedStyle(e).stroke)"
            )
            shaded = page.evaluate(
                "() => [...document.querySelectorAll('.graph-node rect')].map(e => getComputedStyle(e).fill)"
            )
            timelines = page.locator("#timeline-figures svg").count()
            bars = page.locator("rect.active").count()
            thresholds = page.locator("line.threshold").count()
        finally:
            browser.close()
    assert [url for url in requests if not url.startswith("file:")] == []
    assert errors == []
    assert "rgb(198, 40, 40)" in colours  # a red, not-supported node
    assert len(set(shaded)) >= 2  # the graph's options carry different shades
    assert timelines == len(failing.scenarios) + 1 and bars >= timelines
    assert thresholds == 2
    _assert_drawn(shot)
    _assert_drawn(graph, size=120)


def _assert_drawn(png: bytes, size: int = 400) -> None:
    """The screenshot is a real picture: many distinct colours, not a blank or single-colour image."""
    import io

    from PIL import Image

    image = Image.open(io.BytesIO(png)).convert("RGB")
    assert image.width > size and image.height > size
    colours = image.getcolors(maxcolors=1 << 20) or []
    assert len(colours) > 20
    white = sum(count for count, rgb in colours if rgb == (255, 255, 255))
    assert white < 0.97 * image.width * image.height


def screenshot(page_file: Path, out: Path, anchor: str) -> None:
    """A 1280x1000 picture of the page from the element ``anchor`` (a CSS selector) down."""
    from playwright.sync_api import sync_playwright

    requests: list[str] = []
    errors: list[str] = []
    with sync_playwright() as driver:
        browser, page = _open(driver, page_file.resolve(), requests, errors)
        try:
            page.evaluate(f"() => window.scrollTo(0, document.querySelector({anchor!r}).offsetTop - 40)")
            page.screenshot(path=str(out))
        finally:
            browser.close()
    if errors or [url for url in requests if not url.startswith("file:")]:
        raise SystemExit(f"the page logged errors {errors} or made requests {requests}")


if __name__ == "__main__":
    screenshot(Path(sys.argv[1]), Path(sys.argv[2]), sys.argv[3])
