"""The drop model (leaffab.dynamics; docs/model.md §9), each number checked by a second route."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from leaffab.dynamics import contact
from leaffab.dynamics import defaults as D
from leaffab.dynamics.leaf import leaf_tables, local_pose, point_polygon_distance, world_pose
from leaffab.dynamics.materials import mass_model
from leaffab.dynamics.model import drop_model
from leaffab.dynamics.moments import polygon_moments, segment_moments
from leaffab.dynamics.simulate import simulate_drop
from leaffab.dynamics.window import SIM, capture_window, trigger_height
from leaffab.kinematics.folded import display_frame, folded_vertices
from leaffab.kinematics.uniform import role_angles
from leaffab.pattern import pattern_for
from leaffab.prediction.threshold import predict

G = 9.80665


@pytest.fixture(scope="module")
def cache():
    return {}


@pytest.fixture(scope="module")
def proto_model(prototype, cache):
    """The prototype with the bundled calibration's fitted loss factor (0.28, synthetic)."""
    return drop_model(prototype, loss_factor=0.28, cache=cache)


@pytest.fixture(scope="module")
def proto_window(proto_model):
    return capture_window(proto_model)


# --- geometry and inertia -------------------------------------------------------------------------

@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.floats(-50, 50), st.floats(-50, 50)), min_size=3, max_size=9))
def test_polygon_moments_match_shapely_area_and_centroid(points):
    from shapely.geometry import MultiPoint

    hull = MultiPoint(points).convex_hull
    assume(hull.geom_type == "Polygon" and hull.area >= 1e-3)  # a degenerate hull is no example
    xy = np.array(hull.exterior.coords)[:-1]
    if hull.exterior.is_ccw is False:
        xy = xy[::-1]
    S = polygon_moments(xy)
    assert S[2, 2] == pytest.approx(hull.area, rel=1e-9)
    assert S[0, 2] / S[2, 2] == pytest.approx(hull.centroid.x, abs=1e-7)
    assert S[1, 2] / S[2, 2] == pytest.approx(hull.centroid.y, abs=1e-7)


def test_polygon_second_moments_match_a_sampled_rectangle():
    xy = np.array([[1, -1], [4, -1], [4, 1], [1, 1]], float)
    S = polygon_moments(xy)
    assert S[0, 0] == pytest.approx(2 * (4**3 - 1**3) / 3)
    assert S[1, 1] == pytest.approx(3 * (1**3 - (-1) ** 3) / 3)
    assert S[0, 1] == pytest.approx(((4**2 - 1) / 2) * ((1 - 1) / 2))
    seg = segment_moments([0, 0], [3, 4])
    assert seg[2, 2] == pytest.approx(5.0)
    assert seg[0, 0] == pytest.approx(5 * 9 / 3)


@pytest.mark.parametrize("psi_deg", [-40.0, -5.0, 5.0, 30.0])
def test_world_pose_is_the_display_frame_on_the_plate(prototype, psi_deg):
    p = pattern_for(prototype)
    psi = math.radians(psi_deg)
    ang = role_angles(psi, p.alpha_rad)
    ref = display_frame(folded_vertices(p, np.full(5, float(ang["main_inner"])), np.full(5, float(ang["boundary"]))), p)
    ref[:, 2] -= ref[:, 2].min()
    W, verts = world_pose(p, psi)
    assert np.allclose(verts * 1000, ref, atol=1e-9)
    for f, Wp in zip(p.faces, W):  # each panel's affine map carries its flat vertices to the folded ones
        flat = np.column_stack([p.vertices_mm[list(f)] / 1000, np.ones(len(f))])
        assert np.allclose(flat @ Wp.T, verts[list(f)], atol=1e-12)


@pytest.mark.parametrize("psi_deg", [-33.3, -7.7, 3.3, 21.1])
def test_inertia_matches_sampled_panel_points_moved_by_finite_differences(prototype, psi_deg):
    """I(psi) = sum m |dr/dpsi|^2 over mass points spread on each panel, moved by central
    differences of the folded geometry: independent of the moments and of the splines."""
    from leaffab.asbuilt import solve

    p = pattern_for(prototype)
    mass = replace(mass_model(prototype), stiffener_kg_m=0.0)
    tab = leaf_tables(p, solve(prototype, pattern=p).springs, mass, ball_radius_mm=35.0)
    psi = math.radians(psi_deg)
    b = tab.closed if psi > 0 else tab.open
    assert b.inertia(psi) == pytest.approx(_sampled_inertia(p, mass.panel_kg_m2, psi), rel=2e-3)
    d = 0.01
    fd = (_sampled_inertia(p, mass.panel_kg_m2, psi + d) - _sampled_inertia(p, mass.panel_kg_m2, psi - d)) / (2 * d)
    assert b.inertia.d1(psi) == pytest.approx(fd, rel=1e-2, abs=1e-3 * b.inertia(psi))


def _sampled_inertia(p, sigma, psi, k=40, h=1e-6):
    ends = []
    for x in (psi - h, psi + h):
        _, v = local_pose(p, x)
        ends.append(v)
    u, w = np.meshgrid((np.arange(k) + 0.5) / k, (np.arange(k) + 0.5) / k)
    total = 0.0
    for f in p.faces:
        q0, q1, _, q3 = (np.array(p.vertices_mm[i]) / 1000 for i in f)
        e1, e2 = q1 - q0, q3 - q0
        area = abs(e1[0] * e2[1] - e1[1] * e2[0])
        vel = []
        for v in ends:
            a, b, c, d = (v[i] for i in f)
            vel.append(a * ((1 - u) * (1 - w))[..., None] + b * (u * (1 - w))[..., None]
                       + c * (u * w)[..., None] + d * ((1 - u) * w)[..., None])
        dv = (vel[1] - vel[0]) / (2 * h)
        total += sigma * area * float((dv**2).sum(axis=-1).mean())
    return total


@pytest.mark.parametrize("psi_deg", [-30.0, -3.0, 4.0, 25.0, 40.0])
def test_distance_tables_match_the_exact_sphere_panel_distance(proto_model, prototype, psi_deg):
    """Every panel class's bicubic table against a scalar point-to-polygon distance over every panel
    of that kind (the mirror panel and the other cells' rotated copies included), where the ball
    can touch: within 1 um."""
    p = pattern_for(prototype)
    psi = math.radians(psi_deg)
    b = proto_model.tables.closed if psi > 0 else proto_model.tables.open
    _, verts = local_pose(p, psi)
    inner = [f for f in p.faces if f[0] == 0]
    outer = [f for f in p.faces if f[0] != 0]
    R = proto_model.tables.ball_radius_m
    for s in np.linspace(0.6 * R, 0.14, 23):
        c = np.array([0.0, 0.0, s])
        exact = {"inner": [point_polygon_distance(c, verts[list(f)]) for f in inner],
                 "outer": [point_polygon_distance(c, verts[list(f)]) for f in outer]}
        for pc in b.panels:
            assert len(exact[pc.name]) == pc.count
            assert np.ptp(exact[pc.name]) < 1e-9  # all panels of a class alike for a centred ball
            d = pc.distance(psi, s)
            if min(exact[pc.name]) < R:
                assert d == pytest.approx(exact[pc.name][0], abs=1e-6)
            else:
                assert d >= R - 1e-6


def test_leaf_mass_is_area_times_areal_density_plus_strips(prototype):
    from leaffab.asbuilt import solve

    p = pattern_for(prototype)
    m = mass_model(prototype)
    # paper 2 x 0.5 mm x 780 (390 g/m^2 each), VHB 0.05 x 1000, nylon 0.025 x 1140, ADTA 0.15 x 1000
    # (kg/m^2); the PET (0.25 mm x 1380) and its own adhesive under it (0.058 mm x 1000) in 8 mm strips
    assert m.panel_kg_m2 == pytest.approx(2 * 0.390 + 0.05 + 0.0285 + 0.15)
    assert m.stiffener_kg_m == pytest.approx((0.25e-3 * 1380 + 0.058e-3 * 1000) * 8e-3)
    tab = leaf_tables(p, solve(prototype, pattern=p).springs, m, ball_radius_mm=35.0)
    expected = m.panel_kg_m2 * p.area_mm2 / 1e6 + m.stiffener_kg_m * 5 * 0.030
    assert tab.mass_kg == pytest.approx(expected, rel=1e-9)


@settings(max_examples=6, deadline=None)
@given(n=st.integers(3, 8), L1=st.floats(30.0, 90.0), L2=st.floats(15.0, 40.0))
def test_leaf_tables_hold_for_any_pattern(n, L1, L2):
    """For any n and lengths: the tabulated mass is the areal density times the pattern's area,
    the inertia is positive on both branches and bounds M a^2 (Cauchy-Schwarz, so the mass matrix
    is positive definite), and the open dome's apex is O."""
    from leaffab.design import design_from_dict
    from leaffab.asbuilt import solve

    d = design_from_dict({"pattern": {"n_cell": n, "L1_mm": L1, "L2_mm": L2}})
    p = pattern_for(d)
    m = replace(mass_model(d), stiffener_kg_m=0.0)
    tab = leaf_tables(p, solve(d, pattern=p).springs, m, ball_radius_mm=20.0, points=41)
    assert tab.mass_kg == pytest.approx(m.panel_kg_m2 * p.area_mm2 / 1e6, rel=1e-9)
    for b in (tab.open, tab.closed):
        for x in np.linspace(b.psi_lo, b.psi_hi, 7):
            assert b.inertia(float(x)) > tab.mass_kg * b.com.d1(float(x)) ** 2
    assert tab.open.top(0.5 * tab.open.psi_lo) == pytest.approx(0.0, abs=1e-9)


# --- hysteresis consistent with the fit -------------------------------------------------------------

@pytest.mark.parametrize("eta", [0.0, 0.28, 0.6])
def test_quasi_static_push_from_open_to_flat_costs_dE_g_for_any_loss_factor(prototype, cache, eta):
    """The work of a quasi-static push from the open minimum to the flat state, int (E_el' + eta D)
    dpsi on the model's tables, equals dE_g of the landscape (an independent route) for any eta."""
    from scipy.integrate import quad

    model = drop_model(prototype, loss_factor=eta, cache=cache)
    b = model.tables.open
    pred = predict(prototype)
    psi_open = math.radians(pred.open_psi_deg)
    work, _ = quad(lambda x: b.crease.d1(x) + eta * b.damping(x), psi_open, 0.0, limit=200)
    assert work == pytest.approx(pred.delta_E_g_J, rel=1e-4)


def test_one_crease_cycled_loses_the_loop_area_that_calibration_loss_defines():
    """A crease driven from rest out and back under the model's hysteresis law: the calibration's
    own loss routine (leaffab.calibration.loss) finds eta from its loop."""
    from leaffab.calibration.loss import cycle_works
    from leaffab.dynamics.hysteresis import applied_moment

    k, rest = 19.0, math.radians(71.8)
    for eta in (0.1, 0.28, 0.6):
        out = np.linspace(rest, rest - 0.6, 400)  # loading: rho falls away from rest (calibration's sense)
        back = out[::-1]  # the reversal point twice: once on each branch
        angle = np.concatenate([out, back])
        moment = np.array([applied_moment(k, eta, rest, r, True) for r in out]
                          + [applied_moment(k, eta, rest, r, False) for r in back])
        w_load, w_unload = cycle_works(angle, moment, 0, len(out), len(angle))
        assert w_load == pytest.approx(0.5 * k * 0.6**2, rel=1e-4)  # loading follows the fitted k
        assert (w_load - w_unload) / (w_load + w_unload) == pytest.approx(eta, rel=1e-6)


# --- the compliant ball -----------------------------------------------------------------------------

@pytest.mark.parametrize("speed", [0.8, 2.5, 5.0])
def test_hunt_crossley_restitution_matches_the_exact_relation_at_three_speeds(speed):
    """A ball on a rigid flat integrated by scipy (a second integrator) rebounds with the restitution
    of the exact Hunt-Crossley relation; at the stated speed it is the stated restitution."""
    from scipy.integrate import solve_ivp

    m, R = 0.0223, 0.035
    K = contact.hertz_constant(contact.effective_modulus_Pa(0.482e6, 0.33), R)
    c = contact.damping_for_restitution(0.5, 2.5)

    def rhs(t, y):
        x, v = y
        f = K * max(x, 0.0) ** 1.5 * (1 + c * v) if x > 0 else 0.0
        return [v, -max(f, 0.0) / m]

    out = solve_ivp(rhs, (0, 0.1), [0.0, speed], rtol=1e-11, atol=1e-14, events=lambda t, y: y[0] if t > 0 else 1.0,
                    dense_output=True)
    v_out = -out.y_events[0][0][1]
    e = contact.restitution(c * speed)
    assert v_out / speed == pytest.approx(e, rel=1e-6)
    u_in, u_out = c * speed, c * v_out
    assert u_in - math.log1p(u_in) == pytest.approx(-u_out - math.log1p(-u_out), rel=1e-6)
    if speed == 2.5:
        assert e == pytest.approx(0.5, rel=1e-9)


def test_restitution_falls_with_speed():
    c = contact.damping_for_restitution(0.5, 2.5)
    es = [contact.restitution(c * v) for v in (0.5, 1.0, 2.5, 5.0)]
    assert all(a > b for a, b in zip(es, es[1:]))


def test_a_stiff_ball_reproduces_a_newton_impact(prototype, cache):
    """A very stiff ball hits the open leaf's apex O: its velocity and the leaf's (psidot, zdot_O)
    right after the impact are the closed-form Newton impact on the contact normal (the z_O
    direction, O being the contact point), with the leaf's effective mass M - M^2 a^2 / I and the
    restitution e the contact law gives at that speed."""
    h = 0.2
    model = drop_model(prototype, loss_factor=0.0, friction=0.0, modulus_MPa=2e5, restitution=0.5, cache=cache)
    apex = model.rest_z_O_m + model.tables.open.top(model.open_psi_rad)
    v_in = math.sqrt(2 * G * (h - apex))  # the speed at which the ball meets O
    model = replace(model, restitution_speed_m_s=v_in, ball_c=contact.damping_for_restitution(0.5, v_in))
    t_c = math.sqrt(2 * (h - apex) / G)
    r = simulate_drop(model, h, stop_at="never", t_max_s=t_c + 2e-4, sample_dt=1e-6)
    s = r.series
    b = model.tables.open
    I = b.inertia(model.open_psi_rad)
    a = b.com.d1(model.open_psi_rad)
    M, m = model.tables.mass_kg, model.ball_mass_kg
    m_eff = M - M * M * a * a / I
    vb = -math.sqrt(2 * G * (h - apex))
    lam = (1 + 0.5) * -vb / (1 / m + 1 / m_eff)  # impulse up on the ball
    vb_after = vb + lam / m
    # the impulse -lam on z_O: qdot = M^-1 (0, -lam)
    det = I * M - M * M * a * a
    w_after, vo_after = (M * a * lam / det), (-I * lam / det)
    # the first sample after the ball has left O again (its bottom above O)
    gap = np.asarray(s["ball_z_m"]) - np.asarray(s["leaf_z_m"])
    touched = np.nonzero(gap < 0)[0]
    i = touched[-1] + 1
    assert 0 < len(touched) and i < len(gap)
    assert s["ball_v_m_s"][i] == pytest.approx(vb_after, rel=0.01)
    assert math.radians(s["psi_rate_deg_s"][i]) == pytest.approx(w_after, rel=0.01)
    assert s["leaf_v_m_s"][i] == pytest.approx(vo_after, rel=0.01)


def test_no_panel_is_ever_inside_the_ball_over_the_window_sweep(proto_model, proto_window):
    """Over every drop of the window's sweep the largest overlap of the ball with any panel, inner or
    outer, and with the plate stays below a quarter of its radius: inside the range where Hertz's
    law (delta << R) holds."""
    R = proto_model.tables.ball_radius_m
    for h, _ in proto_window.sweep:
        r = simulate_drop(proto_model, h, **SIM)
        assert r.max_overlap_m, h
        assert max(r.max_overlap_m.values()) < 0.25 * R, (h, r.max_overlap_m)
    assert any("outer" in simulate_drop(proto_model, h, **SIM).max_overlap_m for h, _ in proto_window.sweep[-3:])


# --- the plate --------------------------------------------------------------------------------------

def test_friction_at_the_tips_raises_the_trigger_height(prototype, cache):
    hs = [trigger_height(drop_model(prototype, loss_factor=0.28, friction=mu, cache=cache), lo=0.3, hi=0.7)
          for mu in (0.0, 0.3, 0.5)]
    assert hs[0] < hs[1] < hs[2]


def test_the_leaf_lifts_off_and_the_plate_holds_it(proto_model):
    r = simulate_drop(proto_model, 1.0)
    z = np.asarray(r.series["leaf_z_m"])
    assert r.triggered
    assert z.max() > proto_model.rest_z_O_m + 1e-3 or z[np.asarray(r.series["psi_deg"]) > 0].max() > 1e-3
    # the plate's penalty regularisation (0.1 mm under the static weight) lets the flat leaf sink
    # at most 2 mm under the ball's impact (docs/model.md §9)
    assert z.min() > -2e-3


# --- energy, convergence ----------------------------------------------------------------------------

def _lossless(prototype, cache):
    return drop_model(prototype, loss_factor=0.0, friction=0.0, restitution=1.0, plate_restitution=1.0, cache=cache)


def test_energy_is_conserved_without_losses(prototype, cache):
    """Without losses (e = 1 everywhere, eta = 0, mu = 0) a drop below the trigger height loses
    nothing; one that passes the flat state loses exactly the kinetic energy of the plastic
    transition between the branches, and E_mech + E_lost stays constant."""
    model = _lossless(prototype, cache)
    r = simulate_drop(model, 0.3, stop_at="never", t_max_s=0.6, rtol=1e-10)
    total = np.asarray(r.series["E_mech_J"]) + np.asarray(r.series["E_lost_J"])
    assert max(abs(x) for x in r.series["E_lost_J"]) < 1e-12
    assert np.ptp(total) / total[0] < 1e-6
    assert total[0] == pytest.approx(model.ball_mass_kg * G * (0.3 + model.tables.ball_radius_m)
                                     + model.tables.mass_kg * G * (model.rest_z_O_m + model.tables.open.com(model.open_psi_rad))
                                     + model.tables.open.crease(model.open_psi_rad), rel=1e-4)
    r = simulate_drop(model, 0.6, stop_at="never", t_max_s=0.5, rtol=1e-11)
    total = np.asarray(r.series["E_mech_J"]) + np.asarray(r.series["E_lost_J"])
    assert r.triggered and r.series["E_lost_J"][-1] > 0
    assert np.ptp(total) / total[0] < 1e-6


def test_energy_balance_holds_with_losses(proto_model):
    r = simulate_drop(proto_model, 0.8, rtol=1e-9)
    total = np.asarray(r.series["E_mech_J"]) + np.asarray(r.series["E_lost_J"])
    assert r.series["E_lost_J"][-1] > 0.01
    assert np.ptp(total) / total[0] < 1e-6
    assert np.all(np.diff(r.series["E_lost_J"]) >= -1e-12)


@pytest.mark.parametrize("eta", [0.0, 0.28])
def test_quasi_static_limit_trigger_height_tends_to_h_star(prototype, cache, eta):
    """A light leaf, a stiff ball, no friction: h_trigger -> dE_g / (m g) from predict, for any loss
    factor (the leaf loads along the fitted branch)."""
    h_star = predict(prototype).threshold_height_m
    errs = []
    for scale in (0.3, 0.03, 0.01):
        m = drop_model(prototype, density_scale=scale, friction=0.0, loss_factor=eta, modulus_MPa=50.0,
                       restitution=0.5, cache=cache)
        h = trigger_height(m, lo=0.9 * h_star, hi=1.5 * h_star, tol_m=2e-4)
        errs.append(abs(h - h_star) / h_star)
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 0.01


def test_halving_the_step_moves_h_trigger_by_less_than_half_a_percent(prototype, cache):
    """The integrator is adaptive: halving the step is halving rtol (1e-7 -> 5e-8) and capping the
    step at half; the tables' psi grid is doubled at the same time (161 -> 321 points per branch)."""
    a = trigger_height(drop_model(prototype, loss_factor=0.28, cache=cache), rtol=1e-7, max_step=2e-3)
    fine = drop_model(prototype, loss_factor=0.28, points=321)
    b = trigger_height(fine, rtol=5e-8, max_step=1e-3)
    assert abs(b - a) / a < 0.005


def test_doubling_the_plate_stiffness_moves_h_trigger_by_less_than_one_percent(prototype, cache):
    a = trigger_height(drop_model(prototype, loss_factor=0.28, cache=cache))
    b = trigger_height(drop_model(prototype, loss_factor=0.28, plate_stiffness_scale=2.0, cache=cache))
    assert abs(b - a) / a < 0.01


# --- outcomes when the motion settles ---------------------------------------------------------------

def test_doubling_the_time_limit_changes_no_outcome_of_the_window_sweep(proto_model, proto_window):
    for h, outcome in proto_window.sweep:
        r = simulate_drop(proto_model, h, t_max_s=6.0, **SIM)
        assert r.outcome == outcome, h
        assert "time limit" not in r.note


@pytest.mark.parametrize("h", [0.35, 0.6, 1.0])
def test_an_outcome_decided_by_the_energy_bound_is_the_state_a_long_run_ends_in(proto_model, h):
    """The run without early decisions, three seconds long, ends in the state the bound decided."""
    decided = simulate_drop(proto_model, h, **SIM)
    long = simulate_drop(proto_model, h, decide=False, t_max_s=3.0, **SIM)
    assert decided.outcome == long.outcome
    assert decided.t_decided_s < 3.0


def test_window_lies_above_h_star_and_gives_its_escape_search_limit(prototype, proto_window):
    assert proto_window.h_trigger_m > predict(prototype).threshold_height_m
    assert proto_window.escape_limit_m == pytest.approx(3 * proto_window.h_trigger_m)
    assert proto_window.h_escape_m is None or proto_window.h_escape_m > proto_window.h_trigger_m


# --- sourced defaults -------------------------------------------------------------------------------

def test_every_drop_input_has_a_source_and_a_range_holding_its_default():
    for inp in D.ALL:
        assert inp.source and inp.low <= inp.value <= inp.high, inp.name
        assert ("GUESS" in inp.source) == inp.guess, inp.name


def test_schema_defaults_are_the_sourced_values():
    from leaffab.design.schema import SECTIONS_BY_NAME

    ball = SECTIONS_BY_NAME["ball"]
    dyn = SECTIONS_BY_NAME["dynamics"]
    assert ball.key("modulus_MPa").default == pytest.approx(D.BALL_MODULUS.value)
    assert ball.key("restitution").default == D.BALL_RESTITUTION.value
    assert ball.key("restitution_speed_m_s").default == D.BALL_RESTITUTION_SPEED.value
    assert dyn.key("plate_friction").default == D.PLATE_FRICTION.value
    assert dyn.key("plate_restitution").default == D.PLATE_RESTITUTION.value
    # the paper's ball: 22.3 g in 179.6 cm^3; Gibson-Ashby with E_s 45 MPa, rho_s 1200 kg/m^3
    assert D.BALL_DENSITY_KG_M3 == pytest.approx(124.2, abs=0.1)
    assert D.BALL_MODULUS_MPA == pytest.approx(45 * (124.165 / 1200) ** 2, rel=1e-4)
    # Strathmore 500 Bristol 3-ply: 390 g/m^2 at 0.5 mm
    assert D.PAPER_DENSITY.value == pytest.approx(0.390 / 0.5e-3)


def test_hertz_energy_floor_is_the_minimum_of_weight_plus_contact_energy():
    W, K = 0.3, 4.7e5
    x = np.linspace(-1e-3, 1e-3, 200001)
    vals = W * x + np.where(x < 0, 0.4 * K * np.abs(x) ** 2.5, 0.0)
    assert contact.resting_energy_floor(W, K) == pytest.approx(vals.min(), rel=1e-6)


def test_own_splines_are_scipys_not_a_knot_splines():
    """The numpy spline (leaffab.dynamics.cubic) and the bicubic tables against scipy's CubicSpline
    and RectBivariateSpline on the same data."""
    from scipy.interpolate import CubicSpline, RectBivariateSpline

    from leaffab.dynamics.cubic import evaluate, node_slopes
    from leaffab.dynamics.grid2d import UniformBicubic
    from leaffab.dynamics.spline import UniformCubic

    rng = np.random.default_rng(3)
    x = np.linspace(-1.2, 0.7, 23)
    y = np.sin(3 * x) + 0.1 * rng.standard_normal(len(x))
    xs = np.linspace(-1.2, 0.7, 301)
    cs = CubicSpline(x, y)
    assert np.allclose(evaluate(x, y, xs), cs(xs), atol=1e-12)
    assert np.allclose(node_slopes(x, y), cs(x, 1), atol=1e-10)
    u = UniformCubic(x, y)
    assert max(abs(u.d1(float(t)) - cs(t, 1)) for t in xs) < 1e-10
    yy = np.linspace(0.0, 2.0, 17)
    f = np.cos(x[:, None] * 2) * np.exp(-yy[None, :]) + 0.05 * rng.standard_normal((len(x), len(yy)))
    rb = RectBivariateSpline(x, yy, f, kx=3, ky=3, s=0)
    bic = UniformBicubic(x, yy, f)
    for px, py in rng.uniform([-1.2, 0.0], [0.7, 2.0], size=(50, 2)):
        v, gx, gy = bic.grad(px, py)
        assert v == pytest.approx(rb(px, py)[0, 0], abs=1e-10)
        assert gx == pytest.approx(rb(px, py, dx=1)[0, 0], abs=1e-8)
        assert gy == pytest.approx(rb(px, py, dy=1)[0, 0], abs=1e-8)
