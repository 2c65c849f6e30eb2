"""The lowest barrier over all rigid motions (docs/model.md §4a; leaffab.paths).

Checked by second routes: the energy's gradient against central differences; the batched closure
against the rigid solver's; states and paths against the kinematics' own closure product and the
folded 3-D panels (leaffab.kinematics.folded); the flat-state bound against scipy's SLSQP on the
phase boundary, random paths that do not aim at the flat state and the Tachi solver driving cells
from the open state; a landscape built with a non-uniform pass against the uniform path sampled
densely and a saddle test by finite differences of energies in an independent chart.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from leaffab.asbuilt import landscape, solve
from leaffab.design import design_from_dict, load_design
from leaffab.energy.springs import crease_angles
from leaffab.kinematics import closure, rigid
from leaffab.kinematics.folded import fold_angles_from_geometry, folded_vertices
from leaffab.kinematics.miura import sub_angle, sub_angle_slope
from leaffab.pattern import leaf_out_pattern
from leaffab.paths import manifold
from leaffab.paths.energy import CreaseEnergy
from leaffab.paths.search import min_energy_path, search, uniform_states
from leaffab.resources import template_path


def springs_of(design, pattern=None):
    """The crease springs of the laminate as cut (docs/model.md §8), the ones the landscape uses."""
    return solve(design, pattern=pattern).springs


def min_path(design, ls, **options):
    """The min path of ``design`` on the springs its landscape ``ls`` was made with."""
    return min_energy_path(design, ls, springs=springs_of(design), **options)


def theory_like(n, *, k=(1.0, 1.0, 1.0), rest=(120.0, -30.0), rest_sub=None):
    sub = {"kappa": k[1]} if rest_sub is None else {"kappa": k[1], "rest_angle_deg": rest_sub}
    return design_from_dict({
        "pattern": {"n_cell": n, "L1_mm": 70.0, "L2_mm": 30.0},
        "creases": {"main": {"kappa": k[0], "rest_angle_deg": rest[0]}, "sub": sub,
                    "boundary": {"kappa": k[2], "rest_angle_deg": rest[1]}},
        "pet": {"creases": []},
    })


def boundary_pet(n, rest_deg):
    return design_from_dict({
        "pattern": {"n_cell": n, "L1_mm": 70.0, "L2_mm": 30.0},
        "creases": {"main": {"kappa": 0.0, "rest_angle_deg": 0.0}, "sub": {"kappa": 0.0},
                    "boundary": {"kappa_per_width": 0.76, "rest_angle_deg": -rest_deg}},
        "pet": {"creases": ["boundary"], "cut_length_mm": 1.0, "gap_mm": 11.5, "clearance_mm": 0.5},
    })


def energy_of(design):
    """The crease energy of a design without PET, whose springs do not depend on the cut
    (docs/model.md §8): made straight from the energy layer, so that it also exists for designs
    the as-built model refuses (every crease without stiffness, which has no landscape)."""
    from leaffab.energy.springs import springs_with_spans
    from leaffab.pattern import pattern_for

    assert not design.pet.creases
    return CreaseEnergy(springs_with_spans(design, pattern_for(design), None), design.pattern.n_cell)


def energy_from_folded_panels(design, x):
    """E of state x from the fold angles measured on the folded 3-D panels (not from the Miura
    relations the search uses)."""
    p = design.pattern
    pattern = leaf_out_pattern(p.n_cell, p.L1_mm, p.L2_mm)
    s = springs_of(design, pattern)
    rho = fold_angles_from_geometry(pattern, folded_vertices(pattern, x[0::2], x[1::2]))[s.edges]
    return float(0.5 * np.sum(s.k_Nmm_per_rad * (rho - s.rest_rad) ** 2) / 1000.0)


def random_closed_states(n, count, seed, *, spread=1.2):
    rng = np.random.default_rng(seed)
    lo, hi = manifold.bounds_rad(n)
    p = np.clip(uniform_states(n, rng.uniform(-1.2, 0.9, count)) + rng.normal(0, spread / 4, (count, 2 * n)), lo, hi)
    y, _, ok = manifold.project(p, math.pi / n, lo, hi)
    return y[ok]


# ---------------------------------------------------------------- the energy and the closed states


@settings(max_examples=30, deadline=None)
@given(n=st.integers(3, 8), k=st.tuples(*[st.floats(0.0, 5.0)] * 3), rm=st.floats(0, 180), rb=st.floats(-180, 0),
       rs=st.one_of(st.none(), st.floats(0, 180)), seed=st.integers(0, 10_000))
def test_crease_energy_gradient_is_the_central_difference_of_the_springs_energy(n, k, rm, rb, rs, seed):
    e = energy_of(theory_like(n, k=k, rest=(rm, rb), rest_sub=rs))
    x = np.random.default_rng(seed).uniform(-3.0, 3.0, (4, 2 * n))
    h = 1e-6
    fd = np.stack([(e.energy_J(x + h * v) - e.energy_J(x - h * v)) / (2 * h) for v in np.eye(2 * n)], axis=-1)
    assert np.abs(e.gradient_J(x) - fd).max() <= 1e-8 * max(1.0, np.abs(fd).max())


def test_sub_angle_slope_is_the_derivative_of_the_sub_angle():
    for n in range(3, 9):
        a = math.pi / n
        rm = np.linspace(0.0, math.pi, 101)
        fd = (sub_angle(rm + 1e-6, a) - sub_angle(rm - 1e-6, a)) / 2e-6
        assert np.abs(sub_angle_slope(rm, a) - fd).max() < 1e-8


def test_batched_closure_is_the_rigid_solvers_closure_and_jacobian():
    rng = np.random.default_rng(1)
    for n in (3, 5, 8):
        a = math.pi / n
        x = rng.uniform(-3, 3, (6, 2 * n))
        F, r, C, axes = manifold.closure_batch(x, a)
        for i in range(len(x)):
            F1, r1, C1 = rigid.closure_and_jacobian(x[i], a)
            assert np.allclose(F[i], F1, atol=1e-14) and np.allclose(r[i], r1, atol=1e-14)
            assert np.allclose(C[i], C1, atol=1e-13)
            assert np.allclose(F[i], closure.closure_product(x[i], a), atol=1e-13)


@pytest.mark.parametrize("n", [3, 5, 8])
def test_projection_closes_the_loop_inside_the_bounds_and_keeps_held_angles(n):
    a = math.pi / n
    lo, hi = manifold.bounds_rad(n)
    rng = np.random.default_rng(n)
    p = uniform_states(n, rng.uniform(-1.3, 0.9, 40)) + rng.normal(0, 0.1, (40, 2 * n))
    y, err, ok = manifold.project(p, a, lo, hi)
    assert ok.mean() > 0.9
    for yi in y[ok]:
        assert closure.closure_residual(yi, a) < 1e-12
        assert (yi >= lo).all() and (yi <= hi).all()
    held = np.zeros(2 * n, dtype=bool)
    held[0::2] = True  # the main angles stay, the boundary angles close the loop
    q = uniform_states(n, -0.5)
    q[0::2] += 0.02 * np.arange(n) / n
    yq, _, okq = manifold.project(q, a, lo, hi, held=held)
    assert okq and np.array_equal(yq[0::2], q[0::2]) and closure.closure_residual(yq, a) < 1e-12


def test_tangent_projection_satisfies_the_linearised_closure():
    rng = np.random.default_rng(2)
    for n in (3, 5, 8):
        x = random_closed_states(n, 10, n)
        _, _, C, _ = manifold.closure_batch(x, math.pi / n)
        t = manifold.tangent(rng.normal(size=x.shape), C)
        assert np.abs(np.einsum("sij,sj->si", C, t)).max() < 1e-12


def test_cell_psi_is_the_uniform_psi_and_the_crease_elevation_on_the_folded_leaf():
    pattern = leaf_out_pattern(5, 70.0, 30.0)
    from leaffab.kinematics.folded import display_frame

    for psi in (-1.2, -0.4, 0.0, 0.3, 0.8):
        _, _, _, axes = manifold.closure_batch(uniform_states(5, psi), math.pi / 5)
        assert manifold.cell_psi(axes) == pytest.approx(np.full(5, psi), abs=1e-12)
    # non-uniform states: OA_k's elevation in the frame whose +z is the mean normal of the folded
    # inner panels (folded.display_frame, from the 3-D vertices)
    for x in random_closed_states(5, 12, 7):
        _, _, _, axes = manifold.closure_batch(x, math.pi / 5)
        V = display_frame(folded_vertices(pattern, x[0::2], x[1::2]), pattern)
        A = np.array([V[pattern.vertex("A", k + 1)] for k in range(5)])
        elevation = np.arcsin(A[:, 2] / np.linalg.norm(A, axis=1))
        assert manifold.cell_psi(axes) == pytest.approx(elevation, abs=1e-9)


def _spherical_area(V, p):
    """Area to the left of the spherical polygon V (unit vectors), by a fan of signed triangles
    from p (Van Oosterom and Strackee's formula)."""
    s = 0.0
    for u, v in zip(V, np.roll(V, -1, axis=0)):
        s += 2 * math.atan2(p @ np.cross(u, v), 1 + p @ u + u @ v + v @ p)
    return s


def test_turning_sum_is_two_pi_less_the_area_the_folded_crease_directions_enclose():
    """Gauss-Bonnet for the polygon of crease directions, the identity the flat-state bound rests
    on (docs/model.md §4a), with the directions read off the folded 3-D leaf."""
    for n in (3, 5, 8):
        pattern = leaf_out_pattern(n, 70.0, 30.0)
        checked = 0
        for x in random_closed_states(n, 30, 11 + n):
            _, _, _, axes = manifold.closure_batch(x, math.pi / n)
            if not manifold.is_simple(axes) or np.abs(x).max() > math.pi - 1e-3:
                continue  # panels through each other, or a crease folded shut (two arcs on each other)
            V = folded_vertices(pattern, x[0::2], x[1::2])
            dirs = []
            for k in range(1, n + 1):
                for name in ("A", "B"):
                    d = V[pattern.vertex(name, k)] - V[0]
                    dirs.append(d / np.linalg.norm(d))
            dirs = np.array(dirs)
            nu = np.cross(dirs, np.roll(dirs, -1, axis=0)).sum(axis=0)
            area = _spherical_area(dirs, nu / np.linalg.norm(nu)) % (4 * math.pi)
            assert area == pytest.approx(2 * math.pi - x.sum(), abs=1e-9)
            checked += 1
        assert checked >= 15


# ---------------------------------------------------------------- the flat-state bound


def _panels_cross_at_O(pattern, x):
    """Whether two non-adjacent inner panels of the folded leaf share a direction out of O, from the
    folded 3-D vertices: the line where their planes meet lies inside both wedges."""
    V = folded_vertices(pattern, x[0::2], x[1::2])
    n = pattern.n_cell
    rays = []
    for k in range(1, n + 1):
        rays += [V[pattern.vertex("A", k)], V[pattern.vertex("B", k)]]
    rays = [r / np.linalg.norm(r) for r in rays]
    wedges = [(rays[j], rays[(j + 1) % (2 * n)]) for j in range(2 * n)]

    def inside(w, d):
        a, b = w
        nrm = np.cross(a, b)
        return np.cross(a, d) @ nrm > 1e-9 and np.cross(d, b) @ nrm > 1e-9

    for i, j in itertools.combinations(range(2 * n), 2):
        if (j - i) % (2 * n) in (1, 2 * n - 1):
            continue
        line = np.cross(np.cross(*wedges[i]), np.cross(*wedges[j]))
        if np.linalg.norm(line) < 1e-12:
            continue
        for d in (line, -line):
            d = d / np.linalg.norm(d)
            if inside(wedges[i], d) and inside(wedges[j], d):
                return True
    return False


@pytest.mark.parametrize("name", ["paper-prototype", "theory-identical-kappa"])
def test_scipy_finds_no_admissible_state_on_the_phase_boundary_below_the_flat_state(name):
    """Every path between the phases crosses sum rho = 0. SLSQP minimises E on that boundary (closure
    and bounds as constraints) from random starts: the only state it finds whose panels do not pass
    through each other is the flat state; every other one, the lower ones included, has panels
    crossing at O (checked on the folded 3-D leaf), or a crease folded shut with crossing panels in
    every state next to it."""
    from scipy.optimize import minimize

    design = load_design(template_path(name))
    n, a = 5, math.pi / 5
    s = springs_of(design)

    def E(x):
        return float(s.energy_J(crease_angles(s, x[0::2], x[1::2], a)))

    e_flat = E(np.zeros(2 * n))
    lo, hi = manifold.bounds_rad(n)
    pattern = leaf_out_pattern(5, 70.0, 30.0)
    rng = np.random.default_rng(3)
    found = lower = 0
    for _ in range(16):
        r = minimize(E, rng.uniform(lo, hi) * 0.6, method="SLSQP", bounds=list(zip(lo, hi)),
                     constraints=[{"type": "eq", "fun": lambda x: closure.residual_vector(closure.closure_product(x, a))},
                                  {"type": "eq", "fun": lambda x: x.sum()}],
                     options={"maxiter": 300, "ftol": 1e-12})
        if not (r.success and closure.closure_residual(r.x, a) < 1e-8):
            continue
        found += 1
        if np.abs(r.x).max() < 1e-4:
            assert E(r.x) == pytest.approx(e_flat, rel=1e-6)
            continue
        lower += E(r.x) < e_flat
        if np.abs(r.x).max() < math.pi - 1e-6:
            assert _panels_cross_at_O(pattern, r.x)
            continue
        # a crease folded shut: panels lying on each other. Every state next to it with no crease
        # shut has panels crossing, so no path reaches it without passing panels through each other
        near = 0
        for _ in range(40):
            y, _, ok = manifold.project(np.clip(r.x + rng.normal(0, 2e-3, 2 * n), lo, hi), a, lo, hi)
            if ok and np.abs(y).max() < math.pi - 1e-9:
                near += 1
                assert _panels_cross_at_O(pattern, y)
        assert near >= 1
    assert found >= 4 and lower >= 1  # the phase boundary does hold lower states, none admissible


def test_random_paths_that_miss_the_flat_state_are_no_rigid_paths():
    """Paths from the open to the closed minimum bent away from the flat state, projected point by
    point on the closed states: none is a continuous admissible path that stays away from the flat
    state (each jumps, leaves the bounds or has panels crossing at O, or else passes through flat)."""
    design = load_design(template_path("paper-prototype"))
    ls = landscape(design)
    n, a = 5, math.pi / 5
    lo, hi = manifold.bounds_rad(n)
    xo, xc = uniform_states(n, ls.open_min.psi_rad), uniform_states(n, ls.closed_min.psi_rad)
    t = np.linspace(0, 1, 801)[:, None]
    rng = np.random.default_rng(5)
    for _ in range(25):
        bend = rng.normal(0, 0.6, 2 * n)
        p = xo * (1 - t) + xc * t + np.sin(np.pi * t) * bend
        y, _, ok = manifold.project(p, a, lo, hi)
        _, _, _, axes = manifold.closure_batch(y, a)
        steps = np.linalg.norm(np.diff(y, axis=0), axis=1)
        admissible = ok.all() and manifold.is_simple(axes).all() and steps.max() < 10 * np.median(steps)
        assert not admissible or np.linalg.norm(y, axis=1).min() < 0.05


@pytest.mark.parametrize("psi_deg", [-70.0, -35.9, -10.0])
def test_driving_cells_from_the_open_state_never_reaches_the_closed_phase(psi_deg):
    """The rigid solver (Tachi's increments, leaffab.kinematics.rigid) folding any subset of cells
    from an open uniform state stays in the open phase: sum rho < 0 at every step."""
    for k in range(1, 5):
        for cells in itertools.combinations(range(1, 6), k):
            path = rigid.simulate(5, cells, step_rad=math.radians(2.0), start_psi_rad=math.radians(psi_deg))
            assert (path.rho_o.sum(axis=1) < 0).all()


# ---------------------------------------------------------------- the search on real designs


def _check_reported_path(design, mp):
    """The reported path is a rigid path by the kinematics' own closure product and the folded
    panels, keeps the fold assignment, and its energies are those of the folded 3-D leaf."""
    n = design.pattern.n_cell
    a = math.pi / n
    lo, hi = manifold.bounds_rad(n)
    X = mp.path_rho_o_rad
    assert all(closure.closure_residual(x, a) < 1e-9 for x in X)
    assert (X >= lo).all() and (X <= hi).all()
    for i in np.linspace(0, len(X) - 1, 9).astype(int):
        assert energy_from_folded_panels(design, X[i]) == pytest.approx(mp.path_energy_J[i], rel=1e-9, abs=1e-15)
    assert mp.barrier_J == pytest.approx(mp.path_energy_J.max() - energy_from_folded_panels(design, X[0]), rel=1e-9)


@pytest.mark.parametrize("name", ["paper-prototype", "theory-identical-kappa"])
def test_min_path_barrier_of_the_bundled_designs_is_the_uniform_one_and_the_flat_bound(name):
    design = load_design(template_path(name))
    ls = landscape(design)
    mp = min_path(design, ls, all_starts=True)
    assert mp.converged and mp.valid and mp.open_stable and mp.closed_stable
    assert {s.name for s in mp.starts} >= {"uniform", "perturbed-1", "perturbed-2", "perturbed-3"}
    assert all(s.converged and s.valid for s in mp.starts if s.stop != "no start")
    assert mp.barrier_J == pytest.approx(ls.delta_E_g_J, rel=1e-9)
    assert mp.barrier_J == pytest.approx(mp.flat_bound_J, rel=1e-12)
    assert not mp.lower_than_uniform and mp.peak_psi_deg == 0.0
    _check_reported_path(design, mp)


@pytest.mark.parametrize("name", ["paper-prototype", "theory-identical-kappa"])
def test_no_path_of_a_two_parameter_non_uniform_family_has_a_lower_peak(name):
    """Brute force over a 9 x 9 grid of paths that bend away from the uniform one in two non-uniform
    directions (cell 1 against the rest, cells 1-2 against 3-5) on both halves: every such path that
    is a valid rigid path has a peak at or above the reported barrier."""
    design = load_design(template_path(name))
    ls = landscape(design)
    mp = min_path(design, ls)
    n, a = 5, math.pi / 5
    lo, hi = manifold.bounds_rad(n)
    s = springs_of(design)
    v1 = np.zeros(2 * n)
    v1[0], v1[2::2] = 1.0, -0.25
    v2 = np.zeros(2 * n)
    v2[[0, 2]], v2[[4, 6, 8]] = 1.0, -2 / 3
    t = np.linspace(0, 1, 121)[:, None]
    xo = uniform_states(n, ls.open_min.psi_rad)
    e_open = float(s.energy_J(crease_angles(s, xo[0::2], xo[1::2], a)))
    valid = 0
    for ca, cb in itertools.product(np.linspace(-0.4, 0.4, 9), repeat=2):
        peaks = []
        for psi_end in (ls.open_min.psi_rad, ls.closed_min.psi_rad):
            p = uniform_states(n, psi_end * (1 - t[:, 0])) + np.sin(np.pi * t) * (ca * v1 + cb * v2)
            y, _, ok = manifold.project(p, a, lo, hi)
            steps = np.linalg.norm(np.diff(y, axis=0), axis=1)
            if not (ok.all() and steps.max() < 5 * np.median(steps)):
                break
            assert all(closure.closure_residual(x, a) < 1e-9 for x in y[::10])
            peaks.append(s.energy_J(crease_angles(s, y[:, 0::2], y[:, 1::2], a)).max())
        else:
            valid += 1
            assert max(peaks) - e_open >= mp.barrier_J * (1 - 1e-12)
    assert valid >= 40


@settings(max_examples=12, deadline=None)
@given(n=st.integers(3, 8), rm=st.floats(0, 180), rb=st.floats(-180, 0))
def test_min_path_barrier_equals_the_uniform_one_for_identical_kappa_over_n_3_to_8(n, rm, rb):
    design = theory_like(n, rest=(rm, rb))
    ls = landscape(design, points=801)
    if not ls.bistable:
        assert min_path(design, ls) is None
        return
    mp = min_path(design, ls)
    assert mp.valid and mp.converged
    assert mp.barrier_J == pytest.approx(ls.delta_E_g_J, rel=1e-6, abs=1e-15)
    assert mp.barrier_J >= mp.flat_bound_J * (1 - 1e-12)
    assert mp.barrier_J <= ls.delta_E_g_J * (1 + 1e-6) + 1e-15


@settings(max_examples=12, deadline=None)
@given(n=st.integers(3, 8), k=st.tuples(*[st.sampled_from([0.0, 0.01, 0.3, 1.0, 30.0])] * 3), rm=st.floats(0, 180),
       rb=st.floats(-180, 0), rs=st.one_of(st.none(), st.floats(0, 180)))
def test_min_path_barrier_lies_between_the_flat_bound_and_the_uniform_one_for_per_type_stiffness(n, k, rm, rb, rs):
    if not any(k):
        return
    design = theory_like(n, k=k, rest=(rm, rb), rest_sub=rs)
    ls = landscape(design, points=801)
    if not ls.bistable:
        return
    mp = min_path(design, ls)
    assert mp.valid
    assert mp.flat_bound_J * (1 - 1e-12) - 1e-15 <= mp.barrier_J <= ls.delta_E_g_J * (1 + 1e-6) + 1e-15
    if ls.peak.psi_rad == 0.0:
        assert mp.barrier_J == pytest.approx(ls.delta_E_g_J, rel=1e-6, abs=1e-15)


@settings(max_examples=8, deadline=None)
@given(n=st.integers(3, 8), rest=st.floats(10, 150))
def test_min_path_of_boundary_only_pet_is_half_n_kB_rest_squared_over_n_3_to_8(n, rest):
    design = boundary_pet(n, rest)
    ls = landscape(design)
    mp = min_path(design, ls, all_starts=True)
    k_B = springs_of(design).k_Nmm_per_rad[springs_of(design).mask("boundary")]
    expected = 0.5 * float(np.sum(k_B)) * math.radians(rest) ** 2 / 1000
    assert mp.barrier_J == pytest.approx(expected, rel=1e-9)
    assert mp.valid and mp.converged and mp.peak_psi_deg == 0.0


def test_the_uniform_peak_scan_finds_no_peak_off_the_flat_state_and_reads_barriers_right():
    """docs/uniform_peak_scan.py, the evidence that no crease design has a lower path (docs/model.md
    §4a), at a reduced size; its barrier reading agrees with the landscape's on the springs' energy."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "docs" / "uniform_peak_scan.py"
    spec = importlib.util.spec_from_file_location("uniform_peak_scan", path)
    scan = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(scan)
    total, bistable, off = scan.family_random(count=600, seed=7)
    assert total > 400 and bistable > 0.9 * total and off == 0
    assert scan.family_identical_kappa(5, step_deg=15.0)[2] == 0
    from leaffab.kinematics.uniform import sample_uniform_path

    for rest in ((120.0, -30.0), (60.0, -120.0)):
        design = theory_like(5, rest=rest)
        s = springs_of(design)
        p = sample_uniform_path(math.pi / 5, points=scan.POINTS)
        E = s.energy_J(crease_angles(s, np.repeat(p.rho_main_rad[:, None], 5, 1),
                                     np.repeat(p.rho_boundary_rad[:, None], 5, 1), math.pi / 5))
        b, o, dE = scan.off_flat(E[None], p.i_flat, barrier=True)
        assert b[0] and not o[0] and dE[0] == pytest.approx(landscape(design).delta_E_g_J, rel=1e-4)


def test_a_uniform_minimum_that_buckles_is_flagged_and_a_lower_neighbour_exists():
    """n = 7 with stiff sub and soft boundary creases: the uniform open minimum is a saddle over all
    rigid states; next to it, along the tangent Hessian's negative direction, closed states (by the
    kinematics' closure product) have a lower energy than it."""
    from leaffab.paths.climbing_string import tangent_basis, tangent_hessian

    design = theory_like(7, k=(0.0, 0.352, 0.072), rest=(8.0, -171.0))
    ls = landscape(design)
    mp = min_path(design, ls)
    assert mp.open_stable is False and mp.closed_stable is True
    e = energy_of(design)
    x = uniform_states(7, ls.open_min.psi_rad)
    T = tangent_basis(x, math.pi / 7)
    lam, V = np.linalg.eigh(tangent_hessian(e, x, T, h=1e-4))
    lo, hi = manifold.bounds_rad(7)
    for t in (0.02, 0.05):
        y, _, ok = manifold.project(x + t * (T @ V[:, 0]), math.pi / 7, lo, hi)
        assert ok and closure.closure_residual(y, math.pi / 7) < 1e-12
        assert energy_from_folded_panels(design, y) < energy_from_folded_panels(design, x)


def test_search_is_deterministic():
    design = load_design(template_path("theory-identical-kappa"))
    ls = landscape(design)
    a, b = (min_path(design, ls, all_starts=True) for _ in range(2))
    assert np.array_equal(a.path_rho_o_rad, b.path_rho_o_rad) and a.starts == b.starts


# ---------------------------------------------------------------- a landscape with a non-uniform pass


@dataclass(frozen=True, eq=False)
class WallEnergy:
    """The theory design's crease energy plus a ridge that every open-half path must cross (at
    sum rho = s_b), lower where cells 1 and 3 fold differently: E + H (1 - beta tanh^2(u/u0))
    exp(-(sum rho - s_b)^2 / (2 w^2)) with u = rho_M1 - rho_M3. SYNTHETIC: no crease design has
    such a term; it gives the search a pass off the uniform path to find."""

    base: CreaseEnergy
    s_b: float
    H: float = 0.08
    w: float = 0.1
    beta: float = 0.6
    u0: float = 0.3

    @property
    def n_cell(self):
        return self.base.n_cell

    @property
    def alpha_rad(self):
        return self.base.alpha_rad

    def wall(self, x):
        x = np.asarray(x, dtype=float)
        s, u = x.sum(-1), x[..., 0] - x[..., 4]
        return self.H * (1 - self.beta * np.tanh(u / self.u0) ** 2) * np.exp(-(s - self.s_b) ** 2 / (2 * self.w**2))

    def energy_J(self, x):
        return self.base.energy_J(x) + self.wall(x)

    def gradient_J(self, x):
        x = np.asarray(x, dtype=float)
        s, u = x.sum(-1), x[..., 0] - x[..., 4]
        G = np.exp(-(s - self.s_b) ** 2 / (2 * self.w**2))
        T = np.tanh(u / self.u0)
        g = self.base.gradient_J(x) + (self.H * (1 - self.beta * T**2) * G * -(s - self.s_b) / self.w**2)[..., None]
        du = -self.H * self.beta * 2 * T * (1 - T**2) / self.u0 * G
        g[..., 0] += du
        g[..., 4] -= du
        return g

    def curvature_bound(self):
        return self.base.curvature_bound() + 2 * self.H * self.n_cell / self.w**2 + 4 * self.H * self.beta / self.u0**2


@pytest.fixture(scope="module")
def wall_case():
    design = load_design(template_path("theory-identical-kappa"))
    ls = landscape(design)
    e = WallEnergy(energy_of(design), float(uniform_states(5, ls.open_min.psi_rad / 2).sum()))
    psi = np.linspace(ls.open_min.psi_rad, ls.closed_min.psi_rad, 20001)
    e_open = float(e.energy_J(uniform_states(5, ls.open_min.psi_rad)))
    uniform_barrier = float(e.energy_J(uniform_states(5, psi)).max()) - e_open
    mp = search(e, open_psi_rad=ls.open_min.psi_rad, closed_psi_rad=ls.closed_min.psi_rad,
                uniform_barrier_J=uniform_barrier)
    return design, e, mp, uniform_barrier


def test_the_search_finds_the_non_uniform_pass_below_the_uniform_barrier(wall_case):
    design, e, mp, uniform_barrier = wall_case
    assert mp.converged and mp.valid and mp.lower_than_uniform
    assert mp.barrier_J < 0.6 * uniform_barrier and mp.barrier_J > mp.flat_bound_J
    peak = mp.peak_rho_o_rad
    assert abs(peak[0] - peak[4]) > math.radians(20)  # cells 1 and 3 fold differently at the pass
    # the path, recomputed from the folded 3-D leaf (crease part) and the ridge formula
    X = mp.path_rho_o_rad
    a = math.pi / 5
    assert all(closure.closure_residual(x, a) < 1e-9 for x in X)
    E = np.array([energy_from_folded_panels(design, x) for x in X]) + e.wall(X)
    assert E.max() - E[0] == pytest.approx(mp.barrier_J, rel=1e-9)
    assert int(np.argmax(E)) == int(np.argmax(mp.path_energy_J))


def _chart(x0, a):
    """An independent chart of the closed states near x0: the three angles best conditioned in the
    closure are solved for (scipy's fsolve on the kinematics' closure product) given the others."""
    from scipy.optimize import fsolve

    h = 1e-7
    C = np.column_stack([(closure.residual_vector(closure.closure_product(x0 + h * v, a))
                          - closure.residual_vector(closure.closure_product(x0 - h * v, a))) / (2 * h)
                         for v in np.eye(x0.size)])
    dep = sorted(max(itertools.combinations(range(x0.size), 3), key=lambda J: abs(np.linalg.det(C[:, J]))))
    ind = [j for j in range(x0.size) if j not in dep]

    def state(u):
        x = x0.copy()
        x[ind] += u

        def f(z):
            y = x.copy()
            y[dep] = z
            return closure.residual_vector(closure.closure_product(y, a))

        x[dep] = fsolve(f, x0[dep], xtol=1e-12)
        assert closure.closure_residual(x, a) < 1e-11
        return x

    return state, len(ind)


def test_the_reported_pass_is_a_first_order_saddle_by_differences_of_energies(wall_case):
    _, e, mp, _ = wall_case
    state, m = _chart(mp.peak_rho_o_rad, math.pi / 5)

    def E(u):
        return float(e.energy_J(state(np.asarray(u))))

    h = 1e-4
    I = np.eye(m) * h
    grad = np.array([(E(I[i]) - E(-I[i])) / (2 * h) for i in range(m)])
    H = np.array([[(E(I[i] + I[j]) - E(I[i] - I[j]) - E(-I[i] + I[j]) + E(-I[i] - I[j])) / (4 * h * h)
                   for j in range(m)] for i in range(m)])
    lam = np.linalg.eigvalsh((H + H.T) / 2)
    assert np.abs(grad).max() < 1e-3 * np.abs(lam).max()
    assert (lam < 0).sum() == 1


def test_the_search_says_when_it_did_not_converge(wall_case):
    design, e, _, uniform_barrier = wall_case
    ls = landscape(design)
    mp = search(e, open_psi_rad=ls.open_min.psi_rad, closed_psi_rad=ls.closed_min.psi_rad,
                uniform_barrier_J=uniform_barrier, max_iter=2)
    assert not mp.converged and "had not converged after 2 iterations" in mp.reason
    assert any(s.stop == "limit" for s in mp.starts)
    assert mp.as_json()["min_path"]["converged"] is False


# ---------------------------------------------------------------- commands and the prediction


def test_landscape_json_adds_the_min_path_keys_and_keeps_the_others(run_cli):
    import json

    code, out, _ = run_cli("landscape", template_path("paper-prototype"), "--json", "--points", "401", "--all-starts")
    d = json.loads(out)
    assert code == 0
    for key in ("open_min", "closed_min", "peak", "delta_E_g_J", "delta_E_r_J", "xi", "stable_states", "minima", "path"):
        assert key in d
    assert d["min_path_barrier_J"] == pytest.approx(d["delta_E_g_J"], rel=1e-9)
    assert d["min_path_psi_deg"] == 0.0
    mp = d["min_path"]
    assert mp["converged"] and mp["valid"] and mp["uniform_barrier_J"] == d["delta_E_g_J"]
    assert mp["flat_bound_J"] == pytest.approx(d["delta_E_g_J"], rel=1e-9) and not mp["lower_than_uniform"]
    assert len(mp["starts"]) >= 9 and mp["open_min_stable"] is True
    # without --all-starts each half stops at the uniform path, whose peak is already its end
    code, out, _ = run_cli("landscape", template_path("paper-prototype"), "--json", "--points", "401")
    quick = json.loads(out)
    assert quick["min_path_barrier_J"] == d["min_path_barrier_J"]
    assert [s["start"] for s in quick["min_path"]["starts"]] == ["uniform", "uniform"]
    assert "no other start was needed" in quick["min_path"]["reason"]


def test_landscape_json_min_path_is_null_when_monostable(run_cli):
    import json

    code, out, _ = run_cli("landscape", template_path("theory-identical-kappa"), "--json", "--rest-main", "0",
                           "--rest-boundary", "0")
    d = json.loads(out)
    assert code == 0 and d["min_path_barrier_J"] is None and d["min_path_psi_deg"] is None and d["min_path"] is None


def test_landscape_summary_puts_the_min_path_barrier_beside_the_uniform_one(run_cli):
    code, out, _ = run_cli("landscape", template_path("theory-identical-kappa"))
    assert code == 0
    line = [ln for ln in out.splitlines() if "lowest path over all rigid motions" in ln][0]
    assert "dE_g = 34.1414 mJ" in line and "uniform path's: 34.1414 mJ" in line and "psi = 0.0000 deg" in line
    assert "E_flat - E_open = 34.1414 mJ" in out and "search converged" in out


def test_predict_reports_both_barriers_and_which_sets_h_star(run_cli):
    import json

    code, out, _ = run_cli("predict", template_path("paper-prototype"), "--json")
    d = json.loads(out)
    assert code == 0 and d["barrier_path"] == "uniform" and d["min_path_converged"] is True
    assert d["delta_E_g_J"] == d["uniform_barrier_J"]
    assert d["min_path_barrier_J"] == pytest.approx(d["uniform_barrier_J"], rel=1e-9)
    assert d["threshold_height_m"] == pytest.approx(d["delta_E_g_J"] / (d["ball_mass_g"] / 1000 * 9.80665), rel=1e-12)
    code, out, _ = run_cli("predict", template_path("paper-prototype"))
    assert "uniform path; the lowest over all rigid motions is" in out


def test_predict_takes_the_lower_min_path_barrier_for_h_star(monkeypatch):
    """Where the search finds a lower valid path, h* and its interval follow it (the search is
    replaced here by its own result with the barrier lowered by 10 %: no crease design has one)."""
    import dataclasses

    from leaffab.paths import search as search_module
    from leaffab.prediction import threshold
    from leaffab.prediction.calibrated import CalibrationValues

    real = search_module.min_energy_path

    def lowered(design, ls, **kw):
        mp = real(design, ls, **kw)
        return dataclasses.replace(mp, barrier_J=0.9 * mp.barrier_J)

    monkeypatch.setattr(search_module, "min_energy_path", lowered)
    design = load_design(template_path("paper-prototype"))
    cal = CalibrationValues(0.76, 0.01, 71.8, 0.2, source="test")
    pred = threshold.predict(design, cal)
    assert pred.barrier_path == "min_path"
    assert pred.delta_E_g_J == pytest.approx(0.9 * pred.uniform_barrier_J, rel=1e-12)
    assert pred.threshold_height_m == pytest.approx(pred.delta_E_g_J / (0.0223 * 9.80665), rel=1e-12)
    # the interval follows the lowered barrier of the perturbed calibrations too: 0.9 times as wide
    monkeypatch.setattr(search_module, "min_energy_path", real)
    ref = threshold.predict(design, cal)
    lo, hi = pred.threshold_height_interval_m
    rlo, rhi = ref.threshold_height_interval_m
    assert (hi - lo) == pytest.approx(0.9 * (rhi - rlo), rel=1e-6)
