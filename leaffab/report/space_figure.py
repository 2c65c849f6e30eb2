"""The report's map of where a design family can be made: the (L1, L2) plane for the
design's n, designs that cut and the reason for those that do not, the design itself marked.
matplotlib is imported only inside :mod:`leaffab.plots.output` when rendering."""

from __future__ import annotations

from leaffab.plots.output import figure_bytes, new_figure

_STYLE = ("s", "D", "v", "^", "P", "X", "h", "p")


def space_figure(points, *, n: int, L1_mm: float, L2_mm: float) -> bytes:
    """Green dots: cuts on the design's bed; amber: cuts on a larger bed only; other markers:
    refused, one marker per reason; star: this design (SVG)."""
    fig = new_figure((6.2, 4.4))
    ax = fig.subplots()
    ok = [p for p in points if p.cuts]
    ax.scatter([p.L1_mm for p in ok], [p.L2_mm for p in ok], c="tab:green", s=40, label="cuts on this bed")
    big = [p for p in points if p.cuts_on_larger_bed]
    if big:
        ax.scatter([p.L1_mm for p in big], [p.L2_mm for p in big], c="tab:orange", s=40, label="on a larger bed")
    reasons = sorted({p.reason for p in points if not p.cuts and not p.cuts_on_larger_bed})
    for k, reason in enumerate(reasons):
        bad = [p for p in points if p.reason == reason]
        ax.scatter([p.L1_mm for p in bad], [p.L2_mm for p in bad], marker=_STYLE[k % len(_STYLE)], c="tab:red",
                   s=46, label=f"refused: {reason}")
    ax.plot([L1_mm], [L2_mm], "k*", ms=14, label="this design")
    ax.set_xlabel("L1 (mm)")
    ax.set_ylabel("L2 (mm)")
    ax.set_title(f"Where leaffab cut makes the laminate, n = {n}")
    ax.legend(loc="upper left", fontsize=7)
    return figure_bytes(fig)
