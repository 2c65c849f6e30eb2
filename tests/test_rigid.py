"""The rigid-origami path solver (paper Fig 5; docs/model.md §3 and §4)."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from leaffab.design.loader import load_design
from leaffab.asbuilt import solve
from leaffab.energy.springs import path_energy_J
from leaffab.kinematics import closure, rigid, uniform
from leaffab.kinematics.folded import fold_angles_from_geometry, folded_vertices
from leaffab.pattern import leaf_out_pattern
from leaffab.resources import template_path

STEP = math.radians(1.0)


def _check_path(path, step=STEP):
    """Closure by the closure module's own product, bounds, exact control, sane end."""
    n, alpha = path.n_cell, path.alpha_rad
    for x in path.rho_o:
        assert closure.closure_residual(x, alpha) <= 1e-9
    assert path.rho_main_rad.min() >= 0.0 and path.rho_main_rad.max() <= math.pi
    assert path.rho_boundary_rad.min() >= -math.pi and path.rho_boundary_rad.max() <= 0.0
    ctrl = np.array(path.controlled_cells) - 1
    d = np.diff(path.rho_main_rad[:, ctrl], axis=0)
    assert np.abs(d - step).max() <= 1e-12
    # Held creases sit exactly on their bound.
    lo, hi = rigid.bounds_rad(n)
    x = path.rho_o
    at_bound = (x == lo) | (x == hi)
    assert np.all(at_bound[path.held])
    assert path.stop_reason.startswith(("the controlled main creases reached", "no valid step", "reached the step limit"))


def test_jacobian_matches_central_differences_of_the_closure_product():
    rng = np.random.default_rng(4)
    for n in (3, 5, 8):
        alpha = math.pi / n
        x = rng.uniform(-2, 2, 2 * n)
        _, r, C = rigid.closure_and_jacobian(x, alpha)
        assert np.allclose(r, closure.residual_vector(closure.closure_product(x, alpha)), atol=1e-15)
        h = 1e-6
        fd = np.column_stack([
            (closure.residual_vector(closure.closure_product(x + h * e, alpha))
             - closure.residual_vector(closure.closure_product(x - h * e, alpha))) / (2 * h)
            for e in np.eye(2 * n)
        ])
        assert np.abs(C - fd).max() < 1e-8


def test_start_state_is_the_papers_point_for_n5():
    x = rigid.start_state(5)
    assert math.degrees(x[0]) == pytest.approx(7.1, abs=1e-12)
    assert math.degrees(x[1]) == pytest.approx(-3.6, abs=0.05)
    assert closure.closure_residual(x, math.pi / 5) < 1e-14


@pytest.mark.parametrize(
    "cells", [c for k in range(1, 5) for c in itertools.combinations(range(1, 6), k)], ids=str
)
def test_every_proper_subset_of_five_cells_closes_holds_bounds_and_follows_the_control(cells):
    path = rigid.simulate(5, cells, step_rad=STEP)
    _check_path(path)
    # It runs until the controlled creases are at 180 deg unless no valid step remained.
    if path.stop_reason.startswith("the controlled"):
        assert path.rho_main_rad[-1, cells[0] - 1] > math.pi - STEP


@settings(max_examples=25, deadline=None)
@given(n=st.integers(3, 8), data=st.data())
def test_subsets_of_other_n_close_hold_bounds_and_follow_the_control(n, data):
    cells = data.draw(st.sets(st.integers(1, n), min_size=1, max_size=n - 1))
    path = rigid.simulate(n, cells, step_rad=math.radians(2.0), max_steps=60)
    _check_path(path, math.radians(2.0))


def test_paths_continue_after_a_crease_reaches_its_bound():
    path = rigid.simulate(5, (1, 2), step_rad=STEP)
    first_held = int(np.flatnonzero(path.held.any(axis=1))[0])
    assert first_held < len(path.control_rad) - 50
    assert path.stop_reason.startswith("the controlled main creases reached")


@pytest.mark.parametrize("n", [3, 4, 5, 6, 8])
def test_controlling_all_cells_reproduces_the_uniform_closed_branch(n):
    alpha = math.pi / n
    path = rigid.simulate(n, range(1, n + 1), step_rad=STEP)
    _check_path(path)
    assert np.ptp(path.rho_main_rad, axis=1).max() <= 1e-12
    assert np.ptp(path.rho_boundary_rad, axis=1).max() <= 1e-9
    psi = uniform.psi_from_rho_main(path.rho_main_rad[:, 0], alpha, branch="closed")
    assert np.abs(path.rho_boundary_rad[:, 0] - uniform.rho_boundary(psi)).max() <= 1e-9
    assert not path.held.any()


def _mirror(n: int, m: int):
    """Reflection of the pattern mapping cell k to m - k and boundary k to m - 1 - k (mod n): the
    axis of cell k is at 2(k-1) alpha and boundary k at (2k-1) alpha, reflected about (m-2) alpha."""
    cells = np.array([(m - k - 1) % n for k in range(1, n + 1)])
    bounds = np.array([(m - 1 - k - 1) % n for k in range(1, n + 1)])
    return cells, bounds


@pytest.mark.parametrize("n", [5, 6])
def test_mirror_symmetric_controls_keep_mirror_image_cells_equal(n):
    checked = 0
    for k in range(1, n):
        for cells in itertools.combinations(range(1, n + 1), k):
            for m in range(n):
                cm, bm = _mirror(n, m)
                if {int(cm[c - 1]) + 1 for c in cells} != set(cells):
                    continue
                path = rigid.simulate(n, cells, step_rad=STEP, max_steps=120)
                assert np.abs(path.rho_main_rad - path.rho_main_rad[:, cm]).max() < 1e-7
                assert np.abs(path.rho_boundary_rad - path.rho_boundary_rad[:, bm]).max() < 1e-7
                checked += 1
    assert checked >= n


def test_pinch_of_cells_1_2_is_mirror_symmetric_about_boundary_1():
    path = rigid.simulate(5, (1, 2), step_rad=STEP)
    rm, rb = path.rho_main_rad, path.rho_boundary_rad
    assert np.abs(rm[:, 0] - rm[:, 1]).max() < 1e-9
    assert np.abs(rm[:, 2] - rm[:, 4]).max() < 1e-7
    assert np.abs(rb[:, 1] - rb[:, 4]).max() < 1e-7
    assert np.abs(rb[:, 2] - rb[:, 3]).max() < 1e-7


def _identical_kappa_design():
    return load_design(template_path("theory-identical-kappa"))


@pytest.mark.parametrize("cells", [(1, 2), (1, 2, 3), (1, 2, 3, 4, 5)], ids=["pinch", "alligator", "uniform"])
def test_energy_with_rest_60_minus_120_has_a_minimum_inside_the_path(cells):
    design = _identical_kappa_design()
    springs = solve(design).springs_of(rest_main_deg=60.0, rest_boundary_deg=-120.0)
    path = rigid.simulate(5, cells, step_rad=math.radians(0.5))
    e = path_energy_J(path, springs)
    i = int(np.argmin(e))
    assert 10 < i < len(e) - 10
    assert e[i] < e[0] - 1e-3 and e[i] < e[-1] - 1e-4


def test_path_energy_matches_a_sum_over_fold_angles_measured_on_the_3d_panels():
    design = _identical_kappa_design()
    pattern = leaf_out_pattern(5, design.pattern.L1_mm, design.pattern.L2_mm)
    springs = solve(design, pattern=pattern).springs_of(rest_main_deg=60.0, rest_boundary_deg=-120.0)
    path = rigid.simulate(5, (1, 2, 3), step_rad=math.radians(5.0))
    e = path_energy_J(path, springs)
    for i in (0, len(e) // 2, len(e) - 1):
        measured = fold_angles_from_geometry(
            pattern, folded_vertices(pattern, path.rho_main_rad[i], path.rho_boundary_rad[i])
        )
        rho = measured[springs.edges]
        by_hand = sum(0.5 * k * (r - r0) ** 2 for k, r, r0 in zip(springs.k_Nmm_per_rad, rho, springs.rest_rad))
        assert e[i] == pytest.approx(by_hand / 1000.0, rel=1e-9)


def test_step_limit_and_start_psi():
    path = rigid.simulate(5, (1,), step_rad=STEP, max_steps=7)
    assert len(path.control_rad) == 8 and path.stop_reason == "reached the step limit (7 steps)"
    p2 = rigid.simulate(5, (1, 2), step_rad=STEP, start_psi_rad=math.radians(20.0), max_steps=5)
    assert p2.rho_main_rad[0, 0] == pytest.approx(float(uniform.rho_main(math.radians(20.0), math.pi / 5)))
    _check_path(p2)


def test_flat_start_has_no_valid_step():
    path = rigid.simulate(5, (1, 2), step_rad=STEP, start_psi_rad=0.0)
    assert len(path.control_rad) == 1
    assert path.stop_reason.startswith("no valid step")


@pytest.mark.parametrize("bad", [[], [0], [6], [1, 7]])
def test_invalid_controlled_cells_are_refused(bad):
    with pytest.raises(ValueError):
        rigid.simulate(5, bad, step_rad=STEP)
