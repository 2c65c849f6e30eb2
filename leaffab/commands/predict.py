"""``leaffab predict``: the drop height that triggers the grasp."""

from __future__ import annotations

from leaffab.commands import common

HELP = "predict the drop heights that catch the ball: triggers from h_trigger, holds up to h_escape (docs/model.md §6, §9)"


def register(sub) -> None:
    p = sub.add_parser("predict", help=HELP, description=HELP + ". h* = dE_g / (m g) is the quasi-static bound, "
                       "with dE_g the lower of the uniform path's barrier and the lowest over all rigid motions "
                       "(docs/model.md §4a); its interval propagates the calibration's standard errors (95 %%); "
                       "h_trigger and h_escape come from the drop model (leaffab window).")
    common.add_design_argument(p)
    common.add_calibration_arguments(p)
    common.add_ball_mass_argument(p)
    common.add_ball_radius_argument(p)
    common.add_drops_fit_argument(p)
    p.add_argument("--band", action="store_true", help="add the bands of both ends (leaffab window --band; ~10 s)")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(run=run)


def answer(pred, doc) -> str:
    """The first line: the drop heights to use (the drop model), and whether the calibration is synthetic."""
    from leaffab.dynamics.answer import sentence

    return f"{pred.design_name}: a {pred.ball_mass_g:g} g ball {sentence(doc)}"


def _which(pred) -> str:
    """Which path sets the barrier, with the other one beside it (docs/model.md §4a)."""
    if pred.barrier_path == "min_path":
        return (f"(lowest path over all rigid motions, peak at psi = {pred.min_path_psi_deg:.2f} deg; "
                f"uniform path {pred.uniform_barrier_J * 1000:.3f} mJ)")
    if pred.min_path_barrier_J is None:
        return "(uniform path)"
    return (f"(uniform path; the lowest over all rigid motions is {pred.min_path_barrier_J * 1000:.3f} mJ"
            + ("" if pred.min_path_converged else ", search not converged") + ")")


def summary(pred) -> str:
    from leaffab.prediction.threshold import interval_covers

    lo, hi = pred.threshold_height_interval_m
    cal = pred.calibration
    lines = [
        f"  quasi-static h*   {pred.threshold_height_m * 1000:.1f} mm (the energy barrier alone: a lower bound)",
        f"  95 % interval     {lo * 1000:.1f} .. {hi * 1000:.1f} mm"
        + f" ({interval_covers(cal)})",
        f"  dE_g (trigger)    {pred.delta_E_g_J * 1000:.3f} mJ " + _which(pred),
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
    lines += [f"  note: {note}" for note in pred.notes]
    return "\n".join(lines)


def run(args) -> int:
    from leaffab.asbuilt import solve
    from leaffab.dropfit.use import fitted_drop_inputs
    from leaffab.dynamics.answer import answer_keys, inputs_from_args, window_document
    from leaffab.prediction.threshold import predict

    design, fit = common.drops_fit(args, common.load(args))
    ab = solve(design)  # one laminate as cut for h* and the drop model
    inputs = fitted_drop_inputs(inputs_from_args(args, design, as_built=ab), fit)
    pred = predict(design, inputs.calibration, ball_mass_g=args.ball_mass, as_built=ab)
    doc = window_document(design, inputs, band=args.band, progress=common.progress(args))
    if args.json:
        out = {**pred.to_json_dict(), **answer_keys(doc)}
        if fit is not None:
            out["drops_fit"] = fit.label_json()
        common.print_json(out)
    else:
        print(answer(pred, doc))
        print(summary(pred))
        if fit is not None:
            print(f"  drops fit         {fit.summary()}")
    return 0
