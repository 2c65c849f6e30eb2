"""The crease plan of a laminate (docs/model.md §8), before any panel geometry: for every
crease its designed fold range, each paper layer's gap and whether it is toothed (outside the fold,
where the teeth fit) or set back (inside the fold), the band the adhesive keeps out of, the comb
columns, and how far the PET keeps from the crease when the crease does not carry it.

The cut files (:mod:`.cutset`) and the PET covered length of the energy model
(:func:`leaffab.fabrication.stiffener.pet_geometry`) are both built on this one plan.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from shapely.geometry import Polygon

from leaffab.fabrication.comb import CombLayout, band_half_width_mm, comb_layout, tooth_zone
from leaffab.fabrication.frames import crease_frames
from leaffab.fabrication.gaps import layer_gap, thickness_gap_mm
from leaffab.fabrication.stack import layer_stack


@dataclass(frozen=True, eq=False)
class CreasePlan:
    design: object
    pattern: object
    frames: tuple
    stack: tuple
    ranges: object
    outline: Polygon
    faces: tuple
    gaps: dict          # crease -> layer name -> LayerGap
    toothed: dict       # crease -> layer name -> bool
    half_widths: dict   # crease -> band half-width (mm)
    layouts: dict       # crease -> CombLayout
    pet_keepout: dict   # crease -> distance (mm) a PET strip of another crease keeps from its line
    under_cut_mm: dict  # crease -> half-width of the cut of the paper layer the PET lies on

    def range_rad(self, crease: int) -> tuple[float, float]:
        """(valley, mountain) fold range of ``crease`` including the fold margin; 0 for a side it
        never folds."""
        margin = math.radians(self.design.fabrication.fold_margin_deg)
        v, m = float(self.ranges.valley_max_rad[crease]), float(self.ranges.mountain_max_rad[crease])
        return (v + margin if v > 0 else 0.0), (m + margin if m > 0 else 0.0)


def pet_layer(stack):
    """The stiffener (PET) layer of ``stack``, or None."""
    return next((s for s in stack if s.role == "stiffener"), None)


def under_pet_layer(stack):
    """The panel layer the PET lies on: the nearest panel layer below it."""
    pet = pet_layer(stack)
    panels = [s for s in stack if s.role == "panel"]
    if pet is None:
        return panels[-1]
    below = [s for s in panels if s.index < pet.index]
    return below[-1] if below else min(panels, key=lambda s: abs(s.index - pet.index))


def crease_plan(design, pattern, ranges, *, plain=frozenset()) -> CreasePlan:
    """The plan of the leaf of ``design`` for the fold ranges ``ranges`` (a
    :class:`~leaffab.fabrication.motion.FoldRanges` in crease order); see :func:`plan_creases`."""
    return plan_creases(design, crease_frames(pattern), tuple(pattern.panel_polygons()), ranges, plain=plain,
                        pattern=pattern)


def plan_creases(design, frames, faces, ranges, *, plain=frozenset(), pattern=None) -> CreasePlan:
    """The plan of the creases ``frames`` between the panels ``faces`` (face indices as the frames'
    ``left_face`` / ``right_face``), folding over ``ranges``: the per-crease rules of docs/model.md
    §8 for the leaf (every crease of its pattern) and for a test coupon (one crease between two
    flaps) alike. Creases in ``plain`` get no teeth (a PET crease whose teeth leave its strip no
    bond: the strip bonded on both sides holds the two panels in register there)."""
    from shapely import union_all

    fab = design.fabrication
    comb = fab.comb
    frames = tuple(frames)
    stack = layer_stack(design)
    margin = math.radians(fab.fold_margin_deg)
    panel_layers = [s for s in stack if s.role == "panel"]
    faces = tuple(faces)
    outline = union_all(faces)
    if not isinstance(outline, Polygon):
        raise AssertionError("the outline of the panels is not one polygon")

    gaps, combed_width, plain_width = {}, {}, {}
    for f in frames:
        gaps[f.crease] = {
            s.name: layer_gap(crease=f.label, layer=s, valley_max_rad=float(ranges.valley_max_rad[f.crease]),
                              mountain_max_rad=float(ranges.mountain_max_rad[f.crease]), margin_rad=margin,
                              clearance_mm=comb.side_clearance_mm)
            for s in panel_layers
        }
        g = {k: lg.gap_mm for k, lg in gaps[f.crease].items()}
        outside = {k: lg.side is None for k, lg in gaps[f.crease].items()}
        combed_width[f.crease] = band_half_width_mm(g, outside, comb.tooth_depth_mm)
        plain_width[f.crease] = band_half_width_mm(g, {k: False for k in g}, comb.tooth_depth_mm)

    # Tooth zones against the neighbours' widest (toothed) bands, so a crease that then has no
    # teeth only frees room for the others.
    layouts, toothed, half_widths = {}, {}, {}
    bands = {o.crease: o.rect(0.0, o.length_mm, -combed_width[o.crease], combed_width[o.crease]) for o in frames}
    for f in frames:
        outside = [k for k, lg in gaps[f.crease].items() if lg.side is None]
        lay = CombLayout((), (0.0, f.length_mm))
        if outside and f.crease not in plain:
            others = [(o, combed_width[o.crease]) for o in frames if o.crease != f.crease]
            zone = tooth_zone(f, combed_width[f.crease], others, outline, clearance_mm=comb.side_clearance_mm,
                              bands=[bands[o.crease] for o, _ in others])
            lay = comb_layout(f, zone, pitch_mm=comb.tooth_pitch_mm)
        layouts[f.crease] = lay
        toothed[f.crease] = {k: (lg.side is None and lay.n_columns > 0) for k, lg in gaps[f.crease].items()}
        half_widths[f.crease] = combed_width[f.crease] if lay.n_columns > 0 else plain_width[f.crease]

    keep, under_cut = pet_keepouts(design, stack, frames, gaps, toothed, ranges)
    return CreasePlan(design, pattern, frames, stack, ranges, outline, faces, gaps, toothed, half_widths,
                      layouts, keep, under_cut)


def pet_keepouts(design, stack, frames, gaps, toothed, ranges) -> tuple[dict, dict]:
    """(crease -> distance a PET strip of another crease keeps from its line, crease -> half-width
    of the cut of the paper layer the PET lies on): the PET clearance, that cut (so the strip hangs
    over no bare nylon) and, for a PET layer on the inside of the crease's fold, the thickness rule
    at the crease's largest fold plus the margin (docs/model.md §8)."""
    comb = design.fabrication.comb
    margin = math.radians(design.fabrication.fold_margin_deg)
    pet = pet_layer(stack)
    under = under_pet_layer(stack)
    keep, under_cut = {}, {}
    for f in frames:
        lg = gaps[f.crease][under.name]
        cut_half = comb.tooth_depth_mm + lg.gap_mm if toothed[f.crease][under.name] else lg.gap_mm / 2
        under_cut[f.crease] = cut_half
        r = max(design.pet.clearance_mm, cut_half)
        if pet is not None:
            for side, rho in zip(("valley", "mountain"), _ranges_with_margin(ranges, f.crease, margin)):
                t = pet.inside_distance_mm(side)
                if t is not None and rho > 0:
                    # a PET strip on the inside of this crease's fold obeys its thickness rule
                    r = max(r, thickness_gap_mm(t, rho) / 2)
        keep[f.crease] = r
    return keep, under_cut


def _ranges_with_margin(ranges, crease: int, margin: float) -> tuple[float, float]:
    v, m = float(ranges.valley_max_rad[crease]), float(ranges.mountain_max_rad[crease])
    return (v + margin if v > 0 else 0.0), (m + margin if m > 0 else 0.0)


def plan_with_covers(design, frames, faces, ranges, *, plain=frozenset(), pattern=None) -> tuple[CreasePlan, dict]:
    """The plan of :func:`plan_creases` and its PET covers (crease -> :class:`~.stiffener.PetCover`).

    Teeth compete with the PET's bond for the room beside its crease: where a toothed PET crease
    leaves its strip no bond on both sides, every crease of that role goes without teeth (the
    strip registers it) and the plan is made again (docs/model.md §8). Raises the
    :class:`~.refusal.Refusal` of :func:`~.stiffener.pet_covers` when a plain crease leaves no bond
    either.
    """
    from leaffab.fabrication.refusal import Refusal
    from leaffab.fabrication.stiffener import pet_covers

    plain = frozenset(plain)
    while True:
        plan = plan_creases(design, frames, faces, ranges, plain=plain, pattern=pattern)
        try:
            return plan, pet_covers(plan)
        except Refusal as exc:
            crease = getattr(exc, "crease", None)
            if crease is None or crease in plain or plan.layouts[crease].n_columns == 0:
                raise
            plain = plain | {f.crease for f in plan.frames if f.role == plan.frames[crease].role}


def leaf_plan_with_covers(design, pattern, ranges) -> tuple[CreasePlan, dict]:
    """:func:`plan_with_covers` for every crease of the leaf's ``pattern``."""
    return plan_with_covers(design, crease_frames(pattern), tuple(pattern.panel_polygons()), ranges, pattern=pattern)
