"""Stable states on the uniform path (DESIGN-NOTES section 5): the lowest energy on the open branch
(psi < 0) and on the closed branch (psi > 0). A small stand-in used by ``leaffab shape --state``;
the energy-landscape module computes the full landscape (minima, peak, dE_g, dE_r)."""

from __future__ import annotations

import numpy as np

from leaffab.energy.springs import crease_angles
from leaffab.kinematics import uniform

_GRID = 721


def uniform_energy_J(springs, psi_rad, alpha: float) -> np.ndarray:
    """Energy on the uniform path at Euler angle(s) ``psi_rad``, J."""
    psi = np.atleast_1d(np.asarray(psi_rad, dtype=float))
    n = len(set(springs.cells))
    rm = np.repeat(uniform.rho_main(psi, alpha)[:, None], n, axis=1)
    rb = np.repeat(uniform.rho_boundary(psi)[:, None], n, axis=1)
    return springs.energy_J(crease_angles(springs, rm, rb, alpha))


def uniform_minimum_psi(springs, alpha: float, branch: str) -> float:
    """psi (rad) of the lowest energy on one branch ("open" or "closed"): a grid search refined by a
    bounded scalar minimisation on the grid cell around the best point (so a shallow second minimum
    is not missed); it may be the flat end (psi = 0) when the branch has no interior minimum."""
    from scipy.optimize import minimize_scalar

    lo, hi = uniform.branch_limits(alpha)
    ends = {"open": (lo, 0.0), "closed": (0.0, hi)}
    if branch not in ends:
        raise ValueError(f"branch must be 'open' or 'closed', not {branch!r}")
    a, b = ends[branch]
    grid = np.linspace(a, b, _GRID)
    e = uniform_energy_J(springs, grid, alpha)
    i = int(np.argmin(e))
    left, right = grid[max(i - 1, 0)], grid[min(i + 1, _GRID - 1)]
    res = minimize_scalar(lambda p: float(uniform_energy_J(springs, p, alpha)[0]),
                          bounds=(left, right), method="bounded", options={"xatol": 1e-10})
    return float(res.x) if res.fun <= e[i] else float(grid[i])
