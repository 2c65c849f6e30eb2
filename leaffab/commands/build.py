"""``leaffab build``: everything for one design in one folder."""

from __future__ import annotations

from pathlib import Path

from leaffab.commands import common
from leaffab.commands.cut import add_format_arguments
from leaffab.commands.pattern import add_fold_to_argument

HELP = ("build everything for a design into one folder (crease pattern FOLD and SVG, per-layer cut files, "
        "manifest.json, assembly.md, calibration from the design's [calibration] data, prediction.json and "
        "the HTML report)")


def register(sub) -> None:
    p = sub.add_parser("build", help=HELP, description=HELP + ".")
    common.add_design_argument(p, optional=True)
    p.add_argument("-o", "--output", default="leaffab-out", metavar="OUTDIR",
                   help="output folder (default: ./leaffab-out)")
    add_format_arguments(p)
    add_fold_to_argument(p)
    common.add_drops_fit_argument(p)
    common.add_design_space_grid_argument(p)
    p.set_defaults(run=run)


def run(args) -> int:
    import sys

    from leaffab.build import build
    from leaffab.commands.cut import parse_formats

    formats = parse_formats(args.format)
    grid = common.design_space_grid(args)
    outdir = Path(args.output)  # an empty -o is refused by the CLI, never read as "."
    design = common.load(args)
    fitted, fit = common.drops_fit(args, design)
    written, notes = build(fitted, outdir, protect=common.inputs(args, design), progress=common.progress,
                           formats=formats, fold_to=args.fold_to, dxf_version=args.dxf_version, space_grid=grid,
                           drops_fit=fit)
    for path in written:
        print(path)
    for note in notes:
        print(f"leaffab: note: {note}", file=sys.stderr)
    return 0
