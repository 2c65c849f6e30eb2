"""`leaffab cut` on the paper prototype: every written file read back with real readers."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from scipy.optimize import brentq
from shapely import STRtree, union_all
from shapely.geometry import LineString
from shapely.ops import substring

from _cut_readback import cut_folder, leaf_pieces, pet_strips, read_layer
from leaffab.design import load_design
from leaffab.pattern.geometry import leaf_out_pattern
from leaffab.resources import template_path

LAYERS = ["paper_bottom", "vhb", "nylon", "adta", "paper_top", "pet_adhesive", "pet"]
SVG = "{http://www.w3.org/2000/svg}"
INK = "{http://www.inkscape.org/namespaces/inkscape}"


@pytest.fixture(scope="module")
def design():
    return load_design(template_path("paper-prototype"))


@pytest.fixture(scope="module")
def out(prototype_cut_folder):
    return prototype_cut_folder  # read only: one cut of the prototype for the session


@pytest.fixture(scope="module")
def manifest(out):
    return json.loads((out / "manifest.json").read_text())


@pytest.fixture(scope="module")
def dxf(out):
    """Every layer file read back in the stack's frame (a mirrored file mirrored back)."""
    return {name: read_layer(out, name) for name in LAYERS}


@pytest.fixture(scope="module")
def pieces(out):
    """The leaf's pieces of every layer as written (test squares left out)."""
    return {name: leaf_pieces(out, name) for name in LAYERS}


@pytest.fixture(scope="module")
def strips(out):
    """The PET strips as cut (they hang in their sheet by tabs, so CUT holds the waste around them)."""
    return pet_strips(out)


@pytest.fixture(scope="module")
def pattern():
    return leaf_out_pattern(5, 70.0, 30.0)


def crease_lines(pattern, roles=("main_inner", "main_outer", "sub", "boundary")):
    v = pattern.vertices_mm
    return [(r, LineString([v[a], v[b]])) for (a, b), r in zip(pattern.edges, pattern.edges_role) if r in roles]


def test_every_layer_file_is_written_with_manifest_and_assembly(out):
    names = {p.name for p in out.iterdir() if p.name != ".leaffab-files.json"}  # the build record
    assert names == {f"{n}.{ext}" for n in LAYERS for ext in ("dxf", "svg")} | {"manifest.json", "assembly.md"}


def test_dxf_files_audit_clean_r2010_in_mm(dxf, manifest):
    for name, (doc, *_rest) in dxf.items():
        auditor = doc.audit()
        assert not auditor.has_errors, (name, [str(e) for e in auditor.errors])
        assert doc.dxfversion == "AC1024"
        assert doc.header["$INSUNITS"] == 4 and doc.header["$MEASUREMENT"] == 1
        entry = next(e for e in manifest["layers"] if e["name"] == name)
        # adhesives are kiss cut (KISS), the papers, hinge and PET cut through (CUT)
        main = "KISS" if entry["role"] == "adhesive" else "CUT"
        wanted = {"REGISTRATION", main, "FRAME", "ENGRAVE"} | ({"LINER"} if name == "adta" else set())
        assert wanted <= {layer.dxf.name for layer in doc.layers} == set(entry["cut_kinds"]) | {"0", "Defpoints"}
        for e in doc.modelspace():
            assert e.dxf.hasattr("true_color"), (name, e.dxftype())


def test_every_cut_piece_is_a_valid_polygon_and_pieces_are_disjoint(dxf):
    for name, (_doc, polys, *_r) in dxf.items():
        pieces = polys["CUT"] + polys["KISS"]
        if name == "adta":
            continue  # its kiss cut is open (band edges only): leaf_pieces rebuilds its pieces
        assert pieces and all(p.is_valid and p.area > 0 for p in pieces), name
        tree = STRtree(pieces)
        pairs = [(i, j) for i, j in zip(*tree.query(pieces, predicate="intersects")) if i < j]
        assert pairs == [], name


def test_paper_layers_have_one_piece_per_panel(pieces, pattern):
    faces = pattern.panel_polygons()
    written = pieces
    for name in ("paper_bottom", "paper_top"):
        pieces = written[name]
        assert len(pieces) == 20
        owners = sorted(max(range(20), key=lambda k: p.intersection(faces[k]).area) for p in pieces)
        assert owners == list(range(20))


def test_adhesives_stay_inside_the_leaf_and_out_of_every_crease_band(dxf, pieces, pattern, manifest, design):
    outline = union_all(pattern.panel_polygons())
    half_kerf = manifest["kerf_mm"] / 2
    bands = {c["crease"]: c["band_half_width_mm"] for c in manifest["creases"]}
    paper_gaps = outline.difference(union_all([p.buffer(-half_kerf, join_style="mitre")
                                               for n in ("paper_bottom", "paper_top") for p in pieces[n]]))
    all_pieces = pieces
    for name in ("vhb", "adta"):
        pieces = all_pieces[name]
        assert len(pieces) == 20
        for p in pieces:
            assert outline.buffer(half_kerf + 1e-6).contains(p)
            assert p.intersection(paper_gaps).area < 1e-9
        # every crease band plus the inset is free of adhesive, measured from the crease line itself
        inset = design.fabrication.adhesive_inset_mm
        for (role, line), (label, h) in zip(crease_lines(pattern), bands.items()):
            assert label.startswith(role)
            # the compensated pieces reach kerf/2 into the band at its sides and ends
            inner = substring(line, half_kerf, line.length - half_kerf)
            band = inner.buffer(h + inset - half_kerf - 1e-4, cap_style="flat")  # manifest rounds to 1e-4
            assert sum(p.intersection(band).area for p in pieces) < 1e-5, (name, label)  # mitre tips


def test_adhesive_keeps_the_inset_from_every_gap_of_every_paper_layer_even_past_free_ends(pieces, pattern, manifest,
                                                                                          design):
    # Measured against each paper layer on its own (a gap of the top paper is bare even where the
    # bottom paper is whole), with the kerf offset taken back off both: past a free end the
    # paper's crease cut notches the panel corner, and no adhesive may lie there.
    outline = union_all(pattern.panel_polygons())
    h = manifest["kerf_mm"] / 2
    inset = design.fabrication.adhesive_inset_mm
    for paper in ("paper_bottom", "paper_top"):
        gaps = outline.difference(union_all([p.buffer(-h, join_style="mitre") for p in pieces[paper]]))
        for name in ("vhb", "adta"):
            glue = union_all([p.buffer(-h, join_style="mitre") for p in pieces[name]])
            assert glue.intersection(gaps).area < 1e-9, (name, paper)
            assert glue.distance(gaps) >= inset - 1e-4, (name, paper)


def test_liner_strips_cover_the_top_paper_cuts_inside_the_leaf(dxf, pieces, pattern, manifest):
    outline = union_all(pattern.panel_polygons())
    liner = union_all(dxf["adta"][1]["LINER"])
    half_kerf = manifest["kerf_mm"] / 2
    top_cuts = outline.buffer(-1.0).difference(union_all([p.buffer(-half_kerf, join_style="mitre")
                                                          for p in pieces["paper_top"]]))
    assert top_cuts.difference(liner).area < 1e-6


def test_one_nylon_piece_spans_every_crease(pieces, pattern):
    pieces = pieces["nylon"]
    assert len(pieces) == 1
    for _role, line in crease_lines(pattern):
        assert pieces[0].buffer(1e-6).contains(line)


def test_pet_strips_follow_the_perforation_rule_of_design_notes_section_6(dxf, strips, pattern, design, manifest):
    pet = design.pet
    alpha = math.pi / 5
    half_kerf = manifest["kerf_mm"] / 2
    fab = design.fabrication
    # docs/model.md §6 and §8, by hand. Near O the strip lies on the inside of the valley
    # main creases: it keeps t_pet tan(rho_M/2) from them (t_pet the PET's top face above the
    # nylon mid-plane), and it is bonded only outside its own band (top paper toothed there, outside
    # the mountain fold: d + side clearance) plus the adhesive inset. A point y across the
    # boundary at s along it is s sin(alpha) - y cos(alpha) from the main crease, so the bond at
    # y = h_B + inset starts at s0 = (r_M + (h_B + inset) cos(alpha)) / sin(alpha); at B the panels
    # widen again (obtuse corner), so the cover runs to L2.
    z = [0.0]
    for layer in design.layers:
        z.append(z[-1] + layer.thickness_mm)
    names = [layer.name for layer in design.layers]
    mid = (z[names.index("nylon")] + z[names.index("nylon") + 1]) / 2
    t_pet = z[names.index("pet") + 1] - mid
    main = next(c for c in manifest["creases"] if c["crease"] == "main_inner O-A1")
    rho_m = math.radians(main["valley_max_deg"] + fab.fold_margin_deg)
    r_m = max(pet.clearance_mm, t_pet * math.tan(rho_m / 2), main["gaps_mm"]["paper_top"] / 2)
    h_b = fab.comb.tooth_depth_mm + fab.comb.side_clearance_mm
    stop = (r_m + (h_b + fab.adhesive_inset_mm) * math.cos(alpha)) / math.sin(alpha)
    ell = 30.0 - stop
    m = math.floor(ell / (pet.cut_length_mm + pet.gap_mm))
    first = stop + (ell - (m * pet.cut_length_mm + (m - 1) * pet.gap_mm)) / 2
    expected = [(first + i * (pet.cut_length_mm + pet.gap_mm), first + i * (pet.cut_length_mm + pet.gap_mm)
                 + pet.cut_length_mm) for i in range(m)]
    cuts = [ln for layer, ln in dxf["pet"][2] if layer == "CUT"]
    boundary = [line for role, line in crease_lines(pattern, ("boundary",))]
    assert len(strips) == len(boundary) == 5
    assert len(cuts) == 5 * m
    for line in boundary:
        (strip,) = [s for s in strips if s.buffer(1e-6).intersects(line.interpolate(0.5, normalized=True))]
        covered = strip.buffer(-half_kerf, join_style="mitre").intersection(line)
        assert covered.length == pytest.approx(ell, abs=1e-4)
        on = sorted((line.project(c.boundary.geoms[0]), line.project(c.boundary.geoms[1]))
                    for c in cuts if c.distance(line) < 1e-6)
        got = [tuple(sorted(x)) for x in on]
        assert np.allclose(got, [(a + half_kerf, b - half_kerf) for a, b in expected], atol=1e-6)
    for entry in manifest["pet_creases"]:
        assert entry["covered_length_mm"] == pytest.approx(ell, abs=1e-4)
        assert entry["cuts"] == m
        assert entry["w_eff_mm"] == pytest.approx(ell - m * pet.cut_length_mm, abs=1e-4)


def test_pet_strips_keep_clearance_from_every_other_crease(strips, pattern, design, manifest):
    half_kerf = manifest["kerf_mm"] / 2
    for role, line in crease_lines(pattern):
        for s in strips:
            nominal = s.buffer(-half_kerf, join_style="mitre")
            if role == "boundary" and nominal.buffer(1e-6).intersects(line.interpolate(0.5, normalized=True)):
                continue
            assert nominal.distance(line) >= design.pet.clearance_mm - 1e-6


def test_each_pet_strip_lies_only_on_the_two_top_paper_panels_beside_its_crease(pieces, strips, manifest):
    # bonded to any third panel it would bridge (and lock) a neighbouring crease
    h = manifest["kerf_mm"] / 2
    panels = [p.buffer(-h, join_style="mitre") for p in pieces["paper_top"]]
    for strip in strips:
        nominal = strip.buffer(-h, join_style="mitre")
        under = [k for k, p in enumerate(panels) if nominal.intersection(p).area > 1e-6]
        assert len(under) == 2, under


def test_registration_holes_are_identical_on_every_layer_and_outside_the_part(dxf, pattern):
    outline = union_all(pattern.panel_polygons())
    holes = {name: sorted((round(c[0], 6), round(c[1], 6), round(r, 6)) for layer, c, r in d[3]
                          if layer == "REGISTRATION")
             for name, d in dxf.items()}
    first = holes["paper_bottom"]
    assert len(first) >= 3
    assert all(h == first for h in holes.values())
    for x, y, r in first:
        assert outline.distance(LineString([(x, y), (x, y)]).centroid) > r


def test_registration_holes_have_their_own_layer_sized_pin_plus_clearance_after_the_kerf(dxf, manifest, design):
    fab = design.fabrication
    # a hole is cut inside its path: the path radius is the hole radius less half the kerf
    want = (fab.pin_diameter_mm + fab.pin_clearance_mm) / 2 - manifest["kerf_mm"] / 2
    for name, (_doc, polys, _lines, circles, _texts) in dxf.items():
        pins = [r for layer, _c, r in circles if layer == "REGISTRATION"]
        assert len(pins) == 3 and all(r == pytest.approx(want, abs=1e-9) for r in pins), name
        assert [layer for layer, *_ in circles if layer != "REGISTRATION"] == [], name
        # the frame outline is alone on FRAME, so switching FRAME off never touches the pins
        assert len(polys["FRAME"]) == 1 and polys["REGISTRATION"] == [], name


def test_label_and_scale_square_are_engraved(dxf, design):
    for name, (_doc, polys, _lines, _circles, texts) in dxf.items():
        square = [p for p in polys["ENGRAVE"]]
        assert any(abs(p.area - 100.0) < 1e-9 for p in square), name
        label = " ".join(t for layer, t in texts if layer == "ENGRAVE")
        spec = next(s for s in design.layers if s.name == name)
        for part in (name, spec.material, f"{spec.thickness_mm:g} mm", design.name):
            assert part in label


def test_manifest_matches_the_written_geometry(manifest, pieces, strips, design):
    assert [entry["name"] for entry in manifest["layers"]] == LAYERS
    all_pieces = pieces
    for entry, spec in zip(manifest["layers"], design.layers):
        assert (entry["material"], entry["thickness_mm"], entry["role"]) == (spec.material, spec.thickness_mm, spec.role)
        assert entry["files"] == [f"{spec.name}.dxf", f"{spec.name}.svg"]
        pieces = strips if spec.role == "stiffener" else all_pieces[spec.name]
        assert entry["pieces"] == len(pieces)
        assert entry["bbox_mm"] == pytest.approx(list(union_all(pieces).bounds), abs=1e-3)


def _rho_main_closed(psi, alpha):
    # eq. (uni_cond) solved numerically: cos(psi) - tan(alpha) sin(psi) sin(r/2) = cos(r/2)
    return brentq(lambda r: math.cos(psi) - math.tan(alpha) * math.sin(psi) * math.sin(r / 2) - math.cos(r / 2),
                  1e-9, math.pi - 1e-9)


def test_comb_gaps_follow_the_thickness_rule_from_the_stable_states(manifest, design):
    alpha = math.pi / 5
    psi = math.radians(71.8) / 2  # boundary-only stiffness: minima at psi = +-rest/2 (docs/model.md §6)
    assert manifest["stable_psi_deg"] == pytest.approx([-35.9, 35.9], abs=1e-4)  # rounded to 1e-4
    rho_m = _rho_main_closed(psi, alpha)
    rho_s = 2 * math.atan(math.tan(rho_m / 2) / math.cos(alpha))
    margin = math.radians(design.fabrication.fold_margin_deg)
    t_top = 0.025 / 2 + 0.15 + 0.5   # nylon mid-plane to the top paper's top face
    t_bottom = 0.025 / 2 + 0.05 + 0.5
    clear = design.fabrication.comb.side_clearance_mm
    expect = {
        "main_inner": {"paper_top": 2 * t_top * math.tan((rho_m + margin) / 2), "paper_bottom": clear},
        "main_outer": {"paper_bottom": 2 * t_bottom * math.tan((rho_m + margin) / 2), "paper_top": clear},
        "sub": {"paper_top": 2 * t_top * math.tan((rho_s + margin) / 2), "paper_bottom": clear},
        "boundary": {"paper_bottom": 2 * t_bottom * math.tan((2 * psi + margin) / 2), "paper_top": clear},
    }
    for c in manifest["creases"]:
        role = c["crease"].split()[0]
        assert c["gaps_mm"] == pytest.approx(expect[role], abs=2e-4), c["crease"]


def test_written_comb_gap_across_a_column_is_the_rule_gap_less_the_kerf(pieces, manifest, pattern):
    kerf = manifest["kerf_mm"]
    entry = manifest["creases"][0]  # main_inner O-A1 on the +x axis: y across, x along
    assert entry["crease"] == "main_inner O-A1"
    all_pieces = pieces
    for layer in ("paper_top", "paper_bottom"):
        pieces = union_all(all_pieces[layer])
        widths = []
        for x in np.linspace(20.0, 60.0, 81):
            cross = LineString([(x, -8.0), (x, 8.0)]).difference(pieces)
            widths += [g.length for g in getattr(cross, "geoms", [cross]) if g.length > 1e-9]
        # a cross-section through a column's middle crosses exactly the rule's gap (less the kerf)
        assert any(abs(w - (entry["gaps_mm"][layer] - kerf)) < 1e-4 for w in widths), layer


def test_svg_files_are_sized_in_mm_with_one_inkscape_layer_per_dxf_layer(out, dxf):
    from _cut_readback import read_dxf

    for name in LAYERS:
        root = ET.parse(out / f"{name}.svg").getroot()
        w, h = root.get("width"), root.get("height")
        assert w.endswith("mm") and h.endswith("mm")
        vb = [float(v) for v in root.get("viewBox").split()]
        assert vb[:2] == [0, 0] and vb[2] == pytest.approx(float(w[:-2])) and vb[3] == pytest.approx(float(h[:-2]))
        groups = {g.get(f"{INK}label"): g for g in root.iter(f"{SVG}g") if g.get(f"{INK}groupmode") == "layer"}
        doc = dxf[name][0]
        assert set(groups) == {layer.dxf.name for layer in doc.layers} - {"0", "Defpoints"}
        colors = {"CUT": "#ff0000", "FRAME": "#0000ff", "ENGRAVE": "#000000", "LINER": "#00ff00",
                  "REGISTRATION": "#ff00ff", "KISS": "#ff8000", "TEST": "#00ffff", "WINDOW": "#ffff00"}
        for label, g in groups.items():
            assert g.get("stroke") == colors[label] and g.get("stroke-width") == "0.025"
        _doc, polys, lines, *_ = read_dxf(out / f"{name}.dxf")  # as written, in the same (maybe mirrored) frame
        for layer in ("CUT", "KISS"):
            if layer not in groups:
                continue
            assert len(groups[layer].findall(f"{SVG}polygon")) == len(polys[layer])
            assert (len(groups[layer].findall(f"{SVG}line")) + len(groups[layer].findall(f"{SVG}polyline"))
                    == len([1 for lay, _ in lines if lay == layer]))


def test_same_design_gives_byte_identical_files(tmp_path_factory, out):
    again = cut_folder(tmp_path_factory, template_path("paper-prototype"))
    for p in out.iterdir():
        assert (again / p.name).read_bytes() == p.read_bytes(), p.name


def test_assembly_lists_the_stacking_steps_in_order(out):
    text = (out / "assembly.md").read_text()
    build = text.index("## Build and cut the stack")
    # the bottom paper is the last loose sheet, before the stack is built on it in stack order
    assert text.index("Last loose sheet, `paper_bottom`") < build
    order = [text.index(f"{i}. `{n}`", build) for i, n in zip(range(10, 20), ["vhb", "nylon", "adta", "paper_top"])]
    order += [text.index(f"`{n}`: ", text.index("Peel the liner strips")) for n in ["pet_adhesive", "pet"]]
    assert order == sorted(order)
    assert "LINER" in text


@pytest.mark.parametrize("seeds", [("4", "5")])
def test_files_are_byte_identical_across_processes_with_different_hash_seeds(tmp_path, seeds):
    # Runs in one process share a string-hash seed, so set iteration order inside a writer
    # looks stable there; separate interpreters with different seeds expose it (seeds 4 and 5
    # gave two different CLASSES section orders in ezdxf's DXF output).
    import os
    import subprocess
    import sys

    outs = []
    for seed in seeds:
        out = tmp_path / f"seed{seed}"
        env = {**os.environ, "PYTHONHASHSEED": seed}
        subprocess.run([sys.executable, "-m", "leaffab", "cut", str(template_path("paper-prototype")), "-o", str(out)],
                       check=True, env=env, capture_output=True)
        outs.append(out)
    names = sorted(p.name for p in outs[0].iterdir())
    assert names == sorted(p.name for p in outs[1].iterdir())
    for name in names:
        assert (outs[0] / name).read_bytes() == (outs[1] / name).read_bytes(), name


def test_pet_strips_obey_the_main_creases_thickness_rule_and_hang_over_no_bare_nylon(out, dxf, strips, pattern,
                                                                                     manifest):
    # Read back from the DXF: near O each strip lies on the inside of the valley main creases, so it
    # keeps t tan(rho_M/2) from them, t = 0.9705 mm its top face above the nylon mid-plane (by hand
    # from the stack: 0.0125 + 0.15 + 0.5 + 0.058 + 0.25); and apart from its own crease band it lies
    # on top paper only.
    h = manifest["kerf_mm"] / 2
    main = next(c for c in manifest["creases"] if c["crease"] == "main_inner O-A1")
    keep = 0.9705 * math.tan(math.radians(main["valley_max_deg"] + 10.0) / 2)
    assert keep == pytest.approx(2.65, abs=0.01)
    strips = [s.buffer(-h, join_style="mitre") for s in strips]  # as cut, from their carrier sheet
    paper = union_all([p.buffer(-h, join_style="mitre") for p in dxf["paper_top"][1]["CUT"]])
    for role, line in crease_lines(pattern, ("main_inner",)):
        for s in strips:
            assert s.distance(line) >= keep - 1e-4
    bands = [c for c in manifest["creases"] if c["crease"].startswith("boundary")]
    for s in strips:
        (own,) = [line for role, line in crease_lines(pattern, ("boundary",))
                  if s.buffer(1e-6).intersects(line.interpolate(0.5, normalized=True))]
        band = own.buffer(bands[0]["band_half_width_mm"] + 1e-3, cap_style="flat")
        assert s.difference(paper).difference(band).area < 1e-6
    # its own adhesive: two pieces per strip, inside the strip, outside its crease band
    glue = [g.buffer(-h, join_style="mitre") for g in leaf_pieces(out, "pet_adhesive")]
    assert len(glue) == 2 * len(strips)
    for g in glue:
        assert any(s.buffer(1e-6).contains(g) for s in strips)
        assert min(g.distance(line) for role, line in crease_lines(pattern, ("boundary",))) >= \
            bands[0]["band_half_width_mm"] + 0.5 - 1e-4
