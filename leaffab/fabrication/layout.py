"""One drawing per layer, in the shared frame, its layers in the order a laser shop cuts them:
``REGISTRATION`` (the pin holes, cut first on a loose sheet, switched off for any cut on the stack),
``ENGRAVE`` (label, 10 mm scale square), ``TEST`` (the test squares' cut on the stack, run alone
before the leaf's), ``KISS`` (kiss cuts: through an adhesive and the liner on the laser's side, the
liner under it left whole), ``CUT`` (through: pieces as closed polylines, perforation cuts and
band-end cuts as lines), ``LINER`` (through a top liner only), ``WINDOW`` (the opening of a small
layer's carrier sheet) and ``FRAME`` (the sheet outline that trims a loose sheet, last because it
encloses everything). Inside each layer the drawing model puts inner features before the outlines
that enclose them (:func:`leaffab.drawing.inner_first`). A layer laid face down is drawn mirrored
about the frame's centre line, so that, turned over, its holes fit the pins (docs/model.md §8)."""

from __future__ import annotations

from shapely.geometry import Polygon
from shapely.geometry.polygon import orient

from leaffab.drawing import (BLACK, BLUE, CYAN, GREEN, MAGENTA, ORANGE, RED, YELLOW, Circle, Drawing, DrawingLayer,
                             LaserParams, Line, Polyline, Text)
from leaffab.fabrication.marks import CHAR_WIDTH, SCALE_MM, TEXT_HEIGHT_MM

COLORS = {"REGISTRATION": MAGENTA, "CUT": RED, "FRAME": BLUE, "ENGRAVE": BLACK, "LINER": GREEN, "KISS": ORANGE,
          "TEST": CYAN, "WINDOW": YELLOW}
ORDER = ("REGISTRATION", "ENGRAVE", "TEST", "KISS", "CUT", "LINER", "WINDOW", "FRAME")
"""Laser layers in file order: a small layer's carrier window encloses its cuts, so it comes after
them (it is cut in a run of its own before the patch is taped under it)."""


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


def _path_entities(geoms) -> list:
    out = []
    for g in geoms:
        if g.geom_type == "Polygon":
            out += polygon_polylines(g)
        elif g.geom_type == "LineString":
            pts = tuple((float(x), float(y)) for x, y in g.coords)
            out.append(Line(pts[0], pts[1]) if len(pts) == 2 else Polyline(pts, closed=False))
        else:
            raise TypeError(g.geom_type)
    return out


def _mirrored(ent, xc: float):
    def m(p):
        return (2 * xc - p[0], p[1])

    if isinstance(ent, Polyline):
        pts = tuple(m(p) for p in ent.points)
        # keep closed outlines counter-clockwise, as they are written unmirrored
        return Polyline(tuple(reversed(pts)) if ent.closed else pts, closed=ent.closed)
    if isinstance(ent, Line):
        return Line(m(ent.start), m(ent.end), ent.opacity)
    if isinstance(ent, Circle):
        return Circle(m(ent.center), ent.radius)
    # text stays readable: its extent is mirrored, not its glyphs; the extent is estimated a quarter
    # wider than the frame's sizing estimate (DejaVu Sans runs about 5 % wider), so the mirrored label
    # ends clear of the hole it started beside (measuring the glyphs would import matplotlib here)
    width = TEXT_WIDE * CHAR_WIDTH * ent.height_mm * len(ent.text)
    return Text((2 * xc - ent.insert[0] - width, ent.insert[1]), ent.text, ent.height_mm)


TEXT_WIDE = 1.25
CORNER_MM = 5.0


def corner_marks(bounds) -> list[Polyline]:
    """Four open L-shaped marks at the corners of a rectangle (an engraved outline would enclose
    the cuts inside it and so come before them in a file that lists inner features first)."""
    x0, y0, x1, y1 = bounds
    c = CORNER_MM
    return [Polyline(((x0 + c, y0), (x0, y0), (x0, y0 + c)), closed=False),
            Polyline(((x1 - c, y0), (x1, y0), (x1, y0 + c)), closed=False),
            Polyline(((x1, y1 - c), (x1, y1), (x1 - c, y1)), closed=False),
            Polyline(((x0 + c, y1), (x0, y1), (x0, y1 - c)), closed=False)]


def laser_params(design, material: str, kind: str) -> LaserParams:
    """The design's starting settings for cutting ``material`` to depth ``kind`` (``[[laser]]``)."""
    s = design.laser_setting(material, kind)
    return LaserParams(s.speed_mm_s, s.power_pct, s.passes)


def carrier_material(plan) -> str:
    """What a small layer's carrier sheet is: a sheet of the first paper's card."""
    return next(s.spec.material for s in plan.fab.stack if s.role == "panel")


def sheet_drawing(plan, sheet, *, label: str) -> Drawing:
    """The drawing of one layer of the shop plan ``plan`` (:mod:`leaffab.fabrication.shop`): every
    laser layer its process uses, with the design's starting laser settings, mirrored when the
    layer is laid face down."""
    m = plan.marks
    h = plan.kerf_mm / 2
    proc = sheet.process
    design = plan.fab.design
    x0, y0, x1, y1 = m.frame_mm
    sx, sy = m.scale_origin
    engrave = [_rect(sx, sy, sx + SCALE_MM, sy + SCALE_MM), Text(m.label_insert, label, TEXT_HEIGHT_MM),
               Text((sx, sy + SCALE_MM + 1.5), f"{SCALE_MM:g} mm", TEXT_HEIGHT_MM * 0.7)]
    if sheet.patch is not None:
        engrave += corner_marks(sheet.patch.bounds)  # where the patch is taped on the carrier card
    if proc.mirrored:
        lx, ly = m.label_insert
        what = "patch up" if proc.carrier else "adhesive up"
        engrave.append(Text((lx, ly + TEXT_HEIGHT_MM + 1.0), f"MIRRORED: cut it {what}, turn it over onto the pins",
                            TEXT_HEIGHT_MM * 0.7))
    entities = {
        "REGISTRATION": [Circle(c, plan.hole_path_radius_mm) for c in plan.holes],
        "ENGRAVE": engrave,
        "FRAME": polygon_polylines(plan.frame_path),
    }
    for name, geoms in sheet.paths.items():
        entities[name] = _path_entities(geoms)
    material = sheet.layer.spec.material
    on_carrier = {"REGISTRATION", "ENGRAVE", "WINDOW", "FRAME"} if proc.carrier else set()
    layers = []
    for name in ORDER:
        if name not in proc.laser_layers or not entities.get(name):
            continue
        ents = entities[name]
        if proc.mirrored:
            ents = [_mirrored(e, plan.mirror_x_mm) for e in ents]
        mat = carrier_material(plan) if name in on_carrier else material
        layers.append(DrawingLayer(name, COLORS[name], tuple(ents), laser_params(design, mat, proc.kinds[name])))
    bounds = (x0 - h, y0 - h, x1 + h, y1 + h)
    return Drawing(title=f"{design.name} layer {sheet.name}", bounds_mm=bounds, layers=tuple(layers))
