"""Results of a sweep: checkpoints while it runs, one table when it is done.

While a sweep runs, every finished batch of rows goes into its own checkpoint file
``RESULTS.parts/part-*.json`` beside the output, written to a temporary name and renamed into
place, so a killed run leaves only whole checkpoints (and perhaps a ``*.tmp`` that the next run
removes). A rerun reads the checkpoints and the earlier results file (rows matched by ``row_id``,
:func:`leaffab.sweep.evaluate.row_id`) and evaluates only the rows missing from both. When every
row is there, the table is published in one piece through :mod:`leaffab.atomic` and the
checkpoints are removed.

The table: ``row``, the swept keys under their dotted names, the evaluated columns
(:data:`leaffab.sweep.evaluate.RESULT_COLUMNS`) and ``row_id``; rows in row order. Parquet (pyarrow)
or CSV by the output's suffix; the same rows give the same bytes.
"""

from __future__ import annotations

import csv
import io
import json
import os
import shutil
from pathlib import Path
from typing import Any

from leaffab.errors import LeaffabError
from leaffab.sweep.evaluate import RESULT_COLUMNS

SUFFIXES = (".parquet", ".csv")
PART_PREFIX = "part-"
PARQUET_HINT = "writing Parquet needs pyarrow: pip install 'leaffab[sweep]' (or write CSV: -o RESULTS.csv)"


def parts_dir(output: Path) -> Path:
    """The checkpoint folder of ``output``."""
    return output.with_name(output.name + ".parts")


def table_format(output: Path) -> str:
    suffix = output.suffix.lower()
    if suffix not in SUFFIXES:
        raise LeaffabError(f"-o {output}: expected a results file ending in .parquet or .csv")
    return suffix[1:]


def require_pyarrow(what: str = PARQUET_HINT):
    try:
        import pyarrow  # noqa: F401
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        raise LeaffabError(what) from None


class Checkpoints:
    """The checkpoint files of one output: rows found there and rows written as they finish."""

    def __init__(self, output: Path, *, batch: int):
        self.folder = parts_dir(output)
        self.batch = batch
        self.pending: list[dict] = []
        self.written = 0

    def load(self) -> dict[str, dict]:
        """{row_id: evaluated columns} of every whole checkpoint; stray temporary files are removed."""
        found: dict[str, dict] = {}
        if not self.folder.is_dir():
            return found
        for path in sorted(self.folder.iterdir()):
            if path.name.endswith(".tmp"):
                path.unlink(missing_ok=True)
                continue
            if not (path.name.startswith(PART_PREFIX) and path.suffix == ".json"):
                continue
            try:
                body = json.loads(path.read_text(encoding="utf-8"))
                for item in body["rows"]:
                    found[str(item["row_id"])] = dict(item["columns"])
            except (OSError, ValueError, KeyError, TypeError):
                continue  # not a whole checkpoint of ours: its rows are computed again
        return found

    def add(self, row: int, rid: str, columns: dict) -> None:
        self.pending.append({"row": row, "row_id": rid, "columns": columns})
        if len(self.pending) >= self.batch:
            self.flush()

    def flush(self) -> None:
        """Write the pending rows as one checkpoint file (temporary name, then renamed)."""
        if not self.pending:
            return
        from leaffab.atomic import pause_point

        self.folder.mkdir(parents=True, exist_ok=True)
        name = f"{PART_PREFIX}{os.getpid()}-{self.written:06d}.json"
        tmp = self.folder / (name + ".tmp")
        data = json.dumps({"rows": self.pending}, allow_nan=False, sort_keys=True).encode("utf-8")
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, self.folder / name)
        self.written += 1
        self.pending = []
        pause_point("sweep-checkpoint")

    def remove(self) -> None:
        shutil.rmtree(self.folder, ignore_errors=True)


# -- the table ------------------------------------------------------------------------------------

def columns_of(key_kinds: list[tuple[str, str]]) -> list[tuple[str, str]]:
    """(name, type) of every column: row, the swept keys, the evaluated columns, row_id."""
    return [("row", "int"), *key_kinds, *RESULT_COLUMNS, ("row_id", "str")]


def _arrow_type(kind: str):
    import pyarrow as pa

    return {"int": pa.int64(), "float": pa.float64(), "bool": pa.bool_(), "str": pa.string(), "path": pa.string(),
            "str_list": pa.list_(pa.string()), "float_pair": pa.list_(pa.float64())}[kind]


def to_parquet(rows: list[dict], columns: list[tuple[str, str]], metadata: dict[str, str]) -> bytes:
    """The rows as Parquet bytes (one row group, snappy, no timestamps: the same rows, the same bytes)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    schema = pa.schema([pa.field(name, _arrow_type(kind)) for name, kind in columns],
                       metadata={k.encode(): v.encode() for k, v in metadata.items()})
    table = pa.table({name: pa.array([_plain(r.get(name)) for r in rows], type=_arrow_type(kind))
                      for name, kind in columns}, schema=schema)
    sink = io.BytesIO()
    pq.write_table(table, sink, compression="snappy", row_group_size=max(1, len(rows)))
    return sink.getvalue()


def _plain(v):
    return list(v) if isinstance(v, tuple) else v


def _csv_text(v: Any) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, (list, tuple)):
        return json.dumps(list(v))
    return str(v)


def to_csv(rows: list[dict], columns: list[tuple[str, str]]) -> bytes:
    """The rows as CSV (comma-separated, a header line, ``\\n`` line ends; floats as Python's
    shortest round-trip repr, lists as JSON, null as an empty field)."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow([name for name, _ in columns])
    for r in rows:
        writer.writerow([_csv_text(r.get(name)) for name, _ in columns])
    return out.getvalue().encode("utf-8")


def _from_csv(text: str, kind: str):
    if text == "" and kind not in ("str", "path"):
        return None
    if kind == "bool":
        return text == "true"
    if kind == "int":
        return int(text)
    if kind == "float":
        return float(text)
    if kind in ("str_list", "float_pair"):
        return json.loads(text)
    return text


def read_table(path: Path) -> tuple[list[dict], dict[str, str]]:
    """The rows of a results file (Parquet or CSV) as dicts, and its metadata (Parquet only)."""
    fmt = table_format(path)
    if fmt == "parquet":
        require_pyarrow(f"{path}: reading Parquet needs pyarrow: pip install 'leaffab[sweep]'")
        import pyarrow.parquet as pq

        try:
            table = pq.read_table(path)
        except Exception as exc:  # noqa: BLE001 - pyarrow raises several types for a bad file
            raise LeaffabError(f"{path}: not a Parquet file ({exc})") from None
        meta = {k.decode(): v.decode() for k, v in (table.schema.metadata or {}).items()}
        return table.to_pylist(), meta
    kinds = dict(RESULT_COLUMNS) | {"row": "int", "row_id": "str"}
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            reader = csv.DictReader(fh)
            header = reader.fieldnames or []
            rows = list(reader)
    except (OSError, UnicodeDecodeError, csv.Error) as exc:
        raise LeaffabError(f"{path}: not a results CSV ({exc})") from None
    # Swept keys: the schema knows their kinds.
    from leaffab.sweep.keys import design_key

    for name in header:
        if name not in kinds:
            try:
                kinds[name] = design_key(name, where=str(path)).key.kind
            except LeaffabError:
                kinds[name] = "str"
    try:
        return [{k: _from_csv(v, kinds.get(k, "str")) for k, v in row.items()} for row in rows], {}
    except (ValueError, TypeError) as exc:
        raise LeaffabError(f"{path}: not a results CSV of leaffab sweep ({exc})") from None


def earlier_rows(output: Path) -> dict[str, dict]:
    """{row_id: evaluated columns} of an earlier results file at ``output`` (empty when there is none
    or it is not one of ours)."""
    if not output.is_file():
        return {}
    try:
        rows, _ = read_table(output)
    except LeaffabError:
        return {}
    names = [name for name, _ in RESULT_COLUMNS]
    out = {}
    for r in rows:
        if isinstance(r.get("row_id"), str) and all(n in r for n in names):
            out[r["row_id"]] = {n: r[n] for n in names}
    return out
