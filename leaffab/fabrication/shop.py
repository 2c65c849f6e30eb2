"""The cut as a shop works it (docs/model.md §8): every layer's cut paths on the bed, per laser
layer, with what they cut free; the one place that the drawings (:mod:`.layout`), the weeding list
(:mod:`.weeding`), ``manifest.json`` and ``assembly.md`` take them from.

:func:`shop_plan` adds to the kerf-compensated layers of :func:`leaffab.asbuilt.fabricate`:
the placement on the bed (turned by 90 deg where that fits, :mod:`.bed`), the test squares
(:mod:`.testcut`), the cuts across the crease bands' ends at the leaf's edge on every paper layer
(so each band's waste comes free inside the leaf), the kiss cut of the liner film along the band
edges only (so its pieces stay joined to the film round the leaf when its bottom liner comes off),
and the patch and window of a small loose layer.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import shapely
from shapely.geometry import LineString, MultiLineString, Polygon, box

from leaffab.fabrication.bed import Placement, placement_for, stock_box
from leaffab.fabrication.process import LayerProcess, layer_processes
from leaffab.fabrication.testcut import TestSquares, test_squares

_EPS_MM = 1e-4
"""How near a path must run to another to count as the same cut (the 1 nm grid and the mitred
offsets move paths by far less)."""
MIN_PATH_MM = 1e-3
"""Shorter bits of a split path are boolean noise, not cuts."""


@dataclass(frozen=True, eq=False)
class Sheet:
    """One layer on the bed. ``paths`` maps each laser layer to its cut paths as written (placed,
    not mirrored, kerf-compensated): closed outlines as Polygons (their rings are the paths), open
    paths as LineStrings. ``parts`` are the pieces the layer is made for, as they come out of the cut
    (the nominal geometry), test panels included; ``patch`` the stock a small layer is cut from and
    ``window`` the opening of its carrier (both None for a full sheet)."""

    layer: object
    process: LayerProcess
    paths: dict
    parts: tuple
    test_parts: tuple = ()
    patch: Polygon | None = None
    window: Polygon | None = None
    snips: tuple = ()
    liner_parts: tuple = ()

    @property
    def empty(self) -> bool:
        """True when the layer has nothing to cut in this design (a PET layer without PET creases)."""
        return not self.parts

    @property
    def name(self) -> str:
        return self.layer.name


@dataclass(frozen=True, eq=False)
class ShopPlan:
    """Everything the shop files are written from (see the module docstring)."""

    fab: object
    placement: Placement
    tests: TestSquares
    outline: Polygon
    sheets: tuple
    holes: tuple
    hole_path_radius_mm: float
    frame_path: Polygon

    @property
    def marks(self):
        return self.placement.marks

    @property
    def kerf_mm(self) -> float:
        return self.fab.kerf_mm

    @property
    def mirror_x_mm(self) -> float:
        """The vertical line a mirrored file is mirrored about: the frame's centre."""
        x0, _, x1, _ = self.marks.frame_mm
        return (x0 + x1) / 2

    def sheet(self, name: str) -> Sheet:
        return next(s for s in self.sheets if s.name == name)

    @cached_property
    def traveler(self):
        """(numbered steps, weeding items) of ``assembly.md`` (:func:`leaffab.fabrication.assembly.traveler`)."""
        from leaffab.fabrication.assembly import traveler

        return traveler(self)


def _lines(geom) -> list[LineString]:
    if geom is None or geom.is_empty:
        return []
    if geom.geom_type == "LineString":
        return [geom] if geom.length > MIN_PATH_MM else []
    if hasattr(geom, "geoms"):
        return [g for part in geom.geoms for g in _lines(part)]
    return []


def _merged(lines) -> list[LineString]:
    if not lines:
        return []
    merged = shapely.line_merge(MultiLineString([list(ln.coords) for ln in lines]))
    return sorted(_lines(merged), key=lambda g: (round(g.coords[0][0], 6), round(g.coords[0][1], 6)))


def band_end_cuts(outline: Polygon, pieces_as_written, half_kerf_mm: float) -> list[LineString]:
    """Cuts along the leaf's outline (as the hinge is cut, half a kerf out) where no piece of a
    paper layer runs: across the end of every crease band at the leaf's edge. With them the
    band's waste is cut free of the sheet round the leaf (docs/model.md §8)."""
    ring = (outline.buffer(half_kerf_mm, join_style="mitre", mitre_limit=5.0) if half_kerf_mm > 0 else outline).exterior
    near = shapely.union_all(list(pieces_as_written)).buffer(_EPS_MM + half_kerf_mm * 1e-3)
    return _merged(_lines(ring.difference(near)))


def _extend_to(line: LineString, boundary, cap_mm: float) -> LineString:
    """``line`` with each end carried straight on until it meets ``boundary`` (within ``cap_mm``)."""
    pts = [np.asarray(p, float) for p in line.coords]
    if len(pts) < 2:
        return line

    def reach(p, q):
        d = p - q
        n = float(np.hypot(*d))
        if n == 0:
            return p
        ray = LineString([p, p + d / n * cap_mm])
        hit = ray.intersection(boundary)
        if hit.is_empty:
            return p
        pts_hit = shapely.get_coordinates(hit)
        best = min(pts_hit, key=lambda c: float(np.hypot(*(c - p))))
        return np.asarray(best, float)

    head, tail = reach(pts[0], pts[1]), reach(pts[-1], pts[-2])
    return LineString([tuple(head)] + [tuple(p) for p in pts[1:-1]] + [tuple(tail)] if len(pts) > 2
                      else [tuple(head), tuple(tail)])


def band_edge_kiss(outline: Polygon, pieces_as_written, *, inset_mm: float, half_kerf_mm: float) -> list[LineString]:
    """The liner film's kiss cut: each adhesive piece's outline where it borders a crease band,
    not where it borders the rim along the leaf's free edges, each run carried on across the rim to
    the leaf's edge. Every piece then stays joined to the film round the leaf (the film holds
    together when its bottom liner comes off), and the band's adhesive is parted from the pieces up
    to the edge (docs/model.md §8)."""
    inner = outline.buffer(-inset_mm, join_style="mitre") if inset_mm > 0 else outline
    rim = (inner.buffer(half_kerf_mm, join_style="mitre", mitre_limit=5.0) if half_kerf_mm > 0 else inner).exterior
    rim_zone = rim.buffer(1e-5)
    out = []
    for p in pieces_as_written:
        runs = _merged(_lines(p.exterior.difference(rim_zone)))
        out += [_extend_to(r, outline.exterior, inset_mm + 4 * half_kerf_mm + 1.0) for r in runs]
    return out


def _grown(polys, h):
    return tuple(p.buffer(h, join_style="mitre", mitre_limit=5.0) if h > 0 else p for p in polys)


def _widest_gap(fab, layer_name: str) -> float:
    return max((g[layer_name].gap_mm for g in fab.gaps.values() if layer_name in g), default=0.0)


def shop_plan(fab) -> ShopPlan:
    """The shop plan of a :class:`~leaffab.fabrication.cutset.Fabrication` (see the module
    docstring)."""
    from leaffab.fabrication.collision import pet_adhesive_names

    d = fab.design
    pl = placement_for(fab)
    h = fab.kerf_mm / 2
    inset = d.fabrication.adhesive_inset_mm
    outline = pl.geom(fab.plan.outline)
    tests = test_squares(pl.marks, outline.bounds, band_mm=max(fab.half_widths.values()), inset_mm=inset)
    pet_glue = pet_adhesive_names(fab.stack)
    nominal = {lc.layer.name: lc for lc in fab.nominal}

    placed = {}
    for lc in fab.compensated:
        nom = nominal[lc.layer.name]
        placed[lc.layer.name] = dict(
            pieces=tuple(pl.geom(p) for p in lc.pieces), nominal=tuple(pl.geom(p) for p in nom.pieces),
            lines=tuple(LineString([pl.point(a), pl.point(b)]) for a, b in lc.lines),
            liner=tuple(pl.geom(p) for p in lc.liner), waste=tuple(pl.geom(p) for p in lc.waste),
            liner_nominal=tuple(pl.geom(p) for p in nom.liner),
            snips=tuple(tuple(pl.geom(s) for s in t) for t in lc.tabs) if lc.layer.role == "stiffener" else ())

    # small loose layers: the stiffener and the adhesive under it, when their parts are compact
    carriers, stock = set(), {}
    for s in fab.stack:
        g = placed[s.name]
        if s.role == "stiffener" or s.name in pet_glue:
            patch, window = stock_box([*g["pieces"], *g["waste"], *g["lines"]], pl.marks)
            if patch is not None:
                carriers.add(s.name)
                stock[s.name] = (patch, window)
    processes = layer_processes(fab.stack, carriers=frozenset(carriers))

    sheets = []
    for s in fab.stack:
        g, proc = placed[s.name], processes[s.name]
        paths: dict[str, tuple] = {}
        test_parts: tuple = ()
        patch, window = stock.get(s.name, (None, None))
        if proc.sheet in ("panel_loose", "panel_stack"):
            gap = _widest_gap(fab, s.name)
            test_parts = tests.panels(gap)
            cut = g["pieces"] + tuple(band_end_cuts(outline, g["pieces"], h))
            ends = tests.gap_ends(gap, h)
            if proc.sheet == "panel_loose":
                paths["CUT"] = _grown(test_parts, h) + ends + cut
            else:
                # the first square is the test before the leaf is cut, the second a witness cut with it
                paths["TEST"] = _grown(test_parts[:2], h) + ends[:2]
                paths["CUT"] = _grown(test_parts[2:], h) + ends[2:] + cut
            parts = g["nominal"]
        elif proc.sheet == "hinge":
            test_parts = tuple(tests.squares)
            paths["TEST"] = _grown(test_parts, h)
            paths["CUT"] = g["pieces"]
            parts = g["nominal"]
        elif proc.sheet == "liner_film":
            test_parts = tests.adhesive()
            tp = _grown(test_parts, h)
            kiss = band_edge_kiss(outline, g["pieces"], inset_mm=inset, half_kerf_mm=h)
            for sq, c in zip(tests.squares, tests.crease_x):
                _, y0, _, y1 = sq.bounds
                for x in (c - tests.band_mm - inset + h, c + tests.band_mm + inset - h):
                    kiss.append(LineString([(x, y0), (x, y1)]))
            paths["KISS"] = tuple(kiss)
            paths["LINER"] = _grown(tests.liner(), h) + g["liner"]
            parts = g["nominal"]
        elif proc.sheet == "transfer_tape":
            if s.name not in pet_glue:
                test_parts = tests.adhesive()
            paths["KISS"] = _grown(test_parts, h) + g["pieces"]
            parts = g["nominal"]
        else:
            # the strips hang in their sheet by tabs: the cuts are the perforations and the slots
            paths["CUT"] = g["lines"] + g["waste"]
            parts = g["nominal"]
        if window is not None:
            paths["WINDOW"] = (window,)
        liner_parts = (g["liner_nominal"] + tests.liner()) if proc.sheet == "liner_film" else ()
        sheets.append(Sheet(s, proc, paths, tuple(parts), tuple(test_parts), patch, window,
                            tuple(ln for t in g["snips"] for ln in t), tuple(liner_parts)))

    m = pl.marks
    x0, y0, x1, y1 = m.frame_mm
    return ShopPlan(fab, pl, tests, outline, tuple(sheets), tuple(m.holes), m.hole_radius_mm - h,
                    box(x0 - h, y0 - h, x1 + h, y1 + h))
