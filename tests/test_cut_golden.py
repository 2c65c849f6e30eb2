"""Each new cut of the two bundled designs against their golden geometry (tests/golden, written by
``python tests/make_golden.py``): per layer and laser layer, the symmetric difference of the closed
outlines' areas, and of the open paths and circles drawn a hair wide, stays below a tolerance. A
change to the laminate is then a visible diff here, and the golden files are rewritten with it on
purpose, never to make this pass."""

from __future__ import annotations

import gzip
import json
from pathlib import Path

import pytest
from shapely import union_all
from shapely.geometry import Point

from leaffab.resources import template_path
from make_golden import DESIGNS, GOLDEN, cut_geometry, decode

AREA_TOL_MM2 = 0.01
"""Largest symmetric difference per laser layer: a tooth of the comb (0.2 x 1.5 mm) moved by a
twentieth of its width; the files hold 1e-6 mm, so a cut that did not change differs by far less."""
HAIR_MM = 0.005
"""Half-width lines and circles are drawn at to be compared as areas."""


def _area(g):
    return union_all(list(getattr(g, "geoms", [g]))) if not g.is_empty else g


def _hair(lines, circles):
    parts = [ln.buffer(HAIR_MM) for ln in getattr(lines, "geoms", [])]
    parts += [Point(x, y).buffer(r, quad_segs=32).exterior.buffer(HAIR_MM) for x, y, r in circles]
    return union_all(parts) if parts else None


@pytest.fixture(scope="module", params=DESIGNS)
def pair(request):
    golden = json.loads(gzip.decompress((GOLDEN / f"{request.param}.json.gz").read_bytes()))
    return request.param, golden, cut_geometry(template_path(request.param))


def test_the_golden_files_are_those_of_the_documented_script():
    assert (Path(__file__).parent / "make_golden.py").is_file()
    for name in DESIGNS:
        assert (GOLDEN / f"{name}.json.gz").is_file(), f"run `python tests/make_golden.py` ({name})"


def test_each_layer_of_a_new_cut_matches_its_golden_geometry(pair):
    name, golden, new = pair
    assert sorted(new) == sorted(golden), name
    for layer, laser_layers in golden.items():
        assert sorted(new[layer]) == sorted(laser_layers), (name, layer)
        for ll, g in laser_layers.items():
            now = new[layer][ll]
            was_polys, now_polys = decode(g["polygons"]), now["polygons"]
            assert len(getattr(now_polys, "geoms", [])) == len(getattr(was_polys, "geoms", [])), (name, layer, ll)
            diff = _area(now_polys).symmetric_difference(_area(was_polys)).area if not was_polys.is_empty else 0.0
            assert diff < AREA_TOL_MM2, (name, layer, ll, "closed outlines", diff)
            was_h, now_h = _hair(decode(g["lines"]), g["circles"]), _hair(now["lines"], now["circles"])
            assert (was_h is None) == (now_h is None), (name, layer, ll)
            if was_h is not None:
                diff = now_h.symmetric_difference(was_h).area
                assert diff < AREA_TOL_MM2, (name, layer, ll, "open paths and circles", diff)


def test_a_moved_cut_is_caught(pair):
    # the comparison can fail: the top paper's cut moved by 0.05 mm is far outside the tolerance
    from shapely import affinity

    name, golden, new = pair
    was = _area(decode(golden["paper_top"]["CUT"]["polygons"]))
    moved = _area(affinity.translate(new["paper_top"]["CUT"]["polygons"], xoff=0.05))
    assert moved.symmetric_difference(was).area > 100 * AREA_TOL_MM2
