"""Read a test export once, the same way for ``leaffab inspect`` and ``leaffab calibrate``.

``read_data`` detects the format (text or workbook), the encoding, delimiter and decimal mark, and
finds every table in the file: each data block of each sheet, with its header and units rows. It
ranks them (:func:`rank`) by how well their columns match the roles (a force and a displacement, or
an angle and a moment, first) and whether they hold enough rows for a cyclic test, and reads the
best one; ties go to the first in the file. ``--sheet``, ``--block`` and ``--specimen`` choose
another, and every message about the choice names the tables there are. Side-by-side specimens
(a group of columns per specimen) are split, specimen 1 read by default. Each column then gets a
role (:mod:`leaffab.readers.roles`), a unit and its scale; every unit is marked ``read`` (from the
file) or ``assumed`` (the default of its role, because the file names none).

This is the one entry point of the readers: bounds on what is read belong here, before parsing.
"""

from __future__ import annotations

import csv
import hashlib
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from leaffab.errors import LeaffabError
from leaffab.inputfiles import read_input
from leaffab.readers import guard, names, sniff, units
from leaffab.readers.roles import NO_COLUMN, QUANTITY, ROLES, assign_roles  # noqa: F401  (re-exported)
from leaffab.readers.table import Block, Column, find_blocks, specimen_of

MIN_TABLE_ROWS = 20
"""A table with fewer rows is a specimen or results table, not a cyclic test (the fit needs at least
20 points on one loading branch for standard errors that mean something, docs/model.md §7)."""

_TENSION = re.compile(r"\btensile|\btension\b|\bzug|\btraction|\btrazione|\btracci[oó]n|引張|拉伸")
_COMPRESSION = re.compile(r"\bcompress|\bdruck|\bcrush|圧縮|压缩")


@dataclass(frozen=True)
class Table:
    """One candidate table of the file, as ``inspect`` lists it."""

    sheet: str | None
    block: int
    line: int
    header_line: int | None
    units_line: int | None
    rows: int
    roles: tuple[str, ...]
    chosen: bool = False

    def to_json_dict(self) -> dict:
        return {"sheet": self.sheet, "block": self.block, "line": self.line, "header_line": self.header_line,
                "units_line": self.units_line, "rows": self.rows, "roles": list(self.roles), "chosen": self.chosen}

    def describe(self) -> str:
        where = (f"sheet '{self.sheet}' " if self.sheet is not None else "") + f"block {self.block}"
        return (f"{where} (line {self.line}, {self.rows} rows, "
                f"{'roles ' + '+'.join(self.roles) if self.roles else 'no role recognised'})")

    def flag(self) -> str:
        return (f"--sheet '{self.sheet}' " if self.sheet is not None else "") + f"--block {self.block}"


@dataclass(frozen=True, eq=False)
class Reading:
    """What was read from one file: the format facts, the chosen table and each role's column."""

    path: Path
    sha256: str
    format: str
    encoding: str | None
    delimiter: str | None
    decimal: str | None
    sheet: str | None
    sheets: tuple[str, ...]
    blocks: int
    block: Block
    roles: dict[str, Column] = field(hash=False)
    notes: tuple[str, ...] = ()
    tables: tuple[Table, ...] = ()
    role_sources: dict[str, str] = field(default_factory=dict, hash=False)
    ignored: dict[int, str] = field(default_factory=dict, hash=False)
    specimens: tuple[dict, ...] = ()
    mode: str | None = None  # "tension" or "compression" when the file says which

    @property
    def rows(self) -> int:
        return self.block.rows

    def role_of(self, col: Column) -> str | None:
        for role, c in self.roles.items():
            if c.index == col.index:
                return role
        return None

    def unit_source(self, col: Column) -> str | None:
        """``read`` when the file names the column's unit, ``assumed`` when a role column names none
        (its role's default is used), None for other columns without a unit."""
        if col.unit.strip():
            return "read"
        role = self.role_of(col)
        return "assumed" if role is not None and role != "cycle" else None

    def unit_scale(self, col: Column) -> tuple[str | None, float | None]:
        """(unit as leaffab reads it, factor from the file's unit to SI) for one column."""
        role = self.role_of(col)
        if role is not None:
            q = QUANTITY[role]
            f = units.factor(q, col.unit)
            shown = col.unit or (units.DEFAULT_UNIT[q] if q != "count" else None)
            if f is None or q == "count":
                return shown or None, None if f is None else f
            return shown or None, f * units.INTERNAL_TO_SI[q]
        q = units.quantity_of(col.unit)
        if q not in units.ROLE_QUANTITIES:
            return (col.unit or None), None
        return col.unit, units.factor(q, col.unit) * units.INTERNAL_TO_SI[q]

    def values(self, role: str) -> np.ndarray | None:
        """The role's column in leaffab's internal units (NaN where a cell is not a number)."""
        col = self.roles.get(role)
        if col is None:
            return None
        raw = self.block.values[col.index]
        scale = units.factor(QUANTITY[role], col.unit)
        if scale is None:
            raise LeaffabError(f"{self.path}: column '{col.header}': unknown {QUANTITY[role]} unit {col.unit!r} "
                               f"(known: {units.DISPLAY[QUANTITY[role]]})")
        return raw * scale if scale != 1.0 else raw

    def column_list(self) -> str:
        """Every column of the block with its unit, for messages."""
        return ", ".join(f"'{c.name}' [{c.unit or 'no unit'}]" + (" (text)" if c.kind == "text" else "")
                         for c in self.block.columns)

    def table_hint(self) -> str:
        """The other tables of the file and the flags that choose them, for messages ('' if none)."""
        others = [t for t in self.tables if not t.chosen]
        if not others:
            return ""
        chosen = next((t for t in self.tables if t.chosen), None)
        return (f" (read: {chosen.describe() if chosen else 'one table'}; the file also holds "
                + "; ".join(f"{t.describe()}, choose it with {t.flag()}" for t in others) + ")")


def rank(block: Block) -> tuple[bool, bool, int]:
    """How well a table fits a crease test: (a force and a displacement, or an angle and a moment,
    are recognised; it has at least :data:`MIN_TABLE_ROWS` rows; how many roles are recognised)."""
    roles = set(guess_roles(block))
    pair = {"force", "displacement"} <= roles or {"angle", "moment"} <= roles
    return pair, block.rows >= MIN_TABLE_ROWS, len(roles)


def guess_roles(block: Block) -> tuple[str, ...]:
    """Roles a table's columns name (by name, with a unit that fits) or measure (by a unit)."""
    found = set()
    for col in block.columns:
        if col.kind == "text":
            continue
        hit = names.match(col.name)
        if hit is not None and units.fits(QUANTITY[hit[0]], col.unit) and (col.kind != "labels" or hit[0] == "cycle"):
            found.add(hit[0])
            continue
        q = units.quantity_of(col.unit)
        for role, quantity in QUANTITY.items():
            if q == quantity and role != "cycle":
                found.add(role)
    return tuple(r for r in ROLES if r in found)


def read_data(path: str | Path, *, columns: dict[str, str | None] | None = None, sheet: str | None = None,
              block: int | None = None, specimen: int | None = None, strict: bool = True) -> Reading:
    """Read ``path`` (CSV/TSV/TXT/DAT or .xls/.xlsx/.xlsm/.ods) and recognise its columns.

    ``columns`` maps a role to the column name the user gave (with or without its unit), or to
    ``"none"`` to switch the role off. With ``strict=False`` (``leaffab inspect``) two columns that
    fit one role equally well leave the role open, with a note, instead of an error.
    """
    p = Path(path)
    raw = read_input(p, what="data file")
    guard.check(p, raw)  # limits, encryption and markup, before any parser sees the bytes
    fmt = sniff.spreadsheet_format(raw)
    notes: list[str] = []
    if fmt is None:
        if sheet is not None:
            raise LeaffabError(f"{p}: --sheet {sheet}: the file is text, not a workbook")
        from leaffab.readers import text as textmod

        decoded, encoding, padding = sniff.decode(p, raw)
        if padding:
            notes.append(f"{padding} NUL padding byte{'s' if padding != 1 else ''} ignored")
        try:
            rows, numbers, delimiter, decimal = textmod.read_rows(p, decoded)
        except csv.Error as exc:  # a quoted cell that runs on over many lines, past csv's field limit
            raise LeaffabError(f"{p}: not a table of numbers: {exc} (an unclosed quote?)") from None
        found, why = find_blocks(rows, numbers, decimal, delimiter)
        fmt_name = {"\t": "tsv", " ": "text"}.get(delimiter, "csv")
        sheet_list: tuple[str, ...] = ()
        if not found:
            raise LeaffabError(f"{p}: not a CSV file with a table of numbers ({why})")
        per_sheet = [(None, found, rows)]
    else:
        from leaffab.readers.sheets import read_sheets

        encoding = delimiter = None
        decimal = "."
        fmt_name = fmt
        all_sheets = read_sheets(p, raw)
        sheet_list = tuple(n for n, _ in all_sheets)
        per_sheet = _sheet_tables(p, all_sheets, sheet)
    sheet_name, blocks, rows = _choose_sheet(per_sheet, block, specimen)
    if fmt is not None:
        notes.append(f"sheet '{sheet_name}' of {len(sheet_list)} was read"
                     + ("" if sheet or len(sheet_list) == 1 else
                        " (the one whose table fits a crease test best; choose with --sheet)"))
    chosen = _pick_block(p, blocks, block, specimen, notes)
    tables = tuple(Table(name, b.number, int(b.lines[0]), b.header_line, b.units_line, b.rows, guess_roles(b),
                         name == sheet_name and b.number == chosen.number)
                   for name, bs, _ in per_sheet for b in bs)
    specimens = _specimen_list(blocks, chosen)
    if chosen.groups:
        number = specimen if specimen is not None and chosen.specimen != specimen else None
        if number is None and specimen is None:
            number = chosen.groups[0][0]
            notes.append(f"the table holds {len(chosen.groups)} specimens side by side; specimen {number} was read "
                         "(choose with --specimen N)")
        if number is not None:
            chosen = specimen_of(chosen, number)
    if delimiter is not None and len(chosen.columns) >= 2 and sum(
            not c.header.startswith("column ") for c in chosen.columns) == 1:
        other = [d for d in ",;\t" if d != delimiter and d in chosen.columns[0].header]
        if other:
            from leaffab.readers.text import DELIMITER_NAMES

            raise LeaffabError(f"{p}: mixed separators: the header (line {chosen.header_line}) is "
                               f"{DELIMITER_NAMES[other[0]]}-separated but the data rows are "
                               f"{DELIMITER_NAMES[delimiter]}-separated; save the file with one separator")
    if chosen.header_line is None:
        hint = "; ".join(f"{t.describe()} ({t.flag()})" for t in tables if not t.chosen)
        raise LeaffabError(f"{p}: no header row above the data (line {chosen.lines[0]}); the column names are "
                           "needed to tell force from displacement" + (f"; other tables: {hint}" if hint else ""))
    assignment = assign_roles(p, chosen, columns or {}, strict=strict)
    notes += assignment.notes
    return Reading(p, hashlib.sha256(raw).hexdigest(), fmt_name, encoding, delimiter, decimal, sheet_name,
                   sheet_list, len(blocks), chosen, assignment.roles, tuple(notes), tables, assignment.sources,
                   assignment.ignored, specimens, _mode(rows, chosen))


def _sheet_tables(path, sheets, wanted: str | None) -> list[tuple[str, list[Block], list]]:
    """(sheet, its tables, its rows) for the sheet named by ``--sheet``, or for every sheet that holds
    a table of numbers."""
    if wanted is not None:
        names_ = [n for n, _ in sheets]
        match = [i for i, n in enumerate(names_) if n.strip().casefold() == wanted.strip().casefold()]
        if not match and wanted.strip().isdigit() and 1 <= int(wanted) <= len(names_):
            match = [int(wanted) - 1]
        if not match:
            raise LeaffabError(f"{path}: --sheet {wanted}: no such sheet; the sheets are "
                               + ", ".join(repr(n) for n in names_))
        name, rows = sheets[match[0]]
        blocks, why = find_blocks(rows, list(range(1, len(rows) + 1)), ".")
        if not blocks:
            raise LeaffabError(f"{path}: sheet {name!r} holds no table of numbers ({why})")
        return [(name, blocks, rows)]
    out = []
    for name, rows in sheets:
        blocks, _ = find_blocks(rows, list(range(1, len(rows) + 1)), ".")
        if blocks:
            out.append((name, blocks, rows))
    if not out:
        raise LeaffabError(f"{path}: no sheet holds a table of numbers (sheets: "
                           + ", ".join(repr(n) for n, _ in sheets) + ")")
    return out


def _choose_sheet(per_sheet, block: int | None, specimen: int | None):
    """The sheet of the best-ranked table (``--block`` and ``--specimen`` then number the tables
    within it)."""
    if len(per_sheet) == 1:
        return per_sheet[0]
    best = max(range(len(per_sheet)), key=lambda i: (max(rank(b) for b in per_sheet[i][1]), -i))
    return per_sheet[best]


def _pick_block(path, blocks: list[Block], number: int | None, specimen: int | None, notes: list[str]) -> Block:
    if number is not None and specimen is not None:
        raise LeaffabError("--block and --specimen both choose a block; give one of them")
    listing = "; ".join(f"block {b.number} (line {int(b.lines[0])}, {b.rows} rows)" for b in blocks)
    if specimen is not None:
        hit = [b for b in blocks if b.specimen == specimen]
        if hit:
            return hit[0]
        side = [b for b in blocks if any(n == specimen for n, _ in b.groups)]
        if side:
            return side[0]
        have = sorted({b.specimen for b in blocks if b.specimen is not None}
                      | {n for b in blocks for n, _ in b.groups})
        raise LeaffabError(f"{path}: --specimen {specimen}: no block or column group is labelled specimen {specimen} "
                           + (f"(specimens: {', '.join(map(str, have))})" if have else
                              f"(no block names a specimen; {len(blocks)} block(s): {listing}; use --block N)"))
    if number is not None:
        if not 1 <= number <= len(blocks):
            raise LeaffabError(f"{path}: --block {number}: the file has {len(blocks)} data block(s): {listing}")
        return blocks[number - 1]
    best = max(range(len(blocks)), key=lambda i: (rank(blocks[i]), -i))
    if len(blocks) > 1:
        why = "" if best == 0 else (" (it fits a crease test best: "
                                    + "+".join(guess_roles(blocks[best])) + f", {blocks[best].rows} rows)")
        notes.append(f"the file holds {len(blocks)} data blocks; block {best + 1} was read{why} (choose with "
                     "--block N or --specimen N)")
    return blocks[best]


def _specimen_list(blocks: list[Block], chosen: Block) -> tuple[dict, ...]:
    """The specimens of the file, stacked (a block per specimen) or side by side (a column group each)."""
    out = [{"specimen": b.specimen, "layout": "stacked", "block": b.number, "rows": b.rows}
           for b in blocks if b.specimen is not None]
    for number, cols in chosen.groups:
        out.append({"specimen": number, "layout": "side by side", "block": chosen.number,
                    "columns": [c.header for c in chosen.columns if c.index in cols]})
    return tuple(out)


def _mode(rows: list, block: Block) -> str | None:
    """``tension`` or ``compression`` when the file's words say which (a method line, a column named
    ``Compressive extension``), else None."""
    words = [c.header for c in block.columns] + ([block.label] if block.label else [])
    for row in rows[:200]:
        if isinstance(row, list):
            words += [c for c in row if isinstance(c, str)]
    text = " ".join(words).casefold()
    tension, compression = bool(_TENSION.search(text)), bool(_COMPRESSION.search(text))
    if tension != compression:
        return "tension" if tension else "compression"
    return None
