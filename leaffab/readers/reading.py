"""Read a test export once, the same way for ``leaffab inspect`` and ``leaffab calibrate``.

``read_data`` detects the format (text or workbook), the encoding, delimiter and decimal mark, the
sheet, the data blocks, header and units rows, and gives every column a role from the table in
:mod:`leaffab.readers.names` (or from the user's ``--ROLE-col`` names), a unit and its scale.

Defaults that are stated to the user: the sheet is the first one holding a table of numbers; the
block is the first one in the file (``--block N`` or ``--specimen N`` pick another).
"""

from __future__ import annotations

import csv
import hashlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from leaffab.errors import LeaffabError
from leaffab.inputfiles import read_input
from leaffab.readers import guard, names, sniff, units
from leaffab.readers.table import Block, Column, find_blocks

ROLES = ("displacement", "force", "time", "cycle", "angle", "moment")
QUANTITY = {"time": "time", "displacement": "length", "force": "force", "cycle": "count", "angle": "angle",
            "moment": "moment"}
NO_COLUMN = "none"  # --cycle-col none: ignore the machine's cycle column


@dataclass(frozen=True, eq=False)
class Reading:
    """What was read from one file: the format facts, the chosen block and each role's column."""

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

    @property
    def rows(self) -> int:
        return self.block.rows

    def role_of(self, col: Column) -> str | None:
        for role, c in self.roles.items():
            if c.index == col.index:
                return role
        return None

    def unit_scale(self, col: Column) -> tuple[str | None, float | None]:
        """(unit as leaffab reads it, factor from the file's unit to SI) for one column."""
        role = self.role_of(col)
        if role is not None:
            q = QUANTITY[role]
            f = units.factor(q, col.unit)
            shown = col.unit or (units.DEFAULT_UNIT[q] if q != "count" else None)
            return shown or None, None if f is None else f * units.INTERNAL_TO_SI[q]
        q = units.quantity_of(col.unit)
        if q is None:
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


def read_data(path: str | Path, *, columns: dict[str, str | None] | None = None, sheet: str | None = None,
              block: int | None = None, specimen: int | None = None, strict: bool = True) -> Reading:
    """Read ``path`` (CSV/TSV/TXT/DAT or .xls/.xlsx/.xlsm/.ods) and recognise its columns.

    ``columns`` maps a role to the column name the user gave (with or without its unit); the cycle
    role may be ``"none"`` to ignore a cycle column. With ``strict=False`` (``leaffab inspect``) two
    columns that fit one role equally well leave the role open, with a note, instead of an error.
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

        decoded, encoding = sniff.decode(p, raw)
        try:
            rows, numbers, delimiter, decimal = textmod.read_rows(p, decoded)
        except csv.Error as exc:  # a quoted cell that runs on over many lines, past csv's field limit
            raise LeaffabError(f"{p}: not a table of numbers: {exc} (an unclosed quote?)") from None
        blocks, why = find_blocks(rows, numbers, decimal, delimiter)
        fmt_name = {"\t": "tsv", " ": "text"}.get(delimiter, "csv")
        sheet_name, sheet_list = None, ()
        if not blocks:
            raise LeaffabError(f"{p}: not a CSV file with a table of numbers ({why})")
    else:
        from leaffab.readers.sheets import read_sheets

        encoding = delimiter = None
        decimal = "."
        fmt_name = fmt
        all_sheets = read_sheets(p, raw)
        sheet_list = tuple(n for n, _ in all_sheets)
        sheet_name, blocks = _pick_sheet(p, all_sheets, sheet)
        notes.append(f"sheet '{sheet_name}' of {len(sheet_list)} was read"
                     + ("" if sheet or len(sheet_list) == 1 else
                        " (the first with a table of numbers; choose with --sheet)"))
    chosen = _pick_block(p, blocks, block, specimen, notes)
    if delimiter is not None and len(chosen.columns) >= 2 and sum(
            not c.header.startswith("column ") for c in chosen.columns) == 1:
        other = [d for d in ",;\t" if d != delimiter and d in chosen.columns[0].header]
        if other:
            from leaffab.readers.text import DELIMITER_NAMES

            raise LeaffabError(f"{p}: mixed separators: the header (line {chosen.header_line}) is "
                               f"{DELIMITER_NAMES[other[0]]}-separated but the data rows are "
                               f"{DELIMITER_NAMES[delimiter]}-separated; save the file with one separator")
    if chosen.header_line is None:
        raise LeaffabError(f"{p}: no header row above the data (line {chosen.lines[0]}); the column names are "
                           "needed to tell force from displacement")
    roles = _assign_roles(p, chosen, columns or {}, notes if not strict else None)
    return Reading(p, hashlib.sha256(raw).hexdigest(), fmt_name, encoding, delimiter, decimal, sheet_name,
                   sheet_list, len(blocks), chosen, roles, tuple(notes))


def _pick_sheet(path, sheets, wanted: str | None) -> tuple[str, list[Block]]:
    if wanted is not None:
        names_ = [n for n, _ in sheets]
        match = [i for i, n in enumerate(names_) if n.strip().lower() == wanted.strip().lower()]
        if not match and wanted.strip().isdigit() and 1 <= int(wanted) <= len(names_):
            match = [int(wanted) - 1]
        if not match:
            raise LeaffabError(f"{path}: --sheet {wanted}: no such sheet; the sheets are "
                               + ", ".join(repr(n) for n in names_))
        name, rows = sheets[match[0]]
        blocks, why = find_blocks(rows, list(range(1, len(rows) + 1)), ".")
        if not blocks:
            raise LeaffabError(f"{path}: sheet {name!r} holds no table of numbers ({why})")
        return name, blocks
    for name, rows in sheets:
        blocks, _ = find_blocks(rows, list(range(1, len(rows) + 1)), ".")
        if blocks:
            return name, blocks
    raise LeaffabError(f"{path}: no sheet holds a table of numbers (sheets: "
                       + ", ".join(repr(n) for n, _ in sheets) + ")")


def _pick_block(path, blocks: list[Block], number: int | None, specimen: int | None, notes: list[str]) -> Block:
    if number is not None and specimen is not None:
        raise LeaffabError("--block and --specimen both choose a block; give one of them")
    if specimen is not None:
        hit = [b for b in blocks if b.specimen == specimen]
        if not hit:
            have = sorted({b.specimen for b in blocks if b.specimen is not None})
            raise LeaffabError(f"{path}: --specimen {specimen}: no block is labelled specimen {specimen} "
                               + (f"(specimens: {', '.join(map(str, have))})" if have else
                                  f"(no block names a specimen; {len(blocks)} block(s): use --block N)"))
        return hit[0]
    if number is not None:
        if not 1 <= number <= len(blocks):
            raise LeaffabError(f"{path}: --block {number}: the file has {len(blocks)} data block(s)")
        return blocks[number - 1]
    if len(blocks) > 1:
        notes.append(f"the file holds {len(blocks)} data blocks; block 1 was read (choose with --block N or "
                     "--specimen N)")
    return blocks[0]


def _find_named(path, block: Block, wanted: str, flag: str) -> Column:
    w = wanted.strip().lower()
    for col in block.columns:
        if col.header.lower() == w or col.name.lower() == w:
            return col
    wn = names.normalise_name(wanted)
    for col in block.columns:
        if wn and names.normalise_name(col.header) == wn:
            return col
    listed = ", ".join(repr(c.header) for c in block.columns)
    raise LeaffabError(f"{path}: no column named {wanted!r} ({flag}); the columns are {listed}")


def _assign_roles(path, block: Block, wanted: dict[str, str | None], notes: list[str] | None) -> dict[str, Column]:
    chosen: dict[str, Column] = {}
    by_user: dict[int, str] = {}
    for role, name in wanted.items():
        if not name or (role == "cycle" and name.strip().lower() == NO_COLUMN):
            continue
        col = _find_named(path, block, name, f"--{role}-col")
        if col.index in by_user:
            other = by_user[col.index]
            raise LeaffabError(f"{path}: column '{col.header}' is named for two roles: {other} (--{other}-col) "
                               f"and {role} (--{role}-col)")
        if col.kind == "text":
            raise LeaffabError(f"{path}: column '{col.header}' (--{role}-col) holds text, not numbers")
        by_user[col.index] = role
        chosen[role] = col
    for role, col in chosen.items():
        _check_unit(path, col, role, f" (--{role}-col)")
    candidates: dict[str, list[tuple[tuple[int, int], Column]]] = {}
    for col in block.columns:
        if col.index in by_user or col.kind == "text":
            continue
        hit = names.match(col.name)
        if hit is None:
            continue
        role, rank = hit
        if col.kind == "labels" and role != "cycle":
            continue
        q = units.quantity_of(col.unit)
        if q is not None and q != QUANTITY[role]:
            continue  # "Position (deg)" is not a displacement
        candidates.setdefault(role, []).append((rank, col))
    skip_cycle = (wanted.get("cycle") or "").strip().lower() == NO_COLUMN
    for role in ROLES:
        if role in chosen or role not in candidates or (role == "cycle" and skip_cycle):
            continue
        ranked = sorted(candidates[role], key=lambda rc: (rc[0], rc[1].index))
        best = [c for r, c in ranked if r == ranked[0][0]]
        if len(best) > 1 and role not in ("time", "cycle"):
            listed = " and ".join(f"'{c.header}'" for c in best)
            msg = f"two columns could be the {role}: {listed}; choose one with --{role}-col"
            if notes is None:
                raise LeaffabError(f"{path}: {msg}")
            notes.append(msg)
            continue
        chosen[role] = best[0]
    return chosen


def _check_unit(path, col: Column, role: str, flag: str) -> None:
    q = units.quantity_of(col.unit)
    if q is not None and q != QUANTITY[role]:
        raise LeaffabError(f"{path}: column '{col.header}'{flag} is in {col.unit}, a {q} unit, but the {role} "
                           f"needs a {QUANTITY[role]} unit ({units.DISPLAY[QUANTITY[role]]})")
