"""Where a design family can be made: ``leaffab cut`` tried over the (L1, L2) plane for
one n, with the design's own stack and fabrication settings, and for each design that is refused
the physical reason, in a few words. The map answers for the design's own bed (``sheet_mm``, as
drawn or turned by 90 deg); a design that cuts only on a bigger one is a class of its own,
:data:`LARGER_BED`."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from leaffab.errors import LeaffabError

L1_RANGE_MM = (40.0, 150.0)
RATIO_RANGE = (0.25, 0.7)
GRID_POINTS = 5
"""Points per axis of the report's map by default (25 trial cuts)."""
MAX_GRID_POINTS = 20
GRID_ENV = "LEAFFAB_DESIGN_SPACE_GRID"
"""Environment variable that sets the points per axis when no ``--design-space-grid`` is given
(the test suite sets 2, except for the map's own tests)."""
_REASONS = (
    ("PET strip", "PET not bonded on both sides"),
    (">= 180 deg", "fold beyond the thickness rule"),
    ("no room for adhesive", "no room for adhesive"),
    ("collides", "layers collide"),
    ("pieces instead of", "set-backs swallow a panel"),
    ("overlap or touch", "PET strips overlap"),
    ("kerf", "feature below the kerf"),
    ("strike the pins", "laser head strikes the pins"),
)
LARGER_BED = "on a larger bed"
"""The reason given for a design that cuts, but whose frame fits the bed in neither orientation."""


@dataclass(frozen=True)
class SpacePoint:
    """One design of the map: cut (``reason`` None) or refused for ``reason`` (``message`` in full)."""

    L1_mm: float
    L2_mm: float
    reason: str | None
    message: str | None = None

    @property
    def cuts(self) -> bool:
        """True when it cuts on the design's own bed."""
        return self.reason is None

    @property
    def cuts_on_larger_bed(self) -> bool:
        return self.reason == LARGER_BED


def reason_of(message: str) -> str:
    """A short name for the refusal ``message``."""
    if message.startswith("[fabrication] sheet_mm"):
        return LARGER_BED
    for needle, name in _REASONS:
        if needle in message:
            return name
    return "other"


def variant(design, L1_mm: float, L2_mm: float):
    """``design`` with other L1, L2 (outer main crease scaled with L1) on a sheet large enough
    (the design's own bed is checked apart, :func:`try_cut`)."""
    p = design.pattern
    pattern = replace(p, L1_mm=float(L1_mm), L2_mm=float(L2_mm), outer_length_mm=float(L1_mm) * p.outer_length_mm / p.L1_mm)
    fab = replace(design.fabrication, sheet_mm=(1e4, 1e4))
    return replace(design, pattern=pattern, fabrication=fab, source=None)


def try_cut(design, *, bed_mm=None) -> str | None:
    """None if ``leaffab cut`` would write files for ``design``, else its error message. With
    ``bed_mm``, a design that cuts but whose frame fits that bed in neither orientation gets the
    bed refusal's message (:func:`leaffab.fabrication.bed.check_bed`).

    This is the whole of ``leaffab cut`` short of writing: every layer compensated
    (:func:`leaffab.asbuilt.fabricate`) and the files drawn from the shop plan
    (:func:`leaffab.fabrication.cutset.cut_outputs`, which checks the pins); the map makes the
    same checks faster with :func:`trial_cut`."""
    from leaffab.asbuilt.views import fabricate
    from leaffab.fabrication.cutset import cut_outputs

    try:
        fab = fabricate(design, suggest=False)
        cut_outputs(design, fab=fab, formats=())
        if bed_mm is not None:
            _check_bed(design, fab.plan, fab.kerf_mm, bed_mm)
    except LeaffabError as exc:
        return str(exc)
    return None


def trial_cut(design, *, bed_mm=None, sections_checked: set | None = None) -> str | None:
    """:func:`try_cut`'s answer from the same checks in the same order, without the work no check
    reads: the as-built model (:func:`leaffab.asbuilt.solve`, its plan not kept in the
    :class:`~leaffab.asbuilt.model.PlanCache`, which a map of trial designs would only flush) and
    :func:`leaffab.fabrication.cutset.check_leaf` (every layer built and tidied, no kerf-compensated
    outlines, liner strips or marks). ``sections_checked`` carries the cross-sections found clear
    from one trial design to the next (:func:`leaffab.fabrication.laminate.check_sections`); the
    trial designs of one map share the stack and settings that the section sweep depends on. The
    shop plan's one refusal, pins the laser head would strike, depends on the stack alone
    (:func:`leaffab.fabrication.jig.head_check`)."""
    from leaffab.asbuilt.model import solve
    from leaffab.fabrication.cutset import check_leaf
    from leaffab.fabrication.jig import head_check
    from leaffab.fabrication.kerf import kerf_for

    try:
        ab = solve(design, cache=None)
        plan = ab.require_plan()
        check_leaf(plan, ab.covers, ab.springs.perforations, sections_checked=sections_checked)
        head_check(design.fabrication, plan.stack)
        if bed_mm is not None:
            _check_bed(design, plan, kerf_for(design), bed_mm)
    except LeaffabError as exc:
        return str(exc)
    return None


def _check_bed(design, plan, kerf_mm: float, bed_mm) -> None:
    from leaffab.fabrication.bed import check_bed
    from leaffab.fabrication.cutset import layer_label

    f = design.fabrication
    check_bed(plan.outline.bounds, max((layer_label(design, s, kerf_mm) for s in plan.stack), key=len),
              hole_diameter_mm=f.pin_diameter_mm + f.pin_clearance_mm, sheet_mm=bed_mm)


def grid_points(value: int | str | None = None, *, environ=None) -> int:
    """Points per axis of the map: ``value`` (``--design-space-grid``), else the environment
    variable :data:`GRID_ENV`, else :data:`GRID_POINTS`; 2 to :data:`MAX_GRID_POINTS`."""
    import os

    env = os.environ if environ is None else environ
    where, raw = ("--design-space-grid", value) if value is not None else (GRID_ENV, env.get(GRID_ENV))
    if raw is None or (isinstance(raw, str) and not raw.strip()):
        return GRID_POINTS
    try:
        n = int(str(raw).strip())
    except ValueError:
        n = None
    if n is None or not 2 <= n <= MAX_GRID_POINTS:
        raise LeaffabError(f"{where} {raw}: expected a whole number of grid points per axis, 2 to {MAX_GRID_POINTS}")
    return n


def cut_map(design, *, points: int = GRID_POINTS, L1_mm=None, ratios=None) -> tuple[SpacePoint, ...]:
    """Every (L1, L2 = ratio L1) of the grid for the design's n (``points`` squared over L1
    40..150 mm and L2/L1 0.25..0.7, or the given ``L1_mm`` and ``ratios``), in row order, each
    a :func:`trial_cut` (the verdict :func:`try_cut`, the whole fabrication, gives)."""
    L1s = np.linspace(*L1_RANGE_MM, points) if L1_mm is None else np.asarray(L1_mm, dtype=float)
    rs = np.linspace(*RATIO_RANGE, points) if ratios is None else np.asarray(ratios, dtype=float)
    out = []
    sections: set = set()  # the trial designs differ in L1 and L2 only (trial_cut)
    for r in rs:
        for L1 in L1s:
            L2 = round(float(L1 * r), 3)
            msg = trial_cut(variant(design, float(L1), L2), bed_mm=design.fabrication.sheet_mm,
                            sections_checked=sections)
            out.append(SpacePoint(float(L1), L2, None if msg is None else reason_of(msg), msg))
    return tuple(out)


def success_rate(points) -> float:
    """Fraction of the points that cut on the design's own bed."""
    return sum(p.cuts for p in points) / len(points)


def larger_bed_rate(points) -> float:
    """Fraction of the points that cut only on a larger bed."""
    return sum(p.cuts_on_larger_bed for p in points) / len(points)
