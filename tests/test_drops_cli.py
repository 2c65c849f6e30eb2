"""``leaffab drops fit`` / ``drops next`` on the simulated drop model, their contract, bad input,
and the loop closed through window, predict, tune, build and report (docs/model.md §10).

One fit of synthetic drops (made from the model's own window at a known loss factor) is shared by
the tests that use a FIT.json.
"""

from __future__ import annotations

import io
import json
from dataclasses import replace
from pathlib import Path

import pytest

from leaffab.resources import template_path

from _drops import around_trigger, synthetic_outcomes, write_drops

PROTOTYPE = template_path("paper-prototype")
TRUTH = 0.15


@pytest.fixture(scope="module")
def truth_window(prototype):
    from leaffab.dynamics.model import drop_model
    from leaffab.dynamics.window import capture_window
    from leaffab.prediction.calibrated import design_calibration, from_cal_json

    result = design_calibration(prototype)
    cal = from_cal_json(result.to_json_dict(), where="bundled")
    w = capture_window(drop_model(prototype, cal, loss_factor=TRUTH))
    assert w.h_escape_m is None  # the prototype holds the ball up to the search limit: h_trigger is its end
    return w.h_trigger_m * 1000.0


@pytest.fixture(scope="module")
def fitted(tmp_path_factory, truth_window):
    """(folder, DROPS.csv, FIT.json, stdout JSON, stderr) of one ``drops fit`` (the input chosen by
    the fit itself)."""
    from leaffab.cli import main

    d = tmp_path_factory.mktemp("fit")
    t = truth_window
    heights = around_trigger(t, seed=7)
    drops = write_drops(d / "drops.csv", heights, synthetic_outcomes(heights, t, float("inf"), 15.0, seed=7))
    out = d / "fit.json"
    buf_out, buf_err = io.StringIO(), io.StringIO()
    import contextlib

    with contextlib.redirect_stdout(buf_out), contextlib.redirect_stderr(buf_err):
        code = main(["drops", "fit", str(PROTOTYPE), str(drops), "-o", str(out), "--json", "--jobs", "1"])
    assert code == 0, buf_err.getvalue()
    return d, drops, out, json.loads(buf_out.getvalue()), buf_err.getvalue()


def test_drops_fit_json_and_the_fit_file_hold_the_contract(fitted):
    _, _, out, doc, err = fitted
    assert json.loads(out.read_text()) == doc
    p = doc["params"]["dynamics.loss_factor"]  # named by the design key it stands for
    lo, hi = p["interval"]
    assert lo <= p["value"] <= hi  # whether it covers the truth is the coverage tests' business
    assert p["default"] == pytest.approx(0.2806, abs=1e-3)  # the bundled calibration's loss factor
    assert doc["identifiable"] == {"dynamics.loss_factor": True}
    assert 5 < doc["scatter_mm"] < 40 and doc["n_drops"] == 30
    assert doc["log_likelihood"] < 0
    # the interval and the band say what they cover: the drops' scatter, the inputs not fitted held fixed
    assert "scatter" in doc["interval_covers"] and "not fitted is held at its value" in doc["interval_covers"]
    assert "every other input held at its value" in doc["window"]["band_covers"]
    w = doc["window"]
    a, b = w["h_trigger_band_m"]
    assert a <= w["h_trigger_m"] <= b
    # no escape below the search limit, at the fit and anywhere in its 95 % region
    assert w["h_escape_m"] is None and w["h_escape_band_m"] is None and w["escape_search_limit_m"] > 1.0
    assert any("no escape below its search limit" in x for x in doc["warnings"])
    assert doc["drops"]["synthetic"] and "SYNTHETIC" in doc["label"] and doc["calibration_synthetic"]
    assert err == ""  # no progress bar when stderr is not a terminal


def test_the_fitted_window_is_the_simulated_window_at_the_fitted_value(prototype, fitted):
    from leaffab.dynamics.model import drop_model
    from leaffab.dynamics.window import capture_window
    from leaffab.prediction.calibrated import design_calibration, from_cal_json

    doc = fitted[3]
    result = design_calibration(prototype)
    cal = from_cal_json(result.to_json_dict(), where="bundled")
    v = doc["params"]["dynamics.loss_factor"]["value"]
    w = capture_window(drop_model(prototype, cal, loss_factor=v))
    assert doc["window"]["h_trigger_m"] == w.h_trigger_m and doc["window"]["h_escape_m"] == w.h_escape_m


def test_window_with_the_fit_and_a_design_key_naming_it_give_the_fitted_window(fitted, run_cli, tmp_path):
    d, _, out, doc, _ = fitted
    code, stdout, err = run_cli("window", PROTOTYPE, "--drops-fit", out, "--json")
    assert code == 0, err
    w = json.loads(stdout)
    assert (w["h_trigger_m"], w["h_escape_m"]) == (doc["window"]["h_trigger_m"], doc["window"]["h_escape_m"])
    assert w["loss_factor"] == doc["params"]["dynamics.loss_factor"]["value"]
    assert "fitted to drops" in w["loss_factor_source"] and w["drops_fit"]["file"] == str(out)
    # the same through [dynamics] drops_fit, relative to the design file
    text = PROTOTYPE.read_text().replace('data = "../calibration/', f'data = "{PROTOTYPE.parent.parent}/calibration/')
    text = text.replace("[dynamics]", '[dynamics]\ndrops_fit = "fit.json"', 1)
    design = d / "with-fit.toml"
    design.write_text(text)
    code, stdout, err = run_cli("window", design, "--json")
    assert code == 0, err
    assert json.loads(stdout)["h_trigger_m"] == doc["window"]["h_trigger_m"]


def test_predict_and_tune_label_what_they_took_from_the_fit(fitted, run_cli, tmp_path):
    _, _, out, doc, _ = fitted
    code, stdout, err = run_cli("predict", PROTOTYPE, "--drops-fit", out, "--json")
    assert code == 0, err
    pred = json.loads(stdout)
    label = pred["drops_fit"]
    assert label["params"]["dynamics.loss_factor"]["value"] == doc["params"]["dynamics.loss_factor"]["value"]
    assert pred["h_trigger_m"] == doc["window"]["h_trigger_m"]  # predict's window is the fitted one
    assert "fitted to the user's drops" in label["label"]
    tuned = tmp_path / "tuned.toml"
    code, stdout, err = run_cli("tune", PROTOTYPE, "--target-window", "700", "--drops-fit", out, "--json", "-o", tuned)
    assert code == 0, err
    t = json.loads(stdout)
    assert t["drops_fit"]["file"] == str(out)
    # the tuned design names the fit rather than holding its values as its own
    from leaffab.design import load_design

    assert load_design(tuned).dynamics.drops_fit == out.resolve()
    assert load_design(tuned).dynamics.loss_factor is None


def test_design_for_with_the_fit_evaluates_with_it_and_its_designs_name_it(fitted, run_cli, tmp_path):
    from leaffab.design import load_design

    _, _, out, doc, _ = fitted
    one_design = ["--object-mass", "22.3", "--object-radius", "35", "--drop-height", "780",
                  "--fix", "pattern.L1_mm=70", "--fix", "pattern.L2_mm=30", "--fix", "pattern.outer_length_mm=70",
                  "--fix", 'pet.creases=["boundary"]', "--fix", "pattern.n_cell=8", "--fix", "pet.cut_length_mm=1.5",
                  "--range", "pet.gap_mm=8:8", "--samples", "1", "--top", "1", "--workers", "1"]
    code, _, err = run_cli("design-for", *one_design, "--drops-fit", out, "-o", tmp_path / "df")
    assert code == 0, err
    found = json.loads((tmp_path / "df" / "design-for.json").read_text())
    fitted_loss = doc["params"]["dynamics.loss_factor"]["value"]
    assert found["drops_fit"]["file"] == str(out) and found["loss_factor"] == fitted_loss
    assert found["loss_factor_source"].startswith("fitted to drops")
    # the written design names the fit rather than holding its values as its own (as tune's do) ...
    written = tmp_path / "df" / found["designs"][0]["file"]
    assert load_design(written).dynamics.drops_fit == out.resolve()
    assert load_design(written).dynamics.loss_factor is None
    # ... and `leaffab window` on it, applying the fit by itself, finds the window design-for ranked
    code, stdout, err = run_cli("window", written, "--json")
    assert code == 0, err
    window = json.loads(stdout)
    assert window["loss_factor"] == fitted_loss
    assert window["h_trigger_m"] == found["designs"][0]["h_trigger_m"]
    # without the fit the same leaf has another window: the fit changed the answer
    plain = written.with_name("plain.toml")  # beside it: its [calibration] data path is relative
    plain.write_text("\n".join(line for line in written.read_text().splitlines() if not line.startswith("drops_fit")))
    code, stdout, err = run_cli("window", plain, "--json")
    assert code == 0, err
    assert json.loads(stdout)["h_trigger_m"] != window["h_trigger_m"]


def test_fitted_ball_values_for_another_object_are_said_to_be_another_balls():
    from leaffab.dropfit.use import DropsFit, other_ball_note

    def fit(values, balls):
        windows = [{"ball_mass_g": m, "ball_radius_mm": r} for m, r in balls]
        return DropsFit(Path("fit.json"), values, {"window": windows[0], "windows_by_ball": windows[1:]})

    both = [(22.3, 35.0), (50.0, 40.0)]
    assert other_ball_note(fit({"dynamics.loss_factor": 0.2}, both), 80.0, 45.0) is None  # no ball key fitted
    assert other_ball_note(fit({"ball.restitution": 0.4}, both), 50.0, 40.0) is None  # one of the drops' balls
    note = other_ball_note(fit({"ball.restitution": 0.4, "dynamics.loss_factor": 0.2}, both), 80.0, 45.0)
    assert note.startswith("ball.restitution of fit.json were fitted to drops of another ball")
    assert "22.3 g, radius 35 mm, 50 g, radius 40 mm" in note and "80 g object of radius 45 mm" in note
    assert other_ball_note(None, 80.0, 45.0) is None


def test_a_key_the_fit_fits_cannot_also_be_pinned_or_swept(fitted, run_cli, tmp_path):
    _, _, out, _, _ = fitted
    code, _, err = run_cli("design-for", "--object-mass", "22.3", "--object-radius", "35", "--drop-height", "500",
                           "--fix", "dynamics.loss_factor=0.2", "--drops-fit", out, "-o", tmp_path / "df")
    assert code == 2 and err.count("\n") == 1
    assert "--fix dynamics.loss_factor: the drops fit fit.json fits this key" in err
    spec = tmp_path / "spec.toml"
    spec.write_text(f'base = "{PROTOTYPE.as_posix()}"\n[grid]\n"dynamics.loss_factor" = [0.05, 0.4]\n')
    code, _, err = run_cli("sweep", spec, "-o", tmp_path / "r.csv", "--drops-fit", out)
    assert code == 2 and err.count("\n") == 1 and "swept key dynamics.loss_factor: the drops fit fit.json fits this key" in err
    assert not (tmp_path / "df").exists() and not (tmp_path / "r.csv").exists()


def test_sweep_with_the_fit_gives_each_row_the_window_of_window_with_the_fit(fitted, run_cli, tmp_path):
    from leaffab.sweep.store import read_table

    _, _, out, doc, _ = fitted
    spec = tmp_path / "spec.toml"
    spec.write_text(f'base = "{PROTOTYPE.as_posix()}"\n[grid]\n"pet.gap_mm" = [11.5]\n')
    code, stdout, err = run_cli("sweep", spec, "-o", tmp_path / "r.csv", "--workers", "1", "--drops-fit", out, "--json")
    assert code == 0, err
    assert json.loads(stdout)["drops_fit"]["file"] == str(out)
    rows, _ = read_table(tmp_path / "r.csv")
    code, stdout, err = run_cli("window", PROTOTYPE, "--drops-fit", out, "--json")
    assert code == 0, err
    assert rows[0]["h_trigger_m"] == json.loads(stdout)["h_trigger_m"] == doc["window"]["h_trigger_m"]


def test_the_report_shows_the_drops_the_fitted_probabilities_and_fitted_against_default(fitted, run_cli, tmp_path):
    _, _, out, doc, _ = fitted
    html = tmp_path / "r.html"
    code, _, err = run_cli("report", PROTOTYPE, "--drops-fit", out, "-o", html)
    assert code == 0, err
    text = html.read_text()
    section = text.split('id="drops-fit"', 1)[1]
    assert "Learning from drops" in text and "SYNTHETIC" in section
    assert "Probability of each outcome over the drop height" in section and "data:image/svg+xml;base64," in section
    v, default = doc["params"]["dynamics.loss_factor"]["value"], doc["params"]["dynamics.loss_factor"]["default"]
    assert f"{v:.4g}" in section and f"{default:.4g}" in section
    assert "not fitted is held at its value" in section  # what the intervals cover, said where they are shown
    side = json.loads(html.with_suffix(".json").read_text())
    assert side["drops_fit"]["params"]["dynamics.loss_factor"]["value"] == v
    assert any(i["role"] == "drops fit" for i in side["inputs"])


def test_build_with_a_design_key_naming_the_fit_labels_prediction_and_report(fitted, run_cli):
    d, _, out, doc, _ = fitted
    text = PROTOTYPE.read_text().replace('data = "../calibration/', f'data = "{PROTOTYPE.parent.parent}/calibration/')
    design = d / "build-with-fit.toml"
    design.write_text(text.replace("[dynamics]", '[dynamics]\ndrops_fit = "fit.json"', 1))
    code, _, err = run_cli("build", design, "-o", d / "out")
    assert code == 0, err
    pred = json.loads((d / "out" / "prediction.json").read_text())
    assert pred["drops_fit"]["params"]["dynamics.loss_factor"]["value"] == doc["params"]["dynamics.loss_factor"]["value"]
    assert 'id="drops-fit"' in (d / "out" / "report.html").read_text()


def test_drops_next_gives_a_height_and_its_reason_reusing_the_fits_table(fitted, run_cli):
    _, drops, out, doc, _ = fitted
    code, stdout, err = run_cli("drops", "next", PROTOTYPE, drops, "--drops-fit", out, "--json")
    assert code == 0, err
    nxt = json.loads(stdout)
    lo, hi = nxt["heights_searched_mm"]
    assert lo <= nxt["next_height_mm"] <= hi and "posterior" in nxt["reason"]
    assert nxt["windows_simulated"] == 0 and nxt["table_reused_from_fit"]
    # the most informative drop lies where the outcome is uncertain: near the fitted trigger end
    assert abs(nxt["next_height_mm"] - doc["window"]["h_trigger_m"] * 1000) < 3 * doc["scatter_mm"]


def test_drops_fit_reports_its_steps_and_windows_as_progress_json_lines(fitted, run_cli):
    from leaffab.progress import parse_json_line

    _, drops, _, doc, _ = fitted
    code, _, err = run_cli("drops", "fit", PROTOTYPE, drops, "--param", "dynamics.loss_factor", "--jobs", "1",
                           "--progress-json")
    assert code == 0, err
    lines = [parse_json_line(line) for line in err.splitlines()]
    assert lines and all(d is not None for d in lines), err
    assert all(d["stage"].startswith("drops: ") for d in lines)
    stages: dict = {}
    for d in lines:
        if d["stage"].endswith(": windows"):
            stages.setdefault(d["stage"], []).append(d)
    for calls in stages.values():  # each step's windows counted from 0 up to its total
        done = [c["done"] for c in calls]
        assert done[0] == 0 and done == sorted(done) and done[-1] == calls[-1]["total"]
    assert stages and max(calls[-1]["total"] for calls in stages.values()) <= doc["windows_simulated"]


def test_the_same_fit_on_two_processes_writes_the_same_bytes(fitted, run_cli):
    d, drops, out, _, _ = fitted
    again = d / "fit-2jobs.json"
    code, _, err = run_cli("drops", "fit", PROTOTYPE, drops, "-o", again, "--jobs", "2", "--quiet")
    assert code == 0, err
    assert again.read_bytes() == out.read_bytes()


def test_without_param_the_fit_chooses_the_input_the_drops_inform_most(fitted):
    doc = fitted[3]
    sel = doc["selection"]
    scores = {k: v["range_in_standard_errors"] for k, v in sel["scores"].items()}
    assert set(scores) == {"ball.restitution", "dynamics.loss_factor", "ball.modulus_MPa", "dynamics.plate_friction",
                           "dynamics.plate_restitution"}
    assert sel["chosen"] == max(scores, key=scores.get) == next(iter(doc["params"]))
    assert sel["chosen"] in sel["reason"] and "standard errors" in sel["reason"]
    # the drops were made by changing the loss factor, which moves h_trigger most over its range
    # (457 to 408 mm; the restitution 408 to 437 mm, the tip friction 410 to 434 mm)
    assert sel["chosen"] == "dynamics.loss_factor"


# ------------------------------------------------------------------------------------------------
# Bad input: one line, exit 2, before any simulation


@pytest.mark.parametrize("text, needle", [
    ("height,outcome\n300,none\n400,held\n500,held\n", "no column 'height_mm'"),
    ("height_mm,outcome\n300,none\n400,maybe\n500,held\n", "line 3: outcome 'maybe'"),
    ("height_mm,outcome\n300,none\ninf,held\n500,held\n", "line 3: height_mm must be a finite height > 0 mm"),
    ("height_mm,outcome\n300,none\n-400,held\n500,held\n", "line 3: height_mm must be a finite height > 0 mm"),
    ("height_mm,outcome\n300,none\n400,held\n", "only 2 drop(s); at least 3 are needed"),
    ("height_mm,outcome,ball_mass_g\n300,none,\n400,held,2e6\n500,held,\n",
     "line 3: ball_mass_g must lie in [0.001, 1e+06] g (the range of [ball] mass_g)"),
    ("height_mm,outcome,ball_radius_mm\n300,none,0.0001\n400,held,\n500,held,\n",
     "line 2: ball_radius_mm must lie in [0.001, 1e+06] mm (the range of [ball] radius_mm)"),
])
@pytest.mark.parametrize("verb", ["fit", "next"])
def test_bad_drop_files_are_one_line_and_exit_2(tmp_path, run_cli, text, needle, verb):
    p = tmp_path / "drops.csv"
    p.write_text(text)
    code, out, err = run_cli("drops", verb, PROTOTYPE, p)
    assert code == 2 and out == ""
    assert err.startswith("leaffab: error: ") and needle in err and err.count("\n") == 1, err


@pytest.mark.parametrize("args, needle", [
    (["--param", "ball.colour"], "--param ball.colour: not a drop-model input"),
    (["--param", "ball.restitution", "ball.restitution"], "named twice"),
    (["-o", "fit.txt"], "expected a file ending in .json"),
    (["--jobs", "0"], "--jobs: must be a whole number from 1 to 64"),
])
def test_bad_options_of_drops_fit_are_one_line_and_exit_2(tmp_path, run_cli, args, needle):
    p = tmp_path / "drops.csv"
    p.write_text("height_mm,outcome\n300,none\n400,held\n500,held\n")
    code, _, err = run_cli("drops", "fit", PROTOTYPE, p, *args)
    assert code == 2 and needle in err and err.count("\n") == 1, err


@pytest.mark.parametrize("verb", ["fit", "next"])
def test_a_ball_the_hertz_contact_cannot_describe_is_refused_naming_its_line_before_any_simulation(
        tmp_path, run_cli, prototype, verb):
    # a 100 kg ball of the design's radius and modulus: Hertz's static overlap by hand,
    # m g = (4/3) E/(1 - nu^2) sqrt(R) delta^1.5 (docs/model.md §9), far past 10 % of R
    m, R, nu = 100.0, prototype.ball.radius_mm / 1000, prototype.ball.poisson_ratio
    # without --param the fit may try the softest ball modulus of its range, 0.15 MPa
    E = min(prototype.ball.modulus_MPa, 0.15) * 1e6
    delta = (m * 9.81 / (4 / 3 * E / (1 - nu ** 2) * R ** 0.5)) ** (2 / 3)
    assert delta > 0.1 * R
    p = tmp_path / "drops.csv"
    p.write_text("height_mm,outcome,ball_mass_g\n300,none,\n400,held,\n500,held,100000\n")
    code, out, err = run_cli("drops", verb, PROTOTYPE, p, "--jobs", "1")
    assert code == 2 and out == "" and err.count("\n") == 1, err
    assert f"{p}: line 4: ball_mass_g, ball_radius_mm: a 100000 g, radius 35 mm ball would sink" in err
    assert f"({100 * delta / R:.0f} % of its radius)" in err and "Hertz" in err
    assert "simulating" not in err


def test_a_drop_past_the_models_work_bound_ends_the_fit_in_one_line(tmp_path, run_cli, monkeypatch):
    from leaffab.dynamics import simulate

    # the bound the model applies to every drop (docs/model.md §9), lowered so that the first drop hits it
    monkeypatch.setattr(simulate, "MAX_EVALUATIONS", 50)
    p = tmp_path / "drops.csv"
    p.write_text("height_mm,outcome\n300,none\n400,held\n500,held\n")
    code, out, err = run_cli("drops", "fit", PROTOTYPE, p, "--param", "ball.restitution", "--jobs", "1", "--quiet")
    assert code == 2 and out == "" and err.count("\n") == 1, err
    assert err.startswith("leaffab: error: ") and "50 evaluations of the forces" in err


def test_the_next_drops_ball_flags_take_what_the_balls_design_keys_take(tmp_path, run_cli):
    p = tmp_path / "drops.csv"
    p.write_text("height_mm,outcome\n300,none\n400,held\n500,held\n")
    for flag, value, key in (("--ball-mass", "2e6", "[ball] mass_g"), ("--ball-radius", "0", "[ball] radius_mm")):
        code, _, err = run_cli("drops", "next", PROTOTYPE, p, flag, value)
        assert code == 2 and flag in err and f"the range of {key}" in err and err.count("\n") == 1, err


@pytest.mark.parametrize("text, needle", [
    ('{"kind": "leaffab drops fit", "n": ' + "9" * 5000 + "}", "not a JSON drops fit file"),
    ("[" * 100_000 + "]" * 100_000, "nested too deeply"),
    (b"\xff\xfe{}", "not UTF-8"),
    ('{"kind": "leaffab drops fit", "params": {"ball.restitution": {"value": 1' + "0" * 400 + ', "default": 0.5, '
     '"interval": [0, 1]}}}', "params.ball.restitution: expected value"),
])
def test_a_hostile_fit_file_is_one_line(tmp_path, run_cli, text, needle):
    bad = tmp_path / "fit.json"
    bad.write_bytes(text if isinstance(text, bytes) else text.encode())
    code, _, err = run_cli("window", PROTOTYPE, "--drops-fit", bad)
    assert code == 2 and needle in err and err.count("\n") == 1, err


def test_drops_fit_never_writes_onto_its_input(tmp_path, run_cli):
    p = tmp_path / "drops.json"
    p.write_text("height_mm,outcome\n300,none\n400,held\n500,held\n")
    before = p.read_bytes()
    code, _, err = run_cli("drops", "fit", PROTOTYPE, p, "--param", "ball.restitution", "-o", p, "--jobs", "1")
    assert code == 2 and "refusing to overwrite an input file" in err
    assert p.read_bytes() == before


def test_drops_without_a_subcommand_and_a_bad_fit_file_are_one_line_errors(tmp_path, run_cli):
    code, _, err = run_cli("drops")
    assert code == 2 and "give a subcommand, fit or next" in err
    bad = tmp_path / "fit.json"
    bad.write_text('{"kind": "something else"}')
    code, _, err = run_cli("window", PROTOTYPE, "--drops-fit", bad)
    assert code == 2 and "not a leaffab drops fit" in err and err.count("\n") == 1
    bad.write_text('{"kind": "leaffab drops fit", "params": {"ball.restitution": {"value": 3, "default": 0.5, '
                   '"interval": [0, 1]}}}')
    code, _, err = run_cli("predict", PROTOTYPE, "--drops-fit", bad)
    assert code == 2 and "params.ball.restitution.value 3" in err


def test_a_design_key_naming_a_missing_fit_names_the_design_and_key(tmp_path, run_cli, write_design):
    design = write_design("""
        [pattern]
        n_cell = 5
        L1_mm = 70.0
        L2_mm = 30.0

        [dynamics]
        drops_fit = "nofit.json"
    """)
    code, _, err = run_cli("predict", design)
    assert code == 2 and "[dynamics] drops_fit" in err and "nofit.json does not exist" in err


# ------------------------------------------------------------------------------------------------
# The design key, the web page and the progress bar


def test_the_drops_fit_key_is_relative_to_the_design_file_and_written_back_so(tmp_path, write_design):
    from leaffab.design import dump_design, load_design

    design = load_design(write_design("""
        [pattern]
        n_cell = 5
        L1_mm = 70.0
        L2_mm = 30.0

        [dynamics]
        drops_fit = "fits/fit.json"
    """))
    assert design.dynamics.drops_fit == (tmp_path / "fits" / "fit.json").resolve()
    assert 'drops_fit = "fits/fit.json"' in dump_design(design, relative_to=tmp_path)
    again = tmp_path / "again.toml"
    again.write_text(dump_design(design))
    assert load_design(again).dynamics == design.dynamics


def test_the_web_page_neither_sends_nor_accepts_a_drops_fit_path(prototype):
    from leaffab.errors import LeaffabError
    from leaffab.web.adapters import design_from_document, document_of_design
    from leaffab.web.store import Store

    with_fit = replace(prototype, calibration=None, dynamics=replace(prototype.dynamics, drops_fit=Path("/x/fit.json")))
    doc = document_of_design(with_fit)
    assert "drops_fit" not in doc.get("dynamics", {})
    doc["dynamics"] = {"drops_fit": "/etc/passwd"}
    with pytest.raises(LeaffabError, match="drops_fit: the page cannot use a drops fit"):
        design_from_document({"design": doc}, Store())


def test_the_progress_bar_shows_on_a_terminal_and_not_with_quiet():
    # the drops commands report through the run's progress, as every command does: a bar on a
    # terminal, nothing with --quiet
    from leaffab.commands.drops import _Steps
    from leaffab.commands.progressbar import progress_for

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    for quiet in (False, True):
        term = Terminal()
        bar = progress_for(term, quiet=quiet)
        steps = _Steps(bar)
        steps.message("simulating the window on 7 values")
        for i in range(8):
            steps.windows(i, 7)
        bar.close()
        if quiet:
            assert term.getvalue() == ""
        else:
            assert "simulating the window on 7 values" in term.getvalue() and "7/7" in term.getvalue()


@pytest.mark.parametrize("name", ["ball.restitution", "dynamics.loss_factor", "ball.modulus_MPa",
                                  "dynamics.plate_friction", "dynamics.plate_restitution"])
def test_each_fitted_design_key_reaches_the_drop_model_window_builds(prototype, name):
    # the fit's route (the design key set, the model built as window builds it from the inputs the
    # command resolved) against the drop model's own keyword for that input
    import argparse

    from leaffab.dropfit.adapter import MODEL_ATTRIBUTES, ModelInputs, design_ball, model_for
    from leaffab.dropfit.params import BY_NAME
    from leaffab.dynamics.answer import inputs_from_args
    from leaffab.dynamics.model import drop_model

    resolved = inputs_from_args(argparse.Namespace(), prototype)
    p = BY_NAME[name]
    v = p.lo + 0.37 * (p.hi - p.lo)
    got = model_for(ModelInputs.from_drop_inputs(prototype, resolved), design_ball(prototype), {name: v})
    keyword = MODEL_ATTRIBUTES[name]
    loss = {} if keyword == "loss_factor" else {"loss_factor": resolved.loss_factor}
    want = drop_model(prototype, resolved.calibration, **loss, **{keyword: v})
    assert getattr(got, keyword) == pytest.approx(v)
    for attr in ("ball_K", "ball_c", "plate_K", "plate_c", "friction", "loss_factor", "restitution",
                 "plate_restitution", "modulus_MPa", "open_psi_rad", "rest_z_O_m", "flat_bound_J", "cross_bound_J"):
        assert getattr(got, attr) == pytest.approx(getattr(want, attr), rel=1e-12), attr
    assert got.tables.mass_kg == pytest.approx(want.tables.mass_kg, rel=1e-12)
