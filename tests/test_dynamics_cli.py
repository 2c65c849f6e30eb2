"""The capture window in the report and in tune."""

from __future__ import annotations

import json

from leaffab.resources import template_path


def test_report_window_section_states_the_window_beside_the_papers_drop(run_cli, tmp_path):
    design = template_path("paper-prototype")
    code, out, _ = run_cli("window", design, "--json", "--no-sensitivity")
    assert code == 0
    win = json.loads(out)
    code, _, err = run_cli("report", design, "--window", "-o", tmp_path / "r.html")
    assert code == 0, err
    data = json.loads((tmp_path / "r.json").read_text())
    assert data["window"]["h_trigger_m"] == win["h_trigger_m"]
    assert data["window"]["h_escape_m"] == win["h_escape_m"]
    assert {r["input"] for r in data["window"]["sensitivity"]} >= {"restitution", "loss_factor", "density",
                                                                   "kappa_per_width", "rest_angle"}
    html = (tmp_path / "r.html").read_text()
    assert "Capture window (drop simulation)" in html and "360 mm, grasped" in html
    assert f"{win['h_trigger_m'] * 1000:.1f} mm" in html


def test_report_without_window_flag_has_no_window_section(run_cli, tmp_path):
    code, _, _ = run_cli("report", template_path("paper-prototype"), "-o", tmp_path / "r.html")
    assert code == 0
    assert "window" not in json.loads((tmp_path / "r.json").read_text())


def test_tune_target_window_picks_the_largest_margin_and_the_tuned_design_holds_the_drop(run_cli, tmp_path):
    tuned = tmp_path / "tuned.toml"
    code, out, err = run_cli("tune", template_path("paper-prototype"), "--target-window", "600", "--json",
                             "-o", tuned)
    assert code == 0, err
    doc = json.loads(out)
    best = doc["best"]
    assert best["margin_log"] == max(t["margin_log"] for t in doc["tried"] if t["margin_log"] is not None)
    assert best["h_trigger_m"] < 0.6 < best["h_escape_m"]
    # a second route: simulate the drop itself on the tuned design
    code, out, err = run_cli("drop", tuned, "--height", "600", "--json")
    assert code == 0, err
    assert json.loads(out)["outcome"] == "grasp"
