"""The as-built model (docs/model.md §8): the laminate as cut and its springs agree at the fixed
point, it says when it did not converge, and a design leaffab cannot cut says so wherever its
numbers appear."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import numpy as np
import pytest

from leaffab.asbuilt import TOLERANCE_RAD, solve
from leaffab.design import CreaseSpec

STIFF_MAIN = {"main": CreaseSpec(None, 0.3, 20.0)}


def _stiff_main(prototype):
    """The prototype with PET-stiffened main creases as well: its stable states depend on the PET
    covered lengths, so the fixed point takes several passes."""
    return replace(prototype, creases={**prototype.creases, **STIFF_MAIN},
                   pet=replace(prototype.pet, creases=("boundary", "main_outer")))


def _scipy_stable_psi(springs, alpha):
    """The lowest open and closed minima of E(psi) on the uniform path by scipy's bounded scalar
    minimiser, a second route to the landscape's own zoom search."""
    from scipy.optimize import minimize_scalar

    from leaffab.energy.springs import crease_angles
    from leaffab.kinematics.uniform import branch_limits, rho_boundary, rho_main

    n = len(set(springs.cells))

    def energy(psi):
        rm = np.full((1, n), float(rho_main(psi, alpha)))
        rb = np.full((1, n), float(rho_boundary(psi)))
        return float(springs.energy_J(crease_angles(springs, rm, rb, alpha))[0])

    lo, hi = branch_limits(alpha)
    out = []
    for a, b in ((lo, 0.0), (0.0, hi)):
        grid = np.linspace(a, b, 401)
        k = int(np.argmin([energy(p) for p in grid]))
        res = minimize_scalar(energy, bounds=(grid[max(k - 1, 0)], grid[min(k + 1, 400)]), method="bounded",
                              options={"xatol": 1e-12})
        out.append(float(res.x))
    return tuple(out)


@pytest.mark.parametrize("stiff", [False, True])
def test_the_laminate_as_cut_is_the_one_its_own_springs_fold(prototype, stiff):
    from leaffab.fabrication.motion import fold_ranges
    from leaffab.fabrication.plan import leaf_plan_with_covers

    design = _stiff_main(prototype) if stiff else prototype
    ab = solve(design)
    assert ab.converged and ab.cuttable and ab.notes == ()
    assert ab.residual_rad <= TOLERANCE_RAD
    # one more turn of the chain from the result, with the minima found by scipy instead
    psi = _scipy_stable_psi(ab.springs, design.pattern.alpha_rad)
    assert psi == pytest.approx((ab.ranges.psi_open_rad, ab.ranges.psi_closed_rad), abs=1e-6)
    roles = [f.role for f in ab.plan.frames]
    plan, covers = leaf_plan_with_covers(design, ab.pattern, fold_ranges(roles, *psi, design.pattern.alpha_rad))
    spans = {plan.frames[c].edge: cov.span for c, cov in covers.items()}
    assert spans.keys() == ab.spans.keys()
    for e, (s0, s1) in spans.items():
        assert (s0, s1) == pytest.approx(ab.spans[e], abs=1e-5)


def test_boundary_only_stiffness_settles_in_one_pass_and_stiff_mains_take_several(prototype):
    # boundary-only: the minima sit at psi = +-rest/2 whatever the stiffness (docs/model.md §6)
    one = solve(prototype)
    assert one.iterations == 1
    assert one.ranges.psi_closed_rad == pytest.approx(math.radians(71.8) / 2, abs=1e-6)
    several = solve(_stiff_main(prototype))
    assert 2 <= several.iterations <= 10


def test_a_fixed_point_stopped_short_says_so(prototype):
    ab = solve(_stiff_main(prototype), max_iterations=1)
    assert not ab.converged and ab.residual_rad > TOLERANCE_RAD
    assert ab.as_json()["converged"] is False and ab.as_json()["iterations"] == 1
    assert len(ab.notes) == 1 and "did not converge in 1 passes" in ab.notes[0]


def _refused(prototype):
    # a 2 mm PET strip has no stretch bonded on both sides of the boundary crease
    return replace(prototype, pet=replace(prototype.pet, strip_width_mm=2.0), source=None)


def test_a_design_that_cannot_be_cut_gets_the_upper_bound_springs_and_says_so(prototype):
    from leaffab.pattern.perforation import crease_perforation

    d = _refused(prototype)
    ab = solve(d)
    assert not ab.cuttable and ab.plan is None and ab.spans is None
    assert "no stretch of its PET strip" in str(ab.refusal)
    assert ab.as_json()["cuttable"] is False and "leaffab cut refuses this design" in ab.notes[0]
    upper = [crease_perforation(ab.pattern, int(ab.springs.edges[i]), d.pet).w_eff_mm
             for i in sorted(ab.springs.perforations)]
    assert [ab.springs.w_eff_mm[i] for i in sorted(ab.springs.perforations)] == pytest.approx(upper)


def _write_refused(tmp_path):
    from leaffab.resources import template_path

    src = template_path("paper-prototype").read_text().replace("strip_width_mm = 8.0", "strip_width_mm = 2.0")
    d = tmp_path / "narrow.toml"
    # no [calibration]: the design's own values, so the note is all that differs from a cut design
    d.write_text(src.split("[calibration]")[0])
    return d


def test_predict_and_landscape_of_a_design_leaffab_cannot_cut_say_so(run_cli, tmp_path):
    d = _write_refused(tmp_path)
    code, out, err = run_cli("predict", d)
    assert code == 0, err
    assert "note: leaffab cut refuses this design" in out and "no stretch of its PET strip" in out
    code, out, _ = run_cli("predict", d, "--json")
    doc = json.loads(out)
    assert doc["as_built"]["cuttable"] is False and doc["notes"] and "upper-bound" in doc["notes"][0]
    code, out, _ = run_cli("landscape", d)
    assert code == 0 and "note: leaffab cut refuses this design" in out
    code, out, _ = run_cli("landscape", d, "--json")
    assert json.loads(out)["as_built"]["cuttable"] is False


def test_the_report_of_a_design_leaffab_cannot_cut_says_so_in_its_headline(tmp_path, run_cli):
    d = _write_refused(tmp_path)
    code, _, err = run_cli("report", d, "-o", tmp_path / "r.html", "--design-space-grid", "2")
    assert code == 0, err
    html = (tmp_path / "r.html").read_text()
    data = json.loads((tmp_path / "r.json").read_text())
    assert data["as_built"]["cuttable"] is False and data["manifest"] is None
    assert "<strong>Note:</strong> leaffab cut refuses this design" in html


def test_the_egap_map_of_a_design_leaffab_cannot_cut_uses_the_upper_bound_like_predict(prototype):
    # before, the map planned the laminate itself and raised the refusal
    from leaffab.prediction.egap import egap_map
    from leaffab.prediction.threshold import G_M_PER_S2, predict

    d = _refused(prototype)
    m = egap_map(d, rest_angle_deg=np.array([71.8]))
    h = predict(d).threshold_height_m
    assert m.threshold_height_m[0] == pytest.approx(h, rel=1e-6)
    # boundary-only: dE_g = n/2 k_B rest^2 with the upper-bound w_eff (docs/model.md §6)
    w = solve(d).springs.w_eff_mm[solve(d).springs.mask("boundary")]
    assert m.delta_E_g_J[0] == pytest.approx(0.5 * (0.76 * w).sum() * math.radians(71.8) ** 2 / 1000, rel=1e-5)
    assert h == pytest.approx(m.delta_E_g_J[0] / (0.0223 * G_M_PER_S2), rel=1e-6)


def test_springs_of_refuses_a_design_that_is_another_laminate(prototype):
    ab = solve(prototype)
    with pytest.raises(ValueError):
        ab.springs_of(replace(prototype, pet=replace(prototype.pet, gap_mm=5.0)))


def test_a_refusal_keeps_its_type_and_parts_when_the_design_file_is_named():
    # before, naming the design file turned a Refusal into a plain LeaffabError, so a caller could
    # no longer tell a physical refusal (with its suggested changes) from other bad input
    from leaffab.errors import naming_design_file
    from leaffab.fabrication.refusal import Change, Refusal

    class Named:
        source = "d.toml"

    exc = Refusal("crease sub A1-D1: no room", [Change("pattern", "L2_mm", 40.0)])
    exc.crease = 3
    with pytest.raises(Refusal) as caught:
        with naming_design_file(Named()):
            raise exc
    assert str(caught.value) == "d.toml: crease sub A1-D1: no room"
    assert caught.value.crease == 3 and caught.value.candidates == exc.candidates


def test_the_plan_cache_gives_what_planning_anew_gives(prototype):
    # the cache serves a plan made for another PET gap (same fold ranges) with this design in it
    from leaffab.asbuilt import PlanCache
    from leaffab.design.loader import with_pet_gap
    from leaffab.fabrication.cutset import leaf_layers

    cache = PlanCache()
    first = solve(prototype, cache=cache)
    tuned = with_pet_gap(prototype, 5.0)
    hit = solve(tuned, cache=cache)
    fresh = solve(tuned, cache=None)
    assert len(cache) == 1 and hit.plan.design is tuned and first.plan.design is prototype
    assert hit.spans == fresh.spans
    assert np.array_equal(hit.springs.k_Nmm_per_rad, fresh.springs.k_Nmm_per_rad)
    a = leaf_layers(hit.plan, hit.covers, hit.springs.perforations)
    b = leaf_layers(fresh.plan, fresh.covers, fresh.springs.perforations)
    assert [lc.names for lc in a.compensated] == [lc.names for lc in b.compensated]
    assert all(p.equals_exact(q, 0) for x, y in zip(a.compensated, b.compensated) for p, q in zip(x.pieces, y.pieces))
    cache.clear()
    assert len(cache) == 0


def test_a_comb_too_fine_to_plan_is_a_refusal_of_the_cut_not_of_the_energy_model(prototype):
    # cut refuses a 0.125 mm tooth pitch before any geometry; predict goes on and says so
    from leaffab.prediction.threshold import predict

    d = replace(prototype, fabrication=replace(prototype.fabrication,
                                               comb=replace(prototype.fabrication.comb, tooth_pitch_mm=0.125)))
    ab = solve(d)
    assert not ab.cuttable and "tooth_pitch_mm" in str(ab.refusal)
    pred = predict(d)
    assert pred.as_built["cuttable"] is False and "leaffab cut refuses this design" in pred.notes[0]
