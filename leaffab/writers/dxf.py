"""DXF writer: R2010 (default) or R12, millimetres, closed polylines, explicit colours,
byte-reproducible.

ezdxf is the only DXF library leaffab uses, and only here. In R2010 every entity carries its
layer's colour twice, as the nearest ACI index (for cutters that read only ACI) and as true colour,
so a reader's layer-colour mapping can never change what is cut. R12 (AC1009), for RDWorks and
other older laser programs, has neither true colour nor units nor LWPOLYLINE: entities carry the
ACI index, polylines are 2-D POLYLINEs, and labels are their glyph outlines (closed polylines, see
:mod:`leaffab.writers.textpaths`) since those programs do not read TEXT; coordinates are mm.
"""

from __future__ import annotations

import io

from leaffab.drawing import Circle, Drawing, Line, Polyline, Text

VERSIONS = ("R2010", "R12")

_ACI = {(255, 0, 0): 1, (255, 255, 0): 2, (0, 255, 0): 3, (0, 255, 255): 4, (0, 0, 255): 5,
        (255, 0, 255): 6, (0, 0, 0): 7, (255, 255, 255): 7, (255, 128, 0): 30}
_DIGITS = 6
"""Coordinates are rounded to 1 nm so that float noise below that never reaches the file."""


def _aci(rgb: tuple[int, int, int]) -> int:
    """ACI index of a layer colour (orange is ACI 30, RGB 255 127 0); other colours fall back to 7
    (their true colour still says exactly what they are)."""
    return _ACI.get(tuple(rgb), 7)


def _p(pt) -> tuple[float, float]:
    return (round(float(pt[0]), _DIGITS) + 0.0, round(float(pt[1]), _DIGITS) + 0.0)


def render_dxf(drawing: Drawing, *, version: str = "R2010") -> bytes:
    """Render a drawing to DXF R2010 bytes (ASCII, UTF-8).

    ``version`` is "R2010" or "R12" (see the module docstring). In R2010 ``$INSUNITS`` = 4 (mm) and
    ``$MEASUREMENT`` = 1 (metric) are set explicitly; one DXF layer per drawing layer, in drawing
    order. Creation/update dates, GUIDs and ezdxf's own marker are fixed
    (ezdxf's ``write_fixed_meta_data_for_testing`` switch, set only while this function runs) and
    handles are allocated in entity order, so the same drawing always gives the same bytes.

    Examples
    --------
    >>> from leaffab.drawing import Drawing, DrawingLayer, Line, RED
    >>> d = Drawing("t", (0, 0, 10, 5), (DrawingLayer("CUT", RED, (Line((0, 0), (10, 5)),)),))
    >>> render_dxf(d) == render_dxf(d)
    True
    """
    from leaffab.thirdparty import import_ezdxf

    if version not in VERSIONS:
        raise ValueError(f"unknown DXF version {version!r}")
    ezdxf = import_ezdxf()  # never fails on an unreadable home folder (ezdxf reads its config there)
    previous = ezdxf.options.write_fixed_meta_data_for_testing
    ezdxf.options.write_fixed_meta_data_for_testing = True
    try:
        return _render_r12(ezdxf, drawing) if version == "R12" else _render(ezdxf, drawing)
    finally:
        ezdxf.options.write_fixed_meta_data_for_testing = previous


def _render(ezdxf, drawing: Drawing) -> bytes:
    doc = ezdxf.new("R2010", setup=False, units=4)
    doc.header["$INSUNITS"] = 4
    doc.header["$MEASUREMENT"] = 1
    x0, y0, x1, y1 = drawing.bounds_mm
    doc.header["$LIMMIN"] = _p((x0, y0))
    doc.header["$LIMMAX"] = _p((x1, y1))
    msp = doc.modelspace()
    for layer in drawing.layers:
        aci = _aci(layer.color)
        dl = doc.layers.add(layer.name, color=aci)
        dl.rgb = layer.color
        attribs = {"layer": layer.name, "color": aci}
        for ent in layer.entities:
            if isinstance(ent, Polyline):
                e = msp.add_lwpolyline([_p(q) for q in ent.points], format="xy", close=ent.closed,
                                       dxfattribs=attribs)
            elif isinstance(ent, Line):
                e = msp.add_line(_p(ent.start), _p(ent.end), dxfattribs=attribs)
            elif isinstance(ent, Circle):
                e = msp.add_circle(_p(ent.center), round(ent.radius, _DIGITS), dxfattribs=attribs)
            elif isinstance(ent, Text):
                e = msp.add_text(ent.text, height=ent.height_mm, dxfattribs=attribs)
                e.dxf.insert = _p(ent.insert)
            else:
                raise TypeError(f"cannot write {type(ent).__name__} to DXF")
            e.rgb = layer.color
    msp.dxf.extmin = (*_p((x0, y0)), 0.0)
    msp.dxf.extmax = (*_p((x1, y1)), 0.0)
    # ezdxf registers the CLASS of every entity type in use while writing, iterating a set, so
    # the CLASSES section order would follow the process's string-hash seed; register them now,
    # in one sorted order, so write() finds nothing left to add.
    doc.commit_pending_changes()
    doc.classes.add_required_classes(doc.dxfversion)
    doc.classes.classes = dict(sorted(doc.classes.classes.items()))
    buf = io.StringIO()
    doc.write(buf)
    return doc.encode(buf.getvalue())


def _render_r12(ezdxf, drawing: Drawing) -> bytes:
    from leaffab.writers.textpaths import outline_text

    import logging

    # ezdxf.new always sets $INSUNITS and warns that R12 cannot hold it; R12 has no units at all
    log = logging.getLogger("ezdxf")
    level = log.level
    log.setLevel(logging.ERROR)
    try:
        doc = ezdxf.new("R12", setup=False)
    finally:
        log.setLevel(level)
    x0, y0, x1, y1 = drawing.bounds_mm
    doc.header["$LIMMIN"] = _p((x0, y0))
    doc.header["$LIMMAX"] = _p((x1, y1))
    doc.header["$EXTMIN"] = (*_p((x0, y0)), 0.0)
    doc.header["$EXTMAX"] = (*_p((x1, y1)), 0.0)
    msp = doc.modelspace()
    for layer in drawing.layers:
        aci = _aci(layer.color)
        doc.layers.add(layer.name, color=aci)
        attribs = {"layer": layer.name, "color": aci}
        for ent in outline_text(layer.entities):
            if isinstance(ent, Polyline):
                msp.add_polyline2d([_p(q) for q in ent.points], close=ent.closed, dxfattribs=attribs)
            elif isinstance(ent, Line):
                msp.add_line(_p(ent.start), _p(ent.end), dxfattribs=attribs)
            elif isinstance(ent, Circle):
                msp.add_circle(_p(ent.center), round(ent.radius, _DIGITS), dxfattribs=attribs)
            else:
                raise TypeError(f"cannot write {type(ent).__name__} to DXF R12")
    buf = io.StringIO()
    doc.write(buf)
    return doc.encode(buf.getvalue())
