"""Every written layer file drawn by a real renderer: SVG through cairosvg, DXF through ezdxf's
drawing add-on (matplotlib). Each gives a non-empty picture of the file's size."""

from __future__ import annotations

import io
import json

import numpy as np
import pytest


LAYERS = ["paper_bottom", "vhb", "nylon", "adta", "paper_top", "pet_adhesive", "pet"]
DPI = 96.0


@pytest.fixture(scope="module")
def out(prototype_cut_folder):
    return prototype_cut_folder  # read only: one cut of the prototype for the session


def _ink(img) -> int:
    a = np.asarray(img.convert("L"))
    return int((a < 250).sum())


@pytest.mark.parametrize("layer", LAYERS)
def test_svg_rasterises_to_a_non_empty_picture_of_its_mm_size(out, layer):
    cairosvg = pytest.importorskip("cairosvg", reason="cairosvg (and libcairo) needed to rasterise SVG")
    from PIL import Image

    frame = json.loads((out / "manifest.json").read_text())["frame_mm"]
    png = cairosvg.svg2png(url=str(out / f"{layer}.svg"), dpi=DPI, background_color="white")
    img = Image.open(io.BytesIO(png))
    w_mm, h_mm = frame[2] - frame[0], frame[3] - frame[1]
    # the page is the frame plus kerf/2 on each side (0.1 mm in all)
    assert img.size[0] == pytest.approx((w_mm + 0.1) / 25.4 * DPI, abs=1.5)
    assert img.size[1] == pytest.approx((h_mm + 0.1) / 25.4 * DPI, abs=1.5)
    assert _ink(img) > 500


@pytest.mark.parametrize("layer", LAYERS)
def test_dxf_draws_to_a_non_empty_picture_of_its_extent(out, layer):
    import ezdxf
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from ezdxf.addons.drawing import Frontend, RenderContext
    from ezdxf.addons.drawing.matplotlib import MatplotlibBackend
    from PIL import Image

    doc = ezdxf.readfile(out / f"{layer}.dxf")
    msp = doc.modelspace()
    fig = plt.figure(figsize=(4, 4), dpi=100)
    ax = fig.add_axes([0, 0, 1, 1])
    Frontend(RenderContext(doc), MatplotlibBackend(ax)).draw_layout(msp, finalize=True)
    x0, y0, w, h = ax.dataLim.bounds
    frame = json.loads((out / "manifest.json").read_text())["frame_mm"]
    # what was drawn spans the sheet frame (plus kerf/2 on each side)
    assert (x0, y0, w, h) == pytest.approx((frame[0] - 0.05, frame[1] - 0.05, frame[2] - frame[0] + 0.1,
                                            frame[3] - frame[1] + 0.1), abs=0.05)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100, facecolor="white")
    plt.close(fig)
    img = Image.open(buf)
    # the add-on fits the figure to the drawing: the picture has the sheet frame's proportions
    assert img.size[0] / img.size[1] == pytest.approx(w / h, rel=0.01)
    assert _ink(img) > 500
