"""Matplotlib pictures of folded states and paths. matplotlib (and pillow, for the GIF) are
imported inside the functions so that the CLI starts fast; figures are built on ``Figure`` objects
with the Agg canvas, never through pyplot's global state."""

from __future__ import annotations

import io
import math

import numpy as np

from leaffab.plots.output import figure_bytes

_LEAF_RGB = np.array([0.33, 0.62, 0.28])
_LIGHT = np.array([-0.4, -0.5, 0.77])


def _figure(w_in: float, h_in: float):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(w_in, h_in))
    FigureCanvasAgg(fig)
    return fig


def _panel_colours(pattern, coords) -> np.ndarray:
    """Lambert shading per panel, both sides lit alike, with a slight per-cell tint so the cells
    can be told apart."""
    light = _LIGHT / np.linalg.norm(_LIGHT)
    out = []
    for f, c in zip(pattern.faces, pattern.faces_cell):
        p = coords[list(f)]
        nrm = np.cross(p[2] - p[0], p[3] - p[1])
        nrm /= np.linalg.norm(nrm)
        shade = 0.35 + 0.65 * abs(float(nrm @ light))
        tint = 1.0 + 0.08 * math.cos(2 * math.pi * (c - 1) / pattern.n_cell)
        out.append(np.clip(_LEAF_RGB * shade * tint, 0, 1))
    return np.array(out)


def _limits(coord_sets) -> tuple[np.ndarray, float]:
    pts = np.concatenate([np.asarray(c) for c in coord_sets])
    centre = (pts.max(axis=0) + pts.min(axis=0)) / 2
    half = float((pts.max(axis=0) - pts.min(axis=0)).max()) / 2 * 1.05
    return centre, half


def _draw(ax, pattern, coords, centre, half, title: str) -> None:
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    polys = [coords[list(f)] for f in pattern.faces]
    ax.add_collection3d(
        Poly3DCollection(polys, facecolors=_panel_colours(pattern, coords), edgecolors="#1d3b16",
                         linewidths=0.6)
    )
    for i, lim in enumerate((ax.set_xlim, ax.set_ylim, ax.set_zlim)):
        lim(centre[i] - half, centre[i] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.view_init(elev=28, azim=-60)
    ax.set_axis_off()
    ax.set_title(title, fontsize=9)


def state_png(pattern, coords, *, title: str) -> bytes:
    """PNG of one folded state (coordinates in mm, e.g. from
    :func:`leaffab.kinematics.folded.display_frame`)."""
    fig = _figure(5, 5)
    ax = fig.add_subplot(projection="3d")
    centre, half = _limits([coords])
    _draw(ax, pattern, coords, centre, half, title)
    return figure_bytes(fig, "png", dpi=100)


def path_gif(pattern, coord_frames, titles, *, frame_ms: int = 60) -> bytes:
    """Animated GIF (looping) of folded states; one fixed view box for all frames."""
    from PIL import Image

    centre, half = _limits(coord_frames)
    images = []
    for coords, title in zip(coord_frames, titles):
        fig = _figure(4, 4)
        ax = fig.add_subplot(projection="3d")
        _draw(ax, pattern, coords, centre, half, title)
        fig.canvas.draw()
        rgba = np.asarray(fig.canvas.buffer_rgba())
        images.append(Image.fromarray(rgba[..., :3].copy()).quantize(colors=128, dither=Image.Dither.NONE))
    buf = io.BytesIO()
    images[0].save(buf, format="GIF", save_all=True, append_images=images[1:], duration=frame_ms, loop=0)
    return buf.getvalue()


def paths_figure(paths, *, plane: tuple[tuple[int, int], tuple[int, int]], fmt: str) -> bytes:
    """Fig 5b and 5c of the paper for several paths: energy against the control, and the paths in
    configuration space (x = rho_Ma - rho_Mb, y = rho_Mc - rho_Md, z = control) with their
    projection on the floor.

    Parameters
    ----------
    paths
        Sequence of ``(label, RigidPath, energy_J array)``.
    plane
        ``((a, b), (c, d))`` cell numbers of the two differences.
    fmt
        matplotlib output format: "png", "svg" or "pdf".
    """
    fig = _figure(11, 4.6)
    ax_e = fig.add_subplot(1, 2, 1)
    ax_c = fig.add_subplot(1, 2, 2, projection="3d")
    (a, b), (c, d) = plane
    curves = []
    for label, path, energy in paths:
        ctrl = np.degrees(path.control_rad)
        rm = np.degrees(path.rho_main_rad)
        x, y = rm[:, a - 1] - rm[:, b - 1], rm[:, c - 1] - rm[:, d - 1]
        line, = ax_e.plot(ctrl, np.asarray(energy) * 1000, label=label)
        curves.append((x, y, ctrl, line.get_color()))
    xs = np.concatenate([cv[0] for cv in curves] + [[0.0]])
    ys = np.concatenate([cv[1] for cv in curves] + [[0.0]])
    # Symmetric paths keep a difference at zero; give each axis a readable span anyway.
    for arr, lim in ((xs, ax_c.set_xlim), (ys, ax_c.set_ylim)):
        mid, half = (arr.max() + arr.min()) / 2, max((arr.max() - arr.min()) / 2 * 1.1, 10.0)
        lim(mid - half, mid + half)
    z_top = max(float(cv[2].max()) for cv in curves)
    ax_c.set_zlim(0.0, z_top)
    for x, y, ctrl, colour in curves:
        ax_c.plot(x, y, ctrl, color=colour)
        ax_c.plot(x, y, np.zeros_like(ctrl), color=colour, alpha=0.4, lw=0.8)
    ax_e.set_xlabel("controlled angle Δρ_C (deg)")
    ax_e.set_ylabel("energy E (mJ)")
    ax_e.set_title("Energy along the folding paths")
    ax_e.legend(fontsize=8)
    ax_e.grid(alpha=0.3)
    ax_c.set_xlabel(f"ρ_M{a} − ρ_M{b} (deg)")
    ax_c.set_ylabel(f"ρ_M{c} − ρ_M{d} (deg)")
    ax_c.set_zlabel("Δρ_C (deg)", labelpad=6)
    ax_c.view_init(elev=22, azim=-55)
    ax_c.set_title("Configuration space")
    fig.tight_layout()
    return figure_bytes(fig, fmt, dpi=110)
