"""``leaffab design-for``: from an object and a drop height to the designs that cut on the bed and
hold the object with the largest margin (docs/model.md §11)."""

from __future__ import annotations

from leaffab.commands import common

HELP = "search the design values for leaves that cut on the bed and catch a given object from a given height"


def register(sub) -> None:
    p = sub.add_parser("design-for", help=HELP, description=HELP + " (README: design-for). Writes the top K designs "
                       "as TOML files that leaffab build takes, and DIR/design-for.json and .html comparing them.")
    from leaffab.commands.quantities import BALL_BARE_ABOVE_G, design_option, drop_height

    p.add_argument("--object-mass", type=design_option("ball", "mass_g", "--object-mass", bare_above=BALL_BARE_ABOVE_G),
                   required=True, metavar="G", help="the object's mass (g, or with its unit: 22.3g, 0.0223kg)")
    p.add_argument("--object-radius", type=design_option("ball", "radius_mm", "--object-radius"), required=True,
                   metavar="MM", help="the object's radius (mm, or with its unit)")
    p.add_argument("--drop-height", type=drop_height("--drop-height"), required=True, metavar="MM",
                   help="the drop height (mm, or with its unit: 500mm, 0.5m), plate to the object's bottom")
    p.add_argument("--bed", metavar="WxH", help="the laser bed, width x height in mm (default: the stack's "
                   "[fabrication] sheet_mm)")
    stack = p.add_mutually_exclusive_group()
    stack.add_argument("--template", metavar="NAME", help="take the stack, fabrication settings, PET spring and "
                       "calibration from this bundled template (default paper-prototype)")
    stack.add_argument("--stack", metavar="DESIGN.toml", help="take them from this design file instead")
    p.add_argument("--fix", action="append", default=[], metavar="KEY=VALUE",
                   help="pin a design value (e.g. pattern.n_cell=5, pet.creases='[\"boundary\"]'); repeatable")
    p.add_argument("--range", action="append", default=[], metavar="KEY=LO:HI[:STEP]",
                   help="search a value over another range (pattern.L2_mm and pattern.outer_length_mm as multiples of "
                   "L1); repeatable")
    common.add_drops_fit_argument(p)
    p.add_argument("--top", type=int, default=3, metavar="K", help="how many designs to write (default 3)")
    p.add_argument("-o", "--output", required=True, metavar="DIR", help="output folder")
    p.add_argument("--json", action="store_true", help="print design-for.json to standard output")
    p.add_argument("--workers", type=int, metavar="N", help="local worker processes (default: the CPUs this process "
                   "may use)")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="evaluate on this Dask cluster instead")
    p.add_argument("--samples", type=int, default=None, metavar="N",
                   help="designs of the coarse Latin hypercube (default 48)")
    p.add_argument("--seed", type=int, default=0, metavar="N", help="seed of the Latin hypercube (default 0)")
    p.add_argument("--max-evaluations", type=int, default=None, metavar="N",
                   help="designs evaluated at most, bands aside (default 240)")
    p.set_defaults(run=run)


def _bed(text: str):
    from leaffab.errors import LeaffabError

    parts = text.lower().replace("×", "x").split("x")
    try:
        w, h = (float(x) for x in parts)
    except ValueError:
        raise LeaffabError(f"--bed {text}: expected WIDTHxHEIGHT in mm, e.g. --bed 610x457") from None
    import math

    if not (math.isfinite(w) and math.isfinite(h) and w > 0 and h > 0):
        raise LeaffabError(f"--bed {text}: expected a width and a height > 0 mm")
    return (w, h)


def _checked(name: str, value, option: str):
    """``value`` against the schema's range for design key ``name``, the error naming ``option``."""
    from leaffab.errors import LeaffabError
    from leaffab.sweep.keys import check_value, design_key

    try:
        return check_value(design_key(name, where=option), value, where=option)
    except LeaffabError as exc:
        raise LeaffabError(f"{option} {value:g}: " + str(exc).split(": ", 1)[-1]) from None


def run(args) -> int:
    from pathlib import Path
    from types import SimpleNamespace

    from leaffab.design.loader import load_design, parse_toml
    from leaffab.designfor import space as S
    from leaffab.dynamics.simulate import MAX_HEIGHT_M
    from leaffab.errors import LeaffabError
    from leaffab.inputfiles import read_input
    from leaffab.resources import template_path

    mass = _checked("ball.mass_g", args.object_mass, "--object-mass")
    radius = _checked("ball.radius_mm", args.object_radius, "--object-radius")
    if not 0 < args.drop_height <= MAX_HEIGHT_M * 1000:
        raise LeaffabError(f"--drop-height {args.drop_height:g}: must lie in (0, {MAX_HEIGHT_M * 1000:g}] mm, the drop "
                           "model's heights")
    if args.top < 1:
        raise LeaffabError(f"--top {args.top}: expected at least 1 design")
    for flag, value, least in (("--workers", args.workers, 1), ("--samples", args.samples, 1),
                               ("--max-evaluations", args.max_evaluations, 1), ("--seed", args.seed, 0)):
        if value is not None and value < least:
            raise LeaffabError(f"{flag} {value}: expected at least {least}")
    if args.scheduler is not None and args.workers is not None:
        raise LeaffabError("--scheduler and --workers exclude each other (the cluster has its own workers)")
    if args.stack:
        base_path = Path(args.stack)
        stack_name = base_path.name
    else:
        from leaffab.resources import template_names

        name = args.template or "paper-prototype"
        if name not in template_names():
            raise LeaffabError(f"--template {name!r}: no such template (bundled: {', '.join(template_names())})")
        base_path = template_path(name)
        stack_name = f"the bundled template {name}"
    base = load_design(base_path)
    base_data = parse_toml(read_input(base_path, what="design file"), where=str(base_path))
    bed = _bed(args.bed) if args.bed else tuple(base.fabrication.sheet_mm)
    side = S.usable_side_mm(bed, pin_diameter_mm=base.fabrication.pin_diameter_mm,
                            pin_clearance_mm=base.fabrication.pin_clearance_mm)
    r_max = S.max_object_radius_mm(side)
    if radius > r_max:
        raise LeaffabError(f"--object-radius {radius:g}: the object is larger than any leaf the {bed[0]:g} x {bed[1]:g} "
                           f"mm bed allows (a leaf that fits holds an object of radius at most {r_max:.0f} mm; "
                           "docs/model.md §11)")
    fix = S.parse_fix(args.fix)
    S.parse_ranges(args.range, fixed=fix)  # bad ranges fail before the calibration runs

    from leaffab.dynamics.answer import inputs_from_args
    from leaffab.prediction.design_pet import design_pet_values
    from leaffab.sweep.evaluate import from_drop_inputs

    # As `leaffab drop` resolves the written files: the stack's own [calibration], if it has one,
    # and the drops fit (--drops-fit, else the stack's [dynamics] drops_fit) with its values in place
    # (docs/model.md §10); each design is evaluated with them and names the fit, as tune's do.
    from leaffab.dropfit.use import fitted_drop_inputs, other_ball_note
    from leaffab.sweep.evaluate import inputs_for_keys
    from leaffab.sweep.keys import with_values

    fitted_base, fit = common.drops_fit(args, base)
    drop_inputs = fitted_drop_inputs(inputs_from_args(SimpleNamespace(calibration=None, no_calibration=False),
                                                      fitted_base), fit)
    eval_inputs = inputs_for_keys(from_drop_inputs(drop_inputs), fix, fit=fit, where="--fix")
    cal, eta, src = drop_inputs.calibration, drop_inputs.loss_factor, drop_inputs.loss_source
    if "dynamics.loss_factor" in fix:  # every design holds the pinned value (inputs_for_keys)
        eta, src = float(fix["dynamics.loss_factor"]), "--fix dynamics.loss_factor"
    other_ball = other_ball_note(fit, mass, radius)
    if other_ball is not None:  # said now, before minutes of search
        import sys

        print(f"leaffab: note: {other_ball}", file=sys.stderr)
    eval_data, written_data = base_data, base_data
    if fit is not None:
        eval_data = with_values(base_data, {**fit.values, "dynamics.drops_fit": str(fit.path.resolve())})
        written_data = with_values(base_data, {"dynamics.drops_fit": str(fit.path.resolve())})
    if cal is not None:
        pet_values = (cal.kappa_per_width, cal.rest_angle_deg)
    else:
        try:
            own = design_pet_values(base)
            pet_values = (own.kappa_per_width, own.rest_angle_deg)
        except LeaffabError:
            pet_values = None
    design_name = f"{base.name}-for-{mass:g}g-r{radius:g}mm"
    fixed = {"design.name": design_name, "ball.mass_g": mass, "ball.radius_mm": radius,
             "fabrication.sheet_mm": list(bed), **fix}
    space = S.search_space(base, radius_mm=radius, bed_mm=bed, fixed=fixed, pet_values=pet_values,
                           ranges=S.parse_ranges(args.range, fixed=fixed))

    from leaffab.designfor.search import DEFAULT_MAX_EVALUATIONS, DEFAULT_SAMPLES, Evaluator, Settings, search
    from leaffab.sweep.engine import Engine

    # the names the search may write, refused now if one is an input: not after minutes of search
    from leaffab import atomic

    protect = (base_path, *common.inputs(args, base))
    for name in ("design-for.json", "design-for.html", "evaluated.csv", "closest.toml",
                 *(f"design-{i}.toml" for i in range(1, (args.top or 1) + 1))):
        atomic.check_target(Path(args.output) / name, protect)

    settings = Settings(samples=args.samples or DEFAULT_SAMPLES, seed=args.seed,
                        max_evaluations=args.max_evaluations or DEFAULT_MAX_EVALUATIONS, top=args.top)
    h = args.drop_height / 1000.0
    start = {"pattern.n_cell": base.pattern.n_cell, "pattern.L1_mm": base.pattern.L1_mm,
             "pattern.L2_mm": base.pattern.L2_mm, "pattern.outer_length_mm": base.pattern.outer_length_mm,
             "pet.creases": tuple(base.pet.creases), "pet.cut_length_mm": base.pet.cut_length_mm,
             "pet.gap_mm": base.pet.gap_mm} | {k: v for k, v in fix.items()}
    from leaffab.sweep.engine import available_cpus

    workers = args.workers if args.workers is not None else available_cpus()
    with Engine(workers=workers, scheduler=args.scheduler) as engine:
        evaluator = Evaluator(space=space, base_data=eval_data, base_source=str(base_path),
                              inputs=eval_inputs, engine=engine,
                              drop_height_m=h, progress=common.progress(args))
        result = search(evaluator, settings, start_values=start)

    from leaffab.designfor.output import Query

    b = fitted_base.ball
    contact = {"modulus_MPa": b.modulus_MPa, "poisson_ratio": b.poisson_ratio, "restitution": b.restitution,
               "restitution_speed_m_s": b.restitution_speed_m_s}
    fitted_ball = sorted(k for k in (fit.values if fit is not None else ()) if k.startswith("ball."))
    contact_source = "the stack's [ball] values" + (
        f", with {', '.join(fitted_ball)} fitted to the drops of {fit.path.name} (the ball dropped there)"
        if fitted_ball else "")
    query = Query(mass, radius, h, bed, stack_name, contact, eta, src, None if cal is None else cal.to_json_dict(),
                  drop_inputs.synthetic, contact_source=contact_source)
    extra = {} if fit is None else {"drops_fit": {**fit.label_json(), "note": DROPS_FIT_NOTE,
                                                  "other_ball": other_ball}}
    doc, files = _outputs(result, query, space, settings, written_data, str(base_path), Path(args.output), extra=extra)

    atomic.publish_folder(Path(args.output), files, protect=protect)
    if args.json:
        common.print_json(doc)
        return 0
    if fit is not None:
        print(f"design-for: drop-model inputs {fit.summary()}")
    print(_summary(doc, args.output))
    return 0


DROPS_FIT_NOTE = ("the fitted values are used for every design searched: the crease loss factor belongs to the "
                  "stack's PET laminate and the plate values to the card tips on the plate, so they carry over to "
                  "other leaves of the same stack; fitted ball values describe the ball of those drops, which this "
                  "object is taken to be")


def _outputs(result, query, space, settings, base_data, base_source, outdir, *, extra=None):
    import json
    from dataclasses import replace
    from pathlib import Path

    from leaffab.design.loader import design_from_dict
    from leaffab.designfor.objective import REQUIREMENTS
    from leaffab.designfor.output import design_entry, html_page, toml_text
    from leaffab.pattern import pattern_for
    from leaffab.pattern.plot import crease_pattern_figure
    from leaffab.plots.output import figure_bytes
    from leaffab.sweep import store
    from leaffab.sweep.evaluate import RESULT_COLUMNS, band_source
    from leaffab.sweep.keys import with_values

    feasible = [c for c in result.ranked if c.verdict.fails is None][:settings.top]
    files: dict[str, bytes] = {}
    svgs: dict[str, bytes] = {}
    entries = []

    def write(c, name, rank, count):
        design = design_from_dict(with_values(base_data, c.values), source=Path(base_source))
        design = replace(design, description=f"leaffab design-for: design {rank} of {count} for a {query.mass_g:g} g, "
                         f"{query.radius_mm:g} mm object dropped from {query.drop_height_m * 1000:g} mm")
        files[name] = toml_text(design, c, rank=rank, count=count, query=query, space=space,
                                relative_to=outdir).encode("utf-8")
        svgs[name] = figure_bytes(crease_pattern_figure(pattern_for(design), title=f"{name}: n = {design.pattern.n_cell}"))

    for i, c in enumerate(feasible, 1):
        name = f"design-{i}.toml"
        write(c, name, i, len(feasible))
        entries.append(design_entry(c, file=name, rank=i, winner=None if i == 1 else feasible[0]))
    closest = None
    if not feasible:
        pool = list(result.ranked) or list(result.everything)
        if pool:
            best = max(pool, key=lambda c: c.verdict.rank_key())
            write(best, "closest.toml", 1, 1)
            closest = design_entry(best, file="closest.toml", rank=None)
    counts = {"evaluated": result.evaluated, "cut on the bed": 0, "cut and triggered": 0, "cut, triggered and held": 0}
    for c in result.everything:
        f = c.verdict.fails
        counts["cut on the bed"] += f != "the bed"
        counts["cut and triggered"] += f not in REQUIREMENTS[:2]
        counts["cut, triggered and held"] += f is None
    doc = {
        "designs": entries,
        "evaluated": result.evaluated,
        "banded": result.banded,
        "fails_first": result.fails_first if not feasible else None,
        "closest": closest,
        "object": {"mass_g": query.mass_g, "radius_mm": query.radius_mm, "contact": query.contact,
                   "contact_source": query.contact_source},
        "drop_height_m": query.drop_height_m,
        "bed_mm": list(query.bed_mm),
        "stack": query.stack,
        "margin_definition": "min((h - h_trigger) / b_trigger, (h_escape - h) / b_escape); b: the half of each end's band "
                             "that faces the drop height (above h_trigger, below h_escape)",
        "band": band_source(),
        "calibration_synthetic": query.synthetic,
        "loss_factor": query.loss_factor,
        "loss_factor_source": query.loss_source,
        "calibration": query.calibration,
        "counts": counts,
        "search": {"variables": [{"key": v.key, "values": v.text(), "source": v.source} for v in space.variables],
                   "fixed": {k: v for k, v in space.fixed.items() if not k.startswith(("design.", "ball.", "fabrication.sheet_mm"))},
                   "samples": settings.samples, "seed": settings.seed, "starts": settings.starts,
                   "max_evaluations": settings.max_evaluations, "relative_band_widths": result.widths},
        **(extra or {}),
    }
    files["design-for.json"] = (json.dumps(doc, indent=2, allow_nan=False) + "\n").encode("utf-8")
    files["design-for.html"] = html_page(doc, pattern_svgs=svgs).encode("utf-8")
    keys = [(v.key, "str_list" if v.key == "pet.creases" else ("int" if v.key == "pattern.n_cell" else "float"))
            for v in space.variables]
    rows = [{**{k: c.values.get(k) for k, _ in keys}, **c.row, "fails": c.verdict.fails or "",
             "margin_estimate": c.verdict.margin} for c in result.everything]
    files["evaluated.csv"] = store.to_csv(rows, [*keys, *RESULT_COLUMNS, ("fails", "str"), ("margin_estimate", "float")])
    return doc, files


def _summary(doc: dict, outdir: str) -> str:
    def mm(v):
        return "none" if v is None else f"{v * 1000:.0f} mm"

    q = doc["object"]
    head = (f"design-for: a {q['mass_g']:g} g object of radius {q['radius_mm']:g} mm from {doc['drop_height_m'] * 1000:g} mm "
            f"on a {doc['bed_mm'][0]:g} x {doc['bed_mm'][1]:g} mm bed: {doc['evaluated']} designs evaluated "
            f"({doc['banded']} banded)")
    lines = [head, f"  contact properties of the object: {q['contact_source']} ("
             + ", ".join(f"{k} = {v:g}" for k, v in q["contact"].items()) + ")"]
    if not doc["designs"]:
        c = doc["closest"]
        lines.append(f"  no design meets every requirement: {doc['fails_first']} fails first")
        if c:
            lines.append(f"  closest: {outdir}/{c['file']} (window {mm(c['h_trigger_m'])} .. {mm(c['h_escape_m'])}, "
                         f"fails {c['fails']})")
        return "\n".join(lines)
    searched = [v["key"] for v in doc["search"]["variables"]]
    for e in doc["designs"]:
        v = e["values"]
        desc = ", ".join(f"{k.split('.')[-1]} {('+'.join(v[k]) if isinstance(v[k], list) else v[k])}"
                         for k in searched if k in v)
        lines.append(f"  {outdir}/{e['file']}: margin {e['margin']:.2f}; window {mm(e['h_trigger_m'])} .. "
                     f"{mm(e['h_escape_m'])}; leaf {e['leaf_mass_g']:.1f} g; {desc}")
    lines.append(f"  comparison: {outdir}/design-for.html")
    return "\n".join(lines)
