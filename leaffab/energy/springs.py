"""Crease springs of a design (docs/model.md §5): stiffness and rest angle of each of the 5n
creases, and the energy ``E = 1/2 sum_j k_j (rho_j - rest_j)^2`` (paper eq. energy).

Stiffness in N mm/rad, angles in radians, energies returned in J (1 N mm = 1 mJ).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from leaffab.pattern.perforation import Perforation, crease_perforation, perforate_span
from leaffab.kinematics.miura import outer_angle, sub_angle

CREASE_ROLES = ("main_inner", "main_outer", "sub", "boundary")
_SECTION = {"main_inner": "main", "main_outer": "main", "sub": "sub", "boundary": "boundary"}


@dataclass(frozen=True, eq=False)
class CreaseSprings:
    """One linear torsion spring per crease, in the pattern's crease order.

    Attributes
    ----------
    edges
        Pattern edge index of each crease (5n).
    roles, cells
        Role and cell number (1..n) of each crease.
    k_Nmm_per_rad
        Spring constants.
    rest_rad
        Rest fold angles.
    w_eff_mm
        Effective width: the crease length, or for a PET crease its covered length less its cuts.
    perforations
        Crease index -> :class:`~leaffab.pattern.perforation.Perforation` for each PET crease.
    """

    edges: np.ndarray
    roles: tuple[str, ...]
    cells: tuple[int, ...]
    k_Nmm_per_rad: np.ndarray
    rest_rad: np.ndarray
    w_eff_mm: np.ndarray
    perforations: dict[int, Perforation]

    def mask(self, role: str) -> np.ndarray:
        return np.array([r == role for r in self.roles])

    def energy_J(self, rho_rad) -> np.ndarray:
        """Energy for fold angles ``rho_rad`` of shape (..., 5n), in J."""
        d = np.asarray(rho_rad, dtype=float) - self.rest_rad
        return 0.5 * (d * d) @ self.k_Nmm_per_rad / 1000.0


def rest_angles_rad(design, *, rest_main_deg: float | None = None, rest_boundary_deg: float | None = None) -> dict:
    """Rest angle per role (rad). ``rest_main_deg`` / ``rest_boundary_deg`` override the design;
    the sub crease, unless the design gives it, rests where the Miura vertex puts it at the main
    rest angle (docs/model.md §5)."""
    alpha = design.pattern.alpha_rad
    rm = math.radians(design.main.rest_angle_deg if rest_main_deg is None else rest_main_deg)
    rb = math.radians(design.boundary.rest_angle_deg if rest_boundary_deg is None else rest_boundary_deg)
    rs_deg = design.sub.rest_angle_deg
    rs = float(sub_angle(rm, alpha)) if rs_deg is None else math.radians(rs_deg)
    out = {"main_inner": rm, "main_outer": float(outer_angle(rm)), "sub": rs, "boundary": rb}
    for role in ("main_inner", "main_outer"):
        own = design.creases.get(role)
        if own is not None and rest_main_deg is None:
            out[role] = math.radians(own.rest_angle_deg)
    return out


def crease_spec(design, role: str):
    """The crease values (``kappa`` or ``kappa_per_width``, rest angle) of crease role ``role``: a
    role's own entry in ``design.creases`` (a calibration applied to one main role only) before its
    section (``main`` for both main roles)."""
    return design.creases.get(role) or design.creases[_SECTION[role]]


def role_spring(design, role: str) -> tuple[float | None, float | None, float]:
    """(kappa per width in N mm/rad/mm, kappa in N mm/rad, rest angle in rad) the design gives
    crease role ``role`` (docs/model.md §5), one of them None as the design states it; what the
    coupon instructions size the test's load from (``leaffab coupon``)."""
    spec = crease_spec(design, role)
    return spec.kappa_per_width, spec.kappa, rest_angles_rad(design)[role]


def springs_with_spans(design, pattern, spans: dict | None, *, rest_main_deg: float | None = None,
                       rest_boundary_deg: float | None = None) -> CreaseSprings:
    """The crease springs of ``design`` whose PET creases are covered over ``spans`` (pattern
    edge -> (start, end) mm along the crease, docs/model.md §6).

    ``kappa`` gives k directly; ``kappa_per_width`` gives ``k = kappa_per_width * w_eff``, with
    w_eff from the perforation rule laid out on the covered span. The spans are those of the
    laminate as cut (:func:`leaffab.asbuilt.solve` finds them with the fold ranges they imply);
    ``None`` takes the upper-bound span of :func:`~leaffab.pattern.perforation.crease_perforation`.
    ``rest_main_deg`` / ``rest_boundary_deg`` override the design's rest angles.
    """
    return _springs(design, pattern, rest_main_deg, rest_boundary_deg, spans)


def _springs(design, pattern, rest_main_deg, rest_boundary_deg, spans=None) -> CreaseSprings:
    rest = rest_angles_rad(design, rest_main_deg=rest_main_deg, rest_boundary_deg=rest_boundary_deg)
    pet_roles = set(design.pet.creases)
    edges, roles, cells, ks, rests, widths = [], [], [], [], [], []
    perforations: dict[int, Perforation] = {}
    for e, role in enumerate(pattern.edges_role):
        if role == "free":
            continue
        i = len(edges)
        length = float(pattern.edge_lengths_mm[e])
        w = length
        if role in pet_roles:
            if spans is None:
                perf = crease_perforation(pattern, e, design.pet)
            else:
                perf = perforate_span(length, spans[e], cut_length_mm=design.pet.cut_length_mm,
                                      gap_mm=design.pet.gap_mm, name=f"{role} crease {pattern.edges_cell[e]}")
            perforations[i] = perf
            w = perf.w_eff_mm
        spec = crease_spec(design, role)
        k = spec.kappa if spec.kappa is not None else spec.kappa_per_width * w
        edges.append(e)
        roles.append(role)
        cells.append(pattern.edges_cell[e])
        ks.append(k)
        rests.append(rest[role])
        widths.append(w)
    return CreaseSprings(
        edges=np.array(edges, dtype=int),
        roles=tuple(roles),
        cells=tuple(cells),
        k_Nmm_per_rad=np.array(ks, dtype=float),
        rest_rad=np.array(rests, dtype=float),
        w_eff_mm=np.array(widths, dtype=float),
        perforations=perforations,
    )


def crease_angles(springs: CreaseSprings, rho_main, rho_boundary, alpha: float) -> np.ndarray:
    """Fold angle of every crease (..., 5n) from the per-cell main angles and per-boundary angles.

    ``rho_main`` and ``rho_boundary`` have shape (..., n), indexed by cell / boundary number - 1;
    each cell's outer main and sub creases follow its main crease through the Miura vertex.
    """
    rm = np.asarray(rho_main, dtype=float)
    rb = np.asarray(rho_boundary, dtype=float)
    idx = np.array(springs.cells) - 1
    out = np.empty(rm.shape[:-1] + (len(springs.roles),))
    for role, fn in (
        ("main_inner", lambda x: x),
        ("main_outer", outer_angle),
        ("sub", lambda x: sub_angle(x, alpha)),
    ):
        m = springs.mask(role)
        out[..., m] = fn(rm[..., idx[m]])
    m = springs.mask("boundary")
    out[..., m] = rb[..., idx[m]]
    return out


def path_energy_J(path, springs: CreaseSprings) -> np.ndarray:
    """Energy of every state of a rigid folding path (:class:`leaffab.kinematics.rigid.RigidPath`)
    with the crease springs ``springs`` (paper eq. energy, Fig 5b), J."""
    angles = crease_angles(springs, path.rho_main_rad, path.rho_boundary_rad, path.alpha_rad)
    return springs.energy_J(angles)
