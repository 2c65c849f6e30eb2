"""The full build of one design: every output file in one folder.

All outputs are rendered in memory first and then written, each atomically, so an error in any
step leaves the folder as it was.
"""

from __future__ import annotations

from pathlib import Path

from leaffab import atomic
from leaffab.design import Design


def build_outputs(design: Design) -> dict[str, bytes]:
    """File name -> contents for every output of :func:`build`."""
    from leaffab.pattern import pattern_for
    from leaffab.pattern.fold import fold_json
    from leaffab.pattern.svg import crease_pattern_drawing
    from leaffab.writers.svg import render_svg

    from leaffab.fabrication.cutset import cut_outputs

    pattern = pattern_for(design)
    title = f"{design.name} crease pattern"
    outputs = {
        "pattern.fold": fold_json(pattern, title=title).encode(),
        "pattern.svg": render_svg(crease_pattern_drawing(pattern, title=title)),
    }
    cut = cut_outputs(design)
    clash = sorted(set(cut) & set(outputs))
    if clash:
        raise AssertionError(f"cut files collide with other outputs: {clash}")
    outputs.update(cut)
    return outputs


def build(design: Design, outdir: Path, *, protect: tuple[Path, ...] = ()) -> list[Path]:
    """Write every output for ``design`` into ``outdir``; returns the written paths."""
    outputs = build_outputs(design)
    return [atomic.write_bytes(outdir / name, data, protect=protect) for name, data in sorted(outputs.items())]
