"""PDF writer: one vector page at 1:1 for laser drivers that print from a PDF (Epilog, Trotec,
Universal).

The page is the drawing's extent in mm (``bounds_mm``) with a :data:`PAGE_MARGIN_MM` margin on
every side, so that no stroke (the sheet frame lies on the extent) is cut in half at the page edge
when a driver prints it; nothing is scaled or clipped, strokes are
hairlines (0.025 mm) in each layer's exact RGB colour, and labels are their glyph outlines
(:mod:`leaffab.writers.textpaths`), stroked like every other line, so no font is embedded. Drawn with
matplotlib's PDF backend (already a dependency; it writes exact-size vector pages), one
``Line2D``/``Polygon``/``Circle`` per entity in drawing order. The document information carries no
date, so the same drawing always gives the same bytes.
"""

from __future__ import annotations

import io

from leaffab.drawing import Circle, Drawing, Line, Polyline

HAIRLINE_MM = 0.025
PAGE_MARGIN_MM = 5.0
"""Blank margin round the drawing's extent: printers and drivers do not print the page edge, and a
line on it shows half its width."""
MM_PER_INCH = 25.4
PT_PER_INCH = 72.0


def render_pdf(drawing: Drawing, *, stroke_mm: float = HAIRLINE_MM) -> bytes:
    """Render a drawing to a one-page PDF, 1 mm on the page per mm of the drawing.

    Examples
    --------
    >>> from leaffab.drawing import Drawing, DrawingLayer, Line, RED
    >>> d = Drawing("t", (0, 0, 10, 5), (DrawingLayer("CUT", RED, (Line((0, 0), (10, 5)),)),))
    >>> render_pdf(d)[:5], render_pdf(d) == render_pdf(d)
    (b'%PDF-', True)
    """
    import matplotlib
    from matplotlib.backends.backend_pdf import FigureCanvasPdf
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle as CirclePatch
    from matplotlib.patches import Polygon as PolygonPatch

    from leaffab.writers.textpaths import outline_text

    m = PAGE_MARGIN_MM
    x0, y0, x1, y1 = drawing.bounds_mm
    x0, y0, x1, y1 = x0 - m, y0 - m, x1 + m, y1 + m
    w, h = x1 - x0, y1 - y0
    lw = stroke_mm / MM_PER_INCH * PT_PER_INCH
    # matplotlib simplifies long open paths (128+ vertices) by default, dropping nearly collinear vertices
    with matplotlib.rc_context({"path.simplify": False, "pdf.compression": 6}):
        fig = Figure(figsize=(w / MM_PER_INCH, h / MM_PER_INCH), dpi=72)
        FigureCanvasPdf(fig)
        fig.patch.set_visible(False)  # no white page fill: a driver would see a filled rectangle
        ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
        ax.set_axis_off()
        ax.patch.set_visible(False)
        ax.set_xlim(x0, x1)
        ax.set_ylim(y0, y1)
        ax.set_aspect("auto")
        z = 0
        for layer in drawing.layers:
            color = tuple(c / 255 for c in layer.color)
            style = {"linewidth": lw, "clip_on": False, "antialiased": False}
            for ent in outline_text(layer.entities):
                z += 1
                if isinstance(ent, Line):
                    art = Line2D([ent.start[0], ent.end[0]], [ent.start[1], ent.end[1]], color=color,
                                 solid_capstyle="butt", **style)
                    ax.add_line(art)
                elif isinstance(ent, Polyline):
                    art = PolygonPatch(ent.points, closed=ent.closed, fill=False, edgecolor=color,
                                       joinstyle="miter", **style)
                    ax.add_patch(art)
                elif isinstance(ent, Circle):
                    art = CirclePatch(ent.center, ent.radius, fill=False, edgecolor=color, **style)
                    ax.add_patch(art)
                else:
                    raise TypeError(f"cannot write {type(ent).__name__} to PDF")
                art.set_zorder(z)  # drawing order is cut order
        buf = io.BytesIO()
        fig.savefig(buf, format="pdf", metadata={"Title": drawing.title, "Creator": "leaffab",
                                                  "Producer": "leaffab", "CreationDate": None})
    return buf.getvalue()
