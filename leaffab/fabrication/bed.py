"""The part on the laser bed (docs/model.md §8): the registration frame must fit
``[fabrication].sheet_mm``, as drawn or turned by 90 deg, and a loose layer whose parts are small
is cut from a patch no larger than they need.

Turning is decided before the marks are placed: the marks (frame, holes, label band) are laid out
round the turned part, so the label stays horizontal along the bottom of the sheet. Every file of a
cut is turned alike, so the layers still register on the pins.
"""

from __future__ import annotations

from dataclasses import dataclass

import shapely
from shapely import affinity

from leaffab.errors import LeaffabError
from leaffab.fabrication.marks import Marks, marks_for

STOCK_MARGIN_MM = 5.0
"""Material a small loose layer's patch keeps round its parts: room for tape and for the patch
being laid a little off."""
WINDOW_MARGIN_MM = 2.0
"""How far a carrier's window keeps from the parts inside it: the beam must reach every cut
through the window, whatever the kerf and a sheet's shift on the pins."""
SMALL_STOCK = 0.5
"""A loose layer whose parts (plus the margin) fill at most this fraction of the frame is cut from
a patch taped into a window of a carrier sheet that holds the registration holes."""


def _rotated_bounds(bounds, deg: int):
    x0, y0, x1, y1 = bounds
    if deg == 0:
        return bounds
    return (-y1, x0, -y0, x1)


def needed_beds(part_bounds, longest_label: str, *, hole_diameter_mm: float) -> dict[int, Marks]:
    """Marks round the part as drawn (0) and turned by 90 deg counter-clockwise (90)."""
    return {deg: marks_for(_rotated_bounds(part_bounds, deg), longest_label, hole_diameter_mm=hole_diameter_mm)
            for deg in (0, 90)}


def _fits(marks: Marks, sheet_mm) -> bool:
    w, h = marks.size_mm
    return w <= sheet_mm[0] and h <= sheet_mm[1]


def bed_refusal(beds: dict[int, Marks], sheet_mm) -> LeaffabError:
    (w0, h0), (w1, h1) = beds[0].size_mm, beds[90].size_mm
    return LeaffabError(
        f"[fabrication] sheet_mm [{sheet_mm[0]:g}, {sheet_mm[1]:g}]: the part with its registration frame needs a "
        f"bed of at least {w0:.1f} x {h0:.1f} mm, or {w1:.1f} x {h1:.1f} mm turned by 90 deg")


def choose_rotation(beds: dict[int, Marks], sheet_mm) -> int:
    """0 when the frame fits the bed as drawn, else 90 when it fits turned; refused otherwise,
    naming the bed needed in both orientations."""
    for deg in (0, 90):
        if _fits(beds[deg], sheet_mm):
            return deg
    raise bed_refusal(beds, sheet_mm)


def check_bed(part_bounds, longest_label: str, *, hole_diameter_mm: float, sheet_mm) -> int:
    """The rotation the cut files use (see :func:`choose_rotation`)."""
    return choose_rotation(needed_beds(part_bounds, longest_label, hole_diameter_mm=hole_diameter_mm), sheet_mm)


@dataclass(frozen=True)
class Placement:
    """How the part lies on the bed: turned by ``rotated_deg`` (0 or 90, counter-clockwise about
    O) with ``marks`` laid out round it; every coordinate of the cut files is in this frame."""

    rotated_deg: int
    marks: Marks

    def point(self, p) -> tuple[float, float]:
        x, y = float(p[0]), float(p[1])
        return (x, y) if self.rotated_deg == 0 else (-y, x)

    def geom(self, g):
        if self.rotated_deg == 0 or g is None:
            return g
        return affinity.rotate(g, self.rotated_deg, origin=(0.0, 0.0))

    def line(self, ln):
        return tuple(self.point(p) for p in ln)


def placement_for(fab) -> Placement:
    """The placement of :func:`leaffab.asbuilt.fabricate`'s result on its bed."""
    from leaffab.fabrication.cutset import layer_label

    d = fab.design
    longest = max((layer_label(d, s, fab.kerf_mm) for s in fab.stack), key=len)
    f = d.fabrication
    beds = needed_beds(fab.plan.outline.bounds, longest, hole_diameter_mm=f.pin_diameter_mm + f.pin_clearance_mm)
    deg = choose_rotation(beds, f.sheet_mm)
    if deg == 0:
        return Placement(0, fab.marks)
    return Placement(deg, beds[deg])


def stock_box(geoms, marks: Marks):
    """(patch, window) for a loose layer whose parts ``geoms`` are small (see :data:`SMALL_STOCK`),
    else (None, None): the patch is their bounding box grown by :data:`STOCK_MARGIN_MM`, the
    carrier's window the box grown by :data:`WINDOW_MARGIN_MM`."""
    from shapely.geometry import box

    geoms = [g for g in geoms if g is not None and not g.is_empty]
    if not geoms:
        return None, None
    x0, y0, x1, y1 = shapely.union_all(geoms).bounds
    fw, fh = marks.size_mm
    patch = box(x0 - STOCK_MARGIN_MM, y0 - STOCK_MARGIN_MM, x1 + STOCK_MARGIN_MM, y1 + STOCK_MARGIN_MM)
    if patch.area > SMALL_STOCK * fw * fh:
        return None, None
    window = box(x0 - WINDOW_MARGIN_MM, y0 - WINDOW_MARGIN_MM, x1 + WINDOW_MARGIN_MM, y1 + WINDOW_MARGIN_MM)
    return patch, window
