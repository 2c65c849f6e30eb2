"""Exact area and line moments used for the leaf's inertia (Green's theorem on polygons).

For a rigid panel the world position of a flat point x is ``W [x, y, 1]``, so its kinetic energy is
``1/2 trace(W' S W'^T) psi_dot^2`` with ``S = int [x,y,1][x,y,1]^T dA`` over the flat panel: only the
area, first and second moments are needed, and they are exact for a polygon.
"""

from __future__ import annotations

import numpy as np


def polygon_moments(xy: np.ndarray) -> np.ndarray:
    """``S = int [x, y, 1]^T [x, y, 1] dA`` (3 x 3) of a simple polygon, vertices counter-clockwise.

    Shoelace-type sums: with ``c_i = x_i y_(i+1) - x_(i+1) y_i``, ``A = sum c_i / 2``,
    ``int x = sum (x_i + x_(i+1)) c_i / 6``, ``int x^2 = sum (x_i^2 + x_i x_(i+1) + x_(i+1)^2) c_i / 12``,
    ``int x y = sum (x_i y_(i+1) + 2 x_i y_i + 2 x_(i+1) y_(i+1) + x_(i+1) y_i) c_i / 24``.
    """
    x, y = np.asarray(xy, float).T
    x1, y1 = np.roll(x, -1), np.roll(y, -1)
    c = x * y1 - x1 * y
    a = c.sum() / 2
    sx = ((x + x1) * c).sum() / 6
    sy = ((y + y1) * c).sum() / 6
    ixx = ((x * x + x * x1 + x1 * x1) * c).sum() / 12
    iyy = ((y * y + y * y1 + y1 * y1) * c).sum() / 12
    ixy = ((x * y1 + 2 * x * y + 2 * x1 * y1 + x1 * y) * c).sum() / 24
    return np.array([[ixx, ixy, sx], [ixy, iyy, sy], [sx, sy, a]])


def segment_moments(p0, p1) -> np.ndarray:
    """``int [x, y, 1]^T [x, y, 1] ds`` over the straight segment p0 -> p1 (per unit line density)."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    a = np.array([p0[0], p0[1], 1.0])
    b = np.array([p1[0] - p0[0], p1[1] - p0[1], 0.0])
    length = float(np.hypot(b[0], b[1]))
    return length * (np.outer(a, a) + (np.outer(a, b) + np.outer(b, a)) / 2 + np.outer(b, b) / 3)
