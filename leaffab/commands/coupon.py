"""``leaffab coupon``: cut files and instructions for single-crease calibration test samples."""

from __future__ import annotations

import argparse
from pathlib import Path

from leaffab.commands import common
from leaffab.errors import LeaffabError

HELP = "write cut files (every layer) and test instructions for single-crease calibration coupons"
DESCRIPTION = (HELP + " (docs/model.md §7). Each coupon is the design's crease of the chosen role built as on "
               "the leaf (layers, comb, set-back, PET strip perforated at one bridge length g); the flap length "
               "comes from [calibration] unless given. Gaps that give the same cut count are merged (said so). "
               "instructions.md, manifest.json and assembly.md say how to make and test them and which --width to "
               "pass to `leaffab calibrate` (also the meaning of [calibration] width_mm).")


def register(sub) -> None:
    p = sub.add_parser("coupon", help=HELP, description=DESCRIPTION)
    common.add_design_argument(p)
    p.add_argument("-o", "--output", required=True, metavar="DIR", help="output folder")
    p.add_argument("--gaps", metavar="MM,MM,...", help="bridge lengths g, one coupon each (default: [pet].gap_mm)")
    p.add_argument("--crease", default="boundary", metavar="ROLE",
                   help="crease role to build (boundary, main_inner, main_outer, sub; default: boundary)")
    p.add_argument("--width", type=common.schema_number("calibration", "width_mm", "--width"), metavar="MM",
                   help="coupon width = crease length (default: the leaf's covered "
                   "length of that crease's PET strip plus the adhesive inset at each end, so each coupon has the cuts "
                   "and w_eff of the leaf's strip at its gap); not the width to pass to calibrate, which the manifest "
                   "states")
    p.add_argument("--flap-length", type=common.schema_number("calibration", "flap_length_mm", "--flap-length"),
                   metavar="MM",
                   help="flap length a on each side (default: [calibration] flap_length_mm)")
    p.add_argument("--initial-angle", type=float, metavar="DEG",
                   help="initial fold angle for the instructions (default: [calibration] initial_angle_deg, else 100)")
    p.add_argument("--format", default="dxf,svg", metavar="dxf,svg", help="comma-separated file formats")
    p.add_argument("--kerf", type=common.schema_number("fabrication", "kerf_mm", "--kerf"), metavar="MM", help="laser kerf in mm (default: [fabrication].kerf_mm)")
    p.set_defaults(run=run)


def _gaps(text: str | None, design) -> tuple[float, ...]:
    if text is None:
        return (float(design.pet.gap_mm),)
    from leaffab.limits import check_coupon_gaps

    parts = [t for t in text.split(",") if t.strip()]
    check_coupon_gaps(len(parts))
    gap = common.schema_number("pet", "gap_mm", "--gaps")
    try:
        return tuple(gap(t) for t in parts)
    except argparse.ArgumentTypeError as exc:
        raise LeaffabError(f"--gaps {text[:60]}: {exc}; expected comma-separated lengths in mm, e.g. 8,11.5,15") from None


def run(args) -> int:
    import math

    from leaffab import atomic
    from leaffab.asbuilt import solve
    from leaffab.commands.cut import parse_formats
    from leaffab.energy.springs import role_spring
    from leaffab.errors import naming_design_file
    from leaffab.fabrication.coupon import coupon_outputs, fabricate_coupons
    from leaffab.fabrication.coupon_docs import default_width_mm, same_cut_counts

    formats = parse_formats(args.format)
    if args.initial_angle is not None and not 0 < args.initial_angle < 180:
        raise LeaffabError(f"--initial-angle {args.initial_angle:g}: the initial fold angle must be in (0, 180) deg")
    if args.kerf is not None and not (args.kerf >= 0 and math.isfinite(args.kerf)):
        raise LeaffabError(f"--kerf {args.kerf:g}: expected a kerf width >= 0 mm")
    design = common.load(args)
    gaps = _gaps(args.gaps, design)
    with naming_design_file(design):
        ab = solve(design)
        leaf = ab.require_plan()
    cs = fabricate_coupons(design, leaf, gaps_mm=gaps, role=args.crease, width_mm=args.width,
                           flap_length_mm=args.flap_length, kerf_mm=args.kerf, covers=ab.covers)
    source = "as given" if args.width is not None else default_width_mm(design, args.crease, leaf=leaf,
                                                                         covers=ab.covers)[1]
    merged = same_cut_counts(cs)
    for g, same, m in merged:
        print(f"note: --gaps {g:g} gives {m} cut{'' if m == 1 else 's'} on a {cs.width_mm:g} mm coupon, as {same:g} "
              f"does: the coupons would be identical, so one coupon (g {same:g} mm) is made for both")
    if merged:
        dropped = {g for g, _, _ in merged}
        kept = tuple(g for g in gaps if g not in dropped)
        cs = fabricate_coupons(design, leaf, gaps_mm=kept, role=args.crease, width_mm=cs.width_mm,
                               flap_length_mm=args.flap_length, kerf_mm=args.kerf)
    outputs = coupon_outputs(cs, formats=formats, initial_angle_deg=args.initial_angle, width_source=source,
                             merged=merged, spring=role_spring(design, cs.role))
    outdir = Path(args.output)
    for path in atomic.write_many({outdir / name: data for name, data in sorted(outputs.items())},
                                  protect=common.inputs(args, design)):
        print(path)
    return 0
