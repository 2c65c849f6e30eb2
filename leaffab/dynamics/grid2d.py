"""A bicubic spline on a uniform 2-D grid, evaluated with plain float arithmetic (the 2-D sibling
of :mod:`leaffab.dynamics.spline`).

The surface is the tensor product of not-a-knot cubic splines (:mod:`leaffab.dynamics.cubic`; the
surface scipy's interpolating RectBivariateSpline gives); on each cell it is one bicubic
polynomial, fixed by the values, the two first derivatives and the cross derivative at the cell's
four corners (bicubic Hermite form), so the per-cell coefficients below reproduce it exactly. The forces use the polynomial's own gradient, so a contact potential built on it is
exactly conservative.
"""

from __future__ import annotations

import numpy as np

_M = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [-3.0, 3.0, -2.0, -1.0], [2.0, -2.0, 1.0, 1.0]])


class UniformBicubic:
    """f(x, y) on ``x`` (uniform) by ``y`` (uniform); clamps to the grid outside it."""

    __slots__ = ("x0", "dx", "y0", "dy", "nx", "ny", "C", "_key", "_c")

    def __init__(self, x: np.ndarray, y: np.ndarray, f: np.ndarray):
        from leaffab.dynamics.cubic import node_slopes

        x = np.asarray(x, float)
        y = np.asarray(y, float)
        self.x0, self.dx = float(x[0]), float(x[1] - x[0])
        self.y0, self.dy = float(y[0]), float(y[1] - y[0])
        self.nx, self.ny = len(x) - 1, len(y) - 1
        v = np.asarray(f, float)
        fx = node_slopes(x, v, axis=0)
        vx = fx * self.dx
        vy = node_slopes(y, v, axis=1) * self.dy
        vxy = node_slopes(y, fx, axis=1) * self.dx * self.dy
        F = np.empty((self.nx, self.ny, 4, 4))
        F[:, :, 0, 0], F[:, :, 0, 1] = v[:-1, :-1], v[:-1, 1:]
        F[:, :, 1, 0], F[:, :, 1, 1] = v[1:, :-1], v[1:, 1:]
        F[:, :, 0, 2], F[:, :, 0, 3] = vy[:-1, :-1], vy[:-1, 1:]
        F[:, :, 1, 2], F[:, :, 1, 3] = vy[1:, :-1], vy[1:, 1:]
        F[:, :, 2, 0], F[:, :, 2, 1] = vx[:-1, :-1], vx[:-1, 1:]
        F[:, :, 3, 0], F[:, :, 3, 1] = vx[1:, :-1], vx[1:, 1:]
        F[:, :, 2, 2], F[:, :, 2, 3] = vxy[:-1, :-1], vxy[:-1, 1:]
        F[:, :, 3, 2], F[:, :, 3, 3] = vxy[1:, :-1], vxy[1:, 1:]
        # a_ij of p(t, u) = sum a_ij t^i u^j on the unit cell
        A = np.einsum("ik,xykl,jl->xyij", _M, F, _M)
        self.C = A.reshape(self.nx, self.ny, 16)
        self._key = None
        self._c = None

    def _cell(self, x: float, y: float):
        i = int((x - self.x0) / self.dx)
        i = 0 if i < 0 else (self.nx - 1 if i >= self.nx else i)
        j = int((y - self.y0) / self.dy)
        j = 0 if j < 0 else (self.ny - 1 if j >= self.ny else j)
        if (i, j) != self._key:
            self._key = (i, j)
            self._c = self.C[i, j].tolist()
        return self._c, (x - self.x0) / self.dx - i, (y - self.y0) / self.dy - j

    def __call__(self, x: float, y: float) -> float:
        return self.grad(x, y)[0]

    def grad(self, x: float, y: float) -> tuple[float, float, float]:
        """(f, df/dx, df/dy) at (x, y)."""
        c, t, u = self._cell(x, y)
        # rows i = 0..3 (powers of t): q_i(u) and q_i'(u) by Horner
        q0 = ((c[3] * u + c[2]) * u + c[1]) * u + c[0]
        q1 = ((c[7] * u + c[6]) * u + c[5]) * u + c[4]
        q2 = ((c[11] * u + c[10]) * u + c[9]) * u + c[8]
        q3 = ((c[15] * u + c[14]) * u + c[13]) * u + c[12]
        d0 = (3 * c[3] * u + 2 * c[2]) * u + c[1]
        d1 = (3 * c[7] * u + 2 * c[6]) * u + c[5]
        d2 = (3 * c[11] * u + 2 * c[10]) * u + c[9]
        d3 = (3 * c[15] * u + 2 * c[14]) * u + c[13]
        f = ((q3 * t + q2) * t + q1) * t + q0
        ft = (3 * q3 * t + 2 * q2) * t + q1
        fu = ((d3 * t + d2) * t + d1) * t + d0
        return f, ft / self.dx, fu / self.dy
