"""Read written cut files back with ezdxf and shapely (tests only)."""

from __future__ import annotations

import ezdxf
from shapely.geometry import LineString, Polygon


LASER_LAYERS = ("REGISTRATION", "ENGRAVE", "TEST", "KISS", "CUT", "LINER", "WINDOW", "FRAME")


def read_dxf(path, *, unmirror=None):
    """(doc, closed polylines as Polygons per layer, open paths as (layer, LineString), circles as
    (layer, centre, radius), texts as (layer, text)). Open LWPOLYLINEs (cuts across the crease bands'
    ends, the liner film's kiss cut along the band edges) are paths like LINEs. ``unmirror``: the x of
    the axis a mirrored file is mirrored about (``manifest.json`` ``mirror_axis_x_mm``), to read it
    back in the stack's frame."""
    doc = ezdxf.readfile(path)
    msp = doc.modelspace()
    polys = {name: [] for name in LASER_LAYERS}
    lines, circles, texts = [], [], []

    def xy(x, y):
        return (2 * unmirror - x, y) if unmirror is not None else (x, y)

    for e in msp:
        layer = e.dxf.layer
        if e.dxftype() == "LWPOLYLINE":
            pts = [xy(x, y) for x, y, *_ in e.get_points("xy")]
            if e.closed:
                polys[layer].append(Polygon(pts))
            else:
                lines.append((layer, LineString(pts)))
        elif e.dxftype() == "LINE":
            lines.append((layer, LineString([xy(*tuple(e.dxf.start)[:2]), xy(*tuple(e.dxf.end)[:2])])))
        elif e.dxftype() == "CIRCLE":
            circles.append((layer, xy(*tuple(e.dxf.center)[:2]), e.dxf.radius))
        elif e.dxftype() == "TEXT":
            texts.append((layer, e.dxf.text))
    return doc, polys, lines, circles, texts


def cut_folder(tmp_path_factory, design_path, *args):
    """Run ``leaffab cut`` into a fresh folder and return it."""
    from leaffab.cli import main

    out = tmp_path_factory.mktemp("cut")
    assert main(["cut", str(design_path), "-o", str(out), *args]) == 0
    return out


def dxf_in_file_order(path):
    """Every entity of a DXF as (layer, geometry) in file order: closed LWPOLYLINEs as Polygons (the
    area they enclose), open ones and LINEs as LineStrings, CIRCLEs as discs, TEXT as its insert point."""
    from shapely.geometry import Point

    out = []
    for e in ezdxf.readfile(path).modelspace():
        kind = e.dxftype()
        if kind == "LWPOLYLINE":
            pts = [(x, y) for x, y, *_ in e.get_points("xy")]
            g = Polygon(pts) if e.closed else LineString(pts)
        elif kind == "LINE":
            g = LineString([tuple(e.dxf.start)[:2], tuple(e.dxf.end)[:2]])
        elif kind == "CIRCLE":
            g = Point(tuple(e.dxf.center)[:2]).buffer(e.dxf.radius)
        elif kind == "TEXT":
            g = Point(tuple(e.dxf.insert)[:2])
        else:
            raise AssertionError(f"{path}: unexpected {kind}")
        out.append((e.dxf.layer, g))
    return out


def svg_in_file_order(path):
    """The same for an SVG, read with ElementTree (document order; y down, which leaves containment
    unchanged)."""
    import xml.etree.ElementTree as ET

    from shapely.geometry import Point

    svg = "{http://www.w3.org/2000/svg}"
    ink = "{http://www.inkscape.org/namespaces/inkscape}"
    out = []
    for g in ET.parse(path).getroot().iter(f"{svg}g"):
        layer = g.get(f"{ink}label")
        for el in g:
            tag = el.tag.removeprefix(svg)
            if tag in ("polygon", "polyline"):
                nums = [float(v) for v in el.get("points").replace(",", " ").split()]
                pts = list(zip(nums[::2], nums[1::2]))
                geom = Polygon(pts) if tag == "polygon" else LineString(pts)
            elif tag == "line":
                geom = LineString([(float(el.get("x1")), float(el.get("y1"))), (float(el.get("x2")), float(el.get("y2")))])
            elif tag == "circle":
                geom = Point(float(el.get("cx")), float(el.get("cy"))).buffer(float(el.get("r")))
            elif tag == "text":
                geom = Point(float(el.get("x")), float(el.get("y")))
            else:
                raise AssertionError(f"{path}: unexpected <{tag}>")
            out.append((layer, geom))
    return out


def pet_strips(out_dir):
    """The PET strips as cut, from ``pet.dxf`` and the tab snip lines of ``manifest.json``: the
    sheet (the FRAME outline) less every CUT waste piece is the carrier with its strips; cut along
    the snip lines, the parts that do not reach the sheet's edge are the strips."""
    import json

    from shapely import union_all
    from shapely.geometry import MultiLineString
    from shapely.ops import split

    _doc, polys, *_ = read_layer(out_dir, "pet")
    (frame,) = polys["FRAME"]
    carrier = frame.difference(union_all(polys["CUT"]))
    manifest = json.loads((out_dir / "manifest.json").read_text())
    snips = [ln for e in manifest["pet_creases"] for ln in e["tab_snip_lines_mm"]]
    if not snips:
        return []
    parts = split(carrier, MultiLineString(snips))
    return [p for p in parts.geoms if p.distance(frame.exterior) > 1.0]


def manifest_of(out_dir):
    import json

    return json.loads((out_dir / "manifest.json").read_text())


def layer_entry(out_dir, name):
    return next(e for e in manifest_of(out_dir)["layers"] if e["name"] == name)


def read_layer(out_dir, name):
    """:func:`read_dxf` of ``<name>.dxf`` in the stack's frame: a mirrored file (``mirrored`` in its
    manifest entry) is mirrored back."""
    m = manifest_of(out_dir)
    entry = next(e for e in m["layers"] if e["name"] == name)
    return read_dxf(out_dir / f"{name}.dxf", unmirror=m["mirror_axis_x_mm"] if entry["mirrored"] else None)


def _in_test_square(out_dir, geom):
    from shapely.geometry import box

    squares = [box(*b).buffer(1.0) for b in manifest_of(out_dir)["test_squares_mm"]]
    return any(sq.contains(geom) for sq in squares)


def leaf_pieces(out_dir, name):
    """The leaf's pieces of a layer as written (kerf-compensated outlines), read back from its DXF:
    the closed outlines of ``CUT`` (papers, hinge) or ``KISS`` (adhesives) outside the test squares.
    The liner film's kiss cut runs only along the band edges: its pieces are the faces that the kiss
    cut, the leaf's outline and the line the pieces keep along the free edges enclose away from the
    outline (that line: the outline taken in by the adhesive inset less half a kerf, as the pieces'
    outlines are compensated), less the crease bands' adhesive (the faces under the liner strips)."""
    from shapely.ops import polygonize, unary_union

    entry = layer_entry(out_dir, name)
    _doc, polys, lines, *_ = read_layer(out_dir, name)
    if entry["sheet"] != "liner_film":
        layer = "KISS" if "KISS" in entry["cut_kinds"] else "CUT"
        return [p for p in polys[layer] if not _in_test_square(out_dir, p)]
    m = manifest_of(out_dir)
    h = m["kerf_mm"] / 2
    (hinge,) = [p for p in read_layer(out_dir, next(e["name"] for e in m["layers"] if e["role"] == "hinge"))[1]["CUT"]]
    outline = hinge.buffer(-h, join_style="mitre") if h > 0 else hinge
    inset = m["adhesive_inset_mm"]
    inner = outline.buffer(-inset, join_style="mitre")
    rim = (inner.buffer(h, join_style="mitre", mitre_limit=5.0) if h > 0 else inner).exterior
    kiss = [ln for layer, ln in lines if layer == "KISS" and not _in_test_square(out_dir, ln)]
    faces = list(polygonize(unary_union([*kiss, rim, outline.exterior])))
    # inside the line along the free edges, and not the crease bands' adhesive (under the liner strips)
    liner = unary_union([p for p in polys["LINER"] if not _in_test_square(out_dir, p)])
    inside = Polygon(rim).buffer(1e-3)
    return [f for f in faces if f.area > 1.0 and f.within(inside) and f.intersection(liner).area < 0.1 * f.area]
