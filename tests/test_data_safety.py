"""Never lose a user's data, never crash, never hang: inputs are never overwritten,
system errors and nonsense values are one ``leaffab: error:`` line with exit 2 naming the file
and the cause, and work beyond the limits is refused before it starts."""

from __future__ import annotations

import errno
import os
import shutil
import subprocess
import sys
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from leaffab import atomic
from leaffab.resources import template_path

PROTOTYPE = template_path("paper-prototype")
THEORY = template_path("theory-identical-kappa")
CSV = PROTOTYPE.parent.parent / "calibration" / "pet-crease-cyclic-100.csv"


def files(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def refused(run_cli, *args, mentions: str, folder: Path | None = None) -> str:
    before = files(folder) if folder else None
    code, out, err = run_cli(*args)
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1 and lines[0].startswith("leaffab: error: ") and "internal error" not in lines[0], err
    assert mentions in lines[0], lines[0]
    if folder is not None:
        assert files(folder) == before, "a failed run changed the folder"
    return lines[0]


def design_text(**replace: str) -> str:
    """The paper prototype's TOML with whole lines replaced (``{old line: new line}``)."""
    text = PROTOTYPE.read_text()
    for old, new in replace.items():
        assert old in text, old
        text = text.replace(old, new, 1)
    return text


@pytest.fixture
def user_design(tmp_path):
    """A design whose [calibration] data is the user's own data.csv beside it."""
    shutil.copy(CSV, tmp_path / "data.csv")
    d = tmp_path / "d.toml"
    d.write_text(design_text(**{'data = "../calibration/pet-crease-cyclic-100.csv"': 'data = "data.csv"'}))
    return d


# --- no input is ever overwritten -------------------------------------------------------------

@pytest.mark.parametrize("spelling", ["data.csv", "./sub/../data.csv", "link.csv"])
def test_xi_map_never_overwrites_the_designs_calibration_data(run_cli, user_design, tmp_path, monkeypatch, spelling):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub").mkdir()
    (tmp_path / "link.csv").symlink_to("data.csv")
    refused(run_cli, "xi-map", user_design, "--step", "30", "--csv", spelling, mentions="refusing to overwrite an input",
            folder=tmp_path)


def test_build_never_overwrites_calibration_data_lying_where_it_writes(run_cli, tmp_path):
    (tmp_path / "out").mkdir()
    shutil.copy(CSV, tmp_path / "out" / "calibration.json")
    d = tmp_path / "d.toml"
    d.write_text(design_text(**{'data = "../calibration/pet-crease-cyclic-100.csv"': 'data = "out/calibration.json"'}))
    refused(run_cli, "build", d, "-o", tmp_path / "out", mentions="calibration.json: refusing to overwrite an input",
            folder=tmp_path)


def test_no_command_writes_onto_the_design_itself(run_cli, tmp_path):
    d = tmp_path / "pattern.svg"
    d.write_text(THEORY.read_text())
    refused(run_cli, "build", d, "-o", tmp_path, mentions="refusing to overwrite an input", folder=tmp_path)


# --- odd output names and system errors --------------------------------------------------------

@pytest.mark.parametrize("args", [
    ("build", THEORY, "-o", ""),
    ("cut", THEORY, "-o", ""),
    ("pattern", THEORY, "-o", ""),
    ("calibrate", CSV, "--width", "10", "--flap-length", "20", "--initial-angle", "90", "-o", ""),
])
def test_an_empty_output_name_is_refused_not_read_as_the_current_folder(run_cli, tmp_path, monkeypatch, args):
    monkeypatch.chdir(tmp_path)
    refused(run_cli, *args, mentions="empty" if args[0] in ("build", "cut") else "-o", folder=tmp_path)


def test_a_fifo_as_output_is_refused_and_stays_a_fifo(run_cli, tmp_path):
    fifo = tmp_path / "p.fold"
    os.mkfifo(fifo)
    refused(run_cli, "pattern", THEORY, "-o", fifo, mentions="not a regular file")
    assert fifo.is_fifo()


def test_a_device_as_output_is_refused(run_cli, tmp_path):
    # Every output has a required suffix, so the device is reached the way a user reaches it: a link.
    link = tmp_path / "null.fold"
    link.symlink_to("/dev/null")
    refused(run_cli, "pattern", THEORY, "-o", link, mentions="device")
    assert link.is_symlink()


def test_a_file_name_too_long_is_one_line_naming_it(run_cli, tmp_path):
    line = refused(run_cli, "pattern", THEORY, "-o", tmp_path / ("a" * 300 + ".fold"), mentions="File name too long")
    assert "aaaa" in line
    assert not list(tmp_path.iterdir())


@pytest.mark.parametrize("code,text", [(errno.ENOSPC, "No space left on device"), (errno.EACCES, "Permission denied"),
                                       (errno.EROFS, "Read-only file system")])
def test_write_errors_name_the_file_and_the_cause_and_leave_nothing(run_cli, tmp_path, monkeypatch, code, text):
    real_open = open

    class Failing:
        def __init__(self, path, mode):
            self.fh = real_open(path, mode)

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.fh.close()

        def write(self, data):
            raise OSError(code, os.strerror(code))

    monkeypatch.setattr(atomic, "open", Failing, raising=False)
    line = refused(run_cli, "pattern", THEORY, "-o", tmp_path / "p.fold", "--svg", tmp_path / "p.svg",
                   mentions=text, folder=tmp_path)
    assert "p.fold" in line
    assert not list(tmp_path.iterdir())


def test_a_full_disk_on_stdout_is_one_line_with_exit_2():
    with open("/dev/full", "w") as full:
        r = subprocess.run([sys.executable, "-m", "leaffab", "landscape", str(THEORY), "--json"], stdout=full,
                           stderr=subprocess.PIPE, text=True)
    assert r.returncode == 2
    assert r.stderr.splitlines() == ["leaffab: error: standard output: cannot write: No space left on device"]


def test_an_unusable_home_folder_does_not_stop_the_dxf_output(tmp_path):
    # A home path that the system refuses to look into (too long a name): ezdxf's own config and
    # font cache live there, and Path.exists raises on it.
    home = tmp_path / ("h" * 300)
    r = subprocess.run([sys.executable, "-m", "leaffab", "cut", str(THEORY), "-o", str(tmp_path / "out"),
                        "--format", "dxf"], capture_output=True, text=True, env={**os.environ, "HOME": str(home)})
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""
    import ezdxf

    assert ezdxf.readfile(tmp_path / "out" / "pet.dxf").modelspace()


def test_a_broken_ezdxf_ini_in_the_working_folder_is_one_line_naming_it(tmp_path):
    (tmp_path / "ezdxf.ini").write_bytes(b"\xff\xfe[core]\n")  # UTF-16 from PowerShell: ezdxf calls exit(1)
    r = subprocess.run([sys.executable, "-m", "leaffab", "cut", str(THEORY), "-o", "out", "--format", "dxf"],
                       capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 2
    assert r.stdout == ""
    assert r.stderr.startswith("leaffab: error: ./ezdxf.ini: ezdxf cannot read its configuration")
    assert r.stderr.count("\n") == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ezdxf.ini"]


def test_warnings_never_reach_stderr(run_cli, monkeypatch):
    import numpy as np

    from leaffab.commands import predict

    real = predict.summary

    def noisy(pred):
        warnings.warn("a library complains", UserWarning)
        np.log(np.zeros(1))  # RuntimeWarning: divide by zero
        return real(pred)

    monkeypatch.setattr(predict, "summary", noisy)
    code, _, err = run_cli("predict", THEORY)
    assert code == 0 and err == ""


@pytest.mark.parametrize("option", ["--ball-mass", "--target-height"])
@pytest.mark.parametrize("value", ["inf", "-inf", "nan"])
def test_non_finite_flags_are_refused(run_cli, option, value):
    args = ["predict", THEORY, f"{option}={value}"] if option == "--ball-mass" else ["tune", THEORY, f"{option}={value}"]
    refused(run_cli, *args, mentions=f"argument {option}: expected a finite number")


# --- bounded work -------------------------------------------------------------------------------

def test_build_at_kilometre_creases_is_refused_before_any_geometry(run_cli, tmp_path):
    d = tmp_path / "big.toml"
    # (the outer main crease follows L1)
    d.write_text(design_text(**{"L1_mm = 70.0": "L1_mm = 1e6", "L2_mm = 30.0": "L2_mm = 1e6",
                                'data = "../calibration/pet-crease-cyclic-100.csv"': f'data = "{CSV}"'}))
    refused(run_cli, "build", d, "-o", tmp_path / "out", mentions="more than the limit of", folder=tmp_path)


@pytest.mark.parametrize("cut,gap,mentions", [("1e-9", "1e-9", "[pet] gap_mm: must be >= 0.001 mm"),
                                              ("1e-3", "1e-3", "would get about 1.46e+04 perforation cuts"),
                                              ("1e-3", "2e-3", "perforation cuts over all PET creases")])
def test_micrometre_pet_cuts_are_refused_before_the_cut_list_is_built(run_cli, tmp_path, cut, gap, mentions):
    d = tmp_path / "pet.toml"
    d.write_text(design_text(**{"cut_length_mm = 1.0": f"cut_length_mm = {cut}", "gap_mm = 11.5": f"gap_mm = {gap}",
                                'data = "../calibration/pet-crease-cyclic-100.csv"': f'data = "{CSV}"'}))
    refused(run_cli, "build", d, "-o", tmp_path / "out", mentions=mentions, folder=tmp_path)


@pytest.mark.parametrize("extra", [["--step-deg", "1e-9"], ["--max-steps", "10000000", "--step-deg", "1e-4"]])
def test_simulate_refuses_a_run_beyond_the_step_limit(run_cli, extra):
    refused(run_cli, "simulate", THEORY, "--control", "1,2", *extra, mentions="--step-deg")


def test_simulate_counts_the_comparison_paths_of_a_plot(run_cli, tmp_path):
    from leaffab.limits import MAX_SIMULATE_CELL_STEPS, check_simulate

    step = 180.0 / (MAX_SIMULATE_CELL_STEPS / 5 / 1.5)  # one path of n = 5 fits, two do not
    check_simulate(step, None, 5, 1)
    refused(run_cli, "simulate", THEORY, "--control", "1,2", "--step-deg", str(step), "--plot", tmp_path / "p.png",
            mentions="2 paths")


def test_landscape_refuses_a_billion_points(run_cli):
    refused(run_cli, "landscape", THEORY, "--points", "1000000000", mentions="--points 1000000000")


def test_a_kerf_below_the_resolution_says_so(run_cli, tmp_path):
    line = refused(run_cli, "cut", THEORY, "-o", tmp_path / "out", "--kerf", "1e-300", mentions="--kerf 1e-300")
    assert "narrower than the kerf" not in line and "at least 0.001 mm" in line


# --- values that make no physical sense ---------------------------------------------------------

def write(tmp_path, text: str, name: str = "d.toml") -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.mark.parametrize("line,new,key", [
    ("L2_mm = 30.0", "L2_mm = 30.0\nouter_length_mm = 1e-3", "outer_length_mm"),
    ("L2_mm = 30.0", "L2_mm = 0.01", "L2_mm"),
    ("kappa_per_width = 0.76", "kappa_per_width = 1e308", "kappa_per_width"),
    ("kappa_per_width = 0.76", "kappa_per_width = nan", "kappa_per_width"),
    ("mass_g = 22.3", "mass_g = inf", "mass_g"),
    ("kerf_mm = 0.1", "kerf_mm = -inf", "kerf_mm"),
])
@pytest.mark.parametrize("command", ["landscape", "simulate"])
def test_nonsense_design_values_are_refused_by_the_schema(run_cli, tmp_path, line, new, key, command):
    d = write(tmp_path, design_text(**{line: new}))
    args = [command, d] + (["--control", "1,2", "--max-steps", "2"] if command == "simulate" else [])
    refused(run_cli, *args, mentions=key)


@pytest.mark.parametrize("name,why", [
    ("calibration", "taken by another output"), ("prediction", "taken by another output"),
    ("Report", "taken by another output"), (" ", "only spaces"), ("a\\nb", "U+000A"), ("a/b", "'/'"),
    ("a<b", "'<'"), (".hidden", "dot"), ("PET", "used twice"), ("x" * 65, "longer than 64"),
])
def test_layer_names_must_be_safe_distinct_file_stems(run_cli, tmp_path, name, why):
    d = write(tmp_path, design_text(**{'name = "paper_top"': f'name = "{name}"'}))
    refused(run_cli, "landscape", d, mentions=why)


def test_a_design_name_with_xml_specials_gives_files_their_readers_open(run_cli, tmp_path):
    name = "a<b & \\\"c\\\" ]]> 'd"
    d = write(tmp_path, design_text(**{'name = "paper-prototype"': f'name = "{name}"',
                                       'data = "../calibration/pet-crease-cyclic-100.csv"': f'data = "{CSV}"'}))
    code, _, err = run_cli("cut", d, "-o", tmp_path / "out")
    assert code == 0, err
    import ezdxf

    for svg in (tmp_path / "out").glob("*.svg"):
        assert "a<b & \"c\" ]]> 'd" in ET.tostring(ET.parse(svg).getroot(), encoding="unicode").replace("&lt;", "<") \
            .replace("&amp;", "&").replace("&gt;", ">").replace("&quot;", '"')
    for dxf in (tmp_path / "out").glob("*.dxf"):
        ezdxf.readfile(dxf)


def test_a_design_name_with_a_control_character_is_refused(run_cli, tmp_path):
    d = write(tmp_path, design_text(**{'name = "paper-prototype"': 'name = "a\\u0007b"'}))
    refused(run_cli, "landscape", d, mentions="U+0007")


def test_a_design_saved_with_a_byte_order_mark_loads(run_cli, tmp_path):
    d = tmp_path / "bom.toml"
    d.write_bytes(b"\xef\xbb\xbf" + THEORY.read_bytes())
    code, out, err = run_cli("landscape", d)
    assert code == 0, err
    assert out == run_cli("landscape", THEORY)[1]


def test_a_drop_height_of_inf_is_refused_naming_the_line(run_cli, tmp_path):
    drops = write(tmp_path, "height_mm,outcome\n300,no_trigger\ninf,grasp\n", "drops.csv")
    refused(run_cli, "report", THEORY, "--drops", drops, "-o", tmp_path / "r.html", mentions="drops.csv: line 3",
            folder=tmp_path)


# --- output targets are checked before any work ------------------------------------------------

def _no_work(monkeypatch, module: str, name: str):
    def fail(*args, **kwargs):
        raise AssertionError(f"{module}.{name} ran before the output targets were checked")

    monkeypatch.setattr(f"{module}.{name}", fail)


def test_build_refuses_to_overwrite_an_input_before_any_work(run_cli, tmp_path, monkeypatch):
    # before, the refusal came after the whole build had been rendered (about 12 s)
    _no_work(monkeypatch, "leaffab.build", "build_outputs")
    d = tmp_path / "report.json"
    d.write_text(THEORY.read_text())
    refused(run_cli, "build", d, "-o", tmp_path, mentions="report.json: refusing to overwrite an input", folder=tmp_path)


def test_report_refuses_to_overwrite_an_input_before_any_work(run_cli, tmp_path, monkeypatch):
    _no_work(monkeypatch, "leaffab.report.document", "make_report")
    d = tmp_path / "r.json"
    d.write_text(THEORY.read_text())
    refused(run_cli, "report", d, "-o", tmp_path / "r.html", mentions="r.json: refusing to overwrite an input",
            folder=tmp_path)


@pytest.mark.parametrize("target", ["--target-height", "--target-window"])
def test_both_ways_of_tune_protect_the_designs_calibration_data_before_any_work(run_cli, tmp_path, monkeypatch,
                                                                                 target):
    # before, --target-window protected only the files on the command line, not the design's
    # [calibration] data, and both checked only after the tuning had run
    _no_work(monkeypatch, "leaffab.prediction.tuning", "tune")
    _no_work(monkeypatch, "leaffab.dynamics.tuning", "tune_window")
    shutil.copy(CSV, tmp_path / "data.toml")
    d = tmp_path / "d.toml"
    d.write_text(design_text(**{'data = "../calibration/pet-crease-cyclic-100.csv"': 'data = "data.toml"'}))
    refused(run_cli, "tune", d, target, "0.3", "-o", tmp_path / "data.toml", mentions="refusing to overwrite an input",
            folder=tmp_path)


def test_the_design_space_grid_is_a_flag_or_an_environment_variable(run_cli, tmp_path, monkeypatch):
    from leaffab.asbuilt.design_space import GRID_ENV, grid_points

    assert grid_points(None, environ={}) == 5
    assert grid_points(None, environ={GRID_ENV: "3"}) == 3
    assert grid_points(4, environ={GRID_ENV: "3"}) == 4  # the flag wins
    monkeypatch.setenv(GRID_ENV, "1")
    refused(run_cli, "report", THEORY, "-o", tmp_path / "r.html", mentions=f"{GRID_ENV} 1: expected a whole number",
            folder=tmp_path)
    refused(run_cli, "build", THEORY, "-o", tmp_path / "out", "--design-space-grid", "x",
            mentions="--design-space-grid x: expected a whole number", folder=tmp_path)
