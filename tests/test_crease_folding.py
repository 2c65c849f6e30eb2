"""Creases fold (docs/model.md §8): the cross-section of a crease, every layer of
the stack with the nylon held to a straight hinge, swept through the designed fold range."""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from leaffab.errors import LeaffabError
from leaffab.fabrication.collision import CollisionError, check_crease
from leaffab.asbuilt import solve


@pytest.fixture(scope="module")
def plan(prototype):
    return solve(prototype).plan


def _main_inner(plan):
    return next(f for f in plan.frames if f.role == "main_inner")


def test_old_layout_with_teeth_on_both_paper_layers_fails_the_new_check_where_the_tooth_meets_the_nylon(plan):
    # The old comb: teeth on both paper layers, the inside layer's tooth past the hinge axis.
    f = _main_inner(plan)
    v, m = plan.range_rad(f.crease)
    gaps = {k: g.gap_mm for k, g in plan.gaps[f.crease].items()}
    d = plan.design.fabrication.comb.tooth_depth_mm
    with pytest.raises(CollisionError) as err:
        check_crease(label=f.label, layers=plan.stack, gaps=gaps, depth_mm=d,
                     adhesive_edge_mm=plan.half_widths[f.crease] + 0.5, valley_rad=v, mountain_rad=m,
                     pet_edge_mm=plan.pet_keepout[f.crease])
    e = err.value
    assert {e.layer, e.other} == {"paper_top", "nylon"}
    # By hand: the tooth's far lower corner (-d, z0) turns by rho relative to the other panel and
    # meets the top face of its nylon (z = t_n / 2) when z0 cos(rho) - d sin(rho) = t_n / 2.
    top = next(s for s in plan.stack if s.name == "paper_top")
    z0, tn2 = top.z_bottom_mm, 0.025 / 2
    r = math.hypot(z0, d)
    rho_hit = math.atan2(z0, d) - math.asin(tn2 / r)
    step = v / 96
    assert rho_hit <= e.rho_rad <= rho_hit + step + 1e-12
    assert math.degrees(e.rho_rad) < 7.0  # far below the 129.8 deg the crease must reach


def test_leaving_the_nylon_out_of_the_sweep_hid_the_old_collision(plan):
    # The same old layout passes when the nylon is not a body: why the earlier check never saw it.
    from leaffab.fabrication.collision import check_section, laminate_edges

    f = _main_inner(plan)
    v, m = plan.range_rad(f.crease)
    gaps = {k: g.gap_mm for k, g in plan.gaps[f.crease].items()}
    edges = laminate_edges(plan.stack, gaps=gaps, toothed={"paper_top": True, "paper_bottom": True},
                           depth_mm=1.5, adhesive_edge_mm=plan.half_widths[f.crease] + 0.5,
                           pet_edge_mm=plan.pet_keepout[f.crease])
    for kind in edges:
        edges[kind] = {k: e for k, e in edges[kind].items() if k != "nylon"}
    check_section(label=f.label, layers=plan.stack, edges=edges, valley_rad=v, mountain_rad=m)


def test_teeth_only_on_layers_outside_the_fold_and_a_thickness_rule_set_back_inside(plan):
    margin = math.radians(plan.design.fabrication.fold_margin_deg)
    for f in plan.frames:
        v = float(plan.ranges.valley_max_rad[f.crease])
        mt = float(plan.ranges.mountain_max_rad[f.crease])
        for layer in (s for s in plan.stack if s.role == "panel"):
            above = layer.z_bottom_mm >= 0
            inside = (above and v > 0) or (not above and mt > 0)
            if inside:
                t = layer.z_top_mm if above else -layer.z_bottom_mm
                rho = (v if above else mt) + margin
                assert not plan.toothed[f.crease][layer.name], (f.label, layer.name)
                assert plan.gaps[f.crease][layer.name].gap_mm == pytest.approx(
                    max(0.2, 2 * t * math.tan(rho / 2)), rel=1e-12)
            else:
                assert plan.toothed[f.crease][layer.name] == (plan.layouts[f.crease].n_columns >= 2)


def test_every_crease_of_the_prototype_passes_the_full_stack_sweep(plan):
    for f in plan.frames:
        v, m = plan.range_rad(f.crease)
        carries = f.role in plan.design.pet.creases
        edge = plan.half_widths[f.crease] + plan.design.fabrication.adhesive_inset_mm
        check_crease(label=f.label, layers=plan.stack, gaps={k: g.gap_mm for k, g in plan.gaps[f.crease].items()},
                     depth_mm=1.5, adhesive_edge_mm=edge, valley_rad=v, mountain_rad=m,
                     toothed=plan.toothed[f.crease], pet_edge_mm=edge if carries else plan.pet_keepout[f.crease],
                     carries_pet=carries)


@settings(max_examples=40, deadline=None)
@given(depth=st.floats(0.3, 3.0), rho_deg=st.floats(20.0, 170.0), z0=st.floats(0.05, 0.5))
def test_a_tooth_inside_the_fold_always_meets_the_nylon_and_a_set_back_never_does(depth, rho_deg, z0):
    # docs/model.md §8: an inside tooth reaches the hinge plane at atan(z0 / d) whatever d;
    # a plain set-back t tan(rho/2) on each side never collides up to rho.
    from leaffab.design.model import LayerSpec
    from leaffab.fabrication.gaps import thickness_gap_mm
    from leaffab.fabrication.stack import StackLayer

    nylon = StackLayer(LayerSpec("nylon", "nylon", 0.025, "hinge"), 0, -0.0125, 0.0125)
    top = StackLayer(LayerSpec("top", "paper", 0.5, "panel"), 1, z0, z0 + 0.5)
    rho = math.radians(rho_deg)
    gap = thickness_gap_mm(z0 + 0.5, rho)
    check_crease(label="c", layers=[nylon, top], gaps={"top": gap}, depth_mm=depth, adhesive_edge_mm=gap,
                 valley_rad=rho, mountain_rad=0.0, toothed={"top": False})
    if math.atan2(z0, depth) < rho * 0.98:
        with pytest.raises(LeaffabError, match="nylon"):
            check_crease(label="c", layers=[nylon, top], gaps={"top": gap}, depth_mm=depth, adhesive_edge_mm=gap,
                         valley_rad=rho, mountain_rad=0.0, toothed={"top": True})


def test_manifest_predict_and_tune_use_one_w_eff(tmp_path, run_cli):
    import json

    from leaffab.resources import template_path

    design = str(template_path("paper-prototype"))
    code, _, err = run_cli("cut", design, "-o", str(tmp_path / "cut"))
    assert code == 0, err
    manifest = json.loads((tmp_path / "cut" / "manifest.json").read_text())
    code, out, err = run_cli("predict", design, "--json")
    assert code == 0, err
    pred = json.loads(out)
    assert [c["w_eff_mm"] for c in manifest["pet_creases"]] == pytest.approx(pred["pet_w_eff_mm"], abs=1e-4)
    code, out, err = run_cli("tune", design, "--target-height", "0.3", "--json")
    assert code == 0, err
    tuned = json.loads(out)
    # the design's own gap is one of tune's options, with predict's threshold (same w_eff)
    own = [o for o in tuned["reachable"] if o["gap_mm"] == 11.5]
    assert len(own) == 1 and own[0]["threshold_height_m"] == pytest.approx(pred["threshold_height_m"], rel=1e-9)
    # the cut files of a crease list which layers carry teeth: only those outside its fold
    main = next(c for c in manifest["creases"] if c["crease"] == "main_inner O-A1")
    assert main["toothed_layers"] == ["paper_bottom"]
