"""``leaffab calibrate A B C``: replicate coupons pooled into one calibration, and the prediction
interval of h* from their spread (docs/model.md §7)."""

from __future__ import annotations

import importlib.util
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
_spec = importlib.util.spec_from_file_location("generate_example", ROOT / "calibration" / "generate_example.py")
gen = sys.modules.setdefault("generate_example", importlib.util.module_from_spec(_spec))
_spec.loader.exec_module(gen)

DESIGN = ROOT / "templates" / "paper-prototype.toml"
FIXTURE = ("--width", "25", "--flap-length", "20", "--initial-angle", "100")
# three synthetic specimens of one make, each with its own true spring
TRUTHS = [gen.Truth(n_cycles=6, tau_cycles=1.0, kappa_per_width_final=k, rest_final_deg=r, seed=30 + i)
          for i, (k, r) in enumerate([(0.74, 71.0), (0.78, 72.5), (0.76, 71.9)])]


@pytest.fixture(scope="module")
def replicates(tmp_path_factory):
    d = tmp_path_factory.mktemp("replicates")
    return [gen.write_instron(d / f"coupon-{i + 1}.csv", t) for i, t in enumerate(TRUTHS)]


@pytest.fixture(scope="module")
def pooled(replicates, tmp_path_factory):
    from leaffab.cli import main

    out = tmp_path_factory.mktemp("pooled") / "CAL.json"
    assert main(["calibrate", *map(str, replicates), *FIXTURE, "-o", str(out)]) == 0
    return out


def test_pooled_cal_json_holds_each_fit_their_mean_and_spread(replicates, pooled):
    from leaffab.calibration import calibrate_file

    doc = json.loads(pooled.read_text())
    singles = [calibrate_file(p, width_mm=25, flap_length_mm=20, initial_angle_deg=100) for p in replicates]
    k = np.array([s.kappa_per_width for s in singles])
    r = np.array([s.rest_angle_deg for s in singles])
    assert [s["kappa_per_width"]["value"] for s in doc["specimens"]] == pytest.approx(k, rel=1e-12)
    spread = doc["between_specimen"]
    assert spread["n"] == 3
    assert spread["kappa_per_width"]["mean"] == pytest.approx(k.mean()) == doc["kappa_per_width"]["value"]
    assert spread["kappa_per_width"]["sd"] == pytest.approx(np.std(k, ddof=1))
    assert spread["rest_angle"]["sd"] == pytest.approx(np.std(r, ddof=1))
    assert doc["kappa_per_width"]["stderr"] == pytest.approx(np.std(k, ddof=1) / math.sqrt(3))
    assert spread["correlation"] == pytest.approx(np.corrcoef(k, r)[0, 1])
    from scipy import stats

    assert spread["t95"] == pytest.approx(stats.t.ppf(0.975, 2), rel=1e-10)
    # the forward models' truths: the mean is within the spread of the specimens' true values
    assert doc["kappa_per_width"]["value"] == pytest.approx(np.mean([t.kappa_per_width_final for t in TRUTHS]), rel=0.01)
    assert doc["rest_angle"]["value"] == pytest.approx(np.mean([t.rest_final_deg for t in TRUTHS]), abs=0.3)
    assert [f["file"] for f in doc["source"]["files"]] == [p.name for p in replicates]


def test_the_prediction_interval_uses_the_between_specimen_spread(replicates, pooled, run_cli, tmp_path):
    """Second route: the spread propagated by hand (finite differences with another step, the
    covariance and Student's t written out here) through dE_g of the calibrated design."""
    from scipy import stats

    from leaffab.asbuilt import solve
    from leaffab.design import load_design
    from leaffab.prediction.calibrated import apply_calibration, load_calibration
    from leaffab.prediction.threshold import G_M_PER_S2, delta_E_g_J

    code, out, err = run_cli("predict", DESIGN, "--calibration", pooled, "--json")
    assert code == 0, err
    doc = json.loads(out)
    lo, hi = doc["threshold_height_interval_m"]
    design = load_design(DESIGN)
    cal = load_calibration(pooled)
    s = json.loads(pooled.read_text())["between_specimen"]
    sk, sr, rho, n = s["kappa_per_width"]["sd"], s["rest_angle"]["sd"], s["correlation"], s["n"]

    # a calibration changes the crease values of the laminate as cut, not the cut (docs/model.md §8):
    # every perturbed design keeps the covered lengths of the design's own laminate
    ab = solve(design)

    def grad(name, value):
        h = 1e-3 * abs(value)
        up = delta_E_g_J(apply_calibration(design, cal, **{name: value + h}), as_built=ab)
        down = delta_E_g_J(apply_calibration(design, cal, **{name: value - h}), as_built=ab)
        return (up - down) / (2 * h)

    gk, gr = grad("kappa_per_width", cal.kappa_per_width) * sk, grad("rest_angle_deg", cal.rest_angle_deg) * sr
    sd_J = math.sqrt(gk**2 + gr**2 + 2 * rho * gk * gr)
    half_m = stats.t.ppf(0.975, n - 1) * math.sqrt(1 + 1 / n) * sd_J / (design.ball.mass_g / 1000 * G_M_PER_S2)
    assert (hi - lo) / 2 == pytest.approx(half_m, rel=2e-3)
    # one file alone gives only its fit's error: a far narrower interval
    code, out, _ = run_cli("calibrate", replicates[0], *FIXTURE, "-o", tmp_path / "one.json")
    single = json.loads(run_cli("predict", DESIGN, "--calibration", tmp_path / "one.json", "--json")[1])
    s_lo, s_hi = single["threshold_height_interval_m"]
    assert (hi - lo) > 10 * (s_hi - s_lo)


def test_pooling_refuses_the_same_file_twice_and_names_widths_per_file(replicates, run_cli, tmp_path):
    code, _, err = run_cli("calibrate", replicates[0], replicates[0], *FIXTURE)
    assert code == 2 and "same data" in err
    code, _, err = run_cli("calibrate", *replicates, "--width", "25,25", "--flap-length", "20", "--initial-angle", "100")
    assert code == 2 and "one per file (3 files)" in err
    code, out, err = run_cli("calibrate", *replicates, "--width", "25,25,25", "--flap-length", "20",
                             "--initial-angle", "100", "--plot", tmp_path / "pool.png")
    assert code == 0 and "3 specimens pooled" in out and (tmp_path / "pool.png").read_bytes().startswith(b"\x89PNG")


def test_the_spread_key_is_the_one_the_prediction_reads():
    from leaffab.calibration.pool import SPREAD_KEY
    from leaffab.prediction.calibrated import SPREAD_KEY as READ_KEY

    assert SPREAD_KEY == READ_KEY == "between_specimen"


def test_two_specimens_pool_with_a_warning_about_the_wide_interval(replicates, run_cli):
    code, out, err = run_cli("calibrate", *replicates[:2], *FIXTURE, "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["between_specimen"]["n"] == 2 and doc["between_specimen"]["correlation"] is None
    assert any("2 specimens" in w and "t = 12.7" in w for w in doc["warnings"])


def test_a_bad_spread_in_cal_json_is_a_one_line_error(pooled, run_cli, tmp_path):
    doc = json.loads(pooled.read_text())
    doc["between_specimen"]["n"] = 1
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    code, _, err = run_cli("predict", DESIGN, "--calibration", bad)
    assert code == 2 and "between_specimen" in err and len(err.strip().splitlines()) == 1
