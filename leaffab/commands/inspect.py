"""``leaffab inspect``: how a test file is read (format, encoding, blocks, columns, cycles)."""

from __future__ import annotations

from leaffab.commands import common
from leaffab.commands.calibrate import ROLE_FLAGS, add_role_flags, common_reading_flags

HELP = "show how a test-machine export is read: format, encoding, columns and their roles, cycles"
DESCRIPTION = (HELP + ". `calibrate` reads the file exactly this way; use the same --ROLE-col, --sheet, --block "
               "and --specimen flags to change what is read.")


def register(sub) -> None:
    p = sub.add_parser("inspect", help=HELP, description=DESCRIPTION)
    p.add_argument("data", metavar="DATA", help="test-machine export (text table or workbook)")
    add_role_flags(p)
    common_reading_flags(p)
    p.add_argument("--json", action="store_true", help="print the reading as JSON")
    p.set_defaults(run=run)


def run(args) -> int:
    from leaffab.calibration.inspect import inspect_file, inspect_text

    doc, extra = inspect_file(args.data, sheet=args.sheet, block=args.block, specimen=args.specimen,
                              columns={r: getattr(args, f"{r}_col") for r in ROLE_FLAGS})
    if args.json:
        common.print_json(doc)
    else:
        print(inspect_text(doc, extra, args.data))
    return 0
