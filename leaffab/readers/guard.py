"""Bounded reading: a test export is checked against limits before any parser sees it.

Called first by :func:`leaffab.readers.reading.read_data` (and so by every command and by the
server's uploads), so that a hostile or broken file ends in one line within seconds and a few
hundred MB, never in a hang, an abort of the workbook library or the memory filling up:

- **Workbooks (.xlsx/.xlsm, .ods)** are zip archives. Every member is inflated once here, as a
  stream, by zlib itself: its true size (not the one the archive declares) is held to
  :data:`MAX_MEMBER_BYTES` and the archive's to :data:`MAX_ARCHIVE_BYTES`, whatever the
  compression ratio claims. While a sheet streams past, its cells are counted: the rows and columns
  the workbook library will lay out densely (from A1 to the farthest cell, and as the sheet's
  ``<dimension>`` declares; in an .ods the repeated rows and columns of cells that hold a value) and
  the shared strings, each against a limit. Encrypted OOXML (an OLE2 file with an
  ``EncryptedPackage``) is named as password-protected.
- **.xls** (BIFF8 in an OLE2 file, read with olefile): the cell records give each sheet's extent;
  ``DIMENSIONS`` and the shared-string count are checked as declared; a ``FILEPASS`` record means the
  workbook is password-protected.
- **HTML or Excel 2003 XML saved under a workbook's name** is named for what it is.
- **Text** is checked as bytes before it is decoded: line count, longest line and an upper bound of
  its cells (every delimiter or run of blanks starts a cell).

The limits keep the largest accepted file under about 10 s and 500 MB on a small laptop
(``benchmarks/bench_hostile.py`` prints the measured numbers; README, "Data safety and limits").
"""

from __future__ import annotations

import io
import re
import struct
import zlib

from leaffab.errors import LeaffabError

MAX_TEXT_ROWS = 500_000
"""Lines of a text export: a 200,000-row test is 200,001 lines (an hour and a half at 100 Hz fits);
a CSV of 499,000 rows of six columns peaks near 470 MB with the readers of today, under the
500 MB target (benchmarks/bench_hostile.py)."""

MAX_LINE_BYTES = 65_536
"""Longest line of a text export (a header of 1,000 named columns is about 30 kB)."""

MAX_TEXT_CELLS = 3_000_000
"""Cells of a text export, bounded above by its delimiters: 500,000 rows of 6 columns."""

MAX_SHEET_CELLS = 3_000_000
"""Cells of one sheet as the workbook library lays it out (rows x columns from A1): 500,000 rows
of 6 columns; about 330 MB at the limit."""

MAX_WORKBOOK_CELLS = 6_000_000
"""Cells over all sheets of a workbook."""

MAX_SHARED_STRINGS = 1_000_000
"""Distinct strings of a workbook (test exports hold a few dozen: the headers and units)."""

MAX_MEMBER_BYTES = 256 * 1024 * 1024
"""Inflated size of one workbook member (a 500,000-row sheet's XML is about 120 MB)."""

MAX_ARCHIVE_BYTES = 512 * 1024 * 1024
"""Inflated size of all members of one workbook."""

MAX_MEMBERS = 10_000
"""Members of one workbook archive (a workbook has a dozen)."""

MAX_ROW = 1_048_576
MAX_COL = 16_384
"""The largest sheet Excel itself can hold (XFD1048576)."""

_CHUNK = 1 << 20


def check(path, raw: bytes) -> None:
    """Refuse ``raw`` (the bytes of ``path``) with one line when it exceeds a limit, is encrypted or is
    not what its contents say; return quietly otherwise."""
    if raw.startswith(b"\xd0\xcf\x11\xe0\xa1\xb1\x1a\xe1"):
        _check_ole2(path, raw)
    elif raw.startswith(b"PK\x03\x04"):
        _check_zip(path, raw)
    else:
        _check_markup(path, raw)
        check_text(path, raw)


# --- text ----------------------------------------------------------------------------------------

def check_text(path, raw: bytes) -> None:
    """Lines, longest line and an upper bound of the cells of a text export, before decoding."""
    import numpy as np

    if not raw:
        return
    width = 2 if raw[:2] in (b"\xff\xfe", b"\xfe\xff") or (len(raw) > 3 and (raw[1] == 0 or raw[0] == 0)) else 1
    data = np.frombuffer(raw, dtype=np.uint8)
    breaks = np.flatnonzero(data == 10)
    lines = breaks.size + (0 if raw.endswith(b"\n") else 1)
    if lines > MAX_TEXT_ROWS:
        raise LeaffabError(f"{path}: {lines:,} lines, more than the limit of {MAX_TEXT_ROWS:,} for a test export "
                           "(see 'Data safety and limits' in the README)")
    edges = np.concatenate(([-1], breaks, [data.size]))
    lengths = np.diff(edges) - 1
    longest = int(lengths.argmax())
    if lengths[longest] > MAX_LINE_BYTES * width:
        raise LeaffabError(f"{path}: line {longest + 1} is {int(lengths[longest]) // width:,} characters long, more than "
                           f"the limit of {MAX_LINE_BYTES:,} (is it a test export?)")
    blank = (data == 32) | (data == 9)
    runs = int(np.count_nonzero(blank[1:] & ~blank[:-1])) + int(blank[0])
    delimiters = max(runs, *(int(np.count_nonzero(data == ord(d))) for d in ",;"))
    cells = lines + delimiters
    if cells > MAX_TEXT_CELLS:
        raise LeaffabError(f"{path}: up to {cells:,} cells ({lines:,} lines), more than the limit of "
                           f"{MAX_TEXT_CELLS:,} for a test export (see 'Data safety and limits' in the README)")


_MARKUP = re.compile(rb"\A(?:\xef\xbb\xbf)?\s*(?:<!--.*?-->\s*)?<(!doctype\s+html|html|head|body|table|meta|\?xml)",
                     re.IGNORECASE | re.DOTALL)


def _check_markup(path, raw: bytes) -> None:
    """An HTML page or an Excel 2003 XML spreadsheet saved with a workbook's or CSV's name."""
    m = _MARKUP.match(raw[:4096])
    if not m:
        return
    if m.group(1).lower() == b"?xml":
        head = raw[:65536]
        if b"urn:schemas-microsoft-com:office:spreadsheet" in head or b"<Workbook" in head:
            raise LeaffabError(f"{path}: an Excel 2003 XML spreadsheet, not a workbook leaffab reads; open it in a "
                               "spreadsheet program and save it as .xlsx, .ods or CSV")
        return
    raise LeaffabError(f"{path}: an HTML page (as web pages and some exporters save a table with an .xls name), "
                       "not a workbook or CSV; open it in a spreadsheet program and save it as .xlsx, .ods or CSV")


# --- zip workbooks: .xlsx, .xlsm, .ods -----------------------------------------------------------

def _check_zip(path, raw: bytes) -> None:
    import zipfile

    try:
        z = zipfile.ZipFile(io.BytesIO(raw))
        infos = z.infolist()
    except (zipfile.BadZipFile, OSError, ValueError, EOFError) as exc:
        raise LeaffabError(f"{path}: a damaged zip archive, not a workbook leaffab can read ({exc})") from None
    if len(infos) > MAX_MEMBERS:
        raise LeaffabError(f"{path}: the workbook archive has {len(infos):,} members, more than the limit of "
                           f"{MAX_MEMBERS:,}")
    names = {i.filename for i in infos}
    kind = "ods" if "mimetype" in names and "content.xml" in names else "xlsx"
    total = 0
    cells_total = 0
    for info in infos:
        if info.file_size > MAX_MEMBER_BYTES:
            raise LeaffabError(f"{path}: workbook member {info.filename} declares {_mb(info.file_size)} unpacked, "
                               f"more than the limit of {_mb(MAX_MEMBER_BYTES)}")
        scan = _scanner(kind, info.filename)
        size = _inflate(path, raw, info, scan.feed if scan else None)
        total += size
        if total > MAX_ARCHIVE_BYTES:
            raise LeaffabError(f"{path}: the workbook unpacks to more than {_mb(MAX_ARCHIVE_BYTES)}, the limit")
        if scan is not None:
            cells_total += scan.finish(path, info.filename)
            if cells_total > MAX_WORKBOOK_CELLS:
                raise LeaffabError(f"{path}: the sheets hold {cells_total:,} cells, more than the limit of "
                                   f"{MAX_WORKBOOK_CELLS:,} for a workbook")


def _mb(n: int) -> str:
    return f"{n / (1024 * 1024):,.0f} MB" if n >= 1024 * 1024 else f"{n:,} bytes"


def _inflate(path, raw: bytes, info, feed) -> int:
    """Inflate one member from its raw bytes, as a stream; returns its true size. zlib, not the
    archive's declared size, says where the member ends."""
    (sig, _v, _flag, method, *_rest, name_len, extra_len) = struct.unpack_from("<IHHHHHIIIHH", raw,
                                                                               info.header_offset)
    if sig != 0x04034B50:
        raise LeaffabError(f"{path}: a damaged zip archive (member {info.filename} is not where the archive says)")
    start = info.header_offset + 30 + name_len + extra_len
    data = memoryview(raw)[start:start + info.compress_size]
    if method == 0:
        for i in range(0, len(data), _CHUNK):
            if feed and feed(bytes(data[i:i + _CHUNK])):
                break
        return len(data)
    if method != 8:
        raise LeaffabError(f"{path}: workbook member {info.filename} uses zip compression method {method}, which "
                           "workbooks do not use; save the file again from a spreadsheet program")
    d = zlib.decompressobj(-15)
    size = 0
    for i in range(0, len(data), 64 * 1024):
        pending = bytes(data[i:i + 64 * 1024])
        while pending:
            try:
                out = d.decompress(pending, _CHUNK)
            except zlib.error as exc:
                raise LeaffabError(f"{path}: a damaged zip archive (member {info.filename}: {exc})") from None
            pending = d.unconsumed_tail
            size += len(out)
            if size > MAX_MEMBER_BYTES:
                raise LeaffabError(f"{path}: workbook member {info.filename} unpacks to more than "
                                   f"{_mb(MAX_MEMBER_BYTES)} (its archive declares {_mb(info.file_size)}): a zip bomb "
                                   "or a damaged file, not read")
            if feed and out and feed(out):
                return size  # the verdict is in: no need to unpack the rest
        if d.eof:
            break
    return size


def _scanner(kind: str, name: str):
    if kind == "ods" and name == "content.xml":
        return _OdsScan()
    if kind == "xlsx" and re.fullmatch(r"xl/worksheets/[^/]+\.xml", name):
        return _SheetScan()
    if kind == "xlsx" and name == "xl/sharedStrings.xml":
        return _SharedStringsScan()
    return None


class _Tags:
    """Start tags of a streamed XML document, chunk by chunk (a tag cut by a chunk boundary is kept
    for the next one)."""

    _TAG = re.compile(rb"<([A-Za-z_][\w.\-]*:)?([A-Za-z_][\w.\-]*)((?:[^>\"']|\"[^\"]*\"|'[^']*')*)>")

    def __init__(self):
        self._rest = b""

    def tags(self, chunk: bytes):
        buf = self._rest + chunk
        cut = buf.rfind(b"<")
        if cut >= 0 and buf.find(b">", cut) < 0:
            self._rest, buf = buf[cut:], buf[:cut]
            if len(self._rest) > _CHUNK:
                raise ValueError("an XML tag longer than 1 MB")
        else:
            self._rest = b""
        for m in self._TAG.finditer(buf):
            yield m.group(2), m.group(3)


_ATTR_R = re.compile(rb"""(?:^|\s)r\s*=\s*["']([A-Za-z]*)(\d+)["']""")
_DIMENSION = re.compile(rb"""(?:^|\s)ref\s*=\s*["'](?:[A-Za-z]+\d+:)?([A-Za-z]+)(\d+)["']""")


def _column_number(letters: bytes) -> int:
    n = 0
    for ch in letters.upper():
        n = n * 26 + ch - 64
    return n


_ROW_R = re.compile(rb' r="(\d+)"')
_CELL_REF = re.compile(rb' r="([A-Za-z]+)(\d*)"')
_PREFIXED = re.compile(rb"<\w+:(?:c|row)[\s>/]")


class _SheetScan:
    """The extent of one xlsx sheet: its farthest cell and its declared dimension, counted at the
    speed of ``bytes.count`` and ``re.findall`` (a 100 MB sheet in about 2 s), never tag by tag."""

    def __init__(self):
        self._rest = b""
        self.cells = self.with_ref = self.rows = self.max_row = self.max_col = self.widest_implicit = 0
        self.declared = (0, 0)
        self.letters: set[bytes] = set()

    def feed(self, chunk: bytes) -> None:
        buf = self._rest + chunk
        cut = buf.rfind(b"<")
        self._rest, buf = (buf[cut:], buf[:cut]) if cut >= 0 and len(buf) - cut < 4096 else (b"", buf)
        if self.cells > MAX_SHEET_CELLS:
            return True  # refused at finish; no need to look further
        if not self.declared[0] and b"dimension" in buf:
            m = re.search(rb"<(?:\w+:)?dimension\s[^>]*>", buf)
            d = _DIMENSION.search(m.group(0)) if m else None
            if d and len(d.group(1)) <= 3 and len(d.group(2)) < 9:
                self.declared = (int(d.group(2)), _column_number(d.group(1)))
        if _PREFIXED.search(buf):  # <x:row>, <x:c>: count them by name, a little slower
            cells = len(re.findall(rb"<(?:\w+:)?c[\s>/]", buf))
            rows = len(re.findall(rb"<(?:\w+:)?row[\s>/]", buf))
        else:
            cells = buf.count(b"<c ") + buf.count(b"<c>") + buf.count(b"<c/>")
            rows = buf.count(b"<row")
        self.cells += cells
        self.rows += rows
        numbers = _ROW_R.findall(buf)  # r="12" is a row's number; a cell's reference starts with letters
        if numbers:
            longest = max(numbers, key=len)
            self.max_row = max(self.max_row, int(longest) if len(longest) < 9 else MAX_ROW + 1,
                               max(map(int, numbers)) if len(longest) < 9 else 0)
        refs = _CELL_REF.findall(buf)
        letters = {r[0] for r in refs}
        digits = max((r[1] for r in refs), key=len, default=b"")
        if digits:
            self.max_row = max(self.max_row, int(digits) if len(digits) < 9 else MAX_ROW + 1,
                               max(int(r[1]) for r in refs if r[1]) if len(digits) < 9 else 0)
        self.with_ref += len(refs)
        self.letters.update(letters)
        if len(refs) < cells:  # cells placed by their order in the row: count them row by row
            self.widest_implicit = max([self.widest_implicit] + [seg.count(b"<c") for seg in buf.split(b"<row")])
        return self.cells > MAX_SHEET_CELLS or max(self.rows, self.max_row) > MAX_ROW

    def finish(self, path, name: str) -> int:
        cols = max([self.widest_implicit] + [_column_number(x) if len(x) <= 3 else MAX_COL + 1 for x in self.letters])
        rows, cols = max(self.max_row, self.rows, self.declared[0]), max(cols, self.declared[1])
        if self.cells > MAX_SHEET_CELLS:
            raise LeaffabError(f"{path}: sheet {name} holds more than {MAX_SHEET_CELLS:,} cells, the limit; export the "
                               "test data as CSV")
        if rows > MAX_ROW or cols > MAX_COL:
            raise LeaffabError(f"{path}: sheet {name} names cells beyond XFD1048576, the last cell a sheet has")
        if rows * cols > MAX_SHEET_CELLS:
            far = "declares" if (rows, cols) == self.declared else "reaches"
            raise LeaffabError(f"{path}: sheet {name} {far} {rows:,} rows x {cols:,} columns = {rows * cols:,} cells "
                               f"from A1, more than the limit of {MAX_SHEET_CELLS:,}; delete the cells outside the "
                               "test data, or export it as CSV")
        return rows * cols


class _SharedStringsScan(_Tags):
    def __init__(self):
        super().__init__()
        self.count = 0
        self.declared = 0

    def feed(self, chunk: bytes) -> None:
        self.count += chunk.count(b"<si>") + chunk.count(b"<si ") + chunk.count(b":si>") + chunk.count(b":si ")
        if not self.declared:
            m = re.search(rb"""uniqueCount\s*=\s*["'](\d{1,12})["']""", chunk[:4096])
            if m:
                self.declared = int(m.group(1))

    def finish(self, path, name: str) -> int:
        n = max(self.count, self.declared)
        if n > MAX_SHARED_STRINGS:
            raise LeaffabError(f"{path}: the workbook holds {n:,} distinct strings, more than the limit of "
                               f"{MAX_SHARED_STRINGS:,} (a test export has a few dozen)")
        return 0


_REPEAT_ROWS = re.compile(rb"""number-rows-repeated\s*=\s*["'](\d{1,12})["']""")
_REPEAT_COLS = re.compile(rb"""number-columns-repeated\s*=\s*["'](\d{1,12})["']""")


class _OdsScan(_Tags):
    """The extent of each sheet of an .ods: rows and columns up to the last cell that holds a value,
    repeats counted (trailing empty repeats, which LibreOffice always writes, are not)."""

    def __init__(self):
        super().__init__()
        self.sheets: list[tuple[int, int]] = []
        self._new_sheet()
        self.bad = None

    def _new_sheet(self):
        self.row = 0
        self.extent = (0, 0)
        self.rows_repeat = 1
        self.col = 0
        self.row_cols = 0

    def _end_row(self):
        if self.row_cols:
            self.extent = (self.row + self.rows_repeat - 1, max(self.extent[1], self.row_cols))
        self.row += self.rows_repeat - 1

    def feed(self, chunk: bytes) -> None:
        try:
            for tag, attrs in self.tags(chunk):
                if tag == b"table" and b"name" in attrs:
                    if self.extent != (0, 0) or self.row:
                        self.sheets.append(self.extent)
                    self._new_sheet()
                elif tag == b"table-row":
                    if self.row:
                        self._end_row()
                    m = _REPEAT_ROWS.search(attrs)
                    self.rows_repeat = int(m.group(1)) if m else 1
                    self.row += 1
                    self.col = self.row_cols = 0
                elif tag in (b"table-cell", b"covered-table-cell"):
                    m = _REPEAT_COLS.search(attrs)
                    repeat = int(m.group(1)) if m else 1
                    self.col += repeat
                    if b"value-type" in attrs or not attrs.rstrip().endswith(b"/"):
                        self.row_cols = self.col
                if self.row > MAX_ROW * 4 or self.col > MAX_COL * 4:
                    break
        except ValueError as exc:
            self.bad = str(exc)

    def finish(self, path, name: str) -> int:
        if self.bad:
            raise LeaffabError(f"{path}: {name} is not a well-formed OpenDocument sheet ({self.bad})")
        if self.row:
            self._end_row()
        self.sheets.append(self.extent)
        total = 0
        for i, (rows, cols) in enumerate(self.sheets, start=1):
            if rows * cols > MAX_SHEET_CELLS:
                raise LeaffabError(f"{path}: sheet {i} holds values over {rows:,} rows x {cols:,} columns (repeated "
                                   f"rows and columns counted) = {rows * cols:,} cells, more than the limit of "
                                   f"{MAX_SHEET_CELLS:,}; export the test data as CSV")
            total += rows * cols
        return total


# --- .xls: BIFF8 in an OLE2 compound file --------------------------------------------------------

_CELL_RECORDS = {0x0203, 0x027E, 0x00FD, 0x0204, 0x0201, 0x0205, 0x0006, 0x00D6}
_MULRK, _MULBLANK, _DIMENSIONS, _FILEPASS, _BOF, _SST = 0x00BD, 0x00BE, 0x0200, 0x002F, 0x0809, 0x00FC


def _check_ole2(path, raw: bytes) -> None:
    import olefile

    try:
        ole = olefile.OleFileIO(io.BytesIO(raw))
    except (OSError, ValueError, IndexError, struct.error, TypeError, AssertionError) as exc:
        raise LeaffabError(f"{path}: a damaged OLE2 file, not a workbook leaffab can read ({exc})") from None
    try:
        streams = {"/".join(s) for s in ole.listdir()}
        if "EncryptedPackage" in streams or "EncryptionInfo" in streams:
            raise LeaffabError(f"{path}: a password-protected (encrypted) workbook; open it in a spreadsheet program and "
                               "save it without a password, then read that file")
        name = "Workbook" if "Workbook" in streams else "Book" if "Book" in streams else None
        if name is None:
            raise LeaffabError(f"{path}: an OLE2 file without a workbook stream (a Word or other Office file?), not "
                               "a workbook")
        if ole.get_size(name) > 2 * len(raw) + 65536:
            raise LeaffabError(f"{path}: a damaged OLE2 file (its workbook stream claims more bytes than the file has)")
        try:
            stream = ole.openstream(name).read()
        except (OSError, ValueError, IndexError, struct.error) as exc:
            raise LeaffabError(f"{path}: a damaged OLE2 file, not a workbook leaffab can read ({exc})") from None
    finally:
        ole.close()
    _check_biff(path, stream)


def _check_biff(path, s: bytes) -> None:
    pos, n = 0, len(s)
    sheets: list[list[int]] = []  # per sheet: max row, max col, declared rows, declared cols
    cur = None
    while pos + 4 <= n:
        rtype, size = struct.unpack_from("<HH", s, pos)
        body = pos + 4
        pos = body + size
        if rtype == _FILEPASS:
            raise LeaffabError(f"{path}: a password-protected (encrypted) workbook; open it in a spreadsheet program and "
                               "save it without a password, then read that file")
        if rtype == _BOF:
            cur = [0, 0, 0, 0]
            sheets.append(cur)
        elif cur is None:
            continue
        elif rtype in _CELL_RECORDS and size >= 4:
            row, col = struct.unpack_from("<HH", s, body)
            cur[0], cur[1] = max(cur[0], row + 1), max(cur[1], col + 1)
        elif rtype in (_MULRK, _MULBLANK) and size >= 6:
            row, = struct.unpack_from("<H", s, body)
            last, = struct.unpack_from("<H", s, body + size - 2)
            cur[0], cur[1] = max(cur[0], row + 1), max(cur[1], last + 1)
        elif rtype == _DIMENSIONS and size >= 14:
            _r0, r1, _c0, c1 = struct.unpack_from("<IIHH", s, body)
            cur[2], cur[3] = r1, c1
        elif rtype == _SST and size >= 8:
            _total, unique = struct.unpack_from("<II", s, body)
            if unique > MAX_SHARED_STRINGS:
                raise LeaffabError(f"{path}: the workbook declares {unique:,} distinct strings, more than the limit of "
                                   f"{MAX_SHARED_STRINGS:,} (a test export has a few dozen)")
    total = 0
    for i, (rows, cols, drows, dcols) in enumerate(sheets):
        rows, cols = max(rows, drows), max(cols, dcols)
        if rows * cols > MAX_SHEET_CELLS:
            raise LeaffabError(f"{path}: sheet {i} reaches {rows:,} rows x {cols:,} columns = {rows * cols:,} cells "
                               f"from A1, more than the limit of {MAX_SHEET_CELLS:,}; export the test data as CSV")
        total += rows * cols
    if total > MAX_WORKBOOK_CELLS:
        raise LeaffabError(f"{path}: the sheets hold {total:,} cells, more than the limit of {MAX_WORKBOOK_CELLS:,}")
