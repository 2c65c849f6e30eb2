"""leaffab: leaf-out origami grippers from design to laser-cut layers to a drop-trigger height.

The pipeline, one subpackage a stage: :mod:`leaffab.design` (schema, loading) ->
:mod:`leaffab.pattern` (flat crease pattern) -> :mod:`leaffab.kinematics` -> :mod:`leaffab.energy`
and :mod:`leaffab.fabrication` (layers, kerf), which know nothing of each other ->
:mod:`leaffab.asbuilt` (the laminate as cut and its springs, docs/model.md §8) ->
:mod:`leaffab.calibration`, :mod:`leaffab.prediction`, :mod:`leaffab.dynamics` -> :mod:`leaffab.report`
and :mod:`leaffab.web` -> :mod:`leaffab.commands`. :mod:`leaffab.cli` is a thin shell over them; the
import-linter contract in pyproject.toml keeps every import pointing down.
"""

__version__ = "0.1.0"


def _record_early_signals():
    """When this import starts the ``leaffab`` command (the console script or ``python -m
    leaffab``), catch SIGINT, SIGTERM and SIGHUP from the first line leaffab runs: they are only
    recorded here, so that no import is cut in half and no traceback is printed, and
    :func:`leaffab.cli.main` ends the run with its one line. A library import changes nothing."""
    import sys

    argv0 = sys.argv[0] if getattr(sys, "argv", None) else ""
    orig = list(getattr(sys, "orig_argv", ()))
    as_module = argv0 == "-m" and "-m" in orig and orig[orig.index("-m") + 1:][:1] in (["leaffab"], ["leaffab.__main__"])
    as_script = argv0.replace("\\", "/").rsplit("/", 1)[-1] in ("leaffab", "leaffab.exe", "leaffab-script.py")
    if not (as_module or as_script):  # a program that uses leaffab as a library keeps its own handlers
        return None
    import signal

    pending: list[int] = []

    def record(signum, frame):
        pending.append(signum)

    for name in ("SIGINT", "SIGTERM", "SIGHUP"):
        sig = getattr(signal, name, None)
        if sig is not None:
            try:
                signal.signal(sig, record)
            except (ValueError, OSError):
                return None
    import os

    started = os.environ.get("LEAFFAB_TEST_STARTED")  # the start-up signal test waits for this file
    if started:
        open(started, "w").close()
    return pending


EARLY_SIGNALS = _record_early_signals()
"""Signals that arrived while the command was starting (None when leaffab was imported as a library)."""
