"""Stiffener layers (role ``stiffener``): one PET strip per crease listed in ``[pet].creases``
(docs/model.md §6 and §8), bonded by an adhesive layer of its own (the adhesive directly
under the stiffener layer).

:func:`pet_covers` finds where a strip can lie and over which stretch ``l`` of its crease it is
across the crease and bonded on both sides; the energy model
(:func:`leaffab.energy.springs.springs_with_spans`, through :func:`leaffab.asbuilt.solve`) and the
cut files both take ``l`` from it. The cuts are
straight lines on the crease line at the perforation rule's positions.
"""

from __future__ import annotations

from dataclasses import dataclass

import shapely
from shapely import STRtree
from shapely.geometry import Polygon

from leaffab.errors import LeaffabError
from leaffab.fabrication.refusal import Refusal

from leaffab.pattern.perforation import Perforation


@dataclass(frozen=True, eq=False)
class PetStrip:
    """One PET strip: its crease, perforation, outline, cut lines and the pieces of its own
    adhesive (``bonds``, on both sides of the crease, outside the crease's band)."""

    frame: object
    perforation: Perforation
    strip: Polygon
    cuts: tuple[tuple[tuple[float, float], tuple[float, float]], ...]
    bonds: tuple[Polygon, ...] = ()


@dataclass(frozen=True, eq=False)
class PetCover:
    """Where a PET strip can lie on its crease and where it bends with it (docs/model.md
    §6): ``region`` is the strip before trimming, ``bonds`` its adhesive on the left and
    right of the crease, ``span`` the (start, end) along the crease, in mm, over which it is
    across the crease line and bonded on both sides: the covered length ``l = end - start``."""

    frame: object
    region: Polygon
    bonds: tuple[Polygon, Polygon]
    span: tuple[float, float]


MIN_BOND_MM = 0.5
"""Narrowest strip of PET adhesive that counts as a bond."""


def _largest(geom):
    parts = [p for p in getattr(geom, "geoms", [geom]) if isinstance(p, Polygon) and p.area > 1e-9]
    return max(parts, key=lambda p: p.area) if parts else None


def _s_range(frame, geom) -> tuple[float, float]:
    s = frame.s_of(shapely.get_coordinates(geom))
    return float(s.min()), float(s.max())


def pet_covers(plan) -> dict[int, PetCover]:
    """Crease -> :class:`PetCover` for every crease whose role is in ``[pet].creases``.

    The strip, ``strip_width_mm`` wide, stays inside the leaf and keeps ``plan.pet_keepout`` from
    every other crease line: the PET clearance, the cut of the paper it lies on (so it hangs over
    no bare nylon) and, where it lies on the inside of that crease's fold, that crease's thickness
    rule. Its adhesive keeps out of its own crease's band plus ``adhesive_inset_mm``, and the
    inset from the cut of the paper under it along every other crease and from the leaf's free
    edges. This is the one
    computation of the covered length: the cut files and the crease springs both use it.
    """
    design = plan.design
    pet, inset = design.pet, design.fabrication.adhesive_inset_mm
    roles = set(pet.creases)
    inner = plan.outline.buffer(-inset, join_style="mitre") if inset > 0 else plan.outline
    out = {}
    import numpy as np

    lines = np.asarray([g.line for g in plan.frames], dtype=object)
    for f in plan.frames:
        if f.role not in roles:
            continue
        w = pet.strip_width_mm / 2
        box = f.rect(0.0, f.length_mm, -w, w)
        # only the creases that come near the strip can trim it (one vectorised distance per strip)
        dist = shapely.distance(lines, box)
        near = [g for g, dg in zip(plan.frames, dist) if g.crease != f.crease
                and dg < max(plan.pet_keepout[g.crease], plan.under_cut_mm[g.crease] + inset) + 1.0]
        keep_out = shapely.union_all([g.line.buffer(plan.pet_keepout[g.crease], quad_segs=16) for g in near])
        region = box.intersection(plan.outline).difference(keep_out)
        parts = [p for p in getattr(region, "geoms", [region]) if p.area > 0 and p.buffer(1e-9).intersects(f.line)]
        if not parts:
            raise _no_cover(f, pet, plan)
        region = max(parts, key=lambda p: p.area)
        # The PET's adhesive lies on the paper under the PET, never on the nylon: it keeps out of
        # its own crease's whole band (the strip bends freely across it) and the inset from the
        # cut of that paper along every other crease.
        h = plan.half_widths[f.crease] + inset
        off = shapely.union_all([f.rect(-1.0, f.length_mm + 1.0, -h, h)] + [
            g.line.buffer(max(plan.pet_keepout[g.crease], plan.under_cut_mm[g.crease] + inset), quad_segs=16)
            for g in near])
        # make_valid: the difference can leave a bow-tie ring where band edges meet the inset
        # outline at a vertex, and a bow-tie intersects nothing
        glue = shapely.make_valid(region.intersection(inner).difference(off))
        # A bond narrower than MIN_BOND_MM (a neck or sliver where keep-outs meet) holds nothing
        # and the laser would erase it: an opening (erode, then grow back with mitred corners,
        # which restores every convex part exactly) removes it before the cover is measured.
        b = MIN_BOND_MM / 2
        glue = glue.buffer(-b, join_style="mitre").buffer(b, join_style="mitre")
        left = _largest(glue.intersection(f.rect(0.0, f.length_mm, 0.0, w + 1.0)))
        right = _largest(glue.intersection(f.rect(0.0, f.length_mm, -w - 1.0, 0.0)))
        across = region.intersection(f.line)
        if left is None or right is None or across.is_empty:
            raise _no_cover(f, pet, plan)
        (a0, a1), (b0, b1), (c0, c1) = _s_range(f, left), _s_range(f, right), _s_range(f, across)
        s0, s1 = max(a0, b0, c0), min(a1, b1, c1)
        if s1 - s0 <= 0:
            raise _no_cover(f, pet, plan)
        out[f.crease] = PetCover(f, region, (left, right), (s0, s1))
    return out


def _no_cover(frame, pet, plan) -> Refusal:
    """Why a PET strip has no stretch bonded on both sides, naming the neighbouring crease, angle
    and thickness that push it off, with longer sub/boundary creases or a wider strip to try."""
    import math

    from leaffab.fabrication.refusal import Change

    d = plan.design
    inset = d.fabrication.adhesive_inset_mm
    y_bond = plan.half_widths[frame.crease] + inset

    def blocks_until(g) -> float:
        # a neighbour at angle theta from this crease at their shared vertex keeps the bond at
        # y_bond off until s = (r + y_bond cos(theta)) / sin(theta) from that vertex
        shared = (set(g.vertices) & set(frame.vertices)).pop()
        u = frame.u if shared == frame.vertices[0] else -frame.u
        w = g.u if shared == g.vertices[0] else -g.u
        theta = math.acos(max(-1.0, min(1.0, float(u @ w))))
        if theta >= math.pi / 2:
            return 0.0
        r = max(plan.pet_keepout[g.crease], plan.under_cut_mm[g.crease] + inset)
        return (r + y_bond * math.cos(theta)) / math.sin(theta)

    near = [g for g in plan.frames if g.crease != frame.crease and set(g.vertices) & set(frame.vertices)]
    worst = max(near, key=blocks_until, default=None)
    why = ""
    if worst is not None:
        v, m = plan.range_rad(worst.crease)
        pet_layer = next(s for s in plan.stack if s.role == "stiffener")
        side = "valley" if v > 0 else "mountain"
        t = pet_layer.inside_distance_mm(side)
        angle = v if v > 0 else m
        thick = (f"the PET (far face {t:.3f} mm from the hinge plane, inside that fold) must keep "
                 if t is not None else "the PET must keep ")
        why = (f": {thick}{plan.pet_keepout[worst.crease]:.2f} mm from {worst.label}, which folds to "
               f"{math.degrees(angle):.1f} deg incl. margin, and is bonded only beyond its own "
               f"{plan.half_widths[frame.crease]:.2f} mm band plus the {inset:g} mm inset, so its bond on both sides "
               f"could start only {blocks_until(worst):.1f} mm from the vertex")
    L1, L2 = d.pattern.L1_mm, d.pattern.L2_mm
    candidates = [Change("pattern", "L2_mm", round(L2 * f, 1)) for f in (1.25, 1.5, 1.75, 2.0, 2.5)
                  if L2 * f < 0.95 * L1]
    candidates += [Change("pet", "strip_width_mm", pet.strip_width_mm * f) for f in (1.5, 2.0)]
    out = Refusal(
        f"crease {frame.label}: no stretch of its PET strip ([pet] strip_width_mm {pet.strip_width_mm:g}) is bonded on "
        f"both sides of the crease{why}, on a {frame.length_mm:.1f} mm crease",
        candidates,
    )
    out.crease = frame.crease
    return out


def pet_strips(plan, covers: dict[int, PetCover], perforations: dict[int, Perforation]) -> tuple[PetStrip, ...]:
    """One :class:`PetStrip` per PET crease, in crease order: the cover region trimmed to the
    covered span (PET beyond it would not bend with the crease), perforated by the shared rule."""
    out = []
    for f in plan.frames:
        if f.crease not in covers:
            continue
        cov, perf = covers[f.crease], perforations[f.crease]
        s0, s1 = cov.span
        w = plan.design.pet.strip_width_mm / 2 + 1.0
        keep = f.rect(s0, s1, -w, w)
        strip = _largest(cov.region.intersection(keep))
        bonds = tuple(b for b in (_largest(c.intersection(keep)) for c in cov.bonds) if b is not None)
        cuts = tuple((tuple(map(float, f.to_global(a, 0.0))), tuple(map(float, f.to_global(b, 0.0))))
                     for a, b in perf.cuts)
        out.append(PetStrip(f, perf, strip, cuts, bonds))
    _check_apart(out, plan.design.pet)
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
