"""What a lab needs besides the coupons' cut files: labels that never overlap, ``manifest.json``,
``assembly.md`` and ``instructions.md`` (fixture, rate, load range, logging rate, cycles,
replicates, the width to pass), under one width convention (docs/model.md §7).

The width convention: the width a calibration divides by is the crease's effective width
``w_eff`` (§6: the covered length less the cuts; for a crease without PET its whole length).
``leaffab calibrate --width`` and ``[calibration] width_mm`` both mean that width, and the manifest
states it per coupon (``calibration_width_mm``). The coupon's own full width (``--width`` of
``leaffab coupon``) is a different number: by default the leaf's covered length of that crease role
plus the adhesive inset at each free end, so that at every gap the coupon's strip has the cuts and
the w_eff the leaf's strip would have.
"""

from __future__ import annotations

import json
import math

from leaffab.errors import LeaffabError

CUT_LOOSE = "`REGISTRATION`, `ENGRAVE`, `CUT`"
"""The laser layers of a coupon sheet cut loose (the coupons keep the one-layer CUT convention: no
KISS layer, no test squares, no bed turning yet)."""
ON_STACK_OFF = "switch off `REGISTRATION` (the pins are in those holes), `ENGRAVE` and `FRAME`"
TEST_RATE_MM_PER_S = 0.5
"""Crosshead rate: a GUESS for a quasi-static test (the paper gives none); the bundled synthetic test
uses it, and the fit's loading branch is rate-independent only if the test is slow."""
POINTS_PER_BRANCH = 200
"""Rows wanted on each loading branch: ten times the 20 that the fit needs for standard errors
uncertain by less than 17 % (docs/model.md §7)."""
CYCLES = 100
"""The paper fits the 100th loading cycle."""
REPLICATES = 3
"""Coupons per gap: the fewest that give a between-specimen spread with two degrees of freedom
(t = 4.30 for a 95 % prediction interval; five give t = 2.78)."""
COMPRESSION_SHARE = 0.8
"""Compress by up to this share of the platen gap H0 (at H0 the crease is flat)."""
LOAD_CELL_MARGIN = 2.0
"""Load cell full scale at least this many times the expected peak force (the first cycles are
stiffer than the settled crease: 25 % in the bundled synthetic test)."""
LABEL_HEIGHT_MM = 3.5
MIN_LABEL_HEIGHT_MM = 1.0
LABEL_CHAR_WIDTH = 0.8
"""Glyph advance as a share of the text height, on the wide side (ezdxf measures about 0.66 for
digits and lower case), so that a label sized with it fits its column."""
LABEL_TOP_GAP_MM = 3.0
LABEL_GAP_MM = 2.0


def frame_label(label: str) -> str:
    """``label`` padded so that the frame :func:`~leaffab.fabrication.marks.marks_for` sizes from it
    (at its 0.62 glyph advance) leaves room for the label at :data:`LABEL_CHAR_WIDTH` and its 2 mm
    insert: on a row of narrow coupons the layer label, not the part, sets the frame's width, and
    at 0.62 a long label ran into the scale square."""
    from leaffab.fabrication.marks import CHAR_WIDTH, TEXT_HEIGHT_MM

    need = LABEL_CHAR_WIDTH * TEXT_HEIGHT_MM * len(label) + 2.0
    return label + " " * max(0, math.ceil(need / (CHAR_WIDTH * TEXT_HEIGHT_MM)) - len(label))


def default_width_mm(design, role: str, *, leaf, covers: dict) -> tuple[float, str]:
    """The coupon's full width when ``--width`` is not given, and where it comes from: the leaf's
    covered length of that role's PET strip plus the adhesive inset at both free ends (the same cut
    count and w_eff as the leaf's at every gap); for a role without PET, the leaf's crease length.
    ``leaf`` and ``covers`` are the leaf's crease plan and PET covers as cut
    (:attr:`leaffab.asbuilt.AsBuilt.plan` and ``.covers``, docs/model.md §8): the covered length is
    ``end - start`` of a cover's span, the length the springs take (docs/model.md §6)."""
    inset = design.fabrication.adhesive_inset_mm
    covered = [float(cov.span[1]) - float(cov.span[0]) for c, cov in sorted(covers.items())
               if leaf.frames[c].role == role]
    if covered:
        l_mm = max(covered)
        return (round(l_mm + 2 * inset, 3),
                f"the leaf's covered length of its {role} PET strip, {l_mm:.3f} mm, plus the adhesive inset "
                f"{inset:g} mm at each free end")
    pattern = leaf.pattern
    lengths = [float(pattern.edge_lengths_mm[e]) for e, r in enumerate(pattern.edges_role) if r == role]
    if not lengths:
        return 25.0, "no such crease on the leaf"  # the caller refuses the role
    return round(max(lengths), 3), f"the length of the leaf's {role} crease"


def same_cut_counts(cs) -> list[tuple[float, float, int]]:
    """(gap, the earlier gap it repeats, cut count) for every gap whose coupon has the cut count and
    w_eff of an earlier one: the two coupons would be identical."""
    seen: dict[tuple[int, float], float] = {}
    out = []
    for g, p in zip(cs.gaps_mm, cs.perforations):
        key = (p.n_cuts, round(p.w_eff_mm, 6))
        if key in seen:
            out.append((g, seen[key], p.n_cuts))
        else:
            seen[key] = g
    return out


def _plural(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}"


def coupon_labels(cs):
    """Two engraved lines under each coupon, ``N: g G mm`` and ``M cuts``, sized to fit within the
    coupon's column on the sheet (its width plus the spacing) so that neighbours never overlap; they
    sit in the band between the lower flaps and the layer label."""
    from leaffab.drawing import Text
    from leaffab.fabrication.coupon import SPACING_MM

    pitch = cs.width_mm + SPACING_MM
    texts = []
    for k, (g, p) in enumerate(zip(cs.gaps_mm, cs.perforations)):
        lines = [f"{k + 1}: g {g:g} mm", _plural(p.n_cuts, "cut") if cs.has_pet else "no PET"]
        texts.append(lines)
    longest = max(len(t) for lines in texts for t in lines)
    height = min(LABEL_HEIGHT_MM, (pitch - LABEL_GAP_MM) / (LABEL_CHAR_WIDTH * longest))
    if height < MIN_LABEL_HEIGHT_MM:  # pragma: no cover - the pitch is at least 13 mm, the labels 11 characters
        raise LeaffabError(f"coupon labels do not fit a {pitch:g} mm column")
    out = []
    for k, lines in enumerate(texts):
        x0 = k * pitch
        for j, line in enumerate(lines):
            y = -cs.flap_length_mm - LABEL_TOP_GAP_MM - height - j * 1.5 * height
            out.append(Text((x0, y), line, height))
    return tuple(out)


def expected_peak_force_N(*, k_Nmm_per_rad: float, rest_rad: float, flap_length_mm: float, rho0_rad: float,
                          d_max_mm: float) -> float:
    """The largest platen force of a crease spring ``M = k (rest - rho)`` in the fixture of
    docs/model.md §7 compressed by up to ``d_max``: ``F = 2 M / (a cos(rho/2))`` over the fold
    angles reached, ``rho = 2 asin(sin(rho0/2) - d/a)`` (0 where rho is above the rest angle)."""
    import numpy as np

    a = flap_length_mm
    d = np.linspace(0.0, d_max_mm, 401)
    rho = 2 * np.arcsin(np.clip(math.sin(rho0_rad / 2) - d / a, -1.0, 1.0))
    m = k_Nmm_per_rad * np.clip(rest_rad - rho, 0.0, None)
    return float(np.max(2 * m / (a * np.cos(rho / 2))))


def test_plan(cs, *, initial_angle_deg: float, spring: tuple) -> dict:
    """The numbers of the test protocol, per coupon where they differ. ``spring`` is what the design
    gives the coupon's crease role, (kappa per width, kappa, rest angle in rad)
    (:func:`leaffab.energy.springs.role_spring`; passed in, since fabrication does not import the
    energy model)."""
    a = cs.flap_length_mm
    rho0 = math.radians(initial_angle_deg)
    h0 = a * math.sin(rho0 / 2)
    d_max = COMPRESSION_SHARE * h0
    kpw, kappa, rest = spring[0], spring[1], abs(spring[2])
    peaks = []
    for p in cs.perforations:
        w = p.w_eff_mm if cs.has_pet else cs.width_mm
        k = kappa if kappa is not None else (kpw or 0.0) * w
        peaks.append(expected_peak_force_N(k_Nmm_per_rad=k, rest_rad=rest, flap_length_mm=a, rho0_rad=rho0,
                                           d_max_mm=d_max))
    branch_s = d_max / TEST_RATE_MM_PER_S
    logging = math.ceil(POINTS_PER_BRANCH / branch_s)
    return {"initial_angle_deg": initial_angle_deg, "platen_gap_H0_mm": h0, "compression_max_mm": d_max,
            "rate_mm_per_s": TEST_RATE_MM_PER_S, "logging_hz_min": logging, "cycles": CYCLES,
            "replicates_per_gap": REPLICATES, "expected_peak_force_N": peaks,
            "load_cell_full_scale_N_min": LOAD_CELL_MARGIN * max(peaks) if peaks else 0.0,
            "expected_rest_angle_deg": math.degrees(rest),
            "design_kappa_per_width": kpw, "design_kappa_Nmm_per_rad": kappa}


def _w(cs, p) -> float:
    return round(p.w_eff_mm if cs.has_pet else cs.width_mm, 4)


def manifest_dict(cs, *, formats, initial_angle_deg: float, width_source: str, spring: tuple, merged=()) -> dict:
    """``manifest.json`` of the coupons: files, per-coupon perforation and the width to pass."""
    from leaffab.fabrication.manifest import bbox_mm, rounded

    plan = test_plan(cs, initial_angle_deg=initial_angle_deg, spring=spring)
    x0, y0, x1, y1 = cs.marks.frame_mm
    from leaffab.fabrication.coupon import SPACING_MM

    return {
        "design": cs.design.name,
        "crease_role": cs.role,
        "units": "mm",
        "kerf_mm": cs.kerf_mm,
        "kerf_compensated": True,
        "coupon_width_mm": cs.width_mm,
        "coupon_width_source": width_source,
        "flap_length_mm": cs.flap_length_mm,
        "frame_mm": [rounded(x0), rounded(y0), rounded(x1), rounded(y1)],
        "registration_holes_mm": [[rounded(x), rounded(y)] for x, y in cs.marks.holes],
        "layers": [{"name": lc.layer.name, "material": lc.layer.spec.material,
                    "thickness_mm": lc.layer.spec.thickness_mm, "role": lc.layer.role,
                    "files": [f"{lc.layer.name}.{f}" for f in formats], "pieces": len(lc.pieces),
                    "bbox_mm": bbox_mm(lc.pieces)} for lc in cs.layers],
        "coupons": [{"coupon": k + 1, "gap_mm": g, "x_mm": [rounded(k * (cs.width_mm + SPACING_MM)),
                                                             rounded(k * (cs.width_mm + SPACING_MM) + cs.width_mm)],
                     "covered_length_mm": rounded(p.covered_length_mm), "cuts": p.n_cuts, "w_eff_mm": rounded(p.w_eff_mm),
                     "calibration_width_mm": _w(cs, p), "expected_peak_force_N": rounded(f)}
                    for k, (g, p, f) in enumerate(zip(cs.gaps_mm, cs.perforations, plan["expected_peak_force_N"]))],
        "merged_gaps": [{"gap_mm": g, "same_as_gap_mm": same, "cuts": m} for g, same, m in merged],
        "calibration_width": "calibration_width_mm is the width to pass to `leaffab calibrate --width` and to "
                             "write as [calibration] width_mm: the coupon's effective width w_eff (docs/model.md §7)",
        "test": {k: (rounded(v) if isinstance(v, float) else [rounded(x) for x in v] if isinstance(v, list) else v)
                 for k, v in plan.items()},
    }


def manifest_json(cs, **kw) -> str:
    return json.dumps(manifest_dict(cs, **kw), indent=2, allow_nan=False) + "\n"


def assembly_markdown(cs) -> str:
    """``assembly.md`` of the coupons: the pin jig and one step per layer of the stack, bottom first,
    as for the leaf (docs/model.md §8), every count from the pieces in the files."""
    from leaffab.fabrication.assembly import stack_line

    d = cs.design
    fab = d.fabrication
    n = len(cs.gaps_mm)
    stack = [lc.layer for lc in cs.layers]
    by_name = {lc.layer.name: lc for lc in cs.layers}
    hinge = next(s for s in stack if s.role == "hinge")
    lines = [
        f"# Assembly of the {cs.role} test coupons of {d.name}",
        "",
        f"{_plural(n, 'coupon')}, layers bottom to top: {stack_line(stack)}.",
        "",
        f"All files share one frame and three registration holes (`REGISTRATION`, {fab.pin_diameter_mm + fab.pin_clearance_mm:g} mm "
        f"for {fab.pin_diameter_mm:g} mm pins); the cut contours are compensated for a kerf of {cs.kerf_mm:g} mm. "
        "`ENGRAVE` holds the labels and a 10 mm scale square: measure it on the first sheet.",
        "",
        "## The pin jig",
        "",
        f"1. Tape a flat base board to the laser bed, cut the `REGISTRATION` layer of any file into it and press "
        f"{fab.pin_diameter_mm:g} mm dowel pins into the three holes; it stays there for the whole job.",
        "2. Cut each loose sheet with the pins pulled: tape it flat, cut its `REGISTRATION` holes first, push the "
        "pins back through them, then cut the rest.",
        "",
        "## Steps",
        "",
    ]
    steps = []
    above = False
    for k, s in enumerate(stack):
        lc = by_name[s.name]
        f = f"`{s.name}.dxf`"
        upper = stack[k + 1] if k + 1 < len(stack) else None
        if s.role == "hinge":
            steps.append(f"Cut the `REGISTRATION` holes in the {s.spec.material} (`{s.name}`, {f}) as a loose sheet and "
                         "laminate it on the pins as a whole sheet over the stack, without wrinkles: it is the hinge "
                         "of every coupon.")
            above = True
        elif s.role == "panel" and not above:
            steps.append(f"Cut `{s.name}` ({f}; {CUT_LOOSE}) as a loose sheet: {len(lc.pieces)} flaps, two per coupon. "
                         "Leave them in place on the board.")
        elif s.role == "adhesive" and upper is not None and upper.role == "stiffener":
            steps.append(f"Cut `{s.name}` ({f}) as a loose sheet: {len(lc.pieces)} adhesive pieces where the "
                         f"`{upper.name}` strips are bonded, clear of the crease band. Weed the waste off the liner, "
                         "lay it adhesive down on the pins onto the stack, press and peel the liner.")
        elif s.role == "adhesive":
            liner = (f" `LINER` cuts the top liner only ({len(lc.liner)} strips along the creases): peel the top "
                     "liner everywhere except those strips, and peel them once the paper above is cut."
                     if lc.liner else " Peel the band waste between the pieces off the liner before the transfer.")
            steps.append(f"Cut `{s.name}` ({f}) as a loose sheet: {len(lc.pieces)} adhesive pieces, one per flap, clear "
                         f"of the crease band. Lay it adhesive down on the pins onto the flaps below and press.{liner}")
        elif s.role == "panel":
            steps.append(f"Laminate the `{s.name}` sheet on the pins onto the stack and cut it there ({f}, only `CUT`: "
                         f"{ON_STACK_OFF}): {len(lc.pieces)} flaps, two per coupon.")
        elif s.role == "stiffener":
            tabs = sum(len(t) for t in lc.tabs)
            steps.append(f"Cut `{s.name}` ({f}) as a loose sheet: the perforation cuts first, then the waste slots "
                         f"round the {len(lc.pieces)} strips (push the {len(lc.waste)} waste pieces out); the strips "
                         f"hang in the sheet by {tabs} tabs. Lay the sheet on the pins onto the stack, press, cut the "
                         "tabs with a scalpel along the strips' edges and lift the carrier off.")
    steps.append(f"Cut the coupons free on the stack along the `{hinge.name}` outlines ({f'`{hinge.name}.dxf`'}, only "
                 f"`CUT`: {ON_STACK_OFF}) and lift them off the pins. Keep each coupon with its engraved label "
                 "(coupon number and gap).")
    steps.append("Pre-fold each coupon along its crease the way the crease folds on the leaf, to the initial angle "
                 "of `instructions.md`, and let it rest before the test.")
    lines += [f"{i}. {t}" for i, t in enumerate(steps, 1)]
    return "\n".join(lines) + "\n"


def instructions_markdown(cs, *, initial_angle_deg: float, width_source: str, spring: tuple, merged=()) -> str:
    """How to make and test the coupons, and the ``leaffab calibrate`` command for each gap."""
    from leaffab.fabrication.coupon import teeth_text

    a, w = cs.flap_length_mm, cs.width_mm
    plan = test_plan(cs, initial_angle_deg=initial_angle_deg, spring=spring)
    rho0 = initial_angle_deg
    h0, d_max = plan["platen_gap_H0_mm"], plan["compression_max_mm"]
    lines = [
        f"# Test coupons: {cs.design.name}, {cs.role} crease",
        "",
        f"{_plural(len(cs.gaps_mm), 'single-crease coupon')}, {w:g} mm wide (the crease length: {width_source}), "
        f"flaps {a:g} mm on each side, built as the crease is built on the leaf: same layers, comb, set-back and "
        "adhesive-free band "
        f"(panel-layer gaps {', '.join(f'{k} {v:.3f} mm' for k, v in cs.layer_gaps_mm.items())}, "
        f"{teeth_text(cs)}, from the largest fold of this crease in the designed motion: valley "
        f"{cs.valley_max_deg:.1f} deg, mountain {cs.mountain_max_deg:.1f} deg), and "
        + ("the PET strip perforated by the docs/model.md §6 rule over its covered length l, where it is bonded "
           "on both sides (the width less the adhesive inset at each free edge, as on the leaf)." if cs.has_pet
           else "no PET strip (this crease role is not in [pet].creases)."),
        "",
        "| coupon | bridge g (mm) | covered length l (mm) | cuts m = floor(l / (c + g)) "
        "| effective width w_eff = l - m c (mm) | width to pass (mm) |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for k, (g, p) in enumerate(zip(cs.gaps_mm, cs.perforations)):
        lines.append(f"| {k + 1} | {g:g} | {p.covered_length_mm:.3f} | {p.n_cuts} | {p.w_eff_mm:.3f} | {_w(cs, p):g} |")
    if merged:
        lines += ["", "Gaps that give the same cut count make identical coupons, so they were merged: "
                  + "; ".join(f"g {g:g} mm gives {_plural(m, 'cut')}, as g {same:g} mm" for g, same, m in merged)
                  + ". Choose gaps that differ by more to test different cut counts."]
    lines += [
        "",
        "`manifest.json` lists every file, coupon and number below; `assembly.md` gives the steps.",
        "",
        "## Make",
        "",
        "1. Follow `assembly.md`: cut every layer on its own sheet, register the sheets on the three pins and "
        "laminate them in the order of the stack (bottom first), as for the leaf.",
        f"2. Make {REPLICATES} coupons of each gap (the same files cut {REPLICATES} times): one calibration pools "
        "them and gives the spread between specimens, which the prediction interval of h* uses.",
        "3. Pre-fold each coupon along its crease to the initial angle below, the way the crease folds on the leaf, "
        "and let it rest.",
        "",
        "## Test (docs/model.md §7)",
        "",
        f"- **Fixture:** two parallel platens. Stand the coupon like a roof between them: flap edges on the lower "
        f"platen, crease line against the upper one. Initial fold angle rho0 = {rho0:g} deg: platen gap "
        f"H0 = a sin(rho0/2) = {h0:.2f} mm at zero displacement.",
        f"- **Motion:** compress and release cyclically between 0 and {d_max:.1f} mm ({COMPRESSION_SHARE:.0%} of H0; "
        f"at H0 the crease is flat), at {TEST_RATE_MM_PER_S:g} mm/s (a GUESS for a quasi-static test; the paper "
        "gives no rate: keep it the same for every coupon), for "
        f"{CYCLES} cycles (the paper fits the {CYCLES}th).",
        f"- **Logging:** displacement, force and the cycle count at {plan['logging_hz_min']} Hz or faster "
        f"({POINTS_PER_BRANCH} rows on each loading branch of {d_max / TEST_RATE_MM_PER_S:.0f} s).",
    ]
    kpw, kappa = plan["design_kappa_per_width"], plan["design_kappa_Nmm_per_rad"]
    rest = plan["expected_rest_angle_deg"]
    spring_text = (f"kappa_per_width {kpw:g} N*mm/rad/mm times w_eff" if kappa is None
                   else f"kappa {kappa:g} N*mm/rad")
    peaks = ", ".join(f"coupon {k + 1}: {f:.3g} N" for k, f in enumerate(plan["expected_peak_force_N"]))
    lines.append(
        f"- **Load cell:** expected peak force ({spring_text} and rest angle {rest:.1f} deg of the design, through "
        f"F = 2 M / (a cos(rho/2)) with M = k (rest - rho)): {peaks}. Use a load cell of at least "
        f"{plan['load_cell_full_scale_N_min']:.2g} N full scale ({LOAD_CELL_MARGIN:g} times the largest: the first "
        "cycles are stiffer) whose noise is well below 1 % of the peak.")
    if rest >= rho0:
        lines.append(f"- **Note:** the design's rest angle {rest:.1f} deg is not below rho0 = {rho0:g} deg: the coupon "
                     "would be loaded from the start; choose a larger initial angle.")
    elif plan["expected_peak_force_N"] and max(plan["expected_peak_force_N"]) == 0:
        lines.append("- **Note:** the compression range never folds the crease below its expected rest angle: no load.")
    lines += [
        "",
        "## Calibrate",
        "",
        "`--width` is the coupon's effective width w_eff (the PET left between the cuts), not its full width: the "
        "energy model takes a perforated crease's stiffness as k = kappa_per_width * w_eff (docs/model.md §6), "
        "so the calibration must divide the coupon's k by the same w_eff. `[calibration] width_mm` means the same "
        "width: to calibrate through `leaffab build`, write the width to pass there.",
        "",
    ]
    for k, (g, p) in enumerate(zip(cs.gaps_mm, cs.perforations)):
        reps = " ".join(f"TEST-{k + 1}{chr(97 + r)}.csv" for r in range(REPLICATES))
        lines.append(f"- coupon {k + 1} (g {g:g} mm), its {REPLICATES} specimens pooled: `leaffab calibrate {reps} "
                     f"--width {_w(cs, p):g} --flap-length {a:g} --initial-angle {rho0:g} -o CAL-g{g:g}.json`")
    lines += ["", "Each file is fitted on its own; CAL.json holds their mean, each fit and the between-specimen "
              "spread (`between_specimen`). One file alone: `leaffab calibrate TEST.csv --width ...` as above. "
              "In a design: `[calibration] data = \"TEST.csv\"`, `width_mm = ` the width to pass, `flap_length_mm = "
              f"{a:g}`, `initial_angle_deg = {rho0:g}`.", "",
              "`leaffab inspect TEST.csv` shows how the machine's export is read before you calibrate.", ""]
    return "\n".join(lines)
