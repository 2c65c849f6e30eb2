"""A minimal vector drawing model shared by every file writer (DXF, SVG).

Geometry is in mm with y pointing up. A :class:`Drawing` is a list of named layers, each with one
exact colour and a list of entities; writers turn it into bytes without changing any coordinate.

A layer's entities are kept in laser-shop order (:func:`inner_first`): whatever lies inside a
closed outline comes before that outline, so a cutter that follows file order never frees a part
before the holes and perforations inside it are cut. The order lives here, in the one model every
writer reads, so no writer can get it wrong.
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
    """A straight segment; ``opacity`` (0..1, or None) is written only where a format has it (SVG
    ``stroke-opacity``: Origami Simulator reads a crease's target fold angle from it)."""

    start: Point
    end: Point
    opacity: float | None = None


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


def _anchor(ent: Entity) -> Point:
    """A point of an entity that lies inside every closed outline enclosing it."""
    if isinstance(ent, Line):
        return ((ent.start[0] + ent.end[0]) / 2, (ent.start[1] + ent.end[1]) / 2)
    if isinstance(ent, Circle):
        return ent.center
    if isinstance(ent, Text):
        return ent.insert
    return ent.points[0]


def inner_first(entities: tuple[Entity, ...]) -> tuple[Entity, ...]:
    """``entities`` reordered so that each comes before every closed polyline that encloses it.

    Sorting by nesting depth (how many closed outlines enclose an entity), deepest first, does it:
    an entity inside outline P is enclosed by everything that encloses P, and by P itself, so it is
    deeper than P. The sort is stable, so entities of equal depth keep their order and the output
    stays deterministic. Outlines may touch but are taken not to cross (cut pieces never do).
    """
    closed = [i for i, e in enumerate(entities) if isinstance(e, Polyline) and e.closed and len(e.points) >= 3]
    if not closed:
        return tuple(entities)
    from shapely import STRtree
    from shapely.geometry import LineString
    from shapely.geometry import Point as SPoint
    from shapely.geometry import Polygon

    rings = [Polygon(entities[i].points) for i in closed]
    rings = [r if r.is_valid else r.buffer(0) for r in rings]
    ring_of = {i: k for k, i in enumerate(closed)}
    geoms = [rings[ring_of[i]] if i in ring_of
             else LineString([e.start, e.end]) if isinstance(e, Line) else SPoint(_anchor(e))
             for i, e in enumerate(entities)]
    depth = [0] * len(entities)
    for g, ring in zip(*STRtree(rings).query(geoms, predicate="within")):
        if ring_of.get(int(g)) != int(ring):
            depth[int(g)] += 1
    order = sorted(range(len(entities)), key=lambda i: -depth[i])
    return tuple(entities[i] for i in order)


@dataclass(frozen=True)
class LaserParams:
    """Speed, power and passes a laser program should start this layer with (written where the
    format has a place for them: LightBurn's cut settings)."""

    speed_mm_s: float
    power_pct: float
    passes: int = 1


@dataclass(frozen=True)
class DrawingLayer:
    """One layer: ``name`` (a DXF layer name / Inkscape layer label) and an exact RGB colour;
    ``laser`` the settings to start it with, if known.

    ``entities`` are stored in :func:`inner_first` order, whatever order they are given in.
    """

    name: str
    color: tuple[int, int, int]
    entities: tuple[Entity, ...] = ()
    laser: LaserParams | None = None

    def __post_init__(self):
        object.__setattr__(self, "entities", inner_first(tuple(self.entities)))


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
MAGENTA = (255, 0, 255)
ORANGE = (255, 128, 0)
CYAN = (0, 255, 255)
YELLOW = (255, 255, 0)


def fmt(x: float, digits: int = 4) -> str:
    """Fixed float format for every written coordinate: ``digits`` decimals (default 4, 0.1 um),
    trailing zeros dropped, no negative zero."""
    s = f"{x:.{digits}f}"
    if s.startswith("-") and float(s) == 0.0:
        s = s[1:]
    return s.rstrip("0").rstrip(".") if "." in s else s
