"""Coupons a lab can test: gaps merged when they give one cut count, one width convention from the
coupon's manifest to CAL.json, instructions with the test protocol, labels that never overlap."""

from __future__ import annotations

import importlib.util
import json
import math
import re
import sys
from itertools import combinations
from pathlib import Path

import ezdxf
import pytest
from ezdxf import bbox
from shapely.geometry import Polygon, box

ROOT = Path(__file__).resolve().parent.parent
DESIGN = ROOT / "templates" / "paper-prototype.toml"
_spec = importlib.util.spec_from_file_location("generate_example", ROOT / "calibration" / "generate_example.py")
gen = sys.modules.setdefault("generate_example", importlib.util.module_from_spec(_spec))
_spec.loader.exec_module(gen)


@pytest.fixture(scope="module")
def readme_coupons(tmp_path_factory):
    """The README's example: `leaffab coupon DESIGN -o DIR --gaps 8,11.5,15`."""
    import contextlib
    import io

    from leaffab.cli import main

    out = tmp_path_factory.mktemp("coupons")
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["coupon", str(DESIGN), "-o", str(out), "--gaps", "8,11.5,15"]) == 0
    return out, buf.getvalue()


def test_gaps_with_the_same_cut_count_are_merged_and_said_so(readme_coupons):
    out, stdout = readme_coupons
    assert "note: --gaps 15 gives 1 cut" in stdout and "as 11.5 does" in stdout
    manifest = json.loads((out / "manifest.json").read_text())
    assert [c["gap_mm"] for c in manifest["coupons"]] == [8.0, 11.5]
    assert manifest["merged_gaps"] == [{"gap_mm": 15.0, "same_as_gap_mm": 11.5, "cuts": 1}]
    assert "g 15 mm gives 1 cut, as g 11.5 mm" in (out / "instructions.md").read_text()


def test_the_default_coupon_has_the_leafs_covered_length_and_so_its_cuts(readme_coupons):
    from leaffab.asbuilt import solve
    from leaffab.design import load_design

    out, _ = readme_coupons
    # the leaf's springs as cut (their covered length); the coupon's width comes from the covers
    leaf = solve(load_design(DESIGN)).springs
    l_leaf = [p.covered_length_mm for p in leaf.perforations.values()][0]
    manifest = json.loads((out / "manifest.json").read_text())
    inset = 0.5  # the template's [fabrication] adhesive_inset_mm
    assert manifest["coupon_width_mm"] == pytest.approx(l_leaf + 2 * inset, abs=1e-3)
    for c in manifest["coupons"]:
        assert c["covered_length_mm"] == pytest.approx(l_leaf, abs=1e-3)
        assert c["cuts"] == math.floor(l_leaf / (1.0 + c["gap_mm"]))  # docs/model.md §6, by hand
        assert c["calibration_width_mm"] == pytest.approx(c["covered_length_mm"] - c["cuts"] * 1.0, abs=1e-3)


def test_instructions_give_fixture_rate_load_range_logging_cycles_and_replicates(readme_coupons):
    out, _ = readme_coupons
    text = (out / "instructions.md").read_text()
    manifest = json.loads((out / "manifest.json").read_text())
    for needle in ("**Fixture:**", "parallel platens", "0.5 mm/s", "GUESS", "**Logging:**", "Hz or faster",
                   "100 cycles", "Make 3 coupons of each gap", "**Load cell:**", "full scale"):
        assert needle in text, needle
    # expected peak force by hand: F = 2 M / (a cos(rho/2)) at the largest compression (docs/model.md §7),
    # M = kappa_per_width * w_eff * (rest - rho), the design's 0.76 N*mm/rad/mm and 71.8 deg
    a, rho0 = 20.0, math.radians(100.0)
    d_max = 0.8 * a * math.sin(rho0 / 2)
    rho = 2 * math.asin(math.sin(rho0 / 2) - d_max / a)
    for c in manifest["coupons"]:
        k = 0.76 * c["w_eff_mm"]
        f = 2 * k * (math.radians(71.8) - rho) / (a * math.cos(rho / 2))
        assert c["expected_peak_force_N"] == pytest.approx(f, rel=1e-3)
        assert f"coupon {c['coupon']}: {f:.3g} N" in text
    hz = manifest["test"]["logging_hz_min"]
    assert hz >= 200 / (d_max / 0.5)  # 200 rows on a loading branch at 0.5 mm/s


def test_every_coupon_has_its_manifest_and_assembly_steps(readme_coupons):
    out, _ = readme_coupons
    manifest = json.loads((out / "manifest.json").read_text())
    files = sorted(p.name for p in out.iterdir())
    for layer in manifest["layers"]:
        assert set(layer["files"]) <= set(files)
    steps = (out / "assembly.md").read_text()
    assert all(f"`{layer['name']}`" in steps for layer in manifest["layers"])
    assert re.search(r"^\d+\. Cut the coupons free", steps, re.M)


def test_build_with_the_coupons_data_gives_the_cal_json_of_calibrate_with_the_instructed_width(readme_coupons, tmp_path,
                                                                                              run_cli):
    """The lab tests coupon 2, writes the manifest's width into [calibration] width_mm, and `build`
    calibrates what `leaffab calibrate --width <that width>` does; the synthetic test was made with that
    coupon's w_eff and 0.76 N*mm/rad/mm, so both recover 0.76."""
    from leaffab.design import load_design
    from leaffab.prediction.calibrated import design_calibration

    out, _ = readme_coupons
    manifest = json.loads((out / "manifest.json").read_text())
    coupon = manifest["coupons"][1]
    width = coupon["calibration_width_mm"]
    assert f"--width {width:g} --flap-length 20 --initial-angle 100" in (out / "instructions.md").read_text()
    data = gen.write_instron(tmp_path / "TEST-2a.csv", gen.Truth(n_cycles=6, tau_cycles=1.0, width_mm=width, seed=9))
    code, _, err = run_cli("calibrate", data, "--width", f"{width:g}", "--flap-length", "20", "--initial-angle", "100",
                           "-o", tmp_path / "CAL.json")
    assert code == 0, err
    cal = json.loads((tmp_path / "CAL.json").read_text())
    assert cal["kappa_per_width"]["value"] == pytest.approx(0.76, rel=0.01)
    text = DESIGN.read_text()
    text = re.sub(r'(?m)^data = ".*"$', f'data = "{data.name}"', text, count=1)
    text = re.sub(r"(?m)^width_mm = .*$", f"width_mm = {width!r}", text, count=1)
    design_file = tmp_path / "lab.toml"
    design_file.write_text(text)
    built = design_calibration(load_design(design_file)).to_json_dict()  # what build writes as calibration.json
    assert built == cal


def _label_boxes(path: Path) -> list[tuple[str, object]]:
    out = []
    for e in ezdxf.readfile(path).modelspace().query("TEXT"):
        ext = bbox.extents([e])
        out.append((e.dxf.text, box(ext.extmin.x, ext.extmin.y, ext.extmax.x, ext.extmax.y)))
    return out


@pytest.mark.parametrize("width,gaps", [(None, "8,11.5"), ("25", "5,8,11.5"), ("5", "0.25,0.5,1,2.5"),
                                        ("60", "0.5,2,4,8,16")])
def test_labels_never_overlap_each_other_or_the_pieces_on_the_written_dxf(tmp_path, run_cli, width, gaps):
    args = ["coupon", DESIGN, "-o", tmp_path / "c", "--gaps", gaps] + (["--width", width] if width else [])
    code, _, err = run_cli(*args)
    assert code == 0, err
    for path in (tmp_path / "c").glob("*.dxf"):
        labels = _label_boxes(path)
        assert len(labels) >= 3
        for (ta, a), (tb, b) in combinations(labels, 2):
            assert not a.intersects(b), (path.name, ta, tb)
        msp = ezdxf.readfile(path).modelspace()
        pieces = [Polygon(list(e.get_points("xy"))) for e in msp.query('LWPOLYLINE[layer=="CUT" | layer=="ENGRAVE"]')
                  if e.closed]  # the pieces and the scale square
        holes = [box(c.dxf.center.x - c.dxf.radius, c.dxf.center.y - c.dxf.radius, c.dxf.center.x + c.dxf.radius,
                     c.dxf.center.y + c.dxf.radius) for c in msp.query("CIRCLE")]
        frame = [Polygon(list(e.get_points("xy"))) for e in msp.query('LWPOLYLINE[layer=="FRAME"]')][0]
        for text, lab in labels:
            assert frame.contains(lab), (path.name, text)
            assert not any(lab.intersects(p) for p in pieces + holes), (path.name, text)
