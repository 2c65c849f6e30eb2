"""Latency, measured in the browser: after a change in ``leaffab serve``'s page, how long
until the pattern and landscape are redrawn (target < 300 ms) and until every laser layer is
(target < 2 s), on the paper prototype (with its bundled test data).

The page times each change itself (``performance.now()`` from the input event to the redraw,
``window.leaffab.timings``); this script starts the server on a free loopback port, drives headless
Chromium with Playwright, cycles through n_cell, L1_mm and [pet] gap_mm edits and prints medians and maxima,
at a phone's width (390 px) and a desktop's (1280 px), with the load average before each (the
targets hold on an idle machine; on a shared one say how busy it was).

Run: ``python benchmarks/bench_serve.py [changes]``.
"""

from __future__ import annotations

import os
import statistics
import sys
import time

FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
         "--disable-component-update", "--no-first-run", "--disable-sync"]


def _wait(page, expression: str, timeout_s: float = 120.0) -> None:
    end = time.monotonic() + timeout_s
    while not page.evaluate(expression):
        if time.monotonic() > end:
            raise TimeoutError(expression)
        time.sleep(0.01)


def main(changes: int = 10, width: int = 1280) -> None:
    from playwright.sync_api import sync_playwright

    from leaffab.web.server import serve_in_thread

    load = os.getloadavg()[0]
    server = serve_in_thread()
    edits = ([("#f-pattern-n_cell", str(v)) for v in (6, 5)] + [("#f-pattern-L1_mm", str(v)) for v in (72, 70)]
             + [("#f-pet-gap_mm", str(v)) for v in (9.5, 11.5)])
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=FLAGS)
            page = browser.new_page(viewport={"width": width, "height": 844 if width < 800 else 900})
            page.goto(server.url)
            _wait(page, "window.leaffab.timings.length > 0 && !window.leaffab.pendingLayers")
            for i in range(changes):
                selector, value = edits[i % len(edits)]
                page.fill(selector, value)
                _wait(page, f"window.leaffab.timings.length > {i + 1} && !window.leaffab.pendingLayers")
            timings = page.evaluate("window.leaffab.timings").copy()[1:]  # the first is the page load
            browser.close()
    finally:
        server.stop()
    views = [t["views_ms"] for t in timings]
    layers = [t["layers_ms"] for t in timings]
    print(f"leaffab serve, paper prototype, {len(timings)} changes measured in Chromium at {width} px "
          f"(load average before: {load:.1f} on {os.cpu_count()} cores):")
    print(f"  pattern + landscape + trigger redrawn: median {statistics.median(views):7.1f} ms, "
          f"max {max(views):7.1f} ms  (target < 300 ms)")
    print(f"  all laser layers redrawn:              median {statistics.median(layers):7.1f} ms, "
          f"max {max(layers):7.1f} ms  (target < 2000 ms)")


if __name__ == "__main__":
    for w in (390, 1280):
        main(int(sys.argv[1]) if len(sys.argv) > 1 else 10, width=w)
