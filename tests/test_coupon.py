"""``leaffab coupon``: the calibration test samples, read back with ezdxf and shapely."""

from __future__ import annotations

import math
from pathlib import Path

import ezdxf
import pytest
from shapely.geometry import LineString, Polygon

ROOT = Path(__file__).resolve().parent.parent
DESIGN = ROOT / "templates" / "paper-prototype.toml"
GAPS = (8.0, 11.5, 15.0)
W, A, C = 25.0, 20.0, 1.0  # the template's [calibration] width and flap length, [pet] cut length


@pytest.fixture(scope="module")
def coupon_dir(tmp_path_factory):
    from leaffab.cli import main

    out = tmp_path_factory.mktemp("coupon")
    assert main(["coupon", str(DESIGN), "-o", str(out), "--gaps", ",".join(f"{g:g}" for g in GAPS)]) == 0
    return out


def _entities(path: Path, layer: str, kind: str):
    return list(ezdxf.readfile(path).modelspace().query(f'{kind}[layer=="{layer}"]'))


def _pieces(path: Path) -> list[Polygon]:
    out = []
    for e in _entities(path, "CUT", "LWPOLYLINE"):
        assert e.closed, path.name
        out.append(Polygon(list(e.get_points("xy"))))
    return out


def test_every_layer_of_the_stack_is_written_with_closed_pieces(coupon_dir):
    from leaffab.design import load_design
    from leaffab.fabrication.stack import layer_stack

    stack = layer_stack(load_design(DESIGN))
    for s in stack:
        pieces = _pieces(coupon_dir / f"{s.name}.dxf")
        assert pieces and all(p.is_valid and p.area > 0 for p in pieces), s.name
        assert (coupon_dir / f"{s.name}.svg").read_bytes().startswith(b"<?xml")
        per_coupon = {"panel": 2, "adhesive": 2, "hinge": 1, "stiffener": 1}[s.role]
        assert len(pieces) == per_coupon * len(GAPS), s.name  # one sample per gap


def test_each_sample_is_the_fixtures_two_flaps_wide_as_the_calibration(coupon_dir):
    hinge = sorted(_pieces(coupon_dir / "nylon.dxf"), key=lambda p: p.bounds[0])
    kerf_half = 0.05  # the template's kerf_mm 0.1, compensated outwards
    for p in hinge:
        x0, y0, x1, y1 = p.bounds
        assert x1 - x0 == pytest.approx(W + 2 * kerf_half, abs=1e-3)
        assert y1 - y0 == pytest.approx(2 * A + 2 * kerf_half, abs=1e-3)
    assert all(not a.intersects(b) for a, b in zip(hinge, hinge[1:]))


def test_scale_square_is_10_mm_on_every_layer(coupon_dir):
    for path in coupon_dir.glob("*.dxf"):
        (sq,) = _entities(path, "ENGRAVE", "LWPOLYLINE")
        xs, ys = zip(*sq.get_points("xy"))
        assert max(xs) - min(xs) == pytest.approx(10.0) and max(ys) - min(ys) == pytest.approx(10.0)


def test_perforation_count_is_the_hand_formula_of_section_6(coupon_dir):
    lines = [LineString([(e.dxf.start.x, e.dxf.start.y), (e.dxf.end.x, e.dxf.end.y)]) for e in _entities(coupon_dir / "pet.dxf", "CUT", "LINE")]
    strips = sorted(_pieces(coupon_dir / "pet.dxf"), key=lambda p: p.bounds[0])
    assert len(lines) == sum(math.floor(W / (C + g)) for g in GAPS)  # 2 + 2 + 1
    for strip, g in zip(strips, GAPS):
        mine = [ln for ln in lines if strip.buffer(1e-6).contains(ln)]
        assert len(mine) == math.floor(W / (C + g)), g
        for ln in mine:  # on the crease line, cut length c shortened by the kerf
            assert ln.bounds[1] == pytest.approx(0.0, abs=1e-6) == pytest.approx(ln.bounds[3], abs=1e-6)
            assert ln.length == pytest.approx(C - 0.1, abs=1e-3)


def test_paper_layers_part_along_the_crease_with_the_leafs_gaps(coupon_dir):
    from leaffab.design import load_design
    from leaffab.fabrication.coupon import fabricate_coupons

    cs = fabricate_coupons(load_design(DESIGN), gaps_mm=GAPS)
    for name in ("paper_top", "paper_bottom"):
        pieces = _pieces(coupon_dir / f"{name}.dxf")
        first = sorted(pieces, key=lambda p: (round(p.bounds[0]), p.bounds[1]))[:2]
        # the two flaps of a coupon never touch: at least the layer's gap less the kerf apart
        assert first[0].distance(first[1]) >= min(cs.layer_gaps_mm[name], 0.2) - 0.1 - 1e-6


def test_instructions_give_the_calibrate_command_for_each_gap(coupon_dir):
    text = (coupon_dir / "instructions.md").read_text()
    for g in GAPS:  # --width is w_eff = w - m c, the width the energy model multiplies kappa_per_width by
        w_eff = W - math.floor(W / (C + g)) * C
        assert f"--width {w_eff:g} --flap-length 20 --initial-angle 100 -o CAL-g{g:g}.json" in text
    assert "100 cycles" in text and "rho0 = 100 deg" in text


def test_coupon_without_fixture_values_or_with_a_bad_role_is_one_line_error(run_cli, tmp_path):
    bare = ROOT / "templates" / "theory-identical-kappa.toml"  # no [calibration]
    code, _, err = run_cli("coupon", bare, "-o", tmp_path / "c")
    assert code == 2 and "--width and --flap-length" in err and not (tmp_path / "c").exists()
    assert run_cli("coupon", bare, "-o", tmp_path / "c", "--width", "30", "--flap-length", "15")[0] == 0
    code, _, err = run_cli("coupon", DESIGN, "-o", tmp_path / "c", "--crease", "hinge")
    assert code == 2 and "no crease of that role" in err
    code, _, err = run_cli("coupon", DESIGN, "-o", tmp_path / "c", "--gaps", "8,x")
    assert code == 2 and "--gaps" in err and len(err.strip().splitlines()) == 1


def test_each_coupon_is_labelled_with_its_gap_and_reruns_are_byte_identical(coupon_dir, tmp_path):
    from leaffab.cli import main

    texts = [e.dxf.text for e in _entities(coupon_dir / "paper_top.dxf", "ENGRAVE", "TEXT")]
    for g in GAPS:
        assert any(t.startswith(f"g {g:g} mm: {math.floor(W / (C + g))} cuts") for t in texts), texts
    again = tmp_path / "again"
    assert main(["coupon", str(DESIGN), "-o", str(again), "--gaps", ",".join(f"{g:g}" for g in GAPS)]) == 0
    for path in coupon_dir.iterdir():
        assert (again / path.name).read_bytes() == path.read_bytes(), path.name
