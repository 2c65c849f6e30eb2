"""Draw the DXF layer files of a ``leaffab build`` or ``leaffab cut`` folder to PNG.

The pictures are made from the files as written, read back by ezdxf and drawn by its drawing
add-on (matplotlib backend): what the laser program will open, not leaffab's own geometry, so a
picture shows any difference between the two. The README's layer pictures are made this way
(``docs/render_layers.py``). Output is deterministic: the same DXF gives the same PNG bytes.
"""

from __future__ import annotations

import io
import json
from pathlib import Path

from leaffab.errors import LeaffabError
from leaffab.progress import Progress, counted, silent

WIDTH_PX = 560
"""Default picture width."""

MIN_LINE_MM = 0.35
"""Lines are drawn at least this wide (mm of the drawing), so a hairline cut stays visible."""


def layer_files(folder: Path) -> list[Path]:
    """The DXF layer files of ``folder``, bottom to top: in the order its ``manifest.json`` lists
    the layers, else every ``*.dxf`` by name."""
    folder = Path(folder)
    if not folder.is_dir():
        raise LeaffabError(f"{folder}: no such folder (give the folder leaffab build or cut wrote)")
    manifest = folder / "manifest.json"
    names: list[str] = []
    if manifest.is_file():
        try:
            doc = json.loads(manifest.read_text(encoding="utf-8"))
            names = [f for layer in doc.get("layers", []) for f in layer.get("files", []) if f.lower().endswith(".dxf")]
        except (ValueError, AttributeError, TypeError):
            raise LeaffabError(f"{manifest}: not a leaffab manifest (JSON with a 'layers' list)") from None
    files = [folder / n for n in names if (folder / n).is_file()] or sorted(folder.glob("*.dxf"))
    if not files:
        raise LeaffabError(f"{folder}: no DXF layer files to draw (build or cut with --format dxf, the default)")
    return files


def render_dxf_png(path: Path, *, width_px: int = WIDTH_PX) -> bytes:
    """PNG of one DXF file: white background, each entity in its layer's colour, lines at least
    :data:`MIN_LINE_MM` wide, ``width_px`` wide and as tall as the drawing's proportions."""
    import ezdxf
    from ezdxf.addons.drawing import Frontend, RenderContext
    from ezdxf.addons.drawing.config import BackgroundPolicy, ColorPolicy, Configuration
    from ezdxf.addons.drawing.matplotlib import MatplotlibBackend
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from PIL import Image

    try:
        doc = ezdxf.readfile(path)
    except (OSError, ezdxf.DXFError) as exc:
        raise LeaffabError(f"{path}: cannot be read as DXF ({exc})") from None
    fig = Figure(dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_axes([0, 0, 1, 1])
    config = Configuration(min_lineweight=MIN_LINE_MM, background_policy=BackgroundPolicy.WHITE,
                           color_policy=ColorPolicy.COLOR)
    Frontend(RenderContext(doc), MatplotlibBackend(ax), config=config).draw_layout(doc.modelspace(), finalize=True)
    w, h = fig.get_size_inches()
    fig.set_size_inches(width_px / 100, width_px / 100 * h / w)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100, facecolor="white", metadata={"Software": None})
    img = Image.open(io.BytesIO(buf.getvalue())).convert("P", palette=Image.ADAPTIVE, colors=16)
    out = io.BytesIO()
    img.save(out, format="PNG", optimize=True)
    return out.getvalue()


def render_folder(folder: Path, *, width_px: int = WIDTH_PX, progress: Progress = silent) -> dict[str, bytes]:
    """``{"<layer>.png": PNG}`` for every DXF layer file of ``folder`` (:func:`layer_files`)."""
    if not 16 <= width_px <= 20000:
        raise LeaffabError(f"--width {width_px}: expected a picture width of 16 to 20000 px")
    return {f"{p.stem}.png": render_dxf_png(p, width_px=width_px)
            for p in counted(progress, "render: layers", layer_files(folder))}
