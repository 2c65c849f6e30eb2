"""Registration holes sized from [fabrication].pin_diameter_mm and pin_clearance_mm, on their own
layer, with room round them on every layer (read back from the DXF)."""

from __future__ import annotations

import pytest
from shapely import union_all
from shapely.geometry import Point

from _cut_readback import read_dxf
from leaffab.cli import main
from leaffab.pattern.geometry import leaf_out_pattern
from test_fabrication_rules import _design, _write


@pytest.mark.parametrize("pin_mm, clearance_mm", [(3.0, 0.0), (6.0, 0.25)])
def test_holes_are_pin_plus_clearance_wide_with_a_diameter_of_material_round_them(tmp_path, pin_mm, clearance_mm):
    data = _design(**{"fabrication.pin_diameter_mm": pin_mm, "fabrication.pin_clearance_mm": clearance_mm})
    out = tmp_path / "out"
    assert main(["cut", str(_write(tmp_path, data)), "-o", str(out)]) == 0
    kerf = data["fabrication"]["kerf_mm"]
    leaf = union_all(leaf_out_pattern(5, 70.0, 30.0).panel_polygons())
    hole_mm = pin_mm + clearance_mm
    for layer in ("paper_bottom", "nylon", "pet"):
        _doc, polys, _lines, circles, _t = read_dxf(out / f"{layer}.dxf")
        (frame,) = polys["FRAME"]
        pins = [(c, r) for name, c, r in circles if name == "REGISTRATION"]
        assert len(pins) == 3
        for c, r in pins:
            # the path runs half a kerf inside the hole's edge
            assert r + kerf / 2 == pytest.approx(hole_mm / 2, abs=1e-9)
            hole = Point(c).buffer(hole_mm / 2)
            assert frame.exterior.distance(hole) >= hole_mm - 1e-9
            assert leaf.distance(hole) >= hole_mm - 1e-9


def test_a_negative_pin_clearance_is_refused_naming_the_key(tmp_path, capsys):
    from test_fabrication_rules import _cut_error

    err = _cut_error(tmp_path, capsys, _design(**{"fabrication.pin_clearance_mm": -0.1}))
    assert "pin_clearance_mm" in err
