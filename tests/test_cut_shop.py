"""The shop side of `leaffab cut`: kiss cuts on their own layer in every format, the bed (turned
by 90 deg where only that fits, small loose layers on a patch), the LightBurn files' settings from
the design's [[laser]] tables and their cut planner preferences, and the PET bond check, each read
back from the written files."""

from __future__ import annotations

import json
import math
import re
import xml.etree.ElementTree as ET

import ezdxf
import pytest
from pypdf import PdfReader
from pypdf.generic import ContentStream
from shapely import affinity, union_all
from shapely.geometry import box

from _cut_readback import cut_folder, leaf_pieces, manifest_of, read_layer
from leaffab.design import load_design
from leaffab.resources import template_path
from test_fabrication_rules import _design, _write

SVG = "{http://www.w3.org/2000/svg}"
INK = "{http://www.inkscape.org/namespaces/inkscape}"
ORANGE = (255, 128, 0)


@pytest.fixture(scope="module")
def out(tmp_path_factory):
    return cut_folder(tmp_path_factory, template_path("paper-prototype"), "--format", "dxf,svg,pdf,lbrn2")


def _pdf_colours(path):
    reader = PdfReader(path, strict=True)
    colours, rgb = set(), None
    for operands, op in ContentStream(reader.pages[0].get_contents(), reader).operations:
        if op == b"RG":
            rgb = tuple(round(float(v) * 255) for v in operands)
        elif op in (b"S", b"s") and rgb is not None:
            colours.add(rgb)
    return colours


@pytest.mark.parametrize("layer", ["vhb", "adta", "pet_adhesive"])
def test_kiss_cuts_are_on_their_own_layer_in_every_format_in_a_colour_of_their_own(out, layer):
    design = load_design(template_path("paper-prototype"))
    material = next(s.material for s in design.layers if s.name == layer)
    doc = ezdxf.readfile(out / f"{layer}.dxf")
    kiss = doc.layers.get("KISS")
    assert kiss.rgb == ORANGE and kiss.dxf.color == 30
    assert "CUT" not in {ly.dxf.name for ly in doc.layers}  # nothing of an adhesive is cut through but holes and trim
    assert {e.dxf.layer for e in doc.modelspace()} >= {"KISS", "REGISTRATION", "FRAME"}
    groups = {g.get(f"{INK}label"): g for g in ET.parse(out / f"{layer}.svg").getroot().iter(f"{SVG}g")}
    assert groups["KISS"].get("stroke") == "#ff8000"
    assert ORANGE in _pdf_colours(out / f"{layer}.pdf")
    root = ET.parse(out / f"{layer}.lbrn2").getroot()
    cs = {c.find("name").get("Value"): c for c in root.findall("CutSetting")}
    # LightBurn: a layer of its own (palette 05, orange), with the design's kiss setting, not the through one
    assert cs["KISS"].find("index").get("Value") == "5"
    want, through = design.laser_setting(material, "kiss"), design.laser_setting(material, "through")
    got = (float(cs["KISS"].find("speed").get("Value")), float(cs["KISS"].find("maxPower").get("Value")))
    assert got == (want.speed_mm_s, want.power_pct) != (through.speed_mm_s, through.power_pct)
    # the holes go through the sheet, or through the carrier card a small layer's patch is taped on
    entry = next(e for e in manifest_of(out)["layers"] if e["name"] == layer)
    holes = design.laser_setting("construction paper" if entry.get("patch_mm") else material, "through")
    assert float(cs["REGISTRATION"].find("maxPower").get("Value")) == holes.power_pct


def test_the_manifest_says_which_cuts_go_through_and_which_leave_a_liner_whole(out):
    m = manifest_of(out)
    kinds = {e["name"]: e["cut_kinds"] for e in m["layers"]}
    assert {n: k["CUT"] for n, k in kinds.items() if "CUT" in k} == {
        "paper_bottom": "through", "nylon": "through", "paper_top": "through", "pet": "through"}
    assert {n: k["KISS"] for n, k in kinds.items() if "KISS" in k} == {
        "vhb": "kiss", "adta": "kiss", "pet_adhesive": "kiss"}
    assert kinds["adta"]["LINER"] == "liner"
    assert all(k["REGISTRATION"] == "through" for k in kinds.values())
    text = (out / "assembly.md").read_text()
    assert "`KISS` cuts the adhesive only" in text and "`LINER` cuts the top liner only" in text


def test_lightburn_files_carry_the_cut_planner_preferences_and_the_designs_own_laser_table(tmp_path):
    from leaffab.cli import main

    data = _design()
    data["laser"] = [{"material": "PET film", "kind": "through", "speed_mm_s": 7.5, "power_pct": 62.0, "passes": 2}]
    path = _write(tmp_path, data)
    assert main(["cut", str(path), "-o", str(tmp_path / "out"), "--format", "lbrn2"]) == 0
    root = ET.parse(tmp_path / "out" / "pet.lbrn2").getroot()
    prefs = {e.tag: e.get("Value") for e in root.find("UIPrefs")}
    # LightBurn's own preferences: order by layer first, then by shape priority; inner shapes first
    assert prefs["Optimize_ByLayer"] == "0" and prefs["Optimize_ByPriority"] == "1"
    assert prefs["Optimize_InnerToOuter"] == "1" and len(prefs) == 14
    assert [c.tag for c in root][:3] == ["VariableText", "UIPrefs", "CutSetting"]
    cs = {c.find("name").get("Value"): c for c in root.findall("CutSetting")}
    cut = cs["CUT"]
    assert [e.tag for e in cut] == ["index", "name", "minPower", "maxPower", "minPower2", "maxPower2", "speed",
                                    "numPasses", "priority"]  # the element order of LightBurn's own projects
    assert (cut.find("speed").get("Value"), cut.find("maxPower").get("Value"), cut.find("numPasses").get("Value")) \
        == ("7.5", "62", "2")
    # the PET's carrier card (REGISTRATION, WINDOW, FRAME) is cut with the card's setting, not the PET's
    card = load_design(path).laser_setting("construction paper", "through")
    assert float(cs["WINDOW"].find("speed").get("Value")) == card.speed_mm_s
    assert "starting points" in root.find("Notes").get("Notes")


def test_a_layer_given_twice_in_the_laser_table_is_refused_naming_it(tmp_path, capsys):
    from leaffab.cli import main

    data = _design()
    entry = {"material": "PET film", "kind": "through", "speed_mm_s": 7.5, "power_pct": 62.0}
    data["laser"] = [entry, dict(entry)]
    assert main(["cut", str(_write(tmp_path, data)), "-o", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("leaffab: error: ") and "[[laser]] #2" in err and "'PET film'" in err
    assert err.count("\n") == 1


N7 = {"pattern": {"n_cell": 7, "L1_mm": 100.0, "L2_mm": 45.0, "outer_length_mm": 70.0}}


def test_a_part_that_fits_the_bed_only_turned_is_turned_by_90_deg_and_says_so(tmp_path):
    from leaffab.cli import main

    data = _design()
    data["pattern"].update(N7["pattern"])
    data.pop("calibration")
    bed = tmp_path / "bed.toml"
    bed.write_text(_write(tmp_path, data).read_text())
    assert main(["cut", str(bed), "-o", str(tmp_path / "turned")]) == 0
    m = manifest_of(tmp_path / "turned")
    assert m["rotated_deg"] == 90
    x0, y0, x1, y1 = m["frame_mm"]
    assert x1 - x0 <= 610 and y1 - y0 <= 457
    assert "turned by 90 deg" in (tmp_path / "turned" / "assembly.md").read_text()
    # the same design on a bed large enough is cut as drawn; turned by 90 deg its pieces are the turned ones
    data["fabrication"]["sheet_mm"] = [1000.0, 1000.0]
    big = tmp_path / "big"
    big.mkdir()
    assert main(["cut", str(_write(big, data)), "-o", str(tmp_path / "drawn")]) == 0
    assert manifest_of(tmp_path / "drawn")["rotated_deg"] == 0
    for layer in ("paper_top", "vhb", "nylon"):
        drawn = union_all([affinity.rotate(p, 90, origin=(0, 0)) for p in leaf_pieces(tmp_path / "drawn", layer)])
        turned = union_all(leaf_pieces(tmp_path / "turned", layer))
        assert drawn.symmetric_difference(turned).area < 1e-2, layer  # the files hold 1e-6 mm
    # and it fits the pins: every file has the same holes in the stack's frame
    holes = {json.dumps(sorted(c for _l, c, _r in read_layer(tmp_path / "turned", e["name"])[3]), default=str)
             for e in m["layers"]}
    assert len({tuple(round(v, 5) for c in json.loads(h) for v in c) for h in holes}) == 1


def test_small_loose_layers_are_cut_from_a_patch_on_a_carrier_card_that_holds_the_holes(out):
    m = manifest_of(out)
    frame = box(*m["frame_mm"])
    for name in ("pet", "pet_adhesive"):
        e = next(x for x in m["layers"] if x["name"] == name)
        patch, window = box(*e["patch_mm"]), box(*e["carrier_window_mm"])
        assert patch.area < 0.05 * frame.area and patch.contains(window)
        _doc, polys, lines, circles, _t = read_layer(out, name)
        cuts = union_all([*polys["CUT"], *polys["KISS"], *[ln for layer, ln in lines if layer in ("CUT", "KISS")]])
        assert window.buffer(-1.0).contains(cuts)  # the beam reaches every cut through the window
        (opening,) = polys["WINDOW"]
        assert opening.symmetric_difference(window).area < 0.05  # the manifest rounds to 1e-4 mm
        assert sorted(layer for layer, *_ in circles) == ["REGISTRATION"] * 3  # the card carries the holes
        marks = union_all([ln for layer, ln in lines if layer == "ENGRAVE"])
        assert box(*marks.bounds).symmetric_difference(patch).area < 0.05  # where the patch goes
        assert e["mirrored"]  # the card goes on the stack turned over, the patch down
    # the strips are those of the layer: the PET patch holds all five
    assert len([p for p in leaf_pieces(out, "pet_adhesive")]) == 10


def test_pins_that_the_head_would_strike_are_refused_naming_the_key(tmp_path, capsys):
    from leaffab.cli import main

    data = _design(**{"fabrication.pin_height_mm": 7.0})
    assert main(["cut", str(_write(tmp_path, data)), "-o", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "[fabrication] pin_height_mm 7" in err and "head_clearance_mm 5" in err and err.count("\n") == 1
    # pins too short for the whole stack are a note: other pins are easily had
    data = _design(**{"fabrication.pin_height_mm": 1.5})
    (tmp_path / "short").mkdir()
    assert main(["cut", str(_write(tmp_path / "short", data)), "-o", str(tmp_path / "o2")]) == 0
    assert "leaffab: note: [fabrication] pin_height_mm 1.5" in capsys.readouterr().err


def test_the_pet_bond_check_by_hand(out):
    # docs/model.md §8: M = k |rho - rest| with k = kappa_per_width w_eff (§6) at the crease's largest departure
    # from rest on the designed path (its fold angle range with the 10 deg margin: 0 to -81.8 deg for the
    # boundary crease, rest -71.8 deg: the flat state, 71.8 deg away); the bond piece holds P A.
    from shapely.geometry import LineString

    from leaffab.fabrication.frames import vertex_name
    from leaffab.pattern.geometry import leaf_out_pattern

    m = manifest_of(out)
    design = load_design(template_path("paper-prototype"))
    glue = [p.buffer(-m["kerf_mm"] / 2, join_style="mitre") for p in leaf_pieces(out, "pet_adhesive")]
    pat = leaf_out_pattern(5, 70.0, 30.0)
    lines = {f"{r} {vertex_name(a)}-{vertex_name(b)}": LineString([pat.vertices_mm[a], pat.vertices_mm[b]])
             for (a, b), r in zip(pat.edges, pat.edges_role)}
    for bond, crease in zip(m["pet_bonds"], m["pet_creases"]):
        assert bond["crease"] == crease["crease"]
        k = design.boundary.kappa_per_width * crease["w_eff_mm"]
        assert bond["moment_Nmm"] == pytest.approx(k * math.radians(71.8), rel=1e-4)
        assert (bond["fold_deg"], bond["rest_deg"]) == (0.0, -71.8)
        # its two bond pieces are the two adhesive pieces nearest its crease line, read from the file
        mine = sorted(glue, key=lambda g: g.distance(lines[bond["crease"]]))[:2]
        assert bond["bond_area_mm2"] == pytest.approx(min(g.area for g in mine), rel=1e-3)
        assert bond["capacity_Nmm"] == pytest.approx(design.pet.bond_peel_N_per_mm * bond["bond_area_mm2"], rel=1e-4)
        assert bond["margin"] == pytest.approx(bond["capacity_Nmm"] / bond["moment_Nmm"], rel=1e-3)
        assert bond["holds"] == (bond["margin"] >= 1)
    text = (out / "assembly.md").read_text()
    section = text.split("## PET bonds", 1)[1]
    assert "bond_peel_N_per_mm` = 0.5 N/mm (the default, a GUESS" in section
    assert re.search(r"\| boundary O-B1 \| 0\.0 \| -71\.8 \| [\d.]+ \| [\d.]+ \| [\d.]+ \| [\d.]+", section)


def test_a_bond_margin_below_1_is_a_warning_to_test_a_coupon_naming_the_guess_and_the_prototype_that_held(
        tmp_path, capsys):
    # docs/model.md §8: the default peel strength is a GUESS, and with it the paper's own prototype, which
    # held through the paper's tests, gets a margin below 1: the cut goes ahead and says so, once
    from leaffab.cli import main

    def cut(name, **changes):
        (tmp_path / name).mkdir()
        code = main(["cut", str(_write(tmp_path / name, _design(**changes))), "-o", str(tmp_path / name / "o")])
        err = capsys.readouterr().err
        return code, [ln for ln in err.splitlines() if ln.startswith("leaffab: note: the PET bonds")], \
            tmp_path / name / "o"

    code, notes, o = cut("guess")
    assert code == 0  # not a refusal
    (note,) = notes
    m = manifest_of(o)
    # the claim that the prototype fails the check too, from the moment and area by hand (§5, §6, §8)
    design = load_design(template_path("paper-prototype"))
    margins = [0.5 * b["bond_area_mm2"] / (design.boundary.kappa_per_width * c["w_eff_mm"] * math.radians(71.8))
               for b, c in zip(m["pet_bonds"], m["pet_creases"])]
    assert min(margins) < 1
    assert f"hold only {min(margins):.2f} of the moment" in note
    for words in ("[pet] bond_peel_N_per_mm = 0.5 N/mm is a GUESS (no data-sheet peel value was found",
                  "the paper's prototype (templates/paper-prototype.toml) gets a margin below 1 too, yet it held",
                  "a margin below 1 is a warning to test a coupon (leaffab coupon", "not a refusal"):
        assert words in note
        assert words in (o / "assembly.md").read_text().split("## PET bonds", 1)[1]
    # a value the user entered is theirs: still a warning when the margin is below 1, no word of a guess
    code, (note,), o = cut("mine", **{"pet.bond_peel_N_per_mm": 0.52})
    assert code == 0
    assert "0.52 N/mm is your value; a margin below 1 is a warning to test a coupon" in note
    assert "GUESS" not in note and "prototype" not in note
    # and a margin of 1 or more says nothing
    code, notes, o = cut("enough", **{"pet.bond_peel_N_per_mm": 0.6 / min(margins)})  # margin 1.2
    assert code == 0 and notes == []
    assert "warning to test a coupon" not in (o / "assembly.md").read_text()


def test_the_templates_adhesive_notes_do_not_call_pet_a_low_surface_energy_plastic():
    text = template_path("paper-prototype").read_text()
    assert "such as PET" not in text
    assert "PET is not a low-surface-energy plastic" in text and "polypropylene" in text


def test_init_templates_leave_the_outer_crease_to_follow_l1(tmp_path, run_cli):
    import tomllib

    out = tmp_path / "mine.toml"
    assert run_cli("init", out)[0] == 0
    data = tomllib.loads(out.read_text())
    assert "outer_length_mm" not in data["pattern"]
    text = out.read_text().replace("L1_mm = 70.0", "L1_mm = 90.0")
    out.write_text(text)
    assert load_design(out).pattern.outer_length_mm == 90.0
