"""File writers behind one interface: ``render(drawing) -> bytes``.

The writers are the only modules that touch ezdxf, svgwrite or matplotlib's PDF backend; the rest
of leaffab builds :class:`~leaffab.drawing.Drawing` objects. Every writer renders every layer and
entity of a drawing in the order given.
"""

from __future__ import annotations

from functools import partial
from typing import Callable

from leaffab.drawing import Drawing

FORMATS = ("dxf", "svg", "pdf", "lbrn2")
"""Every cut-file format: DXF, SVG, one-page 1:1 PDF, LightBurn project."""
DXF_VERSIONS = ("R2010", "R12")


def get_writer(fmt: str, *, dxf_version: str = "R2010") -> Callable[[Drawing], bytes]:
    """The renderer for a format name in :data:`FORMATS`; ``dxf_version`` (one of
    :data:`DXF_VERSIONS`) applies to ``"dxf"``."""
    if fmt == "svg":
        from leaffab.writers.svg import render_svg

        return render_svg
    if fmt == "dxf":
        from leaffab.writers.dxf import render_dxf

        return partial(render_dxf, version=dxf_version)
    if fmt == "pdf":
        from leaffab.writers.pdf import render_pdf

        return render_pdf
    if fmt == "lbrn2":
        from leaffab.writers.lbrn2 import render_lbrn2

        return render_lbrn2
    raise ValueError(f"unknown format {fmt!r}")
