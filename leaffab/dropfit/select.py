"""The default input to fit: the one the drops inform most (docs/model.md §10).

For each candidate input the window ends are simulated at its current value and a quarter of its
plausible range away (above, or below near the upper bound); the slopes d h_trigger / d theta and
d h_escape / d theta, with the scatter fitted at the current values, give the expected Fisher
information the drops (at their heights, for the ball most of them used) carry about it,

    I = sum_drops sum_outcomes (dP/dtheta)^2 / P,   dP/dtheta = dP/dt t' + dP/de e',

and the score ``range x sqrt(I)``: how many standard errors the plausible range spans. The input
with the largest score is fitted.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from leaffab.dropfit.adapter import current_values
from leaffab.dropfit.likelihood import SCATTER_MAX_MM, SCATTER_MIN_MM, max_over_scatter
from leaffab.dropfit.params import PARAMS, Param
from leaffab.dropfit.probit import end_derivatives, probabilities


@dataclass(frozen=True)
class Score:
    name: str
    value: float
    dh_trigger_mm: float
    dh_escape_mm: float | None
    score: float

    def to_json_dict(self) -> dict:
        return {"default": self.value, "dh_trigger_mm_over_range": self.dh_trigger_mm,
                "dh_escape_mm_over_range": self.dh_escape_mm, "range_in_standard_errors": self.score}


@dataclass(frozen=True)
class Choice:
    chosen: str
    scores: tuple[Score, ...]
    scatter_mm: float
    reason: str

    def to_json_dict(self) -> dict:
        return {"method": "expected Fisher information of the drops about each input, times its plausible range "
                          "(docs/model.md §10)",
                "chosen": self.chosen, "reason": self.reason, "scatter_at_defaults_mm": self.scatter_mm,
                "scores": {s.name: s.to_json_dict() for s in self.scores}}


def _mm(h_m):
    return np.inf if h_m is None else 1000.0 * h_m


def _slope(lo_end, hi_end, span):
    if lo_end is None or hi_end is None:
        return 0.0
    return (hi_end - lo_end) * 1000.0 / span


def step_point(p: Param, v0: float) -> float:
    """The value a quarter of the range above the current one (below it near the upper bound)."""
    up = p.clip(v0 + p.width / 4)
    return up if up - v0 >= p.width / 8 else p.clip(v0 - p.width / 4)


def choose(source, data, design_ball, *, candidates: tuple[Param, ...] = PARAMS) -> Choice:
    """Score every candidate on the drops ``data`` (a :class:`~leaffab.dropfit.likelihood.DropData`)."""
    counts = np.bincount(data.ball_index, minlength=len(data.balls))
    ball = data.balls[int(np.argmax(counts))]
    defaults = current_values(source.inputs, ball, [p.name for p in candidates])
    tasks = [(ball, {})]
    pts = {}
    for p in candidates:
        pts[p.name] = step_point(p, defaults[p.name])
        tasks.append((ball, {p.name: pts[p.name]}))
    ends = source.many(tasks)
    base = ends[0]
    memo = getattr(source, "memo", None)
    if memo is not None:  # a candidate at its current value is the model as it is: the same window
        for p in candidates:
            memo.setdefault(source.key(ball, {p.name: defaults[p.name]}), base)
    mine = data.ball_index == data.balls.index(ball)
    h = data.h_mm[mine]
    t0, e0 = _mm(base.h_trigger_m), _mm(base.h_escape_m)
    _, s = max_over_scatter(data.codes[mine], h, np.array([[t0] * len(h)]), np.array([[e0] * len(h)]),
                            SCATTER_MIN_MM, SCATTER_MAX_MM)
    s0 = float(s[0])
    P = probabilities(h, t0, e0, s0)
    dPdt, dPde = end_derivatives(h, t0, e0, s0)
    scores = []
    for i, p in enumerate(candidates):
        lo_e, hi_e = base, ends[1 + i]
        span = pts[p.name] - defaults[p.name]
        if span < 0:
            lo_e, hi_e, span = hi_e, lo_e, -span
        st = _slope(lo_e.h_trigger_m, hi_e.h_trigger_m, span) if span > 0 else 0.0
        se = _slope(lo_e.h_escape_m, hi_e.h_escape_m, span) if span > 0 else 0.0
        dP = dPdt * st + dPde * se
        with np.errstate(divide="ignore", invalid="ignore"):
            info = float(np.sum(np.where(P > 1e-300, dP * dP / np.where(P > 1e-300, P, 1.0), 0.0)))
        esc = None if (lo_e.h_escape_m is None or hi_e.h_escape_m is None) else se * p.width
        scores.append(Score(p.name, defaults[p.name], st * p.width, esc, p.width * float(np.sqrt(info))))
    best = max(scores, key=lambda s_: s_.score)
    others = ", ".join(f"{s_.name} {s_.score:.1f}" for s_ in scores if s_ is not best)
    reason = (f"{best.name}: over its plausible range it moves h_trigger by {best.dh_trigger_mm:+.0f} mm"
              + ("" if best.dh_escape_mm is None else f" and h_escape by {best.dh_escape_mm:+.0f} mm")
              + f"; at these drops' heights (scatter {s0:.0f} mm at the defaults) the range spans "
              f"{best.score:.1f} standard errors" + (f" (next: {others})" if others else ""))
    return Choice(best.name, tuple(scores), s0, reason)
