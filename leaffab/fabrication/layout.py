"""One drawing per layer, in the shared frame, its layers in the order a laser shop cuts them:
``REGISTRATION`` (the pin holes, cut first on a loose sheet, switched off for any cut on the stack),
``ENGRAVE`` (label, 10 mm scale square), ``CUT`` (pieces as closed polylines, perforation cuts as
lines), on the adhesive that keeps liner strips ``LINER``, and ``FRAME`` (the sheet outline that
trims a loose sheet, last because it encloses everything). Inside each layer the drawing model
puts inner features before the outlines that enclose them (:func:`leaffab.drawing.inner_first`)."""

from __future__ import annotations

from shapely.geometry import Polygon
from shapely.geometry.polygon import orient

from leaffab.drawing import BLACK, BLUE, GREEN, MAGENTA, RED, Circle, Drawing, DrawingLayer, Line, Polyline, Text
from leaffab.fabrication.marks import SCALE_MM, TEXT_HEIGHT_MM

COLORS = {"REGISTRATION": MAGENTA, "CUT": RED, "FRAME": BLUE, "ENGRAVE": BLACK, "LINER": GREEN}


def polygon_polylines(poly: Polygon) -> list[Polyline]:
    """Exterior counter-clockwise, then each hole, as closed polylines (no repeated end point)."""
    p = orient(poly, 1.0)
    rings = [p.exterior, *p.interiors]
    return [Polyline(tuple((float(x), float(y)) for x, y in list(r.coords)[:-1]), closed=True) for r in rings]


def _rect(x0: float, y0: float, x1: float, y1: float) -> Polyline:
    return Polyline(((x0, y0), (x1, y0), (x1, y1), (x0, y1)), closed=True)


def layer_drawing(fab, lc, *, label: str) -> Drawing:
    """The drawing of one (kerf-compensated) layer ``lc`` of fabrication ``fab``."""
    m = fab.marks
    h = fab.kerf_mm / 2
    # pieces held by tabs are not cut round: the waste around them is
    outlines = lc.waste if lc.waste else lc.pieces
    # perforations first: with the strips held by tabs no outline encloses them, and they must
    # still be cut while the strip is held by the whole sheet
    cut = [Line(a, b) for a, b in lc.lines] + [pl for p in outlines for pl in polygon_polylines(p)]
    x0, y0, x1, y1 = m.frame_mm
    pins = [Circle(c, m.hole_radius_mm - h) for c in m.holes]
    frame = [_rect(x0 - h, y0 - h, x1 + h, y1 + h)]
    sx, sy = m.scale_origin
    engrave = [_rect(sx, sy, sx + SCALE_MM, sy + SCALE_MM), Text(m.label_insert, label, TEXT_HEIGHT_MM),
               Text((sx, sy + SCALE_MM + 1.5), f"{SCALE_MM:g} mm", TEXT_HEIGHT_MM * 0.7)]
    layers = [DrawingLayer("REGISTRATION", COLORS["REGISTRATION"], tuple(pins)),
              DrawingLayer("ENGRAVE", COLORS["ENGRAVE"], tuple(engrave)),
              DrawingLayer("CUT", COLORS["CUT"], tuple(cut))]
    if lc.liner:
        layers.append(DrawingLayer("LINER", COLORS["LINER"], tuple(pl for p in lc.liner for pl in polygon_polylines(p))))
    layers.append(DrawingLayer("FRAME", COLORS["FRAME"], tuple(frame)))
    bounds = (x0 - h, y0 - h, x1 + h, y1 + h)
    return Drawing(title=f"{fab.design.name} layer {lc.layer.name}", bounds_mm=bounds, layers=tuple(layers))
