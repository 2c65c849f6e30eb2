"""Argument helpers shared by the subcommands."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from leaffab.errors import LeaffabError


def add_design_argument(parser) -> None:
    """``DESIGN``: every command that takes one defaults to the bundled paper prototype."""
    parser.add_argument("design", nargs="?", metavar="DESIGN",
                        help="design file (TOML); default: the bundled paper prototype")


def design_path(args) -> Path:
    """The design file named on the command line, or the bundled paper prototype."""
    if getattr(args, "design", None):
        return Path(args.design)
    from leaffab.resources import template_path

    return template_path("paper-prototype")


def load(args):
    """Load the design named by ``args.design`` (see :func:`design_path`) and check every output
    path of the command against it (:func:`check_outputs`) before any work."""
    from leaffab.design import load_design

    design = load_design(design_path(args))
    check_outputs(args, design)
    radius = getattr(args, "design_ball_radius", None)
    if radius is not None:  # --ball-radius: the object dropped is this design's [ball] with that radius
        from dataclasses import replace

        design = replace(design, ball=replace(design.ball, radius_mm=float(radius)))
    return design


OUTPUT_OPTIONS = ("output", "svg", "csv", "plot", "plot_family", "plot_path", "fold", "gif")
"""``args`` attributes that name an output file (``output`` is a folder for build, cut and coupon)."""


def check_outputs(args, design=None) -> None:
    """The one check every writing command shares: no output path may be an input of the run (a file
    named on the command line, the design, a file the design names, any file read so far), a
    folder, a device or a FIFO. The CLI calls it before the command runs and :func:`load` again
    once the design is known; :mod:`leaffab.atomic` repeats it when the files are written."""
    from leaffab.atomic import check_target

    protect = inputs(args, design)
    for dest in OUTPUT_OPTIONS:
        value = getattr(args, dest, None)
        if isinstance(value, str) and value.strip() and not Path(value).is_dir():
            check_target(Path(value), protect)


def inputs(args, design=None) -> tuple[Path, ...]:
    """Every input file of this run, so that no output overwrites one: the files named on the
    command line and every file the design names (its own file, its ``[calibration]`` data),
    whether or not this command reads them."""
    out = []
    for name in ("design", "calibration", "drops", "data", "drops_file", "drops_fit"):
        v = getattr(args, name, None)
        if v:
            out += [Path(x) for x in v] if isinstance(v, (list, tuple)) else [Path(v)]  # calibrate A B C
    if design is not None:
        if design.source is not None:
            out.append(Path(design.source))
        if design.calibration is not None:
            out.append(Path(design.calibration.data))
        if getattr(design.dynamics, "drops_fit", None) is not None:
            out.append(Path(design.dynamics.drops_fit))
    return tuple(out)


def print_json(obj) -> None:
    json.dump(obj, sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write("\n")


def require_suffix(path: str, suffixes: tuple[str, ...], option: str) -> Path:
    p = Path(path)
    if p.suffix.lower() not in suffixes:
        raise LeaffabError(f"{option} {path}: expected a file ending in {' or '.join(suffixes)}")
    return p


def add_ball_mass_argument(parser) -> None:
    """``--ball-mass G`` of the commands that drop a ball (predict, drop, window)."""
    from leaffab.commands.quantities import BALL_BARE_ABOVE_G, design_option

    # the schema's range of [ball] mass_g (one declaration), in g or with its unit
    parser.add_argument("--ball-mass", type=design_option("ball", "mass_g", "--ball-mass", bare_above=BALL_BARE_ABOVE_G),
                        metavar="G", help="ball mass (g, or with its unit: 22.3g, 0.0223kg); default: the design's "
                        "[ball] mass_g")


def add_ball_radius_argument(parser) -> None:
    """``--ball-radius MM`` of the commands that drop a ball (predict, drop, window): applied to the
    design's ``[ball]`` when it is loaded (:func:`load`)."""
    from leaffab.commands.quantities import design_option

    # its own dest: `drops next --ball-radius` is the next drop's ball, which load() must not apply
    parser.add_argument("--ball-radius", dest="design_ball_radius", metavar="MM",
                        type=design_option("ball", "radius_mm", "--ball-radius"),
                        help="ball radius (mm, or with its unit: 35mm, 3.5cm); default: the design's [ball] radius_mm")


def add_progress_arguments(parser, *, default=None) -> None:
    """``-q/--quiet`` and ``--progress-json`` (:mod:`leaffab.commands.progressbar`). The top-level
    parser gives them their defaults; a command or subcommand repeats them with ``default``
    ``argparse.SUPPRESS`` (the default here) so that they may follow the command too."""
    import argparse

    default = argparse.SUPPRESS if default is None else default
    parser.add_argument("-q", "--quiet", action="store_true", default=default,
                        help="show no progress (progress shows on a terminal only, on stderr)")
    parser.add_argument("--progress-json", action="store_true", default=default,
                        help="write progress as one JSON object per line on stderr, prefixed 'leaffab: progress ' "
                        "(for programs that run leaffab)")


def add_drops_fit_argument(parser) -> None:
    """``--drops-fit FIT.json`` of the commands that use a drops fit (docs/model.md §10)."""
    parser.add_argument("--drops-fit", metavar="FIT.json", help="use the values 'leaffab drops fit' fitted to your "
                        "drops in place of the design keys they name; default: the design's [dynamics] drops_fit")


def drops_fit(args, design):
    """(the design with the fitted values in place, the fit or None): ``--drops-fit``, else the
    design's ``[dynamics] drops_fit``."""
    from leaffab.dropfit.use import fit_for, fitted_design

    fit = fit_for(args, design)
    return fitted_design(design, fit), fit


def add_design_space_grid_argument(parser) -> None:
    """``--design-space-grid N`` of the commands that write the report (build, report)."""
    parser.add_argument("--design-space-grid", metavar="N",
                        help="points per axis of the report's design-space map (2 to 20; default: the "
                        "LEAFFAB_DESIGN_SPACE_GRID environment variable, else 5)")


def design_space_grid(args) -> int:
    """The design-space grid of this run (flag, else environment, else the default)."""
    from leaffab.asbuilt.design_space import grid_points

    return grid_points(getattr(args, "design_space_grid", None))


def add_calibration_arguments(parser) -> None:
    parser.add_argument(
        "--calibration",
        metavar="CAL.json|DATA.csv",
        help="crease calibration for the PET creases: a 'leaffab calibrate' JSON, or a test CSV calibrated on "
        "the fly with the design's [calibration] fixture values; default: the design's [calibration] section "
        "if it has one, else the design's own crease values",
    )
    parser.add_argument(
        "--no-calibration",
        action="store_true",
        help="ignore the design's [calibration] section and use its own crease values",
    )


def calibration_inputs(args, design):
    """(calibration values, full calibration result or None) this run uses; see
    :func:`add_calibration_arguments` and :func:`leaffab.prediction.calibrated.resolve_calibration`."""
    from leaffab.prediction.calibrated import resolve_calibration

    return resolve_calibration(design, calibration=args.calibration, no_calibration=args.no_calibration)


def calibration(args, design):
    """The calibration values this run uses, or None (see :func:`calibration_inputs`)."""
    return calibration_inputs(args, design)[0]


def progress(args):
    """The run's progress callback (:mod:`leaffab.progress`), which the CLI makes from ``--quiet``
    and ``--progress-json`` (:mod:`leaffab.commands.progressbar`); silent for a caller's own args."""
    from leaffab.progress import silent

    return getattr(args, "progress", None) or silent
