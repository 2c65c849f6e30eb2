"""File writers behind one interface: ``render(drawing) -> bytes``.

The writers are the only modules that touch ezdxf or svgwrite; the rest of leaffab builds
:class:`~leaffab.drawing.Drawing` objects.
"""

from __future__ import annotations

from typing import Callable

from leaffab.drawing import Drawing


def get_writer(fmt: str) -> Callable[[Drawing], bytes]:
    """The renderer for a format name (``"svg"`` or ``"dxf"``)."""
    if fmt == "svg":
        from leaffab.writers.svg import render_svg

        return render_svg
    if fmt == "dxf":
        from leaffab.writers.dxf import render_dxf

        return render_dxf
    raise ValueError(f"unknown format {fmt!r}")


FORMATS = ("dxf", "svg")
