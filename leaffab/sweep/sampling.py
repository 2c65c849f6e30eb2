"""A seeded Latin hypercube over design keys (McKay, Beckman and Conover, Technometrics 21, 1979),
drawn with scipy's ``qmc.LatinHypercube``: each key's range is cut into ``samples`` equal strata and
every stratum holds exactly one row."""

from __future__ import annotations

import math


def unit_hypercube(dimensions: int, samples: int, seed: int):
    """``samples`` x ``dimensions`` points in [0, 1), one per stratum of every axis."""
    from scipy.stats import qmc

    try:
        sampler = qmc.LatinHypercube(d=dimensions, rng=seed)
    except TypeError:  # scipy < 1.15 names it seed
        sampler = qmc.LatinHypercube(d=dimensions, seed=seed)
    return sampler.random(samples)


def scale(u: float, kind: str, lo, hi):
    """A unit coordinate ``u`` as a value of a key of ``kind`` in [lo, hi]: an integer key takes the
    stratum of ``hi - lo + 1`` equal ones that ``u`` falls into."""
    if kind == "int":
        return int(min(hi, lo + math.floor(u * (hi - lo + 1))))
    return float(lo + u * (hi - lo))


def latin_hypercube(kinds, bounds, *, samples: int, seed: int) -> tuple[tuple, ...]:
    """Rows of values, one per sample, for keys of ``kinds`` with ``bounds`` [(lo, hi), ...]."""
    points = unit_hypercube(len(kinds), samples, seed)
    return tuple(tuple(scale(float(u), kind, lo, hi) for u, kind, (lo, hi) in zip(row, kinds, bounds))
                 for row in points)
