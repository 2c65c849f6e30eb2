"""The page of `leaffab serve` at a phone's width (390 px) and a desktop's (1280 px), in headless
Chromium: results first, an edit's effect on screen, errors in a banner at the top that links to
their field, an opened design redrawn everywhere (or why not, at the top), the capture window
and the build ZIP with their progress and Cancel, hints as the README writes them, one dE_g.

Every number the page shows is checked against the command line on the same design (a second
route: a separate process, no web code)."""

from __future__ import annotations

import io
import json
import re
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

pytest.importorskip("starlette")
pytest.importorskip("uvicorn")
sync_api = pytest.importorskip("playwright.sync_api")

from _browser import CHROMIUM, FLAGS, in_viewport, open_page, settle, wait_for  # noqa: E402

pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="headless Chromium (Debian package 'chromium') not installed")

ROOT = Path(__file__).resolve().parents[1]
DATA = "pet-crease-cyclic-100.csv"


def cli(*args, cwd=None) -> str:
    r = subprocess.run([sys.executable, "-m", "leaffab", *map(str, args)], capture_output=True, text=True, cwd=cwd,
                       timeout=600)
    assert r.returncode == 0, r.stderr
    return r.stdout


@pytest.fixture(scope="module")
def server():
    from leaffab.web.server import serve_in_thread

    srv = serve_in_thread(None)  # the bundled prototype with its bundled test data, as `leaffab serve`
    yield srv
    srv.stop()


@pytest.fixture(scope="module")
def browser():
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        yield b
        b.close()


@pytest.fixture(params=[390, 1280], ids=["phone", "desktop"])
def width(request):
    return request.param


@pytest.fixture
def page(browser, server, width):
    with open_page(browser, server.url, width=width, height=844 if width < 800 else 900) as pg:
        yield pg


def all_views_current(page) -> bool:
    """Every view shows the latest design the page sent (none left from an earlier one)."""
    return page.evaluate("""() => { const seq = String(window.leaffab.seq);
        const views = ['#design-name', '#summary', '#trigger', '#pattern-view', '#landscape-view', '#fold-view',
                       '#layers-view'].map(s => document.querySelector(s));
        return views.every(v => v.dataset.seq === seq) && !document.querySelector('#views .stale'); }""")


def header_bottom(page) -> float:
    return page.eval_on_selector("#top", "e => e.getBoundingClientRect().bottom")


def test_the_results_come_first_on_a_phone_and_beside_the_form_on_a_desktop(page, width):
    assert page.evaluate("document.documentElement.scrollWidth") <= width
    form = page.eval_on_selector("#design-form", "e => e.getBoundingClientRect().toJSON()")
    views = page.eval_on_selector("#views", "e => e.getBoundingClientRect().toJSON()")
    if width < 800:
        assert views["top"] < form["top"] and views["bottom"] <= form["top"]  # results, then the form
        assert in_viewport(page, "#trigger")  # the first thing under the header is the trigger height
    else:
        assert form["right"] <= views["left"] and abs(form["top"] - views["top"]) < 2  # side by side
    assert in_viewport(page, "#summary")


def test_an_edit_far_down_the_form_shows_its_effect_on_screen(page):
    want = re.search(r"h\* = ([\d.]+) mm", cli("predict", "--ball-mass", "30")).group(1)
    # near the end of the form: the user scrolls there and types; the page must not jump away
    page.eval_on_selector("#f-ball-mass_g", "e => e.scrollIntoView({block: 'center'})")
    page.fill("#f-ball-mass_g", "30")
    settle(page)
    assert in_viewport(page, "#f-ball-mass_g") and in_viewport(page, "#summary")
    assert f"h* = {want} mm" in page.inner_text("#summary")


def test_an_error_shows_in_a_banner_at_the_top_whose_link_reaches_its_field(page):
    page.evaluate("window.scrollTo(0, document.body.scrollHeight)")
    page.fill("#f-pattern-n_cell", "2")
    settle(page, "Views")
    assert in_viewport(page, "#banner") and "must be >= 3" in page.inner_text("#banner")
    page.evaluate("window.scrollTo(0, 0)")
    page.click('#banner a[data-field="f-pattern-n_cell"]')
    assert page.evaluate("document.activeElement.id") == "f-pattern-n_cell"
    assert in_viewport(page, "#f-pattern-n_cell")
    assert page.eval_on_selector("#f-pattern-n_cell", "e => e.getBoundingClientRect().top") >= header_bottom(page)
    assert "last design that worked (paper-prototype)" in page.inner_text("#banner")
    page.fill("#f-pattern-n_cell", "6")
    settle(page)
    assert page.is_hidden("#banner") and all_views_current(page)


def _twelve(folder: Path) -> Path:
    design = folder / "twelve.toml"
    design.write_text(f'[design]\nname = "twelve"\n[pattern]\nn_cell = 12\nL1_mm = 70.0\nL2_mm = 30.0\n'
                      f'[calibration]\ndata = "{DATA}"\nwidth_mm = 25.0\nflap_length_mm = 20.0\n'
                      f"initial_angle_deg = 100.0\n")
    (folder / DATA).write_bytes((ROOT / "calibration" / DATA).read_bytes())
    return design


def test_opening_a_design_redraws_every_view_the_title_and_the_header(page, tmp_path):
    from leaffab.design import load_design
    from leaffab.pattern import pattern_for

    design = _twelve(tmp_path)
    own = json.loads(cli("predict", design, "--no-calibration", "--json"))
    calibrated = json.loads(cli("predict", design, "--json"))
    faces = len(pattern_for(load_design(design)).faces)
    page.set_input_files("#up-design", str(design))
    settle(page)
    wait_for(page, "window.leaffab.foldSeq === window.leaffab.seq")
    assert all_views_current(page)
    assert page.inner_text("#design-name") == "twelve" and page.title() == "leaffab: twelve"
    assert page.inner_text("#crease-count").startswith("60 creases") and "60 creases" in page.inner_text("#summary")
    assert page.evaluate("document.querySelectorAll('#pattern-view svg #layer-MOUNTAIN line, "
                         "#pattern-view svg #layer-VALLEY line').length") == 60
    assert page.get_attribute("#fold-view", "data-faces") == str(faces)
    assert page.evaluate("document.querySelectorAll('#layers-view figure svg').length") == 7
    # The test data are not uploaded yet: the views use the design's own values, and say so at the top.
    assert f"h* = {own['threshold_height_m'] * 1000:.1f} mm" in page.inner_text("#trigger")
    assert in_viewport(page, "#banner") and f"{DATA}, is not uploaded" in page.inner_text("#banner")
    page.set_input_files("#up-data", str(tmp_path / DATA))
    wait_for(page, "document.querySelector('#cal-summary').textContent.startsWith('Calibrated')")
    settle(page)
    assert all_views_current(page) and page.is_hidden("#banner")
    assert f"h* = {calibrated['threshold_height_m'] * 1000:.1f} mm" in page.inner_text("#trigger")
    assert page.inner_text("#status").endswith(": calibrating")  # every fixture value was in the file


def test_a_design_that_cannot_be_opened_says_why_at_the_top(page, tmp_path):
    bad = tmp_path / "two.toml"
    bad.write_text("[pattern]\nn_cell = 2\nL1_mm = 70.0\nL2_mm = 30.0\n")
    page.set_input_files("#up-design", str(bad))
    wait_for(page, "!document.querySelector('#banner').hidden")
    assert in_viewport(page, "#banner")
    text = page.inner_text("#banner")
    assert "n_cell" in text and "must be >= 3" in text
    assert page.inner_text("#status").startswith("not opened")
    assert page.inner_text("#design-name") == "paper-prototype" and all_views_current(page)


def test_the_capture_window_shows_its_progress_can_be_cancelled_and_agrees_with_leaffab_window(page):
    page.click("#find-window")
    wait_for(page, "!document.querySelector('#window-job').hidden && "
                   "document.querySelector('#window-job .job-text').textContent.startsWith('window')")
    assert in_viewport(page, "#window-job .cancel") or page.eval_on_selector("#window-job", "e => e.offsetHeight > 0")
    page.click("#window-job .cancel")
    wait_for(page, "document.querySelector('#window-result').textContent === 'Search cancelled.'")
    page.click("#find-window")
    ends = wait_for(page, "(e => e && e.dataset.hTriggerM)(document.querySelector('#window-result .ends'))", 600)
    want = json.loads(cli("window", "--json"))
    assert float(ends) == pytest.approx(want["h_trigger_m"], abs=1e-9)
    escape = page.get_attribute("#window-result .ends", "data-h-escape-m")
    assert (escape == "" and want["h_escape_m"] is None) or float(escape) == pytest.approx(want["h_escape_m"], abs=1e-9)
    page.fill("#f-ball-mass_g", "25")
    settle(page, "Views")
    assert "earlier design" in page.inner_text("#window-result")  # a result never passes for the new design


def test_the_build_zip_shows_its_progress_can_be_cancelled_and_carries_its_design(page, tmp_path):
    page.click("#dl-zip")
    wait_for(page, "window.leaffab.jobs.zip && window.leaffab.jobs.zip.stage.startsWith('build 2/')")
    assert in_viewport(page, "#zip-job")
    assert re.search(r"build 2/5: cut files · \d:\d\d", page.inner_text("#zip-job"))
    page.click("#zip-job .cancel")
    wait_for(page, "document.querySelector('#status').textContent === 'build cancelled'")
    with page.expect_download(timeout=600_000) as dl:
        page.click("#dl-zip")
    with zipfile.ZipFile(io.BytesIO(Path(dl.value.path()).read_bytes())) as zf:
        got = {name: zf.read(name) for name in zf.namelist()}
    with page.expect_download() as toml:
        page.click("#dl-toml")
    assert got["paper-prototype.toml"] == Path(toml.value.path()).read_bytes()
    assert got[DATA] == (ROOT / "calibration" / DATA).read_bytes()
    # unzipped, the folder builds again: the same report as the ZIP's
    for name, data in got.items():
        (tmp_path / name).write_bytes(data)
    cli("build", "paper-prototype.toml", "-o", "again", cwd=tmp_path)
    assert (tmp_path / "again" / "report.html").read_bytes() == got["report.html"]


def _readme_reference() -> dict:
    text = (ROOT / "README.md").read_text()
    ref = text.split("<!-- design-reference:start -->", 1)[1].split("<!-- design-reference:end -->", 1)[0]
    out, section = {}, None
    for line in ref.splitlines():
        if m := re.match(r"#### `\[\[?([a-z_.]+)\]\]?`", line):
            section = m.group(1)
        elif m := re.match(r"\| `(\w+)` \| \w+ \| ([^|]*) \| ([^|]*) \| ([^|]*) \|", line):
            out[(section, m.group(1))] = tuple(x.strip() for x in m.groups()[1:])
    return out


def test_units_and_defaults_read_as_in_the_readme(page):
    readme = _readme_reference()
    assert len(readme) > 40
    fields = page.evaluate("""[...document.querySelectorAll('#design-form .field')].map(f => {
        const i = f.querySelector('[data-key]');
        const u = f.querySelector('label .unit');
        return [i.dataset.section, i.dataset.key, u ? u.textContent.trim() : '', f.querySelector('.hint').textContent,
                i.dataset.index === undefined ? null : i.dataset.index]; })""")
    seen = set()
    for section, key, unit, hint, index in fields:
        if index not in (None, "0"):
            continue
        r_unit, r_default, r_range = readme[(section, key)]
        assert unit == (f"({r_unit})" if r_unit else ""), (section, key)
        first = hint.split("; ")[0]
        if r_default == "required":
            assert first == "required"
        elif r_default == "—":
            assert first == "optional" or first.startswith("default "), (section, key, hint)
        else:
            assert first == f"default {r_default}", (section, key, hint)
        assert hint.endswith(r_range.replace("`", "")), (section, key, hint)
        seen.add((section, key))
    from leaffab.design.schema import SECTIONS

    edited = {s.name for s in SECTIONS if s.web}  # [[laser]]: the page keeps a design's values as loaded
    assert seen == {k for k in readme if k[0] in edited}
    assert "default: none" not in page.inner_text("#design-form")
    assert page.inner_text('#s-pattern .field:has(#f-pattern-outer_length_mm) .hint').startswith("default L1_mm")


def test_delta_e_g_is_one_number_wherever_the_page_shows_it(page):
    texts = [page.inner_text(s) for s in ("#summary", "#trigger", "#landscape-view .hint")]
    values = {re.search(r"ΔE_g = ([\d.]+) mJ", t).group(1) for t in texts}
    assert len(values) == 1
    want = json.loads(cli("predict", "--json"))["delta_E_g_J"]  # calibrated from the same bundled data
    assert values == {f"{want * 1000:.3f}"}


def test_uploading_test_data_asks_only_for_the_fixture_values_still_empty(page):
    page.fill("#f-calibration-flap_length_mm", "")
    page.set_input_files("#up-data", str(ROOT / "calibration" / DATA))
    wait_for(page, "document.querySelector('#status').textContent.startsWith('test data')")
    assert page.inner_text("#status").endswith(": fill in flap_length_mm of [calibration]")
