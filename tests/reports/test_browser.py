"""The HTML report in a real headless browser: no network request, no console error, a drawn diagram.

Needs Debian's ``chromium`` and Playwright for Python (driven with ``executable_path``, so no
browser download); skipped where either is missing.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from reports.evidence import Evidence
from reports.render import render

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not installed")
def test_report_opens_offline_and_draws_the_diagram(tmp_path: Path, failing: Evidence) -> None:
    sync_api = pytest.importorskip("playwright.sync_api")
    page_file = render(failing, tmp_path / "out")["report.html"]
    requests: list[str] = []
    errors: list[str] = []
    with sync_api.sync_playwright() as driver:
        browser = driver.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 900})
            page.on("request", lambda request: requests.append(request.url))
            page.on(
                "console", lambda message: errors.append(message.text) if message.type == "error" else None
            )
            page.on("pageerror", lambda error: errors.append(str(error)))
            page.goto(page_file.as_uri())
            page.wait_for_load_state("load")
            diagram = page.locator(".diagram svg")
            assert diagram.count() == 1
            shot = diagram.screenshot(path=str(tmp_path / "diagram.png"))
            colours = page.evaluate(
                "() => [...document.querySelectorAll('.gsn-node > :first-of-type')]"
                ".map(e => getComputedStyle(e).stroke)"
            )
        finally:
            browser.close()
    assert [url for url in requests if not url.startswith("file:")] == []
    assert errors == []
    assert "rgb(198, 40, 40)" in colours  # a red, not-supported node
    _assert_drawn(shot)


def _assert_drawn(png: bytes) -> None:
    """The screenshot is a real picture: many distinct colours, not a blank or single-colour image."""
    import io

    from PIL import Image

    image = Image.open(io.BytesIO(png)).convert("RGB")
    assert image.width > 400 and image.height > 400
    colours = image.getcolors(maxcolors=1 << 20) or []
    assert len(colours) > 20
    white = sum(count for count, rgb in colours if rgb == (255, 255, 255))
    assert white < 0.97 * image.width * image.height
