"""Atomic output: every output of a run is staged, then published as one set.

How a run writes ("a build folder is one build"):

1. Every target is checked first: not an input of the run (compared by real path, so symlinks and
   ``a/../a`` spellings are caught; every file the run read or its design names counts, see
   :mod:`leaffab.inputfiles`), not a folder, not a device or FIFO, not an empty name, no two outputs
   at one path.
2. The run takes an OS lock on each target folder (``fcntl.flock`` on ``.leaffab-lock`` in it) and
   holds it until its files are in place: one run per folder at a time. A second run waits for the
   lock (``LEAFFAB_LOCK_WAIT`` seconds, default 30) and then refuses with one line. Because a live
   run always holds its folder's lock, whoever has the lock knows every staging folder in it belongs
   to a run that is dead, in whatever PID namespace it ran: the lock, not a process id, says who is
   alive. The lock file is removed when the run lets go of it.
3. All outputs are written into a staging folder ``.leaffab-staging-<pid>-<random>`` inside each
   target's folder, which first gets ``staging.json``: the names it will hold, signed (HMAC-SHA-256)
   with a key made from the folder's identity (device and inode), so that a record copied from
   elsewhere or written by another program is not taken for leaffab's.
4. When everything is staged, the journal ``publish.json`` is written beside them (to a temporary
   name, flushed to disk, then renamed: it is whole or absent) and signed the same way. It names
   each file with the SHA-256 of its new content and of the file it replaces (or that there is
   none), the stale files to remove with the SHA-256 leaffab wrote them with, and the edited files
   to keep under another name. Its rename is the commit point. From just before it until the staging
   folder is gone, SIGINT, SIGTERM and SIGHUP are held back (:func:`on_signal`): a signal takes
   effect before the commit (old set kept, staging removed) or after the last rename (new set
   complete). The cleanup of a failed run holds them back too, so a second signal cannot leave a
   half-removed staging folder.
5. Only SIGKILL (or a power cut) can stop a run between the commit and the last rename. The next run
   into the folder, holding the lock, finishes it: a journal that validates is applied, but only if
   every file it replaces is still as it was at the commit (or already the new one); otherwise the
   folder changed since and the journal is stale: it is dropped, never rolling a newer set back. A
   staging folder without a journal is removed (the old set stays), file by file as
   ``staging.json`` lists them. Journals are ordered by a sequence number and applied oldest first.
   Anything else (a staging-named entry without a valid ``staging.json``, a journal that does not
   validate, a file leaffab did not stage) is left in place and named in one note; the run goes on.
   No path outside the folder is ever touched: names in a journal are plain file names.

:func:`publish_folder` adds the build-folder record ``.leaffab-files.json``: the name and SHA-256 of
every file leaffab published there. A later build removes the files of the earlier one that it no
longer writes, but only those still exactly as leaffab wrote them; anything else is left and named
in a note, and a file leaffab did not write is never deleted. A file this build writes again that was
edited since leaffab wrote it (or that leaffab did not write) is kept under ``<stem>.edited<suffix>``
and named in a note.
"""

from __future__ import annotations

import contextlib
import errno
import hashlib
import hmac
import json
import os
import shutil
import signal
import stat
import sys
import tempfile
import time
from pathlib import Path

from leaffab.errors import Interrupted, LeaffabError

STAGING_PREFIX = ".leaffab-staging-"
"""Name prefix of the staging folders (followed by the writing process's id, for people only)."""

JOURNAL = "publish.json"
"""Commit record inside a staging folder; a valid one means "publish me"."""

INTENT = "staging.json"
"""First file of a staging folder: what leaffab is about to stage there."""

RECORD = ".leaffab-files.json"
"""The build-folder record written by :func:`publish_folder`."""

LOCK = ".leaffab-lock"
"""The lock file of a folder while a run writes into it."""

LOCK_WAIT_S = 30.0
"""How long a run waits for another run's lock on its folder before it refuses (a build takes about
12 s); ``LEAFFAB_LOCK_WAIT`` overrides it."""

MAX_JOURNAL_BYTES = 4 * 1024 * 1024
"""Largest journal or staging record read back (a build's is about 5 kB)."""

FORMAT = 2
"""Journal format; records of other versions are not leaffab's of today and are left alone."""

_held: dict[str, object] = {"active": 0, "pending": None, "signalled": None, "published": []}
"""Signal state of the run: while outputs are moved into place (``active``), a signal is held in
``pending`` rather than raised; ``signalled`` remembers that one arrived at all and ``published``
which folders got their new set, so that the CLI can say which set is there."""


def on_signal(signum: int, frame=None) -> None:
    """Signal handler the CLI installs for SIGINT, SIGTERM and SIGHUP: raises KeyboardInterrupt
    (SIGINT) or :class:`~leaffab.errors.Interrupted`, except while a publish is moving files
    into place or a failed run is cleaning up, when the signal is held until that is done.
    (Blocking the signals with ``pthread_sigmask`` would not do: numpy's BLAS threads would take
    them instead.)"""
    _held["signalled"] = signum
    if _held["active"]:
        if _held["pending"] is None:
            _held["pending"] = signum
        return
    _raise_for(signum)


def _raise_for(signum: int) -> None:
    if signum == signal.SIGINT:
        raise KeyboardInterrupt
    raise Interrupted(signum)


REDELIVER_S = 0.005
"""Delay before a signal whose exception Python swallowed is raised again (:func:`on_unraisable`)."""


def on_unraisable(unraisable) -> bool:
    """Take back a signal whose exception landed where Python cannot raise it (a weakref callback
    such as importlib's module-lock cleanup, run at every import, or a ``__del__``): Python would
    print "Exception ignored in ..." with a traceback and go on as if no signal had come. The
    signal is kept and raised again :data:`REDELIVER_S` later by SIGALRM (:func:`on_alarm`), in
    ordinary code. True when ``unraisable`` was such a signal (the caller's hook then prints
    nothing)."""
    exc = unraisable.exc_value
    if isinstance(exc, KeyboardInterrupt):
        signum = signal.SIGINT
    elif isinstance(exc, Interrupted):
        signum = exc.signum
    else:
        return False
    _held["lost"] = signum
    signal.setitimer(signal.ITIMER_REAL, REDELIVER_S)
    return True


def on_alarm(signum: int, frame=None) -> None:
    """SIGALRM handler the CLI installs with :func:`on_unraisable`: raise the signal kept there."""
    lost = _held.pop("lost", None)
    if lost is not None:
        on_signal(lost, frame)


def take_lost_signal() -> int | None:
    """The signal :func:`on_unraisable` kept and that was not raised again yet (the run ended
    first), or None; its pending SIGALRM is cancelled."""
    lost = _held.pop("lost", None)
    if lost is not None:
        signal.setitimer(signal.ITIMER_REAL, 0)
    return lost


def reset_run_state() -> None:
    """Forget the signals and publishes of an earlier in-process run (the CLI calls it first)."""
    _held.update(active=0, pending=None, signalled=None, published=[])
    _held.pop("lost", None)


def run_state() -> tuple[int | None, tuple[str, ...]]:
    """(the signal this run received or None, the folders whose new set this run published)."""
    return _held["signalled"], tuple(_held["published"])


@contextlib.contextmanager
def _signals_held():
    """Hold SIGINT/SIGTERM/SIGHUP for the duration; raise the first one held when it ends."""
    _held["active"] += 1
    try:
        yield
    finally:
        _held["active"] -= 1
    if not _held["active"] and _held["pending"] is not None:
        pending, _held["pending"] = _held["pending"], None
        _raise_for(pending)


def pause_point(point: str) -> None:
    """A deterministic pause for the signal tests: with ``LEAFFAB_TEST_PAUSE=point[,point]`` and
    ``LEAFFAB_TEST_PAUSE_DIR=DIR``, create ``DIR/<point>`` and wait until ``DIR/<point>.go`` exists."""
    points = os.environ.get("LEAFFAB_TEST_PAUSE")
    folder = os.environ.get("LEAFFAB_TEST_PAUSE_DIR")
    if not points or not folder or point not in points.split(","):
        return
    Path(folder, point).touch()
    go = Path(folder, point + ".go")
    while not go.exists():
        time.sleep(0.01)


def _real(path) -> Path:
    """The real path (symlinks followed); a symlink loop stays as written instead of raising."""
    return Path(os.path.realpath(path))


def _fail(target, exc: OSError, verb: str = "cannot write") -> LeaffabError:
    return LeaffabError(f"{target}: {verb}: {exc.strerror or exc}")


# --- the folder lock ----------------------------------------------------------------------------

_locks: dict[tuple[int, int], list] = {}
"""Locks this process holds, by folder identity: [fd, lock path, depth] (re-entrant)."""


def _identity(folder: Path) -> tuple[int, int]:
    st = os.stat(folder)
    return st.st_dev, st.st_ino


def _lock_wait_s() -> float:
    try:
        return max(0.0, float(os.environ.get("LEAFFAB_LOCK_WAIT", LOCK_WAIT_S)))
    except ValueError:
        return LOCK_WAIT_S


def _holder(path: Path) -> str:
    try:
        with open(path, "rb") as fh:
            pid = fh.read(32).decode("ascii", "replace").strip()
    except OSError:
        return ""
    return f" (process {pid}, as its lock file says)" if pid.isdigit() else ""


@contextlib.contextmanager
def folder_lock(folder: Path):
    """Hold the OS lock of ``folder`` (an existing folder) for the duration; re-entrant within one
    process. The lock file is created, locked, checked to be still the file at its path (a run that
    lets go removes it, and a waiter may have opened the removed one), and removed on release."""
    folder = Path(folder)
    key = _identity(folder)
    held = _locks.get(key)
    if held is not None:
        held[2] += 1
        try:
            yield
        finally:
            held[2] -= 1
        return
    path = folder / LOCK
    deadline = time.monotonic() + _lock_wait_s()
    told = False
    fd = None
    while fd is None:
        try:
            candidate = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC | os.O_NOFOLLOW, 0o644)
        except OSError as exc:
            raise _fail(folder, exc, "cannot lock the folder") from None
        try:
            import fcntl

            fcntl.flock(candidate, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(candidate)
            if time.monotonic() >= deadline:
                raise LeaffabError(f"{folder}: another leaffab run is writing into this folder{_holder(path)}; "
                                   "run again when it has finished (LEAFFAB_LOCK_WAIT sets how many seconds to "
                                   "wait)") from None
            if not told and sys.stderr is not None and sys.stderr.isatty():
                print(f"leaffab: waiting for another leaffab run writing into {folder}", file=sys.stderr, flush=True)
                told = True
            time.sleep(0.05)
            continue
        except OSError as exc:
            os.close(candidate)
            raise _fail(folder, exc, "cannot lock the folder") from None
        try:
            same = os.fstat(candidate).st_ino == os.stat(path, follow_symlinks=False).st_ino
        except FileNotFoundError:
            same = False
        if not same:
            os.close(candidate)
            continue
        fd = candidate
    try:
        os.ftruncate(fd, 0)
        os.write(fd, f"{os.getpid()}\n".encode())
    except OSError:
        pass  # the pid is only for the message of a second run
    _locks[key] = [fd, path, 1]
    try:
        yield
    finally:
        del _locks[key]
        try:
            os.unlink(path)
        except OSError:
            pass
        os.close(fd)


@contextlib.contextmanager
def _folder_locks(folders):
    """Lock several folders, in one order (their real paths) so that two runs cannot deadlock."""
    with contextlib.ExitStack() as stack:
        for folder in sorted(folders, key=lambda f: str(_real(f))):
            stack.enter_context(folder_lock(folder))
        yield


# --- signed records -------------------------------------------------------------------------------

def _key(folder: Path) -> bytes:
    dev, ino = _identity(folder)
    return hashlib.sha256(f"leaffab publish journal/{dev}/{ino}".encode()).digest()


def _signed(folder: Path, body: dict) -> bytes:
    payload = json.dumps(body, sort_keys=True, separators=(",", ":"))
    sig = hmac.new(_key(folder), payload.encode(), hashlib.sha256).hexdigest()
    return json.dumps({"leaffab": FORMAT, "body": body, "hmac": sig}, sort_keys=True).encode()


def _read_signed(folder: Path, path: Path) -> tuple[dict | None, str | None]:
    """(body, None) for a record leaffab signed for ``folder``; (None, why) otherwise."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK | os.O_CLOEXEC)
    except FileNotFoundError:
        return None, "missing"
    except OSError as exc:
        return None, f"unreadable ({exc.strerror})"
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            return None, "not a regular file"
        if st.st_size > MAX_JOURNAL_BYTES:
            return None, f"larger than {MAX_JOURNAL_BYTES // (1024 * 1024)} MB"
        raw = os.read(fd, MAX_JOURNAL_BYTES + 1)
    except OSError as exc:
        return None, f"unreadable ({exc.strerror})"
    finally:
        os.close(fd)
    try:
        doc = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError):
        return None, "truncated or not JSON"
    if not isinstance(doc, dict) or doc.get("leaffab") != FORMAT or not isinstance(doc.get("body"), dict) \
            or not isinstance(doc.get("hmac"), str):
        return None, "not a leaffab record"
    payload = json.dumps(doc["body"], sort_keys=True, separators=(",", ":"))
    want = hmac.new(_key(folder), payload.encode(), hashlib.sha256).hexdigest()
    if not hmac.compare_digest(want, doc["hmac"]):
        return None, "its checksum does not match (written for another folder, or changed)"
    return doc["body"], None


def _write_durable(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` whole: a temporary name, flushed to disk, then renamed."""
    tmp = path.with_name(path.name + ".tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC, 0o644)
    try:
        os.write(fd, data)
        os.fsync(fd)
    finally:
        os.close(fd)
    os.rename(tmp, path)


def _fsync_dir(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _plain_name(name) -> bool:
    """A file name directly inside the folder: no separator, not . or .., no NUL, not a staging,
    lock or journal file (the build record is the one hidden name leaffab publishes)."""
    return (isinstance(name, str) and name not in ("", ".", "..") and "/" not in name and "\\" not in name
            and "\x00" not in name and (not name.startswith(".") or name == RECORD) and len(name.encode()) <= 255)


def _digest_of(path: Path) -> str | None:
    """SHA-256 of the regular file at ``path``; None when there is none (a missing name)."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return None
    if not stat.S_ISREG(st.st_mode):
        return "not-a-file"
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


# --- recovery -------------------------------------------------------------------------------------

def recover(folder: Path) -> list[str]:
    """Finish or undo what earlier leaffab runs killed in ``folder`` left behind (step 5 above);
    returns notes naming what was left alone. Takes the folder's lock."""
    folder = Path(folder)
    if not folder.is_dir():
        return []
    with folder_lock(folder):
        return _recover_locked(folder)


def _recover_locked(folder: Path) -> list[str]:
    notes: list[str] = []
    try:
        entries = sorted(e.name for e in os.scandir(folder) if e.name.startswith(STAGING_PREFIX))
    except OSError:
        return notes
    pending = []
    for name in entries:
        staging = folder / name
        if staging.is_symlink() or not staging.is_dir():
            notes.append(f"{staging}: not a leaffab staging folder (not a folder); left in place")
            continue
        intent, why = _read_signed(folder, staging / INTENT)
        if intent is None and why == "missing" and _only(staging, {INTENT + ".tmp"}):
            _discard(folder, staging, [], notes)  # killed while it created the folder
            continue
        if intent is None or intent.get("staging") != name or not isinstance(intent.get("files"), list) \
                or not all(_plain_name(n) for n in intent["files"]):
            notes.append(f"{staging}: not a staging folder of a leaffab run into this folder "
                         f"(staging.json {why or 'does not match'}); left in place")
            continue
        journal, why = _read_signed(folder, staging / JOURNAL)
        if journal is None and why == "missing":
            _discard(folder, staging, intent["files"], notes)  # killed before its commit: the old set stays
            continue
        if journal is None or not _valid_journal(journal, name, intent):
            notes.append(f"{staging / JOURNAL}: {why or 'names files it did not stage'}; not leaffab's journal of "
                         "this folder, so nothing was published from it; left in place")
            continue
        pending.append((journal["seq"], name, staging, journal, intent))
    for _seq, _name, staging, journal, intent in sorted(pending, key=lambda p: (p[0], p[1])):
        stale = _stale(folder, staging, journal)
        with _signals_held():
            if stale is None:
                _apply(folder, staging, journal)
                _discard(folder, staging, intent["files"], notes)
            else:
                notes.append(f"{folder}: the outputs of an interrupted leaffab run were not published ({stale} "
                             "changed since that run); removed its staging folder")
                _discard(folder, staging, intent["files"], notes)
    return notes


def _only(folder: Path, names: set[str]) -> bool:
    try:
        return set(os.listdir(folder)) <= names
    except OSError:
        return False


def _valid_journal(j: dict, name: str, intent: dict) -> bool:
    try:
        if j.get("staging") != name or not isinstance(j.get("seq"), int):
            return False
        staged = set(intent["files"])
        for f in j["files"]:
            if not (_plain_name(f["name"]) and f["name"] in staged and isinstance(f["sha256"], str)
                    and (f["replaces"] is None or isinstance(f["replaces"], str))):
                return False
        for r in j["remove"]:
            if not (_plain_name(r["name"]) and isinstance(r["sha256"], str)):
                return False
        for k in j["keep"]:
            if not (_plain_name(k["name"]) and _plain_name(k["as"]) and isinstance(k["sha256"], str)):
                return False
    except (KeyError, TypeError, AttributeError):
        return False
    return True


def _stale(folder: Path, staging: Path, j: dict) -> str | None:
    """None when the folder is as it was at the journal's commit (or the journal is partly
    applied); else the name of a file that changed since."""
    kept_as = {k["name"]: k for k in j["keep"]}
    for f in j["files"]:
        now = _digest_of(folder / f["name"])
        if now == f["sha256"]:
            continue
        if (staging / f["name"]).is_file() and (now == f["replaces"] or (now is None and f["name"] in kept_as)):
            continue
        return f["name"]
    return None


def _apply(folder: Path, staging: Path, j: dict) -> None:
    """Publish one journal (idempotent: a rerun after an interruption finishes the same publish).
    Edited files are first renamed aside, then the staged files moved in, then the stale ones
    removed if still as leaffab wrote them."""
    for k in j["keep"]:
        src, dst = folder / k["name"], folder / k["as"]
        if not dst.exists() and _digest_of(src) == k["sha256"]:
            os.rename(src, dst)
    for i, f in enumerate(j["files"]):
        src = staging / f["name"]
        if src.is_file():
            os.replace(src, folder / f["name"])
        if i == 0:
            pause_point("publishing")
    for r in j["remove"]:
        if _digest_of(folder / r["name"]) == r["sha256"]:
            (folder / r["name"]).unlink()


def _discard(folder: Path, staging: Path, names, notes: list[str]) -> None:
    """Remove a leaffab staging folder: the files it staged and its records, then the folder; a
    staging folder that holds anything else is left, named."""
    for n in list(names) + [JOURNAL, JOURNAL + ".tmp", INTENT, INTENT + ".tmp"]:
        try:
            (staging / n).unlink()
        except FileNotFoundError:
            pass
        except OSError as exc:
            raise _fail(staging / n, exc, "cannot clean up an interrupted leaffab run") from None
    try:
        staging.rmdir()
    except OSError as exc:
        if exc.errno in (errno.ENOTEMPTY, errno.EEXIST):
            notes.append(f"{staging}: holds files leaffab did not stage there; left in place")
        else:
            raise _fail(staging, exc, "cannot clean up an interrupted leaffab run") from None


# --- writing --------------------------------------------------------------------------------------

def check_target(target: str | os.PathLike, protect=()) -> None:
    """Refuse, before any work, an output path that is an input of the run (``protect`` and every
    input the run has read or been named so far), a folder, a device or FIFO, or lies under a file."""
    _check_target(Path(target), _all_protected(protect))


def _check_target(target: Path, protect) -> None:
    resolved = _real(target)
    for p in protect:
        if _real(p) == resolved:
            raise LeaffabError(f"{target}: refusing to overwrite an input file; choose another output path")
    try:
        st = os.stat(target)
    except FileNotFoundError:
        st = None
    except OSError as exc:
        raise _fail(target, exc) from None
    if st is not None:
        if stat.S_ISDIR(st.st_mode):
            raise LeaffabError(f"{target}: is a folder, expected a file path")
        if not stat.S_ISREG(st.st_mode):
            raise LeaffabError(f"{target}: is a device, FIFO or socket, not a regular file; leaffab writes "
                               "only regular files")
    for parent in target.parents:
        if parent.exists():
            if not parent.is_dir():
                raise LeaffabError(f"{target}: cannot write: {parent} is a file, not a folder")
            break


def _targets(outputs) -> list[tuple[Path, bytes]]:
    pairs = outputs.items() if hasattr(outputs, "items") else outputs
    items = []
    for path, data in pairs:
        if not str(path).strip():
            raise LeaffabError("an output file name is empty; give a file name")
        items.append((Path(path), data))
    return items


def _all_protected(protect) -> tuple[Path, ...]:
    from leaffab.inputfiles import inputs_of_this_run

    return tuple(protect) + inputs_of_this_run()


def _make_folders(folders) -> list[Path]:
    """Create the missing folders; returns those created, parents first."""
    created: list[Path] = []
    for folder in folders:
        missing = [q for q in (folder, *folder.parents) if not q.exists()]
        folder.mkdir(parents=True, exist_ok=True)
        created.extend(q for q in reversed(missing) if q not in created)
    return created


def _remove_created(created: list[Path]) -> None:
    for folder in reversed(created):
        try:
            folder.rmdir()
        except OSError:
            pass


def write_many(outputs, *, protect: tuple[Path, ...] = (), remove: dict[Path, dict[str, str]] | None = None,
               keep: dict[Path, dict[str, tuple[str, str]]] | None = None, notes: list[str] | None = None
               ) -> list[Path]:
    """Write every ``{path: bytes}`` (or sequence of ``(path, bytes)`` pairs) of one run, all or none.

    Every target is checked before any is written and all are staged before the first is moved into
    place (see the module docstring), so a run that fails leaves none of its outputs behind.
    ``remove`` maps a folder to ``{file name: SHA-256}`` of files to delete in the same publish if
    still so; ``keep`` to ``{file name: (new name, SHA-256)}`` of files to rename aside first.
    Notes about what recovery left alone are appended to ``notes`` (or printed).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> [p.name for p in write_many({d / "a.txt": b"a", d / "b.txt": b"b"})]
    ['a.txt', 'b.txt']
    >>> sorted(p.name for p in d.iterdir())  # no lock, staging folder or journal is left
    ['a.txt', 'b.txt']
    """
    items = _targets(outputs)
    protected = _all_protected(protect)
    seen: set[Path] = set()
    for target, _ in items:
        _check_target(target, protected)
        if _real(target) in seen:
            raise LeaffabError(f"{target}: named for two outputs of this run; choose different paths")
        seen.add(_real(target))
    folders: dict[Path, list[tuple[Path, bytes]]] = {}
    for target, data in items:
        folders.setdefault(target.parent, []).append((target, data))
    for folder in list(remove or {}) + list(keep or {}):
        folders.setdefault(folder, [])
    if not folders:
        return []
    try:
        created = _make_folders(folders)
    except OSError as exc:
        raise _fail(items[0][0] if items else next(iter(folders)), exc) from None
    own_notes: list[str] = []
    try:
        with _folder_locks(folders):
            _publish_locked(folders, remove or {}, keep or {}, own_notes)
    except BaseException:
        with _signals_held():
            _remove_created(created)
        raise
    finally:
        if notes is None:
            for note in own_notes:
                if sys.stderr is not None:
                    print(f"leaffab: note: {note}", file=sys.stderr)
        else:
            notes.extend(own_notes)
    return [target for target, _ in items]


def _publish_locked(folders, remove, keep, notes: list[str]) -> None:
    pause_point("locked")
    stagings: dict[Path, Path] = {}
    journals: dict[Path, bytes] = {}
    seq = time.time_ns()
    try:
        for folder, group in folders.items():
            notes.extend(_recover_locked(folder))
            first = group[0][0] if group else folder
            try:
                staging = Path(tempfile.mkdtemp(prefix=f"{STAGING_PREFIX}{os.getpid()}-", dir=folder))
                stagings[folder] = staging
                names = [t.name for t, _ in group]
                _write_durable(staging / INTENT, _signed(folder, {"staging": staging.name, "files": names,
                                                                  "seq": seq}))
            except OSError as exc:
                raise _fail(first, exc) from None
            for target, data in group:
                staged = staging / target.name
                try:
                    with open(staged, "xb") as fh:
                        fh.write(data)
                        fh.flush()
                        os.fsync(fh.fileno())
                    os.chmod(staged, 0o644)
                except OSError as exc:
                    raise _fail(target, exc) from None
                pause_point("staging")
            _fsync_dir(staging)
            body = {
                "staging": staging.name,
                "seq": seq,
                "files": [{"name": t.name, "sha256": _sha256(d), "replaces": _digest_of(t)} for t, d in group],
                "remove": [{"name": n, "sha256": h} for n, h in sorted(remove.get(folder, {}).items())],
                "keep": [{"name": n, "as": a, "sha256": h} for n, (a, h) in sorted(keep.get(folder, {}).items())],
            }
            journals[folder] = _signed(folder, body)
        pause_point("committed")
    except BaseException:
        with _signals_held():
            pause_point("cleanup")
            for folder, staging in stagings.items():
                shutil.rmtree(staging, ignore_errors=True)
        raise
    with _signals_held():
        try:
            for folder, staging in stagings.items():
                _write_durable(staging / JOURNAL, journals[folder])
            _fsync_dir(next(iter(stagings.values())))
        except OSError as exc:
            for staging in stagings.values():
                shutil.rmtree(staging, ignore_errors=True)
            raise _fail(next(iter(stagings)), exc) from None
        for folder, staging in stagings.items():
            body = json.loads(journals[folder])["body"]
            try:
                _apply(folder, staging, body)
                _discard(folder, staging, [f["name"] for f in body["files"]], notes)
                _fsync_dir(folder)
            except OSError as exc:
                raise LeaffabError(f"{folder}: publishing the outputs failed: {exc.strerror or exc}; the next "
                                   "leaffab run into this folder finishes it") from None
            _held["published"].append(str(folder))


def _aside_name(folder: Path, name: str, taken: set[str]) -> str:
    p = Path(name)
    stem, suffix = (p.stem, p.suffix) if not name.startswith(".") else (name, "")
    for i in range(1, 1000):
        candidate = f"{stem}.edited{suffix}" if i == 1 else f"{stem}.edited-{i}{suffix}"
        if candidate not in taken and not os.path.lexists(folder / candidate) and _plain_name(candidate):
            return candidate
    raise LeaffabError(f"{folder / name}: an edited copy must be kept, but {stem}.edited{suffix} to "
                       f"{stem}.edited-999{suffix} are all taken; move them away")


def publish_folder(outdir: Path, files: dict[str, bytes], *, protect: tuple[Path, ...] = ()
                   ) -> tuple[list[Path], list[str]]:
    """Publish ``{file name: bytes}`` as the one build in ``outdir``; returns (written paths, notes).

    Files of the previous build (known from its ``.leaffab-files.json``) that this one does not
    write are removed in the same publish if unchanged since leaffab wrote them; files that were
    changed, or that leaffab did not write, stay and are named in a note. A file this build writes
    whose present content is not what leaffab last wrote there is kept as ``<stem>.edited<suffix>``.
    The folder is locked and recovered before its record is read, so the record describes the set
    that is really there.
    """
    if not str(outdir).strip():
        raise LeaffabError("the output folder name is empty; give a folder, e.g. -o leaffab-out")
    outdir = Path(outdir)
    if outdir.exists() and not outdir.is_dir():
        raise LeaffabError(f"{outdir}: is a file, expected an output folder")
    protected = _all_protected(protect)
    for name in files:
        _check_target(outdir / name, protected)
    try:
        created = _make_folders([outdir])
    except OSError as exc:
        raise _fail(outdir, exc) from None
    notes: list[str] = []
    try:
        with folder_lock(outdir):
            notes.extend(_recover_locked(outdir))
            written, more = _publish_folder_locked(outdir, files, protected, notes)
    except BaseException:
        with _signals_held():
            _remove_created(created)
        raise
    return written, notes + more


def _publish_folder_locked(outdir: Path, files: dict[str, bytes], protected, notes: list[str]):
    more: list[str] = []
    previous: dict[str, str] = {}
    record = outdir / RECORD
    if record.is_file():
        try:
            raw = json.loads(record.read_bytes()[:MAX_JOURNAL_BYTES].decode("utf-8")).get("files", {})
            previous = {n: h for n, h in dict(raw).items() if _plain_name(n) and isinstance(h, str)}
        except (OSError, ValueError, TypeError, AttributeError, RecursionError):
            notes.append(f"{record}: unreadable; files of the earlier build are not removed")
    real_protected = {_real(p) for p in protected}
    stale: dict[str, str] = {}
    kept = []
    for name, digest in sorted(previous.items()):
        path = outdir / name
        if name in files or name.startswith(".") or not path.is_file():
            continue
        try:
            same = _real(path) not in real_protected and _digest_of(path) == digest
        except OSError:
            same = False
        if same:
            stale[name] = digest
        else:
            kept.append(name)
    if kept:
        notes.append(f"{outdir}: kept {', '.join(kept)} from an earlier build (changed since leaffab wrote them)")
    aside: dict[str, tuple[str, str]] = {}
    taken: set[str] = set(files)
    for name in sorted(files):
        if name == RECORD:
            continue
        now = _digest_of(outdir / name)
        if now is None or now == previous.get(name):
            continue
        new = _aside_name(outdir, name, taken)
        taken.add(new)
        aside[name] = (new, now)
        why = "edited since leaffab wrote it" if name in previous else "not written by leaffab"
        more.append(f"{outdir}: kept {name} ({why}) as {new}; {name} is now this build's")
    try:
        foreign = sorted(e.name for e in os.scandir(outdir)
                         if e.is_file() and e.name not in files and e.name not in previous and not e.name.startswith(".")
                         and e.name not in {a for a, _ in aside.values()} and _real(e.path) not in real_protected)
    except OSError:
        foreign = []
    if foreign:
        notes.append(f"{outdir}: also holds {', '.join(foreign)}, not written by this build")
    body = {"files": {name: _sha256(data) for name, data in sorted(files.items())}}
    outputs = {outdir / name: data for name, data in sorted(files.items())}
    outputs[outdir / RECORD] = (json.dumps(body, indent=1, sort_keys=True) + "\n").encode()
    written = write_many(outputs, protect=tuple(protected), remove={outdir: stale} if stale else None,
                         keep={outdir: aside} if aside else None, notes=notes)
    if stale:
        more.append(f"{outdir}: removed {', '.join(sorted(stale))} of the earlier build (this design does not make "
                    "them)")
    return [p for p in written if p.name != RECORD], more


def write_bytes(path: str | os.PathLike, data: bytes, *, protect: tuple[Path, ...] = ()) -> Path:
    """Write ``data`` to ``path`` atomically and return the path.

    Parameters
    ----------
    path
        Target file. Its folder is created if missing.
    data
        The complete file contents.
    protect
        Input files of the run; writing onto one of them is an error, never an overwrite.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> write_bytes(d / "a.txt", b"hi").read_bytes()
    b'hi'
    """
    return write_many([(path, data)], protect=protect)[0]


def write_text(path: str | os.PathLike, text: str, *, protect: tuple[Path, ...] = ()) -> Path:
    """Write UTF-8 ``text`` atomically, with ``\\n`` line ends; see :func:`write_bytes`."""
    return write_bytes(path, text.encode("utf-8"), protect=protect)


def check_targets(targets, *, protect: tuple[Path, ...] = (), folder: Path | None = None) -> None:
    """Check output paths as :func:`write_many` will, before a command does its work: an input among
    them, a folder or device in the way, a file where a folder must be. ``folder`` is an output
    folder that must be a folder if it exists (as :func:`publish_folder` requires)."""
    if folder is not None:
        if not str(folder).strip():
            raise LeaffabError("the output folder name is empty; give a folder, e.g. -o leaffab-out")
        if Path(folder).exists() and not Path(folder).is_dir():
            raise LeaffabError(f"{folder}: is a file, expected an output folder")
    protected = _all_protected(protect)  # and every input the run has read or been named so far
    for target, _ in _targets([(t, b"") for t in targets]):
        _check_target(target, protected)
