"""Figures of the report that no other module draws: the E_Gap map (paper Fig 4c) and the tuning
steps. matplotlib is imported only inside :mod:`leaffab.plots.output` when rendering."""

from __future__ import annotations

import numpy as np

from leaffab.plots.output import figure_bytes, new_figure

_MARKERS = {"no_trigger": ("x", "no trigger"), "grasp": ("o", "grasp"), "trigger_no_hold": ("^", "triggered, not held")}


def egap_figure(m, *, design_rest_deg: float | None, design_threshold_m: float | None, drops=(),
                window_m: tuple[float | None, float | None] | None = None) -> bytes:
    """E_Gap over drop height and PET rest angle, the E_Gap = 0 line, the design's own point,
    drop-test results as the paper's cross / circle / triangle markers, and (when given) both ends
    of the simulated capture window at the design's rest angle (SVG bytes)."""
    fig = new_figure((6.6, 4.6))
    ax = fig.subplots()
    H, R = np.meshgrid(m.height_m * 1000.0, m.rest_angle_deg)
    finite = np.isfinite(m.egap)
    lim = float(np.abs(m.egap[finite]).max()) if finite.any() else 1.0
    cs = ax.contourf(H, R, np.where(finite, m.egap, np.nan), levels=np.linspace(-lim, lim, 21), cmap="RdBu_r")
    fig.colorbar(cs, ax=ax, label="E_Gap (mJ / (N*mm/rad/mm))")
    ax.plot(m.threshold_height_m * 1000.0, m.rest_angle_deg, "k--", lw=1.4, label="E_Gap = 0 (trigger line)")
    if design_rest_deg is not None and design_threshold_m is not None:
        ax.plot([design_threshold_m * 1000.0], [design_rest_deg], "k*", ms=12, label="this design")
    if window_m is not None and design_rest_deg is not None:
        for h, style, label in ((window_m[0], "C2", "simulated h_trigger"), (window_m[1], "C1", "simulated h_escape")):
            if h is not None:
                ax.plot([h * 1000.0], [design_rest_deg], marker="D", color=style, ms=8, ls="none", label=label,
                        zorder=4)
        if window_m[0] is not None:
            top = window_m[1] if window_m[1] is not None else float(m.height_m.max())
            ax.plot([window_m[0] * 1000.0, top * 1000.0], [design_rest_deg] * 2, color="C2", lw=3, alpha=0.6,
                    label="simulated capture window")
    for outcome, (marker, label) in _MARKERS.items():
        hs = [d.height_mm for d in drops if d.outcome == outcome]
        if hs and design_rest_deg is not None:
            style = {"c": "k"} if marker == "x" else {"facecolors": "none", "edgecolors": "k"}
            ax.scatter(hs, [design_rest_deg] * len(hs), marker=marker, s=60, label=f"drop: {label}", zorder=3, **style)
    ax.set_xlim(float(m.height_m.min()) * 1000.0, float(m.height_m.max()) * 1000.0)
    ax.set_xlabel("drop height h (mm)")
    ax.set_ylabel("PET rest angle (deg)")
    ax.set_title("E_Gap = (E_ball - dE_g) / kappa_PET")
    ax.legend(loc="upper left", fontsize=7)
    return figure_bytes(fig)


def tuning_figure(options, *, current_gap_mm: float, cut_length_mm: float) -> bytes:
    """Reachable thresholds against the PET gap: a step function, one step per cut count."""
    fig = new_figure((6.6, 3.4))
    ax = fig.subplots()
    for o in options:
        lo, hi = o.gap_range_mm
        hi = min(hi, lo + 5.0)
        ax.plot([lo, hi], [o.threshold_height_m * 1000] * 2, "C0-", lw=2)
    ax.axvline(current_gap_mm, color="C3", ls=":", lw=1.2, label=f"this design: {current_gap_mm:g} mm")
    ax.set_xlabel("PET gap between cuts g (mm)")
    ax.set_ylabel("trigger height h* (mm)")
    ax.set_title(f"Reachable trigger heights with {cut_length_mm:g} mm cuts")
    ax.legend(fontsize=8)
    return figure_bytes(fig)
