"""The designed motion the fabrication is sized for: the uniform path (DESIGN-NOTES section 4)
between the two stable states, and the largest valley and mountain fold angle every crease reaches
on it.

The stable states are the lowest-energy states of the open (psi < 0) and the closed (psi > 0)
branch (DESIGN-NOTES section 5). ``stable_psi_rad`` finds them here from ``springs.energy_J``; when
:mod:`leaffab.energy.landscape` lands it should supply these two psi values instead.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from leaffab.energy.springs import crease_angles
from leaffab.kinematics.uniform import branch_limits, rho_boundary, rho_main

_GRID = 2001
_LEVELS = 3


@dataclass(frozen=True, eq=False)
class FoldRanges:
    """Per crease (the springs' crease order): the largest valley (rho > 0) and mountain
    (rho < 0, as a positive number) fold angle on the path from ``psi_open_rad`` to
    ``psi_closed_rad``; 0 where the crease never folds that way."""

    psi_open_rad: float
    psi_closed_rad: float
    valley_max_rad: np.ndarray
    mountain_max_rad: np.ndarray


def _uniform_angles(springs, psi, n: int, alpha: float) -> np.ndarray:
    psi = np.atleast_1d(np.asarray(psi, dtype=float))
    rm = np.repeat(rho_main(psi, alpha)[:, None], n, axis=1)
    rb = np.repeat(rho_boundary(psi)[:, None], n, axis=1)
    return crease_angles(springs, rm, rb, alpha)


def _branch_minimum(springs, lo: float, hi: float, n: int, alpha: float) -> float:
    """psi of the lowest energy on [lo, hi]; among equal energies the one nearest flat, so that a
    crease system without stiffness is taken to rest flat rather than at a branch end.

    A grid search zoomed in around the best point (three levels, ~1e-9 rad): the energy along the
    path is smooth but may have kinks at psi = 0, where a bracketing optimiser gains nothing, and it
    keeps scipy.optimize's import (0.3 s) out of ``leaffab cut``.
    """
    psi = np.linspace(lo, hi, _GRID)
    e = springs.energy_J(_uniform_angles(springs, psi, n, alpha))
    tol = 1e-12 * max(1.0, float(np.max(np.abs(e))))
    ties = np.flatnonzero(e <= e.min() + tol)
    i = int(ties[np.argmin(np.abs(psi[ties]))])
    if ties[-1] - ties[0] > 2:
        return float(psi[i])
    for _ in range(_LEVELS - 1):
        lo, hi = psi[max(i - 1, 0)], psi[min(i + 1, len(psi) - 1)]
        psi = np.linspace(lo, hi, _GRID)
        i = int(np.argmin(springs.energy_J(_uniform_angles(springs, psi, n, alpha))))
    return float(psi[i])


def stable_psi_rad(springs, n: int, alpha: float) -> tuple[float, float]:
    """(psi_open, psi_closed): the energy minima of the open and the closed uniform branch."""
    psi_min, psi_max = branch_limits(alpha)
    return (_branch_minimum(springs, psi_min, 0.0, n, alpha), _branch_minimum(springs, 0.0, psi_max, n, alpha))


def fold_ranges(design, springs, *, samples: int = 1441) -> FoldRanges:
    """Largest fold angles of every crease on the uniform path between the stable states."""
    n, alpha = design.pattern.n_cell, design.pattern.alpha_rad
    p0, p1 = stable_psi_rad(springs, n, alpha)
    psi = np.unique(np.concatenate([np.linspace(p0, p1, samples), [p0, p1, 0.0]]))
    psi = psi[(psi >= p0) & (psi <= p1)]
    rho = _uniform_angles(springs, psi, n, alpha)
    return FoldRanges(p0, p1, np.maximum(rho.max(axis=0), 0.0), np.maximum(-rho.min(axis=0), 0.0))
