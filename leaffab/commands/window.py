"""``leaffab window``: the capture window [h_trigger, h_escape] and its sensitivity."""

from __future__ import annotations

from leaffab.commands import common

HELP = "find the capture window: the lowest drop height that triggers and the lowest above it that escapes"


def register(sub) -> None:
    p = sub.add_parser("window", help=HELP, description=HELP + " (README: the drop model). h_escape is searched "
                       "up to 3 h_trigger (at most 10 m) and is null if no height up to there escapes.")
    common.add_design_argument(p)
    common.add_calibration_arguments(p)
    common.add_ball_mass_argument(p)
    common.add_drops_fit_argument(p)
    p.add_argument("--no-sensitivity", action="store_true",
                   help="skip the sensitivity runs (about two thirds of the time); 'sensitivity' is then []")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(run=run)


def window_document(design, args=None, *, sensitivity: bool = True, fit=None) -> dict:
    """The ``leaffab window --json`` object (keys fixed by the README's CLI reference, plus context keys).
    ``fit``: the drops fit whose values ``design`` holds (its loss factor overrides the calibration's)."""
    from dataclasses import replace

    from leaffab.dropfit.use import fitted_loss
    from leaffab.dynamics.inputs import build_model
    from leaffab.dynamics.model import drop_model
    from leaffab.dynamics.window import capture_window, margin_height
    from leaffab.dynamics.window import sensitivity as sens
    from leaffab.prediction.threshold import predict

    model, cal, eta, src = build_model(args, design)
    eta_fit, src_fit = fitted_loss(fit, model.loss_factor, model.loss_source)
    if eta_fit != model.loss_factor:
        model = replace(model, loss_factor=eta_fit, loss_source=src_fit)
    w = capture_window(model)

    def build(**kw):
        if set(kw) <= {"restitution", "loss_factor"}:
            return replace(model, **kw)
        return drop_model(design, kw.pop("calibration", cal), ball_mass_g=model.ball_mass_kg * 1000,
                          loss_factor=model.loss_factor, restitution=model.restitution, **kw)

    rows = [s.to_json_dict() for s in sens(build, model, w, cal)] if sensitivity and w.h_trigger_m else []
    pred = predict(design, cal, ball_mass_g=model.ball_mass_kg * 1000)
    return {
        "h_trigger_m": w.h_trigger_m,
        "h_escape_m": w.h_escape_m,
        "escape_search_limit_m": w.escape_limit_m,
        "margin_height_m": margin_height(w),
        "sweep": w.sweep_json(),
        "sensitivity": rows,
        "h_star_m": pred.threshold_height_m,
        "h_star_interval_m": list(pred.threshold_height_interval_m),
        "restitution": model.restitution,
        "loss_factor": model.loss_factor,
        "loss_factor_source": model.loss_source,
        "leaf_mass_g": model.tables.mass_kg * 1000,
        "ball_mass_g": model.ball_mass_kg * 1000,
        "design": design.name,
        **({} if fit is None else {"drops_fit": fit.label_json()}),
    }


def summary(doc: dict) -> str:
    def mm(v):
        return "none" if v is None else f"{v * 1000:.1f} mm"

    lines = [
        f"{doc['design']}: capture window of a {doc['ball_mass_g']:g} g ball",
        f"  h_trigger         {mm(doc['h_trigger_m'])}   (quasi-static h* = {mm(doc['h_star_m'])})",
        f"  h_escape          {mm(doc['h_escape_m'])}" + ("" if doc["h_escape_m"] is not None else
                                                           f" up to {mm(doc['escape_search_limit_m'])}"),
        f"  leaf mass         {doc['leaf_mass_g']:.2f} g; restitution {doc['restitution']:g}; loss factor "
        f"{doc['loss_factor']:.3g} ({doc['loss_factor_source']})",
        "  sweep             " + ", ".join(f"{r['height_m'] * 1000:.0f}:{r['outcome']}" for r in doc["sweep"]),
    ]
    if "drops_fit" in doc:
        lines.append("  drops fit         " + ", ".join(f"{k} = {v['value']:.4g} (default {v['default']:.4g})"
                                                        for k, v in doc["drops_fit"]["params"].items())
                     + f" from {doc['drops_fit']['file']}")
    for r in doc["sensitivity"]:
        lines.append(f"  {r['input']:<17} {r['change']}: h_trigger {mm(r['h_trigger_m'])}, h_escape {mm(r['h_escape_m'])}")
    return "\n".join(lines)


def run(args) -> int:
    design, fit = common.drops_fit(args, common.load(args))
    doc = window_document(design, args, sensitivity=not args.no_sensitivity, fit=fit)
    if args.json:
        common.print_json(doc)
    else:
        print(summary(doc))
    return 0
