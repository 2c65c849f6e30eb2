"""One unit convention on the command line: lengths and heights in mm, masses in g, or a quantity
with its unit (read by pint); a bare number that only fits another unit gets a 'did you mean'."""

import json

import pytest

from leaffab.resources import template_path

PROTOTYPE = template_path("paper-prototype")


def _one_line_error(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("leaffab: error: ") and "Traceback" not in err, err
    return lines[0]


@pytest.mark.parametrize("value", ["0.3", "0.36", "2", "10"])
def test_a_bare_height_that_only_makes_sense_in_metres_gets_did_you_mean(run_cli, value):
    code, out, err = run_cli("tune", PROTOTYPE, "--target-height", value)
    assert code == 2 and out == ""
    line = _one_line_error(err)
    mm = float(value) * 1000
    assert f"--target-height" in line and f"did you mean {value} m ({mm:g} mm)?" in line
    assert f"Write {mm:g} or {value}m" in line


@pytest.mark.parametrize("flag", ["--target-height", "--target-window"])
def test_tune_heights_are_mm_with_or_without_the_unit_and_metres_with_it(run_cli, flag):
    if flag == "--target-window":
        pytest.importorskip("scipy")
    outs = []
    for value in (["300", "300mm", "0.3m", "30cm"] if flag == "--target-height" else ["600", "0.6 m"]):
        code, out, err = run_cli("tune", PROTOTYPE, flag, value, "--json")
        assert code == 0, err
        outs.append(json.loads(out))
    key = "target_height_m" if flag == "--target-height" else "target_window_m"
    assert {o[key] for o in outs} == {0.3 if flag == "--target-height" else 0.6}
    assert all(o == outs[0] for o in outs)  # the same answer for every spelling


def test_drop_height_in_mm_equals_the_same_height_in_metres(run_cli):
    a = run_cli("drop", PROTOTYPE, "--height", "500", "--json")
    b = run_cli("drop", PROTOTYPE, "--height", "0.5m", "--json")
    assert a[0] == b[0] == 0, a[2] + b[2]
    assert json.loads(a[1]) == json.loads(b[1]) and json.loads(a[1])["height_m"] == 0.5
    code, _, err = run_cli("drop", PROTOTYPE, "--height", "0.5")
    assert code == 2 and "did you mean 0.5 m (500 mm)?" in _one_line_error(err)


def test_masses_take_grams_or_a_unit_and_a_bare_kilogram_value_gets_the_hint(run_cli):
    grams = json.loads(run_cli("predict", PROTOTYPE, "--ball-mass", "30", "--json")[1])
    kilos = json.loads(run_cli("predict", PROTOTYPE, "--ball-mass", "0.03kg", "--json")[1])
    assert grams["ball_mass_g"] == kilos["ball_mass_g"] == 30
    assert grams["threshold_height_m"] == kilos["threshold_height_m"]
    code, _, err = run_cli("predict", PROTOTYPE, "--ball-mass", "0.0223")
    assert code == 2 and "did you mean 0.0223 kg (22.3 g)?" in _one_line_error(err)


@pytest.mark.parametrize("args, says", [
    (("drop", PROTOTYPE, "--height", "360g"), "'g' is not a unit of length"),
    (("drop", PROTOTYPE, "--height", "360 furlongs"), "--height"),
    (("drop", PROTOTYPE, "--height", "20m"), "<= 10000 mm, got 20000.0 mm"),
    (("predict", PROTOTYPE, "--ball-mass", "3mm"), "'mm' is not a unit of mass"),
    (("predict", PROTOTYPE, "--ball-mass", "2t"), "<= 1e+06 g"),
    (("cut", PROTOTYPE, "-o", "x", "--kerf", "-0.1mm"), "--kerf"),
    (("tune", PROTOTYPE, "--target-height", "300", "--min-gap", "0mm"), "--min-gap"),
])
def test_a_quantity_of_the_wrong_kind_or_out_of_range_is_one_line_naming_the_option(run_cli, args, says, tmp_path):
    code, _, err = run_cli(*[tmp_path / a if a == "x" else a for a in args])
    assert code == 2
    assert says in _one_line_error(err)


def test_lengths_take_their_unit_in_a_list_too(run_cli, tmp_path):
    code, out, err = run_cli("coupon", PROTOTYPE, "-o", tmp_path / "a", "--gaps", "5,0.8cm", "--width", "25mm")
    assert code == 0, err
    code, out2, err = run_cli("coupon", PROTOTYPE, "-o", tmp_path / "b", "--gaps", "5,8", "--width", "25")
    assert code == 0, err
    names = lambda d: sorted(p.name for p in (tmp_path / d).iterdir())  # noqa: E731
    assert names("a") == names("b")
    assert all((tmp_path / "a" / n).read_bytes() == (tmp_path / "b" / n).read_bytes() for n in names("a"))


@pytest.mark.parametrize("command", ["pattern", "landscape", "xi-map", "simulate", "shape", "cut", "coupon", "predict",
                                     "drop", "window", "tune", "report", "build", "serve"])
def test_every_command_that_takes_a_design_defaults_to_the_bundled_prototype(command):
    from leaffab.cli import build_parser

    sub = next(a for a in build_parser()._actions if a.dest == "command")
    design = next(a for a in sub.choices[command]._actions if a.dest == "design")
    assert design.nargs == "?" and "bundled paper prototype" in design.help
