"""The uniform grasping mode (paper eqs. uni_cond and Rodrigues; DESIGN-NOTES section 4).

All cells move alike, parametrised by the Euler angle psi (psi < 0 open, 0 flat, psi > 0 closed).
Eq. (uni_cond), ``cos(psi) - tan(alpha) sin(psi) sin(rho_M/2) = cos(rho_M/2)``, is a harmonic
equation in rho_M / 2 and has the closed form used here; the boundary crease follows
``rho_B = -2 |psi|``. Tests check both against the equations solved numerically and against the
loop-closure product. Angles in radians.
"""

from __future__ import annotations

import numpy as np


def branch_limits(alpha: float) -> tuple[float, float]:
    """(psi_min, psi_max): the open branch ends at -pi/2 (rho_B = -pi), the closed one at
    pi/2 - alpha (rho_M = pi: the panels meet)."""
    return (-np.pi / 2, np.pi / 2 - alpha)


def rho_main(psi, alpha: float):
    """Inner-main fold angle rho_M(psi) on the uniform path.

    ``rho_M / 2 = atan(tan(alpha) sin(psi)) + acos(cos(psi) / sqrt(1 + tan^2(alpha) sin^2(psi)))``.

    Examples
    --------
    >>> import math
    >>> round(math.degrees(float(rho_main(math.radians(10), math.pi / 5))), 4)
    38.9721
    """
    psi = np.asarray(psi, dtype=float)
    b = np.tan(alpha) * np.sin(psi)
    c = np.clip(np.cos(psi) / np.sqrt(1.0 + b * b), -1.0, 1.0)
    return 2.0 * (np.arctan(b) + np.arccos(c))


def rho_boundary(psi):
    """Boundary fold angle on the uniform path: ``rho_B = -2 |psi|`` (a mountain fold)."""
    return -2.0 * np.abs(np.asarray(psi, dtype=float))


def psi_from_rho_main(rho_m, alpha: float, *, branch: str = "closed"):
    """Inverse of :func:`rho_main` on one branch (``"open"`` or ``"closed"``).

    Examples
    --------
    >>> import math
    >>> round(math.degrees(float(psi_from_rho_main(math.radians(7.1), math.pi / 5))), 4)
    1.8092
    """
    rho_m = np.asarray(rho_m, dtype=float)
    t = np.tan(alpha) * np.sin(rho_m / 2)
    delta = np.arctan(t)
    c = np.clip(np.cos(rho_m / 2) / np.sqrt(1.0 + t * t), -1.0, 1.0)
    if branch == "closed":
        return np.arccos(c) - delta
    if branch == "open":
        return -np.arccos(c) - delta
    raise ValueError(f"branch must be 'open' or 'closed', not {branch!r}")
