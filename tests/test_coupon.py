"""``leaffab coupon``: the calibration test samples, read back with ezdxf and shapely."""

from __future__ import annotations

import math
from pathlib import Path

import ezdxf
import pytest
from shapely.geometry import LineString, Polygon, box

ROOT = Path(__file__).resolve().parent.parent
DESIGN = ROOT / "templates" / "paper-prototype.toml"
GAPS = (5.0, 8.0, 11.5)  # 4, 2 and 1 cuts: three different coupons (gaps with one cut count are merged)
W, A, C = 25.0, 20.0, 1.0  # the coupon width given (--width), the template's flap length, [pet] cut length
INSET, KERF = 0.5, 0.1  # the template's [fabrication] adhesive_inset_mm and kerf_mm
# The PET is bonded (and so bends with the crease) only where its adhesive lies, which keeps the
# inset from the paper's free edges, as on the leaf: on a coupon both crease ends are free edges.
L = W - 2 * INSET


@pytest.fixture(scope="module")
def coupon_dir(tmp_path_factory):
    from leaffab.cli import main

    out = tmp_path_factory.mktemp("coupon")
    assert main(["coupon", str(DESIGN), "-o", str(out), "--gaps", ",".join(f"{g:g}" for g in GAPS),
                 "--width", f"{W:g}"]) == 0
    return out


def _entities(path: Path, layer: str, kind: str):
    return list(ezdxf.readfile(path).modelspace().query(f'{kind}[layer=="{layer}"]'))


def _pieces(path: Path) -> list[Polygon]:
    out = []
    for e in _entities(path, "CUT", "LWPOLYLINE"):
        assert e.closed, path.name
        out.append(Polygon(list(e.get_points("xy"))))
    return out


def _strips(path: Path) -> list[Polygon]:
    """The PET strips as cut: the strips hang in their sheet by tabs, so CUT holds the waste slots
    round them; inside each coupon's slots, less the slots, lie the strip and its tabs, and an
    opening wider than a tab (0.5 mm) leaves the (rectangular) strip."""
    from shapely import union_all

    waste = _pieces(path)
    out = []
    for k in range(len(GAPS)):
        x0 = k * (W + 12.0)  # coupon.SPACING_MM
        mine = union_all([p for p in waste if x0 - 2 < p.centroid.x < x0 + W + 2])
        inside = mine.convex_hull.difference(mine).buffer(-0.3, join_style="mitre").buffer(0.3, join_style="mitre")
        out.append(max(getattr(inside, "geoms", [inside]), key=lambda p: p.area))
    return out


def test_every_layer_of_the_stack_is_written_with_closed_pieces(coupon_dir):
    from leaffab.design import load_design
    from leaffab.fabrication.stack import layer_stack

    stack = layer_stack(load_design(DESIGN))
    for s in stack:
        pieces = _pieces(coupon_dir / f"{s.name}.dxf")
        assert pieces and all(p.is_valid and p.area > 0 for p in pieces), s.name
        assert (coupon_dir / f"{s.name}.svg").read_bytes().startswith(b"<?xml")
        if s.role == "stiffener":  # CUT holds the waste slots (two tabs a side); the strips hang by the tabs
            assert len(pieces) == 4 * len(GAPS)
            pieces = _strips(coupon_dir / f"{s.name}.dxf")
        per_coupon = {"panel": 2, "adhesive": 2, "hinge": 1, "stiffener": 1}[s.role]  # pet_adhesive: two bonds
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
    strips = sorted(_strips(coupon_dir / "pet.dxf"), key=lambda p: p.bounds[0])
    assert len(lines) == sum(math.floor(L / (C + g)) for g in GAPS)  # 4 + 2 + 1 on l = 24 mm
    for strip, g in zip(strips, GAPS):
        # the strip spans the covered length l, the kerf (burnt half outside) adding to it
        assert strip.bounds[2] - strip.bounds[0] == pytest.approx(L + KERF, abs=1e-6)
        mine = [ln for ln in lines if strip.buffer(1e-6).contains(ln)]
        assert len(mine) == math.floor(L / (C + g)), g
        for ln in mine:  # on the crease line, cut length c shortened by the kerf
            assert ln.bounds[1] == pytest.approx(0.0, abs=1e-6) == pytest.approx(ln.bounds[3], abs=1e-6)
            assert ln.length == pytest.approx(C - 0.1, abs=1e-3)


def test_paper_layers_part_along_the_crease_with_the_leafs_gaps(coupon_dir):
    from leaffab.design import load_design
    from leaffab.fabrication.coupon import fabricate_coupons

    from leaffab.asbuilt import solve

    design = load_design(DESIGN)
    cs = fabricate_coupons(design, solve(design).plan, gaps_mm=GAPS, width_mm=W)
    for name in ("paper_top", "paper_bottom"):
        pieces = _pieces(coupon_dir / f"{name}.dxf")
        first = sorted(pieces, key=lambda p: (round(p.bounds[0]), p.bounds[1]))[:2]
        # the two flaps of a coupon never touch: at least the layer's gap less the kerf apart
        assert first[0].distance(first[1]) >= min(cs.layer_gaps_mm[name], 0.2) - 0.1 - 1e-6


def test_instructions_give_the_calibrate_command_for_each_gap(coupon_dir):
    text = (coupon_dir / "instructions.md").read_text()
    for g in GAPS:  # --width is w_eff = l - m c, the width the energy model multiplies kappa_per_width by
        w_eff = L - math.floor(L / (C + g)) * C
        assert f"--width {w_eff:g} --flap-length 20 --initial-angle 100 -o CAL-g{g:g}.json" in text
    assert "100 cycles" in text and "rho0 = 100 deg" in text


def test_coupon_without_fixture_values_or_with_a_bad_role_is_one_line_error(run_cli, tmp_path):
    bare = ROOT / "templates" / "theory-identical-kappa.toml"  # no [calibration]
    code, _, err = run_cli("coupon", bare, "-o", tmp_path / "c")
    assert code == 2 and "--flap-length" in err and not (tmp_path / "c").exists()
    assert run_cli("coupon", bare, "-o", tmp_path / "c", "--width", "30", "--flap-length", "15")[0] == 0
    code, _, err = run_cli("coupon", DESIGN, "-o", tmp_path / "c", "--crease", "hinge")
    assert code == 2 and "no crease of that role" in err
    code, _, err = run_cli("coupon", DESIGN, "-o", tmp_path / "c", "--gaps", "8,x")
    assert code == 2 and "--gaps" in err and len(err.strip().splitlines()) == 1


def test_each_coupon_is_labelled_with_its_gap_and_reruns_are_byte_identical(coupon_dir, tmp_path):
    from leaffab.cli import main

    texts = [e.dxf.text for e in _entities(coupon_dir / "paper_top.dxf", "ENGRAVE", "TEXT")]
    for k, g in enumerate(GAPS):
        m = math.floor(L / (C + g))
        assert f"{k + 1}: g {g:g} mm" in texts and f"{m} cut{'s' if m != 1 else ''}" in texts, texts
    again = tmp_path / "again"
    assert main(["coupon", str(DESIGN), "-o", str(again), "--gaps", ",".join(f"{g:g}" for g in GAPS),
                 "--width", f"{W:g}"]) == 0
    for path in coupon_dir.iterdir():
        assert (again / path.name).read_bytes() == path.read_bytes(), path.name


def test_paper_has_teeth_only_outside_the_fold_and_the_set_back_inside(coupon_dir):
    # By hand from the template: the boundary crease is a mountain fold (rest -71.8 deg), and with
    # only the boundary creases stiff both stable states hold it at its rest angle (docs/model.md
    # §6), its largest fold; plus fold_margin_deg 10. Inside a mountain fold lies the paper
    # below the nylon: paper_bottom, its far face t = 0.5 + 0.05 (vhb) + 0.025 / 2 below the hinge
    # plane, so each of its flaps is set back t tan(rho_max / 2) from the crease line, straight.
    # paper_top is outside: comb teeth 1.5 mm (tooth_depth_mm) past the line, pitch 2 mm, columns
    # centred between side clearances of 0.2 mm at the free ends: floor((25 - 0.4) / 2) = 12
    # columns, six teeth per flap.
    h = KERF / 2
    t = 0.5 + 0.05 + 0.025 / 2
    set_back = t * math.tan(math.radians(71.8 + 10.0) / 2)
    assert set_back == pytest.approx(0.4873, abs=1e-4)

    def flaps(name):
        first = [p for p in _pieces(coupon_dir / f"{name}.dxf") if p.bounds[2] < W + 1]
        upper, lower = sorted(first, key=lambda p: -p.centroid.y)
        return upper, lower

    upper, lower = flaps("paper_bottom")
    assert upper.bounds[1] == pytest.approx(set_back - h, abs=1e-6)
    assert lower.bounds[3] == pytest.approx(-(set_back - h), abs=1e-6)
    near = [y for p in (upper, lower) for _x, y in p.exterior.coords if abs(y) < 2.0]
    assert sorted({round(abs(y), 6) for y in near}) == [round(set_back - h, 6)]  # one straight edge each, no teeth

    upper, lower = flaps("paper_top")
    assert upper.bounds[1] == pytest.approx(-1.5 - h, abs=1e-6)  # teeth reach past the crease line
    assert lower.bounds[3] == pytest.approx(1.5 + h, abs=1e-6)
    columns = math.floor((W - 2 * 0.2) / 2.0)
    for flap, beyond in ((upper, box(-1, -5, W + 1, -0.5)), (lower, box(-1, 0.5, W + 1, 5))):
        teeth = flap.intersection(beyond)
        assert len(getattr(teeth, "geoms", [teeth])) == columns // 2


@pytest.mark.parametrize("role", ["boundary", "main_inner", "main_outer", "sub"])
def test_coupon_crease_is_planned_as_the_leafs_crease_of_that_role(role):
    # Drift guard: the coupon's single-crease plan gives each paper layer the gap, teeth or set-back,
    # band and PET keep-out that the leaf's own plan gives its crease of that role folding furthest
    # (on the leaf the tooth zone also depends on the neighbours, so only whether teeth exist is
    # compared, not the comb layout).
    from leaffab.design import load_design
    from leaffab.fabrication.coupon import fabricate_coupons
    from leaffab.asbuilt import solve

    design = load_design(DESIGN)
    ab = solve(design)
    leaf = ab.plan
    frames = [f for f in leaf.frames if f.role == role]
    widest = max(frames, key=lambda f: sum(leaf.range_rad(f.crease)))
    c = widest.crease
    plan = fabricate_coupons(design, leaf, gaps_mm=(11.5,), role=role, covers=ab.covers).plans[0]
    assert plan.range_rad(0) == pytest.approx(leaf.range_rad(c), abs=1e-12)
    assert {k: lg.gap_mm for k, lg in plan.gaps[0].items()} == pytest.approx(
        {k: lg.gap_mm for k, lg in leaf.gaps[c].items()}, abs=1e-12)
    assert plan.toothed[0] == leaf.toothed[c]
    assert plan.half_widths[0] == pytest.approx(leaf.half_widths[c], abs=1e-12)
    assert plan.pet_keepout[0] == pytest.approx(leaf.pet_keepout[c], abs=1e-12)
    assert plan.under_cut_mm[0] == pytest.approx(leaf.under_cut_mm[c], abs=1e-12)
