"""The kerf rule as the README states it: a gap or clearance may equal the kerf (the laser then
burns exactly that gap), narrower is an error; errors name features as the output files do."""

from __future__ import annotations

import re

import pytest
from shapely import STRtree

from _cut_readback import cut_folder, leaf_pieces
from leaffab.resources import template_path
from test_fabrication_rules import _cut_error, _design


def test_a_kerf_equal_to_the_side_clearance_cuts_and_pieces_only_meet(tmp_path_factory):
    # default side_clearance_mm 0.2: the narrowest gap on the outside-of-fold layers is exactly 0.2 mm
    out = cut_folder(tmp_path_factory, template_path("paper-prototype"), "--kerf", "0.2")
    for layer in ("paper_bottom", "paper_top"):
        pieces = leaf_pieces(out, layer)
        assert len(pieces) == 20
        tree = STRtree(pieces)
        pairs = [(i, j) for i, j in zip(*tree.query(pieces, predicate="intersects")) if i < j]
        assert pairs  # the compensated outlines of the 0.2 mm gaps meet ...
        # ... and overlap at most where two mitred corner tips (reaching kerf/2 * sqrt(2) diagonally) face each
        # other across the gap: specks, not a shared edge
        assert max(pieces[i].intersection(pieces[j]).area for i, j in pairs) < 1e-4
        nominal = [p.buffer(-0.1, join_style="mitre") for p in pieces]
        assert min(nominal[i].distance(nominal[j]) for i, j in pairs) == pytest.approx(0.2, abs=1e-5)


def test_a_kerf_just_above_the_side_clearance_is_refused_naming_the_key(tmp_path, capsys):
    err = _cut_error(tmp_path, capsys, _design(), "--kerf", "0.2001")
    assert "kerf_mm 0.2001" in err and "[fabrication.comb].side_clearance_mm 0.2" in err


def test_errors_name_panels_by_their_corner_vertices_not_by_an_index(tmp_path, capsys):
    # no PET creases: with PET on the boundary creases a 20 mm inset first leaves the strips no bond
    # (their adhesive keeps the same inset), a refusal that names the crease instead
    err = _cut_error(tmp_path, capsys, _design(**{"fabrication.adhesive_inset_mm": 20.0, "pet.creases": []}))
    assert "layer vhb: panel O-A1-D1-B1 has no room" in err
    assert "boundary O-B1, main_inner O-A1, sub A1-D1" in err
    assert not re.search(r"panel \d", err)


def test_a_pet_strip_over_a_third_panel_names_that_panel_and_the_crease():
    # The planner trims every strip off the other creases' cuts (a 14 mm strip now cuts: see
    # test_wide_pet_strip_is_trimmed_off_the_neighbouring_crease_teeth_not_refused), so check_bond is
    # the guard behind it: fed the untrimmed 14 mm strip on O-B1, it names the panel by its corners
    # and the crease by its manifest label.
    from dataclasses import replace

    from leaffab.design import load_design
    from leaffab.errors import LeaffabError
    from leaffab.asbuilt import fabricate
    from leaffab.fabrication.stiffener import check_bond

    design = load_design(template_path("paper-prototype"))
    fab = fabricate(design)
    top = next(lc for lc in fab.nominal if lc.layer.name == "paper_top")
    (st,) = [s for s in fab.strips if s.frame.label == "boundary O-B1"]
    check_bond([st], fab.frames, "paper_top", top.pieces, design.pet, names=top.names)  # as cut: fine
    wide = st.frame.rect(0.0, st.frame.length_mm, -7.0, 7.0).intersection(fab.plan.outline)
    with pytest.raises(LeaffabError) as exc:
        check_bond([replace(st, strip=wide)], fab.frames, "paper_top", top.pieces, design.pet, names=top.names)
    msg = str(exc.value)
    assert "PET strip on boundary O-B1 lies over panel O-B5-F1-A1 of layer paper_top across crease main_inner O-A1" in msg
    assert not re.search(r"panel \d", msg)
