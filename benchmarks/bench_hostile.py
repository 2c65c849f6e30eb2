"""Timings: hostile and broken inputs end in one line within 10 s and 500 MB (the target).

Each case of ``tests/_hostile.py`` (zip bombs, far cells, declared and repeated dimensions, shared
strings, encrypted and HTML workbooks, text with too many rows, cells or characters on a line, a
million drop results) runs ``leaffab inspect`` (``report --drops`` for the drop file) in a
subprocess; the script prints wall time, CPU time (user + system, the comparable number on a
shared machine) and peak memory from ``os.wait4`` (in a small launcher, see tests/_hostile.py), and
the largest files the limits accept
(a text export and a workbook at the limits) for comparison.

Run: ``python benchmarks/bench_hostile.py``.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))

import _hostile as h  # noqa: E402

from leaffab.readers import guard  # noqa: E402
from leaffab.resources import template_path  # noqa: E402

THEORY = template_path("theory-identical-kappa")


def measured(args):
    r = h.run_measured(args, timeout=600)
    return r["code"], r["err"].strip(), r["wall_s"], r["cpu_s"], r["rss_mb"]


def at_the_limit_csv(folder: Path) -> Path:
    """A text export just inside the limits: six columns, as many rows as the cell limit allows."""
    rows = min(guard.MAX_TEXT_ROWS, guard.MAX_TEXT_CELLS // 6) - 1_000
    path = folder / "limit.csv"
    with open(path, "w") as fh:
        fh.write("Time (s),Extension (mm),Load (N),Cycle,Angle (deg),Moment (N mm)\n")
        for i in range(rows // 1000):
            fh.write("".join(f"{(i * 1000 + j) * 0.01:.2f},{(j % 200) * 0.01:.2f},{(j % 200) * 0.1:.1f},{i},"
                             f"{(j % 200) * 0.3:.1f},{(j % 200) * 0.02:.2f}\n" for j in range(1000)))
    return path


def at_the_limit_xlsx(folder: Path) -> Path:
    """A workbook just inside the sheet limit: six numeric columns from A1."""
    rows = guard.MAX_SHEET_CELLS // 6 - 1_000
    chunks = [h.SHEET_HEAD + b"<sheetData>" + b'<row r="1">' + b"".join(
        b'<c r="%s1" t="inlineStr"><is><t>%s</t></is></c>' % (c, n) for c, n in zip(
            [b"A", b"B", b"C", b"D", b"E", b"F"], [b"Time (s)", b"Extension (mm)", b"Load (N)", b"Cycle", b"Angle (deg)", b"Moment (N mm)"])) +
        b"</row>"]
    for start in range(2, rows + 2, 10_000):
        chunks.append(b"".join(b'<row r="%d">' % r + b"".join(b'<c r="%s%d"><v>%d.5</v></c>' % (c, r, r % 200)
                                                              for c in (b"A", b"B", b"C", b"D", b"E", b"F")) + b"</row>"
                               for r in range(start, min(start + 10_000, rows + 2))))
    chunks.append(b"</sheetData></worksheet>")
    return h.xlsx(folder / "limit.xlsx", chunks)


CASES = [
    ("content types bomb (declared 300 MB)", lambda d: h.content_types_bomb(d, lie=False), "inspect"),
    ("content types bomb (declared 1 kB)", lambda d: h.content_types_bomb(d, lie=True), "inspect"),
    ("2 million rows of sheet XML", h.rows_bomb, "inspect"),
    ("2 million shared strings", h.shared_strings_bomb, "inspect"),
    ("a far cell at XFD1048576", h.far_cell, "inspect"),
    ("100 columns declared over 10^6 rows", h.declared_dimension, "inspect"),
    ("ods with 10^6 repeated rows", h.ods_repeated_rows, "inspect"),
    ("xls with a far cell", h.xls_far_cell, "inspect"),
    ("password-protected xls", h.encrypted_xls, "inspect"),
    ("password-protected xlsx", h.encrypted_xlsx, "inspect"),
    ("HTML saved as .xls", h.html_as_xls, "inspect"),
    ("wide ragged CSV", h.wide_ragged_csv, "inspect"),
    ("4 million rows", h.many_rows_csv, "inspect"),
    ("one 50 MB line", h.long_line, "inspect"),
    ("one huge quoted cell", h.huge_quoted_cell, "inspect"),
    ("a million drop results", h.many_drops, "report"),
    ("accepted: a CSV at the cell limit", at_the_limit_csv, "inspect"),
    ("accepted: an xlsx at the sheet limit", at_the_limit_xlsx, "inspect"),
]


def main() -> None:
    print(f"{'case':40s} {'exit':>4s} {'wall s':>7s} {'cpu s':>6s} {'peak MB':>8s}  first words")
    with tempfile.TemporaryDirectory() as tmp:
        for name, make, command in CASES:
            folder = Path(tmp) / str(abs(hash(name)))
            folder.mkdir()
            path = make(folder)
            args = [command, path] if command == "inspect" else ["report", THEORY, "--drops", path, "-o",
                                                                 folder / "r.html"]
            code, err, wall, cpu, rss = measured(args)
            print(f"{name:40s} {code:4d} {wall:7.2f} {cpu:6.2f} {rss:8.0f}  {err[:70]}")
    print("(machine shared with other work: CPU time is the comparable number; the target is 10 s and 500 MB)")


if __name__ == "__main__":
    main()
