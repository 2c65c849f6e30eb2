"""Where is the uniform path's peak? ``python docs/uniform_peak_scan.py`` prints the evidence behind
docs/model.md §4a: in every crease design tried, the highest energy between the lowest open and the
lowest closed minimum of the uniform path is the flat state's, so (every rigid path passing the flat
state) the uniform barrier is the lowest over all rigid motions.

Two families, each scanned on the uniform path sampled at 801 Euler angles (flat state included):

1. one kappa on every crease (the paper's theory figures), rest angles (rho_M, rho_B) over
   [0, 180] x [-180, 0] deg in 1 deg steps, n = 3..8;
2. random per-type stiffnesses (kappa_main, kappa_sub, kappa_boundary log-uniform in [1e-4, 1e4]
   N mm/rad, each zero with probability 0.3), rest angles of the main, sub (or the Miura rest) and
   boundary creases uniform over their ranges, n = 3..8; fixed seed.

A design counts as bistable when both phases hold a sampled minimum (a branch end included), and has
an off-flat peak when some sample between the two lowest minima is above the flat state's energy by
more than 1e-12 of the barrier. Plain numpy, a few seconds.
"""

from __future__ import annotations

import math

import numpy as np

from leaffab.kinematics.uniform import role_angles, sample_uniform_path

POINTS = 801


def off_flat(E, i_flat, *, barrier=False):
    """Per row of E (designs x samples): (bistable, off-flat peak), and the sampled barrier
    ``E_peak - E_open`` with ``barrier``."""
    P = E.shape[-1]
    left = np.ones(E.shape, bool)
    right = np.ones(E.shape, bool)
    left[:, 1:] = E[:, 1:] < E[:, :-1]
    right[:, :-1] = E[:, :-1] <= E[:, 1:]
    mins = left & right
    e_open = np.where(mins[:, :i_flat], E[:, :i_flat], np.inf)
    e_closed = np.where(mins[:, i_flat + 1:], E[:, i_flat + 1:], np.inf)
    ko = np.argmin(e_open, axis=1)
    kc = i_flat + 1 + np.argmin(e_closed, axis=1)
    rows = np.arange(E.shape[0])
    bistable = np.isfinite(e_open[rows, ko]) & np.isfinite(e_closed[rows, kc - i_flat - 1])
    idx = np.arange(P)
    between = (idx > ko[:, None]) & (idx < kc[:, None])
    top = np.where(between, E, -np.inf).max(axis=1)
    dE = top - E[rows, ko]
    off = bistable & (top - E[:, i_flat] > 1e-12 * np.maximum(dE, 1e-300))
    return (bistable, off, dE) if barrier else (bistable, off)


def family_identical_kappa(n=5, step_deg=1.0):
    path = sample_uniform_path(math.pi / n, points=POINTS)
    ang = path.role_angles()
    rm = np.radians(np.arange(0.0, 180.0 + 1e-9, step_deg))
    rb = -rm[::-1]
    alpha = math.pi / n
    rs = 2 * np.arctan2(np.sin(rm / 2), np.cos(rm / 2) * math.cos(alpha))  # the Miura rest of the sub crease
    bi = off = 0
    for i in range(rm.size):
        E = ((ang["main_inner"] - rm[i]) ** 2 + (ang["main_outer"] + rm[i]) ** 2 + (ang["sub"] - rs[i]) ** 2)[None, :] \
            + (ang["boundary"][None, :] - rb[:, None]) ** 2
        b, o = off_flat(E / 2, path.i_flat)
        bi += int(b.sum())
        off += int(o.sum())
    return rm.size * rb.size, bi, off


def family_random(count=20_000, seed=20240518):
    rng = np.random.default_rng(seed)
    total = bi = off = 0
    for n in range(3, 9):
        path = sample_uniform_path(math.pi / n, points=POINTS)
        ang = path.role_angles()
        m = count // 6
        k = 10 ** rng.uniform(-4, 4, (m, 3))
        k[rng.random((m, 3)) < 0.3] = 0.0
        keep = k.any(axis=1)
        k = k[keep]
        rm = np.radians(rng.uniform(0, 180, k.shape[0]))
        rb = np.radians(rng.uniform(-180, 0, k.shape[0]))
        miura = 2 * np.arctan2(np.sin(rm / 2), np.cos(rm / 2) * math.cos(math.pi / n))
        rs = np.where(rng.random(k.shape[0]) < 0.5, miura, np.radians(rng.uniform(0, 180, k.shape[0])))
        E = (k[:, :1] * ((ang["main_inner"] - rm[:, None]) ** 2 + (ang["main_outer"] + rm[:, None]) ** 2)
             + k[:, 1:2] * (ang["sub"] - rs[:, None]) ** 2 + k[:, 2:] * (ang["boundary"] - rb[:, None]) ** 2) / 2
        b, o = off_flat(E, path.i_flat)
        total += k.shape[0]
        bi += int(b.sum())
        off += int(o.sum())
    return total, bi, off


def main() -> None:
    for n in range(3, 9):
        total, bi, off = family_identical_kappa(n)
        print(f"identical kappa, n = {n}, rest angles in 1 deg steps: {total} designs, {bi} bistable, "
              f"{off} with the uniform peak off the flat state")
    total, bi, off = family_random()
    print(f"random per-type stiffness and rest angles, n = 3..8: {total} designs, {bi} bistable, "
          f"{off} with the uniform peak off the flat state")


if __name__ == "__main__":
    main()
