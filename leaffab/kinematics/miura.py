"""The degree-4 Miura vertex at A (docs/model.md §3).

Sectors pi - alpha, alpha, alpha, pi - alpha around AO, AD, AE, AF; on the branch that keeps the
mountain/valley assignment the outer main crease folds opposite to the inner one and the sub
creases follow ``tan(rho_S / 2) = tan(rho_M / 2) / cos(alpha)``. Angles in radians.
"""

from __future__ import annotations

import numpy as np


def sub_angle(rho_main, alpha):
    """Sub-crease fold angle rho_S for inner-main fold angle rho_M (radians, array-friendly).

    Written with ``arctan2`` so that rho_M = pi maps to rho_S = pi without dividing by zero.

    Examples
    --------
    >>> import math
    >>> round(float(sub_angle(math.pi / 2, math.pi / 5)), 6)
    1.781163
    """
    half = np.asarray(rho_main, dtype=float) / 2
    return 2 * np.arctan2(np.sin(half), np.cos(half) * np.cos(alpha))


def outer_angle(rho_main):
    """Outer-main fold angle: the inner one mirrored, ``rho_outer = -rho_M``."""
    return -np.asarray(rho_main, dtype=float)


def main_from_sub(rho_sub, alpha):
    """Inverse of :func:`sub_angle`: rho_M from rho_S."""
    half = np.asarray(rho_sub, dtype=float) / 2
    return 2 * np.arctan2(np.sin(half) * np.cos(alpha), np.cos(half))


def sub_angle_slope(rho_main, alpha):
    """``d rho_S / d rho_M`` of :func:`sub_angle`: ``cos(alpha) / (cos^2(alpha) cos^2(h) + sin^2(h))``
    with ``h = rho_M / 2`` (the derivative of ``2 atan(tan(h) / cos(alpha))``; 1 / cos(alpha) at the
    flat state, cos(alpha) at rho_M = pi).

    Examples
    --------
    >>> import math
    >>> round(float(sub_angle_slope(0.0, math.pi / 5)), 6), round(1 / math.cos(math.pi / 5), 6)
    (1.236068, 1.236068)
    """
    h = np.asarray(rho_main, dtype=float) / 2
    c = np.cos(alpha)
    return c / (c * c * np.cos(h) ** 2 + np.sin(h) ** 2)
