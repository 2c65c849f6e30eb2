"""``leaffab pattern``: the flat crease pattern as FOLD or ORIPA .cp (and optionally SVG)."""

from __future__ import annotations

from leaffab.commands import common

HELP = "write the flat crease pattern as FOLD JSON or ORIPA .cp (and SVG for Origami Simulator)"


def add_fold_to_argument(p) -> None:
    from leaffab.exports.fold_target import FOLD_TO

    p.add_argument("--fold-to", choices=FOLD_TO, metavar="|".join(FOLD_TO),
                   help="state the FOLD file's edges_foldAngle fold the pattern to in Origami Simulator: the "
                   "closed or open stable state of the energy landscape, or full (end of the closed branch); "
                   "default closed (full for a design without a closed stable state)")


def register(sub) -> None:
    p = sub.add_parser("pattern", help=HELP, description=HELP + ". Coordinates in mm.")
    common.add_design_argument(p)
    p.add_argument("-o", "--output", required=True, metavar="PATTERN.fold|PATTERN.cp",
                   help="FOLD file (mm, with target fold angles) or ORIPA crease pattern (.cp: 1 border, 2 "
                   "mountain, 3 valley lines, mm) to write")
    p.add_argument(
        "--svg",
        metavar="FILE",
        help="also write the pattern as SVG at true scale (mm): red mountain, blue valley, black border",
    )
    add_fold_to_argument(p)
    p.set_defaults(run=run)


def _target(design, fold_to):
    from leaffab.exports.fold_target import chosen_fold_target

    return chosen_fold_target(design, fold_to)


def run(args) -> int:
    import sys

    from leaffab import atomic
    from leaffab.errors import LeaffabError
    from leaffab.pattern import pattern_for
    from leaffab.pattern.svg import crease_pattern_svg

    out = common.require_suffix(args.output, (".fold", ".cp"), "-o")
    if args.svg:
        common.require_suffix(args.svg, (".svg",), "--svg")
    if out.suffix.lower() == ".cp" and args.fold_to is not None:
        raise LeaffabError(f"--fold-to {args.fold_to}: a .cp file has no fold angles; write a .fold file")
    design = common.load(args)
    pattern = pattern_for(design)
    title = f"{design.name} crease pattern"
    target = None
    if out.suffix.lower() == ".cp":
        from leaffab.pattern.cp import cp_text

        outputs = {out: cp_text(pattern).encode()}
    else:
        from leaffab.exports.fold_target import target_fold_json

        target, note = _target(design, args.fold_to)
        if note:
            print(f"leaffab: note: {note}", file=sys.stderr)
        outputs = {out: target_fold_json(pattern, target, title=title).encode()}
    if args.svg:
        if target is None:
            target, note = _target(design, None)
            if note:
                print(f"leaffab: note: {note} (the SVG's fold angles)", file=sys.stderr)
        from leaffab.exports.fold_target import target_fold_angles_rad

        outputs[args.svg] = crease_pattern_svg(pattern, title=title,
                                               fold_angles_rad=target_fold_angles_rad(pattern, target.psi_rad))
    atomic.write_many(outputs, protect=common.inputs(args, design))
    return 0
