"""Text as closed outline polylines, for files whose readers must not see text entities (DXF R12
for RDWorks and other old laser programs, LightBurn projects) or should not depend on fonts.

The glyphs are DejaVu Sans as bundled with matplotlib (its ``TextPath``, curves flattened), so the
outlines are the same on every machine; they are scaled so that a capital letter is
``height_mm`` tall, the meaning of a DXF TEXT height.
"""

from __future__ import annotations

from functools import lru_cache

from leaffab.drawing import Entity, Polyline, Text


@lru_cache(maxsize=1)
def _font():
    from pathlib import Path

    from matplotlib import get_data_path
    from matplotlib.font_manager import FontProperties

    return FontProperties(fname=str(Path(get_data_path()) / "fonts" / "ttf" / "DejaVuSans.ttf"))


@lru_cache(maxsize=1)
def _cap_height() -> float:
    from matplotlib.textpath import TextPath

    return float(TextPath((0, 0), "H", size=1.0, prop=_font()).vertices[:, 1].max())


def text_polylines(text: Text) -> tuple[Polyline, ...]:
    """The glyph outlines of ``text`` (each contour one closed polyline), baseline-left at its
    insert point, in mm.

    Examples
    --------
    >>> from leaffab.drawing import Text
    >>> pl = text_polylines(Text((0.0, 0.0), "H", 3.5))
    >>> len(pl), round(max(y for p in pl for _, y in p.points), 6)
    (1, 3.5)
    """
    from matplotlib.textpath import TextPath

    scale = text.height_mm / _cap_height()
    path = TextPath((0, 0), text.text, size=1.0, prop=_font())
    x0, y0 = text.insert
    out = []
    for poly in path.to_polygons(closed_only=True):
        pts = [(round(x0 + scale * float(x), 6) + 0.0, round(y0 + scale * float(y), 6) + 0.0) for x, y in poly]
        if len(pts) > 1 and pts[0] == pts[-1]:
            pts = pts[:-1]
        if len(pts) >= 3:
            out.append(Polyline(tuple(pts), closed=True))
    return tuple(out)


def outline_text(entities) -> tuple[Entity, ...]:
    """``entities`` with every :class:`Text` replaced by its outline polylines, order kept."""
    out: list[Entity] = []
    for ent in entities:
        out.extend(text_polylines(ent) if isinstance(ent, Text) else (ent,))
    return tuple(out)
