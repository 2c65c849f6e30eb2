"""The paper's 360 mm drop against the drop model (docs/model.md §9, "The paper's drop"): every input
that could explain it is solved for, the crease's included, and each answer is checked by drops on
either side of it and by hand."""

from __future__ import annotations

from dataclasses import replace

import pytest

from leaffab.dynamics.answer import _solved, build_model, inputs_from_design, report_window
from leaffab.dynamics.paper import PAPER_DROP_M, conclusion, escape_statement, solve_for_paper
from leaffab.dynamics.simulate import simulate_drop
from leaffab.prediction.calibrated import resolve_calibration

Z95 = 1.959963984540054  # the two-sided 95 % normal quantile, written out


def _triggers(model) -> bool:
    return simulate_drop(model, PAPER_DROP_M, stop_at="trigger", sample_dt=None, rtol=1e-7).outcome == "triggered"


@pytest.fixture(scope="module")
def paper_solve(prototype):
    """The prototype with its bundled (synthetic) calibration, and the rows of the 360 mm solve."""
    values, result = resolve_calibration(prototype)
    inputs = _solved(prototype, inputs_from_design(prototype, values, result))
    cache: dict = {}

    def build(inp, **kw):
        return build_model(prototype, inp, cache=cache, **kw)

    rows = solve_for_paper(prototype, inputs, build=build)
    return inputs, build, {r["input"]: r for r in rows}


def test_the_papers_drop_is_solved_for_every_input_the_crease_ones_included(paper_solve):
    inputs, build, rows = paper_solve
    assert {"loss_factor", "friction", "restitution", "plate_restitution", "modulus_MPa", "density_scale",
            "kappa_per_width", "rest_angle_deg", "pet_w_eff_mm"} <= set(rows)
    for r in rows.values():  # every input says whether its answer is plausible, and what that range covers
        assert "plausible_range" in r and r["range_covers"]
        assert r["inside_range"] is None or r["inside_range"] == (r["plausible_range"][0] <= r["needed"]
                                                                  <= r["plausible_range"][1])
    assert not _triggers(build(inputs))  # the model as it stands: the 360 mm drop does not trigger


@pytest.mark.parametrize("key, stderr_attr, step", [("kappa_per_width", "kappa_per_width_stderr", 2e-3),
                                                    ("rest_angle_deg", "rest_angle_stderr_deg", 2e-3)])
def test_the_crease_value_a_360mm_drop_needs_is_where_the_drop_starts_to_trigger(paper_solve, key, stderr_attr, step):
    inputs, build, rows = paper_solve
    r = rows[key]
    cal = inputs.calibration
    x = r["needed"]
    assert x is not None
    # a second route to the bisection: one drop just past the value triggers, one just short does not
    past, short = (x * (1 - step), x * (1 + step)) if r["triggers_when"] == "below" else (x * (1 + step), x * (1 - step))
    assert _triggers(build(replace(inputs, calibration=replace(cal, **{key: past}))))
    assert not _triggers(build(replace(inputs, calibration=replace(cal, **{key: short}))))
    # how far outside the fit, by hand from the calibration's own value and standard error
    v, err = getattr(cal, key), getattr(cal, stderr_attr)
    assert r["standard_errors"] == pytest.approx((x - v) / err)
    assert r["plausible_range"] == pytest.approx([v - Z95 * err, v + Z95 * err])
    assert "SYNTHETIC" in r["range_covers"]


def test_the_pet_width_a_360mm_drop_needs_follows_from_the_stiffness_and_the_cut_rule(paper_solve, prototype):
    inputs, _, rows = paper_solve
    k, w = rows["kappa_per_width"], rows["pet_w_eff_mm"]
    springs = inputs.as_built.springs
    pet = [i for i, role in enumerate(springs.roles) if role in prototype.pet.creases]
    w_now = float(springs.w_eff_mm[pet].mean())
    # k = kappa_per_width * w_eff (docs/model.md §6): the width must change by the stiffness's factor
    assert w["default"] == pytest.approx(w_now)
    assert w["needed"] == pytest.approx(w_now * k["needed"] / k["default"])
    cuts = w["cuts"]
    c, length, m = prototype.pet.cut_length_mm, cuts["covered_length_mm"], cuts["count"]
    # by hand, w_eff = l - m c: m cuts reach the width, one fewer does not
    assert length - m * c <= w["needed"] < length - (m - 1) * c
    # and m cuts are what a gap of at most gap_max_mm gives: m = floor(l / (c + g))
    assert int(length // (c + cuts["gap_max_mm"] * 0.999)) == m
    assert int(length // (c + prototype.pet.gap_mm)) == cuts["design_count"]
    assert cuts["cuts_as_cut"] == m and cuts["triggers_at_360mm"] is True
    assert w["inside_range"] is False  # the paper states its cuts: 1.0 mm every 11.5 mm


def test_the_verdict_names_every_input_says_synthetic_and_moves_no_default(paper_solve):
    inputs, _, rows = paper_solve
    text = conclusion(list(rows.values()), synthetic=inputs.synthetic)
    for r in rows.values():
        assert r["label"] in text
    assert "SYNTHETIC" in text and "No default was moved" in text
    assert "standard errors of the fit" in text


def test_the_report_says_what_the_model_predicts_for_the_papers_escape_and_why(prototype):
    values, result = resolve_calibration(prototype)
    doc = report_window(prototype, inputs_from_design(prototype, values, result))
    escape = doc["paper"]["escape"]
    assert doc["h_escape_m"] is None and f"{doc['escape_search_limit_m'] * 1000:.0f} mm" in escape
    assert "axisymmetric" in escape and "sideways" in escape
    assert escape == escape_statement(doc)
    from leaffab.report.document import _window_section

    html = _window_section(doc).body
    assert "axisymmetric" in html and "report --band" in html
