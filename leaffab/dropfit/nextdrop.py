"""The next drop: the height that most reduces the uncertainty of the window's ends (docs/model.md
§10).

A Bayesian design over a height grid. The posterior of (theta, s) given the drops so far is taken on
a grid: the likelihood of :mod:`leaffab.dropfit.likelihood` times a flat prior on theta over its
plausible range and on log s over [1, 200] mm. Each grid point has window ends h_trigger(theta) and
h_escape(theta) for the next drop's ball (an escape beyond the search limit counts as at the limit).
For every candidate height h the expected posterior variance after one more drop is

    E[Var] = sum_y p(y | h) Var(ends | drops, y at h),   p(y | h) = sum w P(y | h, theta, s)

summed over both ends; the next height is the one with the smallest (the largest expected reduction
in the ends' variance). When the drops leave no variance to reduce (the ends do not depend on the
fitted inputs), the height whose outcome is least predictable (largest predictive entropy) is taken.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from leaffab.dropfit.likelihood import SCATTER_MAX_MM, SCATTER_MIN_MM, Likelihood
from leaffab.dropfit.probit import probabilities

THETA_POINTS = {1: 161, 2: 31, 3: 13}
SCATTER_POINTS = 25
HEIGHT_POINTS = 400
METHOD = ("Bayesian design: the height on a grid that minimises the expected posterior variance of h_trigger "
          "plus h_escape after one more drop (flat prior on the fitted inputs over their plausible ranges and on "
          "log s over [1, 200] mm; docs/model.md §10)")


@dataclass(frozen=True)
class NextDrop:
    next_height_mm: float
    reason: str
    sd_now_mm: tuple[float, float]
    sd_after_mm: tuple[float, float]
    probabilities: tuple[float, float, float]
    heights_mm: tuple[float, float]

    def to_json_dict(self, ball) -> dict:
        return {"next_height_mm": self.next_height_mm, "reason": self.reason, "method": METHOD,
                "ball_mass_g": ball.mass_g, "ball_radius_mm": ball.radius_mm,
                "h_trigger_sd_mm": self.sd_now_mm[0], "h_escape_sd_mm": self.sd_now_mm[1],
                "expected_sd_after_mm": list(self.sd_after_mm),
                "outcome_probabilities": dict(zip(("no_trigger", "grasp", "trigger_no_hold"), self.probabilities)),
                "heights_searched_mm": list(self.heights_mm)}


def posterior(lik: Likelihood, params) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(theta points (M, k), s values (S,), normalised weights (M, S))."""
    k = len(params)
    axes = [np.linspace(p.lo, p.hi, THETA_POINTS[k]) for p in params]
    theta = np.array(list(itertools.product(*axes)))
    s = np.exp(np.linspace(math.log(SCATTER_MIN_MM), math.log(SCATTER_MAX_MM), SCATTER_POINTS))
    logw = np.stack([lik.at(theta, si) for si in s], axis=1)
    logw = np.where(np.isfinite(logw), logw, -np.inf)
    top = np.max(logw)
    if not np.isfinite(top):
        return theta, s, np.full(logw.shape, 1.0 / logw.size)
    w = np.exp(logw - top)
    return theta, s, w / w.sum()


def _moments(w, x):
    m = np.sum(w * x)
    return m, max(float(np.sum(w * x * x) - m * m), 0.0)


def next_drop(lik: Likelihood, params, ball) -> NextDrop:
    """The next drop height for ``ball`` given the drops of ``lik``."""
    theta, s, w = posterior(lik, params)
    b = lik.table.balls.index(ball)
    t, e = lik.table.ends_mm(theta)
    t, e = t[b], e[b]
    limit = lik.table.limit_mm(b)
    xt = np.where(np.isfinite(t), t, limit)
    xe = np.minimum(np.where(np.isfinite(e), e, limit), limit)
    wt = w.sum(axis=1)
    _, vt = _moments(wt, xt)
    _, ve = _moments(wt, xe)
    live = wt > 1e-6 * wt.max()
    lo = max(1.0, 0.8 * float(np.min(xt[live])))
    # up to beyond the highest end found; an escape beyond the search limit sets no upper height
    found = np.concatenate([t[live][np.isfinite(t[live])], e[live][np.isfinite(e[live])]])
    hi = 1.2 * float(np.max(found)) if found.size else 2.0 * lo
    step = max(1.0, math.ceil((hi - lo) / HEIGHT_POINTS))
    heights = np.arange(math.floor(lo), math.ceil(hi) + step, step)
    sel = live  # theta points carrying weight; the rest change no sum
    ws, ts, es, xts, xes = w[sel], t[sel], e[sel], xt[sel], xe[sel]
    exp_var = np.empty(len(heights))
    entropy = np.empty(len(heights))
    after = np.empty((len(heights), 2))
    for i, h in enumerate(heights):
        P = probabilities(h, ts[:, None], es[:, None], s[None, :])  # (M, S, 3)
        W = ws[..., None] * P
        py = W.sum(axis=(0, 1))
        tot = np.zeros(2)
        for y in range(3):
            if py[y] <= 0:
                continue
            wy = W[..., y].sum(axis=1) / py[y]
            tot += py[y] * np.array([_moments(wy, xts)[1], _moments(wy, xes)[1]])
        after[i] = tot
        exp_var[i] = tot.sum()
        q = py[py > 0]
        entropy[i] = -float(np.sum(q * np.log(q)))
    if vt + ve > 1e-6:
        i = int(np.argmin(exp_var))
        no_escape = not np.any(np.isfinite(e[live]))
        esc = ("no escape below the search limit" if no_escape else
               f"h_escape +-{math.sqrt(ve):.0f} -> +-{math.sqrt(after[i, 1]):.0f} mm")
        why = (f"a drop from {heights[i]:.0f} mm is expected to shrink the posterior spread of the window's ends most: "
               f"h_trigger +-{math.sqrt(vt):.0f} -> +-{math.sqrt(after[i, 0]):.0f} mm, {esc} (one standard deviation)")
    else:
        i = int(np.argmax(entropy))
        why = (f"the fitted inputs do not move the window's ends, so no drop can pin them better; a drop from "
               f"{heights[i]:.0f} mm has the least predictable outcome and tells most about the scatter")
    P = probabilities(heights[i], t[:, None], e[:, None], s[None, :])
    py = (w[..., None] * P).sum(axis=(0, 1))
    why += (f"; expected outcome there: no_trigger {py[0]:.2f}, grasp {py[1]:.2f}, trigger_no_hold {py[2]:.2f}")
    return NextDrop(float(heights[i]), why, (math.sqrt(vt), math.sqrt(ve)),
                    (math.sqrt(after[i, 0]), math.sqrt(after[i, 1])), tuple(float(x) for x in py),
                    (float(heights[0]), float(heights[-1])))
