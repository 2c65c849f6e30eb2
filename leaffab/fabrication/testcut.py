"""Two test squares of the whole stack, built with the leaf in the label band of every sheet
(docs/model.md §8), so that the first cut on the stack can be tried on the same layers before
the leaf is cut.

Each square is a crease in miniature: a straight crease line across its middle, the design's
widest crease band on either side of it, two panels of every paper layer set back from the line by
that layer's widest gap, the adhesives kept the band and the inset off the line and the inset off
the square's edges, the liner strip over the band and the inset, the hinge whole under it. The
loose sheets cut their share of the squares with their own laser layers; on the stack, ``TEST``
holds the top paper's cut of a square (its two panels and the ends of the gap between them) and the
hinge's outline of it, so a person can run ``TEST`` alone, look, and only then cut the leaf.
"""

from __future__ import annotations

from dataclasses import dataclass

from shapely.geometry import LineString, Polygon, box

from leaffab.fabrication.marks import TEXT_HEIGHT_MM

PANEL_MM = 5.0
"""Width of each test panel beside the band (as wide as a comb tooth is deep, three times over)."""
HEIGHT_MM = 12.0
"""Length of the test crease."""
GAP_MM = 5.0
"""Space between the two squares."""
CLEAR_MM = 2.0
"""Room the squares keep from the label below them and from the part above."""


@dataclass(frozen=True, eq=False)
class TestSquares:
    """The squares (nominal outlines, in the placed frame) with their crease lines (x of each),
    the band half-width and the adhesive inset they use."""

    squares: tuple[Polygon, ...]
    crease_x: tuple[float, ...]
    band_mm: float
    inset_mm: float

    def panels(self, gap_mm: float) -> tuple[Polygon, ...]:
        """The two panels of each square of a paper layer whose widest gap is ``gap_mm``."""
        out = []
        for sq, c in zip(self.squares, self.crease_x):
            x0, y0, x1, y1 = sq.bounds
            out += [box(x0, y0, c - gap_mm / 2, y1), box(c + gap_mm / 2, y0, x1, y1)]
        return tuple(out)

    def adhesive(self) -> tuple[Polygon, ...]:
        out = []
        e, b = self.inset_mm, self.band_mm
        for sq, c in zip(self.squares, self.crease_x):
            x0, y0, x1, y1 = sq.bounds
            out += [box(x0 + e, y0 + e, c - b - e, y1 - e), box(c + b + e, y0 + e, x1 - e, y1 - e)]
        return tuple(out)

    def liner(self) -> tuple[Polygon, ...]:
        e, b = self.inset_mm, self.band_mm
        return tuple(box(c - b - e, sq.bounds[1], c + b + e, sq.bounds[3]) for sq, c in zip(self.squares, self.crease_x))

    def gap_ends(self, gap_mm: float, half_kerf_mm: float) -> tuple[LineString, ...]:
        """Cuts across both ends of the gap between a paper layer's two test panels, on the
        square's compensated outline: they free the gap's strip of paper as the leaf's band-end
        cuts free the crease-band waste."""
        h = half_kerf_mm
        out = []
        for sq, c in zip(self.squares, self.crease_x):
            _, y0, _, y1 = sq.bounds
            a, b = c - gap_mm / 2 + h, c + gap_mm / 2 - h
            if b > a:
                out += [LineString([(a, y0 - h), (b, y0 - h)]), LineString([(a, y1 + h), (b, y1 + h)])]
        return tuple(out)


def test_squares(marks, part_bounds, *, band_mm: float, inset_mm: float) -> TestSquares:
    """Two squares side by side in the label band, left-aligned with the label, between the label
    and the part (the label band is at least 30 mm deep, :data:`~leaffab.fabrication.marks.LABEL_BAND_MM`)."""
    fx0, fy0, fx1, fy1 = marks.frame_mm
    px0, py0, _, _ = part_bounds
    lx, ly = marks.label_insert
    width = 2 * (band_mm + inset_mm + PANEL_MM)
    top = py0 - CLEAR_MM
    y0 = max(ly + TEXT_HEIGHT_MM + CLEAR_MM, top - HEIGHT_MM)
    y1 = min(top, y0 + HEIGHT_MM)
    squares, xs = [], []
    x = lx
    for _ in range(2):
        squares.append(box(x, y0, x + width, y1))
        xs.append(x + width / 2)
        x += width + GAP_MM
    return TestSquares(tuple(squares), tuple(xs), band_mm, inset_mm)
