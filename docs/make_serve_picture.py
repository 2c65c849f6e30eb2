"""Regenerate the README's picture of the web designer: ``python docs/make_serve_picture.py``.

Starts ``leaffab serve`` on the bundled paper prototype (without its ``[calibration]``, as the
browser tests serve it) on a free loopback port, opens the page in headless Chromium
(Playwright driving Debian's /usr/bin/chromium, as the browser tests do) at 1280 x 900 px, waits
until every view is drawn and writes ``docs/img/serve.png``. The tests never write it: they call
:func:`picture` with a temporary file.
"""

from __future__ import annotations

import shutil
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

OUT = Path(__file__).resolve().parent / "img" / "serve.png"
WIDTH_PX, HEIGHT_PX = 1280, 900
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--no-first-run", "--disable-sync"]
SETTLED = "window.leaffab && window.leaffab.timings.length > 0 && !window.leaffab.pendingLayers"


def picture(page, path: Path, *, width_px: int = WIDTH_PX, height_px: int = HEIGHT_PX) -> Path:
    """Write a screenshot of the served page ``page`` (a Playwright page) at ``width_px`` x
    ``height_px`` to ``path``, once every view of its latest change is drawn."""
    from leaffab import atomic

    page.set_viewport_size({"width": width_px, "height": height_px})
    end = time.monotonic() + 120.0
    while not page.evaluate(SETTLED):  # the page's CSP forbids the eval behind wait_for_function
        if time.monotonic() > end:
            raise SystemExit("the page did not finish drawing within 120 s")
        time.sleep(0.03)
    page.wait_for_timeout(100)  # a resize reflows the layout; let it paint
    atomic.write_bytes(path, page.screenshot())
    return path


def main() -> int:
    from playwright.sync_api import sync_playwright

    from leaffab.design import dump_design, load_design
    from leaffab.resources import template_path
    from leaffab.web.server import serve_in_thread

    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        raise SystemExit("headless Chromium (Debian package 'chromium') is not installed")
    with tempfile.TemporaryDirectory() as tmp:
        design = Path(tmp) / "paper-prototype.toml"
        design.write_text(dump_design(replace(load_design(template_path("paper-prototype")), calibration=None)))
        server = serve_in_thread(design)
        try:
            with sync_playwright() as p:
                browser = p.chromium.launch(executable_path=chromium, args=FLAGS)
                page = browser.new_page(viewport={"width": WIDTH_PX, "height": HEIGHT_PX})
                page.goto(server.url)
                picture(page, OUT)
                browser.close()
        finally:
            server.stop()
    print(OUT, f"{OUT.stat().st_size / 1024:.0f} kB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
