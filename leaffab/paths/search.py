"""The minimum-energy path between the open and closed stable states (docs/model.md §4 and §4a).

Every admissible rigid path from the open phase to the closed phase passes through the flat state
(docs/model.md §4a: the crease directions at O trace a spherical polygon of perimeter 2 pi whose
total turning ``sum rho_j`` is negative in the open phase and positive in the closed one, and by the
isoperimetric inequality only a great circle, the flat state, has turning 0). So the search splits
the path there: a string from the open minimum to the flat state and one from the flat state to the
closed minimum, each relaxed (:func:`leaffab.paths.climbing_string.relax`) from several starts (the
uniform path, seeded smooth perturbations of it, the cells reaching the flat state one after
another), and the lowest peak of each half is kept. The barrier is

    min_path_barrier = max(peak of the best open half, peak of the best closed half) - E_open,

which lies between ``E_flat - E_open`` (every path passes the flat state) and the uniform barrier.
A peak is the highest point of the string cut :data:`~leaffab.paths.climbing_string.DENSE` times
finer between its images and projected; that densified path is also what is checked to be a valid
rigid-origami path (:func:`check_path`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from leaffab.kinematics import uniform
from leaffab.paths import manifold
from leaffab.paths.climbing_string import densify, relax, tangent_basis, tangent_hessian

IMAGES = 12
"""Intervals per half-string (13 images from a minimum to the flat state)."""

PERTURBATIONS = 3
"""Seeded random starts per half besides the uniform one and the sequential one."""

SEED = 20240518
"""Base seed of the random starts (start s of the open half uses ``SEED + s``, of the closed half
``SEED + 1000 + s``): the search is deterministic."""

AMPLITUDE_RAD = 0.15
"""RMS angle of the random perturbations of the uniform path (about 9 deg)."""

ACROSS_RTOL = 1e-2
"""Stopping rule: the force across the string below this fraction of the largest gradient on the
uniform path (its images then lie on the path to a fraction of a degree)."""

CLIMB_RTOL = 1e-4
"""Stopping rule at the climbing image: its force below this fraction of the same gradient, which
fixes the barrier to about 1e-8 of it."""

MAX_ITER = 300
"""Iterations per string before it stops unconverged."""

STABLE_RTOL = 1e-6
"""A minimum counts as stable over all rigid states when no eigenvalue of its tangent Hessian is
below ``-STABLE_RTOL`` times the largest (zero ones are the flat directions of a boundary-only
energy, which does not see the main angles)."""

SAME_RTOL = 1e-7
"""The min-path barrier counts as lower than the uniform one only below ``(1 - SAME_RTOL)`` times it:
both are the same flat-state energy computed two ways when the uniform peak is at the flat state."""


@dataclass(frozen=True)
class StartResult:
    """One start of one half: the peak energy it relaxed to (J), why it stopped, whether its
    densified path is a valid rigid path."""

    half: str
    name: str
    peak_energy_J: float
    converged: bool
    stop: str
    valid: bool
    iterations: int

    def as_json(self) -> dict:
        return {"half": self.half, "start": self.name,
                "peak_energy_J": self.peak_energy_J if math.isfinite(self.peak_energy_J) else None,
                "converged": self.converged, "stop": self.stop, "valid": self.valid,
                "iterations": self.iterations}


@dataclass(frozen=True, eq=False)
class MinPath:
    """The lowest path found (docs/model.md §4a). Energies in J, angles in radians unless ``_deg``.

    Attributes
    ----------
    barrier_J
        ``E_peak - E_open`` of the path: the lowest barrier found.
    peak_psi_deg
        The peak's Euler angle, the mean of its cells' Euler angles
        (:func:`~leaffab.paths.manifold.cell_psi`; 0 at the flat state).
    peak_rho_o_rad
        The peak state.
    open_energy_J, flat_energy_J
        E at the open minimum and at the flat state; their difference is the least barrier any
        admissible path can have.
    uniform_barrier_J
        The uniform path's dE_g, for comparison.
    path_rho_o_rad, path_energy_J, path_psi_deg
        The densified path from the open minimum through the flat state to the closed minimum.
    converged
        Both halves' best strings met the stopping rule; ``reason`` says what happened otherwise.
    valid
        Every point of the path closes the loop to 1e-9, keeps the fold assignment, has no panels
        passing through each other at O, stays in its phase and follows on from its neighbour.
    starts
        Every start of both halves.
    open_stable, closed_stable
        Whether the uniform minima are minima over all rigid states (:func:`stable`).
    """

    barrier_J: float
    peak_psi_deg: float
    peak_rho_o_rad: np.ndarray
    open_energy_J: float
    flat_energy_J: float
    uniform_barrier_J: float
    path_rho_o_rad: np.ndarray
    path_energy_J: np.ndarray
    path_psi_deg: np.ndarray
    converged: bool
    valid: bool
    reason: str
    starts: tuple[StartResult, ...]
    open_stable: bool | None
    closed_stable: bool | None

    @property
    def flat_bound_J(self) -> float:
        """``E_flat - E_open``: no admissible path between the phases has a lower barrier."""
        return self.flat_energy_J - self.open_energy_J

    @property
    def lower_than_uniform(self) -> bool:
        """True when the path's barrier is below the uniform one beyond rounding (:data:`SAME_RTOL`)."""
        return self.barrier_J < self.uniform_barrier_J * (1 - SAME_RTOL)

    def as_json(self) -> dict:
        """``min_path_barrier_J`` and ``min_path_psi_deg`` (the keys ``leaffab landscape --json``
        adds) and the search's details under ``min_path``."""
        return {
            "min_path_barrier_J": self.barrier_J,
            "min_path_psi_deg": self.peak_psi_deg,
            "min_path": {
                "uniform_barrier_J": self.uniform_barrier_J,
                "flat_bound_J": self.flat_bound_J,
                "lower_than_uniform": self.lower_than_uniform,
                "converged": self.converged,
                "valid": self.valid,
                "reason": self.reason,
                "open_min_stable": self.open_stable,
                "closed_min_stable": self.closed_stable,
                "peak_rho_main_deg": np.degrees(self.peak_rho_o_rad[0::2]).tolist(),
                "peak_rho_boundary_deg": np.degrees(self.peak_rho_o_rad[1::2]).tolist(),
                "starts": [s.as_json() for s in self.starts],
            },
        }


def uniform_states(n_cell: int, psi_rad) -> np.ndarray:
    """rho_O on the uniform path at Euler angle(s) ``psi_rad`` (docs/model.md §4), ``(..., 2n)``."""
    alpha = math.pi / n_cell
    psi = np.asarray(psi_rad, dtype=float)
    out = np.empty(psi.shape + (2 * n_cell,))
    out[..., 0::2] = uniform.rho_main(psi, alpha)[..., None]
    out[..., 1::2] = uniform.rho_boundary(psi)[..., None]
    lo, hi = manifold.bounds_rad(n_cell)
    return np.clip(out, lo, hi)  # the closed branch end rho_M = pi comes out an ulp above it


def starts(n_cell: int, psi_end_rad: float, *, images: int = IMAGES, perturbations: int = PERTURBATIONS,
           amplitude_rad: float = AMPLITUDE_RAD, seed: int = SEED, uniform_start: bool = True,
           sequential: bool = True) -> list[tuple[str, np.ndarray | None]]:
    """Initial strings of one half, from the uniform state at ``psi_end_rad`` to the flat state,
    each ``(images + 1, 2n)`` and closed (projected): the uniform path; ``perturbations`` seeded
    smooth random perturbations of it (``sin(pi t) xi_1 + sin(2 pi t) xi_2`` with normal ``xi``
    of RMS ``amplitude_rad`` and half that); and ``sequential``: the cells' main creases reach the
    flat state one after another (cell k moves in the window [k, k + 2] / (n + 1) of the half),
    the other creases following by continuation; None in its place where the continuation finds
    no closed state on the way. ``uniform_start`` and ``sequential`` leave those out when False."""
    n = n_cell
    alpha = math.pi / n
    lo, hi = manifold.bounds_rad(n)
    t = np.linspace(0.0, 1.0, images + 1)
    base = uniform_states(n, psi_end_rad * (1 - t))
    base[-1] = 0.0
    end = base[0]
    out = [("uniform", base)]
    for s in range(1, perturbations + 1):
        rng = np.random.default_rng(seed + s)
        xi1 = rng.normal(0.0, amplitude_rad, 2 * n)
        xi2 = rng.normal(0.0, amplitude_rad / 2, 2 * n)
        x = base + np.sin(np.pi * t)[:, None] * xi1 + np.sin(2 * np.pi * t)[:, None] * xi2
        x[[0, -1]] = base[[0, -1]]  # sin(pi) is not exactly 0: the ends stay the minimum and the flat state
        out.append((f"perturbed-{s}", x))
    held = np.zeros(2 * n, dtype=bool)
    held[0::2] = True
    seq = [end]
    for ti in t[1:-1] if sequential else ():
        u = np.clip((ti - np.arange(n) / (n + 1)) * (n + 1) / 2, 0.0, 1.0)
        x = seq[-1].copy()
        x[0::2] = end[0::2] * (1 - u)
        y, _, ok = manifold.project(x, alpha, lo, hi, held=held)
        if not ok:
            # no closed state has these main angles (a boundary crease would pass its bound):
            # let every crease move and take the nearest closed state instead
            y, _, ok = manifold.project(x, alpha, lo, hi)
        if not ok:
            break
        seq.append(y)
    else:
        if sequential:
            out.append(("sequential", np.array(seq + [base[-1]])))
    if sequential and len(out) == perturbations + 1:
        out.append(("sequential", None))
    closed = []
    for name, x in out[0 if uniform_start else 1:]:
        if x is not None:
            inner, _, _ = manifold.project(x[1:-1], alpha, lo, hi)
            x = np.concatenate([x[:1], inner, x[-1:]])
        closed.append((name, x))
    return closed


def check_path(energy, X: np.ndarray, phase: float) -> tuple[bool, np.ndarray]:
    """Whether string ``X`` (one half, from a minimum or the flat state to the other) is a valid
    rigid-origami path, and its densified copy (:func:`~leaffab.paths.climbing_string.densify`).

    Valid: every point closes the loop to 1e-9 and keeps the fold assignment, no inner point has
    panels passing through each other at O (:func:`~leaffab.paths.manifold.is_simple`), every point
    is on its side of the phase boundary (``phase * sum rho >= 0``, phase -1 open, +1 closed), and
    no step between neighbouring points is more than twice a chord's share (the projected chords
    join into one continuous path).
    """
    alpha = energy.alpha_rad
    lo, hi = manifold.bounds_rad(energy.n_cell)
    path, ok = densify(X, alpha)
    F, _, _, axes = manifold.closure_batch(path, alpha)
    closed = ok and bool((manifold.closure_error(F) < 1e-9).all())
    in_range = not bool(((path < lo) | (path > hi)).any())
    simple = bool(manifold.is_simple(axes[1:-1]).all())
    in_phase = bool((phase * manifold.turning_sum(path) >= -1e-12).all())
    parts = (len(path) - 1) // (len(X) - 1)
    step = np.linalg.norm(np.diff(path, axis=0), axis=1)
    chord = np.linalg.norm(np.diff(X, axis=0), axis=1)
    continuous = bool((step.reshape(len(X) - 1, parts) <= 2.0 * chord[:, None] / parts + 1e-12).all())
    return closed and in_range and simple and in_phase and continuous, path


def stable(energy, x) -> bool | None:
    """Whether the uniform minimum ``x`` is a minimum over all rigid states near it, not only along
    the uniform path: its tangent Hessian (:func:`~leaffab.paths.climbing_string.tangent_hessian`)
    has no negative eigenvalue (:data:`STABLE_RTOL`). None where the question is not asked: at a
    branch end, where a crease is at its bound (the closed states are not smooth there)."""
    lo, hi = manifold.bounds_rad(energy.n_cell)
    if ((x <= lo) | (x >= hi)).any():
        return None
    T = tangent_basis(x, energy.alpha_rad)
    if T.shape[1] != 2 * energy.n_cell - 3:
        return None
    lam = np.linalg.eigvalsh(tangent_hessian(energy, x, T, h=1e-4))
    return bool(lam[0] >= -STABLE_RTOL * max(abs(lam).max(), 1e-300))


def _relax_half(energy, named, half: str, phase: float, *, scale: float, max_iter: int):
    """Relax one half's starts; their results (built ones first) and the ranked candidates."""
    built = [(name, x) for name, x in named if x is not None]
    results, ranked = [], []
    if built:
        run = relax(energy, np.array([x for _, x in built]), ftol=ACROSS_RTOL * scale,
                    climb_ftol=CLIMB_RTOL * scale, max_iter=max_iter)
        for i, (name, _) in enumerate(built):
            valid, path = check_path(energy, run.images[i], phase)
            r = StartResult(half, name, float(energy.energy_J(path).max()), bool(run.converged[i]), run.stop[i],
                            valid, int(run.iterations[i]))
            results.append(r)
            # every valid path's peak is a barrier some rigid motion has: the lowest one counts,
            # converged or not (converged first among equals)
            ranked.append(((not r.valid, r.peak_energy_J, not r.converged), r, path))
    results += [StartResult(half, name, math.nan, False, "no start", False, 0) for name, x in named if x is None]
    return results, ranked


def search(energy, *, open_psi_rad: float, closed_psi_rad: float, uniform_barrier_J: float,
           images: int = IMAGES, perturbations: int = PERTURBATIONS, amplitude_rad: float = AMPLITUDE_RAD,
           max_iter: int = MAX_ITER, all_starts: bool = False, stability: bool = True) -> MinPath:
    """The lowest path from the uniform open minimum (Euler angle ``open_psi_rad`` < 0) through the
    flat state to the uniform closed minimum (``closed_psi_rad`` > 0), module docstring.

    Each half relaxes the uniform start first. When its peak is then the half's end (stop ``end``),
    no path between the same ends can have a lower one, and unless ``all_starts`` the other starts
    are not run; otherwise the seeded perturbations and the sequential start are relaxed too and the
    lowest valid peak is kept. ``stability`` asks whether the uniform minima are minima over all
    rigid states (:func:`stable`; None in the result when not asked).

    ``energy`` is a :class:`~leaffab.paths.energy.CreaseEnergy` (or anything with its interface);
    ``uniform_barrier_J`` is the uniform path's dE_g, reported beside the result.
    """
    n = energy.n_cell
    e_open = float(energy.energy_J(uniform_states(n, open_psi_rad)))
    e_flat = float(energy.energy_J(np.zeros(2 * n)))
    sample = uniform_states(n, np.linspace(open_psi_rad, closed_psi_rad, 41))
    scale = max(float(np.abs(energy.gradient_J(sample)).max()), 1e-300)
    options = dict(images=images, perturbations=perturbations, amplitude_rad=amplitude_rad)
    results: list[StartResult] = []
    best = {}
    settled = []
    for half, psi_end, phase, seed in (("open", open_psi_rad, -1.0, SEED), ("closed", closed_psi_rad, 1.0, SEED + 1000)):
        first = starts(n, psi_end, seed=seed, **{**options, "perturbations": 0}, sequential=False)
        res, ranked = _relax_half(energy, first, half, phase, scale=scale, max_iter=max_iter)
        if all_starts or not (res[0].valid and res[0].stop == "end"):
            more = starts(n, psi_end, seed=seed, **options, uniform_start=False)
            res2, ranked2 = _relax_half(energy, more, half, phase, scale=scale, max_iter=max_iter)
            res, ranked = res + res2, ranked + ranked2
        else:
            settled.append(half)
        results += res
        _, r, path = min(ranked, key=lambda item: item[0])
        best[half] = (r, path if half == "open" else path[::-1])
    (r_open, p_open), (r_closed, p_closed) = best["open"], best["closed"]
    path = np.concatenate([p_open, p_closed[1:]])
    E = energy.energy_J(path)
    k = int(np.argmax(E))
    _, _, _, axes = manifold.closure_batch(path, energy.alpha_rad)
    psi = np.degrees(manifold.cell_psi(axes).mean(axis=-1))
    bad = [r for r in (r_open, r_closed) if not (r.converged and r.valid)]
    reasons = []
    for r in bad:
        what = (f"had not converged after {max_iter} iterations (its peak may still come down)"
                if not r.converged else "")
        what += (" and " if what and not r.valid else "") + ("is not a valid rigid path" if not r.valid else "")
        reasons.append(f"the lowest {r.half} half (start {r.name}) {what}")
    return MinPath(
        barrier_J=float(E[k] - e_open),
        peak_psi_deg=float(psi[k]),
        peak_rho_o_rad=path[k].copy(),
        open_energy_J=e_open,
        flat_energy_J=e_flat,
        uniform_barrier_J=float(uniform_barrier_J),
        path_rho_o_rad=path,
        path_energy_J=E,
        path_psi_deg=psi,
        converged=not bad,
        valid=r_open.valid and r_closed.valid,
        reason="; ".join(reasons) if reasons else "converged" + (
            f"; the uniform path's peak on the {' and the '.join(settled)} half is its end, the least any "
            "path can have, so no other start was needed there" if settled else ""),
        starts=tuple(results),
        open_stable=stable(energy, uniform_states(n, open_psi_rad)) if stability else None,
        closed_stable=stable(energy, uniform_states(n, closed_psi_rad)) if stability else None,
    )


def min_energy_path(design, landscape, *, springs, **options) -> MinPath | None:
    """The lowest path of ``design`` between the stable states of its uniform ``landscape``, or
    None when the landscape is not bistable. ``springs`` are the crease springs the landscape was
    made with (the laminate as cut, :meth:`leaffab.asbuilt.AsBuilt.springs_of`, with the same
    rest-angle overrides; :func:`leaffab.asbuilt.landscape`), so both barriers are of one energy.
    ``options`` go to :func:`search`."""
    if not landscape.bistable:
        return None
    from leaffab.paths.energy import CreaseEnergy

    return search(CreaseEnergy(springs, design.pattern.n_cell), open_psi_rad=landscape.open_min.psi_rad,
                  closed_psi_rad=landscape.closed_min.psi_rad, uniform_barrier_J=landscape.delta_E_g_J, **options)
