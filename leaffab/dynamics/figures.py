"""Figures of one drop: time series (PNG/SVG/PDF) and a GIF of the leaf and the ball."""

from __future__ import annotations

import math

import numpy as np

from leaffab.plots.output import figure_bytes, new_figure


def drop_figure(result, *, fmt: str) -> bytes:
    s = result.series
    fig = new_figure(figsize=(7.0, 6.0))
    ax1, ax2, ax3 = fig.subplots(3, 1, sharex=True)
    t = np.asarray(s["t_s"])
    ax1.plot(t, np.asarray(s["ball_z_m"]) * 1000, color="tab:blue")
    ax1.set_ylabel("ball bottom z (mm)")
    ax1.set_title(f"drop from {result.height_m * 1000:.0f} mm: {result.outcome}")
    ax2.plot(t, s["psi_deg"], color="tab:green")
    ax2.axhline(0, color="0.5", lw=0.6)
    ax2.set_ylabel("psi (deg)")
    for key, label in (("E_mech_J", "mechanical"), ("E_lost_J", "lost"), ("E_ball_J", "ball"),
                       ("E_leaf_kinetic_J", "leaf kinetic"), ("E_crease_J", "crease")):
        ax3.plot(t, np.asarray(s[key]) * 1000, label=label)
    ax3.set_ylabel("energy (mJ)")
    ax3.set_xlabel("t (s)")
    ax3.legend(fontsize=7, ncol=3)
    return figure_bytes(fig, fmt)


def drop_gif(model, pattern, result, *, frames: int = 40) -> bytes:
    """The 3-D leaf (uniform mode) and the ball, ``frames`` frames from first contact to the end."""
    from leaffab.dynamics.leaf import world_pose
    from leaffab.exports.render import path_gif

    s = result.series
    t = np.asarray(s["t_s"])
    z = np.asarray(s["ball_z_m"])
    psi = np.radians(np.asarray(s["psi_deg"]))
    t0 = t[np.argmax(psi != psi[0])] - 0.01 if np.any(psi != psi[0]) else t[0]
    times = np.linspace(max(t0, t[0]), t[-1], frames)
    coords, titles = [], []
    r = model.tables.ball_radius_m * 1000
    for tt in times:
        i = int(np.searchsorted(t, tt).clip(0, len(t) - 1))
        _, verts = world_pose(pattern, float(psi[i]))
        ball = _ball_ring(r, z[i] * 1000 + r, model.tables.offset_m * 1000)
        coords.append(np.vstack([verts * 1000, ball]))
        titles.append(f"t = {tt * 1000:.0f} ms  psi = {math.degrees(psi[i]):.1f} deg")
    return path_gif(_WithBall(pattern, len(coords[0]) - len(pattern.vertices_mm)), coords, titles)


def _ball_ring(r, zc, x0, k=16):
    """Vertices of a coarse sphere (three great circles) as extra points; drawn as thin panels."""
    a = np.linspace(0, 2 * np.pi, k, endpoint=False)
    rings = [np.column_stack([x0 + r * np.cos(a), r * np.sin(a), np.full(k, zc)]),
             np.column_stack([x0 + r * np.cos(a), np.zeros(k), zc + r * np.sin(a)]),
             np.column_stack([np.full(k, x0), r * np.cos(a), zc + r * np.sin(a)])]
    return np.vstack(rings)


class _WithBall:
    """The pattern with the ball's rings appended as extra faces, for the renderer."""

    def __init__(self, pattern, extra: int):
        self._p = pattern
        base = len(pattern.vertices_mm)
        k = extra // 3
        self.faces = tuple(pattern.faces) + tuple(tuple(range(base + j * k, base + (j + 1) * k)) for j in range(3))
        self.faces_cell = tuple(pattern.faces_cell) + (0, 0, 0)

    def __getattr__(self, name):
        return getattr(self._p, name)
