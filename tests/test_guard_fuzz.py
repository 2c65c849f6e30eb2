"""Fuzzing the readers' guard: whatever a workbook archive, an OLE2 file or a text export holds, the
guard (and the reader behind it) either accepts it or refuses it with a one-line LeaffabError,
never another exception."""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import _hostile as h
from leaffab.errors import LeaffabError
from leaffab.readers import guard, read_data

LETTERS = st.text("ABCXYZ", min_size=0, max_size=4)
NUMBERS = st.one_of(st.integers(0, 2_000_000), st.sampled_from([1048576, 1048577, 10 ** 12]))


@st.composite
def sheet_xml(draw) -> bytes:
    parts = [h.SHEET_HEAD]
    if draw(st.booleans()):
        parts.append(b'<dimension ref="A1:%s%d"/>' % (draw(LETTERS).encode(), draw(NUMBERS)))
    parts.append(b"<sheetData>")
    for _ in range(draw(st.integers(0, 6))):
        r = draw(st.one_of(st.none(), NUMBERS))
        parts.append(b"<row>" if r is None else b'<row r="%d">' % r)
        for _ in range(draw(st.integers(0, 4))):
            ref = draw(st.one_of(st.none(), st.tuples(LETTERS, NUMBERS)))
            value = draw(st.sampled_from([b"<v>1</v>", b"<v>x</v>", b"", b'<is><t>Load (N)</t></is>']))
            attrs = b"" if ref is None else b' r="%s%d"' % (ref[0].encode(), ref[1])
            parts.append(b"<c%s>%s</c>" % (attrs, value) if value else b"<c%s/>" % attrs)
        parts.append(b"</row>")
    parts.append(b"</sheetData></worksheet>")
    if draw(st.booleans()):  # cut short anywhere
        whole = b"".join(parts)
        return whole[: draw(st.integers(0, len(whole)))]
    return b"".join(parts)


def _accepts_or_refuses(path, raw: bytes) -> None:
    path.write_bytes(raw)
    try:
        guard.check(path, raw)
    except LeaffabError as exc:
        assert "\n" not in str(exc)
        return
    try:
        read_data(path)
    except LeaffabError as exc:
        assert "\n" not in str(exc)


SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                            HealthCheck.too_slow])


@settings(SETTINGS, max_examples=150)
@given(sheet=sheet_xml(), declared=st.one_of(st.none(), st.integers(0, 2 ** 32 - 1)))
def test_any_xlsx_sheet_is_accepted_or_refused_in_one_line(tmp_path, sheet, declared):
    path = h.xlsx(tmp_path / "f.xlsx", sheet, declare=None if declared is None else {"xl/worksheets/sheet1.xml": declared})
    _accepts_or_refuses(path, path.read_bytes())


@SETTINGS
@given(magic=st.sampled_from([b"PK\x03\x04", b"\xd0\xcf\x11\xe0\xa1\xb1\x1a\xe1", b"<html>", b"\xef\xbb\xbf", b""]),
       body=st.binary(max_size=2000))
def test_any_bytes_behind_a_workbook_magic_are_accepted_or_refused_in_one_line(tmp_path, magic, body):
    _accepts_or_refuses(tmp_path / "f.xlsx", magic + body)


@SETTINGS
@given(text=st.lists(st.sampled_from(list("0123456789.,; \t\n\"-eE") + ["Load (N)", "Extension (mm)"]),
                    max_size=200).map("".join))
def test_any_text_export_is_accepted_or_refused_in_one_line(tmp_path, text):
    _accepts_or_refuses(tmp_path / "f.csv", ("Extension (mm),Load (N)\n" + text).encode())
