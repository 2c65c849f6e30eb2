"""``tune --target-window``: the PET gap whose simulated capture window holds a target drop height
with the most margin (margin = the smaller of ln(h / h_trigger) and ln(h_escape / h); with no
h_escape up to the search limit, the limit stands in for it)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from leaffab.errors import LeaffabError

CANDIDATES = 4
"""Cut counts simulated: the design's own window gives the ratios h_trigger / h* and h_escape / h*;
scaled to each reachable gap's h* they estimate its window, and the gaps with the best estimated
margin are simulated."""


@dataclass(frozen=True)
class WindowOption:
    gap_mm: float
    h_star_m: float
    h_trigger_m: float | None
    h_escape_m: float | None
    escape_limit_m: float
    margin: float | None

    def to_json_dict(self) -> dict:
        return {"gap_mm": self.gap_mm, "h_star_m": self.h_star_m, "h_trigger_m": self.h_trigger_m,
                "h_escape_m": self.h_escape_m, "margin_log": self.margin}


def margin(target_m: float, h_trigger, h_escape, limit) -> float | None:
    if h_trigger is None:
        return None
    top = h_escape if h_escape is not None else limit
    return min(math.log(target_m / h_trigger), math.log(top / target_m))


def _h_star(design, calibration) -> float:
    from leaffab.prediction.threshold import predict

    return predict(design, calibration).threshold_height_m


def tune_window(design, target_m: float, calibration=None, *, loss_factor=None, loss_source=None,
                min_gap_mm: float = 1.0, progress=lambda msg: None) -> tuple[WindowOption, list[WindowOption]]:
    """The best gap option (largest margin) and every option tried."""
    from leaffab.design.loader import with_pet_gap
    from leaffab.dynamics.model import drop_model
    from leaffab.dynamics.window import capture_window
    from leaffab.prediction.tuning import gap_options

    if not (math.isfinite(target_m) and target_m > 0):
        raise LeaffabError(f"--target-window: must be a height > 0 m, got {target_m:g}")
    options = list(gap_options(design, calibration, min_gap_mm=min_gap_mm))
    progress("tune: window of the design itself")
    cache: dict = {}  # the PET gap changes the springs, not the geometry: one set of geometry tables
    base = capture_window(drop_model(design, calibration, loss_factor=loss_factor, loss_source=loss_source,
                                     cache=cache))
    h_star = _h_star(design, calibration)
    if base.h_trigger_m is None:
        raise LeaffabError(f"{design.source or design.name}: no drop up to 10 m triggers this design")
    r_t = base.h_trigger_m / h_star
    r_e = (base.h_escape_m if base.h_escape_m is not None else base.escape_limit_m) / h_star
    options.sort(key=lambda o: -min(math.log(target_m / (r_t * o.threshold_height_m)),
                                    math.log(r_e * o.threshold_height_m / target_m)))
    tried = []
    for o in options[:CANDIDATES]:
        progress(f"tune: window for gap {o.gap_mm:g} mm")
        d = with_pet_gap(design, o.gap_mm)
        w = capture_window(drop_model(d, calibration, loss_factor=loss_factor, loss_source=loss_source, cache=cache))
        tried.append(WindowOption(o.gap_mm, o.threshold_height_m, w.h_trigger_m, w.h_escape_m, w.escape_limit_m,
                                  margin(target_m, w.h_trigger_m, w.h_escape_m, w.escape_limit_m)))
    scored = [t for t in tried if t.margin is not None]
    if not scored:
        raise LeaffabError(f"--target-window {target_m:g} m: none of the gaps tried triggers")
    return max(scored, key=lambda t: t.margin), tried
