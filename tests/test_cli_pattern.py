"""``leaffab pattern`` and ``leaffab build``: FOLD and SVG read back, errors, atomic output."""

import json
import math
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon
from shapely.ops import unary_union

SVG = "{http://www.w3.org/2000/svg}"


@settings(max_examples=20, deadline=None)
@given(
    n=st.integers(3, 24),
    L1=st.floats(5, 300),
    L2=st.floats(5, 300),
    Lo=st.floats(5, 300),
)
def test_fold_file_has_counts_lengths_assignments_and_area(tmp_path_factory, n, L1, L2, Lo):
    from leaffab.cli import main

    d = tmp_path_factory.mktemp("fold")
    design = d / "d.toml"
    # No PET: the file's geometry does not depend on it, and a PET design would plan its whole
    # laminate (seconds for a large one) only to fold the file to a slightly different state.
    design.write_text(f"[pattern]\nn_cell = {n}\nL1_mm = {L1!r}\nL2_mm = {L2!r}\nouter_length_mm = {Lo!r}\n"
                      "[pet]\ncreases = []\n")
    out = d / "p.fold"
    assert main(["pattern", str(design), "-o", str(out)]) == 0
    fold = json.loads(out.read_text())
    assert fold["file_spec"] >= 1.1 and fold["frame_unit"] == "mm"
    assert fold["file_creator"].startswith("leaffab")
    V = np.array(fold["vertices_coords"])
    E = fold["edges_vertices"]
    assert (len(V), len(E), len(fold["faces_vertices"])) == (1 + 7 * n, 11 * n, 4 * n)
    assert V.shape[1] == 2
    assert len(fold["edges_assignment"]) == len(fold["edges_foldAngle"]) == len(fold["edges_leaffab:role"]) == 11 * n
    # target angles carry the assignment's sign (tests/test_pattern_files.py checks their values)
    for asg, ang in zip(fold["edges_assignment"], fold["edges_foldAngle"]):
        assert {"M": ang < 0, "V": ang > 0, "B": ang == 0}[asg]
    by_role = {}
    for (a, b), asg, role in zip(E, fold["edges_assignment"], fold["edges_leaffab:role"]):
        by_role.setdefault(role, []).append((np.linalg.norm(V[a] - V[b]), asg))
    want = {"main_inner": (L1, "V", n), "main_outer": (Lo, "M", n), "sub": (L2, "V", 2 * n), "boundary": (L2, "M", n)}
    for role, (length, asg, count) in want.items():
        assert len(by_role[role]) == count
        assert all(abs(l - length) < 1e-6 and a == asg for l, a in by_role[role])
    assert len(by_role["free"]) == 6 * n and {a for _, a in by_role["free"]} == {"B"}
    polys = [Polygon(V[f]) for f in fold["faces_vertices"]]
    assert all(p.exterior.is_ccw and p.is_valid for p in polys)  # counter-clockwise faces
    area = unary_union(polys).area
    assert area == pytest.approx(2 * n * L2 * math.sin(math.pi / n) * (L1 + Lo), rel=1e-6)


def test_pattern_svg_uses_origami_simulator_colours_at_true_scale(tmp_path, run_cli):
    from leaffab.resources import template_path

    svg = tmp_path / "p.svg"
    code, _, err = run_cli("pattern", template_path("paper-prototype"), "-o", tmp_path / "p.fold", "--svg", svg)
    assert code == 0, err
    root = ET.parse(svg).getroot()
    w, h = root.get("width"), root.get("height")
    assert w.endswith("mm") and h.endswith("mm")
    vb = [float(x) for x in root.get("viewBox").split()]
    assert vb[2] == pytest.approx(float(w[:-2])) and vb[3] == pytest.approx(float(h[:-2]))
    counts = {}
    for g in root.iter(SVG + "g"):
        counts[g.get("stroke")] = len(list(g.iter(SVG + "line")))
    assert counts == {"#ff0000": 10, "#0000ff": 15, "#000000": 30}
    # A main crease is 70 mm long in the file's own units.
    lines = [l for g in root.iter(SVG + "g") if g.get("stroke") == "#0000ff" for l in g.iter(SVG + "line")]
    lengths = sorted(math.dist((float(l.get("x1")), float(l.get("y1"))), (float(l.get("x2")), float(l.get("y2")))) for l in lines)
    assert lengths[-1] == pytest.approx(70.0, abs=1e-3) and lengths[0] == pytest.approx(30.0, abs=1e-3)


def test_same_design_gives_byte_identical_files(tmp_path, run_cli):
    from leaffab.resources import template_path

    for i in (1, 2):
        assert run_cli("pattern", template_path("paper-prototype"), "-o", tmp_path / f"{i}.fold", "--svg", tmp_path / f"{i}.svg")[0] == 0
    assert (tmp_path / "1.fold").read_bytes() == (tmp_path / "2.fold").read_bytes()
    assert (tmp_path / "1.svg").read_bytes() == (tmp_path / "2.svg").read_bytes()


BAD_DESIGNS = {
    "n_cell_2": ("[pattern]\nn_cell = 2\nL1_mm = 70.0\nL2_mm = 30.0\n", "n_cell"),
    "negative_length": ("[pattern]\nn_cell = 5\nL1_mm = -70.0\nL2_mm = 30.0\n", "L1_mm"),
    "unknown_key": ("[pattern]\nn_cell = 5\nL1_mm = 70.0\nL2_mm = 30.0\nwidth = 3\n", "width"),
    "string_for_number": ('[pattern]\nn_cell = 5\nL1_mm = "70"\nL2_mm = 30.0\n', "L1_mm"),
    "missing_pattern": ("[ball]\nmass_g = 20.0\n", "[pattern]"),
    "not_toml": ("this is { not toml\n", "not a valid TOML"),
}


@pytest.mark.parametrize("case", sorted(BAD_DESIGNS))
def test_bad_design_gives_one_line_error_exit_2_and_no_output(tmp_path, run_cli, case):
    text, needle = BAD_DESIGNS[case]
    design = tmp_path / "bad.toml"
    design.write_text(text)
    out = tmp_path / "out.fold"
    code, stdout, err = run_cli("pattern", design, "-o", out, "--svg", tmp_path / "out.svg")
    assert code == 2
    assert err.startswith("leaffab: error: ") and err.count("\n") == 1
    assert "bad.toml" in err and needle in err
    assert "Traceback" not in err
    assert not out.exists() and not (tmp_path / "out.svg").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml"]


def test_missing_design_file_is_named(tmp_path, run_cli):
    code, _, err = run_cli("pattern", tmp_path / "nope.toml", "-o", tmp_path / "o.fold")
    assert code == 2 and "nope.toml: design file does not exist" in err
    assert not (tmp_path / "o.fold").exists()


def test_output_onto_the_design_file_is_refused_and_the_design_survives(tmp_path, run_cli):
    from leaffab.resources import template_path

    # Named .fold so that the -o suffix check passes and the input guard is what refuses it.
    design = tmp_path / "d.fold"
    design.write_bytes(template_path("paper-prototype").read_bytes())
    before = design.read_bytes()
    code, _, err = run_cli("pattern", design, "-o", design)
    assert code == 2 and "refusing to overwrite an input file" in err
    assert design.read_bytes() == before


def test_console_script_prints_no_traceback_and_help_lists_units(tmp_path):
    exe = [sys.executable, "-m", "leaffab"]
    r = subprocess.run(exe + ["pattern", str(tmp_path / "missing.toml"), "-o", str(tmp_path / "x.fold")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and r.stderr.startswith("leaffab: error:") and "Traceback" not in r.stderr
    h = subprocess.run(exe + ["pattern", "--help"], capture_output=True, text=True)
    assert h.returncode == 0 and "(mm)" in h.stdout
    v = subprocess.run(exe + ["--version"], capture_output=True, text=True)
    assert v.returncode == 0 and v.stdout.startswith("leaffab ")


def test_build_without_a_design_uses_the_bundled_prototype_from_any_folder(bundled_build):
    r, out = bundled_build
    assert r.returncode == 0, r.stderr
    fold = json.loads((out / "pattern.fold").read_text())
    assert len(fold["faces_vertices"]) == 20
