"""How many drops to plan (README, "Learning from drops"): simulated users dropping where
``leaffab drops next`` says, with a scatter of s = 15 mm, until an end of the window is pinned.

Two cases, both with SYNTHETIC outcomes drawn from the ordinal probit model of docs/model.md §10:

1. *One end on its own* (the threshold itself is the unknown, flat prior over +-150 mm around a first
   guess that is off by up to 50 mm; no other drop informs it): drops until its posterior standard
   deviation is at most 5 mm, and until its 95 % interval (+-1.96 sd) is at most +-5 mm.
2. *The prototype with one fitted input* (``dynamics.loss_factor``, the bundled calibration, truth
   0.15): drops until the posterior standard deviations of its window's ends (h_trigger; h_escape
   when the model finds one) are at most 5 mm.

Run: python docs/plan_drops.py [--seeds 20]   (a few minutes; prints the table for the README)
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from leaffab.design import load_design  # noqa: E402
from leaffab.dropfit.adapter import Ball, Ends, ModelInputs, design_ball  # noqa: E402
from leaffab.dropfit.likelihood import DropData, Likelihood  # noqa: E402
from leaffab.dropfit.nextdrop import next_drop  # noqa: E402
from leaffab.dropfit.params import BY_NAME, Param  # noqa: E402
from leaffab.dropfit.table import WindowSource, initial_axis, tabulate  # noqa: E402
from leaffab.prediction.drops import Drop  # noqa: E402
from leaffab.resources import template_path  # noqa: E402

S_MM = 15.0
MAX_DROPS = 160
OUT = ("no_trigger", "grasp", "trigger_no_hold")


class Threshold:
    """Window ends in closed form: h_trigger = theta (mm), no escape."""

    def many(self, tasks):
        return [Ends(v["ball.restitution"] / 1000.0, None, 10.0) for _, v in tasks]


def outcome(rng, h, t, e):
    x = h + S_MM * rng.standard_normal()
    return OUT[0] if x < t else OUT[2] if x > e else OUT[1]


def run_one_end(seed, design):
    rng = np.random.default_rng(seed)
    guess = 500.0
    truth = guess + rng.uniform(-50, 50)
    param = Param("ball.restitution", "mm", guess - 150, guess + 150, "plan")
    ball = design_ball(design)
    table = tabulate(Threshold(), (param.name,), [np.linspace(param.lo, param.hi, 61)], (ball,))
    heights = [guess - 40, guess, guess + 40]
    drops = [Drop(h, outcome(rng, h, truth, math.inf), line=i + 2) for i, h in enumerate(heights)]
    n_sd = n_95 = None
    while len(drops) < MAX_DROPS:
        nd = next_drop(Likelihood(table, DropData.from_drops(drops, design)), (param,), ball)
        sd = nd.sd_now_mm[0]
        if n_sd is None and sd <= 5.0:
            n_sd = len(drops)
        if sd * 1.96 <= 5.0:
            n_95 = len(drops)
            break
        h = nd.next_height_mm
        drops.append(Drop(h, outcome(rng, h, truth, math.inf), line=len(drops) + 2))
    return n_sd, n_95


def run_prototype(seed, design, table, truth_ends, ball):
    rng = np.random.default_rng(1000 + seed)
    t, e = truth_ends
    param = BY_NAME["dynamics.loss_factor"]
    # three first drops around where the unfitted model puts h_trigger
    drops = [Drop(h, outcome(rng, h, t, e), line=i + 2) for i, h in enumerate((380.0, 420.0, 460.0))]
    while len(drops) < MAX_DROPS:
        nd = next_drop(Likelihood(table, DropData.from_drops(drops, design)), (param,), ball)
        if max(nd.sd_now_mm) <= 5.0:
            return len(drops)
        h = nd.next_height_mm
        drops.append(Drop(h, outcome(rng, h, t, e), line=len(drops) + 2))
    return None


def summary(values):
    ok = sorted(v for v in values if v is not None)
    miss = len(values) - len(ok)
    if not ok:
        return f"none within {MAX_DROPS}"
    q = lambda p: ok[min(len(ok) - 1, int(p * len(ok)))]  # noqa: E731
    return (f"median {statistics.median(ok):.0f}, 10-90 % {q(0.1)}-{q(0.9)}"
            + (f", {miss} runs not done within {MAX_DROPS}" if miss else ""))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=20)
    args = ap.parse_args()
    design = load_design(template_path("paper-prototype"))
    ends = [run_one_end(seed, design) for seed in range(args.seeds)]
    print(f"one end, s = {S_MM:g} mm (SYNTHETIC outcomes, {args.seeds} simulated users):", flush=True)
    print(f"  drops until the end's sd <= 5 mm:           {summary([a for a, _ in ends])}", flush=True)
    print(f"  drops until its 95 % interval <= +-5 mm:    {summary([b for _, b in ends])}", flush=True)

    from leaffab.dynamics.model import drop_model
    from leaffab.dynamics.window import capture_window
    from leaffab.prediction.calibrated import design_calibration, from_cal_json

    result = design_calibration(design)
    cal = from_cal_json(result.to_json_dict(), where="bundled")
    eta = result.loss.value
    w = capture_window(drop_model(design, cal, loss_factor=0.15))
    t_true = w.h_trigger_m * 1000
    e_true = math.inf if w.h_escape_m is None else w.h_escape_m * 1000
    source = WindowSource(ModelInputs(design, cal, eta, "calibration"))
    p = BY_NAME["dynamics.loss_factor"]
    ball = Ball(design.ball.mass_g, design.ball.radius_mm)
    table = tabulate(source, (p.name,), [initial_axis(p.lo, p.hi, points=25, anchors=[eta])], (ball,))
    proto = [run_prototype(seed, design, table, (t_true, e_true), ball) for seed in range(args.seeds)]
    print(f"prototype, dynamics.loss_factor fitted (truth h_trigger {t_true:.0f} mm, h_escape "
          f"{'none' if math.isinf(e_true) else f'{e_true:.0f} mm'}):", flush=True)
    print(f"  drops until the ends' sd <= 5 mm:           {summary(proto)}", flush=True)


if __name__ == "__main__":
    main()
