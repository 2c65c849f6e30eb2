"""The search space of ``design-for`` (docs/model.md §11): the design values a maker changes, on a
lattice as fine as a maker would set them, within the schema's ranges, less what ``--fix`` pins.

| variable | values | why |
| --- | --- | --- |
| ``pattern.n_cell`` | 3 to 10 | the schema allows 24; past 10 cells alpha < 18 deg and the panels are slivers of the leaf's disc (a search-range choice; ``--fix`` reaches any n) |
| ``pattern.L1_mm`` | 1 mm steps, from the object's reach to the bed's | below, no leaf reaches round the object; above, no leaf fits the bed (:func:`l1_range`) |
| ``pattern.L2_mm`` | L2/L1 = 0.25 to 0.70 in 0.05 | the design-space map's range (leaffab.asbuilt.design_space) |
| ``pattern.outer_length_mm`` | Lo/L1 = 0.5 to 1.5 in 0.05 | the prototype has 1; a search-range choice |
| ``pet.creases`` | every non-empty set of boundary, main (inner and outer: one crease section), sub | the PET roles of the schema; main_inner without main_outer would leave the other main crease at the PET's stiffness per width without PET |
| ``pet.cut_length_mm`` | 0 to 3 mm in 0.25 mm | 0: no perforation; the prototype cuts 1 mm |
| ``pet.gap_mm`` | 1 to 30 mm in 0.5 mm | 1 mm: the shortest bridge ``tune`` offers (thinner ones tear); past the covered length no cut fits |
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, replace
from typing import Any

from leaffab.errors import LeaffabError

N_CELL = tuple(range(3, 11))
L2_RATIO = (0.25, 0.70, 0.05)
OUTER_RATIO = (0.5, 1.5, 0.05)
CUT_LENGTH_MM = (0.0, 3.0, 0.25)
GAP_MM = (1.0, 30.0, 0.5)
L1_STEP_MM = 1.0
PET_SETS: tuple[tuple[str, ...], ...] = (
    ("boundary",), ("sub",), ("main_inner", "main_outer"), ("boundary", "sub"),
    ("boundary", "main_inner", "main_outer"), ("main_inner", "main_outer", "sub"),
    ("boundary", "main_inner", "main_outer", "sub"),
)
SECTION_ROLES = {"boundary": ("boundary",), "main": ("main_inner", "main_outer"), "sub": ("sub",)}
SEARCHED = ("pattern.n_cell", "pattern.L1_mm", "pattern.L2_mm", "pattern.outer_length_mm", "pet.creases",
            "pet.cut_length_mm", "pet.gap_mm")
OBJECT_KEYS = {"ball.mass_g": "--object-mass", "ball.radius_mm": "--object-radius"}


def lattice(lo: float, hi: float, step: float) -> tuple[float, ...]:
    """``lo, lo + step, ...`` up to ``hi`` (inclusive to 1e-9), rounded to 1e-6 so that values print
    as they were meant."""
    count = int(math.floor((hi - lo) / step + 1e-9)) + 1
    return tuple(round(lo + i * step, 6) for i in range(max(count, 0)))


@dataclass(frozen=True)
class Variable:
    """One searched value: its design key, the lattice of values it may take (in order), and how a
    value becomes the key's value (``ratio_of``: a multiple of L1)."""

    key: str
    values: tuple
    label: str
    source: str
    ratio_of: str | None = None
    categorical: bool = False

    def text(self) -> str:
        lo, hi = self.values[0], self.values[-1]
        if self.categorical:
            return " | ".join("+".join(v) if isinstance(v, tuple) else str(v) for v in self.values)
        unit = " x L1" if self.ratio_of else (" mm" if self.key.endswith("_mm") else "")
        step = "" if len(self.values) < 2 else f" in steps of {self.values[1] - self.values[0]:g}"
        return f"{lo:g} to {hi:g}{unit}{step}"


def usable_side_mm(bed_mm: tuple[float, float], *, pin_diameter_mm: float, pin_clearance_mm: float) -> float:
    """The side of the largest square part that fits the bed with its registration frame (margin
    round the part, label band below it; leaffab.fabrication.marks), in either orientation."""
    from leaffab.fabrication.marks import LABEL_BAND_MM, MARGIN_MM

    margin = max(MARGIN_MM, 3 * (pin_diameter_mm + pin_clearance_mm))
    band = max(LABEL_BAND_MM, margin)
    w, h = bed_mm
    return max(min(w - 2 * margin, h - margin - band), min(h - 2 * margin, w - margin - band))


def max_object_radius_mm(side_mm: float) -> float:
    """The largest object radius any leaf on a bed of usable side ``side_mm`` can hold (docs/model.md
    §11): a leaf holds an object resting on O only if its farthest vertex reaches the height of
    the object's centre beside it, at least sqrt(2) R from O; that vertex's n copies about O make
    the flat leaf at least sqrt(2) times its radius wide in every direction (n = 4 is the narrowest);
    so sqrt(2) sqrt(2) R <= side."""
    return side_mm / 2.0


def l1_range(radius_mm: float, side_mm: float) -> tuple[float, float]:
    """L1 from the smallest leaf whose reach ``L1 + Lo + L2`` (at most 3.2 L1 in this space) is
    sqrt(2) R, to the largest whose width (at least sqrt(2) (L1 + Lo) >= 1.5 sqrt(2) L1) fits the
    bed; 1 mm steps."""
    lo = max(L1_STEP_MM, math.ceil(math.sqrt(2) * radius_mm / (1 + OUTER_RATIO[1] + L2_RATIO[1])))
    hi = math.floor(side_mm / (math.sqrt(2) * (1 + OUTER_RATIO[0])))
    return float(lo), float(hi)


@dataclass(frozen=True)
class Space:
    """The variables searched and the values fixed in every candidate (the object, the bed, the
    name, ``--fix``)."""

    variables: tuple[Variable, ...]
    fixed: dict
    pet_values: tuple[float, float] | None  # (kappa_per_width, rest angle magnitude) for PET creases

    @property
    def size(self) -> int:
        return math.prod(len(v.values) for v in self.variables)

    def values_at(self, index: tuple[int, ...]) -> dict[str, Any]:
        """The design values of a lattice point (a tuple of indices, one per variable)."""
        raw = {v.key: v.values[i] for v, i in zip(self.variables, index)}
        out = dict(self.fixed)
        L1 = raw.get("pattern.L1_mm", self.fixed.get("pattern.L1_mm"))
        for v in self.variables:
            value = raw[v.key]
            if v.ratio_of is not None:
                value = round(value * L1, 3)
            if v.key == "pet.creases":
                value = list(value)
            out[v.key] = value
        if "pet.creases" in out and self.pet_values is not None:
            out.update(pet_sections(out["pet.creases"], *self.pet_values))
        return out


def pet_sections(creases, kappa_per_width: float, rest_deg: float) -> dict[str, Any]:
    """Crease-section values for a PET crease set: a section that carries PET gets the PET's
    stiffness per width and rest angle (a mountain, the boundary, rests at minus it;
    docs/model.md §6); one that does not is nylon only, k = 0."""
    out = {}
    for section, roles in SECTION_ROLES.items():
        if roles[0] in creases:
            out[f"creases.{section}.kappa_per_width"] = kappa_per_width
            out[f"creases.{section}.rest_angle_deg"] = -rest_deg if section == "boundary" else rest_deg
        else:
            out[f"creases.{section}.kappa"] = 0.0
    return out


def parse_fix(items: list[str]) -> dict[str, Any]:
    """``--fix KEY=VALUE`` as {dotted key: checked value}; VALUE is read as a TOML value (``5``,
    ``70.0``, ``["boundary"]``), else as a string."""
    from leaffab.sweep.keys import check_value, design_key, toml_value

    out = {}
    for item in items or ():
        if "=" not in item:
            raise LeaffabError(f"--fix {item}: expected KEY=VALUE, e.g. --fix pattern.n_cell=5")
        name, text = (s.strip() for s in item.split("=", 1))
        if name in OBJECT_KEYS:
            raise LeaffabError(f"--fix {name}: the object is given by {OBJECT_KEYS[name]}")
        if name == "fabrication.sheet_mm":
            raise LeaffabError("--fix fabrication.sheet_mm: the bed is given by --bed WxH")
        dkey = design_key(name, where=f"--fix {item}")
        try:
            value = tomllib.loads(f"v = {text}")["v"]
        except tomllib.TOMLDecodeError:
            value = text
        out[name] = toml_value(check_value(dkey, value, where="--fix"))
    return out


def parse_ranges(items: list[str], *, fixed: dict[str, Any]) -> dict[str, tuple[float, float, float | None]]:
    """``--range KEY=LO:HI[:STEP]`` as {key: (lo, hi, step or None)}. L2 and the outer length are
    searched as multiples of L1, so their range is given as such; n_cell's bounds are integers."""
    from leaffab.sweep.keys import check_value, design_key

    out = {}
    for item in items or ():
        name, _, text = (s.strip() for s in item.partition("="))
        where = f"--range {item}"
        if name not in SEARCHED or name == "pet.creases":
            searched = ", ".join(k for k in SEARCHED if k != "pet.creases")
            raise LeaffabError(f"{where}: {name!r} is not a searched value with a range (those are: {searched})")
        if name in fixed:
            raise LeaffabError(f"{where}: {name} is also pinned by --fix")
        try:
            parts = [float(x) for x in text.split(":")]
        except ValueError:
            parts = []
        if len(parts) not in (2, 3) or not all(math.isfinite(x) for x in parts):
            raise LeaffabError(f"{where}: expected KEY=LOW:HIGH or KEY=LOW:HIGH:STEP")
        lo, hi, step = parts[0], parts[1], (parts[2] if len(parts) == 3 else None)
        if lo > hi or (step is not None and step <= 0):
            raise LeaffabError(f"{where}: expected LOW <= HIGH and a STEP > 0")
        if name == "pattern.n_cell" and not all(float(x).is_integer() for x in parts):
            raise LeaffabError(f"{where}: n_cell is a whole number of cells")
        if name in ("pattern.L2_mm", "pattern.outer_length_mm"):
            if lo <= 0:
                raise LeaffabError(f"{where}: give {name} as a multiple of L1 > 0 (e.g. 0.3:0.5)")
        else:
            dkey = design_key(name, where=where)
            for x in (lo, hi):
                check_value(dkey, int(x) if dkey.key.kind == "int" else x, where="--range")
        out[name] = (lo, hi, step)
    return out


def _ranged(v: Variable, ranges) -> Variable:
    if v.key not in ranges:
        return v
    lo, hi, step = ranges[v.key]
    if v.key == "pattern.n_cell":
        values = tuple(range(int(lo), int(hi) + 1, int(step or 1)))
    else:
        default = v.values[1] - v.values[0] if len(v.values) > 1 else 1.0
        values = lattice(lo, hi, step or default)
    return replace(v, values=values, source=f"--range {lo:g}:{hi:g}" + (f":{step:g}" if step else ""))


def search_space(base, *, radius_mm: float, bed_mm: tuple[float, float], fixed: dict[str, Any],
                 pet_values: tuple[float, float] | None, ranges: dict | None = None) -> Space:
    """The variables for ``base`` (a Design) and the object, less the ``fixed`` keys, with the
    default ranges replaced by ``ranges`` (:func:`parse_ranges`)."""
    side = usable_side_mm(bed_mm, pin_diameter_mm=base.fabrication.pin_diameter_mm,
                          pin_clearance_mm=base.fabrication.pin_clearance_mm)
    L1_lo, L1_hi = l1_range(radius_mm, side)
    if L1_hi < L1_lo and "pattern.L1_mm" not in fixed and "pattern.L1_mm" not in (ranges or {}):
        raise LeaffabError(f"--bed {bed_mm[0]:g}x{bed_mm[1]:g}: no leaf large enough to reach round an object of "
                           f"radius {radius_mm:g} mm fits this bed (L1 would have to lie in {L1_lo:g}..{L1_hi:g} mm)")
    candidates = (
        Variable("pattern.n_cell", N_CELL, "n_cell", "3 to 10 cells (a search-range choice)", categorical=False),
        Variable("pattern.L1_mm", lattice(L1_lo, L1_hi, L1_STEP_MM), "L1",
                 "from reaching round the object to fitting the bed"),
        Variable("pattern.L2_mm", lattice(*L2_RATIO), "L2", "L2/L1 as the design-space map", ratio_of="pattern.L1_mm"),
        Variable("pattern.outer_length_mm", lattice(*OUTER_RATIO), "outer length", "Lo/L1 (a search-range choice)",
                 ratio_of="pattern.L1_mm"),
        Variable("pet.creases", PET_SETS, "PET creases", "every set of PET crease sections", categorical=True),
        Variable("pet.cut_length_mm", lattice(*CUT_LENGTH_MM), "cut length", "0 (no cuts) to 3 mm"),
        Variable("pet.gap_mm", lattice(*GAP_MM), "gap", "from the shortest bridge that holds (1 mm)"),
    )
    variables = tuple(_ranged(v, ranges or {}) for v in candidates if v.key not in fixed)
    if pet_values is None:
        # Without a PET spring to move (no kappa_per_width on a PET section), the PET set stays the stack's.
        variables = tuple(v for v in variables if v.key != "pet.creases")
    return Space(variables, dict(fixed), pet_values)
