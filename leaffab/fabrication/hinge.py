"""The hinge layer (role ``hinge``): one continuous nylon piece, the whole leaf outline, nothing
cut inside, so it spans every crease."""

from __future__ import annotations

from shapely.geometry import Polygon


def hinge_pieces(outline: Polygon) -> tuple[Polygon, ...]:
    return (outline,)
