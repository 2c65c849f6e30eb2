"""The weeding list of assembly.md and manifest.json against the written files of three designs
(the prototype, the theory design and an n = 7 leaf that only fits its bed turned by 90 deg).

An independent route: each layer file is read back with ezdxf; the beam burns half a kerf on each
side of every path written on the laser layers that cut a material (a round spot: every path
grown by kerf/2); what is left of the sheet falls into pieces (shapely). A piece is a part when it
fills most of a closed outline of the file (a panel, an adhesive piece, a test panel), a disc when it
lies in a registration hole, the sheet when it reaches the sheet's edge, waste otherwise; the PET's
closed outlines are its waste slots. Every waste piece the files leave must be in the list, with
the count and area the list gives, and nothing else."""

from __future__ import annotations

import json
import re

import pytest
from shapely import union_all
from shapely.geometry import Point, Polygon, box

from _cut_readback import cut_folder, leaf_pieces, read_layer
from leaffab.resources import template_path

N7 = """
[pattern]
n_cell = 7
L1_mm = 100.0
L2_mm = 45.0
outer_length_mm = 70.0
"""


@pytest.fixture(scope="module", params=["prototype", "theory", "n7"])
def case(request, tmp_path_factory):
    if request.param == "n7":
        path = tmp_path_factory.mktemp("n7") / "n7.toml"
        path.write_text(N7)
    else:
        path = template_path({"prototype": "paper-prototype", "theory": "theory-identical-kappa"}[request.param])
    out = cut_folder(tmp_path_factory, path)
    return request.param, out, json.loads((out / "manifest.json").read_text())


def _pieces(material, paths, h):
    burn = union_all([g.buffer(h) for g in paths]) if paths else None
    rest = material if burn is None else material.difference(burn)
    return [p for p in getattr(rest, "geoms", [rest]) if p.geom_type == "Polygon" and p.area >= 0.01]


def _paths(read, names, h):
    """The paths of laser layers ``names`` of a read-back file: closed outlines as their rings,
    open paths, circles as their rings; plus the closed outlines themselves."""
    _doc, polys, lines, circles, _t = read
    paths, outlines = [], []
    for n in names:
        for p in polys[n]:
            paths.append(p.exterior)
            if n not in ("FRAME", "ENGRAVE"):
                outlines.append(p)
        paths += [ln for layer, ln in lines if layer == n]
        paths += [Point(c).buffer(r, quad_segs=32).exterior for layer, c, r in circles if layer == n]
    return paths, outlines


def _classify(pieces, outlines, holes, edge, *, outline_is_waste=False):
    out = []
    for p in pieces:
        inside = [o for o in outlines if o.buffer(1e-6).contains(p)]
        if any(Point(c).buffer(r + 1e-6).contains(p) for c, r in holes):
            out.append(("disc", p))
        elif p.distance(edge) < 1e-6:
            out.append(("sheet", p))
        elif inside and not outline_is_waste and p.area > 0.5 * min(o.area for o in inside):
            out.append(("part", p))
        else:
            out.append(("waste", p))
    return out


def _listed(manifest, layer, *whats):
    got = [w for w in manifest["weeding"] if w["layer"] == layer and w["waste"].startswith(whats)]
    return sum(w["pieces"] for w in got), sum(w["area_mm2"] for w in got)


def _check(pieces, manifest, layer, label, *whats, within=None):
    found = [p for c, p in pieces if c == label and (within is None or within(p))]
    n, area = _listed(manifest, layer, *whats)
    assert len(found) == n, (layer, whats, len(found), n)
    assert sum(p.area for p in found) == pytest.approx(area, rel=1e-3, abs=0.05), (layer, whats)


def test_every_waste_piece_the_files_leave_is_listed_with_its_count_and_area(case):
    name, out, m = case
    h = m["kerf_mm"] / 2
    sheet = box(*m["frame_mm"])
    hinge = next(e["name"] for e in m["layers"] if e["role"] == "hinge")
    (leaf_cut,) = [p for p in read_layer(out, hinge)[1]["CUT"]]
    leaf = leaf_cut.buffer(-h, join_style="mitre")
    squares = [p.buffer(-h, join_style="mitre") for p in read_layer(out, hinge)[1]["TEST"]]
    assert len(squares) == 2

    def in_leaf(p):
        return leaf.contains(p.representative_point())

    def in_test(p):
        return any(sq.contains(p.representative_point()) for sq in squares)

    for e in m["layers"]:
        n = e["name"]
        read = read_layer(out, n)
        holes = [(c, r) for layer, c, r in read[3] if layer == "REGISTRATION"]
        listed = [w for w in m["weeding"] if w["layer"] == n]
        if e["sheet"] in ("transfer_tape", "stiffener") and e["pieces"] == 0:
            assert listed == []  # nothing to cut: nothing to weed
            continue
        if e["sheet"] in ("panel_loose", "panel_stack"):
            paths, outlines = _paths(read, ("REGISTRATION", "TEST", "CUT", "FRAME"), h)
            got = _classify(_pieces(sheet, paths, h), outlines, holes, sheet.exterior)
            _check(got, m, n, "waste", "crease-band waste", within=in_leaf)
            _check(got, m, n, "waste", "test-square gap waste", within=in_test)
            assert [p for c, p in got if c == "waste" and not (in_leaf(p) or in_test(p))] == []  # no other chips
            _check(got, m, n, "disc", "registration hole discs")
            assert sum(c == "part" for c, _ in got) == e["pieces"] + 4  # the panels and the test panels
        elif e["sheet"] == "hinge":
            paths, outlines = _paths(read, ("REGISTRATION", "TEST", "CUT", "FRAME"), h)
            got = _classify(_pieces(sheet, paths, h), outlines, holes, sheet.exterior)
            assert [c for c, _ in got].count("waste") == 0 and [c for c, _ in got].count("part") == 3
            _check(got, m, n, "disc", "registration hole discs")
        elif e["sheet"] == "transfer_tape":
            corners = [ln for layer, ln in read[2] if layer == "ENGRAVE"]
            material = box(*union_all(corners).bounds) if e.get("patch_mm") else sheet
            paths, outlines = _paths(read, ("KISS",) if e.get("patch_mm") else ("REGISTRATION", "KISS", "FRAME"), h)
            got = _classify(_pieces(material, paths, h), outlines, holes, material.exterior)
            _check(got, m, n, "sheet", "adhesive round the pieces")
            assert sum(c == "waste" for c, _ in got) == _listed(m, n, "adhesive in the crease", "adhesive chips",
                                                                 "test-square adhesive")[0]
            assert sum(c == "part" for c, _ in got) == e["pieces"] + (0 if e.get("patch_mm") else 4)
        elif e["sheet"] == "liner_film":
            # the adhesive: parted by KISS; inside the leaf and a test square it tears off at their edges
            paths, _ = _paths(read, ("REGISTRATION", "KISS", "FRAME"), h)
            film = _pieces(sheet, paths, h)
            parts = union_all(leaf_pieces(out, n))
            band = [q for p in film for q in getattr(p.intersection(leaf), "geoms", [p.intersection(leaf)])
                    if q.geom_type == "Polygon" and q.area >= 0.01 and q.intersection(parts).area < 0.5 * q.area]
            n_band, a_band = _listed(m, n, "crease-band adhesive")
            assert len(band) == n_band and sum(q.area for q in band) == pytest.approx(a_band, rel=1e-3)
            # the top liner: parted by KISS and LINER
            paths, outlines = _paths(read, ("REGISTRATION", "KISS", "LINER", "FRAME"), h)
            liner_outlines = [p for p in read[1]["LINER"]]
            got = _classify(_pieces(sheet, paths, h), liner_outlines, holes, sheet.exterior)
            strips = [p for c, p in got if c in ("part", "waste") and in_leaf(p)]
            n_strips, a_strips = _listed(m, n, "liner strips", "liner bits")
            assert len(strips) == n_strips and sum(p.area for p in strips) == pytest.approx(a_strips, rel=1e-3)
            assert len([p for p in liner_outlines if in_leaf(p)]) == _listed(m, n, "liner strips")[0]
            _check(got, m, n, "sheet", "top liner round the strips")
        else:
            corners = [ln for layer, ln in read[2] if layer == "ENGRAVE"]
            material = box(*union_all(corners).bounds) if e.get("patch_mm") else sheet
            paths, outlines = _paths(read, ("CUT",) if e.get("patch_mm") else ("REGISTRATION", "CUT", "FRAME"), h)
            got = _classify(_pieces(material, paths, h), outlines, holes, material.exterior, outline_is_waste=True)
            _check(got, m, n, "waste", "waste slots round the strips")
            assert sum(c == "sheet" for c, _ in got) == 1  # the carrier with its strips, held by the tabs


def test_assembly_md_gives_the_manifest_list_and_each_step_it_names_is_where_that_waste_comes_off(case):
    _name, out, m = case
    text = (out / "assembly.md").read_text()
    table = text.split("## Weeding", 1)[1].split("\n## ", 1)[0]
    rows = re.findall(r"^\| `(\w+)` \| (.+?) \| (\d+) \| ([\d,.]+) \| (\d+) \|$", table, re.M)
    assert [(r[0], r[1], int(r[2]), int(r[4])) for r in rows] == [
        (w["layer"], w["waste"], w["pieces"], w["step"]) for w in m["weeding"]]
    steps = {int(k): t for k, t in re.findall(r"^(\d+)\. (.*)$", text, re.M)}
    for w in m["weeding"]:
        assert f"`{w['layer']}`" in steps[w["step"]] or f"`{w['layer']}.dxf`" in steps[w["step"]], w


def test_the_top_papers_crease_band_waste_comes_out_before_the_liner_strips_are_peeled(case):
    _name, out, m = case
    top = next(w for w in m["weeding"] if w["layer"] == "paper_top" and w["waste"].startswith("crease-band"))
    strips = next(w for w in m["weeding"] if w["layer"] == "adta" and w["waste"].startswith("liner strips"))
    assert top["step"] < strips["step"] and top["area_mm2"] > 1000
    bottom = next(w for w in m["weeding"] if w["layer"] == "paper_bottom" and w["waste"].startswith("crease-band"))
    assert bottom["step"] == max(w["step"] for w in m["weeding"])  # lifted out once the leaf is off the pins


def test_prototype_band_waste_as_cut_is_six_pieces_of_the_bottom_paper_and_one_of_the_top():
    # by a second route from the files' own numbers: at the written 0.1 mm kerf the bottom paper's band
    # waste falls apart where its pieces' paths run one kerf apart
    import tempfile
    from pathlib import Path

    from leaffab.cli import main

    with tempfile.TemporaryDirectory() as tmp:
        assert main(["cut", str(template_path("paper-prototype")), "-o", tmp, "--format", "dxf"]) == 0
        m = json.loads((Path(tmp) / "manifest.json").read_text())
    got = {(w["layer"], w["pieces"]) for w in m["weeding"] if w["waste"].startswith("crease-band waste")}
    assert got == {("paper_bottom", 6), ("paper_top", 1)}
    area = {w["layer"]: w["area_mm2"] for w in m["weeding"] if w["waste"].startswith("crease-band waste")}
    assert area["paper_bottom"] == pytest.approx(1135, abs=5) and area["paper_top"] == pytest.approx(2480, abs=5)


def test_pieces_left_finds_the_chips_a_file_leaves_where_it_does_leave_some():
    # Bars written as outlines, meeting at joints one kerf wide (burnt through), enclose three squares
    # of waste, inner sides 10, 0.3 and 0.15 mm; the beam takes kerf/2 = 0.05 mm off each side of
    # them, leaving chips of about 9.9^2 = 98.01 and 0.2^2 = 0.04 mm^2, and a 0.05 mm speck (about
    # 0.0025 mm^2) that is ash. The spot is round, so each chip keeps its four corners beyond the arcs
    # the spot draws round the bars' corners: h^2 (1 - pi/4) each.
    from leaffab.fabrication.weeding import pieces_left

    kerf, bars, holes = 0.1, [], []
    for x0, inner in ((5.0, 10.0), (25.0, 0.3), (35.0, 0.15)):
        a, b = x0 + 1.0, x0 + 1.0 + inner
        c, e = 6.0, 6.0 + inner
        bars += [box(x0, 5.0, a, e + 1.0), box(b, 5.0, b + 1.0, e + 1.0),
                 box(a + kerf, 5.0, b - kerf, c), box(a + kerf, e, b - kerf, e + 1.0)]
        holes.append(box(a, c, b, e))
    h = kerf / 2
    pieces = pieces_left(box(0.0, 0.0, 60.0, 30.0), bars, h)
    chips = sorted((p for p in pieces if any(sq.contains(p) for sq in holes)), key=lambda p: p.area)
    import math

    corners = 4 * h * h * (1 - math.pi / 4)
    assert [p.area for p in chips] == [pytest.approx(0.2 ** 2 + corners, abs=1e-4),
                                       pytest.approx(9.9 ** 2 + corners, abs=1e-4)]
    # each chip is its square taken in by half a kerf on every side, but for those corners
    for chip, sq in zip(chips, sorted(holes[:2], key=lambda q: q.area)):
        inset = sq.buffer(-h, join_style="mitre")
        assert inset.difference(chip).area < 1e-9 and chip.difference(inset).area == pytest.approx(corners, abs=1e-4)
