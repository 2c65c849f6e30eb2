"""Copies of the bundled design templates that still work where they are written, and the
``[calibration] data`` path of any design written somewhere new."""

from __future__ import annotations

import os
import re
import tomllib
from pathlib import Path

from leaffab.design.loader import design_from_dict
from leaffab.errors import LeaffabError
from leaffab.resources import bundled_dir, template_names, template_path

_DATA_LINE = re.compile(r'^(data\s*=\s*)"([^"]*)"', re.M)
_NAME_LINE = re.compile(r'^(name\s*=\s*)"([^"]*)"', re.M)


def _is_bundled(path: Path) -> bool:
    try:
        Path(path).resolve().relative_to(bundled_dir("calibration").resolve())
    except (ValueError, FileNotFoundError):
        return False
    return True


def data_path_for(data: Path, destination: Path) -> tuple[str, dict[Path, bytes]]:
    """(the ``[calibration] data`` text for a design written to ``destination``, files to write
    with it) for test data at ``data``.

    Bundled test data are copied beside the design (the copy is the design's own, so it outlives
    a reinstall of leaffab, whose installed files move with its environment); any other file is
    named relative to the design's folder, as the loader reads it (absolute when no relative path
    exists, e.g. another drive).

    >>> import pathlib, tempfile
    >>> from leaffab.resources import bundled_dir
    >>> d = pathlib.Path(tempfile.mkdtemp()) / "my-leaf.toml"
    >>> text, files = data_path_for(bundled_dir("calibration") / "pet-crease-cyclic-100.csv", d)
    >>> text, [p.name for p in files]
    ('pet-crease-cyclic-100.csv', ['pet-crease-cyclic-100.csv'])
    """
    data, folder = Path(data), Path(destination).parent
    if _is_bundled(data):
        copy = folder / data.name
        content = data.read_bytes()
        if copy.exists():
            try:
                same = copy.read_bytes() == content
            except OSError:
                same = False
            if not same:
                raise LeaffabError(f"{copy}: already exists and is not the bundled test data {data.name}; "
                                   "leaffab never overwrites a file (write the design into another folder)")
            return data.name, {}
        return data.name, {copy: content}
    try:
        text = os.path.relpath(data.resolve(), folder.resolve())
    except ValueError:
        text = str(data.resolve())
    return Path(text).as_posix(), {}


def template_files(name: str, *, destination: Path) -> dict[Path, bytes]:
    """The files ``leaffab init`` writes: the template's text at ``destination``, comments kept,
    named after the file's stem, and its bundled test data copied beside it (``[calibration] data``
    then names the copy), so the new design works wherever it is written and whatever later
    happens to the leaffab installation.

    Examples
    --------
    >>> import tempfile, tomllib, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp()) / "my-leaf.toml"
    >>> files = template_files("paper-prototype", destination=d)
    >>> doc = tomllib.loads(files[d].decode())
    >>> doc["design"]["name"], doc["calibration"]["data"], sorted(p.name for p in files)
    ('my-leaf', 'pet-crease-cyclic-100.csv', ['my-leaf.toml', 'pet-crease-cyclic-100.csv'])
    """
    if name not in template_names():
        raise LeaffabError(f"--template {name!r}: no such template (bundled: {', '.join(template_names())})")
    src = template_path(name)
    text = src.read_text(encoding="utf-8")
    files: dict[Path, bytes] = {}

    def data_line(m) -> str:
        path_text, copies = data_path_for((src.parent / m.group(2)).resolve(), destination)
        files.update(copies)
        return f'{m.group(1)}"{path_text}"'

    text = _DATA_LINE.sub(data_line, text)
    text = _NAME_LINE.sub(lambda m: f'{m.group(1)}"{destination.stem}"', text, count=1)
    from leaffab.inputfiles import not_inputs

    with not_inputs():  # the copy must load where it lands; the data it names are written, not read
        design_from_dict(tomllib.loads(text), source=destination)
    return {Path(destination): text.encode("utf-8"), **files}
