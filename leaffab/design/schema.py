"""The design-file schema: every section and key, its type, unit, range and default.

This is the single declaration that the loader validates against, that :func:`dump_design` writes
back, and that the README's design-file reference is generated from (``python -m
leaffab.design.schema``). Defaults are the paper's prototype (docs/model.md §6 and §8).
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

CUT_KINDS = ("through", "kiss", "liner", "engrave")
"""How deep a laser layer cuts (docs/model.md §8): through the sheet, a kiss cut through an
adhesive (and the liner on the laser's side) that leaves the liner under it whole, through a liner
only, or a score line on the surface."""

MIN_LENGTH_MM = 1e-3
"""Shortest crease a design may give (1 micrometre): below it the geometry's 1 nm grid and the
squared lengths lose the pattern."""

MIN_FEATURE_MM = 1e-3
"""Smallest non-zero size of any feature (a strip, a tooth, a bridge, a layer): 1 micrometre."""

MAX_LENGTH_MM = 1e6
"""Longest crease a design may give (1 km): beyond it squared lengths overflow the geometry."""

MAX_LENGTH_RATIO = 1e3
"""Largest ratio of two crease lengths of one pattern: beyond it the panels between them are
slivers (a 1000:1 panel is no longer a panel), and the geometry degenerates long before 1e6:1."""

MAX_KAPPA = 1e6
"""Largest crease stiffness, N*mm/rad or N*mm/rad per mm of width: a steel hinge is about 1e4;
at 1e308 the energies overflow to inf."""

MAX_NAME_CHARS = 100
"""Longest design or material name: both label every cut sheet, and the label of a 100-character
design name and material with a 64-character layer name still fits the default 610 x 457 mm bed in
every cut format (checked by writing it; at 255 characters the label needs a 766 mm sheet)."""

MAX_TEXT_CHARS = 10_000
"""Longest free text (a design's description, shown in the report)."""

MAX_COLUMN_NAME_CHARS = 255
"""Longest column name a design may give (``[calibration] *_col``): longer than any header cell the
readers accept is no column of a test export."""

MAX_PATH_BYTES = 4096
"""Longest path a design may name (PATH_MAX of Linux; no file system takes a longer one)."""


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
    max_length: int | None = None  # characters of a str key (bytes in UTF-8 for a path)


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
    web: bool = True
    """Whether the web page's form edits this section (the page has a row editor for ``[[layers]]``
    only; a design's other arrays keep the values it was loaded with)."""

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
            Key("kappa", "float", kappa, "N*mm/rad", "torsional stiffness of each such crease", minimum=0.0,
                maximum=MAX_KAPPA),
            Key(
                "kappa_per_width",
                "float",
                kappa_per_width,
                "N*mm/rad/mm",
                "stiffness per mm of effective crease width (length, less PET perforation cuts)",
                minimum=0.0,
                maximum=MAX_KAPPA,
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
            Key("name", "str", None, "", "design name; default: the file name without extension",
                max_length=MAX_NAME_CHARS),
            Key("description", "str", "", "", "free text", max_length=MAX_TEXT_CHARS),
        ),
    ),
    Section(
        name="pattern",
        doc="The leaf-out crease pattern (docs/model.md §2). Required.",
        required=True,
        keys=(
            Key("n_cell", "int", REQUIRED, "", "number of Miura-ori cells around the centre", minimum=3, maximum=24),
            Key("L1_mm", "float", REQUIRED, "mm", "inner main crease length OA", minimum=MIN_LENGTH_MM,
                maximum=MAX_LENGTH_MM),
            Key("L2_mm", "float", REQUIRED, "mm", "sub and boundary crease length", minimum=MIN_LENGTH_MM,
                maximum=MAX_LENGTH_MM),
            Key(
                "outer_length_mm",
                "float",
                None,
                "mm",
                "outer main crease length AE; default L1_mm",
                minimum=MIN_LENGTH_MM,
                maximum=MAX_LENGTH_MM,
            ),
        ),
    ),
    _crease_section(
        "main",
        "Inner and outer main creases. Default: nylon only, taken as k = 0 (docs/model.md §6).",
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
        doc="Perforated PET stiffener strips (docs/model.md §6).",
        keys=(
            Key(
                "creases",
                "str_list",
                ("boundary",),
                "",
                "crease roles that carry PET",
                choices=PET_CREASE_TYPES,
            ),
            Key("cut_length_mm", "float", 1.0, "mm", "length c of each perforation cut", minimum=0.0,
                maximum=MAX_LENGTH_MM),
            Key(
                "gap_mm",
                "float",
                11.5,
                "mm",
                "bridge length g between cuts (sets the stiffness)",
                minimum=MIN_FEATURE_MM,
                maximum=MAX_LENGTH_MM,
            ),
            Key(
                "clearance_mm", "float", 0.5, "mm", "distance the strip keeps from every other crease", minimum=0.0,
                maximum=MAX_LENGTH_MM,
            ),
            Key(
                "strip_width_mm",
                "float",
                8.0,
                "mm",
                "width of each PET strip across the crease",
                minimum=MIN_FEATURE_MM,
                maximum=MAX_LENGTH_MM,
            ),
            Key("bond_peel_N_per_mm", "float", 0.5, "N/mm",
                "90 deg peel strength of the PET's own adhesive (to PET and to the paper, the weaker), per mm of "
                "peel front, against which each strip's bond is checked at its largest fold (docs/model.md §8); "
                "the default is a GUESS: enter the value of your tape's data sheet", minimum=0.0,
                minimum_exclusive=True, maximum=1e4),
        ),
    ),
    Section(
        name="ball",
        doc="The dropped object (the paper's polyurethane ball).",
        keys=(
            Key("mass_g", "float", 22.3, "g", "ball mass", minimum=1e-3, maximum=1e6),
            Key("radius_mm", "float", 35.0, "mm", "ball radius", minimum=MIN_FEATURE_MM, maximum=MAX_LENGTH_MM),
            Key("restitution", "float", 0.5, "",
                "coefficient of restitution of the ball on a rigid flat at `restitution_speed_m_s` (Hunt-Crossley "
                "damping, docs/model.md §9); the default is a GUESS for a polyurethane foam ball (range 0.3-0.7)",
                minimum=0.0, maximum=1.0),
            Key("restitution_speed_m_s", "float", 2.5, "m/s", "impact speed at which `restitution` holds (at least "
                "0.01 m/s, far below any drop's impact: Hunt-Crossley damping grows as this speed falls, and at 1e-9 m/s it "
                "is too stiff for a drop to be integrated; docs/model.md §9)",
                minimum=0.01, maximum=100.0),
            Key("modulus_MPa", "float", 0.482, "MPa",
                "Young's modulus of the ball (Hertz contact, docs/model.md §9); default: the paper's 124 kg/m^3 "
                "polyurethane foam by Gibson & Ashby's open-cell scaling (range 0.15-1.5)",
                minimum=1e-6, maximum=1e6),
            Key("poisson_ratio", "float", 0.33, "", "Poisson's ratio of the ball (about 1/3 for open-cell foam)",
                minimum=0.0, maximum=0.5, maximum_exclusive=True),
        ),
    ),
    Section(
        name="dynamics",
        doc="Losses and the plate of the drop simulation (`leaffab drop`, `leaffab window`; docs/model.md §9 and "
            "the README's drop model).",
        keys=(
            Key("loss_factor", "float", None, "",
                "crease loss factor eta = (W_load - W_unload) / (W_load + W_unload) of a cycle; default: the "
                "value `calibrate` fitted (CAL.json `loss_factor`), else 0.1 (a GUESS)", minimum=0.0,
                maximum=1.0, maximum_exclusive=True),
            Key("plate_friction", "float", 0.3, "",
                "Coulomb friction of the leaf's tips on the plate (paper on aluminium; range 0.1-0.5)",
                minimum=0.0, maximum=2.0),
            Key("plate_restitution", "float", 0.3, "",
                "restitution of the leaf meeting the plate (O at the flat passage) at `plate_restitution_speed_m_s`; "
                "a GUESS (range 0-0.6)", minimum=0.0, maximum=1.0),
            Key("plate_restitution_speed_m_s", "float", 1.0, "m/s", "impact speed at which `plate_restitution` holds "
                "(at least 0.01 m/s, as `[ball] restitution_speed_m_s`)",
                minimum=0.01, maximum=100.0),
            Key("drops_fit", "str", None, "",
                "FIT.json of `leaffab drops fit` whose fitted values `window`, `predict`, `tune`, `build`, `report`, "
                "`sweep` and `design-for` use in place of the keys they name (docs/model.md §10); relative to the "
                "design file",
                max_length=MAX_PATH_BYTES),
        ),
    ),
    Section(
        name="fabrication",
        doc="Laser cutting (docs/model.md §8).",
        keys=(
            Key("kerf_mm", "float", 0.1, "mm", "laser kerf width; contours are offset by half of it (0, or >= 0.001)",
                minimum=0.0, maximum=MAX_LENGTH_MM),
            Key(
                "sheet_mm",
                "float_pair",
                (610.0, 457.0),
                "mm",
                "width, height of the laser bed or sheet",
                minimum=MIN_FEATURE_MM,
                maximum=MAX_LENGTH_MM,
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
                minimum=0.0, maximum=MAX_LENGTH_MM,
            ),
            Key("pin_diameter_mm", "float", 3.0, "mm", "diameter of the registration pins of the pin jig",
                minimum=MIN_FEATURE_MM, maximum=MAX_LENGTH_MM),
            Key("pin_clearance_mm", "float", 0.1, "mm",
                "registration hole diameter less pin diameter: a sheet slides onto the pins and shifts at most "
                "half of it, well inside the comb's side clearance", minimum=0.0, maximum=MAX_LENGTH_MM),
            Key("pin_height_mm", "float", 3.0, "mm",
                "how far the removable pins stand above the base board: more than the whole stack, less than the "
                "head clearance over the lowest sheet cut with the pins in; the default is a 6 mm long dowel pin "
                "through a 3 mm board (a GUESS for your pins)", minimum=MIN_FEATURE_MM, maximum=MAX_LENGTH_MM),
            Key("head_clearance_mm", "float", 5.0, "mm",
                "gap between the focused sheet and the lowest part of the laser head (nozzle, air-assist cone); "
                "the default is a GUESS: measure it on your machine", minimum=MIN_FEATURE_MM, maximum=MAX_LENGTH_MM),
        ),
    ),
    Section(
        name="fabrication.comb",
        doc="Comb (interlocking teeth) along every paper crease.",
        keys=(
            Key("tooth_pitch_mm", "float", 2.0, "mm", "length of one tooth along the crease", minimum=MIN_FEATURE_MM,
                maximum=MAX_LENGTH_MM),
            Key("tooth_depth_mm", "float", 1.5, "mm", "how far a tooth reaches across the crease line",
                minimum=MIN_FEATURE_MM, maximum=MAX_LENGTH_MM),
            Key("side_clearance_mm", "float", 0.2, "mm",
                "cutting clearance at the sides of each tooth and in the gaps of layers outside a fold",
                minimum=MIN_FEATURE_MM, maximum=MAX_LENGTH_MM),
        ),
    ),
    Section(
        name="layers",
        doc="The laminate, bottom to top, as `[[layers]]` tables. Giving any replaces the whole stack.",
        array=True,
        keys=(
            Key("name", "str", REQUIRED, "", "layer name; also the output file stem: letters, digits, `_ - + .` "
                "and inner spaces, at most 64 characters, not starting with a dot, unique without case, not "
                "pattern, manifest, assembly, report, calibration or prediction"),
            Key("material", "str", REQUIRED, "", "material, for labels and the manifest", max_length=MAX_NAME_CHARS),
            Key("thickness_mm", "float", REQUIRED, "mm", "layer thickness", minimum=MIN_FEATURE_MM,
                maximum=MAX_LENGTH_MM),
            Key("role", "str", REQUIRED, "", "what the layer does", choices=LAYER_ROLES),
            Key("density_kg_m3", "float", None, "kg/m^3", "material density, for the leaf's mass in `leaffab drop`; "
                "default: by material name (README, drop model: paper 780, nylon 1140, PET 1380, adhesive 1000)",
                minimum=0.0, minimum_exclusive=True, maximum=1e5),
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
        name="laser",
        doc="Laser settings per material and cut kind, written into the LightBurn files' layers (docs/model.md "
        "§8). Starting points to test on the test squares (assembly.md), not settings: the defaults are "
        "GUESSES for a 40 to 60 W CO2 laser. An entry replaces the default of its material and kind; material "
        "`*` is the fallback for any material.",
        array=True,
        web=False,
        keys=(
            Key("material", "str", REQUIRED, "", "the layer material it is for (as in `[[layers]]`), or `*` for any"),
            Key("kind", "str", REQUIRED, "", "the cut kind", choices=CUT_KINDS),
            Key("speed_mm_s", "float", REQUIRED, "mm/s", "head speed", minimum=0.0, minimum_exclusive=True,
                maximum=1e4),
            Key("power_pct", "float", REQUIRED, "%", "laser power", minimum=0.0, minimum_exclusive=True,
                maximum=100.0),
            Key("passes", "int", 1, "", "passes", minimum=1, maximum=100),
        ),
        defaults=(
            {"material": "construction paper", "kind": "through", "speed_mm_s": 25.0, "power_pct": 35.0, "passes": 1},
            {"material": "construction paper", "kind": "engrave", "speed_mm_s": 150.0, "power_pct": 8.0, "passes": 1},
            {"material": "3M VHB adhesive transfer tape", "kind": "through", "speed_mm_s": 30.0, "power_pct": 30.0,
             "passes": 1},
            {"material": "3M VHB adhesive transfer tape", "kind": "kiss", "speed_mm_s": 100.0, "power_pct": 10.0,
             "passes": 1},
            {"material": "nylon film", "kind": "through", "speed_mm_s": 60.0, "power_pct": 15.0, "passes": 1},
            {"material": "archival double tack adhesive", "kind": "through", "speed_mm_s": 25.0, "power_pct": 35.0,
             "passes": 1},
            {"material": "archival double tack adhesive", "kind": "kiss", "speed_mm_s": 60.0, "power_pct": 15.0,
             "passes": 1},
            {"material": "archival double tack adhesive", "kind": "liner", "speed_mm_s": 120.0, "power_pct": 8.0,
             "passes": 1},
            {"material": "3M 9471LE adhesive transfer tape", "kind": "through", "speed_mm_s": 30.0, "power_pct": 30.0,
             "passes": 1},
            {"material": "3M 9471LE adhesive transfer tape", "kind": "kiss", "speed_mm_s": 100.0, "power_pct": 10.0,
             "passes": 1},
            {"material": "PET film", "kind": "through", "speed_mm_s": 10.0, "power_pct": 45.0, "passes": 1},
            {"material": "*", "kind": "through", "speed_mm_s": 20.0, "power_pct": 40.0, "passes": 1},
            {"material": "*", "kind": "kiss", "speed_mm_s": 80.0, "power_pct": 12.0, "passes": 1},
            {"material": "*", "kind": "liner", "speed_mm_s": 120.0, "power_pct": 8.0, "passes": 1},
            {"material": "*", "kind": "engrave", "speed_mm_s": 150.0, "power_pct": 8.0, "passes": 1},
        ),
    ),
    Section(
        name="calibration",
        doc="Single-crease cyclic test data that `leaffab build` calibrates the PET creases from "
        "(docs/model.md §7). Optional; paths are relative to the design file.",
        keys=(
            Key("data", "path", REQUIRED, "", "CSV export of the cyclic test", max_length=MAX_PATH_BYTES),
            Key("width_mm", "float", REQUIRED, "mm", "effective crease width w_eff of the tested sample, the width "
                "`leaffab calibrate --width` takes (docs/model.md §7): for a `leaffab coupon` coupon the "
                "`calibration_width_mm` of its manifest, for an unperforated sample its full width",
                minimum=0.0, minimum_exclusive=True, maximum=MAX_LENGTH_MM),
            Key("flap_length_mm", "float", None, "mm", "flap length a of the fixture", minimum=0.0,
                minimum_exclusive=True, maximum=MAX_LENGTH_MM),
            Key("initial_angle_deg", "float", None, "deg", "fold angle at zero displacement",
                minimum=0.0, maximum=180.0, minimum_exclusive=True, maximum_exclusive=True),
            Key("displacement_col", "str", None, "", "name of the displacement column, if not recognised",
                max_length=MAX_COLUMN_NAME_CHARS),
            Key("force_col", "str", None, "", "name of the force column, if not recognised",
                max_length=MAX_COLUMN_NAME_CHARS),
            Key("cycle_col", "str", None, "", "name of the cycle column, if not recognised",
                max_length=MAX_COLUMN_NAME_CHARS),
            Key("angle_col", "str", None, "", "name of the angle column, if not recognised",
                max_length=MAX_COLUMN_NAME_CHARS),
            Key("moment_col", "str", None, "", "name of the moment column, if not recognised",
                max_length=MAX_COLUMN_NAME_CHARS),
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
    if k.max_length:
        parts.append(f"at most {k.max_length:,} {'bytes' if k.kind == 'path' else 'characters'}")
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


def default_text(k: Key) -> str:
    """The default of ``k`` as the design-file reference writes it (the web form's hints too)."""
    return _default_text(k)


def range_text(k: Key) -> str:
    """The range of ``k`` as the design-file reference writes it."""
    return _range_text(k)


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
