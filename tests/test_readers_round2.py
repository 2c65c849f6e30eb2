"""Exports of machines not seen before: the table, the units, the names, the cycles and the channels
that real machines write (fixtures of tests/make_reader_fixtures_2.py, each with its forward model's
truth), read the way docs/model.md §7 needs them."""

from __future__ import annotations

import importlib.util
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from leaffab.calibration import calibrate_file
from leaffab.errors import LeaffabError

HERE = Path(__file__).resolve().parent
_spec = importlib.util.spec_from_file_location("make_reader_fixtures_2", HERE / "make_reader_fixtures_2.py")
fx = sys.modules.setdefault("make_reader_fixtures_2", importlib.util.module_from_spec(_spec))
_spec.loader.exec_module(fx)


@pytest.fixture(scope="module")
def fixtures(tmp_path_factory):
    d = tmp_path_factory.mktemp("layouts2")
    return {w.__name__: w(d) for w in fx.WRITERS}


def _calibrate(f, **extra):
    kw = dict(f.kwargs, **extra)
    if not f.angle_moment:
        kw.update(flap_length_mm=f.flap_length_mm, initial_angle_deg=f.initial_angle_deg)
    return calibrate_file(f.path, width_mm=f.width_mm, **kw)


def _inspect(run_cli, path, *args) -> dict:
    code, out, err = run_cli("inspect", path, *args, "--json")
    assert code == 0, err
    return json.loads(out)


@pytest.mark.parametrize("name", [w.__name__ for w in fx.WRITERS])
def test_each_new_machine_layout_calibrates_to_its_forward_models_truth(fixtures, name):
    f = fixtures[name]
    r = _calibrate(f)
    assert r.kappa_per_width == pytest.approx(f.kappa_per_width, rel=0.01), f.mimics
    assert r.rest_angle_deg == pytest.approx(f.rest_deg, abs=0.3), f.mimics
    assert r.cycles_found == f.cycles, f.mimics


# --- the right table, or a question that names the choices ---------------------------------------------

def test_inspect_lists_every_table_and_which_was_read(fixtures, run_cli):
    doc = _inspect(run_cli, fixtures["bluehill_csv_specimen_table"].path)
    tables = doc["tables"]
    assert [t["block"] for t in tables] == [1, 2] and [t["chosen"] for t in tables] == [False, True]
    assert tables[0]["rows"] == 3  # a specimen table: too few rows for a cyclic test
    assert tables[1]["header_line"] == 9 and tables[1]["units_line"] == 10 and tables[1]["line"] == 11
    assert set(tables[1]["roles"]) >= {"time", "displacement", "force"}
    assert doc["block"] == 2
    xlsx = _inspect(run_cli, fixtures["bluehill_xlsx_results_first"].path)
    assert xlsx["sheet"] == "Raw Data"
    assert [(t["sheet"], t["chosen"]) for t in xlsx["tables"]] == [("Results", False), ("Raw Data", True)]


def test_an_error_about_the_chosen_table_names_the_others_and_their_flag(fixtures, run_cli):
    f = fixtures["bluehill_csv_specimen_table"]
    code, _, err = run_cli("calibrate", f.path, "--width", "25", "--flap-length", "20", "--initial-angle", "100",
                           "--block", "1")
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert "block 2 (line 11, 801 rows" in err and "choose it with --block 2" in err


def test_the_header_is_the_named_row_above_a_sample_row_and_stacked_samples_share_it(fixtures, run_cli):
    doc = _inspect(run_cli, fixtures["trapezium_sample_rows"].path)
    assert [c["role"] for c in doc["columns"]] == ["time", "displacement", "force"]
    assert doc["columns"][1]["name"] == "ｽﾄﾛｰｸ"  # as written; matched after NFKC
    assert [(s["specimen"], s["layout"]) for s in doc["specimens"]] == [(1, "stacked"), (2, "stacked")]
    second = _inspect(run_cli, fixtures["trapezium_sample_rows"].path, "--specimen", "2")
    assert second["block"] == 2 and second["specimen"] == 2 and second["columns"][2]["unit"] == "kgf"


def test_a_key_value_preamble_with_numbers_is_not_taken_for_the_data(fixtures, run_cli):
    doc = _inspect(run_cli, fixtures["mecmesin_preamble"].path)
    assert doc["blocks"] == 2 and doc["block"] == 2
    assert {c["name"]: c["role"] for c in doc["columns"]} == {"Time": "time", "Load": "force", "Distance": "displacement"}


def test_nul_padding_does_not_make_a_text_file_binary(fixtures, run_cli, tmp_path):
    code, out, _ = run_cli("inspect", fixtures["deben_nul_padding"].path)
    assert code == 0 and "48 NUL padding bytes ignored" in out
    inside = tmp_path / "inside.txt"  # NULs inside the text are binary data still
    inside.write_bytes(b"Time s\tForce N\n1\x00\x002\t3\n" * 20)
    code, _, err = run_cli("inspect", inside)
    assert code == 2 and "binary data" in err


# --- units from a maintained units library ----------------------------------------------------------

# (spelling, quantity, factor to mm / N / N mm / s / rad), factors from the units' definitions
SPELLINGS = [
    ("gf", "force", 9.80665e-3), ("kgf", "force", 9.80665), ("kp", "force", 9.80665), ("lbf", "force", 4.4482216152605),
    ("lbs", "force", 4.4482216152605), ("ozf", "force", 4.4482216152605 / 16), ("kN", "force", 1e3),
    ("mN", "force", 1e-3), ("in·lb", "moment", 4.4482216152605 * 25.4), ("lbf-in", "moment", 4.4482216152605 * 25.4),
    ("N·mm", "moment", 1.0), ("N.m", "moment", 1e3), ("N m", "moment", 1e3), ("Nm", "moment", 1e3),
    ("N·m", "moment", 1e3), ("kgf·cm", "moment", 98.0665), ("ozf·in", "moment", 4.4482216152605 / 16 * 25.4),
    ("min", "time", 60.0), ("h", "time", 3600.0), ("sec", "time", 1.0), ("ms", "time", 1e-3),
    ("mm", "length", 1.0), ("µm", "length", 1e-3), ("in", "length", 25.4), ("cm", "length", 10.0),
    ("deg", "angle", math.pi / 180), ("°", "angle", math.pi / 180), ("Grad", "angle", math.pi / 180),
    ("rad", "angle", 1.0),
]


@pytest.mark.parametrize("spelling,quantity,factor", SPELLINGS)
def test_every_unit_spelling_reads_as_its_definition(spelling, quantity, factor):
    from leaffab.readers.units import factor as unit_factor, quantity_of

    assert unit_factor(quantity, spelling) == pytest.approx(factor, rel=1e-12)
    assert unit_factor(quantity, f"[{spelling}]") == pytest.approx(factor, rel=1e-12)
    assert quantity_of(spelling) in (quantity, "mass" if quantity == "force" else quantity)


@pytest.mark.parametrize("layout", ["space", "comma", "brackets", "units row"])
def test_a_unit_is_read_after_a_space_a_comma_in_brackets_or_on_a_units_row(tmp_path, layout):
    from leaffab.readers import read_data

    names = {"space": "Extension mm\tLoad gf", "comma": "Extension, mm\tLoad, gf",
             "brackets": "Extension [mm]\tLoad (gf)", "units row": "Extension\tLoad\nmm\tgf"}[layout]
    p = tmp_path / "t.txt"
    p.write_text(names + "\n" + "".join(f"{i % 7}\t{100 * (i % 5)}\n" for i in range(40)))
    r = read_data(p)
    assert r.roles["force"].unit == "gf" and r.roles["displacement"].unit == "mm"
    assert r.values("force")[1] == pytest.approx(100 * 9.80665e-3)
    assert r.unit_source(r.roles["force"]) == "read"


def test_grams_force_after_a_comma_are_not_read_as_newtons_with_force_col(fixtures):
    f = fixtures["mach1_comma_units"]
    r = _calibrate(f, columns={"force": "Fz", "displacement": "Position (z)"})
    assert r.kappa_per_width == pytest.approx(f.kappa_per_width, rel=0.01)  # not 102 times stiffer


def test_an_assumed_force_or_length_unit_is_refused_unless_assume_units(run_cli, tmp_path):
    import importlib

    gen = fx.gen
    s = gen.simulate(gen.Truth(n_cycles=4, points_per_cycle=200, tau_cycles=0.5, seed=60))
    p = gen.write_table(tmp_path / "bare.csv", ["Extension", "Load"],
                        [[f"{v:.4f}" for v in s["extension_mm"]], [f"{v:.5f}" for v in s["load_N"]]])
    doc = _inspect(run_cli, p)
    assert [(c["unit"], c["unit_source"]) for c in doc["columns"]] == [("mm", "assumed"), ("N", "assumed")]
    code, out, err = run_cli("inspect", p)
    assert "unit mm (assumed)" in out
    args = ("calibrate", p, "--width", "25", "--flap-length", "20", "--initial-angle", "100")
    code, _, err = run_cli(*args)
    assert code == 2 and "names no unit" in err and "'Extension' as mm" in err and "--assume-units" in err
    code, out, err = run_cli(*args, "--assume-units", "--json")
    assert code == 0, err
    assert json.loads(out)["kappa_per_width"]["value"] == pytest.approx(0.76, rel=0.01)
    importlib.invalidate_caches()


# --- names normalised and broad; roles inferred from units ---------------------------------------------

@pytest.mark.parametrize("name,role", [("ｽﾄﾛｰｸ", "displacement"), ("ストローク", "displacement"),
                                       ("Elongation", "displacement"), ("Distance", "displacement"),
                                       ("Stroke", "displacement"), ("Maschine", "displacement"),
                                       ("Ch 1 Weg", "displacement"), ("Position (z)", "displacement"), ("Fz", "force"),
                                       ("ＬＯＡＤ", "force"), ("PRÜFZEIT", "time"), ("Conteggio cicli", "cycle")])
def test_names_match_after_nfkc_and_case_folding(name, role):
    from leaffab.readers.names import match

    assert match(name)[0] == role


def test_roles_no_name_matches_are_inferred_from_units_and_said_so(run_cli, tmp_path):
    p = tmp_path / "kanal.csv"
    p.write_text("Zeitpunkt (s);Kanal 1 (mm);Kanal 2 (N);Bemerkung\n"
                 + "".join(f"{i};{i % 7};{i % 5};ok\n" for i in range(50)))
    doc = _inspect(run_cli, p)
    got = {c["name"]: (c["role"], c["role_source"]) for c in doc["columns"]}
    assert got["Kanal 1 (mm)"] == ("displacement", "inferred") and got["Kanal 2 (N)"] == ("force", "inferred")
    assert got["Zeitpunkt (s)"] == ("time", "inferred") and got["Bemerkung"] == (None, None)
    code, out, _ = run_cli("inspect", p)
    assert "force (inferred)" in out and "inferred to be the force from its unit N" in out


# --- every role can be switched off; an empty or constant column is ignored ----------------------------

def test_an_empty_channel_in_volts_is_ignored_with_a_note(fixtures, run_cli):
    f = fixtures["mts_it_empty_angle"]
    r = _calibrate(f)
    assert any("'Angolo' is named like the angle but is in V" in n for n in r.notes)
    doc = _inspect(run_cli, f.path, "--angle-col", "none")
    assert {c["name"]: c["role"] for c in doc["columns"]}["Angolo"] is None


def test_a_constant_channel_is_ignored_and_every_role_can_be_switched_off(run_cli, tmp_path):
    gen = fx.gen
    s = gen.simulate(gen.Truth(n_cycles=4, points_per_cycle=200, tau_cycles=0.5, seed=61))
    n = s["time_s"].size
    p = gen.write_table(tmp_path / "c.csv", ["Time (s)", "Extension (mm)", "Load (N)", "Angle (deg)", "Torque (N mm)"],
                        [[f"{v:.3f}" for v in s["time_s"]], [f"{v:.4f}" for v in s["extension_mm"]],
                         [f"{v:.5f}" for v in s["load_N"]], ["-1000000"] * n, ["0"] * n])
    r = calibrate_file(p, width_mm=25, flap_length_mm=20, initial_angle_deg=100)
    assert r.kappa_per_width == pytest.approx(0.76, rel=0.01)
    assert any("'Angle (deg)' is constant (-1e+06 in every row): it was ignored" in x for x in r.notes)
    assert any("'Torque (N mm)' is zero in every row: it was ignored" in x for x in r.notes)
    for role in ("time", "angle", "moment", "cycle"):
        doc = _inspect(run_cli, p, f"--{role}-col", "none")
        assert role not in {c["role"] for c in doc["columns"]}
    code, _, err = run_cli("calibrate", p, "--width", "25", "--flap-length", "20", "--initial-angle", "100",
                           "--force-col", "none")
    assert code == 2 and "no force column" in err


# --- cycles by reversals -----------------------------------------------------------------------------

def _triangles(amplitudes, n=80):
    out = [np.zeros(1)]
    for a in amplitudes:
        out += [np.linspace(0, a, n + 1)[1:], np.linspace(a, 0, n + 1)[1:]]
    return np.concatenate(out)


@pytest.mark.parametrize("amplitudes", [[8.0] * 5, list(np.linspace(0.5, 8, 10)), [2, 8, 2, 8, 2, 8]])
def test_cycles_are_counted_from_turning_points_whatever_the_amplitudes(amplitudes):
    from leaffab.calibration.cycles import from_reversals

    x = _triangles(amplitudes) + np.random.default_rng(3).normal(0, 1e-3, 1 + 160 * len(amplitudes))
    cycles = from_reversals(x)
    assert len(cycles) == len(amplitudes) and all(c.complete for c in cycles)
    for c, k in zip(cycles, range(len(amplitudes))):  # by construction: valley at 160 k, peak 80 rows later
        assert abs(c.start - 160 * k) <= 3 and abs(c.peak - (160 * k + 80)) <= 3


def test_partial_unloading_and_a_dwells_jitter_are_counted_right():
    from leaffab.calibration.cycles import from_reversals

    rng = np.random.default_rng(4)
    seg = [np.linspace(0, 9, 100)]
    for _ in range(6):
        seg += [np.linspace(9, 4.5, 50)[1:], np.linspace(4.5, 9, 50)[1:],
                9 + 0.02 * np.sin(np.arange(30))]  # a dwell at the peak with 0.2 % jitter
    seg.append(np.linspace(9, 0, 100)[1:])
    x = np.concatenate(seg) + rng.normal(0, 1e-3, sum(s.size for s in seg))
    cycles = from_reversals(x)
    assert len(cycles) == 7 and all(c.complete for c in cycles)


def test_glitches_and_end_of_test_zero_rows_are_ignored_with_a_warning(fixtures):
    r = _calibrate(fixtures["mts793_growing_glitch"])
    assert r.cycles_found == 10
    assert any("5 rows at the end" in w and "zero in every used column" in w for w in r.warnings)
    assert any("1 row (first: line 704)" in w and "glitches" in w for w in r.warnings)


def test_a_loading_branch_spanning_two_cycles_is_an_error_naming_the_cycle(fixtures):
    f = fixtures["cycle_column_every_two"]
    with pytest.raises(LeaffabError) as err:
        calibrate_file(f.path, width_mm=25, flap_length_mm=20, initial_angle_deg=100)
    msg = str(err.value)
    assert "cycle 4 (lines 1203 to 1502)" in msg and "spans more than one loading cycle" in msg
    assert "--cycle-col none" in msg


def test_a_fit_with_r_squared_below_0_9_is_an_error_naming_the_cycle(tmp_path):
    # a loading branch that is a step (contact, then a constant moment), not the line M = k (rest - rho)
    angle = np.degrees(np.concatenate([np.linspace(1.6, 1.0, 120), np.linspace(1.0, 1.6, 120)] * 3))
    m = np.where(angle < 85, 10.0, 0.0) + 0.3 * np.sin(np.arange(angle.size) * 0.7)
    m = np.where(np.diff(np.concatenate(([angle[0]], angle))) <= 0, m + 0.02 * (85 - angle).clip(0), 0.5 * m)
    p = fx.gen.write_table(tmp_path / "step.csv", ["Angle (deg)", "Moment (N mm)"],
                           [[f"{v:.4f}" for v in angle], [f"{v:.4f}" for v in m]])
    with pytest.raises(LeaffabError) as err:
        calibrate_file(p, width_mm=25)
    assert "cycle 3" in str(err.value) and "R^2 = " in str(err.value) and "< 0.9" in str(err.value)


# --- side-by-side specimens; tensile and compression in their own words --------------------------------

def test_side_by_side_specimens_are_listed_and_chosen(fixtures, run_cli):
    f = fixtures["catman_side_by_side"]
    doc = _inspect(run_cli, f.path)
    assert [(s["specimen"], s["layout"]) for s in doc["specimens"]] == [(1, "side by side"), (2, "side by side")]
    assert doc["specimens"][1]["columns"] == ["Zeit", "Ch 1 Weg", "Ch 2 Kraft"]  # names written once
    first = _calibrate(f, specimen=None)
    assert first.kappa_per_width == pytest.approx(0.6, rel=0.01) and first.rest_angle_deg == pytest.approx(75, abs=0.3)
    assert any("2 specimens side by side; specimen 1 was read" in n for n in first.notes)
    second = _inspect(run_cli, f.path, "--specimen", "2")
    assert second["rows"] == 641 and second["specimen"] == 2


def _collapse(path: Path, header: list[str], preamble=()) -> Path:
    rng = np.random.default_rng(1)
    d = np.linspace(0, 8, 400)
    f = np.where(d < 5, 0.4 * d, 2.0 - 0.5 * (d - 5)) + rng.normal(0, 0.004, d.size)
    d, f = np.concatenate([d, d[::-1], d]), np.concatenate([f, np.maximum(0.2 * f[::-1], 0), f])
    return fx.gen.write_table(path, header, [[f"{v:.4f}" for v in d], [f"{v:.5f}" for v in f]], preamble=preamble)


def test_tensile_and_compression_tests_get_messages_in_their_own_words(tmp_path):
    kw = dict(width_mm=25, flap_length_mm=20, initial_angle_deg=100)
    pull = _collapse(tmp_path / "pull.csv", ["Tensile extension (mm)", "Load (N)"], preamble=["Test type,Tension"])
    with pytest.raises(LeaffabError) as err:
        calibrate_file(pull, **kw)
    msg = str(err.value).split(": ", 1)[1]  # without the file's path
    assert "still being stretched" in msg and "pull-to-break" in msg
    assert "compress" not in msg and "crush" not in msg
    push = _collapse(tmp_path / "push.csv", ["Compressive extension (mm)", "Load (N)"])
    with pytest.raises(LeaffabError) as err:
        calibrate_file(push, **kw)
    assert "still being compressed" in str(err.value) and "crush test" in str(err.value)
