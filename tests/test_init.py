"""``leaffab init``: a template copy that works wherever it is written."""

import tomllib
from pathlib import Path

from leaffab.design import load_design
from leaffab.resources import bundled_dir


def test_init_copies_the_bundled_test_data_beside_the_design_so_it_outlives_the_installation(tmp_path, run_cli):
    out = tmp_path / "designs" / "my-leaf.toml"
    code, stdout, err = run_cli("init", out)
    assert code == 0, err
    copy = tmp_path / "designs" / "pet-crease-cyclic-100.csv"
    assert sorted(stdout.split()) == sorted([str(copy), str(out)])
    assert copy.read_bytes() == (bundled_dir("calibration") / "pet-crease-cyclic-100.csv").read_bytes()
    assert tomllib.loads(out.read_text())["calibration"]["data"] == "pet-crease-cyclic-100.csv"
    design = load_design(out)
    assert design.name == "my-leaf"
    assert design.calibration.data.samefile(copy)  # nothing inside the installed package
    assert "# The paper's prototype" in out.read_text()  # comments kept
    moved = tmp_path / "elsewhere"
    (tmp_path / "designs").rename(moved)  # the folder travels with its data
    code, _, err = run_cli("predict", moved / "my-leaf.toml")
    assert code == 0, err


def test_init_beside_an_identical_copy_reuses_it_and_refuses_a_different_file(tmp_path, run_cli):
    assert run_cli("init", tmp_path / "a.toml")[0] == 0
    code, stdout, err = run_cli("init", tmp_path / "b.toml")
    assert code == 0, err
    assert stdout.split() == [str(tmp_path / "b.toml")]
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "pet-crease-cyclic-100.csv").write_text("my own test\n")
    code, _, err = run_cli("init", tmp_path / "other" / "c.toml")
    assert code == 2 and "pet-crease-cyclic-100.csv: already exists" in err
    assert not (tmp_path / "other" / "c.toml").exists()
    assert (tmp_path / "other" / "pet-crease-cyclic-100.csv").read_text() == "my own test\n"


def test_init_theory_template_has_no_calibration(tmp_path, run_cli):
    out = tmp_path / "t.toml"
    assert run_cli("init", out, "--template", "theory-identical-kappa")[0] == 0
    assert "calibration" not in tomllib.loads(out.read_text())


def test_init_never_overwrites_and_names_unknown_templates(tmp_path, run_cli):
    out = tmp_path / "mine.toml"
    out.write_text("# my own work\n")
    code, _, err = run_cli("init", out)
    assert code == 2 and "already exists" in err
    assert out.read_text() == "# my own work\n"
    code, _, err = run_cli("init", tmp_path / "x.toml", "--template", "gripper")
    assert code == 2 and "'gripper'" in err and "paper-prototype" in err
    assert not (tmp_path / "x.toml").exists()
    assert sorted(Path(p).name for p in tmp_path.iterdir()) == ["mine.toml"]
