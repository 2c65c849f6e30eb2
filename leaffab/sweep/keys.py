"""Design keys by their dotted names (``pattern.n_cell``, ``pet.gap_mm``,
``fabrication.comb.tooth_pitch_mm``): looking one up in the schema, checking a value against its
type and range, and setting values in a design's TOML table.

The names are those of the design file: the section's table name, a dot, the key. ``[[layers]]``
and ``[calibration]`` are not sweepable: a layer has no name-independent address, and a
calibration is resolved once for the whole sweep (a different test file is a different sweep).
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any

from leaffab.design.schema import SECTIONS, SECTIONS_BY_NAME, Key, Section
from leaffab.errors import LeaffabError

NOT_SWEEPABLE = {"layers": "a [[layers]] entry has no dotted name; sweep a copy of the design per stack instead",
                 "calibration": "the calibration is resolved once for the whole run; give another design or "
                                "--calibration for another test"}

NUMERIC = ("int", "float")


@dataclass(frozen=True)
class DesignKey:
    """One addressable design key: its section, its schema entry and its dotted name."""

    section: Section
    key: Key

    @property
    def name(self) -> str:
        return f"{self.section.name}.{self.key.name}"

    @property
    def numeric(self) -> bool:
        return self.key.kind in NUMERIC


def sweepable_names() -> list[str]:
    """Every dotted key name a sweep or ``design-for --fix`` accepts, in schema order."""
    return [f"{s.name}.{k.name}" for s in SECTIONS if s.name not in NOT_SWEEPABLE for k in s.keys]


def design_key(name: str, *, where: str) -> DesignKey:
    """The key called ``name`` (``section.key``); ``where`` starts the one-line error otherwise."""
    if not isinstance(name, str) or "." not in name:
        raise LeaffabError(f"{where}: {name!r} is not a design key; write it as section.key, e.g. 'pattern.L1_mm'")
    section_name, key_name = name.rsplit(".", 1)
    top = section_name.split(".")[0]
    if top in NOT_SWEEPABLE:
        raise LeaffabError(f"{where}: {name!r} cannot be varied: {NOT_SWEEPABLE[top]}")
    section = SECTIONS_BY_NAME.get(section_name)
    if section is None:
        known = ", ".join(s.name for s in SECTIONS if s.name not in NOT_SWEEPABLE)
        raise LeaffabError(f"{where}: {name!r} is not a design key: no section [{section_name}] (sections: {known})")
    try:
        key = section.key(key_name)
    except KeyError:
        keys = ", ".join(k.name for k in section.keys)
        raise LeaffabError(f"{where}: {name!r} is not a design key: [{section_name}] has no key {key_name!r} "
                           f"(it has: {keys})") from None
    return DesignKey(section, key)


def check_value(dkey: DesignKey, value: Any, *, where: str) -> Any:
    """``value`` checked against the key's type and range (the loader's own check), normalised:
    floats as float, lists as tuples."""
    from leaffab.design.loader import check_number as check  # the one type-and-range check of design values

    if dkey.key.kind == "float" and isinstance(value, int) and not isinstance(value, bool):
        value = float(value)
    try:
        return check(dkey.key, value, "")
    except LeaffabError as exc:  # the loader names the bare key; name the dotted one
        reason = str(exc).strip().removeprefix(f"{dkey.key.name}:").strip()
        raise LeaffabError(f"{where} {dkey.name!r}: {reason}") from None


def toml_value(value: Any) -> Any:
    """A checked value as tomllib would have read it (tuples back to lists)."""
    if isinstance(value, tuple):
        return [toml_value(v) for v in value]
    return value


def with_values(data: dict, values: dict[str, Any]) -> dict:
    """A copy of the design table ``data`` with each ``{dotted name: value}`` set.

    A crease section replaces its defaults as a whole (docs/model.md §5), so one absent from
    ``data`` starts from the schema's defaults; setting ``kappa`` drops ``kappa_per_width`` and the
    other way round, since a crease gives exactly one of them.
    """
    out = copy.deepcopy(data)
    for name, value in values.items():
        section_name, key_name = name.rsplit(".", 1)
        node = out
        for part in section_name.split("."):
            node = node.setdefault(part, {})
        section = SECTIONS_BY_NAME[section_name]
        if section.replace_whole and not node:
            node.update({k.name: toml_value(k.default) for k in section.keys if k.default is not None})
        if section.replace_whole and key_name in ("kappa", "kappa_per_width"):
            node.pop("kappa_per_width" if key_name == "kappa" else "kappa", None)
        node[key_name] = toml_value(value)
    return out


def value_text(value: Any) -> str:
    """A value as the design file writes it, for labels and messages."""
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(value_text(v) for v in value) + "]"
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)
