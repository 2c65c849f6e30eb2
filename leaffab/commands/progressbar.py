"""How the command line shows a run's progress (:mod:`leaffab.progress`) on stderr.

On a terminal each stage is one tqdm line: the stage, ``done/total`` when it is counted, and the
time it has taken (and the time left, for a counted stage); a finished stage stays on screen with
its final count and time, so the run ends with a log of where the time went. Not on a terminal,
or with ``--quiet``, nothing is shown. ``--progress-json`` writes every call as one line
``leaffab: progress {"stage": ..., "done": ..., "total": ..., "elapsed_s": ...}`` instead, for a
program that drives leaffab (the web page's build ZIP reads them).

tqdm is imported only when a bar is first drawn, so a command that reports nothing, and every
command off a terminal, never loads it.
"""

from __future__ import annotations

import time

from leaffab.progress import json_line

MIN_INTERVAL_S = 0.1
"""Shortest time between two redraws (or JSON lines) of the same stage, except its last count."""


class TerminalProgress:
    """Progress as tqdm bars on ``stream``; :meth:`close` ends the last one."""

    def __init__(self, stream):
        self._stream = stream
        self._bar = None
        self._key = None

    def __call__(self, stage: str, done: int | None = None, total: int | None = None) -> None:
        key = (stage, total)
        if key != self._key:
            self.close()
            from tqdm import tqdm

            cols, rows = _screen()
            fmt = ("leaffab: {desc} {n_fmt}/{total_fmt} [{elapsed}<{remaining}]" if total is not None
                   else "leaffab: {desc} {n_fmt} [{elapsed}]" if done is not None  # counted, end unknown
                   else "leaffab: {desc} [{elapsed}]")
            self._bar = tqdm(total=total, initial=done or 0, desc=stage, file=self._stream, bar_format=fmt,
                             mininterval=MIN_INTERVAL_S, ncols=cols, nrows=rows, leave=True)
            self._key = key
        elif done is not None and done != self._bar.n:
            self._bar.update(done - self._bar.n)
        else:
            self._bar.refresh()

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = self._key = None


def _screen() -> tuple[int, int]:
    """The terminal's columns and lines; one that reports none (0, as a bare pty does) gets 100 x 24:
    tqdm would otherwise cut every line to nothing, or hide the bar below a screen of no lines."""
    import shutil

    size = shutil.get_terminal_size((100, 24))
    return size.columns or 100, size.lines or 24


class JsonProgress:
    """Each call as one JSON line on ``stream``: the same stage at most every
    :data:`MIN_INTERVAL_S`, but always its first and last count; a call held back is written when
    the next stage starts or the run ends, so the last count of a stage is never lost."""

    def __init__(self, stream, clock=time.monotonic):
        self._stream, self._clock = stream, clock
        self._stage = None
        self._held = None
        self._t0 = self._last = 0.0

    def _write(self, stage, done, total, now) -> None:
        self._last = now
        self._stream.write(json_line(stage, done, total, now - self._t0) + "\n")
        self._stream.flush()

    def __call__(self, stage: str, done: int | None = None, total: int | None = None) -> None:
        now = self._clock()
        if stage != self._stage:
            self.close()
            self._stage, self._t0 = stage, now
        elif now - self._last < MIN_INTERVAL_S and done not in (0, total):
            self._held = (stage, done, total, now)
            return
        self._held = None
        self._write(stage, done, total, now)

    def close(self) -> None:
        if self._held is not None:
            self._write(*self._held)
            self._held = None


class NoProgress:
    def __call__(self, stage: str, done: int | None = None, total: int | None = None) -> None:
        pass

    def close(self) -> None:
        pass


def progress_for(stream, *, quiet: bool = False, as_json: bool = False):
    """The progress callback of one run: JSON lines, tqdm bars on a terminal, or nothing."""
    if as_json:
        return JsonProgress(stream)
    try:
        tty = stream.isatty()
    except (AttributeError, ValueError):
        tty = False
    if quiet or not tty:
        return NoProgress()
    return TerminalProgress(stream)

