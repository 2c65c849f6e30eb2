"""The channels a calibration needs, from :func:`leaffab.readers.read_data` (the reading that
``leaffab inspect`` shows), in mm, N, N mm, s and radians.

Rows whose used cells are not finite numbers (text such as ``overload``, empty cells, ``NaN``) are
skipped and counted in the warnings; when more than ``MAX_BAD_SHARE`` of the rows are bad the file
is refused, since a fit through the rest would no longer be a fit of the test.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from leaffab.errors import LeaffabError
from leaffab.readers import read_data
from leaffab.readers.table import Column, split_header  # noqa: F401  (split_header: public helper)

ROLES = ("time", "displacement", "force", "cycle", "angle", "moment")
MAX_BAD_SHARE = 0.01


@dataclass(frozen=True, eq=False)
class TestData:
    """The channels of a test in internal units (mm, N, N mm, s, rad); absent channels are None.

    ``columns`` maps each found role to its :class:`Column`, for messages and the summary.
    """

    path: Path
    sha256: str
    rows: int
    columns: dict[str, Column] = field(hash=False)
    displacement_mm: np.ndarray | None = None
    force_N: np.ndarray | None = None
    cycle: np.ndarray | None = None
    angle_rad: np.ndarray | None = None
    moment_Nmm: np.ndarray | None = None
    time_s: np.ndarray | None = None
    notes: tuple[str, ...] = ()
    warnings: tuple[str, ...] = ()
    cycle_source: str | None = None  # "column" or "labels" when the file numbers the cycles
    column_list: str = ""
    unit_sources: dict[str, str | None] = field(default_factory=dict, hash=False)  # role -> read / assumed
    mode: str | None = None  # "tension" or "compression" when the file says which
    table_hint: str = ""  # the file's other tables and the flags that choose them
    lines: np.ndarray | None = field(default=None, repr=False)  # file line of each kept row

    def label(self, role: str) -> str:
        return f"column '{self.columns[role].header}'"


def load_test(path: str | Path, *, columns: dict[str, str | None] | None = None, sheet: str | None = None,
              block: int | None = None, specimen: int | None = None, reading=None) -> TestData:
    """Read a test-machine export into internal units (see :func:`leaffab.readers.read_data`);
    ``reading`` is a reading already made of ``path`` (by ``leaffab inspect``)."""
    if reading is None:
        reading = read_data(path, columns=columns, sheet=sheet, block=block, specimen=specimen)
    p = reading.path
    arrays = {role: reading.values(role) for role in reading.roles}
    used = [r for r in ("displacement", "force", "angle", "moment", "cycle") if r in arrays]
    n = reading.rows
    lines = reading.block.lines
    warnings: list[str] = []
    if used and n:
        ok = np.ones(n, bool)
        for role in used:
            ok &= np.isfinite(arrays[role])
        bad = int(n - ok.sum())
        if bad:
            worst = [f"'{reading.roles[r].header}'" for r in used if not np.isfinite(arrays[r]).all()]
            first = int(reading.block.lines[np.flatnonzero(~ok)[0]])
            if bad > MAX_BAD_SHARE * n:
                raise LeaffabError(
                    f"{p}, line {first}: {bad} of {n} rows have a cell in {', '.join(worst)} that is not a finite "
                    f"number; more than {100 * MAX_BAD_SHARE:g} % of the rows, so the file is refused rather "
                    "than fitted through the rest")
            warnings.append(f"{bad} row{'s' if bad != 1 else ''} skipped (first: line {first}) because a cell in "
                            f"{', '.join(worst)} is not a finite number")
            arrays = {r: a[ok] for r, a in arrays.items()}
            lines = lines[ok]
            n = int(ok.sum())
    if used and n:
        arrays, lines, n = _drop_end_and_glitches(reading, arrays, lines, used, warnings)
    cycle_col = reading.roles.get("cycle")
    return TestData(
        path=p,
        sha256=reading.sha256,
        rows=n,
        columns=dict(reading.roles),
        displacement_mm=arrays.get("displacement"),
        force_N=arrays.get("force"),
        cycle=arrays.get("cycle"),
        angle_rad=arrays.get("angle"),
        moment_Nmm=arrays.get("moment"),
        time_s=arrays.get("time"),
        notes=reading.notes,
        warnings=tuple(warnings),
        cycle_source=None if cycle_col is None else ("labels" if cycle_col.kind == "labels" else "column"),
        column_list=reading.column_list(),
        unit_sources={r: reading.unit_source(c) for r, c in reading.roles.items()},
        mode=reading.mode,
        table_hint=reading.table_hint(),
        lines=lines,
    )


def _drop_end_and_glitches(reading, arrays: dict, lines: np.ndarray, used: list[str], warnings: list[str]):
    """Rows after the end of the test where every used channel is exactly zero (machines write them
    when they stop), and glitches of one or two rows in the motion (docs/model.md §7), are dropped
    with a warning."""
    from leaffab.calibration.cycles import GLITCH_ROWS, glitch_rows

    n = lines.size
    zero = np.ones(n, bool)
    for role in used:
        if role != "cycle":
            zero &= arrays[role] == 0
    tail = n - int(np.flatnonzero(~zero)[-1]) - 1 if (~zero).any() else 0
    if tail and tail < n:
        warnings.append(f"{tail} row{'s' if tail != 1 else ''} at the end (from line {int(lines[n - tail])}) "
                        f"{'are' if tail != 1 else 'is'} zero in every used column (the machine stopped): ignored")
        arrays = {r: a[:n - tail] for r, a in arrays.items()}
        lines = lines[:n - tail]
        n -= tail
    motion = "displacement" if "displacement" in arrays else "angle" if "angle" in arrays else None
    if motion is not None:
        bad = glitch_rows(arrays[motion])
        if bad.any():
            first = int(lines[np.flatnonzero(bad)[0]])
            warnings.append(f"{int(bad.sum())} row{'s' if bad.sum() != 1 else ''} (first: line {first}) where "
                            f"'{reading.roles[motion].header}' jumps away and back within {GLITCH_ROWS} rows: "
                            "glitches, skipped")
            arrays = {r: a[~bad] for r, a in arrays.items()}
            lines = lines[~bad]
            n = int(lines.size)
    return arrays, lines, n
