"""Report figures rendered to SVG bytes (matplotlib imported only here, only when called).

SVG output is made deterministic: a fixed hash salt for element ids and no date metadata.
"""

from __future__ import annotations

import io

import numpy as np

_MARKERS = {"no_trigger": ("x", "no trigger"), "grasp": ("o", "grasp"), "trigger_no_hold": ("^", "triggered, not held")}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plt.rcParams["svg.hashsalt"] = "leaffab"
    plt.rcParams["svg.fonttype"] = "path"
    return plt


def svg_bytes(fig) -> bytes:
    """Serialise a matplotlib figure to SVG deterministically and close it."""
    plt = _pyplot()
    buf = io.BytesIO()
    fig.savefig(buf, format="svg", metadata={"Date": None, "Creator": "leaffab"})
    plt.close(fig)
    return buf.getvalue()


def egap_figure(m, *, design_rest_deg: float | None, design_threshold_m: float | None, drops=()) -> bytes:
    """The paper's Fig 4c: E_Gap over drop height and PET rest angle, the E_Gap = 0 line, the
    design's own point, and drop-test results as cross / circle / triangle markers."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    H, R = np.meshgrid(m.height_m * 1000.0, m.rest_angle_deg)
    finite = np.isfinite(m.egap)
    lim = float(np.nanmax(np.abs(m.egap[finite]))) if finite.any() else 1.0
    cs = ax.contourf(H, R, np.where(finite, m.egap, np.nan), levels=21, cmap="RdBu_r", vmin=-lim, vmax=lim)
    fig.colorbar(cs, ax=ax, label="E_Gap = (E_ball - dE_g) / kappa_PET  (mJ per N mm/(rad mm))")
    ax.plot(m.threshold_height_m * 1000.0, m.rest_angle_deg, "k--", lw=1.4, label="E_Gap = 0 (trigger line)")
    if design_rest_deg is not None and design_threshold_m is not None:
        ax.plot([design_threshold_m * 1000.0], [design_rest_deg], "k*", ms=12, label="this design's threshold")
    for outcome, (marker, label) in _MARKERS.items():
        hs = [d.height_mm for d in drops if d.outcome == outcome]
        if hs and design_rest_deg is not None:
            ax.scatter(hs, [design_rest_deg] * len(hs), marker=marker, s=60, facecolors="none" if marker != "x" else "k",
                       edgecolors="k", label=f"drop: {label}", zorder=3)
    ax.set_xlabel("drop height h (mm)")
    ax.set_ylabel("PET rest angle (deg)")
    ax.set_title("Energy gap E_Gap over drop height and rest angle")
    ax.legend(loc="upper left", fontsize=7)
    fig.tight_layout()
    return svg_bytes(fig)


def tuning_figure(tuning) -> bytes:
    """Reachable thresholds against the PET gap (a step function), with the target."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 3.4))
    for o in tuning.options:
        lo, hi = o.gap_range_mm
        hi = min(hi, lo + 5.0)
        ax.plot([lo, hi], [o.threshold_height_m * 1000] * 2, "C0-", lw=2)
    ax.plot([tuning.best.gap_mm], [tuning.best.threshold_height_m * 1000], "C3o", label="tuned gap")
    ax.axhline(tuning.target_height_m * 1000, color="0.4", ls="--", lw=1, label="target height")
    ax.set_xlabel("PET gap between cuts g (mm)")
    ax.set_ylabel("threshold drop height (mm)")
    ax.set_title(f"Reachable thresholds for {tuning.cut_length_mm:g} mm cuts")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return svg_bytes(fig)
