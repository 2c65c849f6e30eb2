"""Geometry hygiene of the written files: collinear vertices merged, no edge shorter than 0.01 mm,
no barb narrower than the kerf (read back from the DXF with ezdxf)."""

from __future__ import annotations

import numpy as np
import pytest

from _cut_readback import cut_folder, read_dxf
from leaffab.resources import template_path

LAYERS = ["paper_bottom", "vhb", "nylon", "adta", "paper_top", "pet"]
KERF_MM = 0.1


def _rings(path):
    _doc, polys, *_ = read_dxf(path)
    for p in polys["CUT"] + polys["LINER"]:
        for r in (p.exterior, *p.interiors):
            yield np.asarray(r.coords)[:-1]


def _faults(path, kerf_mm):
    """(collinear vertices, edges < 0.01 mm, barbs narrower than the kerf, vertices) of one file."""
    return _ring_faults(_rings(path), kerf_mm)


def _ring_faults(rings, kerf_mm):
    collinear = short = barbs = vertices = 0
    for c in rings:
        vertices += len(c)
        prev, nxt = np.roll(c, 1, 0), np.roll(c, -1, 0)
        a, b = c - prev, nxt - c
        cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
        # distance of each vertex from the chord of its two neighbours (the file rounds to 1 nm)
        dev = np.abs(cross) / np.hypot(*(a + b).T)
        collinear += int(np.sum((dev < 5e-6) & (np.einsum("ij,ij->i", a, b) > 0)))
        short += int(np.sum(np.hypot(*b.T) < 0.01))
        n = len(c)
        for i in range(n):
            p, s, t, q = c[i - 1], c[i], c[(i + 1) % n], c[(i + 2) % n]
            if np.hypot(*(t - s)) > 1.0:
                continue
            # where the two neighbouring edges' lines meet
            m = np.array([s - p, -(q - t)]).T
            if abs(np.linalg.det(m)) < 1e-9 * np.hypot(*(s - p)) * np.hypot(*(q - t)):
                continue
            u = np.linalg.solve(m, t - p)
            x = p + u[0] * (s - p)
            if u[0] <= 0 or np.dot(q - x, q - t) <= 0:
                continue
            tri = np.array([s, t, x])
            sides = np.hypot(*(tri - np.roll(tri, 1, 0)).T)
            area = abs((t - s)[0] * (x - s)[1] - (t - s)[1] * (x - s)[0]) / 2
            if sides.max() > 0 and 2 * area / sides.max() < kerf_mm and max(np.hypot(*(x - s)), np.hypot(*(x - t))) < 1.0:
                barbs += 1
    return collinear, short, barbs, vertices


@pytest.fixture(scope="module")
def out(prototype_cut_folder):
    return prototype_cut_folder  # read only: one cut of the prototype for the session


@pytest.fixture(scope="module")
def raw(tmp_path_factory):
    """The same cut with the hygiene step switched off: what the boolean operations leave."""
    import leaffab.fabrication.finish as finish

    mp = pytest.MonkeyPatch()
    mp.setattr(finish, "clean_polygon", lambda p, barb_mm, neighbours=(): p)
    try:
        return cut_folder(tmp_path_factory, template_path("paper-prototype"))
    finally:
        mp.undo()


@pytest.mark.parametrize("layer", LAYERS)
def test_written_outlines_have_no_collinear_vertices_short_edges_or_barbs(out, layer):
    collinear, short, barbs, _n = _faults(out / f"{layer}.dxf", KERF_MM)
    assert (collinear, short, barbs) == (0, 0, 0)


def test_without_the_hygiene_step_the_checks_find_the_litter_and_more_vertices(out, raw):
    # the checks above can fail: the raw top paper has collinear vertices and the barbs at the inner
    # panel corners next to A (the crease cuts are drawn in their own frames, as unions of
    # axis-parallel boxes, and leave no micrometre edges there: the next test shows that check failing)
    collinear, _short, barbs, n_raw = _faults(raw / "paper_top.dxf", KERF_MM)
    assert collinear > 100 and barbs > 0
    for layer in LAYERS:
        assert _faults(out / f"{layer}.dxf", KERF_MM)[3] <= _faults(raw / f"{layer}.dxf", KERF_MM)[3], layer
    assert _faults(out / "paper_top.dxf", KERF_MM)[3] < n_raw


def test_the_short_edge_check_counts_an_edge_of_a_micrometre():
    # a 10 mm square whose corner is cut by a 1 um edge at 45 deg (no collinear vertex, no barb of
    # 0.1 mm width: the edge's triangle is 0.7 um wide)
    d = 1e-3 / np.sqrt(2)
    ring = np.array([(0.0, 0.0), (10.0, 0.0), (10.0, 10.0 - d), (10.0 - d, 10.0), (0.0, 10.0)])
    collinear, short, _barbs, vertices = _ring_faults([ring], KERF_MM)
    assert (collinear, short, vertices) == (0, 1, 5)


@pytest.mark.parametrize("n, L1, L2, kerf", [(7, 50.0, 36.0, 0.06), (6, 80.0, 40.0, 0.15), (5, 90.0, 50.0, 0.0)])
def test_other_designs_and_kerfs_are_written_just_as_clean(tmp_path, n, L1, L2, kerf):
    from leaffab.atomic import write_bytes
    from leaffab.design import design_from_dict
    from leaffab.asbuilt import fabricate
    from leaffab.fabrication.cutset import cut_outputs

    design = design_from_dict({
        "design": {"name": "hygiene"},
        "pattern": {"n_cell": n, "L1_mm": L1, "L2_mm": L2},
        "creases": {"main": {"kappa": 0.0, "rest_angle_deg": 0.0}, "sub": {"kappa": 0.0},
                    "boundary": {"kappa_per_width": 0.76, "rest_angle_deg": -71.8}},
        "fabrication": {"kerf_mm": kerf, "sheet_mm": [1000.0, 1000.0]},
    })
    for name, data in cut_outputs(design, fab=fabricate(design), formats=("dxf",)).items():
        write_bytes(tmp_path / name, data)
    for layer in LAYERS:
        collinear, short, barbs, _n = _faults(tmp_path / f"{layer}.dxf", kerf)
        assert (collinear, short, barbs) == (0, 0, 0), layer


def test_a_folded_corner_never_reaches_towards_a_neighbouring_piece():
    # A panel corner chamfered 0.15 mm, 0.2 mm barb width: folding the chamfer fills the corner
    # back to (0, 5). Alone, it is folded; with another piece's corner at (-0.1, 5.1), diagonally
    # across it (0.247 mm from the chamfer, more than the kerf rule's 0.2 mm), the filled corner
    # would come 0.141 mm from that piece, so the chamfer stays.
    from shapely.geometry import Polygon, box

    from leaffab.fabrication.hygiene import clean_polygon

    def same(a, b):
        return a.symmetric_difference(b).area < 1e-9

    panel = Polygon([(0, 0), (10, 0), (10, 5), (0.15, 5), (0, 4.85)])
    assert same(clean_polygon(panel, barb_mm=0.2), box(0, 0, 10, 5))
    neighbour = box(-5, 5.1, -0.1, 8)
    assert panel.distance(neighbour) == pytest.approx(0.35 / 2 ** 0.5)
    kept = clean_polygon(panel, barb_mm=0.2, neighbours=[neighbour])
    assert same(kept, panel)
    far = box(-5, 5.5, -0.5, 8)  # its corner 0.71 mm from the filled one: folded
    assert same(clean_polygon(panel, barb_mm=0.2, neighbours=[far]), box(0, 0, 10, 5))
