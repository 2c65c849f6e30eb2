"""FOLD export of the flat crease pattern (FOLD spec 1.1, https://github.com/edemaine/fold).

leaffab's own per-vertex, per-edge and per-face data use the spec's custom-property form,
``vertices_leaffab:point``, ``edges_leaffab:role``, ``edges_leaffab:cell``, ``faces_leaffab:cell``
(prefix ``vertices_``/``edges_``/``faces_``, then the ``leaffab:`` namespace), so that FOLD tools
that remove or renumber vertices, edges or faces (the FOLD library's ``filter.remove*``) keep
them aligned with the geometry. File-level data live under ``leaffab:parameters`` and
``leaffab:fold_to``.
"""

from __future__ import annotations

import json
import math

from leaffab import __version__
from leaffab.pattern.geometry import VERTEX_SLOT, CreasePattern

FOLD_SPEC = 1.1

_POINT = {slot: name for name, slot in VERTEX_SLOT.items()}


def _r(x: float) -> float:
    v = round(float(x), 9)
    return 0.0 if v == 0 else v


def vertex_labels(pattern: CreasePattern) -> list[str]:
    """docs/model.md §2 name of every vertex: ``"O"``, then ``"A1"``, ``"E1"``, ... (point and
    cell number)."""
    return ["O"] + [f"{_POINT[(i - 1) % 7]}{(i - 1) // 7 + 1}" for i in range(1, len(pattern.vertices_mm))]


def fold_dict(pattern: CreasePattern, *, title: str = "leaf-out crease pattern", fold_angles_rad=None,
              fold_to: dict | None = None, description: str | None = None) -> dict:
    """The flat pattern as a FOLD object: 2-D ``vertices_coords`` in mm, one assignment and target
    fold angle (degrees, FOLD sign: valley +, mountain -) and leaffab role per edge, counter-clockwise
    faces.

    ``fold_angles_rad`` (one per edge) is the state a simulator folds the pattern to; without it
    every angle is 0 (flat). ``fold_to`` is written as ``leaffab:fold_to`` and ``description`` as
    ``frame_description``.

    Examples
    --------
    >>> from leaffab.pattern import leaf_out_pattern
    >>> f = fold_dict(leaf_out_pattern(3, 10.0, 5.0))
    >>> len(f["vertices_coords"]), len(f["edges_vertices"]), len(f["faces_vertices"])
    (22, 33, 12)
    >>> f["vertices_leaffab:point"][:4]
    ['O', 'A1', 'E1', 'B1']
    """
    angles = [0.0] * len(pattern.edges) if fold_angles_rad is None else [_r(math.degrees(a)) for a in fold_angles_rad]
    if len(angles) != len(pattern.edges):
        raise ValueError("one fold angle per edge")
    out = {
        "file_spec": FOLD_SPEC,
        "file_creator": f"leaffab {__version__}",
        "file_classes": ["singleModel"],
        "frame_title": title,
        "frame_classes": ["creasePattern"],
        "frame_attributes": ["2D"],
        "frame_unit": "mm",
    }
    if description:
        out["frame_description"] = description
    out.update({
        "vertices_coords": [[_r(x), _r(y)] for x, y in pattern.vertices_mm],
        "vertices_leaffab:point": vertex_labels(pattern),
        "edges_vertices": [[int(a), int(b)] for a, b in pattern.edges],
        "edges_assignment": list(pattern.edges_assignment),
        "edges_foldAngle": angles,
        "edges_leaffab:role": list(pattern.edges_role),
        "edges_leaffab:cell": list(pattern.edges_cell),
        "faces_vertices": [list(map(int, f)) for f in pattern.faces],
        "faces_leaffab:cell": list(pattern.faces_cell),
        "leaffab:parameters": {
            "n_cell": pattern.n_cell,
            "L1_mm": pattern.L1_mm,
            "L2_mm": pattern.L2_mm,
            "outer_length_mm": pattern.outer_length_mm,
        },
    })
    if fold_to is not None:
        out["leaffab:fold_to"] = fold_to
    return out


def fold_json(pattern: CreasePattern, *, title: str = "leaf-out crease pattern", **kwargs) -> str:
    """:func:`fold_dict` serialised deterministically (keys in spec order, 1 space indent)."""
    return json.dumps(fold_dict(pattern, title=title, **kwargs), indent=1) + "\n"

