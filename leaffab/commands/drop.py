"""``leaffab drop``: simulate one drop of the ball onto the leaf (docs/model.md §9)."""

from __future__ import annotations

import math

from leaffab.commands import common
from leaffab.commands.quantities import drop_height, length_option

HELP = "simulate a ball dropped onto the leaf: no_trigger, grasp or trigger_no_hold (README: the drop model)"


def register(sub) -> None:
    p = sub.add_parser("drop", help=HELP, description=HELP + ". Integrates the ball's height, the leaf's "
                       "uniform mode psi and its height on the plate from release until the outcome is decided "
                       "(docs/model.md §9).")
    common.add_design_argument(p)
    common.add_calibration_arguments(p)
    p.add_argument("--height", type=drop_height("--height"), required=True, metavar="MM",
                   help="drop height (mm, or with its unit: 360mm, 0.36m), plate to the ball's bottom")
    p.add_argument("--offset-mm", type=length_option("--offset-mm", "an offset"), default=0.0, metavar="X",
                   help="signed horizontal distance of the ball's centre from O (mm), positive towards cell 1's axis; see the README "
                   "for what the model assumes off centre")
    common.add_ball_mass_argument(p)
    common.add_ball_radius_argument(p)
    p.add_argument("--time-limit", type=float, default=3.0, metavar="S",
                   help="simulated time limit (s, <= 10; default 3): a run not decided by then is classified as it stands")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--plot", metavar="FILE", help="write the time series figure (.png, .svg or .pdf)")
    p.add_argument("--gif", metavar="FILE", help="write an animation of the leaf and the ball (.gif)")
    p.set_defaults(run=run)


def summary(result, model) -> str:
    s = result.series
    lines = [
        f"{model.design_name}: a {model.ball_mass_kg * 1000:g} g ball from {result.height_m * 1000:.1f} mm"
        + (f", {result.offset_mm:g} mm off centre" if result.offset_mm else "") + f": {result.outcome}",
        f"  triggered         {'at t = %.1f ms' % (result.t_trigger_s * 1000) if result.t_trigger_s else 'no'}",
        f"  impacts           {result.impacts}",
        f"  energy lost       {s['E_lost_J'][-1] * 1000:.2f} mJ of {(s['E_mech_J'][0] + s['E_lost_J'][0]) * 1000:.2f} mJ",
        f"  leaf mass         {model.tables.mass_kg * 1000:.2f} g",
        f"  restitution       {model.restitution:g} at {model.restitution_speed_m_s:g} m/s; tip friction {model.friction:g}; "
        f"plate restitution {model.plate_restitution:g}",
        f"  loss factor       {model.loss_factor:.3g} ({model.loss_source})",
        "  largest overlap   " + ", ".join(f"{k} {v * 1000:.2f} mm" for k, v in sorted(result.max_overlap_m.items())),
    ]
    if result.note:
        lines.append(f"  note: {result.note}")
    lines += [f"  note: {note}" for note in model.notes]
    return "\n".join(lines)


def run(args) -> int:
    from leaffab import atomic
    from leaffab.dynamics.answer import build_model, inputs_from_args
    from leaffab.dynamics.simulate import simulate_drop

    plot_fmt = None
    if args.plot:
        from leaffab.plots.output import FORMATS

        plot_fmt = common.require_suffix(args.plot, tuple("." + f for f in FORMATS), "--plot").suffix.lower()[1:]
    if args.gif:
        common.require_suffix(args.gif, (".gif",), "--gif")
    from leaffab.dynamics.simulate import MAX_TIME_S, BelowApexError
    from leaffab.errors import LeaffabError

    # --height is checked by its parser (mm, in (0, 10 m]: quantities.DROP_HEIGHT)
    if not (math.isfinite(args.time_limit) and 0 < args.time_limit <= MAX_TIME_S):
        raise LeaffabError(f"--time-limit: must be in (0, {MAX_TIME_S:g}] s, got {args.time_limit:g}")
    design = common.load(args)
    progress = common.progress(args)
    progress("drop: drop model (leaf geometry and contact tables)")
    model = build_model(design, inputs_from_args(args, design))
    progress(f"drop: simulating a drop from {args.height:g} mm")
    try:
        result = simulate_drop(model, args.height / 1000.0, t_max_s=args.time_limit)
    except BelowApexError as exc:
        raise LeaffabError(f"--height {args.height:g} mm is below the open leaf's apex ({exc.apex_m * 1000:.1f} mm "
                           "above the plate)") from None
    outputs = {}
    if plot_fmt:
        from leaffab.dynamics.figures import drop_figure

        progress("drop: time-series figure")
        outputs[args.plot] = drop_figure(result, fmt=plot_fmt)
    if args.gif:
        progress("drop: animation")
        from leaffab.dynamics.figures import drop_gif
        from leaffab.pattern import pattern_for

        outputs[args.gif] = drop_gif(model, pattern_for(design), result)
    atomic.write_many(outputs, protect=common.inputs(args, design))
    if args.json:
        common.print_json({**result.to_json_dict(), "notes": list(model.notes)})
    else:
        print(summary(result, model))
    return 0
