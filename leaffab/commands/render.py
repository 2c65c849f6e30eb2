"""``leaffab render``: PNG pictures of the DXF layer files in a build or cut folder."""

from __future__ import annotations

from leaffab.commands import common

HELP = "draw the DXF layer files of a build or cut folder to PNG (one picture per layer)"


def register(sub) -> None:
    p = sub.add_parser("render", help=HELP, description=HELP + ", as the laser program will read them (ezdxf's "
                       "drawing add-on): lines in their layer's colour on white, bottom layer first.")
    p.add_argument("folder", metavar="OUTDIR", help="folder that leaffab build or leaffab cut wrote")
    p.add_argument("-o", "--output", metavar="DIR", help="folder for the pictures, <layer>.png (default: OUTDIR)")
    p.add_argument("--width", type=int, default=560, metavar="PX", help="picture width in pixels (default 560)")
    p.set_defaults(run=run)


def run(args) -> int:
    from pathlib import Path

    from leaffab import atomic
    from leaffab.render.layers import layer_files, render_folder

    folder = Path(args.folder)
    out = Path(args.output) if args.output else folder
    pictures = render_folder(folder, width_px=args.width, progress=common.progress(args))
    for path in atomic.write_many({out / name: data for name, data in pictures.items()},
                                  protect=tuple(layer_files(folder))):
        print(path)
    return 0
