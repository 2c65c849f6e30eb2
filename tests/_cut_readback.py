"""Read written cut files back with ezdxf and shapely (tests only)."""

from __future__ import annotations

import ezdxf
from shapely.geometry import LineString, Polygon


def read_dxf(path):
    doc = ezdxf.readfile(path)
    msp = doc.modelspace()
    polys = {name: [] for name in ("CUT", "FRAME", "ENGRAVE", "LINER")}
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
