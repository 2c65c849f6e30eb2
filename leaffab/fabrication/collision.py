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
from shapely import affinity
from shapely.geometry import box

from leaffab.errors import LeaffabError
from leaffab.fabrication.comb import state_edges

_STEPS = 48
_AREA_TOL_MM2 = 1e-7


def _bodies(layers, kind: str, gaps: dict[str, float], depth_mm: float, adhesive_edge_mm: float, far_mm: float):
    left, right = [], []
    for layer in layers:
        if layer.role == "panel":
            eL, eR = state_edges(kind, gaps[layer.name], depth_mm)
        elif layer.role == "adhesive":
            eL, eR = adhesive_edge_mm, -adhesive_edge_mm
        else:
            continue
        left.append((layer.name, box(eL, layer.z_bottom_mm, far_mm, layer.z_top_mm)))
        right.append((layer.name, box(-far_mm, layer.z_bottom_mm, eR, layer.z_top_mm)))
    return left, right


def check_crease(*, label: str, layers, gaps: dict[str, float], depth_mm: float, adhesive_edge_mm: float,
                 valley_rad: float, mountain_rad: float) -> None:
    """Raise :class:`LeaffabError` naming crease and layers if the cross-section collides anywhere
    in ``[0, valley_rad]`` (valley) or ``[0, mountain_rad]`` (mountain)."""
    far = adhesive_edge_mm + depth_mm + 10.0
    for kind in ("plain", "left", "right"):
        left, right = _bodies(layers, kind, gaps, depth_mm, adhesive_edge_mm, far)
        for side, limit in (("valley", valley_rad), ("mountain", -mountain_rad)):
            if limit == 0.0:
                continue
            for rho in np.linspace(limit / _STEPS, limit, _STEPS):
                half = float(rho) / 2
                lb = [(n, affinity.rotate(g, half, origin=(0, 0), use_radians=True)) for n, g in left]
                rb = [(n, affinity.rotate(g, -half, origin=(0, 0), use_radians=True)) for n, g in right]
                lu = shapely.union_all([g for _, g in lb])
                ru = shapely.union_all([g for _, g in rb])
                if lu.intersection(ru).area <= _AREA_TOL_MM2:
                    continue
                for ln, lg in lb:
                    for rn, rg in rb:
                        if lg.intersection(rg).area > _AREA_TOL_MM2:
                            col = {"plain": "near its ends", "left": "in the left panel's teeth",
                                   "right": "in the right panel's teeth"}[kind]
                            raise LeaffabError(
                                f"crease {label}, layer {ln}: collides with layer {rn} of the other panel "
                                f"{col} at a {side} fold of {math.degrees(abs(rho)):.1f} deg (designed range "
                                f"{math.degrees(abs(limit)):.1f} deg incl. margin); reduce "
                                "[fabrication.comb].tooth_depth_mm or the layer thicknesses"
                            )
