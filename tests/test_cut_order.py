"""Laser-shop order in the written files: whatever lies inside a closed outline is cut before it
(perforations before their strip, holes before the frame, a piece's holes before the piece), read
back from the DXF with ezdxf and from the SVG with ElementTree and shapely."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely import STRtree

from _cut_readback import dxf_in_file_order, svg_in_file_order
from leaffab.drawing import RED, DrawingLayer, Line, Polyline, inner_first

LAYERS = ["paper_bottom", "vhb", "nylon", "adta", "paper_top", "pet"]


@pytest.fixture(scope="module")
def out(prototype_cut_folder):
    return prototype_cut_folder  # read only: one cut of the prototype for the session


def _nesting(entities):
    """(outline index, feature index) for every entity that lies inside a closed outline, on any
    layer of the file (a cutter may run the layers in file order)."""
    geoms = [g for _layer, g in entities]
    tree = STRtree(geoms)
    pairs = []
    for i, (_layer, outline) in enumerate(entities):
        if outline.geom_type != "Polygon" or outline.area == 0:
            continue
        pairs += [(i, int(j)) for j in tree.query(outline, predicate="contains_properly") if j != i]
    return pairs


@pytest.mark.parametrize("layer", LAYERS)
@pytest.mark.parametrize("fmt", ["dxf", "svg"])
def test_inner_features_come_before_the_outline_that_contains_them(out, layer, fmt):
    entities = (dxf_in_file_order if fmt == "dxf" else svg_in_file_order)(out / f"{layer}.{fmt}")
    pairs = _nesting(entities)
    assert len(pairs) >= len(entities) - 1  # not empty: the sheet frame encloses everything else
    assert [(i, j) for i, j in pairs if j > i] == []


@pytest.mark.parametrize("fmt", ["dxf", "svg"])
def test_every_writer_writes_a_piece_s_holes_and_inner_cuts_before_the_piece(tmp_path, fmt):
    # the prototype has no piece with a hole, so draw one the way layout does and read the file back
    from shapely.geometry import Polygon

    from leaffab.drawing import Drawing
    from leaffab.fabrication.layout import polygon_polylines
    from leaffab.writers import get_writer

    # a frame-shaped piece, a perforation in its material, and an island piece (with its own hole)
    # standing in the frame's hole
    piece = Polygon([(0, 0), (40, 0), (40, 30), (0, 30)], [[(5, 5), (35, 5), (35, 25), (5, 25)]])
    island = Polygon([(10, 10), (30, 10), (30, 20), (10, 20)], [[(15, 12), (25, 12), (25, 18), (15, 18)]])
    ents = [*polygon_polylines(piece), Line((2, 27), (12, 27)), *polygon_polylines(island)]
    path = tmp_path / f"t.{fmt}"
    path.write_bytes(get_writer(fmt)(Drawing("t", (-1, -1, 41, 31), (DrawingLayer("CUT", RED, tuple(ents)),))))
    entities = (dxf_in_file_order if fmt == "dxf" else svg_in_file_order)(path)
    pairs = _nesting(entities)
    assert len(pairs) >= 7  # hole, line, island, island's hole in the piece; island, its hole in the hole; ...
    assert [(i, j) for i, j in pairs if j > i] == []
    assert entities[-1][1].area == pytest.approx(40 * 30)  # the piece's outline is cut last


def test_pet_perforations_are_cut_before_any_cut_that_frees_their_strip(out):
    entities = dxf_in_file_order(out / "pet.dxf")
    cut = [(k, g) for k, (layer, g) in enumerate(entities) if layer == "CUT"]
    lines = [k for k, g in cut if g.geom_type == "LineString"]
    outlines = [k for k, g in cut if g.geom_type == "Polygon"]
    assert lines and outlines and max(lines) < min(outlines)


def test_the_sheet_frame_is_the_last_entity_and_encloses_everything(out):
    for layer in LAYERS:
        entities = dxf_in_file_order(out / f"{layer}.dxf")
        last_layer, frame = entities[-1]
        assert last_layer == "FRAME"
        assert all(frame.contains(g) for _l, g in entities[:-1]), layer


def _square(cx, cy, r):
    return Polyline(((cx - r, cy - r), (cx + r, cy - r), (cx + r, cy + r), (cx - r, cy + r)))


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 3), st.integers(0, 3), st.integers(1, 4)), min_size=1, max_size=12,
                unique=True), st.randoms(use_true_random=False))
def test_inner_first_puts_every_enclosed_entity_before_its_outline(squares, rnd):
    # concentric squares of size 1..4 on a grid of cells 10 mm apart nest inside each other within a cell;
    # a line across each cell's centre lies inside every square of that cell
    ents = [_square(10 * x, 10 * y, r) for x, y, r in squares]
    ents += [Line((10 * x - 0.5, 10 * y), (10 * x + 0.5, 10 * y)) for x, y in {(x, y) for x, y, _ in squares}]
    rnd.shuffle(ents)
    ordered = DrawingLayer("CUT", RED, tuple(ents)).entities
    assert sorted(map(repr, ordered)) == sorted(map(repr, ents))
    for i, e in enumerate(ordered):
        if isinstance(e, Polyline):
            r = e.points[1][0] - e.points[0][0]
            cx, cy = e.points[0][0] + r / 2, e.points[0][1] + r / 2
            for later in ordered[i + 1:]:
                if isinstance(later, Line):
                    inside = abs((later.start[0] + later.end[0]) / 2 - cx) < r / 2 and abs(later.start[1] - cy) < r / 2
                else:
                    lr = later.points[1][0] - later.points[0][0]
                    inside = lr < r and abs(later.points[0][0] + lr / 2 - cx) < 1e-9 and abs(
                        later.points[0][1] + lr / 2 - cy) < 1e-9
                assert not inside, (e, later)


def test_inner_first_keeps_the_order_of_entities_that_do_not_nest():
    ents = (Line((0, 0), (1, 0)), _square(5, 5, 1), Line((20, 0), (21, 0)), _square(-5, 5, 1))
    assert inner_first(ents) == ents
