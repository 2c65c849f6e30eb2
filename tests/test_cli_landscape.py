"""``leaffab landscape`` and ``leaffab xi-map``: the Contract's JSON keys and CSV columns, plots,
and the one-line errors for bad input."""

from __future__ import annotations

import csv
import io
import json
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

from leaffab.cli import main
from leaffab.resources import template_path

THEORY = str(template_path("theory-identical-kappa"))
PROTOTYPE = str(template_path("paper-prototype"))

BASE = """
[pattern]
n_cell = 5
L1_mm = 70.0
L2_mm = 30.0
"""


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_line_error(code, err, *fragments):
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("leaffab: error:"), err
    assert "Traceback" not in err
    for f in fragments:
        assert f in lines[0], (f, lines[0])


def test_landscape_json_keys_per_contract(capsys):
    code, out, _ = run(capsys, "landscape", THEORY, "--json", "--points", "401")
    assert code == 0
    d = json.loads(out)
    for key in ("open_min", "closed_min", "peak", "delta_E_g_J", "delta_E_r_J", "xi", "stable_states", "path"):
        assert key in d
    for key in ("open_min", "closed_min", "peak"):
        assert set(d[key]) == {"psi_deg", "energy_J"}
    assert d["stable_states"] == 2 and d["peak"]["psi_deg"] == 0.0
    assert d["xi"] == pytest.approx((d["delta_E_g_J"] - d["delta_E_r_J"]) / (d["delta_E_g_J"] + d["delta_E_r_J"]))
    path = d["path"]
    assert set(path) == {"psi_deg", "rho_main_deg", "rho_boundary_deg", "rho_sub_deg", "energy_J"}
    assert {len(v) for v in path.values()} == {401}
    assert path["rho_boundary_deg"][0] == pytest.approx(-180.0)


def test_landscape_json_nulls_when_monostable(capsys):
    code, out, _ = run(capsys, "landscape", THEORY, "--json", "--rest-main", "0", "--rest-boundary", "0")
    d = json.loads(out)
    assert code == 0 and d["stable_states"] == 1
    assert d["open_min"] is None and d["closed_min"] is None and d["peak"] is None
    assert d["xi"] is None and d["delta_E_g_J"] is None


def test_landscape_summary_in_mJ(capsys):
    code, out, _ = run(capsys, "landscape", PROTOTYPE)
    assert code == 0
    assert "bistable: 2 stable states" in out
    # n/2 k_B rest^2 with k_B = 0.76 w_eff on the laminate's covered length (tests/_hand.py)
    import math

    from _hand import prototype_w_eff_mm

    dEg_mJ = 2.5 * 0.76 * prototype_w_eff_mm() * math.radians(71.8) ** 2
    assert f"dE_g = {dEg_mJ:.4f} mJ" in out and "xi" in out
    assert "psi =  -35.9000 deg" in out


def test_landscape_summary_marks_branch_end(capsys):
    code, out, _ = run(capsys, "landscape", PROTOTYPE, "--rest-boundary=-150")
    assert code == 0 and "branch end: panels meet" in out


def test_xi_map_csv_columns(capsys, tmp_path):
    out_csv = tmp_path / "xi.csv"
    code, out, _ = run(capsys, "xi-map", THEORY, "--step", "15", "--csv", str(out_csv))
    assert code == 0 and "13 x 13" in out
    rows = list(csv.DictReader(io.StringIO(out_csv.read_text())))
    assert list(rows[0]) == ["rest_main_deg", "rest_boundary_deg", "delta_E_g_J", "delta_E_r_J", "xi"]
    assert len(rows) == 169
    flat = [r for r in rows if float(r["rest_main_deg"]) == 0 and float(r["rest_boundary_deg"]) == 0]
    assert flat[0]["xi"] == ""


def test_xi_map_default_grid_is_181_by_181(capsys, tmp_path):
    out_csv = tmp_path / "xi.csv"
    code, out, _ = run(capsys, "xi-map", THEORY, "--csv", str(out_csv))
    assert code == 0 and "181 x 181" in out
    assert out_csv.read_text().count("\n") == 1 + 181 * 181


def test_plots_are_real_svg_and_png(capsys, tmp_path):
    svg, png, path_svg = tmp_path / "e.svg", tmp_path / "e.png", tmp_path / "path.svg"
    code, _, err = run(capsys, "landscape", THEORY, "--points", "201", "--plot", str(svg), "--plot-path", str(path_svg))
    assert code == 0, err
    for f in (svg, path_svg):
        root = ET.parse(f).getroot()
        assert root.tag.endswith("svg")
    code, _, _ = run(capsys, "landscape", THEORY, "--points", "201", "--plot", str(png))
    assert code == 0 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # same inputs, same bytes
    first = svg.read_bytes()
    run(capsys, "landscape", THEORY, "--points", "201", "--plot", str(svg))
    assert svg.read_bytes() == first


def test_xi_map_plots(capsys, tmp_path):
    xi_png, fam_svg = tmp_path / "xi.png", tmp_path / "family.svg"
    code, _, err = run(capsys, "xi-map", THEORY, "--step", "10", "--plot", str(xi_png), "--plot-family", str(fam_svg))
    assert code == 0, err
    assert xi_png.read_bytes()[:4] == b"\x89PNG"
    assert ET.parse(fam_svg).getroot().tag.endswith("svg")


def test_help_lists_options_with_units(capsys):
    for cmd, options in (("landscape", ("--rest-main DEG", "--rest-boundary DEG", "--points N", "--json", "--plot FILE")),
                         ("xi-map", ("--step DEG", "--csv FILE", "--plot FILE"))):
        with pytest.raises(SystemExit):
            main([cmd, "--help"])
        out = capsys.readouterr().out
        for opt in options:
            assert opt in out
        assert "deg" in out


@pytest.mark.parametrize("argv,fragments", [
    (["landscape", THEORY, "--rest-main", "200"], ("--rest-main", "[-180, 180]")),
    (["landscape", THEORY, "--rest-boundary=-180.5"], ("--rest-boundary",)),
    (["landscape", THEORY, "--rest-main", "abc"], ("--rest-main",)),
    (["landscape", THEORY, "--points", "3"], ("--points",)),
    (["landscape", THEORY, "--plot", "e.pdf"], ("--plot", ".svg or .png")),
    (["xi-map", THEORY, "--step", "0"], ("--step",)),
    (["xi-map", THEORY, "--csv", "out.txt"], ("--csv",)),
    (["landscape", "no-such-design.toml"], ("no-such-design.toml",)),
])
def test_bad_options_give_one_line_error(capsys, argv, fragments):
    code, _, err = run(capsys, *argv)
    assert_one_line_error(code, err, *fragments)


@pytest.mark.parametrize("extra,fragments", [
    ("[creases.main]\nkappa = -1.0\nrest_angle_deg = 10.0\n", ("creases.main", "kappa")),
    ("[creases.boundary]\nkappa = 1.0\nkappa_per_width = 0.76\nrest_angle_deg = -30.0\n",
     ("creases.boundary", "kappa")),
    ("[creases.boundary]\nkappa = 1.0\nrest_angle_deg = -190.0\n", ("rest_angle_deg", "180")),
    ("[pet]\ncreases = [\"hinge\"]\n", ("pet", "hinge")),
])
@pytest.mark.parametrize("command", ["landscape", "xi-map"])
def test_bad_design_values_give_one_line_error(capsys, tmp_path, extra, fragments, command):
    f = tmp_path / "bad.toml"
    f.write_text(BASE + extra)
    code, _, err = run(capsys, command, str(f))
    assert_one_line_error(code, err, "bad.toml", *fragments)


def test_error_through_real_process_has_no_traceback():
    p = subprocess.run([sys.executable, "-m", "leaffab", "landscape", THEORY, "--rest-main", "181"],
                       capture_output=True, text=True)
    assert p.returncode == 2 and p.stdout == ""
    assert p.stderr.count("\n") == 1 and p.stderr.startswith("leaffab: error:")


def test_landscape_does_not_import_matplotlib_or_shapely_unless_plotting():
    code = (
        "import sys, io, contextlib\n"
        "from leaffab.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        f"    main(['landscape', {THEORY!r}, '--json'])\n"
        "print(sorted(m for m in ('matplotlib', 'shapely', 'scipy.optimize', 'ezdxf') if m in sys.modules))\n"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert p.stdout.strip() == "[]"
