"""The HTML report (rendered in headless Chromium) and the full ``leaffab build``."""

import json
import os
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest

from leaffab.resources import template_path

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
needs_chromium = pytest.mark.skipif(CHROMIUM is None, reason="headless Chromium (Debian package 'chromium') not installed")


def chromium(*args, tmp_path):
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
           "--disable-background-networking", "--disable-component-update", "--disable-sync",
           "--enable-logging=stderr", "--v=0", f"--user-data-dir={tmp_path / 'chrome-profile'}", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    d = tmp_path_factory.mktemp("report")
    drops = d / "drops.csv"
    drops.write_text("height_mm,outcome\n250,no_trigger\n300,no_trigger\n360,grasp\n420,grasp\n560,trigger_no_hold\n")
    from leaffab.cli import main

    assert main(["report", str(template_path("paper-prototype")), "--drops", str(drops), "-o", str(d / "report.html")]) == 0
    return d


def test_report_is_self_contained(report):
    html = (report / "report.html").read_text()
    assert "<script src" not in html and "<link" not in html
    assert not re.search(r'(src|href)="(https?:)?//', html)
    assert html.count('<img src="data:image/svg+xml;base64,') >= 10


def test_report_states_the_threshold_and_interval_of_predict(report, run_cli):
    code, out, err = run_cli("predict", template_path("paper-prototype"), "--json")
    assert code == 0, err
    pred = json.loads(out)
    html = (report / "report.html").read_text()
    lo, hi = pred["threshold_height_interval_m"]
    assert f"h* = {pred['threshold_height_m'] * 1000:.1f} mm" in html
    assert f"95 % interval {lo * 1000:.1f} mm to {hi * 1000:.1f} mm: the calibration fit's standard errors only" in html
    code, out, err = run_cli("predict", template_path("paper-prototype"))
    assert code == 0, err
    assert f"{lo * 1000:.1f} .. {hi * 1000:.1f} mm (the calibration fit's standard errors only)" in out
    side = json.loads((report / "report.json").read_text())
    assert side["prediction"]["threshold_height_m"] == pytest.approx(pred["threshold_height_m"], rel=1e-12)
    # Predicted h* about 293 mm: the 300 mm no-trigger disagrees, the 360 mm grasp agrees; 4 of 5.
    assert side["drops"] == {"agree": 4, "trials": 5, "file": str(report / "drops.csv")}
    assert "4 of 5 drop trials agree with the prediction" in html
    for section in ("Crease pattern", "Laser-cut layers", "Crease calibration", "Energy landscape", "Drop threshold",
                    "PET gap tuning", "Assembly", "Versions and inputs"):
        assert f">{section}</h2>" in html
    # both barriers, and which one h* rests on (docs/model.md §4a)
    assert side["landscape"]["min_path_barrier_J"] == pytest.approx(pred["min_path_barrier_J"], rel=1e-12)
    assert f"lowest over all rigid motions {pred['min_path_barrier_J'] * 1000:.3f} mJ" in html
    assert "lowest over all rigid motions</td>" in html and "the uniform path</td>" in html


@needs_chromium
def test_report_renders_in_chromium_with_every_figure_and_no_console_errors(report, tmp_path):
    url = (report / "report.html").as_uri()
    dom = chromium("--virtual-time-budget=5000", "--dump-dom", url, tmp_path=tmp_path)
    assert dom.returncode == 0, dom.stderr[-2000:]
    loaded = re.search(r'data-figures-loaded="(\d+)/(\d+)"', dom.stdout)
    assert loaded, "the page's load check did not run"
    ok, total = map(int, loaded.groups())
    assert total >= 10 and ok == total
    console = [line for line in dom.stderr.splitlines() if "CONSOLE" in line or "Uncaught" in line]
    assert console == []

    shot = tmp_path / "shot.png"
    r = chromium("--window-size=1200,3000", f"--screenshot={shot}", url, tmp_path=tmp_path)
    assert r.returncode == 0 and shot.exists(), r.stderr[-2000:]
    from PIL import Image

    img = np.asarray(Image.open(shot).convert("RGB"))
    assert img.shape[:2] == (3000, 1200)
    # The figures put colour on the page: crease lines, the calibration loops, the headline box.
    coloured = np.abs(img.astype(int) - img.mean(axis=2, keepdims=True)).max(axis=2) > 40
    assert coloured.mean() > 0.002
    assert len(np.unique(img.reshape(-1, 3)[::37], axis=0)) > 200


def test_build_with_the_bundled_defaults_writes_every_output_from_any_folder(bundled_build):
    r, out = bundled_build
    assert r.returncode == 0, r.stderr
    names = {p.name for p in out.iterdir() if p.name != ".leaffab-files.json"}  # the build record
    layers = ["paper_bottom", "vhb", "nylon", "adta", "paper_top", "pet_adhesive", "pet"]
    expected = {"pattern.fold", "pattern.svg", "manifest.json", "assembly.md", "calibration.json", "calibration.svg",
                "prediction.json", "report.html", "report.json"} | {f"{l}.{x}" for l in layers for x in ("dxf", "svg")}
    assert names == expected
    pred = json.loads((out / "prediction.json").read_text())
    cal = json.loads((out / "calibration.json").read_text())
    # by hand (docs/model.md §6): dE_g = n/2 k_B rest^2, k_B = kappa w_eff with the calibrated
    # kappa and rest angle, w_eff on the covered length of the laminate as cut from the design file
    # (its own 71.8 deg sets the set-backs; tests/_hand.py)
    import math

    from _hand import prototype_covered_length_mm

    rest = cal["rest_angle"]["value"]
    ell = prototype_covered_length_mm()
    w = ell - math.floor(ell / 12.5)
    h = 2.5 * cal["kappa_per_width"]["value"] * w * math.radians(rest) ** 2 / 1000 / (0.0223 * 9.80665)
    assert pred["threshold_height_m"] == pytest.approx(h, rel=1e-6)
    assert cal["kappa_per_width"]["value"] == pytest.approx(0.76, rel=0.01)
    # not a terminal: no progress lines; the one note is the PET bond check's (docs/model.md §8)
    assert r.stdout.count("\n") == len(expected)
    assert [ln for ln in r.stderr.splitlines() if not ln.startswith("leaffab: note: the PET bonds")] == []


def test_build_is_byte_identical_on_rerun(tmp_path, run_cli):
    for d in ("a", "b"):
        assert run_cli("build", template_path("theory-identical-kappa"), "-o", tmp_path / d)[0] == 0
    a = sorted((tmp_path / "a").iterdir())
    assert [p.name for p in a] == sorted(p.name for p in (tmp_path / "b").iterdir())
    for p in a:
        assert p.read_bytes() == (tmp_path / "b" / p.name).read_bytes(), p.name


def test_failed_build_leaves_no_file(tmp_path, run_cli):
    design = tmp_path / "d.toml"
    design.write_text("[pattern]\nn_cell = 5\nL1_mm = 70.0\nL2_mm = 30.0\n[fabrication]\nsheet_mm = [100.0, 100.0]\n")
    code, _, err = run_cli("build", design, "-o", tmp_path / "out")
    assert code == 2 and err.startswith("leaffab: error:") and "sheet" in err
    assert not (tmp_path / "out").exists()


def _build_on_a_terminal(tmp_path, *flags, timeout_s: float) -> tuple[int, str]:
    """(exit code, what stderr showed) of ``leaffab build`` of the theory design with stderr on a pty."""
    import pty

    master, slave = pty.openpty()
    try:
        r = subprocess.run([sys.executable, "-m", "leaffab", "build", str(template_path("theory-identical-kappa")),
                            "-o", str(tmp_path / "out"), *flags], stdout=subprocess.DEVNULL, stderr=slave,
                           timeout=timeout_s)
        os.close(slave)
        chunks = []
        while True:
            try:
                data = os.read(master, 4096)
            except OSError:
                break
            if not data:
                break
            chunks.append(data)
    finally:
        os.close(master)
    return r.returncode, b"".join(chunks).decode()


def test_build_shows_progress_on_a_terminal_only(tmp_path):
    code, text = _build_on_a_terminal(tmp_path, timeout_s=120)
    assert code == 0
    # numbered steps with their elapsed time, and the report's counted stages inside its step
    assert re.search(r"leaffab: build 2/4: cut files \[\d\d:\d\d\]", text), text[-2000:]
    assert "leaffab: build 4/4: report: design space" in text
    assert "leaffab: build: writing" in text


def test_build_quiet_on_a_terminal_shows_no_progress_and_json_progress_is_one_object_a_line(tmp_path):
    from leaffab.progress import parse_json_line

    code, text = _build_on_a_terminal(tmp_path, "--quiet", timeout_s=300)
    assert code == 0
    shown = text.splitlines()
    assert shown and all(line.startswith("leaffab: note: ") for line in shown), shown  # notes stay, no bars
    r = subprocess.run([sys.executable, "-m", "leaffab", "--progress-json", "build",
                        str(template_path("theory-identical-kappa")), "-o", str(tmp_path / "out2")],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    lines = r.stderr.splitlines()
    events = [parse_json_line(line) for line in lines if not line.startswith("leaffab: note: ")]
    assert events and all(e is not None for e in events), r.stderr  # each other line is one JSON object
    stages = [e["stage"] for e in events]
    assert stages[0] == "build 1/4: crease pattern" and stages[-1].startswith("build: writing")
    counted = [e for e in events if e["total"] is not None]
    assert counted and all(0 <= e["done"] <= e["total"] for e in counted)
    assert all(e["elapsed_s"] >= 0 for e in events)


def _report_text_outside(html: str, skip: tuple[str, ...]) -> list[str]:
    """The text of ``html`` that lies outside every element named in ``skip``, line by line."""
    from html.parser import HTMLParser

    class Text(HTMLParser):
        def __init__(self):
            super().__init__()
            self.depth, self.lines = 0, []

        def handle_starttag(self, tag, attrs):
            self.depth += tag in skip

        def handle_endtag(self, tag):
            self.depth -= tag in skip

        def handle_data(self, data):
            if self.depth == 0:
                self.lines += data.splitlines()

    t = Text()
    t.feed(html)
    return t.lines


def test_every_table_of_the_report_renders_as_an_html_table(report):
    from html.parser import HTMLParser

    html = (report / "report.html").read_text()
    # No Markdown table left as text anywhere (a table's own cells and the design file's <pre> aside).
    # A Markdown table row starts and ends with a pipe ("M = k |rho - rest|" inside a sentence is none).
    pipes = [line for line in _report_text_outside(html, ("table", "pre", "script", "style"))
             if line.strip().startswith("|") and line.strip().endswith("|") and line.count("|") >= 2]
    assert pipes == []

    class Tables(HTMLParser):
        def __init__(self):
            super().__init__()
            self.tables, self.stack = [], []

        def handle_starttag(self, tag, attrs):
            if tag == "table":
                self.tables.append({"th": 0, "rows": []})
            elif tag == "tr" and self.tables:
                self.tables[-1]["rows"].append(0)
            elif tag == "th" and self.tables:
                self.tables[-1]["th"] += 1
            elif tag == "td" and self.tables:
                self.tables[-1]["rows"][-1] += 1

    t = Tables()
    t.feed(html)
    # The assembly's "Laser layers per file" table: one row per layer file, four columns, in the report.
    assembly = (report / "assembly.md").read_text() if (report / "assembly.md").exists() else None
    by_header = [tb for tb in t.tables if tb["th"] == 4 and len(tb["rows"]) == 8]
    assert by_header, "the assembly's layer-file table is not an HTML table"
    for tb in t.tables:  # every table is rectangular: each body row has as many cells as the header
        assert all(n == tb["th"] for n in tb["rows"][1:]), tb
    assert assembly is None or assembly.count("| --- |") >= 1


@pytest.mark.parametrize("width", [390, 1280])
def test_the_report_fits_the_screen_and_its_layer_details_are_readable(report, width):
    sync_api = pytest.importorskip("playwright.sync_api")
    if CHROMIUM is None:
        pytest.skip("headless Chromium not installed")
    from leaffab.design import load_design

    strip_mm = load_design(template_path("paper-prototype")).pet.strip_width_mm
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=["--headless", "--no-sandbox", "--disable-gpu"])
        page = browser.new_page(viewport={"width": width, "height": 900})
        page.goto((report / "report.html").as_uri())
        page.wait_for_timeout(200)
        assert page.evaluate("document.documentElement.scrollWidth") <= width
        # A table wider than the screen scrolls inside its own box; the page does not widen.
        assert page.evaluate("[...document.querySelectorAll('table')].every(t => t.closest('.table'))")
        # The PET strip in the PET layer's detail square is wide enough to read its cuts.
        shown = page.evaluate("""() => { const img = document.querySelector('figure[data-layer="pet"] img.detail');
            return [img.getBoundingClientRect().width, Number(img.dataset.windowMm), img.naturalWidth]; }""")
        px, window_mm, natural = shown
        assert natural > 0 and window_mm > strip_mm
        assert strip_mm * px / window_mm >= 30, shown
        # Opening a layer's full sheet shows it at 4 px per mm, scrolled inside its own box.
        page.click('figure[data-layer="pet"] details.zoom summary')
        full = page.evaluate("""() => { const d = document.querySelector('figure[data-layer="pet"] details.zoom');
            const img = d.querySelector('img'), box = d.querySelector('.canvas');
            return [img.getBoundingClientRect().width, box.getBoundingClientRect().width]; }""")
        from leaffab.asbuilt import fabricate  # the layers as cut, as the report draws them

        fab = fabricate(load_design(template_path("paper-prototype")))
        x0, _, x1, _ = fab.marks.frame_mm
        assert full[0] == pytest.approx(4 * (x1 - x0 + fab.kerf_mm), abs=4) and full[1] <= width  # 1 px borders
        assert page.evaluate("document.documentElement.scrollWidth") <= width
        browser.close()


def test_the_report_writes_units_as_the_readme_does(report):
    html = (report / "report.html").read_text()
    assert "N mm/(rad mm)" not in html and "mJ per N" not in html
    assert "N*mm/rad/mm" in html


def test_monostable_design_still_gets_a_report_that_says_why_there_is_no_threshold(tmp_path, run_cli):
    design = tmp_path / "flat.toml"
    design.write_text("[pattern]\nn_cell = 5\nL1_mm = 70.0\nL2_mm = 30.0\n"
                      "[creases.main]\nkappa = 1.0\nrest_angle_deg = 0.0\n[creases.sub]\nkappa = 1.0\n"
                      "[creases.boundary]\nkappa = 1.0\nrest_angle_deg = 0.0\n[pet]\ncreases = []\n")
    code, _, err = run_cli("build", design, "-o", tmp_path / "out")
    assert code == 0, err
    assert "no prediction.json" in err and "not bistable" in err
    names = {p.name for p in (tmp_path / "out").iterdir()}
    assert "report.html" in names and "prediction.json" not in names
    html = (tmp_path / "out" / "report.html").read_text()
    assert "No drop triggers this design" in html and ">Drop threshold</h2>" not in html
    side = json.loads((tmp_path / "out" / "report.json").read_text())
    assert side["prediction"] is None and side["landscape"]["stable_states"] == 1
