"""Properties of the written cut files over n, L1, L2, kerf and PET spacing (read back from disk)."""

from __future__ import annotations

import json
import math

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from shapely import STRtree, union_all
from shapely.geometry import LineString

from _cut_readback import leaf_pieces, pet_strips, read_layer
from leaffab.atomic import write_bytes
from leaffab.design import design_from_dict
from leaffab.asbuilt import fabricate
from leaffab.fabrication.cutset import cut_outputs
from leaffab.pattern.geometry import leaf_out_pattern


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(
    n=st.integers(5, 8),  # n = 4 folds past 160 deg, where the rigid comb check rightly refuses
    L1=st.floats(50.0, 90.0),
    L2=st.floats(36.0, 50.0),
    kerf=st.integers(0, 15).map(lambda k: k / 100),
    pet_gap=st.floats(2.0, 15.0),
)
@example(n=7, L1=50.0, L2=36.0, kerf=0.06, pet_gap=2.0)  # 0.4999990 mm: the file's 1 nm rounding, not a bug
@example(n=6, L1=50.0, L2=36.00000000000001, kerf=0.0, pet_gap=2.0)  # PET waste split by the 1 nm grid at a tab
def test_written_pieces_are_valid_disjoint_and_pet_matches_the_manifest(tmp_path, n, L1, L2, kerf, pet_gap):
    design = design_from_dict({
        "design": {"name": "prop"},
        "pattern": {"n_cell": n, "L1_mm": L1, "L2_mm": L2},
        "creases": {"main": {"kappa": 0.0, "rest_angle_deg": 0.0}, "sub": {"kappa": 0.0},
                    "boundary": {"kappa_per_width": 0.76, "rest_angle_deg": -71.8}},
        "pet": {"gap_mm": pet_gap},
        "fabrication": {"kerf_mm": kerf, "sheet_mm": [1000.0, 1000.0]},
    })
    out = tmp_path / f"n{n}-{L1:.3f}-{L2:.3f}-{kerf:.3f}-{pet_gap:.3f}"
    for name, data in cut_outputs(design, fab=fabricate(design), formats=("dxf",)).items():
        write_bytes(out / name, data)
    manifest = json.loads((out / "manifest.json").read_text())
    pattern = leaf_out_pattern(n, L1, L2)
    v = pattern.vertices_mm
    creases = [(r, LineString([v[a], v[b]])) for (a, b), r in zip(pattern.edges, pattern.edges_role) if r != "free"]
    boundary = [ln for r, ln in creases if r == "boundary"]
    outline = union_all(pattern.panel_polygons())
    for entry in manifest["layers"]:
        _doc, polys, lines, _c, _t = read_layer(out, entry["name"])
        pieces = pet_strips(out) if entry["role"] == "stiffener" else leaf_pieces(out, entry["name"])
        assert entry["pieces"] == len(pieces)
        assert all(p.is_valid and p.area > 0 for p in pieces)
        if pieces:
            hits = STRtree(pieces).query(pieces, predicate="intersects")
            assert all(i == j for i, j in zip(*hits)), entry["name"]
        if entry["name"] in ("paper_bottom", "paper_top", "vhb", "adta"):
            assert len(pieces) == 4 * n
        if entry["role"] == "adhesive":
            # no adhesive in (or within the inset of) a gap of either paper layer
            # (the PET's own adhesive lies on the top paper, above the nylon: only that paper's gaps
            # concern it; it also stays out of its own crease's whole band, checked in test_cut_files)
            glue = union_all([p.buffer(-kerf / 2, join_style="mitre") for p in pieces])
            for paper in (("paper_top",) if entry["name"] == "pet_adhesive" else ("paper_bottom", "paper_top")):
                gaps = outline.difference(union_all([p.buffer(-kerf / 2, join_style="mitre")
                                                     for p in leaf_pieces(out, paper)]))
                assert glue.distance(gaps) >= design.fabrication.adhesive_inset_mm - 1e-4, (entry["name"], paper)
        if entry["role"] != "stiffener":
            continue
        assert len(pieces) == n
        cuts = [ln for layer, ln in lines if layer == "CUT"]
        for strip in pieces:
            nominal = strip.buffer(-kerf / 2, join_style="mitre") if kerf > 0 else strip
            own = max(boundary, key=lambda b: nominal.intersection(b).length)
            # PET never crosses (nor comes within clearance of) a crease other than its own
            for _r, ln in creases:
                if ln is not own:
                    # The DXF rounds every coordinate to 1 nm and the kerf is undone by a second
                    # offset, so the distance read back may fall short by a few nm.
                    assert nominal.distance(ln) >= design.pet.clearance_mm - 5e-6
            covered = nominal.intersection(own).length
            mine = [c for c in cuts if c.distance(own) < 1e-6]
            w_eff = covered - sum(c.length + kerf for c in mine)
            label = next(e for e in manifest["pet_creases"]
                         if math.isclose(e["covered_length_mm"], covered, abs_tol=2e-4))
            assert label["cuts"] == len(mine)
            assert label["w_eff_mm"] == pytest.approx(w_eff, abs=2e-4)
