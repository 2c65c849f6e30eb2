"""Argument helpers shared by the subcommands."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from leaffab.errors import LeaffabError


def add_design_argument(parser, *, optional: bool = False) -> None:
    if optional:
        parser.add_argument(
            "design",
            nargs="?",
            metavar="DESIGN",
            help="design file (TOML); default: the bundled paper prototype",
        )
    else:
        parser.add_argument("design", metavar="DESIGN", help="design file (TOML)")


def design_path(args) -> Path:
    """The design file named on the command line, or the bundled paper prototype."""
    if getattr(args, "design", None):
        return Path(args.design)
    from leaffab.resources import template_path

    return template_path("paper-prototype")


def load(args):
    """Load the design named by ``args.design`` (see :func:`design_path`)."""
    from leaffab.design import load_design

    return load_design(design_path(args))


def inputs(args) -> tuple[Path, ...]:
    """Every input file of this run, so that no output overwrites one."""
    out = []
    for name in ("design", "calibration", "drops", "data"):
        v = getattr(args, name, None)
        if v:
            out.append(Path(v))
    return tuple(out)


def print_json(obj) -> None:
    json.dump(obj, sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write("\n")


def require_suffix(path: str, suffixes: tuple[str, ...], option: str) -> Path:
    p = Path(path)
    if p.suffix.lower() not in suffixes:
        raise LeaffabError(f"{option} {path}: expected a file ending in {' or '.join(suffixes)}")
    return p
