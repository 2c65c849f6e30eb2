"""Copies of the bundled design templates that still work where they are written."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

from leaffab.design.loader import design_from_dict
from leaffab.errors import LeaffabError
from leaffab.resources import template_names, template_path

_DATA_LINE = re.compile(r'^(data\s*=\s*)"([^"]*)"', re.M)
_NAME_LINE = re.compile(r'^(name\s*=\s*)"([^"]*)"', re.M)


def template_text(name: str, *, destination: Path) -> str:
    """The template's text, comments kept, named after ``destination``'s file stem, with its
    ``[calibration] data`` path made absolute so the copy finds the bundled test data wherever it
    is written.

    Examples
    --------
    >>> import tempfile, tomllib, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp()) / "my-leaf.toml"
    >>> doc = tomllib.loads(template_text("paper-prototype", destination=d))
    >>> doc["design"]["name"], pathlib.Path(doc["calibration"]["data"]).is_file()
    ('my-leaf', True)
    """
    if name not in template_names():
        raise LeaffabError(f"--template {name!r}: no such template (bundled: {', '.join(template_names())})")
    src = template_path(name)
    text = src.read_text(encoding="utf-8")
    text = _DATA_LINE.sub(lambda m: f'{m.group(1)}"{(src.parent / m.group(2)).resolve().as_posix()}"', text)
    text = _NAME_LINE.sub(lambda m: f'{m.group(1)}"{destination.stem}"', text, count=1)
    design_from_dict(tomllib.loads(text), source=destination)  # the copy must load where it lands
    return text
