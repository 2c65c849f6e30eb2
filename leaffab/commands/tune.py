"""``leaffab tune``: the PET gap whose threshold is nearest a target drop height."""

from __future__ import annotations

from leaffab.commands import common

HELP = "find the PET gap between cuts whose trigger height is nearest a target"


def register(sub) -> None:
    p = sub.add_parser("tune", help=HELP, description=HELP + ". The cut count is an integer, so the reachable "
                       "heights are discrete; the nearest ones are listed.")
    common.add_design_argument(p)
    target = p.add_mutually_exclusive_group(required=True)
    target.add_argument("--target-height", type=float, metavar="M", help="target trigger height h* (m)")
    target.add_argument("--target-window", type=float, metavar="M",
                        help="a drop height (m) to hold: pick the gap whose simulated capture window (leaffab window) "
                        "holds it with the most margin; runs the window search for the nearest few gaps")
    common.add_calibration_arguments(p)
    common.add_drops_fit_argument(p)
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
    protect = common.inputs(args, design)  # one set of inputs for both ways of tuning
    if args.output:
        atomic.check_targets([args.output], protect=protect)  # before the tuning runs
    if args.target_window is not None:
        return _run_window(args, design, protect)
    result = tune(design, args.target_height, common.calibration(args, design), min_gap_mm=args.min_gap)
    if args.output:
        tuned = replace(with_pet_gap(design, result.best.gap_mm), name=f"{design.name}-tuned",
                        description=f"{design.name} with [pet] gap_mm tuned to a {args.target_height:g} m trigger height")
        atomic.write_text(args.output, dump_design(tuned), protect=protect)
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


def _run_window(args, design, protect) -> int:
    from dataclasses import replace

    from leaffab import atomic
    from leaffab.design import dump_design
    from leaffab.design.loader import with_pet_gap
    from leaffab.dropfit.use import fitted_drop_inputs
    from leaffab.dynamics.answer import inputs_from_args
    from leaffab.dynamics.tuning import tune_window

    fitted, fit = common.drops_fit(args, design)
    inputs = fitted_drop_inputs(inputs_from_args(args, fitted), fit)
    best, tried = tune_window(fitted, args.target_window, inputs.calibration, loss_factor=inputs.loss_factor,
                              loss_source=inputs.loss_source, min_gap_mm=args.min_gap, progress=common.progress)
    if args.output:
        # the tuned design names the fit it was tuned with, rather than holding its values as its own
        base = design if fit is None else replace(design, dynamics=replace(design.dynamics,
                                                                           drops_fit=fit.path.resolve()))
        tuned = replace(with_pet_gap(base, best.gap_mm), name=f"{design.name}-tuned",
                        description=f"{design.name} with [pet] gap_mm tuned to hold a {args.target_window:g} m drop")
        atomic.write_text(args.output, dump_design(tuned), protect=protect)
    if args.json:
        doc = {"target_window_m": args.target_window, "best": best.to_json_dict(),
               "tried": [t.to_json_dict() for t in tried]}
        if fit is not None:
            doc["drops_fit"] = fit.label_json()
        common.print_json(doc)
        return 0

    def mm(v):
        return "none" if v is None else f"{v * 1000:.1f} mm"

    if fit is not None:
        print(f"{design.name}: windows with the drops fit: {fit.summary()}")
    verdict = "holds" if best.margin > 0 else "comes nearest to holding (no gap tried holds it)"
    print(f"{design.name}: gap {best.gap_mm:g} mm {verdict} a {args.target_window * 1000:.0f} mm drop with the most "
          f"margin (window {mm(best.h_trigger_m)} .. {mm(best.h_escape_m)})")
    for t in tried:
        mark = "  <-" if t is best else ""
        print(f"    gap {t.gap_mm:7.3f} mm  h* {mm(t.h_star_m)}  window {mm(t.h_trigger_m)} .. {mm(t.h_escape_m)}  "
              f"margin {t.margin if t.margin is not None else float('nan'):+.3f}{mark}")
    if args.output:
        print(f"  tuned design written to {args.output}")
    return 0
