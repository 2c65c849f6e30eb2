"""Panel layers (role ``panel``): one paper piece per panel, 4n per layer, separated along every
crease by that layer's comb cut (:mod:`.comb`)."""

from __future__ import annotations

import shapely
from shapely.geometry import Polygon

from leaffab.errors import LeaffabError


def panel_pieces(layer_name: str, outline: Polygon, faces: list[Polygon], cuts: list[Polygon], *,
                 names=None) -> tuple[Polygon, ...]:
    """The leaf outline less every crease cut of this layer, as one piece per panel (face order).

    Raises :class:`LeaffabError` if the cuts do not leave exactly one piece per panel (a gap so wide
    it swallows a panel, or cuts that strand a fragment).
    """
    import numpy as np

    rest = outline.difference(shapely.union_all(cuts))
    parts = [p for p in getattr(rest, "geoms", [rest]) if not p.is_empty]
    owner: dict[int, list[Polygon]] = {}
    tree = shapely.STRtree(faces)
    centres = shapely.get_coordinates(shapely.centroid(tree.geometries))
    for p in parts:
        # a piece holding exactly one panel's centre is that panel's (the cuts are bands along the
        # creases, far from a panel's centre); any other piece goes to the first panel of largest
        # overlap, among the panels whose boxes meet it (any other overlaps it with area 0)
        held = np.flatnonzero(shapely.contains_xy(p, centres[:, 0], centres[:, 1]))
        if len(held) == 1:
            owner.setdefault(int(held[0]), []).append(p)
            continue
        near = np.sort(tree.query(p))
        areas = shapely.area(shapely.intersection(p, tree.geometries.take(near))).tolist()
        owner.setdefault(int(near[max(range(len(near)), key=areas.__getitem__)]), []).append(p)
    if len(parts) != len(faces) or len(owner) != len(faces):
        names = names or [f"panel {i + 1}" for i in range(len(faces))]
        missing = ", ".join(names[i] for i in range(len(faces)) if i not in owner)
        extra = ", ".join(names[i] for i, ps in sorted(owner.items()) if len(ps) > 1)
        detail = (f"{missing} vanish" if missing else "") + (
            f"{'; ' if missing else ''}{extra} break into fragments" if extra else "")
        raise LeaffabError(
            f"layer {layer_name}: the crease cuts leave {len(parts)} pieces instead of {len(faces)} ({detail}); "
            "the comb gaps or teeth are too large for the panels"
        )
    return tuple(owner[i][0] for i in range(len(faces)))
