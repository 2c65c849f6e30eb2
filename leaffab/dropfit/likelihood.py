"""The log-likelihood of a set of drops as a function of the fitted inputs theta and the scatter s
(docs/model.md §10), with s maximised out (the profile over the nuisance).

For fixed window ends the probit log-likelihood is concave in 1/s (each term is log Phi, or the log
of a difference of Phi, of an argument linear in 1/s: the ordinal probit model is log-concave), so
the maximum over s is found by golden-section search on log s, for many theta at once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from leaffab.dropfit.adapter import Ball, design_ball
from leaffab.dropfit.probit import log_likelihood
from leaffab.dropfit.table import EndsTable

SCATTER_MIN_MM = 1.0
"""Smallest scatter the fit allows: a GUESS for how well a release height is read off a ruler (about
1 mm). Without a floor, drops that are perfectly separated drive s to 0 and the likelihood to a step."""
SCATTER_MAX_MM = 200.0
"""Largest scatter allowed: a GUESS; drops that scatter by more than 0.2 m say nothing of the ends."""
GOLDEN_STEPS = 32
"""Golden-section steps on log s over [ln 1, ln 200]: the bracket shrinks to 2e-7 of its width (s to
a relative 1e-6, the log-likelihood, flat at its maximum, to far less)."""


@dataclass(frozen=True, eq=False)
class DropData:
    """The drops as arrays: heights (mm), outcome codes (0, 1, 2), the index of each drop's ball in
    ``balls``, and each drop's line in its file."""

    h_mm: np.ndarray
    codes: np.ndarray
    ball_index: np.ndarray
    balls: tuple[Ball, ...]
    lines: tuple[int, ...]
    outcomes: tuple[str, ...]

    @classmethod
    def from_drops(cls, drops, design) -> DropData:
        default = design_ball(design)
        balls: list[Ball] = []
        index = []
        for d in drops:
            b = Ball(d.ball_mass_g if d.ball_mass_g is not None else default.mass_g,
                     d.ball_radius_mm if d.ball_radius_mm is not None else default.radius_mm)
            if b not in balls:
                balls.append(b)
            index.append(balls.index(b))
        return cls(np.array([d.height_mm for d in drops], float), np.array([d.code for d in drops], int),
                   np.array(index, int), tuple(balls), tuple(d.line for d in drops),
                   tuple(d.outcome for d in drops))

    @property
    def n(self) -> int:
        return len(self.h_mm)


@dataclass(frozen=True, eq=False)
class Likelihood:
    """log L(theta, s) of ``data`` with the window ends from ``table`` (whose balls include every
    ball of the data)."""

    table: EndsTable
    data: DropData
    s_min_mm: float = SCATTER_MIN_MM
    s_max_mm: float = SCATTER_MAX_MM

    def __post_init__(self):
        missing = [b for b in self.data.balls if b not in self.table.balls]
        if missing:
            raise ValueError(f"table lacks balls {missing}")

    def ends(self, theta) -> tuple[np.ndarray, np.ndarray]:
        """Each drop's (h_trigger, h_escape) in mm at each row of theta: arrays (points, drops)."""
        t, e = self.table.ends_mm(theta)
        rows = [self.table.balls.index(b) for b in self.data.balls]
        pick = np.array(rows)[self.data.ball_index]
        return t[pick].T, e[pick].T

    def at(self, theta, s_mm) -> np.ndarray:
        """log L at each row of theta with scatter s_mm (scalar or one per row)."""
        t, e = self.ends(theta)
        s = np.broadcast_to(np.asarray(s_mm, float), (t.shape[0],))[:, None]
        return log_likelihood(self.data.codes, self.data.h_mm, t, e, s)

    def profile(self, theta) -> tuple[np.ndarray, np.ndarray]:
        """(max over s of log L, the maximising s in mm) at each row of theta."""
        t, e = self.ends(theta)
        return max_over_scatter(self.data.codes, self.data.h_mm, t, e, self.s_min_mm, self.s_max_mm)


def max_over_scatter(codes, h_mm, t_mm, e_mm, s_min_mm, s_max_mm) -> tuple[np.ndarray, np.ndarray]:
    """Golden-section maximum of log L over log s in [s_min, s_max], one per row of t_mm, e_mm."""
    m = t_mm.shape[0]

    def f(logs):
        return log_likelihood(codes, h_mm, t_mm, e_mm, np.exp(logs)[:, None])

    g = (math.sqrt(5.0) - 1.0) / 2.0
    a = np.full(m, math.log(s_min_mm))
    b = np.full(m, math.log(s_max_mm))
    c = b - g * (b - a)
    d = a + g * (b - a)
    fc, fd = f(c), f(d)
    for _ in range(GOLDEN_STEPS):
        left = fc >= fd  # the maximum lies in [a, d]
        a = np.where(left, a, c)
        b = np.where(left, d, b)
        new = np.where(left, b - g * (b - a), a + g * (b - a))
        fn = f(new)
        c, d = np.where(left, new, d), np.where(left, c, new)
        fc, fd = np.where(left, fn, fd), np.where(left, fc, fn)
    mid = 0.5 * (a + b)
    cands = np.stack([mid, np.full(m, math.log(s_min_mm)), np.full(m, math.log(s_max_mm))])
    vals = np.stack([f(x) for x in cands])
    best = np.argmax(vals, axis=0)
    ll = vals[best, np.arange(m)]
    return ll, np.exp(cands[best, np.arange(m)])
