"""The crease pattern as a drawing in Origami Simulator's colour convention: mountain red,
valley blue, border black (https://origamisimulator.org, "Design Tips")."""

from __future__ import annotations

from leaffab.drawing import BLACK, BLUE, RED, Drawing, DrawingLayer, Line
from leaffab.pattern.geometry import CreasePattern

MARGIN_MM = 5.0


def crease_pattern_drawing(pattern: CreasePattern, *, title: str = "leaf-out crease pattern") -> Drawing:
    """Mountain, valley and border lines of the flat pattern, one drawing layer each."""
    groups: dict[str, list[Line]] = {"M": [], "V": [], "B": []}
    v = pattern.vertices_mm
    for (a, b), asg in zip(pattern.edges, pattern.edges_assignment):
        groups[asg].append(Line((float(v[a, 0]), float(v[a, 1])), (float(v[b, 0]), float(v[b, 1]))))
    x0, y0, x1, y1 = pattern.bounds_mm
    bounds = (x0 - MARGIN_MM, y0 - MARGIN_MM, x1 + MARGIN_MM, y1 + MARGIN_MM)
    return Drawing(
        title=title,
        bounds_mm=bounds,
        layers=(
            DrawingLayer("MOUNTAIN", RED, tuple(groups["M"])),
            DrawingLayer("VALLEY", BLUE, tuple(groups["V"])),
            DrawingLayer("BORDER", BLACK, tuple(groups["B"])),
        ),
    )


DIGITS = 7
"""Decimals of a mm in the pattern SVG: 1e-7 mm moves a 30 mm crease's direction by < 1e-8 rad, so
flat-foldability checks at 1e-6 rad (Rabbit Ear's default) see the exact Miura vertices."""


def crease_pattern_svg(pattern: CreasePattern, *, title: str = "leaf-out crease pattern") -> bytes:
    """:func:`crease_pattern_drawing` as SVG bytes, at :data:`DIGITS` decimals."""
    from leaffab.writers.svg import render_svg

    return render_svg(crease_pattern_drawing(pattern, title=title), digits=DIGITS)
