"""Slow work of the page (the build ZIP, the capture window) as jobs the page polls and can cancel.

A job runs in a thread of its own; the page gets its id at once, asks ``GET /api/jobs/ID`` for its
state about three times a second (the latest call of the work's progress callback,
:mod:`leaffab.progress`: stage, done of total, seconds), fetches the result when it is done and
may cancel it (``DELETE``). Cancelling sets a flag: in-process work stops at its next progress
call (the callback raises :class:`~leaffab.progress.Cancelled`), a job that runs a child process
kills it. A job id is 16 random bytes, so a tab reaches only the jobs it started; finished jobs
are kept for :data:`KEEP_S` and at most :data:`MAX_JOBS` are held, the oldest finished going first.
"""

from __future__ import annotations

import secrets
import threading
import time
from collections import OrderedDict

from leaffab.errors import LeaffabError
from leaffab.progress import Cancelled

MAX_JOBS = 32
"""Jobs held at once (running and finished)."""

MAX_RUNNING = 4
"""Jobs that may run at once; the page is told "busy" beyond (the machine has few cores)."""

KEEP_S = 600.0
"""How long a finished job's result waits to be fetched."""


class Busy(LeaffabError):
    """Every job slot is taken."""


class Job:
    """One piece of slow work; its fields change under ``lock``, read them with :meth:`status`."""

    def __init__(self, kind: str):
        self.id = secrets.token_urlsafe(16)
        self.kind = kind
        self.lock = threading.Lock()
        self.cancelled = threading.Event()
        self.t0 = time.monotonic()
        self.t_end: float | None = None
        self.state = "running"
        self.stage, self.done, self.total, self.stage_t0 = "starting", None, None, self.t0
        self.result = None
        self.error: str | None = None
        self.on_cancel = None  # set by work that runs a child process: kills it

    def progress(self, stage: str, done: int | None = None, total: int | None = None) -> None:
        """The work's progress callback: records the call, and stops the work once cancelled."""
        if self.cancelled.is_set():
            raise Cancelled
        now = time.monotonic()
        with self.lock:
            if stage != self.stage:
                self.stage_t0 = now
            self.stage, self.done, self.total = stage, done, total

    def status(self) -> dict:
        with self.lock:
            now = self.t_end or time.monotonic()
            return {"job": self.id, "kind": self.kind, "state": self.state, "stage": self.stage, "done": self.done,
                    "total": self.total, "elapsed_s": round(now - self.t0, 2),
                    "stage_elapsed_s": round(now - self.stage_t0, 2), "error": self.error}

    def cancel(self) -> None:
        self.cancelled.set()
        hook = self.on_cancel
        if hook is not None:
            hook()

    def _finish(self, state: str, result=None, error: str | None = None) -> None:
        with self.lock:
            if self.state == "running":
                self.state, self.result, self.error, self.t_end = state, result, error, time.monotonic()


class Jobs:
    """The jobs of one server (no global state: each app has its own table)."""

    def __init__(self, max_jobs: int = MAX_JOBS, max_running: int = MAX_RUNNING, keep_s: float = KEEP_S):
        self._max, self._max_running, self._keep = max_jobs, max_running, keep_s
        self._lock = threading.Lock()
        self._jobs: OrderedDict[str, Job] = OrderedDict()
        self._threads: list[threading.Thread] = []

    def _tidy(self) -> None:
        now = time.monotonic()
        for key in [k for k, j in self._jobs.items() if j.t_end is not None and now - j.t_end > self._keep]:
            del self._jobs[key]
        finished = [k for k, j in self._jobs.items() if j.t_end is not None]
        while len(self._jobs) >= self._max and finished:
            del self._jobs[finished.pop(0)]

    def start(self, kind: str, work, *, on_end=None) -> Job:
        """Run ``work(job)`` in a thread; its return value is the job's result, a LeaffabError its
        message, :class:`Cancelled` a cancelled job. ``on_end()`` runs in the thread when the work
        ends, however it ends (the app frees the job's slot of its heavy-work gate there)."""
        with self._lock:
            self._tidy()
            running = sum(j.state == "running" for j in self._jobs.values())
            if running >= self._max_running or len(self._jobs) >= self._max:
                raise Busy("the server is busy with other builds and searches; try again in a moment")
            job = Job(kind)
            self._jobs[job.id] = job

        def run():
            try:
                result = work(job)
            except Cancelled:
                job._finish("cancelled")
            except LeaffabError as exc:
                if job.cancelled.is_set():  # a killed child's exit is no error of the design
                    job._finish("cancelled")
                else:
                    job._finish("error", error=str(exc))
            except Exception as exc:  # a bug: the page says so in one line; the server goes on
                job._finish("error", error=f"internal error ({type(exc).__name__}: {exc})")
            else:
                job._finish("cancelled" if job.cancelled.is_set() else "done", result=result)
            finally:
                if on_end is not None:
                    on_end()

        thread = threading.Thread(target=run, name=f"leaffab-job-{kind}", daemon=True)
        with self._lock:
            self._threads = [t for t in self._threads if t.is_alive()] + [thread]
        thread.start()
        return job

    def get(self, key: str) -> Job | None:
        with self._lock:
            return self._jobs.get(key) if isinstance(key, str) else None

    def cancel_all(self) -> None:
        with self._lock:
            jobs = list(self._jobs.values())
        for job in jobs:
            job.cancel()

    def stop(self, timeout_s: float) -> None:
        """Cancel every job and wait up to ``timeout_s`` in all for their threads to end (a build's
        child is killed and its temporary folder removed before the server's process exits)."""
        self.cancel_all()
        end = time.monotonic() + timeout_s
        with self._lock:
            threads = list(self._threads)
        for t in threads:
            t.join(max(0.0, end - time.monotonic()))
