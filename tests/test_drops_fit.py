"""Learning from drops (docs/model.md §10): the DROPS.csv reader, the ordinal probit likelihood, the
maximum-likelihood fit with profile intervals and its warnings, and the next-drop design.

The fitting machinery is checked here on window ends given in closed form (a stand-in for the
simulated window), against likelihoods and maxima computed a second way in the test; the fits
against the simulated drop model are in tests/test_drops_cli.py and tests/test_drops_coverage.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import minimize, minimize_scalar
from scipy.stats import norm

from leaffab.dropfit.adapter import Ends, design_ball
from leaffab.dropfit.fit import fit
from leaffab.dropfit.likelihood import DropData, Likelihood
from leaffab.dropfit.nextdrop import next_drop
from leaffab.dropfit.params import Param
from leaffab.dropfit.probit import log_likelihood, probabilities
from leaffab.dropfit.table import tabulate
from leaffab.errors import LeaffabError
from leaffab.prediction.drops import Drop, read_drops, read_drops_file

from _drops import synthetic_outcomes


def Phi(x):
    return 0.5 * (1.0 + math.erf(x / math.sqrt(2.0)))


# ------------------------------------------------------------------------------------------------
# The reader


def test_outcome_words_people_write_are_read_as_the_three_outcomes(tmp_path):
    p = tmp_path / "d.csv"
    p.write_text("height_mm,outcome\n300,none\n400,held\n410,Caught\n900,escaped\n310,0\n420,1\n910,2\n"
                 "320,no trigger\n430,grasp\n920,trigger_no_hold\n")
    got = [d.outcome for d in read_drops(p)]
    assert got == ["no_trigger", "grasp", "grasp", "trigger_no_hold", "no_trigger", "grasp", "trigger_no_hold",
                   "no_trigger", "grasp", "trigger_no_hold"]


def test_ball_columns_are_read_per_row_and_an_empty_cell_means_the_designs_ball(tmp_path):
    p = tmp_path / "d.csv"
    p.write_text("height_mm,outcome,ball_mass_g,ball_radius_mm,note\n300,none,22.3,35,first\n400,held,,,\n"
                 "500,held,30,40,heavier\n")
    drops = read_drops(p)
    assert [(d.ball_mass_g, d.ball_radius_mm) for d in drops] == [(22.3, 35.0), (None, None), (30.0, 40.0)]
    assert [d.line for d in drops] == [2, 3, 4]


def test_a_semicolon_file_with_decimal_commas_and_comments_is_read(tmp_path):
    p = tmp_path / "d.csv"
    p.write_text("# SYNTHETIC drops\n# another comment\nheight_mm;outcome\n312,5;held\n\n280;none\n")
    drops, synthetic = read_drops_file(p)
    assert [(d.height_mm, d.outcome, d.line) for d in drops] == [(312.5, "grasp", 4), (280.0, "no_trigger", 6)]
    assert synthetic


@pytest.mark.parametrize("text, needle", [
    ("height,outcome\n300,none\n", "no column 'height_mm'"),
    ("height_mm,result\n300,none\n", "no column 'outcome'"),
    ("height_mm,outcome\n300,none\n310,bounced\n", "line 3: outcome 'bounced' is not one of"),
    ("height_mm,outcome\n300,none\nnan,held\n", "line 3: height_mm must be a finite height > 0 mm"),
    ("height_mm,outcome\n300,none\n-5,held\n", "line 3: height_mm must be a finite height > 0 mm"),
    ("height_mm,outcome\n300,none\n0,held\n", "line 3: height_mm must be a finite height > 0 mm"),
    ("height_mm,outcome\n300,none\nhigh,held\n", "line 3: column 'height_mm' is not a number"),
    ("height_mm,outcome,ball_mass_g\n300,none,-1\n",
     r"line 2: ball_mass_g must lie in \[0.001, 1e\+06\] g \(the range of \[ball\] mass_g\)"),
    ("height_mm,outcome,outcome\n300,none,held\n", "column 'outcome' appears twice"),
])
def test_bad_drop_files_name_the_column_or_line(tmp_path, text, needle):
    p = tmp_path / "d.csv"
    p.write_text(text)
    with pytest.raises(LeaffabError, match=needle):
        read_drops(p)


def test_fewer_drops_than_asked_for_is_an_error(tmp_path):
    p = tmp_path / "d.csv"
    p.write_text("height_mm,outcome\n300,none\n400,held\n")
    assert len(read_drops(p)) == 2
    with pytest.raises(LeaffabError, match="only 2 drop"):
        read_drops(p, min_drops=3)


# ------------------------------------------------------------------------------------------------
# The likelihood


def test_probit_likelihood_of_three_drops_equals_the_hand_computation():
    # t = 500 mm, e = 800 mm, s = 20 mm:
    #   480 mm no_trigger:       Phi((500 - 480) / 20) = Phi(1)
    #   600 mm grasp:            Phi((800 - 600) / 20) - Phi((500 - 600) / 20) = Phi(10) - Phi(-5)
    #   790 mm trigger_no_hold:  1 - Phi((800 - 790) / 20) = 1 - Phi(0.5)
    hand = math.log(Phi(1.0)) + math.log(Phi(10.0) - Phi(-5.0)) + math.log(1.0 - Phi(0.5))
    got = log_likelihood([0, 1, 2], [480.0, 600.0, 790.0], 500.0, 800.0, 20.0)
    assert got == pytest.approx(hand, rel=1e-12)
    # no escape below the search limit: an escape is impossible, a grasp is everything above t
    hand_inf = math.log(Phi(1.0)) + math.log(1.0 - Phi(-5.0))
    assert log_likelihood([0, 1], [480.0, 600.0], 500.0, math.inf, 20.0) == pytest.approx(hand_inf, rel=1e-12)
    assert log_likelihood([2], [790.0], 500.0, math.inf, 20.0) == -math.inf


def test_outcome_probabilities_sum_to_one_and_stay_accurate_far_in_the_tails():
    h = np.array([100.0, 499.0, 650.0, 801.0, 2000.0])
    P = probabilities(h, 500.0, 800.0, 15.0)
    assert np.allclose(P.sum(axis=1), 1.0)
    # 30 scatters below t the grasp is a 1e-197 event: its log must not be -inf
    lp = log_likelihood([1], [50.0], 500.0, 800.0, 15.0)
    assert lp == pytest.approx(norm.logsf(30.0), rel=1e-6)


# ------------------------------------------------------------------------------------------------
# The fit, on window ends given in closed form


class ClosedForm:
    """Stands in for the simulated window: t(theta), e(theta) in mm (e None: no escape)."""

    def __init__(self, t, e, limit_mm=2000.0):
        self.t, self.e, self.limit = t, e, limit_mm
        self.calls = 0

    def many(self, tasks):
        out = []
        for _, values in tasks:
            self.calls += 1
            (v,) = values.values()
            e = self.e(v)
            out.append(Ends(self.t(v) / 1000.0, None if e is None else e / 1000.0, self.limit / 1000.0))
        return out

    def one(self, ball, values):
        return self.many([(ball, values)])[0]


THETA = Param("ball.restitution", "", 0.0, 0.95, "test range")


def _drops(heights, outcomes):
    return [Drop(float(h), o, line=i + 2) for i, (h, o) in enumerate(zip(heights, outcomes))]


def test_the_fit_finds_the_maximum_a_direct_probit_fit_finds(prototype):
    # one end only (t linear in theta, no escape): theta_hat must map onto the threshold that a
    # two-parameter probit fit of (t, s), written here independently, finds
    src = ClosedForm(lambda v: 450.0 + 200.0 * v, lambda v: None)
    heights = np.linspace(480, 620, 40)
    outcomes = synthetic_outcomes(heights, 550.0, math.inf, 15.0, seed=4)
    data = DropData.from_drops(_drops(heights, outcomes), prototype)
    res = fit(src, data, (THETA,), {THETA.name: 0.5})
    y = np.array([o != "no_trigger" for o in outcomes])

    def nll(x):
        t, log_s = x
        z = (heights - t) / math.exp(log_s)
        return -(np.sum(norm.logcdf(z[y])) + np.sum(norm.logcdf(-z[~y])))

    direct = minimize(nll, [550.0, math.log(15.0)], method="Nelder-Mead", options={"xatol": 1e-8, "fatol": 1e-10})
    t_hat, s_hat = direct.x[0], math.exp(direct.x[1])
    assert res.params[0].value == pytest.approx((t_hat - 450.0) / 200.0, abs=2e-4)
    assert res.scatter_mm == pytest.approx(s_hat, rel=1e-3)
    assert res.log_likelihood == pytest.approx(-direct.fun, abs=1e-6)

    # the 95 % profile interval of t, computed directly: max over s at each t, cut at 1.92 below the top
    def prof(t):
        return -minimize_scalar(lambda ls: nll([t, ls]), bounds=(0.0, math.log(200.0)), method="bounded").fun

    level = -direct.fun - 3.841458820694124 / 2
    from scipy.optimize import brentq

    lo = brentq(lambda t: prof(t) - level, t_hat - 60, t_hat)
    hi = brentq(lambda t: prof(t) - level, t_hat, t_hat + 60)
    a, b = res.params[0].interval
    assert a == pytest.approx((lo - 450.0) / 200.0, abs=1e-4)
    assert b == pytest.approx((hi - 450.0) / 200.0, abs=1e-4)
    assert res.params[0].identifiable and not any("identifiable" in w for w in res.warnings)


def test_drops_that_no_value_of_the_input_can_tell_apart_are_reported_unidentifiable(prototype):
    src = ClosedForm(lambda v: 450.0 + 200.0 * v, lambda v: 900.0)
    heights = [100, 150, 200, 250, 300]
    data = DropData.from_drops(_drops(heights, ["no_trigger"] * 5), prototype)
    res = fit(src, data, (THETA,), {THETA.name: 0.5})
    f = res.params[0]
    assert not f.identifiable
    assert f.interval == (THETA.lo, THETA.hi)
    assert any("not identifiable" in w and "flat" in w for w in res.warnings)
    assert src.calls <= 8  # a flat profile needs no refined table


def test_a_grasp_far_below_a_no_trigger_is_named_as_a_contradiction(prototype):
    src = ClosedForm(lambda v: 450.0 + 200.0 * v, lambda v: 900.0)
    heights = list(np.linspace(510, 590, 30))
    outcomes = synthetic_outcomes(heights, 550.0, 900.0, 10.0, seed=3)
    heights += [300.0, 700.0]
    outcomes += ["grasp", "no_trigger"]
    data = DropData.from_drops(_drops(heights, outcomes), prototype)
    res = fit(src, data, (THETA,), {THETA.name: 0.5})
    text = " ".join(res.warnings)
    # the grasp at 300 mm (line 32) below the no_trigger at 700 mm (line 33)
    assert "line 32: grasp at 300 mm lies 400 mm below line 33: no_trigger at 700 mm with the same ball" in text
    # the scatter fitted to all drops is inflated by the two wild ones; without them, it is not
    assert "they contradict the model" in text


def test_one_wild_drop_is_named_by_its_probability_under_the_other_drops(prototype):
    src = ClosedForm(lambda v: 450.0 + 200.0 * v, lambda v: 900.0)
    heights = list(np.linspace(510, 590, 30)) + [300.0]
    outcomes = synthetic_outcomes(heights[:30], 550.0, 900.0, 10.0, seed=3) + ["grasp"]
    data = DropData.from_drops(_drops(heights, outcomes), prototype)
    res = fit(src, data, (THETA,), {THETA.name: 0.5})
    text = " ".join(res.warnings)
    assert "line 32: grasp at 300 mm has probability" in text and "under the fit to the other drops" in text
    assert "it contradicts the model" in text


def test_drops_out_of_order_by_less_than_the_scatter_are_named_but_not_called_a_contradiction(prototype):
    src = ClosedForm(lambda v: 450.0 + 200.0 * v, lambda v: 900.0)
    heights = [500, 520, 540, 560, 580, 600, 620, 640]
    outcomes = ["no_trigger", "no_trigger", "grasp", "no_trigger", "grasp", "no_trigger", "grasp", "grasp"]
    data = DropData.from_drops(_drops(heights, outcomes), prototype)
    res = fit(src, data, (THETA,), {THETA.name: 0.5})
    text = " ".join(res.warnings)
    assert "drops out of order with the height" in text and "within what the scatter explains" in text
    assert "contradicts the model" not in text


def test_a_fit_that_wants_a_value_beyond_the_range_warns_that_it_sits_at_the_bound(prototype):
    src = ClosedForm(lambda v: 450.0 + 200.0 * v, lambda v: None)  # t reaches at most 640 mm
    heights = np.linspace(600, 800, 21)
    outcomes = synthetic_outcomes(heights, 720.0, math.inf, 10.0, seed=1)
    data = DropData.from_drops(_drops(heights, outcomes), prototype)
    res = fit(src, data, (THETA,), {THETA.name: 0.5})
    assert res.params[0].value == pytest.approx(THETA.hi, abs=1e-3)
    assert any("upper end of its plausible range" in w for w in res.warnings)


def test_escapes_that_the_model_cannot_produce_are_a_one_line_error(prototype):
    src = ClosedForm(lambda v: 450.0 + 200.0 * v, lambda v: None)
    data = DropData.from_drops(_drops([400, 600, 900], ["no_trigger", "grasp", "trigger_no_hold"]), prototype)
    with pytest.raises(LeaffabError, match=r"line\(s\) 4 escaped .* no escape below its search limit"):
        fit(src, data, (THETA,), {THETA.name: 0.5})


def test_an_end_that_jumps_inside_the_interval_is_reported(prototype):
    # h_escape jumps by 200 mm at theta = 0.5: the fit cannot interpolate across it and must say so
    src = ClosedForm(lambda v: 450.0 + 100.0 * v, lambda v: 700.0 if v < 0.5 else 900.0)
    heights = np.concatenate([np.linspace(460, 560, 10), np.linspace(650, 950, 30)])
    outcomes = synthetic_outcomes(heights, 500.0, 800.0, 15.0, seed=2)
    data = DropData.from_drops(_drops(heights, outcomes), prototype)
    res = fit(src, data, (THETA,), {THETA.name: 0.25})
    assert any("h_escape jumps" in w for w in res.warnings) or any("differ from newly simulated" in w for w in res.warnings)


def test_two_inputs_are_fitted_on_a_grid_and_each_gets_its_profile_interval(prototype):
    other = Param("dynamics.loss_factor", "", 0.0, 0.6, "test range")

    class TwoInputs(ClosedForm):
        def many(self, tasks):
            out = []
            for _, v in tasks:
                a, b = v["ball.restitution"], v["dynamics.loss_factor"]
                out.append(Ends((450 + 200 * a) / 1000, (800 + 300 * b) / 1000, 2.0))
            return out

    heights = np.concatenate([np.linspace(480, 620, 40), np.linspace(810, 950, 40)])
    outcomes = synthetic_outcomes(heights, 550.0, 890.0, 15.0, seed=5)
    data = DropData.from_drops(_drops(heights, outcomes), prototype)
    res = fit(TwoInputs(None, None), data, (THETA, other), {THETA.name: 0.5, other.name: 0.28})
    (fa, fb) = res.params
    assert fa.interval[0] < 0.5 < fa.interval[1] and fb.interval[0] < 0.3 < fb.interval[1]
    assert fa.identifiable and fb.identifiable
    # linear ends in both inputs: the pchip grid reproduces them, so the two-input fit is the two one-end fits
    assert fa.value == pytest.approx(0.5, abs=0.08) and fb.value == pytest.approx(0.3, abs=0.06)


# ------------------------------------------------------------------------------------------------
# The next drop


def test_the_next_drop_of_a_symmetric_posterior_is_at_its_centre(prototype):
    # t(theta) = theta mm over [400, 600], no escape; drops placed symmetrically about 500 mm give a
    # posterior symmetric about 500, and a single threshold is pinned best by a drop at its centre
    param = Param("ball.restitution", "", 400.0, 600.0, "test range")
    src = ClosedForm(lambda v: v, lambda v: None)
    table = tabulate(src, (param.name,), [np.linspace(400, 600, 41)], (design_ball(prototype),))
    heights = [440, 470, 490, 510, 530, 560]
    outcomes = ["no_trigger", "no_trigger", "grasp", "no_trigger", "grasp", "grasp"]
    lik = Likelihood(table, DropData.from_drops(_drops(heights, outcomes), prototype))
    nd = next_drop(lik, (param,), design_ball(prototype))
    assert abs(nd.next_height_mm - 500.0) <= 3.0
    assert nd.sd_after_mm[0] < nd.sd_now_mm[0]
    assert "shrink the posterior spread" in nd.reason
