"""The as-built model (docs/model.md §8, "The laminate as cut"): the crease plan, PET covers,
springs and fold ranges of one design that agree with each other.

The springs of a PET crease depend on its covered length (docs/model.md §6), the covered length
on the set-backs of the crease plan, the set-backs on the fold ranges and the fold ranges on the
stable states of the springs. :func:`solve` finds that fixed point explicitly: from the
upper-bound covered length it repeats

    springs -> stable states (psi_open, psi_closed) -> fold ranges -> plan and covers -> springs

until the stable states move by at most ``tolerance_rad``. Energy takes the covered spans as input
and fabrication the fold ranges; only this layer knows both.
"""

from __future__ import annotations

import math
import threading
from collections import OrderedDict
from dataclasses import dataclass, replace

TOLERANCE_RAD = 1e-9
"""Convergence of the fixed point: the stable states of two passes differ by at most this (rad).
The landscape locates a minimum to about 1e-9 rad (1e-6 of its 2001-sample spacing), so a finer
tolerance would chase the search's own resolution."""

MAX_ITERATIONS = 30
"""Passes before :func:`solve` gives up and says so. Measured: each pass shrinks the change of the
stable states about 25 times when the main creases are stiff (4 to 6 passes reach the tolerance);
with stiffness on the boundary creases alone the stable states do not depend on it (1 pass)."""


class PlanCache:
    """The one cache of the as-built model: crease plans and PET covers by what they depend on.

    A plan and its covers are a pure function of the pattern, the layers, the fabrication
    settings, the PET strip's width and clearance and the fold ranges (docs/model.md §8); not of
    the crease values, the ball or the PET cuts. Tuning the PET gap makes a new laminate per gap
    whose fold ranges, for boundary-only stiffness, are all the same: one plan serves them all.
    Bounded (least recently used out), safe across threads, and clearable (:meth:`clear`);
    ``solve(..., cache=None)`` bypasses it.
    """

    def __init__(self, maxsize: int = 64):
        self.maxsize = maxsize
        self._entries: OrderedDict = OrderedDict()
        self._lock = threading.Lock()

    @staticmethod
    def key(design, ranges) -> tuple:
        pet = replace(design.pet, gap_mm=0.0, cut_length_mm=0.0)
        return (design.pattern, design.layers, design.fabrication, pet, ranges.psi_open_rad, ranges.psi_closed_rad,
                ranges.valley_max_rad.tobytes(), ranges.mountain_max_rad.tobytes())

    def plan(self, design, pattern, ranges, make):
        """(plan, covers) for ``design`` at ``ranges``: ``make()`` on a miss; on a hit the stored
        plan with this design and pattern in it. A refusal is remembered as well."""
        k = self.key(design, ranges)
        with self._lock:
            hit = self._entries.get(k)
            if hit is not None:
                self._entries.move_to_end(k)
        if hit is None:
            try:
                hit = make()
            except Exception as exc:  # a Refusal: the same inputs are refused again
                from leaffab.fabrication.refusal import Refusal

                if not isinstance(exc, Refusal):
                    raise
                hit = exc
            with self._lock:
                self._entries[k] = hit
                while len(self._entries) > self.maxsize:
                    self._entries.popitem(last=False)
        if isinstance(hit, Exception):
            raise hit
        plan, covers = hit
        return replace(plan, design=design, pattern=pattern), covers

    def clear(self) -> None:
        with self._lock:
            self._entries.clear()

    def __len__(self) -> int:
        return len(self._entries)


PLANS = PlanCache()
"""The cache :func:`solve` uses by default."""


@dataclass(frozen=True, eq=False)
class AsBuilt:
    """The laminate as cut from ``design`` and the springs it has (docs/model.md §8).

    Attributes
    ----------
    design, pattern
        The design the laminate is cut from and its crease pattern.
    plan
        The :class:`~leaffab.fabrication.plan.CreasePlan` of the laminate as cut; None when
        ``leaffab cut`` refuses the design (``refusal`` says why) and, until :meth:`require_plan`
        asks for it, for a design without PET creases (``planned`` False), whose springs do not
        depend on the cut.
    covers
        Crease -> :class:`~leaffab.fabrication.stiffener.PetCover` of each PET crease.
    spans
        Pattern edge -> covered (start, end) mm of each PET crease; None for the upper bound.
    springs
        The crease springs with those spans (:func:`leaffab.energy.springs.springs_with_spans`).
    ranges
        The fold ranges the plan is sized for (:class:`~leaffab.fabrication.motion.FoldRanges`).
    iterations, converged, residual_rad, tolerance_rad
        Passes made; whether the stable states moved by at most ``tolerance_rad`` in the last one
        (``residual_rad``).
    refusal
        The :class:`~leaffab.fabrication.refusal.Refusal` of the plan, or None.
    """

    design: object
    pattern: object
    plan: object
    covers: dict
    spans: dict | None
    springs: object
    ranges: object
    iterations: int
    converged: bool
    residual_rad: float
    tolerance_rad: float
    refusal: Exception | None = None
    planned: bool = True

    @property
    def cuttable(self) -> bool | None:
        """False when ``leaffab cut`` refuses the design at its crease plan; None when the plan was
        not made (a design without PET, whose numbers do not depend on it)."""
        if not self.planned:
            return None
        return self.refusal is None

    @property
    def notes(self) -> tuple[str, ...]:
        """What a reader of any number derived from this model must know (empty when all is well)."""
        out = []
        if self.refusal is not None:
            out.append(f"leaffab cut refuses this design ({self.refusal}), so no laminate is made: the PET creases "
                       "take the upper-bound covered length (docs/model.md §6) and these numbers describe no leaf "
                       "that can be cut")
        elif not self.converged:
            out.append(f"the as-built fixed point (docs/model.md §8) did not converge in {self.iterations} passes: "
                       f"the stable states still moved by {self.residual_rad:.3g} rad (tolerance "
                       f"{self.tolerance_rad:g} rad)")
        return tuple(out)

    def require_plan(self):
        """The plan; raises the refusal when there is none. For a design without PET the plan is
        made here, from the fold ranges already found (nothing in the springs depends on it)."""
        if not self.planned:
            from leaffab.errors import naming_design_file
            from leaffab.fabrication.plan import leaf_plan_with_covers

            with naming_design_file(self.design):
                check_comb_size(self.design, self.pattern)
            plan, covers = leaf_plan_with_covers(self.design, self.pattern, self.ranges)
            # the one lazily filled field: the AsBuilt is the same value before and after
            object.__setattr__(self, "plan", plan)
            object.__setattr__(self, "covers", covers)
            object.__setattr__(self, "planned", True)
        if self.plan is None:
            raise self.refusal
        return self.plan

    def springs_of(self, design=None, *, rest_main_deg: float | None = None, rest_boundary_deg: float | None = None):
        """The springs of ``design`` (default: the one cut) on this laminate: the same covered
        spans, the crease values (a calibration applied, overridden rest angles) of ``design``. A
        change of crease values does not re-cut the laminate (docs/model.md §6)."""
        from leaffab.energy.springs import springs_with_spans

        d = self.design if design is None else design
        if d is not self.design and (d.pattern != self.design.pattern or d.pet != self.design.pet
                                     or d.layers != self.design.layers or d.fabrication != self.design.fabrication):
            raise ValueError("springs_of: the design differs from the one cut in more than its crease values")
        if d is self.design and rest_main_deg is None and rest_boundary_deg is None:
            return self.springs
        return springs_with_spans(d, self.pattern, self.spans, rest_main_deg=rest_main_deg,
                                  rest_boundary_deg=rest_boundary_deg)

    def as_json(self) -> dict:
        """The ``as_built`` object of the JSON outputs (predict, landscape, report)."""
        return {
            "converged": self.converged,
            "iterations": self.iterations,
            "residual_rad": self.residual_rad if math.isfinite(self.residual_rad) else None,
            "tolerance_rad": self.tolerance_rad,
            "cuttable": self.cuttable,
            "refusal": None if self.refusal is None else str(self.refusal),
            "notes": list(self.notes),
        }


def check_comb_size(design, pattern) -> None:
    """Before any plan geometry: the comb's size grows with crease length / tooth pitch
    (:func:`leaffab.limits.check_comb_teeth`)."""
    from leaffab.pattern.geometry import crease_edges
    from leaffab.limits import check_comb_teeth

    length = float(sum(pattern.edge_lengths_mm[e] for e in crease_edges(pattern)))
    check_comb_teeth(length, design.fabrication.comb.tooth_pitch_mm)


def stable_psi_rad(springs, alpha: float) -> tuple[float, float]:
    """(psi_open, psi_closed) of the landscape's lowest open and closed minima (docs/model.md
    §5); 0 (flat) for a side without one."""
    from leaffab.energy.landscape import landscape_for_springs

    ls = landscape_for_springs(springs, alpha)
    return (ls.open_min.psi_rad if ls.open_min is not None else 0.0,
            ls.closed_min.psi_rad if ls.closed_min is not None else 0.0)


def solve(design, *, pattern=None, tolerance_rad: float = TOLERANCE_RAD,
          max_iterations: int = MAX_ITERATIONS, cache: PlanCache | None = PLANS) -> AsBuilt:
    """The as-built model of ``design`` (docs/model.md §8): plan, covers, springs and fold ranges
    at the fixed point, to ``tolerance_rad`` in the stable states.

    A design whose crease plan ``leaffab cut`` refuses gets the upper-bound springs, the fold
    ranges they imply, ``plan`` None and the refusal (see :attr:`AsBuilt.notes`); so does one whose
    comb is too fine to plan (the limit of :func:`leaffab.limits.check_comb_teeth`, which ``leaffab
    cut`` refuses too). Other input errors (no hinge layer) are raised. ``cache`` keeps plans
    (:class:`PlanCache`; None: plan every time).
    """
    from leaffab.energy.springs import springs_with_spans
    from leaffab.errors import LeaffabError, naming_design_file
    from leaffab.pattern.geometry import crease_edges
    from leaffab.fabrication.motion import fold_ranges
    from leaffab.fabrication.refusal import Refusal

    with naming_design_file(design):
        if pattern is None:
            from leaffab.pattern import pattern_for

            pattern = pattern_for(design)
        edges = crease_edges(pattern)
        roles = tuple(pattern.edges_role[e] for e in edges)
        alpha = design.pattern.alpha_rad
        upper = springs_with_spans(design, pattern, None)
        springs, psi = upper, stable_psi_rad(upper, alpha)
        if not design.pet.creases:
            # no covered length in the springs: nothing to iterate, and no plan needed until a cut
            ranges = fold_ranges(roles, *psi, alpha)
            return AsBuilt(design, pattern, None, {}, None, upper, ranges, 0, True, 0.0, tolerance_rad, planned=False)
        try:
            check_comb_size(design, pattern)
        except LeaffabError as exc:
            # a comb too fine to plan: leaffab cut refuses it just the same, so the energy model
            # goes on with the upper-bound covered length and says why
            return AsBuilt(design, pattern, None, {}, None, upper, fold_ranges(roles, *psi, alpha), 0, False,
                           math.nan, tolerance_rad, exc)
        from leaffab.fabrication.plan import leaf_plan_with_covers  # shapely: only once a plan is made

        residual = math.inf
        plan = covers = spans = ranges = None
        for k in range(1, max_iterations + 1):
            ranges = fold_ranges(roles, *psi, alpha)
            try:
                if cache is None:
                    plan, covers = leaf_plan_with_covers(design, pattern, ranges)
                else:
                    plan, covers = cache.plan(design, pattern, ranges,
                                              lambda: leaf_plan_with_covers(design, pattern, ranges))
            except Refusal as exc:
                ranges = fold_ranges(roles, *stable_psi_rad(upper, alpha), alpha)
                return AsBuilt(design, pattern, None, {}, None, upper, ranges, k, False, math.nan, tolerance_rad, exc)
            spans = {plan.frames[c].edge: cov.span for c, cov in covers.items()}
            springs = springs_with_spans(design, pattern, spans)
            new = stable_psi_rad(springs, alpha)
            residual = max(abs(new[0] - psi[0]), abs(new[1] - psi[1]))
            psi = new
            if residual <= tolerance_rad:
                return AsBuilt(design, pattern, plan, covers, spans, springs, ranges, k, True, residual, tolerance_rad)
        return AsBuilt(design, pattern, plan, covers, spans, springs, ranges, max_iterations, False, residual,
                       tolerance_rad)
