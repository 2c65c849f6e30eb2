"""Progress of work that takes more than about a second: one callback protocol, no global state.

A library function that may run long takes a keyword-only ``progress`` argument, a callable

    progress(stage, done=None, total=None)

and calls it between units of its work: ``stage`` names what is under way (``"window: drops"``),
``done`` of ``total`` units are finished (both None for a step that is not counted). The first
call of a counted stage has ``done = 0``; its last has ``done == total``. A caller that does not
care passes nothing (:func:`silent`).

The library never prints: the command line renders the calls as a bar on a terminal
(:mod:`leaffab.commands.progressbar`), the web server keeps the latest call of a job for the page
to poll (:mod:`leaffab.web.jobs`). A callback may raise :class:`Cancelled` to stop the work;
since the calls come between units of work and every output is published only at the end
(:mod:`leaffab.atomic`), a cancelled run leaves nothing half done.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Iterator
from typing import Protocol, TypeVar

T = TypeVar("T")


class Progress(Protocol):
    """What a long-running library function calls between units of its work."""

    def __call__(self, stage: str, done: int | None = None, total: int | None = None) -> None: ...


class Cancelled(Exception):
    """Raised by a progress callback to stop the work it reports on (the web page's *Cancel*)."""


def silent(stage: str, done: int | None = None, total: int | None = None) -> None:
    """The progress callback of a caller that does not want to know."""


def counted(progress: Progress, stage: str, items: Iterable[T], total: int | None = None) -> Iterator[T]:
    """Yield ``items``, reporting ``stage`` with the count done before each and after the last.

    >>> calls = []
    >>> list(counted(lambda *a: calls.append(a), "cuts", "ab"))
    ['a', 'b']
    >>> calls
    [('cuts', 0, 2), ('cuts', 1, 2), ('cuts', 2, 2)]
    """
    seq = items if total is not None else list(items)
    n = len(seq) if total is None else total
    done = 0
    progress(stage, 0, n)
    for item in seq:
        yield item
        done += 1
        progress(stage, done, n)


def within(progress: Progress, prefix: str) -> Progress:
    """A callback that reports to ``progress`` with ``prefix`` before every stage name, for work
    that is one step of a larger run (``build 4/6: report: design space``).

    >>> calls = []
    >>> within(lambda *a: calls.append(a), "build 4/6")("report", 1, 3)
    >>> calls
    [('build 4/6: report', 1, 3)]
    """

    def report(stage: str, done: int | None = None, total: int | None = None) -> None:
        progress(f"{prefix}: {stage}", done, total)

    return report


class Steps:
    """The numbered steps of a run: ``steps.start(name)`` reports ``build 1/4: name`` and returns
    the callback for the step's own stages, which names them after the step's number only (so a
    report inside a build reads ``build 4/4: report: design space``, not ``report`` twice).

    >>> calls = []
    >>> s = Steps(lambda *a: calls.append(a), "build", 4)
    >>> s.start("crease pattern")("crease pattern: faces", 0, 5)
    >>> calls
    [('build 1/4: crease pattern',), ('build 1/4: crease pattern: faces', 0, 5)]
    """

    def __init__(self, progress: Progress, name: str, total: int):
        self._progress, self._name, self._total, self._done = progress, name, total, 0

    def start(self, step: str) -> Progress:
        self._done += 1
        number = f"{self._name} {self._done}/{max(self._total, self._done)}"
        self._progress(f"{number}: {step}")
        return within(self._progress, number)

JSON_PREFIX = "leaffab: progress "
"""Start of each line that ``leaffab --progress-json`` writes on stderr."""


def json_line(stage: str, done: int | None, total: int | None, elapsed_s: float) -> str:
    """One ``--progress-json`` line (without its newline): the call and the seconds the stage has
    taken so far.

    >>> json_line("build 1/6: crease pattern", None, None, 0.25)
    'leaffab: progress {"stage": "build 1/6: crease pattern", "done": null, "total": null, "elapsed_s": 0.25}'
    """
    return JSON_PREFIX + json.dumps({"stage": stage, "done": done, "total": total, "elapsed_s": round(elapsed_s, 3)})


def parse_json_line(line: str) -> dict | None:
    """The progress object of one ``--progress-json`` line, or None for any other line.

    >>> parse_json_line(json_line("window: drops", 3, 40, 1.5))["done"], parse_json_line("leaffab: error: x")
    (3, None)
    """
    if not line.startswith(JSON_PREFIX):
        return None
    try:
        doc = json.loads(line[len(JSON_PREFIX):])
    except ValueError:
        return None
    return doc if isinstance(doc, dict) and isinstance(doc.get("stage"), str) else None
