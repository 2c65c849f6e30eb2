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
from leaffab.commands.common import add_progress_arguments
from leaffab.errors import Interrupted, LeaffabError

COMMANDS = ("init", "build", "pattern", "landscape", "xi_map", "simulate", "shape", "inspect", "calibrate", "predict",
            "drop", "window", "drops", "tune", "sweep", "design_for", "report", "cut", "coupon", "render", "serve")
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
    add_progress_arguments(parser, default=False)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for name in COMMANDS:
        importlib.import_module(f"leaffab.commands.{name}").register(sub)
    for command in sub.choices.values():  # also after the command: `leaffab build --quiet`
        add_progress_arguments(command)
    return parser


@contextlib.contextmanager
def _signals_as_exceptions():
    """SIGINT raises KeyboardInterrupt and SIGTERM and SIGHUP :class:`Interrupted` for the
    duration, held while outputs are being moved into place (:func:`leaffab.atomic.on_signal`);
    the previous handlers are restored after, for in-process callers."""
    from leaffab.atomic import on_alarm, on_signal, on_unraisable, take_lost_signal

    saved = {}
    try:
        for name in ("SIGINT", "SIGTERM", "SIGHUP"):
            sig = getattr(signal, name, None)
            if sig is not None:
                saved[sig] = signal.signal(sig, on_signal)
        # A signal that lands in a weakref callback (every import runs one) is swallowed by Python:
        # leaffab.atomic.on_unraisable takes it back and SIGALRM raises it again in ordinary code.
        saved[signal.SIGALRM] = signal.signal(signal.SIGALRM, on_alarm)
    except ValueError:  # not the main thread: leave signals alone
        pass
    previous_hook = sys.unraisablehook

    def unraisable(u) -> None:
        if not (signal.SIGALRM in saved and on_unraisable(u)):
            previous_hook(u)

    sys.unraisablehook = unraisable
    try:
        yield
    finally:
        lost = take_lost_signal() if signal.SIGALRM in saved else None
        sys.unraisablehook = previous_hook
        for sig, handler in saved.items():
            signal.signal(sig, handler)
        if lost is not None:  # the run ended before the signal could be raised again: it still counts
            raise KeyboardInterrupt if lost == signal.SIGINT else Interrupted(lost)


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


_PATH_OPTIONS = {"design": "DESIGN", "folder": "OUTDIR", "data": "DATA.csv", "output": "-o", "svg": "--svg", "csv": "--csv",
                 "plot": "--plot", "plot_family": "--plot-family", "plot_path": "--plot-path", "fold": "--fold",
                 "gif": "--gif", "drops": "--drops", "calibration": "--calibration",
                 "drops_file": "DROPS.csv", "drops_fit": "--drops-fit",
                 "spec": "SPEC.toml", "stack": "--stack"}
"""Arguments that name a file or folder: an empty one is an error, never "the current folder"
or "no output"."""


def _check_paths(args) -> None:
    for dest, flag in _PATH_OPTIONS.items():
        v = getattr(args, dest, None)
        if dest == "output" and args.command == "init":
            flag = "DESIGN.toml"
        if isinstance(v, str) and not v.strip():
            raise LeaffabError(f"{flag}: the file name is empty; give a file name")


def _interrupted(signum: int) -> str:
    """The one line for a run stopped by ``signum``: which set of outputs is there."""
    from leaffab.atomic import run_state

    name = signal.Signals(signum).name
    _, published = run_state()
    if published:
        return (f"leaffab: interrupted ({name}) after this run's outputs were published; the new files in "
                f"{', '.join(published)} are complete")
    return f"leaffab: interrupted ({name}); nothing was published, the files are as they were before this run"


def _signal_of(exc: BaseException) -> int | None:
    """The signal behind ``exc``: it is the interruption itself, or an error raised while one
    unwound an import or a library call (numpy turns an interrupted import into ImportError)."""
    from leaffab.atomic import run_state

    seen = set()
    e: BaseException | None = exc
    while e is not None and id(e) not in seen:
        seen.add(id(e))
        if isinstance(e, KeyboardInterrupt):
            return signal.SIGINT
        if isinstance(e, Interrupted):
            return e.signum
        e = e.__cause__ or e.__context__
    return run_state()[0]


def _run(argv: list[str] | None) -> int:
    from leaffab import atomic

    atomic.reset_run_state()
    try:
        from leaffab.inputfiles import run_inputs

        if sys.stdout is None:
            raise LeaffabError("standard output is closed; give leaffab one (>/dev/null discards what it prints)")
        parser = build_parser()
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help(sys.stderr)
            return 2
        _check_paths(args)
        from leaffab.commands.common import check_outputs
        from leaffab.commands.progressbar import progress_for

        check_outputs(args)
        args.progress = progress_for(sys.stderr, quiet=args.quiet, as_json=args.progress_json)
        try:
            with run_inputs():
                code = int(args.run(args) or 0)
        finally:
            args.progress.close()
        sys.stdout.flush()
        return code
    except LeaffabError as exc:
        signum = atomic.run_state()[0]
        if signum is not None:  # the error is what the signal left behind (a half-read file)
            print(_interrupted(signum), file=sys.stderr)
            return 128 + signum
        print(f"leaffab: error: {exc}", file=sys.stderr)
        return 2
    except (KeyboardInterrupt, Interrupted) as exc:
        signum = _signal_of(exc)
        print(_interrupted(signum), file=sys.stderr)
        return 128 + signum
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
    except RecursionError:
        print("leaffab: error: an input is nested too deeply (lists or tables inside each other)", file=sys.stderr)
        return 2
    except Exception as exc:  # a bug, not bad input: still one line unless debugging
        signum = _signal_of(exc)
        if signum is not None:
            print(_interrupted(signum), file=sys.stderr)
            return 128 + signum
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
    code = _main(argv)
    import leaffab

    if leaffab.EARLY_SIGNALS is not None:  # the command itself, not a library caller
        # The run has ended and said which set is on disk; a signal while the interpreter shuts
        # down can change nothing there, and would end the process silently with another status.
        for name in ("SIGINT", "SIGTERM", "SIGHUP"):
            sig = getattr(signal, name, None)
            if sig is not None:
                try:
                    signal.signal(sig, signal.SIG_IGN)
                except (ValueError, OSError):
                    pass
    return code


def _main(argv: list[str] | None) -> int:
    previous_disable = logging.root.manager.disable
    try:
        with warnings.catch_warnings(), _signals_as_exceptions():
            if not os.environ.get("LEAFFAB_DEBUG"):
                warnings.simplefilter("ignore")
                logging.disable(logging.WARNING)
            try:
                import leaffab

                if leaffab.EARLY_SIGNALS:  # stopped while starting: nothing was done
                    from leaffab import atomic

                    atomic.reset_run_state()
                    print(_interrupted(leaffab.EARLY_SIGNALS[0]), file=sys.stderr)
                    return 128 + leaffab.EARLY_SIGNALS[0]
                return _run(argv)
            finally:
                logging.disable(previous_disable)
    except (KeyboardInterrupt, Interrupted) as exc:  # between the handlers' installation and _run's own try
        signum = _signal_of(exc)
        print(_interrupted(signum), file=sys.stderr)
        return 128 + signum


if __name__ == "__main__":
    raise SystemExit(main())
