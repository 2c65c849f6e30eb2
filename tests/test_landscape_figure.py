"""The energy-landscape figure (report, ``leaffab landscape --plot``): its gap labels are measured on
the drawn figure (Agg renderer): inside the axes, off the curve, apart from each other and the legend."""

import numpy as np
import pytest
from shapely.geometry import LineString, box

from leaffab.asbuilt import landscape  # the springs of the laminate as cut, as the report and `leaffab landscape` draw it
from leaffab.plots.landscape import GAP_LABEL_GID, landscape_figure

CASES = [("paper-prototype", None, None), ("theory-identical-kappa", None, None), ("theory-identical-kappa", 150, -10),
         ("theory-identical-kappa", 60, -120), ("paper-prototype", 0, -170), ("theory-identical-kappa", 175, -90)]


def _extents(fig):
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    canvas.draw()  # as savefig draws it: the final layout
    renderer = canvas.get_renderer()
    ax = fig.axes[0]
    labels = [t for t in fig.findobj(lambda a: a.get_gid() == GAP_LABEL_GID)]
    curve = next(line for line in ax.get_lines() if line.get_gid() == "energy")
    xy = ax.transData.transform(np.column_stack(curve.get_data()))
    return renderer, ax, labels, LineString(xy), ax.get_legend()


@pytest.mark.parametrize("template, rest_main, rest_boundary", CASES)
def test_gap_labels_are_inside_the_figure_and_cross_no_curve(template, rest_main, rest_boundary):
    from leaffab.design import load_design
    from leaffab.resources import template_path

    ls = landscape(load_design(template_path(template)), rest_main_deg=rest_main, rest_boundary_deg=rest_boundary)
    if ls.peak is None:
        pytest.skip("no barrier: no gap labels")  # the case list is chosen to be bistable; see the assert below
    fig = landscape_figure(ls, title="t")
    renderer, ax, labels, curve, legend = _extents(fig)
    texts = "\n".join(t.get_text() for t in labels)
    assert "Delta E_g" in texts and "Delta E_r" in texts
    assert f"{ls.delta_E_g_J * 1000:.3f} mJ" in texts and f"{ls.delta_E_r_J * 1000:.3f} mJ" in texts
    fig_box = box(0, 0, *renderer.get_canvas_width_height())
    ax_bb = ax.get_window_extent(renderer)
    boxes = []
    for t in labels:
        bb = t.get_window_extent(renderer)
        r = box(bb.x0, bb.y0, bb.x1, bb.y1)
        assert fig_box.contains(r), (t.get_text(), bb)  # not clipped by the figure's edge
        if t.axes is ax:
            assert box(ax_bb.x0, ax_bb.y0, ax_bb.x1, ax_bb.y1).contains(r), t.get_text()
        assert not r.intersects(curve), t.get_text()
        lb = legend.get_window_extent(renderer)
        assert not r.intersects(box(lb.x0, lb.y0, lb.x1, lb.y1)), t.get_text()
        assert all(not r.intersects(o) for o in boxes)
        boxes.append(r)


def test_the_case_list_holds_barriers():
    from leaffab.design import load_design
    from leaffab.resources import template_path

    with_peak = [c for c in CASES if landscape(load_design(template_path(c[0])), rest_main_deg=c[1],
                                               rest_boundary_deg=c[2]).peak is not None]
    assert len(with_peak) >= 5
