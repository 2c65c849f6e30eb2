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
from shapely.geometry import Polygon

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
    return tuple(out)
