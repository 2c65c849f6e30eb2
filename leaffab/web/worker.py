"""Work the server cannot trust, done in a child process with its own memory limit.

Uploaded files are parsed, and heavy results (laser layers, the build ZIP) made, in a process
forked for the job from a clean fork server (``multiprocessing``'s ``forkserver``, with leaffab's
readers and geometry preloaded so a child starts in milliseconds). The child caps its own address
space (``RLIMIT_AS``: what it had when forked plus :data:`MEMORY_BUDGET_BYTES`) and the parent waits
at most ``timeout_s``: a workbook that would fill the memory, abort the workbook library or hang
ends that child only, and the page gets one message at the field it concerns. A cancelled request
(a client gone, the server stopping) kills its child at once.

:class:`HeavyGate` caps how many such jobs run at once and how many may wait; beyond that a request
is answered "busy" (HTTP 503) straight away.
"""

from __future__ import annotations

import asyncio
import multiprocessing
import os
import threading
import traceback

from leaffab.errors import LeaffabError

MEMORY_BUDGET_BYTES = 1536 * 1024 * 1024
"""Memory a job may add to what its process holds when forked (the largest accepted workbook needs
about 500 MB; a build at the work limits about 1 GB)."""

TIMEOUT_S = 120.0
"""Longest a job may run (a build at the work limits takes about 30 s on a small laptop)."""

PRELOAD = ["leaffab.readers.reading", "leaffab.readers.guard", "leaffab.calibration", "leaffab.fabrication.cutset",
           "leaffab.fabrication.plan", "leaffab.fabrication.assembly", "leaffab.fabrication.layout",
           "leaffab.fabrication.manifest", "leaffab.writers.svg", "leaffab.energy.landscape", "leaffab.pattern",
           "leaffab.design", "leaffab.web.adapters", "numpy", "scipy.optimize", "shapely", "svgwrite",
           "python_calamine", "olefile", "charset_normalizer", "leaffab.asbuilt"]
"""Modules the fork server imports once, so that a job's child does not import them again."""

_context_lock = threading.Lock()
_context: list = []


def _ctx():
    """The forkserver context, started once with leaffab preloaded."""
    with _context_lock:
        if not _context:
            ctx = multiprocessing.get_context("forkserver")
            ctx.set_forkserver_preload(PRELOAD)
            _context.append(ctx)
        return _context[0]


def _limit_memory(budget: int) -> None:
    import resource

    try:
        with open("/proc/self/statm") as fh:
            pages = int(fh.read().split()[0])
        now = pages * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError):
        now = 0
    limit = now + budget
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    if hard != resource.RLIM_INFINITY:
        limit = min(limit, hard)
    resource.setrlimit(resource.RLIMIT_AS, (limit, hard))


def _child(conn, fn, args, budget: int) -> None:
    try:
        _limit_memory(budget)
        result = fn(*args)
        conn.send(("ok", result))
    except LeaffabError as exc:
        conn.send(("error", str(exc)))
    except MemoryError:
        conn.send(("memory", None))
    except BaseException as exc:  # a bug or a library's own error: report it, never a traceback on the server
        conn.send(("crash", f"{type(exc).__name__}: {exc}"[:300] + "".join(traceback.format_exc(limit=-1))[-300:]))
    finally:
        conn.close()


def _run_blocking(fn, args, *, budget: int, timeout_s: float, what: str, started: list):
    ctx = _ctx()
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(target=_child, args=(child, fn, args, budget), daemon=True)
    proc.start()
    started.append(proc)
    child.close()
    try:
        if not parent.poll(timeout_s):
            raise LeaffabError(f"{what}: took longer than {timeout_s:g} s and was stopped")
        try:
            kind, value = parent.recv()
        except (EOFError, OSError):
            proc.join(5)
            code = proc.exitcode
            why = f"signal {-code}" if code is not None and code < 0 else f"exit status {code}"
            raise LeaffabError(f"{what}: the work stopped ({why}; its memory limit is "
                               f"{MEMORY_BUDGET_BYTES // (1024 * 1024)} MB)") from None
    finally:
        parent.close()
        if proc.is_alive():
            proc.kill()
        proc.join(5)
    if kind == "ok":
        return value
    if kind == "error":
        raise LeaffabError(value)
    if kind == "memory":
        raise LeaffabError(f"{what}: needed more than {budget // (1024 * 1024)} MB of memory and was stopped")
    raise LeaffabError(f"{what}: internal error ({value.splitlines()[0] if value else 'unknown'})")


async def run_isolated(fn, *args, what: str, budget: int = MEMORY_BUDGET_BYTES, timeout_s: float = TIMEOUT_S):
    """``fn(*args)`` in a child process with a memory limit and a time limit; its LeaffabError is
    raised here, and a child that runs out of memory, dies or overruns is one LeaffabError naming
    ``what``. ``fn`` and ``args`` must pickle (``fn`` a module-level function)."""
    started: list = []
    task = asyncio.get_running_loop().run_in_executor(
        None, lambda: _run_blocking(fn, args, budget=budget, timeout_s=timeout_s, what=what, started=started))
    try:
        return await asyncio.shield(task)
    except asyncio.CancelledError:
        for proc in started:  # the request is gone: so is its work
            if proc.is_alive():
                proc.kill()
        raise


class Busy(Exception):
    """Every slot for heavy work is taken and the queue is full."""


class HeavyGate:
    """At most ``slots`` heavy jobs at once and ``queue`` more waiting (each at most ``wait_s``);
    beyond that :class:`Busy` at once, which the app answers with 503."""

    def __init__(self, slots: int, queue: int, wait_s: float = 60.0):
        self.slots, self.queue, self.wait_s = slots, queue, wait_s
        self._sem: asyncio.Semaphore | None = None
        self._waiting = 0

    async def __aenter__(self):
        if self._sem is None:
            self._sem = asyncio.Semaphore(self.slots)
        if self._sem.locked():
            if self._waiting >= self.queue:
                raise Busy
            self._waiting += 1
            try:
                await asyncio.wait_for(self._sem.acquire(), self.wait_s)
            except asyncio.TimeoutError:
                raise Busy from None
            finally:
                self._waiting -= 1
        else:
            await self._sem.acquire()
        return self

    async def __aexit__(self, *exc):
        self._sem.release()
        return False
