"""The ``leaffab`` command line: a thin shell over the library.

Each subcommand lives in :mod:`leaffab.commands` as a module with ``register(subparsers)`` and
``run(args) -> int``; command modules import heavy libraries only inside ``run`` so that
``leaffab --help`` and every command start fast.

Errors a user can fix are one line on stderr, ``leaffab: error: ...``, and exit status 2; so are
system errors (disk full, permission denied, ...), which name the file. SIGINT, SIGTERM and SIGHUP
remove the run's staged outputs and exit with 130, 143 and 129 after one line. Python and library
warnings never reach stderr: what matters in them is turned into messages by the code that meets it.
"""

from __future__ import annotations

import argparse
import contextlib
import errno
import importlib
import logging
import math
import os
import signal
import sys
import warnings

from leaffab import __version__
from leaffab.errors import Interrupted, LeaffabError

COMMANDS = ("init", "build", "pattern", "landscape", "xi_map", "simulate", "shape", "inspect", "calibrate", "predict",
            "drop", "window", "drops", "tune", "report", "cut", "coupon", "serve")
"""Subcommand modules under :mod:`leaffab.commands`, in the order ``--help`` lists them."""


def finite_float(text: str) -> float:
    """argparse type of every ``type=float`` option: a finite number (no inf, no nan)."""
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(v):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return v


class _Parser(argparse.ArgumentParser):
    """argparse, but usage errors are the same one line as every other error, and every float
    option refuses inf and nan."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.register("type", float, finite_float)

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


@contextlib.contextmanager
def _signals_as_exceptions():
    """SIGINT raises KeyboardInterrupt and SIGTERM and SIGHUP :class:`Interrupted` for the
    duration, held while outputs are being moved into place (:func:`leaffab.atomic.on_signal`);
    the previous handlers are restored after, for in-process callers."""
    from leaffab.atomic import on_signal

    saved = {}
    try:
        for name in ("SIGINT", "SIGTERM", "SIGHUP"):
            sig = getattr(signal, name, None)
            if sig is not None:
                saved[sig] = signal.signal(sig, on_signal)
    except ValueError:  # not the main thread: leave signals alone
        pass
    try:
        yield
    finally:
        for sig, handler in saved.items():
            signal.signal(sig, handler)


def _silence_stdout() -> None:
    """After stdout failed (disk full, closed pipe), point it at /dev/null so that the
    interpreter's final flush does not print a second, Python-shaped error."""
    try:
        fd = os.open(os.devnull, os.O_WRONLY)
        os.dup2(fd, sys.stdout.fileno())
        os.close(fd)
    except (OSError, ValueError, AttributeError):
        pass


def _os_error_message(exc: OSError) -> str:
    cause = exc.strerror or str(exc)
    if exc.filename is not None:
        return f"{exc.filename}: {cause}"
    # Files are written through leaffab.atomic, which names them; an unnamed write error is stdout's.
    if exc.errno in (errno.ENOSPC, errno.EIO, errno.EFBIG, errno.EDQUOT, errno.EBADF):
        return f"standard output: cannot write: {cause}"
    return cause


_PATH_OPTIONS = {"design": "DESIGN", "data": "DATA.csv", "output": "-o", "svg": "--svg", "csv": "--csv",
                 "plot": "--plot", "plot_family": "--plot-family", "plot_path": "--plot-path", "fold": "--fold",
                 "gif": "--gif", "drops": "--drops", "calibration": "--calibration",
                 "drops_file": "DROPS.csv", "drops_fit": "--drops-fit"}
"""Arguments that name a file or folder: an empty one is an error, never "the current folder"
or "no output"."""


def _check_paths(args) -> None:
    for dest, flag in _PATH_OPTIONS.items():
        v = getattr(args, dest, None)
        if dest == "output" and args.command == "init":
            flag = "DESIGN.toml"
        if isinstance(v, str) and not v.strip():
            raise LeaffabError(f"{flag}: the file name is empty; give a file name")


def _run(argv: list[str] | None) -> int:
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help(sys.stderr)
            return 2
        _check_paths(args)
        code = int(args.run(args) or 0)
        sys.stdout.flush()
        return code
    except LeaffabError as exc:
        print(f"leaffab: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("leaffab: interrupted (SIGINT); no output was half written", file=sys.stderr)
        return 130
    except Interrupted as exc:
        print(f"leaffab: interrupted ({signal.Signals(exc.signum).name}); no output was half written",
              file=sys.stderr)
        return 128 + exc.signum
    except BrokenPipeError:
        _silence_stdout()
        return 0
    except MemoryError:
        print("leaffab: error: out of memory; the inputs ask for more work than this machine holds "
              "(see 'Limits' in the README)", file=sys.stderr)
        return 2
    except OSError as exc:  # the system refused: disk full, permission, name too long, ...
        print(f"leaffab: error: {_os_error_message(exc)}", file=sys.stderr)
        _silence_stdout()
        return 2
    except Exception as exc:  # a bug, not bad input: still one line unless debugging
        if os.environ.get("LEAFFAB_DEBUG"):
            raise
        print(
            f"leaffab: error: internal error ({type(exc).__name__}: {exc}); rerun with LEAFFAB_DEBUG=1 "
            "for a traceback and please report it",
            file=sys.stderr,
        )
        return 1


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``leaffab`` console script; returns the exit status."""
    previous_disable = logging.root.manager.disable
    with warnings.catch_warnings(), _signals_as_exceptions():
        if not os.environ.get("LEAFFAB_DEBUG"):
            warnings.simplefilter("ignore")
            logging.disable(logging.WARNING)
        try:
            return _run(argv)
        finally:
            logging.disable(previous_disable)


if __name__ == "__main__":
    raise SystemExit(main())
