"""A whole sweep: rows of a SPEC -> tasks -> the engine -> checkpoints -> one published table
(docs/model.md §11)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from leaffab.sweep.evaluate import EVALUATION_VERSION, Inputs, Task, row_id
from leaffab.sweep.store import Checkpoints

DEFAULT_BATCH = 8
"""Rows per checkpoint file: a killed run loses at most this many finished rows per worker."""


@dataclass(frozen=True)
class Outcome:
    """What a run did: the table's rows, how many were evaluated now and how many came from an
    earlier run, and how many met an internal error."""

    rows: tuple[dict, ...]
    columns: tuple[tuple[str, str], ...]
    computed: int
    reused: int
    internal_errors: int


def evaluate_many(tasks: list[Task], engine, *, done: dict[str, dict] | None = None,
                  checkpoints: Checkpoints | None = None,
                  progress: Callable[[int, int], None] = lambda finished, total: None) -> tuple[dict[str, dict], int]:
    """{row_id: evaluated columns} for every task, evaluating on ``engine``
    (:class:`leaffab.sweep.engine.Engine`) only the ids missing from ``done`` (each distinct id
    once), and how many were evaluated. Finished rows go to ``checkpoints`` as they come."""
    results = dict(done or {})
    missing: dict[str, Task] = {}
    for t in tasks:
        if t.row_id not in results and t.row_id not in missing:
            missing[t.row_id] = t
    total = len(missing)
    finished = 0
    progress(0, total)

    def on_result(item) -> None:
        nonlocal finished
        row, rid, columns = item
        results[rid] = columns
        finished += 1
        if checkpoints is not None:
            checkpoints.add(row, rid, columns)
        progress(finished, total)

    try:
        engine.run(missing.values(), on_result)
    finally:
        if checkpoints is not None:
            checkpoints.flush()  # an interrupted run keeps what it finished
    return results, total


def tasks_of(spec, inputs: Inputs) -> list[Task]:
    source = str(spec.base_path)
    out = []
    for i in range(len(spec.rows)):
        values = spec.overrides(i)
        out.append(Task(i, row_id(spec.base_data, values, inputs), spec.base_data, source,
                        tuple(values.items()), inputs))
    return out


def run_sweep(spec, inputs: Inputs, output: Path, *, workers: int = 1, scheduler: str | None = None,
              batch: int = DEFAULT_BATCH, protect: tuple[Path, ...] = (),
              progress: Callable[[int, int], None] = lambda finished, total: None) -> Outcome:
    """Evaluate every row of ``spec`` not found in an earlier run and publish the table at ``output``."""
    from leaffab import atomic
    from leaffab.sweep import store

    fmt = store.table_format(output)
    if fmt == "parquet":
        store.require_pyarrow()
    # The publish checks the target again; checking it now refuses an input or a folder before
    # hours of work, not after.
    atomic.check_target(output, protect)
    tasks = tasks_of(spec, inputs)
    checkpoints = Checkpoints(output, batch=batch)
    done = store.earlier_rows(output)
    done.update(checkpoints.load())
    wanted = {t.row_id for t in tasks}
    reused = len(wanted & done.keys())
    from leaffab.sweep.engine import Engine

    with Engine(workers=workers, scheduler=scheduler) as engine:
        results, computed = evaluate_many(tasks, engine, done=done, checkpoints=checkpoints, progress=progress)
    key_kinds = [(k.name, k.key.kind) for k in spec.keys]
    columns = store.columns_of(key_kinds)
    rows = []
    for t in tasks:
        rows.append({"row": t.row, **dict(t.values), **results[t.row_id], "row_id": t.row_id})
    if fmt == "parquet":
        data = store.to_parquet(rows, columns, _metadata(spec, inputs))
    else:
        data = store.to_csv(rows, columns)
    atomic.write_bytes(output, data, protect=protect)
    checkpoints.remove()
    errors = sum(1 for r in rows if r["refusal_reason"] == "internal error")
    return Outcome(tuple(rows), tuple(columns), computed, reused, errors)


def _metadata(spec, inputs: Inputs) -> dict[str, str]:
    """Key-value metadata of the Parquet file: what the rows rest on (no paths, no times)."""
    import json

    import leaffab

    return {
        "leaffab.version": leaffab.__version__,
        "leaffab.evaluation": EVALUATION_VERSION,
        "leaffab.base": spec.base_path.name,
        "leaffab.mode": spec.mode,
        "leaffab.lhs": json.dumps({"samples": spec.samples, "seed": spec.seed}),
        "leaffab.inputs": json.dumps({**inputs.identity(), "loss_factor_source": inputs.loss_source}, sort_keys=True),
    }
