"""Write the golden cut geometry of the two bundled designs: ``tests/golden/<design>.json.gz``.

Run ``python tests/make_golden.py`` from the repository root after a change to the laminate that
is meant (and say in the commit why the geometry moved): it cuts the prototype and the theory
design into DXF, reads every layer file back with ezdxf (as written: kerf-compensated, placed on the
bed, mirrored where the file is) and keeps, per layer and laser layer, the closed outlines as
polygons, the open paths as lines and the circles as (centre, radius), in well-known binary
(shapely), base64 in gzipped JSON, coordinates as written (1e-6 mm). tests/test_cut_golden.py
compares each new cut with them geometrically.
"""

from __future__ import annotations

import base64
import gzip
import json
import sys
import tempfile
from pathlib import Path

GOLDEN = Path(__file__).resolve().parent / "golden"
DESIGNS = ("paper-prototype", "theory-identical-kappa")


def read_geometry(path) -> dict:
    """{laser layer: {"polygons": MultiPolygon, "lines": MultiLineString, "circles": [[x, y, r]]}}
    of one DXF file as written."""
    import ezdxf
    from shapely.geometry import LineString, MultiLineString, MultiPolygon, Polygon

    out: dict[str, dict] = {}
    for e in ezdxf.readfile(path).modelspace():
        d = out.setdefault(e.dxf.layer, {"polygons": [], "lines": [], "circles": []})
        kind = e.dxftype()
        if kind == "LWPOLYLINE":
            pts = [(x, y) for x, y, *_ in e.get_points("xy")]
            (d["polygons"] if e.closed else d["lines"]).append(Polygon(pts) if e.closed else LineString(pts))
        elif kind == "LINE":
            d["lines"].append(LineString([tuple(e.dxf.start)[:2], tuple(e.dxf.end)[:2]]))
        elif kind == "CIRCLE":
            d["circles"].append([e.dxf.center[0], e.dxf.center[1], e.dxf.radius])
    return {k: {"polygons": MultiPolygon(v["polygons"]), "lines": MultiLineString(v["lines"]),
                "circles": v["circles"]} for k, v in out.items()}


def encode(geom) -> str:
    return base64.b64encode(geom.wkb).decode()


def decode(text: str):
    from shapely import wkb

    return wkb.loads(base64.b64decode(text))


def cut_geometry(design_path) -> dict:
    """{layer: {laser layer: geometry}} of a design cut into DXF now."""
    from leaffab.cli import main

    with tempfile.TemporaryDirectory() as tmp:
        if main(["cut", str(design_path), "-o", tmp, "--format", "dxf"]) != 0:
            raise SystemExit(f"cutting {design_path} failed")
        manifest = json.loads((Path(tmp) / "manifest.json").read_text())
        return {e["name"]: read_geometry(Path(tmp) / f"{e['name']}.dxf") for e in manifest["layers"]}


def main() -> int:
    from leaffab.resources import template_path

    GOLDEN.mkdir(exist_ok=True)
    for name in DESIGNS:
        geo = cut_geometry(template_path(name))
        data = {layer: {ll: {"polygons": encode(g["polygons"]), "lines": encode(g["lines"]), "circles": g["circles"]}
                        for ll, g in sorted(layers.items())} for layer, layers in geo.items()}
        target = GOLDEN / f"{name}.json.gz"
        # mtime 0: the same geometry gives the same bytes
        target.write_bytes(gzip.compress(json.dumps(data, sort_keys=True).encode(), mtime=0))
        print(target, f"{target.stat().st_size / 1024:.0f} kB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
