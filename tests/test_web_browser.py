"""`leaffab serve` driven in headless Chromium: the server runs on a free loopback port
in a thread; Playwright drives Debian's /usr/bin/chromium (it downloads no browser of its own).
Every test also checks that the page logged no console error and requested nothing but the
loopback server."""

from __future__ import annotations

import io
import subprocess
import sys
import zipfile
from dataclasses import replace
from pathlib import Path

import pytest

pytest.importorskip("starlette")
pytest.importorskip("uvicorn")
sync_api = pytest.importorskip("playwright.sync_api")

from _browser import CHROMIUM, FLAGS, open_page, settle, wait_for  # noqa: E402

pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="headless Chromium (Debian package 'chromium') not installed")


@pytest.fixture(scope="module")
def design_file(tmp_path_factory):
    # The prototype without [calibration]: its build is then location-independent, so the ZIP can be
    # compared byte for byte with a build in another folder (see test_web_api for the data case).
    from leaffab.design import dump_design, load_design
    from leaffab.resources import template_path

    folder = tmp_path_factory.mktemp("served")
    path = folder / "paper-prototype.toml"
    path.write_text(dump_design(replace(load_design(template_path("paper-prototype")), calibration=None)))
    return path


@pytest.fixture(scope="module")
def server(design_file):
    from leaffab.web.server import serve_in_thread

    srv = serve_in_thread(design_file)
    yield srv
    srv.stop()


@pytest.fixture(scope="module")
def browser():
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=FLAGS)
        yield b
        b.close()


@pytest.fixture
def page(browser, server, tmp_path):
    with open_page(browser, server.url, width=1280, height=900) as pg:
        yield pg


def crease_lines(page) -> int:
    return page.evaluate("document.querySelectorAll('#pattern-view svg #layer-MOUNTAIN line, "
                         "#pattern-view svg #layer-VALLEY line').length")


def test_changing_n_cell_redraws_the_pattern_with_five_creases_per_cell(page):
    assert crease_lines(page) == 25
    page.fill("#f-pattern-n_cell", "8")
    settle(page)
    assert crease_lines(page) == 40
    assert page.inner_text("#crease-count").startswith("40 creases")
    from leaffab.design import load_design
    from leaffab.resources import template_path

    layers = len(load_design(template_path("paper-prototype")).layers)  # one view per layer of the stack
    assert page.evaluate("document.querySelectorAll('#layers-view figure svg').length") == layers == 7


def test_a_refused_value_shows_the_loader_message_at_its_field_and_keeps_the_last_views(page):
    page.fill("#f-pattern-n_cell", "2")
    settle(page, "Views")
    assert "must be >= 3" in page.inner_text('[data-err="pattern.n_cell"]')
    assert page.get_attribute("#f-pattern-n_cell", "aria-invalid") == "true"
    assert crease_lines(page) == 25  # the last valid design stays on show
    page.fill("#f-pattern-n_cell", "6")
    settle(page)
    assert page.inner_text('[data-err="pattern.n_cell"]') == ""
    assert crease_lines(page) == 30


def test_a_value_the_cut_refuses_shows_at_its_field(page):
    page.fill("#f-fabrication-kerf_mm", "3")
    settle(page)
    assert "narrower than the kerf" in page.inner_text('[data-err="fabrication.kerf_mm"]')


def test_the_build_zip_is_byte_identical_to_leaffab_build_of_the_downloaded_design(page, tmp_path):
    page.fill("#f-pattern-L2_mm", "32")
    settle(page)
    with page.expect_download() as toml:
        page.click("#dl-toml")
    assert toml.value.suggested_filename == "paper-prototype.toml"
    toml.value.save_as(tmp_path / "paper-prototype.toml")
    with page.expect_download(timeout=120_000) as dl:
        page.click("#dl-zip")
    zipped = Path(dl.value.path()).read_bytes()
    subprocess.run([sys.executable, "-m", "leaffab", "build", "paper-prototype.toml", "-o", "cli"], cwd=tmp_path,
                   check=True, capture_output=True)
    with zipfile.ZipFile(io.BytesIO(zipped)) as zf:
        got = {name: zf.read(name) for name in zf.namelist()}
    want = {p.name: p.read_bytes() for p in (tmp_path / "cli").iterdir()}
    want["paper-prototype.toml"] = (tmp_path / "paper-prototype.toml").read_bytes()  # the ZIP carries its design
    assert sorted(got) == sorted(want) and got == want
    assert b"L2_mm = 32.0" in (tmp_path / "paper-prototype.toml").read_bytes()


def test_uploading_a_design_file_fills_the_form(page, tmp_path):
    from leaffab.resources import template_path

    text = template_path("theory-identical-kappa").read_text()
    (tmp_path / "theory.toml").write_text(text)
    page.set_input_files("#up-design", str(tmp_path / "theory.toml"))
    settle(page)
    import tomllib

    n = tomllib.loads(text)["pattern"]["n_cell"]
    assert page.input_value("#f-pattern-n_cell") == str(n)
    assert crease_lines(page) == 5 * n


def test_uploading_test_data_calibrates_the_pet_creases(page):
    from leaffab.resources import bundled_dir

    page.fill("#f-calibration-width_mm", "25")
    page.fill("#f-calibration-flap_length_mm", "20")
    page.fill("#f-calibration-initial_angle_deg", "100")
    page.set_input_files("#up-data", str(bundled_dir("calibration") / "pet-crease-cyclic-100.csv"))
    wait_for(page, "document.querySelector('#cal-summary').textContent.startsWith('Calibrated')")
    assert "0.76" in page.inner_text("#cal-summary")


def test_two_tabs_edit_two_designs_without_mixing_them(page, browser, server):
    other = page.context.new_page()
    other.goto(server.url)
    settle(other)
    page.fill("#f-pattern-n_cell", "4")
    other.fill("#f-pattern-n_cell", "9")
    settle(page)
    settle(other)
    page.fill("#f-ball-mass_g", "30")  # one more change in the first tab, after the second's
    settle(page)
    assert (crease_lines(page), crease_lines(other)) == (20, 45)
    assert page.input_value("#f-pattern-n_cell") == "4" and other.input_value("#f-ball-mass_g") == "22.3"
    other.close()


def test_the_psi_slider_redraws_the_folded_shape(page):
    before = page.evaluate("document.querySelector('#fold-view').toDataURL()")
    page.fill("#psi", "5")
    assert page.inner_text("#psi-label").startswith("ψ = -")
    assert page.evaluate("document.querySelector('#fold-view').toDataURL()") != before


def test_the_page_fits_a_phone_screen(page):
    page.set_viewport_size({"width": 390, "height": 844})
    assert page.evaluate("document.documentElement.scrollWidth") <= 390
    form = page.eval_on_selector("#design-form", "e => [e.getBoundingClientRect().right, e.getBoundingClientRect().top]")
    views = page.eval_on_selector("#views", "e => e.getBoundingClientRect().bottom")
    assert form[0] <= 390 and views <= form[1]  # one column: the results first, the form below them


def test_the_readme_picture_script_takes_the_whole_page_at_1280_by_900_into_the_file_it_is_given(page, tmp_path):
    """docs/make_serve_picture.py makes the README's docs/img/serve.png; here it writes into
    tmp_path only (a test never writes the repository), and Pillow reads the picture back."""
    import importlib.util

    from PIL import Image

    script = Path(__file__).resolve().parents[1] / "docs" / "make_serve_picture.py"
    spec = importlib.util.spec_from_file_location("make_serve_picture", script)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    page.set_viewport_size({"width": 390, "height": 844})  # the script sets its own size
    out = mod.picture(page, tmp_path / "serve.png")
    with Image.open(out) as im:
        assert (im.format, im.size) == ("PNG", (1280, 900))
        colours = im.convert("RGB").getcolors(maxcolors=1 << 20)
    assert colours is not None and len(colours) > 50  # drawn views, not a blank page
    assert page.evaluate("document.querySelectorAll('#layers-view figure svg').length") == 7
