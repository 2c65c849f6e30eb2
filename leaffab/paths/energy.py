"""The crease energy as a function of the 2n angles at O, and its gradient (docs/model.md §4a, §5).

Every crease of cell k follows the cell's main angle ``rho_M,k`` through the Miura vertex (inner
main ``rho_M``, outer main ``-rho_M``, sub ``rho_S(rho_M)``, docs/model.md §3), and boundary crease k
is ``rho_B,k`` itself, so ``E(rho_O) = 1/2 sum_j k_j (rho_j - rest_j)^2`` (paper eq. energy) and by the
chain rule

    dE/drho_M,k = sum_(j in cell k) k_j (rho_j - rest_j) d rho_j / d rho_M,k,     d rho_j / d rho_M = 1, -1, rho_S'
    dE/drho_B,k = k_B (rho_B,k - rest_B)

with ``rho_S' `` from :func:`leaffab.kinematics.miura.sub_angle_slope`. The energy itself is the
springs' own (:meth:`leaffab.energy.springs.CreaseSprings.energy_J` of
:func:`leaffab.energy.springs.crease_angles`), so this module adds only the derivative.
Energies in J, angles in radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from leaffab.energy.springs import CreaseSprings, crease_angles
from leaffab.kinematics.miura import sub_angle_slope


@dataclass(frozen=True, eq=False)
class CreaseEnergy:
    """E(rho_O) and its gradient for the springs of one design on n cells."""

    springs: CreaseSprings
    n_cell: int

    @property
    def alpha_rad(self) -> float:
        return math.pi / self.n_cell

    def angles(self, x) -> np.ndarray:
        """Fold angle of every crease, ``(..., 5n)``, for states ``x (..., 2n)``."""
        x = np.asarray(x, dtype=float)
        return crease_angles(self.springs, x[..., 0::2], x[..., 1::2], self.alpha_rad)

    def energy_J(self, x) -> np.ndarray:
        """E of states ``x (..., 2n)``, J."""
        return np.asarray(self.springs.energy_J(self.angles(x)))

    def gradient_J(self, x) -> np.ndarray:
        """dE/drho_O, ``(..., 2n)``, J/rad (module docstring)."""
        x = np.asarray(x, dtype=float)
        s = self.springs
        cell = np.array(s.cells) - 1
        roles = np.array(s.roles)
        moment = s.k_Nmm_per_rad * (self.angles(x) - s.rest_rad) / 1000.0
        rm = x[..., 0::2]
        slope = np.where(roles == "main_inner", 1.0, np.where(roles == "main_outer", -1.0, 1.0))
        slope = np.broadcast_to(slope, moment.shape).copy()
        sub = roles == "sub"
        slope[..., sub] = sub_angle_slope(rm[..., cell[sub]], self.alpha_rad)
        index = np.where(roles == "boundary", 2 * cell + 1, 2 * cell)
        g = np.zeros(x.shape)
        flat = (moment * slope).reshape(-1, moment.shape[-1])
        out = g.reshape(-1, x.shape[-1])
        for j in range(moment.shape[-1]):
            out[:, index[j]] += flat[:, j]
        return out.reshape(x.shape)

    def curvature_bound(self) -> float:
        """An upper bound of the second derivative of E along any single angle, J/rad^2: the step
        scale of the descent (|rho_S'| <= 1 / cos(alpha))."""
        s = self.springs
        cell = np.array(s.cells) - 1
        roles = np.array(s.roles)
        k = s.k_Nmm_per_rad / 1000.0
        c = math.cos(self.alpha_rad)
        w = np.where(roles == "sub", 1.0 / c**2, 1.0)
        per = np.zeros(2 * self.n_cell)
        index = np.where(roles == "boundary", 2 * cell + 1, 2 * cell)
        np.add.at(per, index, k * w)
        # the sub crease's k_S (rho_S - rest_S) rho_S'' term: |rho_S - rest_S| <= 2 pi, and
        # rho_S'' = -cos(alpha) sin^2(alpha) sin(rho_M) / (2 D^2) with D >= cos^2(alpha) (sub_angle_slope)
        extra = np.zeros(2 * self.n_cell)
        np.add.at(extra, index, np.where(roles == "sub", k * 2 * math.pi * math.tan(self.alpha_rad) ** 2 / (2 * c), 0.0))
        return float((per + extra).max())
