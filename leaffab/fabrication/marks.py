"""Marks shared by every layer: the sheet frame, three registration holes outside the part, a
10 mm scale square and the layer label. The same frame and holes on every layer make the layers
register on the pins of the pin jig; three holes at three corners (not four) make a sheet that is
flipped or turned fail to fit. A hole is ``[fabrication].pin_diameter_mm + pin_clearance_mm`` wide."""

from __future__ import annotations

from dataclasses import dataclass

from leaffab.errors import LeaffabError

MARGIN_MM = 15.0
"""Frame margin around the part; widened for large pins so a hole keeps one diameter of material
on each side."""
LABEL_BAND_MM = 30.0
SCALE_MM = 10.0
TEXT_HEIGHT_MM = 3.5
CHAR_WIDTH = 0.62
"""Average glyph width of a sans-serif font, as a fraction of its height (to size the frame)."""


@dataclass(frozen=True)
class Marks:
    """Frame (x0, y0, x1, y1), hole centres, scale-square corner and label insert, all in mm."""

    frame_mm: tuple[float, float, float, float]
    holes: tuple[tuple[float, float], ...]
    hole_radius_mm: float
    scale_origin: tuple[float, float]
    label_insert: tuple[float, float]

    @property
    def size_mm(self) -> tuple[float, float]:
        x0, y0, x1, y1 = self.frame_mm
        return (x1 - x0, y1 - y0)


def marks_for(part_bounds, longest_label: str, *, hole_diameter_mm: float = 3.1) -> Marks:
    """Marks around the part's bounding box, wide enough for the longest layer label, with
    registration holes ``hole_diameter_mm`` wide."""
    x0, y0, x1, y1 = part_bounds
    margin = max(MARGIN_MM, 3 * hole_diameter_mm)
    band = max(LABEL_BAND_MM, margin)
    label_w = CHAR_WIDTH * TEXT_HEIGHT_MM * len(longest_label)
    right = max(x1 + margin, x0 + label_w + 2 * SCALE_MM + margin)
    frame = (x0 - margin, y0 - band, right, y1 + margin)
    h = margin / 2
    holes = ((x0 - h, y1 + h), (right - h, y1 + h), (x0 - h, y0 - band + h))
    return Marks(
        frame_mm=frame,
        holes=holes,
        hole_radius_mm=hole_diameter_mm / 2,
        scale_origin=(right - margin - SCALE_MM, y0 - band + h - SCALE_MM / 2),
        label_insert=(x0 + 2.0, y0 - band + h - TEXT_HEIGHT_MM / 2),
    )


def check_sheet(marks: Marks, sheet_mm: tuple[float, float]) -> None:
    """The frame must fit the sheet (``[fabrication].sheet_mm``, width x height, not turned)."""
    w, h = marks.size_mm
    if w > sheet_mm[0] or h > sheet_mm[1]:
        raise LeaffabError(
            f"[fabrication] sheet_mm [{sheet_mm[0]:g}, {sheet_mm[1]:g}]: the part with its registration frame needs "
            f"a sheet of at least {w:.1f} x {h:.1f} mm"
        )
