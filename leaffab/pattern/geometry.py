"""Geometry of the flat leaf-out crease pattern, exactly as docs/model.md §2 defines it.

Coordinates in mm, centre vertex O at the origin. Cells are numbered 1..n counter-clockwise from
the +x axis (the notes count k = 0..n-1; cell number = k + 1); boundary crease k lies between
cells k and k+1 (cyclically).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

ROLES = ("main_inner", "main_outer", "sub", "boundary", "free")
ASSIGNMENT = {"main_inner": "V", "main_outer": "M", "sub": "V", "boundary": "M", "free": "B"}
"""Mountain/valley assignment per edge role (FOLD letters; "B" is the pattern's border)."""

# Per-cell vertex order; index of point P of 0-based cell k is 1 + 7 k + VERTEX_SLOT[P].
VERTEX_SLOT = {"A": 0, "E": 1, "B": 2, "D": 3, "G": 4, "F": 5, "H": 6}


def _unit(theta: float) -> np.ndarray:
    return np.array([math.cos(theta), math.sin(theta)])


@dataclass(frozen=True, eq=False)
class CreasePattern:
    """The flat pattern: vertices (mm), edges with role and assignment, and panels.

    Attributes
    ----------
    vertices_mm
        ``(1 + 7n, 2)`` array; row 0 is O.
    edges
        ``(11n, 2)`` vertex indices.
    edges_role, edges_assignment
        One entry per edge: a role from :data:`ROLES`, and "M", "V" or "B".
    edges_cell
        Cell number (1..n) each edge belongs to; a boundary crease k carries k.
    faces
        ``4n`` panels, vertex indices counter-clockwise.
    faces_cell
        Cell number of each panel.
    """

    n_cell: int
    L1_mm: float
    L2_mm: float
    outer_length_mm: float
    vertices_mm: np.ndarray
    edges: np.ndarray
    edges_role: tuple[str, ...]
    edges_assignment: tuple[str, ...]
    edges_cell: tuple[int, ...]
    faces: tuple[tuple[int, ...], ...]
    faces_cell: tuple[int, ...]

    @property
    def alpha_rad(self) -> float:
        return math.pi / self.n_cell

    def vertex(self, point: str, cell: int) -> int:
        """Index of point ``point`` ("A", "B", "D", "E", "F", "G", "H") of cell 1..n; "O" is 0."""
        if point == "O":
            return 0
        return 1 + 7 * ((cell - 1) % self.n_cell) + VERTEX_SLOT[point]

    @cached_property
    def edge_lengths_mm(self) -> np.ndarray:
        d = self.vertices_mm[self.edges[:, 1]] - self.vertices_mm[self.edges[:, 0]]
        return np.hypot(d[:, 0], d[:, 1])

    def edges_with_role(self, role: str) -> np.ndarray:
        """Indices of the edges with this role, in cell order."""
        return np.array([i for i, r in enumerate(self.edges_role) if r == role], dtype=int)

    def panel_polygons(self):
        """The 4n panels as shapely polygons (imported here so geometry stays light)."""
        from shapely.geometry import Polygon

        return [Polygon(self.vertices_mm[list(f)]) for f in self.faces]

    @property
    def area_mm2(self) -> float:
        """Closed form 2 n L2 sin(alpha) (L1 + Lo) (docs/model.md §2)."""
        return 2 * self.n_cell * self.L2_mm * math.sin(self.alpha_rad) * (self.L1_mm + self.outer_length_mm)

    @property
    def bounds_mm(self) -> tuple[float, float, float, float]:
        lo = self.vertices_mm.min(axis=0)
        hi = self.vertices_mm.max(axis=0)
        return (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))


def leaf_out_pattern(n_cell: int, L1_mm: float, L2_mm: float, outer_length_mm: float | None = None) -> CreasePattern:
    """Build the flat leaf-out pattern.

    Parameters
    ----------
    n_cell
        Number of Miura-ori cells, >= 3; alpha = pi / n_cell.
    L1_mm
        Inner main crease length OA, mm.
    L2_mm
        Sub and boundary crease length, mm.
    outer_length_mm
        Outer main crease length AE, mm; default ``L1_mm``.

    Examples
    --------
    >>> p = leaf_out_pattern(5, 70.0, 30.0)
    >>> len(p.vertices_mm), len(p.edges), len(p.faces)
    (36, 55, 20)
    >>> round(p.area_mm2, 3)
    24686.981
    """
    if n_cell < 3:
        raise ValueError("n_cell must be >= 3")
    if min(L1_mm, L2_mm) <= 0 or (outer_length_mm is not None and outer_length_mm <= 0):
        raise ValueError("lengths must be > 0")
    n = int(n_cell)
    Lo = float(L1_mm if outer_length_mm is None else outer_length_mm)
    alpha = math.pi / n
    verts = [np.zeros(2)]
    for k in range(n):
        e = _unit(2 * k * alpha)
        u = _unit((2 * k + 1) * alpha)
        u_prev = _unit((2 * k - 1) * alpha)
        A = L1_mm * e
        E = A + Lo * e
        pts = {
            "A": A,
            "E": E,
            "B": L2_mm * u,
            "D": A + L2_mm * u,
            "G": E + L2_mm * u,
            "F": A + L2_mm * u_prev,
            "H": E + L2_mm * u_prev,
        }
        verts.extend(pts[p] for p in sorted(VERTEX_SLOT, key=VERTEX_SLOT.get))
    vertices = np.array(verts)
    vertices[np.abs(vertices) < 1e-12] = 0.0

    def idx(p: str, k: int) -> int:
        return 0 if p == "O" else 1 + 7 * (k % n) + VERTEX_SLOT[p]

    edges, roles, cells = [], [], []
    faces, faces_cell = [], []
    for k in range(n):
        cell_edges = [
            (("O", k), ("A", k), "main_inner"),
            (("A", k), ("E", k), "main_outer"),
            (("A", k), ("D", k), "sub"),
            (("A", k), ("F", k), "sub"),
            (("O", k), ("B", k), "boundary"),
            (("B", k), ("D", k), "free"),
            (("D", k), ("G", k), "free"),
            (("G", k), ("E", k), "free"),
            (("E", k), ("H", k), "free"),
            (("H", k), ("F", k), "free"),
            (("F", k), ("B", k - 1), "free"),
        ]
        for (p0, k0), (p1, k1), role in cell_edges:
            edges.append((idx(p0, k0), idx(p1, k1)))
            roles.append(role)
            cells.append(k + 1)
        for f in (("O", "A", "D", "B"), ("A", "E", "G", "D"), ("A", "F", "H", "E")):
            faces.append(tuple(idx(p, k) for p in f))
            faces_cell.append(k + 1)
        faces.append((idx("O", k), idx("B", k - 1), idx("F", k), idx("A", k)))
        faces_cell.append(k + 1)

    vertices.setflags(write=False)
    edges_arr = np.array(edges, dtype=int)
    edges_arr.setflags(write=False)
    return CreasePattern(
        n_cell=n,
        L1_mm=float(L1_mm),
        L2_mm=float(L2_mm),
        outer_length_mm=Lo,
        vertices_mm=vertices,
        edges=edges_arr,
        edges_role=tuple(roles),
        edges_assignment=tuple(ASSIGNMENT[r] for r in roles),
        edges_cell=tuple(cells),
        faces=tuple(faces),
        faces_cell=tuple(faces_cell),
    )


def crease_edges(pattern) -> tuple[int, ...]:
    """The pattern edges that are creases (every edge but the free ones), in pattern order: the
    crease order of the springs (:class:`leaffab.energy.springs.CreaseSprings`) and of the
    fabrication's crease frames."""
    return tuple(e for e, role in enumerate(pattern.edges_role) if role != "free")


def pattern_for(design) -> CreasePattern:
    """The crease pattern of a :class:`~leaffab.design.Design`."""
    p = design.pattern
    return leaf_out_pattern(p.n_cell, p.L1_mm, p.L2_mm, p.outer_length_mm)
