"""Load, validate and write design files (TOML) against :mod:`leaffab.design.schema`.

Every problem is a :class:`~leaffab.errors.LeaffabError` whose one-line message names the file,
the section and the key.
"""

from __future__ import annotations

import math
import os
import re
import reprlib
import tomllib
from dataclasses import replace
from pathlib import Path
from typing import Any

from leaffab.design.model import (
    BallSpec,
    DynamicsSpec,
    CalibrationSpec,
    CombSpec,
    CreaseSpec,
    Design,
    FabricationSpec,
    LaserSetting,
    LayerSpec,
    PatternSpec,
    PetSpec,
)
from leaffab.design.schema import (
    CREASE_TYPES,
    MAX_LENGTH_RATIO,
    REQUIRED,
    SECTIONS,
    SECTIONS_BY_NAME,
    Key,
    Section,
)
from leaffab.errors import LeaffabError
from leaffab.inputfiles import MAX_DESIGN_BYTES, note_input, read_input

RESERVED_LAYER_NAMES = ("pattern", "manifest", "assembly", "report", "calibration", "prediction")
"""Stems of other ``leaffab build`` outputs (pattern.fold/.svg, manifest.json, assembly.md, report.*,
calibration.json/.svg, prediction.json): a layer's files ``<name>.dxf``/``<name>.svg`` must not
collide with them (compared without case, as on macOS and Windows file systems)."""

MAX_LAYER_NAME = 64
"""Longest layer name in characters: it is a file stem and a label."""

MAX_LAYER_NAME_BYTES = 200
"""Longest layer name in UTF-8 bytes: file systems allow 255 bytes per name, and the name gets a
file ending (``.lbrn2``) and, in coupons, a prefix; 64 letters of four bytes each would be 256."""


def layer_name_problem(name: str) -> str | None:
    """Why ``name`` cannot be a layer name (a file stem and an SVG/DXF layer label), or None.

    Letters and digits of any script, with ``_ - + .`` and single inner spaces, not starting with a
    dot; no control characters, path separators or characters some file system refuses.

    Examples
    --------
    >>> layer_name_problem("paper_top") is None, layer_name_problem(" ")
    (True, 'is empty or only spaces')
    """
    if not name.strip():
        return "is empty or only spaces"
    if name != name.strip():
        return "starts or ends with a space"
    if len(name) > MAX_LAYER_NAME:
        return f"is longer than {MAX_LAYER_NAME} characters"
    if len(name.encode("utf-8", "surrogatepass")) > MAX_LAYER_NAME_BYTES:
        return f"is longer than {MAX_LAYER_NAME_BYTES} bytes in UTF-8, too long for a file name with its ending"
    if name.startswith("."):
        return "starts with a dot (a hidden file)"
    bad = sorted({ch for ch in name if not (ch.isalnum() or ch in "_-+. ")})
    if bad:
        return "has characters that cannot go into a file name: " + " ".join(repr(ch) for ch in bad)
    if name.lower() in RESERVED_LAYER_NAMES:
        return f"is taken by another output file ({', '.join(RESERVED_LAYER_NAMES)} are reserved)"
    return None


def load_design(path: str | Path) -> Design:
    """Read and validate a design file.

    Examples
    --------
    >>> from leaffab.resources import template_path
    >>> d = load_design(template_path("paper-prototype"))
    >>> (d.pattern.n_cell, d.pattern.L1_mm, d.pattern.L2_mm)
    (5, 70.0, 30.0)
    """
    p = Path(path)
    return design_from_dict(parse_toml(read_input(p, what="design file", max_bytes=MAX_DESIGN_BYTES), where=str(p)),
                            source=p)


def parse_toml(raw: bytes, *, where: str) -> dict[str, Any]:
    """The TOML table of a design file's bytes; ``where`` names the file in errors."""
    try:
        # utf-8-sig: Windows editors save UTF-8 with a byte-order mark, which TOML itself does not allow.
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise LeaffabError(f"{where}: not a TOML file (not UTF-8 text)") from None
    depth = _nesting(text)
    if depth > MAX_NESTING:
        raise LeaffabError(f"{where}: not a design file: arrays or tables nested {depth:,} deep (a design nests at "
                           f"most 3; the limit is {MAX_NESTING})")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise LeaffabError(f"{where}: not a valid TOML file: {exc}") from None
    except (ValueError, RecursionError) as exc:  # an integer of more than 4,300 digits, a nesting tomllib cannot hold
        raise LeaffabError(f"{where}: not a valid TOML file: {str(exc)[:120]}") from None


MAX_NESTING = 32
"""Deepest nesting of arrays and inline tables a design file may have (a design nests at most 3)."""

_OPENERS = re.compile(r'"""[\s\S]*?"""|\'\'\'[\s\S]*?\'\'\'|[\[\]{}]|"(?:[^"\\\n]|\\.)*"|\'[^\'\n]*\'|#[^\n]*')


def _nesting(text: str) -> int:
    """Deepest nesting of ``[`` and ``{`` outside strings and comments (a bound tomllib's recursion
    would meet first); linear, and cheap for a 1 MB file."""
    if text.count("[") + text.count("{") <= MAX_NESTING:
        return 0
    depth = deepest = 0
    for m in _OPENERS.finditer(text):
        ch = m.group(0)
        if ch in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif ch in "]}":
            depth = max(0, depth - 1)
    return deepest


def _where(source: Path | None) -> str:
    return str(source) if source is not None else "<design>"


_SHOW = reprlib.Repr()
_SHOW.maxlevel, _SHOW.maxstring, _SHOW.maxother, _SHOW.maxlist, _SHOW.maxdict = 2, 40, 40, 4, 4


def show(value: Any) -> str:
    """A value as a message shows it: short, whatever its size or nesting (no 400-digit integer, no
    200,000-character name, no 2,000 nested lists in a one-line error)."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10 ** 18:
        return f"an integer of {len(str(abs(value))) if abs(value) < 10 ** 4000 else 'over 4,000'} digits"
    if isinstance(value, float):
        return repr(value)  # all the digits: "got 10" is not printed for 10.000001
    if isinstance(value, str) and len(value) > 40:
        return f"{value[:20]!r}... ({len(value):,} characters)"
    try:
        return _SHOW.repr(value)
    except RecursionError:
        return "a value nested too deeply"


def check_number(key: Key, value: Any, where: str) -> float | int:
    """``value`` checked against ``key``'s type and range (the one declaration the loader, the web
    form and the command-line flags share); a LeaffabError ``<where> <key>: ...`` otherwise."""
    return _check_value(key, value, where)


def _number(v: Any, kind: str) -> float | int | None:
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return None
    if kind == "int":
        return v if isinstance(v, int) else None
    if isinstance(v, int):
        try:
            v = float(v)  # an integer beyond float's range is not a finite number
        except OverflowError:
            return None
    if not math.isfinite(v):
        return None
    return float(v)


def _check_value(key: Key, value: Any, where: str) -> Any:
    """Type- and range-check one value; returns it normalised (floats as float, lists as tuples)."""

    def fail(msg: str) -> LeaffabError:
        return LeaffabError(f"{where} {key.name}: {msg}")

    if key.kind in ("int", "float"):
        v = _number(value, key.kind)
        if v is None:
            expected = "an integer" if key.kind == "int" else "a finite number"
            raise fail(f"expected {expected}{' in ' + key.unit if key.unit else ''}, got {show(value)}")
        _check_range(key, v, fail)
        return v
    if key.kind == "float_pair":
        if not isinstance(value, list) or len(value) != 2:
            raise fail(f"expected a list of two numbers in {key.unit}, got {show(value)}")
        out = []
        for item in value:
            v = _number(item, "float")
            if v is None:
                raise fail(f"expected a list of two numbers in {key.unit}, got {show(value)}")
            _check_range(key, v, fail)
            out.append(v)
        return tuple(out)
    if key.kind in ("str", "path"):
        if not isinstance(value, str):
            raise fail(f"expected a string, got {show(value)}")
        if key.choices and value not in key.choices:
            raise fail(f"{show(value)} is not one of {', '.join(key.choices)}")
        if key.kind == "path" and not value.strip():
            raise fail("expected a file path, got an empty string")
        size = len(value.encode("utf-8", "surrogatepass")) if key.kind == "path" else len(value)
        if key.max_length is not None and size > key.max_length:
            raise fail(f"{show(value)} is longer than {key.max_length:,} "
                       f"{'bytes' if key.kind == 'path' else 'characters'}, the limit")
        bad = _unwritable_characters(value, allow="" if key.name in LINE_KEYS else "\t\n")
        if bad:
            raise fail(f"{show(value)} has characters that cannot go into the output files (SVG, DXF, JSON): {bad}")
        return value
    if key.kind == "str_list":
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise fail(f"expected a list of strings, got {show(value)}")
        for v in value:
            if key.choices and v not in key.choices:
                raise fail(f"{show(v)} is not one of {', '.join(key.choices)}")
        if len(set(value)) != len(value):
            raise fail(f"lists an entry twice: {show(value)}")
        return tuple(value)
    raise AssertionError(f"unknown key kind {key.kind}")


LINE_KEYS = ("name", "material")
"""String keys that label files and layers: one line, no tab."""


def _unwritable_characters(text: str, *, allow: str) -> str:
    """The characters of ``text`` that XML 1.0 cannot hold even escaped (control characters,
    noncharacters such as U+FFFE) or that would break a DXF group value (line breaks), except
    those in ``allow``; as a readable list, empty when there are none."""
    import unicodedata

    bad = sorted({ch for ch in text if ch not in allow and unicodedata.category(ch) in ("Cc", "Cs", "Cn", "Co")
                  or ch in "\u2028\u2029" and ch not in allow})
    return " ".join(f"U+{ord(ch):04X}" for ch in bad)


def _check_range(key: Key, v: float, fail) -> None:
    unit = f" {key.unit}" if key.unit else ""
    if key.minimum is not None:
        if v < key.minimum or (key.minimum_exclusive and v == key.minimum):
            op = ">" if key.minimum_exclusive else ">="
            raise fail(f"must be {op} {key.minimum:g}{unit}, got {show(v)}")
    if key.maximum is not None:
        if v > key.maximum or (key.maximum_exclusive and v == key.maximum):
            op = "<" if key.maximum_exclusive else "<="
            raise fail(f"must be {op} {key.maximum:g}{unit}, got {show(v)}")


def _read_table(section: Section, table: Any, where: str, *, use_defaults: bool) -> dict[str, Any]:
    if not isinstance(table, dict):
        raise LeaffabError(f"{where}: expected a table, got {table!r}")
    known = {k.name for k in section.keys}
    for name in table:
        if name not in known and not (isinstance(table[name], dict) and f"{section.name}.{name}" in SECTIONS_BY_NAME):
            raise LeaffabError(
                f"{where}: unknown key {name!r} (expected one of: {', '.join(sorted(known))})"
            )
    out: dict[str, Any] = {}
    for k in section.keys:
        if k.name in table:
            out[k.name] = _check_value(k, table[k.name], where)
        elif k.default is REQUIRED:
            raise LeaffabError(f"{where}: missing required key {k.name!r}")
        else:
            out[k.name] = k.default if use_defaults else None
    return out


def _defaults(section: Section) -> dict[str, Any]:
    return {k.name: k.default for k in section.keys}


def _lookup(data: dict, dotted: str) -> Any:
    node: Any = data
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node


def _check_unknown_sections(data: dict, where: str) -> None:
    top = {name.split(".")[0] for name in SECTIONS_BY_NAME}
    for name, value in data.items():
        if name not in top:
            raise LeaffabError(f"{where}: unknown section [{name}] (expected one of: {', '.join(sorted(top))})")
        if name == "creases":
            if not isinstance(value, dict):
                raise LeaffabError(f"{where}: [creases] must hold the tables [creases.main], [creases.sub], [creases.boundary]")
            for sub in value:
                if sub not in CREASE_TYPES:
                    raise LeaffabError(
                        f"{where}: unknown section [creases.{sub}] (expected one of: "
                        + ", ".join(f"creases.{c}" for c in CREASE_TYPES) + ")"
                    )


def _crease(section: Section, table: Any, where: str) -> CreaseSpec:
    if table is None:
        vals = _defaults(section)
    else:
        vals = _read_table(section, table, where, use_defaults=False)
        n_given = sum(vals[k] is not None for k in ("kappa", "kappa_per_width"))
        if n_given != 1:
            raise LeaffabError(
                f"{where}: give exactly one of 'kappa' (N*mm/rad) and 'kappa_per_width' (N*mm/rad/mm)"
                + (", not both" if n_given == 2 else "")
            )
        if vals["rest_angle_deg"] is None and section.name != "creases.sub":
            raise LeaffabError(f"{where}: missing required key 'rest_angle_deg'")
    return CreaseSpec(vals["kappa"], vals["kappa_per_width"], vals["rest_angle_deg"])


def _check_proportions(p: PatternSpec, where: str) -> None:
    lengths = {"L1_mm": p.L1_mm, "L2_mm": p.L2_mm, "outer_length_mm": p.outer_length_mm}
    (lo_name, lo), (hi_name, hi) = min(lengths.items(), key=lambda kv: kv[1]), max(lengths.items(), key=lambda kv: kv[1])
    if hi > MAX_LENGTH_RATIO * lo:
        raise LeaffabError(f"{where} {lo_name}: {lo:g} mm is more than {MAX_LENGTH_RATIO:g} times shorter than "
                           f"{hi_name} {hi:g} mm; the panels between them would degenerate to slivers")


def design_from_dict(data: dict, *, source: Path | None = None) -> Design:
    """Validate a parsed design (as :func:`tomllib.loads` returns it) and build a :class:`Design`.

    Relative paths (``[calibration].data``) are resolved against ``source``'s folder, or the
    working directory when ``source`` is None.
    """
    where = _where(source)
    _check_unknown_sections(data, where)

    def table(name: str) -> tuple[Section, Any, str]:
        s = SECTIONS_BY_NAME[name]
        return s, _lookup(data, name), f"{where}: [{name}]"

    s, t, w = table("pattern")
    if t is None:
        raise LeaffabError(f"{where}: missing required section [pattern]")
    pv = _read_table(s, t, w, use_defaults=True)
    pattern = PatternSpec(pv["n_cell"], pv["L1_mm"], pv["L2_mm"], pv["outer_length_mm"] or pv["L1_mm"])
    _check_proportions(pattern, w)

    def simple(name: str) -> dict[str, Any]:
        s, t, w = table(name)
        return _defaults(s) if t is None else _read_table(s, t, w, use_defaults=True)

    meta = simple("design")
    creases = {}
    for c in CREASE_TYPES:
        s, t, w = table(f"creases.{c}")
        creases[c] = _crease(s, t, w)

    pet = PetSpec(**simple("pet"))
    ball = BallSpec(**simple("ball"))
    fab = simple("fabrication")
    comb = CombSpec(**simple("fabrication.comb"))
    fabrication = FabricationSpec(fab["kerf_mm"], fab["sheet_mm"], fab["fold_margin_deg"], comb,
                                  adhesive_inset_mm=fab["adhesive_inset_mm"], pin_diameter_mm=fab["pin_diameter_mm"],
                                  pin_clearance_mm=fab["pin_clearance_mm"], pin_height_mm=fab["pin_height_mm"],
                                  head_clearance_mm=fab["head_clearance_mm"])

    s = SECTIONS_BY_NAME["layers"]
    raw_layers = data.get("layers")
    if raw_layers is None:
        layers = tuple(LayerSpec(**d) for d in s.defaults)
    else:
        if not isinstance(raw_layers, list) or not raw_layers:
            raise LeaffabError(f"{where}: [[layers]] must be a non-empty array of tables")
        layers = tuple(
            LayerSpec(**_read_table(s, t, f"{where}: [[layers]] #{i + 1}", use_defaults=True))
            for i, t in enumerate(raw_layers)
        )
        names = [layer.name.lower() for layer in layers]
        for i, layer in enumerate(layers):
            problem = layer_name_problem(layer.name)
            if problem:
                raise LeaffabError(f"{where}: [[layers]] #{i + 1} name {show(layer.name)} {problem}")
            if names.count(layer.name.lower()) > 1:
                raise LeaffabError(f"{where}: [[layers]] name {layer.name!r} is used twice (names are compared "
                                   "without case, like file names on macOS and Windows)")

    dynamics = DynamicsSpec(**simple("dynamics"))
    if dynamics.drops_fit is not None:
        if not dynamics.drops_fit.strip():
            raise LeaffabError(f"{where}: [dynamics] drops_fit: expected a file path, got an empty string")
        fit_path = Path(dynamics.drops_fit)
        base = source.parent if source is not None else Path.cwd()
        dynamics = replace(dynamics, drops_fit=fit_path if fit_path.is_absolute() else (base / fit_path).resolve())
    laser = _laser_settings(data.get("laser"), where)

    calibration = None
    s, t, w = table("calibration")
    if t is not None:
        cv = _read_table(s, t, w, use_defaults=True)
        base = source.parent if source is not None else Path.cwd()
        cv["data"] = Path(os.path.realpath(base / cv["data"])) if not Path(cv["data"]).is_absolute() else Path(cv["data"])
        note_input(cv["data"])  # no output of the run may overwrite it, whether or not the command reads it
        calibration = CalibrationSpec(**cv)

    name = meta["name"] or (source.stem if source is not None else "design")
    return Design(
        name=name,
        description=meta["description"],
        pattern=pattern,
        creases=creases,
        pet=pet,
        ball=ball,
        fabrication=fabrication,
        layers=layers,
        calibration=calibration,
        source=source,
        dynamics=dynamics,
        laser=laser,
    )


def _laser_settings(raw, where: str) -> tuple[LaserSetting, ...]:
    """The design's own ``[[laser]]`` entries (each replaces the default of its material and kind;
    :meth:`Design.laser_setting` fills in the rest). A material and kind given twice is an error."""
    if raw is None:
        return ()
    if not isinstance(raw, list):
        raise LeaffabError(f"{where}: [[laser]] must be an array of tables")
    s = SECTIONS_BY_NAME["laser"]
    out = [LaserSetting(**_read_table(s, t, f"{where}: [[laser]] #{i + 1}", use_defaults=True))
           for i, t in enumerate(raw)]
    seen = set()
    for i, e in enumerate(out):
        if (e.material, e.kind) in seen:
            raise LeaffabError(f"{where}: [[laser]] #{i + 1}: material {e.material!r} kind {e.kind!r} is given twice")
        seen.add((e.material, e.kind))
    return tuple(out)


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, (str, Path)):
        s = str(v).replace("\\", "\\\\").replace('"', '\\"')
        return f'"{s}"'
    if isinstance(v, (tuple, list)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    raise TypeError(type(v))


def dump_design(design: Design, *, relative_to: Path | None = None) -> str:
    """The design as a complete TOML file that :func:`load_design` reads back to an equal design.

    Every value is written out, defaults included, so the file documents exactly what was used.
    A calibration data path is written absolute, or relative to the folder ``relative_to`` when
    given (where the dump will lie beside the design file), so that a report embedding the dump does
    not name the folder the build ran in.
    """
    lines = [f"# leaffab design {design.name!r}, written by leaffab", ""]

    def emit(header: str, values: dict[str, Any]) -> None:
        lines.append(header)
        for k, v in values.items():
            if v is not None:
                lines.append(f"{k} = {_toml_value(v)}")
        lines.append("")

    emit("[design]", {"name": design.name, "description": design.description})
    p = design.pattern
    emit("[pattern]", {"n_cell": p.n_cell, "L1_mm": p.L1_mm, "L2_mm": p.L2_mm, "outer_length_mm": p.outer_length_mm})
    for c in CREASE_TYPES:
        cs = design.creases[c]
        emit(f"[creases.{c}]", {"kappa": cs.kappa, "kappa_per_width": cs.kappa_per_width, "rest_angle_deg": cs.rest_angle_deg})
    pet = design.pet
    emit("[pet]", {"creases": list(pet.creases), "cut_length_mm": pet.cut_length_mm, "gap_mm": pet.gap_mm,
                   "clearance_mm": pet.clearance_mm, "strip_width_mm": pet.strip_width_mm,
                   "bond_peel_N_per_mm": pet.bond_peel_N_per_mm})
    emit("[ball]", {key.name: getattr(design.ball, key.name) for key in SECTIONS_BY_NAME["ball"].keys})
    dyn = {key.name: getattr(design.dynamics, key.name) for key in SECTIONS_BY_NAME["dynamics"].keys}
    if dyn.get("drops_fit") is not None and relative_to is not None and Path(dyn["drops_fit"]).is_absolute():
        dyn["drops_fit"] = Path(os.path.relpath(dyn["drops_fit"], Path(relative_to).resolve())).as_posix()
    emit("[dynamics]", dyn)
    f = design.fabrication
    emit("[fabrication]", {"kerf_mm": f.kerf_mm, "sheet_mm": list(f.sheet_mm), "fold_margin_deg": f.fold_margin_deg,
                           "adhesive_inset_mm": f.adhesive_inset_mm, "pin_diameter_mm": f.pin_diameter_mm,
                           "pin_clearance_mm": f.pin_clearance_mm, "pin_height_mm": f.pin_height_mm,
                           "head_clearance_mm": f.head_clearance_mm})
    emit("[fabrication.comb]", {"tooth_pitch_mm": f.comb.tooth_pitch_mm, "tooth_depth_mm": f.comb.tooth_depth_mm,
                                "side_clearance_mm": f.comb.side_clearance_mm})
    for layer in design.layers:
        emit("[[layers]]", {"name": layer.name, "material": layer.material, "thickness_mm": layer.thickness_mm,
                            "role": layer.role, "density_kg_m3": layer.density_kg_m3})
    for entry in design.laser:
        emit("[[laser]]", {"material": entry.material, "kind": entry.kind, "speed_mm_s": entry.speed_mm_s,
                           "power_pct": entry.power_pct, "passes": entry.passes})
    if design.calibration is not None:
        cal = design.calibration
        values = {key.name: getattr(cal, key.name) for key in SECTIONS_BY_NAME["calibration"].keys}
        if relative_to is not None and Path(values["data"]).is_absolute():
            values["data"] = Path(os.path.relpath(values["data"], Path(relative_to).resolve())).as_posix()
        emit("[calibration]", values)
    return "\n".join(lines).rstrip() + "\n"


def with_pet_gap(design: Design, gap_mm: float) -> Design:
    """A copy of ``design`` with another PET bridge length (used by tuning)."""
    return replace(design, pet=replace(design.pet, gap_mm=float(gap_mm)))


__all__ = ["SECTIONS", "design_from_dict", "dump_design", "load_design", "with_pet_gap"]
