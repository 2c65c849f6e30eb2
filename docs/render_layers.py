"""Render a PNG of every layer of the paper prototype from leaffab's own output, for the README.

Runs ``leaffab cut`` on the bundled prototype, then draws each written DXF as ``leaffab render``
does (:mod:`leaffab.render.layers`) into ``docs/img/cut-<layer>.png``. Run from the repository
root: ``python docs/render_layers.py``. For your own build: ``leaffab render OUTDIR``.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

OUT = Path(__file__).resolve().parent / "img"


def main() -> int:
    from leaffab import atomic
    from leaffab.cli import main as leaffab
    from leaffab.render.layers import render_folder
    from leaffab.resources import template_path

    with tempfile.TemporaryDirectory() as tmp:
        cut = Path(tmp)
        if leaffab(["cut", str(template_path("paper-prototype")), "-o", str(cut), "--format", "dxf"]) != 0:
            return 1
        for name, png in render_folder(cut).items():
            target = OUT / f"cut-{name}"
            atomic.write_bytes(target, png)
            print(target, f"{target.stat().st_size / 1024:.0f} kB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
