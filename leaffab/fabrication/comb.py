"""Comb creases (docs/model.md §8): along every crease the two panel edges of a paper layer
outside the fold interlock, so the panels cannot twist about the crease; a paper layer inside the
fold (at any point of the designed motion) gets a plain straight set-back instead, each panel
``t tan(rho_max/2)`` back from the crease line, because a tooth past the hinge axis on the inside
of the fold swings into the hinge plane and would carry the nylon with it.

Across the crease (``y``, towards the left panel) the crease is cut in columns of
``tooth_pitch_mm`` along it. Columns alternate owner: in a left-owned column the left panel's tooth
reaches ``tooth_depth_mm`` = d past the crease line (edge at y = -d) and the right panel's edge is
the gap g further back (y = -d - g); a right-owned column mirrors that. Between columns the tooth
sides are separated by ``side_clearance_mm``, the cutting clearance. Near a vertex, where the bands
of neighbouring creases overlap, and near a free end the crease is a plain gap g centred on the
crease line. The band ``|y| <= d + g_max`` (teeth and gaps of every paper layer) is the same
straight strip along the whole crease: the free nylon hinge.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon


EPS_MM = 1e-4
"""Overlap given to touching cut rectangles so their union is one region whatever the rounding."""


@dataclass(frozen=True)
class CombLayout:
    """Column boundaries ``c_0 < ... < c_N`` (mm along the crease); column i is owned by the left
    panel when i is even. ``s_range`` is the tooth zone the columns are centred in."""

    boundaries: tuple[float, ...]
    s_range: tuple[float, float]

    @property
    def n_columns(self) -> int:
        return max(len(self.boundaries) - 1, 0)


def state_edges(kind: str, gap_mm: float, depth_mm: float) -> tuple[float, float]:
    """(left edge, right edge) in y of a paper layer in a column of ``kind``: the left panel
    occupies y >= left edge, the right panel y <= right edge."""
    if kind == "plain":
        return (gap_mm / 2, -gap_mm / 2)
    if kind == "left":
        return (-depth_mm, -depth_mm - gap_mm)
    if kind == "right":
        return (depth_mm + gap_mm, depth_mm)
    raise ValueError(kind)




def tooth_zone(frame, half_width_mm: float, others, outline: Polygon, *, clearance_mm: float,
               bands=None) -> tuple[float, float]:
    """The part of the crease where its band (``|y| <= half_width_mm``) is clear of every other
    crease's band (``others``: (frame, half width) pairs) and inside the leaf, shortened by the
    cutting clearance at each end. ``bands`` may give the others' bands (``other.rect(0, length,
    -h, h)``, in the order of ``others``), so a plan draws each band once instead of once per crease."""
    import numpy as np

    L = frame.length_mm
    band = frame.rect(0.0, L, -half_width_mm, half_width_mm)
    start, end = 0.0, L
    blockers = [band.difference(outline)]
    if bands is None:
        bands = [other.rect(0.0, other.length_mm, -h, h) for other, h in others]
    bands = np.asarray(bands, dtype=object)
    for ob in bands[shapely.intersects(bands, band)] if len(bands) else ():
        blockers.append(band.intersection(ob))
    for geom in blockers:
        for part in getattr(geom, "geoms", [geom]):
            pts = shapely.get_coordinates(part)
            if len(pts) == 0:
                continue
            s = frame.s_of(pts)
            lo, hi = float(s.min()), float(s.max())
            if hi - lo < 1e-9 and 1e-9 < lo < L - 1e-9:
                continue
            if (lo + hi) / 2 < L / 2:
                start = max(start, hi)
            else:
                end = min(end, lo)
    return (start + clearance_mm, end - clearance_mm)


def comb_layout(frame, zone: tuple[float, float], *, pitch_mm: float) -> CombLayout:
    """Columns of ``pitch_mm`` centred in ``zone``; at least two (one tooth per panel), else none:
    where teeth do not fit the crease is a plain gap on every layer (``n_columns == 0``)."""
    z0, z1 = zone
    length = z1 - z0
    n = int(math.floor(length / pitch_mm + 1e-9)) if length > 0 else 0
    if n < 2:
        return CombLayout((), zone)
    c0 = z0 + (length - n * pitch_mm) / 2
    return CombLayout(tuple(c0 + i * pitch_mm for i in range(n + 1)), zone)


def column_kinds(layout: CombLayout) -> tuple[str, ...]:
    """Kinds of the column sequence: plain, left, right, left, ..., plain (just plain without teeth)."""
    if layout.n_columns == 0:
        return ("plain",)
    return ("plain",) + tuple("left" if i % 2 == 0 else "right" for i in range(layout.n_columns)) + ("plain",)


def crease_cut(frame, layout: CombLayout, *, gap_mm: float, depth_mm: float, side_clearance_mm: float,
               extend_start_mm: float, extend_end_mm: float, teeth: bool = True, memo: dict | None = None) -> Polygon:
    """The region a paper layer loses along one crease (pattern frame): gaps of every column and
    the side slots where the owner changes; with ``teeth`` False (a layer inside the fold) one
    straight set-back ``gap_mm`` wide. ``extend_*`` carry the cut past a free end so it severs the
    layer there.

    The cut is drawn in the crease's own frame (:func:`crease_cut_local`) and placed on the crease.
    ``memo`` (a dict the caller keeps for one laminate) holds the frame-local cuts already drawn:
    the n cells of a leaf repeat each crease, whose local cut then differs only by rounding
    (lengths and column boundaries agree to 1e-9 mm, the key), so it is drawn once per cell-type."""
    args = dict(gap_mm=gap_mm, depth_mm=depth_mm, side_clearance_mm=side_clearance_mm,
                extend_start_mm=extend_start_mm, extend_end_mm=extend_end_mm, teeth=teeth)
    if memo is None:
        local = crease_cut_local(frame.length_mm, layout, **args)
    else:
        key = (_r(frame.length_mm), tuple(map(_r, layout.boundaries)), tuple(map(_r, layout.s_range)),
               *(_r(v) if isinstance(v, float) else v for v in args.values()))
        local = memo.get(key)
        if local is None:
            local = memo[key] = crease_cut_local(frame.length_mm, layout, **args)
    return shapely.transform(local, lambda sy: frame.to_global(sy[:, 0], sy[:, 1]))


def _r(x: float) -> float:
    return round(float(x), 9)


def crease_cut_local(length_mm: float, layout: CombLayout, *, gap_mm: float, depth_mm: float,
                     side_clearance_mm: float, extend_start_mm: float, extend_end_mm: float,
                     teeth: bool = True) -> Polygon:
    """:func:`crease_cut` in the crease's frame (``s`` along it from its first vertex, ``y``
    across it towards the left panel) for a crease ``length_mm`` long."""
    if not teeth:
        layout = CombLayout((), layout.s_range)
    kinds = column_kinds(layout)
    bounds = (-extend_start_mm,) + layout.boundaries + (length_mm + extend_end_mm,)
    rects = []  # (s0, s1, y0, y1) in the crease frame
    for k, kind in enumerate(kinds):
        eL, eR = state_edges(kind, gap_mm, depth_mm)
        rects.append((bounds[k] - EPS_MM, bounds[k + 1] + EPS_MM, eR, eL))
    sc = side_clearance_mm
    for k in range(1, len(kinds)):
        lP, rP = state_edges(kinds[k - 1], gap_mm, depth_mm)
        lQ, rQ = state_edges(kinds[k], gap_mm, depth_mm)
        c = bounds[k]
        # One panel before the boundary and the other after it come closer than the clearance
        # (they overlap, or pass corner to corner): a slot sc wide across that y-range, reaching sc
        # beyond it, keeps every corner of one at least sc from the other.
        for left_edge, right_edge in ((lP, rQ), (lQ, rP)):
            if left_edge - right_edge < sc:
                lo, hi = sorted((left_edge, right_edge))
                rects.append((c - sc / 2, c + sc / 2, lo - sc, hi + sc))
    return shapely.union_all(shapely.box(*np.asarray(rects, dtype=float)[:, [0, 2, 1, 3]].T))


def band_half_width_mm(gaps: dict[str, float], toothed: dict[str, bool], depth_mm: float) -> float:
    """Half-width of the crease band: tooth depth plus the gap on a toothed layer, half the
    set-back gap on a plain one; the widest over the paper layers."""
    return max(depth_mm + g if toothed[k] else g / 2 for k, g in gaps.items())


__all__ = ["CombLayout", "band_half_width_mm", "column_kinds", "comb_layout", "crease_cut", "crease_cut_local",
           "state_edges", "tooth_zone"]
