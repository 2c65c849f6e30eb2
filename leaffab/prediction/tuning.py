"""Tuning the PET bridge length (``[pet].gap_mm``) to a target drop-trigger height.

The cut count on a strip of covered length l is ``m = floor(l / (c + g))``, an integer, so the
threshold is a step function of the gap: it changes only where ``g = l / m - c`` for some PET
crease. The reachable thresholds are therefore discrete; :func:`gap_options` lists one gap for
each distinct set of cut counts, and :func:`tune` picks the one nearest the target.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from leaffab.design import Design
from leaffab.design.loader import with_pet_gap
from leaffab.errors import LeaffabError
from leaffab.prediction.calibrated import CalibrationValues
from leaffab.prediction.design_pet import design_pet_values
from leaffab.prediction.threshold import predict

MIN_GAP_MM = 1.0
"""Shortest bridge offered: thinner PET bridges tear when the strip is folded."""


@dataclass(frozen=True)
class GapOption:
    """One reachable perforation: a gap, the range of gaps that give the same cuts, the cuts per
    PET crease and the resulting threshold."""

    gap_mm: float
    gap_range_mm: tuple[float, float]
    cuts: tuple[int, ...]
    threshold_height_m: float

    def to_json_dict(self) -> dict:
        """The option as JSON; an unbounded upper end of the gap range (no cuts at all) is null."""
        lo, hi = self.gap_range_mm
        return {"gap_mm": self.gap_mm, "gap_range_mm": [lo, hi if math.isfinite(hi) else None],
                "cuts": list(self.cuts), "threshold_height_m": self.threshold_height_m}


@dataclass(frozen=True)
class Tuning:
    target_height_m: float
    best: GapOption
    options: tuple[GapOption, ...]
    nearest: tuple[GapOption, ...]
    cut_length_mm: float

    def to_json_dict(self) -> dict:
        """The object ``leaffab tune --json`` prints (keys fixed by the README's CLI reference)."""
        return {
            "gap_mm": self.best.gap_mm,
            "threshold_height_m": self.best.threshold_height_m,
            "target_height_m": self.target_height_m,
            "nearest": [{"gap_mm": o.gap_mm, "threshold_height_m": o.threshold_height_m} for o in self.nearest],
            "gap_range_mm": self.best.to_json_dict()["gap_range_mm"],
            "cuts": list(self.best.cuts),
            "cut_length_mm": self.cut_length_mm,
            "reachable": [o.to_json_dict() for o in self.options],
        }


def _cuts(springs) -> tuple[int, ...]:
    return tuple(springs.perforations[i].n_cuts for i in sorted(springs.perforations))


def _nice_gap(lo: float, hi: float) -> float:
    """A round gap strictly inside (lo, hi]: the coarsest of 0.5, 0.1, 0.01 mm steps that fits."""
    mid = (lo + hi) / 2
    for step in (0.5, 0.1, 0.01, 0.001):
        g = round(round(mid / step) * step, 6)
        if lo < g <= hi:
            return g
    return mid


def gap_options(design: Design, calibration: CalibrationValues | None = None, *,
                min_gap_mm: float = MIN_GAP_MM) -> tuple[GapOption, ...]:
    """Every distinct perforation reachable with gaps >= ``min_gap_mm``, by increasing gap.

    Each gap is a new laminate (the cut count changes the springs, so the stable states, so the
    fold ranges and covered lengths), solved on its own (:func:`leaffab.asbuilt.solve`)."""
    from leaffab.asbuilt import solve

    if calibration is None:
        design_pet_values(design)  # fails early, naming the section, when tuning cannot work
    c = design.pet.cut_length_mm
    if c == 0:
        raise LeaffabError(f"{design.source or design.name}: [pet] cut_length_mm is 0: the gap changes nothing")
    covered = sorted({round(p.covered_length_mm, 9) for p in solve(design).springs.perforations.values()})
    top = max(covered)
    breaks = set()
    for length in covered:
        m = 1
        while (g := length / m - c) >= min_gap_mm:
            breaks.add(g)
            m += 1
    edges = [min_gap_mm] + sorted(b for b in breaks if b > min_gap_mm) + [max(top, min_gap_mm) + 1.0]
    options = []
    seen = set()
    for lo, hi in zip(edges[:-1], edges[1:]):
        if lo < design.pet.gap_mm <= hi:
            gap = design.pet.gap_mm  # the design's own gap stands for its cut count
        else:
            gap = _nice_gap(lo, hi) if hi - lo > 1e-9 else hi
        tuned = with_pet_gap(design, gap)
        ab = solve(tuned)
        cuts = _cuts(ab.springs)
        if cuts in seen:
            continue
        seen.add(cuts)
        h = predict(tuned, calibration, as_built=ab).threshold_height_m
        options.append(GapOption(gap, (lo, hi if hi < edges[-1] else math.inf), cuts, h))
    return tuple(options)


def tune(design: Design, target_height_m: float, calibration: CalibrationValues | None = None, *,
         min_gap_mm: float = MIN_GAP_MM, n_nearest: int = 5) -> Tuning:
    """The reachable PET gap whose threshold is nearest ``target_height_m`` (m)."""
    if not (math.isfinite(target_height_m) and target_height_m > 0):
        raise LeaffabError(f"--target-height: must be a height > 0 m, got {target_height_m:g}")
    options = gap_options(design, calibration, min_gap_mm=min_gap_mm)
    ranked = sorted(options, key=lambda o: (abs(o.threshold_height_m - target_height_m), o.gap_mm))
    return Tuning(
        target_height_m=float(target_height_m),
        best=ranked[0],
        options=options,
        nearest=tuple(sorted(ranked[:n_nearest], key=lambda o: o.gap_mm)),
        cut_length_mm=design.pet.cut_length_mm,
    )
