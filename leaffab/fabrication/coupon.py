"""Single-crease test coupons for the calibration fixture of DESIGN-NOTES section 7.

Each coupon is the crease of one role of the design (default: the boundary crease, the one the PET
stiffens), built exactly as :mod:`leaffab.fabrication.cutset` builds it on the leaf: the same layer
stack, each panel layer's gap from the thickness rule of section 8 at the largest fold angle that
crease role reaches in the designed motion, the comb of :mod:`.comb`, the adhesive kept out of the
crease band, the nylon hinge, and the PET strip perforated by the section 6 rule
(``m = floor(l / (c + g))`` cuts, block centred) for one bridge length g per coupon. Here the covered
length l is the whole sample width: a coupon's crease ends at free edges, where the rule stops 0 mm
short. The flaps are ``flap_length_mm`` long on each side of the crease.

This module only calls the fabrication package's functions (layer_gap, the comb builders, the
perforation rule, pet_strips, the kerf and drawing helpers); it adds no geometry rule of its own, so
that a change of how creases are built reaches the coupons too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from shapely.geometry import box

from leaffab.errors import LeaffabError, naming_design_file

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
    from leaffab.energy.perforation import perforate
    from leaffab.energy.springs import springs_for
    from leaffab.fabrication.adhesive import adhesive_pieces, liner_layers
    from leaffab.fabrication.comb import band_half_width_mm, comb_layout, crease_cut, tooth_zone
    from leaffab.fabrication.cutset import LayerCut
    from leaffab.fabrication.frames import CreaseFrame, crease_frames
    from leaffab.fabrication.gaps import layer_gap
    from leaffab.fabrication.hinge import hinge_pieces
    from leaffab.fabrication.kerf import check_features, check_pieces, offset_polygon, shorten_line, snap
    from leaffab.fabrication.marks import check_sheet, marks_for
    from leaffab.fabrication.motion import fold_ranges
    from leaffab.fabrication.panels import panel_pieces
    from leaffab.fabrication.stack import layer_stack
    from leaffab.fabrication.stiffener import pet_strips
    from leaffab.pattern import pattern_for

    cal = design.calibration
    w = width_mm if width_mm is not None else (cal.width_mm if cal is not None else None)
    a = flap_length_mm if flap_length_mm is not None else (cal.flap_length_mm if cal is not None else None)
    if w is None or a is None:
        raise LeaffabError("the coupon needs its width and flap length: give --width and --flap-length, or "
                           "[calibration] width_mm and flap_length_mm")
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
    kerf = fab.kerf_mm if kerf_mm is None else float(kerf_mm)
    if not (kerf >= 0 and math.isfinite(kerf)):
        raise LeaffabError(f"--kerf {kerf_mm}: expected a kerf width >= 0 mm")
    pattern = pattern_for(design)
    springs = springs_for(design, pattern)
    leaf_frames = [f for f in crease_frames(pattern, springs) if f.role == role]
    if not leaf_frames:
        roles = sorted({f.role for f in crease_frames(pattern, springs)})
        raise LeaffabError(f"--crease {role}: the design has no crease of that role (roles: {', '.join(roles)})")
    stack = layer_stack(design)
    ranges = fold_ranges(design, springs)
    margin = math.radians(fab.fold_margin_deg)
    valley = max(float(ranges.valley_max_rad[f.crease]) for f in leaf_frames)
    mountain = max(float(ranges.mountain_max_rad[f.crease]) for f in leaf_frames)
    label = f"coupon {role}"
    panel_layers = [s for s in stack if s.role == "panel"]
    gaps = {s.name: layer_gap(crease=label, layer=s, valley_max_rad=valley, mountain_max_rad=mountain,
                              margin_rad=margin, clearance_mm=comb.side_clearance_mm).gap_mm for s in panel_layers}
    half = band_half_width_mm(gaps, comb.tooth_depth_mm)
    has_pet = role in design.pet.creases and any(s.role == "stiffener" for s in stack)
    check_features(kerf, comb=comb, gaps={(label, k): g for k, g in gaps.items()}, pet=design.pet, has_cuts=has_pet)

    liners = liner_layers(stack)
    per_layer: dict[str, list] = {s.name: [[], [], [], []] for s in stack}  # pieces, names, lines, liner
    perforations, labels = [], []
    for k, g in enumerate(gaps_mm):
        x0 = k * (w + SPACING_MM)
        frame = CreaseFrame(crease=k, edge=-1, label=f"{label} g {g:g} mm", role=role, assignment="coupon",
                            vertices=(2 * k, 2 * k + 1), origin=np.array([x0, 0.0]), u=np.array([1.0, 0.0]),
                            n=np.array([0.0, 1.0]), length_mm=float(w), left_face=0, right_face=1)
        faces = [box(x0, 0.0, x0 + w, a), box(x0, -a, x0 + w, 0.0)]
        outline = box(x0, -a, x0 + w, a)
        zone = tooth_zone(frame, half, [], outline, clearance_mm=comb.side_clearance_mm)
        layout = comb_layout(frame, zone, pitch_mm=comb.tooth_pitch_mm)
        ext = (half + 2.0, half + 2.0)  # both ends are free edges: the cut runs out past them
        perf = perforate(float(w), stop_start_mm=0.0, stop_end_mm=0.0, cut_length_mm=design.pet.cut_length_mm,
                         gap_mm=float(g), name=frame.label)
        perforations.append(perf)
        strips = pet_strips([frame], {k: perf}, design.pet, outline) if has_pet else ()
        labels.append(((x0, -a - LABEL_GAP_MM - 3.5), f"g {g:g} mm: {perf.n_cuts} cuts" if has_pet else "no PET"))
        for s in stack:
            bucket = per_layer[s.name]
            if s.role == "panel":
                cut = crease_cut(frame, layout, gap_mm=gaps[s.name], depth_mm=comb.tooth_depth_mm,
                                 side_clearance_mm=comb.side_clearance_mm, extend_start_mm=ext[0], extend_end_mm=ext[1])
                pieces = panel_pieces(s.name, outline, faces, [cut])
                names = [f"coupon {k + 1} panel {i + 1}" for i in range(len(pieces))]
            elif s.role == "adhesive":
                pieces = adhesive_pieces(s.name, faces, outline, [frame], {k: half}, inset_mm=fab.adhesive_inset_mm,
                                         extend={k: ext})
                names = [f"coupon {k + 1} adhesive of panel {i + 1}" for i in range(len(pieces))]
                if s.name in liners:
                    from leaffab.fabrication.adhesive import liner_strips

                    bucket[3].extend(liner_strips([frame], {k: half}, outline, extra_mm=fab.adhesive_inset_mm / 2,
                                                  extend={k: ext}))
            elif s.role == "hinge":
                pieces, names = hinge_pieces(outline), [f"coupon {k + 1} hinge"]
            else:
                pieces = tuple(st.strip for st in strips)
                names = [f"coupon {k + 1} PET strip" for _ in pieces]
                bucket[2].extend(c for st in strips for c in st.cuts)
            bucket[0].extend(pieces)
            bucket[1].extend(names)

    bounds = (0.0, -a - LABEL_GAP_MM - 5.0, len(gaps_mm) * (w + SPACING_MM) - SPACING_MM, a)
    longest = max((_layer_label(design, s, kerf, role) for s in stack), key=len)
    marks = marks_for(bounds, longest)
    check_sheet(marks, fab.sheet_mm)
    h = kerf / 2
    layers = []
    for s in stack:
        pieces, names, lines, liner = per_layer[s.name]
        nominal = tuple(snap(p) for p in pieces)
        comp = tuple(offset_polygon(p, h) for p in nominal)
        check_pieces(kerf, s.name, tuple(names), nominal, comp)
        layers.append(LayerCut(s, comp, tuple(names), tuple(shorten_line(ln, h) for ln in lines),
                               tuple(offset_polygon(snap(p), h) for p in liner)))
    return CouponSet(design, role, float(w), float(a), tuple(float(g) for g in gaps_mm), tuple(perforations), gaps,
                     math.degrees(valley), math.degrees(mountain), marks, kerf, tuple(layers), tuple(labels), has_pet)


def _layer_label(design, layer, kerf_mm: float, role: str) -> str:
    s = layer.spec
    return f"{s.name} - {s.material} - {s.thickness_mm:g} mm - {design.name} {role} coupons - kerf {kerf_mm:g} mm"


def coupon_outputs(cs: CouponSet, *, formats=("dxf", "svg"), initial_angle_deg: float | None = None) -> dict[str, bytes]:
    """File name -> contents: ``<layer>.<fmt>`` for every layer (the conventions of ``leaffab cut``:
    CUT, FRAME, ENGRAVE and LINER layers, registration holes, 10 mm scale square) and ``instructions.md``."""
    from leaffab.drawing import Text
    from leaffab.fabrication.layout import layer_drawing
    from leaffab.fabrication.marks import TEXT_HEIGHT_MM
    from leaffab.writers import get_writer

    view = _FabView(cs.design, cs.marks, cs.kerf_mm)
    out: dict[str, bytes] = {}
    for lc in cs.layers:
        drawing = layer_drawing(view, lc, label=_layer_label(cs.design, lc.layer, cs.kerf_mm, cs.role))
        layers = list(drawing.layers)
        i = next(j for j, dl in enumerate(layers) if dl.name == "ENGRAVE")
        extra = tuple(Text(pos, text, TEXT_HEIGHT_MM) for pos, text in cs.labels)
        layers[i] = replace(layers[i], entities=layers[i].entities + extra)
        drawing = replace(drawing, layers=tuple(layers))
        for fmt in formats:
            out[f"{lc.layer.name}.{fmt}"] = get_writer(fmt)(drawing)
    out["instructions.md"] = instructions_markdown(cs, initial_angle_deg=initial_angle_deg).encode()
    return out


def instructions_markdown(cs: CouponSet, *, initial_angle_deg: float | None = None) -> str:
    """How to make and test the coupons, and the ``leaffab calibrate`` command for each."""
    cal = cs.design.calibration
    rho0 = initial_angle_deg if initial_angle_deg is not None else (
        cal.initial_angle_deg if cal is not None and cal.initial_angle_deg is not None else 100.0)
    a, w = cs.flap_length_mm, cs.width_mm
    h0 = a * math.sin(math.radians(rho0) / 2)
    d_max = 0.8 * h0
    lines = [
        f"# Test coupons: {cs.design.name}, {cs.role} crease",
        "",
        f"{len(cs.gaps_mm)} single-crease coupon(s), {w:g} mm wide (the crease length), flaps {a:g} mm on each side, "
        "built as the crease is built on the leaf: same layers, comb, set-back and adhesive-free band "
        f"(panel-layer gaps {', '.join(f'{k} {v:.3f} mm' for k, v in cs.layer_gaps_mm.items())}, from the largest fold "
        f"of this crease in the designed motion: valley {cs.valley_max_deg:.1f} deg, mountain {cs.mountain_max_deg:.1f} "
        "deg), and the PET strip perforated by the DESIGN-NOTES section 6 rule over the whole width.",
        "",
        "| coupon | bridge g (mm) | cuts m = floor(w / (c + g)) | effective width w_eff (mm) |",
        "| --- | --- | --- | --- |",
    ]
    for k, (g, p) in enumerate(zip(cs.gaps_mm, cs.perforations)):
        lines.append(f"| {k + 1} | {g:g} | {p.n_cuts if cs.has_pet else 0} | {p.w_eff_mm if cs.has_pet else w:.3f} |")
    lines += [
        "",
        "## Make",
        "",
        "1. Cut every layer file on its own sheet, register them on the three pins, and laminate them in the "
        "order of the stack (bottom first), as for the leaf (`assembly.md` of `leaffab cut`).",
        "2. Pre-fold each coupon along its crease to the initial angle below, the way the crease folds on the "
        "leaf, and let it rest.",
        "",
        "## Test (DESIGN-NOTES section 7)",
        "",
        f"- Stand the coupon like a roof between parallel platens: flap edges on the lower platen, crease line "
        f"against the upper one. Initial fold angle rho0 = {rho0:g} deg: platen gap H0 = a sin(rho0/2) = {h0:.2f} mm "
        "at zero displacement.",
        f"- Compress and release cyclically by up to about {d_max:.1f} mm (80 % of H0; at H0 the crease is flat), "
        "at a slow rate; run at least 100 cycles (the paper fits the 100th), logging displacement, force and the "
        "cycle count.",
        "",
        "## Calibrate",
        "",
    ]
    lines += [
        "`--width` is the coupon's effective width w_eff (the PET left between the cuts), not its full width: the "
        "energy model takes a perforated crease's stiffness as k = kappa_per_width * w_eff (DESIGN-NOTES section 6), "
        "so the calibration must divide the coupon's k by the same w_eff.",
        "",
    ]
    for k, (g, p) in enumerate(zip(cs.gaps_mm, cs.perforations)):
        width = p.w_eff_mm if cs.has_pet else w
        lines.append(f"- coupon {k + 1} (g {g:g} mm): `leaffab calibrate TEST-{k + 1}.csv --width {width:.4g} "
                     f"--flap-length {a:g} --initial-angle {rho0:g} -o CAL-g{g:g}.json`")
    lines += ["", "`leaffab inspect TEST.csv` shows how the machine's export is read before you calibrate.", ""]
    return "\n".join(lines)
