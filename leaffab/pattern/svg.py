"""The crease pattern as a drawing in Origami Simulator's colour convention: mountain red,
valley blue, border black (https://origamisimulator.org, "Design Tips"), each crease carrying its
target fold angle as stroke opacity, |angle| / 180 deg: Origami Simulator's SVG import reads a
line's opacity times its stroke-opacity and folds a mountain to -180 x that, a valley to +180 x
that (its js/pattern.js, ``getOpacity`` and the mountain and valley filters); a crease without
opacity folds towards +-180 deg."""

from __future__ import annotations

from leaffab.drawing import BLACK, BLUE, RED, Drawing, DrawingLayer, Line
from leaffab.pattern.geometry import CreasePattern

MARGIN_MM = 5.0


def crease_pattern_drawing(pattern: CreasePattern, *, title: str = "leaf-out crease pattern",
                           fold_angles_rad=None) -> Drawing:
    """Mountain, valley and border lines of the flat pattern, one drawing layer each; with
    ``fold_angles_rad`` (one per edge) every crease line carries ``|angle| / pi`` as opacity."""
    import math

    groups: dict[str, list[Line]] = {"M": [], "V": [], "B": []}
    v = pattern.vertices_mm
    for e, ((a, b), asg) in enumerate(zip(pattern.edges, pattern.edges_assignment)):
        opacity = None
        if fold_angles_rad is not None and asg in "MV":
            opacity = min(abs(float(fold_angles_rad[e])) / math.pi, 1.0)
        groups[asg].append(Line((float(v[a, 0]), float(v[a, 1])), (float(v[b, 0]), float(v[b, 1])), opacity))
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


def crease_pattern_svg(pattern: CreasePattern, *, title: str = "leaf-out crease pattern",
                       fold_angles_rad=None) -> bytes:
    """:func:`crease_pattern_drawing` as SVG bytes, at :data:`DIGITS` decimals; ``fold_angles_rad``
    (one per edge, the FOLD file's: :func:`leaffab.exports.fold_target.target_fold_angles_rad`)
    gives the lines their opacity. The caller computes them, since the fold target is the energy
    landscape's and the pattern layer sits below it."""
    from leaffab.writers.svg import render_svg

    return render_svg(crease_pattern_drawing(pattern, title=title, fold_angles_rad=fold_angles_rad), digits=DIGITS)
