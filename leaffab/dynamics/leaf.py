"""The leaf along the uniform path, tabulated for the drop model (docs/model.md §4, §5 and §9).

Frame: the folded leaf (leaffab.kinematics.folded) turned by ``display_frame`` (axis of symmetry
vertical) with the centre vertex O at the origin; the leaf as a whole rides at the height ``z_O``
of O above the plate (its vertical degree of freedom, so it may lift off). A flat point x of panel
p is at ``W_p(psi) [x, y, 1] + z_O e_z``, so the kinetic energy is

    T = 1/2 I(psi) psidot^2 + M a(psi) psidot zdot_O + 1/2 M zdot_O^2

with ``I = sum_p sigma trace(W_p' S_p W_p'^T)`` (exact area moments S_p of
:mod:`leaffab.dynamics.moments`, plus the stiffener line masses), M the leaf's mass and
``a = dz_cm/dpsi`` the slope of its centre of mass above O.

Tabulated per branch of the path (it has a kink at the flat state) and splined:

- ``inertia`` I, ``com`` z_cm above O, ``crease`` the elastic crease energy (k_el = k / (1 + eta),
  docs/model.md §7), ``damping`` D = sum_j k_el,j |rho_j - rest_j| |d rho_j / d psi|;
- for each vertex type (O, A, B, D and F, E, G and H; one cell's by symmetry) its height above O
  and its horizontal speed per unit psidot (the tips slide on the plate);
- for each panel class the ball touches (one cell's inner and outer panel when the ball is
  centred; every panel off centre) the distance from the ball's centre, on the vertical line
  through the drop point at height s above O, to the panel: a bicubic table over (psi, s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from leaffab.dynamics.grid2d import UniformBicubic
from leaffab.dynamics.hysteresis import elastic_stiffness, resisting_moment
from leaffab.dynamics.materials import MassModel
from leaffab.dynamics.moments import polygon_moments, segment_moments
from leaffab.dynamics.spline import UniformCubic
from leaffab.kinematics.folded import panel_transforms
from leaffab.kinematics.uniform import branch_limits, role_angles

G = 9.80665
END_MARGIN_RAD = math.radians(1.0)
"""The tables stop 1 deg short of each branch end, where panels meet (rho = +-180 deg)."""

DEFAULT_POINTS = 161
"""Grid points in psi per branch (0.56 deg apart on the open branch of n = 5); see
tests/test_dynamics.py for the convergence check."""

S_STEP_OF_RADIUS = 1.0 / 48.0
"""Grid step of the distance tables in the ball's height above O, as a fraction of its radius
(0.73 mm for the paper's ball); a test checks the tables against the exact distance."""

S_LOW_OF_RADIUS = 0.5
"""The distance tables start with the ball's centre half a radius above O: a ball pressed deeper
than that into O would be far outside Hertz's law (the drops keep every overlap below a quarter
radius, a test)."""

MAX_S_POINTS = 1500
"""At most this many heights per table: a leaf hundreds of ball radii tall gets a coarser grid (the
prototype's needs 240)."""

VERTEX_TYPES = ("O", "A", "B", "D", "E", "G")
"""One cell's vertices, up to the mirror image (F mirrors D, H mirrors G)."""


@dataclass(frozen=True, eq=False)
class PanelClass:
    """Panels alike for the ball: ``count`` of them, each at distance ``dist(psi, s)``."""

    name: str
    count: int
    dist: UniformBicubic
    reach: tuple[float, ...]
    """Per psi cell: the largest s at which the ball can touch (no contact above it)."""
    psi_lo: float
    dpsi: float

    def distance(self, psi: float, s: float) -> float:
        """The distance, or inf where the ball is above the reach of this panel class."""
        i = int((psi - self.psi_lo) / self.dpsi)
        i = 0 if i < 0 else (len(self.reach) - 1 if i >= len(self.reach) else i)
        if s > self.reach[i]:
            return math.inf
        return self.dist(psi, s)


@dataclass(frozen=True, eq=False)
class Branch:
    """Splined functions of psi on one branch (SI units: kg m^2, m, J)."""

    name: str
    psi_lo: float
    psi_hi: float
    inertia: UniformCubic
    com: UniformCubic
    crease: UniformCubic
    damping: UniformCubic
    heights: tuple[UniformCubic, ...]  # per vertex type of VERTEX_TYPES[1:], above O
    slides: tuple[UniformCubic, ...]  # their horizontal speed per unit psidot
    low: tuple[tuple[float, ...], ...]  # per vertex type, per psi cell: its lowest height in the cell
    tip: UniformCubic  # lowest tip (E, G, H) above O
    top: UniformCubic  # highest point of the leaf above O
    panels: tuple[PanelClass, ...]
    velocity_end: np.ndarray  # dW/dpsi of every panel at psi = 0 (for the flat passage)
    com_slope_end: float

    @property
    def core(self) -> list[tuple[float, ...]]:
        """Per psi cell the cubic coefficients of I, z_cm, E_el and D, for the equations of motion."""
        return [a + b + c + d for a, b, c, d in zip(self.inertia.c, self.com.c, self.crease.c, self.damping.c)]


@dataclass(frozen=True, eq=False)
class LeafTables:
    open: Branch
    closed: Branch
    mass_kg: float
    ball_radius_m: float
    offset_m: float
    counts: tuple[int, ...]  # multiplicity of each vertex type of VERTEX_TYPES
    cross_inertia: float  # sum m v_open . v_closed at the flat state, per unit psidot^2
    vertex_count: int

    def branch(self, closed: bool) -> Branch:
        return self.closed if closed else self.open


def _first_face(pattern) -> np.ndarray:
    face_of = np.full(len(pattern.vertices_mm), -1)
    for i, f in enumerate(pattern.faces):
        for v in f:
            if face_of[v] < 0:
                face_of[v] = i
    return face_of


def _rotation_to_z(m: np.ndarray) -> np.ndarray:
    """The rotation about the axis m x z that takes the unit vector m to +z (Rodrigues)."""
    z = np.array([0.0, 0.0, 1.0])
    v = np.cross(m, z)
    s, c = float(np.linalg.norm(v)), float(m @ z)
    if s < 1e-15:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    kx = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]]) / s
    return np.eye(3) + s * kx + (1 - c) * kx @ kx


def _uniform_rho(pattern, psi: float):
    ang = role_angles(psi, pattern.alpha_rad)
    n = pattern.n_cell
    return np.full(n, float(ang["main_inner"])), np.full(n, float(ang["boundary"]))


def local_pose(pattern, psi: float, face_of: np.ndarray | None = None):
    """Per-panel affine maps ``W`` (panels x 3 x 4: flat m -> m, O at the origin, axis vertical,
    A_1 on +x) and the vertex coordinates (m) in that frame at ``psi``."""
    rm, rb = _uniform_rho(pattern, psi)
    tr = panel_transforms(pattern, rm, rb)
    R = np.array([r for r, _ in tr])
    t = np.array([x for _, x in tr])
    if face_of is None:
        face_of = _first_face(pattern)
    flat = np.column_stack([pattern.vertices_mm, np.zeros(len(pattern.vertices_mm))])
    coords = np.einsum("vij,vj->vi", R[face_of], flat) + t[face_of]
    inner = [i for i, f in enumerate(pattern.faces) if f[0] == 0]
    f = np.array([pattern.faces[i] for i in inner])
    m = np.cross(coords[f[:, 1]] - coords[0], coords[f[:, 3]] - coords[0]).sum(axis=0)
    Q = _rotation_to_z(m / np.linalg.norm(m))
    a1 = Q @ (coords[pattern.vertex("A", 1)] - coords[0])
    phi = math.atan2(a1[1], a1[0])
    cz, sz = math.cos(phi), math.sin(phi)
    Q = np.array([[cz, sz, 0.0], [-sz, cz, 0.0], [0.0, 0.0, 1.0]]) @ Q
    verts = (coords - coords[0]) @ Q.T
    lin = np.einsum("ij,pjk->pik", Q, R[:, :, :2])
    off = (t - coords[0]) @ Q.T
    W = np.concatenate([lin, off[:, :, None] / 1000.0], axis=2)
    return W, verts / 1000.0


def world_pose(pattern, psi: float, face_of: np.ndarray | None = None):
    """:func:`local_pose` lifted so that the leaf's lowest point rests on the plate z = 0 (the frame
    of :func:`leaffab.kinematics.folded.display_frame`; a test checks they agree)."""
    W, verts = local_pose(pattern, psi, face_of)
    lift = -float(verts[:, 2].min())
    verts = verts.copy()
    verts[:, 2] += lift
    W = W.copy()
    W[:, 2, 2] += lift
    return W, verts


def point_polygon_distance(c: np.ndarray, poly: np.ndarray) -> float:
    """Distance from point c to the planar convex polygon ``poly`` (k x 3); a scalar second route
    to :func:`_distances` for the tests."""
    nrm = np.cross(poly[1] - poly[0], poly[2] - poly[0])
    nrm /= np.linalg.norm(nrm)
    h = float((c - poly[0]) @ nrm)
    p = c - h * nrm
    inside = True
    best = math.inf
    k = len(poly)
    for i in range(k):
        a, b = poly[i], poly[(i + 1) % k]
        if float(np.cross(b - a, p - a) @ nrm) < 0:
            inside = False
        ab = b - a
        s = min(max(float((c - a) @ ab) / float(ab @ ab), 0.0), 1.0)
        best = min(best, float(np.linalg.norm(c - (a + s * ab))))
    if inside:
        return abs(h)
    return best


def _distances(polys: np.ndarray, s: np.ndarray, offset_m: float) -> np.ndarray:
    """Distance (N_psi x N_s) from the points (offset, 0, s) to one convex panel per pose
    (``polys``: N_psi x k x 3, vertices in order)."""
    nrm = np.cross(polys[:, 1] - polys[:, 0], polys[:, 2] - polys[:, 0])
    nrm /= np.linalg.norm(nrm, axis=-1, keepdims=True)
    c = np.zeros((len(polys), len(s), 3))
    c[..., 0] = offset_m
    c[..., 2] = s[None, :]
    a = polys[:, None, :, :]
    b = np.roll(polys, -1, axis=1)[:, None, :, :]
    ab = b - a
    n3 = nrm[:, None, :]
    h = ((c - polys[:, None, 0]) * n3).sum(-1)
    foot = c - h[..., None] * n3
    side = (np.cross(ab, foot[:, :, None] - a) * n3[:, :, None]).sum(-1)
    inside = np.all(side >= 0, axis=-1)
    t = np.clip(((c[:, :, None] - a) * ab).sum(-1) / (ab * ab).sum(-1), 0.0, 1.0)
    near = a + t[..., None] * ab
    edge = np.linalg.norm(c[:, :, None] - near, axis=-1).min(axis=-1)
    return np.where(inside, np.abs(h), edge)


def _panel_classes(pattern, offset_m: float):
    """(name, count, face) of the panels the ball may touch: with a centred ball one cell's inner
    and outer panel stand for all 2n of each kind (the mirror panel of a cell is at the same
    distance, the other cells are rotated copies); off centre every panel is its own class."""
    n = pattern.n_cell
    faces = list(pattern.faces)
    if offset_m == 0.0:
        d1 = pattern.vertex("D", 1)
        inner = next(f for f, c in zip(faces, pattern.faces_cell) if c == 1 and f[0] == 0 and d1 in f)
        outer = next(f for f, c in zip(faces, pattern.faces_cell) if c == 1 and f[0] != 0 and d1 in f)
        return [("inner", 2 * n, inner), ("outer", 2 * n, outer)]
    return [(f"panel {i + 1}", 1, f) for i, f in enumerate(faces)]


def _vertex_reps(pattern):
    n = pattern.n_cell
    idx = [0] + [pattern.vertex(p, 1) for p in VERTEX_TYPES[1:]]
    counts = (1, n, n, 2 * n, n, 2 * n)
    return idx, counts


@dataclass(frozen=True, eq=False)
class _Geometry:
    """What depends on the pattern and the ball's radius alone (shared by every model of a design
    whose masses, springs or losses change)."""

    psi: np.ndarray
    Ws: np.ndarray
    dW: np.ndarray
    dang: dict
    ang: dict
    heights: tuple
    slides: tuple
    low: tuple
    tip: UniformCubic
    top: UniformCubic
    panels: tuple


def _geometry(pattern, psi: np.ndarray, radius_m: float, offset_m: float) -> _Geometry:
    from leaffab.dynamics.cubic import evaluate, node_slopes

    face_of = _first_face(pattern)
    Ws, allv = [], []
    for x in psi:
        W, verts = local_pose(pattern, float(x), face_of)
        Ws.append(W)
        allv.append(verts)
    allv = np.array(allv)  # N, V, 3
    Ws = np.array(Ws)  # N, P, 3, 3
    dW = node_slopes(psi, Ws)
    ang = role_angles(psi, pattern.alpha_rad)
    dang = {r: node_slopes(psi, a) for r, a in ang.items()}
    idx, _ = _vertex_reps(pattern)
    heights, slides, low = [], [], []
    dxy = node_slopes(psi, allv[:, :, :2])
    for v in idx[1:]:
        h = UniformCubic(psi, allv[:, v, 2])
        heights.append(h)
        slides.append(UniformCubic(psi, np.hypot(dxy[:, v, 0], dxy[:, v, 1])))
        # lowest height in each psi cell: 9 samples per cell less a 0.1 mm margin bound the cubic
        # from below (the cells are 0.5 deg wide; a vertex moves < 1 mm across one)
        xs = np.linspace(psi[:-1], psi[1:], 9, axis=1)
        vals = evaluate(psi, allv[:, v, 2], xs)
        low.append(tuple((vals.min(axis=1) - 1e-4).tolist()))
    tip_idx = [pattern.vertex(p, k) for k in range(1, pattern.n_cell + 1) for p in ("E", "G", "H")]
    tip = allv[:, tip_idx, 2].min(axis=1)
    top = allv[:, :, 2].max(axis=1)
    s_lo, s_hi = S_LOW_OF_RADIUS * radius_m, float(top.max()) + radius_m + 4 * S_STEP_OF_RADIUS * radius_m
    step = max(S_STEP_OF_RADIUS * radius_m, (s_hi - s_lo) / MAX_S_POINTS)
    s = np.arange(s_lo, s_hi + step, step)
    panels = []
    for cname, count, face in _panel_classes(pattern, offset_m):
        d = _distances(allv[:, list(face)], s, offset_m)
        touch = d < radius_m
        reach = []
        for i in range(len(psi) - 1):
            rows = touch[i] | touch[i + 1]
            reach.append(float(s[np.nonzero(rows)[0].max()] + 2 * (s[1] - s[0])) if rows.any() else -math.inf)
        panels.append(PanelClass(cname, count, UniformBicubic(psi, s, d), tuple(reach), float(psi[0]),
                                  float(psi[1] - psi[0])))
    return _Geometry(psi, Ws, dW, dang, ang, tuple(heights), tuple(slides), tuple(low), UniformCubic(psi, tip),
                     UniformCubic(psi, top), tuple(panels))


def _branch(name, geo: _Geometry, springs, eta, mass: MassModel, S, lines):
    psi, Ws, dW = geo.psi, geo.Ws, geo.dW
    inertia = np.zeros(len(psi))
    com = np.zeros(len(psi))
    total = 0.0
    for p, Sp in enumerate(S):
        inertia += mass.panel_kg_m2 * np.einsum("nij,jk,nik->n", dW[:, p], Sp, dW[:, p])
        com += mass.panel_kg_m2 * Ws[:, p, 2, :] @ Sp[:, 2]
        total += mass.panel_kg_m2 * Sp[2, 2]
    for p, Sl in lines:
        inertia += mass.stiffener_kg_m * np.einsum("nij,jk,nik->n", dW[:, p], Sl, dW[:, p])
        com += mass.stiffener_kg_m * Ws[:, p, 2, :] @ Sl[:, 2]
        total += mass.stiffener_kg_m * Sl[2, 2]
    com /= total
    k_el = elastic_stiffness(np.asarray(springs.k_Nmm_per_rad, float), eta) / 1000.0  # N m / rad
    crease = np.zeros(len(psi))
    damp = np.zeros(len(psi))
    for j, role in enumerate(springs.roles):
        dev = geo.ang[role] - springs.rest_rad[j]
        crease += 0.5 * k_el[j] * dev * dev
        # eta D: the hysteresis of every crease as a generalised force on psi (it resists each
        # crease's own motion, rho_j' = d rho_j / d psi psidot)
        damp += resisting_moment(k_el[j], 1.0, dev) * np.abs(geo.dang[role])
    end = 0 if name == "closed" else -1
    com_s = UniformCubic(psi, com)
    return Branch(name, float(psi[0]), float(psi[-1]), UniformCubic(psi, inertia), com_s,
                  UniformCubic(psi, crease), UniformCubic(psi, damp), geo.heights, geo.slides, geo.low,
                  geo.tip, geo.top, geo.panels, dW[end], com_s.d1(float(psi[end]))), total


def leaf_geometry(pattern, *, ball_radius_mm: float, offset_mm: float = 0.0, points: int = DEFAULT_POINTS):
    """The parts of the tables that depend on the pattern and the ball alone, for both branches."""
    lo, hi = branch_limits(pattern.alpha_rad)
    radius_m = ball_radius_mm / 1000.0
    offset_m = offset_mm / 1000.0  # signed: towards cell 1 (+x) or away from it
    return (_geometry(pattern, np.linspace(lo + END_MARGIN_RAD, 0.0, points), radius_m, offset_m),
            _geometry(pattern, np.linspace(0.0, hi - END_MARGIN_RAD, points), radius_m, offset_m),
            radius_m, offset_m)


def leaf_tables(pattern, springs, mass: MassModel, *, ball_radius_mm: float, loss_factor: float = 0.0,
                offset_mm: float = 0.0, points: int = DEFAULT_POINTS, geometry=None) -> LeafTables:
    """Tabulate the leaf on both branches of the uniform path (see the module docstring);
    ``geometry`` is a :func:`leaf_geometry` of the same pattern and ball to reuse."""
    flat_mm = pattern.vertices_mm / 1000.0
    S = [polygon_moments(flat_mm[list(f)]) for f in pattern.faces]
    lines = []
    for e, role in enumerate(pattern.edges_role):
        if role in mass.stiffener_roles and mass.stiffener_kg_m > 0:
            a, b = pattern.edges[e]
            face = next(i for i, f in enumerate(pattern.faces) if a in f and b in f)
            lines.append((face, segment_moments(flat_mm[a], flat_mm[b])))
    if geometry is None:
        geometry = leaf_geometry(pattern, ball_radius_mm=ball_radius_mm, offset_mm=offset_mm, points=points)
    g_open, g_closed, radius_m, offset_m = geometry
    open_b, total = _branch("open", g_open, springs, loss_factor, mass, S, lines)
    closed_b, _ = _branch("closed", g_closed, springs, loss_factor, mass, S, lines)
    cross = 0.0
    for p, Sp in enumerate(S):
        cross += mass.panel_kg_m2 * float(np.einsum("ij,jk,ik->", closed_b.velocity_end[p], Sp, open_b.velocity_end[p]))
    for p, Sl in lines:
        cross += mass.stiffener_kg_m * float(np.einsum("ij,jk,ik->", closed_b.velocity_end[p], Sl,
                                                       open_b.velocity_end[p]))
    _, counts = _vertex_reps(pattern)
    return LeafTables(open_b, closed_b, float(total), radius_m, offset_m, counts, cross, len(pattern.vertices_mm))
