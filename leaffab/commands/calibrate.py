"""``leaffab calibrate``: crease stiffness per width and rest angle from a cyclic test CSV."""

from __future__ import annotations

from leaffab.commands import common

HELP = "fit crease stiffness per width and rest angle to a cyclic single-crease test"

DESCRIPTION = (
    HELP + " (docs/model.md §7). The file (CSV/TSV/TXT/DAT or an .xls/.xlsx/.xlsm/.ods workbook) may hold "
    "displacement and force (then give the fixture: --flap-length and --initial-angle) or fold angle and crease "
    "moment; `leaffab inspect DATA` shows how it is read. The spring M = k (rest - rho) is fitted to the loading "
    "branch of the last complete cycle; kappa_per_width = k / width. Units are read from the header or a units "
    "row (N, kN, gf, kgf, lbf, ozf; mm, m, in; deg, rad; N mm, N m, in lbf, kgf cm; s, min, h); a force, "
    "displacement, angle or moment column without a unit is refused unless --assume-units (then mm, N, deg, "
    "N mm). Several files (replicate coupons) are pooled: each is fitted, and CAL.json holds their mean and "
    "between-specimen spread, which the prediction interval of h* uses."
)
ROLE_FLAGS = ("displacement", "force", "cycle", "angle", "moment", "time")


def register(sub) -> None:
    p = sub.add_parser("calibrate", help=HELP, description=DESCRIPTION)
    p.add_argument("data", metavar="DATA", nargs="+", help="test-machine export: CSV/TSV/TXT/DAT (any delimiter, "
                   "decimal mark and encoding) or an .xls/.xlsx/.xlsm/.ods workbook; `leaffab inspect DATA` shows how "
                   "it is read; several files (one per replicate specimen) are pooled")
    p.add_argument("--width", type=_widths, required=True, metavar="MM[,MM...]",
                   help="effective crease width w_eff of the sample (mm): the width the coupon's manifest states "
                   "(for an unperforated sample its full width); one value for every file, or one per file")
    p.add_argument("--flap-length", type=common.schema_number("calibration", "flap_length_mm", "--flap-length"),
                   metavar="MM", help="flap length a of the fixture (mm)")
    p.add_argument("--initial-angle", type=float, metavar="DEG",
                   help="fold angle at zero displacement (deg, in (0, 180))")
    add_role_flags(p)
    p.add_argument("--assume-units", action="store_true",
                   help="fit even when the force, displacement, angle or moment column names no unit (N, mm, deg, "
                   "N mm are then assumed)")
    common_reading_flags(p)
    p.add_argument("-o", "--output", metavar="CAL.json", help="write the result as JSON")
    p.add_argument("--plot", metavar="FILE", help="write the figure (.png, .svg or .pdf)")
    p.add_argument("--json", action="store_true", help="print the JSON result instead of the summary")
    p.set_defaults(run=run)


def add_role_flags(p) -> None:
    """--ROLE-col NAME|none for every role: shared with `leaffab inspect`."""
    for role in ROLE_FLAGS:
        p.add_argument(f"--{role}-col", metavar="NAME",
                       help=f"name of the {role} column (with or without its unit), if not recognised; 'none' "
                       + ("ignores the machine's cycle column and counts cycles from the reversals" if role == "cycle"
                          else f"uses no {role} column"))


def _widths(text: str) -> tuple[float, ...]:
    """One width or one per file, each in the range of [calibration] width_mm (one declaration,
    :func:`leaffab.commands.common.schema_number`)."""
    import argparse

    from leaffab.errors import LeaffabError

    parts = [t for t in text.split(",") if t.strip()]
    if not parts:
        raise LeaffabError("--width: give the sample width in mm")
    width = common.schema_number("calibration", "width_mm", "--width")
    try:
        return tuple(width(t) for t in parts)
    except argparse.ArgumentTypeError as exc:
        raise LeaffabError(f"--width {text[:60]}: {exc}; expected a width in mm, or comma-separated widths, one "
                           "per file") from None


def common_reading_flags(p) -> None:
    """--sheet, --block, --specimen: shared with `leaffab inspect`, which reads the same way."""
    p.add_argument("--sheet", metavar="NAME", help="workbook sheet, by name or number (default: the first sheet "
                   "holding a table of numbers)")
    p.add_argument("--block", type=int, metavar="N", help="data block N of the file (default: the first block)")
    p.add_argument("--specimen", type=int, metavar="N", help="the block labelled specimen N")


def run(args) -> int:
    import json

    from leaffab.errors import LeaffabError

    from leaffab import atomic
    from leaffab.calibration import calibrate_file

    plot_fmt = None
    if args.plot:
        from leaffab.calibration.plot import FORMATS

        plot_fmt = common.require_suffix(args.plot, FORMATS, "--plot").suffix.lower().lstrip(".")
    if args.output:
        common.require_suffix(args.output, (".json",), "-o")
    files = list(args.data)
    widths = args.width
    if len(widths) not in (1, len(files)):
        raise LeaffabError(f"--width {','.join(f'{w:g}' for w in widths)}: give one width, or one per file "
                           f"({len(files)} files)")
    if len(widths) == 1:
        widths = widths * len(files)
    results = [calibrate_file(
        path,
        width_mm=width,
        flap_length_mm=args.flap_length,
        initial_angle_deg=args.initial_angle,
        columns={r: getattr(args, f"{r}_col") for r in ROLE_FLAGS},
        sheet=args.sheet, block=args.block, specimen=args.specimen, assume_units=args.assume_units,
    ) for path, width in zip(files, widths)]
    if len(results) == 1:
        result = results[0]
    else:
        from leaffab.calibration.pool import pool

        result = pool(results)
    doc = result.to_json_dict()
    outputs = {}
    if args.output:
        outputs[args.output] = (json.dumps(doc, indent=2, allow_nan=False) + "\n").encode()
    if plot_fmt:
        from leaffab.calibration.plot import calibration_figure, pooled_figure

        outputs[args.plot] = (calibration_figure(result, fmt=plot_fmt) if len(results) == 1
                              else pooled_figure(result, fmt=plot_fmt))
    atomic.write_many(outputs, protect=common.inputs(args))
    if args.json:
        common.print_json(doc)
    else:
        print(result.summary())
    return 0
