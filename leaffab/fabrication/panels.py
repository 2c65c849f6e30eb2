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
    rest = outline.difference(shapely.union_all(cuts))
    parts = [p for p in getattr(rest, "geoms", [rest]) if not p.is_empty]
    owner: dict[int, list[Polygon]] = {}
    for p in parts:
        areas = [p.intersection(f).area for f in faces]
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
