"""SVG writer: page sized in mm with a matching viewBox, one Inkscape layer per drawing layer,
hairline strokes, exact colours, y flipped so the drawing's y-up coordinates keep their shape.

svgwrite is unmaintained, so it stays behind this one function.
"""

from __future__ import annotations

import io

import svgwrite

from leaffab.drawing import Circle, Drawing, Line, Polyline, Text, fmt

HAIRLINE_MM = 0.025
OPACITY_DIGITS = 10
"""Decimals of a line's ``stroke-opacity``: Origami Simulator folds a crease to opacity x 180 deg,
so 10 decimals hold the target angle to 2e-8 deg."""
INKSCAPE_NS = "http://www.inkscape.org/namespaces/inkscape"


def _hex(rgb: tuple[int, int, int]) -> str:
    return "#{:02x}{:02x}{:02x}".format(*rgb)


def render_svg(drawing: Drawing, *, stroke_mm: float = HAIRLINE_MM, digits: int = 4) -> bytes:
    """Render a drawing to SVG bytes.

    One user unit is one mm: ``width``/``height`` are given in mm and the viewBox spans the same
    numbers, so the file opens at true scale in Inkscape, browsers and laser-cutter software.
    Coordinates carry ``digits`` decimals of a mm.

    Examples
    --------
    >>> from leaffab.drawing import Drawing, DrawingLayer, Line, RED
    >>> d = Drawing("t", (0, 0, 10, 5), (DrawingLayer("CUT", RED, (Line((0, 0), (10, 5)),)),))
    >>> b'width="10mm"' in render_svg(d)
    True
    """
    x0, y0, x1, y1 = drawing.bounds_mm
    w, h = x1 - x0, y1 - y0

    def tx(p):
        return (fmt(p[0] - x0, digits), fmt(y1 - p[1], digits))

    dwg = svgwrite.Drawing(size=(f"{fmt(w)}mm", f"{fmt(h)}mm"), profile="full", debug=False)
    dwg.attribs["viewBox"] = f"0 0 {fmt(w)} {fmt(h)}"
    dwg.attribs["xmlns:inkscape"] = INKSCAPE_NS
    dwg.set_desc(title=drawing.title)
    for layer in drawing.layers:
        color = _hex(layer.color)
        g = dwg.g(id=f"layer-{layer.name}", fill="none", stroke=color, stroke_width=fmt(stroke_mm))
        g.attribs["inkscape:groupmode"] = "layer"
        g.attribs["inkscape:label"] = layer.name
        for ent in layer.entities:
            if isinstance(ent, Line):
                (ax, ay), (bx, by) = tx(ent.start), tx(ent.end)
                line = dwg.line(start=(ax, ay), end=(bx, by))
                if ent.opacity is not None:
                    line.attribs["stroke-opacity"] = fmt(ent.opacity, OPACITY_DIGITS)
                g.add(line)
            elif isinstance(ent, Polyline):
                # svgwrite rebuilds the points attribute from ``points`` when it serialises, so the
                # formatted coordinates go there (as strings, to keep fmt's fixed format).
                pts = [tx(p) for p in ent.points]
                g.add(dwg.polygon(points=pts) if ent.closed else dwg.polyline(points=pts))
            elif isinstance(ent, Circle):
                cx, cy = tx(ent.center)
                g.add(dwg.circle(center=(cx, cy), r=fmt(ent.radius, digits)))
            elif isinstance(ent, Text):
                x, y = tx(ent.insert)
                t = dwg.text(ent.text, insert=(x, y), fill=color, stroke="none")
                t.attribs["font-size"] = fmt(ent.height_mm)
                t.attribs["font-family"] = "sans-serif"
                g.add(t)
            else:
                raise TypeError(f"cannot write {type(ent).__name__} to SVG")
        dwg.add(g)
    buf = io.StringIO()
    dwg.write(buf, pretty=True, indent=1)
    return buf.getvalue().encode("utf-8")
