"""The as-built model: one design's laminate as cut and the springs it has (docs/model.md §8).

It sits above energy and fabrication (which know nothing of each other) and below calibration,
prediction, dynamics, report, web and the commands, which all consume :class:`AsBuilt`.
"""

from leaffab.asbuilt.model import MAX_ITERATIONS, PLANS, TOLERANCE_RAD, AsBuilt, PlanCache, solve
from leaffab.asbuilt.views import fabricate, landscape, xi_map

__all__ = ["AsBuilt", "MAX_ITERATIONS", "PLANS", "PlanCache", "TOLERANCE_RAD", "fabricate", "landscape", "solve",
           "xi_map"]
