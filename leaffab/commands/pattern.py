"""``leaffab pattern``: the flat crease pattern as FOLD (and optionally SVG)."""

from __future__ import annotations

from leaffab.commands import common

HELP = "write the flat crease pattern as FOLD JSON (and SVG for Origami Simulator)"


def register(sub) -> None:
    p = sub.add_parser("pattern", help=HELP, description=HELP + ". Coordinates in mm.")
    common.add_design_argument(p)
    p.add_argument("-o", "--output", required=True, metavar="PATTERN.fold", help="FOLD file to write (mm)")
    p.add_argument(
        "--svg",
        metavar="FILE",
        help="also write the pattern as SVG at true scale (mm): red mountain, blue valley, black border",
    )
    p.set_defaults(run=run)


def run(args) -> int:
    from leaffab import atomic
    from leaffab.pattern import pattern_for
    from leaffab.pattern.fold import fold_json
    from leaffab.pattern.svg import crease_pattern_drawing
    from leaffab.writers.svg import render_svg

    common.require_suffix(args.output, (".fold",), "-o")
    if args.svg:
        common.require_suffix(args.svg, (".svg",), "--svg")
    design = common.load(args)
    pattern = pattern_for(design)
    title = f"{design.name} crease pattern"
    outputs = {args.output: fold_json(pattern, title=title).encode()}
    if args.svg:
        outputs[args.svg] = render_svg(crease_pattern_drawing(pattern, title=title))
    atomic.write_many(outputs, protect=common.inputs(args, design))
    return 0
