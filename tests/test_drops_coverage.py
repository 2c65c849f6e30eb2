"""Drops made from the simulated drop model with a known input value are fitted back, and the 95 %
profile-likelihood interval covers that value as often as it says (docs/model.md §10).

The drops come from the model's own window ends at the true value (a direct simulation, not the
fit's interpolated table), scattered by s = 15 mm: 30 drops within 45 mm of h_trigger (the
prototype's window has no escape below its search limit in the drop model, so h_trigger is the end
there is); the fit sees only heights and outcomes. Over 50 seeds the interval must cover the truth in 45 to 49 of them (90-99 %; the
binomial 95 % range of a true 95 % coverage is 44-50). All fits share one memo of simulated
windows, so the 50-seed test costs about 20 windows plus 50 fits of a few seconds: CI runs it
(marked ``slow``; deselect with ``-m "not slow"``).
"""

from __future__ import annotations

import math

import pytest

from leaffab.dropfit.adapter import ModelInputs, design_ball
from leaffab.dropfit.fit import fit
from leaffab.dropfit.likelihood import DropData
from leaffab.dropfit.params import BY_NAME
from leaffab.dropfit.table import WindowSource
from leaffab.prediction.drops import Drop

from _drops import around_trigger, synthetic_outcomes

PARAM = BY_NAME["dynamics.loss_factor"]
TRUTH = 0.15
"""A value inside the loss factor's range (0-0.5), where the prototype's h_trigger falls smoothly with it
(457 mm at 0, 408 mm at 0.5)."""
SCATTER_MM = 15.0


@pytest.fixture(scope="module")
def model_case(prototype):
    from leaffab.dynamics.model import drop_model
    from leaffab.dynamics.window import capture_window
    from leaffab.prediction.calibrated import design_calibration, from_cal_json

    result = design_calibration(prototype)
    cal = from_cal_json(result.to_json_dict(), where="bundled")
    eta = result.loss.value
    w = capture_window(drop_model(prototype, cal, loss_factor=TRUTH))  # the truth, simulated directly
    assert w.h_escape_m is None
    inputs = ModelInputs(prototype, cal, eta, "calibration")
    return WindowSource(inputs), w.h_trigger_m * 1000.0, math.inf, eta


def _fit_seed(prototype, model_case, seed):
    source, t_mm, e_mm, eta = model_case
    heights = around_trigger(t_mm, seed=seed)
    outcomes = synthetic_outcomes(heights, t_mm, e_mm, SCATTER_MM, seed=seed)
    drops = [Drop(float(h), o, line=i + 2) for i, (h, o) in enumerate(zip(heights, outcomes))]
    return fit(source, DropData.from_drops(drops, prototype), (PARAM,), {PARAM.name: eta})


def test_five_seeds_of_synthetic_drops_are_fitted_back_to_the_value_they_were_made_with(prototype, model_case):
    covered = 0
    for seed in range(5):
        res = _fit_seed(prototype, model_case, seed)
        f = res.params[0]
        assert f.identifiable
        assert abs(f.value - TRUTH) < 0.12, (seed, f.value)
        assert res.scatter_mm < 40.0, (seed, res.scatter_mm)  # seed 0's outcomes happen to be perfectly separated
        covered += f.interval[0] <= TRUTH <= f.interval[1]
    assert covered >= 4


@pytest.mark.slow
def test_the_95_percent_interval_covers_the_truth_in_90_to_99_percent_of_50_seeds(prototype, model_case):
    hits = []
    for seed in range(50):
        f = _fit_seed(prototype, model_case, seed).params[0]
        hits.append(f.interval[0] <= TRUTH <= f.interval[1])
    assert 45 <= sum(hits) <= 49, f"covered in {sum(hits)} of 50: misses at seeds {[i for i, h in enumerate(hits) if not h]}"
    assert model_case[0].simulated < 40  # the fits shared their simulated windows
