"""Synthetic drops for the drops-fit tests, generated independently of leaffab.dropfit: a drop from
h behaves as one from h + s z (z standard normal) against the window [t, e]."""

from __future__ import annotations

import numpy as np

OUTCOMES = ("no_trigger", "grasp", "trigger_no_hold")


def synthetic_outcomes(heights_mm, t_mm, e_mm, s_mm, seed):
    """The outcome of each drop: no_trigger below t, trigger_no_hold above e, grasp between."""
    rng = np.random.default_rng(seed)
    eff = np.asarray(heights_mm, float) + s_mm * rng.standard_normal(len(heights_mm))
    return [OUTCOMES[0] if x < t_mm else OUTCOMES[2] if x > e_mm else OUTCOMES[1] for x in eff]


def around_both_ends(t_mm, e_mm, *, n_per_end=15, half_width_mm=45.0, seed=0):
    """Heights spread evenly (then jittered) over t +- w and e +- w, rounded to whole mm."""
    rng = np.random.default_rng(10_000 + seed)
    grid = np.linspace(-half_width_mm, half_width_mm, n_per_end)
    jitter = rng.uniform(-0.5, 0.5, (2, n_per_end)) * (grid[1] - grid[0])
    return np.round(np.concatenate([t_mm + grid + jitter[0], e_mm + grid + jitter[1]]))


def around_trigger(t_mm, *, n=30, half_width_mm=45.0, seed=0):
    """Heights spread evenly (then jittered) over t +- w, rounded to whole mm."""
    rng = np.random.default_rng(20_000 + seed)
    grid = np.linspace(-half_width_mm, half_width_mm, n)
    return np.round(t_mm + grid + rng.uniform(-0.5, 0.5, n) * (grid[1] - grid[0]))


def write_drops(path, heights_mm, outcomes, *, synthetic=True, balls=None):
    lines = ["# SYNTHETIC drops made by the leaffab tests"] if synthetic else []
    if balls is None:
        lines.append("height_mm,outcome")
        lines += [f"{h:g},{o}" for h, o in zip(heights_mm, outcomes)]
    else:
        lines.append("height_mm,outcome,ball_mass_g,ball_radius_mm")
        lines += [f"{h:g},{o},{m:g},{r:g}" for h, o, (m, r) in zip(heights_mm, outcomes, balls)]
    path.write_text("\n".join(lines) + "\n")
    return path
