"""The fitted outcome probabilities over height with the drops that were fitted (docs/model.md §10),
for the report. matplotlib is imported only inside :mod:`leaffab.plots.output` when rendering."""

from __future__ import annotations

import numpy as np

from leaffab.dropfit.probit import probabilities
from leaffab.plots.output import figure_bytes, new_figure

_STYLE = {"no_trigger": ("C0", "x", "no trigger"), "grasp": ("C2", "o", "grasp"),
          "trigger_no_hold": ("C3", "^", "triggered, not held")}


def _mm(h_m):
    return np.inf if h_m is None else 1000.0 * h_m


def probability_figure(doc: dict, *, title: str) -> bytes:
    """P(outcome | h) at the fitted values of FIT.json ``doc`` (the design's ball), the window ends
    with their bands, and the fitted drops as markers above the curves (SVG bytes)."""
    w = doc["window"]
    t, e, s = _mm(w["h_trigger_m"]), _mm(w["h_escape_m"]), float(doc["scatter_mm"])
    rows = doc["drops"]["rows"]
    heights = [r["height_mm"] for r in rows]
    ends = [x for x in (t, e) if np.isfinite(x)]
    lo = max(0.0, min(heights + ends) - 4 * s)
    hi = max(heights + ends) + 4 * s
    h = np.linspace(lo, hi, 600)
    P = probabilities(h, t, e, s)
    fig = new_figure((7.8, 4.0))
    ax = fig.subplots()
    for k, (name, (color, marker, label)) in enumerate(_STYLE.items()):
        ax.plot(h, P[:, k], color=color, lw=1.8, label=f"P({label}) at the fit")
        xs = [r["height_mm"] for r in rows if r["outcome"] == name]
        if xs:
            y = 1.06 + 0.05 * k
            style = {"c": color} if marker == "x" else {"facecolors": "none", "edgecolors": color}
            ax.scatter(xs, [y] * len(xs), marker=marker, s=36, zorder=3, label=f"drop: {label}", **style)
    for h_end, band, label in ((t, w["h_trigger_band_m"], "h_trigger"), (e, w["h_escape_band_m"], "h_escape")):
        if np.isfinite(h_end):
            ax.axvline(h_end, color="k", ls="--", lw=1)
            if band is not None and band[0] is not None:
                top = hi if band[1] is None else 1000 * band[1]
                ax.axvspan(1000 * band[0], top, color="0.85", zorder=0)
            ax.text(h_end, 0.5, f" {label}", rotation=90, va="center", fontsize=8)
    ax.set_xlim(lo, hi)
    ax.set_ylim(-0.02, 1.2)
    ax.set_xlabel("drop height h (mm)")
    ax.set_ylabel("probability")
    ax.set_title(title, fontsize=10)
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=7)
    return figure_bytes(fig)
