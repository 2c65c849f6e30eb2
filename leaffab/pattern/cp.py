"""ORIPA crease-pattern text (``.cp``): one line ``type x1 y1 x2 y2`` per edge, the crease-pattern
format of ORIPA and Oriedita.

Line types follow ORIPA's ``OriLine``: 1 cut/border, 2 mountain, 3 valley (the FOLD library's
``oripa.type2fold`` maps them to B, M, V the same way). Coordinates are the FOLD file's: mm, O at
the origin, y up.
"""

from __future__ import annotations

from leaffab.pattern.geometry import CreasePattern

CP_TYPE = {"B": 1, "M": 2, "V": 3}


def _num(x: float) -> str:
    v = round(float(x), 9)
    return repr(0.0 if v == 0 else v)


def cp_text(pattern: CreasePattern) -> str:
    """Every edge of the pattern, in edge order, as ORIPA ``.cp`` lines.

    Examples
    --------
    >>> from leaffab.pattern import leaf_out_pattern
    >>> cp_text(leaf_out_pattern(3, 10.0, 5.0)).splitlines()[0]
    '3 0.0 0.0 10.0 0.0'
    """
    v = pattern.vertices_mm
    lines = [f"{CP_TYPE[asg]} {_num(v[a, 0])} {_num(v[a, 1])} {_num(v[b, 0])} {_num(v[b, 1])}"
             for (a, b), asg in zip(pattern.edges, pattern.edges_assignment)]
    return "\n".join(lines) + "\n"
