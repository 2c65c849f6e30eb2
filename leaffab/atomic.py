"""Atomic output: write to a temporary file beside the target, then rename it into place.

A failed run leaves no partial file, and a target that is one of the run's own inputs is refused
rather than overwritten.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from leaffab.errors import LeaffabError


def _check_target(target: Path, protect: tuple[Path, ...]) -> None:
    resolved = target.resolve()
    for p in protect:
        if Path(p).resolve() == resolved:
            raise LeaffabError(f"{target}: refusing to overwrite an input file; choose another output path")
    if target.is_dir():
        raise LeaffabError(f"{target}: is a folder, expected a file path")
    for parent in target.parents:
        if parent.exists():
            if not parent.is_dir():
                raise LeaffabError(f"{target}: cannot write: {parent} is a file, not a folder")
            break


def write_many(outputs, *, protect: tuple[Path, ...] = ()) -> list[Path]:
    """Write every ``{path: bytes}`` (or sequence of ``(path, bytes)`` pairs) of one run, all or none.

    Every target is checked (not an input, not a folder, no two outputs at one path) before any is
    written, and all are staged as temporary files before the first is renamed into place, so a
    run that fails leaves none of its outputs behind rather than the first few.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> [p.name for p in write_many({d / "a.txt": b"a", d / "b.txt": b"b"})]
    ['a.txt', 'b.txt']
    """
    pairs = outputs.items() if hasattr(outputs, "items") else outputs
    items = [(Path(path), data) for path, data in pairs]
    seen: set[Path] = set()
    for target, _ in items:
        _check_target(target, protect)
        if target.resolve() in seen:
            raise LeaffabError(f"{target}: named for two outputs of this run; choose different paths")
        seen.add(target.resolve())
    staged: list[tuple[str, Path]] = []
    created: list[Path] = []
    try:
        for target, data in items:
            missing = [q for q in (target.parent, *target.parent.parents) if not q.exists()]
            try:
                target.parent.mkdir(parents=True, exist_ok=True)
                created.extend(reversed(missing))
                fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
            except OSError as exc:
                raise LeaffabError(f"{target}: cannot write: {exc.strerror}") from None
            staged.append((tmp, target))
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
            os.chmod(tmp, 0o644)
    except BaseException:
        for tmp, _ in staged:
            Path(tmp).unlink(missing_ok=True)
        for folder in reversed(created):
            try:
                folder.rmdir()
            except OSError:
                pass
        raise
    for tmp, target in staged:
        os.replace(tmp, target)
    return [target for _, target in staged]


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
    return write_many({Path(path): data}, protect=protect)[0]


def write_text(path: str | os.PathLike, text: str, *, protect: tuple[Path, ...] = ()) -> Path:
    """Write UTF-8 ``text`` atomically, with ``\\n`` line ends; see :func:`write_bytes`."""
    return write_bytes(path, text.encode("utf-8"), protect=protect)
