"""Find the data blocks in rows of cells: header, units row, numeric and text columns.

A row is *data* when it holds at least one number, *text* when it holds words only, *blank* when
empty. A block is a run of data rows (blank rows inside are skipped) in which some row has two or
more numbers; its header is the text row above it, and the row between header and data is a units
row when at least half its cells are units (known ones or units of other channels such as ``%``,
``MPa``, ``d``). A new header (MTS 793's ``Datenerfassung`` blocks, Bluehill's "Specimen 2") starts
a new block. When some block has three rows or more, shorter ones are metadata and are dropped.

Per column: numeric when at least half its filled cells are numbers (the other cells become NaN and
are counted), otherwise text; a text column of cycle labels (``3-Stretch``, ``3-Recover``) is
turned into the cycle numbers it starts with.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from leaffab.readers import units
from leaffab.readers.text import NUMBER, Plain, bulk_numbers

# Both linear in the cell's length: no two stars over the same characters (``\s*\D`` matches
# exactly what ``\D`` does, and the optional "No." takes its own blanks).
_LABEL = re.compile(r"^\s*(\d+)\s*[-_:. ]\D")
_SPECIMEN = re.compile(r"(specimen|sample|probe|próbka|probka|éprouvette|eprouvette|probeta|provino|试样|样品|試験片)"
                       r"\s*(?:(?:no\.?|nr\.?|n°|#)\s*)?(\d+)", re.IGNORECASE)
_BLANK, _TEXT, _DATA = 0, 1, 2


@dataclass(frozen=True)
class Column:
    """One column of a block: the header cell as written, its name without unit, the unit text and
    what the column holds (``number``, ``text`` or cycle ``labels``)."""

    index: int
    header: str
    name: str
    unit: str
    kind: str
    bad_cells: int = 0  # cells of a numeric column that are not finite numbers
    first_bad_line: int | None = None


@dataclass(frozen=True, eq=False)
class Block:
    """One table of data in the file (1-based ``number`` in file order)."""

    number: int
    label: str | None  # the text line above the header, e.g. "Specimen 2" or "Datenerfassung"
    specimen: int | None
    header_line: int | None
    units_line: int | None
    columns: tuple[Column, ...]
    values: dict[int, np.ndarray] = field(repr=False)  # numeric and label columns, by index
    texts: dict[int, list[str]] = field(repr=False)  # text columns, kept aside
    lines: np.ndarray = field(repr=False)  # line (or sheet row) number of each data row

    @property
    def rows(self) -> int:
        return int(self.lines.size)


def split_header(cell: str) -> tuple[str, str]:
    """Column name and unit text of one header cell; a bracketed qualifier that is not a unit stays
    in the name.

    >>> split_header("Load (N)"), split_header("Kraft [kN]"), split_header("moment_Nmm")
    (('Load', 'N'), ('Kraft', 'kN'), ('moment', 'Nmm'))
    >>> split_header("Total Cycle Count(Rotary Waveform)")
    ('Total Cycle Count(Rotary Waveform)', '')
    """
    # linear: the name ends in a non-blank, so the blanks before the bracket are the \s* alone
    m = re.match(r"^((?:.*\S)?)\s*[(\[]([^()\[\]]*)[)\]]\s*$", cell)
    if m and m.group(1) and _unit_like(m.group(2)):
        return m.group(1).strip(), m.group(2).strip()
    m = re.match(r"^(.+)_([^_]+)$", cell)
    if m and units.is_unit(m.group(2)):
        return m.group(1).strip(), m.group(2)
    return cell.strip(), ""


def _unit_like(text: str) -> bool:
    t = text.strip()
    if units.looks_like_unit(t):
        return True
    # short symbols nobody would call a qualifier: "lbs", "mm/min", "kN*m"; not "Rotary Waveform"
    return 0 < len(t) <= 6 and not re.search(r"\s", t) and not (t.isalpha() and len(t) > 4)


def _is_units_row(cells: list) -> bool:
    """At least half the cells are units, and more cells are only units than only column names
    ("cycles" is both a count unit and a name: "s, mm, N, cycles" is a units row, "cycle, fold angle
    (deg)" a header)."""
    from leaffab.readers.names import match

    filled = [c for c in cells if isinstance(c, str) and c]
    if not filled or len(filled) < sum(1 for c in cells if c != ""):
        return False
    unit = [units.looks_like_unit(c) or bool(re.fullmatch(r"[(\[][^()\[\]]*[)\]]", c)) for c in filled]
    name = [match(c) is not None for c in filled]
    unit_only = sum(u and not n for u, n in zip(unit, name))
    name_only = sum(n and not u for u, n in zip(unit, name))
    return 2 * sum(unit) >= len(filled) and unit_only > name_only


def _classify(row: list, decimal: str) -> tuple[int, list]:
    """(kind, cells): cells as given (stripped strings, or floats from a workbook), trailing empty
    cells dropped; numbers are converted column by column in :func:`_block`."""
    while row and (row[-1] == "" or (isinstance(row[-1], str) and not row[-1].strip())):
        row = row[:-1]
    if not row:
        return _BLANK, row
    is_num = NUMBER[decimal].fullmatch
    last = row[-1]
    if type(last) is float or is_num(last) or any(type(c) is float or is_num(c) for c in row):
        return _DATA, row
    return _TEXT, [c.strip() if type(c) is str else c for c in row]


def _column_numbers(col, decimal: str) -> tuple[np.ndarray | None, int, int]:
    """(values with NaN where a cell is not a number, numeric cells, filled cells) of one column;
    values is None for an empty column. All-number columns convert in one numpy call."""
    try:
        if decimal == ",":
            arr = np.array([v.replace(",", ".") if type(v) is str else v for v in col], dtype=float)
        else:
            arr = np.array(col, dtype=float)
        return arr, arr.size, arr.size
    except ValueError:
        pass
    is_num = NUMBER[decimal].fullmatch
    vals = []
    numeric = filled = 0
    for v in col:
        if type(v) is float:
            vals.append(v)
            numeric += 1
            filled += 1
        elif v == "":
            vals.append(math.nan)
        elif is_num(v):
            vals.append(float(v.replace(",", ".") if decimal == "," else v))
            numeric += 1
            filled += 1
        else:
            vals.append(math.nan)
            filled += 1
    return (np.array(vals, dtype=float) if filled else None), numeric, filled


def _split_plain(line: str, delimiter: str | None) -> list[str]:
    line = line.replace('"', "")
    return line.split() if delimiter in (None, " ") else [c.strip() for c in line.split(delimiter)]


def find_blocks(rows: list, line_numbers: list[int], decimal: str,
                delimiter: str | None = None) -> tuple[list[Block], str | None]:
    """Every data block in ``rows`` and, when there is none, why (for the message).

    A row is a list of cells, or a :class:`~leaffab.readers.text.Plain` line of numbers that is only
    split when its block is not all plain lines (then the block is parsed in one go).
    """
    kinds, cells = [], []
    for row in rows:
        if type(row) is Plain:
            kinds.append(_DATA if row.strip(' \t"' + (delimiter or "")) else _BLANK)
            cells.append(row)
            continue
        k, c = _classify(row, decimal)
        kinds.append(k)
        cells.append(c)
    runs: list[tuple[int, int]] = []  # [start, stop) over rows, stop after the last data row
    i, n = 0, len(rows)
    while i < n:
        if kinds[i] != _DATA:
            i += 1
            continue
        j, last = i, i
        while j < n and kinds[j] != _TEXT:
            if kinds[j] == _DATA:
                last = j
            j += 1
        if any(_numbers_in(cells[r], delimiter, decimal) >= 2 for r in range(i, last + 1)):
            runs.append((i, last + 1))
        i = j
    if not runs:
        return [], "no rows of numbers"
    if any(b - a >= 3 for a, b in runs):
        runs = [r for r in runs if r[1] - r[0] >= 3]
    blocks = []
    prev_end = 0
    for a, b in runs:
        above = [r for r in range(prev_end, a) if kinds[r] == _TEXT]
        blocks.append(_block(len(blocks) + 1, cells, kinds, above, a, b, line_numbers, decimal, delimiter))
        prev_end = b
    return blocks, None


def _numbers_in(row, delimiter, decimal: str) -> int:
    if type(row) is Plain:
        return len(_split_plain(row, delimiter))
    is_num = NUMBER[decimal].fullmatch
    return sum(type(v) is float or bool(is_num(v)) for v in row)


def _block(number_: int, cells, kinds, above: list[int], a: int, b: int, line_numbers, decimal: str,
           delimiter: str | None) -> Block:
    header_row = units_row = None
    if above:
        if len(above) >= 2 and _is_units_row(cells[above[-1]]) and above[-1] == _prev_nonblank(kinds, a):
            units_row, header_row = above[-1], above[-2]
        else:
            header_row = above[-1]
    label = None
    rest = [r for r in above if r not in (header_row, units_row)]
    for r in reversed(rest):
        text = " ".join(str(c) for c in cells[r] if c != "")
        if text:
            label = text
            break
    spec = _SPECIMEN.search(label) if label else None
    data_rows = [r for r in range(a, b) if kinds[r] == _DATA]
    bulk = None
    if all(type(cells[r]) is Plain for r in data_rows):
        bulk = bulk_numbers([cells[r] for r in data_rows], delimiter or " ", decimal)
    if bulk is None:  # split the plain lines of this block one by one
        for r in data_rows:
            if type(cells[r]) is Plain:
                cells[r] = _classify(_split_plain(cells[r], delimiter), decimal)[1]
        width = max(len(cells[r]) for r in data_rows)
    else:
        width = bulk.shape[1]
    head = cells[header_row] if header_row is not None else []
    unit_cells = cells[units_row] if units_row is not None else []
    width = max(width, min(len(head), width))
    lines = np.array([line_numbers[r] for r in data_rows], dtype=np.int64)
    if bulk is None:  # the block's columns, rows padded to the width with empty cells
        table = list(zip(*(cells[r] + [""] * (width - len(cells[r])) if len(cells[r]) < width else cells[r]
                           for r in data_rows)))
    columns, values, texts = [], {}, {}
    for idx in range(width):
        cell = str(head[idx]) if idx < len(head) and head[idx] != "" else ""
        if isinstance(head[idx] if idx < len(head) else "", float):
            cell = f"{head[idx]:g}"
        name, unit = split_header(cell)
        if not unit and idx < len(unit_cells) and isinstance(unit_cells[idx], str):
            unit = unit_cells[idx].strip().strip("()[]").strip()
        header = cell or f"column {idx + 1}"
        if bulk is not None:
            arr = bulk[:, idx]
            bad = ~np.isfinite(arr)
            first = int(lines[np.flatnonzero(bad)[0]]) if bad.any() else None
            columns.append(Column(idx, header, name or header, unit, "number", int(bad.sum()), first))
            values[idx] = arr
            continue
        col = table[idx]
        arr, numeric, filled = _column_numbers(col, decimal)
        header = cell or f"column {idx + 1}"
        name = name or header
        if arr is None:
            continue  # an empty column (a trailing delimiter, a spacer column)
        if 2 * numeric >= filled:
            bad = ~np.isfinite(arr)
            first = int(lines[np.flatnonzero(bad)[0]]) if bad.any() else None
            columns.append(Column(idx, header, name, unit, "number", int(bad.sum()), first))
            values[idx] = arr
            continue
        strings = [str(v).strip() for v in col]
        found = [_LABEL.match(s) for s in strings]
        if sum(m is not None for m in found) >= 0.9 * filled:
            values[idx] = np.array([float(m.group(1)) if m else math.nan for m in found])
            columns.append(Column(idx, header, name, unit, "labels"))
        else:
            texts[idx] = strings
            columns.append(Column(idx, header, name, unit, "text"))
    return Block(number_, label, int(spec.group(2)) if spec else None,
                 line_numbers[header_row] if header_row is not None else None,
                 line_numbers[units_row] if units_row is not None else None,
                 tuple(columns), values, texts, lines)


def _prev_nonblank(kinds, a: int) -> int | None:
    for r in range(a - 1, -1, -1):
        if kinds[r] != _BLANK:
            return r
    return None
