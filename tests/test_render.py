"""``leaffab render OUTDIR``: a user's own layer files drawn to PNG, checked against the DXF files
read back by ezdxf and the pictures opened by Pillow."""

import json

import numpy as np
import pytest


@pytest.fixture(scope="module")
def own_cut(tmp_path_factory):
    """A design of the user's own (six cells, longer creases), cut as DXF and SVG."""
    from leaffab.cli import main

    folder = tmp_path_factory.mktemp("own")
    design = folder / "six.toml"
    design.write_text("[design]\nname = \"six\"\n[pattern]\nn_cell = 6\nL1_mm = 80.0\nL2_mm = 32.0\n")
    assert main(["cut", str(design), "-o", str(folder / "cut")]) == 0
    return folder / "cut"


def test_render_draws_every_layer_file_of_the_folder_in_manifest_order(own_cut, tmp_path, run_cli):
    import ezdxf
    from ezdxf import bbox
    from PIL import Image

    code, out, err = run_cli("render", own_cut, "-o", tmp_path / "png", "--width", "400")
    assert code == 0, err
    manifest = json.loads((own_cut / "manifest.json").read_text())
    layers = [layer["name"] for layer in manifest["layers"]]
    assert out.split() == [str(tmp_path / "png" / f"{name}.png") for name in layers]
    for name in layers:
        img = Image.open(tmp_path / "png" / f"{name}.png")
        extents = bbox.extents(ezdxf.readfile(own_cut / f"{name}.dxf").modelspace())
        w, h = extents.size.x, extents.size.y
        assert img.size[0] == 400
        assert img.size[1] == pytest.approx(400 * h / w, abs=3)  # the drawing's own proportions
        rgb = np.asarray(img.convert("RGBA").convert("RGB")).astype(int)
        # the cutting lines (CUT; KISS and LINER for an adhesive cut on its liner, where the liner's
        # lines may cover the kiss cut's) are drawn in their DXF layer's colour
        doc = ezdxf.readfile(own_cut / f"{name}.dxf")
        cutting = [la for la in ("CUT", "KISS", "LINER") if any(e.dxf.layer == la for e in doc.modelspace())]
        assert cutting, name
        shown = []
        for la in cutting:
            colour = np.array(ezdxf.colors.aci2rgb(doc.layers.get(la).dxf.color))
            # an antialiased line is its colour blended with the white sheet: 255 - pixel is a
            # multiple of 255 - colour
            ink, want = 255 - rgb, 255 - colour
            size = np.linalg.norm(ink, axis=-1)
            cos = (ink @ want) / np.maximum(size * np.linalg.norm(want), 1e-9)
            shown.append(int(((cos > 0.97) & (size > 60)).sum()))
        assert max(shown) > 50 and (shown[0] > 50 or cutting[0] != "CUT"), (name, cutting, shown)


def test_render_of_a_users_design_is_not_the_prototypes_picture(own_cut, tmp_path, run_cli):
    from leaffab.resources import template_path

    assert run_cli("cut", template_path("paper-prototype"), "-o", tmp_path / "proto")[0] == 0
    for folder in (own_cut, tmp_path / "proto"):
        assert run_cli("render", folder, "-o", tmp_path / folder.name)[0] == 0
    a = (tmp_path / own_cut.name / "paper_top.png").read_bytes()
    b = (tmp_path / "proto" / "paper_top.png").read_bytes()
    assert a != b
    assert run_cli("render", own_cut, "-o", tmp_path / "again")[0] == 0
    assert (tmp_path / "again" / "paper_top.png").read_bytes() == a  # same files, same bytes


def test_render_writes_beside_the_layer_files_by_default_and_never_over_them(own_cut, tmp_path, run_cli):
    import shutil

    folder = tmp_path / "copy"
    shutil.copytree(own_cut, folder)
    before = {p.name: p.read_bytes() for p in folder.iterdir()}
    code, out, err = run_cli("render", folder)
    assert code == 0, err
    after = {p.name: p.read_bytes() for p in folder.iterdir()}
    assert {k: v for k, v in after.items() if k in before} == before
    assert sorted(set(after) - set(before)) == sorted(f"{n[:-4]}.png" for n in before if n.endswith(".dxf"))


def test_render_refuses_a_folder_without_dxf_files_in_one_line(tmp_path, run_cli):
    from leaffab.resources import template_path

    code, _, err = run_cli("render", tmp_path / "missing")
    assert code == 2 and err.startswith("leaffab: error: ") and "no such folder" in err and err.count("\n") == 1
    assert run_cli("cut", template_path("paper-prototype"), "-o", tmp_path / "svg", "--format", "svg")[0] == 0
    code, _, err = run_cli("render", tmp_path / "svg")
    assert code == 2 and "no DXF layer files" in err and "--format dxf" in err and err.count("\n") == 1
    assert not list((tmp_path / "svg").glob("*.png"))
