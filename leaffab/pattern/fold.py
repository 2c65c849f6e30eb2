"""FOLD export of the flat crease pattern (FOLD spec 1.1, https://github.com/edemaine/fold)."""

from __future__ import annotations

import json

from leaffab import __version__
from leaffab.pattern.geometry import CreasePattern

FOLD_SPEC = 1.1


def _r(x: float) -> float:
    v = round(float(x), 9)
    return 0.0 if v == 0 else v


def fold_dict(pattern: CreasePattern, *, title: str = "leaf-out crease pattern") -> dict:
    """The flat pattern as a FOLD object: 2-D ``vertices_coords`` in mm, one assignment, flat fold
    angle (0 deg) and leaffab role per edge, counter-clockwise faces.

    Examples
    --------
    >>> from leaffab.pattern import leaf_out_pattern
    >>> f = fold_dict(leaf_out_pattern(3, 10.0, 5.0))
    >>> len(f["vertices_coords"]), len(f["edges_vertices"]), len(f["faces_vertices"])
    (22, 33, 12)
    """
    return {
        "file_spec": FOLD_SPEC,
        "file_creator": f"leaffab {__version__}",
        "file_classes": ["singleModel"],
        "frame_title": title,
        "frame_classes": ["creasePattern"],
        "frame_attributes": ["2D"],
        "frame_unit": "mm",
        "vertices_coords": [[_r(x), _r(y)] for x, y in pattern.vertices_mm],
        "edges_vertices": [[int(a), int(b)] for a, b in pattern.edges],
        "edges_assignment": list(pattern.edges_assignment),
        "edges_foldAngle": [0.0] * len(pattern.edges),
        "faces_vertices": [list(map(int, f)) for f in pattern.faces],
        "leaffab:edges_role": list(pattern.edges_role),
        "leaffab:edges_cell": list(pattern.edges_cell),
        "leaffab:faces_cell": list(pattern.faces_cell),
        "leaffab:parameters": {
            "n_cell": pattern.n_cell,
            "L1_mm": pattern.L1_mm,
            "L2_mm": pattern.L2_mm,
            "outer_length_mm": pattern.outer_length_mm,
        },
    }


def fold_json(pattern: CreasePattern, *, title: str = "leaf-out crease pattern") -> str:
    """:func:`fold_dict` serialised deterministically (sorted keys stay in spec order, 1 space)."""
    return json.dumps(fold_dict(pattern, title=title), indent=1) + "\n"
