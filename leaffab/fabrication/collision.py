"""Collision check of a crease's cross-section over its designed fold range (DESIGN-NOTES
section 8), independent of the gap formula.

In every column kind of the comb (plain, left-owned, right-owned) the rigid layers (paper panels
and adhesives) of the two panels are rectangles in the (y, z) plane, z from the hinge plane. Both
panels turn rigidly about the hinge axis (y = z = 0), the left one by +rho/2 and the right one by
-rho/2; the check sweeps rho from 0 to the design angle of each fold side and fails on any overlap
between a left body and a right body. The nylon hinge bends and the PET stiffener bends across
its own crease, so neither is a rigid body here.
"""

from __future__ import annotations

import math

import numpy as np
import shapely

from leaffab.errors import LeaffabError
from leaffab.fabrication.comb import state_edges

STEPS = 96
_AREA_TOL_MM2 = 1e-7
_KIND_TEXT = {"plain": "near its ends", "left": "in the left panel's teeth", "right": "in the right panel's teeth"}


def _bodies(layers, kind: str, gaps: dict[str, float], depth_mm: float, adhesive_edge_mm: float, far_mm: float):
    """(names, left boxes, right boxes) with boxes as (y0, z0, y1, z1)."""
    names, left, right = [], [], []
    for layer in layers:
        if layer.role == "panel":
            eL, eR = state_edges(kind, gaps[layer.name], depth_mm)
        elif layer.role == "adhesive":
            eL, eR = adhesive_edge_mm, -adhesive_edge_mm
        else:
            continue
        names.append(layer.name)
        left.append((eL, layer.z_bottom_mm, far_mm, layer.z_top_mm))
        right.append((-far_mm, layer.z_bottom_mm, eR, layer.z_top_mm))
    return names, np.array(left), np.array(right)


def _rotated(boxes: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """Polygons of every box turned by every angle about the origin: shape (angles, boxes)."""
    y0, z0, y1, z1 = boxes.T
    corners = np.stack([np.stack([y0, z0], -1), np.stack([y1, z0], -1), np.stack([y1, z1], -1),
                        np.stack([y0, z1], -1)], axis=1)  # (boxes, 4, 2)
    c, s = np.cos(angles), np.sin(angles)
    rot = np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], axis=1)  # (angles, 2, 2)
    pts = np.einsum("aij,bkj->abki", rot, corners)
    return shapely.polygons(pts)


def check_crease(*, label: str, layers, gaps: dict[str, float], depth_mm: float, adhesive_edge_mm: float,
                 valley_rad: float, mountain_rad: float) -> None:
    """Raise :class:`LeaffabError` naming crease and layers if the cross-section collides anywhere
    in ``[0, valley_rad]`` (valley) or ``[0, mountain_rad]`` (mountain)."""
    far = adhesive_edge_mm + depth_mm + 10.0
    for kind in ("plain", "left", "right"):
        names, left, right = _bodies(layers, kind, gaps, depth_mm, adhesive_edge_mm, far)
        for side, limit in (("valley", valley_rad), ("mountain", -mountain_rad)):
            if limit == 0.0:
                continue
            rho = np.linspace(limit / STEPS, limit, STEPS)
            lp, rp = _rotated(left, rho / 2), _rotated(right, -rho / 2)
            area = shapely.area(shapely.intersection(lp[:, :, None], rp[:, None, :]))  # (angles, left, right)
            hit = np.argwhere(area > _AREA_TOL_MM2)
            if len(hit):
                a, i, j = hit[0]
                raise LeaffabError(
                    f"crease {label}, layer {names[i]}: collides with layer {names[j]} of the other panel "
                    f"{_KIND_TEXT[kind]} at a {side} fold of {math.degrees(abs(rho[a])):.1f} deg (designed range "
                    f"{math.degrees(abs(limit)):.1f} deg incl. margin); reduce the layer thicknesses or "
                    "fold_margin_deg, or change [fabrication.comb].tooth_depth_mm"
                )
