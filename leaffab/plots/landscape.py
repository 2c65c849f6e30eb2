"""Figures of the uniform path and its energy landscape (paper Figs 1c, 1d, 2a-c, 4a).

matplotlib is imported inside each function so that the commands that do not plot start fast.
The format follows the file name (``.svg`` or ``.png``); files are written atomically and are
byte-identical for identical inputs (no date in the metadata, fixed SVG id salt).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from leaffab.errors import LeaffabError

FORMATS = (".svg", ".png")


def check_plot_path(path, option: str = "--plot") -> Path:
    """The plot file, or an error naming ``option`` if its suffix is not a supported format."""
    p = Path(path)
    if p.suffix.lower() not in FORMATS:
        raise LeaffabError(f"{option} {path}: expected a file ending in .svg or .png")
    return p


def _figure(**kw):
    from matplotlib.figure import Figure

    return Figure(figsize=kw.pop("figsize", (6.4, 4.8)), layout="constrained", **kw)


def render(fig, path, option: str = "--plot") -> bytes:
    """``fig`` as the bytes of ``path``'s format (SVG or PNG by suffix)."""
    from leaffab.plots.output import figure_bytes

    return figure_bytes(fig, check_plot_path(path, option).suffix.lower()[1:])


def path_figure(path, *, title: str = "Uniform folding path"):
    """The folding path in (rho_M, rho_B, psi) space with its projection on the rho_M-rho_B plane
    (paper Fig 1c); open branch blue, closed branch red."""
    fig = _figure()
    ax = fig.add_subplot(projection="3d")
    rm, rb, psi = (np.degrees(a) for a in (path.rho_main_rad, path.rho_boundary_rad, path.psi_rad))
    i0 = path.i_flat
    floor = float(psi.min())
    for sl, colour, label in ((slice(0, i0 + 1), "tab:blue", r"open ($\psi < 0$)"),
                              (slice(i0, None), "tab:red", r"closed ($\psi > 0$)")):
        ax.plot(rm[sl], rb[sl], psi[sl], color=colour, label=label)
        ax.plot(rm[sl], rb[sl], np.full_like(psi[sl], floor), color="0.6", lw=1)
    ax.scatter([0], [0], [0], color="k", s=12, label="flat")
    ax.set_xlabel(r"$\rho_M$ (deg)")
    ax.set_ylabel(r"$\rho_B$ (deg)")
    ax.set_zlabel(r"$\psi$ (deg)")
    ax.set_title(title)
    ax.legend(loc="upper left", fontsize="small")
    return fig


GAP_LABEL_GID = "gap-label"
"""``gid`` of the dE_g / dE_r labels of :func:`landscape_figure` (the tests find them by it)."""


def landscape_figure(ls, *, title: str = "Energy along the uniform path"):
    """E(psi) with both minima, the peak and the gaps dE_g, dE_r marked (paper Figs 1d, 2b, 4a).

    Each gap's label is placed where it lies inside the axes and crosses neither the curve, the
    other label nor the legend (:func:`_place_gap_labels`); a label that fits nowhere beside its
    arrow goes into a box in the axes' emptiest corner, so no value is ever clipped or hidden."""
    fig = _figure()
    ax = fig.add_subplot()
    psi = np.degrees(ls.path.psi_rad)
    E = ls.energy_J * 1000.0
    ax.plot(psi, E, color="k", lw=1.5, gid="energy")
    for m in ls.minima:
        label = f"stable ({m.phase}{', branch end' if m.at_branch_end else ''})"
        ax.plot([m.psi_deg], [m.energy_J * 1000], "v", color="tab:blue", ms=8, label=label)
    label_tex = {"dE_g": r"$\Delta E_g$", "dE_r": r"$\Delta E_r$"}
    gaps = []
    if ls.peak is not None:
        pk, o, c = ls.peak, ls.open_min, ls.closed_min
        ax.plot([pk.psi_deg], [pk.energy_J * 1000], "^", color="tab:red", ms=8, label="peak")
        for m, name, value in ((o, "dE_g", ls.delta_E_g_J), (c, "dE_r", ls.delta_E_r_J)):
            x = m.psi_deg
            ax.hlines([m.energy_J * 1000, pk.energy_J * 1000], min(x, pk.psi_deg), max(x, pk.psi_deg),
                      colors="0.6", linestyles=":", lw=1)
            ax.annotate("", xy=(x, pk.energy_J * 1000), xytext=(x, m.energy_J * 1000),
                        arrowprops={"arrowstyle": "<->", "color": "tab:green"})
            gaps.append((x, m.energy_J * 1000, pk.energy_J * 1000, f"{label_tex[name]} = {value * 1000:.3f} mJ",
                         1 if x > pk.psi_deg else -1))
    ax.axvline(0.0, color="0.8", lw=0.8)
    ax.set_xlabel(r"Euler angle $\psi$ (deg)")
    ax.set_ylabel("energy $E$ (mJ)")
    ax.set_title(title)
    legend = ax.legend(fontsize="small")
    if gaps:
        _place_gap_labels(fig, ax, psi, E, gaps, legend)
    return fig


def _place_gap_labels(fig, ax, psi, E, gaps, legend) -> None:
    """Put each gap label (x of its arrow, the arrow's ends, text, side away from the peak) at the
    first of a few spots beside its arrow whose box lies inside the axes and touches neither the
    curve, the legend nor a label placed before it; else into a box in a free corner."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from shapely.geometry import LineString, box

    FigureCanvasAgg(fig)
    fig.draw_without_rendering()  # the constrained layout fixes the axes before anything is measured
    renderer = fig.canvas.get_renderer()
    to_px = ax.transData.transform
    curve = LineString(to_px(np.column_stack([psi, E])))
    axes = ax.get_window_extent(renderer)
    inside = box(axes.x0 + 2, axes.y0 + 2, axes.x1 - 2, axes.y1 - 2)
    lb = legend.get_window_extent(renderer)
    taken = [box(lb.x0, lb.y0, lb.x1, lb.y1)]

    def fits(text) -> bool:
        bb = text.get_window_extent(renderer)
        r = box(bb.x0 - 2, bb.y0 - 2, bb.x1 + 2, bb.y1 + 2)
        return inside.contains(r) and not r.intersects(curve) and not any(r.intersects(t) for t in taken)

    def keep(text) -> None:
        bb = text.get_window_extent(renderer)
        taken.append(box(bb.x0, bb.y0, bb.x1, bb.y1))

    left_over = []
    for x, lo, hi, label, away in gaps:
        placed = None
        for frac in (0.5, 0.35, 0.65, 0.2, 0.8):
            for side in (away, -away):
                text = ax.annotate(label, xy=(x, lo + frac * (hi - lo)), xytext=(5 * side, 0),
                                   textcoords="offset points", ha="left" if side > 0 else "right", va="center",
                                   fontsize="small", color="tab:green", gid=GAP_LABEL_GID, annotation_clip=False)
                text.set_in_layout(False)
                if fits(text):
                    placed = text
                    break
                text.remove()
            if placed is not None:
                break
        if placed is None:
            left_over.append(label)
        else:
            keep(placed)
    if left_over:
        for corner in ((0.02, 0.98, "left", "top"), (0.98, 0.98, "right", "top"), (0.02, 0.02, "left", "bottom"),
                       (0.98, 0.02, "right", "bottom"), (0.5, 0.98, "center", "top")):
            text = ax.text(corner[0], corner[1], "\n".join(left_over), transform=ax.transAxes, ha=corner[2],
                           va=corner[3], fontsize="small", color="tab:green", gid=GAP_LABEL_GID,
                           bbox={"facecolor": "white", "edgecolor": "0.8", "pad": 2})
            text.set_in_layout(False)
            if fits(text):
                return
            text.remove()
        # nowhere free: below the axes, inside the figure
        fig.text(0.5, 0.005, "; ".join(left_over), ha="center", va="bottom", fontsize="small", color="tab:green",
                 gid=GAP_LABEL_GID)


def family_figure(curves, *, title: str = r"Energy for rest angles $\bar\rho_M = -\bar\rho_B$"):
    """A family of E(psi) curves (paper Fig 2a). ``curves`` is a sequence of (rest_main_deg,
    Landscape) pairs; the curves are coloured by the rest angle."""
    from matplotlib import colormaps
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize

    fig = _figure()
    ax = fig.add_subplot()
    rests = [r for r, _ in curves]
    norm = Normalize(min(rests), max(rests) if max(rests) > min(rests) else min(rests) + 1)
    cmap = colormaps["viridis"]
    for r, ls in curves:
        ax.plot(np.degrees(ls.path.psi_rad), ls.energy_J * 1000, color=cmap(norm(r)), lw=1.2)
        for m in ls.minima:
            ax.plot([m.psi_deg], [m.energy_J * 1000], "v", color=cmap(norm(r)), ms=4)
    fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=ax, label=r"rest angle $\bar\rho_M = -\bar\rho_B$ (deg)")
    ax.set_xlabel(r"Euler angle $\psi$ (deg)")
    ax.set_ylabel("energy $E$ (mJ)")
    ax.set_title(title)
    return fig


def xi_figure(m, *, title: str = r"Energy ratio $\xi$ over the rest angles"):
    """xi over (rest_main, rest_boundary) with its zero contour dashed (paper Fig 2c); grid points
    that are not bistable are left blank."""
    fig = _figure()
    ax = fig.add_subplot()
    x, y = m.rest_main_deg, m.rest_boundary_deg
    z = np.ma.masked_invalid(m.xi.T)
    mesh = ax.pcolormesh(x, y, z, cmap="coolwarm", vmin=-1, vmax=1, shading="nearest", rasterized=True)
    if np.nanmin(m.xi) < 0 < np.nanmax(m.xi):
        ax.contour(x, y, z, levels=[0.0], colors="k", linestyles="--", linewidths=1.2)
    fig.colorbar(mesh, ax=ax, label=r"$\xi = (\Delta E_g - \Delta E_r) / (\Delta E_g + \Delta E_r)$")
    ax.set_xlabel(r"rest angle $\bar\rho_M$ (deg)")
    ax.set_ylabel(r"rest angle $\bar\rho_B$ (deg)")
    ax.set_title(title + r" (dashed: $\xi = 0$)")
    return fig
