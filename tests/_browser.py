"""Helpers of the browser tests: Playwright driving Debian's /usr/bin/chromium (it downloads no
browser of its own), and polling the page's own hooks (its CSP forbids the eval behind
Playwright's wait_for_function)."""

from __future__ import annotations

import contextlib
import shutil
import time

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--no-first-run", "--disable-sync"]


def wait_for(page, expression: str, timeout_s: float = 120.0):
    """Poll a JS expression until it is truthy; its value."""
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        value = page.evaluate(expression)
        if value:
            return value
        time.sleep(0.03)
    raise AssertionError(f"timed out waiting for {expression}")


def settle(page, what: str = "Layers"):
    """Wait until the page has shown the views (``Views``) or everything (``Layers``) of its latest
    change."""
    wait_for(page, f"window.leaffab && window.leaffab.timings.length > 0 && !window.leaffab.pending{what}")


def in_viewport(page, selector: str) -> bool:
    """Whether the element is wholly on screen (not scrolled away, not under nothing)."""
    return page.eval_on_selector(selector, """e => { const r = e.getBoundingClientRect();
        return r.height > 0 && r.top >= 0 && r.bottom <= window.innerHeight && r.left >= 0 && r.right <= window.innerWidth; }""")


@contextlib.contextmanager
def open_page(browser, url: str, *, width: int, height: int):
    """A page of ``url`` in a new context of ``width`` x ``height`` px, settled; on leaving, the
    check every browser test shares: no console error, no page error, no request off the server."""
    context = browser.new_context(viewport={"width": width, "height": height}, accept_downloads=True)
    pg = context.new_page()
    problems, urls = [], []
    pg.on("console", lambda m: problems.append(f"console {m.type}: {m.text}") if m.type == "error" else None)
    pg.on("pageerror", lambda e: problems.append(f"page error: {e}"))
    context.on("request", lambda r: urls.append(r.url))
    pg.goto(url)
    settle(pg)
    yield pg
    context.close()
    assert problems == []
    assert urls and all(u.startswith(url) or u.startswith("blob:" + url.rstrip("/")) for u in urls), urls
