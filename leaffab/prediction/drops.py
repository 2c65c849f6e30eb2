"""Drop-test results (``--drops FILE.csv``, columns ``height_mm,outcome``) and their agreement with
a predicted threshold."""

from __future__ import annotations

import math

import csv
from dataclasses import dataclass
from pathlib import Path

from leaffab.errors import LeaffabError
from leaffab.inputfiles import read_input

MAX_DROPS = 10_000
"""Drop results in one file (a drop-test series has tens): the report plots and tabulates each."""

OUTCOMES = ("no_trigger", "grasp", "trigger_no_hold")
"""The paper's three drop outcomes (Fig 4c: cross, circle, triangle)."""


@dataclass(frozen=True)
class Drop:
    height_mm: float
    outcome: str

    @property
    def triggered(self) -> bool:
        return self.outcome != "no_trigger"


def read_drops(path: str | Path) -> tuple[Drop, ...]:
    """Read a drop-test CSV with a header ``height_mm,outcome``.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "d.csv"
    >>> _ = p.write_text("height_mm,outcome\\n360,grasp\\n")
    >>> read_drops(p)
    (Drop(height_mm=360.0, outcome='grasp'),)
    """
    p = Path(path)
    try:
        text = read_input(p, what="drop-test file", max_bytes=MAX_DROPS * 100).decode("utf-8-sig")
    except UnicodeDecodeError:
        raise LeaffabError(f"{p}: drop-test file is not UTF-8 text") from None
    lines = text.count("\n") + 1
    if lines > MAX_DROPS + 1:
        raise LeaffabError(f"{p}: {lines:,} lines, more than the limit of {MAX_DROPS:,} drop results (one a line)")
    rows = list(csv.reader(line for line in text.splitlines() if line.strip()))
    if not rows:
        raise LeaffabError(f"{p}: empty drop-test file; expected columns height_mm,outcome")
    header = [h.strip().lower() for h in rows[0]]
    for col in ("height_mm", "outcome"):
        if col not in header:
            raise LeaffabError(f"{p}: no column {col!r} (expected columns height_mm,outcome)")
    ih, io = header.index("height_mm"), header.index("outcome")
    drops = []
    for lineno, row in enumerate(rows[1:], start=2):
        try:
            h = float(row[ih])
        except (ValueError, IndexError):
            raise LeaffabError(f"{p}: line {lineno}: column 'height_mm' is not a number") from None
        if not (math.isfinite(h) and h >= 0):
            raise LeaffabError(f"{p}: line {lineno}: height_mm must be a finite height >= 0 mm, got {row[ih].strip()}")
        outcome = row[io].strip().lower() if io < len(row) else ""
        if outcome not in OUTCOMES:
            raise LeaffabError(f"{p}: line {lineno}: outcome {outcome!r} is not one of {', '.join(OUTCOMES)}")
        drops.append(Drop(h, outcome))
    if not drops:
        raise LeaffabError(f"{p}: no drop results below the header")
    return tuple(drops)


def agreement(drops: tuple[Drop, ...], threshold_height_m: float) -> tuple[int, int]:
    """(trials that agree with the prediction, all trials): a drop from at least the threshold
    height should trigger the grasp, one from below should not."""
    agree = sum((d.height_mm / 1000.0 >= threshold_height_m) == d.triggered for d in drops)
    return agree, len(drops)
