"""Atomic output: every output of a run is staged, then published as one set.

How a run writes ("a build folder is one build"):

1. Every target is checked first: not an input of the run (compared by real path, so symlinks and
   ``a/../a`` spellings are caught), not a folder, not a device or FIFO, not an empty name, no two
   outputs at one path.
2. All outputs are written into a staging folder ``.leaffab-staging-<pid>-<random>`` inside each
   target's folder. A run that fails or is interrupted (SIGINT, SIGTERM, SIGHUP: the CLI turns them
   into exceptions) removes its staging folder, so the target folder is as it was.
3. When everything is staged, a journal ``publish.json`` (files to move in, stale files to remove)
   is written into the staging folder: that is the commit point. The files are then renamed into
   place with SIGINT/SIGTERM/SIGHUP held back (:func:`on_signal`), so a signal takes effect
   before the commit (old set kept) or after the last rename (new set complete).
4. Only SIGKILL (or a power cut) can stop a run between the commit and the last rename. The next
   leaffab run that writes into the same folder finds the staging folder of a process that no
   longer exists and finishes it: with a journal it completes the publish (the new set), without
   one it deletes the staging folder (the old set stays). A staging folder of a process that is
   still running is left alone.

:func:`publish_folder` adds the build-folder record ``.leaffab-files.json``: the name and SHA-256 of
every file leaffab published there. A later build removes the files of the earlier one that it no
longer writes, but only those still exactly as leaffab wrote them; anything else is left and named
in a note, and a file leaffab did not write is never deleted.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import stat
import tempfile
import time
from pathlib import Path

from leaffab.errors import Interrupted, LeaffabError

STAGING_PREFIX = ".leaffab-staging-"
"""Name prefix of the staging folders (followed by the writing process's id)."""

JOURNAL = "publish.json"
"""Commit record inside a staging folder; its presence means "publish me"."""

RECORD = ".leaffab-files.json"
"""The build-folder record written by :func:`publish_folder`."""

_held: dict[str, object] = {"active": False, "pending": None}
"""While the staged files are moved into place, a signal is held here rather than raised."""


def on_signal(signum: int, frame=None) -> None:
    """Signal handler the CLI installs for SIGINT, SIGTERM and SIGHUP: raises KeyboardInterrupt
    (SIGINT) or :class:`~leaffab.errors.Interrupted`, except while a publish is moving files
    into place, when the signal is held until the last rename. (Blocking the signals with
    ``pthread_sigmask`` would not do: numpy's BLAS threads would take them instead.)"""
    if _held["active"]:
        _held["pending"] = signum
        return
    _raise_for(signum)


def _raise_for(signum: int) -> None:
    if signum == signal.SIGINT:
        raise KeyboardInterrupt
    raise Interrupted(signum)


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


def _fail(target, exc: OSError, verb: str = "cannot write") -> LeaffabError:
    return LeaffabError(f"{target}: {verb}: {exc.strerror or exc}")


def _pid_alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # exists, owned by someone else
        return True
    return True


def recover(folder: Path) -> None:
    """Finish or undo what an earlier leaffab run killed in ``folder`` left behind (step 4 above)."""
    try:
        entries = [e for e in os.scandir(folder) if e.name.startswith(STAGING_PREFIX) and e.is_dir(follow_symlinks=False)]
    except OSError:
        return
    for entry in entries:
        try:
            pid = int(entry.name[len(STAGING_PREFIX):].split("-")[0])
        except ValueError:
            continue
        if _pid_alive(pid):
            continue
        staging = Path(entry.path)
        journal = staging / JOURNAL
        try:
            if journal.exists():
                plan = json.loads(journal.read_text())
                _apply(folder, staging, plan)
            shutil.rmtree(staging)
        except (OSError, ValueError) as exc:
            raise LeaffabError(f"{staging}: cannot clean up an interrupted leaffab run: {exc}; remove it by hand")


def _apply(folder: Path, staging: Path, plan: dict) -> None:
    """Move the staged files into ``folder`` and remove the stale ones (idempotent: a rerun after
    an interruption finishes the same publish)."""
    for i, name in enumerate(plan["files"]):
        src = staging / name
        if src.exists():
            os.replace(src, folder / name)
        if i == 0:
            pause_point("publishing")
    for name in plan.get("remove", ()):
        (folder / name).unlink(missing_ok=True)


def _check_target(target: Path, protect: tuple[Path, ...]) -> None:
    resolved = target.resolve()
    for p in protect:
        if Path(p).resolve() == resolved:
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


def write_many(outputs, *, protect: tuple[Path, ...] = (), remove: dict[Path, list[str]] | None = None) -> list[Path]:
    """Write every ``{path: bytes}`` (or sequence of ``(path, bytes)`` pairs) of one run, all or none.

    Every target is checked before any is written and all are staged before the first is moved into
    place (see the module docstring), so a run that fails leaves none of its outputs behind.
    ``remove`` maps a folder to file names in it to delete as part of the same publish.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> [p.name for p in write_many({d / "a.txt": b"a", d / "b.txt": b"b"})]
    ['a.txt', 'b.txt']
    """
    items = _targets(outputs)
    seen: set[Path] = set()
    for target, _ in items:
        _check_target(target, protect)
        if target.resolve() in seen:
            raise LeaffabError(f"{target}: named for two outputs of this run; choose different paths")
        seen.add(target.resolve())
    folders: dict[Path, list[tuple[Path, bytes]]] = {}
    for target, data in items:
        folders.setdefault(target.parent, []).append((target, data))
    for folder in (remove or {}):
        folders.setdefault(folder, [])
    if not folders:
        return []
    created: list[Path] = []
    stagings: dict[Path, Path] = {}
    try:
        for folder, group in folders.items():
            missing = [q for q in (folder, *folder.parents) if not q.exists()]
            first = group[0][0] if group else folder
            try:
                folder.mkdir(parents=True, exist_ok=True)
                created.extend(reversed(missing))
                recover(folder)
                stagings[folder] = Path(tempfile.mkdtemp(prefix=f"{STAGING_PREFIX}{os.getpid()}-", dir=folder))
            except OSError as exc:
                raise _fail(first, exc) from None
            for target, data in group:
                staged = stagings[folder] / target.name
                try:
                    with open(staged, "xb") as fh:
                        fh.write(data)
                    os.chmod(staged, 0o644)
                except OSError as exc:
                    raise _fail(target, exc) from None
                pause_point("staging")
        for folder, group in folders.items():
            plan = {"files": [t.name for t, _ in group], "remove": sorted((remove or {}).get(folder, ()))}
            try:
                (stagings[folder] / JOURNAL).write_text(json.dumps(plan))
            except OSError as exc:
                raise _fail(folder, exc) from None
        pause_point("committed")
    except BaseException:
        for staging in stagings.values():
            shutil.rmtree(staging, ignore_errors=True)
        for folder in reversed(created):
            try:
                folder.rmdir()
            except OSError:
                pass
        raise
    _held["active"], _held["pending"] = True, None
    try:
        for folder, staging in stagings.items():
            try:
                _apply(folder, staging, json.loads((staging / JOURNAL).read_text()))
                shutil.rmtree(staging)
            except OSError as exc:
                raise LeaffabError(f"{folder}: publishing the outputs failed: {exc.strerror or exc}; the next "
                                   "leaffab run into this folder finishes it") from None
    finally:
        _held["active"] = False
    if _held["pending"] is not None:
        _raise_for(_held["pending"])
    return [target for target, _ in items]


def _sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def publish_folder(outdir: Path, files: dict[str, bytes], *, protect: tuple[Path, ...] = ()
                   ) -> tuple[list[Path], list[str]]:
    """Publish ``{file name: bytes}`` as the one build in ``outdir``; returns (written paths, notes).

    Files of the previous build (known from its ``.leaffab-files.json``) that this one does not
    write are removed in the same publish if unchanged since leaffab wrote them; files that were
    changed, or that leaffab did not write, stay and are named in a note.
    """
    if not str(outdir).strip():
        raise LeaffabError("the output folder name is empty; give a folder, e.g. -o leaffab-out")
    outdir = Path(outdir)
    if outdir.exists() and not outdir.is_dir():
        raise LeaffabError(f"{outdir}: is a file, expected an output folder")
    notes: list[str] = []
    previous: dict[str, str] = {}
    record = outdir / RECORD
    if record.is_file():
        try:
            previous = dict(json.loads(record.read_text()).get("files", {}))
        except (OSError, ValueError, TypeError, AttributeError):
            notes.append(f"{record}: unreadable; files of the earlier build are not removed")
    protected = {Path(p).resolve() for p in protect}
    stale, kept = [], []
    for name, digest in sorted(previous.items()):
        path = outdir / name
        if name in files or "/" in name or name.startswith(".") or not path.is_file():
            continue
        try:
            same = path.resolve() not in protected and _sha256(path.read_bytes()) == digest
        except OSError:
            same = False
        (stale if same else kept).append(name)
    if kept:
        notes.append(f"{outdir}: kept {', '.join(kept)} from an earlier build (changed since leaffab wrote them)")
    try:
        foreign = sorted(e.name for e in os.scandir(outdir)
                         if e.is_file() and e.name not in files and e.name not in previous and not e.name.startswith(".")
                         and Path(e.path).resolve() not in protected) if outdir.is_dir() else []
    except OSError:
        foreign = []
    if foreign:
        notes.append(f"{outdir}: also holds {', '.join(foreign)}, not written by this build")
    body = {"files": {name: _sha256(data) for name, data in sorted(files.items())}}
    outputs = {outdir / name: data for name, data in sorted(files.items())}
    outputs[record] = (json.dumps(body, indent=1, sort_keys=True) + "\n").encode()
    written = write_many(outputs, protect=protect, remove={outdir: stale} if stale else None)
    if stale:
        notes.append(f"{outdir}: removed {', '.join(stale)} of the earlier build (this design does not make them)")
    return [p for p in written if p.name != RECORD], notes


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
    for target, _ in _targets([(t, b"") for t in targets]):
        _check_target(target, protect)
