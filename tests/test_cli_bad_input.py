"""Bad input found by the CLI review: one ``leaffab: error:`` line, exit 2, and no output file at all,
not even the outputs of the same run that came before the one that failed."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from leaffab.resources import template_path


def _files(folder: Path) -> set[str]:
    return {str(p.relative_to(folder)) for p in folder.rglob("*")}


def _assert_refused(run_cli, args, folder: Path, *, mentions: str):
    before = _files(folder)
    code, out, err = run_cli(*args)
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1 and lines[0].startswith("leaffab: error: ") and "internal error" not in lines[0], err
    assert mentions in lines[0]
    assert _files(folder) == before, "a failed run left files behind"


@pytest.fixture
def design(tmp_path, write_design):
    return write_design("""
        [pattern]
        n_cell = 5
        L1_mm = 70.0
        L2_mm = 30.0
        [creases.main]
        kappa = 1.0
        rest_angle_deg = 120.0
        [creases.sub]
        kappa = 1.0
        [creases.boundary]
        kappa = 1.0
        rest_angle_deg = -30.0
        [pet]
        creases = []
    """)


def test_pattern_leaves_no_fold_when_the_svg_target_is_a_folder(run_cli, design, tmp_path):
    (tmp_path / "pic.svg").mkdir()
    _assert_refused(run_cli, ["pattern", design, "-o", tmp_path / "p.fold", "--svg", tmp_path / "pic.svg"],
                    tmp_path, mentions="pic.svg")


def test_pattern_leaves_no_fold_when_the_svg_target_is_the_design(run_cli, tmp_path):
    design = tmp_path / "d.svg"
    design.write_text("[pattern]\nn_cell = 5\nL1_mm = 70.0\nL2_mm = 30.0\n")
    _assert_refused(run_cli, ["pattern", design, "-o", tmp_path / "p.fold", "--svg", design], tmp_path,
                    mentions="refusing to overwrite an input")


@pytest.mark.parametrize("option,name", [("-o", "p.txt"), ("--svg", "p.png")])
def test_pattern_refuses_a_file_of_the_wrong_kind(run_cli, design, tmp_path, option, name):
    args = ["pattern", design, "-o", tmp_path / "p.fold"]
    if option == "-o":
        args[3] = tmp_path / name
    else:
        args += ["--svg", tmp_path / name]
    _assert_refused(run_cli, args, tmp_path, mentions=option)


def test_landscape_refuses_both_plots_onto_one_file(run_cli, design, tmp_path):
    same = tmp_path / "e.svg"
    _assert_refused(run_cli, ["landscape", design, "--plot", same, "--plot-path", same], tmp_path,
                    mentions="two outputs")


def test_xi_map_writes_no_csv_when_a_plot_target_is_a_folder(run_cli, design, tmp_path):
    (tmp_path / "xi.png").mkdir()
    _assert_refused(run_cli, ["xi-map", design, "--step", "30", "--csv", tmp_path / "xi.csv", "--plot",
                              tmp_path / "xi.png"], tmp_path, mentions="xi.png")


def test_xi_map_refuses_a_step_too_fine_to_compute(run_cli, design, tmp_path):
    _assert_refused(run_cli, ["xi-map", design, "--step", "1e-9"], tmp_path, mentions="--step")


def test_simulate_writes_no_fold_when_the_gif_target_is_a_folder(run_cli, design, tmp_path):
    (tmp_path / "a.gif").mkdir()
    _assert_refused(run_cli, ["simulate", design, "--control", "1,2", "--max-steps", "2", "--fold",
                              tmp_path / "a.fold", "--gif", tmp_path / "a.gif"], tmp_path, mentions="a.gif")


def test_report_writes_no_sidecar_when_the_html_target_is_a_folder(run_cli, tmp_path):
    (tmp_path / "r.html").mkdir()
    _assert_refused(run_cli, ["report", template_path("paper-prototype"), "-o", tmp_path / "r.html"], tmp_path,
                    mentions="r.html")


def test_cut_writes_no_layer_when_a_later_one_cannot_be_written(run_cli, design, tmp_path):
    out = tmp_path / "cut"
    (out / "pet.svg").mkdir(parents=True)
    _assert_refused(run_cli, ["cut", design, "-o", out], tmp_path, mentions="pet.svg")


def test_predict_refuses_an_infinite_ball_mass(run_cli, tmp_path):
    _assert_refused(run_cli, ["predict", template_path("paper-prototype"), "--ball-mass", "inf"], tmp_path,
                    mentions="--ball-mass")


def test_tune_refuses_an_infinite_min_gap_and_writes_no_design(run_cli, tmp_path):
    _assert_refused(run_cli, ["tune", template_path("paper-prototype"), "--target-height", "0.3", "--min-gap",
                              "inf", "-o", tmp_path / "t.toml"], tmp_path, mentions="--min-gap")


def test_a_copied_template_names_its_design_and_calibration_key_when_the_data_is_gone(run_cli, tmp_path):
    copy = tmp_path / "my.toml"
    shutil.copy(template_path("paper-prototype"), copy)
    _assert_refused(run_cli, ["predict", copy], tmp_path, mentions="my.toml: [calibration] data:")


def test_cut_refuses_a_tooth_pitch_inside_the_side_clearance_at_once(run_cli, write_design, tmp_path):
    d = write_design("""
        [pattern]
        n_cell = 5
        L1_mm = 70.0
        L2_mm = 30.0
        [fabrication]
        kerf_mm = 0.0
        [fabrication.comb]
        tooth_pitch_mm = 0.19
    """)
    _assert_refused(run_cli, ["cut", d, "-o", tmp_path / "cut"], tmp_path, mentions="tooth_pitch_mm")


@pytest.mark.parametrize("lengths,key", [
    ("L1_mm = 1e-300\nL2_mm = 30.0", "L1_mm"),
    ("L1_mm = 70.0\nL2_mm = 1e300", "L2_mm"),
    ("L1_mm = 1e200\nL2_mm = 1e200", "L1_mm"),
])
def test_degenerate_crease_lengths_name_the_key(run_cli, tmp_path, lengths, key):
    d = tmp_path / "d.toml"
    d.write_text(f"[pattern]\nn_cell = 5\n{lengths}\n")
    _assert_refused(run_cli, ["landscape", d], tmp_path, mentions=f"[pattern] {key}")


def test_xi_map_summary_counts_symmetric_gaps_as_equal_not_by_rounding_noise(run_cli, write_design):
    # Boundary springs only: E depends on rho_B = -2|psi| alone, so dE_g = dE_r exactly wherever
    # both minima lie inside their branches (rest_boundary -30, -60, -90 deg), and xi > 0 only where
    # the closed minimum sits at the closed branch end, rho_B = -108 deg for n = 5 (-120, -150, -180).
    d = write_design("""
        [pattern]
        n_cell = 5
        L1_mm = 70.0
        L2_mm = 30.0
        [creases.main]
        kappa = 0.0
        rest_angle_deg = 0.0
        [creases.sub]
        kappa = 0.0
        [creases.boundary]
        kappa = 1.0
        rest_angle_deg = -70.0
        [pet]
        creases = []
    """)
    code, out, err = run_cli("xi-map", d, "--step", "30")
    assert code == 0, err
    assert "(xi > 0) at 21, dE_g < dE_r at 0, equal at 21" in out, out


def test_errors_about_design_values_found_while_cutting_name_the_design_file(tmp_path, run_cli):
    design = tmp_path / "small-sheet.toml"
    design.write_text("[pattern]\nn_cell = 5\nL1_mm = 70.0\nL2_mm = 30.0\n[fabrication]\nsheet_mm = [10.0, 10.0]\n")
    code, _, err = run_cli("cut", design, "-o", tmp_path / "out")
    assert code == 2
    assert err.startswith(f"leaffab: error: {design}: [fabrication] sheet_mm") and err.count("\n") == 1
    code, _, err = run_cli("cut", design, "-o", tmp_path / "out", "--kerf", "-1")
    # an option error names the option only (argparse says "argument --kerf", with the schema's range)
    assert code == 2 and err.startswith("leaffab: error: argument --kerf") and str(design) not in err
