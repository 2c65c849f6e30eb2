"""``leaffab design-for``: bad input, the honest optimum against an independent brute-force grid,
the winner's own drops, the files it writes (TOML that build takes, JSON, HTML in a browser), and
what it says when nothing works."""

from __future__ import annotations

import itertools
import json
import math
import re
import shutil
import subprocess
from dataclasses import replace

import pytest

from leaffab.resources import template_path

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
PROTOTYPE_FIXED = ["--fix", "pattern.L1_mm=70", "--fix", "pattern.L2_mm=30", "--fix", "pattern.outer_length_mm=70",
                   "--fix", 'pet.creases=["boundary"]', "--fix", "pet.cut_length_mm=1.0"]
OBJECT = ["--object-mass", "22.3", "--object-radius", "35"]
# The small space: the prototype's lengths with eight cells, cut length x gap, where every point's
# window has both ends in the drop model on the laminate as cut (a 4 mm gap with 1.5 mm cuts holds
# up to the search limit, so it has no escape end for the drops test to probe); every point keeps at
# least one cut, so no two points are the same leaf.
N_CELL = 8
CUTS = (0.5, 1.5)
GAPS = (8.0, 12.0)
HEIGHT_MM = 780.0
SMALL = [*OBJECT, "--drop-height", str(HEIGHT_MM), "--fix", "pattern.L1_mm=70", "--fix", "pattern.L2_mm=30",
         "--fix", "pattern.outer_length_mm=70", "--fix", 'pet.creases=["boundary"]', "--fix", f"pattern.n_cell={N_CELL}",
         "--range", "pet.cut_length_mm=0.5:1.5:1", "--range", "pet.gap_mm=8:12:4", "--samples", "2", "--top", "2",
         "--workers", "1"]


@pytest.mark.parametrize("args, needle", [
    ([*OBJECT[:2], "--object-radius", "300", "--drop-height", "500"], "larger than any leaf the 610 x 457 mm bed allows (a leaf that fits holds an object of radius at most 214 mm"),
    ([*OBJECT, "--drop-height", "0"], "--drop-height 0: must lie in (0, 10000] mm"),
    ([*OBJECT, "--drop-height", "20000"], "--drop-height 20000: must lie in (0, 10000] mm"),
    ([*OBJECT, "--drop-height", "500", "--fix", "pattern.n_cells=5"], "[pattern] has no key 'n_cells'"),
    ([*OBJECT, "--drop-height", "500", "--fix", "sheet.n=5"], "no section [sheet]"),
    ([*OBJECT, "--drop-height", "500", "--fix", "ball.mass_g=5"], "the object is given by --object-mass"),
    ([*OBJECT, "--drop-height", "500", "--fix", "pattern.n_cell=2"], "'pattern.n_cell': must be >= 3"),
    ([*OBJECT, "--drop-height", "500", "--fix", "pattern.n_cell"], "expected KEY=VALUE"),
    ([*OBJECT, "--drop-height", "500", "--bed", "610"], "--bed 610: expected WIDTHxHEIGHT"),
    ([*OBJECT, "--drop-height", "500", "--range", "pet.creases=1:2"], "not a searched value with a range"),
    ([*OBJECT, "--drop-height", "500", "--range", "pet.gap_mm=9:3"], "expected LOW <= HIGH"),
    (["--object-mass", "0", "--object-radius", "35", "--drop-height", "500"], "--object-mass 0: must be >= 0.001 g"),
    ([*OBJECT, "--drop-height", "500", "--template", "nope"], "no such template"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, run_cli, args, needle):
    code, out, err = run_cli("design-for", *args, "-o", tmp_path / "out")
    assert code == 2, err
    assert err.count("\n") == 1 and err.startswith("leaffab: error: ")
    assert needle in err
    assert not (tmp_path / "out").exists()


def test_the_largest_object_follows_the_reach_rule_by_hand():
    from leaffab.designfor.space import max_object_radius_mm, usable_side_mm

    # 610 x 457 mm with a 15 mm frame margin each side and a 30 mm label band below the part:
    # 580 x 412 mm as laid, 427 x 565 mm turned; the larger square side is 427 mm.
    side = usable_side_mm((610.0, 457.0), pin_diameter_mm=3.0, pin_clearance_mm=0.1)
    assert side == 427.0
    # A leaf reaching sqrt(2) R from O is at least sqrt(2) times that wide: 2 R <= 427 mm.
    assert max_object_radius_mm(side) == 213.5


def test_margin_is_in_units_of_each_ends_band():
    from leaffab.designfor.objective import verdict

    row = {"cuts": True, "h_trigger_m": 0.4, "h_escape_m": 0.8, "escape_limit_m": 1.2,
           "h_trigger_band_lo_m": 0.38, "h_trigger_band_hi_m": 0.42, "h_escape_band_lo_m": 0.7,
           "h_escape_band_hi_m": 0.9}
    v = verdict(row, 0.5)
    assert v.fails is None and v.trigger_term == pytest.approx(5.0) and v.escape_term == pytest.approx(3.0)
    assert v.margin == pytest.approx(3.0)
    assert verdict(row, 0.35).fails == "the barrier" and verdict(row, 0.85).fails == "the hold"
    assert verdict({**row, "cuts": False}, 0.5).fails == "the bed"
    # An uneven band counts the half that faces the drop height: above h_trigger, below h_escape.
    uneven = {**row, "h_trigger_band_lo_m": 0.30, "h_escape_band_hi_m": 1.5}
    assert verdict(uneven, 0.5).trigger_term == pytest.approx(5.0) and verdict(uneven, 0.5).margin == pytest.approx(3.0)
    # No escape up to the search limit: the limit stands in, with the trigger band's relative width.
    open_top = {**row, "h_escape_m": None, "h_escape_band_lo_m": None, "h_escape_band_hi_m": None}
    assert verdict(open_top, 0.5).escape_term == pytest.approx((1.2 - 0.5) / (0.02 / 0.4 * 1.2))


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    """design-for on a small search space: cut length in {0.5, 1.5} x gap in {8, 12} mm, the rest fixed."""
    from leaffab.cli import main

    d = tmp_path_factory.mktemp("design-for")
    assert main(["design-for", *SMALL, "-o", str(d / "out")]) == 0
    return d / "out"


def brute_force_best():
    """Every design of the small space built by hand from the template and evaluated with its
    bands; the margin by this test's own formula."""
    from types import SimpleNamespace

    from leaffab.design import load_design
    from leaffab.dynamics.answer import inputs_from_args
    from leaffab.sweep.evaluate import Inputs, evaluate_design

    proto = load_design(template_path("paper-prototype"))
    drop = inputs_from_args(SimpleNamespace(calibration=None, no_calibration=False), proto)
    # design-for's PET crease sections hold the calibration's values (docs/model.md §11), not the
    # template's rounded ones; the laminate as cut is solved on those (§8), so the bands see them
    cal, boundary = drop.calibration, proto.creases["boundary"]
    creases = {**proto.creases, "boundary": replace(boundary, kappa_per_width=cal.kappa_per_width,
                                                    rest_angle_deg=math.copysign(cal.rest_angle_deg,
                                                                                 boundary.rest_angle_deg))}
    h = HEIGHT_MM / 1000
    best = None
    for cut, gap in itertools.product(CUTS, GAPS):
        d = replace(proto, pattern=replace(proto.pattern, n_cell=N_CELL), creases=creases,
                    pet=replace(proto.pet, cut_length_mm=cut, gap_mm=gap))
        e = evaluate_design(d, Inputs(drop.calibration, drop.loss_factor, drop.loss_source, band=True,
                                      loss_range=tuple(drop.loss_range), synthetic=drop.synthetic))
        assert e.cuts and e.h_trigger_m is not None
        top = e.h_escape_m if e.h_escape_m is not None else e.escape_limit_m
        bt = e.h_trigger_band_hi_m - e.h_trigger_m  # the band's half facing a height inside the window
        be = e.h_escape_m - e.h_escape_band_lo_m if e.h_escape_m is not None else bt / e.h_trigger_m * top
        margin = min((h - e.h_trigger_m) / bt, (top - h) / be)
        if best is None or margin > best[0]:
            best = (margin, cut, gap, e)
    return best


def test_the_best_design_is_the_brute_force_grids_best(small):
    doc = json.loads((small / "design-for.json").read_text())
    margin, cut, gap, e = brute_force_best()
    best = doc["designs"][0]
    assert best["margin"] == pytest.approx(margin, rel=1e-9)
    assert best["values"]["pet.cut_length_mm"] == cut and best["values"]["pet.gap_mm"] == gap
    assert best["h_trigger_m"] == e.h_trigger_m and best["h_escape_m"] == e.h_escape_m
    # The search did not try designs outside the space (2 samples, then the refinement's neighbours).
    assert doc["evaluated"] <= len(CUTS) * len(GAPS)


def test_json_lists_the_designs_best_first_with_the_contract_keys(small):
    doc = json.loads((small / "design-for.json").read_text())
    assert isinstance(doc["evaluated"], int) and doc["evaluated"] >= len(doc["designs"]) >= 1
    margins = [d["margin"] for d in doc["designs"]]
    assert margins == sorted(margins, reverse=True)
    for d in doc["designs"]:
        assert {"file", "values", "h_trigger_m", "h_escape_m", "margin"} <= d.keys()
        assert (small / d["file"]).is_file()
        top = d["h_escape_m"] if d["h_escape_m"] is not None else d["escape_search_limit_m"]  # held up to the limit
        assert d["h_trigger_m"] < HEIGHT_MM / 1000 < top
    assert doc["designs"][1]["why_lost"].startswith("its nearer end is h_")
    assert doc["object"]["contact_source"] == "the stack's [ball] values"


def test_the_winners_own_drops_are_the_windows_outcomes(small, run_cli):
    best = json.loads((small / "design-for.json").read_text())["designs"][0]
    path = small / best["file"]
    # Just above h_escape, not 1.25 h_escape: in the drop model the outcome above h_escape is not
    # monotonic (this winner, h_escape 934 mm, escapes up to about 1.0 m and grasps again from about
    # 1.05 m), so the window's end is probed where the window puts it, past the bisection's tolerance.
    for height, outcome in ((HEIGHT_MM / 1000, "grasp"), (0.8 * best["h_trigger_m"], "no_trigger"),
                            (1.02 * best["h_escape_m"], "trigger_no_hold")):
        code, out, err = run_cli("drop", path, "--height", f"{height:.6f}", "--json")
        assert code == 0, err
        assert json.loads(out)["outcome"] == outcome, height


def test_the_written_design_is_a_commented_file_that_build_takes(small, tmp_path, run_cli):
    import tomllib

    from leaffab.design import load_design

    best = json.loads((small / "design-for.json").read_text())["designs"][0]
    path = small / best["file"]
    text = path.read_text()
    assert text.startswith("# leaffab design-for: design 1 of")
    assert "# searched:" in text and "margin" in text.splitlines()[2].lower()
    data = tomllib.loads(text)
    assert data["ball"]["mass_g"] == 22.3 and data["ball"]["radius_mm"] == 35.0
    design = load_design(path)
    assert design.pattern.n_cell == N_CELL and design.pet.gap_mm == best["values"]["pet.gap_mm"]
    code, out, err = run_cli("build", path, "-o", tmp_path / "build")
    assert code == 0, err
    assert (tmp_path / "build" / "report.html").is_file()


@pytest.mark.skipif(CHROMIUM is None, reason="headless Chromium (Debian package 'chromium') not installed")
def test_the_comparison_page_renders_in_chromium(small, tmp_path):
    page = small / "design-for.html"
    html = page.read_text()
    assert "margin = min((h - h_trigger) / b_trigger, (h_escape - h) / b_escape)" in html
    assert not re.search(r'(src|href)="(https?:)?//', html)
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking",
           "--enable-logging=stderr", "--v=0", f"--user-data-dir={tmp_path / 'profile'}", "--virtual-time-budget=5000",
           "--dump-dom", page.as_uri()]
    dom = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert dom.returncode == 0, dom.stderr[-2000:]
    ok, total = map(int, re.search(r'data-figures-loaded="(\d+)/(\d+)"', dom.stdout).groups())
    assert total >= 3 and ok == total
    assert [line for line in dom.stderr.splitlines() if "Uncaught" in line] == []


@pytest.mark.parametrize("extra, first", [
    (["--object-mass", "1", "--object-radius", "35", "--drop-height", "100"], "the barrier"),
    ([*OBJECT, "--drop-height", "3000"], "the hold"),
    ([*OBJECT, "--drop-height", "700", "--bed", "300x300"], "the bed"),
])
def test_when_nothing_works_it_names_the_requirement_that_fails_first_and_the_closest(tmp_path, run_cli, extra, first):
    args = [*extra, *PROTOTYPE_FIXED, "--fix", "pattern.n_cell=5", "--range", "pet.gap_mm=10:22:12", "--workers", "1"]
    code, out, err = run_cli("design-for", *args, "-o", tmp_path / "a", "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["designs"] == [] and doc["fails_first"] == first
    assert doc["closest"]["file"] == "closest.toml" and (tmp_path / "a" / "closest.toml").is_file()
    assert doc["closest"]["fails"] == first
    if first == "the barrier":  # deterministic: the same question, the same files
        code, _, err = run_cli("design-for", *args, "-o", tmp_path / "b")
        assert code == 0, err
        for f in ("design-for.json", "design-for.html", "closest.toml", "evaluated.csv"):
            assert (tmp_path / "a" / f).read_bytes() == (tmp_path / "b" / f).read_bytes(), f
