"""The designed motion the fabrication is sized for: the uniform path (docs/model.md §4)
between the two stable states, and the largest valley and mountain fold angle every crease reaches
on it.

The stable states are an input here: the as-built model (:func:`leaffab.asbuilt.solve`) finds
them from the crease springs of the laminate as cut, which in turn depend on these fold ranges
(docs/model.md §8). A design with no minimum on one side (monostable) moves only between flat
and its one stable state (that side's angle is 0).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from leaffab.kinematics.uniform import role_angles

FOLD_RANGE_SAMPLES = 1441
"""Samples of the uniform path between the stable states (plus both ends and the flat state)."""


@dataclass(frozen=True, eq=False)
class FoldRanges:
    """Per crease (the crease order of :func:`leaffab.fabrication.frames.crease_frames`): the
    largest valley (rho > 0) and mountain (rho < 0, as a positive number) fold angle on the path
    from ``psi_open_rad`` to ``psi_closed_rad``; 0 where the crease never folds that way."""

    psi_open_rad: float
    psi_closed_rad: float
    valley_max_rad: np.ndarray
    mountain_max_rad: np.ndarray


def fold_ranges(roles, psi_open_rad: float, psi_closed_rad: float, alpha: float, *,
                samples: int = FOLD_RANGE_SAMPLES) -> FoldRanges:
    """Largest fold angles of creases of roles ``roles`` (one per crease, in crease order) on the
    uniform path of central angle ``alpha`` between ``psi_open_rad`` <= 0 <= ``psi_closed_rad``.

    On the uniform path every crease of one role folds alike (docs/model.md §4), so a crease's
    range is its role's.
    """
    p0, p1 = float(psi_open_rad), float(psi_closed_rad)
    psi = np.unique(np.concatenate([np.linspace(p0, p1, samples), [p0, p1, 0.0]]))
    psi = psi[(psi >= p0) & (psi <= p1)]
    ang = role_angles(psi, alpha)
    hi = {r: max(0.0, float(a.max())) for r, a in ang.items()}  # max(0, -0.0) is 0.0: no "-0.0 deg"
    lo = {r: max(0.0, float(-a.min())) for r, a in ang.items()}
    return FoldRanges(p0, p1, np.array([hi[r] for r in roles], dtype=float),
                      np.array([lo[r] for r in roles], dtype=float))
