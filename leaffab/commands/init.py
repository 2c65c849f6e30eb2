"""``leaffab init``: start a design from a bundled template."""

from __future__ import annotations

from leaffab.commands import common

HELP = "write a new design file from a bundled template (paper-prototype or theory-identical-kappa)"


def register(sub) -> None:
    p = sub.add_parser("init", help=HELP, description=HELP + ". The copy keeps the template's comments; the "
                       "template's bundled test data are copied beside it, and its [calibration] data names the copy.")
    p.add_argument("output", nargs="?", metavar="DESIGN.toml", help="design file to create (it must not exist)")
    p.add_argument("--template", default="paper-prototype", metavar="NAME",
                   help="template to start from (default paper-prototype; see --list)")
    p.add_argument("--list", action="store_true", help="list the bundled templates and exit")
    p.set_defaults(run=run)


def run(args) -> int:
    from pathlib import Path

    from leaffab import atomic
    from leaffab.design.template import template_files
    from leaffab.errors import LeaffabError
    from leaffab.resources import template_names

    if args.list:
        print("\n".join(template_names()))
        return 0
    if not args.output:
        raise LeaffabError("init needs the design file to write, e.g. 'leaffab init my-leaf.toml'")
    out = common.require_suffix(args.output, (".toml",), "DESIGN.toml")
    if Path(out).exists():
        raise LeaffabError(f"{out}: already exists; leaffab init never overwrites a file")
    files = template_files(args.template, destination=Path(out))
    for path in atomic.write_many(files):
        print(path)
    return 0
