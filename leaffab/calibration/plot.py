"""The calibration figure: moment-angle loops of every cycle and the per-cycle fits.

matplotlib is imported inside the function so that the CLI starts fast.
"""

from __future__ import annotations

import numpy as np

from leaffab.calibration.calibrate import KAPPA_UNIT, CalibrationResult
from leaffab.plots.output import figure_bytes

FORMATS = (".png", ".svg", ".pdf")
# Thin long records for drawing only (the fit used every point): the loops read the same and the
# figure stays a few hundred kB however long the test (1e6 rows gave a 24 MB SVG).
_MAX_POINTS_PER_LOOP = 400
_MAX_LOOP_POINTS = 20000  # over all loops together
_MAX_FITTED_POINTS = 2000


def calibration_figure(result: CalibrationResult, *, fmt: str = "png") -> bytes:
    """Render the figure as PNG, SVG or PDF bytes (deterministic: no dates, fixed SVG ids).

    Left: every cycle's moment-angle loop (older cycles fainter), the last loading branch's fitted
    points and the fitted line ``M = k (rest - rho)``. Right: k and the rest angle per cycle.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    curves = result.curves
    deg = np.degrees(curves.angle_rad)
    m = curves.moment_Nmm
    with matplotlib.rc_context({"font.size": 9}):
        fig = Figure(figsize=(10, 4.2), layout="constrained")
        ax, ax_k = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.25, 1]})
        bounds = [c.start for c in curves.cycles] + [m.size]
        n = len(curves.cycles)
        per_loop = max(20, min(_MAX_POINTS_PER_LOOP, _MAX_LOOP_POINTS // max(n, 1)))
        for i, c in enumerate(curves.cycles):
            a, b = c.start, bounds[i + 1]
            step = max(1, -(-(b - a) // per_loop))
            shade = 0.15 + 0.55 * (i + 1) / max(n, 1)
            ax.plot(deg[a:b:step], m[a:b:step], color="0.45", alpha=shade, lw=0.6)
        rows = curves.fitted_rows
        shown = rows[:: max(1, -(-rows.size // _MAX_FITTED_POINTS))]
        ax.plot(deg[shown], m[shown], ".", color="tab:blue", ms=3,
                label=f"cycle {result.cycle_used}, loading branch (fitted)")
        rest = result.rest_angle_deg
        span = np.linspace(float(deg[rows].min()), rest, 50)
        ax.plot(span, result.stiffness_Nmm_per_rad * np.radians(rest - span), color="tab:red", lw=1.4,
                label=f"fit: kappa/w = {result.kappa_per_width:.4g} {KAPPA_UNIT}, rest = {rest:.2f} deg")
        ax.set_xlabel("fold angle rho (deg)")
        ax.set_ylabel("crease moment M (N mm)")
        ax.set_title(f"{result.source_file}: {n} cycles")
        ax.legend(loc="upper right", fontsize=8)
        ax.grid(alpha=0.3)
        fits = result.cycle_fits
        num = [f.number for f in fits]
        ax_k.plot(num, [f.stiffness_Nmm_per_rad / result.sample_width_mm for f in fits], ".-", color="tab:red",
                  ms=3, lw=0.8)
        ax_k.set_xlabel("cycle")
        ax_k.set_ylabel(f"kappa per width ({KAPPA_UNIT})", color="tab:red")
        ax_r = ax_k.twinx()
        ax_r.plot(num, [f.rest_angle_deg for f in fits], ".-", color="tab:blue", ms=3, lw=0.8)
        ax_r.set_ylabel("rest angle (deg)", color="tab:blue")
        ax_k.set_title("per-cycle fit of the loading branch")
        ax_k.grid(alpha=0.3)
        return figure_bytes(fig, fmt, dpi=150)


def pooled_figure(pooled, *, fmt: str = "png") -> bytes:
    """Replicate coupons: each specimen's kappa per width and rest angle with its fit's standard error,
    and the mean with the between-specimen standard deviation (docs/model.md §7)."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.figure import Figure

    specimens = pooled.specimens
    x = np.arange(1, len(specimens) + 1)
    with matplotlib.rc_context({"font.size": 9}):
        fig = Figure(figsize=(9, 3.8), layout="constrained")
        ax_k, ax_r = fig.subplots(1, 2)
        for ax, vals, errs, mean, sd, label in (
                (ax_k, [s.kappa_per_width for s in specimens], [s.kappa_per_width_stderr for s in specimens],
                 pooled.kappa_per_width, pooled.kappa_per_width_sd, f"kappa per width ({KAPPA_UNIT})"),
                (ax_r, [s.rest_angle_deg for s in specimens], [s.rest_angle_stderr_deg for s in specimens],
                 pooled.rest_angle_deg, pooled.rest_angle_sd_deg, "rest angle (deg)")):
            ax.errorbar(x, vals, yerr=errs, fmt="o", color="tab:blue", capsize=3, label="specimen (fit stderr)")
            ax.axhline(mean, color="tab:red", lw=1.2, label=f"mean {mean:.4g}")
            ax.axhspan(mean - sd, mean + sd, color="tab:red", alpha=0.15, label=f"between-specimen sd {sd:.2g}")
            ax.set_xticks(x, [s.source_file for s in specimens], rotation=20, ha="right")
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
        fig.suptitle(f"{len(specimens)} specimens pooled")
        return figure_bytes(fig, fmt, dpi=150)
