"""A picture of the flat crease pattern (matplotlib, imported only when plotting)."""

from __future__ import annotations

from pathlib import Path

from leaffab import atomic
from leaffab.pattern.geometry import CreasePattern
from leaffab.plots.output import figure_bytes, new_figure

_STYLE = {"M": ("#d62728", "-", "mountain"), "V": ("#1f77b4", "-", "valley"), "B": ("black", "-", "border")}


def crease_pattern_figure(pattern: CreasePattern, *, title: str | None = None):
    """The crease pattern as a matplotlib figure: mountain red, valley blue, boundary creases
    dashed, cells numbered; axes in mm."""
    fig = new_figure((5.5, 5.5))
    ax = fig.subplots()
    v = pattern.vertices_mm
    seen = set()
    for (a, b), asg, role in zip(pattern.edges, pattern.edges_assignment, pattern.edges_role):
        color, _, label = _STYLE[asg]
        ls = "--" if role == "boundary" else "-"
        lab = "boundary (mountain)" if role == "boundary" else label
        ax.plot(v[[a, b], 0], v[[a, b], 1], color=color, ls=ls, lw=1.4 if asg != "B" else 0.9,
                label=None if lab in seen else lab)
        seen.add(lab)
    for cell in range(1, pattern.n_cell + 1):
        c = v[[pattern.vertex(q, cell) for q in "AEGD"]].mean(axis=0)
        ax.annotate(str(cell), c, ha="center", va="center", fontsize=9, color="0.35")
    ax.set_aspect("equal")
    ax.set_xlabel("x (mm)")
    ax.set_ylabel("y (mm)")
    ax.set_title(title or f"leaf-out crease pattern, n = {pattern.n_cell}")
    ax.legend(loc="upper left", fontsize=8, frameon=False, bbox_to_anchor=(0.0, 1.0))
    return fig


def plot_crease_pattern(pattern: CreasePattern, path: str | Path, *, title: str | None = None, dpi: int = 110) -> None:
    """Save :func:`crease_pattern_figure` as PNG or SVG, by the file's extension."""
    fmt = Path(path).suffix.lower().lstrip(".")
    atomic.write_bytes(path, figure_bytes(crease_pattern_figure(pattern, title=title), fmt, dpi=dpi))
