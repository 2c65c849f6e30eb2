"""FOLD (spec 1.1) file of folded states: the first state is the key frame, every further path step
a ``file_frames`` entry inheriting the topology. Each frame is a 3-D ``foldedForm`` in mm with the
fold angle of every edge in degrees (positive valley, the FOLD convention and leaffab's). leaffab's
per-vertex/edge/face data use the FOLD custom-property form (``edges_leaffab:role``, ...), as in
:mod:`leaffab.pattern.fold`."""

from __future__ import annotations

import json
import math

from leaffab import __version__
from leaffab.pattern.fold import FOLD_SPEC, vertex_labels


def _r(x: float) -> float:
    v = round(float(x), 9)
    return 0.0 if v == 0 else v


def _frame(coords, fold_angles_rad, title: str) -> dict:
    return {
        "frame_title": title,
        "frame_classes": ["foldedForm"],
        "frame_attributes": ["3D"],
        "frame_unit": "mm",
        "vertices_coords": [[_r(c) for c in p] for p in coords],
        "edges_foldAngle": [_r(math.degrees(a)) for a in fold_angles_rad],
    }


def folded_fold_dict(pattern, frames, *, title: str) -> dict:
    """FOLD object for ``frames``: a sequence of ``(coords (V, 3) mm, edge fold angles (E,) rad,
    frame title)``; one frame gives a single model, more give an animation."""
    frames = list(frames)
    if not frames:
        raise ValueError("no frames")
    key = _frame(*frames[0])
    out = {
        "file_spec": FOLD_SPEC,
        "file_creator": f"leaffab {__version__}",
        "file_title": title,
        "file_classes": ["singleModel"] if len(frames) == 1 else ["animation"],
        **key,
        "vertices_leaffab:point": vertex_labels(pattern),
        "edges_vertices": [[int(a), int(b)] for a, b in pattern.edges],
        "edges_assignment": list(pattern.edges_assignment),
        "faces_vertices": [list(map(int, f)) for f in pattern.faces],
        "edges_leaffab:role": list(pattern.edges_role),
        "edges_leaffab:cell": list(pattern.edges_cell),
        "faces_leaffab:cell": list(pattern.faces_cell),
    }
    if len(frames) > 1:
        out["file_frames"] = [
            {**_frame(*f), "frame_parent": 0, "frame_inherit": True} for f in frames[1:]
        ]
    return out


def folded_fold_json(pattern, frames, *, title: str) -> str:
    """:func:`folded_fold_dict` serialised deterministically."""
    return json.dumps(folded_fold_dict(pattern, frames, title=title), indent=1) + "\n"
