"""The not-a-knot interpolating cubic spline on a uniform grid, in numpy (no scipy.interpolate:
the CLI imports only what it uses, and this is all the drop model needs).

A cubic spline is fixed by its values y_i and slopes m_i at the nodes; on a uniform grid (step h)
the slopes solve ``m_(i-1) + 4 m_i + m_(i+1) = 3 (y_(i+1) - y_(i-1)) / h`` inside, and not-a-knot
ends (the third derivative continuous at the second and the last but one node; nodes 0..n-1)
``m_0 - m_2 = 2 (D_0 - D_1) / h`` and ``m_(n-3) - m_(n-1) = 2 (D_(n-3) - D_(n-2)) / h`` with
``D_i = y_(i+1) - y_i``: the same spline as scipy's ``CubicSpline(x, y)`` (a test compares them).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np


@lru_cache(maxsize=16)
def _slope_operator(n: int) -> np.ndarray:
    """The matrix S (n x n) with m = S y / h for n nodes: the system above made tridiagonal (the first
    end row added to the second, the last subtracted from the last but one) and solved by the Thomas
    algorithm for every column of the identity at once."""
    if n < 4:
        raise ValueError("a not-a-knot cubic needs at least 4 nodes")
    lower = np.ones(n)
    diag = np.full(n, 4.0)
    upper = np.ones(n)
    B = np.zeros((n, n))
    for i in range(1, n - 1):
        B[i, i + 1], B[i, i - 1] = 3.0, -3.0
    # row 0: m_0 - m_2 = 2 (-y_0 + 2 y_1 - y_2); row 1 + row 0: 2 m_0 + 4 m_1 = ...
    B[0, :3] = -2.0, 4.0, -2.0
    B[0] += B[1]
    diag[0], upper[0] = 2.0, 4.0
    # row n-1: m_(n-3) - m_(n-1) = 2 (-y_(n-3) + 2 y_(n-2) - y_(n-1)); row n-2 - row n-1: 4 m_(n-2) + 2 m_(n-1)
    last = np.zeros(n)
    last[-3:] = -2.0, 4.0, -2.0
    B[-1] = B[-2] - last
    lower[-1], diag[-1] = 4.0, 2.0
    # Thomas algorithm (lower[i] multiplies m_(i-1), upper[i] m_(i+1))
    c = np.zeros(n)
    d = np.zeros((n, n))
    c[0] = upper[0] / diag[0]
    d[0] = B[0] / diag[0]
    for i in range(1, n):
        den = diag[i] - lower[i] * c[i - 1]
        c[i] = upper[i] / den if i < n - 1 else 0.0
        d[i] = (B[i] - lower[i] * d[i - 1]) / den
    for i in range(n - 2, -1, -1):
        d[i] -= c[i] * d[i + 1]
    return d


def node_slopes(x: np.ndarray, y: np.ndarray, axis: int = 0) -> np.ndarray:
    """Slopes dy/dx at the nodes of the spline through (x, y) along ``axis`` (x uniform)."""
    x = np.asarray(x, float)
    h = float(x[1] - x[0])
    y = np.moveaxis(np.asarray(y, float), axis, 0)
    m = np.tensordot(_slope_operator(len(x)), y, axes=(1, 0)) / h
    return np.moveaxis(m, 0, axis)


def coefficients(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Per interval (rows) the coefficients (a, b, c, d) of ``a t^3 + b t^2 + c t + d``, t = x - x_i."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    h = float(x[1] - x[0])
    m = node_slopes(x, y)
    d = (y[1:] - y[:-1]) / h
    c2 = (3 * d - 2 * m[:-1] - m[1:]) / h
    c3 = (m[:-1] + m[1:] - 2 * d) / (h * h)
    return np.column_stack([c3, c2, m[:-1], y[:-1]])


def evaluate(x: np.ndarray, y: np.ndarray, xs: np.ndarray) -> np.ndarray:
    """The spline through (x, y) at the points xs (inside the grid)."""
    C = coefficients(x, y)
    x0, h = float(x[0]), float(x[1] - x[0])
    i = np.clip(((np.asarray(xs) - x0) / h).astype(int), 0, len(x) - 2)
    t = np.asarray(xs) - (x0 + i * h)
    a, b, c, d = C[i, 0], C[i, 1], C[i, 2], C[i, 3]
    return ((a * t + b) * t + c) * t + d
