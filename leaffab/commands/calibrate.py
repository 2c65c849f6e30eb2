"""``leaffab calibrate``: crease stiffness per width and rest angle from a cyclic test CSV."""

from __future__ import annotations

from leaffab.commands import common

HELP = "fit crease stiffness per width and rest angle to a cyclic single-crease test"

DESCRIPTION = (
    HELP + " (docs/model.md §7). The file (CSV/TSV/TXT/DAT or an .xls/.xlsx/.xlsm/.ods workbook) may hold "
    "displacement and force (then give the fixture: --flap-length and --initial-angle) or fold angle and crease "
    "moment; `leaffab inspect DATA` shows how it is read. The spring M = k (rest - rho) is fitted to the loading "
    "branch of the last complete cycle; kappa_per_width = k / width. Units are read from the header (N, kN, mN, "
    "lbf; mm, m, in; deg, rad; N mm, N m); a column without a unit is taken as mm, N, deg or N mm."
)


def register(sub) -> None:
    p = sub.add_parser("calibrate", help=HELP, description=DESCRIPTION)
    p.add_argument("data", metavar="DATA", help="test-machine export: CSV/TSV/TXT/DAT (any delimiter, decimal mark "
                   "and encoding) or an .xls/.xlsx/.xlsm/.ods workbook; `leaffab inspect DATA` shows how it is read")
    p.add_argument("--width", type=common.schema_number("calibration", "width_mm", "--width"), required=True,
                   metavar="MM", help="crease width of the sample (mm)")
    p.add_argument("--flap-length", type=common.schema_number("calibration", "flap_length_mm", "--flap-length"),
                   metavar="MM", help="flap length a of the fixture (mm)")
    p.add_argument("--initial-angle", type=float, metavar="DEG",
                   help="fold angle at zero displacement (deg, in (0, 180))")
    for role in ("displacement", "force", "cycle", "angle", "moment"):
        p.add_argument(f"--{role}-col", metavar="NAME",
                       help=f"name of the {role} column (with or without its unit), if not recognised"
                       + ("; 'none' ignores the machine's cycle column and counts cycles from the displacement "
                          "reversals" if role == "cycle" else ""))
    common_reading_flags(p)
    p.add_argument("-o", "--output", metavar="CAL.json", help="write the result as JSON")
    p.add_argument("--plot", metavar="FILE", help="write the figure (.png, .svg or .pdf)")
    p.add_argument("--json", action="store_true", help="print the JSON result instead of the summary")
    p.set_defaults(run=run)


def common_reading_flags(p) -> None:
    """--sheet, --block, --specimen: shared with `leaffab inspect`, which reads the same way."""
    p.add_argument("--sheet", metavar="NAME", help="workbook sheet, by name or number (default: the first sheet "
                   "holding a table of numbers)")
    p.add_argument("--block", type=int, metavar="N", help="data block N of the file (default: the first block)")
    p.add_argument("--specimen", type=int, metavar="N", help="the block labelled specimen N")


def run(args) -> int:
    import json

    from leaffab import atomic
    from leaffab.calibration import calibrate_file

    plot_fmt = None
    if args.plot:
        from leaffab.calibration.plot import FORMATS

        plot_fmt = common.require_suffix(args.plot, FORMATS, "--plot").suffix.lower().lstrip(".")
    if args.output:
        common.require_suffix(args.output, (".json",), "-o")
    result = calibrate_file(
        args.data,
        width_mm=args.width,
        flap_length_mm=args.flap_length,
        initial_angle_deg=args.initial_angle,
        columns={r: getattr(args, f"{r}_col") for r in ("displacement", "force", "cycle", "angle", "moment")},
        sheet=args.sheet, block=args.block, specimen=args.specimen,
    )
    doc = result.to_json_dict()
    outputs = {}
    if args.output:
        outputs[args.output] = (json.dumps(doc, indent=2, allow_nan=False) + "\n").encode()
    if plot_fmt:
        from leaffab.calibration.plot import calibration_figure

        outputs[args.plot] = calibration_figure(result, fmt=plot_fmt)
    atomic.write_many(outputs, protect=common.inputs(args))
    if args.json:
        common.print_json(doc)
    else:
        print(result.summary())
    return 0
