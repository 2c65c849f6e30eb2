"""Reading a user's input file, with the one-line errors every command gives.

Only regular files are read: a FIFO, a device, a socket or a folder is refused before it is opened
for reading (a FIFO would wait forever for a writer, ``/dev/zero`` never ends), naming the file and
what it is; a symbolic link loop is one line too. Every file is read with a size limit of its kind.

Every file a command reads (and every file its design names, see :func:`note_input`) is an *input
of the run*: :mod:`leaffab.atomic` refuses to write onto any of them, whichever command writes, so a
new command is protected without listing its inputs anywhere.
"""

from __future__ import annotations

import contextlib
import errno
import os
import stat
from contextvars import ContextVar
from pathlib import Path

from leaffab.errors import LeaffabError

MAX_INPUT_BYTES = 64 * 1024 * 1024
"""Largest input file of any kind (test data included): a 200,000-row test export is about 10 MB."""

MAX_DESIGN_BYTES = 1024 * 1024
"""Largest design file: the bundled prototype is 3 kB."""

_run_inputs: ContextVar[set | None] = ContextVar("leaffab_run_inputs", default=None)


@contextlib.contextmanager
def run_inputs():
    """Collect the inputs of one command run (the CLI wraps every command in it)."""
    token = _run_inputs.set(set())
    try:
        yield
    finally:
        _run_inputs.reset(token)


def note_input(path: str | Path) -> None:
    """Count ``path`` as an input of the running command (a file its design names, read or not)."""
    found = _run_inputs.get()
    if found is not None:
        found.add(Path(os.path.abspath(path)))


@contextlib.contextmanager
def not_inputs():
    """Load a design this run writes (to check that it loads where it lands) without counting the
    files it names as inputs: the test data it names may be a copy this run writes beside it."""
    token = _run_inputs.set(None)
    try:
        yield
    finally:
        _run_inputs.reset(token)


def inputs_of_this_run() -> tuple[Path, ...]:
    """Every input the running command has read or been named so far (empty outside a run)."""
    found = _run_inputs.get()
    return tuple(sorted(found)) if found else ()


_KINDS = ((stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"))


def kind_problem(mode: int, what: str) -> str | None:
    """Why a file of this ``st_mode`` cannot be read as ``what`` (None for a regular file)."""
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISDIR(mode):
        return f"is a folder, expected a {what}"
    for test, name in _KINDS:
        if test(mode):
            return f"is {name}, not a regular file; leaffab reads a {what} only from a regular file"
    return f"is not a regular file; leaffab reads a {what} only from a regular file"


def _os_problem(p: Path, exc: OSError, what: str) -> LeaffabError:
    if exc.errno == errno.ENOENT:
        return LeaffabError(f"{p}: {what} does not exist")
    if exc.errno == errno.ELOOP:
        return LeaffabError(f"{p}: {what} is a symbolic link that leads back to itself (a loop)")
    if exc.errno == errno.ENOTDIR:
        return LeaffabError(f"{p}: {what} does not exist (a part of the path is a file, not a folder)")
    return LeaffabError(f"{p}: cannot read {what}: {exc.strerror or exc}")


def check_regular(path: str | Path, *, what: str) -> os.stat_result:
    """The ``stat`` of an input file that is a regular file; a LeaffabError naming it otherwise."""
    p = Path(path)
    try:
        st = os.stat(p)
    except OSError as exc:
        raise _os_problem(p, exc, what) from None
    except ValueError:  # an embedded NUL
        raise LeaffabError(f"{p!r}: {what} name holds a NUL character") from None
    problem = kind_problem(st.st_mode, what)
    if problem:
        raise LeaffabError(f"{p}: {problem}")
    return st


def read_json_document(path: str | Path, *, what: str, kind: str, max_bytes: int = MAX_INPUT_BYTES):
    """The parsed JSON of input file ``path`` (a "calibration file" that is a leaffab ``kind``, say
    "calibration"); one line naming the file when it is not UTF-8, not JSON, nested too deeply or
    holds an integer past Python's 4,300-digit limit."""
    import json

    p = Path(path)
    try:
        return json.loads(read_input(p, what=what, max_bytes=max_bytes).decode("utf-8"))
    except UnicodeDecodeError:
        raise LeaffabError(f"{p}: not a JSON {what} (not UTF-8 text)") from None
    except RecursionError:
        raise LeaffabError(f"{p}: not a leaffab {kind} (nested too deeply)") from None
    except ValueError as exc:  # JSONDecodeError, or an integer past Python's 4,300-digit limit
        raise LeaffabError(f"{p}: not a JSON {what}: {str(exc)[:120]}") from None


def read_input(path: str | Path, *, what: str, max_bytes: int = MAX_INPUT_BYTES) -> bytes:
    """The bytes of input file ``path``; ``what`` names it in errors ("design file", "data file").

    Examples
    --------
    >>> read_input("no-such-file.toml", what="design file")
    Traceback (most recent call last):
    ...
    leaffab.errors.LeaffabError: no-such-file.toml: design file does not exist
    >>> read_input("/dev/zero", what="data file")
    Traceback (most recent call last):
    ...
    leaffab.errors.LeaffabError: /dev/zero: is a character device, not a regular file; leaffab reads a data file only from a regular file
    """
    p = Path(path)
    check_regular(p, what=what)
    note_input(p)
    try:
        # O_NONBLOCK: a FIFO put in its place since the check opens without waiting for a writer
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except OSError as exc:
        raise _os_problem(p, exc, what) from None
    try:
        st = os.fstat(fd)
        problem = kind_problem(st.st_mode, what)
        if problem:
            raise LeaffabError(f"{p}: {problem}")
        if st.st_size > max_bytes:
            raise LeaffabError(f"{p}: the {what} is {_size(st.st_size)}, more than the limit of {_size(max_bytes)} "
                               "(see 'Data safety and limits' in the README)")
        os.set_blocking(fd, True)
        chunks, total = [], 0
        while True:
            chunk = os.read(fd, min(1 << 24, max_bytes + 1 - total))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
            if total > max_bytes:  # it grew while being read
                raise LeaffabError(f"{p}: the {what} is more than the limit of {_size(max_bytes)}")
        return b"".join(chunks)
    except OSError as exc:
        raise LeaffabError(f"{p}: cannot read {what}: {exc.strerror}") from None
    finally:
        os.close(fd)


def _size(n: int) -> str:
    if n >= 1024 * 1024:
        return f"{n / (1024 * 1024):,.3g} MB"
    return f"{n / 1024:,.3g} kB" if n >= 1024 else f"{n} bytes"
