"""Messages name the real cause: integers of any size, nesting of any depth, names of any length,
flags beyond the schema's ranges and malformed calibrations each give one line naming the file, key
or flag that is wrong, never an internal error or a message about something else."""

from __future__ import annotations

import json
import re

import pytest

from leaffab.resources import template_path

PROTOTYPE = template_path("paper-prototype")
THEORY = template_path("theory-identical-kappa")
CSV = PROTOTYPE.parent.parent / "calibration" / "pet-crease-cyclic-100.csv"


def refused(run_cli, *args, mentions=()):
    code, _, err = run_cli(*args)
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1 and lines[0].startswith("leaffab: error: ") and "internal error" not in lines[0], err
    for m in mentions:
        assert m in lines[0], lines[0]
    assert len(lines[0]) < 600, "a message is one readable line, not the value it refuses"
    return lines[0]


def theory_with(tmp_path, old: str, new: str, name="d.toml"):
    text = THEORY.read_text()
    assert old in text, old
    p = tmp_path / name
    p.write_text(text.replace(old, new, 1))
    return p


def prototype_layer(tmp_path, **values):
    text = PROTOTYPE.read_text().replace('data = "../calibration/', f'data = "{CSV.parent}/')
    for key, value in values.items():
        old = {"name": 'name = "paper_top"', "material": 'material = "construction paper"'}[key]
        text = text.replace(old, f"{key} = {json.dumps(value, ensure_ascii=False)}", 1)
    p = tmp_path / "layers.toml"
    p.write_text(text)
    return p


@pytest.mark.parametrize("old, new, key", [
    ("L1_mm = 70.0", "L1_mm = " + "9" * 400, "[pattern] L1_mm: expected a finite number in mm, got an integer of 400 digits"),
    ("n_cell = 5", "n_cell = " + "9" * 400, "[pattern] n_cell: must be <= 24, got an integer of 400 digits"),
    ("n_cell = 5", "n_cell = -" + "9" * 30, "[pattern] n_cell: must be >= 3, got an integer of 30 digits"),
])
def test_integers_of_any_size_are_one_line_naming_the_key(run_cli, tmp_path, old, new, key):
    refused(run_cli, "landscape", theory_with(tmp_path, old, new), mentions=[key])


def test_an_integer_past_pythons_digit_limit_is_one_line_naming_the_file(run_cli, tmp_path):
    d = theory_with(tmp_path, "L1_mm = 70.0", "L1_mm = " + "9" * 5000)
    refused(run_cli, "landscape", d, mentions=[str(d), "not a valid TOML file"])


@pytest.mark.parametrize("depth", [40, 2_000, 50_000])
@pytest.mark.parametrize("brackets", ["[]", "{}"])
def test_nesting_of_any_depth_is_one_line_naming_the_file(run_cli, tmp_path, depth, brackets):
    o, c = brackets
    inner = "1" if o == "[" else "a = 1"
    value = (o + ("a = " if o == "{" else "")) * depth + inner + c * depth
    value = value.replace("{a = 1", "{a = 1") if o == "{" else value
    d = theory_with(tmp_path, "L1_mm = 70.0", f"L1_mm = {value}")
    refused(run_cli, "landscape", d, mentions=[str(d), f"nested {depth:,} deep"])


def test_dotted_tables_fifty_thousand_deep_are_one_line_naming_the_key(run_cli, tmp_path):
    d = theory_with(tmp_path, "[pattern]", "[pattern." + ".".join(["a"] * 50_000) + "]\nb = 1\n\n[pattern]")
    refused(run_cli, "landscape", d, mentions=["[pattern]: unknown key 'a'"])


def test_a_range_error_prints_the_value_as_given(run_cli, tmp_path):
    d = theory_with(tmp_path, "[pet]", "[fabrication]\nfold_margin_deg = 90.000001\n\n[pet]")
    refused(run_cli, "cut", d, "-o", tmp_path / "out", mentions=["must be <= 90 deg, got 90.000001"])


def test_a_layer_name_of_64_four_byte_letters_is_refused_before_any_file_is_written(run_cli, tmp_path):
    name = "\U0001d538" * 64  # MATHEMATICAL DOUBLE-STRUCK A: a letter, 4 bytes in UTF-8
    line = refused(run_cli, "cut", prototype_layer(tmp_path, name=name), "-o", tmp_path / "out",
                   mentions=["[[layers]] #5 name", "longer than 200 bytes"])
    assert "File name too long" not in line and not (tmp_path / "out").exists()


@pytest.mark.parametrize("key, size, where", [("material", 200_000, "[[layers]] #1 material"),
                                              ("name", 50_000, "[design] name")])
def test_a_name_too_long_is_refused_by_the_schema_naming_its_key(run_cli, tmp_path, key, size, where):
    if key == "name":
        d = theory_with(tmp_path, 'name = "theory-identical-kappa"', f'name = "{"x" * size}"')
    else:
        d = prototype_layer(tmp_path, material="m" * size)
    line = refused(run_cli, "cut", d, "-o", tmp_path / "out",
                   mentions=[where, f"({size:,} characters) is longer than 100 characters"])
    assert "sheet_mm" not in line


@pytest.mark.parametrize("value, why", [("5e-324", "must be >= 0.001 g, got 5e-324"),
                                        ("2e6", "must be <= 1e+06 g, got 2000000.0"),
                                        ("0", "must be >= 0.001 g, got 0.0")])
def test_ball_mass_flag_takes_the_range_of_the_schema(run_cli, value, why):
    refused(run_cli, "predict", THEORY, "--ball-mass", value,
            mentions=["argument --ball-mass", why, "the range of [ball] mass_g"])


def test_coupon_gaps_beyond_the_limit_are_refused_before_any_coupon(run_cli, tmp_path):
    gaps = ",".join(["11.5"] * 2000)
    refused(run_cli, "coupon", PROTOTYPE, "-o", tmp_path / "c", "--gaps", gaps,
            mentions=["--gaps: 2000 bridge lengths, more than the limit of 50"])
    refused(run_cli, "coupon", PROTOTYPE, "-o", tmp_path / "c", "--gaps", "8,1e-9",
            mentions=["--gaps 8,1e-9: must be >= 0.001 mm"])


@pytest.mark.parametrize("body, why", [
    ('{"kappa_per_width": {"value": ' + "9" * 400 + '}, "rest_angle": {"value": 60}}', "need finite values"),
    ('{"kappa_per_width": {"value": ' + "9" * 5000 + '}}', "not a JSON calibration file"),
    ("[" * 50_000 + "]" * 50_000, "nested too deeply"),
    ('{"kappa_per_width": {"value": 0.7}}', "missing key 'rest_angle'"),
    ("[1, 2]", "expected a JSON object"),
])
def test_a_malformed_calibration_file_is_one_line_naming_it(run_cli, tmp_path, body, why):
    cal = tmp_path / "cal.json"
    cal.write_text(body)
    refused(run_cli, "predict", THEORY, "--calibration", cal, mentions=[str(cal), why])


@pytest.fixture
def cal_json(tmp_path, run_cli):
    cal = tmp_path / "cal.json"
    code, _, err = run_cli("calibrate", CSV, "--width", "25", "--flap-length", "20", "--initial-angle", "100", "-o", cal)
    assert code == 0, err
    return cal


@pytest.mark.parametrize("loss, why", [({"value": 1.5}, "loss_factor.value is 1.5, not a loss factor in [0, 1)"),
                                       ({"value": "x"}, "loss_factor.value is 'x', not a loss factor"),
                                       ({"value": 10**400}, "loss_factor.value is 1000000"),
                                       (7, "loss_factor is 7, not a loss factor in [0, 1)")])
def test_a_bad_loss_factor_in_cal_json_names_the_file_and_the_key(run_cli, tmp_path, cal_json, loss, why):
    doc = json.loads(cal_json.read_text())
    doc["loss_factor"] = loss
    cal_json.write_text(json.dumps(doc))
    refused(run_cli, "drop", PROTOTYPE, "--calibration", cal_json, "--height", "0.3", mentions=[str(cal_json), why])


def test_a_quoted_number_with_a_thousands_comma_is_blamed_on_its_own_column(run_cli, tmp_path):
    data = tmp_path / "q.csv"
    data.write_text("Time (s),Extension (mm),Load (N)\n"
                    + "".join(f'{i * 0.1:.1f},{i * 0.01:.3f},"1,{600 + i}.000"\n' for i in range(50)))
    line = refused(run_cli, "calibrate", data, "--width", "25", "--flap-length", "20", "--initial-angle", "100")
    assert re.search(r"'Load' \[N\] \(text\)", line), line
    assert "'Extension'" not in line.split("columns are")[0]


def test_rows_alternating_comma_and_semicolon_are_called_mixed_separators(run_cli, tmp_path):
    data = tmp_path / "alt.csv"
    data.write_text("Time (s),Extension (mm),Load (N)\n" + "".join(
        (f"{i * 0.1:.1f},{i * 0.01:.3f},{i}.5\n" if i % 2 else f"{i * 0.1:.1f};{i * 0.01:.3f};{i}.5\n")
        for i in range(50)))
    refused(run_cli, "inspect", data, mentions=["mixed separators", "comma", "semicolon"])
