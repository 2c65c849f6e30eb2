"""Folded-state files read back by real readers, and the simulate / shape commands."""

from __future__ import annotations

import io
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from leaffab.cli import main
from leaffab.design.loader import load_design
from leaffab.asbuilt import solve
from leaffab.pattern import pattern_for
from leaffab.resources import template_path

trimesh = pytest.importorskip("trimesh", reason="trimesh reads the OBJ and FOLD meshes back")
THEORY = str(template_path("theory-identical-kappa"))


def uniform_energy_J(springs, psi_rad, alpha):
    """Energy on the uniform path, summed crease by crease (a route independent of the landscape)."""
    from leaffab.energy.springs import crease_angles
    from leaffab.kinematics import uniform

    psi = np.atleast_1d(np.asarray(psi_rad, dtype=float))
    n = len(set(springs.cells))
    rm = np.repeat(uniform.rho_main(psi, alpha)[:, None], n, axis=1)
    rb = np.repeat(uniform.rho_boundary(psi)[:, None], n, axis=1)
    return springs.energy_J(crease_angles(springs, rm, rb, alpha))


def _flatness(quads: np.ndarray, coords: np.ndarray) -> float:
    worst = 0.0
    for f in quads:
        p = coords[list(f)]
        nrm = np.cross(p[1] - p[0], p[2] - p[0])
        worst = max(worst, abs(float((p[3] - p[0]) @ nrm)) / float(np.linalg.norm(nrm)))
    return worst


def _run(argv, capsys):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def test_simulate_json_follows_the_contract(capsys):
    code, out, err = _run(["simulate", THEORY, "--control", "1,2", "--step-deg", "1", "--json"], capsys)
    assert code == 0, err
    doc = json.loads(out)
    assert set(doc) == {"controlled_cells", "steps", "stop_reason"}
    assert doc["controlled_cells"] == [1, 2]
    first = doc["steps"][0]
    assert set(first) == {"control_deg", "rho_main_deg", "rho_boundary_deg", "energy_J", "closure_residual"}
    assert first["control_deg"] == 0.0
    assert first["rho_main_deg"] == pytest.approx([7.1] * 5, abs=1e-12)
    assert first["rho_boundary_deg"] == pytest.approx([-3.6] * 5, abs=0.05)
    ctrl = [s["control_deg"] for s in doc["steps"]]
    assert np.allclose(np.diff(ctrl), 1.0)
    assert max(s["closure_residual"] for s in doc["steps"]) <= 1e-9
    m1 = [s["rho_main_deg"][0] for s in doc["steps"]]
    assert np.allclose(np.array(m1) - 7.1, ctrl, atol=1e-9)
    assert "180 deg" in doc["stop_reason"]


def test_simulate_energy_matches_the_uniform_closed_form_when_all_cells_are_driven(capsys):
    code, out, _ = _run(["simulate", THEORY, "--control", "all", "--max-steps", "20", "--json"], capsys)
    assert code == 0
    doc = json.loads(out)
    design = load_design(THEORY)
    springs = solve(design).springs
    alpha = math.pi / 5
    from leaffab.kinematics import uniform

    psi = uniform.psi_from_rho_main(np.radians([s["rho_main_deg"][0] for s in doc["steps"]]), alpha)
    expected = uniform_energy_J(springs, psi, alpha)
    assert np.allclose([s["energy_J"] for s in doc["steps"]], expected, rtol=1e-9)
    assert doc["stop_reason"] == "reached the step limit (20 steps)"


@pytest.mark.parametrize(
    "control", ["0", "6", "1,1", "a", "1.5", "", "1,,2", "-1"],
)
def test_simulate_refuses_bad_control_sets_in_one_line(control, capsys):
    code, out, err = _run(["simulate", THEORY, "--control", control], capsys)
    assert code == 2
    assert err.startswith("leaffab: error: --control") and err.count("\n") == 1


@pytest.mark.parametrize(
    "extra", [["--step-deg", "0"], ["--step-deg", "nan"], ["--max-steps", "-1"], ["--start-psi", "0"],
              ["--start-psi", "95"], ["--plot", "x.txt"], ["--gif", "x.png"], ["--fold", "x.json"],
              ["--config-plane", "2-9,3-5"]],
)
def test_simulate_refuses_bad_options_in_one_line(extra, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, _, err = _run(["simulate", THEORY, "--control", "1,2", *extra], capsys)
    assert code == 2
    assert err.startswith("leaffab: error: ") and err.count("\n") == 1
    assert list(tmp_path.iterdir()) == []


def test_bad_control_exits_2_without_traceback_from_the_console_script():
    r = subprocess.run([sys.executable, "-m", "leaffab", "simulate", THEORY, "--control", "0,1"],
                       capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [r.stderr.strip()]
    assert "Traceback" not in r.stderr


def test_simulate_fold_frames_open_as_meshes_with_planar_rigid_panels(tmp_path, capsys):
    target = tmp_path / "pinch.fold"
    code, _, err = _run(["simulate", THEORY, "--control", "1,2", "--step-deg", "5", "--fold", str(target)], capsys)
    assert code == 0, err
    doc = json.loads(target.read_text())
    pattern = pattern_for(load_design(THEORY))
    frames = [doc] + doc["file_frames"]
    assert len(frames) == 35  # 7.1 + 34 * 5 = 177.1 deg; the next step would pass 180
    faces = np.array(doc["faces_vertices"])
    flat_len = pattern.edge_lengths_mm
    for fr in frames:
        assert fr["frame_classes"] == ["foldedForm"]
        coords = np.array(fr["vertices_coords"])
        assert coords.shape == (36, 3)
        tri = np.concatenate([faces[:, [0, 1, 2]], faces[:, [0, 2, 3]]])
        mesh = trimesh.Trimesh(vertices=coords, faces=tri, process=False)
        assert len(mesh.faces) == 40 and mesh.area > 0
        assert _flatness(faces, coords) < 1e-8
        e = np.array(doc["edges_vertices"])
        lengths = np.linalg.norm(coords[e[:, 1]] - coords[e[:, 0]], axis=1)
        assert np.abs(lengths / flat_len - 1).max() < 1e-9
    for fr in doc["file_frames"]:
        assert fr["frame_parent"] == 0 and fr["frame_inherit"] is True


def test_shape_obj_opens_in_trimesh_with_planar_panels_and_is_deterministic(tmp_path, capsys):
    a, b = tmp_path / "a.obj", tmp_path / "b.obj"
    for t in (a, b):
        code, out, err = _run(["shape", THEORY, "--state", "closed", "-o", str(t)], capsys)
        assert code == 0, err
    assert a.read_bytes() == b.read_bytes()
    mesh = trimesh.load(a, force="mesh", process=False)
    assert len(mesh.vertices) == 36 and len(mesh.faces) == 40  # 20 quads, triangulated by the reader
    quads = [list(map(lambda s: int(s) - 1, line.split()[1:])) for line in a.read_text().splitlines()
             if line.startswith("f ")]
    assert len(quads) == 20 and all(len(q) == 4 for q in quads)
    assert _flatness(np.array(quads), np.asarray(mesh.vertices)) < 1e-8
    pattern = pattern_for(load_design(THEORY))
    d = mesh.vertices[pattern.edges[:, 1]] - mesh.vertices[pattern.edges[:, 0]]
    assert np.abs(np.linalg.norm(d, axis=1) / pattern.edge_lengths_mm - 1).max() < 1e-9


def test_shape_states_are_energy_minima_on_their_branch(capsys, tmp_path):
    design = load_design(THEORY)
    springs = solve(design).springs
    alpha = math.pi / 5
    for state, sign in (("open", -1), ("closed", 1)):
        code, out, _ = _run(["shape", THEORY, "--state", state, "-o", str(tmp_path / f"{state}.fold")], capsys)
        assert code == 0
        psi = math.radians(float(out.split("psi = ")[1].split(" deg")[0]))
        assert sign * psi > 0
        # A dense independent grid on the branch finds nothing lower.
        lo, hi = (-math.pi / 2, 0.0) if sign < 0 else (0.0, math.pi / 2 - alpha)
        grid = np.linspace(lo, hi, 20001)
        assert float(uniform_energy_J(springs, psi, alpha)[0]) <= uniform_energy_J(springs, grid, alpha).min() + 1e-9


@pytest.mark.parametrize("argv", [
    ["--psi", "80"], ["--psi", "-91"], ["--state", "half"], ["--psi", "5", "--state", "open"], [],
])
def test_shape_refuses_bad_states_in_one_line(argv, capsys, tmp_path):
    code, _, err = _run(["shape", THEORY, *argv, "-o", str(tmp_path / "s.obj")], capsys)
    assert code == 2 and err.startswith("leaffab: error: ") and err.count("\n") == 1


def test_shape_refuses_unknown_output_types(capsys, tmp_path):
    code, _, err = _run(["shape", THEORY, "--psi", "10", "-o", str(tmp_path / "s.stl")], capsys)
    assert code == 2 and "-o" in err


def test_gif_png_and_plot_are_real_images(tmp_path, capsys):
    from PIL import Image

    gif, plot, png = tmp_path / "p.gif", tmp_path / "p.png", tmp_path / "s.png"
    code, _, err = _run(["simulate", THEORY, "--control", "1,2,3", "--step-deg", "10", "--gif", str(gif),
                         "--plot", str(plot), "--compare", "1,3"], capsys)
    assert code == 0, err
    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames == 18
    with Image.open(plot) as im:
        assert im.format == "PNG"
    assert _run(["shape", THEORY, "--psi", "20", "-o", str(png)], capsys)[0] == 0
    with Image.open(io.BytesIO(png.read_bytes())) as im:
        assert im.format == "PNG" and im.size == (500, 500)


def test_plot_svg_is_byte_identical_between_runs(tmp_path, capsys):
    outs = []
    for name in ("a.svg", "b.svg"):
        code, _, err = _run(["simulate", THEORY, "--control", "1,2", "--step-deg", "5", "--plot",
                             str(tmp_path / name)], capsys)
        assert code == 0, err
        outs.append((tmp_path / name).read_bytes())
    assert outs[0] == outs[1]
