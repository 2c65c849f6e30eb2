"""Single-crease test coupons for the calibration fixture of docs/model.md §7.

Each coupon is the crease of one role of the design (default: the boundary crease, the one the PET
stiffens) as the leaf has it: planned by the leaf's own per-crease rules
(:func:`~leaffab.fabrication.plan.plan_with_covers`, on a one-crease part, :func:`coupon_plan`) at
the largest fold that crease role reaches on the leaf as cut (:attr:`leaffab.asbuilt.AsBuilt.plan`),
and built by the leaf's own layer builder (:func:`~leaffab.fabrication.laminate.crease_laminate`):
each paper layer's gap by the thickness rule of section 8, comb teeth only on the layers outside
the fold, a straight set-back ``t tan(rho_max/2)`` on the layers inside it, the adhesive kept out of
the crease band, the nylon hinge, the PET strip where :func:`~leaffab.fabrication.stiffener.pet_covers`
finds it bonded on both sides (on a coupon both crease ends are free edges, so the covered length l
is the width less the adhesive inset at each), perforated by the section 6 rule
(``m = floor(l / (c + g))`` cuts, block centred) for one bridge length g per coupon, bonded by its
own adhesive (two pieces outside the band) and held in its sheet by tabs (:mod:`.carrier`). The
flaps are ``flap_length_mm`` long on each side of the crease. The coupon set is the union of the
coupons' laminates (:class:`~leaffab.fabrication.laminate.Laminate`).

The pieces then get the leaf's geometry hygiene, kerf compensation and checks (collision sweep,
bond, kerf, sheet), so that a change of how creases are built reaches the coupons too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from shapely.geometry import box

from leaffab.pattern.perforation import Perforation, perforate_span
from leaffab.errors import LeaffabError, naming_design_file
from leaffab.fabrication.frames import CreaseFrame
from leaffab.fabrication.stiffener import pet_strips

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
    layers: tuple  # laminate.LayerCut, compensated
    labels: tuple  # (insert, text) per coupon
    has_pet: bool = True
    plans: tuple = ()  # plan.CreasePlan of each coupon's crease (crease 0)


@dataclass(frozen=True)
class _FabView:
    """The three attributes :func:`leaffab.fabrication.layout.layer_drawing` reads of a fabrication."""

    design: object
    marks: object
    kerf_mm: float


def fabricate_coupons(design, leaf, *, gaps_mm: tuple[float, ...], role: str = "boundary",
                      width_mm: float | None = None, flap_length_mm: float | None = None,
                      kerf_mm: float | None = None, covers: dict | None = None) -> CouponSet:
    """Coupons of crease role ``role`` for every bridge length in ``gaps_mm``; ``leaf`` is the
    leaf's crease plan as cut (:attr:`leaffab.asbuilt.AsBuilt.plan`), whose fold ranges and teeth
    the coupons take, ``covers`` its PET covers (:attr:`leaffab.asbuilt.AsBuilt.covers`), from which
    the default width comes when ``width_mm`` is None
    (:func:`~leaffab.fabrication.coupon_docs.default_width_mm`)."""
    with naming_design_file(design):
        return _fabricate(design, leaf, gaps_mm=gaps_mm, role=role, width_mm=width_mm, flap_length_mm=flap_length_mm,
                          kerf_mm=kerf_mm, covers=covers)


def _fabricate(design, leaf, *, gaps_mm, role, width_mm, flap_length_mm, kerf_mm, covers) -> CouponSet:
    from functools import reduce
    from operator import or_

    from leaffab.fabrication.collision import pet_adhesive_names
    from leaffab.fabrication.finish import finish_layers
    from leaffab.fabrication.kerf import check_features, kerf_for
    from leaffab.fabrication.laminate import PartNames, check_sections, crease_laminate
    from leaffab.fabrication.marks import check_sheet, marks_for

    cal = design.calibration
    a = flap_length_mm if flap_length_mm is not None else (cal.flap_length_mm if cal is not None else None)
    if a is None:
        raise LeaffabError("the coupon needs its flap length: give --flap-length, or [calibration] flap_length_mm")
    # The leaf's own plan: its fold ranges (from the springs with the PET covered lengths) and
    # whether its creases of this role got teeth.
    leaf_frames = [f for f in leaf.frames if f.role == role]
    if not leaf_frames:
        roles = sorted({f.role for f in leaf.frames})
        raise LeaffabError(f"--crease {role}: the design has no crease of that role (roles: {', '.join(roles)})")
    # [calibration] width_mm is the effective width a calibration divides by (docs/model.md §7), not the
    # coupon's own width: by default the coupon is as wide as the leaf's crease of this role is covered
    if width_mm is None:
        from leaffab.fabrication.coupon_docs import default_width_mm

        if covers is None:
            raise TypeError("fabricate_coupons: the default width needs the leaf's covers (covers=AsBuilt.covers)")
        w = default_width_mm(design, role, leaf=leaf, covers=covers)[0]
    else:
        w = width_mm
    for flag, v in (("--width", w), ("--flap-length", a)):
        if not (math.isfinite(v) and 1.0 <= v <= 1000.0):
            raise LeaffabError(f"{flag} {v:g}: a coupon dimension must be 1 to 1000 mm")
    if not gaps_mm:
        raise LeaffabError("--gaps: give at least one bridge length (mm)")
    for g in gaps_mm:
        if not (math.isfinite(g) and g > 0):
            raise LeaffabError(f"--gaps {g:g}: a bridge length must be > 0 mm")

    fab = design.fabrication
    kerf = kerf_for(design, kerf_mm)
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
        plan, covers = coupon_plan(design, frame, faces, valley, mountain, combed=combed_on_leaf)
        if has_pet:
            perf = perforate_span(float(w), covers[0].span, cut_length_mm=design.pet.cut_length_mm,
                                  gap_mm=float(g), name=frame.label)
            strips.append(pet_strips(plan, covers, {0: perf}))
        else:  # nylon only: nothing perforated, the whole width bends
            perf = Perforation(float(w), (0.0, float(w)), ())
            strips.append(())
        plans.append(plan)
        perforations.append(perf)
        labels.append(((x0, -a - LABEL_GAP_MM - 3.5), f"g {g:g} mm: {perf.n_cuts} cuts" if has_pet else "no PET"))

    first = plans[0]
    gaps = {k: lg.gap_mm for k, lg in first.gaps[0].items()}
    check_features(kerf, comb=fab.comb, gaps={(label, k): v for k, v in gaps.items()},
                   pet=replace(design.pet, gap_mm=float(min(gaps_mm))), has_cuts=any(p.n_cuts for p in perforations))
    for plan in plans:
        check_sections(plan)

    # Each coupon is built by the leaf's own layer builder; the set is their union.
    parts = []
    for k, (plan, st) in enumerate(zip(plans, strips)):
        half = plan.half_widths[0]
        names = PartNames((f"coupon {k + 1} upper flap", f"coupon {k + 1} lower flap"), hinge=f"coupon {k + 1} hinge",
                          strip=lambda _st, k=k: f"PET strip on coupon {k + 1}",
                          strip_glue=lambda _st, side, k=k: f"adhesive of the PET strip on coupon {k + 1}, {side} side")
        # both ends are free edges: the cut runs out past them
        parts.append(crease_laminate(plan, st, extend={0: (half + 2.0, half + 2.0)}, names=names))
    nominal = list(reduce(or_, parts).with_carrier().layers)

    bounds = (0.0, -a - LABEL_GAP_MM - 5.0, len(gaps_mm) * (w + SPACING_MM) - SPACING_MM, a)
    longest = max((_layer_label(design, s, kerf, role) for s in stack), key=len)
    from leaffab.fabrication.coupon_docs import frame_label

    marks = marks_for(bounds, frame_label(longest), hole_diameter_mm=fab.pin_diameter_mm + fab.pin_clearance_mm)
    check_sheet(marks, fab.sheet_mm)
    pet_glue = pet_adhesive_names(stack)

    def same_coupon(i, j):
        return plans[i // 2].frames[0].label if i // 2 == j // 2 else None

    def between(lc):
        per_flap = lc.layer.role == "panel" or (lc.layer.role == "adhesive" and lc.layer.name not in pet_glue)
        return same_coupon if per_flap else None

    _, layers = finish_layers(nominal, kerf_mm=kerf, between=between)  # exactly as the leaf's layers
    return CouponSet(design, role, float(w), float(a), tuple(float(g) for g in gaps_mm), tuple(perforations), gaps,
                     math.degrees(valley), math.degrees(mountain), marks, kerf, tuple(layers), tuple(labels), has_pet,
                     tuple(plans))


def coupon_plan(design, frame, faces, valley_rad: float, mountain_rad: float, *, combed: bool = True):
    """(plan, PET covers) of one crease ``frame`` between two flaps ``faces`` (left, right), folding
    to ``valley_rad`` / ``mountain_rad`` (without the margin): the leaf's own per-crease rules
    (:func:`~leaffab.fabrication.plan.plan_with_covers`, docs/model.md §8) on a one-crease part, teeth
    only if ``combed`` (the leaf's creases of this role have them) and two columns fit, giving way to
    a plain crease where they leave the PET no bond, as on the leaf. Both crease ends are free
    edges, so nothing but the flaps bounds the tooth zone."""
    from leaffab.fabrication.motion import FoldRanges
    from leaffab.fabrication.plan import plan_with_covers

    ranges = FoldRanges(0.0, 0.0, np.array([valley_rad]), np.array([mountain_rad]))
    return plan_with_covers(design, (frame,), faces, ranges, plain=frozenset() if combed else frozenset({0}))


def _layer_label(design, layer, kerf_mm: float, role: str) -> str:
    s = layer.spec
    return f"{s.name} - {s.material} - {s.thickness_mm:g} mm - {design.name} {role} coupons - kerf {kerf_mm:g} mm"


def coupon_outputs(cs: CouponSet, *, spring: tuple, formats=("dxf", "svg"), initial_angle_deg: float | None = None,
                   width_source: str = "as given", merged=()) -> dict[str, bytes]:
    """File name -> contents: ``<layer>.<fmt>`` for every layer (the conventions of ``leaffab cut``:
    REGISTRATION, ENGRAVE, CUT, LINER and FRAME layers, 10 mm scale square), ``manifest.json``,
    ``assembly.md`` and ``instructions.md`` (:mod:`leaffab.fabrication.coupon_docs`). ``spring`` is
    the design's spring of the coupon's role (:func:`leaffab.energy.springs.role_spring`), from which
    the instructions size the load."""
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
                                                               spring=spring, merged=merged).encode()
    out["manifest.json"] = coupon_docs.manifest_json(cs, formats=formats, initial_angle_deg=rho0,
                                                     width_source=width_source, spring=spring, merged=merged).encode()
    out["assembly.md"] = coupon_docs.assembly_markdown(cs).encode()
    return out


def _initial_angle(cs: CouponSet, initial_angle_deg: float | None) -> float:
    cal = cs.design.calibration
    return initial_angle_deg if initial_angle_deg is not None else (
        cal.initial_angle_deg if cal is not None and cal.initial_angle_deg is not None else 100.0)


def teeth_text(cs: CouponSet) -> str:
    plan = cs.plans[0]
    toothed = [k for k, v in plan.toothed[0].items() if v]
    plain = [k for k, v in plan.toothed[0].items() if not v]
    if not toothed:
        return f"no comb teeth: every paper layer set back straight ({', '.join(plain)})"
    return (f"comb teeth on {', '.join(toothed)} (outside the fold)"
            + (f", a straight set-back on {', '.join(plain)} (inside it)" if plain else ""))


def instructions_markdown(cs: CouponSet, *, spring: tuple, initial_angle_deg: float | None = None,
                          width_source: str = "as given", merged=()) -> str:
    """How to make and test the coupons, and the ``leaffab calibrate`` command for each (see
    :func:`leaffab.fabrication.coupon_docs.instructions_markdown`)."""
    from leaffab.fabrication.coupon_docs import instructions_markdown as _instructions

    return _instructions(cs, initial_angle_deg=_initial_angle(cs, initial_angle_deg), width_source=width_source,
                         spring=spring, merged=merged)
