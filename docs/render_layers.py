"""Render a PNG of every layer of the paper prototype from leaffab's own output, for the README.

Runs ``leaffab cut`` on the bundled prototype, then draws each written DXF with ezdxf's drawing
add-on (matplotlib backend) into ``docs/img/cut-<layer>.png``. Run from the repository root:
``python docs/render_layers.py``.
"""

from __future__ import annotations

import io
import sys
import tempfile
from pathlib import Path

OUT = Path(__file__).resolve().parent / "img"
WIDTH_PX = 560


def render_dxf_png(path: Path, *, width_px: int = WIDTH_PX) -> bytes:
    """PNG of one DXF file, white background, cut lines drawn at a visible width."""
    import ezdxf
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from ezdxf.addons.drawing import Frontend, RenderContext
    from ezdxf.addons.drawing.config import BackgroundPolicy, ColorPolicy, Configuration
    from ezdxf.addons.drawing.matplotlib import MatplotlibBackend

    doc = ezdxf.readfile(path)
    fig = plt.figure(dpi=100)
    ax = fig.add_axes([0, 0, 1, 1])
    config = Configuration(min_lineweight=0.35, background_policy=BackgroundPolicy.WHITE,
                           color_policy=ColorPolicy.COLOR)
    Frontend(RenderContext(doc), MatplotlibBackend(ax), config=config).draw_layout(doc.modelspace(), finalize=True)
    w, h = fig.get_size_inches()
    fig.set_size_inches(width_px / 100, width_px / 100 * h / w)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100, facecolor="white")
    plt.close(fig)
    from PIL import Image

    img = Image.open(io.BytesIO(buf.getvalue())).convert("P", palette=Image.ADAPTIVE, colors=16)
    out = io.BytesIO()
    img.save(out, format="PNG", optimize=True)
    return out.getvalue()


def main() -> int:
    from leaffab import atomic
    from leaffab.cli import main as leaffab
    from leaffab.resources import template_path

    with tempfile.TemporaryDirectory() as tmp:
        cut = Path(tmp)
        if leaffab(["cut", str(template_path("paper-prototype")), "-o", str(cut), "--format", "dxf"]) != 0:
            return 1
        for dxf in sorted(cut.glob("*.dxf")):
            target = OUT / f"cut-{dxf.stem}.png"
            atomic.write_bytes(target, render_dxf_png(dxf))
            print(target, f"{target.stat().st_size / 1024:.0f} kB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
