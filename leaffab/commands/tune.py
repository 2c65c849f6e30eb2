"""``leaffab tune``: the PET gap whose threshold is nearest a target drop height."""

from __future__ import annotations

from leaffab.commands import common

HELP = "find the PET gap between cuts whose trigger height is nearest a target"


def register(sub) -> None:
    p = sub.add_parser("tune", help=HELP, description=HELP + ". The cut count is an integer, so the reachable "
                       "heights are discrete; the nearest ones are listed.")
    common.add_design_argument(p)
    p.add_argument("--target-height", type=float, required=True, metavar="M", help="target drop height (m)")
    common.add_calibration_arguments(p)
    p.add_argument("--min-gap", type=float, default=1.0, metavar="MM",
                   help="shortest bridge between cuts to consider (mm, default 1.0)")
    p.add_argument("-o", "--output", metavar="TUNED.toml", help="write the tuned design (TOML)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(run=run)


def run(args) -> int:
    import math
    from dataclasses import replace

    from leaffab import atomic
    from leaffab.design import dump_design
    from leaffab.design.loader import with_pet_gap
    from leaffab.errors import LeaffabError
    from leaffab.prediction.tuning import tune

    if not (math.isfinite(args.min_gap) and args.min_gap > 0):
        raise LeaffabError(f"--min-gap: must be a finite length > 0 mm, got {args.min_gap:g}")
    if args.output:
        common.require_suffix(args.output, (".toml",), "-o")
    design = common.load(args)
    result = tune(design, args.target_height, common.calibration(args, design), min_gap_mm=args.min_gap)
    if args.output:
        tuned = replace(with_pet_gap(design, result.best.gap_mm), name=f"{design.name}-tuned",
                        description=f"{design.name} with [pet] gap_mm tuned to a {args.target_height:g} m trigger height")
        atomic.write_text(args.output, dump_design(tuned), protect=common.inputs(args, design))
    if args.json:
        common.print_json(result.to_json_dict())
        return 0
    best = result.best
    print(f"{design.name}: gap {best.gap_mm:g} mm ({result.cut_length_mm:g} mm cuts, {', '.join(map(str, best.cuts))} cuts per PET crease)"
          f" gives h* = {best.threshold_height_m * 1000:.1f} mm for a target of {args.target_height * 1000:.1f} mm")
    print(f"  any gap in ({best.gap_range_mm[0]:.3f}, {best.gap_range_mm[1]:.3f}] mm gives the same cuts")
    print("  reachable heights are discrete (whole cuts); nearest:")
    for o in result.nearest:
        mark = "  <-" if o is best else ""
        print(f"    gap {o.gap_mm:7.3f} mm  ->  h* {o.threshold_height_m * 1000:7.1f} mm{mark}")
    if args.output:
        print(f"  tuned design written to {args.output}")
    return 0
