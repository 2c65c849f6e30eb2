"""Every crease in its own frame: ``s`` along the crease from its first vertex, ``y`` across it
towards the panel on its left. All fabrication geometry is drawn in these frames and mapped back
into the shared crease-pattern frame (mm)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from shapely.geometry import LineString, Polygon

from leaffab.pattern.geometry import crease_edges

_POINTS = "AEBDGFH"  # slot order of leaffab.pattern.geometry


def vertex_name(index: int) -> str:
    """Name of a pattern vertex as docs/model.md §2 writes it, cell numbers 1..n: "O", "A1"."""
    if index == 0:
        return "O"
    k, slot = divmod(index - 1, 7)
    return f"{_POINTS[slot]}{k + 1}"


@dataclass(frozen=True, eq=False)
class CreaseFrame:
    """One crease: pattern edge, label (role and end points, e.g. "sub A1-D1"), the frame, and the
    panels (face indices) on its left (y > 0) and right."""

    crease: int
    edge: int
    label: str
    role: str
    assignment: str
    vertices: tuple[int, int]
    origin: np.ndarray
    u: np.ndarray
    n: np.ndarray
    length_mm: float
    left_face: int
    right_face: int

    def to_global(self, s, y) -> np.ndarray:
        s = np.asarray(s, dtype=float)[..., None]
        y = np.asarray(y, dtype=float)[..., None]
        return self.origin + s * self.u + y * self.n

    def s_of(self, xy) -> np.ndarray:
        """Coordinate along the crease of points ``xy`` (..., 2)."""
        return (np.asarray(xy, dtype=float) - self.origin) @ self.u

    def rect(self, s0: float, s1: float, y0: float, y1: float) -> Polygon:
        return Polygon(self.to_global([s0, s1, s1, s0], [y0, y0, y1, y1]))

    @property
    def line(self) -> LineString:
        return LineString([self.origin, self.origin + self.length_mm * self.u])


def crease_frames(pattern) -> tuple[CreaseFrame, ...]:
    """Frames of the creases, in crease order (:func:`crease_edges`)."""
    import shapely

    faces = np.asarray(pattern.panel_polygons(), dtype=object)
    v = pattern.vertices_mm
    out = []
    for i, e in enumerate(crease_edges(pattern)):
        a, b = (int(x) for x in pattern.edges[e])
        d = v[b] - v[a]
        length = float(np.hypot(*d))
        u = d / length
        nrm = np.array([-u[1], u[0]])
        mid = v[a] + 0.5 * d
        eps = 1e-3 * length

        def face_at(p):
            # one vectorised point-in-polygon over all panels: the same predicate as
            # Polygon.contains(Point) for each, without 4n Python-level calls per side
            hits = np.flatnonzero(shapely.contains_xy(faces, float(p[0]), float(p[1])))
            if len(hits) != 1:
                raise AssertionError(f"crease {i} has {len(hits)} panels on one side")
            return int(hits[0])

        role = pattern.edges_role[e]
        out.append(CreaseFrame(
            crease=i, edge=int(e), label=f"{role} {vertex_name(a)}-{vertex_name(b)}", role=role,
            assignment=pattern.edges_assignment[e], vertices=(a, b), origin=v[a].copy(), u=u, n=nrm,
            length_mm=length, left_face=face_at(mid + eps * nrm), right_face=face_at(mid - eps * nrm),
        ))
    return tuple(out)
