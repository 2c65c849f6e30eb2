"""Commands that write a design keep the user's text: ``tune -o`` changes only what it tunes."""

import difflib
import tomllib

import pytest

from leaffab.design import load_design
from leaffab.design.edit import edit_design_text

USER = '''\
# My gripper, after the paper's prototype.
# Tested on the 3rd of May.

[design]
name = "mine"

[pattern]
n_cell = 5          # five cells, as in the paper
L1_mm = 70.0
L2_mm = 30.0

[pet]
creases = ["boundary"]
gap_mm = 11.5       # bridges between cuts: what tune changes

  # an indented note about the ball
[ball]
mass_g = 22.3
'''


def test_tune_output_differs_from_the_users_file_only_in_the_tuned_lines(tmp_path, run_cli):
    design = tmp_path / "mine.toml"
    design.write_text(USER)
    out = tmp_path / "tuned" / "mine-tuned.toml"
    code, stdout, err = run_cli("tune", design, "--target-height", "280", "-o", out, "--json")
    assert code == 0, err
    gap = __import__("json").loads(stdout)["gap_mm"]
    new = out.read_text()
    changed = [d for d in difflib.ndiff(USER.splitlines(), new.splitlines()) if d[:1] in "+-"]
    assert changed == ["- name = \"mine\"", "+ name = \"mine-tuned\"",
                       "+ description = \"mine with [pet] gap_mm tuned to a 280 mm trigger height\"",
                       "- gap_mm = 11.5       # bridges between cuts: what tune changes",
                       f"+ gap_mm = {gap!r}       # bridges between cuts: what tune changes"]
    assert load_design(out).pet.gap_mm == gap


def test_tune_output_elsewhere_still_finds_the_designs_test_data(tmp_path, run_cli):
    assert run_cli("init", tmp_path / "a" / "leaf.toml")[0] == 0
    out = tmp_path / "b" / "c" / "tuned.toml"
    code, _, err = run_cli("tune", tmp_path / "a" / "leaf.toml", "--target-height", "300", "-o", out)
    assert code == 0, err
    assert tomllib.loads(out.read_text())["calibration"]["data"] == "../../a/pet-crease-cyclic-100.csv"
    assert load_design(out).calibration.data.samefile(tmp_path / "a" / "pet-crease-cyclic-100.csv")
    original = (tmp_path / "a" / "leaf.toml").read_text()
    assert sum(1 for a, b in zip(original.splitlines(), out.read_text().splitlines()) if a != b) == 4


def test_tune_of_the_bundled_prototype_copies_its_test_data_beside_the_tuned_design(tmp_path, run_cli):
    out = tmp_path / "tuned.toml"
    code, stdout, err = run_cli("tune", "--target-height", "300", "-o", out)
    assert code == 0, err
    assert (tmp_path / "pet-crease-cyclic-100.csv").is_file()
    assert "# The paper's prototype" in out.read_text()
    code, _, err = run_cli("predict", out)
    assert code == 0, err


def test_an_edit_keeps_a_byte_order_mark_and_adds_a_missing_table_at_the_end():
    text = "\ufeff# note\n[pattern]\nn_cell = 5\n"
    out = edit_design_text(text, {"pet": {"gap_mm": 8.0}}, where="x")
    assert out.startswith("\ufeff# note\n[pattern]\nn_cell = 5\n") and tomllib.loads(out[1:])["pet"]["gap_mm"] == 8.0


def test_an_edit_of_a_file_that_is_not_toml_names_the_file():
    from leaffab.errors import LeaffabError

    with pytest.raises(LeaffabError, match="^mine.toml: not a TOML file"):
        edit_design_text("[pattern\n", {"pet": {"gap_mm": 8.0}}, where="mine.toml")
