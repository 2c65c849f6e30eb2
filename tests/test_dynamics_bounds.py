"""The drop model's bounds (docs/model.md §9): the work one drop may take, the balls Hertz's law can
describe, the messages that name the flag or design key the user gave, and the notes of a design
`leaffab cut` refuses."""

from __future__ import annotations

import json
import math
from dataclasses import replace

import pytest

import leaffab.dynamics.simulate as S
from leaffab.dynamics.model import MAX_STATIC_OVERLAP, drop_model
from leaffab.dynamics.window import trigger_height
from leaffab.errors import LeaffabError
from leaffab.resources import template_path

G = 9.80665


@pytest.fixture(scope="module")
def cache():
    return {}


def _ball(design, **kw):
    return replace(design, ball=replace(design.ball, **kw))


@pytest.fixture
def counted(monkeypatch):
    """Counts every call of the equations of motion a drop makes, from outside the integrator: each
    call of the derivative or of the forces the integrator is handed (a second route to its own
    count)."""
    calls = [0]
    inner = S._system

    def system(*args):
        deriv, forces = inner(*args)

        def d(y):
            calls[0] += 1
            return deriv(y)

        def f(y):
            calls[0] += 1
            return forces(y)

        return d, f

    monkeypatch.setattr(S, "_system", system)
    return calls


# --- work --------------------------------------------------------------------------------------------

@pytest.mark.parametrize("ball", [{"radius_mm": 1e6}, {"mass_g": 1e-3}, {"modulus_MPa": 1e6},
                                  {"restitution_speed_m_s": 0.01}, {"restitution": 0.0}, {"restitution": 1.0},
                                  {"radius_mm": 1e-3, "mass_g": 1e-3, "modulus_MPa": 1e6},
                                  {"radius_mm": 1e6, "mass_g": 1e6}, {"mass_g": 1e6, "modulus_MPa": 1e6}])
def test_a_schema_extreme_ends_within_the_work_budget(prototype, counted, ball):
    """Every schema-valid extreme of the ball (tiny and huge radius and mass, extreme modulus) that
    the model builds ends each drop, with an outcome or with the one-line work error, within the
    budget of force evaluations, counted from outside the integrator."""
    model = drop_model(_ball(prototype, **ball))
    for h in (0.3, 1.0, 10.0):
        counted[0] = 0
        try:
            r = S.simulate_drop(model, h, sample_dt=None)
        except S.DropWorkError as exc:
            assert "\n" not in str(exc) and "did not settle" in str(exc)
            assert f"{h:g} m" in str(exc)
        else:
            assert r.outcome in S.OUTCOMES and r.work["evaluations"] == counted[0]
        # the last check may let one step (seven evaluations) or one event's root search (51) through
        assert counted[0] <= S.MAX_EVALUATIONS + 60, (ball, h)


def test_a_drop_that_hits_the_work_bound_names_the_input_outside_its_range(prototype, cache):
    model = drop_model(_ball(prototype, radius_mm=1e6, mass_g=1e6))
    with pytest.raises(S.DropWorkError, match=r"\[ball\] mass_g 1e\+06 \(3.9\de\+04 times the leaf's"):
        S.simulate_drop(model, 1.0, sample_dt=None)
    stiff = drop_model(_ball(prototype, mass_g=1e6, modulus_MPa=1e6))
    with pytest.raises(S.DropWorkError, match=r"evaluations of the forces.*\[ball\] modulus_MPa 1e\+06 \(stated range"):
        S.simulate_drop(stiff, 1.0, sample_dt=None)


def test_the_prototypes_drops_use_a_small_part_of_the_work_budget(prototype, cache):
    """The bound is far above what a real design needs: the prototype's hardest drops (10 m, and a
    run held to 3 s without early decisions) take less than a fifth of it."""
    model = drop_model(prototype, loss_factor=0.28, cache=cache)
    for kw in ({}, {"decide": False, "t_max_s": 3.0}):
        r = S.simulate_drop(model, 10.0, sample_dt=None, **kw)
        assert r.work["evaluations"] < S.MAX_EVALUATIONS / 5 and r.work["steps"] < S.MAX_STEPS / 5


# --- balls Hertz's law describes ----------------------------------------------------------------------

@pytest.mark.parametrize("ball, keys", [({"radius_mm": 1e-3}, ["[ball] mass_g 22.3", "radius_mm 0.001"]),
                                        ({"mass_g": 1e6}, ["[ball] mass_g 1e+06"]),
                                        ({"modulus_MPa": 1e-6}, ["modulus_MPa 1e-06"])])
def test_a_ball_that_sinks_into_a_flat_under_its_weight_is_refused_naming_its_keys(prototype, ball, keys):
    with pytest.raises(LeaffabError, match="sink") as exc:
        drop_model(_ball(prototype, **ball))
    for key in keys:
        assert key in str(exc.value)


@pytest.mark.parametrize("fraction, built", [(0.9 * MAX_STATIC_OVERLAP, True), (1.1 * MAX_STATIC_OVERLAP, False)])
def test_the_overlap_bound_is_hertzs_static_overlap_by_hand(prototype, cache, fraction, built):
    """The modulus at which the prototype's ball sinks ``fraction`` of its radius into a rigid flat
    under its weight, from m g = (4/3) E/(1 - nu^2) sqrt(R) delta^1.5 solved by hand: 90 % of the
    bound is built, 110 % refused."""
    b = prototype.ball
    R, m, nu = b.radius_mm / 1000, b.mass_g / 1000, b.poisson_ratio
    delta = fraction * R
    E_MPa = 3 * m * G * (1 - nu * nu) / (4 * math.sqrt(R) * delta ** 1.5) / 1e6
    design = _ball(prototype, modulus_MPa=E_MPa)
    if built:
        drop_model(design, cache=cache)
    else:
        with pytest.raises(LeaffabError, match=r"sink 3.8\d mm \(11 % of its radius\)"):
            drop_model(design, cache=cache)


def test_the_schema_refuses_a_restitution_speed_the_integration_cannot_follow(run_cli, tmp_path):
    src = template_path("paper-prototype").read_text()
    assert "restitution_speed_m_s = 2.5" in src
    d = tmp_path / "slow.toml"
    d.write_text(src.replace("restitution_speed_m_s = 2.5", "restitution_speed_m_s = 1e-9"))
    code, out, err = run_cli("drop", d, "--height", "0.5")
    assert code == 2 and err.count("\n") == 1 and "restitution_speed_m_s" in err and ">= 0.01" in err


# --- messages name what the command was given -------------------------------------------------------------

def test_the_window_search_names_no_height_flag_when_the_leaf_stands_too_tall(prototype, cache):
    """A leaf whose apex stands above half the 10 m limit (here lifted 6 m and 11 m) used to end
    window with a "--height" error; no drop of the model reaches it, so there is no trigger height."""
    model = drop_model(prototype, cache=cache)
    for lift in (6.0, 11.0):
        assert trigger_height(replace(model, rest_z_O_m=model.rest_z_O_m + lift)) is None


def test_simulate_drop_leaves_the_flag_to_its_caller(prototype, cache):
    model = drop_model(prototype, cache=cache)
    with pytest.raises(S.BelowApexError) as exc:
        S.simulate_drop(model, 0.01)
    assert "--" not in str(exc.value) and exc.value.apex_m > 0.01


@pytest.mark.parametrize("args, flag", [(["--height", "0.01"], "--height 0.01 m is below the open leaf's apex"),
                                        (["--height", "11"], "--height: must be in (0, 10] m, got 11"),
                                        (["--height", "0.5", "--time-limit", "20"], "--time-limit: must be in (0, 10] s")])
def test_drop_errors_name_its_own_flags(run_cli, args, flag):
    code, out, err = run_cli("drop", template_path("paper-prototype"), *args)
    assert code == 2 and err.count("\n") == 1 and flag in err


def test_drop_model_errors_name_the_design_key_or_the_flag(prototype, cache):
    with pytest.raises(LeaffabError, match=r"\[ball\] restitution: 1.5"):
        drop_model(prototype, restitution=1.5, cache=cache)
    with pytest.raises(LeaffabError, match=r"\[dynamics\] plate_friction: -1"):
        drop_model(prototype, friction=-1.0, cache=cache)
    with pytest.raises(LeaffabError, match="--ball-mass 1e\\+06 g is too heavy"):
        drop_model(prototype, ball_mass_g=1e6, cache=cache)


def test_window_names_the_ball_mass_flag_it_was_given(run_cli):
    code, out, err = run_cli("window", template_path("paper-prototype"), "--ball-mass", "900000")
    assert code == 2 and err.count("\n") == 1 and "--ball-mass" in err and "--height" not in err


@pytest.mark.parametrize("command, flag", [("window", "--no-sensitivity"), ("report", "--window")])
def test_the_no_op_flags_are_gone(run_cli, tmp_path, command, flag):
    args = [command, template_path("paper-prototype"), flag] + (["-o", tmp_path / "r.html"] if command == "report" else [])
    code, out, err = run_cli(*args)
    assert code == 2 and err.count("\n") == 1 and f"unrecognized arguments: {flag}" in err


# --- a design leaffab cut refuses ----------------------------------------------------------------------

def _write_refused(tmp_path):
    # a 2 mm PET strip has no stretch bonded on both sides of the boundary crease (tests/test_asbuilt.py)
    src = template_path("paper-prototype").read_text().replace("strip_width_mm = 8.0", "strip_width_mm = 2.0")
    d = tmp_path / "narrow.toml"
    d.write_text(src.split("[calibration]")[0])
    return d


def test_window_and_drop_say_that_cut_refuses_the_design(run_cli, tmp_path):
    from leaffab.commands.window import summary

    d = _write_refused(tmp_path)
    code, out, err = run_cli("window", d, "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert len(doc["notes"]) == 1 and doc["notes"][0].startswith("leaffab cut refuses this design")
    assert f"note: {doc['notes'][0]}" in summary(doc)  # the text window prints
    code, out, err = run_cli("drop", d, "--height", "0.5", "--json")
    assert code == 0, err
    assert json.loads(out)["notes"] == doc["notes"]
    code, out, err = run_cli("drop", d, "--height", "0.5")
    assert code == 0 and f"note: {doc['notes'][0]}" in out
    # a design cut takes has no note
    code, out, err = run_cli("drop", template_path("paper-prototype"), "--height", "0.5", "--json")
    assert json.loads(out)["notes"] == []
