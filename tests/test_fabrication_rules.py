"""The thickness rule against an independent rigid-rotation check, and the errors a user sees."""

from __future__ import annotations

import math
import re
import tomllib

import pytest

from leaffab.cli import main
from leaffab.design import design_from_dict
from leaffab.design.model import LayerSpec
from leaffab.errors import LeaffabError
from leaffab.fabrication.collision import check_crease
from leaffab.fabrication.gaps import thickness_gap_mm
from leaffab.fabrication.stack import StackLayer
from leaffab.resources import template_path


def _slab(name, z0, z1):
    return StackLayer(LayerSpec(name, "paper", z1 - z0, "panel"), 0, z0, z1)


@pytest.mark.parametrize("rho_deg", [30.0, 90.0, 140.0, 170.0])
def test_gap_of_the_thickness_rule_is_exactly_where_rigid_panels_first_touch(rho_deg):
    top = _slab("top", 0.1, 0.6)
    rho = math.radians(rho_deg)
    gap = thickness_gap_mm(0.6, rho)
    check_crease(label="c", layers=[top], gaps={"top": gap}, depth_mm=1.5, adhesive_edge_mm=gap + 5,
                 valley_rad=rho, mountain_rad=0.0)
    with pytest.raises(LeaffabError, match="crease c, layer top"):
        check_crease(label="c", layers=[top], gaps={"top": gap * 0.97}, depth_mm=1.5, adhesive_edge_mm=gap + 5,
                     valley_rad=rho, mountain_rad=0.0)


def test_layer_outside_the_fold_never_collides_with_only_clearance():
    bottom = _slab("bottom", -0.6, -0.1)
    check_crease(label="c", layers=[bottom], gaps={"bottom": 0.2}, depth_mm=1.5, adhesive_edge_mm=5,
                 valley_rad=math.radians(175), mountain_rad=0.0)


def _design(**changes):
    data = tomllib.loads(template_path("paper-prototype").read_text())
    for dotted, value in changes.items():
        node = data
        *path, key = dotted.split(".")
        for p in path:
            node = node[p]
        node[key] = value
    return data


def _write(tmp_path, data):
    lines = []

    def emit(prefix, table):
        scalars = {k: v for k, v in table.items() if not isinstance(v, (dict, list)) or
                   (isinstance(v, list) and not (v and isinstance(v[0], dict)))}
        if prefix:
            lines.append(f"[{prefix}]")
        for k, v in scalars.items():
            lines.append(f"{k} = {_toml(v)}")
        for k, v in table.items():
            if isinstance(v, dict):
                emit(f"{prefix}.{k}" if prefix else k, v)
            elif isinstance(v, list) and v and isinstance(v[0], dict):
                for item in v:
                    lines.append(f"[[{k}]]")
                    lines.extend(f"{a} = {_toml(b)}" for a, b in item.items())

    emit("", data)
    p = tmp_path / "d.toml"
    p.write_text("\n".join(lines) + "\n")
    return p


def _toml(v):
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, list):
        return "[" + ", ".join(_toml(x) for x in v) + "]"
    return repr(v)


def _cut_error(tmp_path, capsys, data, *extra):
    path = _write(tmp_path, data)
    code = main(["cut", str(path), "-o", str(tmp_path / "out"), *extra])
    err = capsys.readouterr().err
    assert code == 2 and err.startswith("leaffab: error: ") and err.count("\n") == 1, err
    assert not (tmp_path / "out").exists()
    return err


def test_fold_beyond_180_deg_names_crease_and_layer(tmp_path, capsys):
    err = _cut_error(tmp_path, capsys, _design(**{"fabrication.fold_margin_deg": 60.0}))
    assert "crease main_inner O-A1, layer paper_top" in err and "189.8 deg >= 180 deg" in err


def test_thicker_top_paper_gets_a_wider_set_back_and_still_cuts(tmp_path):
    # With teeth on every layer a 1.2 mm top paper collided across the hinge; inside the valley
    # folds it is now set back by t tan(rho_max/2) instead, t its far face above the hinge plane.
    data = _design()
    data["layers"][4]["thickness_mm"] = 1.2
    out = tmp_path / "out"
    assert main(["cut", str(_write(tmp_path, data)), "-o", str(out)]) == 0
    import json

    crease = json.loads((out / "manifest.json").read_text())["creases"][0]
    t = 0.025 / 2 + 0.15 + 1.2
    rho = math.radians(crease["valley_max_deg"] + 10.0)
    assert crease["crease"] == "main_inner O-A1"
    assert crease["gaps_mm"]["paper_top"] == pytest.approx(2 * t * math.tan(rho / 2), abs=1e-3)


def test_kerf_wider_than_a_feature_names_kerf_and_feature(tmp_path, capsys):
    err = _cut_error(tmp_path, capsys, _design(), "--kerf", "0.25")
    assert "kerf_mm 0.25" in err and "side_clearance_mm" in err


def test_too_small_sheet_names_the_bed_needed_in_both_orientations(tmp_path, capsys):
    err = _cut_error(tmp_path, capsys, _design(**{"fabrication.sheet_mm": [300.0, 300.0]}))
    assert "sheet_mm [300, 300]" in err and "needs a bed of at least 337.5 x 368.4 mm" in err
    # turned by 90 deg the label band runs along the other side: the frame is not merely transposed
    turned = re.search(r"or ([\d.]+) x ([\d.]+) mm turned by 90 deg", err)
    assert turned and float(turned.group(1)) > 300 and float(turned.group(2)) > 300


def test_layer_name_of_another_output_is_refused(tmp_path, capsys):
    data = _design()
    data["layers"][0]["name"] = "manifest"
    err = _cut_error(tmp_path, capsys, data)
    assert "'manifest'" in err and "reserved" in err


def test_unknown_format_is_refused(tmp_path, capsys):
    err = _cut_error(tmp_path, capsys, _design(), "--format", "dxf,eps")
    assert "--format dxf,eps" in err


def test_crease_too_short_for_two_teeth_is_cut_plain_instead_of_refused(tmp_path):
    # 12 mm pitch: the sub creases' clear stretch (about 20 mm between the bands at A and the free
    # edge) holds one column, not two; they get no teeth (a plain gap on every layer), the
    # 70 mm main creases keep theirs.
    import json

    out = tmp_path / "out"
    data = _design(**{"fabrication.comb.tooth_pitch_mm": 12.0})
    assert main(["cut", str(_write(tmp_path, data)), "-o", str(out)]) == 0
    teeth = {c["crease"]: c["teeth"] for c in json.loads((out / "manifest.json").read_text())["creases"]}
    assert teeth["sub A1-D1"] == 0 and teeth["main_inner O-A1"] > 0


def test_cut_writes_only_the_requested_format(tmp_path):
    assert main(["cut", str(template_path("paper-prototype")), "-o", str(tmp_path), "--format", "svg"]) == 0
    assert sorted(p.suffix for p in tmp_path.iterdir() if p.name != ".leaffab-files.json") == [".json", ".md"] + [".svg"] * 7


def test_the_cut_files_of_build_are_those_of_cut(bundled_build, prototype_cut_folder):
    # one laminate: build writes byte for byte what `leaffab cut` writes for the same design
    r, out = bundled_build
    assert r.returncode == 0, r.stderr
    cut = sorted(p.name for p in prototype_cut_folder.iterdir() if not p.name.startswith("."))
    assert {"manifest.json", "assembly.md", "paper_top.dxf", "pet.svg"} <= set(cut)
    for name in cut:
        assert (out / name).read_bytes() == (prototype_cut_folder / name).read_bytes(), name


def test_design_without_pet_creases_still_cuts_every_layer(tmp_path):
    d = design_from_dict(_design(**{"pet.creases": []}))
    from leaffab.asbuilt import fabricate
    from leaffab.fabrication.cutset import cut_outputs

    out = cut_outputs(d, fab=fabricate(d), formats=("dxf",))
    assert "pet.dxf" in out and b"LWPOLYLINE" in out["paper_top.dxf"]


def test_overlapping_pet_strips_are_named_as_such_not_blamed_on_the_kerf(tmp_path, capsys):
    # PET on main_inner and boundary: the strips on O-A1 and O-B5 both fill the 36 deg sector
    # between those creases near O, 4 mm either side of their lines, so they overlap in the
    # design itself; with no kerf at all the error used to read "narrower than the kerf".
    err = _cut_error(tmp_path, capsys, _design(**{"pet.creases": ["boundary", "main_inner"]}), "--kerf", "0")
    assert "[pet] strip_width_mm 8" in err and "overlap" in err and "kerf" not in err
    assert "main_inner O-A1" in err and "boundary O-B5" in err


def test_pet_creases_without_a_stiffener_layer_are_refused(tmp_path, capsys):
    # [pet].creases = ["boundary"] feeds the PET stiffness into the prediction; a stack without
    # a PET layer used to cut silently with no strips at all.
    data = _design()
    data["layers"] = [layer for layer in data["layers"] if layer["role"] != "stiffener"]
    err = _cut_error(tmp_path, capsys, data)
    assert "[[layers]]" in err and "stiffener" in err and "[pet].creases lists boundary" in err


def test_stack_without_pet_layer_cuts_when_no_crease_carries_pet(tmp_path):
    data = _design(**{"pet.creases": []})
    data["layers"] = [layer for layer in data["layers"] if layer["role"] != "stiffener"]
    assert main(["cut", str(_write(tmp_path, data)), "-o", str(tmp_path / "out")]) == 0
    assert not (tmp_path / "out" / "pet.dxf").exists() and (tmp_path / "out" / "paper_top.dxf").exists()


def test_wide_pet_strip_is_trimmed_off_the_neighbouring_crease_teeth_not_refused(tmp_path):
    # A 14 mm strip (7 mm either side) used to reach over main_inner O-A1's teeth about 11 mm from O
    # (11 sin 36 - 1.5 cos 36 = 5.3 mm from the boundary line). The strip now keeps out of the whole
    # cut of the paper it lies on (tooth depth + gap), so it lies on its own two panels only.
    # (pet.dxf's CUT layer holds the carrier's waste slots; the strips are rebuilt from the sheet
    # less the slots, cut at the tab snip lines of the manifest.)
    from _cut_readback import pet_strips, read_dxf

    out = tmp_path / "out"
    assert main(["cut", str(_write(tmp_path, _design(**{"pet.strip_width_mm": 14.0}))), "-o", str(out),
                 "--kerf", "0"]) == 0
    panels = read_dxf(out / "paper_top.dxf")[1]["CUT"]
    strips = pet_strips(out)
    assert len(strips) == 5
    for strip in strips:
        assert sum(strip.intersection(p).area > 1e-6 for p in panels) == 2
