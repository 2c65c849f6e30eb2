"""``leaffab init``: a template copy that works wherever it is written."""

import tomllib
from pathlib import Path

from leaffab.design import load_design
from leaffab.resources import bundled_dir


def test_init_copy_finds_the_bundled_calibration_data_from_another_folder(tmp_path, run_cli):
    out = tmp_path / "designs" / "my-leaf.toml"
    code, _, err = run_cli("init", out)
    assert code == 0, err
    design = load_design(out)
    assert design.name == "my-leaf"
    assert design.calibration.data.samefile(bundled_dir("calibration") / "pet-crease-cyclic-100.csv")
    assert "# The paper's prototype" in out.read_text()  # comments kept
    code, _, err = run_cli("predict", out)
    assert code == 0, err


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
