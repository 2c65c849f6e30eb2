"""The design schema (:mod:`leaffab.design.schema`) as JSON, so that the page builds its form from
the same declaration that drives the loader: the two cannot disagree."""

from __future__ import annotations

import math

from leaffab.design.schema import REQUIRED, SECTIONS, Key, Section


def _value(v):
    if v is REQUIRED or v is None:
        return None
    if isinstance(v, tuple):
        return [_value(x) for x in v]
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def key_json(k: Key) -> dict:
    return {
        "name": k.name,
        "kind": k.kind,
        "unit": k.unit,
        "doc": k.doc,
        "required": k.default is REQUIRED,
        "default": _value(k.default),
        "minimum": k.minimum,
        "maximum": k.maximum,
        "minimum_exclusive": k.minimum_exclusive,
        "maximum_exclusive": k.maximum_exclusive,
        "choices": list(k.choices) if k.choices else None,
    }


def section_json(s: Section) -> dict:
    return {
        "name": s.name,
        "doc": s.doc,
        "array": s.array,
        "required": s.required,
        "replace_whole": s.replace_whole,
        "keys": [key_json(k) for k in s.keys],
        "defaults": [dict(d) for d in s.defaults],
    }


def schema_json() -> dict:
    """``{"sections": [...]}`` in the order of the design-file reference (the sections the form edits)."""
    return {"sections": [section_json(s) for s in SECTIONS if s.web]}
