"""Pattern files that work in the programs people open them with: FOLD target angles
for Origami Simulator, FOLD custom properties that FOLD tools keep aligned, an SVG precise enough
for flat-foldability checks, and ORIPA's .cp. Every file is read back without leaffab's code."""

import json
import math
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import brentq

SVG = "{http://www.w3.org/2000/svg}"
JS = Path(__file__).parent / "js"


def _templates():
    from leaffab.resources import template_path

    return {name: template_path(name) for name in ("paper-prototype", "theory-identical-kappa")}


def _uniform_angles_deg(psi: float, alpha: float) -> dict[str, float]:
    """The uniform path by a second route: eq. uni_cond solved numerically for rho_M,
    tan(rho_S/2) = tan(rho_M/2)/cos(alpha), rho_outer = -rho_M, rho_B = -2|psi|."""
    def uni_cond(rm):
        return math.cos(psi) - math.tan(alpha) * math.sin(psi) * math.sin(rm / 2) - math.cos(rm / 2)

    rm = math.pi if abs(psi - (math.pi / 2 - alpha)) < 1e-12 else brentq(uni_cond, 1e-12, math.pi - 1e-12, xtol=1e-15)
    rs = math.pi if rm == math.pi else 2 * math.atan(math.tan(rm / 2) / math.cos(alpha))
    return {"main_inner": math.degrees(rm), "main_outer": -math.degrees(rm), "sub": math.degrees(rs),
            "boundary": -2 * math.degrees(abs(psi)), "free": 0.0}


@pytest.mark.parametrize("template", ["paper-prototype", "theory-identical-kappa"])
@pytest.mark.parametrize("state", ["closed", "open", "full", None])
def test_fold_angles_are_the_uniform_state_with_the_assignments_sign(tmp_path, run_cli, template, state):
    from leaffab.design import load_design
    from leaffab.asbuilt import landscape

    path = _templates()[template]
    out = tmp_path / "p.fold"
    code, _, err = run_cli("pattern", path, "-o", out, *(["--fold-to", state] if state else []))
    assert code == 0, err
    fold = json.loads(out.read_text())
    design = load_design(path)
    alpha = math.pi / design.pattern.n_cell
    ls = landscape(design)
    want_psi = {"closed": ls.closed_min and ls.closed_min.psi_rad, "open": ls.open_min and ls.open_min.psi_rad,
                "full": math.pi / 2 - alpha}[state or "closed"]
    assert fold["leaffab:fold_to"]["state"] == (state or "closed")
    assert fold["leaffab:fold_to"]["psi_deg"] == pytest.approx(math.degrees(want_psi), abs=1e-7)
    assert (state or "closed") in fold["frame_description"]
    want = _uniform_angles_deg(want_psi, alpha)
    for role, asg, ang in zip(fold["edges_leaffab:role"], fold["edges_assignment"], fold["edges_foldAngle"]):
        assert ang == pytest.approx(want[role], abs=1e-6), role
        # FOLD: the sign of edges_foldAngle matches edges_assignment (M negative, V positive, else 0)
        assert {"M": ang < 0, "V": ang > 0, "B": ang == 0, "F": ang == 0}[asg], (role, asg, ang)


@settings(max_examples=60, deadline=None)
@given(n=st.integers(3, 24), t=st.floats(-1.0, 1.0).filter(lambda t: abs(t) > 1e-6),
       L1=st.floats(5, 300), L2=st.floats(5, 300))
def test_target_angles_follow_the_uniform_path_on_both_branches_for_any_n(n, t, L1, L2):
    from leaffab.exports.fold_target import target_fold_angles_rad
    from leaffab.pattern import leaf_out_pattern

    alpha = math.pi / n
    psi = t * (math.pi / 2 - alpha) if t > 0 else -t * -math.pi / 2  # anywhere on either branch
    pattern = leaf_out_pattern(n, L1, L2)
    want = _uniform_angles_deg(psi, alpha)
    got = np.degrees(target_fold_angles_rad(pattern, psi))
    for role, asg, ang in zip(pattern.edges_role, pattern.edges_assignment, got):
        assert ang == pytest.approx(want[role], abs=1e-7), (role, psi)
        assert {"M": ang < 0, "V": ang > 0, "B": ang == 0}[asg], (role, asg, ang)


def test_prototype_closed_state_is_the_angles_origami_simulator_reproduced(tmp_path, run_cli):
    # Origami Simulator folded the file with these angles to 129.3 / -129.8 / 138.1 / -71.8
    code, _, err = run_cli("pattern", _templates()["paper-prototype"], "-o", tmp_path / "p.fold")
    assert code == 0, err
    fold = json.loads((tmp_path / "p.fold").read_text())
    by_role = dict(zip(fold["edges_leaffab:role"], fold["edges_foldAngle"]))
    got = [round(by_role[r], 1) for r in ("main_inner", "main_outer", "sub", "boundary")]
    assert got == [129.8, -129.8, 138.5, -71.8]


def test_monostable_design_without_a_closed_state_refuses_closed_and_defaults_to_full(tmp_path, run_cli):
    design = tmp_path / "mono.toml"
    # flat at rest: the only minimum is the flat state
    design.write_text("[pattern]\nn_cell = 5\nL1_mm = 70.0\nL2_mm = 30.0\n"
                      "[creases.main]\nkappa = 1.0\nrest_angle_deg = 0.0\n[creases.sub]\nkappa = 1.0\n"
                      "[creases.boundary]\nkappa = 1.0\nrest_angle_deg = 0.0\n[pet]\ncreases = []\n")
    from leaffab.design import load_design
    from leaffab.asbuilt import landscape

    assert landscape(load_design(design)).closed_min is None  # the premise of this test
    code, _, err = run_cli("pattern", design, "-o", tmp_path / "a.fold", "--fold-to", "closed")
    assert code == 2 and err.startswith("leaffab: error: --fold-to closed") and err.count("\n") == 1
    assert not (tmp_path / "a.fold").exists()
    code, _, err = run_cli("pattern", design, "-o", tmp_path / "b.fold")
    assert code == 0 and "note:" in err
    assert json.loads((tmp_path / "b.fold").read_text())["leaffab:fold_to"]["state"] == "full"


def _check_aligned(fold: dict) -> None:
    counts = {"vertices": len(fold["vertices_coords"]), "edges": len(fold["edges_vertices"]),
              "faces": len(fold["faces_vertices"])}
    for key, value in fold.items():
        prefix = key.split("_", 1)[0]
        if prefix in counts and "_" in key:
            assert len(value) == counts[prefix], key
        # no per-element data at file level, where FOLD tools would not renumber it
        if key.startswith("leaffab:"):
            assert key in ("leaffab:parameters", "leaffab:fold_to"), key
    for key in ("vertices_leaffab:point", "edges_leaffab:role", "edges_leaffab:cell", "faces_leaffab:cell"):
        assert key in fold


def test_custom_properties_use_the_fold_per_element_form(tmp_path, run_cli):
    code, _, err = run_cli("pattern", _templates()["paper-prototype"], "-o", tmp_path / "p.fold")
    assert code == 0, err
    fold = json.loads((tmp_path / "p.fold").read_text())
    _check_aligned(fold)
    # the labels name the points of docs/model.md §2: A1 is on the +x axis at L1
    pts = dict(zip(fold["vertices_leaffab:point"], fold["vertices_coords"]))
    assert pts["O"] == [0.0, 0.0] and pts["A1"] == [70.0, 0.0] and pts["E1"] == [140.0, 0.0]


def test_simulate_and_shape_fold_files_use_the_same_custom_property_form(tmp_path, run_cli):
    from leaffab.resources import template_path

    theory = template_path("theory-identical-kappa")
    code, _, err = run_cli("simulate", theory, "--control", "1,2", "--step-deg", "10", "--fold", tmp_path / "s.fold")
    assert code == 0, err
    sim = json.loads((tmp_path / "s.fold").read_text())
    _check_aligned(sim)
    for frame in sim.get("file_frames", []):
        assert len(frame["edges_foldAngle"]) == len(sim["edges_vertices"])
    code, _, err = run_cli("shape", theory, "--state", "closed", "-o", tmp_path / "c.fold")
    assert code == 0, err
    _check_aligned(json.loads((tmp_path / "c.fold").read_text()))


def _node_with(package: str) -> str:
    node = shutil.which("node")
    if node is None:
        pytest.skip(f"node is not installed, so npm {package} cannot run")
    if not (JS / "node_modules" / package).is_dir():
        pytest.skip(f"tests/js/node_modules/{package} missing: run `npm ci --prefix tests/js` (.ci/run does)")
    return node


def test_fold_reference_library_keeps_custom_edge_data_aligned_after_removing_an_edge(tmp_path, run_cli):
    node = _node_with("fold")
    code, _, err = run_cli("pattern", _templates()["paper-prototype"], "-o", tmp_path / "p.fold")
    assert code == 0, err
    fold = json.loads((tmp_path / "p.fold").read_text())
    r = subprocess.run([node, str(JS / "fold_remove_edge.js"), str(tmp_path / "p.fold")], capture_output=True,
                       text=True, check=True)
    got = json.loads(r.stdout)
    E = len(fold["edges_vertices"])
    assert {k: v for k, v in got["lengths"].items() if k.startswith("edges_")} == {
        k: E - 1 for k in fold if k.startswith("edges_")}
    assert got["lengths"]["faces_leaffab:cell"] == len(fold["faces_vertices"])
    assert got["role0"] == fold["edges_leaffab:role"][1]


def _svg_segments(path):
    """(assignment, (x1, y1), (x2, y2)) of every line of the SVG, by stroke colour (Origami
    Simulator: red mountain, blue valley, black border)."""
    colour = {"#ff0000": "M", "#0000ff": "V", "#000000": "B"}
    out = []
    for g in ET.parse(path).getroot().iter(SVG + "g"):
        for ln in g.iter(SVG + "line"):
            out.append((colour[g.get("stroke")], (float(ln.get("x1")), float(ln.get("y1"))),
                        (float(ln.get("x2")), float(ln.get("y2")))))
    return out


@pytest.mark.parametrize("template", ["paper-prototype", "theory-identical-kappa"])
def test_svg_as_written_satisfies_kawasaki_and_maekawa_at_every_miura_vertex(tmp_path, run_cli, template):
    from leaffab.design import load_design

    svg = tmp_path / "p.svg"
    code, _, err = run_cli("pattern", _templates()[template], "-o", tmp_path / "p.fold", "--svg", svg)
    assert code == 0, err
    graph: dict[tuple, list] = {}
    points: dict[tuple, tuple] = {}
    for asg, a, b in _svg_segments(svg):
        for p, q in ((a, b), (b, a)):
            key = (round(p[0], 4), round(p[1], 4))  # vertices coincide to far better than 1e-4 mm
            points.setdefault(key, p)
            graph.setdefault(key, []).append((asg, q))
    interior = {k: v for k, v in graph.items() if all(asg != "B" for asg, _ in v)}
    degree4 = {k: v for k, v in interior.items() if len(v) == 4}
    assert len(degree4) == load_design(_templates()[template]).pattern.n_cell
    worst = 0.0
    for key, rays in degree4.items():
        px, py = points[key]
        ang = sorted((math.atan2(q[1] - py, q[0] - px), asg) for asg, q in rays)
        sectors = [(ang[(i + 1) % 4][0] - ang[i][0]) % (2 * math.pi) for i in range(4)]
        assert sum(sectors) == pytest.approx(2 * math.pi, abs=1e-12)
        worst = max(worst, abs(sectors[0] + sectors[2] - math.pi))
        m = sum(asg == "M" for _, asg in ang)
        v = sum(asg == "V" for _, asg in ang)
        assert abs(m - v) == 2  # Maekawa
    assert worst < 1e-6, worst  # Kawasaki at Rabbit Ear's default tolerance


def test_cp_file_has_one_typed_line_per_crease_with_the_pattern_lengths(tmp_path, run_cli):
    cp = tmp_path / "p.cp"
    code, _, err = run_cli("pattern", _templates()["paper-prototype"], "-o", cp)
    assert code == 0, err
    rows = [line.split() for line in cp.read_text().splitlines()]
    assert all(len(r) == 5 for r in rows)
    by_type: dict[int, list[float]] = {}
    for t, x1, y1, x2, y2 in rows:
        by_type.setdefault(int(t), []).append(math.dist((float(x1), float(y1)), (float(x2), float(y2))))
    # ORIPA: 1 border (cut), 2 mountain, 3 valley; n = 5, L1 = Lo = 70, L2 = 30
    assert {t: len(v) for t, v in by_type.items()} == {1: 30, 2: 10, 3: 15}
    assert sorted(round(x, 6) for x in by_type[2]) == [30.0] * 5 + [70.0] * 5  # boundary, outer main
    assert sorted(round(x, 6) for x in by_type[3]) == [30.0] * 10 + [70.0] * 5  # sub, inner main
    # border per cell (docs/model.md §2): BD and FB' of length L1, DG and HF of Lo, GE and EH of L2
    assert sorted(round(x, 6) for x in by_type[1]) == [30.0] * 10 + [70.0] * 20


def test_cp_reruns_are_byte_identical_and_refuse_fold_to(tmp_path, run_cli):
    p = _templates()["paper-prototype"]
    for name in ("a.cp", "b.cp"):
        assert run_cli("pattern", p, "-o", tmp_path / name)[0] == 0
    assert (tmp_path / "a.cp").read_bytes() == (tmp_path / "b.cp").read_bytes()
    code, _, err = run_cli("pattern", p, "-o", tmp_path / "c.cp", "--fold-to", "open")
    assert code == 2 and err.startswith("leaffab: error: --fold-to") and not (tmp_path / "c.cp").exists()


def test_rabbit_ear_finds_kawasaki_everywhere_and_maekawa_failing_only_at_the_centre(tmp_path, run_cli):
    """Rabbit Ear 0.9.32 at its default tolerance (1e-6) on the graph of the SVG as written; the issue
    found Kawasaki failing at all 6 interior vertices with 4 decimals. O (degree 2n, n mountain and n
    valley creases) is not flat-foldable by design, so Maekawa fails there and only there."""
    node = _node_with("rabbit-ear")
    svg = tmp_path / "p.svg"
    assert run_cli("pattern", _templates()["paper-prototype"], "-o", tmp_path / "p.fold", "--svg", svg)[0] == 0
    index: dict[tuple, int] = {}
    graph = {"vertices_coords": [], "edges_vertices": [], "edges_assignment": []}
    for asg, a, b in _svg_segments(svg):
        ends = []
        for p in (a, b):
            key = (round(p[0], 4), round(p[1], 4))
            if key not in index:
                index[key] = len(graph["vertices_coords"])
                graph["vertices_coords"].append(list(p))
            ends.append(index[key])
        graph["edges_vertices"].append(ends)
        graph["edges_assignment"].append(asg)
    (tmp_path / "g.json").write_text(json.dumps(graph))
    r = subprocess.run([node, str(JS / "rabbit_ear_validate.js"), str(tmp_path / "g.json")], capture_output=True,
                       text=True, check=True)
    got = json.loads(r.stdout)
    degree = np.bincount(np.array(graph["edges_vertices"]).ravel())
    centre = int(np.argmax(degree))
    assert degree[centre] == 10  # O of the n = 5 prototype
    assert got == {"kawasaki": [], "maekawa": [centre]}


def _svg_opacities(path):
    """(assignment, (x1, y1), (x2, y2), stroke-opacity) of every crease line of the SVG."""
    colour = {"#ff0000": "M", "#0000ff": "V", "#000000": "B"}
    out = []
    for g in ET.parse(path).getroot().iter(SVG + "g"):
        for ln in g.iter(SVG + "line"):
            op = ln.get("stroke-opacity")
            out.append((colour[g.get("stroke")], (float(ln.get("x1")), float(ln.get("y1"))),
                        (float(ln.get("x2")), float(ln.get("y2"))), None if op is None else float(op)))
    return out


@pytest.mark.parametrize("template", ["paper-prototype", "theory-identical-kappa"])
@pytest.mark.parametrize("state", ["closed", "full"])
def test_svg_carries_the_fold_files_target_angles_as_origami_simulator_reads_them(tmp_path, run_cli, template, state):
    # Origami Simulator's SVG import (its js/pattern.js): a mountain folds to -opacity x 180 deg, a valley
    # to +opacity x 180 deg, the opacity being the line's opacity times its stroke-opacity (1 where absent),
    # read per line. Read back that way, the SVG folds to the FOLD file's edges_foldAngle, matched by the
    # line's end points, to 1e-7 deg (10 decimals of opacity), while its vertices keep Kawasaki at 1e-6.
    svg = tmp_path / "p.svg"
    code, _, err = run_cli("pattern", _templates()[template], "-o", tmp_path / "p.fold", "--svg", svg,
                           "--fold-to", state)
    assert code == 0, err
    fold = json.loads((tmp_path / "p.fold").read_text())
    root = ET.parse(svg).getroot()
    lines = _svg_opacities(svg)
    assert all(op is None for asg, _a, _b, op in lines if asg == "B")
    creases = [(asg, a, b, op) for asg, a, b, op in lines if asg != "B"]
    assert creases and all(op is not None and 0 < op <= 1 for *_x, op in creases)
    # the FOLD edges by their lengths and directions: the SVG flips y, so match on length and |angle|
    vb = [float(v) for v in root.get("viewBox").split()]
    v = fold["vertices_coords"]
    xs, ys = [p[0] for p in v], [p[1] for p in v]
    x0, y1 = min(xs) - 5.0, max(ys) + 5.0  # pattern.svg's 5 mm margin (leaffab.pattern.svg.MARGIN_MM)
    assert vb[2] == pytest.approx(max(xs) - min(xs) + 10.0, abs=1e-4)  # the viewBox carries 4 decimals
    edges = {}
    for (a, b), ang in zip(fold["edges_vertices"], fold["edges_foldAngle"]):
        key = tuple(sorted([(round(v[a][0] - x0, 5), round(y1 - v[a][1], 5)), (round(v[b][0] - x0, 5),
                                                                                    round(y1 - v[b][1], 5))]))
        edges[key] = ang
    for asg, a, b, op in creases:
        key = tuple(sorted([(round(a[0], 5), round(a[1], 5)), (round(b[0], 5), round(b[1], 5))]))
        target = {"M": -180.0, "V": 180.0}[asg] * op
        assert target == pytest.approx(edges[key], abs=1e-7)
