"""The energy landscape along the uniform path and the xi map (docs/model.md §5).

Energies are checked against the crease-by-crease sum of CreaseSprings (a second route to the
role-quadratic form), extrema against scipy's bounded minimiser and against the closed-form
answer of boundary-only designs (section 6), and the xi map against the single landscapes.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import minimize_scalar

from leaffab.design import design_from_dict
from leaffab.asbuilt import landscape, xi_map
from leaffab.energy.landscape import xi_csv
from leaffab.asbuilt import solve
from leaffab.energy.springs import crease_angles
from leaffab.errors import LeaffabError
from leaffab.kinematics.uniform import rho_boundary, rho_main


@pytest.fixture(scope="module")
def theory_map(theory):
    return xi_map(theory)


def crease_sum_energy(design, psi, **rest):
    """E(psi) summed crease by crease over all 5n springs (independent of the role quadratic)."""
    n, alpha = design.pattern.n_cell, design.pattern.alpha_rad
    s = solve(design).springs_of(**rest)
    rho = crease_angles(s, np.full(n, float(rho_main(psi, alpha))), np.full(n, float(rho_boundary(psi))), alpha)
    return float(s.energy_J(rho))


def pet_boundary_design(n, *, rest_deg, L2=30.0, gap=11.5, cut=1.0, clearance=0.5):
    return design_from_dict({
        "pattern": {"n_cell": n, "L1_mm": 70.0, "L2_mm": L2},
        "creases": {"main": {"kappa": 0.0, "rest_angle_deg": 0.0}, "sub": {"kappa": 0.0},
                    "boundary": {"kappa_per_width": 0.76, "rest_angle_deg": -rest_deg}},
        "pet": {"creases": ["boundary"], "cut_length_mm": cut, "gap_mm": gap, "clearance_mm": clearance},
    })


def k_boundary_by_hand(n, L2=30.0, gap=11.5, cut=1.0, clearance=0.5, *, design=None):
    """0.76 w_eff, w_eff = l - m c on the covered length l of the boundary strip (the laminate as
    cut, or the upper bound L2 - clearance / sin(alpha) for a design leaffab cannot cut). l itself
    is checked by hand for the prototype (tests/_hand.py); here it is the input of the energy
    under test."""
    d = design if design is not None else pet_boundary_design(n, rest_deg=71.8, L2=L2, gap=gap, cut=cut,
                                                                clearance=clearance)
    lengths = np.array([p.covered_length_mm for p in solve(d).springs.perforations.values()])
    assert len(lengths) == n and np.ptp(lengths) < 1e-9  # the same on every boundary crease
    assert lengths.max() <= L2 - clearance / math.sin(math.pi / n) + 1e-9  # never above the old upper bound
    m = np.floor(lengths / (cut + gap) + 1e-12)  # the rule's own guard: exactly m pitches may round below m
    return float(np.mean(0.76 * (lengths - m * cut)))  # dE_g = 1/2 sum k_i rest^2


@pytest.mark.parametrize("rests", [(120, -30), (60, -120), (0, -71.8), (150, -170)])
def test_path_energy_equals_crease_by_crease_sum(theory, rests):
    ls = landscape(theory, rest_main_deg=rests[0], rest_boundary_deg=rests[1], points=41)
    for psi, e in zip(ls.path.psi_rad, ls.energy_J):
        ref = crease_sum_energy(theory, psi, rest_main_deg=rests[0], rest_boundary_deg=rests[1])
        assert e == pytest.approx(ref, rel=1e-12, abs=1e-18)


def test_identical_kappa_120_minus_30_is_bistable_with_peak_at_flat(theory):
    ls = landscape(theory)
    assert ls.bistable and ls.stable_states == 2
    assert ls.peak.psi_rad == 0.0
    assert ls.open_min.psi_deg < 0 < ls.closed_min.psi_deg
    assert ls.peak.energy_J == pytest.approx(crease_sum_energy(theory, 0.0), rel=1e-13)


def test_60_minus_120_traps_energy(theory):
    ls = landscape(theory, rest_main_deg=60, rest_boundary_deg=-120)
    assert ls.bistable
    assert ls.delta_E_g_J > ls.delta_E_r_J
    assert ls.xi > 0


def test_all_zero_rest_angles_are_monostable_at_flat(theory):
    ls = landscape(theory, rest_main_deg=0, rest_boundary_deg=0)
    assert not ls.bistable and ls.stable_states == 1
    assert len(ls.minima) == 1 and ls.flat_min is not None and ls.flat_min.psi_rad == 0.0
    assert ls.open_min is None and ls.closed_min is None and ls.peak is None
    assert ls.delta_E_g_J is None and ls.delta_E_r_J is None and ls.xi is None


@pytest.mark.parametrize("n,rest", [(5, 71.8), (5, 30.0), (5, 100.0), (4, 60.0), (6, 100.0), (8, 45.0), (12, 140.0)])
def test_boundary_only_pet_gap_is_half_n_kB_rest_squared(n, rest):
    d = pet_boundary_design(n, rest_deg=rest)
    k_B = k_boundary_by_hand(n, design=d)
    ls = landscape(d)
    r = math.radians(rest)
    expected_J = n / 2 * k_B * r**2 / 1000
    assert ls.delta_E_g_J == pytest.approx(expected_J, rel=1e-12)
    assert ls.delta_E_r_J == pytest.approx(expected_J, rel=1e-12)
    assert ls.xi == pytest.approx(0.0, abs=1e-12)
    assert ls.open_min.psi_deg == pytest.approx(-rest / 2, abs=1e-5)
    assert ls.closed_min.psi_deg == pytest.approx(rest / 2, abs=1e-5)
    assert ls.peak.psi_rad == 0.0
    assert not ls.open_min.at_branch_end and not ls.closed_min.at_branch_end


def test_prototype_gap_and_drop_height_sanity(prototype):
    """docs/model.md §6: dE_g = n/2 k_B rest^2 for the prototype; with the covered length of
    the laminate as cut (tests/_hand.py) h* = dE_g / (m g) is about 0.29 m (0.37 m with the old
    upper-bound covered length), below the 360 mm drop the paper shows triggering."""
    from _hand import prototype_w_eff_mm

    ls = landscape(prototype)
    assert ls.delta_E_g_J == pytest.approx(5 / 2 * 0.76 * prototype_w_eff_mm() * math.radians(71.8) ** 2 / 1000,
                                           rel=1e-7)
    assert ls.delta_E_g_J / (0.0223 * 9.80665) == pytest.approx(0.293, abs=0.002)


def test_minimum_at_branch_end_is_a_flagged_stable_state(prototype):
    """rest -150 deg: the closed minimum would be at psi = 75 deg, past the closed end 54 deg."""
    ls = landscape(prototype, rest_boundary_deg=-150)
    assert ls.bistable
    c = ls.closed_min
    assert c.at_branch_end and c.psi_deg == pytest.approx(90 - 36, abs=1e-12)
    assert not ls.open_min.at_branch_end and ls.open_min.psi_deg == pytest.approx(-75, abs=1e-5)
    assert ls.as_json()["minima"][-1]["at_branch_end"] is True


@pytest.mark.parametrize("rests", [(120, -30), (60, -120), (90, -90), (30, -150), (170, -10)])
def test_extrema_match_scipy_bounded_minimiser(theory, rests):
    """The located extrema agree with scipy.optimize.minimize_scalar on the crease-by-crease energy
    to well under the required 0.01 deg."""
    kw = {"rest_main_deg": rests[0], "rest_boundary_deg": rests[1]}
    ls = landscape(theory, **kw)
    assert ls.bistable
    for ext, sign in ((ls.open_min, 1), (ls.closed_min, 1), (ls.peak, -1)):
        x = ext.psi_rad
        lo, hi = (x - 0.02, min(x + 0.02, 0.0)) if x < 0 else (max(x - 0.02, 0.0), x + 0.02)
        if ext.at_branch_end or x == 0.0:
            continue  # checked by the boundary-only and branch-end tests
        res = minimize_scalar(lambda p: sign * crease_sum_energy(theory, p, **kw), bounds=(lo, hi),
                              method="bounded", options={"xatol": 1e-10})
        assert math.degrees(res.x) == pytest.approx(ext.psi_deg, abs=1e-4)
        assert sign * res.fun == pytest.approx(ext.energy_J, rel=1e-10)
    # the peak sits on the kink at flat: E rises to it from both sides
    if ls.peak.psi_rad == 0.0:
        for p in (-1e-6, 1e-6):
            assert crease_sum_energy(theory, p, **kw) < ls.peak.energy_J


@settings(max_examples=40, deadline=None)
@given(rm=st.floats(0, 180), rb=st.floats(-180, 0))
def test_landscape_structure_for_any_rest_angles(theory, rm, rb):
    ls = landscape(theory, rest_main_deg=rm, rest_boundary_deg=rb, points=801)
    for m in ls.minima:
        # each reported minimum is a true local minimum of the energy along the path
        for d in (-1e-4, 1e-4):
            p = m.psi_rad + d
            if ls.path.psi_rad[0] <= p <= ls.path.psi_rad[-1]:
                assert crease_sum_energy(theory, p, rest_main_deg=rm, rest_boundary_deg=rb) >= m.energy_J - 1e-15
    if ls.bistable:
        assert ls.open_min.psi_rad < ls.peak.psi_rad < ls.closed_min.psi_rad or ls.peak.psi_rad == 0.0
        assert ls.delta_E_g_J >= 0 and ls.delta_E_r_J >= 0 and -1 <= ls.xi <= 1
        assert ls.peak.energy_J >= ls.energy_J[(ls.path.psi_rad > ls.open_min.psi_rad)
                                               & (ls.path.psi_rad < ls.closed_min.psi_rad)].max() - 1e-15
    else:
        assert ls.xi is None and ls.stable_states == 1


def test_zero_stiffness_everywhere_is_an_error():
    d = design_from_dict({
        "pattern": {"n_cell": 5, "L1_mm": 70.0, "L2_mm": 30.0},
        "creases": {"boundary": {"kappa": 0.0, "rest_angle_deg": -30.0}},
    })
    with pytest.raises(LeaffabError, match="zero stiffness"):
        landscape(d)


def test_rest_override_outside_range_is_an_error(theory):
    with pytest.raises(LeaffabError, match=r"--rest-main.*\[-180, 180\]"):
        landscape(theory, rest_main_deg=181)
    with pytest.raises(LeaffabError, match="--rest-boundary"):
        landscape(theory, rest_boundary_deg=-200)


def test_xi_map_grid_and_shape(theory_map):
    m = theory_map
    assert m.xi.shape == (181, 181)
    assert m.rest_main_deg[0] == 0 and m.rest_main_deg[-1] == 180
    assert m.rest_boundary_deg[0] == -180 and m.rest_boundary_deg[-1] == 0
    # the xi = 0 contour exists: both signs occur, as in the paper's Fig 2c
    assert np.nanmin(m.xi) < 0 < np.nanmax(m.xi)
    # lower left (small rest_main, strongly folded boundary): dE_g > dE_r
    assert m.xi[30, 30] > 0
    assert not m.bistable[0, -1]  # all-zero rest angles: monostable


def test_xi_map_agrees_with_single_landscapes(theory, theory_map):
    rng = np.random.default_rng(3)
    for i, j in rng.integers(0, 181, size=(25, 2)):
        rm, rb = float(theory_map.rest_main_deg[i]), float(theory_map.rest_boundary_deg[j])
        ls = landscape(theory, rest_main_deg=rm, rest_boundary_deg=rb, points=4001)
        assert bool(theory_map.bistable[i, j]) == ls.bistable
        if ls.bistable:
            scale = max(ls.delta_E_g_J, ls.delta_E_r_J)
            assert theory_map.delta_E_g_J[i, j] == pytest.approx(ls.delta_E_g_J, abs=2e-5 * scale)
            assert theory_map.delta_E_r_J[i, j] == pytest.approx(ls.delta_E_r_J, abs=2e-5 * scale)
            assert theory_map.xi[i, j] == pytest.approx(ls.xi, abs=2e-5)


def test_xi_map_of_boundary_only_design_by_hand():
    d = pet_boundary_design(5, rest_deg=71.8)
    m = xi_map(d, step_deg=10)
    k_B = k_boundary_by_hand(5)
    for j, rb in enumerate(m.rest_boundary_deg):
        if -108 < rb < 0:  # both minima inside the branches, at psi = +-rest/2
            expected = 5 / 2 * k_B * math.radians(rb) ** 2 / 1000
            assert m.delta_E_g_J[:, j] == pytest.approx(np.full(19, expected), rel=1e-9)
            assert m.xi[:, j] == pytest.approx(np.zeros(19), abs=1e-9)


def test_xi_csv_columns_and_empty_cells(theory):
    m = xi_map(theory, step_deg=30)
    lines = xi_csv(m).splitlines()
    assert lines[0] == "rest_main_deg,rest_boundary_deg,delta_E_g_J,delta_E_r_J,xi"
    assert len(lines) == 1 + 7 * 7
    rows = [ln.split(",") for ln in lines[1:]]
    assert all(len(r) == 5 for r in rows)
    flat = [r for r in rows if float(r[0]) == 0 and float(r[1]) == 0][0]
    assert flat[2:] == ["", "", ""]
    r = [r for r in rows if float(r[0]) == 120 and float(r[1]) == -30][0]
    ls = landscape(theory)
    assert float(r[4]) == pytest.approx(ls.xi, abs=2e-5)


def test_xi_map_bad_step_is_an_error(theory):
    for bad in (0.0, -1.0, 200.0, math.nan):
        with pytest.raises(LeaffabError, match="--step"):
            xi_map(theory, step_deg=bad)
