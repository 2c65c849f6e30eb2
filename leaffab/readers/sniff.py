"""What kind of file this is and how its text is encoded: by content, never by the file name.

Spreadsheets are told by their magic bytes (OLE2 for .xls, a zip with ``xl/workbook.xml`` for
.xlsx/.xlsm, a zip with an OpenDocument ``mimetype`` for .ods). Text is decoded from its BOM when it
has one (UTF-8, UTF-16, UTF-32), as UTF-8 when it is valid UTF-8, and otherwise with the encoding
charset-normalizer detects (cp1250, GBK, Shift-JIS, ...). charset-normalizer is imported here only.
"""

from __future__ import annotations

import io
import re
import zipfile

from leaffab.errors import LeaffabError

_OLE2 = b"\xd0\xcf\x11\xe0\xa1\xb1\x1a\xe1"
_BOMS = ((b"\x00\x00\xfe\xff", "utf-32-be"), (b"\xff\xfe\x00\x00", "utf-32-le"), (b"\xef\xbb\xbf", "utf-8-sig"),
         (b"\xff\xfe", "utf-16-le"), (b"\xfe\xff", "utf-16-be"))
# charset-normalizer needs the part of the file with letters in it; the numbers below add nothing
_DETECT_BYTES = 65536


def spreadsheet_format(raw: bytes) -> str | None:
    """``"xls"``, ``"xlsx"``, ``"xlsm"`` or ``"ods"`` when ``raw`` is such a workbook, else None."""
    if raw.startswith(_OLE2):
        return "xls"
    if raw.startswith(b"PK\x03\x04"):
        try:
            with zipfile.ZipFile(io.BytesIO(raw)) as z:
                names = set(z.namelist())
                if "xl/workbook.xml" in names:
                    types = b""
                    if "[Content_Types].xml" in names:  # its head says whether macros are enabled
                        with z.open("[Content_Types].xml") as fh:
                            types = fh.read(65536)
                    return "xlsm" if b"macroEnabled" in types or "xl/vbaProject.bin" in names else "xlsx"
                if "mimetype" in names and z.open("mimetype").read(256).startswith(b"application/vnd.oasis.opendocument"):
                    return "ods"
        except (zipfile.BadZipFile, KeyError, OSError):
            return None
    return None


def _utf16_without_bom(raw: bytes) -> str | None:
    sample = raw[:4096]
    if len(sample) < 8:
        return None
    even, odd = sample[0::2], sample[1::2]
    if odd.count(0) > 0.9 * len(odd) and even.count(0) < 0.1 * len(even):
        return "utf-16-le"
    if even.count(0) > 0.9 * len(even) and odd.count(0) < 0.1 * len(odd):
        return "utf-16-be"
    return None


def strip_padding(raw: bytes) -> tuple[bytes, int]:
    """``raw`` without the NUL bytes that pad a text file (loggers write fixed-size buffers): at its
    start or end or next to a line break; and how many were removed. NULs anywhere else stay (and
    make the file binary)."""
    if b"\x00" not in raw:
        return raw, 0
    cleaned = re.sub(rb"\x00+(?=[\r\n])|(?<=[\r\n])\x00+", b"", raw.strip(b"\x00"))
    return cleaned, len(raw) - len(cleaned)


def decode(path, raw: bytes) -> tuple[str, str, int]:
    """The text of ``raw``, the name of its encoding and the number of NUL padding bytes ignored;
    refuses binary data naming ``path``."""
    for bom, encoding in _BOMS:
        if raw.startswith(bom):
            return _strict(path, raw[len(bom):] if encoding != "utf-8-sig" else raw, encoding), encoding.replace(
                "-sig", ""), 0
    utf16 = _utf16_without_bom(raw)
    if utf16:
        return _strict(path, raw, utf16), utf16, 0
    raw, padding = strip_padding(raw)
    if b"\x00" in raw[:65536]:
        raise LeaffabError(f"{path}: not a CSV file or spreadsheet (binary data)")
    try:
        return raw.decode("utf-8"), "utf-8", padding
    except UnicodeDecodeError:
        pass
    return (*_detected(path, raw), padding)


# Code pages of the vendors' Windows installations, tried besides charset-normalizer's own guesses:
# on the few letters of a header its first guess can be wrong (cp775 for a German "Prüfzeit").
_WINDOWS = ("cp1252", "cp1250", "gb18030", "cp932", "big5", "cp1251", "cp949")


def _detected(path, raw: bytes) -> tuple[str, str]:
    """Decode with the encoding under which the header reads best.

    Candidates are charset-normalizer's matches (in its order of confidence) and the vendors' code
    pages; each decodes the lines holding non-ASCII bytes, and the one under which most column names
    and units are recognised wins (ties keep charset-normalizer's order).
    """
    from charset_normalizer import from_bytes

    sample = _letters(raw)
    candidates = [m.encoding for m in from_bytes(sample)] + list(_WINDOWS)
    best = None
    for rank, enc in enumerate(dict.fromkeys(candidates)):
        try:
            text = sample.decode(enc)
        except (UnicodeDecodeError, LookupError):
            continue
        key = (_recognised(text), -rank)
        if best is None or key > best[0]:
            best = (key, enc)
    if best is not None:
        try:
            return raw.decode(best[1]), best[1]
        except UnicodeDecodeError:
            pass
    guess = from_bytes(raw).best()
    if guess is not None:
        return str(guess), guess.encoding
    raise LeaffabError(f"{path}: not a CSV file (no text encoding reads it)")


def _recognised(text: str) -> int:
    """How well a decoded header reads: 3 per exactly known column name, less for partial matches,
    1 per known unit."""
    import re

    from leaffab.readers import names, units

    score = 0
    for cell in re.split(r"[,;\t\r\n]+", text):
        cell = cell.strip().strip('"')
        if not cell:
            continue
        hit = names.match(cell)
        if hit is not None:
            score += 3 - hit[1][0]
        elif units.looks_like_unit(cell):
            score += 1
    return score


def _letters(raw: bytes) -> bytes:
    """The first lines of the file that hold non-ASCII bytes (the names), for a fast detection."""
    lines = [ln for ln in raw[: 4 * _DETECT_BYTES].splitlines(keepends=True) if any(b > 127 for b in ln)]
    return b"".join(lines)[:_DETECT_BYTES] or raw[:_DETECT_BYTES]


def _strict(path, raw: bytes, encoding: str) -> str:
    try:
        return raw.decode(encoding)
    except UnicodeDecodeError as exc:
        raise LeaffabError(f"{path}: not valid {encoding} text (byte {exc.start})") from None
