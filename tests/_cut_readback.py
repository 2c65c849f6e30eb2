"""Read written cut files back with ezdxf and shapely (tests only)."""

from __future__ import annotations

import ezdxf
from shapely.geometry import LineString, Polygon


def read_dxf(path):
    doc = ezdxf.readfile(path)
    msp = doc.modelspace()
    polys = {name: [] for name in ("REGISTRATION", "CUT", "FRAME", "ENGRAVE", "LINER")}
    lines, circles, texts = [], [], []
    for e in msp:
        layer = e.dxf.layer
        if e.dxftype() == "LWPOLYLINE":
            assert e.closed, f"{path}: open LWPOLYLINE on {layer}"
            polys[layer].append(Polygon([(x, y) for x, y, *_ in e.get_points("xy")]))
        elif e.dxftype() == "LINE":
            lines.append((layer, LineString([tuple(e.dxf.start)[:2], tuple(e.dxf.end)[:2]])))
        elif e.dxftype() == "CIRCLE":
            circles.append((layer, tuple(e.dxf.center)[:2], e.dxf.radius))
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
    area they enclose), LINEs as LineStrings, CIRCLEs as discs, TEXT as its insert point."""
    from shapely.geometry import Point

    out = []
    for e in ezdxf.readfile(path).modelspace():
        kind = e.dxftype()
        if kind == "LWPOLYLINE":
            g = Polygon([(x, y) for x, y, *_ in e.get_points("xy")])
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
            if tag == "polygon":
                nums = [float(v) for v in el.get("points").replace(",", " ").split()]
                geom = Polygon(list(zip(nums[::2], nums[1::2])))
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

    _doc, polys, *_ = read_dxf(out_dir / "pet.dxf")
    (frame,) = polys["FRAME"]
    carrier = frame.difference(union_all(polys["CUT"]))
    manifest = json.loads((out_dir / "manifest.json").read_text())
    snips = [ln for e in manifest["pet_creases"] for ln in e["tab_snip_lines_mm"]]
    if not snips:
        return []
    parts = split(carrier, MultiLineString(snips))
    return [p for p in parts.geoms if p.distance(frame.exterior) > 1.0]
