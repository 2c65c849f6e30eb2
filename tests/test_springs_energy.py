"""Crease springs and the perforation rule (docs/model.md §5, §6) against hand computations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from leaffab.design import design_from_dict
from leaffab.pattern.perforation import crease_perforation, perforate
from leaffab.asbuilt import solve
from leaffab.energy.springs import crease_angles
from leaffab.pattern import pattern_for


def test_prototype_boundary_stiffness_by_hand(prototype):
    # docs/model.md §6: the covered length is where the strip is across the boundary crease
    # and bonded on both sides (tests/_hand.py, about 22.46 mm, not the 29.15 mm upper bound
    # L2 - clearance / sin(alpha)); 1 mm cuts, 11.5 mm bridges
    from _hand import prototype_covered_length_mm

    covered = prototype_covered_length_mm()
    stop = 30.0 - covered
    assert covered < 30.0 - 0.5 / math.sin(math.radians(36))
    m = math.floor(covered / 12.5)  # 1 cut
    assert m == 1
    w = covered - m * 1.0
    k_B = 0.76 * w

    s = solve(prototype).springs
    b = s.mask("boundary")
    assert b.sum() == 5 and len(s.roles) == 25
    assert s.w_eff_mm[b] == pytest.approx(np.full(5, w), abs=1e-6)
    assert s.k_Nmm_per_rad[b] == pytest.approx(np.full(5, k_B), abs=1e-6)
    assert np.all(s.k_Nmm_per_rad[~b] == 0.0)
    assert s.rest_rad[b] == pytest.approx(np.full(5, math.radians(-71.8)))
    # the one cut is centred on the covered part
    perf = s.perforations[int(np.flatnonzero(b)[0])]
    first = stop + (covered - 1.0) / 2
    assert np.array(perf.cuts) == pytest.approx(np.array([[first, first + 1.0]]), abs=1e-6)


def test_inner_main_pet_strip_stops_at_both_ends(prototype):
    """An inner main crease meets the boundary creases at O (angle alpha) and the sub creases at A
    (angle pi - alpha), so its strip stops clearance / sin(alpha) short of each end."""
    pattern = pattern_for(prototype)
    e = int(np.flatnonzero(np.array(pattern.edges_role) == "main_inner")[0])
    perf = crease_perforation(pattern, e, prototype.pet)
    stop = 0.5 / math.sin(math.pi / 5)
    assert perf.covered == pytest.approx((stop, 70.0 - stop), abs=1e-9)
    covered = 70.0 - 2 * stop
    assert perf.n_cuts == math.floor(covered / 12.5) == 5
    assert perf.w_eff_mm == pytest.approx(covered - 5.0, abs=1e-9)


def test_theory_flat_state_energy_by_hand(theory):
    """At flat every fold angle is 0, so E = 1/2 sum k rest^2 over 5 cells x (2 main, 2 sub, 1 boundary)."""
    rm, rb = math.radians(120), math.radians(-30)
    rs = 2 * math.atan(math.tan(rm / 2) / math.cos(math.pi / 5))
    by_hand_J = 0.5 * 5 * (rm**2 + rm**2 + 2 * rs**2 + rb**2) / 1000
    s = solve(theory).springs
    assert float(s.energy_J(np.zeros(25))) == pytest.approx(by_hand_J, rel=1e-14)
    assert s.rest_rad[s.mask("main_outer")] == pytest.approx(np.full(5, -rm))
    assert s.rest_rad[s.mask("sub")] == pytest.approx(np.full(10, rs))


def test_energy_at_a_folded_state_by_hand(theory):
    alpha = math.pi / 5
    s = solve(theory).springs_of(rest_main_deg=60, rest_boundary_deg=-120)
    m, b = math.radians(50), math.radians(-40)
    sub = 2 * math.atan(math.tan(m / 2) / math.cos(alpha))
    rm, rb = math.radians(60), math.radians(-120)
    rs = 2 * math.atan(math.tan(rm / 2) / math.cos(alpha))
    by_hand = 0.5 * 5 * ((m - rm) ** 2 + (-m + rm) ** 2 + 2 * (sub - rs) ** 2 + (b - rb) ** 2) / 1000
    rho = crease_angles(s, np.full(5, m), np.full(5, b), alpha)
    assert float(s.energy_J(rho)) == pytest.approx(by_hand, rel=1e-13)


def test_kappa_per_width_on_plain_crease_uses_its_length():
    d = design_from_dict({
        "pattern": {"n_cell": 6, "L1_mm": 50.0, "L2_mm": 20.0, "outer_length_mm": 40.0},
        "creases": {"main": {"kappa_per_width": 0.1, "rest_angle_deg": 30.0},
                    "sub": {"kappa": 2.0},
                    "boundary": {"kappa": 3.0, "rest_angle_deg": -10.0}},
        "pet": {"creases": []},
    })
    s = solve(d).springs
    assert s.k_Nmm_per_rad[s.mask("main_inner")] == pytest.approx(np.full(6, 5.0))
    assert s.k_Nmm_per_rad[s.mask("main_outer")] == pytest.approx(np.full(6, 4.0))
    assert s.k_Nmm_per_rad[s.mask("sub")] == pytest.approx(np.full(12, 2.0))
    assert s.k_Nmm_per_rad[s.mask("boundary")] == pytest.approx(np.full(6, 3.0))


@settings(max_examples=60, deadline=None)
@given(
    length=st.floats(5, 200),
    stop0=st.floats(0, 2),
    stop1=st.floats(0, 2),
    c=st.floats(0.1, 3),
    g=st.floats(0.5, 30),
)
def test_perforation_layout_properties(length, stop0, stop1, c, g):
    p = perforate(length, stop_start_mm=stop0, stop_end_mm=stop1, cut_length_mm=c, gap_mm=g)
    covered = length - stop0 - stop1
    m = math.floor(covered / (c + g) + 1e-12)
    assert p.n_cuts == m
    assert p.w_eff_mm == pytest.approx(covered - m * c, abs=1e-9)
    if m:
        lo, hi = p.covered
        margin0, margin1 = p.cuts[0][0] - lo, hi - p.cuts[-1][1]
        assert margin0 == pytest.approx(margin1, abs=1e-9) and margin0 >= -1e-9
        gaps = [b0 - a1 for (_, a1), (b0, _) in zip(p.cuts[:-1], p.cuts[1:])]
        assert gaps == pytest.approx([g] * (m - 1), abs=1e-9)
