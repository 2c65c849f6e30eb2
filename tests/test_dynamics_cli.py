"""The drop answer on the command line, in the report and in tune (docs/model.md §9)."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from leaffab.resources import bundled_dir, template_path


@pytest.fixture(scope="module")
def window_doc():
    """``leaffab window --json`` of the bundled prototype (once for the module)."""
    import io
    from contextlib import redirect_stdout

    from leaffab.cli import main

    buf = io.StringIO()
    with redirect_stdout(buf):
        assert main(["window", str(template_path("paper-prototype")), "--json"]) == 0
    return json.loads(buf.getvalue())


def test_window_json_keeps_its_keys_and_flags_the_synthetic_calibration(window_doc):
    assert {"h_trigger_m", "h_escape_m", "escape_search_limit_m", "margin_height_m", "sweep", "sensitivity",
            "h_star_m", "h_star_interval_m", "restitution", "loss_factor", "loss_factor_source", "leaf_mass_g",
            "ball_mass_g", "design"} <= set(window_doc)
    assert window_doc["calibration_synthetic"] is True
    assert "SYNTHETIC" in window_doc["loss_factor_source"]
    assert window_doc["h_trigger_m"] > window_doc["h_star_m"]
    assert window_doc["h_escape_m"] is None or window_doc["h_escape_m"] > window_doc["h_trigger_m"]
    assert all(set(r) == {"height_m", "outcome"} for r in window_doc["sweep"])
    assert "h_trigger_band_m" not in window_doc


def test_window_band_brackets_both_ends_and_says_what_it_covers(run_cli):
    code, out, err = run_cli("window", template_path("paper-prototype"), "--json", "--band")
    assert code == 0, err
    doc = json.loads(out)
    lo, hi = doc["h_trigger_band_m"]
    assert lo < doc["h_trigger_m"] < hi
    assert len(doc["h_escape_band_m"]) == 2
    if doc["h_escape_m"] is not None:
        assert doc["h_escape_band_m"][0] <= doc["h_escape_m"]
    assert "one at a time" in doc["band_covers"] and "root-sum-square" in doc["band_covers"]
    inputs = {r["input"] for r in doc["sensitivity"]}
    assert {"kappa_per_width", "rest_angle", "loss_factor", "modulus_MPa", "restitution", "friction",
            "plate_restitution", "paper_density", "adhesive_density"} <= inputs
    # the band is the root-sum-square of the larger shift of each input each way (a hand recomputation)
    down = up = 0.0
    for name in inputs:
        ds = [r["h_trigger_m"] - doc["h_trigger_m"] for r in doc["sensitivity"] if r["input"] == name]
        down += max([0.0] + [-d for d in ds]) ** 2
        up += max([0.0] + ds) ** 2
    assert lo == pytest.approx(doc["h_trigger_m"] - down ** 0.5)
    assert hi == pytest.approx(doc["h_trigger_m"] + up ** 0.5)


def test_predict_json_adds_both_ends_and_the_synthetic_flag(run_cli, window_doc):
    code, out, err = run_cli("predict", template_path("paper-prototype"), "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert doc["h_trigger_m"] == window_doc["h_trigger_m"]
    assert doc["h_escape_m"] == window_doc["h_escape_m"]
    assert doc["escape_search_limit_m"] == window_doc["escape_search_limit_m"]
    assert doc["calibration_synthetic"] is True
    assert "threshold_height_m" in doc and "h_trigger_band_m" not in doc
    code, out, _ = run_cli("predict", template_path("paper-prototype"))
    assert "triggers from" in out and "holds up to" in out and "SYNTHETIC" in out


def test_a_calibration_file_that_is_not_synthetic_is_not_flagged(run_cli, tmp_path):
    src = bundled_dir("calibration") / "pet-crease-cyclic-100.csv"
    text = src.read_text().replace(" (SYNTHETIC, calibration/generate_example.py)", "")
    assert "synthetic" not in text.lower()
    real = tmp_path / "measured.csv"
    real.write_text(text)
    from leaffab.prediction.synthetic import cal_json_is_synthetic, calibration_path_is_synthetic

    assert not calibration_path_is_synthetic(real)
    assert calibration_path_is_synthetic(src)
    copy = tmp_path / "copy.csv"
    shutil.copy(src, copy)
    assert calibration_path_is_synthetic(copy)
    assert cal_json_is_synthetic({"synthetic": True})
    # a CAL.json made from the bundled data records its hash: still synthetic, wherever it lies
    code, out, err = run_cli("calibrate", copy, "--width", "25", "--flap-length", "20", "--initial-angle", "100",
                             "-o", tmp_path / "cal.json")
    assert code == 0, err
    copy.unlink()
    assert calibration_path_is_synthetic(tmp_path / "cal.json")


def test_drop_json_contract_and_outcomes(run_cli, window_doc):
    design = template_path("paper-prototype")
    ht = window_doc["h_trigger_m"]
    for h, expected in ((0.9 * ht, "no_trigger"), (1.3 * ht, "grasp")):
        code, out, err = run_cli("drop", design, "--height", f"{h * 1000:.1f}", "--json")
        assert code == 0, err
        doc = json.loads(out)
        assert {"outcome", "height_m", "offset_mm", "series", "t_decided_s", "note", "max_overlap_mm"} <= set(doc)
        s = doc["series"]
        keys = ("t_s", "ball_z_m", "ball_v_m_s", "psi_deg", "E_mech_J", "E_lost_J", "leaf_z_m")
        assert len({len(s[k]) for k in keys}) == 1
        total = np.array(s["E_mech_J"]) + np.array(s["E_lost_J"])
        assert np.ptp(total) / total[0] < 1e-5
        assert doc["outcome"] == expected


def test_report_headline_gives_the_window_and_h_star_and_judges_the_papers_drop(run_cli, tmp_path, window_doc):
    code, _, err = run_cli("report", template_path("paper-prototype"), "-o", tmp_path / "r.html")
    assert code == 0, err
    data = json.loads((tmp_path / "r.json").read_text())
    pred = data["prediction"]
    assert pred["h_trigger_m"] == window_doc["h_trigger_m"]
    assert pred["calibration_synthetic"] is True
    # the contract's keys also at the top of report.json, as in predict --json
    assert data["h_trigger_m"] == window_doc["h_trigger_m"] and data["h_escape_m"] == window_doc["h_escape_m"]
    assert data["calibration_synthetic"] is True and data["escape_search_limit_m"] > 1.0
    assert data["window"]["paper"]["verdict"].startswith("the paper's 360 mm grasp lies")
    html = (tmp_path / "r.html").read_text()
    headline = html.split('<div class="headline">', 1)[1].split("</div>", 1)[0]
    assert "triggers the grasp from" in headline and "h* =" in headline and "SYNTHETIC" in headline
    assert f"{window_doc['h_trigger_m'] * 1000:.1f} mm" in headline
    assert "Capture window (drop simulation)" in html and "360 mm" in html


def test_tune_target_window_picks_the_largest_margin_and_the_tuned_design_holds_the_drop(run_cli, tmp_path):
    tuned = tmp_path / "tuned.toml"
    code, out, err = run_cli("tune", template_path("paper-prototype"), "--target-window", "600", "--json",
                             "-o", tuned)
    assert code == 0, err
    doc = json.loads(out)
    best = doc["best"]
    assert best["margin_log"] == max(t["margin_log"] for t in doc["tried"] if t["margin_log"] is not None)
    assert best["h_trigger_m"] < 0.6 and (best["h_escape_m"] is None or 0.6 < best["h_escape_m"])
    # a second route: simulate the drop itself on the tuned design
    code, out, err = run_cli("drop", tuned, "--height", "600", "--json")
    assert code == 0, err
    assert json.loads(out)["outcome"] == "grasp"


def test_report_fits_the_designs_calibration_file_once(run_cli, tmp_path, monkeypatch):
    """The report's calibration and its drop window come from one fit of the design's test file."""
    import leaffab.calibration as calibration

    fits = []
    inner = calibration.calibrate_file
    monkeypatch.setattr(calibration, "calibrate_file", lambda *a, **k: fits.append(a) or inner(*a, **k))
    code, out, err = run_cli("report", template_path("paper-prototype"), "-o", tmp_path / "r.html",
                             "--design-space-grid", "2")
    assert code == 0, err
    assert len(fits) == 1


def test_ball_radius_flag_is_the_design_key_radius_mm(run_cli, tmp_path):
    # --ball-radius against the same radius written into a copy of the design's [ball]
    text = template_path("paper-prototype").read_text()
    assert "radius_mm = 35.0" in text
    copy = tmp_path / "paper-prototype.toml"
    copy.write_text(text.replace("radius_mm = 35.0", "radius_mm = 25.0").replace(
        'data = "', f'data = "{template_path("paper-prototype").parent.as_posix()}/', 1))
    code, out, err = run_cli("window", "--ball-radius", "2.5cm", "--json")
    assert code == 0, err
    flagged = json.loads(out)
    code, out, err = run_cli("window", copy, "--json")
    assert code == 0, err
    keyed = json.loads(out)
    assert flagged["ball_radius_mm"] == keyed["ball_radius_mm"] == 25.0
    assert flagged["h_trigger_m"] == keyed["h_trigger_m"] and flagged["sweep"] == keyed["sweep"]
    code, _, err = run_cli("drop", "--height", "400", "--ball-radius", "0")
    assert code == 2 and err.startswith("leaffab: error: ") and "--ball-radius" in err and err.count("\n") == 1


def test_drops_next_ball_radius_is_the_next_drops_ball_not_the_designs(tmp_path):
    # `drops next --ball-radius` names the ball of the next drop; the drops already made keep the
    # design's [ball], so loading the design for it must not apply the radius (as --ball-radius of
    # window, predict and drop does)
    from leaffab.cli import build_parser
    from leaffab.commands import common

    drops = tmp_path / "drops.csv"
    drops.write_text("height_mm,outcome\n300,no_trigger\n500,grasp\n450,grasp\n")
    proto = template_path("paper-prototype")
    nxt = build_parser().parse_args(["drops", "next", str(proto), str(drops), "--ball-radius", "40"])
    assert nxt.ball_radius == 40.0 and common.load(nxt).ball.radius_mm == 35.0
    win = build_parser().parse_args(["window", str(proto), "--ball-radius", "40"])
    assert common.load(win).ball.radius_mm == 40.0


def _with_loss_factor(tmp_path, eta: float):
    """A copy of the prototype (its calibration data path made absolute) with [dynamics] loss_factor."""
    text = template_path("paper-prototype").read_text()
    text = text.replace('data = "', f'data = "{template_path("paper-prototype").parent.as_posix()}/', 1)
    path = tmp_path / f"eta-{eta:g}.toml"
    path.write_text(text.replace("[dynamics]\n", f"[dynamics]\nloss_factor = {eta!r}\n", 1))
    return path


def test_a_design_that_states_its_loss_factor_wins_over_the_calibrations_and_a_sweep_of_it_varies(
        run_cli, tmp_path):
    from leaffab.sweep.store import read_table

    windows = {}
    for eta in (0.05, 0.4):
        code, out, err = run_cli("window", _with_loss_factor(tmp_path, eta), "--json")
        assert code == 0, err
        doc = json.loads(out)
        assert doc["loss_factor"] == eta and doc["loss_factor_source"] == "design [dynamics] loss_factor"
        windows[eta] = doc["h_trigger_m"]
    assert windows[0.05] != windows[0.4]
    spec = tmp_path / "spec.toml"
    spec.write_text(f'base = "{template_path("paper-prototype").as_posix()}"\n[grid]\n"dynamics.loss_factor" = [0.05, 0.4]\n')
    code, _, err = run_cli("sweep", spec, "-o", tmp_path / "r.csv", "--workers", "1")
    assert code == 0, err
    rows, _ = read_table(tmp_path / "r.csv")
    assert [r["h_trigger_m"] for r in rows] == [windows[0.05], windows[0.4]]
