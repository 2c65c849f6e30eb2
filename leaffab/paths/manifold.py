"""The configuration space of the centre vertex O: closed states, tangents, projection, and the
spherical polygon of the crease directions (docs/model.md §3 and §4a).

A state is ``rho_O`` (the 2n fold angles at O, main and boundary interleaved, radians); it is a
rigid-origami state when the loop closes, ``F(rho_O) = I`` (paper eq. Loop), and keeps the fold
assignment, ``0 <= rho_M <= pi``, ``-pi <= rho_B <= 0``. Every function is vectorised over leading
axes (a batch of images), so one call serves a whole string of images.

- :func:`closure_batch` gives ``F``, the residual ``r`` read as in eq. rotation, the closure
  Jacobian ``C = dr/drho`` (3 x 2n) and the crease directions ``a_j``;
- :func:`tangent` projects a vector on the tangent space, ``(I - C+ C) v``, with creases held at a
  bound removed from it;
- :func:`project` returns a state to the closed states (minimum-norm Newton steps on the
  residual), holding a crease at its bound where the correction would carry it out of range;
- :func:`turning_sum`, :func:`is_simple` and :func:`cell_psi` read the spherical polygon that the
  crease directions trace on the unit sphere (the phase, self-penetration of the panels at O, and
  each cell's Euler angle).

At the flat state (and where every crease direction lies on one great circle) C has rank 2: the
pseudo-inverse there drops the vanishing singular value (relative cut-off :data:`RANK_RCOND`).
"""

from __future__ import annotations

import math

import numpy as np

CLOSURE_TOL = 1e-12
"""A projected state has max |F - I| below this."""

RANK_RCOND = 1e-10
"""Singular values of C below this fraction of the largest are treated as zero (the flat state)."""

_MAX_NEWTON = 30


def bounds_rad(n_cell: int) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper bounds in rho_O order: main creases valleys in [0, pi], boundary creases
    mountains in [-pi, 0] (the paper keeps the assignment; docs/model.md §3)."""
    lo = np.zeros(2 * n_cell)
    hi = np.zeros(2 * n_cell)
    lo[1::2] = -math.pi
    hi[0::2] = math.pi
    return lo, hi


def closure_batch(x, alpha: float):
    """``F``, ``r``, ``C`` and the crease directions of states ``x`` (shape ``(..., N)``).

    With prefix products ``P_j = chi_1 ... chi_j`` and ``chi_j = Rx(rho_j) Rz(alpha)``, crease j
    points along ``a_j = P_(j-1) e_1`` (in the frame of the first panel) and
    ``dF/drho_j = [a_j]x F``; column j of C is the skew part of that, read as r is read off F.

    Returns
    -------
    F : (..., 3, 3)
    r : (..., 3)
    C : (..., 3, N)
    axes : (..., N, 3)
    """
    x = np.asarray(x, dtype=float)
    N = x.shape[-1]
    c, s = np.cos(x), np.sin(x)
    ca, sa = math.cos(alpha), math.sin(alpha)
    chi = np.zeros(x.shape + (3, 3))
    chi[..., 0, 0] = ca
    chi[..., 0, 1] = -sa
    chi[..., 1, 0] = c * sa
    chi[..., 1, 1] = c * ca
    chi[..., 1, 2] = -s
    chi[..., 2, 0] = s * sa
    chi[..., 2, 1] = s * ca
    chi[..., 2, 2] = c
    axes = np.empty(x.shape + (3,))
    P = np.broadcast_to(np.eye(3), x.shape[:-1] + (3, 3))
    for j in range(N):
        axes[..., j, :] = P[..., :, 0]
        P = P @ chi[..., j, :, :]
    F = P
    ax, ay, az = axes[..., 0], axes[..., 1], axes[..., 2]
    K = np.zeros(x.shape + (3, 3))
    K[..., 0, 1], K[..., 0, 2] = -az, ay
    K[..., 1, 0], K[..., 1, 2] = az, -ax
    K[..., 2, 0], K[..., 2, 1] = -ay, ax
    M = K @ F[..., None, :, :]
    C = np.stack([(M[..., 1, 0] - M[..., 0, 1]) / 2, (M[..., 2, 1] - M[..., 1, 2]) / 2,
                  (M[..., 0, 2] - M[..., 2, 0]) / 2], axis=-2)
    r = np.stack([(F[..., 1, 0] - F[..., 0, 1]) / 2, (F[..., 2, 1] - F[..., 1, 2]) / 2,
                  (F[..., 0, 2] - F[..., 2, 0]) / 2], axis=-1)
    return F, r, C, axes


def closure_error(F) -> np.ndarray:
    """max |F - I| of each state."""
    return np.abs(np.asarray(F) - np.eye(3)).max(axis=(-2, -1))


def _pinv(A):
    return np.linalg.pinv(A, rcond=RANK_RCOND)


def tangent(v, C, free=None):
    """``(I - C_f+ C_f) v_f``: the part of ``v`` along the closed states, with the creases that are
    not ``free`` (held at a bound) kept still. Shapes ``v (..., N)``, ``C (..., 3, N)``."""
    v = np.asarray(v, dtype=float)
    if free is not None:
        v = np.where(free, v, 0.0)
        C = C * free[..., None, :]
    return v - (_pinv(C) @ (C @ v[..., None]))[..., 0]


def descent(g, x, C, lo, hi, *, edge: float = 1e-12):
    """The steepest descent along the closed states, ``-(I - C+ C) g``, that keeps the fold
    assignment: a crease at its bound is held there when the descent would carry it out of range
    (a few passes of an active set, each holding the creases the last one pushed outwards).

    Returns the direction and the mask of free creases.
    """
    at_lo = x <= lo + edge
    at_hi = x >= hi - edge
    free = ~((at_lo & (g > 0)) | (at_hi & (g < 0)))
    for _ in range(4):
        d = -tangent(g, C, free)
        out = free & ((at_lo & (d < 0)) | (at_hi & (d > 0)))
        if not out.any():
            break
        free = free & ~out
    return d, free


def project(p, alpha: float, lo, hi, *, held=None, tol: float = CLOSURE_TOL, max_newton: int = _MAX_NEWTON):
    """Return each state ``p`` to the closed states, keeping the fold assignment.

    Newton steps of least norm on the residual, ``y <- y - C_f+ r(y)`` (the paper's drift correction
    ``-C+ xi``, iterated): quadratic convergence, and the result lies within O(|r(p)|^2) of the
    nearest closed state. A crease that this carries out of its range is held at the bound (its
    column of C dropped) and the correction repeated from there. ``held`` (a mask broadcasting to
    ``p``) keeps those angles where ``p`` has them.

    Returns
    -------
    y : (..., N) closed states
    err : (...,) max |F - I| of each
    ok : (...,) True where the loop closed to ``tol`` inside the bounds
    """
    p = np.clip(np.asarray(p, dtype=float), lo, hi)
    shape = p.shape
    y = p.reshape(-1, shape[-1]).copy()
    free = np.ones(y.shape, dtype=bool)
    if held is not None:
        free &= ~np.broadcast_to(held, shape).reshape(y.shape)
    todo = np.ones(y.shape[0], dtype=bool)
    err = np.full(y.shape[0], np.inf)
    for _ in range(shape[-1]):
        for _ in range(max_newton):
            F, r, C, _ = closure_batch(y[todo], alpha)
            err[todo] = closure_error(F)
            left = err[todo] >= tol
            if not left.any():
                break
            rows = np.flatnonzero(todo)[left]
            Cf = C[left] * free[rows][:, None, :]
            y[rows] -= (_pinv(Cf) @ r[left][..., None])[..., 0]
            todo = np.zeros_like(todo)
            todo[rows] = True
        bad = (y < lo) | (y > hi)
        if not bad.any():
            break
        todo = bad.any(axis=-1)
        y = np.clip(y, lo, hi)
        free &= ~bad
    err = closure_error(closure_batch(y, alpha)[0])
    ok = (err < tol) & ~((y < lo) | (y > hi)).any(axis=-1)
    return y.reshape(shape), err.reshape(shape[:-1]), ok.reshape(shape[:-1])


def turning_sum(x) -> np.ndarray:
    """``sum_j rho_j``: the total turning of the spherical polygon of the crease directions. By
    Gauss-Bonnet it is ``2 pi - A`` (A the area the polygon encloses on its left), negative in the
    open phase, positive in the closed one, and 0 on an admissible path only at the flat state
    (docs/model.md §4a)."""
    return np.asarray(x, dtype=float).sum(axis=-1)


def is_simple(axes) -> np.ndarray:
    """True where the spherical polygon of the crease directions (``axes (..., N, 3)``, arcs of
    length alpha between consecutive directions) does not cross itself.

    Two crossing arcs are two sectors at O sharing a direction: panels passing through each other
    next to O, which no folded sheet can do. Adjacent arcs share a vertex and are not tested.
    """
    a = np.asarray(axes, dtype=float)
    N = a.shape[-2]
    b = np.roll(a, -1, axis=-2)
    nrm = np.cross(a, b)
    i, j = np.triu_indices(N, k=2)
    keep = ~((i == 0) & (j == N - 1))
    i, j = i[keep], j[keep]
    p1, p2, n_p = a[..., i, :], b[..., i, :], nrm[..., i, :]
    q1, q2, n_q = a[..., j, :], b[..., j, :], nrm[..., j, :]
    t = np.cross(n_p, n_q)
    crossing = np.zeros(t.shape[:-1], dtype=bool)
    for s in (t, -t):
        inside_p = (np.einsum("...k,...k", np.cross(p1, s), n_p) > 0) & (np.einsum("...k,...k", np.cross(s, p2), n_p) > 0)
        inside_q = (np.einsum("...k,...k", np.cross(q1, s), n_q) > 0) & (np.einsum("...k,...k", np.cross(s, q2), n_q) > 0)
        crossing |= inside_p & inside_q
    return ~crossing.any(axis=-1)


def cell_psi(axes) -> np.ndarray:
    """Euler angle of every cell (radians, ``(..., n)``): the elevation of its inner main crease OA
    above the plane normal to the leaf's axis.

    The paper's psi tilts a cell about its i1 axis, so that OA (the cell's e2 axis) rises by psi
    from the plane of the flat state; for a state that is not uniform the axis is the mean normal
    of the 2n inner panels, ``sum_j a_j x a_(j+1)`` (the panels at O are congruent), which is +z of the
    flat pattern at the flat state (the creases run counter-clockwise); OA rises towards it, psi > 0,
    in the closed phase. On the uniform path this is the uniform psi exactly (the mean
    normal is the symmetry axis); at the flat state every psi_k is 0.
    """
    a = np.asarray(axes, dtype=float)
    nu = np.cross(a, np.roll(a, -1, axis=-2)).sum(axis=-2)
    norm = np.linalg.norm(nu, axis=-1, keepdims=True)
    nu = np.divide(nu, norm, out=np.zeros_like(nu), where=norm > 0)
    return np.arcsin(np.clip(np.einsum("...k,...jk->...j", nu, a[..., 0::2, :]), -1.0, 1.0))
