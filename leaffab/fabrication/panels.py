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
    face_array = np.asarray(faces, dtype=object)
    for p in parts:
        # the same intersection areas as one call per face, in one vectorised call; a face that
        # does not touch the piece has area 0 either way
        areas = shapely.area(shapely.intersection(p, face_array)).tolist()
        owner.setdefault(max(range(len(faces)), key=areas.__getitem__), []).append(p)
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
