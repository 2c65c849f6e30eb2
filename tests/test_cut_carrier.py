"""PET strips stay registered: cut in the sheet that holds the pin holes, each strip hanging by
tabs, so nothing but waste falls out (read back from pet.dxf and manifest.json)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from shapely import union_all
from shapely.geometry import LineString, Point, Polygon

from _cut_readback import pet_strips, read_layer
from leaffab.fabrication.carrier import TAB_WIDTH_MM, carrier_for
from leaffab.fabrication.frames import CreaseFrame


@pytest.fixture(scope="module")
def out(prototype_cut_folder):
    return prototype_cut_folder  # read only: one cut of the prototype for the session


@pytest.fixture(scope="module")
def pet(out):
    return read_layer(out, "pet"), json.loads((out / "manifest.json").read_text())


def test_cutting_the_pet_sheet_frees_only_waste_the_strips_stay_in_the_carrier(pet):
    (_doc, polys, _lines, circles, _t), _m = pet
    (frame,) = polys["FRAME"]
    sheet_after_cutting = frame.difference(union_all(polys["CUT"]))
    # one connected piece: carrier sheet, tabs and strips; what the CUT outlines enclose is waste
    assert sheet_after_cutting.geom_type == "Polygon"
    assert len(sheet_after_cutting.interiors) == len(polys["CUT"])
    # the carrier keeps the pin holes
    for layer, c, r in circles:
        assert layer == "REGISTRATION" and sheet_after_cutting.contains(Point(c).buffer(r + 0.5))


def test_every_strip_hangs_by_at_least_two_tabs_of_the_stated_width(pet, out):
    (_doc, polys, *_), manifest = pet
    waste = union_all(polys["CUT"])
    strips = pet_strips(out)
    assert len(strips) == len(manifest["pet_creases"]) == 5
    kerf = manifest["kerf_mm"]
    for entry in manifest["pet_creases"]:
        snips = [LineString(ln) for ln in entry["tab_snip_lines_mm"]]
        assert len(snips) >= 2
        for s in snips:
            # between the two slot paths the snip crosses the tab width plus the kerf: the beam burns
            # half a kerf on each side of each path, leaving a bridge of exactly the tab width
            bridge = s.difference(waste)
            assert bridge.length - kerf == pytest.approx(TAB_WIDTH_MM, abs=2e-3)
    # the pet layer entry counts them
    entry = next(e for e in manifest["layers"] if e["name"] == "pet")
    assert entry["tabs"] == sum(len(e["tab_snip_lines_mm"]) for e in manifest["pet_creases"])
    assert entry["waste_pieces"] == len(polys["CUT"])
    assert kerf > 0


def test_tabs_sit_where_the_strip_is_bonded_outside_its_crease_band(pet):
    _d, manifest = pet
    bands = {c["crease"]: c["band_half_width_mm"] for c in manifest["creases"]}
    from leaffab.pattern.geometry import leaf_out_pattern
    from leaffab.fabrication.frames import vertex_name

    p = leaf_out_pattern(5, 70.0, 30.0)
    lines = {f"{r} {vertex_name(a)}-{vertex_name(b)}": LineString([p.vertices_mm[a], p.vertices_mm[b]])
             for (a, b), r in zip(p.edges, p.edges_role)}
    for entry in manifest["pet_creases"]:
        for ln in entry["tab_snip_lines_mm"]:
            assert LineString(ln).distance(lines[entry["crease"]]) > bands[entry["crease"]] + 1.0


def _frame(origin, angle_deg, length):
    u = np.array([np.cos(np.radians(angle_deg)), np.sin(np.radians(angle_deg))])
    return CreaseFrame(crease=0, edge=0, label="sub X-Y", role="sub", assignment="V", vertices=(0, 1),
                       origin=np.asarray(origin, float), u=u, n=np.array([-u[1], u[0]]), length_mm=length,
                       left_face=0, right_face=1)


@pytest.mark.parametrize("shape", [
    Polygon([(0, -4), (30, -4), (30, 4), (0, 4)]),       # a plain rectangle
    Polygon([(1, 0), (30, -4), (30, 4)]),                 # a strip tapered to a point
    Polygon([(2, -1), (12, -4), (30, -4), (30, 4), (12, 4), (2, 1)]),
])
def test_any_strip_shape_gets_tabs_and_a_waste_slot_that_never_touches_it_elsewhere(shape):
    f = _frame((0, 0), 0.0, 30.0)
    c = carrier_for([shape], [f])
    assert len(c.tabs[0]) >= 2
    waste = union_all(list(c.waste))
    assert waste.intersection(shape).area == 0
    # strip + tabs + waste fill the slot exactly
    slot = shape.buffer(1.0, join_style="mitre")
    assert union_all([shape, waste, *c.tabs[0]]).symmetric_difference(slot).area < 1e-9
