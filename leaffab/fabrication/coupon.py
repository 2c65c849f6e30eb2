"""Single-crease test coupons for the calibration fixture of docs/model.md §7.

Each coupon is the crease of one role of the design (default: the boundary crease, the one the PET
stiffens), built as :mod:`leaffab.fabrication.cutset` builds it on the leaf, from a single-crease
:class:`~leaffab.fabrication.plan.CreasePlan` (:func:`coupon_plan`) made by the per-crease rules of
:func:`~leaffab.fabrication.plan.crease_plan` at the largest fold that crease role reaches on the
leaf (the leaf's own :func:`~leaffab.fabrication.plan.laminate_plan`): each paper layer's gap by the
thickness rule of section 8, comb teeth only on the layers outside the fold, a straight set-back
``t tan(rho_max/2)`` on the layers inside it, the adhesive kept out of the crease band, the nylon
hinge, the PET strip where :func:`~leaffab.fabrication.stiffener.pet_covers` finds it bonded on
both sides (on a coupon both crease ends are free edges, so the covered length l is the width less
the adhesive inset at each), perforated by the section 6 rule (``m = floor(l / (c + g))`` cuts,
block centred) for one bridge length g per coupon, bonded by its own adhesive (two pieces outside
the band) and held in its sheet by tabs (:mod:`.carrier`). The flaps are ``flap_length_mm`` long on
each side of the crease.

The pieces then get the leaf's geometry hygiene, kerf compensation and checks (collision sweep,
bond, kerf, sheet), so that a change of how creases are built reaches the coupons too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from shapely.geometry import box

from leaffab.energy.perforation import Perforation, perforate_span
from leaffab.errors import LeaffabError, naming_design_file
from leaffab.fabrication.adhesive import adhesive_pieces, liner_layers, liner_strips
from leaffab.fabrication.comb import crease_cut
from leaffab.fabrication.frames import CreaseFrame
from leaffab.fabrication.hinge import hinge_pieces
from leaffab.fabrication.panels import panel_pieces
from leaffab.fabrication.stiffener import check_bond, pet_strips

SPACING_MM = 12.0
"""Distance between neighbouring coupons on the sheet (room for the kerf and the crease cut's run-out)."""
LABEL_GAP_MM = 3.0


@dataclass(frozen=True, eq=False)
class CouponSet:
    """What :func:`fabricate_coupons` computed: per-layer cuts (kerf-compensated), the perforation of
    each coupon, and the fixture values the instructions use."""

    design: object
    role: str
    width_mm: float
    flap_length_mm: float
    gaps_mm: tuple[float, ...]
    perforations: tuple
    layer_gaps_mm: dict
    valley_max_deg: float
    mountain_max_deg: float
    marks: object
    kerf_mm: float
    layers: tuple  # cutset.LayerCut, compensated
    labels: tuple  # (insert, text) per coupon
    has_pet: bool = True
    plans: tuple = ()  # plan.CreasePlan of each coupon's crease (crease 0)


@dataclass(frozen=True)
class _FabView:
    """The three attributes :func:`leaffab.fabrication.layout.layer_drawing` reads of a fabrication."""

    design: object
    marks: object
    kerf_mm: float


def fabricate_coupons(design, *, gaps_mm: tuple[float, ...], role: str = "boundary", width_mm: float | None = None,
                      flap_length_mm: float | None = None, kerf_mm: float | None = None) -> CouponSet:
    """Coupons of crease role ``role`` for every bridge length in ``gaps_mm``."""
    with naming_design_file(design):
        return _fabricate(design, gaps_mm=gaps_mm, role=role, width_mm=width_mm, flap_length_mm=flap_length_mm,
                          kerf_mm=kerf_mm)


def _fabricate(design, *, gaps_mm, role, width_mm, flap_length_mm, kerf_mm) -> CouponSet:
    from leaffab.fabrication.carrier import carrier_for
    from leaffab.fabrication.collision import check_crease, pet_adhesive_names
    from leaffab.fabrication.cutset import LayerCut
    from leaffab.fabrication.finish import finish_layers
    from leaffab.fabrication.kerf import check_features, kerf_for
    from leaffab.fabrication.marks import check_sheet, marks_for
    from leaffab.fabrication.plan import laminate_plan
    from leaffab.pattern import pattern_for

    cal = design.calibration
    a = flap_length_mm if flap_length_mm is not None else (cal.flap_length_mm if cal is not None else None)
    if a is None:
        raise LeaffabError("the coupon needs its flap length: give --flap-length, or [calibration] flap_length_mm")
    if width_mm is None and not any(f.role == role for f in laminate_plan(design, pattern_for(design)).plan.frames):
        roles = sorted({f.role for f in laminate_plan(design, pattern_for(design)).plan.frames})
        raise LeaffabError(f"--crease {role}: the design has no crease of that role (roles: {', '.join(roles)})")
    # [calibration] width_mm is the effective width a calibration divides by (docs/model.md §7), not the
    # coupon's own width: by default the coupon is as wide as the leaf's crease of this role is covered
    from leaffab.fabrication.coupon_docs import default_width_mm

    w = width_mm if width_mm is not None else default_width_mm(design, role)[0]
    for flag, v in (("--width", w), ("--flap-length", a)):
        if not (math.isfinite(v) and 1.0 <= v <= 1000.0):
            raise LeaffabError(f"{flag} {v:g}: a coupon dimension must be 1 to 1000 mm")
    if not gaps_mm:
        raise LeaffabError("--gaps: give at least one bridge length (mm)")
    for g in gaps_mm:
        if not (math.isfinite(g) and g > 0):
            raise LeaffabError(f"--gaps {g:g}: a bridge length must be > 0 mm")

    fab = design.fabrication
    comb = fab.comb
    kerf = kerf_for(design, kerf_mm)
    # The leaf's own plan: its fold ranges (from the springs with the PET covered lengths) and
    # whether its creases of this role got teeth.
    leaf = laminate_plan(design, pattern_for(design)).plan
    leaf_frames = [f for f in leaf.frames if f.role == role]
    if not leaf_frames:
        roles = sorted({f.role for f in leaf.frames})
        raise LeaffabError(f"--crease {role}: the design has no crease of that role (roles: {', '.join(roles)})")
    stack = leaf.stack
    valley = max(float(leaf.ranges.valley_max_rad[f.crease]) for f in leaf_frames)
    mountain = max(float(leaf.ranges.mountain_max_rad[f.crease]) for f in leaf_frames)
    combed_on_leaf = any(leaf.layouts[f.crease].n_columns > 0 for f in leaf_frames)
    has_pet = role in design.pet.creases and any(s.role == "stiffener" for s in stack)
    label = f"coupon {role}"

    plans, strips, perforations, labels = [], [], [], []
    for k, g in enumerate(gaps_mm):
        x0 = k * (w + SPACING_MM)
        frame = CreaseFrame(crease=0, edge=-1, label=f"{label} g {g:g} mm", role=role,
                            assignment=leaf_frames[0].assignment, vertices=(0, 1), origin=np.array([x0, 0.0]),
                            u=np.array([1.0, 0.0]), n=np.array([0.0, 1.0]), length_mm=float(w), left_face=0,
                            right_face=1)
        faces = (box(x0, 0.0, x0 + w, a), box(x0, -a, x0 + w, 0.0))
        plan, covers = _plan_and_covers(design, frame, faces, stack, valley, mountain, combed=combed_on_leaf,
                                        has_pet=has_pet)
        if has_pet:
            perf = perforate_span(float(w), covers[0].span, cut_length_mm=design.pet.cut_length_mm,
                                  gap_mm=float(g), name=frame.label)
            (strip,) = pet_strips(plan, covers, {0: perf})
            strips.append(strip)
        else:  # nylon only: nothing perforated, the whole width bends
            perf = Perforation(float(w), (0.0, float(w)), ())
        plans.append(plan)
        perforations.append(perf)
        labels.append(((x0, -a - LABEL_GAP_MM - 3.5), f"g {g:g} mm: {perf.n_cuts} cuts" if has_pet else "no PET"))

    first = plans[0]
    gaps = {k: lg.gap_mm for k, lg in first.gaps[0].items()}
    check_features(kerf, comb=comb, gaps={(label, k): v for k, v in gaps.items()},
                   pet=replace(design.pet, gap_mm=float(min(gaps_mm))), has_cuts=any(p.n_cuts for p in perforations))
    for plan in plans:
        _check_crease(plan, design, check_crease)

    liners = liner_layers(stack)
    pet_glue = pet_adhesive_names(stack)
    nominal = []
    for s in stack:
        pieces, names, lines, liner, waste, tabs = [], [], [], [], (), ()
        for k, plan in enumerate(plans):
            frame, half = plan.frames[0], plan.half_widths[0]
            ext = {0: (half + 2.0, half + 2.0)}  # both ends are free edges: the cut runs out past them
            flaps = (f"coupon {k + 1} upper flap", f"coupon {k + 1} lower flap")
            if s.role == "panel":
                cut = crease_cut(frame, plan.layouts[0], gap_mm=plan.gaps[0][s.name].gap_mm,
                                 depth_mm=comb.tooth_depth_mm, side_clearance_mm=comb.side_clearance_mm,
                                 extend_start_mm=ext[0][0], extend_end_mm=ext[0][1], teeth=plan.toothed[0][s.name])
                pieces += panel_pieces(s.name, plan.outline, list(plan.faces), [cut], names=flaps)
                names += flaps
            elif s.role == "adhesive" and s.name in pet_glue:
                st = strips[k] if has_pet else None
                if st is not None:
                    pieces += st.bonds
                    names += [f"adhesive of the PET strip on coupon {k + 1}, {side} side"
                              for side in ("left", "right")[:len(st.bonds)]]
            elif s.role == "adhesive":
                pieces += adhesive_pieces(s.name, list(plan.faces), plan.outline, plan.frames, plan.half_widths,
                                          inset_mm=fab.adhesive_inset_mm, extend=ext, names=flaps)
                names += [f"adhesive of {nm}" for nm in flaps]
                if s.name in liners:
                    liner += liner_strips(plan.frames, plan.half_widths, plan.outline,
                                          extra_mm=fab.adhesive_inset_mm, extend=ext)
            elif s.role == "hinge":
                pieces += hinge_pieces(plan.outline)
                names.append(f"coupon {k + 1} hinge")
        if s.role == "stiffener" and strips:
            carrier = carrier_for([st.strip for st in strips], [st.frame for st in strips], layer_name=s.name)
            pieces = [st.strip for st in strips]
            names = [f"PET strip on coupon {k + 1}" for k in range(len(strips))]
            lines = [c for st in strips for c in st.cuts]
            waste, tabs = carrier.waste, carrier.tabs
        nominal.append(LayerCut(s, tuple(pieces), tuple(names), tuple(lines), tuple(liner), tuple(waste),
                                tuple(tabs)))

    if has_pet:
        for lc in nominal:
            if lc.layer.role == "stiffener":
                bonded = min((p for p in nominal if p.layer.role == "panel"),
                             key=lambda p: abs(p.layer.index - lc.layer.index))
                for k, (plan, st) in enumerate(zip(plans, strips)):
                    check_bond([st], plan.frames, bonded.layer.name, bonded.pieces[2 * k:2 * k + 2], design.pet,
                               names=bonded.names[2 * k:2 * k + 2])

    bounds = (0.0, -a - LABEL_GAP_MM - 5.0, len(gaps_mm) * (w + SPACING_MM) - SPACING_MM, a)
    longest = max((_layer_label(design, s, kerf, role) for s in stack), key=len)
    from leaffab.fabrication.coupon_docs import frame_label

    marks = marks_for(bounds, frame_label(longest), hole_diameter_mm=fab.pin_diameter_mm + fab.pin_clearance_mm)
    check_sheet(marks, fab.sheet_mm)

    def same_coupon(i, j):
        return plans[i // 2].frames[0].label if i // 2 == j // 2 else None

    def between(lc):
        per_flap = lc.layer.role == "panel" or (lc.layer.role == "adhesive" and lc.layer.name not in pet_glue)
        return same_coupon if per_flap else None

    _, layers = finish_layers(nominal, kerf_mm=kerf, between=between)  # exactly as the leaf's layers
    return CouponSet(design, role, float(w), float(a), tuple(float(g) for g in gaps_mm), tuple(perforations), gaps,
                     math.degrees(valley), math.degrees(mountain), marks, kerf, tuple(layers), tuple(labels), has_pet,
                     tuple(plans))


def _check_crease(plan, design, check_crease) -> None:
    """The leaf's cross-section sweep (cutset._fabricate) of the coupon's crease."""
    fab = design.fabrication
    v_range, m_range = plan.range_rad(0)
    carries = plan.frames[0].role in design.pet.creases
    adhesive_edge = plan.half_widths[0] + fab.adhesive_inset_mm
    check_crease(label=plan.frames[0].label, layers=plan.stack, gaps={k: lg.gap_mm for k, lg in plan.gaps[0].items()},
                 depth_mm=fab.comb.tooth_depth_mm, adhesive_edge_mm=adhesive_edge, valley_rad=v_range,
                 mountain_rad=m_range, toothed=plan.toothed[0],
                 pet_edge_mm=adhesive_edge if carries else plan.pet_keepout[0], carries_pet=carries)


def _plan_and_covers(design, frame, faces, stack, valley_rad, mountain_rad, *, combed: bool, has_pet: bool):
    """The single-crease plan and its PET cover; like :func:`~leaffab.fabrication.plan.laminate_plan`,
    a comb that leaves the strip no bond on both sides gives way to a plain crease."""
    from leaffab.fabrication.refusal import Refusal
    from leaffab.fabrication.stiffener import pet_covers

    plan = coupon_plan(design, frame, faces, stack, valley_rad, mountain_rad, combed=combed)
    if not has_pet:
        return plan, {}
    try:
        return plan, pet_covers(plan)
    except Refusal as exc:
        if getattr(exc, "crease", None) != 0 or plan.layouts[0].n_columns == 0:
            raise
    plan = coupon_plan(design, frame, faces, stack, valley_rad, mountain_rad, combed=False)
    return plan, pet_covers(plan)


def coupon_plan(design, frame, faces, stack, valley_rad: float, mountain_rad: float, *, combed: bool = True):
    """A :class:`~leaffab.fabrication.plan.CreasePlan` of one crease ``frame`` between two flaps
    ``faces`` (left, right), folding to ``valley_rad`` / ``mountain_rad`` (without the margin), by the
    per-crease rules of :func:`~leaffab.fabrication.plan.crease_plan` (docs/model.md §8): each
    paper layer's gap by the thickness rule, teeth only on the layers outside the fold (if
    ``combed`` and two columns fit), the band, the PET keep-out. Both crease ends are free edges, so
    nothing but the flaps bounds the tooth zone."""
    from shapely import union_all

    from leaffab.fabrication.comb import CombLayout, band_half_width_mm, comb_layout, tooth_zone
    from leaffab.fabrication.gaps import layer_gap, thickness_gap_mm
    from leaffab.fabrication.motion import FoldRanges
    from leaffab.fabrication.plan import CreasePlan, _pet_layer, _under_pet

    fab = design.fabrication
    comb = fab.comb
    margin = math.radians(fab.fold_margin_deg)
    outline = union_all(list(faces))
    lgs = {s.name: layer_gap(crease=frame.label, layer=s, valley_max_rad=valley_rad, mountain_max_rad=mountain_rad,
                             margin_rad=margin, clearance_mm=comb.side_clearance_mm)
           for s in stack if s.role == "panel"}
    g = {k: lg.gap_mm for k, lg in lgs.items()}
    outside = {k: lg.side is None for k, lg in lgs.items()}
    combed_width = band_half_width_mm(g, outside, comb.tooth_depth_mm)
    plain_width = band_half_width_mm(g, {k: False for k in g}, comb.tooth_depth_mm)
    lay = CombLayout((), (0.0, frame.length_mm))
    if any(outside.values()) and combed:
        zone = tooth_zone(frame, combed_width, [], outline, clearance_mm=comb.side_clearance_mm)
        lay = comb_layout(frame, zone, pitch_mm=comb.tooth_pitch_mm)
    toothed = {k: outside[k] and lay.n_columns > 0 for k in lgs}
    half = combed_width if lay.n_columns > 0 else plain_width
    under = _under_pet(stack)
    cut_half = comb.tooth_depth_mm + g[under.name] if toothed[under.name] else g[under.name] / 2
    keep = max(design.pet.clearance_mm, cut_half)
    pet = _pet_layer(stack)
    for side, rho in (("valley", valley_rad), ("mountain", mountain_rad)):
        t = pet.inside_distance_mm(side) if pet is not None else None
        if t is not None and rho > 0:
            keep = max(keep, thickness_gap_mm(t, rho + margin) / 2)
    ranges = FoldRanges(0.0, 0.0, np.array([valley_rad]), np.array([mountain_rad]))
    return CreasePlan(design, None, None, (frame,), tuple(stack), ranges, outline, tuple(faces), {0: lgs},
                      {0: toothed}, {0: half}, {0: lay}, {0: keep}, {0: cut_half})


def _layer_label(design, layer, kerf_mm: float, role: str) -> str:
    s = layer.spec
    return f"{s.name} - {s.material} - {s.thickness_mm:g} mm - {design.name} {role} coupons - kerf {kerf_mm:g} mm"


def coupon_outputs(cs: CouponSet, *, formats=("dxf", "svg"), initial_angle_deg: float | None = None,
                   width_source: str = "as given", merged=()) -> dict[str, bytes]:
    """File name -> contents: ``<layer>.<fmt>`` for every layer (the conventions of ``leaffab cut``:
    REGISTRATION, ENGRAVE, CUT, LINER and FRAME layers, 10 mm scale square), ``manifest.json``,
    ``assembly.md`` and ``instructions.md`` (:mod:`leaffab.fabrication.coupon_docs`)."""
    from leaffab.fabrication import coupon_docs
    from leaffab.fabrication.layout import layer_drawing
    from leaffab.writers import get_writer

    rho0 = _initial_angle(cs, initial_angle_deg)
    view = _FabView(cs.design, cs.marks, cs.kerf_mm)
    labels = coupon_docs.coupon_labels(cs)
    out: dict[str, bytes] = {}
    for lc in cs.layers:
        drawing = layer_drawing(view, lc, label=_layer_label(cs.design, lc.layer, cs.kerf_mm, cs.role))
        layers = list(drawing.layers)
        i = next(j for j, dl in enumerate(layers) if dl.name == "ENGRAVE")
        layers[i] = replace(layers[i], entities=layers[i].entities + labels)
        drawing = replace(drawing, layers=tuple(layers))
        for fmt in formats:
            out[f"{lc.layer.name}.{fmt}"] = get_writer(fmt)(drawing)
    out["instructions.md"] = coupon_docs.instructions_markdown(cs, initial_angle_deg=rho0, width_source=width_source,
                                                               merged=merged).encode()
    out["manifest.json"] = coupon_docs.manifest_json(cs, formats=formats, initial_angle_deg=rho0,
                                                     width_source=width_source, merged=merged).encode()
    out["assembly.md"] = coupon_docs.assembly_markdown(cs).encode()
    return out


def _initial_angle(cs: CouponSet, initial_angle_deg: float | None) -> float:
    cal = cs.design.calibration
    return initial_angle_deg if initial_angle_deg is not None else (
        cal.initial_angle_deg if cal is not None and cal.initial_angle_deg is not None else 100.0)


def _teeth_text(cs: CouponSet) -> str:
    plan = cs.plans[0]
    toothed = [k for k, v in plan.toothed[0].items() if v]
    plain = [k for k, v in plan.toothed[0].items() if not v]
    if not toothed:
        return f"no comb teeth: every paper layer set back straight ({', '.join(plain)})"
    return (f"comb teeth on {', '.join(toothed)} (outside the fold)"
            + (f", a straight set-back on {', '.join(plain)} (inside it)" if plain else ""))


def instructions_markdown(cs: CouponSet, *, initial_angle_deg: float | None = None, width_source: str = "as given",
                          merged=()) -> str:
    """How to make and test the coupons, and the ``leaffab calibrate`` command for each (see
    :func:`leaffab.fabrication.coupon_docs.instructions_markdown`)."""
    from leaffab.fabrication.coupon_docs import instructions_markdown as _instructions

    return _instructions(cs, initial_angle_deg=_initial_angle(cs, initial_angle_deg), width_source=width_source,
                         merged=merged)
