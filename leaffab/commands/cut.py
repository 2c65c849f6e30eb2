"""``leaffab cut``: one laser-cut file per layer, plus manifest.json and assembly.md."""

from __future__ import annotations

import sys
from pathlib import Path

from leaffab.commands import common
from leaffab.errors import LeaffabError

HELP = "write one laser-cut file per layer (DXF, SVG, PDF and/or LightBurn, mm), manifest.json and assembly.md"


def register(sub) -> None:
    p = sub.add_parser("cut", help=HELP, description=HELP + ". Contours are kerf-compensated.")
    common.add_design_argument(p)
    p.add_argument("-o", "--output", required=True, metavar="OUTDIR", help="output folder")
    add_format_arguments(p)
    p.add_argument("--kerf", type=common.schema_number("fabrication", "kerf_mm", "--kerf"), metavar="MM", help="laser kerf in mm (default: [fabrication].kerf_mm)")
    p.set_defaults(run=run)


def add_format_arguments(p) -> None:
    """``--format`` and ``--dxf-version``, shared with ``leaffab build``."""
    from leaffab.writers import DXF_VERSIONS, FORMATS

    p.add_argument("--format", default="dxf,svg", metavar=",".join(FORMATS),
                   help="comma-separated cut-file formats: dxf, svg, pdf (one 1:1 vector page per layer), lbrn2 "
                   "(one LightBurn project per layer) (default: dxf,svg)")
    p.add_argument("--dxf-version", default=DXF_VERSIONS[0], choices=DXF_VERSIONS, metavar="|".join(DXF_VERSIONS),
                   help="DXF flavour: R2010 (default), or R12 for older laser programs (labels as engraved "
                   "polylines, no TEXT)")


def parse_formats(text: str) -> tuple[str, ...]:
    from leaffab.writers import FORMATS

    fmts = tuple(dict.fromkeys(f.strip().lower() for f in text.split(",") if f.strip()))
    bad = [f for f in fmts if f not in FORMATS]
    if not fmts or bad:
        raise LeaffabError(f"--format {text}: expected a comma-separated list of {', '.join(FORMATS)}")
    return fmts


def run(args) -> int:
    from leaffab import atomic
    from leaffab.asbuilt import fabricate
    from leaffab.fabrication.cutset import cut_outputs

    formats = parse_formats(args.format)
    if args.kerf is not None and not args.kerf >= 0:
        raise LeaffabError(f"--kerf {args.kerf:g}: expected a kerf width >= 0 mm")
    outdir = Path(args.output)  # an empty -o is refused by the CLI, never read as "."
    design = common.load(args)
    import json

    from leaffab.fabrication.manifest import manifest_notes

    outputs = cut_outputs(design, fab=fabricate(design, kerf_mm=args.kerf), formats=formats,
                          dxf_version=args.dxf_version)
    written, notes = atomic.publish_folder(outdir, outputs, protect=common.inputs(args, design))
    for path in written:
        print(path)
    for note in manifest_notes(json.loads(outputs["manifest.json"])) + notes:
        print(f"leaffab: note: {note}", file=sys.stderr)
    return 0
