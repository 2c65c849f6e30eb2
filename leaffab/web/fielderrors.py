"""Which form field a :class:`~leaffab.errors.LeaffabError` is about.

The loader's messages name ``[section] key`` (``<design>: [pattern] n_cell: must be >= 3``), a
missing key as ``[section]: missing required key 'key'``, and a layer as ``[[layers]] #i``; the cut
names ``[section] key`` too (``[fabrication] kerf_mm 0.1: ...``). A message naming no key is shown
at its section, or above the form when it names neither.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from leaffab.design.schema import SECTIONS_BY_NAME

_LAYER = re.compile(r"\[\[layers\]\](?: #(\d+))?(?::? (\w+))?")
_SECTION_KEY = re.compile(r"\[([a-z_.]+)\](?:\.| |: [^']*')(\w+)")
_SECTION = re.compile(r"\[([a-z_.]+)\]")


@dataclass(frozen=True)
class FieldError:
    """An error message and the field it belongs to (``key`` None: the whole section; ``section``
    None: the design as a whole). ``index`` is the 0-based ``[[layers]]`` row."""

    message: str
    section: str | None = None
    key: str | None = None
    index: int | None = None

    def to_json_dict(self) -> dict:
        return {"message": self.message, "section": self.section, "key": self.key, "index": self.index}


def _strip_where(message: str, where: tuple[str, ...]) -> str:
    for w in where:
        if w and message.startswith(w + ": "):
            return message[len(w) + 2:]
    return message


def field_error(message: str, *, where: tuple[str, ...] = ("<design>",)) -> FieldError:
    """Map one error message to its field; ``where`` are file labels to drop from its start."""
    msg = _strip_where(message, where)
    m = _LAYER.search(msg)
    if m:
        index = int(m.group(1)) - 1 if m.group(1) else None
        key = m.group(2) if m.group(2) in {k.name for k in SECTIONS_BY_NAME["layers"].keys} else None
        return FieldError(msg, "layers", key, index)
    for m in _SECTION_KEY.finditer(msg):
        s = SECTIONS_BY_NAME.get(m.group(1))
        if s is not None and m.group(2) in {k.name for k in s.keys}:
            return FieldError(msg, s.name, m.group(2))
    m = _SECTION.search(msg)
    if m and m.group(1) in SECTIONS_BY_NAME:
        return FieldError(msg, m.group(1))
    if msg.startswith("layer "):
        return FieldError(msg, "layers")
    return FieldError(msg)
