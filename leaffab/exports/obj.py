"""Wavefront OBJ mesh of one folded state: one quad per rigid panel, coordinates in mm."""

from __future__ import annotations

from leaffab import __version__


def num(x: float) -> str:
    """Coordinates to 1e-9 mm, so that the written panels stay planar to that level (the drawing
    format's 0.1 um would not); no negative zero, no trailing zeros."""
    s = f"{x:.9f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def obj_text(pattern, coords, *, title: str = "leaf-out folded state") -> str:
    """OBJ text: ``v x y z`` per vertex (mm) and one ``f`` quad per panel, grouped by cell.

    Examples
    --------
    >>> import numpy as np
    >>> from leaffab.pattern import leaf_out_pattern
    >>> p = leaf_out_pattern(3, 10.0, 5.0)
    >>> t = obj_text(p, np.column_stack([p.vertices_mm, np.zeros(22)]))
    >>> sum(line.startswith("f ") for line in t.splitlines())
    12
    """
    lines = [f"# {title}", f"# leaffab {__version__}; units mm; one quad per rigid panel"]
    lines += [f"v {num(x)} {num(y)} {num(z)}" for x, y, z in coords]
    cell = None
    for f, c in zip(pattern.faces, pattern.faces_cell):
        if c != cell:
            cell = c
            lines.append(f"g cell{c}")
        lines.append("f " + " ".join(str(v + 1) for v in f))
    return "\n".join(lines) + "\n"
