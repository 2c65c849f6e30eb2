"""Stiffener layers (role ``stiffener``): one PET strip per crease listed in ``[pet].creases``
(DESIGN-NOTES section 6).

The strip covers exactly the covered length of the shared perforation rule
(:func:`leaffab.energy.perforation.crease_perforation`, the same one the energy model uses), is
``strip_width_mm`` wide across the crease, and is trimmed so it keeps ``clearance_mm`` from every
other crease (which tapers it towards a vertex the crease shares with others). The cuts are straight
lines on the crease line at the rule's positions.
"""

from __future__ import annotations

from dataclasses import dataclass

import shapely
from shapely import STRtree
from shapely.geometry import Polygon

from leaffab.errors import LeaffabError

from leaffab.energy.perforation import Perforation


@dataclass(frozen=True, eq=False)
class PetStrip:
    frame: object
    perforation: Perforation
    strip: Polygon
    cuts: tuple[tuple[tuple[float, float], tuple[float, float]], ...]


def pet_strips(frames, perforations: dict[int, Perforation], pet, outline: Polygon) -> tuple[PetStrip, ...]:
    """One :class:`PetStrip` per PET crease, in crease order."""
    out = []
    for f in frames:
        if f.crease not in perforations:
            continue
        perf = perforations[f.crease]
        s0, s1 = perf.covered
        w = pet.strip_width_mm / 2
        keep_out = shapely.union_all([g.line.buffer(pet.clearance_mm) for g in frames if g.crease != f.crease])
        strip = f.rect(s0, s1, -w, w).intersection(outline).difference(keep_out)
        parts = [p for p in getattr(strip, "geoms", [strip]) if p.area > 0]
        on_crease = [p for p in parts if p.buffer(1e-9).intersects(f.line)]
        strip = max(on_crease, key=lambda p: p.area)
        cuts = tuple((tuple(map(float, f.to_global(a, 0.0))), tuple(map(float, f.to_global(b, 0.0))))
                     for a, b in perf.cuts)
        out.append(PetStrip(f, perf, strip, cuts))
    _check_apart(out, pet)
    return tuple(out)


def _check_apart(strips, pet) -> None:
    """Strips on creases that meet (or run side by side) must not overlap or touch: they would
    be cut as one piece whatever the kerf. (Gaps narrower than the kerf are the kerf check's.)"""
    if len(strips) < 2:
        return
    tree = STRtree([st.strip for st in strips])
    for i, j in zip(*tree.query([st.strip for st in strips], predicate="intersects")):
        if i < j:
            raise LeaffabError(
                f"[pet] strip_width_mm {pet.strip_width_mm:g}, clearance_mm {pet.clearance_mm:g}: the PET strips on "
                f"{strips[i].frame.label} and {strips[j].frame.label} overlap or touch, so they would be cut as one "
                "piece; use narrower strips, more clearance, or fewer PET crease roles"
            )


def check_bond(strips, frames, layer_name: str, pieces, pet, *, area_tol_mm2: float = 1e-6, names=None) -> None:
    """A strip bonds to the panel layer it lies on (``pieces``, one per panel, face order), so it
    may cover only the two panels beside its own crease. Keeping ``clearance_mm`` from another
    crease's line is not enough where that crease's comb teeth reach past the line: a strip over
    a tooth of the far panel would glue the two panels of that crease together and lock it."""
    for st in strips:
        own = {st.frame.left_face, st.frame.right_face}
        for k, piece in enumerate(pieces):
            if k in own or st.strip.intersection(piece).area <= area_tol_mm2:
                continue
            other = min((f for f in frames if f.crease != st.frame.crease and k in (f.left_face, f.right_face)
                         and ({f.left_face, f.right_face} & own)),
                        key=lambda f: f.line.distance(st.strip.intersection(piece)), default=None)
            across = f" across crease {other.label}" if other is not None else ""
            panel = names[k] if names is not None else f"panel {k + 1}"
            raise LeaffabError(
                f"[pet] strip_width_mm {pet.strip_width_mm:g}: the PET strip on {st.frame.label} lies over "
                f"{panel} of layer {layer_name}{across} (its comb teeth reach past the crease line), so "
                "bonding it would lock that crease; use narrower strips"
            )
