"""Hostile and broken test exports end in one line within the time and memory a laptop has: zip
bombs, far cells, declared and repeated dimensions, too many shared strings, encrypted workbooks,
HTML saved as .xls, and text files with too many rows, cells or characters on a line. Each case runs
``leaffab inspect`` (and the heavier ones ``calibrate``) in a subprocess whose peak memory is read
back from the kernel (``os.wait4`` in a small launcher); the time budget of a case is its subprocess timeout, and
``benchmarks/bench_hostile.py`` prints the measured times."""

from __future__ import annotations

import time

import pytest

import _hostile as h
from leaffab.readers import guard
from leaffab.resources import template_path

MAX_RSS_MB = 500
BUDGET_S = 60  # hang detection only: the measured times are printed by the benchmark (target 10 s)
THEORY = template_path("theory-identical-kappa")


def run_measured(*args, timeout=BUDGET_S):
    """(exit status, stderr, peak RSS in MB, seconds) of ``leaffab ARGS`` (see _hostile.run_measured)."""
    r = h.run_measured(args, timeout=timeout)
    return r["code"], r["err"], r["rss_mb"], r["wall_s"]


CASES = {
    "content types bomb, declared": (lambda d: h.content_types_bomb(d, lie=False), "declares 300 MB unpacked"),
    "content types bomb, declared small": (lambda d: h.content_types_bomb(d, lie=True), "a zip bomb"),
    "shared strings": (h.shared_strings_bomb, "2,000,000 distinct strings"),
    "far cell XFD1048576": (h.far_cell, "1,048,576 rows x 16,384 columns"),
    "declared dimension": (h.declared_dimension, "declares 1,000,000 rows x 100 columns"),
    "ods repeated rows": (h.ods_repeated_rows, "repeated rows and columns counted"),
    "xls far cell": (h.xls_far_cell, "65,536 rows x 256 columns"),
    "encrypted xls": (h.encrypted_xls, "password-protected (encrypted) workbook"),
    "encrypted xlsx": (h.encrypted_xlsx, "password-protected (encrypted) workbook"),
    "html saved as xls": (h.html_as_xls, "an HTML page"),
    "wide ragged csv": (h.wide_ragged_csv, "more than the limit of 3,000,000"),
    "four million rows": (h.many_rows_csv, "4,000,001 lines, more than the limit"),
    "one very long line": (h.long_line, "line 2 is 50,000,002 characters long"),
    "one huge quoted cell": (h.huge_quoted_cell, "an unclosed quote?"),
}
SLOW = {"rows bomb": (h.rows_bomb, "beyond XFD1048576")}


def _case(tmp_path, make, mentions, command="inspect"):
    path = make(tmp_path)
    args = [command, path] + (["--width", "25", "--flap-length", "20", "--initial-angle", "100"]
                              if command == "calibrate" else [])
    code, err, rss_mb, seconds = run_measured(*args)
    lines = err.strip().splitlines()
    assert code == 2, err
    assert len(lines) == 1 and lines[0].startswith(f"leaffab: error: {path}: "), err
    assert "internal error" not in lines[0] and mentions in lines[0], lines[0]
    assert rss_mb < MAX_RSS_MB, f"peak {rss_mb:.0f} MB"
    return seconds


@pytest.mark.parametrize("case", list(CASES))
def test_a_hostile_export_is_one_line_in_bounded_memory(tmp_path, case):
    _case(tmp_path, *CASES[case])


@pytest.mark.slow
@pytest.mark.parametrize("case", list(SLOW) + ["ods repeated rows", "far cell XFD1048576"])
def test_a_hostile_workbook_given_to_calibrate_is_one_line_in_bounded_memory(tmp_path, case):
    make, mentions = {**CASES, **SLOW}[case]
    _case(tmp_path, make, mentions, command="calibrate")


def test_a_million_row_drops_file_is_one_line_before_the_report_is_made(tmp_path):
    drops = h.many_drops(tmp_path)
    code, err, rss_mb, _ = run_measured("report", THEORY, "--drops", drops, "-o", tmp_path / "r.html")
    assert code == 2 and "more than the limit" in err and len(err.strip().splitlines()) == 1, err
    assert rss_mb < MAX_RSS_MB
    assert not (tmp_path / "r.html").exists()


def test_cells_of_a_header_full_of_blanks_are_read_in_linear_time():
    # The regular expressions on cells do not backtrack quadratically: 60,000 blanks, a long run of
    # digits that is no number, a specimen label and a cycle label, each split in milliseconds.
    from leaffab.readers.table import _LABEL, _SPECIMEN, split_header
    from leaffab.readers.text import NUMBER

    blanks = " " * 60_000
    cases = [(split_header, "Load" + blanks), (split_header, blanks + "(N" + blanks),
             (NUMBER["."].fullmatch, "1" * 60_000 + "x"), (NUMBER[","].fullmatch, "1" * 60_000 + "x"),
             (_SPECIMEN.search, "specimen" + blanks + "x"), (_LABEL.match, "1" + blanks)]
    for fn, text in cases:
        t0 = time.process_time()
        fn(text)
        assert time.process_time() - t0 < 0.5, (fn, len(text))


def test_the_linear_expressions_match_what_the_old_ones_matched():
    import re

    old_label = re.compile(r"^\s*(\d+)\s*[-_:. ]\s*\D")
    old_split = re.compile(r"^(.*?)\s*[(\[]([^()\[\]]*)[)\]]\s*$")
    old_number = re.compile(r"\s*(?:[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?|[+-]?(?:nan|inf|infinity))\s*", re.I)
    old_specimen = re.compile(r"(specimen|sample)\s*(?:no\.?|nr\.?|n°|#)?\s*(\d+)", re.IGNORECASE)
    new_specimen = re.compile(r"(specimen|sample)\s*(?:(?:no\.?|nr\.?|n°|#)\s*)?(\d+)", re.IGNORECASE)
    from leaffab.readers.table import _LABEL
    from leaffab.readers.text import NUMBER

    new_split = re.compile(r"^((?:.*\S)?)\s*[(\[]([^()\[\]]*)[)\]]\s*$")
    samples = ["3-Stretch", "3 - Recover", "12 x", "1  ", "1 2", "7:a", "7.", "Load (N)", "Load  [kN] ", " (N)",
               "a(b)(c)", "x (y", "1.5", "1.", ".5", "1e5", "-2.5E-3", "nan", "1..2", "12.3.4", "Specimen No. 3",
               "sample #12", "specimen  nr 4", "specimen3", "Specimen no", "  42 ", "a\n(b)"]
    for s in samples:
        assert bool(old_label.match(s)) == bool(_LABEL.match(s)), s
        om, nm = old_split.match(s), new_split.match(s)
        assert (om and om.groups()) == (nm and nm.groups()), s
        assert bool(old_number.fullmatch(s)) == bool(NUMBER["."].fullmatch(s)), s
        om, nm = old_specimen.search(s), new_specimen.search(s)
        assert (om and om.groups()) == (nm and nm.groups()), s


def test_every_limit_is_above_what_a_real_test_export_needs():
    # A 200,000-row export of six channels (the benchmark's size) passes every limit with room.
    rows, cols = 200_000, 6
    assert rows < guard.MAX_TEXT_ROWS and rows * cols < guard.MAX_TEXT_CELLS and rows * cols < guard.MAX_SHEET_CELLS
