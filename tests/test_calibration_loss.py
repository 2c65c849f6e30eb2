"""The crease loss factor that calibrate fits from the hysteresis loop (leaffab.calibration.loss)."""

from __future__ import annotations

import importlib.util
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad

from leaffab.calibration.loss import cycle_works

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "calibration" / "pet-crease-cyclic-100.csv"


def _generator():
    if "generate_example" in sys.modules:
        return sys.modules["generate_example"]
    spec = importlib.util.spec_from_file_location("generate_example", ROOT / "calibration" / "generate_example.py")
    mod = sys.modules.setdefault("generate_example", importlib.util.module_from_spec(spec))
    spec.loader.exec_module(mod)
    return mod


def _true_eta() -> float:
    """eta of cycle 100 of the synthetic test from its generating formulas, by quadrature (no CSV,
    no leaffab): loading M = k (rest - rho), unloading 0.7 k (rest - 4 deg - rho) plus the blend."""
    g = _generator()
    t = g.Truth()
    k = t.stiffness_final_Nmm_per_rad
    rest = math.radians(t.rest_final_deg)
    a, rho0 = t.flap_length_mm, math.radians(t.initial_angle_deg)
    rho_min = 2 * math.asin(math.sin(rho0 / 2) - t.d_max_mm / a)
    shift, blend = math.radians(t.unload_shift_deg), math.radians(t.blend_deg)
    gap = k * (rest - rho_min) - t.unload_scale * k * (rest - shift - rho_min)
    w_load = quad(lambda r: k * max(rest - r, 0.0), rho_min, rho0, points=[rest])[0]
    w_unl = quad(lambda r: t.unload_scale * k * max(rest - shift - r, 0.0) + gap * math.exp(-(r - rho_min) / blend),
                 rho_min, rho0, points=[rest - shift], limit=200)[0]
    return (w_load - w_unl) / (w_load + w_unl)


def test_loss_factor_of_the_synthetic_test_matches_its_generating_model():
    from leaffab.calibration import calibrate_file

    res = calibrate_file(DATA, width_mm=25.0, flap_length_mm=20.0, initial_angle_deg=100.0)
    assert res.loss is not None and res.loss.cycle == 100
    assert res.loss.value == pytest.approx(_true_eta(), abs=0.01)
    assert res.to_json_dict()["loss_factor"]["value"] == res.loss.value


def test_an_elastic_loop_has_no_loss_and_a_scaled_unloading_has_the_stated_eta():
    rho = np.linspace(1.0, 0.5, 101)
    m_load = 10 * (1.2 - rho)
    back = rho[::-1]
    for scale in (1.0, 0.5):
        # the unloading starts at the peak angle again (a zero-width step carries no work)
        angle = np.concatenate([rho, back])
        moment = np.concatenate([m_load, scale * 10 * (1.2 - back)])
        wl, wu = cycle_works(angle, moment, 0, 100, len(angle))
        assert (wl - wu) / (wl + wu) == pytest.approx((1 - scale) / (1 + scale), abs=1e-12)


def test_drop_takes_the_loss_factor_from_cal_json(run_cli, tmp_path):
    from leaffab.resources import template_path

    cal = tmp_path / "cal.json"
    code, _, _ = run_cli("calibrate", DATA, "--width", "25", "--flap-length", "20", "--initial-angle", "100",
                         "-o", cal)
    assert code == 0
    eta = json.loads(cal.read_text())["loss_factor"]["value"]
    code, out, _ = run_cli("drop", template_path("paper-prototype"), "--height", "0.5", "--calibration", cal)
    assert code == 0 and f"loss factor       {eta:.3g} (CAL.json loss_factor" in out
    code, out, _ = run_cli("drop", template_path("paper-prototype"), "--height", "0.5", "--no-calibration")
    assert code == 0 and "loss factor       0.1 (default (a guess))" in out


@pytest.mark.parametrize("bad", ['"0,28"', "1.5", "null, \"x\": [", '"NaN"'])
def test_a_malformed_loss_factor_in_cal_json_is_named_not_replaced_by_the_guess(run_cli, tmp_path, bad):
    # before, a loss_factor that was not a number fell back silently to the default guess 0.1,
    # while kappa in the same file was validated
    from leaffab.resources import template_path

    cal = tmp_path / "cal.json"
    code, _, _ = run_cli("calibrate", DATA, "--width", "25", "--flap-length", "20", "--initial-angle", "100",
                         "-o", cal)
    assert code == 0
    text = cal.read_text()
    value = json.loads(text)["loss_factor"]["value"]
    cal.write_text(text.replace(f'"value": {json.dumps(value)}', f'"value": {bad}', 1))
    code, out, err = run_cli("drop", template_path("paper-prototype"), "--height", "0.5", "--calibration", cal)
    if bad.startswith("null"):  # the file is no JSON at all
        assert code == 2 and "not a JSON calibration file" in err
        return
    assert code == 2 and err.startswith(f"leaffab: error: {cal}: loss_factor.value is ") and out == "", err


def test_a_cal_json_without_a_loss_factor_takes_the_guess(run_cli, tmp_path):
    from leaffab.resources import template_path

    cal = tmp_path / "cal.json"
    assert run_cli("calibrate", DATA, "--width", "25", "--flap-length", "20", "--initial-angle", "100",
                   "-o", cal)[0] == 0
    doc = json.loads(cal.read_text())
    del doc["loss_factor"]
    cal.write_text(json.dumps(doc))
    code, out, _ = run_cli("drop", template_path("paper-prototype"), "--height", "0.5", "--calibration", cal)
    assert code == 0 and "loss factor       0.1 (default (a guess))" in out


@pytest.mark.parametrize("bad", ['"0,01"', "-0.1", '"inf"'])
def test_a_malformed_loss_factor_stderr_in_cal_json_is_named(run_cli, tmp_path, bad):
    # the stderr sets the loss factor's range in the window's band (docs/model.md §9); before the
    # drop inputs were one function, window and predict read it leniently and drop not at all
    from leaffab.resources import template_path

    cal = tmp_path / "cal.json"
    assert run_cli("calibrate", DATA, "--width", "25", "--flap-length", "20", "--initial-angle", "100",
                   "-o", cal)[0] == 0
    doc = json.loads(cal.read_text())
    doc["loss_factor"]["stderr"] = json.loads(bad)
    cal.write_text(json.dumps(doc))
    code, out, err = run_cli("drop", template_path("paper-prototype"), "--height", "0.5", "--calibration", cal)
    assert code == 2 and err.startswith(f"leaffab: error: {cal}: loss_factor.stderr is ") and out == "", err


def test_the_band_takes_the_loss_factor_range_from_the_cal_json_stderr(tmp_path):
    # the fitted value +- 1.96 stderr (clipped to [0, 0.95]) when the data are not synthetic; the
    # calibration file is marked real here only to reach that branch
    from types import SimpleNamespace

    from leaffab.cli import main
    from leaffab.design import load_design
    from leaffab.dynamics.answer import inputs_from_args
    from leaffab.resources import template_path

    cal = tmp_path / "cal.json"
    assert main(["calibrate", str(DATA), "--width", "25", "--flap-length", "20", "--initial-angle", "100",
                 "-o", str(cal)]) == 0
    doc = json.loads(cal.read_text())
    doc["loss_factor"] = {"value": 0.3, "stderr": 0.05}
    doc["source"] = {"file": "real-test.csv", "sha256": "0" * 64}
    doc.pop("synthetic", None)
    cal.write_text(json.dumps(doc))
    design = load_design(template_path("paper-prototype"))
    inputs = inputs_from_args(SimpleNamespace(calibration=str(cal), no_calibration=False), design)
    assert not inputs.synthetic
    assert inputs.loss_factor == 0.3 and inputs.loss_source == "CAL.json loss_factor (cal.json)"
    assert inputs.loss_range == pytest.approx((0.3 - 1.959963984540054 * 0.05, 0.3 + 1.959963984540054 * 0.05))
