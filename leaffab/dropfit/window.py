"""The refitted capture window and its band (docs/model.md §10).

The window at the fitted values is simulated directly (not interpolated). Its band is the range of
each end over the fitted inputs' joint 95 % likelihood region, {theta : 2 (l_max - l_p(theta)) <=
chi2_k(0.95)} with s maximised out, read from the interpolated table: it covers the uncertainty of
the fitted inputs only; every other input keeps its value.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np

from leaffab.dropfit.adapter import Ball, Ends

CHI2_95 = {1: 3.841458820694124, 2: 5.991464547107979, 3: 7.814727903251178}
"""chi2 0.95 quantiles for 1, 2 and 3 degrees of freedom."""
BAND_COVERS = ("the fitted inputs over their joint 95 % profile-likelihood region (the uncertainty these drops "
               "leave in them); every other input held at its value, the calibration at its fitted values, so "
               "their uncertainty and the model's own form are not in it (leaffab window --band --drops-fit "
               "FIT.json adds every other input at its plausible range)")


@dataclass(frozen=True)
class FittedWindow:
    ball: Ball
    ends: Ends
    h_trigger_band_m: tuple[float | None, float | None] | None
    h_escape_band_m: tuple[float | None, float | None] | None

    def to_json_dict(self) -> dict:
        return {"h_trigger_m": self.ends.h_trigger_m, "h_escape_m": self.ends.h_escape_m,
                "h_trigger_band_m": None if self.h_trigger_band_m is None else list(self.h_trigger_band_m),
                "h_escape_band_m": None if self.h_escape_band_m is None else list(self.h_escape_band_m),
                "escape_search_limit_m": self.ends.escape_limit_m,
                "ball_mass_g": self.ball.mass_g, "ball_radius_mm": self.ball.radius_mm,
                "band_covers": BAND_COVERS}


def region_points(result) -> np.ndarray:
    """Points (rows of theta) inside the fitted inputs' joint 95 % region."""
    from leaffab.dropfit.likelihood import Likelihood

    params = [f.param for f in result.params]
    k = len(params)
    lik = Likelihood(result.table, result.data)
    if k == 1:
        grid = np.array([v for v, _ in result.params[0].profile])
        prof = np.array([lp for _, lp in result.params[0].profile])
        inside = grid[prof >= result.log_likelihood - CHI2_95[1] / 2]
        extra = [x for piece in result.params[0].pieces for x in piece]
        return np.concatenate([inside, extra, [result.params[0].value]])[:, None]
    n = {2: 41, 3: 15}[k]
    axes = [np.linspace(p.lo, p.hi, n) for p in params]
    pts = np.array(list(itertools.product(*axes)))
    prof, _ = lik.profile(pts)
    keep = pts[prof >= result.log_likelihood - CHI2_95[k] / 2]
    return np.vstack([keep, result.theta[None, :]])


def _band(values_mm: np.ndarray, center_m: float | None):
    """[lo, hi] (m) of an end over the region and the fitted value; hi None when some of them have no
    such end below the search limit; None when none has."""
    vals = [float(v) / 1000.0 for v in values_mm] + [math.inf if center_m is None else center_m]
    finite = [v for v in vals if math.isfinite(v)]
    if not finite:
        return None
    return min(finite), (max(finite) if len(finite) == len(vals) else None)


def fitted_window(source, result, ball: Ball) -> FittedWindow:
    """The window of ``ball`` at the fitted values (simulated) with its band (from the table)."""
    ends = source.one(ball, result.values)
    i = result.table.balls.index(ball)
    t, e = result.table.ends_mm(region_points(result))
    return FittedWindow(ball, ends, _band(t[i], ends.h_trigger_m), _band(e[i], ends.h_escape_m))
