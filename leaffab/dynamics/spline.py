"""A cubic spline on a uniform grid, evaluated with plain float arithmetic.

:mod:`leaffab.dynamics.cubic` builds the coefficients (the not-a-knot spline, scipy's CubicSpline
default); evaluating one scalar through scipy would cost about 20 us,
which the ODE right-hand side would pay a dozen times per call. The derivative used by the
equations of motion is the spline's own derivative, so the integrated system is exactly
Lagrangian for the tabulated functions and conserves their energy.
"""

from __future__ import annotations

import numpy as np


class UniformCubic:
    """Piecewise cubic through ``(x, y)``, ``x`` uniform; extrapolates with the end pieces."""

    __slots__ = ("x0", "dx", "m", "c")

    def __init__(self, x: np.ndarray, y: np.ndarray):
        from leaffab.dynamics.cubic import coefficients

        self.x0 = float(x[0])
        self.dx = float(x[1] - x[0])
        self.m = len(x) - 1
        self.c = [tuple(row) for row in coefficients(x, y).tolist()]

    def _piece(self, x: float):
        i = int((x - self.x0) / self.dx)
        i = 0 if i < 0 else (self.m - 1 if i >= self.m else i)
        return self.c[i], x - (self.x0 + i * self.dx)

    def __call__(self, x: float) -> float:
        (a, b, c, d), t = self._piece(x)
        return ((a * t + b) * t + c) * t + d

    def d1(self, x: float) -> float:
        (a, b, c, _), t = self._piece(x)
        return (3 * a * t + 2 * b) * t + c

    def d2(self, x: float) -> float:
        (a, b, _, _), t = self._piece(x)
        return 6 * a * t + 2 * b

    def all(self, x: float) -> tuple[float, float, float]:
        (a, b, c, d), t = self._piece(x)
        return ((a * t + b) * t + c) * t + d, (3 * a * t + 2 * b) * t + c, 6 * a * t + 2 * b
