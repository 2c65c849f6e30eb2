"""What ``leaffab inspect`` reports: the reading of a test file exactly as ``calibrate`` reads it.

The JSON keys are fixed (README, CLI reference). Cycles are counted on the compression the way calibrate
counts them (cycle column, labels, or the displacement reversals), without needing the fixture.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from leaffab.calibration import cycles as cyc
from leaffab.calibration.csvread import load_test
from leaffab.errors import LeaffabError
from leaffab.readers import read_data
from leaffab.readers.text import DELIMITER_NAMES


def _compression(data) -> tuple[np.ndarray | None, str | None]:
    """The compression (larger = more loaded) and a sentence on the direction of loading."""
    if data.displacement_mm is not None and np.ptp(data.displacement_mm) > 0:
        d = data.displacement_mm - data.displacement_mm[0]
        if data.force_N is not None and np.ptp(data.force_N) > 0:
            f = data.force_N
            loaded = np.abs(f) >= np.percentile(np.abs(f), 95)
            sign = -1.0 if np.median(d[loaded]) < 0 else 1.0
            fsign = "negative" if np.median(f[loaded]) < 0 else "positive"
            return sign * d, (f"the sample is loaded as {data.label('displacement')} "
                              f"{'decreases' if sign < 0 else 'increases'} from its first row (zeroed there); "
                              f"{data.label('force')} is {fsign} under load")
        return d, None
    if data.angle_rad is not None:
        return -np.abs(data.angle_rad), f"the sample is loaded as {data.label('angle')} closes"
    return None, None


def inspect_file(path: str | Path, *, columns=None, sheet=None, block=None, specimen=None) -> tuple[dict, list[str]]:
    """The Contract document of ``leaffab inspect --json`` and the extra lines of the text report."""
    reading = read_data(path, columns=columns, sheet=sheet, block=block, specimen=specimen, strict=False)
    try:
        data = load_test(path, reading=reading)
    except LeaffabError as exc:
        # what was read is still worth showing; the reason calibrate would stop is the last note
        return _doc(reading, reading.rows, 0, None), _extra(reading, None, list(reading.notes) + [
            f"calibrate would stop here: {exc}"])
    compression, direction = _compression(data)
    cycles_found, source = 0, None
    notes: list[str] = list(data.notes) + list(data.warnings)
    assumed = [f"'{reading.roles[r].header}'" for r in ("displacement", "force", "angle", "moment")
               if data.unit_sources.get(r) == "assumed"]
    if assumed:
        notes.append(f"no unit is written for {', '.join(assumed)}: calibrate refuses to fit with an assumed unit "
                     "unless --assume-units")
    if compression is not None and compression.size >= 3 and np.ptp(compression) > 0:
        found, cycle_notes, source = cyc.split_cycles(compression, data.cycle, source=data.cycle_source or "column")
        cycles_found = int(sum(c.complete for c in found))
        notes += cycle_notes
    return _doc(reading, data.rows, cycles_found, source), _extra(reading, direction, notes)


def _doc(reading, rows: int, cycles_found: int, source: str | None) -> dict:
    columns_doc = []
    for col in reading.block.columns:
        unit, scale = reading.unit_scale(col)
        role = reading.role_of(col)
        columns_doc.append({"name": col.header, "role": role, "unit": unit, "scale_to_si": scale,
                            "unit_source": reading.unit_source(col),
                            "role_source": reading.role_sources.get(role) if role else None})
    return {
        "format": reading.format,
        "encoding": reading.encoding,
        "delimiter": reading.delimiter,
        "decimal": reading.decimal,
        "sheet": reading.sheet,
        "blocks": reading.blocks,
        "block": reading.block.number,
        "specimen": reading.block.specimen,
        "rows": rows,
        "cycles_found": cycles_found,
        "cycle_source": source,
        "columns": columns_doc,
        "tables": [t.to_json_dict() for t in reading.tables],
        "specimens": [dict(sp) for sp in reading.specimens],
    }


def _extra(reading, direction: str | None, notes: list[str]) -> list[str]:
    extra = [f"header row: line {reading.block.header_line}",
             f"units row: {'line ' + str(reading.block.units_line) if reading.block.units_line else 'none'}"]
    if direction:
        extra.append(f"direction of loading: {direction}")
    text_cols = [c.header for c in reading.block.columns if c.kind == "text"]
    if text_cols:
        extra.append("text columns kept aside: " + ", ".join(repr(t) for t in text_cols))
    return extra + [f"note: {n}" for n in notes]


def inspect_text(doc: dict, extra: list[str], path: str) -> str:
    """The human-readable report."""
    delim = DELIMITER_NAMES.get(doc["delimiter"], doc["delimiter"])
    lines = [f"{path}: {doc['format']}" + (f", encoding {doc['encoding']}" if doc["encoding"] else "")
             + (f", {delim}-separated" if delim else "")
             + (f", decimal {'comma' if doc['decimal'] == ',' else 'point'}" if doc["decimal"] else "")
             + (f", sheet '{doc['sheet']}'" if doc["sheet"] else ""),
             f"block {doc['block']} of {doc['blocks']}" + (f" (specimen {doc['specimen']})" if doc["specimen"] else "")
             + f", {doc['rows']} rows, {doc['cycles_found']} complete cycles"
             + (f" (from the {'cycle column' if doc['cycle_source'] == 'column' else 'cycle labels' if doc['cycle_source'] == 'labels' else 'displacement reversals'})"
                if doc["cycle_source"] else "")]
    lines += [f"  {line}" for line in extra[:2]]
    if len(doc["tables"]) > 1:
        lines.append("  tables:")
        for t in doc["tables"]:
            where = (f"sheet '{t['sheet']}' " if t["sheet"] is not None else "") + f"block {t['block']}"
            lines.append(f"    {'*' if t['chosen'] else ' '} {where}: line {t['line']}, header line {t['header_line']}, "
                         f"units line {t['units_line'] or '-'}, {t['rows']} rows, roles "
                         f"{', '.join(t['roles']) or 'none'}" + (" (read)" if t["chosen"] else ""))
    if doc["specimens"]:
        lines.append("  specimens: " + "; ".join(
            f"{sp['specimen']} ({sp['layout']}" + (f", block {sp['block']})" if sp["layout"] == "stacked" else
                                                   f": {', '.join(sp['columns'])})") for sp in doc["specimens"]))
    lines.append("  columns:")
    for c in doc["columns"]:
        scale = "unknown" if c["scale_to_si"] is None else f"{c['scale_to_si']:g}"
        role = (c["role"] or "-") + (" (inferred)" if c["role_source"] == "inferred" else "")
        unit = (c["unit"] or "-") + (f" ({c['unit_source']})" if c["unit_source"] else "")
        lines.append(f"    {c['name']!r:40} role {role:24} unit {unit:16} to SI x {scale}")
    lines += [f"  {line}" for line in extra[2:]]
    return "\n".join(lines)
