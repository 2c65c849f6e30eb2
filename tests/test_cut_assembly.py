"""assembly.md as a person follows it: the pin jig, which laser layers to switch off for each cut
on the stack, weeding with counts that match the written files, liner strips a person can peel,
and a bonding step for whatever adhesive the stack puts under the PET."""

from __future__ import annotations

import json
import re

import pytest
from shapely import union_all
from shapely.geometry import LineString, box

from _cut_readback import read_dxf
from leaffab.pattern.geometry import leaf_out_pattern
from leaffab.resources import template_path
from test_fabrication_rules import _design, _write


@pytest.fixture(scope="module")
def out(prototype_cut_folder):
    return prototype_cut_folder  # read only: one cut of the prototype for the session


@pytest.fixture(scope="module")
def text(out):
    return (out / "assembly.md").read_text()


@pytest.fixture(scope="module")
def manifest(out):
    return json.loads((out / "manifest.json").read_text())


def _step(text, needle):
    (line,) = [ln for ln in text.splitlines() if re.match(r"\d+\. ", ln) and needle in ln]
    return line


def _loose_chips(path, kerf_mm):
    """Chips the laser leaves loose, from the file alone: every path burns kerf/2 on each side, so
    material is left outside the pieces only where paths are more than a kerf apart; a bit of it
    that does not reach the sheet's edge falls out (specks under 0.01 mm^2 are ash)."""
    _doc, polys, *_ = read_dxf(path)
    (frame,) = polys["FRAME"]
    sheet = box(*frame.bounds)
    burnt = union_all([p.buffer(kerf_mm / 2, join_style="mitre") for p in polys["CUT"]])
    rest = sheet.difference(burnt)
    return [p for p in getattr(rest, "geoms", [rest]) if p.area >= 0.01 and not p.intersects(sheet.exterior)]


def test_weeding_of_the_bottom_paper_counts_the_chips_the_file_leaves(out, text, manifest):
    # Now a paper layer inside a fold is set back along a straight line instead of
    # toothed with a wide gap, so every comb gap and set-back band of the prototype runs on into
    # the sheet around the leaf: the file leaves no loose chip, and assembly.md asks to weed none.
    chips = _loose_chips(out / "paper_bottom.dxf", manifest["kerf_mm"])
    step = _step(text, "Cut `paper_bottom`")
    m = re.search(r"Weed the (\d+) loose waste chips .* smallest (\d+\.\d\d) mm\^2", step)
    assert len(chips) == (int(m.group(1)) if m else 0) == 0
    # the top paper's chips would lie on the liner strips and be lifted with them: none either
    top = _loose_chips(out / "paper_top.dxf", manifest["kerf_mm"])
    assert len(top) == 0 and "waste chips" not in text


def test_the_bottom_papers_band_waste_inside_the_leaf_is_lifted_out_after_the_leaf_is_cut_free(out, text, manifest):
    # From the files alone: the nylon outline (the leaf cut free) less the paper_bottom pieces,
    # both taken back to their designed size (kerf/2 inwards), is the waste web that stays in the
    # crease bands; assembly.md names it in the step after the leaf is cut free, with its area.
    h = manifest["kerf_mm"] / 2
    _, nylon, *_ = read_dxf(out / "nylon.dxf")
    _, paper, *_ = read_dxf(out / "paper_bottom.dxf")
    (outline,) = [p.buffer(-h, join_style="mitre") for p in nylon["CUT"]]
    rest = outline.difference(union_all([p.buffer(-h, join_style="mitre") for p in paper["CUT"]]))
    parts = [p for p in getattr(rest, "geoms", [rest]) if p.area >= 0.01]
    assert len(parts) == 1  # every band of the leaf meets the others at O: one web
    step = _step(text, "Turn the leaf over")
    assert "`paper_bottom` sheet leaves one web of waste" in step
    (area,) = re.findall(r"\((\d+) mm\^2\)", step)
    assert float(area) == pytest.approx(sum(p.area for p in parts), abs=1.0)
    assert text.index("Cut the leaf free") < text.index("Turn the leaf over")


def test_layer_waste_counts_the_chips_a_file_leaves_where_it_does_leave_some(tmp_path):
    # Bars meeting at joints one kerf wide (burnt through) enclose three squares of waste, inner
    # sides 10, 0.3 and 0.15 mm; the beam takes kerf/2 = 0.05 mm off each side, leaving chips of
    # 9.9^2 = 98.01 and 0.2^2 = 0.04 mm^2, and a 0.05 mm speck (0.0025 mm^2) that is ash.
    from types import SimpleNamespace

    import ezdxf

    from leaffab.fabrication.assembly import layer_waste

    kerf, pieces = 0.1, []
    for x0, inner in ((5.0, 10.0), (25.0, 0.3), (35.0, 0.15)):
        a, b = x0 + 1.0, x0 + 1.0 + inner  # the enclosed square is [a, b] x [6, 6 + inner]
        c, e = 6.0, 6.0 + inner
        pieces += [box(x0, 5.0, a, e + 1.0), box(b, 5.0, b + 1.0, e + 1.0),
                   box(a + kerf, 5.0, b - kerf, c), box(a + kerf, e, b - kerf, e + 1.0)]
    frame = (0.0, 0.0, 60.0, 30.0)
    doc = ezdxf.new()
    msp = doc.modelspace()
    msp.add_lwpolyline(list(box(*frame).exterior.coords)[:-1], close=True, dxfattribs={"layer": "FRAME"})
    for p in pieces:
        msp.add_lwpolyline(list(p.exterior.coords)[:-1], close=True, dxfattribs={"layer": "CUT"})
    doc.saveas(tmp_path / "bars.dxf")
    chips = _loose_chips(tmp_path / "bars.dxf", kerf)
    assert sorted(round(c.area, 4) for c in chips) == [0.04, 98.01]
    w = layer_waste(SimpleNamespace(pieces=tuple(pieces), waste=()), frame, kerf)
    assert (w.chips, round(w.smallest_mm2, 4)) == (len(chips), 0.04)


def test_vhb_waste_comes_off_before_the_transfer_but_adta_waste_stays_under_its_liner(text):
    vhb = _step(text, "Cut `vhb`")
    assert vhb.index("Weed it before the transfer") < vhb.index("onto the panels below")
    adta = _step(text, "Cut `adta`")
    assert "Do not weed it" in adta and "stays under its liner strips" in adta


def test_the_adta_band_waste_lies_wholly_under_its_liner_strips(out, manifest):
    # so none of it is bared when the top liner comes off, and none glues the top paper in a band
    from leaffab.design import load_design

    inset = load_design(template_path("paper-prototype")).fabrication.adhesive_inset_mm
    h = manifest["kerf_mm"] / 2
    _doc, polys, *_ = read_dxf(out / "adta.dxf")
    leaf = union_all(leaf_out_pattern(5, 70.0, 30.0).panel_polygons())
    pieces = union_all([p.buffer(-h, join_style="mitre") for p in polys["CUT"]])
    liner = union_all([p.buffer(-h, join_style="mitre") for p in polys["LINER"]])
    rim = leaf.difference(leaf.buffer(-inset, join_style="mitre"))  # the free-edge inset, outside every band
    band_waste = leaf.difference(pieces).difference(rim)
    assert band_waste.area > 1000
    assert band_waste.difference(liner).area < 1.0  # corner specks where bands meet the rim


def test_the_liner_is_one_peelable_strip_per_crease_and_assembly_counts_them(out, text, manifest):
    _doc, polys, *_ = read_dxf(out / "adta.dxf")
    liner = polys["LINER"]
    p = leaf_out_pattern(5, 70.0, 30.0)
    v = p.vertices_mm
    creases = [LineString([v[a], v[b]]) for (a, b), r in zip(p.edges, p.edges_role) if r != "free"]
    leaf = union_all(p.panel_polygons()).area
    assert len(liner) == len(creases) == 25
    # each strip holds the middle of exactly one crease and no other: it peels lengthwise along it
    for piece in liner:
        held = [c for c in creases if piece.contains(c.interpolate(0.5, normalized=True))]
        assert len(held) == 1
        assert len(piece.interiors) == 0 and piece.area < 0.05 * leaf
    assert next(e for e in manifest["layers"] if e["name"] == "adta")["liner_pieces"] == len(liner)
    assert f"peel the {len(liner)} liner strips one by one" in text


def test_pin_jig_and_the_layers_to_switch_off_for_every_cut_on_the_stack(text):
    assert "## The pin jig" in text and "3 mm dowel pins" in text and "3.1 mm for 3 mm pins" in text
    for needle in ("cut it there (`paper_top.dxf`", "Cut the leaf free on the stack"):
        step = _step(text, needle)
        assert "only `CUT`" in step and "switch off `REGISTRATION`" in step and "`FRAME`" in step
    assert re.search(r"\| `paper_top.dxf` \| on the stack \| `CUT` \| `REGISTRATION`, `ENGRAVE`, `FRAME` \|", text)


def test_pet_strips_are_carried_by_tabs_and_snipped_after_bonding(text, manifest):
    tabs = next(e for e in manifest["layers"] if e["name"] == "pet")["tabs"]
    cut = _step(text, "Cut `pet`")
    assert f"by {tabs} tabs" in cut and "perforation cuts first" in cut
    lay = _step(text, "Lay the `pet` sheet")
    assert f"cut the {tabs} tabs" in lay and "tab_snip_lines_mm" in lay


def test_an_adhesive_layer_under_the_pet_gets_its_own_bonding_step(tmp_path):
    from leaffab.cli import main

    data = _design()
    pet = data["layers"].pop()
    data["layers"] += [{"name": "pet_glue", "material": "adhesive transfer tape", "thickness_mm": 0.05,
                        "role": "adhesive"}, pet]
    path = _write(tmp_path, data)
    assert main(["cut", str(path), "-o", str(tmp_path / "out")]) == 0
    text = (tmp_path / "out" / "assembly.md").read_text()
    step = _step(text, "Cut `pet_glue`")
    assert "where the `pet` strips are bonded" in step
    assert "bonds through the adhesive pieces laid for them" in _step(text, "Lay the `pet` sheet")
    order = [text.index(f"Cut `{n}`") for n in ("paper_bottom", "vhb", "adta", "pet_glue", "pet")]
    assert order == sorted(order)
