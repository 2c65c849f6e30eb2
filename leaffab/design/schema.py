"""The design-file schema: every section and key, its type, unit, range and default.

This is the single declaration that the loader validates against, that :func:`dump_design` writes
back, and that the README's design-file reference is generated from (``python -m
leaffab.design.schema``). Defaults are the paper's prototype (DESIGN-NOTES sections 6 and 8).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

REQUIRED = object()
"""Sentinel default of a key that a design must give."""

CREASE_TYPES = ("main", "sub", "boundary")
"""The ``[creases.X]`` sections: main covers the inner and the outer main creases."""

PET_CREASE_TYPES = ("boundary", "main_inner", "main_outer", "sub")
"""Crease roles that may carry a PET stiffener (``[pet].creases``)."""

LAYER_ROLES = ("panel", "adhesive", "hinge", "stiffener")


@dataclass(frozen=True)
class Key:
    """One design-file key.

    ``kind`` is one of ``int``, ``float``, ``str``, ``path``, ``float_pair``, ``str_list``.
    Ranges are inclusive unless the matching ``*_exclusive`` flag is set.
    """

    name: str
    kind: str
    default: Any
    unit: str = ""
    doc: str = ""
    minimum: float | None = None
    maximum: float | None = None
    minimum_exclusive: bool = False
    maximum_exclusive: bool = False
    choices: tuple[str, ...] | None = None


@dataclass(frozen=True)
class Section:
    """One TOML table (``[name]``) or array of tables (``[[name]]`` when ``array``).

    ``replace_whole``: a section the design gives replaces the defaults as a whole, rather than
    key by key (the crease sections, so a design never mixes its own kappa with a default
    kappa_per_width).
    """

    name: str
    doc: str
    keys: tuple[Key, ...]
    required: bool = False
    replace_whole: bool = False
    array: bool = False
    defaults: tuple[dict, ...] = ()

    def key(self, name: str) -> Key:
        for k in self.keys:
            if k.name == name:
                return k
        raise KeyError(name)


def _crease_section(name: str, doc: str, *, kappa, kappa_per_width, rest, rest_doc) -> Section:
    return Section(
        name=f"creases.{name}",
        doc=doc + " Give exactly one of `kappa` and `kappa_per_width`.",
        replace_whole=True,
        keys=(
            Key("kappa", "float", kappa, "N*mm/rad", "torsional stiffness of each such crease", minimum=0.0),
            Key(
                "kappa_per_width",
                "float",
                kappa_per_width,
                "N*mm/rad/mm",
                "stiffness per mm of effective crease width (length, less PET perforation cuts)",
                minimum=0.0,
            ),
            Key("rest_angle_deg", "float", rest, "deg", rest_doc, minimum=-180.0, maximum=180.0),
        ),
    )


ANGLE_NOTE = "fold angle: 0 flat, positive valley, negative mountain"

SECTIONS: tuple[Section, ...] = (
    Section(
        name="design",
        doc="Name and description, used in file labels and the report.",
        keys=(
            Key("name", "str", None, "", "design name; default: the file name without extension"),
            Key("description", "str", "", "", "free text"),
        ),
    ),
    Section(
        name="pattern",
        doc="The leaf-out crease pattern (DESIGN-NOTES section 2). Required.",
        required=True,
        keys=(
            Key("n_cell", "int", REQUIRED, "", "number of Miura-ori cells around the centre", minimum=3, maximum=24),
            Key("L1_mm", "float", REQUIRED, "mm", "inner main crease length OA", minimum=0.0, minimum_exclusive=True),
            Key(
                "L2_mm", "float", REQUIRED, "mm", "sub and boundary crease length", minimum=0.0, minimum_exclusive=True
            ),
            Key(
                "outer_length_mm",
                "float",
                None,
                "mm",
                "outer main crease length AE; default L1_mm",
                minimum=0.0,
                minimum_exclusive=True,
            ),
        ),
    ),
    _crease_section(
        "main",
        "Inner and outer main creases. Default: nylon only, taken as k = 0 (DESIGN-NOTES section 6).",
        kappa=0.0,
        kappa_per_width=None,
        rest=0.0,
        rest_doc=f"rest angle of the inner main crease ({ANGLE_NOTE}); the outer one rests at minus this",
    ),
    _crease_section(
        "sub",
        "Sub creases. Default: nylon only, k = 0.",
        kappa=0.0,
        kappa_per_width=None,
        rest=None,
        rest_doc="rest angle; default: where the Miura vertex puts it at the main rest angle",
    ),
    _crease_section(
        "boundary",
        "Boundary creases between cells. Default: the paper's perforated PET.",
        kappa=None,
        kappa_per_width=0.76,
        rest=-71.8,
        rest_doc=f"rest angle ({ANGLE_NOTE}); the boundary crease is a mountain fold",
    ),
    Section(
        name="pet",
        doc="Perforated PET stiffener strips (DESIGN-NOTES section 6).",
        keys=(
            Key(
                "creases",
                "str_list",
                ("boundary",),
                "",
                "crease roles that carry PET",
                choices=PET_CREASE_TYPES,
            ),
            Key("cut_length_mm", "float", 1.0, "mm", "length c of each perforation cut", minimum=0.0),
            Key(
                "gap_mm",
                "float",
                11.5,
                "mm",
                "bridge length g between cuts (sets the stiffness)",
                minimum=0.0,
                minimum_exclusive=True,
            ),
            Key(
                "clearance_mm", "float", 0.5, "mm", "distance the strip keeps from every other crease", minimum=0.0
            ),
            Key(
                "strip_width_mm",
                "float",
                8.0,
                "mm",
                "width of each PET strip across the crease",
                minimum=0.0,
                minimum_exclusive=True,
            ),
        ),
    ),
    Section(
        name="ball",
        doc="The dropped object (the paper's polyurethane ball).",
        keys=(
            Key("mass_g", "float", 22.3, "g", "ball mass", minimum=0.0, minimum_exclusive=True),
            Key("radius_mm", "float", 35.0, "mm", "ball radius", minimum=0.0, minimum_exclusive=True),
        ),
    ),
    Section(
        name="fabrication",
        doc="Laser cutting (DESIGN-NOTES section 8).",
        keys=(
            Key("kerf_mm", "float", 0.1, "mm", "laser kerf width; contours are offset by half of it", minimum=0.0),
            Key(
                "sheet_mm",
                "float_pair",
                (610.0, 457.0),
                "mm",
                "width, height of the laser bed or sheet",
                minimum=0.0,
                minimum_exclusive=True,
            ),
            Key(
                "fold_margin_deg",
                "float",
                10.0,
                "deg",
                "added to each crease's largest fold angle in the designed motion when sizing gaps",
                minimum=0.0,
                maximum=90.0,
            ),
            Key(
                "adhesive_inset_mm",
                "float",
                0.5,
                "mm",
                "distance adhesive keeps from the paper's free edges and from each crease band",
                minimum=0.0,
            ),
        ),
    ),
    Section(
        name="fabrication.comb",
        doc="Comb (interlocking teeth) along every paper crease.",
        keys=(
            Key("tooth_pitch_mm", "float", 2.0, "mm", "length of one tooth along the crease", minimum=0.0,
                minimum_exclusive=True),
            Key("tooth_depth_mm", "float", 1.5, "mm", "how far a tooth reaches across the crease line",
                minimum=0.0, minimum_exclusive=True),
            Key("side_clearance_mm", "float", 0.2, "mm",
                "cutting clearance at the sides of each tooth and in the gaps of layers outside a fold",
                minimum=0.0, minimum_exclusive=True),
        ),
    ),
    Section(
        name="layers",
        doc="The laminate, bottom to top, as `[[layers]]` tables. Giving any replaces the whole stack.",
        array=True,
        keys=(
            Key("name", "str", REQUIRED, "", "layer name; also the output file stem (not pattern, manifest, "
                "assembly or report)"),
            Key("material", "str", REQUIRED, "", "material, for labels and the manifest"),
            Key("thickness_mm", "float", REQUIRED, "mm", "layer thickness", minimum=0.0, minimum_exclusive=True),
            Key("role", "str", REQUIRED, "", "what the layer does", choices=LAYER_ROLES),
        ),
        defaults=(
            {"name": "paper_bottom", "material": "construction paper", "thickness_mm": 0.5, "role": "panel"},
            {"name": "vhb", "material": "3M VHB adhesive transfer tape", "thickness_mm": 0.05, "role": "adhesive"},
            {"name": "nylon", "material": "nylon film", "thickness_mm": 0.025, "role": "hinge"},
            {"name": "adta", "material": "archival double tack adhesive", "thickness_mm": 0.15, "role": "adhesive"},
            {"name": "paper_top", "material": "construction paper", "thickness_mm": 0.5, "role": "panel"},
            {"name": "pet_adhesive", "material": "3M 9471LE adhesive transfer tape", "thickness_mm": 0.058,
             "role": "adhesive"},
            {"name": "pet", "material": "PET film", "thickness_mm": 0.25, "role": "stiffener"},
        ),
    ),
    Section(
        name="calibration",
        doc="Single-crease cyclic test data that `leaffab build` calibrates the PET creases from "
        "(DESIGN-NOTES section 7). Optional; paths are relative to the design file.",
        keys=(
            Key("data", "path", REQUIRED, "", "CSV export of the cyclic test"),
            Key("width_mm", "float", REQUIRED, "mm", "sample crease width", minimum=0.0, minimum_exclusive=True),
            Key("flap_length_mm", "float", None, "mm", "flap length a of the fixture", minimum=0.0,
                minimum_exclusive=True),
            Key("initial_angle_deg", "float", None, "deg", "fold angle at zero displacement",
                minimum=0.0, maximum=180.0, minimum_exclusive=True, maximum_exclusive=True),
            Key("displacement_col", "str", None, "", "name of the displacement column, if not recognised"),
            Key("force_col", "str", None, "", "name of the force column, if not recognised"),
            Key("cycle_col", "str", None, "", "name of the cycle column, if not recognised"),
            Key("angle_col", "str", None, "", "name of the angle column, if not recognised"),
            Key("moment_col", "str", None, "", "name of the moment column, if not recognised"),
        ),
    ),
)

SECTIONS_BY_NAME: dict[str, Section] = {s.name: s for s in SECTIONS}


def _range_text(k: Key) -> str:
    parts = []
    if k.minimum is not None:
        parts.append(("> " if k.minimum_exclusive else ">= ") + f"{k.minimum:g}")
    if k.maximum is not None:
        parts.append(("< " if k.maximum_exclusive else "<= ") + f"{k.maximum:g}")
    if k.choices:
        parts.append("one of " + ", ".join(f"`{c}`" for c in k.choices))
    return "; ".join(parts)


def _default_text(k: Key) -> str:
    if k.default is REQUIRED:
        return "required"
    if k.default is None:
        return "—"
    if isinstance(k.default, tuple):
        return "[" + ", ".join(repr(v) if isinstance(v, str) else f"{v:g}" for v in k.default) + "]"
    if isinstance(k.default, str):
        return repr(k.default)
    return f"{k.default:g}"


def reference_markdown() -> str:
    """The design-file reference as Markdown tables, one per section (used in the README)."""
    out = []
    for s in SECTIONS:
        head = f"[[{s.name}]]" if s.array else f"[{s.name}]"
        out.append(f"#### `{head}`\n\n{s.doc}\n")
        out.append("| key | type | unit | default | range | meaning |")
        out.append("| --- | --- | --- | --- | --- | --- |")
        for k in s.keys:
            out.append(
                f"| `{k.name}` | {k.kind} | {k.unit or ''} | {_default_text(k)} | {_range_text(k)} | {k.doc} |"
            )
        out.append("")
    return "\n".join(out)


if __name__ == "__main__":
    print(reference_markdown())
