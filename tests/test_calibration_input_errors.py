"""Calibration input that must be refused, or read, with a message that says what is wrong:
non-finite cells, constant columns, fits that cannot be trusted."""

from __future__ import annotations

import contextlib
import importlib.util
import io
import json
import math
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from leaffab.cli import main

ROOT = Path(__file__).resolve().parent.parent
_spec = importlib.util.spec_from_file_location("generate_example", ROOT / "calibration" / "generate_example.py")
gen = sys.modules.setdefault("generate_example", importlib.util.module_from_spec(_spec))
_spec.loader.exec_module(gen)

TRUTH = gen.Truth(n_cycles=4, points_per_cycle=200, tau_cycles=0.5, seed=3)
FIXTURE = ("--width", "25", "--flap-length", "20", "--initial-angle", "100")


def _run(*args) -> tuple[int, str, str]:
    """leaffab in-process with every Python warning turned into an error (so none can reach stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with warnings.catch_warnings(), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        warnings.simplefilter("error")
        code = main([str(a) for a in args])
    return code, out.getvalue(), err.getvalue()


def _one_line_error(args, *needles, output: Path | None = None) -> str:
    code, _, err = _run(*args)
    lines = err.strip().splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("leaffab: error: "), (code, err)
    assert "Traceback" not in err
    for needle in needles:
        assert needle in lines[0], lines[0]
    if output is not None:
        assert not output.exists()
    return lines[0]


def _table(path: Path, header: list[str], columns: list[list[str]], sep: str = ",") -> Path:
    return gen.write_table(path, header, columns, delimiter=sep)


def _sim():
    return gen.simulate(TRUTH)


def test_constant_force_column_is_an_error_not_a_rest_angle(tmp_path):
    s = _sim()
    p = _table(tmp_path / "c.csv", ["Extension (mm)", "Load (N)"],
               [[f"{v:.4f}" for v in s["extension_mm"]], ["5.000"] * s["extension_mm"].size])
    _one_line_error(("calibrate", p, *FIXTURE, "-o", tmp_path / "o.json"), "'Load (N)'", "constant", output=tmp_path / "o.json")


@pytest.mark.parametrize("width", ["1e-300", "5e-324", "1e300", "inf", "nan"])
def test_subnormal_or_absurd_width_is_refused(tmp_path, width):
    p = gen.write_instron(tmp_path / "t.csv", TRUTH)
    _one_line_error(("calibrate", p, "--width", width, "--flap-length", "20", "--initial-angle", "100"), "--width")


def test_mixed_separators_are_named_not_reported_as_one_data_row(tmp_path):
    s = gen.simulate(gen.Truth(n_cycles=50))  # 20,001 rows
    rows = [f"{d:.4f},{f:.5f}" if i < 10000 else f"{d:.4f};{f:.5f}".replace(".", ",")
            for i, (d, f) in enumerate(zip(s["extension_mm"], s["load_N"]))]
    p = tmp_path / "mixed.csv"
    p.write_text("Extension (mm),Load (N)\n" + "\n".join(rows) + "\n")
    msg = _one_line_error(("calibrate", p, *FIXTURE), "mixed separators")
    assert "only 1 data row" not in msg
    q = tmp_path / "mixed_header.csv"
    q.write_text("Extension (mm);Load (N)\n" + "\n".join(rows[:5000]) + "\n")
    _one_line_error(("calibrate", q, *FIXTURE), "mixed separators", "header (line 1) is semicolon-separated")


def test_one_column_named_for_two_roles_says_so(tmp_path):
    p = gen.write_instron(tmp_path / "t.csv", TRUTH)
    _one_line_error(("calibrate", p, *FIXTURE, "--force-col", "Load", "--displacement-col", "Load"), "'Load'",
                    "named for two roles", "--force-col", "--displacement-col")
    _one_line_error(("calibrate", p, *FIXTURE, "--displacement-col", "Load"), "'Load'", "a force unit", "--displacement-col")


def test_two_load_columns_are_not_resolved_silently(tmp_path):
    s = _sim()
    p = _table(tmp_path / "two.csv", ["Extension (mm)", "Load (N)", "Load (kN)"],
               [[f"{v:.4f}" for v in s["extension_mm"]], [f"{v:.5f}" for v in s["load_N"]],
                [f"{v / 1000:.8f}" for v in s["load_N"]]])
    _one_line_error(("calibrate", p, *FIXTURE), "two columns could be the force", "'Load (N)' and 'Load (kN)'", "--force-col")
    code, out, _ = _run("calibrate", p, *FIXTURE, "--force-col", "Load (kN)", "--json")
    assert code == 0 and json.loads(out)["kappa_per_width"]["value"] == pytest.approx(0.76, rel=0.01)


@pytest.mark.parametrize("value", ["NaN", "Infinity", "-Infinity"])
def test_non_finite_value_in_cal_json_is_refused_naming_the_file(tmp_path, value):
    cal = tmp_path / "CAL.json"
    cal.write_text('{"kappa_per_width": {"value": %s, "stderr": 0.01, "unit": "N*mm/rad/mm"}, '
                   '"rest_angle": {"value": 70, "stderr": 0.1, "unit": "deg"}}' % value)
    _one_line_error(("predict", ROOT / "templates" / "paper-prototype.toml", "--calibration", cal), "CAL.json", "kappa_per_width.value", "not a finite number")


def test_a_long_test_gives_a_small_figure_but_every_point_is_fitted(tmp_path):
    # 400,001 rows (the 1,000,000-row case is in benchmarks/bench_calibration.py: too slow
    # for the suite); undecimated, this figure was about 10 MB
    t = gen.Truth(n_cycles=50, points_per_cycle=8000, tau_cycles=2.0)
    p = gen.write_instron(tmp_path / "big.csv", t)
    svg = tmp_path / "cal.svg"
    code, out, err = _run("calibrate", p, *FIXTURE, "--plot", svg, "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["points_fitted"] > 2000  # more than the figure draws: the fit used every point
    assert doc["kappa_per_width"]["value"] == pytest.approx(0.76, rel=0.01)
    assert svg.stat().st_size < 1_500_000


def _monotonic_crush(path: Path, *, unload: bool) -> Path:
    rng = np.random.default_rng(1)
    d = np.linspace(0, 8, 930)
    f = np.where(d < 5, 0.4 * d, 2.0 - 0.5 * (d - 5)) + rng.normal(0, 0.004, d.size)
    if unload:
        d, f = np.concatenate([d, d[::-1]]), np.concatenate([f, np.maximum(0.2 * f[::-1], 0)])
    return _table(path, ["Extension (mm)", "Load (N)"], [[f"{v:.4f}" for v in d], [f"{v:.5f}" for v in f]])


def test_monotonic_crush_test_is_not_given_a_cycle_fit(tmp_path):
    _one_line_error(("calibrate", _monotonic_crush(tmp_path / "crush.csv", unload=False), *FIXTURE), "never goes back",
                    "crush test")
    _one_line_error(("calibrate", _monotonic_crush(tmp_path / "crush2.csv", unload=True), *FIXTURE), "'Load (N)'",
                    "collapse")


def test_negative_stiffness_is_named_as_such_with_the_moment_column(tmp_path):
    s = _sim()
    # moment that grows as the fold opens: the crease "pulls" (a sign error, or not a crease test)
    m = np.where(s["loading"], 5 + 10 * (s["angle_rad"] - s["angle_rad"].min()), 0.0)
    p = _table(tmp_path / "neg.csv", ["Angle (rad)", "Moment (N mm)"],
               [[f"{v:.6f}" for v in s["angle_rad"]], [f"{v:.5f}" for v in m]])
    _one_line_error(("calibrate", p, "--width", "25"), "'Moment (N mm)'", "negative stiffness")


def test_short_loading_branch_is_warned_about_with_the_threshold(tmp_path):
    t = gen.Truth(n_cycles=4, points_per_cycle=100, tau_cycles=0.5, rest_final_deg=55.0)
    code, out, err = _run("calibrate", gen.write_instron(tmp_path / "short.csv", t), *FIXTURE, "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["points_fitted"] < 20
    assert any("fewer than 20" in w and "17 %" in w for w in doc["warnings"]), doc["warnings"]


def test_no_loading_above_noise_names_the_empty_branch(tmp_path):
    s = _sim()
    noise = np.random.default_rng(2).normal(0, 0.004, s["load_N"].size)
    p = _table(tmp_path / "flat.csv", ["Extension (mm)", "Load (N)"],
               [[f"{v:.4f}" for v in s["extension_mm"]], [f"{v:.5f}" for v in noise]])
    code, _, err = _run("calibrate", p, *FIXTURE)
    assert code == 2 and "'Load (N)'" in err and "Traceback" not in err


# --- fuzz: any CSV content gives either a calibration or the one-line error -------------------------

_CELLS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True, width=32).map(lambda v: f"{v:.6g}"),
    st.integers(-5, 5).map(str),
    st.sampled_from(["", "NaN", "inf", "overload", "-", "1,5", "3-Stretch", '"', "1e999", "\u00e9"]),
)
_HEADERS = st.lists(st.sampled_from(["Extension (mm)", "Load (N)", "Load (kN)", "Total Cycle Count", "Time (s)",
                                     "Weg", "Kraft (mm)", "Angle (deg)", "Moment (N m)", "x", ""]), min_size=1,
                    max_size=4)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(header=_HEADERS, sep=st.sampled_from([",", ";", "\t"]),
       rows=st.lists(st.lists(_CELLS, min_size=1, max_size=4), min_size=0, max_size=40),
       tail=st.sampled_from(["", "ramp", "cycles"]))
def test_fuzzed_csv_gives_a_result_or_exactly_the_error_contract(header, sep, rows, tail):
    lines = [sep.join(header)] + [sep.join(r) for r in rows]
    if tail:  # a real-looking block after the garbage, so the fuzz reaches the fit, not only the reader
        n = 200 if tail == "ramp" else 50
        x = np.abs(np.sin(np.linspace(0, 3 * math.pi if tail == "cycles" else 0.5 * math.pi, n)))
        lines += [sep.join([f"{6 * v:.4f}", f"{2 * v:.4f}"] + ["1"] * (len(header) - 2)) for v in x]
    with tempfile.TemporaryDirectory() as d:
        data, out = Path(d) / "f.csv", Path(d) / "CAL.json"
        data.write_text("\n".join(lines) + "\n", encoding="utf-8")
        code, stdout, err = _run("calibrate", data, *FIXTURE, "-o", out)
        assert code in (0, 2), err
        assert "Traceback" not in err
        if code == 2:
            lines_err = err.strip().splitlines()
            assert len(lines_err) == 1 and lines_err[0].startswith("leaffab: error: "), err
            assert not out.exists() and sorted(p.name for p in Path(d).iterdir()) == ["f.csv"]
        else:
            doc = json.loads(out.read_text())
            assert math.isfinite(doc["kappa_per_width"]["value"]) and math.isfinite(doc["rest_angle"]["value"])


def test_no_recognised_column_lists_every_column_with_its_unit(tmp_path):
    p = tmp_path / "odd.csv"
    # two columns in newtons and none named like the force: the force cannot be inferred from the units
    p.write_text("Zeitpunkt (s);Kanal 1 (mm);Kanal 2 (N);Kanal 3 (N);Bemerkung\n"
                 + "".join(f"{i};{i % 7};{i % 5};{i % 3};ok\n" for i in range(50)))
    _one_line_error(("calibrate", p, *FIXTURE), "no force column", "'Kanal 1' [mm]", "'Kanal 2' [N]",
                    "'Bemerkung' [no unit] (text)", "are all in force units")


_PREFIXES = st.sampled_from([b"", b"\xef\xbb\xbf", b"\xff\xfe", b"\xfe\xff", b"PK\x03\x04",
                             b"\xd0\xcf\x11\xe0\xa1\xb1\x1a\xe1", b"Load (N),Extension (mm)\n"])


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(prefix=_PREFIXES, body=st.binary(max_size=600))
def test_fuzzed_bytes_give_a_reading_or_exactly_the_error_contract(prefix, body):
    with tempfile.TemporaryDirectory() as d:
        data = Path(d) / "f.dat"
        data.write_bytes(prefix + body)
        code, _, err = _run("inspect", data, "--json")
        assert code in (0, 2) and "Traceback" not in err, err
        if code == 2:
            lines = err.strip().splitlines()
            assert len(lines) == 1 and lines[0].startswith("leaffab: error: "), err
