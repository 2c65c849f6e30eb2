"""Split a decoded text export into rows of cells: delimiter and decimal mark found from the data.

Dialects tried (issue 6): comma, semicolon, tab and runs of spaces between fields; point or comma as
the decimal mark. The dialect is the one that reads the most lines near the end of the file as rows
of numbers of one width, with the largest share of numeric cells; the same is checked near the top
of the data, so that a file whose lines disagree is refused as mixed rather than misread.
"""

from __future__ import annotations

import csv
import io
from collections import Counter

from leaffab.errors import LeaffabError

# (delimiter, decimal mark) in order of preference when several read the data equally well; " " is
# any run of white space (.dat/.txt exports)
DIALECTS = ((",", "."), (";", "."), (";", ","), ("\t", "."), ("\t", ","), (" ", "."), (" ", ","))
_SNIFF_LINES = 80
DELIMITER_NAMES = {",": "comma", ";": "semicolon", "\t": "tab", " ": "space"}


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


def read_rows(path, text: str) -> tuple[list[list[str]], list[int], str, str]:
    """Rows of cells, the 1-based line number of each row, the delimiter and the decimal mark."""
    lines = text.splitlines()
    with_digits = [i for i, line in enumerate(lines) if any(ch.isdigit() for ch in line)]
    tail = [lines[i] for i in with_digits[-_SNIFF_LINES:]]
    dialect = sniff(tail)
    if dialect is None:
        raise LeaffabError(f"{path}: not a CSV file with a table of numbers (no rows of numbers found with "
                           "comma, semicolon, tab or spaces between fields)")
    if len(with_digits) > 2 * _SNIFF_LINES:
        head_idx = with_digits[len(with_digits) // 10: len(with_digits) // 10 + _SNIFF_LINES]
        head = sniff([lines[i] for i in head_idx])
        if head is not None and head != dialect:
            raise LeaffabError(
                f"{path}: mixed separators: line {head_idx[0] + 1} reads as {_describe(head)} but line "
                f"{with_digits[-1] + 1} as {_describe(dialect)}; save the file with one separator")
    delim, dec = dialect
    if delim == " ":
        rows = [line.split() for line in lines]
        numbers = list(range(1, len(lines) + 1))
    else:
        reader = csv.reader(io.StringIO(text, newline=""), delimiter=delim)
        rows, numbers = [], []
        for row in reader:
            rows.append(row)
            numbers.append(reader.line_num)
    return rows, numbers, delim, dec


def _describe(dialect: tuple[str, str]) -> str:
    return f"{DELIMITER_NAMES[dialect[0]]}-separated with decimal {'comma' if dialect[1] == ',' else 'point'}"
