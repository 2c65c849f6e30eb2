"""Read the CSV exports of universal testing machines, not only tidy files.

The reader sniffs the delimiter (comma, semicolon, tab) and the decimal mark (point, comma), skips
metadata lines above the header, takes units from a second header row, from brackets after a
column name (``Load (N)``, ``Kraft [kN]``) or from a suffix (``force_N``), recognises the usual
English column names and converts every channel to mm, N, N mm, s and radians (see
:mod:`leaffab.calibration.units`). Encodings tried: UTF-8, then cp1252.
"""

from __future__ import annotations

import hashlib
import re
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from leaffab.calibration import units
from leaffab.errors import LeaffabError
from leaffab.inputfiles import read_input

ROLES = ("time", "displacement", "force", "cycle", "angle", "moment")
QUANTITY = {"time": "time", "displacement": "length", "force": "force", "cycle": "count", "angle": "angle",
            "moment": "moment"}
# Tried in this order per column, so that "Cycle Elapsed Time" is a time and "Total Cycle Count" a cycle.
KEYWORDS = (
    ("time", ("time",)),
    ("moment", ("moment", "torque")),
    ("angle", ("angle",)),
    ("cycle", ("cycle", "cycles")),
    ("force", ("load", "force")),
    ("displacement", ("extension", "displacement", "position", "deflection", "crosshead", "compression")),
)
# (delimiter, decimal mark) in order of preference when several read the data equally well
DIALECTS = ((",", "."), (";", "."), (";", ","), ("\t", "."), ("\t", ","))
_SNIFF_LINES = 60


@dataclass(frozen=True)
class Column:
    """One column of the table: its header cell, the name without unit, and the unit text."""

    index: int
    header: str
    name: str
    unit: str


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

    def label(self, role: str) -> str:
        return f"column '{self.columns[role].header}'"


def _cells(line: str, delimiter: str) -> list[str]:
    cells = [c.strip().strip('"').strip() for c in line.split(delimiter)]
    while cells and not cells[-1]:
        cells.pop()
    return cells


def _is_number(cell: str, decimal: str) -> bool:
    if decimal == "," and "." in cell:
        return False
    try:
        float(cell.replace(",", ".") if decimal == "," else cell)
    except ValueError:
        return False
    return True


def _numeric_width(line: str, delimiter: str, decimal: str) -> int:
    """Number of fields if the line is a row of >= 2 numbers in this dialect, else 0."""
    cells = _cells(line, delimiter)
    if len(cells) >= 2 and all(_is_number(c, decimal) for c in cells):
        return len(cells)
    return 0


def _decode(path: Path, raw: bytes) -> str:
    if b"\x00" in raw[:65536]:
        raise LeaffabError(f"{path}: not a CSV file (binary data)")
    for encoding in ("utf-8-sig", "cp1252"):
        try:
            return raw.decode(encoding)
        except UnicodeDecodeError:
            continue
    raise LeaffabError(f"{path}: not a CSV file (neither UTF-8 nor cp1252 text)")


def _sniff(path: Path, lines: list[str]) -> tuple[str, str, int]:
    """(delimiter, decimal mark, field count) that read the data rows at the end of the file."""
    tail = lines[-_SNIFF_LINES:]
    best = None
    for rank, (delim, dec) in enumerate(DIALECTS):
        widths = [_numeric_width(line, delim, dec) for line in tail]
        counts = Counter(w for w in widths if w)
        if not counts:
            continue
        width, score = counts.most_common(1)[0]
        key = (score, width, -rank)
        if best is None or key > best[0]:
            best = (key, delim, dec, width)
    if best is None:
        raise LeaffabError(f"{path}: not a CSV file with a table of numbers (no rows of numbers found "
                           "with comma, semicolon or tab between fields)")
    return best[1], best[2], best[3]


def split_header(cell: str) -> tuple[str, str]:
    """Column name and unit text of one header cell.

    >>> split_header("Load (N)"), split_header("Kraft [kN]"), split_header("moment_Nmm"), split_header("Extension")
    (('Load', 'N'), ('Kraft', 'kN'), ('moment', 'Nmm'), ('Extension', ''))
    """
    m = re.match(r"^(.*?)\s*[(\[]([^()\[\]]*)[)\]]\s*$", cell)
    if m and m.group(1):
        return m.group(1).strip(), m.group(2).strip()
    m = re.match(r"^(.+)_([^_]+)$", cell)
    if m and units.is_unit(m.group(2)):
        return m.group(1).strip(), m.group(2)
    return cell.strip(), ""


def _is_units_row(cells: list[str]) -> bool:
    filled = [c for c in cells if c]
    return bool(filled) and all(units.is_unit(c) or re.fullmatch(r"[(\[][^()\[\]]*[)\]]", c) for c in filled)


@dataclass(frozen=True, eq=False)
class Table:
    """A parsed table: its columns and all data as floats in the file's own units."""

    columns: tuple[Column, ...]
    data: np.ndarray
    delimiter: str
    decimal: str
    header_line: int  # 1-based


def read_table(path: Path, text: str) -> Table:
    """Find the header and the block of numbers in ``text`` (the decoded file) and parse them."""
    lines = text.splitlines()
    delim, dec, width = _sniff(path, lines)
    nonblank = [i for i, line in enumerate(lines) if line.strip()]
    start = None
    for j, i in enumerate(nonblank):
        ahead = nonblank[j:j + 3]
        if all(_numeric_width(lines[k], delim, dec) == width for k in ahead):
            start = j
            break
    if start is None:  # pragma: no cover - _sniff found such rows
        raise LeaffabError(f"{path}: no block of data rows found")
    if start == 0:
        raise LeaffabError(f"{path}: no header row above the data (line {nonblank[0] + 1}); the column names "
                           "are needed to tell force from displacement")
    head = start - 1
    unit_cells: list[str] = []
    cells = _cells(lines[nonblank[head]], delim)
    if _is_units_row(cells) and head >= 1:
        unit_cells = cells
        head -= 1
    header_cells = _cells(lines[nonblank[head]], delim)
    header_line = nonblank[head] + 1
    columns = []
    for idx in range(width):
        cell = header_cells[idx] if idx < len(header_cells) else ""
        name, unit = split_header(cell)
        if not unit and idx < len(unit_cells):
            unit = unit_cells[idx].strip("()[]").strip()
        columns.append(Column(idx, cell or f"column {idx + 1}", name or f"column {idx + 1}", unit))
    data_lines = [lines[i] for i in nonblank[start:]]
    return Table(tuple(columns), _parse_block(path, data_lines, nonblank[start:], delim, dec, width),
                 delim, dec, header_line)


def _parse_block(path: Path, data_lines: list[str], line_numbers: list[int], delim: str, dec: str,
                 width: int) -> np.ndarray:
    block = "\n".join(data_lines).replace('"', "")
    if dec == ",":
        block = block.replace(",", ".")
    tokens = block.replace(delim, " ").split()
    if len(tokens) == width * len(data_lines):
        try:
            return np.array(tokens, dtype=float).reshape(len(data_lines), width)
        except ValueError:
            pass
    for line, number in zip(data_lines, line_numbers):  # slow path: name the first bad line
        if _numeric_width(line, delim, dec) != width:
            shown = line if len(line) <= 60 else line[:57] + "..."
            raise LeaffabError(f"{path}, line {number + 1}: expected {width} numbers like the rows above, "
                               f"got {shown!r}")
    raise LeaffabError(f"{path}: could not read the data rows as numbers")  # pragma: no cover


def _find_named(path: Path, columns: tuple[Column, ...], wanted: str, flag: str) -> Column:
    w = wanted.strip().lower()
    for col in columns:
        if col.header.lower() == w or col.name.lower() == w:
            return col
    names = ", ".join(repr(c.header) for c in columns)
    raise LeaffabError(f"{path}: no column named {wanted!r} ({flag}); the columns are {names}")


def _recognise(columns: tuple[Column, ...], taken: set[int]) -> dict[str, Column]:
    found: dict[str, Column] = {}
    for col in columns:
        if col.index in taken:
            continue
        words = set(re.findall(r"[a-z]+", col.name.lower()))
        for role, keys in KEYWORDS:
            if words & set(keys):
                found.setdefault(role, col)
                break
    return found


def load_test(path: str | Path, *, columns: dict[str, str | None] | None = None) -> TestData:
    """Read a test-machine export into internal units.

    Parameters
    ----------
    path
        The CSV file.
    columns
        Role -> column name given by the user (``displacement``, ``force``, ``cycle``, ``angle``,
        ``moment``); a name matches a header with or without its unit part. Other roles are
        recognised from the usual English names.
    """
    p = Path(path)
    raw = read_input(p, what="data file")
    table = read_table(p, _decode(p, raw))
    chosen: dict[str, Column] = {}
    for role, wanted in (columns or {}).items():
        if wanted:
            chosen[role] = _find_named(p, table.columns, wanted, f"--{role}-col")
    for role, col in _recognise(table.columns, {c.index for c in chosen.values()}).items():
        chosen.setdefault(role, col)
    arrays: dict[str, np.ndarray] = {}
    for role, col in chosen.items():
        scale = units.factor(QUANTITY[role], col.unit)
        if scale is None:
            raise LeaffabError(f"{p}: column '{col.header}': unknown {QUANTITY[role]} unit {col.unit!r} "
                               f"(known: {units.DISPLAY[QUANTITY[role]]})")
        values = table.data[:, col.index]
        arrays[f"{role}"] = values * scale if scale != 1.0 else values
    return TestData(
        path=p,
        sha256=hashlib.sha256(raw).hexdigest(),
        rows=table.data.shape[0],
        columns=chosen,
        displacement_mm=arrays.get("displacement"),
        force_N=arrays.get("force"),
        cycle=arrays.get("cycle"),
        angle_rad=arrays.get("angle"),
        moment_Nmm=arrays.get("moment"),
        time_s=arrays.get("time"),
    )
