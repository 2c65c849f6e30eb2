"""The climbing-image string method on the closed states at O (docs/model.md §4a).

After E, Ren and Vanden-Eijnden's simplified string method (J. Chem. Phys. 126, 164103, 2007) with
the climbing image of Ren and Vanden-Eijnden (J. Chem. Phys. 138, 134105, 2013) and of Henkelman,
Uberuaga and Jonsson (J. Chem. Phys. 113, 9901, 2000). A string is a chain of images
``X_0 .. X_M`` (states ``rho_O``) with fixed ends. One iteration moves the inner images of every
string of a batch at once:

1. the tangent ``tau_i`` is the chord ``X_(i+1) - X_(i-1)`` projected on the image's tangent space of
   the closed states and normalised (on an evenly spaced string it is off the path's tangent by
   only O(spacing^2));
2. with the descent along the closed states ``d_i = -(I - C+ C) grad E``
   (:func:`~leaffab.paths.manifold.descent`, which keeps the fold assignment) an image steps across
   the string, ``X_i <- X_i + dt_i (d_i - (d_i . tau_i) tau_i)``; the highest inner image, once it
   is higher than both ends, climbs instead, ``X_i <- X_i + dt (d_i - 2 (d_i . tau_i) tau_i)``: it
   rises along the string to the saddle while it descends across it. Where the tangent Hessian of
   E at the climbing image (:func:`tangent_hessian`) has exactly one negative eigenvalue, with its
   eigenvector along the string, the climbing image takes the Newton step to the saddle instead;
3. every moved image returns to the closed states (:func:`~leaffab.paths.manifold.project`);
4. a string whose longest chord has grown past ``SPREAD_RATIO`` times its shortest is put back at
   equal arc length along its polyline (each side of a climbing image on its own) and projected.

Only the step across the string moves an image: its motion along the string is the
redistribution's, which is not done every iteration, since the chords cut the string's curves and
re-interpolating on them each time would hold the string off the path by a force of the order of
curvature x spacing^2 / dt.

Steps. ``dt = STEP / L`` with L a bound of the energy's curvature along one angle
(:meth:`~leaffab.paths.energy.CreaseEnergy.curvature_bound`). Each image that steps across the
string has its own ``dt_i``: halved (and the step undone) when the image went up instead of down,
grown by 1.5 up to ``MAX_SCALE dt`` otherwise, so that long, shallow valleys relax without the
stiff directions running away. The climbing image keeps ``dt``, its Newton step at most
``max_step_rad``. No image moves more than ``max_step_rad``, nor more than ``REACH`` times its
distance to the string's ends: an end may be the flat state, where the closed states form a cone
and the tangent space turns by about step / distance.

Stopping rule. A string stops, and counts as converged, when

- ``saddle``: it has a climbing image whose whole force ``|d|`` is below ``climb_ftol`` and the force
  across the string ``|d_i - (d_i . tau_i) tau_i|`` is below ``ftol`` at every other image: its peak
  is a saddle of E on the closed states (the energy error is about ``climb_ftol^2 / curvature``);
- ``end``: its highest point, on a copy cut :data:`DENSE` times finer between the images and
  projected, is one of its ends: no path between these ends can have a lower peak, since every one
  passes both;
- ``relaxed``: without a climbing image, the force across it is below ``ftol`` at every image (its
  peak is then the densified copy's highest point);

and it stops unconverged (``limit``) after ``max_iter`` iterations.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from leaffab.paths import manifold

STEP = 0.5
"""The descent step in units of 1 / L (L the curvature bound of the energy)."""

SPREAD_RATIO = 1.5
"""A string is put back at equal arc length when its longest chord exceeds its shortest by this factor."""

REACH = 0.25
"""No image moves further in one iteration than this fraction of its distance to the string's ends."""

DENSE = 4
"""Parts each chord between images is cut into when a string's highest point is looked for."""

MAX_SCALE = 256.0
"""An image's step grows up to this many times dt while it keeps going down (ill-conditioned valleys)."""


@dataclass(frozen=True, eq=False)
class StringRun:
    """Relaxed strings of one batch (arrays over strings first).

    Attributes
    ----------
    images
        ``(S, M + 1, 2n)`` states.
    energy_J
        ``(S, M + 1)``.
    climbing
        Index of each string's climbing image, -1 where it has none.
    converged
        Whether each string met the stopping rule.
    stop
        Why each string stopped: ``saddle``, ``end``, ``relaxed`` or ``limit`` (module docstring).
    iterations
        Iterations each string ran.
    force
        Each string's last force as in the stopping rule, in units of its tolerance (< 1: met).
    """

    images: np.ndarray
    energy_J: np.ndarray
    climbing: np.ndarray
    converged: np.ndarray
    stop: tuple[str, ...]
    iterations: np.ndarray
    force: np.ndarray


def _unit(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v), where=n > 0)


def central_tangent(X):
    """The chord ``X_(i+1) - X_(i-1)`` at every inner image of strings ``X (S, P, N)`` (zeros at the
    ends), unnormalised."""
    out = np.zeros_like(X)
    out[:, 1:-1] = X[:, 2:] - X[:, :-2]
    return out


def densify(X, alpha: float, *, parts: int = DENSE):
    """The path of one string ``X (P, N)`` cut ``parts`` times finer: each chord's inner points
    projected on the closed states, the images kept. Returns the points ``((P - 1) parts + 1, N)``
    and whether every projection closed the loop."""
    lo, hi = manifold.bounds_rad(X.shape[-1] // 2)
    w = np.linspace(0.0, 1.0, parts + 1)[1:-1]
    mids = X[:-1, None, :] * (1 - w[None, :, None]) + X[1:, None, :] * w[None, :, None]
    pts, _, ok = manifold.project(mids.reshape(-1, X.shape[-1]), alpha, lo, hi)
    pts = pts.reshape(mids.shape)
    path = np.concatenate([np.concatenate([X[:-1, None, :], pts], axis=1).reshape(-1, X.shape[-1]), X[-1:]])
    return path, bool(ok.all())


def _even_points(X):
    """Points at equal arc length along the polyline X (its ends excluded), unprojected."""
    m = len(X)
    seg = np.linalg.norm(np.diff(X, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    target = np.linspace(0.0, s[-1], m)[1:-1]
    k = np.clip(np.searchsorted(s, target, side="right") - 1, 0, m - 2)
    w = np.divide(target - s[k], seg[k], out=np.zeros_like(target), where=seg[k] > 0)[:, None]
    return X[k] * (1 - w) + X[k + 1] * w


def even_inner(X, keep: int | None = None):
    """The inner images of string X at equal arc length along its polyline (unprojected); with
    ``keep`` (an inner index) the parts on either side of image ``keep`` separately, that image
    unmoved."""
    if keep is None or keep <= 0 or keep >= len(X) - 1:
        return _even_points(X)
    return np.concatenate([_even_points(X[: keep + 1]), X[keep : keep + 1], _even_points(X[keep:])])


def tangent_basis(x, alpha: float) -> np.ndarray:
    """An orthonormal basis ``(N, N - 3)`` of the tangent space of the closed states at ``x`` (the
    null space of C), or ``(N, N - 2)`` where C has rank 2 (the flat state)."""
    _, _, C, _ = manifold.closure_batch(x, alpha)
    _, sv, Vt = np.linalg.svd(C)
    rank = int((sv > manifold.RANK_RCOND * sv[0]).sum())
    return Vt[rank:].T


def tangent_hessian(energy, x, T, *, h: float = 1e-5) -> np.ndarray:
    """The Hessian of E on the closed states at ``x`` in the basis ``T``, by central differences of
    the projected gradient along the basis (each displaced state projected back): exact at a
    critical point up to O(h^2), symmetrised."""
    alpha = energy.alpha_rad
    lo, hi = manifold.bounds_rad(energy.n_cell)
    m = T.shape[1]
    pts = np.concatenate([x + h * T.T, x - h * T.T])
    pts, _, _ = manifold.project(pts, alpha, lo, hi)
    _, _, C, _ = manifold.closure_batch(pts, alpha)
    pg = manifold.tangent(energy.gradient_J(pts), C)
    H = ((pg[:m] - pg[m:]) @ T).T / (2 * h)
    return (H + H.T) / 2


def _newton_saddle(energy, x, tau, *, radius: float):
    """A Newton step towards the saddle near climbing image ``x``, or None where the tangent Hessian
    there does not have exactly one negative eigenvalue with its eigenvector along the string
    (``|v . tau| > 1/2``): then the climbing step is used instead. The step is at most ``radius``."""
    alpha = energy.alpha_rad
    T = tangent_basis(x, alpha)
    if T.shape[1] != 2 * energy.n_cell - 3:
        return None
    H = tangent_hessian(energy, x, T)
    lam, V = np.linalg.eigh(H)
    if not (lam[0] < 0 < lam[1]) or abs(V[:, 0] @ (T.T @ tau)) < 0.5:
        return None
    _, _, C, _ = manifold.closure_batch(x, alpha)
    g = T.T @ manifold.tangent(energy.gradient_J(x), C)
    step = -T @ (V @ ((V.T @ g) / lam))
    norm = float(np.linalg.norm(step))
    return step if norm <= radius else step * (radius / norm)


def relax(energy, X0, *, ftol: float, climb_ftol: float, max_iter: int, max_step_rad: float = 0.05) -> StringRun:
    """Relax a batch of strings ``X0 (S, M + 1, 2n)`` with fixed ends (module docstring).

    ``energy`` is a :class:`~leaffab.paths.energy.CreaseEnergy` (or anything with its ``energy_J``,
    ``gradient_J``, ``curvature_bound``, ``n_cell`` and ``alpha_rad``). Deterministic: the same batch
    gives the same result.
    """
    alpha = energy.alpha_rad
    lo, hi = manifold.bounds_rad(energy.n_cell)
    X = np.array(X0, dtype=float)
    S, P, _ = X.shape
    dt = STEP / max(energy.curvature_bound(), 1e-300)
    scale = np.ones((S, P))
    active = np.ones(S, dtype=bool)
    converged = np.zeros(S, dtype=bool)
    stop = ["limit"] * S
    iterations = np.zeros(S, dtype=int)
    force = np.full(S, np.inf)
    climbing = np.full(S, -1)
    E_all = energy.energy_J(X)
    for it in range(max_iter + 1):
        idx = np.flatnonzero(active)
        if idx.size == 0:
            break
        Y = X[idx]
        E = E_all[idx]
        _, _, C, _ = manifold.closure_batch(Y, alpha)
        d, free = manifold.descent(energy.gradient_J(Y), Y, C, lo, hi)
        tau = _unit(manifold.tangent(central_tangent(Y), C, free))
        along = np.einsum("spk,spk->sp", d, tau)
        across = d - along[..., None] * tau
        rows = np.arange(idx.size)
        top = 1 + np.argmax(E[:, 1:-1], axis=1)
        climbs = (E[rows, top] > E[:, 0]) & (E[rows, top] > E[:, -1])
        f = np.linalg.norm(across[:, 1:-1], axis=-1) / ftol
        c = np.flatnonzero(climbs)
        f[c, top[c] - 1] = np.linalg.norm(d[c, top[c]], axis=-1) / climb_ftol
        fmax = f.max(axis=1)
        force[idx] = fmax
        climbing[idx] = np.where(climbs, top, -1)
        why = np.where(fmax < 1.0, np.where(climbs, "saddle", "relaxed"), "")
        for r in np.flatnonzero(~climbs):
            path, ok = densify(Y[r], alpha)
            if ok and energy.energy_J(path).max() <= max(E[r, 0], E[r, -1]):
                why[r] = "end"
        done = why != ""
        for r in np.flatnonzero(done):
            converged[idx[r]] = True
            active[idx[r]] = False
            stop[idx[r]] = str(why[r])
        if it == max_iter or done.all():
            break
        go = np.flatnonzero(~done)
        F = across[go].copy()
        cg = np.flatnonzero(climbs[go])
        tg = top[go][cg]
        F[cg, tg] = d[go][cg, tg] - 2 * along[go][cg, tg, None] * tau[go][cg, tg]
        # the climbing image's ascent along the string has no energy to test a step by: it keeps
        # the step that is stable for any curvature up to L
        sc_go = scale[idx[go]]
        sc_go[cg, tg] = np.minimum(sc_go[cg, tg], 1.0)
        step = (dt * sc_go)[..., None] * F
        Z = Y[go].copy()
        reach = np.minimum(np.linalg.norm(Z - Z[:, :1], axis=-1), np.linalg.norm(Z - Z[:, -1:], axis=-1))
        cap = np.minimum(max_step_rad, REACH * reach)[..., None]
        norm = np.linalg.norm(step, axis=-1, keepdims=True)
        step = np.where(norm > cap, step * (cap / np.maximum(norm, 1e-300)), step)
        # near a saddle the climbing image takes Newton steps on the tangent Hessian instead: the
        # climbing flow converges only as fast as the energy is well conditioned
        for j, i in zip(cg, tg):
            if free[go[j], i].all():
                newton = _newton_saddle(energy, Z[j, i], tau[go[j], i], radius=max_step_rad)
                if newton is not None:
                    step[j, i] = newton
        moved, _, _ = manifold.project(Z[:, 1:-1] + step[:, 1:-1], alpha, lo, hi)
        # an image stepping across the string must go down; one that went up stepped too far
        worse = energy.energy_J(moved) > E[go, 1:-1] + 1e-15 * np.abs(E[go, 1:-1])
        worse[cg, tg - 1] = False
        sc = scale[idx[go], 1:-1]
        scale[idx[go], 1:-1] = np.where(worse, sc * 0.5, np.minimum(sc * 1.5, MAX_SCALE))
        Z[:, 1:-1] = np.where(worse[..., None], Z[:, 1:-1], moved)
        seg = np.linalg.norm(np.diff(Z, axis=1), axis=-1)
        uneven = np.flatnonzero(seg.max(axis=1) > SPREAD_RATIO * seg.min(axis=1))
        if uneven.size:
            spread = np.array([even_inner(Z[j], int(top[go[j]]) if climbs[go[j]] else None) for j in uneven])
            Z[uneven, 1:-1], _, _ = manifold.project(spread, alpha, lo, hi)
        X[idx[go]] = Z
        E_all[idx[go]] = energy.energy_J(Z)
        iterations[idx[go]] += 1
    return StringRun(images=X, energy_J=energy.energy_J(X), climbing=climbing, converged=converged,
                     stop=tuple(stop), iterations=iterations, force=force)
