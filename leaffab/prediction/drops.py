"""Drop-test results (``DROPS.csv``: ``height_mm,outcome`` and optional ``ball_mass_g``,
``ball_radius_mm``) and their agreement with a predicted threshold (docs/model.md §10).

The outcome column takes the three outcomes of docs/model.md §9 and the words people write for
them; ``0/1/2`` count up the heights (no trigger below, grasp between, escape above). A row whose
ball columns are empty (or a file without them) used the design's ``[ball]``. Lines starting with
``#`` are comments; a comment that says "synthetic" marks the whole file as made-up data.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

from leaffab.errors import LeaffabError
from leaffab.inputfiles import read_input

MAX_DROPS = 10_000
"""Drop results in one file (a drop-test series has tens): the report plots and tabulates each."""

OUTCOMES = ("no_trigger", "grasp", "trigger_no_hold")
"""The paper's three drop outcomes (Fig 4c: cross, circle, triangle), in the order of the heights
at which they occur (the ordinal model of docs/model.md §10 counts them 0, 1, 2)."""

ALIASES = {
    "no_trigger": "no_trigger", "no trigger": "no_trigger", "no-trigger": "no_trigger", "notrigger": "no_trigger",
    "none": "no_trigger", "0": "no_trigger",
    "grasp": "grasp", "grasped": "grasp", "held": "grasp", "hold": "grasp", "caught": "grasp", "1": "grasp",
    "trigger_no_hold": "trigger_no_hold", "trigger no hold": "trigger_no_hold", "trigger-no-hold": "trigger_no_hold",
    "escaped": "trigger_no_hold", "escape": "trigger_no_hold", "2": "trigger_no_hold",
}
"""Outcome words accepted (lower case, surrounding blanks removed) and the outcome each means."""

BALL_COLUMNS = ("ball_mass_g", "ball_radius_mm")


@dataclass(frozen=True)
class Drop:
    """One drop: its height (mm, plate to the ball's bottom), its outcome, and its ball when the
    file names one (None: the design's ``[ball]``); ``line`` is its line in the file (0: not from a file)."""

    height_mm: float
    outcome: str
    ball_mass_g: float | None = None
    ball_radius_mm: float | None = None
    line: int = 0

    @property
    def triggered(self) -> bool:
        return self.outcome != "no_trigger"

    @property
    def code(self) -> int:
        """0, 1 or 2: the outcome's place in :data:`OUTCOMES`."""
        return OUTCOMES.index(self.outcome)


def outcome_of(text: str) -> str | None:
    """The outcome a cell means, or None.

    >>> outcome_of(" Caught "), outcome_of("2"), outcome_of("bounced")
    ('grasp', 'trigger_no_hold', None)
    """
    return ALIASES.get(" ".join(text.strip().lower().split()))


def _delimiter(header_line: str) -> str:
    """A comma unless the header has none and has semicolons or tabs (a spreadsheet saved in a
    locale that writes decimal commas)."""
    if "," in header_line:
        return ","
    if ";" in header_line:
        return ";"
    return "\t" if "\t" in header_line else ","


def _number(cell: str, delimiter: str) -> float:
    text = cell.strip()
    if delimiter != ",":
        text = text.replace(",", ".")
    return float(text)


def read_drops_file(path: str | Path, *, min_drops: int = 1) -> tuple[tuple[Drop, ...], bool]:
    """(the drops of a drop-test file, whether the file says it is synthetic); see :func:`read_drops`."""
    p = Path(path)
    try:
        text = read_input(p, what="drop-test file", max_bytes=MAX_DROPS * 100).decode("utf-8-sig")
    except UnicodeDecodeError:
        raise LeaffabError(f"{p}: drop-test file is not UTF-8 text") from None
    lines = text.count("\n") + 1
    if lines > MAX_DROPS + 1:
        raise LeaffabError(f"{p}: {lines:,} lines, more than the limit of {MAX_DROPS:,} drop results (one a line)")
    numbered = [(i, line) for i, line in enumerate(text.splitlines(), start=1)]
    synthetic = any(line.lstrip().startswith("#") and "synthetic" in line.lower() for _, line in numbered)
    numbered = [(i, line) for i, line in numbered if line.strip() and not line.lstrip().startswith("#")]
    if not numbered:
        raise LeaffabError(f"{p}: empty drop-test file; expected columns height_mm,outcome")
    delim = _delimiter(numbered[0][1])
    rows = list(csv.reader((line for _, line in numbered), delimiter=delim))
    header = [h.strip().lower() for h in rows[0]]
    for col in ("height_mm", "outcome"):
        if col not in header:
            raise LeaffabError(f"{p}: no column {col!r} (expected columns height_mm,outcome and optionally "
                               f"{','.join(BALL_COLUMNS)})")
    for col in set(header):
        if col and header.count(col) > 1:
            raise LeaffabError(f"{p}: column {col!r} appears twice")
    from leaffab.design.schema import SECTIONS_BY_NAME

    ball_keys = {column: SECTIONS_BY_NAME["ball"].key(column.removeprefix("ball_")) for column in BALL_COLUMNS}
    at = {name: header.index(name) for name in ("height_mm", "outcome", *BALL_COLUMNS) if name in header}
    drops = []
    for (lineno, _), row in zip(numbered[1:], rows[1:]):
        def cell(name):
            return row[at[name]].strip() if name in at and at[name] < len(row) else ""

        where = f"{p}: line {lineno}"
        raw = cell("height_mm")
        try:
            h = _number(raw, delim)
        except ValueError:
            raise LeaffabError(f"{where}: column 'height_mm' is not a number: {raw!r}") from None
        if not (math.isfinite(h) and h > 0):
            raise LeaffabError(f"{where}: height_mm must be a finite height > 0 mm, got {raw}")
        word = cell("outcome")
        outcome = outcome_of(word)
        if outcome is None:
            raise LeaffabError(f"{where}: outcome {word!r} is not one of {', '.join(OUTCOMES)} "
                               "(or none, held, caught, escaped, 0, 1, 2)")
        ball = []
        for name in BALL_COLUMNS:
            raw = cell(name)
            if not raw:
                ball.append(None)
                continue
            try:
                v = _number(raw, delim)
            except ValueError:
                raise LeaffabError(f"{where}: column {name!r} is not a number: {raw!r}") from None
            key = ball_keys[name]
            if not (math.isfinite(v) and key.minimum <= v <= key.maximum):
                raise LeaffabError(f"{where}: {name} must lie in [{key.minimum:g}, {key.maximum:g}] "
                                   f"{key.unit} (the range of [ball] {key.name}), got {raw}")
            ball.append(v)
        drops.append(Drop(h, outcome, ball[0], ball[1], lineno))
    if len(drops) < min_drops:
        found = "no drop results below the header" if not drops else f"only {len(drops)} drop(s)"
        raise LeaffabError(f"{p}: {found}; at least {min_drops} are needed")
    return tuple(drops), synthetic


def read_drops(path: str | Path, *, min_drops: int = 1) -> tuple[Drop, ...]:
    """Read a drop-test CSV with a header ``height_mm,outcome`` (and optionally ``ball_mass_g``,
    ``ball_radius_mm``); fewer than ``min_drops`` rows is an error.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "d.csv"
    >>> _ = p.write_text("height_mm,outcome\\n360,held\\n")
    >>> read_drops(p)
    (Drop(height_mm=360.0, outcome='grasp', ball_mass_g=None, ball_radius_mm=None, line=2),)
    """
    return read_drops_file(path, min_drops=min_drops)[0]


def agreement(drops: tuple[Drop, ...], threshold_height_m: float) -> tuple[int, int]:
    """(trials that agree with the prediction, all trials): a drop from at least the threshold
    height should trigger the grasp, one from below should not."""
    agree = sum((d.height_mm / 1000.0 >= threshold_height_m) == d.triggered for d in drops)
    return agree, len(drops)
