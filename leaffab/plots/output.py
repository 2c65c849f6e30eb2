"""Deterministic figure output shared by every plot: same figure, same bytes.

No dates or software strings in the metadata, a fixed SVG id salt, glyphs as paths (so an SVG
renders the same without the fonts). matplotlib is imported only when a figure is written.
"""

from __future__ import annotations

import io

FORMATS = ("svg", "png", "pdf")
_METADATA = {
    "svg": {"Date": None, "Creator": None},
    "png": {"Software": None},
    "pdf": {"CreationDate": None, "Creator": None, "Producer": None},
}


def new_figure(figsize=(6.4, 4.8), **kw):
    """A matplotlib Figure not registered with pyplot (no global state, nothing to close)."""
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, layout=kw.pop("layout", "constrained"), **kw)


def figure_bytes(fig, fmt: str = "svg", *, dpi: int = 150) -> bytes:
    """Render ``fig`` as ``svg``, ``png`` or ``pdf`` bytes, deterministically."""
    import matplotlib

    if fmt not in FORMATS:
        raise ValueError(f"unknown figure format {fmt!r}")
    buf = io.BytesIO()
    with matplotlib.rc_context({"svg.hashsalt": "leaffab", "svg.fonttype": "path"}):
        fig.savefig(buf, format=fmt, metadata=_METADATA[fmt], dpi=dpi)
    return buf.getvalue()
