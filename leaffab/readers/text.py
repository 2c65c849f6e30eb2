"""Split a decoded text export into rows of cells: delimiter and decimal mark found from the data.

Dialects tried: comma, semicolon, tab and runs of spaces between fields; point or comma as
the decimal mark. The dialect is the one that reads the most lines near the end of the file as rows
of numbers of one width, with the largest share of numeric cells; the same is checked near the top
of the data, so that a file whose lines disagree is refused as mixed rather than misread.
"""

from __future__ import annotations

import csv
import re
from collections import Counter

import numpy as np

from leaffab.errors import LeaffabError

# (delimiter, decimal mark) in order of preference when several read the data equally well; " " is
# any run of white space (.dat/.txt exports)
DIALECTS = ((",", "."), (";", "."), (";", ","), ("\t", "."), ("\t", ","), (" ", "."), (" ", ","))
_SNIFF_LINES = 80
DELIMITER_NAMES = {",": "comma", ";": "semicolon", "\t": "tab", " ": "space"}


NUMBER = {
    ".": re.compile(r"\s*(?:[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?|[+-]?(?:nan|inf|infinity))\s*", re.IGNORECASE),
    ",": re.compile(r"\s*(?:[+-]?(?:\d+(?:,\d*)?|,\d+)(?:[eE][+-]?\d+)?|[+-]?(?:nan|inf|infinity))\s*", re.IGNORECASE),
}
"""A cell that is a number in each decimal convention (what float() reads, NaN and inf included);
linear in the cell's length: digits, then optionally the mark and more digits, rather than digits,
an optional mark and digits again, which backtracks quadratically over a long run of digits that
is no number."""


def number(cell: str, decimal: str) -> float | None:
    """The cell as a float in this decimal convention, or None when it is not a number."""
    s = cell.strip()
    if decimal == ",":
        if "." in s:
            return None
        s = s.replace(",", ".")
    try:
        return float(s)
    except ValueError:
        return None


def split_lines(lines: list[str], delimiter: str) -> list[list[str]]:
    if delimiter == " ":
        return [line.split() for line in lines]
    return [[c.strip() for c in row] for row in csv.reader(lines, delimiter=delimiter)]


def _score(lines: list[str], delimiter: str, decimal: str) -> tuple[int, float, int]:
    """(lines read as >= 2 numbers at the commonest width, share of numeric cells, that width)."""
    rows = split_lines(lines, delimiter)
    widths, shares = [], []
    for row in rows:
        while row and not row[-1]:
            row.pop()
        nums = sum(number(c, decimal) is not None for c in row)
        if nums >= 2:
            widths.append(len(row))
            shares.append(nums / len(row))
    if not widths:
        return 0, 0.0, 0
    width, count = Counter(widths).most_common(1)[0]
    share = sum(s for w, s in zip(widths, shares) if w == width) / count
    return count, share, width


def sniff(lines: list[str]) -> tuple[str, str] | None:
    """Best (delimiter, decimal) for these lines, or None when no dialect reads rows of numbers."""
    best = None
    for rank, (delim, dec) in enumerate(DIALECTS):
        count, share, width = _score(lines, delim, dec)
        if count == 0:
            continue
        key = (count, round(share, 6), -rank)
        if best is None or key > best[0]:
            best = (key, delim, dec)
    return None if best is None else (best[1], best[2])


class Plain(str):
    """A raw line that holds only numbers, delimiters and quotes: parsed in bulk per block (fast)."""


def _plain_pattern(delimiter: str, decimal: str) -> re.Pattern:
    allowed = re.escape("0123456789eE+-\"" + decimal + ("" if delimiter == " " else delimiter))
    if delimiter == " ":
        return re.compile(f"[{allowed}\\s]*")
    d = re.escape(delimiter)
    # no empty cell inside the row (it would shift the columns when split on white space)
    return re.compile(f"(?!\\s*{d})(?!.*{d}\\s*{d})[{allowed} \\t]*")


def _tail_with_digits(lines: list[str], start: int, step: int, count: int) -> list[int]:
    out, i = [], start
    while 0 <= i < len(lines) and len(out) < count:
        if _DIGIT.search(lines[i]):
            out.append(i)
        i += step
    return out


_DIGIT = re.compile(r"\d")


def read_rows(path, text: str) -> tuple[list, list[int], str, str]:
    """Rows (lists of cells, or :class:`Plain` lines of numbers), the 1-based line number of each row,
    the delimiter and the decimal mark."""
    lines = text.splitlines()
    tail_idx = _tail_with_digits(lines, len(lines) - 1, -1, _SNIFF_LINES)[::-1]
    dialect = sniff([lines[i] for i in tail_idx])
    if dialect is None:
        raise LeaffabError(f"{path}: not a CSV file with a table of numbers (no rows of numbers found with "
                           "comma, semicolon, tab or spaces between fields)")
    if len(lines) > 4 * _SNIFF_LINES:
        head_idx = _tail_with_digits(lines, len(lines) // 10, 1, _SNIFF_LINES)
        head = sniff([lines[i] for i in head_idx]) if head_idx and head_idx[0] < tail_idx[0] else None
        if head is not None and head != dialect:
            raise LeaffabError(
                f"{path}: mixed separators: line {head_idx[0] + 1} reads as {_describe(head)} but line "
                f"{tail_idx[-1] + 1} as {_describe(dialect)}; save the file with one separator")
    delim, dec = dialect
    pattern = _plain_pattern(delim, dec).fullmatch

    def plain(line: str) -> bool:
        # A quoted cell holding the delimiter ("1,600.000") is one cell: the csv module splits it.
        return bool(pattern(line)) and ('"' not in line or not any(delim in q for q in line.split('"')[1::2]))

    rows: list = [Plain(line) if plain(line) else None for line in lines]
    other = [i for i, r in enumerate(rows) if r is None]
    _refuse_interleaved(path, lines, rows, other, dialect)
    if delim == " ":
        for i in other:
            rows[i] = lines[i].split()
    else:  # one csv reader over every line with text (a reader per line costs more than the parsing)
        for i, cells in zip(other, csv.reader([lines[i] for i in other], delimiter=delim)):
            rows[i] = cells  # stripped where it matters (text rows), numbers may keep their spaces
        for i in other:
            if rows[i] is None:  # pragma: no cover - csv yields one row per line given
                rows[i] = []
    return rows, list(range(1, len(lines) + 1)), delim, dec


def _refuse_interleaved(path, lines: list[str], rows: list, other: list[int], dialect: tuple[str, str]) -> None:
    """Refuse rows of numbers in another separator among the data rows (say every other line
    ``;``-separated in a comma file): split in the chosen dialect they are one-cell text rows that
    would cut the table into many short blocks, so the file is mixed, not a table of tables."""
    plain_idx = [i for i, r in enumerate(rows) if r is not None]
    if len(plain_idx) < 2:
        return
    first, last = plain_idx[0], plain_idx[-1]
    inside = [i for i in other if first < i < last and _DIGIT.search(lines[i])]
    if not inside:
        return
    for alt in DIALECTS:
        if alt[0] == dialect[0] or alt[0] == " ":
            continue
        fits = _plain_pattern(*alt).fullmatch
        hits = [i for i in inside if alt[0] in lines[i] and fits(lines[i])]
        if len(hits) >= max(2, len(plain_idx) // 20):
            raise LeaffabError(
                f"{path}: mixed separators: line {hits[0] + 1} reads as {_describe(alt)} but line "
                f"{plain_idx[0] + 1} as {_describe(dialect)}; save the file with one separator")


def bulk_numbers(lines: list[str], delimiter: str, decimal: str) -> np.ndarray | None:
    """Plain lines of numbers as a 2-D array, or None when they do not all have the same width."""
    block = "\n".join(lines).replace('"', "")
    if decimal == ",":
        block = block.replace(",", ".")
    if delimiter != " ":
        block = block.replace(delimiter, " ")
    tokens = block.split()
    width = len(lines[0].replace('"', "").replace(delimiter, " ").split()) if delimiter != " " else len(lines[0].split())
    if width == 0 or len(tokens) != width * len(lines):
        return None
    try:
        arr = np.array(tokens, dtype=float).reshape(len(lines), width)
    except ValueError:
        return None
    # every row must have the width (a short row and a long one could add up)
    if delimiter != " ":
        counts = np.fromiter((ln.rstrip().rstrip(delimiter).count(delimiter) for ln in lines), dtype=np.int64,
                             count=len(lines))
        if np.any(counts != width - 1):
            return None
    return arr


def _describe(dialect: tuple[str, str]) -> str:
    return f"{DELIMITER_NAMES[dialect[0]]}-separated with decimal {'comma' if dialect[1] == ',' else 'point'}"
