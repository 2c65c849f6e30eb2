"""The ``leaffab`` command line: a thin shell over the library.

Each subcommand lives in :mod:`leaffab.commands` as a module with ``register(subparsers)`` and
``run(args) -> int``; command modules import heavy libraries only inside ``run`` so that
``leaffab --help`` and every command start fast.

Errors a user can fix are one line on stderr, ``leaffab: error: ...``, and exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from leaffab import __version__
from leaffab.errors import LeaffabError

COMMANDS = ("init", "build", "pattern", "landscape", "xi_map", "simulate", "shape", "calibrate", "predict", "drop", "window", "tune", "report", "cut")
"""Subcommand modules under :mod:`leaffab.commands`, in the order ``--help`` lists them."""


class _Parser(argparse.ArgumentParser):
    """argparse, but usage errors are the same one line as every other error."""

    def error(self, message: str):  # noqa: D401 - argparse API
        raise LeaffabError(f"{message} (see '{self.prog} --help')")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="leaffab",
        description="Leaf-out origami grippers: crease pattern, laser-cut layers, energy landscape, "
        "calibration and drop-trigger prediction. Lengths in mm, angles in degrees.",
    )
    parser.add_argument("--version", action="version", version=f"leaffab {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMANDS:
        importlib.import_module(f"leaffab.commands.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``leaffab`` console script; returns the exit status."""
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help(sys.stderr)
            return 2
        return int(args.run(args) or 0)
    except LeaffabError as exc:
        print(f"leaffab: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("leaffab: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0
    except Exception as exc:  # a bug, not bad input: still one line unless debugging
        if os.environ.get("LEAFFAB_DEBUG"):
            raise
        print(
            f"leaffab: error: internal error ({type(exc).__name__}: {exc}); rerun with LEAFFAB_DEBUG=1 "
            "for a traceback and please report it",
            file=sys.stderr,
        )
        return 1


if __name__ == "__main__":
    raise SystemExit(main())
