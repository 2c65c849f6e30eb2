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
import unicodedata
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
    groups: tuple = ()  # side-by-side specimens: ((specimen number, column indices), ...)

    @property
    def rows(self) -> int:
        return int(self.lines.size)


def split_header(cell: str) -> tuple[str, str]:
    """Column name and unit text of one header cell, the unit written in brackets, after a comma,
    after an underscore or (after a recognised name) a space; a bracketed qualifier that is not a
    unit stays in the name. The cell is read in NFKC form (full-width brackets and letters as ASCII).

    >>> split_header("Load (N)"), split_header("Kraft [kN]"), split_header("moment_Nmm")
    (('Load', 'N'), ('Kraft', 'kN'), ('moment', 'Nmm'))
    >>> split_header("Total Cycle Count(Rotary Waveform)"), split_header("Fz, gf"), split_header("Extension mm")
    (('Total Cycle Count(Rotary Waveform)', ''), ('Fz', 'gf'), ('Extension', 'mm'))
    """
    from leaffab.readers.names import match

    c = unicodedata.normalize("NFKC", cell).strip()
    if c.endswith((")", "]")):
        i = c.rfind("(" if c[-1] == ")" else "[")
        inner = c[i + 1:-1]
        if i > 0 and not any(ch in inner for ch in "()[]") and c[:i].strip() and _unit_like(inner):
            return c[:i].strip(), inner.strip()
    i = c.rfind(",")
    if i > 0 and c[:i].strip() and units.looks_like_unit(c[i + 1:]):
        return c[:i].strip(), c[i + 1:].strip()
    i = c.rfind("_")
    if i > 0 and c[i + 1:] and units.is_unit(c[i + 1:]):
        return c[:i].strip(), c[i + 1:]
    parts = c.rsplit(None, 1)
    if len(parts) == 2 and units.quantity_of(parts[1]) in units.ROLE_QUANTITIES and match(parts[0]) is not None:
        return parts[0].strip(), parts[1]
    return c, ""


_AXES = frozenset({"x", "y", "z"})


def _unit_like(text: str) -> bool:
    t = text.strip()
    if not t or t.casefold() in _AXES:  # "Position (z)": an axis, not a unit
        return False
    if units.looks_like_unit(t):
        return True
    # short symbols nobody would call a qualifier (kept as an unknown unit, so that a role column in
    # an unknown unit is refused rather than read in a default one); not "Rotary Waveform"
    return len(t) <= 6 and not any(ch.isspace() for ch in t) and not (t.isalpha() and len(t) > 4)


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
    inherited = None  # (header row, units row) of the last block that had its own header
    for a, b in runs:
        above = [r for r in range(prev_end, a) if kinds[r] == _TEXT]
        header_row, units_row = _choose_header(cells, above)
        if header_row is None and inherited is not None:
            # "Sample 2" between stacked blocks, the names written once at the top
            header_row, units_row = inherited
        elif header_row is not None:
            inherited = (header_row, units_row)
        elif above:
            header_row = above[-1]
        blocks.append(_block(len(blocks) + 1, cells, kinds, above, a, b, line_numbers, decimal, delimiter,
                             header_row, units_row))
        prev_end = b
    return blocks, None


_HEADER_SEARCH = 6
"""Text rows above a block searched for its header: vendors write a specimen line, a units row or a
data-acquisition title between the names and the numbers."""


def header_score(cells: list, unit_cells: list = ()) -> int:
    """How much a row reads as the header of a table: cells naming a role, plus cells with a unit
    (in the cell or on the units row below)."""
    from leaffab.readers.names import match

    score = 0
    for k, c in enumerate(cells):
        if not isinstance(c, str) or not c:
            continue
        name, unit = split_header(c)
        if match(name) is not None:
            score += 2
        below = unit_cells[k] if k < len(unit_cells) else ""
        if unit or (isinstance(below, str) and below and units.looks_like_unit(below)):
            score += 1
    return score


def _choose_header(cells, above: list[int]) -> tuple[int | None, int | None]:
    """(header row, units row) among the text rows above a block: the nearest of the best-scoring
    rows (:func:`header_score`), its units row the text row right after it when that reads as
    units; (None, None) when no row names a role or a unit."""
    best = None
    near = above[-_HEADER_SEARCH:]
    for dist, pos in enumerate(range(len(near) - 1, -1, -1)):
        h = near[pos]
        if _is_units_row(cells[h]):
            continue
        u = near[pos + 1] if pos + 1 < len(near) and _is_units_row(cells[near[pos + 1]]) else None
        score = header_score(cells[h], cells[u] if u is not None else [])
        if score and (best is None or (score, -dist) > best[0]):
            best = ((score, -dist), h, u)
    if best is None:
        return None, None
    return best[1], best[2]


def _numbers_in(row, delimiter, decimal: str) -> int:
    if type(row) is Plain:
        return len(_split_plain(row, delimiter))
    is_num = NUMBER[decimal].fullmatch
    return sum(type(v) is float or bool(is_num(v)) for v in row)


def _block(number_: int, cells, kinds, above: list[int], a: int, b: int, line_numbers, decimal: str,
           delimiter: str | None, header_row: int | None, units_row: int | None) -> Block:
    label = None
    groups: dict[int, int] = {}  # first column of a side-by-side specimen -> its number
    rest = [r for r in above if r not in (header_row, units_row)]
    for r in reversed(rest):
        marks = {k: int(m.group(2)) for k, c in enumerate(cells[r])
                 if isinstance(c, str) and (m := _SPECIMEN.search(c)) is not None}
        if len(marks) >= 2 and not groups:
            groups = marks
            continue
        text = " ".join(str(c) for c in cells[r] if c != "")
        if text and label is None:
            label = text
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
    columns, group_list = _side_by_side(columns, groups, width)
    return Block(number_, label, int(spec.group(2)) if spec else None,
                 line_numbers[header_row] if header_row is not None else None,
                 line_numbers[units_row] if units_row is not None else None,
                 tuple(columns), values, texts, lines, group_list)


def _side_by_side(columns: list[Column], marks: dict[int, int], width: int):
    """Columns (later groups named after the first when their names are written once) and the
    side-by-side specimens of a block: ``((specimen, column indices), ...)``.

    Specimens are the column groups that start under a ``Specimen N`` label of the row above the
    header; without such a row, a header whose names repeat (``Extension, Load, Extension, Load``,
    optionally after one shared column such as the time) is read as one group per repetition.
    Columns left of the first group belong to every specimen.
    """
    from leaffab.readers.names import normalise_name

    if marks:
        starts = sorted(marks)
        spans = [(marks[st], st, starts[i + 1] if i + 1 < len(starts) else max(width, st + 1))
                 for i, st in enumerate(starts)]
    else:
        spans = []
        names = [normalise_name(c.name) for c in columns]
        for shared in (0, 1):
            rest = names[shared:]
            for p in range(2, len(rest) // 2 + 1):  # a specimen has two channels at least
                if len(rest) % p == 0 and len(rest) // p >= 2 and all(
                        rest[i] == rest[i % p] for i in range(len(rest))) and any(rest[:p]):
                    idx = [c.index for c in columns[shared:]]
                    spans = [(k + 1, idx[k * p], idx[(k + 1) * p - 1] + 1) for k in range(len(rest) // p)]
                    break
            if spans:
                break
    if len(spans) < 2:
        return columns, ()
    by_index = {c.index: c for c in columns}
    _, first_start, first_end = spans[0]
    out = []
    for c in columns:
        if c.header == f"column {c.index + 1}" and c.index >= first_end:
            for _, st, end in spans:
                src = by_index.get(first_start + c.index - st) if st <= c.index < end else None
                if src is not None and src.index < first_end:
                    c = Column(c.index, src.header, src.name, src.unit, c.kind, c.bad_cells, c.first_bad_line)
        out.append(c)
    shared_cols = tuple(c.index for c in out if c.index < first_start)
    groups = tuple((num, shared_cols + tuple(c.index for c in out if st <= c.index < end)) for num, st, end in spans)
    return out, tuple(g for g in groups if len(g[1]) > len(shared_cols))


def specimen_of(block: Block, number: int) -> Block:
    """The side-by-side specimen ``number`` of ``block``: its columns (and the shared ones), the rows
    up to its last filled one (specimens of different lengths leave empty cells below)."""
    cols = dict(block.groups)[number]
    keep = tuple(c for c in block.columns if c.index in cols)
    shared = _shared(block)
    filled = np.zeros(block.rows, bool)
    for c in keep:
        if c.index in block.values and c.index not in shared:
            filled |= np.isfinite(block.values[c.index])
    stop = int(np.flatnonzero(filled)[-1]) + 1 if filled.any() else 0
    values = {i: v[:stop] for i, v in block.values.items() if i in cols}
    texts = {i: t[:stop] for i, t in block.texts.items() if i in cols}
    keep = tuple(_recount(c, values.get(c.index), block.lines[:stop]) for c in keep)
    return Block(block.number, block.label, number, block.header_line, block.units_line, keep, values, texts,
                 block.lines[:stop], block.groups)


def _shared(block: Block) -> set[int]:
    sets = [set(cols) for _, cols in block.groups]
    return set.intersection(*sets) if sets else set()


def _recount(col: Column, arr, lines) -> Column:
    if arr is None or col.kind != "number":
        return col
    bad = ~np.isfinite(arr)
    first = int(lines[np.flatnonzero(bad)[0]]) if bad.any() else None
    return Column(col.index, col.header, col.name, col.unit, col.kind, int(bad.sum()), first)


def _prev_nonblank(kinds, a: int) -> int | None:
    for r in range(a - 1, -1, -1):
        if kinds[r] != _BLANK:
            return r
    return None
