"""``leaffab predict``: the drop height that triggers the grasp."""

from __future__ import annotations

from leaffab.commands import common

HELP = "predict the drop height at which the ball triggers the grasp (docs/model.md §6)"


def register(sub) -> None:
    p = sub.add_parser("predict", help=HELP, description=HELP + ". h* = dE_g / (m g); the interval "
                       "propagates the calibration's standard errors (95 %%).")
    common.add_design_argument(p)
    common.add_calibration_arguments(p)
    common.add_ball_mass_argument(p)
    common.add_drops_fit_argument(p)
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(run=run)


def summary(pred) -> str:
    lo, hi = pred.threshold_height_interval_m
    cal = pred.calibration
    lines = [
        f"{pred.design_name}: a {pred.ball_mass_g:g} g ball triggers the grasp from h* = {pred.threshold_height_m * 1000:.1f} mm",
        f"  95 % interval     {lo * 1000:.1f} .. {hi * 1000:.1f} mm"
        + ("" if cal is not None else " (no calibration: the design's own values, no uncertainty)"),
        f"  dE_g (trigger)    {pred.delta_E_g_J * 1000:.3f} mJ",
        f"  dE_r (release)    {pred.delta_E_r_J * 1000:.3f} mJ",
        f"  xi                {pred.xi:+.4f}",
        f"  stable states     open psi = {pred.open_psi_deg:.3f} deg, closed psi = {pred.closed_psi_deg:.3f} deg",
        "  PET w_eff         " + (", ".join(f"{w:.3f}" for w in pred.pet_w_eff_mm) + " mm" if pred.pet_w_eff_mm else "none"),
    ]
    if cal is not None:
        lines.append(
            f"  calibration       {cal.kappa_per_width:.4f} +- {cal.kappa_per_width_stderr:.4f} N*mm/rad/mm, rest "
            f"{cal.rest_angle_deg:.2f} +- {cal.rest_angle_stderr_deg:.2f} deg ({cal.source})"
        )
    return "\n".join(lines)


def run(args) -> int:
    from leaffab.prediction.threshold import predict

    design, fit = common.drops_fit(args, common.load(args))
    pred = predict(design, common.calibration(args, design), ball_mass_g=args.ball_mass)
    if args.json:
        doc = pred.to_json_dict()
        if fit is not None:
            doc["drops_fit"] = fit.label_json()
        common.print_json(doc)
    else:
        print(summary(pred))
        if fit is not None:
            print(f"  drops fit         {fit.summary()}")
    return 0
