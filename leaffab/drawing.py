"""A minimal vector drawing model shared by every file writer (DXF, SVG).

Geometry is in mm with y pointing up. A :class:`Drawing` is a list of named layers, each with one
exact colour and a list of entities; writers turn it into bytes without changing any coordinate.
"""

from __future__ import annotations

from dataclasses import dataclass, field


Point = tuple[float, float]


@dataclass(frozen=True)
class Polyline:
    points: tuple[Point, ...]
    closed: bool = True


@dataclass(frozen=True)
class Line:
    start: Point
    end: Point


@dataclass(frozen=True)
class Circle:
    center: Point
    radius: float


@dataclass(frozen=True)
class Text:
    insert: Point
    text: str
    height_mm: float = 3.0


Entity = Polyline | Line | Circle | Text


@dataclass(frozen=True)
class DrawingLayer:
    """One layer: ``name`` (a DXF layer name / Inkscape layer label) and an exact RGB colour."""

    name: str
    color: tuple[int, int, int]
    entities: tuple[Entity, ...] = ()


@dataclass(frozen=True)
class Drawing:
    """Named layers over a page ``bounds_mm`` = (xmin, ymin, xmax, ymax)."""

    title: str
    bounds_mm: tuple[float, float, float, float]
    layers: tuple[DrawingLayer, ...] = field(default=())

    @property
    def size_mm(self) -> tuple[float, float]:
        x0, y0, x1, y1 = self.bounds_mm
        return (x1 - x0, y1 - y0)


RED = (255, 0, 0)
BLUE = (0, 0, 255)
BLACK = (0, 0, 0)
GREEN = (0, 255, 0)


def fmt(x: float, digits: int = 4) -> str:
    """Fixed float format for every written coordinate: ``digits`` decimals (default 4, 0.1 um),
    trailing zeros dropped, no negative zero."""
    s = f"{x:.{digits}f}"
    if s.startswith("-") and float(s) == 0.0:
        s = s[1:]
    return s.rstrip("0").rstrip(".") if "." in s else s
