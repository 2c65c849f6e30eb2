"""A picture of the flat crease pattern (matplotlib, imported only when plotting)."""

from __future__ import annotations

from pathlib import Path

from leaffab.pattern.geometry import CreasePattern

_STYLE = {"M": ("#d62728", "-", "mountain"), "V": ("#1f77b4", "-", "valley"), "B": ("black", "-", "border")}


def plot_crease_pattern(pattern: CreasePattern, path: str | Path, *, title: str | None = None, dpi: int = 110) -> None:
    """Save the crease pattern (mountain red, valley blue, boundary creases dashed, cells numbered)
    as PNG or SVG, by the file's extension. Axes in mm."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5.5, 5.5))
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
    fig.tight_layout()
    fig.savefig(path, dpi=dpi, metadata={"Software": None} if str(path).endswith(".png") else None)
    plt.close(fig)
