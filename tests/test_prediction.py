"""Drop threshold, its interval, the E_Gap map and PET gap tuning (docs/model.md §6),
each checked by a second route: the closed form for boundary-only designs, a brute-force scan of
the energy along the uniform path, and an exhaustive scan of gaps."""

import json
import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from leaffab.design import design_from_dict, load_design
from leaffab.asbuilt import solve
from leaffab.energy.springs import crease_angles
from leaffab.errors import LeaffabError
from leaffab.kinematics.uniform import branch_limits, rho_boundary, rho_main
from leaffab.prediction.calibrated import CalibrationValues, apply_calibration
from leaffab.prediction.drops import agreement, read_drops
from leaffab.prediction.egap import egap_map
from leaffab.prediction.threshold import G_M_PER_S2, predict
from leaffab.prediction.tuning import gap_options, tune
from leaffab.resources import template_path


def boundary_only(n, L1, L2, kpw, rest, gap, cut=1.0, clearance=0.5, mass=22.3):
    return design_from_dict({
        "pattern": {"n_cell": n, "L1_mm": L1, "L2_mm": L2},
        "creases": {"main": {"kappa": 0.0, "rest_angle_deg": 0.0}, "sub": {"kappa": 0.0},
                    "boundary": {"kappa_per_width": kpw, "rest_angle_deg": -rest}},
        "pet": {"creases": ["boundary"], "cut_length_mm": cut, "gap_mm": gap, "clearance_mm": clearance},
        "ball": {"mass_g": mass},
    })


def cut_count(length_mm, cut, gap):
    """m = floor(l / (c + g)), with the rule's own 1e-12 guard (docs/model.md §6): a covered length
    that is a whole number of pitches up to rounding (14.0 mm at a 2 mm pitch, computed as
    13.999999999999998) has that many cuts."""
    return np.floor(np.asarray(length_mm) / (cut + gap) + 1e-12)


def mean_w_eff(design, L2, n, cut, gap, clearance):
    """w_eff = l - m c with m = floor(l / (c + g)) recomputed from the strip's covered length l
    (the laminate's; checked by hand for the prototype in tests/_hand.py), which is never above
    the old bound L2 - clearance / sin(alpha)."""
    lengths = np.array([p.covered_length_mm for p in solve(design).springs.perforations.values()])
    assert len(lengths) == n and lengths.max() <= L2 - clearance / math.sin(math.pi / n) + 1e-9
    return float(np.mean(lengths - cut_count(lengths, cut, gap) * cut))


@settings(max_examples=40, deadline=None)
@given(n=st.integers(3, 12), L2=st.floats(15, 80), kpw=st.floats(0.05, 5), rest=st.floats(10, 150),
       gap=st.floats(1, 20), mass=st.floats(1, 200))
# Found on main: `leaffab cut` refuses this design (the PET of the 15 mm boundary crease has no
# bond on both sides), and its upper-bound covered length, 14 mm, is exactly 7 pitches
@example(n=6, L2=15.0, kpw=0.76, rest=97.0, gap=1.0, mass=22.3)
def test_boundary_only_threshold_is_the_closed_form(n, L2, kpw, rest, gap, mass):
    """h* = n/2 k_B rest^2 / (m g) with k_B = kpw * mean w_eff (docs/model.md §6), w_eff from the
    covered length the as-built model states: the laminate's when the design cuts; the upper bound
    L2 - clearance / sin(alpha), computed here by hand, when `leaffab cut` refuses it, which the
    prediction then says (docs/model.md §8)."""
    d = boundary_only(n, 60.0, L2, kpw, rest, gap, mass=mass)
    pred = predict(d)
    if solve(d).cuttable:
        assert pred.notes == () and pred.as_built["cuttable"] is True
        w_eff = mean_w_eff(d, L2, n, 1.0, gap, 0.5)
    else:
        assert pred.as_built["cuttable"] is False
        assert len(pred.notes) == 1 and pred.notes[0].startswith("leaffab cut refuses this design")
        bound = L2 - 0.5 / math.sin(math.pi / n)
        w_eff = float(bound - cut_count(bound, 1.0, gap) * 1.0)
    k_B = kpw * w_eff
    expected = n / 2 * k_B * math.radians(rest) ** 2 / 1000 / (mass / 1000 * G_M_PER_S2)
    assert pred.threshold_height_m == pytest.approx(expected, rel=1e-6)


def brute_force_delta_E_g(design, samples=400_001):
    """dE_g by dense sampling of E along the uniform path, independent of the landscape module."""
    s = solve(design).springs
    n, alpha = design.pattern.n_cell, design.pattern.alpha_rad
    lo, hi = branch_limits(alpha)
    psi = np.linspace(lo, hi, samples)
    rm = np.repeat(rho_main(psi, alpha)[:, None], n, axis=1)
    rb = np.repeat(rho_boundary(psi)[:, None], n, axis=1)
    E = s.energy_J(crease_angles(s, rm, rb, alpha))
    open_part, closed_part = psi < 0, psi > 0
    i_open = np.argmin(np.where(open_part, E, np.inf))
    i_closed = np.argmin(np.where(closed_part, E, np.inf))
    return E[i_open:i_closed + 1].max() - E[i_open]


@pytest.mark.parametrize("rest", [(120.0, -30.0), (60.0, -120.0), (90.0, -60.0)])
def test_threshold_with_stiff_main_and_sub_creases_is_the_barrier_over_mg(rest):
    d = design_from_dict({
        "pattern": {"n_cell": 5, "L1_mm": 70.0, "L2_mm": 30.0},
        "creases": {"main": {"kappa": 3.0, "rest_angle_deg": rest[0]}, "sub": {"kappa": 2.0},
                    "boundary": {"kappa_per_width": 0.76, "rest_angle_deg": rest[1]}},
    })
    expected = brute_force_delta_E_g(d) / (0.0223 * G_M_PER_S2)
    assert predict(d).threshold_height_m == pytest.approx(expected, rel=1e-6)


def test_paper_prototype_gives_the_design_notes_sanity_figure():
    # boundary-only stiffness: dE_g = n/2 k_B rest^2 (docs/model.md §6), k_B = 0.76 w_eff
    from _hand import prototype_w_eff_mm

    pred = predict(load_design(template_path("paper-prototype")))
    w = prototype_w_eff_mm()
    h = 5 / 2 * 0.76 * w * math.radians(71.8) ** 2 / 1000 / (0.0223 * G_M_PER_S2)
    assert pred.threshold_height_m == pytest.approx(h, rel=1e-6)
    assert 0.28 < h < 0.30  # was 0.370 m with the upper-bound covered length 29.15 mm
    assert pred.pet_w_eff_mm == pytest.approx([w] * 5, abs=1e-6)
    assert pred.xi == pytest.approx(0.0, abs=1e-12)  # boundary-only: both minima at E = 0
    assert pred.open_psi_deg == pytest.approx(-35.9) and pred.closed_psi_deg == pytest.approx(35.9)


def test_calibration_sets_pet_creases_with_their_mountain_valley_sign():
    d = load_design(template_path("paper-prototype"))
    cal = CalibrationValues(0.5, 0.01, 60.0, 0.2, "test")
    used = apply_calibration(d, cal)
    assert used.boundary.kappa_per_width == 0.5 and used.boundary.rest_angle_deg == -60.0
    assert used.main == d.main  # non-PET creases untouched
    sub_pet = design_from_dict({"pattern": {"n_cell": 5, "L1_mm": 70.0, "L2_mm": 30.0},
                                "pet": {"creases": ["sub", "main_outer"]}})
    used = apply_calibration(sub_pet, cal)
    assert used.sub.rest_angle_deg == 60.0
    assert used.creases["main_outer"].rest_angle_deg == -60.0  # the outer main crease is a mountain
    assert used.main == sub_pet.main  # the PET-less inner main crease keeps the design's spring


def test_calibration_on_the_outer_main_crease_leaves_the_inner_main_crease_as_designed():
    # PET on main_outer only: the calibrated spring goes on the outer main creases, and the inner
    # ones (nylon, no PET) keep [creases.main]; before, the whole section was replaced, so the inner
    # main creases got k = kappa_per_width * L1 and the PET's rest angle.
    d = design_from_dict({"pattern": {"n_cell": 5, "L1_mm": 70.0, "L2_mm": 30.0},
                          "creases": {"main": {"kappa": 0.0, "rest_angle_deg": 10.0}},
                          "pet": {"creases": ["main_outer"]}})
    cal = CalibrationValues(0.76, 0.0, 71.8, 0.0, "test")
    ab = solve(d)
    s = ab.springs_of(apply_calibration(d, cal))
    inner, outer = s.mask("main_inner"), s.mask("main_outer")
    assert inner.sum() == 5 and outer.sum() == 5
    assert s.k_Nmm_per_rad[inner] == pytest.approx([0.0] * 5, abs=0)  # not 0.76 * 70 = 53.2
    assert s.rest_rad[inner] == pytest.approx([math.radians(10.0)] * 5)
    # the outer main creases: k = kappa_per_width * w_eff of their own strip, resting at -71.8 deg
    w = [ab.springs.perforations[i].w_eff_mm for i in np.flatnonzero(outer)]
    assert s.k_Nmm_per_rad[outer] == pytest.approx([0.76 * x for x in w])
    assert s.rest_rad[outer] == pytest.approx([math.radians(-71.8)] * 5)


def test_interval_propagates_the_standard_errors_like_the_closed_form():
    d = load_design(template_path("paper-prototype"))
    kpw, s_k, rest, s_r = 0.76, 0.02, 71.8, 0.5
    pred = predict(d, CalibrationValues(kpw, s_k, rest, s_r, "test"))
    h = pred.threshold_height_m
    # h is proportional to kappa * rest^2, so its relative error adds in quadrature.
    rel = math.hypot(s_k / kpw, 2 * s_r / rest)
    lo, hi = pred.threshold_height_interval_m
    assert (hi - h) == pytest.approx(1.959964 * rel * h, rel=1e-4)
    assert (h - lo) == pytest.approx(hi - h, rel=1e-9)


@pytest.mark.parametrize("main_kappa", [0.0, 0.05])
def test_the_intervals_differences_on_the_uniform_barrier_equal_those_with_the_search_repeated(main_kappa):
    # where the uniform path sets the barrier, the interval's central differences are taken on the
    # uniform barrier (envelope theorem); the full route repeats the lowest-path search for each;
    # the prototype, and the prototype with springy main and sub creases (no closed form then)
    from leaffab.prediction.threshold import _half_width_J

    d = design_from_dict({"pattern": {"n_cell": 5, "L1_mm": 70.0, "L2_mm": 30.0},
                          "creases": {"main": {"kappa": main_kappa, "rest_angle_deg": 0.0}, "sub": {"kappa": main_kappa},
                                      "boundary": {"kappa_per_width": 0.76, "rest_angle_deg": -71.8}}})
    cal = CalibrationValues(0.76, 0.02, 71.8, 0.5, "test")
    ab = solve(d)
    assert predict(d, cal, as_built=ab).barrier_path == "uniform"
    fast = _half_width_J(d, cal, as_built=ab, which="uniform")
    full = _half_width_J(d, cal, as_built=ab, which="min_path")
    assert fast > 0 and fast == pytest.approx(full, rel=1e-9)


def test_what_the_interval_covers_follows_the_calibration_it_propagates(run_cli):
    from dataclasses import replace

    from leaffab.prediction.calibrated import Spread
    from leaffab.prediction.threshold import interval_covers

    one = CalibrationValues(0.76, 0.02, 71.8, 0.5, "test")
    assert interval_covers(one) == "the calibration fit's standard errors only"
    assert "between-specimen spread" in interval_covers(replace(one, spread=Spread(3, 0.03, 1.0, 0.2)))
    # a design without calibration says its interval is a point, in the terminal and the report
    code, out, err = run_cli("predict", template_path("theory-identical-kappa"))
    assert code == 0, err
    assert "(no calibration: the design's own values, no uncertainty)" in out
    assert "standard errors" not in out


def test_monostable_design_has_no_threshold():
    d = design_from_dict({"pattern": {"n_cell": 5, "L1_mm": 70.0, "L2_mm": 30.0},
                          "creases": {"main": {"kappa": 1.0, "rest_angle_deg": 0.0}, "sub": {"kappa": 1.0},
                                      "boundary": {"kappa": 1.0, "rest_angle_deg": 0.0}}})
    with pytest.raises(LeaffabError, match="not bistable"):
        predict(d)


def test_egap_is_zero_on_the_threshold_line_and_at_the_designs_own_point():
    d = load_design(template_path("paper-prototype"))
    pred = predict(d)
    m = egap_map(d, height_m=np.array([0.1, pred.threshold_height_m, 0.6]), rest_angle_deg=np.array([50.0, 71.8, 90.0]))
    assert m.egap[1, 1] == pytest.approx(0.0, abs=1e-9)
    assert m.egap[1, 0] < 0 < m.egap[1, 2]
    assert m.threshold_height_m[1] == pytest.approx(pred.threshold_height_m, rel=1e-9)
    # A stiffer rest angle needs a higher drop: the trigger line rises with the rest angle.
    assert np.all(np.diff(m.threshold_height_m) > 0)


def test_tune_returns_the_reachable_gap_nearest_the_target_by_exhaustive_scan():
    d = load_design(template_path("paper-prototype"))
    target = 0.33
    result = tune(d, target)
    from leaffab.design.loader import with_pet_gap

    # The scan over gaps 1 to 35 mm in 0.05 mm steps, predicted only where the cut count changes:
    # h* is a function of the cuts alone (the prototype's covered lengths do not depend on its PET
    # stiffness, docs/model.md §6), so one gap per cut count stands for all of them.
    covered = [p.covered_length_mm for p in solve(d).springs.perforations.values()]
    groups: dict = {}
    for g in np.arange(1.0, 35.0, 0.05):
        groups.setdefault(tuple(int(math.floor(w / (d.pet.cut_length_mm + g) + 1e-12)) for w in covered), []).append(g)
    assert len(groups) >= 5
    scan = []
    for cuts, gaps in groups.items():
        ab = solve(with_pet_gap(d, gaps[0]))
        assert tuple(p.n_cuts for p in ab.springs.perforations.values()) == cuts  # the rule as cut
        scan.append((abs(predict(with_pet_gap(d, gaps[0]), as_built=ab).threshold_height_m - target), gaps[0]))
    last = max(groups.values(), key=len)  # and the same threshold at the other end of the widest one
    assert predict(with_pet_gap(d, last[-1])).threshold_height_m == pytest.approx(
        predict(with_pet_gap(d, last[0])).threshold_height_m, rel=1e-12)
    best_err = min(scan)[0]
    assert abs(result.best.threshold_height_m - target) == pytest.approx(best_err, abs=1e-12)
    assert predict(with_pet_gap(d, result.best.gap_mm)).threshold_height_m == pytest.approx(
        result.best.threshold_height_m, rel=1e-12)
    heights = [o.threshold_height_m for o in gap_options(d)]
    assert heights == sorted(heights)  # longer bridges: fewer cuts, stiffer crease
    assert len(set(o.cuts for o in gap_options(d))) == len(gap_options(d))


def test_tune_cli_writes_a_design_whose_prediction_is_the_tuned_threshold(tmp_path, run_cli):
    out = tmp_path / "tuned.toml"
    code, stdout, err = run_cli("tune", template_path("paper-prototype"), "--target-height", "450", "-o", out, "--json")
    assert code == 0, err
    tuned = json.loads(stdout)
    assert set(tuned) >= {"gap_mm", "threshold_height_m", "target_height_m", "nearest"}
    assert all(set(o) == {"gap_mm", "threshold_height_m"} for o in tuned["nearest"])
    code, stdout, err = run_cli("predict", out, "--json")
    assert code == 0, err
    assert json.loads(stdout)["threshold_height_m"] == pytest.approx(tuned["threshold_height_m"], rel=1e-12)
    assert load_design(out).pet.gap_mm == tuned["gap_mm"]


def test_predict_json_has_the_contract_keys(run_cli):
    code, stdout, err = run_cli("predict", template_path("paper-prototype"), "--json", "--ball-mass", "30")
    assert code == 0, err
    obj = json.loads(stdout)
    for key in ("threshold_height_m", "threshold_height_interval_m", "delta_E_g_J", "delta_E_r_J", "xi",
                "open_psi_deg", "closed_psi_deg", "pet_w_eff_mm", "ball_mass_g", "calibration"):
        assert key in obj
    assert obj["ball_mass_g"] == 30.0
    lo, hi = obj["threshold_height_interval_m"]
    assert lo < obj["threshold_height_m"] < hi
    assert obj["calibration"]["rest_angle"]["unit"] == "deg"


def test_predict_takes_a_cal_json(tmp_path, run_cli):
    cal = tmp_path / "CAL.json"
    cal.write_text(json.dumps({"kappa_per_width": {"value": 0.76, "stderr": 0.0, "unit": "N*mm/rad/mm"},
                               "rest_angle": {"value": 71.8, "stderr": 0.0, "unit": "deg"}}))
    code, stdout, err = run_cli("predict", template_path("paper-prototype"), "--calibration", cal, "--json")
    assert code == 0, err
    no_cal = run_cli("predict", template_path("paper-prototype"), "--no-calibration", "--json")[1]
    assert json.loads(stdout)["threshold_height_m"] == pytest.approx(json.loads(no_cal)["threshold_height_m"], rel=1e-12)


@pytest.mark.parametrize("content, needle", [
    ("{not json", "not a JSON calibration file"),
    ('{"kappa_per_width": 1}', "not a leaffab calibration"),
])
def test_bad_calibration_file_is_a_one_line_error(tmp_path, run_cli, content, needle):
    cal = tmp_path / "CAL.json"
    cal.write_text(content)
    code, _, err = run_cli("predict", template_path("paper-prototype"), "--calibration", cal)
    assert code == 2 and needle in err and err.count("\n") == 1


def test_drops_are_read_and_counted_against_the_prediction(tmp_path):
    p = tmp_path / "drops.csv"
    p.write_text("height_mm,outcome\n200,no_trigger\n360,grasp\n500,trigger_no_hold\n380,no_trigger\n")
    drops = read_drops(p)
    assert [d.triggered for d in drops] == [False, True, True, False]
    assert agreement(drops, 0.37) == (2, 4)  # 360 mm triggered below h*, 380 mm did not above it
    p.write_text("height_mm,outcome\n200,bounced\n")
    with pytest.raises(LeaffabError, match="line 2: outcome 'bounced'"):
        read_drops(p)
