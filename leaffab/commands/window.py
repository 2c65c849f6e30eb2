"""``leaffab window``: the capture window [h_trigger, h_escape] and, with --band, its band."""

from __future__ import annotations

from leaffab.commands import common

HELP = "find the capture window: the lowest drop height that triggers and the lowest above it that escapes"


def register(sub) -> None:
    p = sub.add_parser("window", help=HELP, description=HELP + " (docs/model.md §9). h_escape is searched "
                       "up to 3 h_trigger (at most 10 m) and is null if no height up to there escapes.")
    common.add_design_argument(p)
    common.add_calibration_arguments(p)
    common.add_ball_mass_argument(p)
    common.add_ball_radius_argument(p)
    common.add_drops_fit_argument(p)
    p.add_argument("--band", action="store_true",
                   help="add h_trigger_band_m and h_escape_band_m: each uncertain input at its range ends, one at a "
                   "time (docs/model.md §9); fills 'sensitivity' with those runs")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(run=run)


def window_document(design, args=None, *, band: bool = False, fit=None) -> dict:
    """The ``leaffab window --json`` object for the command-line arguments ``args``; ``fit``: the
    drops fit whose values ``design`` holds (docs/model.md §10), labelled in the object."""
    from leaffab.dropfit.use import fitted_drop_inputs
    from leaffab.dynamics.answer import inputs_from_args
    from leaffab.dynamics.answer import window_document as document

    inputs = fitted_drop_inputs(inputs_from_args(args, design), fit)
    doc = document(design, inputs, band=band, progress=common.progress(args))
    if fit is not None:
        doc["drops_fit"] = fit.label_json()
    return doc


def summary(doc: dict) -> str:
    from leaffab.dynamics.answer import sentence

    def mm(v):
        return "none" if v is None else f"{v * 1000:.1f} mm"

    lines = [
        f"{doc['design']}: a {doc['ball_mass_g']:g} g ball {sentence(doc)}",
        f"  h_trigger         {mm(doc['h_trigger_m'])}   (quasi-static h* = {mm(doc['h_star_m'])})",
        f"  h_escape          {mm(doc['h_escape_m'])}" + ("" if doc["h_escape_m"] is not None else
                                                           f" up to {mm(doc['escape_search_limit_m'])}"),
    ]
    if "h_trigger_band_m" in doc:
        lo, hi = doc["h_trigger_band_m"]
        lines.append(f"  h_trigger band    {mm(lo)} .. {mm(hi)}")
        elo, ehi = doc["h_escape_band_m"]
        lines.append(f"  h_escape band     {mm(elo)} .. {mm(ehi)}")
    lines += [
        f"  leaf mass         {doc['leaf_mass_g']:.2f} g; restitution {doc['restitution']:g}; loss factor "
        f"{doc['loss_factor']:.3g} ({doc['loss_factor_source']})",
        "  sweep             " + ", ".join(f"{r['height_m'] * 1000:.0f}:{r['outcome']}" for r in doc["sweep"]),
    ]
    if doc["calibration_synthetic"]:
        lines.append("  note: the calibration comes from SYNTHETIC data; its numbers stand in for a real test")
    if "drops_fit" in doc:
        lines.append("  drops fit         " + ", ".join(f"{k} = {v['value']:.4g} (default {v['default']:.4g})"
                                                        for k, v in doc["drops_fit"]["params"].items())
                     + f" from {doc['drops_fit']['file']}")
    lines += [f"  note: {note}" for note in doc["notes"]]
    for r in doc["sensitivity"]:
        lines.append(f"  {r['input']:<17} {r['change']}: h_trigger {mm(r['h_trigger_m'])}, h_escape {mm(r['h_escape_m'])}")
    return "\n".join(lines)


def run(args) -> int:
    design, fit = common.drops_fit(args, common.load(args))
    doc = window_document(design, args, band=args.band, fit=fit)
    if args.json:
        common.print_json(doc)
    else:
        print(summary(doc))
    return 0
