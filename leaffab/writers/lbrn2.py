"""LightBurn project writer (``.lbrn2``, the XML project format of LightBurn 1.x/2.x).

One ``<CutSetting type="Cut">`` (a LightBurn layer) per drawing layer, named after it, with a
``priority`` in drawing order so that LightBurn's default "order by layer" cuts the layers in the
order leaffab lists them; its ``index`` is the LightBurn palette colour nearest the layer's colour
(00 black, 01 blue, 02 red, 03 green, ...). Entities become ``<Shape>`` elements in drawing order:
polylines and lines ``Type="Path"`` (``VertList`` of ``V x y`` vertices without Bezier handles,
``PrimList`` of ``L a b`` line primitives), circles ``Type="Ellipse"``, labels their glyph outlines
(:mod:`leaffab.writers.textpaths`). Coordinates are mm, y up, moved so the drawing's lower-left
corner is at the origin (the same shift on every layer, so layers still register).

Each CutSetting carries, when the drawing layer has them (:class:`~leaffab.drawing.LaserParams`),
``minPower``/``maxPower`` (percent), ``speed`` (mm/s) and ``numPasses``, in the element order of
projects saved by LightBurn 1.4 (index, name, minPower, maxPower, minPower2, maxPower2, speed,
numPasses, priority). The project opens with the ``VariableText`` and ``UIPrefs`` blocks such
projects carry: the cut planner orders by layer first (``Optimize_ByLayer`` 0), then by shape
priority (``Optimize_ByPriority`` 1), and cuts inner shapes first (``Optimize_InnerToOuter`` 1), so
the layers run in the order leaffab lists them and a part is never freed before what lies inside it.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

from leaffab import __version__
from leaffab.drawing import Circle, Drawing, Line, Polyline, fmt

PALETTE = ((0, 0, 0), (0, 0, 255), (255, 0, 0), (0, 224, 0), (208, 208, 0), (255, 128, 0), (0, 224, 224),
           (255, 0, 255), (180, 180, 180), (0, 0, 160))
"""LightBurn's first palette colours, by layer index (LightBurn documentation, "Color Palette")."""

_DIGITS = 6

UI_PREFS = (("Optimize_ByLayer", "0"), ("Optimize_ByGroup", "-1"), ("Optimize_ByPriority", "1"),
            ("Optimize_WhichDirection", "0"), ("Optimize_InnerToOuter", "1"), ("Optimize_ByDirection", "0"),
            ("Optimize_ReduceTravel", "1"), ("Optimize_HideBacklash", "0"), ("Optimize_ReduceDirChanges", "0"),
            ("Optimize_ChooseCorners", "0"), ("Optimize_AllowReverse", "1"), ("Optimize_RemoveOverlaps", "0"),
            ("Optimize_OptimalEntryPoint", "0"), ("Optimize_OverlapDist", "0.025"))
"""The cut planner's preferences, the fourteen of LightBurn's own projects (their default values),
in their order."""


def palette_indices(colors) -> list[int]:
    """A distinct LightBurn layer index per colour: the nearest palette colour not yet taken."""
    taken: list[int] = []
    for rgb in colors:
        free = [i for i in range(len(PALETTE)) if i not in taken] or [len(taken)]
        taken.append(min(free, key=lambda i: sum((a - b) ** 2 for a, b in zip(PALETTE[i % len(PALETTE)], rgb))))
    return taken


def render_lbrn2(drawing: Drawing) -> bytes:
    """Render a drawing to a LightBurn project (UTF-8 XML bytes).

    Examples
    --------
    >>> from leaffab.drawing import Drawing, DrawingLayer, Line, RED
    >>> d = Drawing("t", (0, 0, 10, 5), (DrawingLayer("CUT", RED, (Line((0, 0), (10, 5)),)),))
    >>> b'<name Value="CUT" />' in render_lbrn2(d)
    True
    """
    from leaffab.writers.textpaths import outline_text

    x0, y0, _, _ = drawing.bounds_mm

    def num(v: float) -> str:
        return fmt(v, _DIGITS)

    def vert(p) -> str:
        return f"V{num(p[0] - x0)} {num(p[1] - y0)}c0x1c1x1"

    root = ET.Element("LightBurnProject", {"AppVersion": "1.7.00", "FormatVersion": "1", "MaterialHeight": "0",
                                           "MirrorX": "False", "MirrorY": "False"})
    vt = ET.SubElement(root, "VariableText")
    for tag, value in (("Start", "0"), ("End", "999"), ("Current", "0"), ("Increment", "1"), ("AutoAdvance", "0")):
        ET.SubElement(vt, tag, {"Value": value})
    prefs = ET.SubElement(root, "UIPrefs")
    for tag, value in UI_PREFS:
        ET.SubElement(prefs, tag, {"Value": value})
    indices = palette_indices(layer.color for layer in drawing.layers)
    for priority, (layer, index) in enumerate(zip(drawing.layers, indices)):
        cs = ET.SubElement(root, "CutSetting", {"type": "Cut"})
        ET.SubElement(cs, "index", {"Value": str(index)})
        ET.SubElement(cs, "name", {"Value": layer.name})
        if layer.laser is not None:
            power = fmt(layer.laser.power_pct, 3)
            for tag in ("minPower", "maxPower", "minPower2", "maxPower2"):
                ET.SubElement(cs, tag, {"Value": power})
            ET.SubElement(cs, "speed", {"Value": fmt(layer.laser.speed_mm_s, 3)})
            ET.SubElement(cs, "numPasses", {"Value": str(int(layer.laser.passes))})
        ET.SubElement(cs, "priority", {"Value": str(priority)})
    shape_id = 0
    for layer, index in zip(drawing.layers, indices):
        for ent in outline_text(layer.entities):
            if isinstance(ent, Circle):
                s = ET.SubElement(root, "Shape", {"Type": "Ellipse", "CutIndex": str(index), "Rx": num(ent.radius),
                                                  "Ry": num(ent.radius)})
                ET.SubElement(s, "XForm").text = f"1 0 0 1 {num(ent.center[0] - x0)} {num(ent.center[1] - y0)}"
                continue
            if isinstance(ent, Line):
                pts, closed = (ent.start, ent.end), False
            elif isinstance(ent, Polyline):
                pts, closed = ent.points, ent.closed
            else:
                raise TypeError(f"cannot write {type(ent).__name__} to LightBurn")
            # LightBurn 2 drops shapes without vertex/primitive list ids and merges shapes sharing one
            s = ET.SubElement(root, "Shape", {"Type": "Path", "CutIndex": str(index), "VertID": str(shape_id),
                                              "PrimID": str(shape_id)})
            shape_id += 1
            ET.SubElement(s, "XForm").text = "1 0 0 1 0 0"
            ET.SubElement(s, "VertList").text = "".join(vert(p) for p in pts)
            n = len(pts)
            ET.SubElement(s, "PrimList").text = "".join(
                f"L{i} {(i + 1) % n}" for i in range(n if closed else n - 1))
    ET.SubElement(root, "Notes", {"ShowOnLoad": "0", "Notes": f"{drawing.title} (leaffab {__version__}); "
                                  "1 unit = 1 mm; the layers' speed and power are starting points to test on the "
                                  "test squares (assembly.md), not settings"})
    ET.indent(root, space="    ")
    body = ET.tostring(root, encoding="utf-8", xml_declaration=False)
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + body + b"\n"
