"""Atomic output: write to a temporary file beside the target, then rename it into place.

A failed run leaves no partial file, and a target that is one of the run's own inputs is refused
rather than overwritten.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from leaffab.errors import LeaffabError


def write_bytes(path: str | os.PathLike, data: bytes, *, protect: tuple[Path, ...] = ()) -> Path:
    """Write ``data`` to ``path`` atomically and return the resolved path.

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
    target = Path(path)
    resolved = target.resolve()
    for p in protect:
        if Path(p).resolve() == resolved:
            raise LeaffabError(f"{target}: refusing to overwrite an input file; choose another output path")
    if target.is_dir():
        raise LeaffabError(f"{target}: is a folder, expected a file path")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    except OSError as exc:
        raise LeaffabError(f"{target}: cannot write: {exc.strerror}") from None
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.chmod(tmp, 0o644)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return target


def write_text(path: str | os.PathLike, text: str, *, protect: tuple[Path, ...] = ()) -> Path:
    """Write UTF-8 ``text`` atomically, with ``\\n`` line ends; see :func:`write_bytes`."""
    return write_bytes(path, text.encode("utf-8"), protect=protect)
