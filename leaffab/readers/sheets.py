"""Rows of cells from .xls, .xlsx, .xlsm and .ods workbooks, read with python-calamine.

python-calamine (Rust calamine) reads all four formats, is maintained and reads a 25k-row sheet in
a fraction of a second; it is imported here only, so the CLI does not pay for it.
"""

from __future__ import annotations

import datetime as _dt
import io

from leaffab.errors import LeaffabError


def _cell(value) -> float | str:
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, _dt.timedelta):
        return value.total_seconds()
    if value is None:
        return ""
    return str(value).strip()


def sheet_names(path, raw: bytes) -> list[str]:
    return list(_workbook(path, raw).sheet_names)


def _workbook(path, raw: bytes):
    from python_calamine import CalamineWorkbook

    try:
        return CalamineWorkbook.from_filelike(io.BytesIO(raw))
    except (KeyboardInterrupt, SystemExit):
        raise
    except BaseException as exc:  # calamine raises several types, and a Rust panic is a BaseException
        raise LeaffabError(f"{path}: the workbook cannot be read ({type(exc).__name__}: {exc})") from None


def read_sheets(path, raw: bytes) -> list[tuple[str, list[list[float | str]]]]:
    """(sheet name, rows of cells) for every sheet, in the workbook's order; numbers as floats."""
    wb = _workbook(path, raw)
    out = []
    for name in wb.sheet_names:
        try:
            rows = wb.get_sheet_by_name(name).to_python(skip_empty_area=False)
        except (KeyboardInterrupt, SystemExit):
            raise
        except BaseException as exc:
            raise LeaffabError(f"{path}: sheet {name!r} cannot be read ({type(exc).__name__}: {exc})") from None
        out.append((name, [[_cell(v) for v in row] for row in rows]))
    return out
