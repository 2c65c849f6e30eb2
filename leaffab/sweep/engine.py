"""Running evaluations: in this process, on a local process pool, or on a Dask cluster
(``dask.distributed``; leaffab has no scheduler of its own). Each task is one row
(:class:`leaffab.sweep.evaluate.Task`); results come back in any order and are handed to
``on_result`` as they finish, so the caller can checkpoint them.

A pool or a cluster never changes a result: a row is a pure function of its task, and tables are
sorted by row. One :class:`Engine` keeps its pool or its client across several batches (the
design search sends many small ones).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Iterable

INSTALL_HINT = "pip install 'leaffab[sweep]'"
IN_FLIGHT_PER_WORKER = 4
"""Tasks handed out ahead per worker: enough to keep every worker busy, few enough that an
interrupted run has not queued the whole sweep."""


def available_cpus() -> int:
    """The CPUs this process may run on (the default number of workers)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


def _init_worker() -> None:
    """A pool worker is one of several on the machine: one thread each (numpy's BLAS and OpenMP
    would otherwise start a thread per core in every worker)."""
    for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(name, "1")


class Engine:
    """Where tasks run: ``workers`` 1 in this process, more on a local process pool, or the Dask
    cluster at ``scheduler`` (``tcp://HOST:PORT``). Use it as a context manager; the pool or the
    client is started at the first batch and closed at the end."""

    def __init__(self, *, workers: int = 1, scheduler: str | None = None):
        self.workers = max(1, int(workers))
        self.scheduler = scheduler
        self._pool = None
        self._client = None
        self._futures: set = set()

    def __enter__(self) -> Engine:
        if self.scheduler is not None:  # a cluster that is not there fails before any work
            self._client = connect(self.scheduler)
        return self

    def __exit__(self, kind, *exc) -> None:
        if kind is not None and not issubclass(kind, Exception):  # KeyboardInterrupt, leaffab's Interrupted
            self.abort()
        else:
            self.close()

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None
        self._close_client()

    def abort(self) -> None:
        """Stop now (Ctrl-C, SIGTERM): cancel the tasks not started, end the pool's workers in the
        middle of their evaluations instead of waiting for them (a banded evaluation can take
        minutes), and drop the cluster's queued tasks. Rows already handed to ``on_result`` are
        kept by the caller; the others are computed again by a resumed run."""
        pool, self._pool = self._pool, None
        if pool is not None:
            # the executor's own process table: the standard library (3.11) has no public way to
            # end its workers before their current call returns
            processes = list(getattr(pool, "_processes", {}).values())
            pool.shutdown(wait=False, cancel_futures=True)
            for proc in processes:
                if proc.is_alive():
                    proc.terminate()
            for proc in processes:
                proc.join(timeout=5)
                if proc.is_alive():
                    proc.kill()
                    proc.join(timeout=5)
        if self._client is not None:
            try:
                self._client.cancel(list(self._futures), force=True)
            except Exception:  # noqa: BLE001 - the cluster may already be gone; we are stopping anyway
                pass
            self._futures = set()
        self._close_client()

    def _close_client(self) -> None:
        if self._client is not None:
            self._client.close()
            self._client = None

    def run(self, tasks: Iterable, on_result: Callable[[tuple], None]) -> None:
        """Evaluate every task; ``on_result((row, row_id, columns))`` once per task as it finishes."""
        from leaffab.sweep.evaluate import evaluate_task

        tasks = list(tasks)
        if not tasks:
            return
        if self.scheduler is not None:
            self._run_dask(tasks, on_result)
        elif self.workers == 1 or len(tasks) == 1 and self._pool is None:
            for task in tasks:
                on_result(evaluate_task(task))
        else:
            self._run_pool(tasks, on_result)

    def _run_pool(self, tasks: list, on_result) -> None:
        from concurrent.futures import FIRST_COMPLETED, wait

        from leaffab.sweep.evaluate import evaluate_task

        if self._pool is None:
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor

            # spawn: a fresh interpreter per worker, as on a cluster; fork would copy this process's
            # threads and signal handlers into the workers.
            self._pool = ProcessPoolExecutor(max_workers=self.workers, mp_context=multiprocessing.get_context("spawn"),
                                             initializer=_init_worker)
        pool = self._pool
        queue = iter(tasks)
        # range first: zip would otherwise draw one task too many from the queue and drop it
        pending = {pool.submit(evaluate_task, t) for _, t in zip(range(self.workers * IN_FLIGHT_PER_WORKER), queue)}
        try:
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for future in done:
                    on_result(future.result())
                    task = next(queue, None)
                    if task is not None:
                        pending.add(pool.submit(evaluate_task, task))
        except BaseException:
            for future in pending:
                future.cancel()
            if not isinstance(sys.exc_info()[1], Exception):  # interrupted: do not wait for the workers
                self.abort()
            raise

    def _run_dask(self, tasks: list, on_result) -> None:
        if self._client is None:
            self._client = connect(self.scheduler)
        client = self._client
        from distributed import as_completed

        from leaffab.sweep.evaluate import evaluate_task

        workers = max(1, len(client.scheduler_info().get("workers", {})))
        queue = iter(tasks)
        first = [client.submit(evaluate_task, t, pure=False) for _, t in zip(range(workers * IN_FLIGHT_PER_WORKER), queue)]
        self._futures = set(first)
        running = as_completed(first, loop=client.loop)
        for future in running:
            on_result(future.result())
            self._futures.discard(future)
            future.release()
            task = next(queue, None)
            if task is not None:
                nxt = client.submit(evaluate_task, task, pure=False)
                self._futures.add(nxt)
                running.add(nxt)
        self._futures = set()


def run_tasks(tasks: Iterable, *, workers: int = 1, scheduler: str | None = None,
              on_result: Callable[[tuple], None]) -> None:
    """Evaluate every task once on a new :class:`Engine`."""
    with Engine(workers=workers, scheduler=scheduler) as engine:
        engine.run(tasks, on_result)


def connect(scheduler: str):
    """A Dask client of the scheduler at ``scheduler``; a one-line error when Dask is missing, the
    scheduler does not answer or its workers run another leaffab."""
    from leaffab.errors import LeaffabError

    try:
        from distributed import Client
    except ImportError:
        raise LeaffabError(f"--scheduler {scheduler}: running on a Dask cluster needs dask.distributed: "
                           f"{INSTALL_HINT}") from None
    try:
        client = Client(scheduler, timeout=20, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as exc:
        raise LeaffabError(f"--scheduler {scheduler}: cannot connect to a Dask scheduler there ({exc})") from None
    try:
        versions = client.run(_worker_version)
    except Exception as exc:  # noqa: BLE001 - any failure of the cluster is the same message
        client.close()
        raise LeaffabError(f"--scheduler {scheduler}: the workers did not answer ({type(exc).__name__}: {exc})") from None
    ours = _worker_version()
    if not versions:
        client.close()
        raise LeaffabError(f"--scheduler {scheduler}: the cluster has no workers")
    other = sorted({v for v in versions.values() if v != ours})
    if other:
        client.close()
        raise LeaffabError(f"--scheduler {scheduler}: workers run {', '.join(other)}, this run {ours}; "
                           "install the same leaffab on every worker")
    return client


def _worker_version() -> str:
    """leaffab's version and the evaluation's (what makes rows comparable)."""
    import leaffab
    from leaffab.sweep.evaluate import EVALUATION_VERSION

    return f"leaffab {leaffab.__version__} (evaluation {EVALUATION_VERSION})"
