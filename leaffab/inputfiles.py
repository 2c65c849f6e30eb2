"""Reading a user's input file, with the one-line errors every command gives."""

from __future__ import annotations

from pathlib import Path

from leaffab.errors import LeaffabError


def read_input(path: str | Path, *, what: str) -> bytes:
    """The bytes of input file ``path``; ``what`` names it in errors ("design file", "data file").

    Examples
    --------
    >>> read_input("no-such-file.toml", what="design file")
    Traceback (most recent call last):
    ...
    leaffab.errors.LeaffabError: no-such-file.toml: design file does not exist
    """
    p = Path(path)
    if not p.exists():
        raise LeaffabError(f"{p}: {what} does not exist")
    if p.is_dir():
        raise LeaffabError(f"{p}: is a folder, expected a {what}")
    try:
        return p.read_bytes()
    except OSError as exc:
        raise LeaffabError(f"{p}: cannot read {what}: {exc.strerror}") from None
