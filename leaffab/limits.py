"""Work limits: every command estimates its work from its inputs and refuses up front, naming the
value, rather than running for hours or filling the memory ("bounded work").

The limits keep each command under about 30 s and 2 GB on a small laptop; the README's "Limits"
section lists them. Each ``check_*`` raises :class:`~leaffab.errors.LeaffabError` before the work
starts.
"""

from __future__ import annotations

import math

from leaffab.errors import LeaffabError

MAX_LANDSCAPE_POINTS = 1_000_000
"""``landscape --points``: samples of the uniform path (about 100 MB and 1 s at the limit)."""

MAX_SIMULATE_CELL_STEPS = 60_000
"""``simulate``: steps times cells, summed over every path the run solves (the driven one, each
``--compare`` and the uniform reference on ``--plot``); 75,000 (15,000 steps of n = 5 with
``--json``) took 25.5 s on a loaded 2-core machine, so 60,000 keep a run near 20 s there."""

MAX_FOLD_FRAMES = 3_000
"""``simulate --fold`` writes one 3-D frame per step, about 3.3 kB and 1.8 ms each for n = 5:
3,000 frames are a 10 MB file written in about 6 s."""

SIMULATE_CONTROL_TRAVEL_DEG = 180.0
"""Most a driven main crease can travel (its bound is 180 deg), used to estimate the step count."""

MAX_COMB_TEETH = 6_000
"""Comb teeth over all paper creases (crease length / tooth_pitch_mm, summed; the paper prototype
has 575): measured 34 s for ``cut`` and 71 s for ``build`` at 14,850 teeth on a loaded 2-core
machine, so 6,000 keeps a build near 30 s there (ten times the prototype's crease lengths, more
than a laser bed holds)."""

MAX_PERFORATION_CUTS = 10_000
"""PET perforation cuts on one crease (covered length / (cut_length_mm + gap_mm)), checked before
the cut list is built (1e-9 mm cuts and bridges were billions of tuples, 5 GB in 30 s)."""

MAX_CUT_FILE_PERFORATIONS = 20_000
"""PET perforation cuts over all creases that ``cut`` and ``build`` draw: measured 40 s to build
49,500 (5 creases of 9,900) on a loaded 2-core machine, about 0.55 ms per cut beyond the rest of
the build, so 20,000 keep a build near 25 s there. The paper prototype has 5 (one per PET crease)."""

MAX_COUPON_GAPS = 50
"""``coupon --gaps``: coupons in one run; one coupon of the prototype costs about 0.1 s of CPU (10 in
0.94 s, measured on a loaded 2-core machine), so 50 stay near 5 s; a calibration series uses 3 to 5."""

MIN_KERF_MM = 1e-3
"""Smallest non-zero kerf: below 1 micrometre the compensation is smaller than the geometry's
1 nm grid can resolve reliably (and no laser burns so thin a line); 0 means "no compensation"."""



def check_landscape_points(points: int) -> None:
    if points > MAX_LANDSCAPE_POINTS:
        raise LeaffabError(f"--points {points}: more than the limit of {MAX_LANDSCAPE_POINTS} samples of the path "
                           "(the extrema are refined to 1e-6 of the spacing anyway)")


def simulate_steps(step_deg: float, max_steps: int | None) -> int:
    """Upper estimate of the steps of one simulated path."""
    steps = math.ceil(SIMULATE_CONTROL_TRAVEL_DEG / step_deg) + 1
    return steps if max_steps is None else min(steps, max_steps + 1)


def check_simulate(step_deg: float, max_steps: int | None, n_cell: int, paths: int) -> None:
    steps = simulate_steps(step_deg, max_steps)
    work = steps * n_cell * paths
    if work > MAX_SIMULATE_CELL_STEPS:
        what = f"--step-deg {step_deg:g}" + (f" with --max-steps {max_steps}" if max_steps is not None else "")
        raise LeaffabError(
            f"{what}: about {steps} steps x {n_cell} cells x {paths} path{'s' if paths > 1 else ''} = {work} "
            f"cell-steps, more than the limit of {MAX_SIMULATE_CELL_STEPS}; use a larger --step-deg or a smaller "
            "--max-steps")


def check_fold_frames(step_deg: float, max_steps: int | None) -> None:
    frames = simulate_steps(step_deg, max_steps)
    if frames > MAX_FOLD_FRAMES:
        raise LeaffabError(
            f"--fold with --step-deg {step_deg:g}: about {frames} frames (one per step), more than the limit of "
            f"{MAX_FOLD_FRAMES}; use a larger --step-deg or --max-steps {MAX_FOLD_FRAMES - 1}")


def check_comb_teeth(total_crease_length_mm: float, tooth_pitch_mm: float) -> None:
    teeth = total_crease_length_mm / tooth_pitch_mm
    if teeth > MAX_COMB_TEETH:
        raise LeaffabError(
            f"[fabrication.comb] tooth_pitch_mm {tooth_pitch_mm:g}: {total_crease_length_mm:g} mm of paper creases "
            f"would need about {teeth:.3g} comb teeth, more than the limit of {MAX_COMB_TEETH}; use a larger tooth_pitch_mm or "
            "a smaller pattern ([pattern] lengths)")


def check_perforation_cuts(n_cuts: float, *, covered_mm: float, cut_length_mm: float, gap_mm: float, name: str) -> None:
    if n_cuts > MAX_PERFORATION_CUTS:
        raise LeaffabError(
            f"[pet] cut_length_mm {cut_length_mm:g}, gap_mm {gap_mm:g}: {name} would get about {n_cuts:.3g} "
            f"perforation cuts over {covered_mm:g} mm, more than the limit of {MAX_PERFORATION_CUTS}")


def check_cut_file_perforations(total: int, *, cut_length_mm: float, gap_mm: float) -> None:
    if total > MAX_CUT_FILE_PERFORATIONS:
        raise LeaffabError(
            f"[pet] cut_length_mm {cut_length_mm:g}, gap_mm {gap_mm:g}: {total} perforation cuts over all PET creases, "
            f"more than the limit of {MAX_CUT_FILE_PERFORATIONS} that the cut files draw; use longer cuts or bridges")


def check_coupon_gaps(count: int) -> None:
    if count > MAX_COUPON_GAPS:
        raise LeaffabError(f"--gaps: {count} bridge lengths, more than the limit of {MAX_COUPON_GAPS} coupons in one run; "
                           "cut them in several runs")


def check_kerf(kerf_mm: float, what: str) -> None:
    if 0 < kerf_mm < MIN_KERF_MM:
        raise LeaffabError(f"{what} {kerf_mm:g}: a kerf must be 0 (no compensation) or at least {MIN_KERF_MM:g} mm; "
                           "thinner than that the offset is below the geometry's resolution")
