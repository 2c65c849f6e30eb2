"""Hostile and broken test exports, made at test time (none is stored): zip bombs, far cells,
repeated rows, encrypted and HTML "workbooks", and text files that would exhaust a reader.

Each maker writes into a folder and returns the path. The workbooks are built from the bytes up
(zip members written with the sizes they declare, whatever they hold), so that every check of
:mod:`leaffab.readers.guard` meets the case it is there for.
"""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

CONTENT_TYPES = (b'<?xml version="1.0" encoding="UTF-8" standalone="yes"?>'
                 b'<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">'
                 b'<Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/>'
                 b'<Default Extension="xml" ContentType="application/xml"/>'
                 b'<Override PartName="/xl/workbook.xml" ContentType="application/vnd.openxmlformats-officedocument.'
                 b'spreadsheetml.sheet.main+xml"/>'
                 b'<Override PartName="/xl/worksheets/sheet1.xml" ContentType="application/vnd.openxmlformats-'
                 b'officedocument.spreadsheetml.worksheet+xml"/></Types>')
RELS = (b'<?xml version="1.0" encoding="UTF-8"?><Relationships xmlns="http://schemas.openxmlformats.org/package/2006/'
        b'relationships"><Relationship Id="rId1" Type="http://schemas.openxmlformats.org/officeDocument/2006/'
        b'relationships/officeDocument" Target="xl/workbook.xml"/></Relationships>')
WORKBOOK = (b'<?xml version="1.0" encoding="UTF-8"?><workbook xmlns="http://schemas.openxmlformats.org/spreadsheetml/'
            b'2006/main" xmlns:r="http://schemas.openxmlformats.org/officeDocument/2006/relationships"><sheets>'
            b'<sheet name="Sheet1" sheetId="1" r:id="rId1"/></sheets></workbook>')
WB_RELS = (b'<?xml version="1.0" encoding="UTF-8"?><Relationships xmlns="http://schemas.openxmlformats.org/package/2006/'
           b'relationships"><Relationship Id="rId1" Type="http://schemas.openxmlformats.org/officeDocument/2006/'
           b'relationships/worksheet" Target="worksheets/sheet1.xml"/></Relationships>')
SHEET_HEAD = (b'<?xml version="1.0" encoding="UTF-8"?><worksheet xmlns="http://schemas.openxmlformats.org/'
              b'spreadsheetml/2006/main">')


def _deflate(data: bytes | list[bytes]) -> bytes:
    c = zlib.compressobj(1, zlib.DEFLATED, -15)
    parts = [c.compress(chunk) for chunk in (data if isinstance(data, list) else [data])]
    return b"".join(parts) + c.flush()


def write_zip(path: Path, members: list[tuple[str, bytes | list[bytes]]], *, declare: dict[str, int] | None = None
              ) -> Path:
    """A zip of deflated members; ``declare`` gives a member an uncompressed size it does not have."""
    out, central = bytearray(), bytearray()
    for name, data in members:
        raw = data if isinstance(data, bytes) else None
        packed = _deflate(data)
        size = len(raw) if raw is not None else sum(len(c) for c in data)
        crc = zlib.crc32(raw) if raw is not None else 0
        if raw is None:
            for chunk in data:
                crc = zlib.crc32(chunk, crc)
        size = (declare or {}).get(name, size)
        n = name.encode()
        offset = len(out)
        out += struct.pack("<IHHHHHIIIHH", 0x04034B50, 20, 0, 8, 0, 0x21, crc, len(packed), size, len(n), 0) + n + packed
        central += struct.pack("<IHHHHHHIIIHHHHHII", 0x02014B50, 20, 20, 0, 8, 0, 0x21, crc, len(packed), size, len(n),
                               0, 0, 0, 0, 0, offset) + n
    end = struct.pack("<IHHHHIIH", 0x06054B50, 0, 0, len(members), len(members), len(central), len(out), 0)
    path.write_bytes(bytes(out + central + end))
    return path


def xlsx(path: Path, sheet: bytes | list[bytes], extra=(), declare=None) -> Path:
    return write_zip(path, [("[Content_Types].xml", CONTENT_TYPES), ("_rels/.rels", RELS), ("xl/workbook.xml", WORKBOOK),
                            ("xl/_rels/workbook.xml.rels", WB_RELS), ("xl/worksheets/sheet1.xml", sheet), *extra],
                     declare=declare)


def small_sheet(extra_cells: bytes = b"", dimension: bytes = b"") -> bytes:
    rows = b"".join(b'<row r="%d"><c r="A%d"><v>%d</v></c><c r="B%d"><v>%d</v></c></row>' % (i, i, i, i, 2 * i)
                    for i in range(2, 12))
    header = b'<row r="1"><c r="A1" t="inlineStr"><is><t>Extension (mm)</t></is></c><c r="B1" t="inlineStr"><is><t>' \
             b'Load (N)</t></is></c></row>'
    return SHEET_HEAD + dimension + b"<sheetData>" + header + rows + extra_cells + b"</sheetData></worksheet>"


def content_types_bomb(folder: Path, *, lie: bool) -> Path:
    """[Content_Types].xml inflating to 300 MB of blanks (declared as such, or as 1 kB)."""
    chunks = [CONTENT_TYPES[:-8]] + [b" " * (1 << 20)] * 300 + [b"</Types>"]
    members = [("[Content_Types].xml", chunks), ("_rels/.rels", RELS), ("xl/workbook.xml", WORKBOOK),
               ("xl/_rels/workbook.xml.rels", WB_RELS), ("xl/worksheets/sheet1.xml", small_sheet())]
    return write_zip(folder / ("ct-lie.xlsx" if lie else "ct-bomb.xlsx"), members,
                     declare={"[Content_Types].xml": 1024} if lie else None)


def rows_bomb(folder: Path) -> Path:
    """Two million small rows of one cell each: about 100 MB of sheet XML from a few hundred kB."""
    chunks = [SHEET_HEAD + b"<sheetData>"]
    chunks += [b"".join(b'<row r="%d"><c r="A%d"><v>1</v></c></row>' % (i, i) for i in range(j, j + 100_000))
               for j in range(1, 2_000_001, 100_000)]
    chunks.append(b"</sheetData></worksheet>")
    return xlsx(folder / "rows.xlsx", chunks)


def shared_strings_bomb(folder: Path) -> Path:
    strings = [b'<?xml version="1.0"?><sst xmlns="http://schemas.openxmlformats.org/spreadsheetml/2006/main" '
               b'count="2000000" uniqueCount="2000000">']
    strings += [b"".join(b"<si><t>s%d</t></si>" % i for i in range(j, j + 100_000)) for j in range(0, 2_000_000, 100_000)]
    strings.append(b"</sst>")
    return xlsx(folder / "sst.xlsx", small_sheet(), extra=[("xl/sharedStrings.xml", strings)])


def far_cell(folder: Path) -> Path:
    return xlsx(folder / "far.xlsx", small_sheet(b'<row r="1048576"><c r="XFD1048576"><v>1</v></c></row>'))


def declared_dimension(folder: Path) -> Path:
    """A few cells, but a <dimension> of 100 columns over a million rows."""
    return xlsx(folder / "dimension.xlsx", small_sheet(dimension=b'<dimension ref="A1:CV1000000"/>'))


def ods_repeated_rows(folder: Path) -> Path:
    content = (b'<?xml version="1.0" encoding="UTF-8"?><office:document-content '
               b'xmlns:office="urn:oasis:names:tc:opendocument:xmlns:office:1.0" '
               b'xmlns:table="urn:oasis:names:tc:opendocument:xmlns:table:1.0" '
               b'xmlns:text="urn:oasis:names:tc:opendocument:xmlns:text:1.0"><office:body><office:spreadsheet>'
               b'<table:table table:name="Sheet1"><table:table-row><table:table-cell office:value-type="string">'
               b'<text:p>Extension (mm)</text:p></table:table-cell><table:table-cell office:value-type="string">'
               b'<text:p>Load (N)</text:p></table:table-cell></table:table-row>'
               b'<table:table-row table:number-rows-repeated="1000000"><table:table-cell office:value-type="float" '
               b'office:value="1" table:number-columns-repeated="100"/></table:table-row>'
               b'</table:table></office:spreadsheet></office:body></office:document-content>')
    manifest = (b'<?xml version="1.0" encoding="UTF-8"?><manifest:manifest xmlns:manifest="urn:oasis:names:tc:'
                b'opendocument:xmlns:manifest:1.0"><manifest:file-entry manifest:full-path="/" manifest:media-type='
                b'"application/vnd.oasis.opendocument.spreadsheet"/></manifest:manifest>')
    return write_zip(folder / "repeated.ods", [("mimetype", b"application/vnd.oasis.opendocument.spreadsheet"),
                                               ("content.xml", content), ("META-INF/manifest.xml", manifest)])


def xls_far_cell(folder: Path) -> Path:
    import xlwt

    wb = xlwt.Workbook()
    ws = wb.add_sheet("Sheet1")
    ws.write(0, 0, "Extension (mm)")
    ws.write(0, 1, "Load (N)")
    for i in range(1, 11):
        ws.write(i, 0, i)
        ws.write(i, 1, 2 * i)
    ws.write(65535, 255, 1)
    path = folder / "far.xls"
    wb.save(str(path))
    return path


def _small_xls(path: Path) -> bytes:
    import xlwt

    wb = xlwt.Workbook()
    ws = wb.add_sheet("Sheet1")
    ws.protect = True  # writes a WINDOWPROTECT-like record set the encrypted variant turns into FILEPASS
    ws.write(0, 0, "Extension (mm)")
    ws.write(0, 1, "Load (N)")
    for i in range(1, 11):
        ws.write(i, 0, i)
        ws.write(i, 1, 2 * i)
    wb.save(str(path))
    return path.read_bytes()


def encrypted_xls(folder: Path) -> Path:
    """A BIFF8 workbook whose globals hold a FILEPASS record (what Excel writes for a password)."""
    path = folder / "locked.xls"
    raw = bytearray(_small_xls(path))
    at = raw.find(b"\x19\x00\x02\x00")  # WINDOWPROTECT: 2-byte body, the same size as a tiny FILEPASS
    assert at > 0
    raw[at:at + 2] = b"\x2f\x00"
    path.write_bytes(bytes(raw))
    return path


def encrypted_xlsx(folder: Path) -> Path:
    """What Excel writes for a password-protected .xlsx: an OLE2 file whose stream is EncryptedPackage."""
    path = folder / "locked.xlsx"
    raw = bytearray(_small_xls(path))
    old = "Workbook".encode("utf-16-le") + b"\x00\x00"
    at = raw.find(old)
    assert at > 0
    new = "EncryptedPackage".encode("utf-16-le") + b"\x00\x00"
    raw[at:at + 64] = new.ljust(64, b"\x00")
    raw[at + 64:at + 66] = struct.pack("<H", len(new))
    path.write_bytes(bytes(raw))
    return path


def html_as_xls(folder: Path) -> Path:
    path = folder / "export.xls"
    path.write_text("<html><head><meta charset='utf-8'></head><body><table><tr><td>Extension (mm)</td><td>Load (N)"
                    "</td></tr>" + "".join(f"<tr><td>{i}</td><td>{2 * i}</td></tr>" for i in range(10)) +
                    "</table></body></html>")
    return path


def wide_ragged_csv(folder: Path) -> Path:
    path = folder / "wide.csv"
    with open(path, "w") as fh:
        fh.write("Extension (mm),Load (N)\n")
        for i in range(500):
            fh.write(",".join("1" for _ in range(30_000 + i)) + "\n")
    return path


def many_rows_csv(folder: Path) -> Path:
    path = folder / "rows.csv"
    with open(path, "w") as fh:
        fh.write("Extension (mm),Load (N)\n")
        fh.write("1,2\n" * 4_000_000)
    return path


def long_line(folder: Path) -> Path:
    path = folder / "line.csv"
    with open(path, "w") as fh:
        fh.write("Extension (mm),Load (N)\n1,")
        fh.write("2" * 50_000_000)
        fh.write("\n")
    return path


def huge_quoted_cell(folder: Path) -> Path:
    path = folder / "cell.csv"
    path.write_text('Extension (mm),Load (N),Note\n1,2,"' + "x\n" * 200_000 + '"\n3,4,ok\n')
    return path


def many_drops(folder: Path) -> Path:
    path = folder / "drops.csv"
    with open(path, "w") as fh:
        fh.write("height_mm,outcome\n")
        fh.write("300,grasp\n" * 1_000_000)
    return path


_LAUNCHER = r"""
import json, os, subprocess, sys, time
t0 = time.monotonic()
p = subprocess.Popen(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL)
err = p.stderr.read()
_, status, ru = os.wait4(p.pid, 0)
sys.stdout.write(json.dumps({"code": os.waitstatus_to_exitcode(status), "rss_mb": ru.ru_maxrss / 1024,
                             "cpu_s": ru.ru_utime + ru.ru_stime, "wall_s": time.monotonic() - t0,
                             "err": err.decode(errors="replace")}))
"""


def run_measured(args, *, timeout: float = 60.0) -> dict:
    """Run ``python -m leaffab ARGS`` and return its exit code, stderr, wall and CPU seconds and peak
    RSS. The command is started by a small launcher process: Linux counts a parent's resident memory
    at fork into its child's peak (``ru_maxrss``), so a child of the test process itself would seem
    as large as pytest; the launcher's child starts from the launcher's few MB."""
    import json
    import os
    import signal
    import subprocess
    import sys

    proc = subprocess.Popen([sys.executable, "-c", _LAUNCHER, sys.executable, "-m", "leaffab", *map(str, args)],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        out, _ = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        raise AssertionError(f"leaffab {args[0]} ran past {timeout} s") from None
    return json.loads(out)
