"""assembly.md as a person follows it at the laser: every loose sheet cut before the stack is
built on one board, removable pins whose height is stated against the head, every step naming its
file, laser layers, face up and liner; the test cut before the first cut on the stack; liner strips
a person can peel; and a bonding step for whatever adhesive the stack puts under the PET."""

from __future__ import annotations

import re

import pytest
from shapely import union_all
from shapely.geometry import LineString, box

from _cut_readback import cut_folder, leaf_pieces, manifest_of, read_dxf, read_layer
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
    return manifest_of(out)


def _steps(text):
    """{number: text} of the numbered steps."""
    return {int(m.group(1)): m.group(2) for m in re.finditer(r"^(\d+)\. (.*)$", text, re.M)}


def _step(text, needle):
    (line,) = [t for t in _steps(text).values() if needle in t]
    return line


def _number(text, needle):
    (n,) = [k for k, t in _steps(text).items() if needle in t]
    return n


def _section(text, head):
    return text.split(head, 1)[1].split("\n## ", 1)[0]


def test_every_loose_sheet_is_cut_before_the_stack_is_built_and_the_bottom_paper_last(text, manifest):
    loose = _section(text, "## Cut the loose sheets")
    build = _section(text, "## Build and cut the stack")
    names = [e["name"] for e in manifest["layers"]]
    loose_steps = [int(n) for n in re.findall(r"^(\d+)\. ", loose, re.M)]
    build_steps = [int(n) for n in re.findall(r"^(\d+)\. ", build, re.M)]
    assert max(loose_steps) < min(build_steps)
    # one loose step per layer, in stack order with the bottom paper moved last
    order = [next(n for n in names if f"`{n}` (`{n}.dxf`" in t or f"`{n}` (`{n}.dxf`," in t)
             for t in (_steps(text)[k] for k in loose_steps)]
    assert order == names[1:] + names[:1]
    assert "stays on the board" in loose and "Push the three pins through its holes" in _steps(text)[max(loose_steps)]
    # nothing in the stack section pulls the pins or cuts a sheet that is not on the stack
    assert "Pull the pins" not in build and "bare board" not in build


def test_pins_are_removable_and_their_height_is_stated_against_the_head_clearance(text, manifest):
    jig = _section(text, "## The pin jig")
    p = manifest["pins"]
    assert "removable" in jig and "glue" not in jig
    assert f"They stand {p['pin_height_mm']:g} mm above the board" in jig
    stated = re.search(r"above all that goes on them \(([\d.]+) mm.*?, and ([\d.]+) mm below the laser head", jig)
    assert float(stated.group(1)) == pytest.approx(p["top_of_sheets_mm"], abs=0.006)
    assert float(stated.group(2)) == pytest.approx(p["head_gap_mm"], abs=0.006)
    # by hand: the heights above the board of what goes on the pins and of the first cut on the stack
    thickness = [e["thickness_mm"] for e in manifest["layers"]]
    assert p["top_of_sheets_mm"] == pytest.approx(sum(thickness) + thickness[0], abs=1e-9)  # + the carrier card
    assert p["lowest_cut_mm"] == pytest.approx(sum(thickness[:5]), abs=1e-9)  # the stack up to paper_top
    assert p["head_gap_mm"] == pytest.approx(p["lowest_cut_mm"] + p["head_clearance_mm"] - p["pin_height_mm"])
    # the board's holes come from a file that is not mirrored
    board = re.search(r"`REGISTRATION` layer of `(\w+)\.dxf`", jig).group(1)
    assert not next(e for e in manifest["layers"] if e["name"] == board)["mirrored"]


def test_every_step_at_the_laser_names_its_file_laser_layers_face_and_liner(text, manifest):
    steps = _steps(text)
    for e in manifest["layers"]:
        n = e["name"]
        (loose,) = [t for t in steps.values() if t.startswith((f"`{n}` (`{n}.dxf`", f"Last loose sheet, `{n}`"))]
        assert f"`{n}.dxf`" in loose
        for layer in e["laser_layers"]["loose"]:
            assert f"`{layer}`" in loose, (n, layer)
        assert e["face_up"].split(" (")[0] in loose or "patch" in loose, n
        if e["role"] == "adhesive":
            assert "liner" in loose, n
    # on the stack: which laser layers run and which are off
    for needle in ("Cut `paper_top` on the stack", "Cut the leaf free on the stack"):
        step = _step(text, needle)
        assert "`CUT`" in step and "`REGISTRATION`" in step and "`FRAME`" in step and "off" in step


def test_face_down_sheets_have_mirrored_files_whose_holes_fit_the_pins_once_turned_over(out, manifest):
    def flat(circles):
        return [v for _l, c, _r in sorted(circles, key=lambda t: t[1]) for v in c]

    holes = flat(read_dxf(out / "paper_bottom.dxf")[3])
    for e in manifest["layers"]:
        raw = flat(read_dxf(out / f"{e['name']}.dxf")[3])
        turned = flat(read_layer(out, e["name"])[3])
        assert turned == pytest.approx(holes, abs=2e-6)  # the files hold 1e-6 mm
        # a turned sheet's holes fit only when its file is mirrored: three holes at three corners
        assert (raw != pytest.approx(holes, abs=1e-3)) == e["mirrored"], e["name"]
    assert {e["name"] for e in manifest["layers"] if e["mirrored"]} == {"vhb", "pet_adhesive", "pet"}


def test_the_test_cut_comes_before_the_first_cut_on_the_stack_on_a_square_of_the_same_stack(out, text, manifest):
    test, first = _number(text, "Test cut, before the first cut"), _number(text, "Cut `paper_top` on the stack")
    assert test == first - 1 and "run only `TEST` of `paper_top.dxf`" in _steps(text)[test]
    squares = [box(*b) for b in manifest["test_squares_mm"]]
    assert len(squares) == 2
    frame = box(*manifest["frame_mm"])
    leaf = union_all(leaf_out_pattern(5, 70.0, 30.0).panel_polygons())
    for sq in squares:
        assert frame.contains(sq) and sq.distance(leaf) > 1.0
    # every layer of the stack but the PET's own brings its share of the squares, so the square is the stack
    for e in manifest["layers"]:
        _doc, polys, lines, circles, _t = read_layer(out, e["name"])
        inside = [p for ps in polys.values() for p in ps if any(sq.buffer(0.5).contains(p) for sq in squares)]
        inside += [ln for _l, ln in lines if any(sq.buffer(0.5).contains(ln) for sq in squares)]
        assert bool(inside) == (e["role"] not in ("stiffener",) and e["name"] != "pet_adhesive"), e["name"]
    # on the stack the top paper's first square is on TEST, alone; the second is cut with the leaf
    _doc, polys, *_ = read_dxf(out / "paper_top.dxf")
    assert {sq.contains(p.buffer(-0.06)) for p in polys["TEST"] for sq in squares[:1]} == {True}
    assert sum(squares[1].buffer(0.5).contains(p) for p in polys["CUT"]) == 2


def test_the_adta_band_waste_lies_wholly_under_its_liner_strips(out, manifest):
    # so none of it is bared when the top liner comes off, and none glues the top paper in a band
    from leaffab.design import load_design

    inset = load_design(template_path("paper-prototype")).fabrication.adhesive_inset_mm
    h = manifest["kerf_mm"] / 2
    _doc, polys, *_ = read_dxf(out / "adta.dxf")
    leaf = union_all(leaf_out_pattern(5, 70.0, 30.0).panel_polygons())
    pieces = union_all([p.buffer(-h, join_style="mitre") for p in leaf_pieces(out, "adta")])
    liner = union_all([p.buffer(-h, join_style="mitre") for p in polys["LINER"]])
    rim = leaf.difference(leaf.buffer(-inset, join_style="mitre"))  # the free-edge inset, outside every band
    band_waste = leaf.difference(pieces).difference(rim)
    assert band_waste.area > 1000
    assert band_waste.difference(liner).area < 1.0  # corner specks where bands meet the rim


def test_the_liner_film_pieces_stay_joined_to_the_film_round_the_leaf(out, manifest):
    # Its kiss cut runs along the band edges only: cut along it (with the registration holes and
    # the frame), the adhesive film is one piece with every panel's adhesive in it, so the film holds
    # together when its bottom liner comes off; only the bands' adhesive, inside the leaf, is parted
    # from it, and it tears off at the leaf's edge.
    h = manifest["kerf_mm"] / 2
    _doc, polys, lines, circles, _t = read_dxf(out / "adta.dxf")
    (frame,) = polys["FRAME"]
    cuts = [ln.buffer(h) for layer, ln in lines if layer == "KISS"] + [frame.exterior.buffer(h)]
    cuts += [LineString(box(c[0] - r, c[1] - r, c[0] + r, c[1] + r).exterior.coords).buffer(h) for _l, c, r in circles]
    film = box(*frame.bounds).difference(union_all(cuts))
    parts = [p for p in getattr(film, "geoms", [film]) if p.area > 1.0]
    biggest = max(parts, key=lambda p: p.area)
    for piece in leaf_pieces(out, "adta"):
        assert biggest.contains(piece.buffer(-h - 1e-3).representative_point())


def test_the_liner_is_one_peelable_strip_per_crease_and_assembly_counts_them(out, text, manifest):
    _doc, polys, *_ = read_dxf(out / "adta.dxf")
    squares = [box(*b).buffer(0.5) for b in manifest["test_squares_mm"]]
    liner = [p for p in polys["LINER"] if not any(sq.contains(p) for sq in squares)]
    p = leaf_out_pattern(5, 70.0, 30.0)
    v = p.vertices_mm
    creases = [LineString([v[a], v[b]]) for (a, b), r in zip(p.edges, p.edges_role) if r != "free"]
    leaf = union_all(p.panel_polygons()).area
    assert len(liner) == len(creases) == 25 and len(polys["LINER"]) == 27  # and one per test square
    # each strip holds the middle of exactly one crease and no other: it peels lengthwise along it
    for piece in liner:
        held = [c for c in creases if piece.contains(c.interpolate(0.5, normalized=True))]
        assert len(held) == 1
        assert len(piece.interiors) == 0 and piece.area < 0.05 * leaf
    assert next(e for e in manifest["layers"] if e["name"] == "adta")["liner_pieces"] == len(liner)
    strips = _step(text, "Peel the liner strips of `adta` one by one")
    assert f"liner strips along the creases: {len(liner)} pieces" in strips


def test_vhb_waste_comes_off_before_the_transfer_and_the_adta_band_adhesive_with_its_strips(text):
    vhb = _step(text, "`vhb`: weed it before the transfer")
    assert vhb.index("weed it before the transfer") < vhb.index("Turn the sheet over")
    assert _number(text, "`vhb`: weed it before") < _number(text, "`nylon`: lay the film")
    adta = _step(text, "Peel the liner strips of `adta`")
    assert "crease-band adhesive under the strips: 1 piece" in adta
    assert _number(text, "Lift the `paper_top` crease-band waste out") < _number(text, "Peel the liner strips")


def test_pet_strips_are_carried_by_tabs_and_snipped_after_bonding(text, manifest):
    tabs = next(e for e in manifest["layers"] if e["name"] == "pet")["tabs"]
    cut = _step(text, "`pet` (`pet.dxf`")
    assert f"by {tabs} tabs" in cut and "perforation cuts first" in cut
    lay = _step(text, "`pet`: lay the card on the pins")
    assert f"cut the {tabs} tabs" in lay and "tab_snip_lines_mm" in lay


def test_an_adhesive_layer_under_the_pet_gets_its_own_bonding_step(tmp_path):
    from leaffab.cli import main

    data = _design()
    pet = data["layers"].pop()
    data["layers"].pop()  # the template's own pet_adhesive
    data["layers"] += [{"name": "pet_glue", "material": "adhesive transfer tape", "thickness_mm": 0.05,
                        "role": "adhesive"}, pet]
    path = _write(tmp_path, data)
    assert main(["cut", str(path), "-o", str(tmp_path / "out")]) == 0
    text = (tmp_path / "out" / "assembly.md").read_text()
    assert "KISS" in _step(text, "`pet_glue` (`pet_glue.dxf`")
    assert "bonds through the `pet_glue` pieces laid for it" in _step(text, "`pet`: lay the")
    steps = _steps(text)
    build = [k for k in steps if k >= _number(text, "`vhb`: weed")]
    order = [next(k for k in build if steps[k].startswith(f"`{n}`")) for n in ("vhb", "nylon", "adta", "pet_glue", "pet")]
    assert order == sorted(order)


def test_a_layer_with_nothing_to_cut_is_left_out_not_counted_as_zero_pieces(tmp_path_factory):
    out = cut_folder(tmp_path_factory, template_path("theory-identical-kappa"))
    text = (out / "assembly.md").read_text()
    assert "0 adhesive pieces" not in text and "0 strips" not in text and "0 tabs" not in text
    for n in ("pet_adhesive", "pet"):
        assert "nothing to cut in this design" in _step(text, f"`{n}` (`{n}.dxf`")
        assert not [w for w in manifest_of(out)["weeding"] if w["layer"] == n]
